"""The numpy reference: the 7 x K aggregation identity and the type reducers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy import LABELS, RULE_TABLE, IT2Controller, Partition, T1Controller, output_grid
from fuzzy import reference as ref

SLOW = settings(max_examples=25, deadline=None)

rule_tables = st.lists(
    st.lists(st.sampled_from(LABELS), min_size=7, max_size=7), min_size=7, max_size=7
).map(lambda rows: tuple(tuple(r) for r in rows))


@SLOW
@given(rule_tables, st.integers(0, 2**31), st.sampled_from([7, 33, 101]))
def test_grouped_aggregation_equals_literal_49_rules(table, seed, k):
    rng = np.random.default_rng(seed)
    e, de = rng.uniform(-1, 1, (2, 50))
    p = Partition.uniform()
    y = output_grid(k)
    w = ref.rule_firing(e, de, p, p)
    literal = ref.aggregate_rules(w, table, p, y)
    grouped = ref.aggregate_by_consequent(w, table, p, y)
    assert np.array_equal(literal, grouped)  # min/max are exact: bit-for-bit
    assert literal.max() > 0


def test_aggregation_identity_with_the_paper_table_and_it2_sets():
    c = IT2Controller()
    e, de = np.meshgrid(np.linspace(-1, 1, 31), np.linspace(-1, 1, 31))
    y = c.y
    for side in ("lower_partition", "upper_partition"):
        err = getattr(c.settings.error, side)
        out = getattr(c.settings.output, side)
        w = ref.rule_firing(e.ravel(), de.ravel(), err, err)
        assert np.array_equal(
            ref.aggregate_rules(w, RULE_TABLE, out, y),
            ref.aggregate_by_consequent(w, RULE_TABLE, out, y),
        )


@st.composite
def interval_sets(draw):
    """Random lower <= upper grades on K points, with zeros and plateaus."""
    k = draw(st.sampled_from([2, 3, 10, 51, 101]))
    n = 8
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    up = rng.uniform(0, 1, (n, k))
    up[rng.uniform(size=(n, k)) < 0.3] = 0.0  # holes in the upper set
    up[:, rng.integers(0, k)] = 1.0
    lo = up * rng.uniform(0, 1, (n, k))
    lo[rng.uniform(size=(n, k)) < 0.3] = 0.0
    lo[:, rng.integers(0, k)] = up[:, rng.integers(0, k)].clip(0.2, 1) * 0.5
    lo = np.minimum(lo, up)
    # A positive lower grade somewhere in every row (the controllers guarantee it).
    j = np.argmax(up, axis=1)
    lo[np.arange(n), j] = np.maximum(lo[np.arange(n), j], 0.1 * up[np.arange(n), j])
    if draw(st.booleans()):
        lo = up.copy()  # degenerate interval
    return output_grid(k), lo, up


@SLOW
@given(interval_sets())
def test_all_reducers_agree_with_brute_force(sets):
    y, lo, up = sets
    y_l, y_r = ref.reduce_brute_force(y, lo, up)
    assert np.all(y_l <= y_r + 1e-15)
    for name in ("closed_form", "km", "ekm", "eiasc"):
        got_l, got_r = ref.REDUCERS[name](y, lo, up)
        np.testing.assert_allclose(got_l, y_l, rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(got_r, y_r, rtol=0, atol=1e-12, err_msg=name)


@SLOW
@given(interval_sets(), st.integers(0, 2**31))
def test_interval_bounds_every_admissible_centroid_and_is_attained(sets, seed):
    # Independent of eq. (38): y_l and y_r are the min and max centroid over all weight
    # vectors L <= w <= U. Random and vertex weights never leave the interval ...
    y, lo, up = sets
    y_l, y_r = ref.reduce_brute_force(y, lo, up)
    rng = np.random.default_rng(seed)
    for _ in range(20):
        t = rng.uniform(size=lo.shape)
        if rng.uniform() < 0.5:
            t = np.round(t)
        w = lo + t * (up - lo)
        ok = w.sum(axis=1) > 0
        c = (w @ y)[ok] / w.sum(axis=1)[ok]
        assert np.all(c >= y_l[ok] - 1e-12) and np.all(c <= y_r[ok] + 1e-12)
    # ... and the bounds are attained by the switch-point weights.
    n = len(y)
    for j in range(lo.shape[0]):
        cand = []
        for m in range(1, n):
            w = np.concatenate([up[j, :m], lo[j, m:]])
            cand.append(np.dot(w, y) / w.sum())
        assert np.isclose(min(cand), y_l[j], rtol=0, atol=1e-12)


def test_iterative_reducers_report_few_iterations():
    c = IT2Controller()
    e, de = np.random.default_rng(1).uniform(-1, 1, (2, 400))
    y, lo, up, _ = ref.it2_aggregate(e, de, c.settings)
    _, _, km_its = ref.reduce_km(y, lo, up)
    _, _, ekm_its = ref.reduce_ekm(y, lo, up)
    assert 1 <= km_its.min() and km_its.max() <= 10
    assert 1 <= ekm_its.min() and ekm_its.max() <= 10


def test_km_cap_returns_nan_not_a_wrong_value():
    c = IT2Controller()
    e, de = np.random.default_rng(2).uniform(-1, 1, (2, 100))
    y, lo, up, _ = ref.it2_aggregate(e, de, c.settings)
    y_l, _, its = ref.reduce_km(y, lo, up, max_iterations=2)
    assert np.isnan(y_l).any()
    assert np.all(its[np.isnan(y_l), 0] == 2)  # NaN only where the cap was hit
    exact, _ = ref.reduce_brute_force(y, lo, up)
    ok = ~np.isnan(y_l)
    np.testing.assert_allclose(y_l[ok], exact[ok], rtol=0, atol=1e-12)


def test_reference_controllers_shapes_and_t1_it2_relation():
    t1, it2 = T1Controller(), IT2Controller()
    e = np.linspace(-1, 1, 6)[:, None]
    de = np.linspace(-1, 1, 4)[None, :]
    assert ref.t1_reference(e, de, t1.settings).shape == (6, 4)
    u, y_l, y_r = ref.it2_reference(e, de, it2.settings)
    assert u.shape == (6, 4) and np.all(y_l <= y_r)


@pytest.mark.parametrize("reducer", sorted(ref.REDUCERS))
def test_reference_reducers_on_the_controller(reducer):
    it2 = IT2Controller()
    e, de = np.random.default_rng(4).uniform(-1.1, 1.1, (2, 60))
    got = ref.it2_reference(e, de, it2.settings, reducer)
    want = ref.it2_reference(e, de, it2.settings, "brute_force")
    for g, w in zip(got, want, strict=True):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-12)
