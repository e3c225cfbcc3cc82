"""``it2rrr simulate``: one tuned (or given) controller on one of the paper's cases.

Prints the metrics table; with ``--out FILE.npz`` saves the time series (``t, p,
p_desired, theta_a, theta_a_desired, tau, disturbance``; one row per control period from
t = 0; ``tau`` is the controllers' torque, without the disturbance) and, beside it,
``FILE.json`` (a :class:`reports.records.typed.SimRecord`: the gains, feasibility, every metric
with its unit, the loop settings and the scenario configuration). An infeasible
run prints why, writes nothing and exits with status 3 (``--allow-infeasible`` writes the
files and exits 0, so the report can show the failure).

``--robot NAME`` simulates a described robot of ``model/robots/*.toml`` instead of the
paper's: one joint controller per actuated joint (``--gains`` then has ``3 n`` gains, plus the
controller's own), the case's loop and disturbance on the robot's own ``[trajectory]``
(:mod:`reports.control.robots`); a condition the robot does not admit is a usage error.
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from pathlib import Path

import numpy as np

from model.description import list_robots
from reports.control.laws import GAIN_NAMES
from reports.control.registry import controller, controller_names
from reports.control.robots import PAPER_ROBOT, ROBOT_HELP, robot_setup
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
    parser.add_argument("--robot", choices=list_robots(), default=PAPER_ROBOT, help=ROBOT_HELP)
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
    setup = robot_setup(args.robot)
    spec = controller(args.controller)

    def check(gains):
        # The paper's robot: the controller's own check, as it always was.
        if setup.is_paper:
            return spec.check_gains(gains)
        return spec.check_gains(gains, setup.n_joints)

    if args.gains is not None:
        try:
            gains = check(args.gains)
        except ValueError as error:  # a usage error: the gains do not fit the controller
            args.parser.error(f"argument --gains: {error}")
        source = args.gains_label
    else:
        gains, source = TuneRecord.read(args.gains_from, args.controller).gains, args.gains_from
        try:
            check(gains)
        except ValueError as error:
            args.parser.error(f"argument --gains-from: {source} on robot {args.robot}: {error}")
    made = made_with(args.config)
    scenarios, _ = made.scenarios()
    condition = made.condition(args.condition)
    try:
        setup.check_condition(args.condition, condition)
        scenario = setup.scenario(scenarios[args.case])
    except ValueError as error:
        args.parser.error(str(error))
    start = time.perf_counter()
    simulator = make_simulator(
        args.controller, scenario, robot=setup.model, duration=args.duration, condition=condition
    )
    result = simulator.simulate(np.asarray(gains))
    wall = time.perf_counter() - start
    simulated = simulator.n_steps * simulator.settings.control_period
    on = "" if setup.is_paper else f" on {setup.name}"
    print(
        f"{args.controller.upper()} controller{on}, Case {args.case}, {args.condition} plant: "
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
            gain_names=spec.gain_names if setup.is_paper else spec.names(setup.n_joints),
            gains_source=str(source) if setup.is_paper else f"{source} (robot {setup.name})",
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
