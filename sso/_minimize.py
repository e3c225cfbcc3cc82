"""The driver of Social Spider Optimization: :func:`minimize`."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _checkpoint
from ._evaluate import Evaluator
from ._result import STATUS_MESSAGES, IntermediateResult, SSOResult, _frozen
from ._search import _Search
from ._settings import Boundary, Distance, Settings, _check_int, _parse_bounds
from ._state import _State

FloatArray = NDArray[np.float64]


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
