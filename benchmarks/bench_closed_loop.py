"""Closed-loop rollout speed: single rollouts, the compiled call alone, batches on 1 and 2 cores.

Targets (2-core machine): one IT2 rollout incl. metrics <= 20 ms on one core (T1 <= 10 ms);
a batch of 30 IT2 rollouts <= 0.35 s on 2 workers; parallel efficiency (batch of 30 on
1 worker / on 2 workers) >= 1.8x. Also the plain numpy / CasADi-VM loops for reference.
Each figure is the best of several runs; CPU/wall shows how many cores really worked (the
machine may be shared: a ratio well below the worker count means another process held a core).
Nothing is asserted.
"""

import os
import time

import numpy as np

from benchmarks.timing import best_of
from reports.config.scenarios import load_config
from reports.control.registry import CONTROLLERS
from reports.control.simulators import make_simulator
from reports.verify.numpy_loop import simulate_numpy

FUZZY = [name for name, spec in CONTROLLERS.items() if spec.fuzzy is not None]

GAINS = np.array([30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0])
BATCH = np.tile(GAINS, (30, 1)) * np.linspace(0.5, 1.5, 30)[:, None]
SINGLE_TARGET_MS = {"it2": 20.0, "t1": 10.0}
BATCH_TARGET_S = {"it2": 0.35}
EFFICIENCY_TARGET = 1.8


def _mark(value: float, target: float | None, higher_is_better: bool = False) -> str:
    if target is None:
        return ""
    met = value >= target if higher_is_better else value <= target
    return (
        f" (target {'>=' if higher_is_better else '<='} {target:g}: {'met' if met else 'MISSED'})"
    )


def main() -> None:
    scenarios, _ = load_config()
    case = scenarios["I"]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for kind in FUZZY:
        start = time.perf_counter()
        sim = make_simulator(kind, case)
        build = time.perf_counter() - start
        print(f"{kind}: build + compile (or cache hit) {build:.1f} s, {sim.n_steps} steps")
        single, _ = best_of(lambda sim=sim: sim.simulate(GAINS), 10)
        slot = sim._checkout_slot(sim.function)  # the compiled call alone, no Python around it
        slot.gains[:] = GAINS
        call, _ = best_of(slot.evaluate, 10)
        sim._release_slot(slot)
        print(
            f"  one rollout incl. metrics {single * 1e3:7.1f} ms"
            f"{_mark(single * 1e3, SINGLE_TARGET_MS.get(kind))}"
        )
        print(
            f"  compiled call alone       {call * 1e3:7.1f} ms ({sim.n_steps / call:.0f} steps/s)"
        )
        walls = {}
        for workers in (1, 2):
            wall, cpu = best_of(
                lambda sim=sim, w=workers: sim.simulate_batch(BATCH, n_threads=w), 5
            )
            walls[workers] = wall
            target = BATCH_TARGET_S.get(kind) if workers == 2 else None
            print(
                f"  batch of 30, {workers} worker(s)   {wall:7.3f} s  cpu/wall {cpu / wall:4.2f}"
                f"{_mark(wall, target)}"
            )
        efficiency = walls[1] / walls[2]
        print(
            f"  parallel efficiency 2 vs 1 {efficiency:6.2f}x"
            f"{_mark(efficiency, EFFICIENCY_TARGET, higher_is_better=True)}"
        )
        # The plain loops, timed on the first 0.3 s (600 steps) and scaled to the rollout.
        scale = sim.n_steps / 600
        numpy_loop, _ = best_of(lambda k=kind: simulate_numpy(k, case, GAINS, duration=0.3), 1)
        short = make_simulator(kind, case, duration=0.3, compiled=False)
        vm_loop, _ = best_of(lambda short=short: short.simulate_stepwise(GAINS), 1)
        numpy_loop, vm_loop = numpy_loop * scale, vm_loop * scale
        print(
            f"  numpy loop {numpy_loop:6.1f} s ({numpy_loop / single:.0f}x), "
            f"VM step loop {vm_loop:6.2f} s ({vm_loop / single:.0f}x)"
        )


if __name__ == "__main__":
    main()
