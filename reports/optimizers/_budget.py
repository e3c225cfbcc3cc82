"""The budget wrapper between every library and the cost, with its replay log."""

from __future__ import annotations

import io
import json
import math
import os
import sys
import time
from collections.abc import Callable
from concurrent.futures import BrokenExecutor, Executor
from typing import Any

import numpy as np

from reports.files.io import atomic_write_bytes

from ._results import BatchCost, FloatArray, IterationInfo, OptimizeHistory, OptimizeResult, _frozen


class _BudgetExhausted(Exception):  # noqa: N818 (the name the brief uses)
    """Raised by :class:`_Budget` once the budget is spent; caught by the adapter."""


class _Stop(Exception):  # noqa: N818
    """Raised by :class:`_Budget` when the callback asks to stop."""


class _BadCost(Exception):  # noqa: N818
    """Carries a programming error of the cost (wrong shape or type) past the library."""

    def __init__(self, error: Exception) -> None:
        super().__init__(str(error))
        self.error = error


def check_int(name: str, value: Any, minimum: int) -> int:
    """Return ``value`` as int: TypeError if not an integer (bool too), ValueError below minimum."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


def parse_bounds(bounds: Any) -> tuple[FloatArray, FloatArray]:
    """Return (lower, upper) of shape (d,) from a sequence of (low, high) pairs, validated."""
    try:
        arr = np.array(bounds, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bounds must be a sequence of (low, high) pairs: {exc}") from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"bounds must be a sequence of (low, high) pairs, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"bounds must be finite, got {arr.tolist()}")
    for i in np.flatnonzero(arr[:, 0] >= arr[:, 1])[:1]:
        raise ValueError(f"bounds must have low < high; variable {i} has {tuple(arr[i])}")
    return arr[:, 0].copy(), arr[:, 1].copy()


def _diff(saved: dict[str, Any], mine: dict[str, Any]) -> list[str]:
    keys = sorted(set(saved) | set(mine))
    return [
        f"{k}: {saved.get(k)!r} there, {mine.get(k)!r} here"
        for k in keys
        if saved.get(k) != mine.get(k)
    ]


def _load_log(path: str, signature: dict[str, Any], dim: int) -> tuple[FloatArray, FloatArray]:
    """Read a replay log (empty if the file does not exist); ValueError if it is not this run's."""
    if not os.path.exists(path):
        return np.empty((0, dim)), np.empty(0)
    try:
        with np.load(path, allow_pickle=False) as z:
            saved, x, f = json.loads(str(z["signature"][()])), np.array(z["x"]), np.array(z["f"])
        if not isinstance(saved, dict):
            raise ValueError("the signature is not a JSON object")
    except Exception as exc:
        raise ValueError(f"checkpoint {path} is corrupt or unreadable: {exc}") from exc
    if diffs := _diff(saved, signature):
        raise ValueError(f"checkpoint {path} was made by another run: {'; '.join(diffs)}")
    if x.ndim != 2 or x.shape[1] != dim or f.shape != (x.shape[0],) or len(f) > saved["budget"]:
        raise ValueError(f"checkpoint {path} is corrupt: arrays of shapes {x.shape}, {f.shape}")
    return x, f


def _save_log(path: str, signature: str, x: FloatArray, f: FloatArray) -> None:
    """Write the replay log atomically (:func:`reports.files.io.atomic_write_bytes`)."""
    buffer = io.BytesIO()
    np.savez(buffer, signature=np.array(signature), x=x, f=f)
    atomic_write_bytes(path, buffer.getvalue())


class _Budget:
    """The cost as every optimizer sees it: counted, recorded, cut at the budget, replayed."""

    def __init__(
        self,
        cost: BatchCost,
        lower: FloatArray,
        upper: FloatArray,
        budget: int,
        executor: Executor | None,
        callback: Callable[[IterationInfo], Any] | None,
        checkpoint: str | None,
        signature: dict[str, Any],
        progress: bool,
    ) -> None:
        self.cost, self.lower, self.upper, self.budget = cost, lower, upper, budget
        self.executor, self.callback, self.progress = executor, callback, progress
        self.dim = lower.size
        self.checkpoint, self.name = checkpoint, signature["optimizer"]
        self.signature = json.dumps(signature, sort_keys=True)
        norm = json.loads(self.signature)
        self.log_x, self.log_f = (
            _load_log(checkpoint, norm, self.dim) if checkpoint else (np.empty((0, 0)), np.empty(0))
        )
        self.xs: list[FloatArray] = []
        self.fs: list[FloatArray] = []
        self.its: list[int] = []
        self.best_hist: list[float] = []
        self.best_x: FloatArray | None = None
        self.best_f = math.inf
        self.nfev = self.n_real = self.iteration = self.restarts = 0
        self.first_batch_is_iteration = False
        self.t0 = time.perf_counter()

    @property
    def remaining(self) -> int:
        """Evaluations left."""
        return self.budget - self.nfev

    def evaluate(self, X: Any) -> FloatArray:
        """Costs (n,) of the rows of ``X`` (n, d) clipped to the box: replayed, then evaluated."""
        X = np.clip(np.array(X, dtype=np.float64).reshape(-1, self.dim), self.lower, self.upper)
        n = X.shape[0]
        if n == 0:
            return np.empty(0)
        take = min(n, self.remaining)
        k = max(0, min(take, self.log_x.shape[0] - self.nfev))
        f = np.empty(take)
        if k:
            if not np.array_equal(X[:k], self.log_x[self.nfev : self.nfev + k]):
                raise RuntimeError(
                    f"checkpoint {self.checkpoint} does not belong to this run: evaluation "
                    f"{self.nfev} asks for another point than the one logged"
                )
            f[:k] = self.log_f[self.nfev : self.nfev + k]
        if take > k:
            f[k:] = self._call(X[k:take])
            self.n_real += take - k
        if take:
            self.xs.append(X[:take])
            self.fs.append(f)
            self.its.append(self.iteration)
            self.nfev += take
            i = int(np.argmin(f))
            if f[i] < self.best_f:
                self.best_f, self.best_x = float(f[i]), X[i].copy()
        if take > k and self.checkpoint:
            _save_log(
                self.checkpoint, self.signature, np.concatenate(self.xs), np.concatenate(self.fs)
            )
        if take < n:
            raise _BudgetExhausted
        if self.first_batch_is_iteration:
            self.first_batch_is_iteration = False
            self.end_iteration()
        return f

    def _call(self, X: FloatArray) -> FloatArray:
        """Evaluate for real: one call for the batch, or one submit per row on the executor."""
        if self.executor is None:
            return self._checked(lambda: self.cost(X.copy()), X.shape[0])
        futures = [self.executor.submit(self.cost, X[i : i + 1].copy()) for i in range(len(X))]
        return np.concatenate([self._checked(fut.result, 1) for fut in futures])

    @staticmethod
    def _checked(call: Callable[[], Any], n: int) -> FloatArray:
        try:
            raw = call()
        except BrokenExecutor:
            raise
        except Exception:
            return np.full(n, np.inf)
        try:
            arr = np.asarray(raw, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise _BadCost(TypeError(f"the cost must return real numbers, got {raw!r}")) from exc
        if arr.shape != (n,):
            raise _BadCost(ValueError(f"the cost must return shape ({n},), got {arr.shape}"))
        return np.where(np.isfinite(arr), arr, np.inf)

    def best_point(self) -> FloatArray:
        """Best point so far (the first evaluated if none succeeded, the centre if none)."""
        if self.best_x is not None:
            return self.best_x
        return self.xs[0][0] if self.xs else (self.lower + self.upper) / 2

    def end_iteration(self, *, call_back: bool = True) -> None:
        """Close the current iteration: history, progress line, callback (may raise _Stop)."""
        self.best_hist.append(self.best_f)
        if self.progress:
            rate = self.n_real / max(time.perf_counter() - self.t0, 1e-12)
            print(
                f"{self.name}: iteration {self.iteration}  best {self.best_f:.6g}  "
                f"nfev {self.nfev}/{self.budget}  {rate:.1f} evals/s",
                file=sys.stderr,
                flush=True,
            )
        self.iteration += 1
        if call_back and self.callback is not None:
            info = IterationInfo(
                self.iteration - 1, self.nfev, _frozen(self.best_point()), self.best_f
            )
            if self.callback(info) is True:
                raise _Stop

    def restart(self, nfev_before: int) -> None:
        """Count a restart after the library stopped on its own before the budget."""
        if self.nfev == nfev_before:
            raise RuntimeError(f"{self.name} stopped without evaluating anything")
        self.restarts += 1

    def result(self, end: str) -> OptimizeResult:
        """Build the result from the record (closing a last iteration cut short)."""
        if self.its and self.its[-1] == self.iteration:
            self.end_iteration(call_back=False)
        nit = len(self.best_hist) - 1
        n_failed = int(sum(np.count_nonzero(np.isinf(f)) for f in self.fs))
        message = end
        if self.restarts:
            message += f" The library stopped on its own and was restarted {self.restarts} times."
        if n_failed:
            message += f" {n_failed} of {self.nfev} evaluations failed (inf, NaN or an exception)."
        counts = [f.size for f in self.fs]
        history = OptimizeHistory(
            x=_frozen(np.concatenate(self.xs) if self.xs else np.empty((0, self.dim))),
            fun=_frozen(np.concatenate(self.fs) if self.fs else np.empty(0)),
            iteration=_frozen(np.repeat(np.asarray(self.its, dtype=np.int64), counts), np.int64),
            best_fun=_frozen(self.best_hist),
        )
        return OptimizeResult(
            self.name, _frozen(self.best_point()), self.best_f, self.nfev, nit, n_failed,
            message, history, self.n_real,
        )  # fmt: skip
