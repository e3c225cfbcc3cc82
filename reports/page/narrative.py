"""The report's prose: claims, evidence, baselines, assumptions, provenance, closing note.

Each function reads ``results.json`` (as a dict) and returns HTML; the interpretation
thresholds live here, beside the sentences they decide.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from reports.page.html import dl, esc, exact, fmt, verdict, yes_no


def label(results: dict[str, Any], name: str) -> str:
    """Return the label of controller ``name`` as recorded in ``results``."""
    return results["controllers"][name]["label"]


def claims_summary_html(results: dict[str, Any]) -> str:
    """Render the one-line-per-claim summary table."""
    rows = []
    for c in results["claims"]:
        nums = "; ".join(
            f"{k}: T1 {fmt(v['t1'])}, IT2 {fmt(v['it2'])}" for k, v in c["numbers"].items()
        )
        paper_gains = c.get("with_paper_gains")
        rows.append(
            f"<tr><td><a href='#claim-{esc(c['id'])}'>{esc(c['statement'])}</a></td>"
            f"<td>{esc(c['paper_ref'])}</td>"
            f"<td>{verdict(c['holds'], c['decidable'])}</td>"
            + (
                f"<td>{verdict(paper_gains['holds'], paper_gains['decidable'])}</td>"
                if paper_gains
                else "<td>—</td>"
            )
            + f"<td>{esc(nums)} <span class='unit'>[{esc(c['unit'])}]</span></td></tr>"
        )
    held = sum(c["holds"] and c["decidable"] for c in results["claims"])
    n = len(results["claims"])
    text = (
        f"<p><b>{held} of {n}</b> of the paper's claims hold on our model with our SSO gains "
        "(one tuning per controller, as the paper did; the study above weighs many seeds)."
    )
    if all(c.get("with_paper_gains") for c in results["claims"]):
        held_paper = sum(
            c["with_paper_gains"]["holds"] and c["with_paper_gains"]["decidable"]
            for c in results["claims"]
        )
        text += (
            f" With the paper's own gains (its Tables 3-4) on our model, <b>{held_paper} of "
            f"{n}</b> hold."
        )
    return (
        text + "</p><div class='table-wrap' id='table-claims'><table><thead><tr>"
        "<th>Claim</th><th>Paper</th><th>Our model, our SSO gains</th>"
        "<th>Our model, the paper's gains</th><th>Numbers (ours, our gains)</th></tr>"
        f"</thead><tbody>{''.join(rows)}</tbody></table></div>"
    )


def _small_signal(
    results: dict[str, Any], controller: str, source: str = "ours"
) -> list[dict[str, Any]]:
    return [
        r
        for r in results["tables"]["small_signal"]["rows"]
        if r["controller"] == label(results, controller) and r["gains"] == source
    ]


def _pairs(
    t1: list[dict[str, Any]], it2: list[dict[str, Any]], key: str
) -> list[tuple[float, float]]:
    return [(abs(a[key]), abs(b[key])) for a, b in zip(t1, it2, strict=True)]


def _joints(pairs: Sequence[tuple[Any, Any]]) -> str:
    return "; ".join(f"joint {j + 1}: {fmt(a)} vs {fmt(b)}" for j, (a, b) in enumerate(pairs))


def loop_lines(results: dict[str, Any]) -> list[str]:
    """Return the small-signal evidence: stiffness, damping and slope of each tuned loop."""
    t1, it2 = _small_signal(results, "t1"), _small_signal(results, "it2")
    kp = _pairs(t1, it2, "kp_small_signal")
    lines = [
        f"Small-signal stiffness |K_o K_p dFLC/de| at zero error, T1 vs IT2: {_joints(kp)} "
        "N m/rad.",
        "Small-signal damping |K_o K_d dFLC/dde|, T1 vs IT2: "
        f"{_joints(_pairs(t1, it2, 'kd_small_signal'))} N m s/rad.",
        "Error that saturates the FLC input (1/K_p), T1 vs IT2: "
        f"{_joints(_pairs(t1, it2, 'saturation_error_deg'))} deg.",
    ]
    s1, s2 = abs(t1[0]["flc_slope_e"]), abs(it2[0]["flc_slope_e"])
    if s2 < s1:
        lines.append(
            f"The IT2 surface is flatter at the origin than the T1 surface (|dFLC/de| "
            f"{fmt(s2)} vs {fmt(s1)}): with equal gains the IT2 loop would be "
            f"{fmt(s1 / s2, 3)} times softer near zero error."
        )
    pt1, pit2 = _small_signal(results, "t1", "paper"), _small_signal(results, "it2", "paper")
    if pt1 and pit2:
        pk = _pairs(pt1, pit2, "kp_small_signal")
        it2_stiffer = [str(j + 1) for j, (a, b) in enumerate(pk) if b > a]
        lines.append(
            "With the paper's own gains the small-signal stiffness, T1 vs IT2, would be "
            f"{_joints(pk)} N m/rad: there the IT2 loop is the stiffer one on joint(s) "
            f"{', '.join(it2_stiffer) or 'none'} (the three chains are coupled at the "
            "end effector, so the stiffer joints also hold a softer one)."
        )
    stiffer = [j + 1 for j, (a, b) in enumerate(kp) if a > b]
    if stiffer:
        lines.append(
            f"On joint(s) {', '.join(map(str, stiffer))} the tuned T1 loop is stiffer "
            "near zero error than the tuned IT2 loop; a stiffer loop tracks more "
            "tightly and yields less to a disturbance, whatever the type of the sets."
        )
    return lines


def bound_lines(results: dict[str, Any]) -> list[str]:
    """Return the tuned gains that sit on a bound of the SSO search box."""
    lines = []
    for c, on in results["evidence"]["gains_on_bounds"].items():
        if on:
            lines.append(
                f"{label(results, c)} gains on or near a bound of the SSO box: "
                + ", ".join(f"{k} ({v})" for k, v in on.items())
                + " — the search pressed against the paper's box there."
            )
    return lines or ["No tuned gain sits on or near a bound of the SSO search box."]


def chatter_lines(results: dict[str, Any]) -> list[str]:
    """Return the chattering of each controller (RMS torque change per control period)."""
    lines = []
    for case, per in results["evidence"]["chattering_N_m"].items():
        ratio = [a / b if b else float("nan") for a, b in zip(per["t1"], per["it2"], strict=True)]
        lines.append(
            f"Chattering ({case}), RMS torque change per control period, joints 1-3: "
            f"T1 {fmt(per['t1'])}, IT2 {fmt(per['it2'])} N m (T1/IT2: "
            f"{fmt(ratio, 3)})."
        )
    return lines


def chatter_ratio(results: dict[str, Any]) -> float:
    """Return the largest T1 / IT2 chattering ratio over cases and joints."""
    ratios = [
        a / b
        for per in results["evidence"]["chattering_N_m"].values()
        for a, b in zip(per["t1"], per["it2"], strict=True)
        if isinstance(a, int | float) and isinstance(b, int | float) and b > 0
    ]
    return max(ratios, default=float("nan"))


def evidence_lines(results: dict[str, Any], claim: dict[str, Any]) -> list[str]:
    """Return evidence sentences (with numbers) that explain a claim's outcome."""
    ratio = chatter_ratio(results)
    if ratio > 2.0 and claim["id"] != "robustness":
        lines = [
            f"T1's torque chatters at the sampling rate: its RMS torque change per control "
            f"period is up to {fmt(ratio, 3)} times IT2's (zoomed torque figure). "
            + (
                "A position-only tuning cost cannot see this: T1 buys its lower RMSE with "
                "a high-gain, chattering loop."
                if claim["id"].startswith("rmse") and not claim["holds"]
                else "Most of T1's extra effort is this chattering."
            )
        ]
    else:
        lines = []
    if claim["id"] == "torque":
        t1, it2 = _small_signal(results, "t1"), _small_signal(results, "it2")
        lines += [
            *chatter_lines(results),
            f"Largest torque each FLC can ask for (K_o), T1 vs IT2: "
            f"{_joints(_pairs(t1, it2, 'max_torque'))} N m.",
            *bound_lines(results),
        ]
    elif claim["id"].startswith("rmse"):
        lines += [*loop_lines(results), *bound_lines(results), *chatter_lines(results)]
    else:
        lines += [*loop_lines(results), *bound_lines(results)]
    return lines + [f"Infeasible run: {r}" for r in results["evidence"].get("infeasible_runs", [])]


def claim_html(results: dict[str, Any], claim: dict[str, Any]) -> str:
    """Render one claim: the statement, the verdict, the numbers, per item, and evidence."""
    items = "".join(
        f"<tr><td>{esc(k)}</td><td>{esc(v['t1'])}</td><td>{esc(v['it2'])}</td>"
        f"<td>{yes_no(claim['per_item'][k])}</td></tr>"
        for k, v in claim["numbers"].items()
    )
    why = "Why it does not hold — evidence" if not claim["holds"] else "Evidence"
    paper_gains = claim.get("with_paper_gains")
    if paper_gains:
        nums = "; ".join(
            f"{k}: T1 {fmt(v['t1'])}, IT2 {fmt(v['it2'])}"
            for k, v in paper_gains["numbers"].items()
        )
        stopped = paper_gains.get("infeasible_runs") or []
        alt = (
            f"<p>With the paper's own gains (Tables 3-4) on our model: "
            f"{verdict(paper_gains['holds'], paper_gains['decidable'])} — {esc(nums)} "
            f"<span class='unit'>[{esc(claim['unit'])}]</span>"
            + (f"; infeasible (stopped early): {esc(', '.join(stopped))}" if stopped else "")
            + ".</p>"
        )
    else:
        alt = "<p>The paper's own gains were not simulated in this build.</p>"
    ev = "".join(f"<li>{esc(line)}</li>" for line in evidence_lines(results, claim))
    stopped = claim.get("infeasible_runs") or []
    warn = (
        f"<p class='warning'>Undecidable: rests on infeasible run(s) {esc(', '.join(stopped))}"
        ", stopped early (see the simulations table).</p>"
        if stopped
        else ""
    )
    return (
        f"<section class='claim' id='claim-{esc(claim['id'])}'>"
        f"<h3>{esc(claim['statement'])} {verdict(claim['holds'], claim['decidable'])}</h3>"
        f"{warn}"
        f"<p>Paper: {esc(claim['paper_ref'])}. Criterion: {esc(claim['criterion'])}.</p>"
        f"<div class='table-wrap'><table><thead><tr><th>Item</th>"
        f"<th>T1 <span class='unit'>[{esc(claim['unit'])}]</span></th>"
        f"<th>IT2 <span class='unit'>[{esc(claim['unit'])}]</span></th><th>IT2 lower?</th>"
        f"</tr></thead><tbody>{items}</tbody></table></div>{alt}"
        f"<details{'' if claim['holds'] else ' open'}><summary>{why}</summary>"
        f"<ul>{ev}</ul></details></section>"
    )


def assumptions_html(results: dict[str, Any]) -> str:
    """Render every value the paper leaves out and our choice (from results.json)."""
    a = results["assumptions"]
    sections = [
        (
            "Geometry and inertias (model.parameters.RobotParameters; " + a["robot_units"] + ")",
            a["robot"],
        ),
        ("Trajectory, timing and start pose (" + a["config_file"] + ")", a["trajectory"]),
        ("Control loop and integrator", {**a["loop"], "integrator": a["integrator"]}),
        ("Disturbance", a["disturbance"]),
        *(
            (
                f"Controller {label(results, c)} (a fuzzy one's membership functions of e, de, "
                "u; rule table; K output points; type reduction)",
                v,
            )
            for c, v in a["controllers"].items()
        ),
        ("Sign convention", {"error sign": a["error_sign"]}),
        ("Tuning: cost function, budget, seed (configured)", a["tuning"]),
        ("Tuning: as run", a["tuning_used"]),
    ]
    return "".join(f"<h3>{esc(title)}</h3>{dl(values)}" for title, values in sections)


def inconsistencies_html(results: dict[str, Any]) -> str:
    """Render the paper's inconsistencies, with the recomputed improvement percentages."""
    parts = []
    for item in results["paper_inconsistencies"]:
        extra = ""
        if item["id"] == "improvement_percentages" and item.get("data"):
            rows = "".join(
                f"<tr><td>Table {d['table']}</td><td>{esc(d['row'])}</td>"
                f"<td>{esc(exact(d['t1']))}</td><td>{esc(exact(d['it2']))}</td>"
                f"<td>{esc(exact(d['printed_pct']))}</td>"
                f"<td>{esc(d['recomputed_pct'])}</td>"
                "</tr>"
                for d in item["data"]
            )
            extra = (
                "<div class='table-wrap'><table><thead><tr><th>Table</th><th>Row</th>"
                "<th>T1</th><th>IT2</th><th>Printed <span class='unit'>[%]</span></th>"
                "<th>Recomputed <span class='unit'>[%]</span></th></tr></thead>"
                f"<tbody>{rows}</tbody></table></div>"
            )
        parts.append(
            f"<li id='inconsistency-{esc(item['id'])}'><b>{esc(item['title'])}.</b> "
            f"{esc(item['detail'])}{extra}</li>"
        )
    return f"<ol>{''.join(parts)}</ol>"


def provenance_html(results: dict[str, Any]) -> str:
    """Render git commit, versions, machine, seeds and stage wall times."""
    p = results["provenance"]
    times = {
        k: (f"{v:.2f} s" if isinstance(v, int | float) else "—")
        for k, v in p["stage_wall_time_s"].items()
    }
    return (
        dl(
            {
                "git commit": p["git_commit"]
                + (" (uncommitted changes)" if p.get("git_dirty") else ""),
                "seeds": p["seeds"],
            }
        )
        + "<h3>Package versions</h3>"
        + dl(p["versions"])
        + "<h3>Machine</h3>"
        + dl(p["machine"])
        + "<h3>Wall time of each stage</h3>"
        + dl(times)
    )


def closing_html(results: dict[str, Any]) -> str:
    """Render the closing note: key numbers beside the paper's and which claims hold."""
    t = results["tables"]
    lines = []
    for n in (5, 6, 7, 8):
        tab = t[f"table{n}"]
        unit = next(c["unit"] for c in tab["columns"] if c["key"] == "ours_t1")
        for r in tab["rows"]:
            if r["paper_t1"] is None:
                continue
            lines.append(
                f"<li>Table {n} ({esc(tab['case'])}), {esc(r['quantity'])}: paper T1 "
                f"{esc(exact(r['paper_t1']))} / IT2 {esc(exact(r['paper_it2']))}; ours "
                f"T1 {esc(r['ours_t1'])} / IT2 {esc(r['ours_it2'])} {esc(unit)} "
                "(improvement: paper "
                f"{esc(exact(r['paper_improvement_printed_pct']))} %, "
                f"ours {esc(r['ours_improvement_pct'])} %).</li>"
            )
    held = [c["statement"] for c in results["claims"] if c["holds"] and c["decidable"]]
    failed = [c["statement"] for c in results["claims"] if not c["holds"] and c["decidable"]]
    open_ = [c["statement"] for c in results["claims"] if not c["decidable"]]
    out = (
        "<p><b>Claims that hold on our model (our SSO gains):</b> "
        + (esc(" ".join(held)) or "none")
        + "</p><p><b>Claims that do not:</b> "
        + (esc(" ".join(failed)) or "none")
        + "</p>"
        + (
            "<p><b>Undecidable (infeasible runs):</b> " + esc(" ".join(open_)) + "</p>"
            if open_
            else ""
        )
    )
    if all(c.get("with_paper_gains") for c in results["claims"]):
        held_p = [
            c["statement"]
            for c in results["claims"]
            if c["with_paper_gains"]["holds"] and c["with_paper_gains"]["decidable"]
        ]
        out += (
            "<p><b>With the paper's own gains on our model, these hold:</b> "
            + (esc(" ".join(held_p)) or "none")
            + "</p>"
        )
    return out + f"<ul>{''.join(lines)}</ul>"


def banner_html(results: dict[str, Any]) -> str:
    """Render warnings that change how to read the report (reduced budget, failed runs)."""
    warn = []
    if results["tables"]["table2"].get("reduced_budget"):
        warn.append(
            "This report was built with a reduced SSO budget (QUICK): the tuned gains "
            "and everything downstream are not the paper's 30 x 30 tuning."
        )
    warn += [f"Simulation infeasible: {r}" for r in results["evidence"].get("infeasible_runs", [])]
    return "".join(f"<p class='warning'>{esc(w)}</p>" for w in warn)


def baselines_html(results: dict[str, Any]) -> str:
    """Render in one sentence whether the fuzzy controllers beat the tuned baselines."""
    rows = results["tables"].get("baselines", {}).get("rows", [])
    if not rows:
        return ""
    wins = sum(bool(r["beats_baseline"]) for r in rows)
    return (f"<p><b>Against a tuned linear baseline:</b> a fuzzy controller has the lower "
            f"Cartesian RMSE in {wins} of {len(rows)} comparisons (controller, baseline, case); "
            "see <a href='#table-baselines'>the baseline table</a>.</p>")  # fmt: skip
