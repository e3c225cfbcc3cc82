"""``it2rrr robots``: every described robot's workspace, singularity margin and Pinocchio check.

For each robot of ``model/robots/*.toml`` (:func:`model.description.list_robots` order),
:func:`reports.analyses.robots.survey_robot` gives its facts (legs, actuators, DOF,
redundancy, IK branches, moving mass), the parallel singularity margin on a grid over the
whole robot and over its enlarged workspace box (NaN out of reach; a platform at the
trajectory's orientation), the margins along its default trajectory, the builder against
Pinocchio on ``--states`` seeded states and the closed-form IK against a numerical solve.

Writes ``DIR/figures/robots_NAME.png`` (the margin maps, the base anchors, the legs at the
trajectory's start, the platform, the box and the trajectory) and, last, ``--out`` (JSON,
atomically): a table of one row per robot, the figure manifest, each robot's numbers, the
wall time. Without Pinocchio (``pin``, the ``crosscheck`` extra) each robot's ``pinocchio``
says ``ran: false`` and why, and the rest is written as usual; a disagreement is a result,
written with ``agrees: false``, and the stage still exits 0.

Then, on every robot but the paper's, T1, IT2 and the PD tuned by CMA-ES at the paper's
budget with the realizable cost on the ideal plant (:mod:`reports.analyses.robots_tuning`):
the record's ``tuning`` (each tuning's gains, cost, metrics and realizability) and its
table ``robots_tuning``. ``--tuning-budget`` changes the budget (``--quick``: the scenario
file's ``quick_budget``, as ``make report QUICK=1``), ``--no-tuning`` skips them
(``tuning.ran: false``, as without CMA-ES, the ``optimizers`` extra).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon, Rectangle  # noqa: E402

from model.description import list_robots  # noqa: E402
from reports.analyses.robot_geometry import MarginGrid, platform_anchors  # noqa: E402
from reports.analyses.robot_records import robots_record  # noqa: E402
from reports.analyses.robots import DEFAULT_GRID_POINTS, RobotSurvey, survey_robot  # noqa: E402
from reports.analyses.robots_tuning import (  # noqa: E402
    TUNED_CONTROLLERS,
    TUNING_OPTIMIZER,
    tune_on_robot,
    tuning_table,
)
from reports.control.robots import PAPER_ROBOT  # noqa: E402
from reports.files.extras import MissingExtraError  # noqa: E402
from reports.files.io import check_writable, save_png, write_json_atomic  # noqa: E402
from reports.optimizers import OPTIMIZERS  # noqa: E402
from reports.records.typed import made_with  # noqa: E402
from reports.stages import positive_int  # noqa: E402
from reports.verify.pinocchio_described import DEFAULT_SEED, DEFAULT_STATES  # noqa: E402

#: The colour map of the margin; NaN (out of reach) is drawn white.
MARGIN_COLORMAP = "viridis"


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} must be a non-negative integer")
    return value


def _grid_points(text: str) -> int:
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"a grid needs at least 2 points per axis, got {value}")
    return value


def _draw_map(ax: Any, grid: MarginGrid, vmax: float) -> Any:
    cmap = plt.get_cmap(MARGIN_COLORMAP).with_extremes(bad="white")
    mesh = ax.pcolormesh(
        grid.x * 1e3,
        grid.y * 1e3,
        np.ma.masked_invalid(grid.margin),
        cmap=cmap,
        vmin=0.0,
        vmax=vmax,
        shading="nearest",
    )
    return mesh


def _draw_robot(ax: Any, survey: RobotSurvey) -> None:
    """The box, the trajectory, the legs at the start, the bases and the platform, in mm."""
    d = survey.description
    box = d.workspace
    ax.add_patch(
        Rectangle(
            (box.x[0] * 1e3, box.y[0] * 1e3),
            (box.x[1] - box.x[0]) * 1e3,
            (box.y[1] - box.y[0]) * 1e3,
            fill=False,
            linestyle="--",
            edgecolor="black",
            linewidth=1.0,
            label="workspace box",
        )
    )
    ax.plot(*(survey.path[:, :2].T * 1e3), color="#d62728", linewidth=1.4, label="trajectory")
    for i, joints in enumerate(survey.legs):
        ax.plot(
            *(joints.T * 1e3),
            color="black",
            linewidth=2.0,
            marker="o",
            markersize=3.5,
            markerfacecolor="white",
            label="legs at the start" if i == 0 else None,
        )
    bases = np.array([leg.base for leg in d.legs]) * 1e3
    ax.plot(*bases.T, linestyle="none", marker="^", markersize=9, color="#1f77b4",
            markeredgecolor="black", label="base anchors")  # fmt: skip
    if d.end_effector == "platform":
        corners = platform_anchors(d, survey.start_pose) * 1e3
        ax.add_patch(Polygon(corners, closed=True, facecolor="#ff7f0e", alpha=0.45,
                             edgecolor="black", label="platform", zorder=1.5))  # fmt: skip
    ax.plot(*(survey.start_pose[:2] * 1e3), marker="*", markersize=10, color="#d62728",
            markeredgecolor="black", linestyle="none", label="start")  # fmt: skip


def draw_robot(survey: RobotSurvey) -> plt.Figure:
    """The robot's figure: the margin over the whole robot and over its box, in mm.

    Parameters
    ----------
    survey : RobotSurvey
        One robot, :func:`reports.analyses.robots.survey_robot`.
    """
    d = survey.description
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), layout="constrained")
    finite = [g.margin[np.isfinite(g.margin)] for g in (survey.overview, survey.zoom)]
    vmax = max((float(np.max(f)) for f in finite if f.size), default=1.0)
    for ax, grid, title in (
        (axes[0], survey.overview, "the whole robot"),
        (axes[1], survey.zoom, "the workspace box enlarged"),
    ):
        mesh = _draw_map(ax, grid, vmax)
        _draw_robot(ax, survey)
        ax.set_xlim(grid.x[0] * 1e3, grid.x[-1] * 1e3)
        ax.set_ylim(grid.y[0] * 1e3, grid.y[-1] * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(title, fontsize=10)
    axes[0].legend(fontsize=7, loc="upper left", framealpha=0.85)
    fig.colorbar(mesh, ax=axes, label="parallel singularity margin (0: singular)", shrink=0.9)
    orientation = (
        f", platform at phi = {d.trajectory.phi:g} rad" if survey.zoom.phi is not None else ""
    )
    facts = survey.facts
    fig.suptitle(
        f"{d.name}: {facts['topologies']}, {facts['actuated_joints']} actuated, "
        f"{facts['dof']} DOF{orientation}"
    )
    return fig


def build_robots(
    out: Path,
    *,
    names: list[str] | None = None,
    points: int = DEFAULT_GRID_POINTS,
    n_states: int = DEFAULT_STATES,
    seed: int = DEFAULT_SEED,
    tuning: bool = True,
    tuning_budget: int | None = None,
) -> dict[str, Any]:
    """Survey the robots, draw them into ``out.parent / "figures"``, tune, write ``out``.

    Parameters
    ----------
    out : Path
        The JSON record.
    names : list of str, optional
        The robots (default: every one of :func:`model.description.list_robots`).
    points : int
        Grid points per axis, >= 2.
    n_states, seed : int
        The Pinocchio check's seeded states and their seed.
    tuning : bool
        Tune T1, IT2 and the PD on each robot but the paper's (:func:`tune_robots`).
    tuning_budget : int, optional
        Evaluations of each tuning (default: the scenario file's ``[tuning] budget``).

    Returns
    -------
    dict
        The record as written.
    """
    start = time.perf_counter()
    out = check_writable(out)
    surveys = [
        survey_robot(name, points=points, n_states=n_states, seed=seed)
        for name in (names if names is not None else list_robots())
    ]
    record = robots_record(surveys, points=points)
    for survey, entry in zip(surveys, record["figures"], strict=True):
        save_png(draw_robot(survey), out.parent / "figures" / entry["file"])
    others = [s.description.name for s in surveys if s.description.name != PAPER_ROBOT]
    record["tuning"] = tune_robots(others, run=tuning, budget=tuning_budget)
    record["tables"]["robots_tuning"] = tuning_table(record["tuning"]["rows"])
    record["wall_time_s"] = time.perf_counter() - start
    write_json_atomic(out, record)
    return record


def tune_robots(names: list[str], *, run: bool = True, budget: int | None = None) -> dict[str, Any]:
    """Tune :data:`TUNED_CONTROLLERS` on each robot of ``names``; the record's ``tuning``.

    Parameters
    ----------
    names : list of str
        Described robots other than the paper's.
    run : bool
        False: skip (``ran: false``).
    budget : int, optional
        Evaluations of each tuning (default: the scenario file's).

    Returns
    -------
    dict
        ``ran``, ``reason`` (when not run), ``optimizer``, ``controllers``, ``rows``
        (:func:`reports.analyses.robots_tuning.tune_on_robot` of each robot and controller)
        and ``wall_time_s``.
    """
    start = time.perf_counter()
    entry: dict[str, Any] = {"ran": False, "optimizer": TUNING_OPTIMIZER,
                             "controllers": list(TUNED_CONTROLLERS), "rows": []}  # fmt: skip
    try:
        OPTIMIZERS[TUNING_OPTIMIZER].require()
        missing = None
    except MissingExtraError as error:
        missing = str(error)
    if not run:
        entry["reason"] = "--no-tuning"
    elif missing:
        entry["reason"] = missing
    else:
        made = made_with(None)
        entry["rows"] = [tune_on_robot(name, kind, made, budget=budget)
                         for name in names for kind in TUNED_CONTROLLERS]  # fmt: skip
        entry["ran"] = True
    entry["wall_time_s"] = time.perf_counter() - start
    return entry


def robots_summary(record: dict[str, Any]) -> str:
    """One line: the robots, the worst errors of both checks, the wall time.

    Parameters
    ----------
    record : dict
        As :func:`build_robots` returns it.
    """
    names = ", ".join(r["name"] for r in record["robots"])
    parts = []
    for check, label, key in (
        ("pinocchio", "worst relative acceleration error vs Pinocchio", "worst_relative_error"),
        ("ik", "worst IK error", "worst_error"),
    ):
        if record[f"{check}_ran"]:
            worst = max((r[check][key] for r in record["robots"]), key=_nan_first)
            parts.append(f"{label} {_number(worst)}")
        else:
            parts.append(f"{label}: NOT run (ran: false)")
    verdict = {True: "agree", False: "DISAGREE", None: "none ran"}[record["agrees"]]
    tuning = record.get("tuning", {"ran": False, "reason": "not asked"})
    if tuning["ran"]:
        rows = tuning["rows"]
        realizable = sum(r["realizable"] for r in rows)
        tuned = (f"{len(rows)} tunings ({realizable} realizable) in "
                 f"{tuning['wall_time_s']:.1f} s")  # fmt: skip
    else:
        tuned = f"no tuning ({tuning['reason']})"
    return (f"robots: {names}: {'; '.join(parts)}; checks {verdict}; {tuned}; "
            f"{record['wall_time_s']:.1f} s")  # fmt: skip


def _nan_first(value: float | None) -> float:
    """Sort key under which a NaN (or None) error is the largest: never hidden by a maximum."""
    return math.inf if value is None or math.isnan(value) else value


def _number(value: float | None) -> str:
    return "NaN" if value is None else f"{value:.3g}"


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``robots``.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The ``it2rrr`` command line's subcommands (from ``add_subparsers``).
    """
    parser = subparsers.add_parser(
        "robots",
        help="every described robot: workspace, singularity margin, Pinocchio check",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", type=Path, default=Path("reports/build/robots.json"),
                        help="the JSON record to write; figures go to its folder's figures/ "
                        "(default: %(default)s)")  # fmt: skip
    parser.add_argument("--states", type=positive_int, default=DEFAULT_STATES,
                        help="seeded states per robot of the Pinocchio check "
                        "(default: %(default)s)")  # fmt: skip
    parser.add_argument("--seed", type=_seed, default=DEFAULT_SEED,
                        help="seed of the states and poses (default: %(default)s)")  # fmt: skip
    parser.add_argument("--grid", type=_grid_points, default=DEFAULT_GRID_POINTS,
                        help="grid points per axis of the margin maps "
                        "(default: %(default)s)")  # fmt: skip
    parser.add_argument("--robot", action="append", choices=list_robots(), dest="robots",
                        help="survey only this robot (repeatable; default: all)")  # fmt: skip
    parser.add_argument("--tuning-budget", type=positive_int,
                        help="evaluations of each tuning (default: the scenario file's "
                        "[tuning] budget)")  # fmt: skip
    parser.add_argument("--quick", action="store_true",
                        help="tune on the scenario file's quick_budget (smoke runs)")  # fmt: skip
    parser.add_argument("--no-tuning", action="store_true",
                        help="do not tune the controllers on the robots")  # fmt: skip
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Survey, draw, write the record; return the exit status (0, also when not run).

    Parameters
    ----------
    args : argparse.Namespace
        ``out``, ``states``, ``seed``, ``grid`` and ``robots`` from :func:`add_parser`.
    """
    budget = args.tuning_budget
    if args.quick and budget is None:
        budget = made_with(None).scenarios()[1].quick_budget
    record = build_robots(
        args.out, names=args.robots, points=args.grid, n_states=args.states, seed=args.seed,
        tuning=not args.no_tuning, tuning_budget=budget,
    )  # fmt: skip
    print(robots_summary(record))
    if not record["pinocchio_ran"]:
        print("robots: Pinocchio needs the 'crosscheck' extra: pip install 'it2rrr[crosscheck]'")
    if not record["ik_ran"]:
        print("robots: the IK check needs SciPy: pip install 'it2rrr[optimizers]'")
    if not record["tuning"]["ran"] and record["tuning"]["reason"] != "--no-tuning":
        print("robots: the tunings need CMA-ES: pip install 'it2rrr[optimizers]'")
    print(f"robots: written to {args.out}")
    return 0
