"""What early exits on hard bounds save: a tuning with the realizable cost, stopping or not.

A tuning with the realizable cost (``rmse_cartesian_realizable``) lets each rollout stop at the
first period that breaks a bound of the drive (:func:`reports.config.costs.batch_costs`); the
costs, and so the tuning, are the same numbers as with whole rollouts. Timed: one CMA-ES tuning
of IT2 at the paper's budget (1,000 evaluations), Case I, seed 3, with whole rollouts and with
stopping ones, in the same process, on the ideal plant and under ``realistic``; the ratio is
whole / stopping. Nothing is asserted but the equality of the two tunings.
"""

import os
import time

import numpy as np

from reports.config.conditions import load_conditions
from reports.config.costs import REALIZABLE_COST, batch_costs, evaluate
from reports.config.scenarios import load_config
from reports.control.registry import search_bounds
from reports.control.simulators import make_simulator
from reports.optimizers import minimize

BUDGET = 1000
SEED = 3


def _tune(cost, box) -> tuple[float, object]:
    start = time.perf_counter()
    result = minimize("cmaes", cost, box, budget=BUDGET, seed=SEED)
    return time.perf_counter() - start, result


def main() -> None:
    scenarios, tuning = load_config()
    conditions = load_conditions()
    parameters = tuning.cost_parameters(REALIZABLE_COST)
    box = search_bounds("it2", tuning)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for name in ("ideal", "realistic"):
        sim = make_simulator("it2", scenarios["I"], condition=conditions[name])
        middle = np.mean(box, axis=1)[None, :]
        batch_costs(sim, middle, REALIZABLE_COST, parameters)  # compile both rollouts first

        def whole(gains, sim=sim):
            return np.array([evaluate(r, REALIZABLE_COST, parameters)
                             for r in sim.simulate_batch(gains)])  # fmt: skip

        def stopping(gains, sim=sim):
            return batch_costs(sim, gains, REALIZABLE_COST, parameters)

        t_whole, a = _tune(whole, box)
        t_stop, b = _tune(stopping, box)
        same = a.fun == b.fun and np.array_equal(a.x, b.x)
        realizable = "realizable" if a.fun < 1.0 else "not realizable"
        print(f"it2 {name}: whole rollouts {t_whole:.2f} s, stopping {t_stop:.2f} s: "
              f"{t_whole / t_stop:.1f}x; the same tuning: {same}; best cost {a.fun:.6g} m "
              f"({realizable})")  # fmt: skip


if __name__ == "__main__":
    main()
