"""``it2rrr figures``: our versions of the paper's figures, as PNG files.

Reads the tune and simulate outputs of a build folder and writes ``DIR/figures/*.png``
(drawn by :mod:`reports.page.plots`) plus ``DIR/figures/manifest.json`` (each figure's file,
paper counterpart and caption).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from reports.control.registry import controller
from reports.files.io import DPI, save_png, write_json_atomic
from reports.page import plots
from reports.paper.data import load_paper_data
from reports.records.build_inputs import CASES, BuildInputs, load_build
from reports.stages import add_build_argument

PAPER_FIGURES: dict[str, dict[str, str]] = {
    "I": {"xy": "12", "xt": "13", "cart_err": "14", "joint_err": "15", "torque": "16"},
    "II": {"xy": "17", "xt": "18", "cart_err": "19", "joint_err": "20", "torque": "21"},
}


@dataclass
class FigureSpec:
    """One figure of the report.

    Attributes
    ----------
    id
        Stable identifier, also the PNG file stem.
    draw
        Builds the figure from the build inputs.
    caption
        Our caption (what is plotted, in which units).
    paper_figure
        Number of the paper's counterpart figure, or None when the paper has none.
    case
        Scenario ("I", "II") or None.
    """

    id: str
    draw: Callable[[BuildInputs], Figure]
    caption: str
    paper_figure: str | None = None
    case: str | None = None


# --------------------------------------------------------------------------- registry
def figure_specs(inputs: BuildInputs) -> list[FigureSpec]:
    """Return every figure of the report, in report order, for the build ``inputs``."""
    scenarios = inputs.made().scenarios()[0]
    period_ms = inputs.made().loop["control_period"] * 1e3
    specs = [
        FigureSpec(
            "fig10_membership",
            plots.draw_membership,
            "Membership functions NB..PB of the T1 controller and of the IT2 "
            "controller (upper and lower functions, footprint of uncertainty shaded); "
            "normalised universe [-1, 1], the same sets on e, de and u.",
            "10",
        ),
        FigureSpec(
            "control_surfaces",
            plots.draw_surfaces,
            "Control surfaces u(e, de) of every controller on the "
            "normalised inputs, and the IT2 minus T1 difference (the paper shows none).",
            None,
        ),
        FigureSpec(
            "sso_convergence",
            plots.draw_convergence,
            "Convergence of every tuning: best tuning cost so far per iteration "
            "(the cost named on the axis, log scale); dots are every "
            "evaluated gain vector (controllers side by side at each iteration). The paper "
            "shows no "
            "convergence curve.",
            None,
        ),
    ]
    titles = {
        "xy": (
            "x-y path of both controllers against the desired square (black dashed), mm; "
            "dots mark the start."
        ),
        "xt": "x(t) and y(t) of both controllers and the desired ones (black dashed), mm vs s.",
        "cart_err": "Cartesian errors e_x, e_y = desired - actual, mm vs s.",
        "joint_err": "Active-joint errors e_theta_i = desired - actual, degrees vs s.",
        "torque": (
            "Active-joint torques from the controllers (without the disturbance), N m vs s."
        ),
    }
    draws = {
        "xy": plots.draw_xy,
        "xt": plots.draw_xt,
        "cart_err": plots.draw_cartesian_errors,
        "joint_err": plots.draw_joint_errors,
        "torque": plots.draw_torques,
    }
    for case in CASES:
        extra = _disturbance_text(scenarios[case])
        for key, draw in draws.items():
            specs.append(
                FigureSpec(
                    f"case{case}_{key}",
                    _bind_case(draw, case),
                    f"Case {case}. {titles[key]}{extra}",
                    PAPER_FIGURES[case][key],
                    case,
                )
            )
    zoom = plots.ZOOM_WINDOW_S
    specs.append(
        FigureSpec(
            "caseI_torque_zoom",
            _bind_case(plots.draw_torque_zoom, "I"),
            f"Case I. Active-joint torques over {zoom[0]}-{zoom[1]} s, held over "
            f"each {period_ms:g} ms control period, N m vs s: shows any chattering at the sampling "
            "rate that the full-length plot only shows as a band.",
            None,
            "I",
        )
    )
    specs.append(
        FigureSpec(
            "deviation",
            plots.draw_deviation,
            "Effect of the disturbance: Case II minus Case I response of each controller "
            "(x, y in mm; active joints in degrees) vs s; its variance is the paper's "
            "robustness measure.",
            None,
            "II",
        )
    )
    return specs


def _disturbance_text(scenario: Any) -> str:
    """Describe the disturbance of ``scenario`` (empty when there is none)."""
    if scenario.disturbance_amplitude == 0.0:
        return ""
    amplitude, omega = scenario.disturbance_amplitude, scenario.disturbance_frequency
    return f" Disturbance {amplitude:g} sin({omega:g} t) N m on each active joint."


def _bind_case(
    draw: Callable[[BuildInputs, str], Figure], case: str
) -> Callable[[BuildInputs], Figure]:
    def bound(inputs: BuildInputs) -> Figure:
        return draw(inputs, case)

    bound.__name__ = f"{draw.__name__}_case{case}"
    return bound


def build_figures(build: str | Path) -> dict[str, Any]:
    """Draw every figure into ``build/figures`` and write the manifest.

    Parameters
    ----------
    build
        Build folder holding the tune and simulate outputs.

    Returns
    -------
    dict
        The manifest (also written to ``build/figures/manifest.json``).
    """
    start = time.perf_counter()
    build = Path(build)
    inputs = load_build(build)
    out = build / "figures"
    paper = load_paper_data()["figures"]
    entries = []
    for spec in figure_specs(inputs):
        save_png(spec.draw(inputs), out / f"{spec.id}.png")
        entries.append(
            {
                "id": spec.id,
                "file": f"{spec.id}.png",
                "caption": spec.caption,
                "case": spec.case,
                "paper_figure": spec.paper_figure,
                "paper_caption": paper.get(spec.paper_figure) if spec.paper_figure else None,
            }
        )
    manifest = {
        "figures": entries,
        "colors": {c: controller(c).color for c in inputs.controllers},
        "labels": {c: controller(c).label for c in inputs.controllers},
        "units": {"cartesian": "mm", "joint": "deg", "torque": "N m", "time": "s"},
        "error_convention": "e = desired - actual",
        "dpi": DPI,
        "wall_time_s": time.perf_counter() - start,
    }
    write_json_atomic(out / "manifest.json", manifest)
    return manifest


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``it2rrr figures``."""
    parser = subparsers.add_parser(
        "figures",
        help="draw the report's figures (PNG) from the tune/simulate outputs",
        description="Draw our versions of the paper's Figs 10, 12-21, SSO convergence, control "
        "surfaces and the disturbance deviation into DIR/figures/.",
    )
    add_build_argument(parser)
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the figures stage; print a one-line summary."""
    manifest = build_figures(args.build)
    print(
        f"figures: {len(manifest['figures'])} PNG files in {Path(args.build) / 'figures'} "
        f"({manifest['wall_time_s']:.1f} s)"
    )
    return 0
