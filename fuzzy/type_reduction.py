"""Karnik-Mendel (closed-form and iterative) and EIASC type reduction as CasADi SX graphs."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from fuzzy.sx_primitives import _tree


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

    ``num / den`` is the candidate with only point 0 (of this scan order) switched. Step k
    tests whether switching point k as well improves on the best candidate so far,
    ``y_k den < num`` (``>`` for the maximum; ``den > 0``, so no division), and if so adds
    ``yd[k] = y_k d_k`` to ``num`` and ``d[k]`` to ``den``, each increment selected by the
    test, ``if_else(test, x, 0)``; one division gives the endpoint. gcc -O3 compiles each
    selection to a conditional branch, which the CPU predicts well (the tests are true up
    to the switch point and false after it: a misprediction or two per scan, at the switch
    point) and which takes the comparison off the dependency chain from one step to the
    next. A product by the 0/1 test gives the same outputs with the comparison on the chain:
    IT2 call 531 -> 460 ns on random inputs, 415 ns on repeated ones (2-core AMD EPYC).

    The improving steps form a prefix (see :func:`km_closed_form`): while they last, the
    best sums are the running sums, and after the first failure the best sums stay frozen
    and the test stays false (the later points lie further out). So testing against the
    best sums takes the same decisions, bit for bit, as testing against every switch
    point's running sums, with two additions per step fewer.
    """
    for k in range(1, len(y) - 1):
        p = float(y[k]) * den
        better = num < p if rightward_max else p < num
        num = num + ca.if_else(better, yd[k], 0.0)
        den = den + ca.if_else(better, d[k], 0.0)
    return num / den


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

    The prefix also holds for the rounded sums: if ``fl(y_k D) >= N`` then, with
    ``N' = fl(N + fl(y_k d))`` and ``D' = fl(D + d) > 0``, ``y_{k+1} D' - N'`` is at least
    ``(y_{k+1} - y_k) D'`` less a few rounding errors of size ``eps D'``, so positive for
    any grid spacing above ``1e-14`` (whatever the sign of ``d``). Each step therefore
    tests against the best sums so far, which are the running sums until the first
    failure and frozen after it (where the test stays false, ``fl(y_k D)`` growing with
    ``y_k``): the same decisions and the same sums as accumulating every switch point's
    running sums beside masked increments, with 6 operations per step instead of 8.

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
