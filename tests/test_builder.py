"""The generic builder (model.builder): a robot's Functions from its description.

The paper's 3-RRR through the builder must be Robot3RRR bit for bit (Robot3RRR is the builder
of the description its parameters make; tests/test_robot_builder.py compares the graphs), with
every term switched on too; property tests on the paper's
robot and the five-bar (and on variants planted in their descriptions: an elbow-driven
five-bar, a fourth leg) check the kinematics, the Lagrangian's structure and the two forms of
the dynamics against each other.
"""

from __future__ import annotations

import copy
import pickle
import tomllib

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from model import Robot3RRR, rk4_step
from model.builder import RobotModel
from model.description import (
    ROBOTS_FOLDER,
    description_from_mapping,
    load_robot,
    to_robot_parameters,
)

#: Largest relative difference allowed between the builder's paper robot and Robot3RRR: none,
#: they are one graph.
EXACT = 0.0
SETTINGS = settings(max_examples=25, deadline=None)


def _raw(name: str) -> dict:
    return tomllib.loads((ROBOTS_FOLDER / f"{name}.toml").read_text(encoding="utf-8"))


def _planted(name: str, change) -> RobotModel:
    data = _raw(name)
    change(data)
    return RobotModel(description_from_mapping(data, f"planted {name}.toml"))


def _loaded(data: dict) -> None:
    # Every optional term on, unequal links, another branch (model.robot's LOADED robot, and
    # Coulomb friction).
    data["payload"]["mass"] = 0.3
    data["drive"]["R"].update(viscous=0.05, coulomb=0.02)
    for leg in data["leg"]:
        leg["link"][1]["length"] = 0.27
    data["robot"]["working_mode"] = [1, -1, 1]


def _frictionless(data: dict) -> None:
    data["drive"]["R"].update(viscous=0.0, coulomb=0.0)


def _elbow_driven(data: dict) -> None:
    # The five-bar's right leg driven at its elbow instead of its base.
    data["leg"][1]["joint"][0]["actuated"] = False
    data["leg"][1]["joint"][1]["actuated"] = True


def _fourth_leg(data: dict) -> None:
    leg = copy.deepcopy(data["leg"][0])
    leg["base"] = [0.135, -0.05]
    data["leg"].append(leg)
    data["robot"]["working_mode"] = [1, 1, 1, -1]


PAPER = RobotModel(load_robot("paper_3rrr"))
FIVE_BAR = RobotModel(load_robot("five_bar"))
LOADED = _planted("paper_3rrr", _loaded)
ELBOW = _planted("five_bar", _elbow_driven)
FOUR_LEGS = _planted("paper_3rrr", _fourth_leg)
REFERENCE = {
    "paper": (PAPER, Robot3RRR()),
    "loaded": (LOADED, Robot3RRR(to_robot_parameters(LOADED.description))),
}
ROBOTS = {"paper": PAPER, "five_bar": FIVE_BAR, "elbow": ELBOW, "four_legs": FOUR_LEGS}
BOTH = pytest.mark.parametrize("robot", [PAPER, FIVE_BAR], ids=["paper", "five_bar"])
ALL = pytest.mark.parametrize("robot", list(ROBOTS.values()), ids=list(ROBOTS))


def vector(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def poses(robot: RobotModel) -> st.SearchStrategy[np.ndarray]:
    """Points of the robot's workspace box, m."""
    box = robot.description.workspace
    return st.tuples(st.floats(*box.x), st.floats(*box.y)).map(np.array)


def pose_in(robot: RobotModel, data: st.DataObject) -> np.ndarray:
    return data.draw(poses(robot), label="p")


velocities = st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)).map(np.array)
accelerations = st.tuples(st.floats(-15.0, 15.0), st.floats(-15.0, 15.0)).map(np.array)


def actuated_coordinates(robot: RobotModel, theta_a, theta_b) -> np.ndarray:
    theta_a, theta_b = vector(theta_a), vector(theta_b)
    return np.array([theta_a[i] if j == 0 else theta_b[i] - theta_a[i] for i, j in robot.actuated])


def margin(robot: RobotModel, p: np.ndarray, branch=None) -> float:
    theta_a, theta_b = (vector(x) for x in robot.inverse_kinematics_on(branch or robot.branch)(p))
    return float(np.min(np.abs(np.sin(theta_b - theta_a))))


def well_conditioned(robot: RobotModel, p: np.ndarray) -> bool:
    sin_margin, cond_ja = (float(x) for x in robot.singularity_margin(p))
    return sin_margin > 0.1 and cond_ja < 50.0


# ---------------------------------------------------------------------------- the paper's robot
def _differences(model: RobotModel, reference: Robot3RRR, seed: int) -> dict[str, float]:
    """Largest relative difference of each Function over 100 seeded states in the box."""
    rng = np.random.default_rng(seed)
    box = model.description.workspace
    worst: dict[str, float] = {}
    for _ in range(100):
        p = np.array([rng.uniform(*box.x), rng.uniform(*box.y)])
        v, a = rng.uniform(-0.5, 0.5, 2), rng.uniform(-15.0, 15.0, 2)
        tau, preload = rng.uniform(-3.0, 3.0, 3), rng.uniform(-1.0, 1.0)
        theta_a, theta_b = reference.inverse_kinematics(p)
        q = np.concatenate([vector(theta_a), vector(theta_b)])
        qdot = np.concatenate([vector(x) for x in reference.joint_velocities(p, v)])
        calls = {
            "forward_dynamics": (p, v, tau),
            "mass_matrix": (p,),
            "inverse_kinematics": (p,),
            "jacobians": (p,),
            "inverse_dynamics": (p, v, a, preload),
            "coriolis_matrix": (p, v),
            "kinetic_energy": (p, v),
            "singularity_margin": (p,),
            "forward_kinematics": (vector(theta_a),),
            "state_derivative": (np.concatenate([p, v]), tau),
            "joint_velocities": (p, v),
            "joint_accelerations": (p, v, a),
            "constrained_dynamics": (q, qdot, tau),
            "loop_closure": (q,),
        }
        for name, arguments in calls.items():
            ours = getattr(model, name)(*arguments)
            theirs = getattr(reference, name)(*arguments)
            ours, theirs = (x if isinstance(x, tuple) else (x,) for x in (ours, theirs))
            for mine, expected in zip(ours, theirs, strict=True):
                scale = max(np.max(np.abs(vector(expected))), 1e-300)
                difference = np.max(np.abs(vector(mine) - vector(expected))) / scale
                worst[name] = max(worst.get(name, 0.0), float(difference))
    return worst


@pytest.mark.parametrize("name", list(REFERENCE))
def test_the_paper_robot_through_the_builder_is_robot_3rrr(name):
    model, reference = REFERENCE[name]
    worst = _differences(model, reference, seed=20240601)
    assert len(worst) == 14
    assert max(worst.values()) <= EXACT, worst


def test_the_functions_have_robot_3rrr_names_inputs_and_outputs():
    reference = Robot3RRR()
    names = [
        "forward_kinematics", "inverse_kinematics", "jacobians", "joint_velocities",
        "joint_accelerations", "singularity_margin", "mass_matrix", "coriolis_matrix",
        "kinetic_energy", "forward_dynamics", "state_derivative", "inverse_dynamics",
        "constrained_dynamics", "loop_closure",
    ]  # fmt: skip
    for name in names:
        ours, theirs = getattr(PAPER, name), getattr(reference, name)
        assert ours.name() == theirs.name()
        assert ours.name_in() == theirs.name_in() and ours.name_out() == theirs.name_out()
        for i in range(theirs.n_in()):
            assert ours.size_in(i) == theirs.size_in(i), (name, i)
        for i in range(theirs.n_out()):
            assert ours.size_out(i) == theirs.size_out(i), (name, i)
    assert PAPER.branches == reference.branches
    assert [PAPER.inverse_kinematics_on(b).name() for b in PAPER.branches] == [
        reference.inverse_kinematics_on(b).name() for b in reference.branches
    ]


def test_the_five_bar_has_two_actuators_and_no_preload():
    assert FIVE_BAR.actuated == ((0, 0), (1, 0))
    assert FIVE_BAR.forward_dynamics.size_in(2) == (2, 1)
    assert FIVE_BAR.inverse_dynamics.size_in(3) == (0, 1)
    assert FIVE_BAR.constrained_dynamics.size_out(1) == (2, 1)
    assert len(FIVE_BAR.branches) == 4 and len(FOUR_LEGS.branches) == 16


# ---------------------------------------------------------------------------- kinematics
@ALL
@SETTINGS
@given(data=st.data())
def test_forward_of_inverse_is_identity_on_every_reaching_branch(robot, data):
    p = pose_in(robot, data)
    checked = 0
    for branch in robot.branches:
        if not margin(robot, p, branch) > 0.05:  # out of reach (NaN) or near a singularity
            continue
        theta_a, theta_b = robot.inverse_kinematics_on(branch)(p)
        s = actuated_coordinates(robot, theta_a, theta_b)
        np.testing.assert_allclose(vector(robot.forward_kinematics_on(branch)(s)), p, atol=1e-11)
        closure = vector(robot.loop_closure(ca.vertcat(theta_a, theta_b)))
        assert np.max(np.abs(closure)) < 1e-12
        checked += 1
    assume(checked > 0)


@ALL
@SETTINGS
@given(data=st.data())
def test_jacobians_equal_finite_differences_of_the_inverse_kinematics(robot, data):
    p = pose_in(robot, data)
    assume(margin(robot, p) > 0.1)
    jacobian_a, jacobian_b = (np.asarray(m) for m in robot.jacobians(p))
    step = 1e-7  # truncation O(step^2) and round-off ~1e-16 / step both below the tolerance
    numeric_a = np.zeros((len(robot.actuated), 2))
    numeric_b = np.zeros((robot.leg_count, 2))
    for column in range(2):
        offset = np.zeros(2)
        offset[column] = step
        plus, minus = (robot.inverse_kinematics(p + sign * offset) for sign in (1.0, -1.0))
        numeric_a[:, column] = (
            actuated_coordinates(robot, *plus) - actuated_coordinates(robot, *minus)
        ) / (2 * step)
        numeric_b[:, column] = (vector(plus[1]) - vector(minus[1])) / (2 * step)
    np.testing.assert_allclose(jacobian_a, numeric_a, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(jacobian_b, numeric_b, rtol=1e-6, atol=1e-6)


def test_singularity_margin_is_nan_out_of_reach():
    far = np.array([5.0, 5.0])
    for robot in ROBOTS.values():
        assert np.isnan(float(robot.singularity_margin(far)[0]))


# ---------------------------------------------------------------------------- dynamics
@ALL
@SETTINGS
@given(data=st.data())
def test_mass_matrix_is_symmetric_positive_definite(robot, data):
    p = pose_in(robot, data)
    assume(well_conditioned(robot, p))
    mass = np.asarray(robot.mass_matrix(p))
    np.testing.assert_allclose(mass, mass.T, rtol=1e-12, atol=1e-15)
    assert np.min(np.linalg.eigvalsh(0.5 * (mass + mass.T))) > 0.0


@ALL
@SETTINGS
@given(data=st.data(), v=velocities)
def test_kkt_form_equals_the_reduced_form(robot, data, v):
    # Form (a) in joint space and form (b) in task space are two derivations of one motion.
    p = pose_in(robot, data)
    assume(well_conditioned(robot, p))
    tau = data.draw(
        st.lists(st.floats(-1.0, 1.0), min_size=len(robot.actuated), max_size=len(robot.actuated))
    )
    a = vector(robot.forward_dynamics(p, v, tau))
    theta_a, theta_b = robot.inverse_kinematics(p)
    q = np.concatenate([vector(theta_a), vector(theta_b)])
    qdot = np.concatenate([vector(x) for x in robot.joint_velocities(p, v)])
    qddot = np.concatenate([vector(x) for x in robot.joint_accelerations(p, v, a)])
    qddot_kkt, _ = robot.constrained_dynamics(q, qdot, tau)
    np.testing.assert_allclose(vector(qddot_kkt), qddot, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("robot", [PAPER, FIVE_BAR, LOADED, ELBOW], ids=str)
@SETTINGS
@given(data=st.data(), v=velocities, a=accelerations, preload=st.floats(-2.0, 2.0))
def test_inverse_then_forward_dynamics_returns_the_acceleration(robot, data, v, a, preload):
    # The five-bar and the elbow-driven one are not redundant: their torques are the one
    # solution (Coulomb friction included); the paper's robot takes a preload.
    p = pose_in(robot, data)
    assume(well_conditioned(robot, p))
    tau = robot.inverse_dynamics(p, v, a, preload if robot.description.is_redundant else [])
    np.testing.assert_allclose(vector(robot.forward_dynamics(p, v, tau)), a, rtol=1e-8, atol=1e-8)


def test_preload_changes_no_acceleration():
    p, v, a = np.array([0.14, 0.29]), np.array([0.2, -0.1]), np.array([3.0, -1.0])
    plain = vector(PAPER.inverse_dynamics(p, v, a, 0.0))
    loaded = vector(PAPER.inverse_dynamics(p, v, a, 1.5))
    assert np.linalg.norm(loaded - plain) == pytest.approx(1.5, rel=1e-12)
    np.testing.assert_allclose(vector(PAPER.forward_dynamics(p, v, loaded)), a, rtol=1e-9)


#: Largest relative energy drift allowed over the rollout: RK4 at 0.1 ms has a local error
#: ~1e-16 (measured drift ~1e-14 on both robots); a wrong Coriolis term drifts at first order.
ENERGY_DRIFT = 1e-10


@pytest.mark.parametrize(
    "robot", [PAPER, _planted("five_bar", _frictionless)], ids=["paper", "five_bar"]
)
@settings(max_examples=5, deadline=None)
@given(data=st.data(), v=velocities)
def test_energy_is_conserved_without_torque_and_friction(robot, data, v):
    p = pose_in(robot, data)
    assume(np.linalg.norm(v) > 0.1 and well_conditioned(robot, p))
    steps, duration = 1000, 0.1
    trajectory = rk4_step(robot.state_derivative).mapaccum(steps)
    x0 = np.concatenate([p, v])
    states = np.asarray(trajectory(x0, np.zeros((len(robot.actuated), steps)), duration / steps))
    energy = vector(robot.kinetic_energy.map(steps)(states[0:2], states[2:4]))
    energy = np.concatenate([[float(robot.kinetic_energy(p, v))], energy])
    assume(np.all(np.isfinite(energy)))  # the motion may run into a singularity
    assert np.max(np.abs(energy / energy[0] - 1.0)) < ENERGY_DRIFT
    assert np.linalg.norm(states[0:2, -1] - p) > 0.005  # it moved: the check is not vacuous


# ---------------------------------------------------------------------------- refusals
@pytest.mark.parametrize("name", ["3rpr", "3rrr_platform"])
def test_a_platform_is_refused_towards_the_platform_model(name):
    with pytest.raises(
        NotImplementedError,
        match="RobotModel models a point end effector; "
        "build a platform with model.builder_platform.PlatformRobotModel",
    ):
        RobotModel(load_robot(name))


def test_a_point_on_a_prismatic_leg_is_not_implemented():
    # A five-bar whose right leg is an RPR (a cylinder and a rod reaching the point).
    def change(data: dict) -> None:
        leg = data["leg"][1]
        leg["joint"][0]["actuated"], leg["joint"][1] = False, {"type": "P", "actuated": True}
        leg["link"][0]["length"] = 0.2
        leg["link"][1] = {
            "length": 0.2,
            "stroke": [0.05, 0.2],
            "mass": 0.2,
            "com": 0.1,
            "inertia": 6.667e-4,
        }
        data["robot"]["working_mode"] = [1, 1]
        data["drive"]["P"] = {
            "force_limit": 100.0,
            "viscous": 1.0,
            "coulomb": 1.0,
            "coulomb_velocity": 1e-3,
            "scale_resolution": 1e-6,
        }
        data.pop("gains")  # one box per gain kind cannot hold both R and P units

    with pytest.raises(NotImplementedError, match=r"leg\[2\] is RPR: RobotModel models a point"):
        _planted("five_bar", change)


def test_an_actuated_joint_at_the_point_is_not_implemented():
    def change(data: dict) -> None:
        data["leg"][0]["joint"][2]["actuated"] = True

    with pytest.raises(NotImplementedError, match="end-effector point is actuated"):
        _planted("five_bar", change)


def test_a_leg_driven_at_both_joints_has_dynamics_but_no_closed_form_fk():
    def change(data: dict) -> None:
        data["leg"][0]["joint"][1]["actuated"] = True

    robot = _planted("five_bar", change)
    assert robot.actuated == ((0, 0), (0, 1), (1, 0))
    assert np.all(np.isfinite(vector(robot.forward_dynamics([0.135, 0.3], [0.1, 0.0], [1, 0, 0]))))
    with pytest.raises(NotImplementedError, match="both joints"):
        robot.forward_kinematics  # noqa: B018


def test_two_redundant_actuators_have_no_preload_direction_yet():
    with pytest.raises(NotImplementedError, match="2 redundant actuators"):
        FOUR_LEGS.inverse_dynamics  # noqa: B018


def test_wrong_inputs_are_refused():
    with pytest.raises(TypeError, match="RobotDescription"):
        RobotModel("paper_3rrr")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="2 signs"):
        FIVE_BAR.inverse_kinematics_on((1, 1, 1))
    with pytest.raises(ValueError, match="3 signs"):
        PAPER.inverse_kinematics_on((1, 0, 1))


def test_a_model_pickles_as_its_description():
    copy_of = pickle.loads(pickle.dumps(FIVE_BAR))
    assert copy_of.description == FIVE_BAR.description
    p = np.array([0.12, 0.31])
    assert vector(copy_of.mass_matrix(p)).tolist() == vector(FIVE_BAR.mass_matrix(p)).tolist()
