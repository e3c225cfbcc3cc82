"""The paper's closed loop as a plain numpy/Python loop: an independent second path.

It uses neither CasADi nor the compiled rollout: the robot comes from
:mod:`model.reference_numpy` (typed from the paper's per-chain matrices, not from the
Lagrangian) and the controllers from :mod:`fuzzy.reference` (the literal 49-rule Mamdani
form). The tests check the compiled rollout against it, and ``benchmarks/`` times it as the
baseline that the compiled rollout is compared with.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fuzzy import reference as fuzzy_reference
from model import reference_numpy as robot_reference
from model.parameters import RobotParameters
from reports.config.scenarios import Scenario
from reports.control.laws import validate_gains
from reports.control.registry import controller

__all__ = ["loop_inputs", "simulate_numpy"]


def loop_inputs(
    scenario: Scenario, params: RobotParameters, duration: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The loop's inputs, as the compiled simulator samples them.

    Parameters
    ----------
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    params : RobotParameters
        The robot.
    duration : float, optional
        Simulated time, s (default: the whole scenario).

    Returns
    -------
    t : numpy.ndarray, shape (N,)
        Sample times, s.
    theta_d, dtheta_d : numpy.ndarray, shape (N, 3)
        Desired active-joint angles (rad) and rates (rad/s).
    disturbance : numpy.ndarray, shape (N, 3)
        Disturbance torque at the middle of each period, N m.
    """
    h = scenario.loop.control_period
    n_steps = int(round((scenario.trajectory.duration if duration is None else duration) / h))
    t = np.arange(n_steps) * h
    p_d, v_d, _ = scenario.trajectory.sample(t)
    theta_d, theta_b_d = robot_reference.inverse_kinematics(params, p_d)
    dtheta_d, _ = robot_reference.joint_rates(params, theta_d, theta_b_d, v_d)
    return t, theta_d, dtheta_d, scenario.disturbance(t + 0.5 * h)


def simulate_numpy(
    kind: str,
    scenario: Scenario,
    gains: np.ndarray,
    *,
    params: RobotParameters | None = None,
    duration: float | None = None,
    flc: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulate controller ``kind`` on ``scenario`` step by step in numpy (RK4, ZOH control).

    Parameters
    ----------
    kind : {"t1", "it2"}
        Which fuzzy controller (default sets).
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    gains : array_like, shape (9,)
        The paper's gain vector (K_p1..3, K_d1..3, K_o1..3).
    params : RobotParameters, optional
        Robot parameters (default: the documented defaults).
    duration : float, optional
        Simulated time, s (default: the whole scenario).
    flc : callable, optional
        ``flc(x, y) -> u`` on the saturated, scaled inputs of the 3 joints (arrays of shape
        (3,)), replacing the literal inference of :mod:`fuzzy.reference` (e.g. another fuzzy
        library, for a speed comparison).

    Returns
    -------
    t : numpy.ndarray, shape (N,)
        Sample times, s.
    p : numpy.ndarray, shape (N, 2)
        End-effector position at each sample, m.
    tau : numpy.ndarray, shape (N, 3)
        Controller torques held over each period, N m.

    Notes
    -----
    There is no failure detection here: use gains that keep the robot in its workspace.
    """
    gains = validate_gains(gains)
    params = params if params is not None else RobotParameters()
    settings = controller(kind).fuzzy().settings
    loop = scenario.loop
    h = loop.control_period
    t, theta_d, dtheta_d, disturbance = loop_inputs(scenario, params, duration)
    n_steps = t.size
    k_p, k_d, k_o = gains[0:3], gains[3:6], gains[6:9]

    def literal_flc(e: np.ndarray, de: np.ndarray) -> np.ndarray:
        if kind == "t1":
            return fuzzy_reference.t1_reference(e, de, settings)
        return fuzzy_reference.it2_reference(e, de, settings)[0]

    flc = flc if flc is not None else literal_flc

    def derivative(x: np.ndarray, torque: np.ndarray) -> np.ndarray:
        a = robot_reference.forward_dynamics(params, x[None, 0:2], x[None, 2:4], torque[None])
        return np.concatenate([x[2:4], a[0]])

    x = np.array([*scenario.trajectory.start, 0.0, 0.0])
    p_out, tau_out = np.empty((n_steps, 2)), np.empty((n_steps, 3))
    sub = h / loop.substeps
    for k in range(n_steps):
        theta, theta_b = robot_reference.inverse_kinematics(params, x[None, 0:2])
        dtheta, _ = robot_reference.joint_rates(params, theta, theta_b, x[None, 2:4])
        e = np.angle(np.exp(1j * (theta_d[k] - theta[0])))
        de = dtheta_d[k] - dtheta[0]
        # Table 1 is written for measured - desired (see reports.config.scenarios).
        tau = k_o * flc(np.clip(-k_p * e, -1, 1), np.clip(-k_d * de, -1, 1))
        p_out[k], tau_out[k] = x[0:2], tau
        u = tau + disturbance[k]
        for _ in range(loop.substeps):
            k1 = derivative(x, u)
            k2 = derivative(x + 0.5 * sub * k1, u)
            k3 = derivative(x + 0.5 * sub * k2, u)
            k4 = derivative(x + sub * k3, u)
            x = x + (sub / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, p_out, tau_out
