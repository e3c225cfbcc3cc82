"""Mamdani inference, centroid and Karnik-Mendel type reduction as CasADi SX graphs.

Every builder takes and returns ``casadi.SX`` scalars (or Python lists of them) and adds
no branches except where stated, so the graphs compile to straight-line C.

Exact identities used to keep the graphs small and fast (each is tested against the
literal form of :mod:`fuzzy.reference` in ``tests/test_fuzzy_inference.py``):

* ``min``/``max`` are emitted inline (:func:`minimum`, :func:`maximum`: compare-and-mask,
  no libm call, no branch), the one form in the library; the readable forms live in
  :mod:`fuzzy.reference`.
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
  (compare ``y_k D < N`` instead of fractions) and one division per endpoint
  (:func:`km_closed_form`); agrees with the literal form to rounding (1e-15).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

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


def _if_else_zero(condition: ca.SX, value: ca.SX) -> ca.SX:
    """``condition ? value : 0`` as one SX instruction (C: a compare-and-mask, no branch)."""
    return ca.SX.binary(ca.OP_IF_ELSE_ZERO, condition, value)


def _is_zero(x: Any) -> bool:
    return isinstance(x, int | float) and x == 0.0


def minimum(a: ca.SX, b: ca.SX) -> ca.SX:
    """``min(a, b)`` for finite operands, inlined in C (no libm call, no branch).

    ``(a < b ? a : 0) + (b <= a ? b : 0)``: exact, since exactly one term is non-zero
    for ordered operands and adding an exact zero changes no finite value (only the sign
    of a zero, which no result depends on). Two independent compares, each used once,
    compile to compare-and-mask instructions (a shared compare makes gcc branch). NaN
    operands only occur for NaN controller inputs, which :func:`nan_guard` maps to NaN.
    """
    return _if_else_zero(a < b, a) + _if_else_zero(b <= a, b)


def maximum(a: Any, b: ca.SX) -> ca.SX:
    """``max(a, b)`` as :func:`minimum`; ``max(0, b)`` is the single ``b > 0 ? b : 0``."""
    if _is_zero(a):
        return _if_else_zero(b > 0.0, b)
    return _if_else_zero(b < a, a) + _if_else_zero(a <= b, b)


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


def _tree(op, items: Sequence[ca.SX]) -> ca.SX:
    """Reduce with a balanced binary tree (shorter dependency chains in the C code)."""
    items = list(items)
    while len(items) > 1:
        nxt = [op(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
        if len(items) % 2:
            nxt.append(items[-1])
        items = nxt
    return items[0]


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


def _prefix(items: Sequence[ca.SX]) -> list[ca.SX]:
    """Running sums ``s[k] = items[0] + ... + items[k]``, accumulated left to right."""
    out = [items[0]]
    for item in items[1:]:
        out.append(out[-1] + item)
    return out


def _suffix(items: Sequence[ca.SX]) -> list[ca.SX]:
    """Running sums ``s[k] = items[k] + ... + items[-1]``, accumulated right to left."""
    return _prefix(items[::-1])[::-1]


def _mirror_sum(items: Sequence[ca.SX]) -> ca.SX:
    """Sum, pairing ``items[k]`` with ``items[K-1-k]`` first.

    A mirrored list then sums to the bit-identical total, and a mirrored list of negated
    terms to the exactly negated total.
    """
    n = len(items)
    terms = [items[k] + items[n - 1 - k] for k in range(n // 2)]
    if n % 2:
        terms.append(items[n // 2])
    return _tree(ca.plus, terms)


def _km_scan(y, d, yd, num, den, rightward_max: bool) -> ca.SX:
    """One Karnik-Mendel endpoint by a division-free scan of the switch points.

    ``num / den`` is the candidate with only point 0 (of this scan order) switched; each
    step switches one more point, adding ``yd[k] = y_k d_k`` and ``d[k]``. Candidate k
    improves on candidate k - 1 exactly when ``y_k`` lies on the improving side of it,
    tested without dividing (``den > 0``) as ``y_k den < num`` (``>`` for the maximum);
    those steps form a prefix (see :func:`km_closed_form`), so the optimum's sums are the
    first sums plus the masked increments, and one division gives the endpoint.
    """
    sel_num, sel_den = [num], [den]
    for k in range(1, len(y) - 1):
        p = float(y[k]) * den
        better = num < p if rightward_max else p < num
        sel_num.append(better * yd[k])  # exact: 1 * x = x, 0 * x = 0 (finite x)
        sel_den.append(better * d[k])
        num, den = num + yd[k], den + d[k]
    return _prefix(sel_num)[-1] / _prefix(sel_den)[-1]


def km_closed_form(
    y: np.ndarray, lower: Sequence[ca.SX], upper: Sequence[ca.SX]
) -> tuple[ca.SX, ca.SX]:
    """Exact Karnik-Mendel interval over every switch point, with one division per endpoint.

    For ``k = 0 .. K-2`` (0-based; points ``0..k`` on the left of the switch) the
    candidates are ``y_l(k) = N_k / D_k`` with
    ``N_k = sum_{i<=k} y_i U_i + sum_{i>k} y_i L_i``, ``D_k`` likewise without ``y``, and
    ``y_r(k)`` with ``L`` and ``U`` swapped (paper eq. 38); ``y_l = min_k y_l(k)``,
    ``y_r = max_k y_r(k)`` (eq. 40-41), as in :func:`fuzzy.reference.reduce_closed_form`.

    Division-free selection: ``N_k = N_{k-1} + y_k d_k``, ``D_k = D_{k-1} + d_k`` with
    ``d_k = U_k - L_k >= 0``, so ``y_l(k)`` is a weighted mean of ``y_l(k-1)`` and
    ``y_k``: it is smaller exactly when ``y_k < y_l(k-1)``, i.e. ``y_k D_{k-1} < N_{k-1}``
    (``D > 0``). Once that fails, ``y_l(k) <= y_k < y_{k+1}`` and it fails for every later
    k; so the improving steps are ``k = 1 .. k*`` and ``y_l = N_{k*} / D_{k*}``, with
    ``N_{k*} = N_0 + sum_k [step k improves] y_k d_k`` accumulated branch-free. ``y_r``
    is the same scan from the right end. Comparisons use the rounded sums, so at a tie
    (``y_k`` equal to the candidate to rounding) the scan may stop one switch point early
    or late; the two candidates then differ by rounding only (about 1e-16 for K = 101).

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
        Increasing grid.
    lower, upper : sequence of casadi.SX, length K
        Lower and upper aggregated grades, ``0 <= L_k <= U_k``, with some ``L_k > 0``
        (guaranteed by the controllers' construction checks), so every denominator is
        positive.

    Returns
    -------
    (casadi.SX, casadi.SX)
        ``(y_l, y_r)``.

    Notes
    -----
    The totals are summed in mirrored pairs and ``y_r``'s scan is ``y_l``'s run from the
    right end, so with an antisymmetric grid ``y_r`` of the mirrored sets is exactly
    ``-y_l``.
    """
    n = len(y)
    d = [upper[k] - lower[k] for k in range(n)]
    yd = [float(y[k]) * d[k] for k in range(n)]
    total_yl = _mirror_sum([float(y[k]) * lower[k] for k in range(n)])
    total_l = _mirror_sum(list(lower))
    y_l = _km_scan(y, d, yd, total_yl + yd[0], total_l + d[0], False)
    y_r = _km_scan(y[::-1], d[::-1], yd[::-1], total_yl + yd[n - 1], total_l + d[n - 1], True)
    return y_l, y_r


def _weighted_centroid(y: np.ndarray, w: Sequence[ca.SX]) -> ca.SX:
    return _tree(ca.plus, [float(y[k]) * w[k] for k in range(len(y))]) / _tree(ca.plus, list(w))


def km_iterative(
    y: np.ndarray,
    lower: Sequence[ca.SX],
    upper: Sequence[ca.SX],
    max_iterations: int,
    enhanced: bool = False,
) -> tuple[ca.SX, ca.SX]:
    """Iterative Karnik-Mendel (paper Figure 8) unrolled for a fixed number of iterations.

    Each iteration picks the switch point from the current estimate ``c``
    (weights ``U_i`` where ``y_i <= c`` else ``L_i`` for ``y_l``; mirrored for ``y_r``) and
    recomputes the centroid. A converged estimate is a fixed point, so further
    iterations leave it unchanged; one extra iteration checks convergence and the result
    is NaN if the estimate still moved (never silently wrong).

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
        Increasing grid.
    lower, upper : sequence of casadi.SX, length K
        Aggregated lower and upper grades.
    max_iterations : int
        Unrolled iterations (>= 1). ``K + 1`` always suffices: the switch point moves
        monotonically and strictly until convergence.
    enhanced : bool
        If True start from the EKM initial switch points ``round(K / 2.4)`` (``y_l``) and
        ``round(K / 1.7)`` (``y_r``) instead of the KM start ``(L + U) / 2``.

    Returns
    -------
    (casadi.SX, casadi.SX)
        ``(y_l, y_r)``, NaN where not converged within ``max_iterations``.
    """
    n = len(y)
    if enhanced:
        k_l, k_r = round(n / 2.4), round(n / 1.7)
        c_l = _weighted_centroid(y, [upper[i] if i < k_l else lower[i] for i in range(n)])
        c_r = _weighted_centroid(y, [lower[i] if i < k_r else upper[i] for i in range(n)])
    else:
        mid = [lower[i] + upper[i] for i in range(n)]
        c_l = c_r = _weighted_centroid(y, mid)

    def step_l(c: ca.SX) -> ca.SX:
        return _weighted_centroid(
            y, [ca.if_else(float(y[i]) <= c, upper[i], lower[i]) for i in range(n)]
        )

    def step_r(c: ca.SX) -> ca.SX:
        return _weighted_centroid(
            y, [ca.if_else(float(y[i]) <= c, lower[i], upper[i]) for i in range(n)]
        )

    for _ in range(max_iterations):
        c_l, c_r = step_l(c_l), step_r(c_r)
    check_l, check_r = step_l(c_l), step_r(c_r)
    nan = ca.SX(np.nan)
    return ca.if_else(check_l == c_l, c_l, nan), ca.if_else(check_r == c_r, c_r, nan)


def eiasc(y: np.ndarray, lower: Sequence[ca.SX], upper: Sequence[ca.SX]) -> tuple[ca.SX, ca.SX]:
    """Enhanced iterative algorithm with stop condition (EIASC, Wu and Nie 2011), unrolled.

    ``y_l``: start from all-lower weights and move the switch point right one grid point
    at a time, stopping at the first candidate ``c <= y_{k+1}``; ``y_r`` mirrored. The
    scan is unrolled over all ``K - 1`` positions with a "stopped" flag, so the graph is
    O(K) with one ``if_else`` per position.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
        Increasing grid.
    lower, upper : sequence of casadi.SX, length K
        Aggregated lower and upper grades.

    Returns
    -------
    (casadi.SX, casadi.SX)
        ``(y_l, y_r)``.
    """
    n = len(y)
    y_lo = [float(y[k]) * lower[k] for k in range(n)]
    a0, b0 = _tree(ca.plus, y_lo), _tree(ca.plus, list(lower))

    a, b = a0, b0
    result_l, done = None, None
    for k in range(n - 1):
        d = upper[k] - lower[k]
        a, b = a + float(y[k]) * d, b + d
        c = a / b
        stop = c <= float(y[k + 1])
        if result_l is None:
            result_l, done = c, stop
        else:
            result_l = ca.if_else(done, result_l, c)
            done = ca.logic_or(done, stop)

    a, b = a0, b0
    result_r, done = None, None
    for k in range(n - 1, 0, -1):
        d = upper[k] - lower[k]
        a, b = a + float(y[k]) * d, b + d
        c = a / b
        stop = c >= float(y[k - 1])
        if result_r is None:
            result_r, done = c, stop
        else:
            result_r = ca.if_else(done, result_r, c)
            done = ca.logic_or(done, stop)
    return result_l, result_r
