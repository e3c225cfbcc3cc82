"""Timing helper shared by the benchmarks."""

import time

import numpy as np


def best_of(fn, repeat: int = 5) -> tuple[float, float]:
    """Least wall time of ``repeat`` calls of ``fn`` and the CPU time of that call, s."""
    best = (np.inf, np.inf)
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        fn()
        best = min(best, (time.perf_counter() - wall, time.process_time() - cpu))
    return best
