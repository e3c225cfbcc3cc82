"""``it2rrr tune``: tune the 9 gains of a fuzzy controller with SSO on Case I.

The paper's Table 2 settings (30 spiders, 30 iterations, gains in [0.01, 50]) and the
seed come from ``reports/scenarios.toml``; ``--quick`` uses the small budget there. Each
SSO iteration evaluates its spiders as one batch of compiled rollouts on two threads and
is checkpointed, so an interrupted run resumes where it stopped. Writes ``OUT`` (JSON:
gains, cost, convergence, evaluation count, wall time, settings) and ``OUT`` with the
suffix ``_history.npz`` (every evaluated position and its cost).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import math
import time
from pathlib import Path

import numpy as np

import sso
from reports.scenarios import COSTS, GAIN_NAMES, cost, load_config, make_simulator
from reports.stages import atomic_write_bytes, atomic_write_json


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``tune``."""
    parser = subparsers.add_parser(
        "tune",
        help="tune a fuzzy controller's 9 gains with SSO",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--controller", choices=("t1", "it2"), required=True)
    parser.add_argument("--out", type=Path, required=True, help="output JSON file")
    parser.add_argument("--quick", action="store_true", help="small SSO budget (smoke runs)")
    parser.add_argument("--seed", type=int, help="override the configured seed")
    parser.add_argument("--n-spiders", type=int, help="override the population size")
    parser.add_argument("--n-iterations", type=int, help="override the iteration count")
    parser.add_argument("--cost", choices=sorted(COSTS), help="override the tuning cost")
    parser.add_argument(
        "--config", type=Path, help="scenario file (default: reports/scenarios.toml)"
    )
    parser.add_argument("--case", choices=("I", "II"), default="I", help="tuning scenario")
    parser.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Tune, write the results; return the exit status."""
    scenarios, tuning = load_config(args.config)
    n_spiders = args.n_spiders or (tuning.quick_n_spiders if args.quick else tuning.n_spiders)
    n_iterations = args.n_iterations or (
        tuning.quick_n_iterations if args.quick else tuning.n_iterations
    )
    seed = tuning.seed if args.seed is None else args.seed
    cost_name = args.cost or tuning.cost
    settings = {
        "controller": args.controller,
        "case": args.case,
        "n_spiders": n_spiders,
        "n_iterations": n_iterations,
        "bounds": [tuning.lower_bound, tuning.upper_bound],
        "pf": 0.7,
        "seed": seed,
        "cost": cost_name,
        "ripple_limit": tuning.ripple_limit,
    }
    start = time.perf_counter()
    # "select" min/max: bit-identical rollouts, 1.6x faster over the ~1,000 of a tuning run.
    simulator = make_simulator(args.controller, scenarios[args.case], min_max="select")
    compile_time = time.perf_counter() - start

    def batch_cost(gains: np.ndarray) -> np.ndarray:
        results = simulator.simulate_batch(gains)
        return np.array([cost(r, cost_name, ripple_limit=tuning.ripple_limit) for r in results])

    # The checkpoint's name carries the settings, so a changed setting never resumes a stale run.
    key = hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]
    checkpoint = args.out.with_name(f".{args.out.stem}_{key}.checkpoint")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    result = sso.minimize(
        batch_cost,
        [(tuning.lower_bound, tuning.upper_bound)] * len(GAIN_NAMES),
        n_spiders=n_spiders,
        n_iterations=n_iterations,
        pf=settings["pf"],
        seed=seed,
        vectorized=True,
        checkpoint=checkpoint,
        progress=not args.no_progress,
    )
    wall = time.perf_counter() - start
    history = result.history
    buffer = io.BytesIO()
    np.savez(buffer, positions=history.x, costs=history.fun, iteration=history.iteration)
    atomic_write_bytes(args.out.with_name(f"{args.out.stem}_history.npz"), buffer.getvalue())
    atomic_write_json(
        args.out,
        {
            "controller": args.controller,
            "gains": [float(g) for g in result.x],
            "gain_names": list(GAIN_NAMES),
            "cost": float(result.fun) if math.isfinite(result.fun) else None,
            "cost_name": cost_name,
            "cost_unit": COSTS[cost_name],
            "best_cost_history": [float(c) if math.isfinite(c) else None for c in history.best_fun],
            "nfev": int(result.nfev),
            "nit": int(result.nit),
            "n_failed": int(result.n_failed),
            "seed": seed,
            "wall_time_s": wall,
            "compile_time_s": compile_time,
            "rollouts_per_s": result.nfev / max(wall - compile_time, 1e-9),
            "message": result.message,
            "settings": settings,
        },
    )
    checkpoint.unlink(missing_ok=True)
    print(
        f"tuned {args.controller.upper()}: {cost_name} = {result.fun:.6g} {COSTS[cost_name]} "
        f"after {result.nit} iterations, {result.nfev} rollouts ({result.n_failed} infeasible) "
        f"in {wall:.1f} s"
    )
    return 0 if math.isfinite(result.fun) else 1
