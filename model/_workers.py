"""Worker threads and per-worker buffers for batches of compiled rollouts."""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
import numpy as np

__all__ = ["default_workers"]


def default_workers() -> int:
    """Cores this process may run on (its CPU affinity), the default worker count."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# Creating CasADi objects (SX/MX/DM, Functions, FunctionBuffers) is not thread-safe:
# every creation this module does from a possibly concurrent caller happens under this lock.
# Evaluating a compiled Function through a FunctionBuffer is thread-safe (each buffer has its
# own work memory) and releases the GIL, so rollouts run in parallel in plain threads.
_CASADI_LOCK = threading.Lock()
_EXECUTOR_LOCK = threading.Lock()
_executor: ThreadPoolExecutor | None = None
_executor_size = 0


def _shared_executor(size: int) -> ThreadPoolExecutor:
    """A process-wide pool of at least ``size`` idle threads, created on first use.

    Its threads only wait for rollouts and are joined by ``concurrent.futures`` at
    interpreter exit; a forked child starts without one (see ``_forget_executor``).
    """
    global _executor, _executor_size
    with _EXECUTOR_LOCK:
        if _executor is None or _executor_size < size:
            old = _executor
            _executor = ThreadPoolExecutor(max_workers=size, thread_name_prefix="it2rrr-rollout")
            _executor_size = size
            if old is not None:
                old.shutdown(wait=False)  # lets the rollouts it already runs finish
        return _executor


def _forget_executor() -> None:
    global _executor, _executor_size, _EXECUTOR_LOCK
    _executor, _executor_size, _EXECUTOR_LOCK = None, 0, threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_executor)


class _Slot:
    """One FunctionBuffer of a rollout Function, bound once to arrays it owns.

    The buffer keeps raw pointers, so it only ever points at this slot's arrays (the
    constant inputs, its ``gains``, its ``bounds`` if the Function takes them, and its
    outputs, one rollout in CasADi's layout: (N, k) row-major is (k, N) column-major): no
    pointer outlives the array it points into. ``outputs`` follow the Function's outputs.
    """

    def __init__(self, function: ca.Function, constants: tuple[np.ndarray, ...], n_gains: int):
        n_steps = constants[1].shape[0]
        self.constants = constants
        self.gains = np.zeros(n_gains)
        extra = function.n_in() - len(constants) - 1
        self.bounds = np.zeros(function.size1_in(function.n_in() - 1)) if extra else None
        self.outputs = [
            np.empty((n_steps, k)) if k > 1 else np.empty(n_steps)
            for k in (function.size1_out(i) for i in range(function.n_out()))
        ]
        with _CASADI_LOCK:
            self.buffer, self.evaluate = function.buffer()
        inputs = (*constants, self.gains) + ((self.bounds,) if extra else ())
        for i, array in enumerate(inputs):
            self.buffer.set_arg(i, memoryview(array))
        for i, array in enumerate(self.outputs):
            self.buffer.set_res(i, memoryview(array))
