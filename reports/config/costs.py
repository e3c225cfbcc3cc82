"""The tuning costs: the one registry of what a tuning may minimise, with units.

Each cost maps one rollout (:class:`model.simulation.SimulationResult`) to a number, +inf
for an infeasible rollout; the metrics it reads are those of :mod:`model.metrics`.
"""

from __future__ import annotations

import math

from model.simulation import SimulationResult

__all__ = ["COSTS", "cost"]

#: Every cost, name -> unit.
COSTS: dict[str, str] = {
    "rmse_cartesian": "m",
    "rmse_cartesian_ripple_limited": "m",
    "rmse_cartesian_ripple_weighted": "m",
    "rmse_cartesian_saturation_penalised": "m",
    "rmse_joint": "rad",
    "ise": "m^2 s",
    "iae": "m s",
    "itae": "m s^2",
}


def cost(
    result: SimulationResult,
    name: str,
    *,
    ripple_limit: float,
    ripple_weight: float | None = None,
) -> float:
    """Tuning cost of one rollout, +inf if it is infeasible.

    Parameters
    ----------
    result : SimulationResult
        One rollout.
    name : str
        A key of :data:`COSTS`: a metric of :func:`model.metrics.tracking_metrics`, or one of
        ours, beyond the paper (every one in m):

        * ``"rmse_cartesian_ripple_limited"``: the Cartesian RMSE where every joint's torque
          ripple (``chattering_i``, the RMS torque change per control period) stays within
          ``ripple_limit``, multiplied by the worst ratio ``chattering_i / ripple_limit``
          where it does not. It is continuous at the limit, so the optimiser sees how far
          outside a gain vector lies.
        * ``"rmse_cartesian_ripple_weighted"``: the Cartesian RMSE plus ``ripple_weight``
          times the worst joint's ripple ``chattering_max``: a position error and a torque
          ripple traded at a stated rate.
        * ``"rmse_cartesian_saturation_penalised"``: the Cartesian RMSE times ``1 + s``, with
          ``s`` the fraction of control periods in torque saturation: the RMSE under a drive's
          torque limit (:mod:`model.conditions`), which does not reward a tuning that leans
          on the limit. Without a limit it is the Cartesian RMSE.
    ripple_limit : float
        Torque ripple limit, N m (``[tuning] ripple_limit`` of the scenario file).
    ripple_weight : float, optional
        m per N m (``[tuning] ripple_weight``); needed by the ripple-weighted cost only.

    Returns
    -------
    float
        The cost, in the unit :data:`COSTS` gives.
    """
    if name not in COSTS:
        raise ValueError(f"unknown cost {name!r}; choose from {list(COSTS)}")
    if not result.feasible:
        return math.inf
    metrics = result.metrics
    rmse = metrics["rmse_cartesian"][0]
    if name == "rmse_cartesian_ripple_limited":
        if not ripple_limit > 0:
            raise ValueError(f"ripple_limit must be > 0 N m, got {ripple_limit!r}")
        ripple = metrics["chattering_max"][0]
        return rmse * max(1.0, ripple / ripple_limit)
    if name == "rmse_cartesian_ripple_weighted":
        if ripple_weight is None or not ripple_weight >= 0:
            raise ValueError(f"ripple_weight must be >= 0 m/(N m), got {ripple_weight!r}")
        return rmse + ripple_weight * metrics["chattering_max"][0]
    if name == "rmse_cartesian_saturation_penalised":
        return rmse * (1.0 + metrics["saturated_fraction"][0])
    return metrics[name][0]
