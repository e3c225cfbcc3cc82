"""``it2rrr beyond``: two questions the paper does not ask, answered on our model.

1. *Does the ranking survive a cost that forbids chattering?* The paper's position-only
   cost rewards gains that make the sampled loop chatter at the 2 kHz sampling rate. Both
   controllers are tuned again with the same SSO budget and seed on
   ``rmse_cartesian_ripple_limited`` (every joint's RMS torque change per control period at
   most ``ripple_limit`` of ``[cost.rmse_cartesian_ripple_limited]``, see
   :data:`reports.config.costs.COSTS`), and the four tuned
   controllers are compared on Cases I and II.
2. *Is IT2 more robust to model uncertainty?* The usual argument for type-2 sets. Each
   tuned controller (and the paper's own gains) runs Case II on robots carrying an
   end-effector payload the tuning never saw, and on robots whose links are 30 % heavier:
   model mismatches of the plant (:mod:`model.conditions`), the tuning model unchanged.

How much the ranking depends on the optimizer's seed is the study's question
(``it2rrr study``, :mod:`reports.study`).

Beside them, a model-based baseline: task-space computed torque
(:func:`model.simulation.computed_torque_law`) on the nominal model, critically damped at a
20 Hz bandwidth (k_p = (2 pi 20)^2 1/s^2, k_d = 2 (2 pi 20) 1/s), sampled like the others;
on the perturbed robots its model is wrong, as the fuzzy controllers' tuning is.

Reads ``DIR/tune_{t1,it2}.json`` and ``DIR/tune_{t1,it2}_ripple.json``; writes
``DIR/figures/beyond_*.png`` and, last, ``DIR/beyond.json`` (tables in the layout of
``results.json``, a figure manifest, and findings as sentences).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reports.analyses.beyond import (  # noqa: E402
    GainSet,
    color_of,
    costs_table,
    findings,
    gain_sets,
    label_of,
    perturbed_plants,
    rmse_mm,
    robustness_table,
    run_all,
)
from reports.config.costs import COSTS  # noqa: E402
from reports.control.registry import report_controllers  # noqa: E402
from reports.files.io import (
    save_png,  # noqa: E402
    write_json_atomic,  # noqa: E402
)
from reports.files.paths import tune_path  # noqa: E402
from reports.records.typed import TuneRecord  # noqa: E402
from reports.stages import add_build_argument  # noqa: E402

#: The cost of the ``*_ripple`` tunings (``report.mk`` passes it to ``it2rrr tune --cost``).
RIPPLE_COST = "rmse_cartesian_ripple_limited"


def draw_payload(sets: list[GainSet], runs: dict, robots: dict[str, Any]) -> plt.Figure:
    """Case II RMSE against payload for every gain set."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    styles = {"paper_cost": "-", "ripple_cost": "--", "paper_gains": ":"}
    payload_names = [n for n in robots if n.startswith("payload") or n == "nominal"]
    masses = [robots[n].mismatch.payload for n in payload_names]
    for s in sets:
        values = [rmse_mm(runs[(n, "II", s.kind, s.source)]) for n in payload_names]
        values = [np.nan if v is None else v for v in values]
        color = color_of(s.kind)
        ax.plot(masses, values, styles.get(s.source, "-."), marker="o", color=color, label=s.label)
    ax.set_xlabel("end-effector payload m_e [kg]")
    ax.set_ylabel("Case II Cartesian RMSE [mm]")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def draw_ripple_torques(series: dict) -> plt.Figure:
    """Joint-1 torque over 20 ms, tuned with each cost: what the ripple limit removes."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=False, layout="constrained")
    for ax, source, title in zip(
        axes, ("paper_cost", "ripple_cost"), ("paper's cost", "ripple-limited cost"), strict=True
    ):
        for kind in report_controllers():
            result = series[(kind, source)]
            window = (result.t >= 1.0) & (result.t < 1.02)
            ax.step(result.t[window], result.tau[window, 0], where="post", color=color_of(kind),
                    label=label_of(kind))  # fmt: skip
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
        ax.set_title(f"tuned with the {title}")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("joint 1 torque tau_1 [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def build_beyond(build: str | Path) -> Path:
    """Run the study and write ``build/beyond.json`` (and its figures); return that path.

    Parameters
    ----------
    build : path-like
        The build folder.
    """
    start = time.perf_counter()
    build = Path(build)
    sets = gain_sets(build)
    made = TuneRecord.read(tune_path(build, report_controllers()[0])).made
    scenarios, tuning = made.scenarios()
    ripple_limit = tuning.cost_parameters(RIPPLE_COST)["ripple_limit"]
    period_ms = made.loop["control_period"] * 1e3
    robots = perturbed_plants()
    simulated = run_all(sets, scenarios, robots)
    runs = simulated["runs"]
    figures = [
        {
            "id": "beyond_payload",
            "file": "beyond_payload.png",
            "caption": "Case II Cartesian RMSE of every tuned controller against an end-effector "
            "payload it was not tuned for (log scale). Solid: SSO with the paper's cost; dashed: "
            "SSO with the ripple-limited cost; dotted: the paper's published gains; grey "
            "dash-dot: computed torque on the nominal model.",
        },
        {
            "id": "beyond_ripple_torque",
            "file": "beyond_ripple_torque.png",
            "caption": f"Joint-1 torque over 20 ms of Case I (held over each {period_ms:g} ms "
            "period): "
            "tuned with the paper's position-only cost (left) and with the ripple-limited "
            "cost (right).",
        },
    ]
    save_png(draw_payload(sets, runs, robots), build / "figures" / "beyond_payload.png")
    save_png(
        draw_ripple_torques(simulated["series"]), build / "figures" / "beyond_ripple_torque.png"
    )
    tables = {
        "beyond_costs": costs_table(sets, runs, ripple_limit, period_ms),
        "beyond_robustness": robustness_table(sets, runs, robots),
    }
    sentences = findings(sets, runs, ripple_limit)
    result = {
        "ripple_limit": ripple_limit,
        "ripple_limit_unit": COSTS[RIPPLE_COST].parameters["ripple_limit"].unit,
        "tables": tables,
        "figures": figures,
        "findings": sentences,
        "seed": tuning.seed,
        "gain_sets": [
            {"controller": s.kind, "source": s.source, "gains": list(s.gains)} for s in sets
        ],
        "wall_time_s": time.perf_counter() - start,
    }
    path = build / "beyond.json"
    write_json_atomic(path, result)
    return path


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``beyond``."""
    parser = subparsers.add_parser(
        "beyond",
        help="beyond the paper: chattering-free tuning and robustness to payload",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_build_argument(parser)
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the study; return the exit status."""
    start = time.perf_counter()
    path = build_beyond(args.build)
    print(f"beyond: {path} ({time.perf_counter() - start:.1f} s)")
    return 0
