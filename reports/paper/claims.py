"""The paper's claims as data, each decided on our numbers by one function.

A :class:`Claim` names the result table it rests on, the items it compares (each a filter
on that table's rows, summed over the matching rows) and the cases whose simulations it
needs. :func:`decide` applies the one criterion all the paper's claims share: IT2's value is
lower than T1's on every item (the paper's pair, :data:`reports.paper.tables.PAPER_PAIR`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from reports.control.registry import PAPER_PAIR
from reports.paper.tables import RMSE_SPACES, gains_at_bounds, label
from reports.records.build_inputs import CASES, BuildInputs


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Parameters
    ----------
    id : str
        Stable identifier (anchors in the report).
    statement : str
        The claim, as the paper makes it.
    paper_ref : str
        Where the paper makes it.
    criterion : str
        How it is decided, in words.
    unit : str
        Unit of the compared values.
    table : str
        The result table it rests on.
    items : dict
        ``{item: {column: value}}``: the rows of ``table`` whose columns equal these values
        make the item; a controller's value is the sum of its column over them.
    column : str
        The controllers' column names, ``column.format(c)`` (``"ours_{}"`` or ``"{}"``).
    cases : tuple of str
        The cases whose simulations must be feasible for the claim to be decidable.
    """

    id: str
    statement: str
    paper_ref: str
    criterion: str
    unit: str
    table: str
    items: dict[str, dict[str, Any]]
    column: str
    cases: tuple[str, ...]


def _rmse_claim(number: int, case: str, space: str) -> Claim:
    keys = RMSE_SPACES[space]["metric"]
    return Claim(
        id=f"rmse_{space}_case{case}",
        statement=f"IT2 has a lower {space} RMSE than T1 in Case {case}.",
        paper_ref=f"Table {number}",
        criterion=f"IT2 RMSE < T1 RMSE on every {'axis' if space == 'cartesian' else 'joint'} "
        "and combined",
        unit=RMSE_SPACES[space]["unit"], table=f"table{number}",
        items={k: {"key": k} for k in keys}, column="ours_{}", cases=(case,),
    )  # fmt: skip


#: Every claim of the paper that its numbers can decide, in report order.
CLAIMS: tuple[Claim, ...] = (
    _rmse_claim(5, "I", "cartesian"),
    _rmse_claim(6, "I", "joint"),
    _rmse_claim(7, "II", "cartesian"),
    _rmse_claim(8, "II", "joint"),
    Claim(
        id="torque", statement="IT2 needs less torque (control effort) than T1.",
        paper_ref="Figs 16, 21; Conclusions",
        criterion="IT2's effort (sum over the three joints of the integral of tau^2) < T1's, "
        "in Case I and in Case II; per-joint RMS and peak in the torque table",
        unit="N^2 m^2 s", table="torque",
        items={f"case{k}": {"case": k, "key": "effort"} for k in CASES}, column="{}",
        cases=CASES,
    ),
    Claim(
        id="robustness", statement="IT2 is more robust to the disturbance than T1.",
        paper_ref="Case II text; Conclusions",
        criterion="variance of (Case II - Case I) smaller for IT2, in Cartesian space (x+y) "
        "and in joint space (sum over joints)",
        unit="mm^2 / deg^2", table="robustness",
        items={k: {"quantity": k} for k in ("cartesian_total", "joint_total")}, column="{}",
        cases=CASES,
    ),
)  # fmt: skip


def _finite(*values: float) -> bool:
    return all(isinstance(v, int | float) and math.isfinite(v) for v in values)


def decide(claim: Claim, tables: dict[str, dict[str, Any]],
           feasible: dict[tuple[str, str], bool] | None = None) -> dict[str, Any]:  # fmt: skip
    """Decide ``claim`` on ``tables``: IT2 lower than T1 on every item.

    Parameters
    ----------
    claim : Claim
        The claim.
    tables : dict
        The result tables (at least ``claim.table``).
    feasible : dict, optional
        ``{(controller, case): bool}``; a claim that rests on an infeasible run (a rollout
        stopped early, whose metrics describe only its beginning) is not decidable.

    Returns
    -------
    dict
        The claim's fields with ``holds``, ``decidable``, ``infeasible_runs``, ``per_item``
        (True, False, or None when a value is missing) and ``numbers``.
    """
    first, second = PAPER_PAIR
    rows = tables[claim.table]["rows"]
    numbers, per_item = {}, {}
    for item, where in claim.items.items():
        match = [r for r in rows if all(r.get(k) == v for k, v in where.items())]
        values = {c: sum(r[claim.column.format(c)] for r in match) for c in PAPER_PAIR}
        numbers[item] = values
        a, b = values[first], values[second]
        per_item[item] = bool(a > b) if match and _finite(a, b) else None
    infeasible = [f"{label(c)} case {k}" for c in PAPER_PAIR for k in claim.cases
                  if not (feasible or {}).get((c, k), True)]  # fmt: skip
    verdicts = list(per_item.values())
    return {
        "id": claim.id,
        "statement": claim.statement,
        "paper_ref": claim.paper_ref,
        "criterion": claim.criterion,
        "unit": claim.unit,
        "holds": all(v is True for v in verdicts),
        "decidable": all(v is not None for v in verdicts) and not infeasible,
        "infeasible_runs": infeasible,
        "per_item": per_item,
        "numbers": numbers,
    }


def decide_all(
    tables: dict[str, dict[str, Any]],
    inputs: BuildInputs,
    paper_tables: dict[str, dict[str, Any]] | None,
) -> list[dict[str, Any]]:
    """Decide every claim with our tuned gains and, when simulated, the paper's gains."""
    ours = _feasibility(inputs.sims)
    theirs = _feasibility(inputs.paper_sims)
    out = []
    for claim in CLAIMS:
        verdict = decide(claim, tables, ours)
        other = decide(claim, paper_tables, theirs) if paper_tables is not None else None
        verdict["with_paper_gains"] = (
            None
            if other is None
            else {
                k: other[k]
                for k in ("holds", "decidable", "infeasible_runs", "per_item", "numbers")
            }
        )
        out.append(verdict)
    return out


def _feasibility(sims: dict[tuple[str, str], Any]) -> dict[tuple[str, str], bool]:
    return {key: bool(run.record.feasible) for key, run in sims.items()}


def evidence_summary(inputs: BuildInputs, tables: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Collect the evidence that explains the claims: gains on bounds, slopes, chattering."""
    bounds = {c: gains_at_bounds(inputs.tune[c].gains, inputs.tune[c].bounds)
              for c in inputs.controllers}  # fmt: skip
    ss = {f"{r['controller']}_{r['gains']}_joint{r['joint']}": {
        "kp_small_signal": r["kp_small_signal"], "kd_small_signal": r["kd_small_signal"]}
        for r in tables["small_signal"]["rows"]}  # fmt: skip
    chat = {f"case{k}": {c: [inputs.sim(c, k).metric(f"chattering_{j}") for j in (1, 2, 3)]
                         for c in inputs.controllers} for k in CASES}  # fmt: skip
    return {"gains_on_bounds": bounds, "small_signal_gains": ss,
            "small_signal_units": {"kp_small_signal": "N m/rad", "kd_small_signal": "N m s/rad"},
            "chattering_N_m": chat,
            "infeasible_runs": [f"{r['controller']} case {r['case']} with {r['gains']} gains: "
                                f"{r['reason']}"
                                for r in tables["feasibility"]["rows"] if not r["feasible"]],
            "paper_gains_simulated": inputs.with_paper_gains() is not None,
            "baselines": baseline_findings(tables["baselines"]["rows"])}  # fmt: skip


def baseline_findings(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Answer, in sentences, whether each fuzzy controller beats each tuned baseline."""
    out = []
    for r in rows:
        if r["beats_baseline"] is None:
            out.append(
                f"Case {r['case']}: {r['controller']} against {r['baseline']} is "
                "undecided (an infeasible run)."
            )
            continue
        verb = "beats" if r["beats_baseline"] else "does not beat"
        out.append(
            f"Case {r['case']}: {r['controller']} {verb} the tuned {r['baseline']} "
            f"(Cartesian RMSE {r['rmse']:.4g} mm against {r['rmse_baseline']:.4g} mm"
            + (f", ratio {r['ratio']:.3g})." if r["ratio"] is not None else ").")
        )
    return out
