"""The claims a study tests between controllers, paired by seed, Holm over them all.

Pairing: two controllers are compared on the tunings with the same seed, optimizer,
condition and cost (the same seed starts both optimizers from the same draws). A pair with
a non-finite value (an infeasible run) is left out and counted (``n_dropped``).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

from reports.control.registry import PAPER_PAIR, controller
from reports.study.measures import CELL, measure_values, measures, ordered
from reports.study.paired import ALPHA, compare_paired, holm, verdict

__all__ = ["claims", "paired_claims"]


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
        :func:`reports.study.paired.compare_paired`'s entries with ``claimed``, ``other``,
        ``optimizer``, ``condition``, ``cost``, ``measure``, ``p_holm`` and ``verdict``.
    """
    out = []
    strata = dict.fromkeys(tuple(r[k] for k in CELL[1:]) for r in rows)
    for (better, worse), (opt, cond, cost), measure in itertools.product(
        claims(ordered(rows, "controller")), strata, measures(rows)
    ):
        where = dict(optimizer=opt, condition=cond, cost=cost)
        a = measure_values(rows, measure, controller=better, **where)
        b = measure_values(rows, measure, controller=worse, **where)
        seeds = sorted(set(a) & set(b))
        label = f"{better}<{worse}|{opt}|{cond}|{cost}|{measure['key']}"
        result = compare_paired([a[s] for s in seeds], [b[s] for s in seeds], label=label)
        out.append({"claimed": better, "other": worse, **where, "measure": measure["key"],
                    **result})  # fmt: skip
    for entry, p in zip(out, holm([e["p"] for e in out]), strict=True):
        entry["p_holm"] = float(p)
        entry["verdict"] = verdict(p, entry["shift"], alpha)
    return out
