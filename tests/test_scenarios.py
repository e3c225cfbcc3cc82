"""The paper's scenarios wired to the fuzzy controllers, and the it2rrr simulate command."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from model.simulation import LoopSettings
from reports.config.costs import evaluate
from reports.config.scenarios import load_config
from reports.control.laws import GAIN_NAMES, fuzzy_control_law, validate_gains
from reports.control.registry import CONTROLLERS
from reports.control.simulators import make_simulator

SCENARIOS, TUNING = load_config()

HAND_PICKED = [30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0]


@pytest.fixture(scope="module", params=["t1", "it2"])
def case_one(request):
    return request.param, make_simulator(request.param, SCENARIOS["I"])


def test_config_holds_the_documented_defaults():
    square = SCENARIOS["I"].trajectory
    assert square.start == (0.135, 0.30)
    assert square.duration == pytest.approx(3.0)
    assert SCENARIOS["I"].disturbance_amplitude == 0.0
    assert SCENARIOS["II"].disturbance_amplitude == 0.5
    assert SCENARIOS["II"].disturbance_frequency == 10.0
    sso = TUNING.optimizer_settings("sso")
    assert (sso["n_spiders"], sso["n_iterations"], sso["pf"]) == (30, 30, 0.7)
    assert TUNING.optimizer_settings("sso", quick=True)["n_spiders"] == 6
    assert TUNING.budget == 1000 and TUNING.optimizer == "sso"
    assert (TUNING.lower_bound, TUNING.upper_bound) == (0.01, 50.0)


def test_hand_picked_gains_track_the_square(case_one):
    kind, sim = case_one
    result = sim.simulate(HAND_PICKED)
    assert result.feasible
    assert result.metrics["rmse_cartesian"][0] < 2e-3, kind  # m: "below a few mm"
    assert result.metrics["rmse_joint"][0] < 2e-2, kind  # rad
    assert evaluate(result, "rmse_cartesian") == result.metrics["rmse_cartesian"][0]


def test_the_printed_error_sign_is_a_positive_feedback():
    # Table 1 is written for e = measured - desired; fed desired - measured, the loop diverges.
    for kind in ("t1", "it2"):
        sim = make_simulator(
            kind, SCENARIOS["I"], law=fuzzy_control_law(CONTROLLERS[kind].fuzzy(), error_sign=+1)
        )
        result = sim.simulate(HAND_PICKED)
        assert not result.feasible, kind
        assert evaluate(result, "rmse_cartesian") == float("inf")


def test_case_two_disturbance_is_applied_and_degrades_tracking():
    nominal = make_simulator("t1", SCENARIOS["I"]).simulate(HAND_PICKED)
    disturbed = make_simulator("t1", SCENARIOS["II"]).simulate(HAND_PICKED)
    t = disturbed.t + 0.5 * 5e-4
    np.testing.assert_allclose(disturbed.disturbance[:, 0], 0.5 * np.sin(10 * t))
    assert disturbed.metrics["rmse_cartesian"][0] > nominal.metrics["rmse_cartesian"][0]


def _metrics_with_substeps(kind, gains, substeps):
    scenario = SCENARIOS["II"]
    loop = LoopSettings(control_period=scenario.loop.control_period, substeps=substeps)
    return make_simulator(kind, replace(scenario, loop=loop)).simulate(gains).metrics


PAPER_IT2_GAINS = [33.5731, 35.2345, 37.4066, 1.5655, 2.4370, 0.2795, 41.1167, 0.279565, 49.9957]


@pytest.mark.parametrize("gains", [HAND_PICKED, PAPER_IT2_GAINS])
def test_substep_study_one_substep_is_enough(gains):
    one, two = (_metrics_with_substeps("it2", gains, n) for n in (1, 2))
    for name in ("rmse_cartesian", "rmse_joint", "tau_rms_1", "chattering_2"):
        assert two[name][0] == pytest.approx(one[name][0], rel=1e-8), name


def test_chattering_corner_is_chaotic_not_under_resolved():
    # At the box's corner the loop chatters at the sampling rate and is chaotic: gains
    # changed by 1e-12 relative move the RMSE by several per cent, and doubling the
    # substeps moves it by no more than that (see the README's substep study). So the
    # substep count is not what limits the accuracy there; the chaos is.
    corner = np.full(9, 50.0)[None, :] * (1.0 + 1e-12 * np.arange(8))[:, None]

    def ensemble(substeps):
        loop = replace(SCENARIOS["I"].loop, substeps=substeps)
        sim = make_simulator("it2", replace(SCENARIOS["I"], loop=loop))
        runs = sim.simulate_batch(corner)
        return (np.array([r.metrics[m][0] for r in runs]) for m in ("rmse_cartesian", "tau_rms_1"))

    (rmse_1, tau_1), (rmse_2, tau_2) = ensemble(1), ensemble(2)
    spread = rmse_1.max() - rmse_1.min()
    assert spread > 0.01 * np.median(rmse_1)  # chaotic: 1e-12 in the gains, > 1 % in the RMSE
    assert abs(np.median(rmse_2) - np.median(rmse_1)) < spread
    assert np.median(tau_2) == pytest.approx(np.median(tau_1), rel=1e-2)


@pytest.mark.parametrize(
    "gains, match",
    [
        ([1.0] * 8, "expected 9 gains"),
        ([1.0] * 8 + [np.nan], "K_o3 is nan"),
        ([-1.0] + [1.0] * 8, "K_p1 = -1.0 is negative"),
    ],
)
def test_bad_gains_are_refused(gains, match):
    with pytest.raises(ValueError, match=match):
        validate_gains(gains)


def test_config_errors_name_the_problem(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[trajectory\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_config(bad)
    bad.write_text("[trajectory]\nstart = [0.1, 0.2]\n")
    with pytest.raises(ValueError, match="missing key 'loop'"):  # no silent code default
        load_config(bad)
    bad.write_text("[trajectory]\nstart = [0.1, 0.2]\n[loop]\ncontrol_period = 5e-4\n")
    with pytest.raises(ValueError, match="missing key 'waypoints'"):
        load_config(bad)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True
    )


def test_cli_simulate_prints_metrics_and_saves_series(tmp_path):
    out = tmp_path / "run.npz"
    gains = ",".join(str(g) for g in HAND_PICKED)
    done = _cli(
        "simulate",
        "--controller",
        "it2",
        "--case",
        "II",
        "--gains",
        gains,
        "--duration",
        "0.5",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    assert "rmse_cartesian" in done.stdout
    series = np.load(out)
    assert series["t"].shape == (1000,) and series["t"][0] == 0.0
    assert series["p"].shape == (1000, 2) and series["tau"].shape == (1000, 3)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["feasible"] and meta["gain_names"] == list(GAIN_NAMES)
    assert meta["metrics"]["rmse_cartesian"]["unit"] == "m"


@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "--controller", "t3", "--case", "I", "--gains", "1"],
        ["simulate", "--controller", "t1", "--case", "I", "--gains", "1,2"],
        ["simulate", "--controller", "t1", "--case", "I", "--gains", "a,b"],
        ["simulate", "--controller", "t1", "--case", "III", "--gains", ",".join(["1"] * 9)],
        ["simulate", "--controller", "t1", "--case", "I", "--gains", ",".join(["-1"] * 9)],
        ["simulate", "--controller", "t1", "--case", "I"],
    ],
)
def test_cli_bad_arguments_exit_with_usage(args):
    done = _cli(*args)
    assert done.returncode == 2
    assert "usage:" in done.stderr


def test_cli_infeasible_run_exits_non_zero(tmp_path):
    # Gains that sit on the chains' singularity: a huge proportional gain with no damping.
    gains = ",".join(["50"] * 3 + ["0"] * 3 + ["1e6"] * 3)
    out = tmp_path / "run.npz"
    args = ("simulate", "--controller", "t1", "--case", "I", "--gains", gains, "--duration", "0.5")
    done = _cli(*args, "--out", str(out))
    assert done.returncode == 3, done.stdout + done.stderr
    assert "infeasible" in done.stderr
    assert not out.exists() and not out.with_suffix(".json").exists()  # nothing half-done
    allowed = _cli(*args, "--out", str(out), "--allow-infeasible")
    assert allowed.returncode == 0 and out.exists()
    assert json.loads(out.with_suffix(".json").read_text())["feasible"] is False


def test_negative_gains_are_refused_through_the_python_api():
    # All-negative gains would give results bit-identical to all-positive ones (the FLC is
    # odd): the registered controllers' simulators refuse them, as the CLI does.
    sim = make_simulator("pd", SCENARIOS["I"], duration=0.01)
    with pytest.raises(ValueError, match="K_p1 = -30.0 is negative"):
        sim.simulate(-np.asarray(HAND_PICKED))
    with pytest.raises(ValueError, match="negative"):
        sim.simulate_batch(np.array([HAND_PICKED, [-1.0] + HAND_PICKED[1:]]))
    assert sim.simulate(HAND_PICKED).feasible
