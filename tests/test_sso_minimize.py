"""Behaviour of sso.minimize: determinism, bounds, faults, resume, executors, options."""

from __future__ import annotations

import dataclasses
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sso
from sso.testfunctions import SHIFT_FRACTIONS, problem, rastrigin, sphere

BOX9 = [(-5.12, 5.12)] * 9


def point_sphere(x):
    """Module-level (picklable) scalar cost for the process pool."""
    return float(sphere(x))


def batch_sphere(X):
    return np.array([point_sphere(x) for x in X])


def assert_same_result(a: sso.SSOResult, b: sso.SSOResult) -> None:
    """Bit-for-bit equality of every field, history included."""
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "history":
            for g in dataclasses.fields(va):
                np.testing.assert_array_equal(
                    getattr(va, g.name), getattr(vb, g.name), err_msg=g.name, strict=True
                )
        elif isinstance(va, np.ndarray):
            np.testing.assert_array_equal(va, vb, err_msg=f.name, strict=True)
        else:
            assert va == vb, f.name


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


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    lows=st.lists(st.floats(-100, 100), min_size=1, max_size=5),
    widths=st.lists(st.floats(1e-3, 100), min_size=5, max_size=5),
    boundary=st.sampled_from(["clip", "reflect"]),
)
def test_every_evaluated_point_inside_bounds(seed, lows, widths, boundary):
    lo = np.array(lows)
    hi = lo + np.array(widths[: lo.size])
    # A cost pulling towards a point far outside the box pushes spiders over it.
    target = hi + 10 * (hi - lo)
    res = sso.minimize(
        lambda X: np.sum((X - target) ** 2, axis=1),
        np.stack([lo, hi], 1),
        n_spiders=8,
        n_iterations=8,
        seed=seed,
        vectorized=True,
        boundary=boundary,
    )
    assert np.all(res.history.x >= lo) and np.all(res.history.x <= hi)


def test_clip_and_reflect_differ_and_reflect_mirrors():
    from sso._evaluate import Evaluator
    from sso._minimize import Settings, _Search

    s_clip = _Search(Settings(lower=(0.0, 0.0), upper=(1.0, 1.0)), Evaluator(sphere))
    s_refl = _Search(
        Settings(lower=(0.0, 0.0), upper=(1.0, 1.0), boundary="reflect"), Evaluator(sphere)
    )
    x = np.array([[1.25, -0.5], [2.5, 0.5]])
    np.testing.assert_allclose(s_clip.into_box(x), [[1.0, 0.0], [1.0, 0.5]])
    np.testing.assert_allclose(s_refl.into_box(x), [[0.75, 0.5], [0.5, 0.5]])
    p = problem("sphere", shifted=True)
    a = sso.minimize(p, p.bounds, vectorized=True, seed=0, n_iterations=5)
    b = sso.minimize(p, p.bounds, vectorized=True, seed=0, n_iterations=5, boundary="reflect")
    assert not np.array_equal(a.history.x, b.history.x)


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


class InterruptError(Exception):
    pass


@pytest.mark.parametrize("where", ["callback", "fun", "keyboard"])
def test_resume_after_interruption_equals_uninterrupted(tmp_path, where):
    kwargs = dict(n_spiders=20, n_iterations=12, seed=4)
    full = sso.minimize(rastrigin, BOX9, vectorized=True, **kwargs)
    path = tmp_path / "run.ckpt"

    def stop_cb(r):
        if r.nit == 5:
            raise InterruptError

    calls = {"n": 0}

    def stopping_fun(X):
        calls["n"] += 1
        if calls["n"] == 9:  # in the middle of an iteration
            raise KeyboardInterrupt if where == "keyboard" else InterruptError
        return rastrigin(X)

    if where == "callback":
        with pytest.raises(InterruptError):
            sso.minimize(
                rastrigin, BOX9, vectorized=True, checkpoint=path, callback=stop_cb, **kwargs
            )
    else:
        with pytest.raises((InterruptError, KeyboardInterrupt)):
            sso.minimize(
                stopping_fun, BOX9, vectorized=True, checkpoint=path, reraise=True, **kwargs
            )
    assert path.exists()
    resumed = sso.minimize(rastrigin, BOX9, vectorized=True, checkpoint=path, **kwargs)
    assert_same_result(full, resumed)
    assert [p.name for p in tmp_path.iterdir()] == ["run.ckpt"]  # no temp file left
    # Starting again on a finished checkpoint returns the result without evaluating.
    again = sso.minimize(
        lambda X: pytest.fail("evaluated"), BOX9, vectorized=True, checkpoint=path, **kwargs
    )
    assert_same_result(full, again)


def test_callback_stop_then_resume_and_extend(tmp_path):
    path = tmp_path / "c.pkl"
    full = sso.minimize(sphere, BOX9, vectorized=True, seed=9, n_iterations=10)
    seen = []

    def cb(r):
        seen.append(r.nit)
        assert isinstance(r, sso.IntermediateResult)
        assert r.population.shape == (30, 9) and r.fun <= r.population_fun.min()
        return r.nit == 3

    part = sso.minimize(
        sphere, BOX9, vectorized=True, seed=9, n_iterations=10, checkpoint=path, callback=cb
    )
    assert seen == [1, 2, 3] and part.nit == 3 and part.status == 3
    five = sso.minimize(sphere, BOX9, vectorized=True, seed=9, n_iterations=5, checkpoint=path)
    assert five.nit == 5
    ten = sso.minimize(sphere, BOX9, vectorized=True, seed=9, n_iterations=10, checkpoint=path)
    assert_same_result(full, ten)


def test_checkpoint_with_other_settings_is_refused(tmp_path):
    path = tmp_path / "c.pkl"
    sso.minimize(sphere, BOX9, vectorized=True, seed=1, n_iterations=1, checkpoint=path)
    with pytest.raises(ValueError, match="other settings"):
        sso.minimize(sphere, [(-5.0, 5.0)] * 9, vectorized=True, n_iterations=2, checkpoint=path)
    (tmp_path / "junk").write_bytes(b"not a pickle")
    with pytest.raises(ValueError, match="checkpoint"):
        sso.minimize(sphere, BOX9, vectorized=True, checkpoint=tmp_path / "junk")


def test_budget_and_target():
    res = sso.minimize(sphere, BOX9, vectorized=True, seed=0, n_iterations=1000, max_nfev=500)
    assert res.status == 2 and res.nfev <= 500 and res.nfev > 500 - 30
    res = sso.minimize(sphere, BOX9, vectorized=True, seed=0, n_iterations=1000, f_target=1.0)
    assert res.status == 1 and res.fun <= 1.0
    assert res.history.best_fun[-2] > 1.0  # stopped in the first iteration that got there


@pytest.mark.parametrize(
    ("bounds", "kwargs", "match"),
    [
        ([(0.0, 1.0), (1.0, 1.0)], {}, "low < high"),
        ([(0.0, 1.0), (2.0, 1.0)], {}, "low < high"),
        ([(0.0, np.inf)], {}, "finite"),
        ([(np.nan, 1.0)], {}, "finite"),
        ([0.0, 1.0], {}, "shape"),
        (np.zeros((0, 2)), {}, "shape"),
        ([(0.0, 1.0)], {"n_spiders": 1}, "n_spiders"),
        ([(0.0, 1.0)], {"pf": 1.5}, "pf"),
        ([(0.0, 1.0)], {"max_nfev": 10}, "max_nfev"),
        ([(0.0, 1.0)], {"boundary": "wrap"}, "boundary"),
        ([(0.0, 1.0)], {"distance": "cosine"}, "distance"),
        ([(0.0, 1.0)], {"vectorized": True, "executor": ThreadPoolExecutor(1)}, "exclusive"),
    ],
)
def test_bad_input_raises_before_any_evaluation(bounds, kwargs, match):
    calls = []
    with pytest.raises(ValueError, match=match):
        sso.minimize(lambda x: calls.append(x) or 0.0, bounds, **kwargs)
    assert calls == []


def test_checkpoint_directory_must_exist(tmp_path):
    calls = []
    with pytest.raises(ValueError, match="does not exist"):
        sso.minimize(
            lambda x: calls.append(x) or 0.0, BOX9, checkpoint=tmp_path / "missing" / "c.pkl"
        )
    assert calls == []


def test_n_spiders_type_checked():
    with pytest.raises(TypeError):
        sso.minimize(point_sphere, BOX9, n_spiders=2.5)


@pytest.mark.parametrize(
    ("fun", "vectorized", "exc"),
    [
        (lambda X: np.zeros((len(X), 1)), True, ValueError),
        (lambda X: np.zeros(len(X) - 1), True, ValueError),
        (lambda X: 0.0, True, ValueError),
        (lambda x: np.zeros(2), False, ValueError),
        (lambda x: "cost", False, TypeError),
    ],
)
def test_wrong_shapes_from_fun_raise_clearly(fun, vectorized, exc):
    with pytest.raises(exc, match="fun"):
        sso.minimize(fun, BOX9, vectorized=vectorized, n_iterations=2)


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
