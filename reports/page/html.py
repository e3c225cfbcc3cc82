"""HTML formatting of the report: numbers, tables, figures, badges (no interpretation).

These helpers are what the report notebook calls; they live here so that they are linted
and tested like the rest of the code.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

#: The environment variable that names the build folder the notebook reads.
REPORT_DIR_ENV = "IT2RRR_REPORT_DIR"
#: The environment variable that names the study folder the notebook reads (if any).
STUDY_DIR_ENV = "IT2RRR_STUDY_DIR"


def build_dir() -> Path:
    """Return the build folder the notebook reads (``$IT2RRR_REPORT_DIR``, else the cwd)."""
    return Path(os.environ.get(REPORT_DIR_ENV, ".")).resolve()


def study_dir() -> Path | None:
    """Return the study folder the notebook reads (``$IT2RRR_STUDY_DIR``), None without one."""
    value = os.environ.get(STUDY_DIR_ENV)
    return Path(value).resolve() if value else None


def load_results(build: Path) -> dict[str, Any]:
    """Return ``results.json`` of ``build``."""
    return json.loads((Path(build) / "results.json").read_text(encoding="utf-8"))


def load_manifest(build: Path) -> dict[str, Any]:
    """Return the figures manifest of ``build``."""
    return json.loads((Path(build) / "figures" / "manifest.json").read_text(encoding="utf-8"))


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
    {"paper", "paper_t1", "paper_it2", "paper_improvement_printed_pct", "printed_pct"}
)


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


def html_table(
    tab: dict[str, Any], *, columns: Sequence[str] | None = None, caption: str | None = None
) -> str:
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
    body = "".join(
        "<tr>" + "".join(f"<td>{_cell(row.get(c['key']), c['key'])}</td>" for c in cols) + "</tr>"
        for row in tab["rows"]
    )
    notes = "".join(f"<li>{esc(n)}</li>" for n in tab.get("notes", []))
    return (
        f"<div class='table-wrap' id='table-{esc(tab['id'])}'>"
        f"<table><caption>{esc(cap)}</caption><thead><tr>{head}</tr></thead>"
        f"<tbody>{body}</tbody></table>"
        + (f"<ul class='notes'>{notes}</ul>" if notes else "")
        + "</div>"
    )


def figure_html(build: Path, entry: dict[str, Any]) -> str:
    """Render one figure of the manifest as an embedded (base64) PNG with its caption."""
    data = base64.b64encode((Path(build) / "figures" / entry["file"]).read_bytes()).decode()
    paper = (
        f" Paper counterpart: Fig. {esc(entry['paper_figure'])} (“{esc(entry['paper_caption'])}”)."
        if entry.get("paper_figure")
        else " No counterpart in the paper."
    )
    return (
        f"<figure id='fig-{esc(entry['id'])}'>"
        f"<img alt='{esc(entry['id'])}' src=\"data:image/png;base64,{data}\"/>"
        f"<figcaption>{esc(entry['caption'])}{paper}</figcaption></figure>"
    )


def figures_html(build: Path, manifest: dict[str, Any], ids: Iterable[str]) -> str:
    """Render the figures ``ids`` (in that order) of the manifest."""
    by_id = {f["id"]: f for f in manifest["figures"]}
    return "".join(figure_html(build, by_id[i]) for i in ids if i in by_id)


def verdict(holds: bool, decidable: bool = True) -> str:
    """Return a coloured verdict badge."""
    if not decidable:
        return "<span class='verdict undecided'>undecided</span>"
    return (
        "<span class='verdict holds'>holds</span>"
        if holds
        else "<span class='verdict fails'>does not hold</span>"
    )


def yes_no(value: bool | None) -> str:
    """Return a yes / no / undecided badge."""
    if value is None:
        return "<span class='verdict undecided'>undecided</span>"
    return (
        "<span class='verdict holds'>yes</span>"
        if value
        else "<span class='verdict fails'>no</span>"
    )


def dl(mapping: dict[str, Any]) -> str:
    """Render a mapping as an HTML definition list."""
    return (
        "<dl>"
        + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in mapping.items())
        + "</dl>"
    )
