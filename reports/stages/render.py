"""``it2rrr render``: execute the report notebook and export one self-contained HTML file.

The notebook ``reports/report.ipynb`` only reads ``DIR/results.json`` and the figures of
``DIR/figures`` (it never tunes or simulates). It is executed by nbconvert with the build
folder as working directory (and in the environment variable ``IT2RRR_BUILD``), then
exported through the project's jinja2 template ``reports/templates/index.html.j2`` to
``DIR/index.html``: images embedded as base64, no external URL, no code cells.

The HTML helpers below (tables, figures, claims, notes) are what the notebook calls; they
live here so that they are linted and tested like the rest of the code.
"""

from __future__ import annotations

import argparse
import base64
import html
import json
import math
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from reports.stages import atomic_write_bytes

REPORTS = Path(__file__).resolve().parents[1]
NOTEBOOK = REPORTS / "report.ipynb"
TEMPLATE = REPORTS / "templates" / "index.html.j2"
BUILD_ENV = "IT2RRR_BUILD"
EXECUTE_TIMEOUT_S = 600
LABELS = {"t1": "T1", "it2": "IT2"}


# --------------------------------------------------------------------------- loading
def build_dir() -> Path:
    """Return the build folder the notebook reads (``$IT2RRR_BUILD``, else the cwd)."""
    return Path(os.environ.get(BUILD_ENV, ".")).resolve()


def load_results(build: Path) -> dict[str, Any]:
    """Return ``results.json`` of ``build``."""
    return json.loads((Path(build) / "results.json").read_text(encoding="utf-8"))


def load_manifest(build: Path) -> dict[str, Any]:
    """Return the figures manifest of ``build``."""
    return json.loads((Path(build) / "figures" / "manifest.json").read_text(encoding="utf-8"))


# --------------------------------------------------------------------------- formatting
def fmt(value: Any, digits: int = 4) -> str:
    """Format a number for a table: ``digits`` significant digits, em dash for missing."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "—"
        if value != 0.0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
            return f"{value:.{digits - 1}e}"
        return f"{value:.{digits}g}"
    if isinstance(value, list | tuple):
        return "(" + ", ".join(fmt(v, digits) for v in value) + ")"
    if isinstance(value, dict):
        return ", ".join(f"{k}: {fmt(v, digits)}" for k, v in value.items())
    return str(value)


#: Columns that hold the paper's numbers as printed: shown exactly, never rounded.
EXACT_COLUMNS: frozenset[str] = frozenset(
    {"paper", "paper_t1", "paper_it2", "paper_improvement_printed_pct", "printed_pct"})


def exact(value: Any) -> str:
    """Format a transcribed number exactly as stored (shortest round-trip repr)."""
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    return fmt(value)


def esc(text: Any) -> str:
    """HTML-escape ``text`` (formatted with :func:`fmt` when not a string)."""
    return html.escape(text if isinstance(text, str) else fmt(text))


def _header(column: dict[str, Any]) -> str:
    unit = column.get("unit")
    suffix = f" <span class='unit'>[{esc(unit)}]</span>" if unit else ""
    return f"<th>{esc(column['label'])}{suffix}</th>"


def _cell(value: Any, key: str) -> str:
    return html.escape(exact(value)) if key in EXACT_COLUMNS else esc(value)


def html_table(tab: dict[str, Any], *, columns: Sequence[str] | None = None,
               caption: str | None = None) -> str:
    """Render one table of ``results.json`` as HTML (``id="table-<id>"``), notes below.

    Parameters
    ----------
    tab
        A table of ``results["tables"]``: ``id``, ``title``, ``columns``, ``rows``, ``notes``.
    columns
        Keys of the columns to show (default: all).
    caption
        Caption text (default: the table's title and paper reference).
    """
    cols = [c for c in tab["columns"] if columns is None or c["key"] in columns]
    ref = f" (paper: {tab['paper_ref']})" if tab.get("paper_ref") else ""
    cap = caption if caption is not None else f"{tab['title']}{ref}"
    head = "".join(_header(c) for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{_cell(row.get(c['key']), c['key'])}</td>"
                                    for c in cols) + "</tr>" for row in tab["rows"])
    notes = "".join(f"<li>{esc(n)}</li>" for n in tab.get("notes", []))
    return (f"<div class='table-wrap' id='table-{esc(tab['id'])}'>"
            f"<table><caption>{esc(cap)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>"
            + (f"<ul class='notes'>{notes}</ul>" if notes else "") + "</div>")


def figure_html(build: Path, entry: dict[str, Any]) -> str:
    """Render one figure of the manifest as an embedded (base64) PNG with its caption."""
    data = base64.b64encode((Path(build) / "figures" / entry["file"]).read_bytes()).decode()
    paper = (f" Paper counterpart: Fig. {esc(entry['paper_figure'])} "
             f"(“{esc(entry['paper_caption'])}”)." if entry.get("paper_figure")
             else " No counterpart in the paper.")
    return (f"<figure id='fig-{esc(entry['id'])}'>"
            f"<img alt='{esc(entry['id'])}' src=\"data:image/png;base64,{data}\"/>"
            f"<figcaption>{esc(entry['caption'])}{paper}</figcaption></figure>")


def figures_html(build: Path, manifest: dict[str, Any], ids: Iterable[str]) -> str:
    """Render the figures ``ids`` (in that order) of the manifest."""
    by_id = {f["id"]: f for f in manifest["figures"]}
    return "".join(figure_html(build, by_id[i]) for i in ids if i in by_id)


# --------------------------------------------------------------------------- claims
def verdict(holds: bool, decidable: bool = True) -> str:
    """Return a coloured verdict badge."""
    if not decidable:
        return "<span class='verdict undecided'>undecided</span>"
    return ("<span class='verdict holds'>holds</span>" if holds
            else "<span class='verdict fails'>does not hold</span>")


def yes_no(value: bool | None) -> str:
    """Return a yes / no / undecided badge."""
    if value is None:
        return "<span class='verdict undecided'>undecided</span>"
    return ("<span class='verdict holds'>yes</span>" if value
            else "<span class='verdict fails'>no</span>")


def claims_summary_html(results: dict[str, Any]) -> str:
    """Render the one-line-per-claim summary table."""
    rows = []
    for c in results["claims"]:
        nums = "; ".join(f"{k}: T1 {fmt(v['t1'])}, IT2 {fmt(v['it2'])}"
                         for k, v in c["numbers"].items())
        paper_gains = c.get("with_paper_gains")
        rows.append(f"<tr><td><a href='#claim-{esc(c['id'])}'>{esc(c['statement'])}</a></td>"
                    f"<td>{esc(c['paper_ref'])}</td>"
                    f"<td>{verdict(c['holds'], c['decidable'])}</td>"
                    + (f"<td>{verdict(paper_gains['holds'], paper_gains['decidable'])}</td>"
                       if paper_gains else "<td>—</td>")
                    + f"<td>{esc(nums)} <span class='unit'>[{esc(c['unit'])}]</span></td></tr>")
    held = sum(c["holds"] and c["decidable"] for c in results["claims"])
    n = len(results["claims"])
    text = f"<p><b>{held} of {n}</b> of the paper's claims hold on our model with our SSO gains."
    if all(c.get("with_paper_gains") for c in results["claims"]):
        held_paper = sum(c["with_paper_gains"]["holds"] and c["with_paper_gains"]["decidable"]
                         for c in results["claims"])
        text += (f" With the paper's own gains (its Tables 3-4) on our model, <b>{held_paper} of "
                 f"{n}</b> hold.")
    return (text + "</p><div class='table-wrap' id='table-claims'><table><thead><tr>"
            "<th>Claim</th><th>Paper</th><th>Our model, our SSO gains</th>"
            "<th>Our model, the paper's gains</th><th>Numbers (ours, our gains)</th></tr>"
            f"</thead><tbody>{''.join(rows)}</tbody></table></div>")


def _small_signal(results: dict[str, Any], controller: str, source: str = "ours"
                  ) -> list[dict[str, Any]]:
    return [r for r in results["tables"]["small_signal"]["rows"]
            if r["controller"] == LABELS[controller] and r["gains"] == source]


def _pairs(t1: list[dict[str, Any]], it2: list[dict[str, Any]], key: str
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
        lines.append(f"The IT2 surface is flatter at the origin than the T1 surface (|dFLC/de| "
                     f"{fmt(s2)} vs {fmt(s1)}): with equal gains the IT2 loop would be "
                     f"{fmt(s1 / s2, 3)} times softer near zero error.")
    pt1, pit2 = _small_signal(results, "t1", "paper"), _small_signal(results, "it2", "paper")
    if pt1 and pit2:
        pk = _pairs(pt1, pit2, "kp_small_signal")
        it2_stiffer = [str(j + 1) for j, (a, b) in enumerate(pk) if b > a]
        lines.append("With the paper's own gains the small-signal stiffness, T1 vs IT2, would be "
                     f"{_joints(pk)} N m/rad: there the IT2 loop is the stiffer one on joint(s) "
                     f"{', '.join(it2_stiffer) or 'none'} (the three chains are coupled at the "
                     "end effector, so the stiffer joints also hold a softer one).")
    stiffer = [j + 1 for j, (a, b) in enumerate(kp) if a > b]
    if stiffer:
        lines.append(f"On joint(s) {', '.join(map(str, stiffer))} the tuned T1 loop is stiffer "
                     "near zero error than the tuned IT2 loop; a stiffer loop tracks more "
                     "tightly and yields less to a disturbance, whatever the type of the sets.")
    return lines


def bound_lines(results: dict[str, Any]) -> list[str]:
    """Return the tuned gains that sit on a bound of the SSO search box."""
    lines = []
    for c, on in results["evidence"]["gains_on_bounds"].items():
        if on:
            lines.append(f"{LABELS[c]} gains on or near a bound of the SSO box: "
                         + ", ".join(f"{k} ({v})" for k, v in on.items())
                         + " — the search pressed against the paper's box there.")
    return lines or ["No tuned gain sits on or near a bound of the SSO search box."]


def chatter_lines(results: dict[str, Any]) -> list[str]:
    """Return the chattering of each controller (RMS torque change per control period)."""
    lines = []
    for case, per in results["evidence"]["chattering_N_m"].items():
        ratio = [a / b if b else float("nan") for a, b in zip(per["t1"], per["it2"], strict=True)]
        lines.append(f"Chattering ({case}), RMS torque change per control period, joints 1-3: "
                     f"T1 {fmt(per['t1'])}, IT2 {fmt(per['it2'])} N m (T1/IT2: "
                     f"{fmt(ratio, 3)}).")
    return lines


def chatter_ratio(results: dict[str, Any]) -> float:
    """Return the largest T1 / IT2 chattering ratio over cases and joints."""
    ratios = [a / b for per in results["evidence"]["chattering_N_m"].values()
              for a, b in zip(per["t1"], per["it2"], strict=True)
              if isinstance(a, int | float) and isinstance(b, int | float) and b > 0]
    return max(ratios, default=float("nan"))


def evidence_lines(results: dict[str, Any], claim: dict[str, Any]) -> list[str]:
    """Return evidence sentences (with numbers) that explain a claim's outcome."""
    ratio = chatter_ratio(results)
    if ratio > 2.0 and claim["id"] != "robustness":
        lines = [f"T1's torque chatters at the sampling rate: its RMS torque change per control "
                 f"period is up to {fmt(ratio, 3)} times IT2's (zoomed torque figure). "
                 + ("A position-only tuning cost cannot see this: T1 buys its lower RMSE with "
                    "a high-gain, chattering loop." if claim["id"].startswith("rmse")
                    and not claim["holds"] else
                    "Most of T1's extra effort is this chattering.")]
    else:
        lines = []
    if claim["id"] == "torque":
        t1, it2 = _small_signal(results, "t1"), _small_signal(results, "it2")
        lines += [*chatter_lines(results),
                 f"Largest torque each FLC can ask for (K_o), T1 vs IT2: "
                 f"{_joints(_pairs(t1, it2, 'max_torque'))} N m.",
                 *bound_lines(results)]
    elif claim["id"].startswith("rmse"):
        lines += [*loop_lines(results), *bound_lines(results), *chatter_lines(results)]
    else:
        lines += [*loop_lines(results), *bound_lines(results)]
    return lines + [f"Infeasible run: {r}"
                    for r in results["evidence"].get("infeasible_runs", [])]


def claim_html(results: dict[str, Any], claim: dict[str, Any]) -> str:
    """Render one claim: the statement, the verdict, the numbers, per item, and evidence."""
    items = "".join(
        f"<tr><td>{esc(k)}</td><td>{esc(v['t1'])}</td><td>{esc(v['it2'])}</td>"
        f"<td>{yes_no(claim['per_item'][k])}</td></tr>"
        for k, v in claim["numbers"].items())
    why = "Why it does not hold — evidence" if not claim["holds"] else "Evidence"
    paper_gains = claim.get("with_paper_gains")
    if paper_gains:
        nums = "; ".join(f"{k}: T1 {fmt(v['t1'])}, IT2 {fmt(v['it2'])}"
                         for k, v in paper_gains["numbers"].items())
        stopped = paper_gains.get("infeasible_runs") or []
        alt = (f"<p>With the paper's own gains (Tables 3-4) on our model: "
               f"{verdict(paper_gains['holds'], paper_gains['decidable'])} — {esc(nums)} "
               f"<span class='unit'>[{esc(claim['unit'])}]</span>"
               + (f"; infeasible (stopped early): {esc(', '.join(stopped))}" if stopped else "")
               + ".</p>")
    else:
        alt = "<p>The paper's own gains were not simulated in this build.</p>"
    ev = "".join(f"<li>{esc(line)}</li>" for line in evidence_lines(results, claim))
    stopped = claim.get("infeasible_runs") or []
    warn = (f"<p class='warning'>Undecidable: rests on infeasible run(s) {esc(', '.join(stopped))}"
            ", stopped early (see the simulations table).</p>" if stopped else "")
    return (f"<section class='claim' id='claim-{esc(claim['id'])}'>"
            f"<h3>{esc(claim['statement'])} {verdict(claim['holds'], claim['decidable'])}</h3>"
            f"{warn}"
            f"<p>Paper: {esc(claim['paper_ref'])}. Criterion: {esc(claim['criterion'])}.</p>"
            f"<div class='table-wrap'><table><thead><tr><th>Item</th>"
            f"<th>T1 <span class='unit'>[{esc(claim['unit'])}]</span></th>"
            f"<th>IT2 <span class='unit'>[{esc(claim['unit'])}]</span></th><th>IT2 lower?</th>"
            f"</tr></thead><tbody>{items}</tbody></table></div>{alt}"
            f"<details{'' if claim['holds'] else ' open'}><summary>{why}</summary>"
            f"<ul>{ev}</ul></details></section>")


# --------------------------------------------------------------------------- notes
def _dl(mapping: dict[str, Any]) -> str:
    return "<dl>" + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>"
                            for k, v in mapping.items()) + "</dl>"


def assumptions_html(results: dict[str, Any]) -> str:
    """Render every value the paper leaves out and our choice (from results.json)."""
    a = results["assumptions"]
    sections = [
        ("Geometry and inertias (model.parameters.RobotParameters; " + a["robot_units"] + ")",
         a["robot"]),
        ("Trajectory, timing and start pose (" + a["config_file"] + ")", a["trajectory"]),
        ("Control loop and integrator", {**a["loop"], "integrator": a["integrator"]}),
        ("Disturbance", a["disturbance"]),
        *((f"Fuzzy controller {LABELS[c]} (membership functions of e, de, u; rule table; "
           "K output points; type reduction)", v) for c, v in a["controllers"].items()),
        ("Sign convention", {"error sign": a["error_sign"]}),
        ("Tuning: cost function, budget, seed (configured)", a["tuning"]),
        ("Tuning: as run", a["tuning_used"]),
    ]
    return "".join(f"<h3>{esc(title)}</h3>{_dl(values)}" for title, values in sections)


def inconsistencies_html(results: dict[str, Any]) -> str:
    """Render the paper's inconsistencies, with the recomputed improvement percentages."""
    parts = []
    for item in results["paper_inconsistencies"]:
        extra = ""
        if item["id"] == "improvement_percentages" and item.get("data"):
            rows = "".join(f"<tr><td>Table {d['table']}</td><td>{esc(d['row'])}</td>"
                           f"<td>{esc(exact(d['t1']))}</td><td>{esc(exact(d['it2']))}</td>"
                           f"<td>{esc(exact(d['printed_pct']))}</td>"
                           f"<td>{esc(d['recomputed_pct'])}</td>"
                           "</tr>" for d in item["data"])
            extra = ("<div class='table-wrap'><table><thead><tr><th>Table</th><th>Row</th>"
                     "<th>T1</th><th>IT2</th><th>Printed <span class='unit'>[%]</span></th>"
                     "<th>Recomputed <span class='unit'>[%]</span></th></tr></thead>"
                     f"<tbody>{rows}</tbody></table></div>")
        parts.append(f"<li id='inconsistency-{esc(item['id'])}'><b>{esc(item['title'])}.</b> "
                     f"{esc(item['detail'])}{extra}</li>")
    return f"<ol>{''.join(parts)}</ol>"


def provenance_html(results: dict[str, Any]) -> str:
    """Render git commit, versions, machine, seeds and stage wall times."""
    p = results["provenance"]
    times = {k: (f"{v:.2f} s" if isinstance(v, int | float) else "—")
             for k, v in p["stage_wall_time_s"].items()}
    return (_dl({"git commit": p["git_commit"] + (" (uncommitted changes)" if p.get("git_dirty")
                                                   else ""),
                 "seeds": p["seeds"]})
            + "<h3>Package versions</h3>" + _dl(p["versions"])
            + "<h3>Machine</h3>" + _dl(p["machine"])
            + "<h3>Wall time of each stage</h3>" + _dl(times))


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
            lines.append(f"<li>Table {n} ({esc(tab['case'])}), {esc(r['quantity'])}: paper T1 "
                         f"{esc(exact(r['paper_t1']))} / IT2 {esc(exact(r['paper_it2']))}; ours "
                         f"T1 {esc(r['ours_t1'])} / IT2 {esc(r['ours_it2'])} {esc(unit)} "
                         "(improvement: paper "
                         f"{esc(exact(r['paper_improvement_printed_pct']))} %, "
                         f"ours {esc(r['ours_improvement_pct'])} %).</li>")
    held = [c["statement"] for c in results["claims"] if c["holds"] and c["decidable"]]
    failed = [c["statement"] for c in results["claims"] if not c["holds"] and c["decidable"]]
    open_ = [c["statement"] for c in results["claims"] if not c["decidable"]]
    out = ("<p><b>Claims that hold on our model (our SSO gains):</b> "
           + (esc(" ".join(held)) or "none")
           + "</p><p><b>Claims that do not:</b> " + (esc(" ".join(failed)) or "none") + "</p>"
           + ("<p><b>Undecidable (infeasible runs):</b> " + esc(" ".join(open_)) + "</p>"
              if open_ else ""))
    if all(c.get("with_paper_gains") for c in results["claims"]):
        held_p = [c["statement"] for c in results["claims"]
                  if c["with_paper_gains"]["holds"] and c["with_paper_gains"]["decidable"]]
        out += ("<p><b>With the paper's own gains on our model, these hold:</b> "
                + (esc(" ".join(held_p)) or "none") + "</p>")
    return out + f"<ul>{''.join(lines)}</ul>"


def banner_html(results: dict[str, Any]) -> str:
    """Render warnings that change how to read the report (reduced budget, failed runs)."""
    warn = []
    if results["tables"]["table2"].get("reduced_budget"):
        warn.append("This report was built with a reduced SSO budget (QUICK): the tuned gains "
                    "and everything downstream are not the paper's 30 x 30 tuning.")
    warn += [f"Simulation infeasible: {r}" for r in results["evidence"].get("infeasible_runs", [])]
    return "".join(f"<p class='warning'>{esc(w)}</p>" for w in warn)


# --------------------------------------------------------------------------- execution
def execute_notebook(build: Path, notebook: Path = NOTEBOOK) -> Any:
    """Execute the report notebook with ``build`` as cwd and ``$IT2RRR_BUILD``."""
    import nbformat
    from nbconvert.preprocessors import ExecutePreprocessor

    nb = nbformat.read(notebook, as_version=4)
    previous = os.environ.get(BUILD_ENV)
    os.environ[BUILD_ENV] = str(Path(build).resolve())
    try:
        ExecutePreprocessor(timeout=EXECUTE_TIMEOUT_S, kernel_name="python3").preprocess(
            nb, {"metadata": {"path": str(Path(build).resolve())}})
    finally:
        if previous is None:
            os.environ.pop(BUILD_ENV, None)
        else:
            os.environ[BUILD_ENV] = previous
    return nb


def export_html(nb: Any, extra: dict[str, Any]) -> str:
    """Export an executed notebook through the project template (no code, no prompts)."""
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(extra_template_basedirs=[str(TEMPLATE.parents[1])],
                            template_name=TEMPLATE.parent.name, template_file=TEMPLATE.name,
                            exclude_input=True, exclude_input_prompt=True,
                            exclude_output_prompt=True)
    body, _ = exporter.from_notebook_node(nb, resources={"it2rrr": extra})
    return body


def render_report(build: str | Path) -> Path:
    """Execute the notebook on ``build`` and write ``build/index.html`` atomically.

    Parameters
    ----------
    build
        Build folder with ``results.json`` and ``figures/``.

    Returns
    -------
    Path
        The HTML file.
    """
    build = Path(build)
    for needed in (build / "results.json", build / "figures" / "manifest.json"):
        if not needed.exists():
            raise FileNotFoundError(f"{needed} is missing: run `it2rrr tables` / "
                                    "`it2rrr figures` first (see reports/report.mk)")
    start = time.perf_counter()
    nb = execute_notebook(build)
    body = export_html(nb, {"render_wall_time_s": time.perf_counter() - start,
                            "rendered_at": time.strftime("%Y-%m-%d %H:%M:%S %Z")})
    out = build / "index.html"
    atomic_write_bytes(out, body.encode("utf-8"))
    return out


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``it2rrr render``."""
    parser = subparsers.add_parser(
        "render", help="execute the report notebook and write DIR/index.html",
        description="Execute reports/report.ipynb on DIR/results.json and DIR/figures and export "
                    "one self-contained HTML file, DIR/index.html (opens offline).",
    )
    parser.add_argument("--build", type=Path, default=Path("reports/build"), metavar="DIR",
                        help="build folder (default: reports/build)")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the render stage; print a one-line summary."""
    start = time.perf_counter()
    out = render_report(args.build)
    print(f"render: {out} ({out.stat().st_size / 1e6:.1f} MB, "
          f"{time.perf_counter() - start:.1f} s)")
    return 0
