"""How far a rollout breaks the bounds of a drive: over the whole rollout, or at its first breach.

:func:`realizability_violation` measures a whole rollout from its metrics (what the study
records); :func:`violation_at_breach` is what the realizable cost
(:mod:`reports.config.costs`) charges, decided at the first period that certainly breaks a
bound (:func:`model.rollout.first_breach`), the same number whether the rollout stopped there
or ran on.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from model.rollout import HardBounds, first_breach
from model.simulation_result import SimulationResult

__all__ = ["realizability_violation", "violation_at_breach"]


def _violation(ripple_peak: float, rms: Sequence[float], share: float, bounds: HardBounds) -> float:
    """The sum of the relative excesses over ``bounds``; NaN counts as infinitely far."""
    ratios = [ripple_peak / bounds.ripple - 1.0]
    ratios += [value / bounds.rms - 1.0 for value in rms]
    ratios.append(share - bounds.saturated_fraction)
    return float(sum(r if r > 0 else (0.0 if r <= 0 else math.inf) for r in ratios))


def realizability_violation(
    metrics: Mapping[str, tuple[float, str]],
    ripple_limit: float,
    saturation_limit: float,
    rms_torque_limit: float,
) -> float:
    """How far a whole rollout breaks the bounds of a drive: 0 when it keeps every one.

    Parameters
    ----------
    metrics : mapping
        A rollout's :data:`model.metrics.METRIC_UNITS` metrics, ``name -> (value, unit)``.
    ripple_limit : float
        Bound on ``chattering_peak_max``, every joint's torque change over one period, N m.
    saturation_limit : float
        Bound on ``saturated_fraction``, the share of periods at the torque limit.
    rms_torque_limit : float
        Bound on each joint's ``tau_rms_i``, N m.

    Returns
    -------
    float
        The sum of the relative excesses ``max(0, value / bound - 1)`` (for the saturated
        fraction, its excess over the bound itself); NaN metrics count as infinitely far.
    """
    bounds = HardBounds(ripple_limit, rms_torque_limit, saturation_limit)
    n_joints = sum(1 for name in metrics if name.startswith("tau_rms_"))
    rms = [metrics[f"tau_rms_{i}"][0] for i in range(1, n_joints + 1)]
    return _violation(
        metrics["chattering_peak_max"][0], rms, metrics["saturated_fraction"][0], bounds
    )


def violation_at_breach(result: SimulationResult, bounds: HardBounds) -> float | None:
    """The violation already certain at the first period breaking ``bounds``, or None.

    Parameters
    ----------
    result : model.simulation.SimulationResult
        One rollout, run to its end or stopped at its first broken bound.
    bounds : model.rollout.HardBounds
        The bounds.

    Only the periods up to that one count (the series of a rollout that stopped there, or
    of one that ran on, are the same up to it): the largest torque change so far, the RMS
    and the saturated share of the whole rollout's N periods as far as they are summed.
    A breach after the rollout failed does not count: from there on the series are not the
    robot's.
    """
    n = len(result.t)
    if result.stopped_at is not None:
        end = result.stopped_at + 1
    else:
        end = result.failed_at if result.failed_at is not None else n
    tau, saturated = result.tau[:end], result.saturated[:end]
    k = first_breach(tau, saturated, bounds, n)
    if k is None:
        if result.stopped_at is not None:  # the loop's check is never ahead of first_breach
            raise RuntimeError(f"a rollout stopped at period {result.stopped_at} keeps its bounds")
        return None
    with np.errstate(invalid="ignore"):
        steps = np.abs(np.diff(tau[: k + 1], axis=0))
        ripple = float(steps.max()) if k > 0 else 0.0
        rms = np.sqrt(np.cumsum(tau[: k + 1] * tau[: k + 1], axis=0)[k] / n)
    share = float(np.sum(saturated[: k + 1])) / n
    return _violation(ripple, rms.tolist(), share, bounds)
