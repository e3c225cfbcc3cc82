"""The optimizer registry: equal budgets, determinism, replay checkpoints, faults, bad input."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sso
from reports.optimizers import (
    OPTIMIZERS,
    DESettings,
    IterationInfo,
    OptimizeResult,
    SSOSettings,
    minimize,
)

NAMES = ["sso", "de", "cmaes", "random"]
BOX3 = [(-2.0, 3.0), (0.5, 4.0), (-1.0, 1.0)]
CENTRE3 = np.array([1.7, 1.1, -0.4])
BOX9 = [(0.01, 50.0)] * 9
CENTRE9 = np.linspace(8.0, 41.0, 9)  # off the centre 25 of the box
# Small populations so that budget 137 means many iterations and a cut last batch.
SMALL = {
    "sso": {"n_spiders": 10},
    "de": {"popsize": 3},
    "cmaes": {"popsize": 8},
    "random": {"batch_size": 11},
}


def sphere3(X):
    return ((np.asarray(X) - CENTRE3) ** 2).sum(axis=1)


def sphere9(X):
    return ((np.asarray(X) - CENTRE9) ** 2).sum(axis=1)


def rosenbrock3(X):
    X = np.asarray(X)
    return (100 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1 - X[:, :-1]) ** 2).sum(axis=1)


def run(name, cost=sphere3, budget=137, seed=0, **kw):
    kw.setdefault("settings", SMALL[name])
    return minimize(name, cost, BOX3, budget=budget, seed=seed, **kw)


def assert_same(a: OptimizeResult, b: OptimizeResult) -> None:
    """Bit-for-bit equality of every field, history included.

    ``n_evaluated`` counts the evaluations a call made for real, so a resumed run, served
    part of its evaluations from its checkpoint, has fewer; it is checked to be at most nfev.
    """
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "n_evaluated":
            assert 0 <= va <= a.nfev and 0 <= vb <= b.nfev
        elif f.name == "history":
            for g in dataclasses.fields(va):
                ha, hb = getattr(va, g.name), getattr(vb, g.name)
                assert ha.dtype == hb.dtype and np.array_equal(ha, hb), g.name
        elif isinstance(va, np.ndarray):
            assert np.array_equal(va, vb), f.name
        else:
            assert va == vb, f.name


def check_consistent(res: OptimizeResult, cost, bounds, budget: int | None) -> None:
    h = res.history
    if budget is not None:
        assert res.nfev == budget
    assert h.x.shape == (res.nfev, len(bounds)) and h.fun.shape == h.iteration.shape == (res.nfev,)
    assert h.best_fun.shape == (res.nit + 1,)
    assert h.iteration[0] == 0 and h.iteration[-1] == res.nit
    assert np.all(np.diff(h.iteration) >= 0) and np.all(np.diff(h.best_fun) <= 0)
    assert res.fun == h.best_fun[-1] == h.fun.min()
    lo, hi = np.array(bounds).T
    assert np.all(h.x >= lo) and np.all(h.x <= hi)
    assert np.all(res.x >= lo) and np.all(res.x <= hi)
    assert cost(res.x[None, :])[0] == res.fun
    assert res.n_failed == int(np.count_nonzero(np.isinf(h.fun)))
    for arr in (res.x, h.x, h.fun, h.iteration, h.best_fun):
        assert not arr.flags.writeable


# -- equal budget -----------------------------------------------------------------------------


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


@pytest.mark.parametrize("name", ["de", "cmaes"])
def test_library_that_stops_on_its_own_is_restarted(name):
    """A flat cost makes DE converge (all costs equal) and CMA-ES stop (flat fitness)."""

    def flat(X):
        return np.ones(len(X))

    res = run(name, flat, settings={"popsize": 5 if name == "cmaes" else 1})
    check_consistent(res, flat, BOX3, 137)
    assert "restarted" in res.message
    assert_same(res, run(name, flat, settings={"popsize": 5 if name == "cmaes" else 1}))


@settings(max_examples=25, deadline=None)
@given(name=st.sampled_from(NAMES), budget=st.integers(10, 160), seed=st.integers(0, 2**40))
def test_any_budget_is_spent_exactly(name, budget, seed):
    res = run(name, budget=budget, seed=seed)
    check_consistent(res, sphere3, BOX3, budget)


# -- determinism, executor, callback, progress --------------------------------------------------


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
    assert opt.label in {"SSO", "DE", "CMA-ES", "random search"}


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


# -- failed evaluations -------------------------------------------------------------------------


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


# -- checkpoint replay --------------------------------------------------------------------------


class Interrupting:
    """The sphere, interrupted (as by Ctrl-C) at call ``at``; counts the rows it evaluates."""

    def __init__(self, at: int | None = None) -> None:
        self.at, self.calls, self.rows = at, 0, 0

    def __call__(self, X):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        self.rows += len(X)
        return sphere3(X)


@pytest.mark.parametrize("name", NAMES)
def test_interrupted_run_resumes_bit_identical(name, tmp_path):
    reference = run(name)
    path = tmp_path / "run.npz"
    with pytest.raises(KeyboardInterrupt):
        run(name, Interrupting(at=5), checkpoint=path)
    logged = np.load(path)["x"].shape[0]
    assert 0 < logged < 137
    resumed_cost = Interrupting()
    resumed = run(name, resumed_cost, checkpoint=path)
    assert_same(resumed, reference)
    assert resumed_cost.rows == 137 - logged  # the logged costs were replayed, not evaluated
    assert resumed.n_evaluated == 137 - logged and reference.n_evaluated == 137
    assert path.exists() and np.load(path)["x"].shape[0] == 137

    again = Interrupting()
    replayed = run(name, again, checkpoint=path)
    assert_same(replayed, reference)  # a finished log: no evaluation
    assert again.rows == 0 and replayed.n_evaluated == 0


@pytest.mark.parametrize("name", NAMES)
def test_run_stopped_by_the_callback_resumes_bit_identical(name, tmp_path):
    path = tmp_path / "run.npz"
    stopped = run(name, checkpoint=path, callback=lambda info: info.iteration == 3)
    assert stopped.nfev < 137
    with ThreadPoolExecutor(max_workers=2) as pool:
        assert_same(run(name, checkpoint=path, executor=pool), run(name))


def test_checkpoint_of_another_run_is_refused(tmp_path):
    path = tmp_path / "run.npz"
    run("random", budget=60, checkpoint=path)
    for kw, word in [
        ({"seed": 1}, "seed"),
        ({"budget": 61}, "budget"),
        ({"settings": {"batch_size": 12}}, "settings"),
    ]:
        with pytest.raises(ValueError, match=word):
            run("random", **{"budget": 60, "checkpoint": path, **kw})
    with pytest.raises(ValueError, match="optimizer"):
        minimize("de", sphere3, BOX3, budget=60, seed=0, checkpoint=path)
    with pytest.raises(ValueError, match="bounds"):
        minimize("random", sphere3, BOX3[:2], budget=60, seed=0, checkpoint=path,
                 settings=SMALL["random"])  # fmt: skip


def test_tampered_or_corrupt_checkpoint(tmp_path):
    path = tmp_path / "run.npz"
    run("cmaes", budget=40, checkpoint=path)
    with np.load(path) as z:
        data = dict(z)
    data["x"][17, 1] = np.nextafter(data["x"][17, 1], np.inf)
    np.savez(path, **data)
    with pytest.raises(RuntimeError, match="does not belong to this run"):
        run("cmaes", budget=40, checkpoint=path)
    path.write_bytes(b"not an npz")
    with pytest.raises(ValueError, match=str(path.name)):
        run("cmaes", budget=40, checkpoint=path)
    with pytest.raises(ValueError, match="folder"):
        run("cmaes", budget=40, checkpoint=tmp_path / "missing" / "run.npz")
    assert sorted(os.listdir(tmp_path)) == ["run.npz"]  # no temporary file left


# -- bad input ----------------------------------------------------------------------------------


def test_unknown_optimizer():
    with pytest.raises(ValueError, match="'nelder'.*cmaes.*de.*random.*sso"):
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


# -- the libraries ------------------------------------------------------------------------------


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


def test_importing_the_registry_imports_no_robot_and_no_library():
    code = (
        "import sys, reports.optimizers; "
        "print(sorted({m.split('.')[0] for m in sys.modules} & "
        "{'model', 'fuzzy', 'casadi', 'scipy', 'cma'}))"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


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
