"""sso.minimize's checkpoints: interrupted runs resume bit for bit, foreign ones are refused."""

from __future__ import annotations

import pytest
from _sso_cases import BOX9, assert_same_result

import sso
from sso.testfunctions import rastrigin, sphere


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
