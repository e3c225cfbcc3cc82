"""SSO against pure random search at equal evaluation budget.

Settings are the paper's (N = 30 spiders, 30 iterations, about 1020
evaluations).  For each of the eight problems (four functions, optimum at
the centre of the box or shifted towards its corners), 20 seeds of SSO are
paired with 20 independent random searches that use exactly ``res.nfev``
uniform samples, and an exact one-sided binomial sign test must reject
"SSO is no better" at the 0.1 % level, with a clear margin on the median
cost ratio.  Sphere also has absolute thresholds.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

import sso
from sso.testfunctions import problem

SEEDS = range(20)
PROBLEMS = [
    (name, shifted)
    for name in ("sphere", "rosenbrock", "rastrigin", "ackley")
    for shifted in (False, True)
]


def sign_test_p(wins: int, n: int) -> float:
    """Exact one-sided binomial sign test: P(X >= wins) for X ~ Bin(n, 1/2)."""
    return sum(math.comb(n, k) for k in range(wins, n + 1)) / 2.0**n


def test_sign_test_p_values():
    assert sign_test_p(20, 20) == 2.0**-20
    assert sign_test_p(0, 20) == 1.0
    assert sign_test_p(10, 20) == pytest.approx(0.588098, abs=1e-6)
    assert sign_test_p(17, 20) > 1e-3 > sign_test_p(18, 20)


@cache
def runs(name: str, shifted: bool) -> tuple[np.ndarray, np.ndarray]:
    p = problem(name, dim=9, shifted=shifted)
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    f_sso, f_rs = [], []
    for seed in SEEDS:
        res = sso.minimize(p, p.bounds, n_spiders=30, n_iterations=30, seed=seed, vectorized=True)
        rng = np.random.default_rng([12345, seed])
        samples = lo + rng.random((res.nfev, lo.size)) * (hi - lo)
        f_sso.append(res.fun)
        f_rs.append(float(np.min(p(samples))))
    return np.array(f_sso), np.array(f_rs)


# SSO as published collapses its population within about ten iterations and
# then only walks with steps of delta (rand - 1/2) <= 0.5 in the original
# coordinates.  On Ackley in [-32.768, 32.768]^9, whose far field is flat, the
# collapse point is near the centre of the box: the centred optimum is found
# (median 8 against 18), the shifted one is not (median 17.9 against 18.0,
# 10 wins of 20).  This is SSO's centre bias, which these tests expose on purpose;
# it is kept visible as a strict xfail rather than hidden by a chosen budget.
KNOWN_FAILURES = {("ackley", True)}


@pytest.mark.parametrize(
    ("name", "shifted"),
    [
        pytest.param(
            n,
            s,
            marks=pytest.mark.xfail(
                strict=True,
                reason="SSO's centre bias: no better than random search on shifted Ackley",
            ),
        )
        if (n, s) in KNOWN_FAILURES
        else (n, s)
        for n, s in PROBLEMS
    ],
    ids=[f"{n}-{'shifted' if s else 'centred'}" for n, s in PROBLEMS],
)
def test_beats_random_search(name, shifted):
    f_sso, f_rs = runs(name, shifted)
    wins = int(np.count_nonzero(f_sso < f_rs))
    assert sign_test_p(wins, len(SEEDS)) < 1e-3, (wins, np.median(f_sso), np.median(f_rs))
    # A clear margin, not only a consistent one: the median ratio of costs.
    assert np.median(f_sso / f_rs) < 0.6


def test_sphere_thresholds():
    # Documented thresholds (9-D Sphere in [-5.12, 5.12]^9, N = 30, 30 iterations,
    # ~1020 evaluations; random search reaches a median of about 16):
    # centred: every seed below 0.2 and median below 0.1;
    # shifted: median below 0.5 and at least 18 of 20 seeds below 2.
    centred, _ = runs("sphere", False)
    shifted, _ = runs("sphere", True)
    assert np.all(centred < 0.2) and np.median(centred) < 0.1
    assert np.median(shifted) < 0.5 and np.count_nonzero(shifted < 2.0) >= 18
