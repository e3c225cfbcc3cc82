"""The optimizers' libraries: no warnings, no files, a private random state, and they optimise."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from _optimizer_cases import BOX9, NAMES, assert_same, run, sphere3, sphere9

from reports.optimizers import minimize


@pytest.mark.parametrize("name", NAMES)
def test_no_warnings_no_files_and_private_random_state(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quiet = run(name)

    def noisy(X):  # a cost that draws from numpy's global random state
        np.random.random(5)
        return sphere3(X)

    np.random.seed(0)
    assert_same(run(name, noisy), quiet)
    assert os.listdir(tmp_path) == []


def test_every_optimizer_optimises():
    """On the off-centre 9-d sphere with 1000 evaluations, beat the median random point."""
    rng = np.random.default_rng(12345)
    median = float(np.median(sphere9(0.01 + rng.random((1000, 9)) * (50 - 0.01))))
    for name in NAMES:
        res = minimize(name, sphere9, BOX9, budget=1000, seed=2)
        assert res.nfev == 1000
        assert res.fun < median, (name, res.fun, median)
    cmaes = minimize("cmaes", sphere9, BOX9, budget=1000, seed=2)
    assert cmaes.fun < 0.01 * median  # a real optimizer, not luck
