"""HTML of the study on the page: the summary's verdict table, and the section 'The study'.

The study folder is the one ``make report`` chose (``$IT2RRR_STUDY_DIR``): a committed study
(:mod:`reports.study.published`) with its verification on this machine, the full study of
``make study``, or the smoke study, which the page names as too small for a verdict.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

from reports.analyses.realistic_study import COST_KINDS, PAIRS, condition_verdicts
from reports.page import html as H  # noqa: N812 (the notebook's short alias)

__all__ = ["study_headline_html", "study_html"]

_STUDY_CAPTIONS = {
    "study_final_cost.png": "Final tuning cost of every tuning, per controller and optimizer, "
    "one panel per condition: box plots with every seed as a point.",
    "study_convergence.png": "Median best cost so far against cost evaluations, with the IQR "
    "over the seeds as a band, per optimizer.",
    "study_heldout.png": "Held-out Case II RMSE against the tuned Case I RMSE, every tuning.",
    "study_fronts.png": "Each controller's tuned results at held-out Case I RMSE against its "
    "largest torque change per period (the worst realization's), one panel per condition, "
    "every seed and cost a point; the line is its front of non-dominated results. A "
    "controller is better than another only where its front lies below.",
}
#: Tables of the summary shown open; the others (every cell, every claim) are folded.
_OPEN_TABLES = ("study_paper_claims", "study_drive")


def _study() -> tuple[Path, dict[str, Any]] | None:
    folder = H.study_dir()
    if folder is None or not (folder / "summary.json").exists():
        return None
    return folder, json.loads((folder / "summary.json").read_text(encoding="utf-8"))


def _size(summary: dict[str, Any]) -> str:
    size = summary["size"]
    return (
        f"{size['tasks']} tunings over {size['seeds']} seeds, "
        f"{size['evaluations_per_tuning']:,} cost evaluations each"
    )


def _label(name: str) -> str:
    from reports.control.registry import CONTROLLERS

    return CONTROLLERS[name].label if name in CONTROLLERS else name


def _verdict_text(v: dict[str, Any]) -> str:
    from reports.optimizers import optimizer_label

    shift = v["shift"] * 1e3 if v.get("shift") is not None else None
    ci = (
        f", 95 % CI [{v['ci_low'] * 1e3:.3g}, {v['ci_high'] * 1e3:.3g}] mm"
        if v.get("ci_low") is not None and v.get("ci_high") is not None
        else ""
    )
    size = f"Hodges-Lehmann shift {shift:.3g} mm{ci}" if shift is not None else "no shift"
    return (
        f"{_label(v['claimed'])} < {_label(v['other'])} with {optimizer_label(v['optimizer'])}, "
        f"{v['condition']}, {v['cost']}, {v['measure'].replace('_', ' ')}: {v['verdict']} "
        f"({v['n']} seeds, {size}, Holm-adjusted p = {v['p_holm']:.3g})"
    )


def _cell(v: dict[str, Any] | None) -> str:
    if v is None:
        return "-"
    if v.get("shift") is None or not math.isfinite(v["shift"]):
        return f"{v['verdict']} (n = {v['n']})"
    return (
        f"{v['verdict']}: {v['shift'] * 1e3:.3g} [{v['ci_low'] * 1e3:.3g}, "
        f"{v['ci_high'] * 1e3:.3g}] mm, n = {v['n']}"
    )


def verdict_table(summary: dict[str, Any]) -> dict[str, Any] | None:
    """Per condition: each pair of :data:`PAIRS` on the Case I RMSE, realizable then unconstrained.

    Parameters
    ----------
    summary : dict
        A study's summary.

    Returns
    -------
    dict or None
        A table (:func:`reports.paper.tables.table`), None when the study compares none of
        the pairs.
    """
    from reports.files.tables import col, table

    stats = summary.get("statistics") or {}
    conditions = list(dict.fromkeys(c["condition"] for c in stats.get("cells", [])))
    costs = [c for c in COST_KINDS if any(x["cost"] == c for x in stats.get("cells", []))]
    from reports.optimizers import optimizer_label

    optimizers = list(dict.fromkeys(c["optimizer"] for c in stats.get("cells", [])))
    rows, used = [], set()
    for condition, optimizer in itertools.product(conditions, optimizers):
        found = {(v["cost"], v["claimed"], v["other"]): v
                 for v in condition_verdicts(summary, condition)
                 if v["optimizer"] == optimizer}  # fmt: skip
        row = {"condition": condition, "optimizer": optimizer_label(optimizer)}
        for cost in costs:
            for claimed, other in PAIRS:
                key = f"{COST_KINDS[cost]}_{claimed}_{other}"
                row[key] = _cell(found.get((cost, claimed, other)))
                if (cost, claimed, other) in found:
                    used.add(key)
        rows.append(row)
    if not used:
        return None
    columns = [col("condition", "Condition", None), col("optimizer", "Tuned by", None)]
    for cost in costs:
        columns += [col(f"{COST_KINDS[cost]}_{a}_{b}", f"{_label(a)} < {_label(b)}, "
                        f"{COST_KINDS[cost]}", "verdict: shift [95 % CI]")
                    for a, b in PAIRS if f"{COST_KINDS[cost]}_{a}_{b}" in used]  # fmt: skip
    return table(
        "study_verdicts", "Who wins, tuned on each condition: the Case I RMSE paired by seed",
        columns, rows,
        notes=["Shift: the other's RMSE minus the claimed one's (Hodges-Lehmann), positive when "
               "the claimed controller is better; its 95 % bootstrap interval; n pairs of seeds. "
               "Under a random condition on held-out realizations. 'realizable': tuned under the "
               "drive's bounds, a held-out run that breaks one left out; 'unconstrained': "
               "position alone, what chattering buys. Holm over every comparison of the study."],
    )  # fmt: skip


def compared_table(summary: dict[str, Any]) -> dict[str, Any] | None:
    """The committed study compared with this one seed by seed (robust against nominal)."""
    from reports.files.tables import col, table

    compared = summary.get("compared")
    if not compared or not compared.get("cells"):
        return None

    def mm(value: Any) -> float | None:
        return None if value is None or not math.isfinite(value) else value * 1e3

    rows = [{"controller": _label(c["controller"]), "condition": c["condition"],
             "cost": c["cost"], "n": c["n"], "left_out": c["n_dropped"],
             "median": mm(c["median_claimed"]), "baseline": mm(c["median_other"]),
             "shift": mm(c["shift"]), "ci_low": mm(c["ci_low"]), "ci_high": mm(c["ci_high"]),
             "verdict": c["verdict"],
             "realizable": None if c["realizable"] is None else 100 * c["realizable"],
             "baseline_realizable": None if c["baseline_realizable"] is None
             else 100 * c["baseline_realizable"]}
            for c in compared["cells"]]  # fmt: skip
    return table(
        "study_compared", f"The study {compared['study']} against {summary['study']}, paired "
        "by seed: held-out Case I RMSE",
        [col("controller", "Controller", None), col("condition", "Condition", None),
         col("cost", "Cost", None), col("n", "Pairs", "-"),
         col("left_out", "Left out (unrealizable or infeasible)", "-"),
         col("median", f"Median, {compared['study']}", "mm"),
         col("baseline", f"Median, {summary['study']}", "mm"),
         col("shift", "Shift (positive: the first better)", "mm"),
         col("ci_low", "95 % CI low", "mm"), col("ci_high", "95 % CI high", "mm"),
         col("verdict", "Verdict", None),
         col("realizable", f"Realizable seeds, {compared['study']}", "%"),
         col("baseline_realizable", f"Realizable seeds, {summary['study']}", "%")],
        rows, notes=[f"{compared['study']}: {compared['description']}.",
                     "Holm over the rows; 'holds': the first study's tunings are better."],
    )  # fmt: skip


def _published_html(summary: dict[str, Any]) -> str:
    """Where committed results came from, whether this code made them, their verification."""
    pub = summary.get("published")
    if not pub:
        return ""
    text = (
        f"These are committed results (<code>{H.esc(pub['folder'])}</code>), computed on "
        f"{H.esc(str(pub.get('cpu')))} with {pub.get('workers')} workers in "
        f"{(pub.get('records_span_s') or pub.get('wall_time_s') or 0) / 60:.0f} min "
        f"(from the first task record to the last), code version "
        f"{H.esc(pub['code_version'])} (git {H.esc(str(pub.get('git_commit'))[:12])}). "
    )
    check = pub.get("verification")
    if pub["matches"]:
        text += "This checkout's code version is the same. "
    elif check and check.get("checked") and check["identical"] == check["checked"]:
        text += (
            f"This checkout's code version is {H.esc(pub['code_version_now'])}: the code that "
            "makes the results changed since, and the tasks rerun below with it give the "
            "committed numbers bit for bit. "
        )
    else:
        text += (
            f"<strong>This checkout's code version is {H.esc(pub['code_version_now'])}: the "
            "code that makes the results changed since; rerun <code>make study</code> and "
            "publish it.</strong> "
        )
    if check is None:
        text += "No task was rerun in this build."
    elif check.get("reason"):
        text += f"No task could be rerun here: {H.esc(check['reason'])}."
    else:
        text += (
            f"Rerun in this build on {H.esc(check['cpu'])}: {check['identical']} of "
            f"{check['checked']} tasks bit-identical to the committed rows"
            + (
                "."
                if check["identical"] == check["checked"]
                else " (the compiled loops give the same bits on every x86-64 CPU with the "
                "same package versions, so a difference says that the code, a version or the "
                "architecture differs; the verdicts rest on the seeds, not on one run's "
                "digits): "
                + "; ".join(
                    f"{H.esc(t['file_name'])}: {H.esc(str(t['difference']))}"
                    for t in check["tasks"]
                    if not t["identical"]
                )
                + "."
            )
        )
    return f"<p>{text}</p>"


def study_headline_html() -> str:
    """The summary's first lines: the study's verdicts per condition, realizable first."""
    found = _study()
    if found is None:
        return (
            "<p><strong>No study in this build:</strong> the verdicts below rest on one "
            "tuning per controller; run <code>make study</code>.</p>"
        )
    _, summary = found
    note = (
        " This is the smoke study <code>quick.toml</code> that make report runs when no full "
        "study exists: far too small for a verdict; run <code>make study</code>."
        if summary["study"] == "quick"
        else ""
    )
    head = (
        f"<p><strong>The study</strong> <code>{H.esc(summary['study'])}</code> "
        f"({H.esc(summary['description'])}; {H.esc(_size(summary))}) decides first. See "
        f"<a href='#The-study'>The study</a> and the paper's claims decided by it "
        f"below.{note}</p>"
    )
    table = verdict_table(summary)
    if table is not None:
        return head + H.html_table(table) + _paper_claims_tally(summary)
    final = [v for v in summary["verdicts"] if v["measure"] == "final_cost"]
    return head + _list(_verdict_text(v) for v in final)


def _paper_claims_tally(summary: dict[str, Any]) -> str:
    """One line per cost: how many of the paper's claims the study finds holding, per cell."""
    claims = [c for c in summary.get("paper_claims") or [] if c["verdict"] != "not decided"]
    if not claims:
        return ""
    lines = []
    for cost in dict.fromkeys(c["cost"] for c in claims):
        mine = [c for c in claims if c["cost"] == cost]
        counts: dict[str, int] = {}
        for c in mine:
            counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
        tally = ", ".join(f"{k} {n}" for k, n in sorted(counts.items()))
        cells = len({(c["optimizer"], c["condition"]) for c in mine})
        lines.append(f"{COST_KINDS.get(cost, cost)} cost: of the paper's claims decidable on the "
                     f"study's table, in {cells} conditions: {tally}")  # fmt: skip
    return (
        "<p>The paper's claims decided again by the study (IT2 against T1, paired by seed, "
        "table <a href='#table-study_paper_claims'>study_paper_claims</a>):</p>" + _list(lines)
    )


def _list(sentences: Any) -> str:
    return "<ul>" + "".join(f"<li>{H.esc(s)}</li>" for s in sentences) + "</ul>"


def study_html() -> str:
    """The section 'The study': its size, provenance, verdicts, tables and figures."""
    found = _study()
    if found is None:
        return (
            "<p><em>Not part of this build (no study folder): run <code>make study, then "
            "make report</code>.</em></p>"
        )
    folder, summary = found
    complete = "complete" if summary.get("complete") else "INCOMPLETE (some tasks missing)"
    head = (
        f"<p>Study <code>{H.esc(summary['study'])}</code> ({H.esc(summary['description'])}): "
        f"{H.esc(_size(summary))}; {complete}; code version {H.esc(summary['code_version'])} "
        f"(git {H.esc(str(summary.get('git_commit'))[:12])}). Its tunings took "
        f"{summary['task_time_s'] / 3600:.2f} h of worker time "
        f"({summary['rollouts_per_task_second']:.0f} rollouts per worker-second"
        + (f" on {H.esc(summary['cpu'])}" if summary.get("cpu") else "")
        + ")"
        + (
            f"; the run took {summary['wall_time_s'] / 60:.1f} min on {summary['workers']} workers."
            if summary.get("rollouts_this_run")
            else "; the last run found every task finished and only recomputed the statistics."
        )
        + "</p>"
    )
    tables = "".join(
        H.html_table(t)
        if t["id"] in _OPEN_TABLES
        else f"<details><summary>{H.esc(t['title'])}</summary>{H.html_table(t)}</details>"
        for t in summary["tables"]
    )
    figures = "".join(
        H.figure_html(
            folder,
            {"id": Path(name).stem, "file": name, "caption": _STUDY_CAPTIONS.get(name, name)},
        )
        for name in summary["figures"]
    )
    compared = compared_table(summary)
    extra = H.html_table(compared) if compared is not None else ""
    return head + _published_html(summary) + extra + tables + figures


def study_figure_html(name: str) -> str:
    """One figure of the study folder (e.g. ``study_fronts.png``), or nothing."""
    found = _study()
    if found is None or name not in found[1]["figures"]:
        return ""
    folder = found[0]
    return H.figure_html(folder, {"id": Path(name).stem, "file": name,
                                  "caption": _STUDY_CAPTIONS.get(name, name)})  # fmt: skip
