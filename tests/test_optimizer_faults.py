"""Failed evaluations of the optimizers: counted, never the result; a malformed cost is an error."""

from __future__ import annotations

import numpy as np
import pytest
from _optimizer_cases import NAMES, run, sphere3


@pytest.mark.parametrize("name", NAMES)
def test_failed_evaluations_are_counted_and_never_the_result(name):
    calls = [0]

    def faulty(X):
        calls[0] += 1
        if calls[0] % 4 == 0:
            raise RuntimeError("simulation diverged")
        f = sphere3(X)
        f[X[:, 0] > 2.0] = np.nan
        f[X[:, 1] < 1.0] = np.inf
        return f

    res = run(name, faulty)
    h = res.history
    assert not np.any(np.isnan(h.fun)) and 0 < res.n_failed < 137
    assert res.n_failed == np.count_nonzero(np.isinf(h.fun))
    assert np.isfinite(res.fun) and res.fun == h.fun.min()
    assert res.x[0] <= 2.0 and res.x[1] >= 1.0
    assert f"{res.n_failed} of 137 evaluations failed" in res.message


@pytest.mark.parametrize("name", NAMES)
def test_all_evaluations_failing(name):
    res = run(name, lambda X: np.full(len(X), np.nan))
    assert res.nfev == 137 and res.n_failed == 137 and res.fun == np.inf
    assert np.all(np.isinf(res.history.best_fun))


@pytest.mark.parametrize("name", NAMES)
def test_a_cost_of_the_wrong_shape_is_an_error(name):
    with pytest.raises(ValueError, match=r"shape \(\d+,\)"):
        run(name, lambda X: np.zeros((len(X), 1)))
    with pytest.raises(TypeError, match="real numbers"):
        run(name, lambda X: ["a"] * len(X))
