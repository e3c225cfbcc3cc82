"""The closed loop of model.closed_loop on every described robot, not only the paper's.

One control period of ``build_step`` with a PD law per actuated joint, evaluated on CasADi's
virtual machine from rest, is checked against the same period computed here in numpy from
the robot's own Functions (the error, the PD torque, RK4 of ``state_derivative``); the robot
stays closed (loop-closure residual 0) and every output is finite. The sizes come from the
robot: ``n_act`` actuated joints, ``n_ee`` end-effector coordinates (2 for a point, 3 for a
platform), a context of ``2 n_act + 3 n_ee``; only revolute coordinates are wrapped.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from model import Robot3RRR
from model.builder import build_robot
from model.closed_loop import (
    CONTEXT_SIZE,
    LoopSettings,
    actuated_size,
    build_step,
    computed_torque_law,
    context_size,
    end_effector_size,
)
from model.conditions import Drive, Sensors
from model.description import list_robots, load_robot

ROBOTS = {name: build_robot(load_robot(name)) for name in list_robots()}
EACH = pytest.mark.parametrize("name", list(ROBOTS))


def _sizes(name: str) -> tuple[int, int]:
    """The sizes a robot must report, counted on its description: (n_act, n_ee)."""
    description = load_robot(name)
    n_act = sum(joint.actuated for leg in description.legs for joint in leg.joints)
    return n_act, 2 if description.end_effector == "point" else 3


KP, KD = 5.0, 0.5  # N m/rad (N/m on a prismatic joint), N m s/rad (N s/m)


def vector(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def pd_law(n_act: int) -> ca.Function:
    """``tau = K_p e + K_d de`` on every actuated joint, ``gains = [K_p, K_d]``."""
    e, de, gains = ca.SX.sym("e", n_act), ca.SX.sym("de", n_act), ca.SX.sym("gains", 2)
    return ca.Function(
        "pd", [e, de, gains], [gains[0] * e + gains[1] * de], ["e", "de", "gains"], ["tau"]
    )


def start_pose(robot) -> np.ndarray:
    """The description's trajectory start: ``(x, y)``, and ``phi`` for a platform."""
    trajectory = robot.description.trajectory
    phi = () if trajectory.phi is None else (trajectory.phi,)
    return np.array([*trajectory.start, *phi])


def closure_residual(robot, pose: np.ndarray) -> float:
    """Largest loop-closure residual (m) of the joints the inverse kinematics puts at ``pose``."""
    if end_effector_size(robot) == 3:  # a platform: q = [u; w] and its pose
        q = np.concatenate([vector(robot.inverse_kinematics(pose)[0]), pose])
    else:  # a point: q = [theta_a; theta_b]
        q = np.concatenate([vector(angles) for angles in robot.inverse_kinematics(pose)])
    return float(np.max(np.abs(vector(robot.loop_closure(q)))))


def rk4_numpy(robot, state: np.ndarray, tau: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of ``robot.state_derivative`` with ``tau`` held, in numpy."""

    def f(x: np.ndarray) -> np.ndarray:
        return vector(robot.state_derivative(x, tau))

    k1 = f(state)
    k2 = f(state + 0.5 * h * k1)
    k3 = f(state + 0.5 * h * k2)
    k4 = f(state + h * k3)
    return state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def step_inputs(robot, offset: float) -> dict[str, np.ndarray]:
    """At rest at the start, the desired coordinates ``offset`` (rad or m) away."""
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    pose = start_pose(robot)
    s = vector(robot.actuated_coordinates(pose))
    return {
        "x": np.concatenate([pose, np.zeros(n_ee), [1.0]]),
        "theta_d": s + offset,
        "dtheta_d": np.zeros(n_act),
        "desired": np.concatenate([pose, np.zeros(2 * n_ee)]),
        "d": np.zeros(n_act),
        "noise": np.zeros(n_act),
        "gains": np.array([KP, KD]),
    }


def run(step: ca.Function, inputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {name: vector(value) for name, value in step(**inputs).items()}


@EACH
def test_the_robot_reports_its_sizes(name):
    robot = ROBOTS[name]
    n_act, n_ee = _sizes(name)
    assert (actuated_size(robot), end_effector_size(robot)) == (n_act, n_ee)
    assert context_size(robot) == 2 * n_act + 3 * n_ee
    assert len(robot.actuated_kinds) == n_act
    assert robot.actuated_coordinates.size1_out(0) == n_act


def test_the_paper_robot_keeps_its_context_and_its_angles():
    robot = Robot3RRR()
    assert context_size(robot) == CONTEXT_SIZE == 12
    assert robot.actuated_kinds == ("R", "R", "R")
    assert ROBOTS["3rpr"].actuated_kinds == ("P", "P", "P")
    p = np.array([0.12, 0.31])
    theta_a, _ = robot.inverse_kinematics(p)
    assert vector(robot.actuated_coordinates(p)).tolist() == vector(theta_a).tolist()


@EACH
def test_one_pd_step_from_rest_is_rk4_of_the_pd_torque_and_stays_closed(name):
    robot = ROBOTS[name]
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    settings = LoopSettings()
    step = build_step(robot, pd_law(n_act), settings)
    inputs = step_inputs(robot, offset=0.01)
    out = run(step, inputs)
    assert all(np.all(np.isfinite(value)) for value in out.values())
    assert out["x_next"].shape == (2 * n_ee + 1,) and out["x_next"][2 * n_ee] == 1.0

    # The same period in numpy: e = theta_d - s, de = 0 at rest, RK4 of the ODE.
    s = vector(robot.actuated_coordinates(start_pose(robot)))
    tau = KP * (inputs["theta_d"] - s)
    np.testing.assert_allclose(out["tau"], tau, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out["theta_a"], s, rtol=0, atol=0)
    expected = rk4_numpy(robot, inputs["x"][: 2 * n_ee], tau, settings.control_period)
    np.testing.assert_allclose(out["x_next"][: 2 * n_ee], expected, rtol=1e-12, atol=1e-16)
    moved = out["x_next"][n_ee : 2 * n_ee]
    assert np.linalg.norm(moved) > 0.0  # the torque accelerated it: the check is not vacuous

    assert closure_residual(robot, out["x_next"][:n_ee]) < 1e-12


@EACH
def test_only_revolute_coordinates_are_wrapped(name):
    # Desired coordinates 4 away: a revolute error wraps to 4 - 2 pi, a prismatic one (m)
    # stays 4.
    robot = ROBOTS[name]
    step = build_step(robot, pd_law(actuated_size(robot)), LoopSettings())
    out = run(step, step_inputs(robot, offset=4.0))
    wrapped = [4.0 - 2.0 * math.pi if kind == "R" else 4.0 for kind in robot.actuated_kinds]
    np.testing.assert_allclose(out["tau"], KP * np.array(wrapped), rtol=1e-12)


@EACH
def test_the_loop_memories_follow_the_actuated_joints(name):
    # A differenced, filtered rate and a delayed command: three memories of n_act each.
    robot = ROBOTS[name]
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    settings = LoopSettings(
        sensors=Sensors(velocity="difference", velocity_cutoff=200.0),
        drive=Drive(delay_periods=1),
    )
    assert settings.loop_state_count(n_act) == 3 * n_act
    step = build_step(robot, pd_law(n_act), settings)
    inputs = step_inputs(robot, offset=0.01)
    s = vector(robot.actuated_coordinates(start_pose(robot)))
    previous, filtered, command = s - 1e-4, np.zeros(n_act), np.full(n_act, 0.02)
    inputs["x"] = np.concatenate([inputs["x"], previous, filtered, command])
    out = run(step, inputs)
    assert out["x_next"].shape == (2 * n_ee + 1 + 3 * n_act,)
    h = settings.control_period
    pole = math.exp(-2.0 * math.pi * 200.0 * h)
    rate = (1.0 - pole) * (s - previous) / h
    memories = out["x_next"][2 * n_ee + 1 :].reshape(3, n_act)
    np.testing.assert_allclose(memories[0], s, rtol=0, atol=0)  # the measurement
    np.testing.assert_allclose(memories[1], rate, rtol=1e-9)  # the filtered rate
    new_command = KP * (inputs["theta_d"] - s) + KD * (0.0 - rate)
    np.testing.assert_allclose(memories[2], new_command, rtol=1e-9)  # held for next period
    np.testing.assert_allclose(out["tau"], command, rtol=0, atol=0)  # last period's command
    assert closure_residual(robot, out["x_next"][:n_ee]) < 1e-12


def test_a_law_of_the_wrong_size_is_refused_naming_n_act():
    five_bar = ROBOTS["five_bar"]
    with pytest.raises(ValueError, match=r"'five_bar' has n_act = 2 actuated joints"):
        build_step(five_bar, pd_law(3), LoopSettings())
    with pytest.raises(ValueError, match=r"input 0 \(e\) must have shape \(3, 1\).*n_act = 3"):
        build_step(ROBOTS["3rpr"], pd_law(2), LoopSettings())
    # A context law sized for the paper's robot does not fit a platform (2 n_act + 3 n_ee).
    law = computed_torque_law(Robot3RRR())
    with pytest.raises(ValueError, match=r"context\) must have shape \(15, 1\)"):
        build_step(ROBOTS["3rrr_platform"], law, LoopSettings())


@EACH
def test_the_computed_torque_law_inverts_the_robot_on_exact_measurements(name):
    # On the true coordinates and rates the law's pose and velocity estimates are the true
    # ones, so its torque is the inverse dynamics of the commanded acceleration.
    robot = ROBOTS[name]
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    if n_act - n_ee > 1:  # the inverse dynamics takes one preload direction: it says so
        with pytest.raises(NotImplementedError, match="redundant actuators"):
            computed_torque_law(robot)
        return
    law = computed_torque_law(robot)
    assert law.size1_in(3) == context_size(robot) and law.size1_out(0) == n_act
    pose = start_pose(robot) + np.r_[0.004, -0.003, [0.01] * (n_ee - 2)]
    v = np.r_[0.05, -0.02, [0.1] * (n_ee - 2)]
    s = vector(robot.actuated_coordinates(pose))
    rate = np.asarray(robot.jacobians(pose)[0]) @ v
    p_d, v_d, a_d = pose + 0.001, v * 0.5, np.full(n_ee, 0.3)
    kp, kd = 400.0, 40.0
    context = np.concatenate([s, rate, p_d, v_d, a_d])
    tau = vector(law(np.zeros(n_act), np.zeros(n_act), [kp, kd], context))
    command = a_d + kp * (p_d - pose) + kd * (v_d - v)
    preload = 0.0 if n_act - n_ee == 1 else np.zeros(n_act - n_ee)
    expected = vector(robot.inverse_dynamics(pose, v, command, preload))
    np.testing.assert_allclose(tau, expected, rtol=1e-7, atol=1e-9)
    step = build_step(robot, law, LoopSettings())
    out = run(step, {**step_inputs(robot, 0.0), "gains": np.array([kp, kd])})
    assert all(np.all(np.isfinite(value)) for value in out.values())


@EACH
def test_the_encoder_counts_angles_and_the_linear_scale_counts_lengths(name):
    robot = ROBOTS[name]
    sensors = Sensors(encoder_counts=4096)
    step = build_step(robot, pd_law(actuated_size(robot)), LoopSettings(sensors=sensors))
    out = run(step, step_inputs(robot, offset=0.01))
    drive = robot.description.prismatic_drive
    counts = np.array(
        [sensors.resolution if kind == "R" else drive.scale_resolution
         for kind in robot.actuated_kinds]
    )  # fmt: skip
    np.testing.assert_allclose(out["theta_m"], counts * np.floor(out["theta_a"] / counts + 0.5))
    assert np.all(np.abs(out["theta_m"] - out["theta_a"]) <= 0.5 * counts * (1 + 1e-9))
    assert np.any(out["theta_m"] != out["theta_a"])  # it rounded something
