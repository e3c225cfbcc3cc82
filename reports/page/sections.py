"""HTML of the report's sections beyond the paper that read their own stage records.

Each function takes the build folder and returns one HTML fragment: the record's findings,
tables and figures, or a sentence saying that the record is missing and which command makes
it (never an empty or invented section). The notebook calls them; :mod:`reports.page.html` does
the formatting.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from reports.page import html as H  # noqa: N812 (the notebook's short alias)
from reports.page.study import study_figure_html, study_headline_html, study_html

__all__ = [
    "realistic_html",
    "crosscheck_html",
    "robots_html",
    "realtime_html",
    "interchange_html",
    "study_html",
    "study_headline_html",
]


def _record(build: Path, relative: str) -> dict[str, Any] | None:
    path = Path(build) / relative
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def _missing(relative: str, command: str) -> str:
    return (
        f"<p><em>Not part of this build (no {H.esc(relative)}): run "
        f"<code>{H.esc(command)}</code>.</em></p>"
    )


def _list(sentences: Any) -> str:
    items = sentences.values() if isinstance(sentences, dict) else sentences
    return "<ul>" + "".join(f"<li>{H.esc(s)}</li>" for s in items) + "</ul>"


def realistic_html(build: Path) -> str:
    """The section 'Under realistic conditions' (``DIR/realistic.json``, and the study).

    Parameters
    ----------
    build : Path
        The build folder.
    """
    record = _record(build, "realistic.json")
    if record is None:
        return _missing("realistic.json", "it2rrr realistic --build DIR --conditions ...")
    names = ", ".join(c["name"] for c in record["conditions"])
    study = record.get("study") or {}
    covered = ", ".join(study.get("conditions") or []) or "none"
    tables = record["tables"]
    return (
        f"<p>Conditions in this build: {H.esc(names)}. Tuned on the ideal plant: SSO's seed "
        f"{record['seed']}, one tuning per controller. Tuned on each condition itself: the "
        f"study <code>{H.esc(str(study.get('name')))}</code> (conditions: "
        f"{H.esc(covered)}).</p>"
        + _list(record["findings"])
        + (H.html_table(tables["realistic_study"]) if "realistic_study" in tables else "")
        + study_figure_html("study_fronts.png")
        + H.html_table(tables["realistic"])
        + H.figures_html(build, record, [f["id"] for f in record["figures"]])
    )


def crosscheck_html(build: Path) -> str:
    """The section 'The model against Pinocchio' (``DIR/crosscheck.json``).

    Parameters
    ----------
    build : Path
        The build folder.
    """
    from reports.verify.crosscheck import crosscheck_summary, crosscheck_table

    record = _record(build, "crosscheck.json")
    if record is None:
        return _missing("crosscheck.json", "it2rrr crosscheck --out DIR/crosscheck.json")
    text = f"<p>{H.esc(crosscheck_summary(record))}</p>"
    return text + (H.html_table(crosscheck_table(record)) if record.get("ran") else "")


def realtime_html(build: Path) -> str:
    """The section 'Real-time budget' (``DIR/export/realtime.json`` and the C loop's check).

    Parameters
    ----------
    build : Path
        The build folder.
    """
    from reports.page.realtime import periodic_table, realtime_summary, realtime_table

    record = _record(build, "export/realtime.json")
    if record is None:
        return _missing("export/realtime.json", "make export")
    check = _record(build, "export/closed_loop_check.json") or {}
    parts = [f"<p>{H.esc(realtime_summary(record))}</p>"]
    if check.get("compiled"):
        worst_p = max(r["max_position_error_m"] for c in check["runs"].values() for r in c.values())
        worst_t = max(r["max_torque_error_Nm"] for c in check["runs"].values() for r in c.values())
        verdict = "within" if check.get("within_tolerance") else "OUTSIDE"
        parts.append(
            f"<p>The C closed loop (<code>closed_loop.c</code>, built from the exported files "
            f"only) against the Python rollout, every controller and case: largest position "
            f"difference {worst_p:.3g} m, largest torque difference {worst_t:.3g} N m, "
            f"{verdict} the tolerance of 1e-9 m and 1e-6 N m.</p>"
        )
    elif check:
        parts.append(f"<p>The C closed loop was not checked: {H.esc(check.get('reason'))}.</p>")
    if record.get("measured"):
        parts.append(H.html_table(realtime_table(record)))
        if record.get("periodic"):
            parts.append(H.html_table(periodic_table(record)))
    return "".join(parts)


def interchange_html(build: Path) -> str:
    """The files other fuzzy-logic tools read (``.fis``, FML) that ``make export`` wrote.

    Parameters
    ----------
    build : Path
        The build folder.
    """
    manifest = _record(build, "export/manifest.json")
    if manifest is None or "interchange" not in manifest:
        return _missing("export/manifest.json", "make export")
    rows = "".join(
        f"<li>{H.esc(kind)}: {H.esc(', '.join(files))}</li>"
        for kind, files in manifest["interchange"].items()
    )
    return (
        "<p>The tuned fuzzy controllers, one file per joint, as MATLAB <code>.fis</code> and "
        "IEEE 1855 FML (<code>it2rrr export-fis</code>; the mapping and what each format "
        f"cannot say are in <code>fuzzy.fis</code> and <code>fuzzy.fml</code>):</p><ul>{rows}</ul>"
    )


def robots_html(build: Path) -> str:
    """The section 'Other robots' (``DIR/robots.json`` and its figures).

    Parameters
    ----------
    build : Path
        The build folder.
    """
    record = _record(build, "robots.json")
    if record is None:
        return _missing("robots.json", "it2rrr robots --out DIR/robots.json")
    names = ", ".join(r["name"] for r in record["robots"])
    if record["pinocchio_ran"]:
        states = record["robots"][0]["pinocchio"]["n_states"] if record["robots"] else 0
        errors = [r["pinocchio"]["worst_relative_error"] for r in record["robots"]]
        # None is a NaN written to JSON: a failed comparison, never hidden behind a maximum.
        worst = None if None in errors or not errors else max(errors)
        pinocchio = (
            f"Against Pinocchio ({states} seeded states per robot) the worst relative "
            f"acceleration error is {H.esc(worst) if worst is not None else 'NaN (failed)'}"
        )
    else:
        pinocchio = "The check against Pinocchio was not run (ran: false: pin is not installed)"
    ik = (
        "the closed-form inverse kinematics of every branch is compared with a numerical solve"
        if record["ik_ran"]
        else "the inverse kinematics was not checked (ran: false: scipy is not installed)"
    )
    verdict = {True: "every check that ran agrees", False: "a check DISAGREES (see the table)",
               None: "no check ran"}[record["agrees"]]  # fmt: skip
    return (
        f"<p>The robots described in <code>model/robots/*.toml</code>: {H.esc(names)}. "
        f"{pinocchio}; {ik}; {verdict}. Built in {H.esc(record['wall_time_s'])} s.</p>"
        + H.html_table(record["tables"]["robots"])
        + H.figures_html(build, record, [f["id"] for f in record["figures"]])
        + _robots_tuning_html(record)
    )


def _robots_tuning_html(record: dict) -> str:
    """The tuning of T1, IT2 and the PD on the other robots: its table, or why it did not run."""
    tuning = record.get("tuning")
    if tuning is None or "robots_tuning" not in record["tables"]:
        return "<p><em>This robots.json predates the tunings on the other robots.</em></p>"
    if not tuning["ran"]:
        return (f"<p><em>T1, IT2 and the PD were not tuned on these robots (ran: false: "
                f"{H.esc(tuning['reason'])}).</em></p>")  # fmt: skip
    rows = tuning["rows"]
    realizable = sum(r["realizable"] for r in rows)
    return (
        f"<p>T1, IT2 and the PD tuned on each robot but the paper's by "
        f"{H.esc(tuning['optimizer'])} at {rows[0]['budget'] if rows else 0:,} evaluations "
        f"with the realizable cost, each controller one joint controller per actuated joint: "
        f"{realizable} of {len(rows)} tuned controllers are realizable; "
        f"{H.esc(tuning['wall_time_s'])} s of tuning.</p>"
        + H.html_table(record["tables"]["robots_tuning"])
    )
