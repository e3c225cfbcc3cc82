"""Mamdani inference, centroid and Karnik-Mendel type reduction as CasADi SX graphs.

Every builder takes and returns ``casadi.SX`` scalars (or Python lists of them) and adds
no branches except where stated, so the graphs compile to straight-line C.

Exact identities used to keep the graphs small and fast (each is tested against the
literal form of :mod:`fuzzy.reference` in ``tests/test_fuzzy_inference.py``):

* ``min``/``max`` are one ``fmin``/``fmax`` instruction each (:func:`minimum`,
  :func:`maximum`), compiled to static inline ``minsd``/``maxsd`` (no libm call, no
  branch on the data); the readable forms live in :mod:`fuzzy.reference`.
* Rule strengths per output label, ``F_l = max`` over the rules with consequent ``l``,
  share one ``min`` per shared input set (``max(min(m, a), min(m, b)) = min(m, max(a, b))``)
  and add, rather than compare, terms whose supports cannot overlap
  (:func:`rule_strengths`).
* With min implication and max aggregation, the aggregated output grade at point
  ``y_k`` is ``max_l min(F_l, mu_l(y_k))``: 7 x K terms instead of 49 x K.
* ``mu_l(y_k)`` are constants: terms with ``mu_l(y_k) = 0`` vanish (so each grid point
  under two overlapping triangles costs two ``min`` and one ``max``), and when
  ``mu_l(y_k)`` is at least the largest possible firing strength the ``min`` is ``F_l``.
* The output grid is exactly antisymmetric, so the centroid numerator is summed over
  mirrored pairs, ``sum_k y_k (mu_k - mu_{K-1-k})``; this makes ``u(-e, -de) = -u(e, de)``
  and ``u(0, 0) = 0`` hold bit for bit for antisymmetric sets and rule tables.
* Karnik-Mendel on K points: ``y_l = min_k y_l(k)``, ``y_r = max_k y_r(k)`` over the
  switch points ``k`` of the paper's eq. (38)-(41), found by a division-free scan
  (compare ``y_k D < N`` instead of fractions, against the best sums so far, each
  increment selected by the comparison) and one division per endpoint
  (:func:`km_closed_form`); agrees with the literal form to rounding (1e-15). gcc compiles
  the selections to branches, predicted well (each scan's tests are true up to its
  switch point, false after it).
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from fuzzy.sx_primitives import _tree, maximum, minimum
from fuzzy.type_reduction import eiasc, km_closed_form, km_iterative

__all__ = [
    "minimum",
    "maximum",
    "saturate",
    "nan_guard",
    "rule_strengths",
    "aggregate",
    "centroid",
    "km_closed_form",
    "km_iterative",
    "eiasc",
]


def saturate(x: ca.SX) -> ca.SX:
    """Clip to [-1, 1], keeping NaN.

    Parameters
    ----------
    x : casadi.SX, scalar
        Input (dimensionless).

    Returns
    -------
    casadi.SX, scalar
        ``1`` if ``x > 1``, ``-1`` if ``x < -1``, else ``x`` (so ``+-inf -> +-1`` and NaN
        stays NaN: both comparisons are false for NaN). Exact: no arithmetic on ``x``.
    """
    return ca.if_else(x > 1.0, 1.0, ca.if_else(x < -1.0, -1.0, x))


def nan_guard(value: ca.SX, e_sat: ca.SX, de_sat: ca.SX) -> ca.SX:
    """Return ``value``, or NaN when a saturated input is NaN.

    ``fmin``/``fmax`` (C99 semantics, also in CasADi's virtual machine) drop NaN, so the
    membership grades of a NaN input would silently be finite; this restores NaN-in,
    NaN-out.

    Parameters
    ----------
    value : casadi.SX, scalar
        The controller output.
    e_sat, de_sat : casadi.SX, scalar
        The saturated inputs (in [-1, 1] or NaN).

    Returns
    -------
    casadi.SX, scalar
        ``value`` when ``|e_sat| + |de_sat| <= 2``, else ``e_sat + de_sat`` (NaN).
    """
    ok = ca.fabs(e_sat) + ca.fabs(de_sat) <= 2.0
    return ca.if_else(ok, value, e_sat + de_sat)


Interval = tuple[float, float]
_EVERYWHERE: Interval = (-np.inf, np.inf)


def _disjoint(a: tuple[Interval, Interval], b: tuple[Interval, Interval]) -> bool:
    """Whether two boxes of open intervals in the ``(e, de)`` plane do not meet."""
    return any(p[1] <= q[0] or q[1] <= p[0] for p, q in zip(a, b, strict=True))


def _hull(boxes: Sequence[tuple[Interval, Interval]]) -> tuple[Interval, Interval]:
    return tuple((min(b[i][0] for b in boxes), max(b[i][1] for b in boxes)) for i in range(2))  # type: ignore[return-value]


def _max_disjoint(items: Sequence[tuple[ca.SX, tuple[Interval, Interval]]]):
    """``max`` of non-negative terms, each zero outside a known box; returns (expr, hull).

    Terms are split greedily into classes of pairwise disjoint boxes: at most one term of
    a class is non-zero at any input, so the class's sum is exactly its maximum. Only the
    classes are then compared.
    """
    classes: list[list[tuple[ca.SX, tuple[Interval, Interval]]]] = []
    for item in items:
        for cls in classes:
            if all(_disjoint(item[1], other[1]) for other in cls):
                cls.append(item)
                break
        else:
            classes.append([item])
    sums = [_tree(ca.plus, [expr for expr, _ in cls]) for cls in classes]
    return _tree(maximum, sums), _hull([box for _, box in items])


def rule_strengths(
    error_grades: Sequence[ca.SX],
    rate_grades: Sequence[ca.SX],
    groups: Sequence[Sequence[tuple[int, int]]],
    error_supports: Sequence[Interval] | None = None,
    rate_supports: Sequence[Interval] | None = None,
) -> list[ca.SX]:
    """Firing strength per output label, ``F_l = max_{(r, c) -> l} min(mu_rate_r, mu_err_c)``.

    Computed exactly with fewer ``min``/``max`` than the literal form, by two identities:

    * distributivity, ``max(min(m, a), min(m, b)) = min(m, max(a, b))``: the rules of a
      label that share an error-rate set (or an error set, whichever gives fewer ``min``)
      need one ``min``;
    * disjoint supports: a grade is positive exactly on the open support ``(left, right)``
      of its triangle, so the maximum of terms whose supports cannot overlap is their sum
      (one term is non-zero, the others are exact zeros).

    Parameters
    ----------
    error_grades : sequence of casadi.SX, length n_error
        Membership grades of the error in each error set (non-negative).
    rate_grades : sequence of casadi.SX, length n_rate
        Membership grades of the error rate in each error-rate set.
    groups : sequence, length n_out
        ``groups[l]`` lists the ``(rate_index, error_index)`` rules with consequent ``l``
        (from :func:`fuzzy.rules.rules_by_consequent`).
    error_supports, rate_supports : sequence of (float, float), optional
        Open supports ``(left, right)`` of the sets (outside, the grade is exactly 0).
        None: unknown (no sums are used).

    Returns
    -------
    list of casadi.SX, length n_out
        ``F_l`` (constant 0 for a label that no rule uses).
    """
    e_sup = list(error_supports or [_EVERYWHERE] * len(error_grades))
    r_sup = list(rate_supports or [_EVERYWHERE] * len(rate_grades))
    out = []
    for group in groups:
        if not group:
            out.append(ca.SX(0.0))
            continue
        by_rate: dict[int, list[int]] = {}
        by_error: dict[int, list[int]] = {}
        for r, c in group:
            by_rate.setdefault(r, []).append(c)
            by_error.setdefault(c, []).append(r)
        terms = []
        if len(by_rate) <= len(by_error):
            for r, cs in by_rate.items():
                inner, box = _max_disjoint([(error_grades[c], (e_sup[c], _EVERYWHERE)) for c in cs])
                terms.append((minimum(rate_grades[r], inner), (box[0], r_sup[r])))
        else:
            for c, rs in by_error.items():
                inner, box = _max_disjoint([(rate_grades[r], (_EVERYWHERE, r_sup[r])) for r in rs])
                terms.append((minimum(inner, error_grades[c]), (e_sup[c], box[1])))
        out.append(_max_disjoint(terms)[0])
    return out


def aggregate(strengths: Sequence[ca.SX], grades: np.ndarray, bound: float) -> list[ca.SX]:
    """Aggregated output set on the grid, ``mu_k = max_l min(F_l, G[l, k])``.

    Parameters
    ----------
    strengths : sequence of casadi.SX, length n_out
        Firing strength per output label, each in ``[0, bound]``.
    grades : numpy.ndarray, shape (n_out, K)
        Constant grades ``G[l, k]`` of output set ``l`` at grid point ``y_k``.
    bound : float
        An upper bound on every strength (the largest apex of the input sets): where
        ``G[l, k] >= bound`` the term is exactly ``F_l``.

    Returns
    -------
    list of casadi.SX, length K
        Aggregated grades (constant 0 where no output set reaches the point). Only the
        output sets that are positive at ``y_k`` enter (two for overlapping triangles).
    """
    out = []
    for k in range(grades.shape[1]):
        terms = []
        for l, strength in enumerate(strengths):
            g = float(grades[l, k])
            if g <= 0.0:
                continue
            terms.append(strength if g >= bound else minimum(strength, g))
        out.append(_tree(maximum, terms) if terms else ca.SX(0.0))
    return out


def centroid(grades: Sequence[ca.SX], y: np.ndarray) -> ca.SX:
    """Discrete centroid ``sum_k y_k mu_k / sum_k mu_k`` on an antisymmetric grid.

    Parameters
    ----------
    grades : sequence of casadi.SX, length K
        Grades ``mu_k`` of the aggregated set.
    y : numpy.ndarray, shape (K,)
        Grid with ``y[K-1-k] == -y[k]`` (see :func:`fuzzy.sets.output_grid`).

    Returns
    -------
    casadi.SX, scalar
        The centroid; summed over mirrored pairs (see the module notes).
    """
    n = len(grades)
    half = n // 2
    num = [float(y[k]) * (grades[k] - grades[n - 1 - k]) for k in range(half)]
    den = [grades[k] + grades[n - 1 - k] for k in range(half)]
    if n % 2:
        den.append(grades[half])
    return _tree(ca.plus, num) / _tree(ca.plus, den)
