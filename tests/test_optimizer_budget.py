"""Equal budgets: every optimizer spends exactly the evaluations it is given."""

from __future__ import annotations

import numpy as np
import pytest
from _optimizer_cases import (
    BOX3,
    BOX9,
    NAMES,
    RESTARTED,
    assert_same,
    check_consistent,
    rosenbrock3,
    run,
    sphere3,
    sphere9,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from reports.optimizers import OPTIMIZERS, minimize


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("cost", [sphere3, rosenbrock3])
def test_spends_exactly_the_budget(name, cost):
    res = run(name, cost)
    check_consistent(res, cost, BOX3, 137)
    assert res.optimizer == name and res.n_failed == 0 and res.nit >= 3
    assert "Budget of 137 evaluations spent" in res.message


@pytest.mark.parametrize("name", NAMES)
def test_default_settings_spend_exactly_the_budget(name):
    res = minimize(name, sphere9, BOX9, budget=137, seed=1)
    check_consistent(res, sphere9, BOX9, 137)


@pytest.mark.parametrize("name", RESTARTED)
def test_library_that_stops_on_its_own_is_restarted(name):
    """A flat cost makes DE converge (all costs equal) and CMA-ES stop (flat fitness)."""

    def flat(X):
        return np.ones(len(X))

    flat_settings = OPTIMIZERS[name].small_flat
    res = run(name, flat, settings=flat_settings)
    check_consistent(res, flat, BOX3, 137)
    assert "restarted" in res.message
    assert_same(res, run(name, flat, settings=flat_settings))


@settings(max_examples=25, deadline=None)
@given(name=st.sampled_from(NAMES), budget=st.integers(10, 160), seed=st.integers(0, 2**40))
def test_any_budget_is_spent_exactly(name, budget, seed):
    res = run(name, budget=budget, seed=seed)
    check_consistent(res, sphere3, BOX3, budget)
