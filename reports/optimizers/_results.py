"""Result, history and callback snapshot shared by every optimizer."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BatchCost = Callable[[FloatArray], Any]


def _frozen(a: Any, dtype: Any = np.float64) -> np.ndarray:
    a = np.array(a, dtype=dtype, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class OptimizeHistory:
    """Every evaluation of a run, in order (read-only arrays).

    Attributes
    ----------
    x : ndarray, shape (nfev, d)
        Evaluated points, in the units of the bounds.
    fun : ndarray, shape (nfev,)
        Their costs (``+inf`` for a failed evaluation).
    iteration : ndarray of int, shape (nfev,)
        Iteration each evaluation belongs to (0 = the initial population or first batch).
    best_fun : ndarray, shape (nit + 1,)
        Best cost so far at the end of each iteration (index 0 = after iteration 0).
    """

    x: FloatArray
    fun: FloatArray
    iteration: IntArray
    best_fun: FloatArray


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """Outcome of one run of any registered optimizer.

    Attributes
    ----------
    optimizer : str
        Registry name of the optimizer (``"sso"``, ``"de"``, ``"cmaes"``, ``"random"``).
    x : ndarray, shape (d,)
        Best point ever evaluated (read-only); the first point evaluated if none succeeded.
    fun : float
        Its cost (``+inf`` if no evaluation succeeded).
    nfev : int
        Evaluations of the cost: the budget, unless the callback or SSO's iteration cap
        stopped the run first.
    nit : int
        Iterations done after iteration 0 (a last iteration cut short by the budget counts).
    n_failed : int
        Evaluations that gave inf or NaN or whose batch raised.
    message : str
        Why the run ended, restarts and failures.
    history : OptimizeHistory
        Every evaluation.
    n_evaluated : int
        Evaluations this call made for real: ``nfev`` minus those a resumed run was served
        from its checkpoint (for rates).
    """

    optimizer: str
    x: FloatArray
    fun: float
    nfev: int
    nit: int
    n_failed: int
    message: str
    history: OptimizeHistory
    n_evaluated: int


@dataclass(frozen=True, eq=False)
class IterationInfo:
    """What the callback gets after every completed iteration.

    Attributes
    ----------
    iteration : int
        The iteration just completed (0 = initial population or first batch).
    nfev : int
        Evaluations so far.
    x : ndarray, shape (d,)
        Best point so far (read-only).
    fun : float
        Its cost.
    """

    iteration: int
    nfev: int
    x: FloatArray
    fun: float
