"""The constant inputs of a rollout: the desired joint motion and the loop's initial state.

:func:`desired_joints` turns the desired end-effector path into the active joints' desired
angles and rates through the controller's model (refusing a path that leaves the
workspace, naming the first point out of reach); :func:`initial_state` gives the start of
the step's state (:func:`model.closed_loop.build_step`).

Both evaluate the robot's Functions compiled (:func:`model.codegen.compile_function`, cached
like the rollout), so their libm calls go to the same vendored libm as the rollout's and
give the same bits on every x86-64 CPU; without a C compiler they run on CasADi's virtual
machine, as the simulator does. Every size (``n_act`` actuated joints, ``n_ee``
end-effector coordinates) comes from the Functions' shapes, and the actuated coordinates
are the step's (``actuated_coordinates``, measured with its encoder counts).
"""

from __future__ import annotations

import os

import casadi as ca
import numpy as np

from model.closed_loop import LoopSettings, _encoder_counts, _measure
from model.codegen import compile_function

__all__ = ["desired_joints", "initial_state"]

#: Desired samples per call of the compiled maps: one library serves every trajectory
#: length (the last call is padded), where a map over all N samples would need one per N.
MAP_CHUNK = 1024


def _actuated_coordinates(robot) -> ca.Function:
    """``p (n_ee,) -> s (n_act,)``: the actuated joints' coordinates, as the step measures them.

    The robot's ``actuated_coordinates`` (rad, or m for a prismatic joint); a robot without
    it gives the first output of its ``inverse_kinematics`` (the active joint angles).
    """
    function = getattr(robot, "actuated_coordinates", None)
    if function is not None:
        return function
    ik = robot.inverse_kinematics
    p = ca.SX.sym("p", ik.size1_in(0))
    return ca.Function("actuated_coordinates", [p], [ik.call([p])[0]], ["p"], ["s"])


def _initial_measurement(robot, settings: LoopSettings) -> ca.Function:
    """``(p, noise) -> theta_m``: the measured actuated coordinates at the pose ``p``."""
    coordinates = _actuated_coordinates(robot)
    p = ca.SX.sym("p", coordinates.size1_in(0))
    noise = ca.SX.sym("noise", coordinates.size1_out(0))
    kinds = tuple(getattr(robot, "actuated_kinds", ("R",) * coordinates.size1_out(0)))
    sensors = settings.sensors
    s = coordinates.call([p])[0]
    measured = _measure(s, noise, sensors, _encoder_counts(robot, kinds, sensors))
    return ca.Function("initial_measurement", [p, noise], [measured], ["p", "noise"], ["theta_m"])


def initial_state(
    robot,
    settings: LoopSettings,
    position: np.ndarray,
    noise: np.ndarray,
    *,
    build_dir: str | os.PathLike[str] | None = None,
) -> np.ndarray:
    """The start of the step's state ``x`` without its alive flag: at rest at ``position``.

    Parameters
    ----------
    robot : model.Robot3RRR or model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The plant.
    settings : LoopSettings
        Says which loop states exist.
    position : numpy.ndarray, shape (n_ee,)
        Start position, m.
    noise : numpy.ndarray, shape (n_act,)
        The measurement noise of the first sample (rad, or m for a prismatic joint).
    build_dir : path-like, optional
        Compile cache folder (:func:`model.codegen.compile_function`).

    Returns
    -------
    numpy.ndarray, shape (2 n_ee + settings.loop_state_count(n_act),)
        ``[p; v = 0; z]``: the previous measured angle is the first measurement (the rate
        estimate starts at zero, as the robot is at rest), the filtered rate and the
        previous command are zero.
    """
    position = np.asarray(position, dtype=float)
    n_act = _actuated_coordinates(robot).size1_out(0)
    z = []
    if settings.sensors.velocity == "difference":
        measure = compile_function(_initial_measurement(robot, settings), build_dir=build_dir)
        z.append(_flat(measure(position, noise)))
        if settings.sensors.velocity_cutoff > 0:
            z.append(np.zeros(n_act))
    if settings.drive.delay_periods:
        z.append(np.zeros(n_act))
    return np.concatenate([position, np.zeros(position.size), *z])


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


def _desired_maps(robot) -> ca.Function:
    """``p (n_ee, MAP_CHUNK) -> (margin, s, J_a)``: the three maps of :func:`desired_joints`."""
    coordinates = _actuated_coordinates(robot)
    p = ca.MX.sym("p", coordinates.size1_in(0), MAP_CHUNK)
    # The first output of each (call, not (), which returns a lone output unlisted).
    outputs = [
        robot.singularity_margin.map(MAP_CHUNK).call([p])[0],
        coordinates.map(MAP_CHUNK).call([p])[0],
        robot.jacobians.map(MAP_CHUNK).call([p])[0],
    ]
    return ca.Function("desired_joint_maps", [p], outputs, ["p"], ["margin", "theta", "J_a"])


def _evaluate_maps(robot, p_d: np.ndarray, build_dir) -> tuple[np.ndarray, ...]:
    """The margin (N,), angles (n_act, N) and active Jacobians (n_act, N, n_ee) along ``p_d``."""
    maps = compile_function(_desired_maps(robot), build_dir=build_dir)
    n = p_d.shape[0]
    padded = np.concatenate([p_d, np.repeat(p_d[-1:], -n % MAP_CHUNK, axis=0)]).T
    chunks = [maps(padded[:, k : k + MAP_CHUNK]) for k in range(0, padded.shape[1], MAP_CHUNK)]
    margin, theta, j_a = (np.hstack([np.asarray(c[i]) for c in chunks]) for i in range(3))
    n_act, n_ee = robot.jacobians.size_out(0)
    j_a = np.ascontiguousarray(j_a.reshape(n_act, -1, n_ee)[:, :n])  # horzcat of blocks
    return _flat(margin[:, :n]), theta[:, :n], j_a


def desired_joints(
    robot,
    t: np.ndarray,
    p_d: np.ndarray,
    v_d: np.ndarray,
    *,
    build_dir: str | os.PathLike[str] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Desired joint angles and rates; ValueError at the first desired point out of reach.

    The singularity margin is NaN where any chain cannot reach the point, and 0 on a
    singularity; the first sample (in time) with either is named, with its time ``t`` (s).

    Parameters
    ----------
    robot : model.Robot3RRR or model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The controller's model of the robot.
    t : numpy.ndarray, shape (N,)
        The sample times, s.
    p_d, v_d : numpy.ndarray, shape (N, n_ee)
        The desired end-effector position (m) and velocity (m/s) at ``t``.
    build_dir : path-like, optional
        Compile cache folder (:func:`model.codegen.compile_function`).

    Returns
    -------
    theta, dtheta : numpy.ndarray, shape (N, n_act)
        The desired actuated coordinates (rad, or m for a prismatic joint) and their rates
        (per s).
    """
    p_d = np.asarray(p_d, dtype=float)
    n_ee = _actuated_coordinates(robot).size1_in(0)
    if p_d.ndim != 2 or p_d.shape[0] == 0 or p_d.shape[1] != n_ee:
        raise ValueError(
            f"p_d must have shape (N >= 1, {n_ee}) (one desired position per sample), "
            f"got {p_d.shape}"
        )
    margin, theta, j_a = _evaluate_maps(robot, p_d, build_dir)
    unreachable = ~(margin > 0.0)  # NaN (a chain out of reach) or exactly singular
    if np.any(unreachable):
        bad = int(np.argmax(unreachable))  # the first one in time
        point = tuple(float(c) for c in p_d[bad])
        raise ValueError(
            f"the robot cannot follow the desired trajectory: it leaves the workspace at "
            f"t = {t[bad]:.6g} s, p_d = {point} m (singularity margin {margin[bad]:.3g})"
            f"{_unreachable_reason(robot, p_d[bad])}"
        )
    dtheta = np.einsum("ikj,kj->ki", j_a, v_d)
    return theta.T, dtheta
