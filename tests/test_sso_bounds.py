"""sso.minimize's bounds: every point evaluated inside the box, clip and reflect."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import sso
from sso.testfunctions import problem, sphere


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
