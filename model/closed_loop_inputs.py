"""The constant inputs of a rollout: the desired joint motion and the loop's initial state.

:func:`desired_joints` turns the desired end-effector path into the active joints' desired
angles and rates through the controller's model (refusing a path that leaves the
workspace, naming the first point out of reach); :func:`initial_state` gives the start of
the step's state (:func:`model.closed_loop.build_step`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from model.closed_loop import LoopSettings, _measure

__all__ = ["desired_joints", "initial_state"]


def initial_state(
    robot, settings: LoopSettings, position: np.ndarray, noise: np.ndarray
) -> np.ndarray:
    """The start of the step's state ``x`` without its alive flag: at rest at ``position``.

    Parameters
    ----------
    robot : model.Robot3RRR
        The plant.
    settings : LoopSettings
        Says which loop states exist.
    position : numpy.ndarray, shape (2,)
        Start position, m.
    noise : numpy.ndarray, shape (3,)
        The angle noise of the first sample, rad.

    Returns
    -------
    numpy.ndarray, shape (4 + n_loop_states,)
        ``[p; v = 0; z]``: the previous measured angle is the first measurement (the rate
        estimate starts at zero, as the robot is at rest), the filtered rate and the
        previous command are zero.
    """
    position = np.asarray(position, dtype=float)
    z = []
    if settings.sensors.velocity == "difference":
        theta, _ = robot.inverse_kinematics(position)
        theta_sym, noise_sym = ca.SX.sym("theta", 3), ca.SX.sym("noise", 3)
        measure = ca.Function(
            "measure", [theta_sym, noise_sym], [_measure(theta_sym, noise_sym, settings.sensors)]
        )
        z.append(_flat(measure(theta, noise)))
        if settings.sensors.velocity_cutoff > 0:
            z.append(np.zeros(3))
    if settings.drive.delay_periods:
        z.append(np.zeros(3))
    return np.concatenate([position, np.zeros(2), *z])


def _flat(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def _unreachable_reason(robot, point: np.ndarray) -> str:
    """Which chain of ``robot`` cannot reach ``point`` (m), or '' if all reach it."""
    params = getattr(robot, "params", None)
    if params is None:
        return ""
    reach = params.active_link_length + params.passive_link_length
    hole = abs(params.active_link_length - params.passive_link_length)
    for chain, distance in enumerate(np.linalg.norm(point - params.base_array, axis=1)):
        if distance > reach:
            return (
                f": chain {chain + 1} cannot reach it (|p - A{chain + 1}| = {distance:.6g} m "
                f"> L_a + L_b = {reach:.6g} m)"
            )
        if distance < hole:
            return (
                f": chain {chain + 1} cannot reach it (|p - A{chain + 1}| = {distance:.6g} m "
                f"< |L_a - L_b| = {hole:.6g} m)"
            )
    return ""


def desired_joints(
    robot, t: np.ndarray, p_d: np.ndarray, v_d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Desired joint angles and rates; ValueError at the first desired point out of reach.

    The singularity margin is NaN where any chain cannot reach the point, and 0 on a
    singularity; the first sample (in time) with either is named, with its time ``t`` (s).

    Parameters
    ----------
    robot : model.Robot3RRR
        The controller's model of the robot.
    t : numpy.ndarray, shape (N,)
        The sample times, s.
    p_d, v_d : numpy.ndarray, shape (N, 2)
        The desired end-effector position (m) and velocity (m/s) at ``t``.

    Returns
    -------
    theta, dtheta : numpy.ndarray, shape (N, 3)
        The desired active joint angles (rad) and rates (rad/s).
    """
    margin, _ = robot.singularity_margin.map(p_d.shape[0])(p_d.T)
    margin = _flat(margin)
    unreachable = ~(margin > 0.0)  # NaN (a chain out of reach) or exactly singular
    if np.any(unreachable):
        bad = int(np.argmax(unreachable))  # the first one in time
        point = tuple(float(c) for c in p_d[bad])
        raise ValueError(
            f"the robot cannot follow the desired trajectory: it leaves the workspace at "
            f"t = {t[bad]:.6g} s, p_d = {point} m (singularity margin {margin[bad]:.3g})"
            f"{_unreachable_reason(robot, p_d[bad])}"
        )
    theta, _ = robot.inverse_kinematics.map(p_d.shape[0])(p_d.T)
    j_a, _ = robot.jacobians.map(p_d.shape[0])(p_d.T)
    j_a = np.asarray(j_a).reshape(3, p_d.shape[0], 2)  # horzcat of (3, 2) blocks
    dtheta = np.einsum("ikj,kj->ki", j_a, v_d)
    return np.asarray(theta).T, dtheta
