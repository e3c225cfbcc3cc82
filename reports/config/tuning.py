"""The tuning settings: the ``[tuning]`` and ``[cost.NAME]`` tables of a scenario file, checked."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from reports.config.costs import COSTS, parse_costs
from reports.config.strict import number, require

__all__ = ["TuningSettings", "parse_tuning"]


@dataclass(frozen=True)
class TuningSettings:
    """Settings of the tuning stage (the ``[tuning]`` and ``[cost.NAME]`` tables of the file).

    Parameters
    ----------
    optimizer : str
        The default optimizer, a key of :data:`reports.optimizers.OPTIMIZERS`.
    budget : int
        Cost evaluations of one tuning, the same for every optimizer.
    quick_budget : int
        The budget of ``make report QUICK=1``.
    lower_bound, upper_bound : float
        The box of every gain (the paper: 0.01 and 50).
    cost : str
        The tuning cost, a key of :data:`COSTS`.
    seed : int
        The optimizer's seed.
    optimizers : dict
        Each optimizer's own settings, ``{name: {setting: value}}`` (``[tuning.sso]`` ...);
        the keys ``quick_*`` replace their namesakes under ``--quick``.
    costs : dict
        Each cost's parameters, ``{cost: {parameter: value}}`` in the units of its entry of
        :data:`COSTS` (``[cost.NAME]`` of the file, each parameter the file leaves out at its
        documented default), for every registered cost that has parameters.
    """

    optimizer: str
    budget: int
    quick_budget: int
    lower_bound: float
    upper_bound: float
    cost: str
    seed: int
    optimizers: dict[str, dict[str, Any]]
    costs: dict[str, dict[str, float]]

    def cost_parameters(self, name: str) -> dict[str, float]:
        """Return the configured parameters of cost ``name`` (``{}`` for a cost without any).

        Parameters
        ----------
        name : str
            A key of :data:`COSTS`.

        Returns
        -------
        dict of str to float
            Complete: what :func:`reports.config.costs.evaluate` takes for this cost.

        Raises
        ------
        ValueError
            For an unknown cost.
        """
        if name not in COSTS:
            raise ValueError(f"unknown cost {name!r}; choose from {list(COSTS)}")
        return COSTS[name].resolve(self.costs.get(name, {}))

    @property
    def bounds(self) -> tuple[float, float]:
        """The box ``(lower_bound, upper_bound)`` of every gain."""
        return (self.lower_bound, self.upper_bound)

    def optimizer_settings(self, name: str, *, quick: bool = False) -> dict[str, Any]:
        """Return the configured settings of optimizer ``name`` (the quick ones if asked).

        Parameters
        ----------
        name : str
            Optimizer name.
        quick : bool
            Replace each setting by its ``quick_`` namesake where one is configured.
        """
        table = dict(self.optimizers.get(name, {}))
        plain = {k: v for k, v in table.items() if not k.startswith("quick_")}
        if quick:
            plain.update({k[len("quick_"):]: v for k, v in table.items()
                          if k.startswith("quick_")})  # fmt: skip
        return plain


def parse_tuning(table: dict, where: str, costs: Any = None) -> TuningSettings:
    """Validate the ``[tuning]`` and ``[cost.NAME]`` tables of a scenario file, naming the key.

    Parameters
    ----------
    table : dict
        The ``[tuning]`` table as ``tomllib`` parsed it.
    where : str
        The file, for error messages.
    costs : dict, optional
        The top-level ``cost`` table (its ``[cost.NAME]`` tables); None: every cost's
        parameters at their defaults (:func:`reports.config.costs.parse_costs`).

    Returns
    -------
    TuningSettings
    """
    at = f"{where} [tuning]"
    known = {f.name for f in dataclasses.fields(TuningSettings)} - {"optimizers", "costs"}
    optimizers = {k: v for k, v in table.items() if isinstance(v, dict)}
    unknown = sorted(set(table) - known - set(optimizers))
    if unknown:
        moved = [k for k in unknown if any(k in c.parameters for c in COSTS.values())]
        hint = f" (a cost's parameter, such as {moved[0]}, belongs in [cost.NAME])" if moved else ""
        raise ValueError(f"{at}: unknown key(s) {unknown}; valid: {sorted(known)}{hint}")
    tuning = TuningSettings(
        optimizer=str(require(table, "optimizer", at)),
        budget=int(number(table, "budget", at, integer=True)),
        quick_budget=int(number(table, "quick_budget", at, integer=True)),
        lower_bound=float(number(table, "lower_bound", at)),
        upper_bound=float(number(table, "upper_bound", at)),
        cost=str(require(table, "cost", at)),
        seed=int(number(table, "seed", at, integer=True)),
        optimizers=optimizers,
        costs=parse_costs(costs, where),
    )
    if tuning.budget < 1 or tuning.quick_budget < 1:
        raise ValueError(f"{at}: budget and quick_budget must be at least 1")
    if not 0 <= tuning.lower_bound < tuning.upper_bound:
        raise ValueError(f"{at}: need 0 <= lower_bound < upper_bound, got {tuning.bounds}")
    if tuning.seed < 0:
        raise ValueError(f"{at}: seed must be >= 0, got {tuning.seed}")
    if tuning.cost not in COSTS:
        raise ValueError(f"{at}: unknown cost {tuning.cost!r}; choose from {list(COSTS)}")
    return tuning
