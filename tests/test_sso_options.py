"""sso.minimize's options and documentation: budget, target, progress, args, distances."""

from __future__ import annotations

import numpy as np
from _sso_cases import BOX9

import sso
from sso.testfunctions import SHIFT_FRACTIONS, problem, sphere


def test_budget_and_target():
    res = sso.minimize(sphere, BOX9, vectorized=True, seed=0, n_iterations=1000, max_nfev=500)
    assert res.status == 2 and res.nfev <= 500 and res.nfev > 500 - 30
    res = sso.minimize(sphere, BOX9, vectorized=True, seed=0, n_iterations=1000, f_target=1.0)
    assert res.status == 1 and res.fun <= 1.0
    assert res.history.best_fun[-2] > 1.0  # stopped in the first iteration that got there


def test_progress_line_on_stderr(capsys):
    sso.minimize(sphere, BOX9, vectorized=True, seed=0, n_iterations=3, progress=True)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4  # initial population and three iterations
    assert "iteration 3/3" in err[-1] and "best" in err[-1] and "evals/s" in err[-1]


def test_args_are_passed():
    res = sso.minimize(
        lambda x, c: float(np.sum((x - c) ** 2)),
        [(-5, 5)] * 2,
        args=(1.5,),
        seed=0,
        n_iterations=30,
    )
    np.testing.assert_allclose(res.x, [1.5, 1.5], atol=0.3)


def test_normalised_distances_beat_raw_in_the_paper_box():
    # The paper's box for the nine gains, [0.01, 50]^9, optimum away from the centre.
    lo, hi = 0.01, 50.0
    opt = lo + np.asarray(SHIFT_FRACTIONS) * (hi - lo)

    def cost(X):
        return np.sum(((X - opt) / (hi - lo)) ** 2, axis=1)

    wins = 0
    for seed in range(10):
        kw = dict(seed=seed, vectorized=True, n_iterations=30)
        normed = sso.minimize(cost, [(lo, hi)] * 9, **kw)
        raw = sso.minimize(cost, [(lo, hi)] * 9, distance="raw", **kw)
        wins += normed.fun < raw.fun
    assert wins >= 9


def test_evaluations_per_iteration_paper_settings():
    p = problem("rastrigin", shifted=True)
    res = sso.minimize(p, p.bounds, vectorized=True, seed=3)
    per_iter = np.diff(res.history.nfev)
    assert np.all(per_iter >= 30) and np.all(per_iter <= 30 + (30 - res.n_females) // 2)
    assert res.nfev == 30 + per_iter.sum()


def test_docstring_examples_and_parameters_documented():
    import doctest
    import inspect

    import sso._minimize

    for module in (sso, sso._minimize):
        failed, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert attempted > 0 and failed == 0
    doc = sso.minimize.__doc__
    params = doc.split("Parameters\n    ----------")[1].split("Returns\n")[0]
    for name in inspect.signature(sso.minimize).parameters:
        assert f"\n    {name} :" in params, name
    for topic in (
        "Normalised distances",
        "Minimisation weights",
        "Repulsion sign",
        "Bounds",
        "Random numbers",
    ):
        assert topic in doc
