"""Definitions of the SSO operators (counts, weights, vibrations, moves, mating)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import sso
from sso import _core

costs_strategy = arrays(
    np.float64,
    st.integers(2, 40),
    elements=st.one_of(
        st.floats(-1e6, 1e6, allow_nan=False),
        st.sampled_from([np.inf]),
    ),
)


@given(n=st.integers(2, 2000), u=st.floats(0.0, 1.0, exclude_max=True))
def test_female_count_definition(n, u):
    n_f = _core.female_count(n, u)
    assert n_f == math.floor((0.9 - 0.25 * u) * n)
    assert 1 <= n_f <= n - 1  # at least one female and one male
    assert 0.65 * n - 1 < n_f <= 0.9 * n


@settings(max_examples=25, deadline=None)
@given(n=st.integers(2, 60), seed=st.integers(0, 2**32 - 1))
def test_run_uses_the_female_count_drawn_first(n, seed):
    res = sso.minimize(
        lambda x: float(x @ x), [(-1.0, 1.0)] * 2, n_spiders=n, n_iterations=1, seed=seed
    )
    u = np.random.default_rng(seed).random()
    assert res.n_females == _core.female_count(n, u)


@given(costs_strategy)
def test_weights_definition(j):
    w = _core.weights(j)
    assert w.shape == j.shape
    assert np.all((w >= 0.0) & (w <= 1.0))
    finite = np.isfinite(j)
    if not finite.any():
        assert np.all(w == 1.0)
        return
    assert np.all(w[~finite] == 0.0)  # a failure weighs as the worst
    jf = j[finite]
    best, worst = jf.min(), jf.max()
    if best == worst:
        assert np.all(w[finite] == 1.0)
        return
    assert np.all(w[j == best] == 1.0)
    assert np.all(w[j == worst] == 0.0)
    expected = (worst - jf) / (worst - best)
    np.testing.assert_allclose(w[finite], expected, rtol=1e-12, atol=1e-12)
    # Monotone: a lower cost never weighs less.
    order = np.argsort(jf, kind="stable")
    assert np.all(np.diff(w[finite][order]) <= 1e-15)


def test_weights_huge_costs_do_not_overflow():
    w = _core.weights(np.array([-1e308, 0.0, 1e308]))
    np.testing.assert_allclose(w, [1.0, 0.5, 0.0])


@given(arrays(np.float64, st.integers(1, 40), elements=st.floats(-1e6, 1e6)))
def test_median_equals_numpy(v):
    assert _core.median(v) == np.median(v)


@given(arrays(np.float64, st.integers(2, 30), elements=st.floats(0.0, 1.0)), st.integers(1, 29))
def test_dominant_males_above_median(w, n_f):
    n_f = min(n_f, w.size - 1)
    dom = _core.dominant_males(w, n_f)
    wm = w[n_f:]
    med = np.median(wm)
    assert np.all(dom >= n_f)
    assert set(dom.tolist()) == {n_f + i for i in range(wm.size) if wm[i] > med}
    assert dom.size <= wm.size // 2


@given(
    x=arrays(np.float64, (6, 4), elements=st.floats(-10, 10)),
    w=arrays(np.float64, 6, elements=st.floats(0.0, 1.0)),
    r=arrays(np.float64, 4, elements=st.floats(0.0, 1.0, exclude_max=True)),
)
def test_brood_takes_each_coordinate_from_a_weighted_member(x, w, r):
    members = np.array([0, 2, 5])
    w = w.copy()
    w[5] = max(w[5], 0.1)  # the dominant male weighs more than 0
    b = _core.brood(x, w, members, r)
    for j in range(4):
        sources = [m for m in members if x[m, j] == b[j] and w[m] > 0]
        assert sources, (j, b[j])


def test_brood_roulette_frequencies():
    # Coordinate j comes from member k with probability w_k / sum(w) (eq. 54).
    x = np.array([[0.0] * 3, [1.0] * 3, [2.0] * 3])
    w = np.array([0.2, 0.0, 0.6])
    rng = np.random.default_rng(0)
    picks = np.array([_core.brood(x, w, np.array([0, 1, 2]), rng.random(3)) for _ in range(4000)])
    freq = [(picks == v).mean() for v in (0.0, 1.0, 2.0)]
    assert freq[1] == 0.0
    assert abs(freq[0] - 0.25) < 0.03 and abs(freq[2] - 0.75) < 0.03


def test_mating_sets_radius():
    u = np.array([[0.0, 0.0], [0.3, 0.4], [1.0, 1.0], [0.1, 0.0]])
    sets = _core.mating_sets(u, n_f=3, males=np.array([3]), radius=0.5)
    assert sets[0].tolist() == [0, 1]  # distances 0.1, 0.5 (included), 1.35


def _population():
    # Two females (0, 1) and two males (2, 3); spider 1 is the best.
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.5]])
    w = np.array([0.5, 1.0, 0.0, 0.8])
    return x, w


def test_female_attraction_and_repulsion_signs():
    x, w = _population()
    noise = np.full((4, 2), 0.5)  # rand - 1/2 = 0
    draws = np.zeros((4, 4))
    draws[:, 1] = 1.0  # alpha
    draws[:, 2] = 0.0  # beta: only the Vibc term is active
    # Heavier than spider 0 (w 0.5): spiders 1 (d^2 = 1) and 3 (d^2 = 0.5); s_c = 3.
    vibc = w[3] * math.exp(-0.5)
    # pf = 1: attraction, f0 + Vibc (s_c - f0).
    att = _core.move(x, x, w, 2, 1.0, draws, noise)
    np.testing.assert_allclose(att[0], vibc * x[3])
    # pf = 0: repulsion, f0 - Vibc (s_c - f0): the sign of the article, not a +.
    rep = _core.move(x, x, w, 2, 0.0, draws, noise)
    np.testing.assert_allclose(rep[0], -vibc * x[3])
    # The best spider (1) has no heavier spider and is its own s_b: it stays.
    np.testing.assert_array_equal(att[1], x[1])
    np.testing.assert_array_equal(rep[1], x[1])


def test_social_scalars_and_per_coordinate_noise():
    x, w = _population()
    draws = np.zeros((4, 4))
    draws[:, 0] = 0.0
    draws[:, 2] = 0.7  # beta only (alpha = 0): f0 moves along s_b - f0
    noise = np.full((4, 2), 0.5)
    out = _core.move(x, x, w, 2, 1.0, draws, noise)
    step = out[0] - x[0]
    direction = x[1] - x[0]
    assert abs(step[0] * direction[1] - step[1] * direction[0]) < 1e-15  # parallel
    np.testing.assert_allclose(step, 0.7 * math.exp(-1.0) * direction)
    # Noise: delta (rand - 1/2) with rand per coordinate, delta per spider.
    draws = np.zeros((4, 4))
    draws[:, 3] = 0.8
    noise = np.array([[0.9, 0.1], [0.5, 0.5], [0.5, 0.5], [0.0, 1.0]])
    out = _core.move(x, x, w, 2, 1.0, draws, noise)
    np.testing.assert_allclose(out[0] - x[0], [0.8 * 0.4, -0.8 * 0.4])


def test_male_moves():
    x, w = _population()
    draws = np.zeros((4, 4))
    draws[:, 1] = 0.5  # alpha
    draws[:, 3] = 1.0  # delta
    noise = np.array([[0.5, 0.5], [0.5, 0.5], [0.9, 0.9], [0.75, 0.25]])
    out = _core.move(x, x, w, 2, 1.0, draws, noise)
    # Male 3 (w 0.8 > median 0.4) is dominant: towards the nearest female (0 or 1 are
    # both at distance^2 0.5; the first is taken), with noise.
    vibf = w[0] * math.exp(-0.5)
    np.testing.assert_allclose(out[3], x[3] + 0.5 * vibf * (x[0] - x[3]) + [0.25, -0.25])
    # Male 2 (w 0 <= median) moves towards the weighted mean of the males, no noise.
    mean = (0.0 * x[2] + 0.8 * x[3]) / 0.8
    np.testing.assert_allclose(out[2], x[2] + 0.5 * (mean - x[2]))


def test_raw_distances_underflow_in_the_paper_box():
    # The deviation of normalised distances: in [0.01, 50]^9 raw distances between
    # uniform spiders are about 60 (the closest pair here about 25): exp(-d^2) is
    # 0 or below 1e-270 for every pair, far too small to move a coordinate.
    rng = np.random.default_rng(0)
    lo, hi = 0.01, 50.0
    x = lo + rng.random((30, 9)) * (hi - lo)
    off = ~np.eye(30, dtype=bool)
    raw = np.exp(-_core.squared_distances(x))[off]
    assert np.median(raw) == 0.0 and np.all(raw < 1e-270)
    normed = np.exp(-_core.squared_distances((x - lo) / (hi - lo)))[off]
    assert np.all(normed > 0.0) and np.median(normed) > 0.05
    # With raw distances a female's move is pure noise: every social term vanished.
    w = _core.weights(rng.random(30))
    draws = rng.random((30, 4))
    noise = rng.random((30, 9))
    moved = _core.move(x, x, w, 20, 0.7, draws, noise)
    np.testing.assert_array_equal(moved[:20], x[:20] + draws[:20, 3:4] * (noise[:20] - 0.5))
    moved_n = _core.move(x, (x - lo) / (hi - lo), w, 20, 0.7, draws, noise)
    assert np.any(moved_n[:20] != moved[:20])
