"""Benchmark of Social Spider Optimization: overhead and final costs at equal budget.

1. The optimizer's own overhead per iteration (cost excluded), N = 30, d = 9.
2. Final costs at equal evaluation budget against scipy's differential
   evolution and pure random search on Sphere, Rosenbrock, Rastrigin and
   Ackley in 9 dimensions, optimum centred or shifted: median and
   interquartile range over seeds.

Run with ``python -m benchmarks bench_sso`` (needs the ``bench`` extra for
scipy).  Takes well under two minutes.
"""

from __future__ import annotations

import time

import numpy as np

import sso
from sso.testfunctions import problem

N_SPIDERS = 30
N_ITERATIONS = 30
DIM = 9
SEEDS = range(20)
FUNCTIONS = ("sphere", "rosenbrock", "rastrigin", "ackley")


def overhead_ms_per_iteration(n_iterations: int = 300, repeats: int = 5) -> tuple[float, float]:
    """Time the optimizer per iteration with the time spent in the cost removed.

    Returns
    -------
    (median, min) over the repeats, in milliseconds per iteration.
    """
    p = problem("rastrigin", dim=DIM, shifted=True)
    per_iter = []
    for rep in range(repeats):
        spent = [0.0]

        def timed(X, spent=spent):
            t = time.perf_counter()
            out = p(X)
            spent[0] += time.perf_counter() - t
            return out

        t0 = time.perf_counter()
        res = sso.minimize(
            timed,
            p.bounds,
            n_spiders=N_SPIDERS,
            n_iterations=n_iterations,
            seed=rep,
            vectorized=True,
        )
        total = time.perf_counter() - t0
        per_iter.append((total - spent[0]) / (res.nit + 1) * 1e3)
    return float(np.median(per_iter)), float(np.min(per_iter))


def _random_search(p, budget: int, seed: int) -> float:
    rng = np.random.default_rng([12345, seed])
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    return float(np.min(p(lo + rng.random((budget, lo.size)) * (hi - lo))))


def _de(p, budget: int, seed: int) -> tuple[float, int]:
    from scipy.optimize import differential_evolution

    rng = np.random.default_rng([54321, seed])
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    init = lo + rng.random((N_SPIDERS, lo.size)) * (hi - lo)
    # Population of N_SPIDERS like SSO; each generation costs N_SPIDERS evaluations.
    maxiter = budget // N_SPIDERS - 1
    res = differential_evolution(
        lambda X: p(X.T),
        p.bounds,
        maxiter=maxiter,
        init=init,
        seed=seed,
        polish=False,
        tol=0.0,
        atol=0.0,
        vectorized=True,
        updating="deferred",
    )
    return float(res.fun), int(res.nfev)


def _summary(values: list[float]) -> str:
    q1, med, q3 = np.percentile(values, [25, 50, 75])
    return f"{med:9.3g} [{q1:.3g}, {q3:.3g}]"


def comparison_table() -> list[str]:
    """Final costs at equal budget, one row per problem."""
    rows = []
    header = (
        f"{'problem':20s} {'nfev':>5s} | {'SSO':>26s} | {'SSO raw distances':>26s} | "
        f"{'differential evolution':>26s} | {'random search':>26s}"
    )
    rows.append(header)
    rows.append("-" * len(header))
    for name in FUNCTIONS:
        for shifted in (False, True):
            p = problem(name, dim=DIM, shifted=shifted)
            f_sso, f_raw, f_de, f_rs, budgets = [], [], [], [], []
            for seed in SEEDS:
                res = sso.minimize(
                    p,
                    p.bounds,
                    n_spiders=N_SPIDERS,
                    n_iterations=N_ITERATIONS,
                    seed=seed,
                    vectorized=True,
                )
                raw = sso.minimize(
                    p,
                    p.bounds,
                    n_spiders=N_SPIDERS,
                    n_iterations=N_ITERATIONS,
                    seed=seed,
                    vectorized=True,
                    distance="raw",
                    max_nfev=res.nfev,
                )
                de_f, de_n = _de(p, res.nfev, seed)
                assert de_n <= res.nfev and raw.nfev <= res.nfev
                f_sso.append(res.fun)
                f_raw.append(raw.fun)
                f_de.append(de_f)
                f_rs.append(_random_search(p, res.nfev, seed))
                budgets.append(res.nfev)
            rows.append(
                f"{p.name:20s} {int(np.median(budgets)):5d} | {_summary(f_sso):>26s} | "
                f"{_summary(f_raw):>26s} | {_summary(f_de):>26s} | "
                f"{_summary(f_rs):>26s}"
            )
    return rows


def main() -> None:
    """Print the overhead and the comparison table."""
    med, best = overhead_ms_per_iteration()
    print(
        f"SSO overhead per iteration (N = {N_SPIDERS}, d = {DIM}, cost excluded): "
        f"median {med:.3f} ms, min {best:.3f} ms"
    )
    print()
    print(
        f"Final cost at equal budget: N = {N_SPIDERS}, {N_ITERATIONS} iterations, "
        f"median [IQR] over {len(SEEDS)} seeds."
    )
    print(
        "Budget nfev = SSO's own evaluations (per seed); DE: population 30, "
        "floor(nfev / 30) generations, no polish; random search: exactly nfev samples."
    )
    for row in comparison_table():
        print(row)


if __name__ == "__main__":
    main()
