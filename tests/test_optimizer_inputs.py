"""Bad input to the optimizers: unknown names, settings, budgets, bounds and seeds are refused."""

from __future__ import annotations

import numpy as np
import pytest
from _optimizer_cases import BOX3, NAMES, run, sphere3

from reports.optimizers import OPTIMIZERS, DESettings, minimize


def test_unknown_optimizer():
    with pytest.raises(ValueError, match="'nelder'.*" + ".*".join(sorted(OPTIMIZERS))):
        minimize("nelder", sphere3, BOX3, budget=10, seed=0)


@pytest.mark.parametrize(
    "name, bad, match",
    [
        ("sso", {"n_spider": 3}, "n_spider"),
        ("sso", {"n_spiders": "30"}, "n_spiders"),
        ("sso", {"n_spiders": True}, "n_spiders"),
        ("sso", {"pf": 1.5}, "pf"),
        ("sso", {"n_iterations": 2.0}, "n_iterations"),
        ("de", {"popsize": 0}, "popsize"),
        ("de", {"mutation": 0.5}, "mutation"),
        ("de", {"mutation": (0.5, 2.0)}, "mutation"),
        ("de", {"strategy": "best3bin"}, "strategy"),
        ("de", {"recombination": "high"}, "recombination"),
        ("cmaes", {"sigma0": 0.0}, "sigma0"),
        ("cmaes", {"popsize": 1}, "popsize"),
        ("random", {"batch_size": 0}, "batch_size"),
        ("random", {"seed": 1}, "seed"),
    ],
)
def test_bad_settings_name_the_key(name, bad, match):
    with pytest.raises(ValueError, match=match):
        run(name, settings=bad)


def test_settings_of_another_optimizer_are_refused():
    with pytest.raises(TypeError, match="SSOSettings"):
        run("sso", settings=DESettings())


@pytest.mark.parametrize(
    "budget, error, match",
    [
        (0, ValueError, "budget"),
        (-3, ValueError, "budget"),
        (True, TypeError, "budget"),
        (100.0, TypeError, "budget"),
        (29, ValueError, "below the 30 evaluations SSO needs"),
    ],
)
def test_bad_budget(budget, error, match):
    with pytest.raises(error, match=match):
        minimize("sso", sphere3, BOX3, budget=budget, seed=0)


@pytest.mark.parametrize(
    "bounds, match",
    [
        ([(0.0, 1.0), (2.0, 2.0)], "low < high; variable 1"),
        ([(1.0, 0.0)], "low < high; variable 0"),
        ([(0.0, np.inf)], "finite"),
        ([(0.0, np.nan)], "finite"),
        ([0.0, 1.0], "pairs"),
        ([], "pairs"),
        ([(0.0, 1.0, 2.0)], "pairs"),
        ([("a", "b")], "pairs"),
    ],
)
@pytest.mark.parametrize("name", NAMES)
def test_bad_bounds(name, bounds, match):
    with pytest.raises(ValueError, match=match):
        minimize(name, sphere3, bounds, budget=50, seed=0)


@pytest.mark.parametrize("seed, error", [(-1, ValueError), (1.0, TypeError), (None, TypeError)])
def test_bad_seed(seed, error):
    with pytest.raises(error, match="seed"):
        minimize("random", sphere3, BOX3, budget=50, seed=seed)
