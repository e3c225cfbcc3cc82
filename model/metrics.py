"""Tracking metrics of a closed-loop rollout, as the paper defines them, plus effort and chattering.

Every metric is returned as ``(value, unit)`` in SI units. RMSE follows the paper's
formulas: per axis ``sqrt(mean(e_x^2))``, combined ``sqrt(mean(e_x^2 + e_y^2))``, and the
same per joint and combined over the three active joints.
"""

from __future__ import annotations

import numpy as np

__all__ = ["tracking_metrics", "batch_tracking_metrics", "metric_units", "METRIC_UNITS"]


def metric_units(n_joints: int = 3) -> dict[str, str]:
    """Every metric's name and SI unit, for a robot of ``n_joints`` actuated joints.

    Parameters
    ----------
    n_joints : int
        The actuated joints (3 for the paper's robot); the per-joint metrics are numbered
        from 1. The units are a revolute joint's (rad, N m); a prismatic joint's are m and N.
    """
    joints = range(1, n_joints + 1)
    return {
        "rmse_x": "m",
        "rmse_y": "m",
        "rmse_cartesian": "m",
        **{f"rmse_theta_{i}": "rad" for i in joints},
        "rmse_joint": "rad",
        **{f"tau_rms_{i}": "N m" for i in joints},
        **{f"tau_peak_{i}": "N m" for i in joints},
        **{f"effort_{i}": "N^2 m^2 s" for i in joints},
        **{f"chattering_{i}": "N m" for i in joints},
        "chattering_max": "N m",
        "chattering_peak_max": "N m",
        "ise": "m^2 s",
        "iae": "m s",
        "itae": "m s^2",
        "saturated_fraction": "1",
    }


#: The metrics of the paper's robot (3 actuated joints): name -> SI unit.
METRIC_UNITS: dict[str, str] = metric_units(3)


def _rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    return np.sqrt(np.mean(np.square(x), axis=axis))


def tracking_metrics(result, control_period: float) -> dict[str, tuple[float, str]]:
    """Compute every metric of :data:`METRIC_UNITS` from one rollout's time series.

    Parameters
    ----------
    result : model.simulation.SimulationResult
        Uses ``t``, ``p``, ``p_desired``, ``theta_a``, ``theta_a_desired`` and ``tau``.
    control_period : float
        Sampling period, s (the integrals are sums times this period).

    Returns
    -------
    dict
        ``name -> (value, unit)``. ``chattering_i`` is the RMS of the change of torque
        ``i`` from one control period to the next: a loop chattering at the sampling rate
        shows up here even when its position error is tiny. ``chattering_max`` is the
        largest of the three, the worst joint's chattering, N m; ``chattering_peak_max`` the
        largest change of any joint's torque over one period, N m. ``saturated_fraction`` is
        the fraction of control periods whose command exceeded the drive's torque limit
        (``result.saturated``; 0 for a loop without one).
    """
    h = float(control_period)
    e_p = result.p_desired[:, :2] - result.p[:, :2]  # the position (a platform's angle apart)
    e_theta = np.angle(np.exp(1j * (result.theta_a_desired - result.theta_a)))
    norm_e = np.linalg.norm(e_p, axis=1)
    tau = result.tau
    values: dict[str, float] = {
        "rmse_x": _rms(e_p[:, 0]),
        "rmse_y": _rms(e_p[:, 1]),
        "rmse_cartesian": np.sqrt(np.mean(np.sum(e_p**2, axis=1))),
        "rmse_joint": np.sqrt(np.mean(np.sum(e_theta**2, axis=1))),
        "ise": np.sum(norm_e**2) * h,
        "iae": np.sum(norm_e) * h,
        "itae": np.sum(result.t * norm_e) * h,
    }
    rms_theta, rms_tau = _rms(e_theta), _rms(tau)
    peak, effort = np.max(np.abs(tau), axis=0), np.sum(tau**2, axis=0) * h
    n_joints = tau.shape[1]
    steps = np.diff(tau, axis=0) if tau.shape[0] > 1 else np.zeros((1, n_joints))
    chatter = _rms(steps)
    for i in range(n_joints):
        values[f"rmse_theta_{i + 1}"] = rms_theta[i]
        values[f"tau_rms_{i + 1}"] = rms_tau[i]
        values[f"tau_peak_{i + 1}"] = peak[i]
        values[f"effort_{i + 1}"] = effort[i]
        values[f"chattering_{i + 1}"] = chatter[i]
    values["chattering_max"] = max(values[f"chattering_{i + 1}"] for i in range(n_joints))
    values["chattering_peak_max"] = np.max(np.abs(steps))
    saturated = getattr(result, "saturated", None)
    values["saturated_fraction"] = 0.0 if saturated is None else np.mean(saturated)
    return {name: (float(values[name]), unit) for name, unit in metric_units(n_joints).items()}


def _time_last(x: np.ndarray) -> np.ndarray:
    """(n, N, k) -> (n, k, N), C-contiguous: each time series contiguous (no copy if already)."""
    return np.ascontiguousarray(np.swapaxes(np.asarray(x, dtype=float), 1, 2))


def batch_tracking_metrics(
    t: np.ndarray,
    p: np.ndarray,
    p_desired: np.ndarray,
    theta_a: np.ndarray,
    theta_a_desired: np.ndarray,
    tau: np.ndarray,
    control_period: float,
    saturated: np.ndarray | None = None,
) -> dict[str, tuple[np.ndarray, str]]:
    """Every metric of :data:`METRIC_UNITS` for a batch of rollouts at once.

    The same formulas as :func:`tracking_metrics`, as numpy operations over the whole batch.
    Every sum over time runs along a contiguous time series, as it does in
    :func:`tracking_metrics` on a simulator's result (whose arrays are time-contiguous
    views), so numpy's pairwise summation adds the same numbers in the same order and each
    value is bit-identical to the per-rollout function.

    Parameters
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times, s.
    p : numpy.ndarray, shape (n, N, 2) or (n, N, 3)
        Measured end-effector positions of the n rollouts, m (a platform's pose ``x, y,
        phi``: its angle is left out of the position metrics).
    p_desired : numpy.ndarray, shape (N, 2) or (N, 3)
        Desired positions (shared by the batch), m.
    theta_a : numpy.ndarray, shape (n, N, n_act)
        Measured active joint angles, rad.
    theta_a_desired : numpy.ndarray, shape (N, n_act)
        Desired active joint angles, rad.
    tau : numpy.ndarray, shape (n, N, n_act)
        Applied torques, N m.
    control_period : float
        Sampling period, s.
    saturated : numpy.ndarray of bool, shape (n, N), optional
        Periods whose command exceeded the torque limit (default: none).

    Returns
    -------
    dict
        ``name -> (values, unit)`` with ``values`` of shape (n,); NaN or inf where a member's
        series holds them (no warning is issued).
    """
    h = float(control_period)
    t = np.asarray(t, dtype=float)
    p, theta, tau = _time_last(p[..., :2]), _time_last(theta_a), _time_last(tau)  # (n, k, N)
    p_d = _time_last(np.asarray(p_desired, dtype=float)[None, :, :2])  # (1, 2, N)
    theta_d = _time_last(np.asarray(theta_a_desired, dtype=float)[None])  # (1, 3, N)
    with np.errstate(all="ignore"):
        e_p = p_d - p
        e_theta = np.angle(np.exp(1j * (theta_d - theta)))
        norm_e = np.linalg.norm(e_p, axis=1)  # (n, N)
        rms_p, rms_theta, rms_tau = _rms(e_p, axis=2), _rms(e_theta, axis=2), _rms(tau, axis=2)
        values: dict[str, np.ndarray] = {
            "rmse_x": rms_p[:, 0],
            "rmse_y": rms_p[:, 1],
            "rmse_cartesian": np.sqrt(np.mean(np.sum(e_p**2, axis=1), axis=1)),
            "rmse_joint": np.sqrt(np.mean(np.sum(e_theta**2, axis=1), axis=1)),
            "ise": np.sum(norm_e**2, axis=1) * h,
            "iae": np.sum(norm_e, axis=1) * h,
            "itae": np.sum(t * norm_e, axis=1) * h,
        }
        peak, effort = np.max(np.abs(tau), axis=2), np.sum(tau**2, axis=2) * h
        if tau.shape[2] > 1:
            steps = np.diff(tau, axis=2)
            chatter = _rms(steps, axis=2)
            step_peak = np.max(np.abs(steps), axis=(1, 2))
        else:
            chatter = np.zeros(tau.shape[:2])
            step_peak = np.zeros(tau.shape[0])
    n_joints = tau.shape[1]
    for i in range(n_joints):
        values[f"rmse_theta_{i + 1}"] = rms_theta[:, i]
        values[f"tau_rms_{i + 1}"] = rms_tau[:, i]
        values[f"tau_peak_{i + 1}"] = peak[:, i]
        values[f"effort_{i + 1}"] = effort[:, i]
        values[f"chattering_{i + 1}"] = chatter[:, i]
    values["chattering_max"] = np.max(chatter, axis=1)
    values["chattering_peak_max"] = step_peak
    if saturated is None:
        values["saturated_fraction"] = np.zeros(p.shape[0])
    else:
        values["saturated_fraction"] = np.mean(np.asarray(saturated, dtype=bool), axis=1)
    return {name: (values[name], unit) for name, unit in metric_units(n_joints).items()}
