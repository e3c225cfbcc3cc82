"""The optimizers' determinism, executors, settings, callback and progress; SSO as sso.minimize."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from _optimizer_cases import BOX3, NAMES, SMALL, assert_same, check_consistent, run, sphere3

import sso
from reports.optimizers import OPTIMIZERS, DESettings, IterationInfo, SSOSettings, minimize


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_result_other_seed_other_result(name):
    a, b, c = run(name, seed=5), run(name, seed=5), run(name, seed=6)
    assert_same(a, b)
    assert not np.array_equal(a.history.x, c.history.x)
    assert a.x.tolist() != c.x.tolist()


@pytest.mark.parametrize("name", NAMES)
def test_executor_gives_the_same_result(name):
    calls = []

    def cost(X):
        calls.append(X.shape)
        return sphere3(X)

    with ThreadPoolExecutor(max_workers=2) as pool:
        pooled = run(name, cost, executor=pool)
    assert set(calls) == {(1, 3)} and len(calls) == 137
    assert_same(pooled, run(name))


@pytest.mark.parametrize("name", NAMES)
def test_settings_from_a_dict_equal_the_dataclass(name):
    opt = OPTIMIZERS[name]
    assert_same(run(name), run(name, settings=opt.settings(**SMALL[name])))


def test_de_mutation_from_a_toml_list():
    assert DESettings(mutation=[0.4, 0.9]).mutation == (0.4, 0.9)


@pytest.mark.parametrize("name", NAMES)
def test_callback_sees_every_iteration_and_can_stop(name):
    seen: list[IterationInfo] = []
    res = run(name, callback=seen.append)
    assert [i.iteration for i in seen] == list(range(len(seen)))
    assert len(seen) in (res.nit, res.nit + 1)  # a last iteration cut by the budget is not seen
    for info in seen:
        assert info.fun == res.history.best_fun[info.iteration]
        assert sphere3(info.x[None])[0] == info.fun

    stopped = run(name, callback=lambda info: info.iteration == 2)
    assert stopped.nit == 2 and stopped.nfev < 137 and "callback" in stopped.message
    check_consistent(stopped, sphere3, BOX3, None)


@pytest.mark.parametrize("name", NAMES)
def test_progress_prints_a_line_per_iteration(name, capsys):
    res = run(name, progress=True)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == res.nit + 1
    assert all(line.startswith(f"{name}: iteration") and "/137" in line for line in lines)
    assert "evals/s" in lines[-1]


def test_sso_with_an_iteration_cap_equals_sso_minimize():
    direct = sso.minimize(
        sphere3, BOX3, n_spiders=12, n_iterations=7, pf=0.6, seed=11, vectorized=True
    )
    settings_ = {"n_spiders": 12, "n_iterations": 7, "pf": 0.6}
    ours = minimize("sso", sphere3, BOX3, budget=10_000, seed=11, settings=settings_)
    assert np.array_equal(ours.x, direct.x) and ours.fun == direct.fun
    assert (ours.nfev, ours.nit, ours.n_failed) == (direct.nfev, direct.nit, direct.n_failed)
    for key in ("x", "fun", "iteration", "best_fun"):
        assert np.array_equal(getattr(ours.history, key), getattr(direct.history, key)), key
    assert "cap" in ours.message and ours.nfev < 10_000


def test_sso_iterates_until_the_budget_without_a_cap():
    res = minimize("sso", sphere3, BOX3, budget=2000, seed=0, settings=SSOSettings(n_spiders=5))
    assert res.nfev == 2000 and res.nit > 100
