"""Closed-loop rollout speed: the compiled rollout vs plain numpy and CasADi-VM Python loops.

Our targets (on a 2-core machine): one 6,000-step IT2 rollout <= 0.1 s on one core
(T1 <= 0.05 s); a batch of 30 IT2 rollouts <= 2 s on both cores; >= 100x the plain loop.
"""

import time

import numpy as np

from reports.controllers import CONTROLLERS
from reports.numpy_loop import simulate_numpy
from reports.scenarios import load_config, make_simulator

FUZZY = [name for name, spec in CONTROLLERS.items() if spec.fuzzy is not None]

GAINS = np.array([30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0])


def _best_of(fn, repeat: int = 5) -> tuple[float, float]:
    """Best wall and matching CPU time of ``repeat`` calls, s."""
    best = (np.inf, np.inf)
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        fn()
        best = min(best, (time.perf_counter() - wall, time.process_time() - cpu))
    return best


def main() -> None:
    scenarios, _ = load_config()
    case = scenarios["I"]
    print(
        f"{'':>4} {'rollout':>9} {'steps/s':>8} {'batch 30':>9} {'cpu/wall':>8} "
        f"{'numpy loop':>10} {'ratio':>6} {'VM loop':>8} {'ratio':>6}"
    )
    for kind in FUZZY:
        start = time.perf_counter()
        sim = make_simulator(kind, case)
        build = time.perf_counter() - start
        single, _ = _best_of(lambda sim=sim: sim.simulate(GAINS))
        batch = np.tile(GAINS, (30, 1)) * np.linspace(0.5, 1.5, 30)[:, None]
        wall30, cpu30 = _best_of(lambda sim=sim, batch=batch: sim.simulate_batch(batch), 3)
        # The plain loops, timed on the first 0.3 s (600 steps) and scaled to the rollout:
        # numpy (reports.numpy_loop) and CasADi's VM step called once per period from Python.
        scale = sim.n_steps / 600
        numpy_loop, _ = _best_of(lambda k=kind: simulate_numpy(k, case, GAINS, duration=0.3), 1)
        short = make_simulator(kind, case, duration=0.3, compiled=False)
        vm_loop, _ = _best_of(lambda short=short: short.simulate_stepwise(GAINS), 1)
        numpy_loop, vm_loop = numpy_loop * scale, vm_loop * scale
        print(
            f"{kind:>4} {single * 1e3:7.1f}ms {sim.n_steps / single:8.0f} {wall30:7.2f} s "
            f"{cpu30 / wall30:8.2f} {numpy_loop:8.1f} s {numpy_loop / single:5.0f}x "
            f"{vm_loop:6.2f} s {vm_loop / single:5.0f}x   (build + compile {build:.1f} s)"
        )


if __name__ == "__main__":
    main()
