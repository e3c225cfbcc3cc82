"""Statistics of a study's results table: per-cell summaries, paired claims, optimizer ranks.

Every test is scipy.stats': the Wilcoxon signed-rank test (``scipy.stats.wilcoxon``,
two-sided, exact for small samples without ties), the bootstrap confidence interval
(``scipy.stats.bootstrap``, BCa, seeded) and the Friedman test
(``scipy.stats.friedmanchisquare``). Written out here are only Holm's step-down adjustment
(:func:`holm`) and the Hodges-Lehmann estimate of a paired shift (:func:`hodges_lehmann`,
the median of the Walsh averages).

Pairing: two controllers are compared on the tunings with the same seed, optimizer,
condition and cost (the same seed starts both optimizers from the same draws). A pair with
a non-finite value (an infeasible run) is left out and counted (``n_dropped``). Lower is
better for every measure; a shift is ``other - claimed``, so a positive shift goes the
claimed way.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import stats

from reports.control.registry import PAPER_PAIR, controller

__all__ = [
    "ALPHA",
    "VERDICTS",
    "analyse",
    "cell_summaries",
    "claims",
    "compare_paired",
    "hodges_lehmann",
    "holm",
    "measures",
    "optimizer_tests",
    "paired_claims",
    "verdict",
]

ALPHA = 0.05
VERDICTS = ("holds", "does not hold", "not significant")
_CELL = ("controller", "optimizer", "condition", "cost")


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
        passes resamples).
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


def compare_paired(
    claimed: Sequence[float], other: Sequence[float], *, label: str = "", n_resamples: int = 4999
) -> dict[str, Any]:
    """Test whether ``claimed`` is lower than ``other``, pair by pair (before correction).

    Parameters
    ----------
    claimed, other : sequence of float
        Paired values (same length), lower is better.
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
        p = float(stats.wilcoxon(d).pvalue)
    shift = float(hodges_lehmann(d))
    if np.ptp(d) == 0:
        low = high = float(d[0])
    else:
        ci = stats.bootstrap((d,), hodges_lehmann, n_resamples=n_resamples, vectorized=True,
                             method="BCa", rng=np.random.default_rng(_seed(label)))  # fmt: skip
        low, high = float(ci.confidence_interval.low), float(ci.confidence_interval.high)
        if not (math.isfinite(low) and math.isfinite(high)):  # BCa degenerate: percentile
            ci = stats.bootstrap(
                (d,),
                hodges_lehmann,
                n_resamples=n_resamples,
                vectorized=True,
                method="percentile",
                rng=np.random.default_rng(_seed(label)),
            )
            low, high = float(ci.confidence_interval.low), float(ci.confidence_interval.high)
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
        Its Hodges-Lehmann shift, positive in the claimed direction.
    alpha : float
        Family-wise significance level.
    """
    if not (p_adjusted < alpha) or shift == 0 or math.isnan(shift):
        return "not significant"
    return "holds" if shift > 0 else "does not hold"


def measures(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The measures compared between controllers: final cost, each held-out RMSE.

    Parameters
    ----------
    rows : list of dict
        The results table's rows (:func:`reports.study.store.table_rows`, or
        ``pyarrow.Table.to_pylist``).

    Returns
    -------
    list of dict
        ``key``, ``label``, ``row``, ``case``, ``eval_condition`` (None: any), ``field``.
    """
    out = [{"key": "final_cost", "label": "final tuning cost", "row": "tuning", "case": None,
            "eval_condition": None, "field": "best_cost"}]  # fmt: skip
    # An evaluation on the tuning case under the tuning condition repeats the tuning row.
    tuned_on = {r["case"] for r in rows if r["row"] == "tuning"}
    seen = dict.fromkeys(
        (r["case"], r["eval_condition"] == r["condition"], r["eval_condition"])
        for r in rows
        if r["row"] == "evaluation"
        and not (r["case"] in tuned_on and r["eval_condition"] == r["condition"])
    )
    tuned_in = _ordered(rows, "condition")
    for case, same, condition in seen:
        where = condition if not same else tuned_in[0] if len(tuned_in) == 1 else "as tuned"
        out.append(
            {
                "key": f"rmse_case{case}_{'same' if same else condition}",
                "label": f"Case {case} RMSE ({where})",
                "row": "evaluation",
                "case": case,
                "eval_condition": None if same else condition,
                "field": "rmse_cartesian",
            }
        )
    return list({m["key"]: m for m in out}.values())


def _values(rows: list[dict], measure: dict, **cell: Any) -> dict[int, float]:
    """Seed -> the measure's value, on the rows of one cell."""
    out = {}
    for r in rows:
        if r["row"] != measure["row"] or any(r[k] != v for k, v in cell.items()):
            continue
        if measure["case"] is not None and r["case"] != measure["case"]:
            continue
        wanted = measure["eval_condition"]
        if measure["row"] == "evaluation" and r["eval_condition"] != (wanted or r["condition"]):
            continue
        out[r["seed"]] = math.nan if r[measure["field"]] is None else float(r[measure["field"]])
    return out


def _ordered(rows: list[dict], key: str) -> list[str]:
    return list(dict.fromkeys(r[key] for r in rows))


def cell_summaries(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Median, quartiles, IQR, best and worst of every measure in every cell.

    Parameters
    ----------
    rows : list of dict
        The results table's rows.

    Returns
    -------
    list of dict
        One per (cell, measure): the cell's names, ``measure``, ``n``, ``n_infeasible``
        (non-finite values, left out of the order statistics), ``median``, ``q1``, ``q3``,
        ``iqr``, ``best``, ``worst``.
    """
    out = []
    cells = dict.fromkeys(tuple(r[k] for k in _CELL) for r in rows)
    for cell in cells:
        names = dict(zip(_CELL, cell, strict=True))
        for measure in measures(rows):
            values = np.array(list(_values(rows, measure, **names).values()), dtype=float)
            finite = values[np.isfinite(values)]
            entry = names | {"measure": measure["key"], "n": int(values.size),
                             "n_infeasible": int(values.size - finite.size)}  # fmt: skip
            if finite.size:
                q1, median, q3 = np.percentile(finite, [25, 50, 75])
                entry |= {"median": float(median), "q1": float(q1), "q3": float(q3),
                          "iqr": float(q3 - q1), "best": float(finite.min()),
                          "worst": float(finite.max())}  # fmt: skip
            out.append(entry)
    return out


def claims(controllers: Sequence[str]) -> list[tuple[str, str]]:
    """The claims tested, ``(claimed better, other)``, among ``controllers``.

    IT2 over T1 (the paper's pair), every other fuzzy controller over T1 too (a type-2
    controller given its best chance, ``it2_fou``, against the paper's type-1 one), and every
    fuzzy controller over every baseline.

    Parameters
    ----------
    controllers : sequence of str
        The study's controllers.
    """
    out = []
    first, second = PAPER_PAIR
    if first in controllers and second in controllers:
        out.append((second, first))
    if first in controllers:
        out += [(c, first) for c in controllers if c not in PAPER_PAIR
                and controller(c).fuzzy is not None and not controller(c).baseline]  # fmt: skip
    for fuzzy in (c for c in controllers if controller(c).fuzzy is not None):
        out += [(fuzzy, base) for base in controllers if controller(base).baseline]
    return out


def paired_claims(rows: list[dict[str, Any]], alpha: float = ALPHA) -> list[dict[str, Any]]:
    """Every claim on every (optimizer, condition, cost) and measure, Holm over them all.

    Parameters
    ----------
    rows : list of dict
        The results table's rows.
    alpha : float
        Family-wise significance level.

    Returns
    -------
    list of dict
        :func:`compare_paired`'s entries with ``claimed``, ``other``, ``optimizer``,
        ``condition``, ``cost``, ``measure``, ``p_holm`` and ``verdict``.
    """
    out = []
    strata = dict.fromkeys(tuple(r[k] for k in _CELL[1:]) for r in rows)
    for (better, worse), (opt, cond, cost), measure in itertools.product(
        claims(_ordered(rows, "controller")), strata, measures(rows)
    ):
        where = dict(optimizer=opt, condition=cond, cost=cost)
        a = _values(rows, measure, controller=better, **where)
        b = _values(rows, measure, controller=worse, **where)
        seeds = sorted(set(a) & set(b))
        label = f"{better}<{worse}|{opt}|{cond}|{cost}|{measure['key']}"
        result = compare_paired([a[s] for s in seeds], [b[s] for s in seeds], label=label)
        out.append({"claimed": better, "other": worse, **where, "measure": measure["key"],
                    **result})  # fmt: skip
    for entry, p in zip(out, holm([e["p"] for e in out]), strict=True):
        entry["p_holm"] = float(p)
        entry["verdict"] = verdict(p, entry["shift"], alpha)
    return out


def optimizer_tests(rows: list[dict[str, Any]], alpha: float = ALPHA) -> list[dict[str, Any]]:
    """Optimizers at equal budget, per (controller, condition, cost), on the final cost.

    A Friedman test over the seeds (blocks with a value for every optimizer; an infeasible
    tuning ranks last), then every pair by Wilcoxon with Holm's correction within the
    stratum.

    Parameters
    ----------
    rows : list of dict
        The results table's rows.
    alpha : float
        Family-wise significance level (per stratum).

    Returns
    -------
    list of dict
        One per stratum: ``controller``, ``condition``, ``cost``, ``n_blocks``,
        ``mean_ranks`` (optimizer -> mean rank, 1 best), ``friedman_statistic``,
        ``friedman_p`` (NaN below 3 optimizers) and ``pairs`` (``first``, ``second``,
        :func:`compare_paired` of first lower than second, ``p_holm``, ``better``: the
        significantly better one or None).
    """
    final = measures(rows)[0]
    optimizers = _ordered(rows, "optimizer")
    out = []
    strata = dict.fromkeys((r["controller"], r["condition"], r["cost"]) for r in rows)
    for c, cond, cost in strata:
        where = dict(controller=c, condition=cond, cost=cost)
        values = {o: _values(rows, final, optimizer=o, **where) for o in optimizers}
        seeds = sorted(set.intersection(*(set(v) for v in values.values())))
        block = np.array([[values[o][s] for o in optimizers] for s in seeds], dtype=float)
        block = block.reshape(-1, len(optimizers))
        block = np.where(np.isnan(block), np.inf, block)
        ranks = stats.rankdata(block, axis=1) if len(seeds) else np.empty((0, len(optimizers)))
        mean_ranks = dict(zip(optimizers, ranks.mean(axis=0).tolist(), strict=True))
        entry = where | {"n_blocks": len(seeds), "mean_ranks": mean_ranks,
                         "friedman_statistic": math.nan, "friedman_p": math.nan}  # fmt: skip
        if len(optimizers) >= 3 and len(seeds) >= 2:
            test = stats.friedmanchisquare(*block.T)
            entry |= {"friedman_statistic": float(test.statistic), "friedman_p": float(test.pvalue)}
        pairs = []
        for first, second in itertools.combinations(optimizers, 2):
            label = f"{first}<{second}|{c}|{cond}|{cost}"
            result = compare_paired([values[first][s] for s in seeds],
                                    [values[second][s] for s in seeds], label=label)  # fmt: skip
            pairs.append({"first": first, "second": second, **result})
        for pair, p in zip(pairs, holm([q["p"] for q in pairs]), strict=True):
            pair["p_holm"] = float(p)
            v = verdict(p, pair["shift"], alpha)
            pair["better"] = {"holds": pair["first"], "does not hold": pair["second"]}.get(v)
        entry["pairs"] = pairs
        out.append(entry)
    return out


def analyse(rows: list[dict[str, Any]], alpha: float = ALPHA) -> dict[str, Any]:
    """Every statistic of a study: cells, paired claims, optimizer tests.

    Parameters
    ----------
    rows : list of dict
        The results table's rows.
    alpha : float
        Family-wise significance level.

    Returns
    -------
    dict
        ``alpha``, ``measures``, ``cells`` (:func:`cell_summaries`), ``claims``
        (:func:`paired_claims`) and ``optimizers`` (:func:`optimizer_tests`).
    """
    return {
        "alpha": alpha,
        "measures": measures(rows),
        "cells": cell_summaries(rows),
        "claims": paired_claims(rows, alpha),
        "optimizers": optimizer_tests(rows, alpha),
    }
