"""``it2rrr simulate``: one tuned (or given) controller on one of the paper's cases.

Prints the metrics table; with ``--out FILE.npz`` saves the time series (``t, p,
p_desired, theta_a, theta_a_desired, tau, disturbance``; one row per control period from
t = 0; ``tau`` is the controllers' torque, without the disturbance) and, beside it,
``FILE.json`` (a :class:`reports.records.typed.SimRecord`: the gains, feasibility, every metric
with its unit, the loop settings and the scenario configuration). An infeasible
run prints why, writes nothing and exits with status 3 (``--allow-infeasible`` writes the
files and exits 0, so the report can show the failure).
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from pathlib import Path

import numpy as np

from reports.control.laws import GAIN_NAMES
from reports.control.registry import controller, controller_names
from reports.control.simulators import make_simulator
from reports.files.io import atomic_write_bytes, check_writable
from reports.records.typed import SimRecord, TuneRecord, made_with
from reports.stages import EXIT_INFEASIBLE


def _gain_list(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError as error:
        raise argparse.ArgumentTypeError(
            f"gains must be comma-separated numbers: {error}"
        ) from None
    return values


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``simulate``."""
    parser = subparsers.add_parser(
        "simulate",
        help="simulate a controller on Case I or II",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--controller", choices=controller_names(), required=True)
    parser.add_argument("--case", choices=("I", "II"), required=True)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--gains",
        type=_gain_list,
        help=f"the gains, comma-separated: {','.join(GAIN_NAMES)} (and the controller's own)",
    )
    source.add_argument("--gains-from", type=Path, help="a tune_*.json written by it2rrr tune")
    parser.add_argument(
        "--gains-label", default="command line", help="where --gains came from (recorded)"
    )
    parser.add_argument("--duration", type=float, help="simulated time, s (default: whole case)")
    parser.add_argument(
        "--condition", default="ideal", help="plant condition of the scenario file (default: ideal)"
    )
    parser.add_argument(
        "--config", type=Path, help="scenario file (default: reports/config/scenarios.toml)"
    )
    parser.add_argument(
        "--out", type=Path, help="write the time series here (.npz) and .json beside"
    )
    parser.add_argument("--allow-infeasible", action="store_true", help="exit 0 on infeasible runs")
    parser.set_defaults(func=run, parser=parser)
    return parser


def format_metrics(metrics: dict[str, tuple[float, str]]) -> str:
    """The metrics as an aligned two-column text table."""
    width = max(len(name) for name in metrics)
    return "\n".join(
        f"{name:<{width}}  {value:.6g} {unit}" for name, (value, unit) in metrics.items()
    )


def run(args: argparse.Namespace) -> int:
    """Simulate, print the metrics, save the outputs; return the exit status."""
    if args.out is not None:
        check_writable(args.out)
        check_writable(args.out.with_suffix(".json"))
    if args.gains is not None:
        try:
            gains = controller(args.controller).check_gains(args.gains)
        except ValueError as error:  # a usage error: the gains do not fit the controller
            args.parser.error(f"argument --gains: {error}")
        source = args.gains_label
    else:
        gains, source = TuneRecord.read(args.gains_from, args.controller).gains, args.gains_from
    made = made_with(args.config)
    scenarios, _ = made.scenarios()
    condition = made.condition(args.condition)
    start = time.perf_counter()
    simulator = make_simulator(
        args.controller, scenarios[args.case], duration=args.duration, condition=condition
    )
    result = simulator.simulate(np.asarray(gains))
    wall = time.perf_counter() - start
    simulated = simulator.n_steps * simulator.settings.control_period
    print(
        f"{args.controller.upper()} controller, Case {args.case}, {args.condition} plant: "
        f"{simulated:.3f} s simulated in {wall:.2f} s"
    )

    if result.feasible:
        print(format_metrics(result.metrics))
    else:
        print(f"infeasible: {result.reason}", file=sys.stderr)
    if args.out is not None and (result.feasible or args.allow_infeasible):
        buffer = io.BytesIO()
        np.savez(buffer, **result.arrays())
        atomic_write_bytes(args.out, buffer.getvalue())
        SimRecord(
            controller=args.controller,
            case=args.case,
            gains=tuple(float(g) for g in gains),
            gain_names=controller(args.controller).gain_names,
            gains_source=str(source),
            feasible=result.feasible,
            reason=result.reason,
            wall_time_s=wall,
            metrics={k: {"value": v, "unit": u} for k, (v, u) in result.metrics.items()},
            made=made,
            condition=args.condition,
        ).write(args.out.with_suffix(".json"))
    if not result.feasible and not args.allow_infeasible:
        return EXIT_INFEASIBLE
    return 0
