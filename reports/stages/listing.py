"""``it2rrr list``: what the registries hold, and the variables ``report.mk`` builds from them.

``it2rrr list controllers [--in-report | --paper-gains | --fuzzy | --baseline]``,
``it2rrr list optimizers``, ``it2rrr list conditions [--in-report]`` and ``it2rrr list
costs`` print one name per line, in registry order. ``it2rrr list make`` prints the make
variables of ``reports/report.mk``: the report's controllers and conditions, and each stage's
prerequisites (the project files the stage imports, :mod:`reports.files.sources`, with the
scenario file and the paper's data), so that no list is kept twice.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from reports.files.sources import ROOT, imported_names, module_sources, project_modules

KINDS = ("controllers", "optimizers", "conditions", "costs", "make")
#: Data every stage may read, a prerequisite of every stage's rule.
STAGE_DATA = ("reports/config/scenarios.toml", "reports/paper/paper_data.json")
NOTEBOOK = ROOT / "reports" / "page" / "report.ipynb"


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``list``.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The ``it2rrr`` command line's subcommands (from ``add_subparsers``).
    """
    parser = subparsers.add_parser(
        "list",
        help="print the names a registry holds, or report.mk's variables",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("kind", choices=KINDS, help="what to list")
    role = parser.add_mutually_exclusive_group()
    role.add_argument("--in-report", action="store_true",
                      help="only those make report tunes and shows")  # fmt: skip
    role.add_argument("--paper-gains", action="store_true",
                      help="controllers: only those whose gains the paper published")  # fmt: skip
    role.add_argument("--fuzzy", action="store_true", help="controllers: only the fuzzy ones")
    role.add_argument(
        "--baseline", action="store_true", help="controllers: only those compared against"
    )
    parser.set_defaults(func=run)
    return parser


def controller_names(args: argparse.Namespace) -> list[str]:
    """Return the registered controllers in the role ``args`` asks for.

    Parameters
    ----------
    args : argparse.Namespace
        ``in_report``, ``paper_gains``, ``fuzzy`` and ``baseline`` flags.
    """
    from reports.control.registry import CONTROLLERS, paper_controllers, report_controllers

    if args.in_report:
        return list(report_controllers())
    if args.paper_gains:
        return list(paper_controllers())
    if args.fuzzy:
        return [n for n, spec in CONTROLLERS.items() if spec.is_fuzzy]
    if args.baseline:
        return [n for n, spec in CONTROLLERS.items() if spec.baseline]
    return list(CONTROLLERS)


def _notebook_modules(path: Path = NOTEBOOK) -> list[str]:
    """The project modules the report notebook's code cells import."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    code = ("".join(c["source"]) for c in cells if c.get("cell_type") == "code")
    return list(project_modules(n for source in code for n in imported_names(source)))


def stage_prerequisites(stage: str) -> list[str]:
    """Return the files ``report.mk``'s rule of ``stage`` depends on, relative to the checkout.

    Parameters
    ----------
    stage : str
        A module of :mod:`reports.stages` (``"tune"``).
    """
    modules = [f"reports.stages.{stage}"]
    if stage == "render":  # the notebook it executes imports more
        modules += _notebook_modules()
    paths = [str(p.relative_to(ROOT)) for p in module_sources(modules)]
    if stage == "render":
        paths += [str(NOTEBOOK.relative_to(ROOT))]
        paths += sorted(str(p.relative_to(ROOT)) for p in (NOTEBOOK.parent / "templates").iterdir())
    return paths + list(STAGE_DATA)


def make_variables() -> str:
    """Return the make variables of ``report.mk`` (see the module docstring)."""
    from reports.config.conditions import report_conditions
    from reports.control.registry import paper_controllers, report_controllers
    from reports.stages import STAGES

    lines = [
        "# Written by it2rrr list make from the registries and the import graph; do not edit.",
        f"REPORT_CONTROLLERS := {' '.join(report_controllers())}",
        f"REPORT_PAPER_CONTROLLERS := {' '.join(paper_controllers())}",
        f"REPORT_ALL_CONDITIONS := {' '.join(report_conditions())}",
    ]
    lines += [f"STAGE_DEPS_{s} := {' '.join(stage_prerequisites(s))}" for s in STAGES]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    """Print what ``args.kind`` asks for; return 0.

    Parameters
    ----------
    args : argparse.Namespace
        ``kind`` and the role flags from :func:`add_parser`.
    """
    controller_only = args.paper_gains or args.fuzzy or args.baseline
    if controller_only and args.kind != "controllers":
        raise ValueError(
            f"--paper-gains, --fuzzy and --baseline select controllers, not {args.kind}"
        )
    if args.in_report and args.kind not in ("controllers", "conditions"):
        raise ValueError(f"--in-report selects controllers or conditions, not {args.kind}")
    if args.kind == "make":
        print(make_variables(), end="")
        return 0
    if args.kind == "controllers":
        names = controller_names(args)
    elif args.kind == "optimizers":
        from reports.optimizers import OPTIMIZERS

        names = list(OPTIMIZERS)
    elif args.kind == "conditions":
        from reports.config.conditions import load_conditions, report_conditions

        names = list(report_conditions()) if args.in_report else list(load_conditions())
    else:
        from reports.config.costs import COSTS

        names = list(COSTS)
    print("\n".join(names))
    return 0
