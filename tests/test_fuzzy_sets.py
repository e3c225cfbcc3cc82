"""Fuzzy sets, partitions, rule table and construction-time validation."""

import numpy as np
import pytest

from fuzzy import (
    LABELS,
    RULE_TABLE,
    IT2Controller,
    IT2Partition,
    Partition,
    T1Controller,
    Triangle,
    output_grid,
)
from fuzzy.rules import rules_by_consequent


def test_triangle_values():
    t = Triangle(-0.5, 0.0, 1.0, 0.8)
    x = np.array([-1.0, -0.5, -0.25, 0.0, 0.5, 1.0, 2.0])
    np.testing.assert_allclose(t(x), [0.0, 0.0, 0.4, 0.8, 0.4, 0.0, 0.0], rtol=0, atol=1e-15)
    assert np.isnan(t(np.nan))


def test_triangle_mirror_is_bitwise():
    t = Triangle(-0.3, 0.1, 0.7, 0.9)
    x = np.random.default_rng(0).uniform(-1, 1, 1000)
    assert np.array_equal(t(x), t.mirrored()(-x))


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 0.0, 1.0), "left < peak < right"),
        ((0.0, 1.0, 0.5), "left < peak < right"),
        ((0.0, 0.5, 1.0, 0.0), "height"),
        ((0.0, 0.5, 1.0, 1.5), "height"),
        ((0.0, np.nan, 1.0), "finite"),
    ],
)
def test_triangle_rejects_bad_parameters(args, match):
    with pytest.raises(ValueError, match=match):
        Triangle(*args)


def test_default_partition_is_the_documented_assumption():
    p = Partition.uniform()
    assert p.labels == LABELS
    np.testing.assert_allclose([t.peak for t in p.sets], np.arange(-3, 4) / 3, atol=1e-15)
    np.testing.assert_allclose([t.right - t.peak for t in p.sets], 1 / 3, atol=1e-15)
    assert all(t.height == 1.0 for t in p.sets)
    assert p.is_antisymmetric()
    q = IT2Partition.uniform()
    np.testing.assert_allclose([t.right - t.peak for t in q.lower], 0.2, atol=1e-15)
    assert all(t.height == 0.8 for t in q.lower)
    assert q.upper == p.sets and q.is_antisymmetric()


def test_rule_table_is_table_1_and_antisymmetric():
    assert len(RULE_TABLE) == 7 and all(len(r) == 7 for r in RULE_TABLE)
    # Spot checks against the paper's printed table (rows = error rate, columns = error).
    assert RULE_TABLE[0] == ("PB", "PB", "PB", "PB", "PM", "PS", "Z")
    assert RULE_TABLE[3] == ("PM", "PM", "PS", "Z", "NS", "NM", "NM")
    assert RULE_TABLE[6][0] == "Z" and RULE_TABLE[2][1] == "PM"
    neg = dict(zip(LABELS, LABELS[::-1], strict=True))
    for r in range(7):
        for c in range(7):
            assert RULE_TABLE[6 - r][6 - c] == neg[RULE_TABLE[r][c]]


def test_rules_by_consequent_partitions_all_49_rules():
    groups = rules_by_consequent(RULE_TABLE, LABELS)
    flat = sorted(rc for g in groups for rc in g)
    assert flat == [(r, c) for r in range(7) for c in range(7)]
    for l, g in enumerate(groups):
        assert all(RULE_TABLE[r][c] == LABELS[l] for r, c in g)


def test_output_grid_is_exactly_antisymmetric():
    for k in (2, 7, 100, 101):
        y = output_grid(k)
        assert y[0] == -1.0 and y[-1] == 1.0 and np.all(np.diff(y) > 0)
        assert np.array_equal(y[::-1], -y)


# ---- Bad input: each refused at construction with a message naming the problem ----------


def test_rule_table_wrong_number_of_rows():
    with pytest.raises(ValueError, match="6 rows but the error rate has 7 labels"):
        T1Controller(rule_table=RULE_TABLE[:6])


def test_rule_table_wrong_row_length():
    bad = (RULE_TABLE[0][:6],) + RULE_TABLE[1:]
    with pytest.raises(ValueError, match=r"row 0 \(NB\) has 6 entries"):
        IT2Controller(rule_table=bad)


def test_rule_table_unknown_label():
    bad = tuple(
        tuple("XL" if (r, c) == (2, 3) else x for c, x in enumerate(row))
        for r, row in enumerate(RULE_TABLE)
    )
    with pytest.raises(ValueError, match=r"entry \[2\]\[3\].*unknown output label 'XL'"):
        T1Controller(rule_table=bad)


def test_uncovered_universe_t1():
    narrow = Partition.uniform(half_width=0.1)
    msg = "error sets leave part of the universe.*no rule could fire"
    with pytest.raises(ValueError, match=msg):
        T1Controller(error=narrow)
    with pytest.raises(ValueError, match="error-rate sets leave part"):
        T1Controller(error_rate=narrow)


def test_uncovered_universe_touching_feet():
    # Feet meeting exactly: membership 0 at the meeting points x = +-1/6, +-1/2, +-5/6.
    touching = Partition.uniform(half_width=1 / 6)
    with pytest.raises(ValueError, match="uncovered"):
        T1Controller(error=touching)


def test_uncovered_universe_it2_lower_sets():
    part = IT2Partition.uniform(lower_half_width=0.1)
    with pytest.raises(ValueError, match="error lower sets leave part of the universe"):
        IT2Controller(error=part)


def test_output_set_invisible_on_grid():
    # K = 2 puts points only at -1 and 1, where NM..PM are all 0.
    with pytest.raises(ValueError, match="output set 'NM' is 0 at all K = 2 output points"):
        T1Controller(n_points=2)


@pytest.mark.parametrize("k", [1, 0, -3])
def test_k_below_two(k):
    with pytest.raises(ValueError, match="n_points"):
        T1Controller(n_points=k)
    with pytest.raises(ValueError, match="n_points"):
        IT2Controller(n_points=k)


def test_k_not_integer():
    with pytest.raises(ValueError, match="integer"):
        T1Controller(n_points=10.5)


def test_lower_above_upper():
    up = Partition.uniform()
    lo = list(Partition.uniform(half_width=0.2, height=0.8).sets)
    lo[5] = Triangle.symmetric(2 / 3, 0.5, 0.8)  # wider than its upper set
    with pytest.raises(ValueError, match="lower membership function of 'PM' is above its upper"):
        IT2Partition(up.labels, up.sets, tuple(lo))


def test_unknown_type_reducer_and_bad_iterations():
    with pytest.raises(ValueError, match="unknown type_reducer 'newton'"):
        IT2Controller(type_reducer="newton")
    with pytest.raises(ValueError, match="max_iterations"):
        IT2Controller(type_reducer="km", max_iterations=0)


def test_unknown_settings_are_refused():
    # min and max have one (inline) form: the former min_max setting is gone, not ignored.
    with pytest.raises(TypeError, match="min_max"):
        T1Controller(min_max="fast")
    with pytest.raises(TypeError, match="unknown"):
        IT2Controller(unknown=None)


def test_partition_label_errors():
    with pytest.raises(ValueError, match="unique"):
        Partition(("A", "A"), (Triangle(-1, 0, 1), Triangle(-1, 0, 1)))
    with pytest.raises(ValueError, match="2 labels but 1 sets"):
        Partition(("A", "B"), (Triangle(-1, 0, 1),))
    with pytest.raises(ValueError, match="unknown label 'QQ'"):
        Partition.uniform().index("QQ")


def test_wrong_partition_type():
    with pytest.raises(ValueError, match="IT2Partition"):
        IT2Controller(error=Partition.uniform())
    with pytest.raises(ValueError, match="fuzzy.Partition"):
        T1Controller(output=IT2Partition.uniform())
