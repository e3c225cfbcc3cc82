"""sso.minimize's failed evaluations: raised, NaN or inf costs, failed batches, reraise."""

from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from _sso_cases import BOX9, assert_same_result

import sso
from sso.testfunctions import sphere


def flaky(x):
    """Raises on part of the space, NaN on another, inf on a third."""
    if x[0] > 2.0:
        raise RuntimeError("simulation diverged")
    if x[1] > 2.0:
        return float("nan")
    if x[2] < -3.0:
        return float("inf")
    return float(np.sum(x**2))


def test_partial_failures_do_not_stop_the_search():
    res = sso.minimize(flaky, BOX9, seed=2, n_iterations=30)
    h = res.history
    assert res.success and np.isfinite(res.fun)
    assert 0 < res.n_failed == np.count_nonzero(h.failed) < res.nfev
    assert np.all(h.fun[h.failed] == np.inf)
    bad = (h.x[:, 0] > 2.0) | (h.x[:, 1] > 2.0) | (h.x[:, 2] < -3.0)
    np.testing.assert_array_equal(h.failed, bad)
    assert res.fun < 1.0  # still converges on the valid part
    assert f"{res.n_failed} of {res.nfev} evaluations failed" in res.message
    # The same with the failures inside a vectorized batch (NaN entries).
    vec = sso.minimize(
        lambda X: np.array([flaky_nan(x) for x in X]),
        BOX9,
        seed=2,
        n_iterations=30,
        vectorized=True,
    )
    assert_same_result(res, dataclasses.replace(vec, message=res.message))


def flaky_nan(x):
    try:
        return flaky(x)
    except RuntimeError:
        return float("nan")


def test_failed_batch_and_all_failures():
    calls = []

    def batch_raises_once(X):
        calls.append(len(X))
        if len(calls) == 2:
            raise RuntimeError("worker lost")
        return sphere(X)

    res = sso.minimize(batch_raises_once, BOX9, seed=0, n_iterations=3, vectorized=True)
    assert res.n_failed == calls[1] == 30 and res.success

    def always(x):
        raise ValueError("no")

    res = sso.minimize(always, BOX9, n_spiders=5, n_iterations=3, seed=0)
    assert not res.success and res.status == 4 and res.fun == np.inf
    assert res.n_failed == res.nfev > 0


def test_reraise_for_debugging():
    with pytest.raises(RuntimeError, match="diverged"):
        sso.minimize(flaky, BOX9, seed=2, n_iterations=30, reraise=True)
    with ThreadPoolExecutor(2) as ex, pytest.raises(RuntimeError, match="diverged"):
        sso.minimize(flaky, BOX9, seed=2, n_iterations=30, reraise=True, executor=ex)
