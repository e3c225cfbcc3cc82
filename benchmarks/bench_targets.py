"""The rollout kernel against its targets: every figure with its ratio, measured in one run.

Rows (2-core machine): the compiled FLC calls (K = 101), the IT2 call against the hand-written
C reference (CPU time per call, both called directly on preallocated arrays,
:mod:`benchmarks.bench_c_reference`), one IT2 rollout with its
metrics on one core, a batch of 30 IT2 rollouts on 2 cores and its parallel efficiency, one IT2 SSO
tuning with the paper's budget (30 spiders x 30 iterations), and the ratios against a
vectorised NumPy batch of the same loop (``benchmarks/bench_numpy_batch.py``) and against the
plain loop a user would write with pyit2fls as the controller (``reports.verify.numpy_loop`` with
pyit2fls, timed on 0.3 s and scaled to the 6,000 steps). Wall times are best-of-N; the CPU
time of the parallel rows is printed beside them, so a run disturbed by other load shows.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.bench_c_reference import call_seconds
from benchmarks.bench_fuzzy import compiled_call_seconds, pyit2fls_systems
from benchmarks.bench_numpy_batch import simulate_numpy_batch
from benchmarks.timing import best_of
from fuzzy import IT2Controller, T1Controller
from reports.config.costs import evaluate
from reports.config.scenarios import load_config
from reports.control.simulators import make_simulator
from reports.optimizers import minimize
from reports.verify.numpy_loop import simulate_numpy

GAINS = np.array([30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0])
BATCH = np.tile(GAINS, (30, 1)) * np.linspace(0.5, 1.5, 30)[:, None]


def _row(name: str, value: float, unit: str, target: float, lower_is_better: bool) -> None:
    ok = value <= target if lower_is_better else value >= target
    ratio = value / target
    sign = "<=" if lower_is_better else ">="
    print(
        f"  {name:<58} {value:>10.3f} {unit:<4} target {sign} {target:<6g} "
        f"({ratio:.2f}x the target) {'met' if ok else 'MISSED'}"
    )


def main() -> None:
    """Measure every target row and print it with its ratio."""
    scenarios, tuning = load_config()
    case = scenarios["I"]
    rng = np.random.default_rng(0)
    e, de = rng.uniform(-1.0, 1.0, 100_000), rng.uniform(-1.0, 1.0, 100_000)
    t1, it2 = T1Controller(), IT2Controller()
    print("target rows (wall times best of several runs; CPU/wall beside the parallel ones)")
    _row("IT2 FLC call, compiled, K = 101", compiled_call_seconds(it2, e, de)[0] * 1e6,
         "us", 1.0, True)  # fmt: skip
    _row("T1 FLC call, compiled, K = 101", compiled_call_seconds(t1, e, de)[0] * 1e6,
         "us", 0.5, True)  # fmt: skip
    calls = call_seconds()
    (_, casadi), (_, c_ref) = calls["casadi"], calls["c"]  # CPU time, as the rows above
    _row(f"IT2 call, direct: compiled vs C reference ({casadi * 1e9:.0f} vs {c_ref * 1e9:.0f} ns)",
         casadi / c_ref, "x", 1.5, True)  # fmt: skip

    sim = make_simulator("it2", case)
    sim.simulate_batch(BATCH)  # warm: buffers, thread pool
    single, _ = best_of(lambda: sim.simulate(GAINS), 7)
    _row("one IT2 rollout, 6,000 steps, one core, with metrics", single * 1e3, "ms", 20.0, True)
    one, _ = best_of(lambda: sim.simulate_batch(BATCH, n_threads=1), 5)
    two, cpu = best_of(lambda: sim.simulate_batch(BATCH, n_threads=2), 5)
    _row(f"batch of 30 IT2 rollouts, 2 cores (CPU/wall {cpu / two:.2f})", two, "s", 0.35, True)
    _row("parallel efficiency, 2 cores vs 1, batch of 30", one / two, "x", 1.8, False)

    settings = tuning.optimizer_settings("sso")
    parameters = tuning.cost_parameters(tuning.cost)
    budget = settings["n_spiders"] * (1 + 2 * settings["n_iterations"])

    def batch_cost(gains: np.ndarray) -> np.ndarray:
        runs = sim.simulate_batch(gains)
        return np.array([evaluate(r, tuning.cost, parameters) for r in runs])

    start = time.perf_counter()
    result = minimize("sso", batch_cost, [tuning.bounds] * 9, budget=budget, seed=tuning.seed,
                      settings=settings)  # fmt: skip
    tune = time.perf_counter() - start
    _row(f"one IT2 SSO tuning, paper's budget ({result.nfev} rollouts), 2 cores", tune, "s",
         12.0, True)  # fmt: skip

    start = time.perf_counter()
    simulate_numpy_batch("it2", case, BATCH)
    numpy_batch = time.perf_counter() - start
    _row("vs a vectorised NumPy batch of the same loop, 30 members", numpy_batch / two, "x",
         15.0, False)  # fmt: skip

    try:
        _, run_it2 = pyit2fls_systems(t1, it2)
    except ImportError as exc:
        print(f"  pyit2fls not importable ({exc}): install the bench extra")
        return
    start = time.perf_counter()
    simulate_numpy("it2", case, GAINS, duration=0.3, flc=run_it2)
    loop = (time.perf_counter() - start) * sim.n_steps / 600
    _row(f"vs the pyit2fls + NumPy loop ({loop:.0f} s per rollout, scaled from 0.3 s)",
         loop / single, "x", 2000.0, False)  # fmt: skip


if __name__ == "__main__":
    main()
