"""Plain-numpy reference type reducers: brute force, closed form, KM, EKM and EIASC."""

from __future__ import annotations

import numpy as np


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
