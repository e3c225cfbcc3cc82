"""The tuning costs: the one registry of what a tuning may minimise, with units and parameters.

Each cost maps one rollout (:class:`model.simulation.SimulationResult`) to a number; the
metrics it reads are those of :mod:`model.metrics`. A cost is ONE entry of :data:`COSTS`, made
by the decorator :func:`_entry` on its function right here; everything else reads the
registry: ``it2rrr tune --cost``, ``it2rrr list costs``, the study files, the tuning settings
and the tests.

A cost's parameters are read from the table ``[cost.NAME]`` of the scenario file
(:func:`parse_costs`). A parameter the file does not set takes its entry's default: the
default is the documented choice (its :attr:`CostParameter.description` gives the reason),
the file may override it within the parameter's limits. :func:`evaluate` computes a cost,
+inf for an infeasible rollout (for every cost, so no cost function sees one).

A cost with hard bounds (:attr:`Cost.hard_bounds`, the realizable cost) is decided at the
first period that certainly breaks one (:func:`model.rollout.first_breach`): nothing after
it changes the cost, so :func:`batch_costs` lets the rollouts stop there
(``ClosedLoopSimulator.simulate_batch(..., bounds=...)``), and the cost is the same number
whether they stopped or ran to the end.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from model.rollout import HardBounds
from model.simulation import ClosedLoopSimulator, SimulationResult
from reports.config.realizability import realizability_violation, violation_at_breach

__all__ = [
    "COSTS", "Cost", "CostParameter", "REALIZABLE_COST", "UNREALIZABLE_COST", "batch_costs",
    "evaluate", "parse_costs", "realizability_violation",
]  # fmt: skip


@dataclass(frozen=True)
class CostParameter:
    """One parameter of a cost: its unit, its documented default and its limits.

    Parameters
    ----------
    unit : str
        SI unit of the value (``"N m"``).
    default : float
        The value a scenario file that does not set it gets: our documented choice.
    description : str
        What it is and why the default, one or two sentences.
    minimum, maximum : float
        The limits of the value (default: unbounded).
    open_minimum : bool
        The value must lie strictly above ``minimum`` (default: at or above).
    """

    unit: str
    default: float
    description: str
    minimum: float = -math.inf
    maximum: float = math.inf
    open_minimum: bool = False

    def __post_init__(self) -> None:
        self.check(self.default, "CostParameter", "default")

    @property
    def limits(self) -> str:
        """The limits in words, e.g. ``"> 0 N m"`` or ``">= 0 and <= 1 1"``."""
        parts = []
        if self.minimum > -math.inf:
            parts.append(f"{'>' if self.open_minimum else '>='} {self.minimum:g}")
        if self.maximum < math.inf:
            parts.append(f"<= {self.maximum:g}")
        return f"{' and '.join(parts) or 'finite'} {self.unit}"

    def check(self, value: Any, where: str, key: str) -> float:
        """Return ``value`` as a float if it is a finite number within the limits.

        Parameters
        ----------
        value : object
            The value to check (an int or a float; not a bool).
        where : str
            The file and table, for the message.
        key : str
            The parameter's name, for the message.

        Raises
        ------
        ValueError
            Naming ``where``, ``key``, the limits and the value.
        """
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not math.isfinite(value):
            raise ValueError(f"{where}: {key} must be a finite number, {self.unit}, got {value!r}")
        above = value > self.minimum if self.open_minimum else value >= self.minimum
        if not (above and value <= self.maximum):
            raise ValueError(f"{where}: {key} must be {self.limits}, got {value!r}")
        return float(value)


@dataclass(frozen=True)
class Cost:
    """One registered tuning cost.

    Parameters
    ----------
    name : str
        Its key in :data:`COSTS` and in ``[cost.NAME]``.
    unit : str
        SI unit of its value.
    parameters : Mapping of str to CostParameter
        Its parameters (keywords of ``function``), in the order they are documented.
    function : callable
        ``function(result, **parameters) -> float``: the cost of one *feasible* rollout
        (:func:`evaluate` returns +inf for an infeasible one without calling it).
    description : str
        What it measures, one or two sentences.
    hard_bounds : callable, optional
        ``hard_bounds(**parameters) -> model.rollout.HardBounds``: the bounds the cost treats
        as constraints, decided at the first period that breaks one (None: none).
    """

    name: str
    unit: str
    parameters: Mapping[str, CostParameter]
    function: Callable[..., float]
    description: str
    hard_bounds: Callable[..., HardBounds] | None = None

    def __post_init__(self) -> None:
        keywords = list(inspect.signature(self.function).parameters)[1:]
        if keywords != list(self.parameters):
            raise TypeError(f"cost {self.name!r}: its function takes {keywords} after the "
                            f"result, its entry declares {list(self.parameters)}")  # fmt: skip

    def defaults(self) -> dict[str, float]:
        """Every parameter at its documented default."""
        return {key: p.default for key, p in self.parameters.items()}

    def resolve(self, values: Mapping[str, Any] | None = None, where: str = "") -> dict[str, float]:
        """Return the complete, checked parameters: ``values`` over the defaults.

        Parameters
        ----------
        values : Mapping, optional
            Parameter values; a parameter left out takes its default.
        where : str
            The file and table, for messages (default: the cost's name).

        Raises
        ------
        ValueError
            For an unknown parameter or a value outside its limits, naming ``where`` and
            the key.
        """
        where = where or f"cost {self.name!r}"
        values = {} if values is None else values
        if unknown := sorted(set(values) - set(self.parameters)):
            raise ValueError(f"{where}: unknown parameter(s) {unknown} of the cost "
                             f"{self.name!r}; its parameters: {list(self.parameters)}")  # fmt: skip
        out = self.defaults()
        for key, value in values.items():
            out[key] = self.parameters[key].check(value, where, key)
        return out


#: Every cost, name -> entry, in the order ``it2rrr list costs`` prints them.
COSTS: dict[str, Cost] = {}


def _entry(
    name: str,
    unit: str,
    description: str,
    hard_bounds: Callable[..., HardBounds] | None = None,
    **parameters: CostParameter,
):
    """Register the decorated function as the cost ``name`` (one entry of :data:`COSTS`)."""

    def register(function: Callable[..., float]) -> Callable[..., float]:
        COSTS[name] = Cost(
            name, unit, MappingProxyType(parameters), function, description, hard_bounds
        )
        return function

    return register


@_entry("rmse_cartesian", "m", "The Cartesian RMSE of the end effector: the paper's cost.")
def _rmse_cartesian(result: SimulationResult) -> float:
    return result.metrics["rmse_cartesian"][0]


@_entry(
    "rmse_cartesian_ripple_limited", "m",
    "The Cartesian RMSE where every joint's torque ripple (chattering_i, the RMS torque "
    "change per control period) stays within ripple_limit, multiplied by the worst ratio "
    "chattering_i / ripple_limit where it does not: continuous at the limit, so the optimizer "
    "sees how far outside a gain vector lies.",
    ripple_limit=CostParameter(
        unit="N m", default=0.05, minimum=0.0, open_minimum=True,
        description="Every joint's torque ripple (RMS change per control period) within this "
        "limit is free: a tenth of Case II's 0.5 N m disturbance amplitude.",
    ),
)  # fmt: skip
def _ripple_limited(result: SimulationResult, ripple_limit: float) -> float:
    rmse = result.metrics["rmse_cartesian"][0]
    return rmse * max(1.0, result.metrics["chattering_max"][0] / ripple_limit)


@_entry(
    "rmse_cartesian_ripple_weighted", "m",
    "The Cartesian RMSE plus ripple_weight times the worst joint's torque ripple "
    "chattering_max: a position error and a torque ripple traded at a stated rate.",
    ripple_weight=CostParameter(
        unit="m/(N m)", default=1e-5, minimum=0.0,
        description="1 N m of ripple per period weighs as 0.01 mm of RMSE, about half the "
        "tuned controllers' Case I RMSE on the ideal plant.",
    ),
)  # fmt: skip
def _ripple_weighted(result: SimulationResult, ripple_weight: float) -> float:
    metrics = result.metrics
    return metrics["rmse_cartesian"][0] + ripple_weight * metrics["chattering_max"][0]


@_entry(
    "rmse_cartesian_saturation_penalised", "m",
    "The Cartesian RMSE times 1 + s, s the fraction of control periods in torque saturation: "
    "the RMSE under a drive's torque limit (model.conditions) that does not reward a tuning "
    "leaning on the limit. Without a limit it is the Cartesian RMSE.",
)  # fmt: skip
def _saturation_penalised(result: SimulationResult) -> float:
    metrics = result.metrics
    return metrics["rmse_cartesian"][0] * (1.0 + metrics["saturated_fraction"][0])


#: The cost whose parameters are the drive's bounds (scenarios.toml), the one realizability test.
REALIZABLE_COST = "rmse_cartesian_realizable"
#: The cost of an unrealizable rollout is this plus its violation: above any realizable
#: rollout's RMSE (the workspace is about 0.1 m across), so a realizable candidate always ranks
#: first, and unrealizable ones rank by how far they break the bounds.
UNREALIZABLE_COST = 1.0  # m


_DRIVE = "The bounds of the drive of scenarios.toml's conditions (see its [cost.NAME] table): "


def _drive_bounds(ripple_limit: float, saturation_limit: float, rms_torque_limit: float):
    return HardBounds(ripple_limit, rms_torque_limit, saturation_limit)


@_entry(
    REALIZABLE_COST, "m",
    "The Cartesian RMSE of a rollout a drive can follow: every joint's torque change per "
    "period within ripple_limit, its RMS torque within rms_torque_limit, at most "
    "saturation_limit of the periods at the torque limit. A bound is a constraint, decided "
    "at the first period that certainly breaks one: an unrealizable rollout costs "
    "UNREALIZABLE_COST (1 m) plus the violation certain at that period, so it ranks after "
    "every realizable one and by how far it breaks the bounds.",
    hard_bounds=_drive_bounds,
    ripple_limit=CostParameter(
        "N m", 0.34, _DRIVE + "the largest torque change per period whose unmodelled lag in "
        "a winding of electrical time constant 0.525 ms stays within a tenth of the "
        "continuous torque.", minimum=0.0, open_minimum=True),
    saturation_limit=CostParameter(
        "1", 0.01, _DRIVE + "the share of periods a controller may spend at the torque limit: "
        "a transient reserve, not an operating point.", minimum=0.0, maximum=1.0),
    rms_torque_limit=CostParameter(
        "N m", 1.30, _DRIVE + "the motor's nominal (continuous, thermal) torque at the joint.",
        minimum=0.0, open_minimum=True),
)  # fmt: skip
def _realizable(result: SimulationResult, ripple_limit: float, saturation_limit: float,
                rms_torque_limit: float) -> float:  # fmt: skip
    # Reached only by a rollout no period of which certainly broke a bound (evaluate):
    # what remains is the rounding of the RMS at its bound, decided on the whole rollout.
    violation = realizability_violation(result.metrics, ripple_limit, saturation_limit,
                                        rms_torque_limit)  # fmt: skip
    if violation > 0:
        return UNREALIZABLE_COST + violation
    return result.metrics["rmse_cartesian"][0]


@_entry("rmse_joint", "rad", "The RMSE of the three active joint angles.")
def _rmse_joint(result: SimulationResult) -> float:
    return result.metrics["rmse_joint"][0]


@_entry("ise", "m^2 s", "The integral of the squared Cartesian error.")
def _ise(result: SimulationResult) -> float:
    return result.metrics["ise"][0]


@_entry("iae", "m s", "The integral of the absolute Cartesian error.")
def _iae(result: SimulationResult) -> float:
    return result.metrics["iae"][0]


@_entry("itae", "m s^2", "The integral of the time-weighted absolute Cartesian error.")
def _itae(result: SimulationResult) -> float:
    return result.metrics["itae"][0]


def _registered(name: str) -> Cost:
    if name not in COSTS:
        raise ValueError(f"unknown cost {name!r}; choose from {list(COSTS)}")
    return COSTS[name]


def evaluate(
    result: SimulationResult, name: str, parameters: Mapping[str, Any] | None = None
) -> float:
    """Tuning cost of one rollout, +inf if it is infeasible.

    Parameters
    ----------
    result : SimulationResult
        One rollout.
    name : str
        A key of :data:`COSTS`.
    parameters : Mapping, optional
        The cost's parameters (``TuningSettings.cost_parameters(name)``, the scenario file's
        ``[cost.NAME]``); a parameter left out takes its documented default.

    Returns
    -------
    float
        The cost, in the unit ``COSTS[name].unit``. A cost with hard bounds is decided at the
        first period that breaks one, before and whatever the rest of the rollout (a failure
        after it included); +inf for an infeasible rollout otherwise.

    Raises
    ------
    ValueError
        For an unknown cost, an unknown parameter or a value outside its limits, and for a
        cost without hard bounds asked of a rollout that stopped at one.
    """
    entry = _registered(name)
    values = entry.resolve(parameters)
    if entry.hard_bounds is not None:
        violation = violation_at_breach(result, entry.hard_bounds(**values))
        if violation is not None:
            return UNREALIZABLE_COST + violation
    if not result.feasible:
        return math.inf
    if result.stopped_at is not None:
        raise ValueError(f"the cost {name!r} has no hard bounds: it needs whole rollouts, "
                         f"and this one stopped at period {result.stopped_at}")  # fmt: skip
    return float(entry.function(result, **values))


def batch_costs(
    simulator: ClosedLoopSimulator,
    gains: np.ndarray,
    name: str,
    parameters: Mapping[str, Any] | None = None,
    n_threads: int | None = None,
) -> np.ndarray:
    """The tuning cost of one rollout per gain vector, each rollout only as long as it must be.

    A cost with hard bounds lets each rollout stop at the first period that breaks one;
    the costs are the same numbers as :func:`evaluate` of the whole rollouts.

    Parameters
    ----------
    simulator : model.simulation.ClosedLoopSimulator
        The closed loop.
    gains : numpy.ndarray, shape (n, n_gains)
        One gain vector per row.
    name : str
        A key of :data:`COSTS`.
    parameters : Mapping, optional
        The cost's parameters (default: its documented defaults).
    n_threads : int, optional
        Worker threads of the batch (the costs do not depend on it).

    Returns
    -------
    numpy.ndarray, shape (n,)
        The costs, in the unit ``COSTS[name].unit``.
    """
    entry = _registered(name)
    values = entry.resolve(parameters)
    bounds = entry.hard_bounds(**values) if entry.hard_bounds is not None else None
    results = simulator.simulate_batch(gains, n_threads=n_threads, bounds=bounds)
    return np.array([evaluate(result, name, values) for result in results], dtype=float)


def parse_costs(tables: Any, where: str) -> dict[str, dict[str, float]]:
    """Validate the ``[cost.NAME]`` tables of a scenario file, naming the table and key at fault.

    Parameters
    ----------
    tables : dict or None
        The top-level ``cost`` table as ``tomllib`` parsed it (None: the file has none).
    where : str
        The file, for error messages.

    Returns
    -------
    dict of str to dict of str to float
        ``{cost: {parameter: value}}`` for every registered cost that has parameters,
        complete: a parameter the file does not set at its documented default.

    Raises
    ------
    ValueError
        For a ``cost`` that is not a table of tables, an unknown cost, an unknown parameter
        or a value outside its limits.
    """
    tables = {} if tables is None else tables
    if not isinstance(tables, dict):
        raise ValueError(f"{where}: [cost] must hold [cost.NAME] tables, got {tables!r}")
    for name, table in tables.items():
        at = f"{where} [cost.{name}]"
        if name not in COSTS:
            raise ValueError(f"{at}: unknown cost {name!r}; registered: {list(COSTS)}")
        if not isinstance(table, dict):
            raise ValueError(f"{at}: must be a table of parameters, got {table!r}")
    resolved = {name: entry.resolve(tables.get(name, {}), f"{where} [cost.{name}]")
                for name, entry in COSTS.items()}  # fmt: skip
    return {name: values for name, values in resolved.items() if values}
