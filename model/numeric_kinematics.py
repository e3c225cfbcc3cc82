"""Numeric inverse and forward kinematics with the workspace checks of ``Robot3RRR.ik``/``fk``."""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from model.robot import Robot3RRR


class WorkspaceError(ValueError):
    """A requested end-effector position is out of reach or too close to a singularity."""


def _checked_ik(
    robot: Robot3RRR,
    p: np.ndarray,
    branch: tuple[int, int, int] | None,
    singularity_tolerance: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The body of :meth:`Robot3RRR.ik` (see there): check, solve, check the margins."""
    singularity_tolerance = _tolerance(singularity_tolerance)
    points = _as_points(p, 2, "p (end-effector position, m)")
    function = robot.inverse_kinematics if branch is None else robot.inverse_kinematics_on(branch)
    length_a = robot.params.active_link_length
    length_b = robot.params.passive_link_length
    base = robot.params.base_array
    for row, point in enumerate(points):
        distances = np.linalg.norm(point - base, axis=1)
        for chain, distance in enumerate(distances):
            where = f"p={tuple(point)}" + (f" (row {row})" if points.shape[0] > 1 else "")
            if distance > length_a + length_b:
                raise WorkspaceError(
                    f"{where} is out of reach of chain {chain + 1}: |p - A{chain + 1}| = "
                    f"{distance:.6g} m exceeds L_a + L_b = {length_a + length_b:.6g} m by "
                    f"{distance - (length_a + length_b):.3g} m"
                )
            if distance < abs(length_a - length_b):
                raise WorkspaceError(
                    f"{where} is out of reach of chain {chain + 1}: |p - A{chain + 1}| = "
                    f"{distance:.6g} m is below |L_a - L_b| = {abs(length_a - length_b):.6g} m"
                )
    theta_a_all = np.empty((points.shape[0], 3))
    theta_b_all = np.empty((points.shape[0], 3))
    for row, point in enumerate(points):
        theta_a, theta_b = function(point)
        theta_a = np.asarray(theta_a).ravel()
        theta_b = np.asarray(theta_b).ravel()
        margins = np.abs(np.sin(theta_b - theta_a))
        if not np.all(np.isfinite(margins)):
            chain = int(np.argmax(~np.isfinite(margins)))
            raise WorkspaceError(
                f"p={tuple(point)} is singular for chain {chain + 1} (it sits on A{chain + 1})"
            )
        chain = int(np.argmin(margins))
        if margins[chain] < singularity_tolerance:
            raise WorkspaceError(
                f"p={tuple(point)} is too close to a singularity of chain {chain + 1}: "
                f"|sin(theta_b - theta_a)| = {margins[chain]:.3g} < tolerance "
                f"{singularity_tolerance:.3g}"
            )
        theta_a_all[row] = theta_a
        theta_b_all[row] = theta_b
    if np.ndim(p) == 1:
        return theta_a_all[0], theta_b_all[0]
    return theta_a_all, theta_b_all


def _checked_fk(robot: Robot3RRR, theta_a: np.ndarray) -> np.ndarray:
    """The body of :meth:`Robot3RRR.fk` (see there): solve, then refuse collinear B_i."""
    angles = _as_points(theta_a, 3, "theta_a (active joint angles, rad)")
    result = np.asarray(robot.forward_kinematics.map(angles.shape[0])(angles.T)).T
    if not np.all(np.isfinite(result)):
        raise ValueError(
            "forward kinematics has no unique solution: the passive joints B_i are "
            f"collinear for theta_a={angles[~np.all(np.isfinite(result), axis=1)][0]}"
        )
    return result[0] if np.ndim(theta_a) == 1 else result


def _tolerance(value: object) -> float:
    """Validate ``singularity_tolerance`` of :meth:`Robot3RRR.ik`: a real number in [0, 1)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"singularity_tolerance={value!r} must be a real number in [0, 1), "
            f"not a {type(value).__name__}"
        )
    number = float(value)
    if not (0.0 <= number < 1.0):  # also false for NaN
        raise ValueError(
            f"singularity_tolerance={value!r} must lie in [0, 1) (a bound on "
            "|sin(theta_b - theta_a)|); NaN or a negative value would switch the check off"
        )
    return number


def _as_points(value: np.ndarray, width: int, what: str) -> np.ndarray:
    """Validate a (width,) or (n, width) finite float array and return it as (n, width)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numeric with shape ({width},) or (n, {width})") from None
    if array.ndim == 1 and array.shape == (width,):
        array = array[None, :]
    elif array.ndim != 2 or array.shape[1] != width or array.shape[0] == 0:
        raise ValueError(
            f"{what} must have shape ({width},) or (n, {width}), got shape {array.shape}"
        )
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return array
