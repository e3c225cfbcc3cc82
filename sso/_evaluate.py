"""Evaluation of a batch of positions: in a loop, as one vectorized call, or on an executor.

All three strategies return the same costs for the same positions (the cost
function is called on the same rows); only where the calls run differs.  A
cost that is NaN or infinite, or a call that raises an :class:`Exception`,
is a *failure*: its cost becomes ``+inf`` (the worst) and it is counted.
A value of the wrong shape or type is a programming error and raises: a cost must
already be a real number (a Python or numpy int, float or bool, or a 0-d/size-1 array of
one), so a ``str`` such as ``"1.0"``, ``bytes``, a complex number or any other object is a
``TypeError`` naming what was returned.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from concurrent.futures import BrokenExecutor, Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def _check_numeric(arr: NDArray[Any], value: Any, where: str) -> None:
    """Refuse a returned value whose array is not of a real numeric (or bool) dtype.

    ``np.asarray("1.0", dtype=float)`` parses the string, and an object array may hold
    anything: the cost must already be a number (numpy real dtypes, or objects that are
    :class:`numbers.Real`), so strings, bytes, other objects and complex values are a
    ``TypeError`` naming what was returned.
    """
    if arr.dtype.kind == "O" and all(
        isinstance(item, numbers.Real) and not isinstance(item, (str, bytes)) for item in arr.flat
    ):
        return  # e.g. fractions.Fraction
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{where} must return a real number, got {type(value).__name__}: {value!r}")


def _scalar(value: Any, where: str) -> float:
    """Convert one returned cost to float, raising on a wrong shape or type."""
    try:
        _check_numeric(np.asarray(value), value, where)
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"{where} must return a real number, got {type(value).__name__}: {value!r}"
        ) from exc
    if arr.size != 1 or arr.ndim > 1:
        raise ValueError(f"{where} must return a scalar cost, got an array of shape {arr.shape}")
    return float(arr.reshape(()))


@dataclass(frozen=True)
class Evaluator:
    """Evaluates batches of positions with one of three strategies.

    Parameters
    ----------
    fun : callable
        The cost function: ``fun(x) -> float`` for ``x`` of shape (d,), or,
        when ``vectorized``, ``fun(X) -> ndarray`` of shape (n,) for ``X``
        of shape (n, d).
    args : tuple
        Extra positional arguments passed to ``fun`` after the position(s).
    vectorized : bool
        Whether ``fun`` takes a whole batch.
    executor : concurrent.futures.Executor or None
        Where to run the per-position calls (not with ``vectorized``).
    reraise : bool
        Re-raise an exception from ``fun`` instead of counting a failure.
    """

    fun: Callable[..., Any]
    args: tuple[Any, ...] = ()
    vectorized: bool = False
    executor: Executor | None = None
    reraise: bool = False

    def __call__(self, x: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Evaluate the rows of ``x``.

        Parameters
        ----------
        x : ndarray, shape (n, d)
            Positions (each row is passed as a fresh copy, so that ``fun``
            cannot alter the population).

        Returns
        -------
        costs : ndarray, shape (n,)
            The costs, ``+inf`` where the evaluation failed.
        failed : ndarray of bool, shape (n,)
            Which evaluations failed.
        """
        n = x.shape[0]
        if n == 0:
            return np.empty(0), np.zeros(0, dtype=bool)
        if self.vectorized:
            raw = self._batch(x)
        elif self.executor is not None:
            raw = self._executor(x)
        else:
            raw = self._loop(x)
        failed = ~np.isfinite(raw)
        costs = np.where(failed, np.inf, raw)
        return costs, failed

    def _loop(self, x: FloatArray) -> FloatArray:
        out = np.empty(x.shape[0])
        for i in range(x.shape[0]):
            try:
                value = self.fun(x[i].copy(), *self.args)
            except Exception:
                if self.reraise:
                    raise
                out[i] = np.nan
                continue
            out[i] = _scalar(value, "fun")
        return out

    def _executor(self, x: FloatArray) -> FloatArray:
        assert self.executor is not None
        futures = [self.executor.submit(self.fun, x[i].copy(), *self.args) for i in range(len(x))]
        out = np.empty(x.shape[0])
        for i, fut in enumerate(futures):
            try:
                value = fut.result()
            except BrokenExecutor:
                raise
            except Exception:
                if self.reraise:
                    for rest in futures[i + 1 :]:
                        rest.cancel()
                    raise
                out[i] = np.nan
                continue
            out[i] = _scalar(value, "fun")
        return out

    def _batch(self, x: FloatArray) -> FloatArray:
        n = x.shape[0]
        try:
            value = self.fun(x.copy(), *self.args)
        except Exception:
            if self.reraise:
                raise
            return np.full(n, np.nan)
        try:
            _check_numeric(np.asarray(value), value, "a vectorized fun")
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TypeError(
                f"a vectorized fun must return an array of real numbers, got "
                f"{type(value).__name__}: {value!r}"
            ) from exc
        if arr.shape != (n,):
            raise ValueError(
                f"a vectorized fun called with shape {x.shape} must return shape ({n},), "
                f"got {arr.shape}"
            )
        return arr
