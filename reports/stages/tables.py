"""``it2rrr tables``: every number of the report, ours beside the paper's, in ``results.json``.

Reads the tune and simulate records of a build folder and the paper's published numbers
(``reports/paper/paper_data.json``), and writes ``DIR/results.json``: the paper's Tables 2-8 with
our values beside theirs (:mod:`reports.paper.tables`), torque, robustness, the tuned
baselines and the evidence (:mod:`reports.analyses.comparison_tables`), the paper's claims each
decided on our numbers (:mod:`reports.paper.claims`), the paper's inconsistencies and our
assumptions (:mod:`reports.paper.inconsistencies`), and provenance.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from reports.analyses import comparison_tables
from reports.control.registry import controller
from reports.files.io import read_json, write_json_atomic
from reports.files.provenance import provenance
from reports.paper import claims, inconsistencies
from reports.paper import tables as paper_tables
from reports.paper.data import load_paper_data
from reports.paper.tables import RMSE_TABLES, UNITS_INTERPRETATION
from reports.records.build_inputs import BuildInputs, load_build
from reports.stages import add_build_argument

#: Version of the layout of ``results.json``.
RESULTS_SCHEMA_VERSION = 2


def default_surfaces(inputs: BuildInputs) -> dict[str, Any]:
    """Return each controller's normalised map ``u(x, y)`` at its tuned sets."""
    return {c: controller(c).surface(inputs.tune[c].gains) for c in inputs.controllers}


def paper_gain_tables(paper: dict[str, Any], inputs: BuildInputs
                      ) -> dict[str, dict[str, Any]] | None:  # fmt: skip
    """Return Tables 5-8, torque and robustness recomputed with the paper's gains (or None)."""
    with_paper = inputs.with_paper_gains()
    if with_paper is None:
        return None
    return {**{f"table{n}": paper_tables.rmse_table(n, paper, with_paper) for n in RMSE_TABLES},
            "torque": comparison_tables.torque_table(with_paper),
            "robustness": comparison_tables.robustness_table(with_paper)}  # fmt: skip


def stage_wall_times(inputs: BuildInputs) -> dict[str, float | None]:
    """Return the wall time of each earlier stage, s, as recorded in its outputs."""
    times: dict[str, float | None] = {f"tune_{c}": inputs.tune[c].wall_time_s
                                      for c in inputs.controllers}  # fmt: skip
    times.update({f"simulate_{c}_case{k}": run.record.wall_time_s
                  for (c, k), run in inputs.sims.items()})  # fmt: skip
    manifest = inputs.build / "figures" / "manifest.json"
    times["figures"] = read_json(manifest).get("wall_time_s") if manifest.exists() else None
    return times


def build_results(build: str | Path, surfaces: dict[str, Any] | None = None) -> dict[str, Any]:
    """Compute every table, claim and note and write ``build/results.json``.

    Parameters
    ----------
    build : path-like
        Build folder holding the tune and simulate outputs.
    surfaces : dict, optional
        ``{controller: u(x, y)}`` normalised maps for the small-signal gains; default: the
        registered controllers' own (:func:`default_surfaces`).

    Returns
    -------
    dict
        The content of ``results.json``.
    """
    start = time.perf_counter()
    build = Path(build)
    inputs = load_build(build)
    paper = load_paper_data()
    surfaces = surfaces if surfaces is not None else default_surfaces(inputs)
    tables = {
        "table2": paper_tables.table2(paper, inputs),
        **{controller(c).paper_table: paper_tables.gains_table(paper, inputs, c)
           for c in inputs.controllers if controller(c).paper_table},
        **{f"table{n}": paper_tables.rmse_table(n, paper, inputs) for n in RMSE_TABLES},
        "torque": comparison_tables.torque_table(inputs),
        "robustness": comparison_tables.robustness_table(inputs),
        "small_signal": comparison_tables.small_signal_table(paper, inputs, surfaces),
        "tuning": comparison_tables.tuning_table(inputs),
        "feasibility": comparison_tables.feasibility_table(inputs),
        "gains_comparison": comparison_tables.gains_comparison_table(inputs),
        "baselines": comparison_tables.baseline_table(inputs),
    }  # fmt: skip
    evidence = claims.evidence_summary(inputs, tables)
    times = stage_wall_times(inputs)
    start_point = inputs.made().scenarios()[0]["I"].trajectory.start
    results = {
        "schema_version": RESULTS_SCHEMA_VERSION,
        "build_dir": str(build.resolve()),
        "controllers": {c: {"label": controller(c).label, "color": controller(c).color,
                            "description": controller(c).description,
                            "baseline": controller(c).baseline} for c in inputs.controllers},
        "units_interpretation": UNITS_INTERPRETATION,
        "improvement_formula": "(T1 - IT2) / T1 * 100",
        "tables": tables,
        "claims": claims.decide_all(tables, inputs, paper_gain_tables(paper, inputs)),
        "evidence": evidence,
        "paper_inconsistencies": inconsistencies.paper_inconsistencies(paper, start_point),
        "assumptions": inconsistencies.assumptions(inputs),
        "provenance": {**provenance(),
                       "seeds": {c: inputs.tune[c].seed for c in inputs.controllers},
                       "stage_wall_time_s": times},
    }  # fmt: skip
    times["tables"] = time.perf_counter() - start
    write_json_atomic(build / "results.json", results)
    return results


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``it2rrr tables``."""
    parser = subparsers.add_parser(
        "tables", help="compute every table and claim into DIR/results.json",
        description="Put our numbers beside the paper's Tables 2-8, decide its claims, and "
                    "write DIR/results.json (every number with its unit).",
    )  # fmt: skip
    add_build_argument(parser)
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the tables stage; print a one-line summary."""
    results = build_results(args.build)
    held = sum(c["holds"] and c["decidable"] for c in results["claims"])
    print(f"tables: {Path(args.build) / 'results.json'} "
          f"({len(results['tables'])} tables; {held}/{len(results['claims'])} of the paper's "
          f"claims hold on our model; "
          f"{results['provenance']['stage_wall_time_s']['tables']:.1f} s)")  # fmt: skip
    return 0
