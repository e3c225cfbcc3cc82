"""Plain-numpy reference implementation of both controllers (test oracle and benchmark).

Written literally, independently of the CasADi graphs in :mod:`fuzzy.inference`: all 49
rules are fired and aggregated one by one, the centroid is a direct sum, and the type
reducers follow their published algorithms step by step. Only the triangle formula
(:func:`fuzzy.sets.triangle`) is shared, as the single definition of a membership grade.

Shapes: inputs broadcast to shape S; aggregated sets are ``(N, K)`` arrays for
``N = prod(S)`` samples and K output points. NaN inputs propagate to NaN outputs
(``np.minimum``/``np.maximum`` propagate NaN).

Type reducers here: ``brute_force`` (every switch point of eq. 38 by direct sums,
O(K^2)), ``closed_form`` (prefix sums, vectorised), ``km`` (paper Figure 8, data-dependent
stopping), ``ekm`` (Wu and Mendel 2009, incremental sums), ``eiasc`` (Wu and Nie 2011).
The iterative ones loop in Python per sample and also report their iteration counts.

In the CasADi graphs (:mod:`fuzzy.inference`) the same reducers exist as: ``closed_form``
(default), ``km`` (unrolled ``max_iterations`` times, NaN if not converged), ``ekm``
(KM's update from EKM's initial switch points, unrolled likewise; the incremental-sum
EKM with data-dependent stopping is the numpy one here) and ``eiasc`` (unrolled over all
K - 1 positions, always exact).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from fuzzy.sets import Partition, output_grid

__all__ = [
    "saturate",
    "rule_firing",
    "aggregate_rules",
    "aggregate_by_consequent",
    "centroid",
    "reduce_brute_force",
    "reduce_closed_form",
    "reduce_km",
    "reduce_ekm",
    "reduce_eiasc",
    "REDUCERS",
    "t1_aggregate",
    "it2_aggregate",
    "t1_reference",
    "it2_reference",
]


def saturate(x: Any) -> np.ndarray:
    """Clip to [-1, 1] (NaN stays NaN, ``+-inf -> +-1``).

    Parameters
    ----------
    x : array_like

    Returns
    -------
    numpy.ndarray, same shape
    """
    return np.clip(np.asarray(x, dtype=float), -1.0, 1.0)


def rule_firing(
    e: np.ndarray, de: np.ndarray, error: Partition, error_rate: Partition
) -> np.ndarray:
    """Firing strength of every rule, ``w[r, c] = min(mu_rate_r(de), mu_err_c(e))``.

    Parameters
    ----------
    e, de : numpy.ndarray, shape (N,)
        Saturated inputs.
    error, error_rate : Partition
        Input sets.

    Returns
    -------
    numpy.ndarray, shape (n_rate, n_error, N)
    """
    mu_e = error.grades(e)  # (n_err, N)
    mu_de = error_rate.grades(de)  # (n_rate, N)
    return np.minimum(mu_de[:, None, :], mu_e[None, :, :])


def aggregate_rules(
    firing: np.ndarray,
    table: Sequence[Sequence[str]],
    output: Partition,
    y: np.ndarray,
) -> np.ndarray:
    """Literal Mamdani aggregation: ``max`` over all rules of ``min(w_rule, mu_conseq(y))``.

    Parameters
    ----------
    firing : numpy.ndarray, shape (n_rate, n_error, N)
        Rule firing strengths.
    table : rule table, shape (n_rate, n_error)
        Consequent labels.
    output : Partition
        Output sets.
    y : numpy.ndarray, shape (K,)
        Output grid.

    Returns
    -------
    numpy.ndarray, shape (N, K)
    """
    grades = output.grades(y)  # (n_out, K)
    agg = np.zeros((firing.shape[2], len(y)))
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            implied = np.minimum(firing[r, c][:, None], grades[output.index(label)][None, :])
            agg = np.maximum(agg, implied)
    return agg


def aggregate_by_consequent(
    firing: np.ndarray,
    table: Sequence[Sequence[str]],
    output: Partition,
    y: np.ndarray,
) -> np.ndarray:
    """Aggregation through ``F_l = max`` of the rules with consequent ``l`` (7 x K terms).

    The identity used by the CasADi graphs; tested equal to :func:`aggregate_rules`.

    Parameters
    ----------
    firing, table, output, y
        As :func:`aggregate_rules`.

    Returns
    -------
    numpy.ndarray, shape (N, K)
    """
    grades = output.grades(y)
    strengths = np.zeros((len(output.labels), firing.shape[2]))
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            l = output.index(label)
            strengths[l] = np.maximum(strengths[l], firing[r, c])
    return np.max(np.minimum(strengths[:, :, None], grades[:, None, :]), axis=0)


def centroid(y: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Discrete centroid ``sum_k y_k mu_k / sum_k mu_k``.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    mu : numpy.ndarray, shape (N, K)

    Returns
    -------
    numpy.ndarray, shape (N,)
    """
    return (mu @ y) / mu.sum(axis=1)


def reduce_brute_force(
    y: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Karnik-Mendel interval by evaluating eq. (38) literally at every switch point.

    For ``m = 1 .. K-1`` points left of the switch, each candidate is a direct
    (non-cumulative) sum; ``y_l`` is the least left candidate, ``y_r`` the largest right one.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
        Increasing grid.
    lower, upper : numpy.ndarray, shape (N, K)
        Lower and upper aggregated grades.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray), each shape (N,)
    """
    n = len(y)
    left = np.arange(n)[None, :] < np.arange(1, n)[:, None]  # (K-1, K): point i left of switch m
    w_l = np.where(left[None], upper[:, None, :], lower[:, None, :])  # (N, K-1, K)
    w_r = np.where(left[None], lower[:, None, :], upper[:, None, :])
    cand_l = np.einsum("nmk,k->nm", w_l, y) / w_l.sum(axis=2)
    cand_r = np.einsum("nmk,k->nm", w_r, y) / w_r.sum(axis=2)
    return cand_l.min(axis=1), cand_r.max(axis=1)


def reduce_closed_form(
    y: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Every switch point via cumulative sums (vectorised numpy version of the graph's form).

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    lower, upper : numpy.ndarray, shape (N, K)

    Returns
    -------
    (numpy.ndarray, numpy.ndarray), each shape (N,)
    """

    def prefix(a: np.ndarray) -> np.ndarray:
        return np.cumsum(a, axis=1)[:, :-1]

    def suffix(a: np.ndarray) -> np.ndarray:
        return np.cumsum(a[:, ::-1], axis=1)[:, ::-1][:, 1:]

    yl, yu = lower * y, upper * y
    cand_l = (prefix(yu) + suffix(yl)) / (prefix(upper) + suffix(lower))
    cand_r = (prefix(yl) + suffix(yu)) / (prefix(lower) + suffix(upper))
    return cand_l.min(axis=1), cand_r.max(axis=1)


def _wc(y: np.ndarray, w: np.ndarray) -> float:
    return float(np.dot(y, w) / np.sum(w))


def _km_one(y: np.ndarray, lo: np.ndarray, up: np.ndarray, left: bool, max_iter: int):
    c = _wc(y, (lo + up) / 2.0)
    for it in range(1, max_iter + 1):
        mask = y <= c
        w = np.where(mask, up, lo) if left else np.where(mask, lo, up)
        c_new = _wc(y, w)
        if c_new == c:
            return c, it
        c = c_new
    return np.nan, max_iter


def reduce_km(
    y: np.ndarray, lower: np.ndarray, upper: np.ndarray, max_iterations: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Iterative Karnik-Mendel algorithm (paper Figure 8), per sample.

    Start from weights ``(L + U) / 2``; repeatedly take the switch point at the current
    estimate and recompute; stop when the estimate no longer changes.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    lower, upper : numpy.ndarray, shape (N, K)
    max_iterations : int, optional
        Cap (default K + 2); NaN where not converged.

    Returns
    -------
    (y_l, y_r, iterations) : numpy.ndarray, shapes (N,), (N,), (N, 2)
        ``iterations[:, 0]`` / ``[:, 1]``: centroid updates used for ``y_l`` / ``y_r``,
        counting the final one that confirms the fixed point.
    """
    cap = len(y) + 2 if max_iterations is None else max_iterations
    n = lower.shape[0]
    y_l, y_r, its = np.empty(n), np.empty(n), np.zeros((n, 2), dtype=int)
    for j in range(n):
        y_l[j], its[j, 0] = _km_one(y, lower[j], upper[j], True, cap)
        y_r[j], its[j, 1] = _km_one(y, lower[j], upper[j], False, cap)
    return y_l, y_r, its


def _ekm_one(y: np.ndarray, lo: np.ndarray, up: np.ndarray, left: bool, max_iter: int):
    n = len(y)
    d = up - lo
    m = round(n / 2.4) if left else round(n / 1.7)  # points on the left of the switch
    first, second = (up, lo) if left else (lo, up)
    a = float(np.dot(y[:m], first[:m]) + np.dot(y[m:], second[m:]))
    b = float(np.sum(first[:m]) + np.sum(second[m:]))
    c = a / b
    for it in range(1, max_iter + 1):
        m_new = int(np.clip(np.searchsorted(y, c, side="right"), 1, n - 1))
        if m_new == m:
            return c, it
        lo_i, hi_i = min(m, m_new), max(m, m_new)
        sign = (1.0 if m_new > m else -1.0) * (1.0 if left else -1.0)
        a += sign * float(np.dot(y[lo_i:hi_i], d[lo_i:hi_i]))
        b += sign * float(np.sum(d[lo_i:hi_i]))
        c, m = a / b, m_new
    return np.nan, max_iter


def reduce_ekm(
    y: np.ndarray, lower: np.ndarray, upper: np.ndarray, max_iterations: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Enhanced Karnik-Mendel (Wu and Mendel 2009): EKM start, incremental sums, per sample.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    lower, upper : numpy.ndarray, shape (N, K)
    max_iterations : int, optional
        Cap (default K + 2); NaN where not converged.

    Returns
    -------
    (y_l, y_r, iterations) : numpy.ndarray, shapes (N,), (N,), (N, 2)
    """
    cap = len(y) + 2 if max_iterations is None else max_iterations
    n = lower.shape[0]
    y_l, y_r, its = np.empty(n), np.empty(n), np.zeros((n, 2), dtype=int)
    for j in range(n):
        y_l[j], its[j, 0] = _ekm_one(y, lower[j], upper[j], True, cap)
        y_r[j], its[j, 1] = _ekm_one(y, lower[j], upper[j], False, cap)
    return y_l, y_r, its


def _eiasc_one(y: np.ndarray, lo: np.ndarray, up: np.ndarray, left: bool):
    n = len(y)
    a, b = float(np.dot(y, lo)), float(np.sum(lo))
    if left:
        for k in range(n - 1):
            a += y[k] * (up[k] - lo[k])
            b += up[k] - lo[k]
            c = a / b
            if c <= y[k + 1]:
                return c, k + 1
    else:
        for k in range(n - 1, 0, -1):
            a += y[k] * (up[k] - lo[k])
            b += up[k] - lo[k]
            c = a / b
            if c >= y[k - 1]:
                return c, n - k
    return np.nan, n - 1  # only reached for NaN grades: finite ones always stop


def reduce_eiasc(
    y: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """EIASC (Wu and Nie 2011): move the switch point one grid point at a time, per sample.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    lower, upper : numpy.ndarray, shape (N, K)

    Returns
    -------
    (y_l, y_r, steps) : numpy.ndarray, shapes (N,), (N,), (N, 2)
    """
    n = lower.shape[0]
    y_l, y_r, its = np.empty(n), np.empty(n), np.zeros((n, 2), dtype=int)
    for j in range(n):
        y_l[j], its[j, 0] = _eiasc_one(y, lower[j], upper[j], True)
        y_r[j], its[j, 1] = _eiasc_one(y, lower[j], upper[j], False)
    return y_l, y_r, its


#: Reducer name -> ``f(y, lower, upper) -> (y_l, y_r)``, each (N,) (iteration counts dropped).
REDUCERS = {
    "brute_force": reduce_brute_force,
    "closed_form": reduce_closed_form,
    "km": lambda y, lo, up: reduce_km(y, lo, up)[:2],
    "ekm": lambda y, lo, up: reduce_ekm(y, lo, up)[:2],
    "eiasc": lambda y, lo, up: reduce_eiasc(y, lo, up)[:2],
}


def _flat_inputs(e: Any, de: Any) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    e_b, de_b = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(de, dtype=float))
    return saturate(e_b).ravel(), saturate(de_b).ravel(), e_b.shape


def t1_aggregate(e: Any, de: Any, settings: Any) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Aggregated T1 output set (literal 49-rule form).

    Parameters
    ----------
    e, de : array_like
        Inputs, broadcast to shape S.
    settings : fuzzy.T1Settings

    Returns
    -------
    (y, mu, S) : numpy.ndarray (K,), numpy.ndarray (N, K), tuple
    """
    e_f, de_f, shape = _flat_inputs(e, de)
    y = output_grid(settings.n_points)
    w = rule_firing(e_f, de_f, settings.error, settings.error_rate)
    return y, aggregate_rules(w, settings.rule_table, settings.output, y), shape


def t1_reference(e: Any, de: Any, settings: Any) -> np.ndarray:
    """Type-1 controller output ``u`` (numpy reference).

    Parameters
    ----------
    e, de : array_like
        Scaled error and error rate, broadcast to shape S.
    settings : fuzzy.T1Settings

    Returns
    -------
    numpy.ndarray, shape S
    """
    y, mu, shape = t1_aggregate(e, de, settings)
    return centroid(y, mu).reshape(shape)


def it2_aggregate(
    e: Any, de: Any, settings: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
    """Aggregated IT2 lower and upper output sets (literal 49-rule form).

    Parameters
    ----------
    e, de : array_like
        Inputs, broadcast to shape S.
    settings : fuzzy.IT2Settings

    Returns
    -------
    (y, lower, upper, S) : (K,), (N, K), (N, K), tuple
    """
    e_f, de_f, shape = _flat_inputs(e, de)
    y = output_grid(settings.n_points)
    sets = []
    for side in ("lower_partition", "upper_partition"):
        w = rule_firing(
            e_f, de_f, getattr(settings.error, side), getattr(settings.error_rate, side)
        )
        sets.append(aggregate_rules(w, settings.rule_table, getattr(settings.output, side), y))
    return y, sets[0], sets[1], shape


def it2_reference(
    e: Any, de: Any, settings: Any, reducer: str = "closed_form"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IT2 controller outputs ``(u, y_l, y_r)`` (numpy reference).

    Parameters
    ----------
    e, de : array_like
        Scaled error and error rate, broadcast to shape S.
    settings : fuzzy.IT2Settings
    reducer : str
        A key of :data:`REDUCERS`.

    Returns
    -------
    (u, y_l, y_r) : numpy.ndarray, each shape S
    """
    y, lower, upper, shape = it2_aggregate(e, de, settings)
    with np.errstate(invalid="ignore"):
        y_l, y_r = REDUCERS[reducer](y, lower, upper)
    return tuple(v.reshape(shape) for v in ((y_l + y_r) / 2.0, y_l, y_r))
