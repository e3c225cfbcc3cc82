"""Result, history and per-iteration snapshot of :func:`sso.minimize`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]

#: Status codes of :class:`SSOResult` and their messages.
STATUS_MESSAGES: dict[int, str] = {
    0: "Maximum number of iterations reached.",
    1: "Target cost reached.",
    2: "Evaluation budget exhausted.",
    3: "Stopped by the callback.",
}


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class SSOHistory:
    """What the search did, for convergence plots and audits.

    Attributes
    ----------
    best_fun : ndarray, shape (nit + 1,)
        Best cost evaluated so far after each iteration (index 0 is the
        initial population).  ``+inf`` while no evaluation has succeeded.
    nfev : ndarray of int, shape (nit + 1,)
        Cumulative number of evaluations after each iteration.
    x : ndarray, shape (nfev, d)
        Every evaluated position, in evaluation order.
    fun : ndarray, shape (nfev,)
        Its cost (``+inf`` for a failed evaluation).
    iteration : ndarray of int, shape (nfev,)
        The iteration in which it was evaluated (0 = initial population).
    failed : ndarray of bool, shape (nfev,)
        Whether the evaluation failed (NaN, inf or an exception).
    brood : ndarray of bool, shape (nfev,)
        Whether the position was a brood of the mating operator (otherwise
        it was a spider of the population after its move).
    """

    best_fun: FloatArray
    nfev: IntArray
    x: FloatArray
    fun: FloatArray
    iteration: IntArray
    failed: BoolArray
    brood: BoolArray


@dataclass(frozen=True)
class SSOResult:
    """Outcome of :func:`sso.minimize`, after ``scipy.optimize.OptimizeResult``.

    Attributes
    ----------
    x : ndarray, shape (d,)
        Best position ever evaluated.
    fun : float
        Its cost (``+inf`` if no evaluation succeeded).
    nfev : int
        Number of evaluations of the cost function.
    nit : int
        Number of iterations done (the initial population is iteration 0
        and is not counted).
    n_failed : int
        Number of failed evaluations (NaN, inf or an exception).
    success : bool
        Whether the search ended normally with a finite best cost.
    status : int
        0 iterations done, 1 target reached, 2 budget exhausted, 3 stopped by
        the callback, 4 no evaluation succeeded.
    message : str
        Description of ``status``.
    n_females : int
        Number of females of the population (the rest are males).
    population : ndarray, shape (N, d)
        The final population.
    population_fun : ndarray, shape (N,)
        Its costs.
    history : SSOHistory
        The record of the search.
    """

    x: FloatArray
    fun: float
    nfev: int
    nit: int
    n_failed: int
    success: bool
    status: int
    message: str
    n_females: int
    population: FloatArray
    population_fun: FloatArray
    history: SSOHistory


@dataclass(frozen=True)
class IntermediateResult:
    """Snapshot passed to the callback after each iteration.

    Attributes
    ----------
    x : ndarray, shape (d,)
        Best position evaluated so far.
    fun : float
        Its cost.
    nit : int
        Iterations done.
    nfev : int
        Evaluations so far.
    n_failed : int
        Failed evaluations so far.
    population : ndarray, shape (N, d)
        Current population.
    population_fun : ndarray, shape (N,)
        Its costs.
    """

    x: FloatArray
    fun: float
    nit: int
    nfev: int
    n_failed: int
    population: FloatArray
    population_fun: FloatArray
