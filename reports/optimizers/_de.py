"""Differential evolution: ``scipy.optimize.differential_evolution`` under a budget."""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np

from ._base import Optimizer, box
from ._budget import _Budget
from ._settings import set_fields, setting_float, setting_int

DE_STRATEGIES = (
    "best1bin", "best1exp", "rand1bin", "rand1exp", "rand2bin", "rand2exp", "randtobest1bin",
    "randtobest1exp", "currenttobest1bin", "currenttobest1exp", "best2exp", "best2bin",
)  # fmt: skip


@dataclass(frozen=True)
class DESettings:
    """Settings of ``scipy.optimize.differential_evolution``.

    Attributes
    ----------
    popsize : int
        Population-size *multiplier*: scipy's population is ``max(5, popsize * d)`` points
        (135 for the 9 gains at the default 15), all evaluated in each generation.
    mutation : tuple of float
        Dithering range (min, max) of the differential weight, in [0, 2).
    recombination : float
        Crossover probability, in [0, 1].
    strategy : str
        Scipy's mutation strategy, e.g. ``"best1bin"``.
    """

    popsize: int = 15
    mutation: tuple[float, float] = (0.5, 1.0)
    recombination: float = 0.7
    strategy: str = "best1bin"

    def __post_init__(self) -> None:
        m = self.mutation
        if isinstance(m, str) or not hasattr(m, "__len__") or len(m) != 2:
            raise ValueError(f"de.mutation must be a pair (min, max), got {m!r}")
        m = tuple(setting_float("de", "mutation", v, 0.0, 2.0, "h") for v in m)
        if m[0] > m[1]:
            raise ValueError(f"de.mutation must have min <= max, got {m}")
        if self.strategy not in DE_STRATEGIES:
            raise ValueError(f"de.strategy must be one of {DE_STRATEGIES}, got {self.strategy!r}")
        set_fields(
            self,
            popsize=setting_int("de", "popsize", self.popsize, 1),
            mutation=m,
            recombination=setting_float("de", "recombination", self.recombination, 0.0, 1.0),
        )


class DifferentialEvolution(Optimizer):
    """``scipy.optimize.differential_evolution``, vectorized with deferred updating.

    Bounded, Latin-hypercube initial population, no polishing, ``tol = atol = 0`` and
    ``maxiter`` large, so only the budget stops it; if it still converges (all population
    costs equal, e.g. on a plateau) it is restarted with a seed spawned from ``seed``.
    """

    name, label, settings, order = "de", "DE", DESettings, 20
    extra, modules = "optimizers", ("scipy",)
    small, small_flat = {"popsize": 3}, {"popsize": 1}

    def _search(self, b: _Budget, s: DESettings, seed: int) -> str | None:
        from scipy.optimize import differential_evolution

        # scipy >= 1.15 takes ``rng`` (and deprecates ``seed``); older versions only ``seed``.
        key = "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"
        spawner, run_seed = np.random.SeedSequence(seed), np.random.SeedSequence(seed)
        while True:
            before, b.first_batch_is_iteration = b.nfev, True
            differential_evolution(
                lambda xt: b.evaluate(xt.T), box(b), strategy=s.strategy,
                maxiter=b.budget, popsize=s.popsize, tol=0, atol=0, mutation=s.mutation,
                recombination=s.recombination, callback=lambda *_a, **_k: b.end_iteration(),
                polish=False, init="latinhypercube", updating="deferred", vectorized=True,
                **{key: np.random.default_rng(run_seed)},
            )  # fmt: skip
            if not b.remaining:
                return None
            b.restart(before)
            run_seed = spawner.spawn(1)[0]


OPTIMIZER = DifferentialEvolution()
