"""The four registered optimizers: their settings and the adapters that drive them."""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import numpy as np

import sso

from ._base import Optimizer
from ._budget import _Budget, check_int

DE_STRATEGIES = (
    "best1bin", "best1exp", "rand1bin", "rand1exp", "rand2bin", "rand2exp", "randtobest1bin",
    "randtobest1exp", "currenttobest1bin", "currenttobest1exp", "best2exp", "best2bin",
)  # fmt: skip


def _setting_int(owner: str, name: str, value: Any, minimum: int, optional: bool = False) -> Any:
    if optional and value is None:
        return None
    try:
        return check_int(f"{owner}.{name}", value, minimum)
    except TypeError as exc:
        raise ValueError(f"{exc}{' or None' if optional else ''}") from None


def _setting_float(
    owner: str, name: str, value: Any, lo: float, hi: float, opens: str = ""
) -> float:
    """``opens`` holds "l" and/or "h" for an open lower / upper end of the interval."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{owner}.{name} must be a real number, got {value!r}")
    v = float(value)
    above = v > lo if "l" in opens else v >= lo
    below = v < hi if "h" in opens else v <= hi
    if not (above and below):
        interval = f"{'(' if 'l' in opens else '['}{lo}, {hi}{')' if 'h' in opens else ']'}"
        raise ValueError(f"{owner}.{name} must be in {interval}, got {v}")
    return v


def _set(obj: Any, **values: Any) -> None:
    for key, value in values.items():
        object.__setattr__(obj, key, value)


#: sso.minimize's own defaults (the paper's N = 30 and Cuevas et al.'s PF = 0.7), stated there.
_SSO_DEFAULTS = inspect.signature(sso.minimize).parameters


@dataclass(frozen=True)
class SSOSettings:
    """Settings of :func:`sso.minimize` under a budget.

    Attributes
    ----------
    n_spiders : int
        Population size N (paper: 30), at least 2; also the smallest budget.
    pf : float
        Probability of the attraction move of a female, in [0, 1] (paper: 0.7).
    n_iterations : int or None
        None: iterate until the budget is spent.  An int caps the iterations as well (the
        paper's "30 spiders x 30 iterations"): SSO may then end below the budget and is not
        restarted.
    """

    n_spiders: int = _SSO_DEFAULTS["n_spiders"].default
    pf: float = _SSO_DEFAULTS["pf"].default
    n_iterations: int | None = None

    def __post_init__(self) -> None:
        _set(
            self,
            n_spiders=_setting_int("sso", "n_spiders", self.n_spiders, 2),
            pf=_setting_float("sso", "pf", self.pf, 0.0, 1.0),
            n_iterations=_setting_int("sso", "n_iterations", self.n_iterations, 0, True),
        )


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
        m = tuple(_setting_float("de", "mutation", v, 0.0, 2.0, "h") for v in m)
        if m[0] > m[1]:
            raise ValueError(f"de.mutation must have min <= max, got {m}")
        if self.strategy not in DE_STRATEGIES:
            raise ValueError(f"de.strategy must be one of {DE_STRATEGIES}, got {self.strategy!r}")
        _set(
            self,
            popsize=_setting_int("de", "popsize", self.popsize, 1),
            mutation=m,
            recombination=_setting_float("de", "recombination", self.recombination, 0.0, 1.0),
        )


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
        _set(
            self,
            sigma0=_setting_float("cmaes", "sigma0", self.sigma0, 0.0, 1.0, "l"),
            popsize=_setting_int("cmaes", "popsize", self.popsize, 2, True),
        )


@dataclass(frozen=True)
class RandomSettings:
    """Settings of uniform random search.

    Attributes
    ----------
    batch_size : int
        Points drawn and evaluated per iteration, at least 1.
    """

    batch_size: int = 30

    def __post_init__(self) -> None:
        _set(self, batch_size=_setting_int("random", "batch_size", self.batch_size, 1))


def _bounds(b: _Budget) -> list[tuple[float, float]]:
    return [(float(lo), float(hi)) for lo, hi in zip(b.lower, b.upper, strict=True)]


class SSO(Optimizer):
    """Social Spider Optimization, :func:`sso.minimize` (vectorized, seeded with ``seed``).

    Iteration 0 is the initial population; each further iteration is SSO's (moves, then
    broods).  With ``n_iterations`` set and a budget SSO does not reach, the run is
    bit-identical to calling ``sso.minimize`` directly with the same settings and seed.
    """

    name, label, settings = "sso", "SSO", SSOSettings

    def min_budget(self, settings: Any = None) -> int:
        """Smallest budget: one initial population, ``n_spiders`` evaluations.

        Parameters
        ----------
        settings : SSOSettings, dict or None
            The settings (None: the defaults).

        Returns
        -------
        int
            ``n_spiders``.
        """
        return int(self.parse_settings(settings).n_spiders)

    def _search(self, b: _Budget, s: SSOSettings, seed: int) -> str | None:
        b.first_batch_is_iteration = True
        cap = s.n_iterations
        sso.minimize(
            b.evaluate, _bounds(b), n_spiders=s.n_spiders, pf=s.pf, seed=seed, vectorized=True,
            n_iterations=b.budget if cap is None else cap, reraise=True,
            callback=lambda _info: b.end_iteration(),
        )  # fmt: skip
        if b.remaining:  # only with a cap: SSO never stops on its own otherwise
            return (
                f"SSO completed its n_iterations = {cap} iterations (a deliberate cap, not "
                f"restarted): {b.nfev} of {b.budget} evaluations spent."
            )
        return None


class DifferentialEvolution(Optimizer):
    """``scipy.optimize.differential_evolution``, vectorized with deferred updating.

    Bounded, Latin-hypercube initial population, no polishing, ``tol = atol = 0`` and
    ``maxiter`` large, so only the budget stops it; if it still converges (all population
    costs equal, e.g. on a plateau) it is restarted with a seed spawned from ``seed``.
    """

    name, label, settings = "de", "DE", DESettings

    def _search(self, b: _Budget, s: DESettings, seed: int) -> str | None:
        from scipy.optimize import differential_evolution

        # scipy >= 1.15 takes ``rng`` (and deprecates ``seed``); older versions only ``seed``.
        key = "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"
        spawner, run_seed = np.random.SeedSequence(seed), np.random.SeedSequence(seed)
        while True:
            before, b.first_batch_is_iteration = b.nfev, True
            differential_evolution(
                lambda xt: b.evaluate(xt.T), _bounds(b), strategy=s.strategy,
                maxiter=b.budget, popsize=s.popsize, tol=0, atol=0, mutation=s.mutation,
                recombination=s.recombination, callback=lambda *_a, **_k: b.end_iteration(),
                polish=False, init="latinhypercube", updating="deferred", vectorized=True,
                **{key: np.random.default_rng(run_seed)},
            )  # fmt: skip
            if not b.remaining:
                return None
            b.restart(before)
            run_seed = spawner.spawn(1)[0]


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

    name, label, settings = "cmaes", "CMA-ES", CMAESSettings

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


class RandomSearch(Optimizer):
    """Uniform random search: batches of ``batch_size`` points from ``default_rng(seed)``."""

    name, label, settings = "random", "random search", RandomSettings

    def _search(self, b: _Budget, s: RandomSettings, seed: int) -> str | None:
        rng = np.random.default_rng(seed)
        while True:
            b.evaluate(b.lower + rng.random((s.batch_size, b.dim)) * (b.upper - b.lower))
            b.end_iteration()
