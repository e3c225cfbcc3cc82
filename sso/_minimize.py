"""The driver of Social Spider Optimization: :func:`minimize`."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _checkpoint, _core
from ._evaluate import Evaluator
from ._result import STATUS_MESSAGES, IntermediateResult, SSOHistory, SSOResult, _frozen

FloatArray = NDArray[np.float64]

Boundary = Literal["clip", "reflect"]
Distance = Literal["normalized", "raw"]


@dataclass(frozen=True)
class Settings:
    """Validated settings of one run of :func:`minimize` (internal: it takes keywords).

    Attributes
    ----------
    lower, upper : tuple of float
        The box.
    n_spiders : int
        Population size ``N``.
    n_iterations : int
        Maximum number of iterations.
    pf : float
        Probability of the attraction move of a female.
    max_nfev : int or None
        Evaluation budget.
    f_target : float or None
        Stop once a cost at or below this is found.
    boundary : {"clip", "reflect"}
        How moved positions are brought back into the box.
    distance : {"normalized", "raw"}
        Space in which distances and the mating radius are measured.
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    n_spiders: int = 30
    n_iterations: int = 30
    pf: float = 0.7
    max_nfev: int | None = None
    f_target: float | None = None
    boundary: Boundary = "clip"
    distance: Distance = "normalized"

    @property
    def dim(self) -> int:
        """Number of variables ``d``."""
        return len(self.lower)

    def signature(self) -> dict[str, Any]:
        """Return the settings that a checkpoint must share with the run resuming it."""
        return {
            "lower": self.lower,
            "upper": self.upper,
            "n_spiders": self.n_spiders,
            "pf": self.pf,
            "boundary": self.boundary,
            "distance": self.distance,
        }


def _parse_bounds(bounds: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if hasattr(bounds, "lb") and hasattr(bounds, "ub"):  # e.g. scipy.optimize.Bounds
        lb = np.atleast_1d(np.asarray(bounds.lb, dtype=float))
        ub = np.atleast_1d(np.asarray(bounds.ub, dtype=float))
        if lb.shape != ub.shape or lb.ndim != 1:
            raise ValueError("bounds.lb and bounds.ub must be 1-D and of equal length")
        arr = np.stack([lb, ub], axis=1)
    else:
        try:
            arr = np.asarray(bounds, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                "bounds must be a sequence of (low, high) pairs or an array of shape (d, 2)"
            ) from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(
            "bounds must be a sequence of (low, high) pairs or an array of shape (d, 2), "
            f"got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("bounds must be finite")
    bad = np.flatnonzero(arr[:, 0] >= arr[:, 1])
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"bounds must have low < high; variable {i} has ({arr[i, 0]}, {arr[i, 1]})"
        )
    with np.errstate(over="ignore"):
        span = arr[:, 1] - arr[:, 0]
    bad = np.flatnonzero(~np.isfinite(span))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"bounds of variable {i}, ({arr[i, 0]}, {arr[i, 1]}), have a span high - low that "
            f"overflows to {span[i]}: the span must be finite (below {np.finfo(float).max:.4g})"
        )
    return tuple(map(float, arr[:, 0])), tuple(map(float, arr[:, 1]))


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


@dataclass
class _State:
    """Mutable state of a run; everything needed to resume it exactly."""

    x: FloatArray
    j: FloatArray
    n_f: int
    rng: np.random.Generator
    nit: int = 0
    nfev: int = 0
    n_failed: int = 0
    best_x: FloatArray | None = None
    best_f: float = math.inf
    h_x: list[FloatArray] = field(default_factory=list)
    h_f: list[FloatArray] = field(default_factory=list)
    h_it: list[int] = field(default_factory=list)
    h_n: list[int] = field(default_factory=list)
    h_failed: list[NDArray[np.bool_]] = field(default_factory=list)
    h_brood: list[bool] = field(default_factory=list)
    best_hist: list[float] = field(default_factory=list)
    nfev_hist: list[int] = field(default_factory=list)

    def record(self, x: FloatArray, f: FloatArray, failed: NDArray[np.bool_], brood: bool) -> None:
        """Account for a batch of evaluations."""
        n = x.shape[0]
        if n == 0:
            return
        self.nfev += n
        self.n_failed += int(np.count_nonzero(failed))
        self.h_x.append(x.copy())
        self.h_f.append(f.copy())
        self.h_failed.append(failed.copy())
        self.h_it.append(self.nit)
        self.h_n.append(n)
        self.h_brood.append(brood)
        k = int(np.argmin(f))
        if f[k] < self.best_f:
            self.best_f = float(f[k])
            self.best_x = x[k].copy()

    def end_iteration(self) -> None:
        """Close the history of the current iteration."""
        self.best_hist.append(self.best_f)
        self.nfev_hist.append(self.nfev)

    def to_payload(self, signature: dict[str, Any]) -> dict[str, Any]:
        """Picklable representation (the generator as its bit-generator state)."""
        d = {k: v for k, v in self.__dict__.items() if k != "rng"}
        d["rng_state"] = self.rng.bit_generator.state
        d["rng_class"] = type(self.rng.bit_generator).__name__
        return {"signature": signature, "state": d}

    @classmethod
    def from_payload(cls, payload: dict[str, Any], settings: Settings) -> _State:
        """Inverse of :meth:`to_payload`.

        Raises
        ------
        ValueError
            If the state is not one that :meth:`to_payload` writes for ``settings``
            (missing or extra fields, an unknown generator, wrong shapes).
        """
        try:
            d = dict(payload["state"])
            name = d.pop("rng_class")
            bitgen_class = getattr(np.random, name, None) if isinstance(name, str) else None
            if not (
                isinstance(bitgen_class, type) and issubclass(bitgen_class, np.random.BitGenerator)
            ):
                raise ValueError(f"rng_class {name!r} is not a numpy BitGenerator")
            bitgen = bitgen_class()
            bitgen.state = d.pop("rng_state")
            state = cls(rng=np.random.Generator(bitgen), **d)
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f"{type(exc).__name__}: {exc}") from exc
        n, dim = settings.n_spiders, settings.dim
        x, j = np.asarray(state.x), np.asarray(state.j)
        if x.shape != (n, dim) or j.shape != (n,):
            raise ValueError(
                f"population of shape {x.shape} and costs of shape {j.shape}, expected "
                f"({n}, {dim}) and ({n},)"
            )
        if isinstance(state.n_f, bool) or not isinstance(state.n_f, (int, np.integer)):
            raise ValueError(f"n_f={state.n_f!r} is not an integer")
        if not 1 <= state.n_f < n:
            raise ValueError(f"n_f={state.n_f!r} is not a female count in [1, {n - 1}]")
        return state

    def history(self, dim: int) -> SSOHistory:
        """Assemble the history arrays."""
        if self.h_x:
            hx = np.concatenate(self.h_x)
            hf = np.concatenate(self.h_f)
            hfail = np.concatenate(self.h_failed)
        else:
            hx, hf, hfail = np.empty((0, dim)), np.empty(0), np.empty(0, dtype=bool)
        counts = np.asarray(self.h_n, dtype=np.int64)
        return SSOHistory(
            best_fun=_frozen(np.asarray(self.best_hist, dtype=float)),
            nfev=_frozen(np.asarray(self.nfev_hist, dtype=np.int64)),
            x=_frozen(hx),
            fun=_frozen(hf),
            iteration=_frozen(np.repeat(np.asarray(self.h_it, dtype=np.int64), counts)),
            failed=_frozen(hfail),
            brood=_frozen(np.repeat(np.asarray(self.h_brood, dtype=bool), counts)),
        )


class _Search:
    """One run: settings, evaluator and the state it advances."""

    def __init__(self, settings: Settings, evaluator: Evaluator) -> None:
        self.s = settings
        self.evaluate = evaluator
        self.lb = np.asarray(settings.lower)
        self.ub = np.asarray(settings.upper)
        self.span = self.ub - self.lb
        if settings.distance == "normalized":
            self.radius = 0.5  # eq. (53) in the unit cube: sum(1) / (2 d)
        else:
            self.radius = float(self.span.sum() / (2 * settings.dim))

    def dist_coords(self, x: FloatArray) -> FloatArray:
        """Coordinates in which distances are measured."""
        if self.s.distance == "normalized":
            return (x - self.lb) / self.span
        return x

    def into_box(self, x: FloatArray) -> FloatArray:
        """Bring moved positions back into the bounds (clip or reflect)."""
        if self.s.boundary == "reflect":
            t = np.mod((x - self.lb) / self.span, 2.0)
            t = np.where(t > 1.0, 2.0 - t, t)
            x = self.lb + t * self.span
        return np.clip(x, self.lb, self.ub)

    def initial(self, rng: np.random.Generator) -> _State:
        """Draw the sexes and the initial population and evaluate it (iteration 0)."""
        n, d = self.s.n_spiders, self.s.dim
        n_f = _core.female_count(n, float(rng.random()))
        x = self.lb + rng.random((n, d)) * self.span
        x = np.clip(x, self.lb, self.ub)
        j, failed = self.evaluate(x)
        state = _State(x=x, j=j, n_f=n_f, rng=rng)
        state.record(x, j, failed, brood=False)
        state.end_iteration()
        return state

    def step(self, st: _State) -> None:
        """One iteration: move, evaluate, mate, replace."""
        n, d = self.s.n_spiders, self.s.dim
        rng = st.rng
        st.nit += 1
        w = _core.weights(st.j)
        draws = rng.random((n, 4))
        noise = rng.random((n, d))
        x = _core.move(st.x, self.dist_coords(st.x), w, st.n_f, self.s.pf, draws, noise)
        x = self.into_box(x)
        j, failed = self.evaluate(x)
        st.record(x, j, failed, brood=False)
        st.x, st.j = x, j

        w = _core.weights(j)
        males = _core.dominant_males(w, st.n_f)
        if males.size:
            r = rng.random((males.size, d))
            sets = _core.mating_sets(self.dist_coords(x), st.n_f, males, self.radius)
            broods = [
                _core.brood(x, w, np.append(females, m), r[k])
                for k, (m, females) in enumerate(zip(males, sets, strict=True))
                if females.size
            ]
            if self.s.max_nfev is not None:
                broods = broods[: max(0, self.s.max_nfev - st.nfev)]
            if broods:
                xb = np.array(broods)
                jb, fb = self.evaluate(xb)
                st.record(xb, jb, fb, brood=True)
                xs, js = st.x.copy(), st.j.copy()
                for k in range(xb.shape[0]):
                    worst = int(np.argmax(js))
                    if jb[k] < js[worst]:
                        xs[worst] = xb[k]
                        js[worst] = jb[k]
                st.x, st.j = xs, js
        st.end_iteration()

    def stop_status(self, st: _State) -> int | None:
        """Status code if the run must stop before the next iteration, else None."""
        if self.s.f_target is not None and st.best_f <= self.s.f_target:
            return 1
        if st.nit >= self.s.n_iterations:
            return 0
        if self.s.max_nfev is not None and st.nfev + self.s.n_spiders > self.s.max_nfev:
            return 2
        return None


def minimize(
    fun: Callable[..., Any],
    bounds: Sequence[tuple[float, float]] | ArrayLike,
    *,
    args: tuple[Any, ...] = (),
    n_spiders: int = 30,
    n_iterations: int = 30,
    pf: float = 0.7,
    seed: int | np.random.SeedSequence | np.random.Generator | None = None,
    vectorized: bool = False,
    executor: Executor | None = None,
    callback: Callable[[IntermediateResult], Any] | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    progress: bool = False,
    max_nfev: int | None = None,
    f_target: float | None = None,
    reraise: bool = False,
    boundary: Boundary = "clip",
    distance: Distance = "normalized",
) -> SSOResult:
    """Minimise a function in a box with Social Spider Optimization.

    The algorithm is the one of Cuevas, Cienfuegos, Zaldivar and
    Perez-Cisneros, "A swarm optimization algorithm inspired in the behavior
    of the social-spider", Expert Systems with Applications 40 (2013)
    6374-6384, for minimisation, with the deviations listed in the Notes.
    Only the cost function is known to the optimizer.

    Parameters
    ----------
    fun : callable
        Cost ``fun(x, *args) -> float`` with ``x`` of shape (d,); with
        ``vectorized=True``, ``fun(X, *args) -> ndarray`` of shape (n,) for
        ``X`` of shape (n, d).  Each call gets a fresh copy of the positions.
    bounds : sequence of (low, high) pairs, array of shape (d, 2), or Bounds
        The box; finite with ``low < high`` in every variable (an object
        with ``lb`` and ``ub`` attributes, such as ``scipy.optimize.Bounds``,
        is accepted too).
    args : tuple, optional
        Extra positional arguments of ``fun``.
    n_spiders : int, optional
        Population size ``N`` (paper: 30), at least 2.
    n_iterations : int, optional
        Number of iterations (paper: 30).  Each iteration evaluates the
        ``N`` moved spiders in one batch, then the broods of the dominant
        males that found a mate in a second batch: ``N`` plus at most one
        evaluation per dominant male.  The initial population (iteration 0)
        costs ``N`` more evaluations.
    pf : float, optional
        Probability that a female makes the attraction move rather than the
        repulsion one (paper: 0.7), in [0, 1].
    seed : int, SeedSequence, Generator or None, optional
        Seed of the ``numpy.random.Generator`` that draws every random
        number; the same seed gives a bit-identical result.
    vectorized : bool, optional
        ``fun`` takes a whole batch (see ``fun``).  The batch is evaluated in
        one call; a call that raises makes the whole batch fail.
    executor : concurrent.futures.Executor, optional
        Evaluates the positions of a batch, one ``submit`` per position
        (e.g. a ``ProcessPoolExecutor``, or ``client.get_executor()`` of a
        Dask distributed client).  ``fun`` must then be picklable for process
        and cluster executors.  The result is identical to the plain run
        with the same seed.  Not combined with ``vectorized``.
    callback : callable, optional
        ``callback(intermediate_result)`` after every iteration (not after
        the initial population) with an :class:`IntermediateResult`;
        returning True stops the search (status 3).
    checkpoint : str or os.PathLike, optional
        File where the whole state (population, costs, generator state,
        history) is saved atomically (pickle written to a temporary file,
        then ``os.replace``) after the initial population and after every
        iteration.  If the file exists when ``minimize`` starts, the run
        resumes from it and ends with exactly the result an uninterrupted
        run would have given; bounds, ``n_spiders``, ``pf``, ``boundary``
        and ``distance`` must match (``seed`` is then ignored, the saved
        generator state is used; ``n_iterations``, ``max_nfev`` and
        ``f_target`` may differ, e.g. to extend a finished run).  A run
        stopped by the callback resumes where it stopped.
    progress : bool, optional
        Print a line per iteration on stderr: iteration, best cost,
        evaluations and evaluations per second.
    max_nfev : int, optional
        Evaluation budget, at least ``n_spiders``; never exceeded.  An
        iteration starts only if its ``N`` moves fit in what is left, and
        only as many broods as fit are evaluated, so ``nfev`` may end up to
        ``N - 1`` below the budget (status 2).
    f_target : float, optional
        Stop after the iteration in which a cost ``<= f_target`` is found
        (status 1).
    reraise : bool, optional
        Re-raise an exception from ``fun`` (for debugging) instead of
        counting it as a failed evaluation.
    boundary : {"clip", "reflect"}, optional
        How a position moved outside the box is brought back: ``"clip"``
        (default) sets each offending coordinate to the nearest bound;
        ``"reflect"`` mirrors it back into the box.
    distance : {"normalized", "raw"}, optional
        Space in which the distances of the vibrations and the mating radius
        are measured: ``"normalized"`` (default) the box mapped to the unit
        cube; ``"raw"`` the original coordinates, as printed in the article
        (kept to show why it fails on wide boxes; see Notes).

    Returns
    -------
    SSOResult
        ``x`` and ``fun`` of the best position ever evaluated, ``nfev``,
        ``nit``, ``n_failed``, ``success``, ``status``, ``message``, the
        final population and the :class:`SSOHistory`.

    Raises
    ------
    ValueError
        Before any evaluation, for bounds that are not finite, have
        ``low >= high`` or a span ``high - low`` that overflows (e.g.
        ``(-1e308, 1e308)``), ``n_spiders < 2`` and other invalid settings,
        a checkpoint made with other settings, or a checkpoint whose
        signature matches but whose state is corrupt (the message names the
        file); at the first evaluation, for a ``fun`` that returns a wrong
        shape.
    TypeError
        For a ``fun`` that returns something that is not a real number: a
        ``str``, ``bytes`` or other non-numeric object (even ``"1.0"``), or
        a complex number.

    Notes
    -----
    Per iteration: weights of the current population; females move
    (attraction with probability ``pf``, repulsion otherwise), males move
    (dominant towards the nearest female, the others towards the weighted
    mean of the males); the moved population is evaluated; dominant males
    mate with the females within the mating radius and each makes one
    brood, which replaces the worst spider (taking its index and sex) when
    it is better.  The result is the best position ever evaluated.

    Deviations from the article and decisions where it is silent:

    * **Minimisation weights.**  Eqs. (45)-(47) are written for
      maximisation; here ``w_i = (worst - J_i) / (worst - best)`` with
      ``best = min J`` and ``worst = max J`` over the current population, so
      ``w`` is in [0, 1].  When ``best == worst`` every spider weighs 1.
      A failed evaluation (NaN, inf, exception) has the worst cost: it is
      stored as ``+inf``, weighs 0, and never becomes the result.
    * **Normalised distances.**  The distances ``d_ij`` of the vibrations
      ``w_j exp(-d_ij^2)`` and the mating radius are measured in the box
      mapped to the unit cube (radius ``sum(1) / (2 d) = 0.5``); the moves
      themselves are made in the original coordinates, as printed.  With
      raw distances in the paper's box [0.01, 50]^9 the typical distance
      between spiders is about 60, ``exp(-3600)`` underflows to 0, every
      social term vanishes and the search degenerates to a random walk.
      ``distance="raw"`` restores the printed formula.
    * **Repulsion sign.**  The repulsion move is
      ``f - alpha Vibc (s_c - f) - beta Vibb (s_b - f) + delta (rand - 1/2)``
      as in the original article; the seed paper's eq. (51) prints a ``+``
      on the first term.  ``s_c`` is the nearest spider with a strictly
      larger weight (absent for the best spider, whose ``Vibc`` term is then
      0), ``s_b`` the best spider of the current population.
    * **Random numbers.**  ``alpha``, ``beta``, ``delta`` (and ``r_m``) are
      scalars drawn per spider and iteration, so each social term moves the
      spider along the line to its target; ``rand`` of the noise term is
      drawn per coordinate (a scalar would only move along the diagonal).
      The brood's roulette is drawn per coordinate (eq. 54).
    * **Bounds.**  Positions are clipped to the box by default (a gain at
      its bound stays reachable exactly); ``boundary="reflect"`` mirrors.
    * **Males.**  Dominant means weight strictly above the male median;
      when all males weigh 0 the non-dominant males move towards the plain
      mean of the males.
    * **Mating in batches.**  All broods of an iteration are made from the
      population after the moves and evaluated in one batch; they then
      replace, in the order of the males, the current worst spider when
      better (strict ``<``).  The article interleaves the evaluations.
    * **Iterations.**  The initial population is evaluated as iteration 0;
      ``n_iterations`` further iterations follow.

    Examples
    --------
    >>> import numpy as np
    >>> import sso
    >>> res = sso.minimize(lambda x: float(np.sum(x**2)), [(-5.0, 5.0)] * 3,
    ...                    n_iterations=40, seed=1)
    >>> bool(res.fun < 0.1), res.nit, bool(res.success)
    (True, 40, True)
    """
    lower, upper = _parse_bounds(bounds)
    n_spiders = _check_int("n_spiders", n_spiders, 2)
    n_iterations = _check_int("n_iterations", n_iterations, 0)
    try:
        pf = float(pf)
    except (TypeError, ValueError) as exc:
        raise TypeError("pf must be a real number") from exc
    if not 0.0 <= pf <= 1.0:
        raise ValueError(f"pf must be in [0, 1], got {pf}")
    if max_nfev is not None:
        max_nfev = _check_int("max_nfev", max_nfev, n_spiders)
    if f_target is not None:
        f_target = float(f_target)
        if math.isnan(f_target):
            raise ValueError("f_target must not be NaN")
    if boundary not in ("clip", "reflect"):
        raise ValueError(f"boundary must be 'clip' or 'reflect', got {boundary!r}")
    if distance not in ("normalized", "raw"):
        raise ValueError(f"distance must be 'normalized' or 'raw', got {distance!r}")
    if not callable(fun):
        raise TypeError("fun must be callable")
    if vectorized and executor is not None:
        raise ValueError(
            "vectorized=True and executor are exclusive: a vectorized fun evaluates the "
            "batch itself; pass one or the other"
        )
    if executor is not None and not isinstance(executor, Executor):
        if not hasattr(executor, "submit"):
            raise TypeError("executor must be a concurrent.futures.Executor")
    if not isinstance(args, tuple):
        args = (args,)
    if checkpoint is not None:
        parent = os.path.dirname(os.path.abspath(os.fspath(checkpoint)))
        if not os.path.isdir(parent):
            raise ValueError(f"directory of checkpoint {os.fspath(checkpoint)!r} does not exist")

    settings = Settings(
        lower=lower,
        upper=upper,
        n_spiders=n_spiders,
        n_iterations=n_iterations,
        pf=pf,
        max_nfev=max_nfev,
        f_target=f_target,
        boundary=boundary,
        distance=distance,
    )
    search = _Search(
        settings,
        Evaluator(fun=fun, args=args, vectorized=vectorized, executor=executor, reraise=reraise),
    )
    signature = settings.signature()

    t0 = time.perf_counter()
    state: _State | None = None
    if checkpoint is not None:
        payload = _checkpoint.load(checkpoint)
        if payload is not None:
            if payload.get("signature") != signature:
                raise ValueError(
                    f"checkpoint {os.fspath(checkpoint)} was made with other settings: "
                    f"{payload.get('signature')} != {signature}"
                )
            try:
                state = _State.from_payload(payload, settings)
            except ValueError as exc:
                raise ValueError(
                    f"checkpoint {os.fspath(checkpoint)} is corrupt (its signature matches but "
                    f"its state cannot be restored: {exc}); delete it to start afresh"
                ) from exc
    nfev_start = state.nfev if state is not None else 0
    if state is None:
        state = search.initial(np.random.default_rng(seed))
        if checkpoint is not None:
            _checkpoint.save(checkpoint, state.to_payload(signature))
        if progress:
            _progress(state, settings, nfev_start, t0)

    status: int | None = None
    while status is None:
        status = search.stop_status(state)
        if status is not None:
            break
        search.step(state)
        if checkpoint is not None:
            _checkpoint.save(checkpoint, state.to_payload(signature))
        if progress:
            _progress(state, settings, nfev_start, t0)
        if callback is not None:
            snapshot = IntermediateResult(
                x=_frozen(state.best_x) if state.best_x is not None else _frozen(state.x[0]),
                fun=state.best_f,
                nit=state.nit,
                nfev=state.nfev,
                n_failed=state.n_failed,
                population=_frozen(state.x),
                population_fun=_frozen(state.j),
            )
            if callback(snapshot) is True:
                status = 3
    return _result(state, settings, status)


def _progress(state: _State, settings: Settings, nfev_start: int, t0: float) -> None:
    elapsed = time.perf_counter() - t0
    rate = (state.nfev - nfev_start) / elapsed if elapsed > 0 else float("inf")
    print(
        f"sso: iteration {state.nit}/{settings.n_iterations}  best {state.best_f:.6g}  "
        f"nfev {state.nfev}  {rate:.1f} evals/s",
        file=sys.stderr,
        flush=True,
    )


def _result(state: _State, settings: Settings, status: int) -> SSOResult:
    found = state.best_x is not None
    if found:
        message = STATUS_MESSAGES[status]
        success = True
        x = state.best_x
    else:
        status, success = 4, False
        message = "No evaluation of the cost function succeeded."
        x = state.x[0]
    if state.n_failed:
        message += f" {state.n_failed} of {state.nfev} evaluations failed."
    assert x is not None
    return SSOResult(
        x=_frozen(x),
        fun=state.best_f,
        nfev=state.nfev,
        nit=state.nit,
        n_failed=state.n_failed,
        success=success,
        status=status,
        message=message,
        n_females=state.n_f,
        population=_frozen(state.x),
        population_fun=_frozen(state.j),
        history=state.history(settings.dim),
    )
