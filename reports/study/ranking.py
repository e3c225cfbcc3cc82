"""The optimizers of a study at equal budget: Friedman's test and every pair by Wilcoxon.

The tests are scipy.stats' (the ``study`` extra: ``scipy.stats.friedmanchisquare``,
``scipy.stats.rankdata``), imported when the ranking runs.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from reports.study.measures import measure_values, measures, ordered
from reports.study.paired import ALPHA, compare_paired, holm, verdict

__all__ = ["optimizer_tests"]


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
        :func:`reports.study.paired.compare_paired` of first lower than second, ``p_holm``,
        ``better``: the significantly better one or None).
    """
    from scipy import stats

    final = measures(rows)[0]
    optimizers = ordered(rows, "optimizer")
    out = []
    strata = dict.fromkeys((r["controller"], r["condition"], r["cost"]) for r in rows)
    for c, cond, cost in strata:
        where = dict(controller=c, condition=cond, cost=cost)
        values = {o: measure_values(rows, final, optimizer=o, **where) for o in optimizers}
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
