"""``it2rrr tune``: tune the 9 gains of a controller on Case I.

The optimizer (``--optimizer``, default ``[tuning] optimizer`` of ``reports/config/scenarios.toml``)
is stopped at exactly ``[tuning] budget`` cost evaluations, the same for every optimizer.
``--paper-budget`` instead runs SSO as the paper's Table 2 does: 30 spiders for 30
iterations, whatever they cost (about 1,000 evaluations). ``--quick`` uses the small budget
of the scenario file. Each batch of evaluations is one batch of compiled rollouts on two
threads, and is logged, so an interrupted run resumes where it stopped. Writes ``OUT`` (a
:class:`reports.records.typed.TuneRecord`) and ``OUT`` with the suffix ``_history.npz`` (every
evaluated position and its cost). When every rollout is infeasible nothing is written and
the exit status is 3.

``--robot NAME`` tunes on a described robot of ``model/robots/*.toml`` instead of the paper's
(:mod:`reports.control.robots`): one joint controller per actuated joint, the case on the
robot's own ``[trajectory]``, its ``[gains]`` search box, and for the realizable cost the
bounds of its own drive. The record's ``bounds`` is then the envelope of that box (its
smallest lower and largest upper end) and its ``message`` names the robot and the box.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from model.description import list_robots
from reports.config.costs import COSTS, batch_costs
from reports.control.registry import controller, controller_names
from reports.control.robots import PAPER_ROBOT, ROBOT_HELP, robot_setup
from reports.control.simulators import make_simulator
from reports.files.io import atomic_write_bytes, check_writable, to_jsonable
from reports.files.paths import history_path
from reports.optimizers import OPTIMIZERS, minimize
from reports.records.typed import TuneRecord, made_with
from reports.stages import EXIT_INFEASIBLE, positive_int


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``tune``."""
    parser = subparsers.add_parser(
        "tune",
        help="tune a controller's 9 gains (SSO, DE, CMA-ES or random search)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--controller", choices=controller_names(), required=True)
    parser.add_argument("--optimizer", choices=tuple(OPTIMIZERS), help="default: configured")
    parser.add_argument("--out", type=Path, required=True, help="output JSON file")
    parser.add_argument("--quick", action="store_true", help="small budget (smoke runs)")
    parser.add_argument(
        "--paper-budget",
        action="store_true",
        help="SSO for the paper's Table 2 iterations instead of an evaluation budget",
    )
    parser.add_argument("--budget", type=positive_int, help="override the evaluation budget")
    parser.add_argument("--seed", type=int, help="override the configured seed")
    parser.add_argument("--n-spiders", type=positive_int, help="override SSO's population size")
    parser.add_argument("--n-iterations", type=positive_int, help="override SSO's iterations")
    parser.add_argument("--cost", choices=sorted(COSTS), help="override the tuning cost")
    parser.add_argument(
        "--config", type=Path, help="scenario file (default: reports/config/scenarios.toml)"
    )
    parser.add_argument("--case", choices=("I", "II"), default="I", help="tuning scenario")
    parser.add_argument(
        "--condition", default="ideal", help="plant condition of the scenario file (default: ideal)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    parser.add_argument("--robot", choices=list_robots(), default=PAPER_ROBOT, help=ROBOT_HELP)
    parser.set_defaults(func=run, parser=parser)
    return parser


def _settings(args: argparse.Namespace, tuning: Any) -> tuple[str, dict[str, Any], int]:
    """Return the optimizer, its settings and the budget the arguments ask for."""
    name = args.optimizer or tuning.optimizer
    settings = tuning.optimizer_settings(name, quick=args.quick)
    budget = tuning.quick_budget if args.quick else tuning.budget
    if args.paper_budget:
        if name != "sso":
            raise ValueError("--paper-budget is the paper's SSO run: use it with --optimizer sso")
        # The iterations decide; the budget is a cap that 30 spiders never reach (N moves
        # plus at most N broods per iteration).
        budget = settings["n_spiders"] * (1 + 2 * settings["n_iterations"])
    elif name == "sso":
        settings["n_iterations"] = None  # iterate until the budget is spent
    for key, value in (("n_spiders", args.n_spiders), ("n_iterations", args.n_iterations)):
        if value is not None:
            if name != "sso":
                raise ValueError(f"--{key.replace('_', '-')} is a setting of SSO, not {name}")
            settings[key] = value
    if args.budget is not None:
        budget = args.budget
    return name, settings, budget


def run(args: argparse.Namespace) -> int:
    """Tune, write the results; return the exit status."""
    check_writable(args.out)
    made = made_with(args.config)
    scenarios, tuning = made.scenarios()
    optimizer, settings, budget = _settings(args, tuning)
    OPTIMIZERS[optimizer].require()  # its extra (DE, CMA-ES), before the simulator is built
    seed = tuning.seed if args.seed is None else args.seed
    cost_name = args.cost or tuning.cost
    setup, spec = robot_setup(args.robot), controller(args.controller)
    cost_parameters = setup.cost_parameters(cost_name, tuning.cost_parameters(cost_name))
    condition = made.condition(args.condition)
    try:
        setup.check_condition(args.condition, condition)
        scenario = setup.scenario(scenarios[args.case])
        box = setup.search_bounds(args.controller, tuning)
    except ValueError as error:
        args.parser.error(str(error))
    signature = {
        "controller": args.controller, "case": args.case, "condition": args.condition,
        "optimizer": optimizer,
        "settings": settings, "budget": budget, "bounds": tuning.bounds, "seed": seed,
        "cost": cost_name, "cost_parameters": cost_parameters, "config": made.config,
    }  # fmt: skip
    bounds, message = tuning.bounds, ""
    if not setup.is_paper:
        signature.update(robot=setup.name, box=box)
        bounds = (min(low for low, _ in box), max(high for _, high in box))
        message = f" (robot {setup.name}, search box {[list(b) for b in box]})"
    start = time.perf_counter()
    simulator = make_simulator(args.controller, scenario, robot=setup.model, condition=condition)
    compile_time = time.perf_counter() - start

    def batch_cost(gains: np.ndarray) -> np.ndarray:
        return batch_costs(simulator, gains, cost_name, cost_parameters)

    # The checkpoint's name carries the settings, so a changed setting never resumes a stale run.
    key = hashlib.sha256(json.dumps(to_jsonable(signature), sort_keys=True).encode())
    checkpoint = args.out.with_name(f".{args.out.stem}_{key.hexdigest()[:12]}.checkpoint.npz")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    result = minimize(
        optimizer,
        batch_cost,
        box,
        budget=budget,
        seed=seed,
        checkpoint=checkpoint,
        settings=settings,
        progress=not args.no_progress,
    )
    wall = time.perf_counter() - start
    if not math.isfinite(result.fun):
        # Nothing to record: every gain vector tried left the workspace or diverged.
        checkpoint.unlink(missing_ok=True)
        print(
            f"it2rrr tune: every one of the {result.nfev} rollouts was infeasible; no gains "
            f"written to {args.out}",
            file=sys.stderr,
        )
        return EXIT_INFEASIBLE
    history = result.history
    buffer = io.BytesIO()
    np.savez(buffer, positions=history.x, costs=history.fun, iteration=history.iteration)
    atomic_write_bytes(history_path(args.out), buffer.getvalue())
    TuneRecord(
        controller=args.controller,
        optimizer=optimizer,
        gains=tuple(float(g) for g in result.x),
        gain_names=spec.gain_names if setup.is_paper else spec.names(setup.n_joints),
        cost=float(result.fun),
        cost_name=cost_name,
        cost_unit=COSTS[cost_name].unit,
        case=args.case,
        seed=seed,
        budget=budget,
        bounds=bounds,
        optimizer_settings=settings,
        best_cost_history=tuple(float(c) for c in history.best_fun),
        nfev=int(result.nfev),
        nit=int(result.nit),
        n_failed=int(result.n_failed),
        wall_time_s=wall,
        compile_time_s=compile_time,
        rollouts_per_s=result.n_evaluated / max(wall - compile_time, 1e-9),
        message=result.message + message,
        cost_parameters=cost_parameters,
        made=made,
        condition=args.condition,
    ).write(args.out)
    checkpoint.unlink(missing_ok=True)
    on = "" if setup.is_paper else f" on {setup.name}"
    print(
        f"tuned {args.controller.upper()}{on} with {optimizer} ({args.condition} plant): "
        f"{cost_name} = {result.fun:.6g} "
        f"{COSTS[cost_name].unit} after {result.nit} iterations, {result.nfev} rollouts "
        f"({result.n_failed} infeasible) in {wall:.1f} s"
    )
    return 0
