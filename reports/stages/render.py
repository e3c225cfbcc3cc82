"""``it2rrr render``: execute the report notebook and export one self-contained HTML file.

The notebook ``reports/page/report.ipynb`` only reads ``DIR/results.json``,
``DIR/beyond.json`` and the figures of ``DIR/figures`` (it never tunes or simulates), through
the helpers of :mod:`reports.page.html` and :mod:`reports.page.narrative`. It is executed by
nbconvert with the build
folder as working directory (and in the environment variable ``IT2RRR_REPORT_DIR``), then
exported through the project's jinja2 template ``reports/page/templates/index.html.j2`` to
``DIR/index.html``: images embedded as base64, no external URL, no code cells.

Needs the ``report`` extra (nbconvert, nbformat, ipykernel: ``pip install 'it2rrr[report]'``);
without it the stage says so in one line, before any work, and exits with status 2.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Any

from reports.files.extras import require_extra
from reports.files.io import atomic_write_bytes
from reports.page.html import REPORT_DIR_ENV, STUDY_DIR_ENV
from reports.stages import add_build_argument

REPORTS = Path(__file__).resolve().parents[1]
NOTEBOOK = REPORTS / "page" / "report.ipynb"
TEMPLATE = REPORTS / "page" / "templates" / "index.html.j2"
EXECUTE_TIMEOUT_S = 600


def execute_notebook(build: Path, notebook: Path = NOTEBOOK, study: Path | None = None) -> Any:
    """Execute the report notebook with ``build`` as cwd and ``$IT2RRR_REPORT_DIR``.

    ``study``, when given, is the study folder the notebook reads (``$IT2RRR_STUDY_DIR``).
    """
    import nbformat
    from nbconvert.preprocessors import ExecutePreprocessor

    nb = nbformat.read(notebook, as_version=4)
    previous = os.environ.get(REPORT_DIR_ENV)
    previous_study = os.environ.pop(STUDY_DIR_ENV, None)
    os.environ[REPORT_DIR_ENV] = str(Path(build).resolve())
    if study is not None:
        os.environ[STUDY_DIR_ENV] = str(Path(study).resolve())
    try:
        ExecutePreprocessor(timeout=EXECUTE_TIMEOUT_S, kernel_name="python3").preprocess(
            nb, {"metadata": {"path": str(Path(build).resolve())}}
        )
    finally:
        if previous is None:
            os.environ.pop(REPORT_DIR_ENV, None)
        else:
            os.environ[REPORT_DIR_ENV] = previous
        os.environ.pop(STUDY_DIR_ENV, None)
        if previous_study is not None:
            os.environ[STUDY_DIR_ENV] = previous_study
    return nb


def export_html(nb: Any, extra: dict[str, Any]) -> str:
    """Export an executed notebook through the project template (no code, no prompts)."""
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        extra_template_basedirs=[str(TEMPLATE.parents[1])],
        template_name=TEMPLATE.parent.name,
        template_file=TEMPLATE.name,
        exclude_input=True,
        exclude_input_prompt=True,
        exclude_output_prompt=True,
    )
    body, _ = exporter.from_notebook_node(nb, resources={"it2rrr": extra})
    return body


def render_report(build: str | Path, study: str | Path | None = None) -> Path:
    """Execute the notebook on ``build`` and write ``build/index.html`` atomically.

    Parameters
    ----------
    build
        Build folder with ``results.json`` and ``figures/``.
    study
        The study folder whose ``summary.json`` the report shows (``it2rrr study --out``);
        None: the page says that no study was run.

    Returns
    -------
    Path
        The HTML file.

    Raises
    ------
    reports.files.extras.MissingExtraError
        Without the ``report`` extra (checked first).
    FileNotFoundError
        When ``results.json`` or the figures' manifest is missing from ``build``.
    """
    require_extra("report")
    build = Path(build)
    for needed in (build / "results.json", build / "figures" / "manifest.json"):
        if not needed.exists():
            raise FileNotFoundError(
                f"{needed} is missing: run `it2rrr tables` / "
                "`it2rrr figures` first (see reports/report.mk)"
            )
    start = time.perf_counter()
    nb = execute_notebook(build, study=None if study is None else Path(study))
    body = export_html(
        nb,
        {
            "render_wall_time_s": time.perf_counter() - start,
            "rendered_at": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        },
    )
    out = build / "index.html"
    atomic_write_bytes(out, body.encode("utf-8"))
    return out


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``it2rrr render``."""
    parser = subparsers.add_parser(
        "render",
        help="execute the report notebook and write DIR/index.html",
        description="Execute reports/page/report.ipynb on DIR/results.json and DIR/figures and "
        "export one self-contained HTML file, DIR/index.html (opens offline).",
    )
    add_build_argument(parser)
    parser.add_argument(
        "--study", type=Path, metavar="DIR", help="study folder with summary.json (it2rrr study)"
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the render stage; print a one-line summary."""
    start = time.perf_counter()
    out = render_report(args.build, args.study)
    print(f"render: {out} ({out.stat().st_size / 1e6:.1f} MB, {time.perf_counter() - start:.1f} s)")
    return 0
