"""Our reduced forward dynamics against Pinocchio's constrained dynamics, and the report stage.

Pinocchio is the independent path here: it builds the robot from the parameters alone (its own
kinematics, CRBA and constrained solver) and never sees our Lagrangian or the reduction.
Tolerance of agreement: 1e-9 relative. Both sides solve small, well-conditioned systems in
double precision (about 1e-14 observed); a modelling difference, as the wrong-mass test shows,
moves the acceleration by percent.
"""

import json
import sys

import numpy as np
import pytest

from model import Robot3RRR, RobotParameters
from reports.cli import main
from reports.verify.crosscheck import crosscheck_summary, crosscheck_table
from reports.verify.pinocchio_check import (
    AGREEMENT_TOLERANCE,
    MAX_SPEED,
    MAX_TORQUE,
    MIN_SIN_MARGIN,
    ROBOTS,
    crosscheck,
    sample_states,
)

N_STATES = 100
SEED = 11


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    return Robot3RRR(ROBOTS[request.param])


def test_our_forward_dynamics_agrees_with_pinocchio(robot):
    pytest.importorskip("pinocchio")
    result = crosscheck(robot, n_states=N_STATES, seed=SEED)
    assert result.n_states == N_STATES
    assert result.worst_relative_error < AGREEMENT_TOLERANCE
    assert result.worst_absolute_error < AGREEMENT_TOLERANCE * result.acceleration_range[1]
    assert result.worst_mass_matrix_error < AGREEMENT_TOLERANCE
    # Pinocchio's own solution keeps the three tips together (the loops stay closed) ...
    assert result.worst_closure_residual < AGREEMENT_TOLERANCE * result.acceleration_range[1]
    # ... and the torques moved the robot: the errors are relative to real accelerations.
    assert result.acceleration_range[0] > 1e-2


def test_the_payload_robot_differs_from_the_default():
    # Guards the second robot's purpose: a payload, unequal masses, another branch.
    default, payload = ROBOTS["default"], ROBOTS["payload"]
    assert payload.end_effector_mass > 0.0 and default.end_effector_mass == 0.0
    assert payload.active_link_mass != payload.passive_link_mass
    assert payload.active_joint_friction > 0.0 and payload.branch != default.branch


@pytest.mark.parametrize("field", ["passive_link_mass", "active_link_inertia"])
def test_a_wrong_parameter_in_the_pinocchio_model_is_detected(robot, field):
    pytest.importorskip("pinocchio")
    wrong = robot.params.replace(**{field: 2.0 * getattr(robot.params, field)})
    result = crosscheck(robot, n_states=20, seed=SEED, pinocchio_params=wrong)
    assert result.worst_relative_error > 1e-3
    assert result.worst_mass_matrix_error > 1e-3


def test_wrong_friction_in_the_pinocchio_model_is_detected():
    pytest.importorskip("pinocchio")
    robot = Robot3RRR(ROBOTS["default"])
    wrong = robot.params.replace(active_joint_friction=0.5)
    result = crosscheck(robot, n_states=20, seed=SEED, pinocchio_params=wrong)
    assert result.worst_relative_error > 1e-3
    assert result.worst_mass_matrix_error < AGREEMENT_TOLERANCE  # friction is not inertia


def test_coulomb_friction_is_checked_when_the_model_has_it():
    pytest.importorskip("pinocchio")
    if not hasattr(RobotParameters(), "active_joint_coulomb_friction"):
        pytest.skip("this model has no Coulomb friction")
    params = ROBOTS["payload"].replace(
        active_joint_coulomb_friction=0.05, coulomb_velocity_scale=0.5
    )
    robot = Robot3RRR(params)
    assert crosscheck(robot, n_states=20, seed=SEED).worst_relative_error < AGREEMENT_TOLERANCE
    without = params.replace(active_joint_coulomb_friction=0.0)
    result = crosscheck(robot, n_states=20, seed=SEED, pinocchio_params=without)
    assert result.worst_relative_error > 1e-3


def test_a_wrong_geometry_is_refused_with_the_state_named():
    pytest.importorskip("pinocchio")
    robot = Robot3RRR(ROBOTS["default"])
    wrong = robot.params.replace(passive_link_length=0.25)
    with pytest.raises(ValueError, match=r"state 0 .*geometries differ"):
        crosscheck(robot, n_states=3, seed=SEED, pinocchio_params=wrong)


def test_states_are_seeded_bounded_and_well_conditioned():
    robot = Robot3RRR(ROBOTS["default"])
    p, v, tau = sample_states(robot, 50, SEED)
    again = sample_states(robot, 50, SEED)
    for first, second in zip((p, v, tau), again, strict=True):
        assert np.array_equal(first, second)
    assert not np.array_equal(p, sample_states(robot, 50, SEED + 1)[0])
    assert p.shape == (50, 2) and v.shape == (50, 2) and tau.shape == (50, 3)
    assert np.all(np.linalg.norm(v, axis=1) <= MAX_SPEED)
    assert np.all(np.abs(tau) <= MAX_TORQUE)
    margins = [float(robot.singularity_margin(point)[0]) for point in p]
    assert min(margins) >= MIN_SIN_MARGIN
    # The positions spread over the workspace, beyond the paper's 0.07 m square.
    assert np.ptp(p[:, 0]) > 0.1 and np.ptp(p[:, 1]) > 0.1


@pytest.mark.parametrize(("n_states", "seed"), [(0, 1), (2.5, 1), (True, 1), (3, -1)])
def test_bad_sampling_arguments_are_refused(n_states, seed):
    with pytest.raises(ValueError, match="n_states|seed"):
        sample_states(Robot3RRR(), n_states, seed)


def test_stage_writes_the_record(tmp_path, capsys):
    pin = pytest.importorskip("pinocchio")
    out = tmp_path / "cross.json"
    assert main(["crosscheck", "--out", str(out), "--states", "5", "--seed", "3"]) == 0
    record = json.loads(out.read_text())
    assert record["ran"] is True and record["agrees"] is True
    assert record["pinocchio_version"] == pin.__version__
    assert record["n_states"] == 5 and record["seed"] == 3
    assert record["worst_relative_error"] < AGREEMENT_TOLERANCE
    assert [r["name"] for r in record["robots"]] == list(ROBOTS)
    payload = record["robots"][1]["parameters"]
    assert payload["end_effector_mass"] == ROBOTS["payload"].end_effector_mass
    assert RobotParameters(**{**payload, "base_joints": tuple(map(tuple, payload["base_joints"])),
                              "branch": tuple(payload["branch"])}) == ROBOTS["payload"]  # fmt: skip
    assert pin.__version__ in capsys.readouterr().out
    table = crosscheck_table(record)
    assert [row["robot"] for row in table["rows"]] == list(ROBOTS)
    assert all(row["worst_relative_error"] < AGREEMENT_TOLERANCE for row in table["rows"])
    assert pin.__version__ in crosscheck_summary(record)


def test_stage_says_not_run_without_pinocchio(tmp_path, monkeypatch, capsys):
    # None in sys.modules makes ``import pinocchio`` raise ImportError, as when not installed.
    monkeypatch.setitem(sys.modules, "pinocchio", None)
    out = tmp_path / "cross.json"
    assert main(["crosscheck", "--out", str(out), "--states", "5"]) == 0
    record = json.loads(out.read_text())
    assert record["ran"] is False
    assert "pinocchio" in record["reason"]
    for measured in ("worst_relative_error", "agrees", "robots", "pinocchio_version"):
        assert measured not in record  # nothing faked
    assert "not run" in capsys.readouterr().out.lower()
    assert crosscheck_table(record)["rows"] == []
    assert crosscheck_summary(record).startswith("The check against Pinocchio was not run")


def test_summary_of_a_disagreement_says_so():
    # A record read back from JSON, whose NaN error was written as null.
    read_back = {"ran": True, "agrees": False, "worst_relative_error": None, "n_states": 4,
                 "robots": [{}], "pinocchio_version": "x", "agreement_tolerance": 1e-9}  # fmt: skip
    sentence = crosscheck_summary(read_back)
    assert "does NOT agree" in sentence and "NaN" in sentence


@pytest.mark.parametrize("argv", [["--states", "0"], ["--seed", "-3"], ["--states", "x"]])
def test_stage_refuses_bad_arguments(tmp_path, argv):
    with pytest.raises(SystemExit) as exit_info:
        main(["crosscheck", "--out", str(tmp_path / "c.json"), *argv])
    assert exit_info.value.code == 2
    assert not (tmp_path / "c.json").exists()
