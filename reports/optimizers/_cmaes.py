"""CMA-ES of the ``cma`` package under a budget, in the box mapped to the unit cube."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._base import Optimizer
from ._budget import _Budget
from ._settings import set_fields, setting_float, setting_int


@dataclass(frozen=True)
class CMAESSettings:
    """Settings of the ``cma`` package's CMA-ES, run in the box mapped to the unit cube.

    Attributes
    ----------
    sigma0 : float
        Initial step size in the unit cube (a fraction of each variable's range), in (0, 1].
    popsize : int or None
        Points per generation, at least 2 (None: cma's ``4 + int(3 ln d)``, 10 for d = 9).
    """

    sigma0: float = 0.3
    popsize: int | None = None

    def __post_init__(self) -> None:
        set_fields(
            self,
            sigma0=setting_float("cmaes", "sigma0", self.sigma0, 0.0, 1.0, "l"),
            popsize=setting_int("cmaes", "popsize", self.popsize, 2, True),
        )


class _GlobalRandomState:
    """Gives cma, which draws from ``numpy.random``'s global state, a private one."""

    def __init__(self) -> None:
        self.state: Any = None

    def __enter__(self) -> None:
        self.saved = np.random.get_state()
        if self.state is not None:
            np.random.set_state(self.state)

    def __exit__(self, *exc: object) -> None:
        self.state = np.random.get_state()
        np.random.set_state(self.saved)


class CMAES(Optimizer):
    """CMA-ES of the ``cma`` package, ask/tell, one generation per batch.

    Runs in the box mapped to the unit cube ``[0, 1]^d`` (option ``bounds=[0, 1]``, cma's
    ``BoundTransform``) from its centre, writes no files, and draws from a private copy of
    numpy's global random state seeded with a positive int derived from ``seed``.  When
    ``es.stop()`` fires before the budget it restarts (same popsize, spawned seed).
    """

    name, label, settings, order = "cmaes", "CMA-ES", CMAESSettings, 30
    extra, modules = "optimizers", ("cma",)
    small, small_flat = {"popsize": 8}, {"popsize": 5}

    def _search(self, b: _Budget, s: CMAESSettings, seed: int) -> str | None:
        import cma

        spawner, run_seed = np.random.SeedSequence(seed), np.random.SeedSequence(seed)
        rng_state, span = _GlobalRandomState(), b.upper - b.lower
        while True:
            before = b.nfev
            opts: dict[str, Any] = {
                "bounds": [0.0, 1.0], "verbose": -9, "verb_log": 0, "verb_disp": 0,
                "seed": int(run_seed.generate_state(1)[0]) % (2**31 - 2) + 1,  # 0 = time
            }  # fmt: skip
            if s.popsize is not None:
                opts["popsize"] = s.popsize
            with rng_state:
                es = cma.CMAEvolutionStrategy(np.full(b.dim, 0.5), s.sigma0, opts)
            while True:
                with rng_state:
                    if es.stop():
                        break
                    solutions = es.ask()
                f = b.evaluate(b.lower + np.array(solutions) * span)
                with rng_state:
                    es.tell(solutions, f.tolist())
                b.end_iteration()
            if not b.remaining:
                return None
            b.restart(before)
            run_seed = spawner.spawn(1)[0]


OPTIMIZER = CMAES()
