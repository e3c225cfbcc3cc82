"""The tuning settings: the ``[tuning]`` table of the scenario file, checked."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from reports.config.costs import COSTS
from reports.config.strict import number, require

__all__ = ["TuningSettings", "parse_tuning"]


@dataclass(frozen=True)
class TuningSettings:
    """Settings of the tuning stage (the ``[tuning]`` table of the scenario file).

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
    ripple_limit : float
        Torque ripple limit of the ripple-limited cost, N m.
    ripple_weight : float
        Weight of the torque ripple in the ripple-weighted cost, m per N m.
    optimizers : dict
        Each optimizer's own settings, ``{name: {setting: value}}`` (``[tuning.sso]`` ...);
        the keys ``quick_*`` replace their namesakes under ``--quick``.
    """

    optimizer: str
    budget: int
    quick_budget: int
    lower_bound: float
    upper_bound: float
    cost: str
    seed: int
    ripple_limit: float
    ripple_weight: float
    optimizers: dict[str, dict[str, Any]]

    @property
    def cost_options(self) -> dict[str, float]:
        """The settings every cost may need, as keywords of :func:`cost`."""
        return {"ripple_limit": self.ripple_limit, "ripple_weight": self.ripple_weight}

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


def parse_tuning(table: dict, where: str) -> TuningSettings:
    """Validate the ``[tuning]`` table of a scenario file, naming the key at fault.

    Parameters
    ----------
    table : dict
        The ``[tuning]`` table as ``tomllib`` parsed it.
    where : str
        The file, for error messages.

    Returns
    -------
    TuningSettings
    """
    at = f"{where} [tuning]"
    known = {f.name for f in dataclasses.fields(TuningSettings)} - {"optimizers"}
    optimizers = {k: v for k, v in table.items() if isinstance(v, dict)}
    unknown = sorted(set(table) - known - set(optimizers))
    if unknown:
        raise ValueError(f"{at}: unknown key(s) {unknown}; valid: {sorted(known)}")
    tuning = TuningSettings(
        optimizer=str(require(table, "optimizer", at)),
        budget=int(number(table, "budget", at, integer=True)),
        quick_budget=int(number(table, "quick_budget", at, integer=True)),
        lower_bound=float(number(table, "lower_bound", at)),
        upper_bound=float(number(table, "upper_bound", at)),
        cost=str(require(table, "cost", at)),
        seed=int(number(table, "seed", at, integer=True)),
        ripple_limit=float(number(table, "ripple_limit", at)),
        ripple_weight=float(number(table, "ripple_weight", at)),
        optimizers=optimizers,
    )
    if tuning.budget < 1 or tuning.quick_budget < 1:
        raise ValueError(f"{at}: budget and quick_budget must be at least 1")
    if not 0 <= tuning.lower_bound < tuning.upper_bound:
        raise ValueError(f"{at}: need 0 <= lower_bound < upper_bound, got {tuning.bounds}")
    if not tuning.ripple_limit > 0:
        raise ValueError(f"{at}: ripple_limit must be > 0 N m, got {tuning.ripple_limit}")
    if not tuning.ripple_weight >= 0:
        raise ValueError(f"{at}: ripple_weight must be >= 0 m/(N m), got {tuning.ripple_weight}")
    if tuning.seed < 0:
        raise ValueError(f"{at}: seed must be >= 0, got {tuning.seed}")
    if tuning.cost not in COSTS:
        raise ValueError(f"{at}: unknown cost {tuning.cost!r}; choose from {list(COSTS)}")
    return tuning
