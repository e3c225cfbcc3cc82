"""Properties of the T1 and IT2 controllers' CasADi Functions."""

import math
import pickle

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy import (
    LABELS,
    RULE_TABLE,
    IT2Controller,
    IT2Partition,
    Partition,
    T1Controller,
    Triangle,
)
from fuzzy import reference as ref

T1 = T1Controller()
IT2 = IT2Controller()
INF = math.inf

inside = st.floats(-1.0, 1.0, allow_nan=False)
anywhere = st.one_of(
    st.floats(-3.0, 3.0, allow_nan=False),
    st.floats(-1e300, 1e300, allow_nan=False),
    st.sampled_from([INF, -INF, 1.0, -1.0, 0.0, 1 / 3, -2 / 3]),
)
FAST = settings(max_examples=60, deadline=None)
SLOW = settings(max_examples=12, deadline=None)


def t1(e, de):
    return float(T1.function(e, de))


def it2(e, de, c=IT2):
    return tuple(float(v) for v in c.function(e, de))


def sat(x):
    return min(max(x, -1.0), 1.0)


@FAST
@given(anywhere, anywhere)
def test_outputs_in_universe_and_interval_ordered(e, de):
    u = t1(e, de)
    assert -1.0 <= u <= 1.0
    u2, y_l, y_r = it2(e, de)
    assert -1.0 <= y_l <= u2 <= y_r <= 1.0
    assert u2 == (y_l + y_r) / 2


def test_origin_is_exactly_zero():
    assert t1(0.0, 0.0) == 0.0
    assert it2(0.0, 0.0)[0] == 0.0
    u, y_l, y_r = it2(0.0, 0.0)
    assert y_l == -y_r < 0.0


@FAST
@given(anywhere, anywhere)
def test_odd_symmetry_is_bitwise(e, de):
    # Table 1 and the default sets are antisymmetric; the graphs preserve it exactly.
    assert t1(-e, -de) == -t1(e, de)
    u, y_l, y_r = it2(e, de)
    um, y_lm, y_rm = it2(-e, -de)
    assert (um, y_lm, y_rm) == (-u, -y_r, -y_l)


@FAST
@given(anywhere, anywhere)
def test_inputs_beyond_the_universe_saturate(e, de):
    assert t1(e, de) == t1(sat(e), sat(de))
    assert it2(e, de) == it2(sat(e), sat(de))


def test_saturation_is_not_vacuous():
    # The output is not constant near the edge, so the test above can fail.
    assert t1(0.9, 0.0) != t1(1.0, 0.0)
    assert it2(0.9, 0.0)[0] != it2(1.0, 0.0)[0]
    assert t1(5.0, -7.0) == t1(1.0, -1.0) and t1(INF, 0.2) == t1(1.0, 0.2)


@pytest.mark.parametrize("bad", [(math.nan, 0.0), (0.3, math.nan), (math.nan, math.nan)])
def test_nan_in_gives_nan_out(bad):
    assert math.isnan(t1(*bad))
    assert all(math.isnan(v) for v in it2(*bad))
    assert math.isnan(float(T1.pd_function(*bad, 1.0, 1.0, 1.0)))
    assert math.isnan(float(IT2.pd_function(*bad, 2.0, 0.5, 3.0)))
    assert np.isnan(T1(np.array([bad[0], 0.1]), np.array([bad[1], 0.1]))[0])
    assert not np.isnan(T1(np.array([bad[0], 0.1]), np.array([bad[1], 0.1]))[1])
    for v in ref.it2_reference(*bad, IT2.settings):
        assert np.isnan(v)
    assert np.isnan(ref.t1_reference(*bad, T1.settings))


def test_numpy_call_broadcasts():
    e = np.linspace(-1.5, 1.5, 7)[:, None]
    de = np.linspace(-1, 1, 5)[None, :]
    u = T1(e, de)
    assert u.shape == (7, 5)
    assert u[2, 3] == t1(e[2, 0], de[0, 3])
    u2, y_l, y_r = IT2.evaluate(e, de)
    assert u2.shape == y_l.shape == (7, 5) and np.array_equal(IT2(e, de), u2)
    assert T1(0.2, 0.1).shape == ()


def test_function_interface():
    for c, outs in ((T1, ["u"]), (IT2, ["u", "y_l", "y_r"])):
        f = c.function
        assert f.is_a("SXFunction")
        assert f.name_in() == ["e", "de"] and f.name_out() == outs
        assert all(f.size_in(i) == (1, 1) for i in range(2))
        assert c.pd_function.name_in() == ["e", "de", "k_p", "k_d", "k_o"]
        assert c.pd_function.name_out() == ["u"]


@FAST
@given(anywhere, anywhere, st.floats(-50, 50), st.floats(-50, 50), st.floats(-50, 50))
def test_pd_wrapper(e, de, k_p, k_d, k_o):
    with np.errstate(all="ignore"):
        se, sde = k_p * e, k_d * de
    if math.isnan(se) or math.isnan(sde):
        return
    assert float(T1.pd_function(e, de, k_p, k_d, k_o)) == k_o * t1(se, sde)
    assert float(IT2.pd_function(e, de, k_p, k_d, k_o)) == k_o * it2(se, sde)[0]


def test_map_and_embedding_in_a_larger_sx_graph():
    rng = np.random.default_rng(3)
    e, de = rng.uniform(-1.3, 1.3, (2, 64))
    mapped = np.array(IT2.function.map(64)(e[None], de[None])[0]).ravel()
    assert np.array_equal(mapped, [it2(a, b)[0] for a, b in zip(e, de, strict=True)])
    x = ca.SX.sym("x", 3)
    expr = (
        IT2.function(x[0] * x[2], x[1])[0]
        + 2 * T1.function(x[1], x[0])
        + IT2.pd_function(x[0], x[1], 0.5, 2.0, x[2])
    )
    g = ca.Function("g", [x], [expr])
    assert g.is_a("SXFunction")  # inlined as SX, not a call node
    for a, b, c in rng.uniform(-1.5, 1.5, (10, 3)):
        want = it2(a * c, b)[0] + 2 * t1(b, a) + c * it2(0.5 * a, 2.0 * b)[0]
        assert float(g([a, b, c])) == pytest.approx(want, abs=1e-15)


def test_pickle_and_from_settings_round_trip():
    c = IT2Controller(n_points=51, type_reducer="eiasc")
    d = pickle.loads(pickle.dumps(c))
    assert d.settings == c.settings and type(d) is IT2Controller
    assert it2(0.3, -0.4, d) == it2(0.3, -0.4, c)
    assert T1Controller.from_settings(T1.settings).settings == T1.settings
    with pytest.raises(ValueError, match="needs T1Settings"):
        T1Controller.from_settings(IT2.settings)


def test_graph_sizes_are_small():
    # The closed loop inlines three controllers per step: keep the graphs compact. (The
    # inline min/max take 5 instructions each; the bounds are below the old inline graphs,
    # 2530 and 6252 instructions.)
    assert T1.function.n_instructions() < 2400
    assert IT2.function.n_instructions() < 5500


# ---- against the literal numpy reference, with random (asymmetric) sets and tables ----


@st.composite
def partitions(draw, it2_sets=False):
    n = 7
    base = np.arange(n) / 3.0 - 1.0
    jitter = np.array(draw(st.lists(st.floats(-0.05, 0.05), min_size=n, max_size=n)))
    centres = base + jitter
    ups, los = [], []
    for c in centres:
        left = draw(st.floats(0.45, 0.7))
        right = draw(st.floats(0.45, 0.7))
        h = draw(st.floats(0.5, 1.0))
        ups.append(Triangle(c - left, c, c + right, h))
        f = draw(st.floats(0.6, 1.0))
        g = draw(st.floats(0.3, 1.0))
        los.append(Triangle(c - f * left, c, c + f * right, g * h))
    if it2_sets:
        return IT2Partition(LABELS, tuple(ups), tuple(los))
    return Partition(LABELS, tuple(ups))


rule_tables = st.lists(
    st.lists(st.sampled_from(LABELS), min_size=7, max_size=7), min_size=7, max_size=7
).map(lambda rows: tuple(tuple(r) for r in rows))
points = st.sampled_from([7, 20, 101])


def _sample(seed, n=40):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n)


@SLOW
@given(partitions(), partitions(), partitions(), rule_tables, points, st.integers(0, 2**31))
def test_t1_graph_matches_literal_reference(pe, pde, pu, table, k, seed):
    c = T1Controller(error=pe, error_rate=pde, output=pu, rule_table=table, n_points=k)
    e, de = _sample(seed)
    np.testing.assert_allclose(c(e, de), ref.t1_reference(e, de, c.settings), rtol=0, atol=1e-13)


@SLOW
@given(
    partitions(True),
    partitions(True),
    partitions(True),
    rule_tables,
    points,
    st.integers(0, 2**31),
)
def test_it2_graph_matches_brute_force_reference(pe, pde, pu, table, k, seed):
    c = IT2Controller(error=pe, error_rate=pde, output=pu, rule_table=table, n_points=k)
    e, de = _sample(seed)
    got = c.evaluate(e, de)
    want = ref.it2_reference(e, de, c.settings, "brute_force")
    for g, w in zip(got, want, strict=True):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-12)


@SLOW
@given(partitions(), partitions(), partitions(), rule_tables, points, st.integers(0, 2**31))
def test_it2_with_lower_equal_upper_is_t1(pe, pde, pu, table, k, seed):
    kw = {"rule_table": table, "n_points": k}
    c1 = T1Controller(error=pe, error_rate=pde, output=pu, **kw)
    c2 = IT2Controller(
        error=IT2Partition.from_type1(pe),
        error_rate=IT2Partition.from_type1(pde),
        output=IT2Partition.from_type1(pu),
        **kw,
    )
    e, de = _sample(seed)
    u1 = c1(e, de)
    u2, y_l, y_r = c2.evaluate(e, de)
    for v in (u2, y_l, y_r):
        np.testing.assert_allclose(v, u1, rtol=0, atol=1e-14)


def test_it2_with_lower_equal_upper_default_sets():
    p = Partition.uniform()
    c = IT2Controller(**{k: IT2Partition.from_type1(p) for k in ("error", "error_rate", "output")})
    e, de = _sample(11, 500)
    np.testing.assert_allclose(c(e, de), T1(e, de), rtol=0, atol=1e-14)
    assert not np.allclose(IT2(e, de), T1(e, de), atol=1e-3)  # the FOU does matter


def test_rule_table_is_used_as_data():
    flipped = tuple(row[::-1] for row in RULE_TABLE)
    c = T1Controller(rule_table=flipped)
    assert t1(0.8, 0.0) == -float(c.function(0.8, 0.0)) != 0.0


# ---- type reducers in the graph -------------------------------------------------------


@pytest.fixture(scope="module")
def reducers():
    return {r: IT2Controller(type_reducer=r) for r in ("km", "ekm", "eiasc")}


def test_graph_type_reducers_agree(reducers):
    e, de = _sample(5, 150)
    e = np.concatenate([e, [0.0, 1.0, -1.0, 3.0, 0.25]])
    de = np.concatenate([de, [0.0, 1.0, 0.5, -2.0, -0.25]])
    base = IT2.evaluate(e, de)
    for name, c in reducers.items():
        got = c.evaluate(e, de)
        for g, b in zip(got, base, strict=True):
            assert not np.any(np.isnan(g)), name
            np.testing.assert_allclose(g, b, rtol=0, atol=1e-12, err_msg=name)
        assert abs(float(c.function(0.0, 0.0)[0])) < 1e-15


@pytest.mark.parametrize("cap", [1, 2, 3])
def test_km_iteration_cap_gives_nan_exactly_when_unconverged(cap):
    c = IT2Controller(type_reducer="km", max_iterations=cap)
    e, de = _sample(9, 300)
    u, y_l, y_r = c.evaluate(e, de)
    y, lo, up, _ = ref.it2_aggregate(e, de, c.settings)
    _, _, its = ref.reduce_km(y, lo, up)
    # The graph performs `cap` updates plus one confirming update.
    np.testing.assert_array_equal(np.isnan(y_l), its[:, 0] > cap + 1)
    np.testing.assert_array_equal(np.isnan(y_r), its[:, 1] > cap + 1)
    if cap > 1:  # both outcomes occur, so the mask comparison above is not vacuous
        assert np.isnan(u).any() and not np.isnan(u).all()
    ok = ~np.isnan(u)
    np.testing.assert_allclose(u[ok], IT2(e, de)[ok], rtol=0, atol=1e-12)
