"""One paired comparison: Wilcoxon's test, the Hodges-Lehmann shift, its bootstrap interval.

The tests are scipy.stats' (the ``study`` extra), imported when a comparison runs: the
Wilcoxon signed-rank test (``scipy.stats.wilcoxon``, two-sided, exact for small samples
without ties) and the bootstrap confidence interval (``scipy.stats.bootstrap``, BCa,
seeded). Written out here are only Holm's step-down adjustment (:func:`holm`) and the
Hodges-Lehmann estimate of a paired shift (:func:`hodges_lehmann`, the median of the Walsh
averages). Lower is better; a shift is ``other - claimed``, so a positive shift goes the
claimed way.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["ALPHA", "VERDICTS", "compare_paired", "hodges_lehmann", "holm", "verdict"]

#: Family-wise significance level of every family of claims.
ALPHA = 0.05
VERDICTS = ("holds", "does not hold", "not significant")


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjustment of a family of p-values.

    The i-th smallest of m p-values is multiplied by (m - i + 1) (i from 1), the result made
    non-decreasing along the sorted order and capped at 1. NaN p-values are not part of the
    family and stay NaN.

    Parameters
    ----------
    pvalues : sequence of float
        The family's p-values.

    Returns
    -------
    numpy.ndarray
        The adjusted p-values, in the order given.
    """
    p = np.asarray(pvalues, dtype=float)
    adjusted = np.full(p.shape, np.nan)
    valid = np.flatnonzero(~np.isnan(p))
    m, running = valid.size, 0.0
    for rank, i in enumerate(valid[np.argsort(p[valid], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def hodges_lehmann(d: np.ndarray, axis: int = -1) -> np.ndarray:
    """The Hodges-Lehmann estimate of the shift of paired differences.

    Parameters
    ----------
    d : numpy.ndarray
        Paired differences along ``axis`` (any leading batch shape, as scipy's bootstrap
        passes resamples), in the unit of the measure.
    axis : int
        The axis of the pairs.

    Returns
    -------
    numpy.ndarray
        The median of the Walsh averages ``(d_i + d_j) / 2``, i <= j.
    """
    d = np.moveaxis(np.asarray(d, dtype=float), axis, -1)
    i, j = np.triu_indices(d.shape[-1])
    return np.median((d[..., i] + d[..., j]) / 2.0, axis=-1)


def _seed(label: str) -> int:
    return int.from_bytes(hashlib.sha256(label.encode()).digest()[:8], "little")


def _interval(d: np.ndarray, label: str, n_resamples: int) -> tuple[float, float]:
    """The bootstrap 95 % interval of the shift: BCa, else the percentile one."""
    from scipy import stats

    for method in ("BCa", "percentile"):  # BCa degenerate (non-finite): percentile
        ci = stats.bootstrap((d,), hodges_lehmann, n_resamples=n_resamples, vectorized=True,
                             method=method, rng=np.random.default_rng(_seed(label)))  # fmt: skip
        low, high = float(ci.confidence_interval.low), float(ci.confidence_interval.high)
        if math.isfinite(low) and math.isfinite(high):
            break
    return low, high


def compare_paired(
    claimed: Sequence[float], other: Sequence[float], *, label: str = "", n_resamples: int = 4999
) -> dict[str, Any]:
    """Test whether ``claimed`` is lower than ``other``, pair by pair (before correction).

    Parameters
    ----------
    claimed, other : sequence of float
        Paired values (same length, the measure's unit), lower is better.
    label : str
        Seeds the bootstrap (the same label, the same interval).
    n_resamples : int
        Bootstrap resamples.

    Returns
    -------
    dict
        ``n`` (finite pairs), ``n_dropped``, ``p`` (two-sided Wilcoxon; 1 when every
        difference is zero, NaN below 2 pairs), ``shift`` (Hodges-Lehmann of
        ``other - claimed``), ``ci_low``, ``ci_high`` (bootstrap 95 %), ``median_claimed``,
        ``median_other`` and ``win_rate`` (share of pairs where ``claimed`` is lower, ties
        half).
    """
    a, b = np.asarray(claimed, dtype=float), np.asarray(other, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples of different lengths: {a.size} and {b.size}")
    keep = np.isfinite(a) & np.isfinite(b)
    a, b = a[keep], b[keep]
    d = b - a
    out: dict[str, Any] = {"n": int(d.size), "n_dropped": int((~keep).sum())}
    if d.size < 2:
        nan = math.nan
        return out | dict(p=nan, shift=nan, ci_low=nan, ci_high=nan, median_claimed=nan,
                          median_other=nan, win_rate=nan)  # fmt: skip
    if np.all(d == 0):
        p = 1.0
    else:
        from scipy import stats

        p = float(stats.wilcoxon(d).pvalue)
    shift = float(hodges_lehmann(d))
    if np.ptp(d) == 0:
        low = high = float(d[0])
    else:
        low, high = _interval(d, label, n_resamples)
    return out | {
        "p": p, "shift": shift, "ci_low": low, "ci_high": high,
        "median_claimed": float(np.median(a)), "median_other": float(np.median(b)),
        "win_rate": float(np.mean(a < b) + 0.5 * np.mean(a == b)),
    }  # fmt: skip


def verdict(p_adjusted: float, shift: float, alpha: float = ALPHA) -> str:
    """The verdict of one claim: "holds", "does not hold" or "not significant".

    Parameters
    ----------
    p_adjusted : float
        Its Holm-adjusted p-value.
    shift : float
        Its Hodges-Lehmann shift, positive in the claimed direction (the measure's unit).
    alpha : float
        Family-wise significance level.
    """
    if not (p_adjusted < alpha) or shift == 0 or math.isnan(shift):
        return "not significant"
    return "holds" if shift > 0 else "does not hold"
