"""The pipeline on every described robot: laws of n joints, --robot on the stages, tunings.

The paper's laws are compared with a construction written as the code path before laws took a
joint count (three joints, nine gains, spelled out below), by their generated C; each law of
``n`` joints is checked numerically against ``n`` separate calls of the one-joint function.
"""

import json

import casadi as ca
import numpy as np
import pytest

from model.description import list_robots, load_robot
from reports.cli import main
from reports.control.laws import (
    GAIN_NAMES,
    check_joint_count,
    gain_names,
    joint_gains,
    law_symbols,
    named_law,
    validate_gains,
)
from reports.control.registry import CONTROLLERS, controller, search_bounds
from reports.control.robots import PAPER_ROBOT, robot_build, robot_setup
from reports.records.typed import TuneRecord

OWN = {name: len(spec.own_names) for name, spec in CONTROLLERS.items()}


def _c_source(function: ca.Function) -> str:
    generator = ca.CodeGenerator("law.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


# --- laws for n joints ----------------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_gain_names_are_each_kind_for_each_joint(n):
    names = gain_names(n)
    assert len(names) == 3 * n and len(set(names)) == 3 * n
    assert names[:n] == tuple(f"K_p{i}" for i in range(1, n + 1))
    assert names[2 * n :] == tuple(f"K_o{i}" for i in range(1, n + 1))


def test_the_paper_keeps_its_nine_gain_names_in_order():
    assert gain_names(3) == GAIN_NAMES == (
        "K_p1", "K_p2", "K_p3", "K_d1", "K_d2", "K_d3", "K_o1", "K_o2", "K_o3",
    )  # fmt: skip
    for spec in CONTROLLERS.values():
        assert spec.names(3) == spec.gain_names


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "2", None])
def test_a_joint_count_that_is_not_a_count_is_refused(bad):
    with pytest.raises(ValueError, match="n_joints must be an integer >= 1"):
        check_joint_count(bad)
    with pytest.raises(ValueError, match="n_joints"):
        gain_names(bad)


@pytest.mark.parametrize("kind", list(CONTROLLERS))
@pytest.mark.parametrize("n", [2, 3])
def test_every_law_has_the_shapes_of_its_joints(kind, n):
    law = controller(kind).law(n_joints=n)
    assert law.sparsity_in(0).shape == (n, 1) and law.sparsity_in(1).shape == (n, 1)
    assert law.sparsity_in(2).shape == (3 * n + OWN[kind], 1)
    assert law.sparsity_out(0).shape == (n, 1)
    assert len(controller(kind).names(n)) == 3 * n + OWN[kind]


@pytest.mark.parametrize("kind", ["t1", "it2", "pd"])
def test_a_law_of_two_joints_is_two_calls_of_one_joint(kind):
    """Each joint's torque is the one-joint law fed that joint's error, rate and gains."""
    rng = np.random.default_rng(7)
    two, one = controller(kind).law(n_joints=2), controller(kind).law(n_joints=1)
    for _ in range(5):
        e, de = rng.uniform(-0.05, 0.05, 2), rng.uniform(-0.5, 0.5, 2)
        k_p, k_d, k_o = rng.uniform(1, 40, 2), rng.uniform(0.1, 5, 2), rng.uniform(0.1, 2, 2)
        tau = np.asarray(two(e, de, np.concatenate([k_p, k_d, k_o]))).ravel()
        for i in range(2):
            alone = float(one(e[i], de[i], [k_p[i], k_d[i], k_o[i]]))
            assert tau[i] == pytest.approx(alone, rel=1e-12, abs=1e-15)


def test_the_fou_law_of_two_joints_shares_its_four_fou_variables():
    from fuzzy.fou import FOU_NAMES

    paper_fou = (0.2, 0.8, 0.2, 0.8)  # the paper's lower sets (tests/test_fou.py)
    spec = controller("it2_fou")
    assert spec.names(2) == gain_names(2) + FOU_NAMES
    vector = np.array([20.0, 30.0, 2.0, 3.0, 1.0, 0.5, *paper_fou])
    np.testing.assert_array_equal(spec.check_gains(vector, 2), vector)
    np.testing.assert_array_equal(spec.check_gains(vector), vector)  # joints from the length
    with pytest.raises(ValueError, match="expected 10 values"):
        spec.check_gains(vector[:-1], 2)
    law = spec.law(n_joints=2)
    it2 = controller("it2").law(n_joints=2)
    e, de = np.array([0.01, -0.02]), np.array([0.1, 0.3])
    # The paper's FOU is the IT2 controller's own sets: the same torques.
    np.testing.assert_allclose(law(e, de, vector), it2(e, de, vector[:6]), rtol=1e-12)


def test_gains_of_n_joints_are_checked_by_their_names():
    assert validate_gains([1.0] * 6, 2).shape == (6,)
    with pytest.raises(ValueError, match=r"expected 6 gains \(K_p1, K_p2, K_d1"):
        validate_gains([1.0] * 9, 2)
    with pytest.raises(ValueError, match="gain K_d2 = -1.0 is negative"):
        validate_gains([1.0, 1.0, 1.0, -1.0, 1.0, 1.0], 2)
    with pytest.raises(ValueError, match="expected 9 gains"):  # fits no count: the paper's
        controller("pd").check_gains([1.0] * 8)
    k_p, k_d, k_o = joint_gains(np.arange(6.0), 2)
    assert list(k_p) == [0, 1] and list(k_d) == [2, 3] and list(k_o) == [4, 5]


# The paper's laws as the code built them before laws took a joint count: three joints, nine
# gains, the one-joint function called per joint.
def _paper_joint_law(name, pd, n_shared, error_sign=-1, output_scale=1.0):
    e, de = ca.SX.sym("e", 3), ca.SX.sym("de", 3)
    gains = ca.SX.sym("gains", 9 + n_shared)
    k_p, k_d, k_o = gains[0:3], gains[3:6], gains[6:9]
    if output_scale != 1.0:
        k_o = output_scale * k_o
    shared = [gains[9:]] if n_shared else []
    joint = ca.Function(
        f"{pd.name()}_joint", pd.sx_in(), pd.call(pd.sx_in()), pd.name_in(), pd.name_out(),
        {"never_inline": True},
    )  # fmt: skip
    tau = ca.vertcat(
        *(joint(error_sign * e[i], error_sign * de[i], k_p[i], k_d[i], k_o[i], *shared)[0]
          for i in range(3))
    )  # fmt: skip
    return ca.Function(name, [e, de, gains], [tau], ["e", "de", "gains"], ["tau"])


def _paper_pd_law():
    e, de, gains = ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", 9)
    k_p, k_d, k_o = gains[0:3], gains[3:6], gains[6:9]
    tau = k_o * ca.fmin(ca.fmax(k_p * e + k_d * de, -1.0), 1.0)
    return named_law("linear_pd_law", e, de, gains, tau)


def _paper_law(kind):
    from fuzzy.fou import fou_pd_function

    spec = controller(kind)
    if kind == "pd":
        return _paper_pd_law()
    if kind == "it2_fou":
        return _paper_joint_law("it2_fou_pd_law", fou_pd_function(), 4)
    scale = 1.0 if spec.output_scale is None else spec.output_scale()
    name = "fuzzy_pd_law" if scale == 1.0 else "fuzzy_pd_law_scaled"
    return _paper_joint_law(name, spec.fuzzy().pd_function, 0, -1, scale)


@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_the_paper_robots_generated_c_is_unchanged(kind):
    spec = controller(kind)
    paper = _c_source(_paper_law(kind))
    assert _c_source(spec.law()) == paper
    assert _c_source(spec.law(n_joints=3)) == paper
    assert _c_source(spec.law(n_joints=2)) != paper


@pytest.mark.parametrize("kind", ["t1", "it2", "it2_fou", "pd"])
def test_the_paper_robots_rollout_c_is_unchanged(kind):
    """The whole compiled rollout of the default path, against one built on the old law."""
    from model import Robot3RRR
    from model.simulation import ClosedLoopSimulator
    from reports.config.scenarios import load_config
    from reports.control.simulators import make_simulator

    scenario = load_config()[0]["I"]
    ours = make_simulator(kind, scenario, compiled=False, duration=0.01)
    before = ClosedLoopSimulator(
        Robot3RRR(), _paper_law(kind), scenario.trajectory, settings=scenario.loop,
        compiled=False, duration=0.01,
    )  # fmt: skip
    assert _c_source(ours.function) == _c_source(before.function)


def test_law_symbols_follow_the_joints():
    e, de, gains = law_symbols(2)
    assert (e.numel(), de.numel(), gains.numel()) == (2, 2, 6)


# --- search boxes ---------------------------------------------------------------------------


def test_the_paper_robots_search_box_is_table_2_for_every_controller():
    from reports.config.scenarios import load_config

    _, tuning = load_config()
    paper = robot_setup(PAPER_ROBOT)
    for kind in CONTROLLERS:
        assert paper.search_bounds(kind, tuning) == search_bounds(kind, tuning)
        box = load_robot(PAPER_ROBOT).gain_box
        assert search_bounds(kind, tuning, box, 3) == search_bounds(kind, tuning)


def test_a_robots_search_box_is_its_gain_table_per_kind_and_joint():
    from reports.config.scenarios import load_config

    _, tuning = load_config()
    rpr = robot_setup("3rpr")
    box = rpr.description.gain_box
    bounds = rpr.search_bounds("it2_fou", tuning)
    assert bounds[:3] == [box.p] * 3 and bounds[3:6] == [box.d] * 3 and bounds[6:9] == [box.o] * 3
    assert bounds[9:] == list(controller("it2_fou").extra_bounds)
    assert len(robot_setup("five_bar").search_bounds("pd", tuning)) == 6


def test_the_realizable_bounds_follow_the_robots_drive():
    from reports.config.costs import REALIZABLE_COST
    from reports.config.scenarios import load_config

    _, tuning = load_config()
    file = tuning.cost_parameters(REALIZABLE_COST)
    rpr = robot_setup("3rpr").cost_parameters(REALIZABLE_COST, file)
    assert rpr["rms_torque_limit"] == 379.0
    assert rpr["ripple_limit"] == pytest.approx(379.0 * file["ripple_limit"] / 1.30)
    assert rpr["saturation_limit"] == file["saturation_limit"]
    assert robot_setup("five_bar").cost_parameters(REALIZABLE_COST, file) == file
    assert robot_setup(PAPER_ROBOT).cost_parameters(REALIZABLE_COST, file) == file


def test_an_unknown_robot_is_refused_listing_the_known_ones():
    with pytest.raises(ValueError, match="unknown robot 'six_bar': the robots are 3rpr, "):
        robot_setup("six_bar")


def test_a_platforms_trajectory_carries_its_orientation():
    from reports.config.scenarios import load_config

    scenario = robot_setup("3rpr").scenario(load_config()[0]["I"])
    p, v, a = scenario.trajectory.sample(np.array([0.0, 0.7, 1.3]))
    assert p.shape == v.shape == a.shape == (3, 3)
    assert np.all(p[:, 2] == load_robot("3rpr").trajectory.phi) and np.all(v[:, 2] == 0.0)
    assert scenario.trajectory.start == (0.135, 0.30, 0.0)


# --- --robot on the stages ------------------------------------------------------------------


@pytest.mark.parametrize("stage", ["simulate", "tune", "export", "export-fis"])
def test_an_unknown_robot_exits_2_naming_the_known_ones(stage, capsys, tmp_path):
    argv = {
        "simulate": ["simulate", "--controller", "pd", "--case", "I", "--gains", "1,1,1,1,1,1"],
        "tune": ["tune", "--controller", "pd", "--out", str(tmp_path / "t.json")],
        "export": ["export", "--build", str(tmp_path)],
        "export-fis": ["export-fis", "--controller", "t1", "--out", str(tmp_path / "x.fis")],
    }[stage]
    with pytest.raises(SystemExit) as exit:
        main([*argv, "--robot", "six_bar"])
    err = capsys.readouterr().err
    assert exit.value.code == 2 and "six_bar" in err
    for name in list_robots():
        assert name in err


def test_simulate_five_bar_prints_and_writes_its_two_joints(tmp_path, capsys):
    out = tmp_path / "sim.npz"
    argv = ["simulate", "--robot", "five_bar", "--controller", "pd", "--case", "I",
            "--gains", "30,30,2,2,1,1", "--duration", "0.2", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("PD controller on five_bar, Case I, ideal plant: 0.200 s")
    assert "rmse_theta_2" in printed and "rmse_theta_3" not in printed
    series = np.load(out)
    assert series["tau"].shape == (400, 2) and series["p"].shape == (400, 2)
    record = json.loads(out.with_suffix(".json").read_text())
    assert record["gain_names"] == list(gain_names(2)) and "five_bar" in record["gains_source"]


def test_simulate_refuses_gains_and_conditions_a_robot_does_not_take(tmp_path, capsys):
    base = ["simulate", "--robot", "five_bar", "--controller", "pd", "--case", "I",
            "--duration", "0.05"]  # fmt: skip
    with pytest.raises(SystemExit) as exit:
        main([*base, "--gains", ",".join(["1"] * 9)])
    assert exit.value.code == 2 and "expected 6 gains" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit:
        main([*base, "--gains", "1,1,1,1,1,1", "--condition", "mismatch"])
    err = capsys.readouterr().err
    assert exit.value.code == 2 and "'mismatch'" in err and "'five_bar'" in err
    rpr = ["simulate", "--robot", "3rpr", "--controller", "pd", "--gains", ",".join(["1"] * 9)]
    with pytest.raises(SystemExit) as exit:
        main([*rpr, "--case", "II"])
    assert exit.value.code == 2 and "disturbance is a torque" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit:
        main([*rpr, "--case", "I", "--condition", "actuators"])  # friction: a plant change
    assert exit.value.code == 2 and "perturbs the plant" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit:
        main([*rpr, "--case", "I", "--condition", "sensors"])
    assert exit.value.code == 2 and "angle noise" in capsys.readouterr().err


def test_a_prismatic_robot_refuses_a_torque_limit_and_a_revolute_one_takes_it():
    from model.conditions import Drive, PlantCondition, Sensors

    limited = PlantCondition(name="limited", drive=Drive(torque_limit=1.3))
    with pytest.raises(ValueError, match="'limited' limits the torque to 1.3 N m, not a force"):
        robot_setup("3rpr").check_condition("limited", limited)
    counted = PlantCondition(name="counted", sensors=Sensors(encoder_counts=49152))
    robot_setup("3rpr").check_condition("counted", counted)  # its linear scale counts
    for condition in (limited, counted):
        robot_setup("five_bar").check_condition(condition.name, condition)


def test_tune_five_bar_with_cmaes_writes_a_record_of_six_gains(tmp_path, capsys):
    pytest.importorskip("cma")
    out = robot_build(tmp_path, "five_bar") / "tune_t1.json"
    argv = ["tune", "--robot", "five_bar", "--controller", "t1", "--optimizer", "cmaes",
            "--budget", "20", "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    assert capsys.readouterr().out.startswith("tuned T1 on five_bar with cmaes (ideal plant)")
    record = TuneRecord.read(out, "t1")
    assert record.gain_names == gain_names(2) and record.nfev == 20
    box = load_robot("five_bar").gain_box
    low, high = np.array(robot_setup("five_bar").search_bounds("t1", record.made.scenarios()[1])).T
    assert np.all(low <= record.gains) and np.all(record.gains <= high)
    assert record.bounds == (min(box.p[0], box.o[0]), max(box.p[1], box.d[1]))
    assert "robot five_bar" in record.message
    # the tuned gains simulate on the robot, and the paper's robot refuses them
    assert main(["simulate", "--robot", "five_bar", "--controller", "t1", "--case", "I",
                 "--gains-from", str(out), "--duration", "0.05"]) == 0  # fmt: skip
    with pytest.raises(SystemExit) as exit:
        main(["simulate", "--controller", "t1", "--case", "I", "--gains-from", str(out)])
    assert exit.value.code == 2
    # export and export-fis bake them into the robot's two joint controllers
    capsys.readouterr()
    status = main(["export", "--robot", "five_bar", "--build", str(tmp_path)])
    assert "t1: 2 joint controllers, tuned (tune_t1.json)" in capsys.readouterr().out
    manifest = json.loads((out.parent / "export" / "manifest.json").read_text())
    assert manifest["closed_loop"]["generated"] and manifest["closed_loop"]["controllers"] == ["t1"]
    check = json.loads((out.parent / "export" / "closed_loop_check.json").read_text())
    if check["compiled"]:
        assert sorted(check["runs"]["t1"]) == ["I", "II"]
        assert status == (0 if check["within_tolerance"] else 1)
    joint2 = manifest["controllers"]["t1"]["joints"]["t1_joint2"]["gains"]
    assert [joint2["k_p"], joint2["k_d"], joint2["k_o"]] == list(record.gains[1::2])
    fis = tmp_path / "fis" / "t1.fis"
    argv = ["export-fis", "--robot", "five_bar", "--controller", "t1", "--out", str(fis),
            "--build", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    assert sorted(p.name for p in fis.parent.iterdir()) == ["t1_joint1.fis", "t1_joint2.fis"]


def test_export_3rpr_writes_its_joints_dynamics_and_manifest(tmp_path, capsys):
    assert main(["export", "--robot", "3rpr", "--build", str(tmp_path)]) == 0
    out = robot_build(tmp_path, "3rpr") / "export"
    assert "C closed loop" in capsys.readouterr().out
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["robot"]["actuated_type"] == "P" and manifest["robot"]["effort_unit"] == "N"
    assert manifest["closed_loop"]["generated"] is False
    assert "3rpr" in manifest["closed_loop"]["reason"]
    for kind in ("t1", "it2", "it2_fou"):
        entry = manifest["controllers"][kind]
        assert entry["tuned"] is False and len(entry["joints"]) == 3
        for j in (1, 2, 3):
            assert (out / f"{kind}_joint{j}.c").read_text().strip()
            assert (out / f"{kind}_joint{j}.h").is_file()
        assert not (out / f"{kind}_joint4.c").exists()
    for name in ("forward_dynamics", "inverse_dynamics", "inverse_kinematics", "jacobians",
                 "state_derivative"):  # fmt: skip
        assert (out / f"robot_{name}.c").read_text().strip()
        assert manifest["robot_functions"][f"robot_{name}"]["inputs"]
    assert not (out / "closed_loop.c").exists()  # no tuned controller: no gains to bake in
    assert "no tuned controller" in manifest["closed_loop"]["reason"]
    assert not (tmp_path / "export").exists()  # the paper's export is untouched


def test_a_platforms_c_closed_loop_is_the_python_loop(tmp_path, capsys):
    """3rrr_platform (3 R joints, a platform) with T1 at its box's corner: C against Python."""
    from model.codegen import find_compiler

    if find_compiler() is None:
        pytest.skip("no C compiler")
    folder = robot_build(tmp_path, "3rrr_platform")
    box = load_robot("3rrr_platform").gain_box
    gains = [box.p[1]] * 3 + [box.d[1]] * 3 + [box.o[1]] * 3
    TuneRecord.given("t1", gains).write(folder / "tune_t1.json")
    assert main(["export", "--robot", "3rrr_platform", "--build", str(tmp_path)]) == 0
    out = folder / "export"
    assert "C loop t1 Case II" in capsys.readouterr().out
    check = json.loads((out / "closed_loop_check.json").read_text())
    for case in ("I", "II"):
        run = check["runs"]["t1"][case]
        assert run["n_steps"] == 6000 and run["python_feasible"]
        assert run["max_position_error"] <= 1e-9 and run["max_torque_error"] <= 1e-6
    header = (out / "trajectory_caseI.txt").read_text().splitlines()[3].split()
    assert len(header) == 3 + 3 and header[0] == "6000"  # n_steps, period, substeps, x, y, phi
    source = (out / "closed_loop.c").read_text()
    assert "#define N_ACT 3" in source and "#define N_EE 3" in source
    assert "static const int REVOLUTE[N_ACT] = {1, 1, 1};" in source


# --- the robots stage's tunings -------------------------------------------------------------


def test_the_robots_stage_tunes_each_controller_on_each_other_robot(tmp_path, capsys):
    pytest.importorskip("cma")
    from reports.page.sections import robots_html

    out = tmp_path / "robots.json"
    argv = ["robots", "--out", str(out), "--states", "2", "--grid", "5", "--robot", "five_bar",
            "--robot", "3rpr", "--robot", PAPER_ROBOT, "--tuning-budget", "12"]  # fmt: skip
    assert main(argv) == 0
    assert "6 tunings" in capsys.readouterr().out
    record = json.loads(out.read_text())
    rows = record["tuning"]["rows"]
    assert [(r["robot"], r["controller"]) for r in rows] == [
        (robot, kind) for robot in ("five_bar", "3rpr") for kind in ("t1", "it2", "pd")
    ]
    table = record["tables"]["robots_tuning"]
    assert [(r["robot"], r["controller"]) for r in table["rows"]] == [
        (robot, label) for robot in ("five_bar", "3rpr") for label in ("T1", "IT2", "PD")
    ]
    for row, tuned in zip(table["rows"], rows, strict=True):
        assert row["rmse_cartesian"] == tuned["metrics"]["rmse_cartesian"] > 0.0
        assert row["realizable"] in ("yes", "no") and row["drive_bounds"] == "its drive"
        assert tuned["nfev"] == 12 and len(tuned["gains"]) == len(tuned["gain_names"])
    assert {r["bounds"]["rms_torque_limit"] for r in rows if r["robot"] == "3rpr"} == {379.0}
    assert "id='table-robots_tuning'" in robots_html(tmp_path)
    again = tmp_path / "again.json"
    assert main([*argv[:2], str(again), *argv[3:]]) == 0  # the same numbers twice
    assert [r["gains"] for r in json.loads(again.read_text())["tuning"]["rows"]] == [
        r["gains"] for r in rows
    ]
