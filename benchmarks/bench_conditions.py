"""The cost of a realistic plant: each named condition's rollout against the ideal one.

Target: with every element on (the ``realistic`` condition), a rollout costs at most 1.3
times the ideal rollout of the same controller. Timed is the compiled call alone (the
rollout Function on its bound buffers, no Python around it), best of several calls, ideal
and condition measured alternately in the same process, so that a shared machine's load
falls on both. The noise sequence is an input of the rollout, drawn once per simulator.
Nothing is asserted.
"""

import os

import numpy as np

from benchmarks.timing import best_of
from reports.config.conditions import IDEAL, load_conditions
from reports.config.scenarios import load_config
from reports.control.registry import CONTROLLERS
from reports.control.simulators import make_simulator

GAINS = np.array([30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0])
FOU = np.array([0.2, 0.8, 0.2, 0.8])
TARGET = 1.3
ROUNDS = 5


def _call(sim, gains):
    slot = sim._checkout_slot(sim.function)
    slot.gains[:] = gains
    return slot


def main() -> None:
    scenarios, _ = load_config()
    conditions = load_conditions()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for kind, spec in CONTROLLERS.items():
        gains = np.concatenate([GAINS, FOU[: len(spec.gain_names) - len(GAINS)]])
        ideal = _call(make_simulator(kind, scenarios["I"], condition=conditions[IDEAL]), gains)
        line = []
        for name, condition in conditions.items():
            if name == IDEAL:
                continue
            slot = _call(make_simulator(kind, scenarios["I"], condition=condition), gains)
            ratios = []
            for _ in range(ROUNDS):  # alternate, so that the load falls on both
                base, _ = best_of(ideal.evaluate, 3)
                other, _ = best_of(slot.evaluate, 3)
                ratios.append(other / base)
            ratio = float(np.median(ratios))
            mark = ""
            if name == "realistic":
                mark = f" (target <= {TARGET:g}: {'met' if ratio <= TARGET else 'MISSED'})"
            line.append(f"{name} {ratio:.2f}x{mark}")
        base, _ = best_of(ideal.evaluate, 5)
        print(f"{kind}: ideal rollout {base * 1e3:.1f} ms; " + ", ".join(line))


if __name__ == "__main__":
    main()
