"""sso.minimize's result: same seed same bits, a consistent history, vectorized and pooled runs."""

from __future__ import annotations

import dataclasses
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from _sso_cases import BOX9, assert_same_result, batch_sphere, point_sphere

import sso
from sso.testfunctions import sphere


def test_docstring_example_runs():
    res = sso.minimize(lambda x: float(np.sum(x**2)), [(-5.0, 5.0)] * 3, n_iterations=40, seed=1)
    assert res.fun < 0.1 and res.nit == 40 and res.success


def test_same_seed_bit_identical_and_other_seed_differs():
    a = sso.minimize(point_sphere, BOX9, seed=7, n_iterations=10)
    b = sso.minimize(point_sphere, BOX9, seed=7, n_iterations=10)
    assert_same_result(a, b)
    c = sso.minimize(point_sphere, BOX9, seed=8, n_iterations=10)
    assert not np.array_equal(a.history.x, c.history.x)


def test_generator_seed_accepted():
    a = sso.minimize(point_sphere, BOX9, seed=np.random.default_rng(3), n_iterations=3)
    b = sso.minimize(point_sphere, BOX9, seed=3, n_iterations=3)
    assert_same_result(a, b)


def test_result_and_history_are_consistent():
    n, iters = 30, 12
    res = sso.minimize(point_sphere, BOX9, n_spiders=n, n_iterations=iters, seed=0)
    h = res.history
    assert res.nit == iters and res.status == 0 and res.success
    assert res.nfev == h.x.shape[0] == h.fun.size == h.nfev[-1]
    assert h.best_fun.shape == h.nfev.shape == (iters + 1,)
    assert np.all(np.diff(h.best_fun) <= 0)
    assert res.fun == h.fun.min() == h.best_fun[-1]
    np.testing.assert_array_equal(res.x, h.x[np.argmin(h.fun)])
    assert res.fun == point_sphere(res.x)
    n_males = n - res.n_females
    for k in range(iters + 1):
        in_k = h.iteration == k
        assert np.count_nonzero(in_k & ~h.brood) == n  # one batch of N moved spiders
        assert np.count_nonzero(in_k & h.brood) <= (0 if k == 0 else n_males // 2)
    assert h.brood.any()  # mating happened
    np.testing.assert_array_equal(h.fun, [point_sphere(x) for x in h.x])
    assert res.population.shape == (n, 9) and res.population_fun.shape == (n,)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.fun = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        res.x[0] = 1.0


def test_vectorized_equals_plain():
    a = sso.minimize(point_sphere, BOX9, seed=11, n_iterations=8)
    b = sso.minimize(batch_sphere, BOX9, seed=11, n_iterations=8, vectorized=True)
    assert_same_result(a, b)
    # A genuinely vectorized implementation gives the same bits too.
    c = sso.minimize(sphere, BOX9, seed=11, n_iterations=8, vectorized=True)
    assert_same_result(a, c)


def test_thread_executor_equals_plain():
    a = sso.minimize(point_sphere, BOX9, seed=5, n_iterations=6)
    with ThreadPoolExecutor(max_workers=3) as ex:
        b = sso.minimize(point_sphere, BOX9, seed=5, n_iterations=6, executor=ex)
    assert_same_result(a, b)


def test_process_executor_equals_plain():
    a = sso.minimize(point_sphere, BOX9, n_spiders=10, seed=5, n_iterations=4)
    with ProcessPoolExecutor(max_workers=2) as ex:
        b = sso.minimize(point_sphere, BOX9, n_spiders=10, seed=5, n_iterations=4, executor=ex)
    assert_same_result(a, b)
