"""The graph builders of fuzzy.inference against the literal forms of fuzzy.reference."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy import LABELS, RULE_TABLE, IT2Controller, Partition, T1Controller, Triangle, inference
from fuzzy import reference as ref
from fuzzy.rules import rules_by_consequent
from fuzzy.sets import output_grid, triangle

SLOW = settings(max_examples=40, deadline=None)
T1 = T1Controller()
IT2 = IT2Controller()


def _dense_inputs():
    """A dense grid over and beyond [-1, 1], with every apex, foot and saturated corner."""
    special = [0.0, 1.0, -1.0, 1 / 3, -1 / 3, 2 / 3, -2 / 3, 0.2, -0.2, 0.8, -0.8, 1e-300]
    special += [-1e-300, 1 + 1e-16, -1 - 1e-16, 5.0, -5.0, np.inf, -np.inf]
    axis = np.concatenate([np.linspace(-1.25, 1.25, 201), special])
    e, de = np.meshgrid(axis, axis)
    return e.ravel(), de.ravel()


def test_controllers_match_the_literal_reference_on_a_dense_grid():
    e, de = _dense_inputs()
    np.testing.assert_allclose(T1(e, de), ref.t1_reference(e, de, T1.settings), rtol=0, atol=1e-13)
    got = IT2.evaluate(e, de)
    for reducer in ("brute_force", "closed_form"):
        want = ref.it2_reference(e, de, IT2.settings, reducer)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_allclose(g, w, rtol=0, atol=1e-12)


@pytest.mark.parametrize("e", [1.0, -1.0, 7.0, -np.inf, 0.0])
@pytest.mark.parametrize("de", [1.0, -1.0, -3.0, np.inf, 0.0])
def test_saturated_corners_match_the_reference(e, de):
    want = ref.it2_reference(e, de, IT2.settings, "brute_force")
    for g, w in zip(IT2.function(e, de), want, strict=True):
        assert abs(float(g) - float(w)) <= 1e-12
    assert abs(float(T1.function(e, de)) - float(ref.t1_reference(e, de, T1.settings))) <= 1e-13


def _km_function(k):
    lo, up = ca.SX.sym("lo", k), ca.SX.sym("up", k)
    y_l, y_r = inference.km_closed_form(output_grid(k), ca.vertsplit(lo), ca.vertsplit(up))
    return ca.Function("km", [lo, up], [y_l, y_r])


_KM = {k: _km_function(k) for k in (2, 3, 7, 20, 101)}


@st.composite
def interval_sets(draw):
    """Lower/upper grades like aggregated sets: sparse, clipped, ties, some L > 0."""
    k = draw(st.sampled_from(sorted(_KM)))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    up = rng.uniform(0.0, 1.0, k)
    up[rng.uniform(size=k) < draw(st.sampled_from([0.0, 0.5, 0.9]))] = 0.0  # sparse
    clip = draw(st.floats(0.05, 1.0))
    up = np.minimum(up, clip)  # flat tops: many equal grades
    ratio = rng.uniform(0.0, 1.0, k) if draw(st.booleans()) else np.ones(k)  # L = U ties
    lo = up * ratio
    lo[rng.uniform(size=k) < 0.3] = 0.0
    if not np.any(lo > 0):
        i = int(rng.integers(k))
        up[i] = max(up[i], 0.5)
        lo[i] = up[i] / 2
    return k, lo, up


@SLOW
@given(interval_sets())
def test_division_free_km_equals_the_literal_km(sets):
    # The scan compares fractions by cross-multiplication and divides once per endpoint;
    # at ties it may pick a neighbouring switch point whose value differs by rounding.
    k, lo, up = sets
    y_l, y_r = (float(v) for v in _KM[k](lo, up))
    want_l, want_r = ref.reduce_brute_force(output_grid(k), lo[None], up[None])
    assert abs(y_l - want_l[0]) <= 1e-12
    assert abs(y_r - want_r[0]) <= 1e-12
    # Mirrored sets give the exactly mirrored interval.
    m_l, m_r = (float(v) for v in _KM[k](lo[::-1].copy(), up[::-1].copy()))
    assert (m_l, m_r) == (-y_r, -y_l)


def test_km_single_point_and_all_weight_cases():
    k = 101
    lo, up = np.zeros(k), np.zeros(k)
    lo[30] = up[30] = 0.4  # one point: the interval collapses onto it
    assert tuple(float(v) for v in _KM[k](lo, up)) == pytest.approx((-0.4, -0.4), abs=1e-15)
    up[:] = 1.0  # upper everywhere, lower at one point: the widest interval
    want = ref.reduce_brute_force(output_grid(k), lo[None], up[None])
    got = [float(v) for v in _KM[k](lo, up)]
    np.testing.assert_allclose(got, [want[0][0], want[1][0]], rtol=0, atol=1e-12)


def test_min_max_primitives_are_exact():
    values = [0.0, -0.0, 1.0, 0.3, 0.30000000000000004, 1e-300, 5e-324, -2.5, 0.8]
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    f = ca.Function("mm", [a, b], [inference.minimum(a, b), inference.maximum(a, b)])
    pos = ca.Function("pos", [b], [inference.maximum(0.0, b)])
    for x in values:
        assert float(pos(x)) == max(0.0, x)
        for z in values:
            lo, hi = (float(v) for v in f(x, z))
            assert lo == min(x, z) and hi == max(x, z)


@st.composite
def partitions(draw):
    centres = np.arange(7) / 3.0 - 1.0
    sets = []
    for c in centres + np.array(draw(st.lists(st.floats(-0.05, 0.05), min_size=7, max_size=7))):
        left, right = draw(st.floats(0.2, 0.9)), draw(st.floats(0.2, 0.9))
        sets.append(Triangle(c - left, c, c + right, draw(st.floats(0.3, 1.0))))
    return Partition(LABELS, tuple(sets))


rule_tables = st.one_of(
    st.just(RULE_TABLE),
    st.lists(st.lists(st.sampled_from(LABELS), min_size=7, max_size=7), min_size=7, max_size=7).map(
        lambda rows: tuple(tuple(r) for r in rows)
    ),
)


@SLOW
@given(partitions(), partitions(), rule_tables, st.integers(0, 2**31))
def test_factored_rule_strengths_equal_the_literal_max_min(pe, pde, table, seed):
    # Shared-set factoring and sums of disjoint-support terms are exact: bit for bit.
    x, v = ca.SX.sym("e"), ca.SX.sym("de")
    groups = rules_by_consequent(table, LABELS)
    grades = [
        [triangle(z, s, inference.minimum, inference.maximum) for s in p.sets]
        for p, z in ((pe, x), (pde, v))
    ]
    strengths = inference.rule_strengths(
        grades[0],
        grades[1],
        groups,
        [(s.left, s.right) for s in pe.sets],
        [(s.left, s.right) for s in pde.sets],
    )
    f = ca.Function("f", [x, v], [ca.vertcat(*strengths)])
    rng = np.random.default_rng(seed)
    e = np.concatenate([rng.uniform(-1, 1, 300), [s.left for s in pe.sets], [0.0, 1.0, -1.0]])
    de = np.concatenate([rng.uniform(-1, 1, 300), [s.right for s in pde.sets], [0.0, -1, 1]])
    got = np.asarray(f.map(e.size)(e[None], de[None]))
    w = ref.rule_firing(e, de, pe, pde)
    want = np.zeros_like(got)
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            want[LABELS.index(label)] = np.maximum(want[LABELS.index(label)], w[r, c])
    assert np.array_equal(got, want)
