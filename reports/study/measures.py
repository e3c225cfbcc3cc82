"""What a study measures, read off its results table: the measures and each cell's summary.

A cell is one (controller, optimizer, condition, cost); its tunings differ by their seed.
The measures are the final tuning cost and each held-out RMSE (:func:`measures`); lower is
better for every one. A non-finite value (an infeasible run) is counted and left out of
the order statistics.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["CELL", "cell_summaries", "measure_values", "measures", "ordered"]

#: The columns of the results table that name a cell.
CELL = ("controller", "optimizer", "condition", "cost")


def ordered(rows: list[dict[str, Any]], key: str) -> list[Any]:
    """Return the distinct values of column ``key``, in the order of the rows.

    Parameters
    ----------
    rows : list of dict
        The results table's rows.
    key : str
        A column (``"controller"``).
    """
    return list(dict.fromkeys(r[key] for r in rows))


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
    tuned_in = ordered(rows, "condition")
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


def measure_values(
    rows: list[dict[str, Any]], measure: dict[str, Any], **cell: Any
) -> dict[int, float]:
    """Return seed -> the measure's value, on the rows of one cell (NaN for a null).

    Parameters
    ----------
    rows : list of dict
        The results table's rows.
    measure : dict
        One of :func:`measures`.
    **cell
        Column -> value the rows must have (``controller="t1"``...).
    """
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
        ``iqr``, ``best``, ``worst`` (in the measure's unit).
    """
    out = []
    cells = dict.fromkeys(tuple(r[k] for k in CELL) for r in rows)
    for cell in cells:
        names = dict(zip(CELL, cell, strict=True))
        for measure in measures(rows):
            values = np.array(list(measure_values(rows, measure, **names).values()), dtype=float)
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
