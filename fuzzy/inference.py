"""Mamdani inference, centroid and Karnik-Mendel type reduction as CasADi SX graphs.

Every builder takes and returns ``casadi.SX`` scalars (or Python lists of them) and adds
no branches except where stated, so the graphs compile to straight-line C.

Exact identities used to keep the graphs small (each is tested against the literal form
in ``tests/test_fuzzy_reference.py`` through :mod:`fuzzy.reference`):

* With min implication and max aggregation, the aggregated output grade at point
  ``y_k`` is ``max_l min(F_l, mu_l(y_k))`` where ``F_l`` is the max of the firing
  strengths of the rules whose consequent is label ``l``: 7 x K terms instead of 49 x K.
* ``mu_l(y_k)`` are constants: terms with ``mu_l(y_k) = 0`` vanish, and when
  ``mu_l(y_k)`` is at least the largest possible firing strength the ``min`` is ``F_l``.
* The output grid is exactly antisymmetric, so the centroid numerator is summed over
  mirrored pairs, ``sum_k y_k (mu_k - mu_{K-1-k})``; this makes ``u(-e, -de) = -u(e, de)``
  and ``u(0, 0) = 0`` hold bit for bit for antisymmetric sets and rule tables.
* Karnik-Mendel on K points: ``y_l = min_k y_l(k)``, ``y_r = max_k y_r(k)`` over the
  switch points ``k`` of the paper's eq. (38)-(41), every candidate from forward prefix
  sums and backward suffix sums (O(K), branch-free).
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

__all__ = [
    "MIN_MAX",
    "saturate",
    "nan_guard",
    "rule_strengths",
    "aggregate",
    "centroid",
    "km_closed_form",
    "km_iterative",
    "eiasc",
]


def _select_min(a: ca.SX, b: ca.SX) -> ca.SX:
    return ca.if_else(a < b, a, b)


def _select_max(a: ca.SX, b: ca.SX) -> ca.SX:
    return ca.if_else(a > b, a, b)


def _arithmetic_min(a: ca.SX, b: ca.SX) -> ca.SX:
    c = a < b
    return c * a + (1 - c) * b


def _arithmetic_max(a: ca.SX, b: ca.SX) -> ca.SX:
    c = a > b
    return c * a + (1 - c) * b


#: Ways to emit ``min``/``max`` in the graphs, as ``(minimum, maximum)`` pairs. All give
#: bit-identical values on finite operands (every operand is finite for finite or
#: infinite controller inputs; NaN inputs are handled by :func:`nan_guard`):
#:
#: * ``"fmin"``: CasADi's ``fmin``/``fmax`` (one instruction each; C99 ``fmin``/``fmax``,
#:   which gcc cannot inline without ``-ffinite-math-only``, so each is a libm call).
#: * ``"select"``: ``if_else(a < b, a, b)`` (five instructions; inline C ternaries).
#: * ``"arithmetic"``: ``c a + (1 - c) b`` with ``c = (a < b)`` (five instructions,
#:   branch-free; exact because ``1 a + 0 b = a`` for finite ``b``).
MIN_MAX: dict[str, tuple] = {
    "fmin": (ca.fmin, ca.fmax),
    "select": (_select_min, _select_max),
    "arithmetic": (_arithmetic_min, _arithmetic_max),
}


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


def rule_strengths(
    error_grades: Sequence[ca.SX],
    rate_grades: Sequence[ca.SX],
    groups: Sequence[Sequence[tuple[int, int]]],
    minimum=ca.fmin,
    maximum=ca.fmax,
) -> list[ca.SX]:
    """Firing strength per output label, ``F_l = max_{(r, c) -> l} min(mu_rate_r, mu_err_c)``.

    Parameters
    ----------
    error_grades : sequence of casadi.SX, length n_error
        Membership grades of the error in each error set.
    rate_grades : sequence of casadi.SX, length n_rate
        Membership grades of the error rate in each error-rate set.
    groups : sequence, length n_out
        ``groups[l]`` lists the ``(rate_index, error_index)`` rules with consequent ``l``
        (from :func:`fuzzy.rules.rules_by_consequent`).
    minimum, maximum : callable
        A pair from :data:`MIN_MAX`.

    Returns
    -------
    list of casadi.SX, length n_out
        ``F_l`` (constant 0 for a label that no rule uses).
    """
    out = []
    for group in groups:
        if not group:
            out.append(ca.SX(0.0))
            continue
        out.append(_tree(maximum, [minimum(rate_grades[r], error_grades[c]) for r, c in group]))
    return out


def aggregate(
    strengths: Sequence[ca.SX],
    grades: np.ndarray,
    bound: float,
    minimum=ca.fmin,
    maximum=ca.fmax,
) -> list[ca.SX]:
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
    minimum, maximum : callable
        A pair from :data:`MIN_MAX`.

    Returns
    -------
    list of casadi.SX, length K
        Aggregated grades (constant 0 where no output set reaches the point).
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


def km_closed_form(
    y: np.ndarray,
    lower: Sequence[ca.SX],
    upper: Sequence[ca.SX],
    minimum=ca.fmin,
    maximum=ca.fmax,
) -> tuple[ca.SX, ca.SX]:
    """Exact Karnik-Mendel interval by enumerating every switch point with prefix sums.

    For ``k = 0 .. K-2`` (0-based; points ``0..k`` on the left of the switch),
    ``y_l(k) = (sum_{i<=k} y_i U_i + sum_{i>k} y_i L_i) / (sum_{i<=k} U_i + sum_{i>k} L_i)``
    and ``y_r(k)`` with ``L`` and ``U`` swapped (paper eq. 38); ``y_l = min_k y_l(k)``,
    ``y_r = max_k y_r(k)`` (eq. 40-41).

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
        Increasing grid.
    lower, upper : sequence of casadi.SX, length K
        Lower and upper aggregated grades, ``0 <= L_k <= U_k``, with some ``L_k > 0``
        (guaranteed by the controllers' construction checks), so every denominator is
        positive.
    minimum, maximum : callable
        A pair from :data:`MIN_MAX`.

    Returns
    -------
    (casadi.SX, casadi.SX)
        ``(y_l, y_r)``.

    Notes
    -----
    Prefix sums run left to right and suffix sums right to left; with an antisymmetric
    grid this makes ``y_r`` of the mirrored sets exactly ``-y_l``.
    """
    n = len(y)
    y_lo = [float(y[k]) * lower[k] for k in range(n)]
    y_up = [float(y[k]) * upper[k] for k in range(n)]
    p_yu, p_u, p_yl, p_l = (_prefix(s) for s in (y_up, upper, y_lo, lower))
    s_yl, s_l, s_yu, s_u = (_suffix(s) for s in (y_lo, lower, y_up, upper))
    left = [(p_yu[k] + s_yl[k + 1]) / (p_u[k] + s_l[k + 1]) for k in range(n - 1)]
    right = [(p_yl[k] + s_yu[k + 1]) / (p_l[k] + s_u[k + 1]) for k in range(n - 1)]
    return _tree(minimum, left), _tree(maximum, right)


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
