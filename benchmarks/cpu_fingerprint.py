"""Where do a rollout's bits first differ between two machines? A fingerprint of each stage.

For one fixed configuration (the paper's Case I, on the ideal plant and on the ``sensors``
plant, under the IT2 controller and the linear PD, both with the paper's IT2 gains of its
Table 4 unless ``--tuned`` names ``it2rrr tune`` records), prints a SHA-256 (first 16 hex
digits) of each stage's arrays separately, in the order the simulator makes them: the
trajectory samples, the desired joint angles, the disturbance, the noise sequence, the
initial state, the compiled rollout's outputs (positions, joint angles, torques) over its
first 1, 10, 100 and 1,000 periods and over all of them, and the final Cartesian RMSE
(``float.hex``); then the first 10 periods on CasADi's virtual machine (the same step
without the C compiler) and a short SSO tuning as ``it2rrr tune`` runs it (its initial
population and its costs, its first iteration, its best cost). Beside them: the hashes of
the math functions on seeded arguments and the machine (:mod:`benchmarks.cpu_probes`).

The compiled code and the desired joint motion go through the vendored libm
(:mod:`model.portable_math`) and SSO's ``exp`` too, so every stage but :data:`VM_STAGES`
(CasADi's virtual machine calls glibc's libm through libcasadi) is expected to agree on any
x86-64 CPU with the same software. Two machines (or two dispatch settings,
``GLIBC_TUNABLES`` / ``NPY_DISABLE_CPU_FEATURES``) that print the same stage hashes run the
same bits; the first stage whose hash differs says
where they part::

    nice -n 19 .venv/bin/python benchmarks/cpu_fingerprint.py --json > here.json
    nice -n 19 .venv/bin/python benchmarks/cpu_fingerprint.py --compare here.json there.json

``--compare`` exits 0 when every stage agrees, 1 when one differs, 2 for a file it cannot read.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

if __package__ in (None, ""):  # run as a script: the checkout's root holds the packages
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.cpu_probes import (  # noqa: E402
    PROBE_SIZE,
    array_hash,
    machine_info,
    probe_hashes,
    probe_values,
)

__all__ = [
    "CONFIGURATIONS",
    "STAGES",
    "VM_STAGES",
    "array_hash",
    "compare",
    "fingerprint",
    "default_gains",
    "machine_info",
    "probe_hashes",
    "probe_values",
    "tuned_gains",
]

FORMAT = "it2rrr-cpu-fingerprint/1"
#: (controller, plant condition) pairs, all on the paper's Case I.
CONFIGURATIONS: tuple[tuple[str, str], ...] = (
    ("it2", "ideal"),
    ("it2", "sensors"),
    ("pd", "ideal"),
    ("pd", "sensors"),
)
#: Rollout prefixes hashed, in control periods; "all" is the whole rollout.
PREFIXES: tuple[int, ...] = (1, 10, 100, 1000)
#: The stages of one configuration: the simulator's, in the order it makes them, then the
#: same step on CasADi's virtual machine, then a short SSO tuning (:func:`fingerprint`).
STAGES: tuple[str, ...] = (
    "trajectory",
    "desired_joints",
    "disturbance",
    "noise",
    "initial_state",
    *(f"periods_{n}" for n in PREFIXES),
    "periods_all",
    "rmse",
    "vm_periods_10",
    "tune_positions_0",
    "tune_costs_0",
    "tune_positions_1",
    "tune_costs_1",
    "tune_best",
)
#: The stages evaluated on CasADi's virtual machine, whose libm calls go to glibc's (through
#: libcasadi), not to the vendored libm: these may differ between CPU kinds.
VM_STAGES: tuple[str, ...] = ("vm_periods_10",)
#: Cost evaluations of the short SSO tuning: its initial population (30 spiders) and its
#: first iteration (at most 30 moves and 30 broods) fit in 90.
TUNE_BUDGET = 100
MIN_TUNE_BUDGET = 90


def default_gains() -> dict[str, list[float]]:
    """The paper's IT2 gains (its Table 4) for every controller of :data:`CONFIGURATIONS`."""
    from reports.paper.data import paper_gains

    return {kind: paper_gains("it2") for kind in dict(CONFIGURATIONS)}


def tuned_gains(paths: Sequence[str | os.PathLike[str]]) -> dict[str, list[float]]:
    """The gains of ``it2rrr tune`` records, by controller (a later record of one wins).

    Parameters
    ----------
    paths : sequence of path-like
        ``tune_*.json`` files (:class:`reports.records.TuneRecord`).
    """
    from reports.records.typed import TuneRecord

    gains = {}
    for path in paths:
        record = TuneRecord.read(path)
        gains[record.controller] = [float(g) for g in record.gains]
    return gains


def _tuning_stages(kind: str, sim: Any, tuning: Any, budget: int) -> dict[str, str]:
    """Hashes of a short SSO tuning on ``sim``, as ``it2rrr tune`` runs it (seed, cost, box).

    The optimizer's own arithmetic (numpy's vectorised ``exp`` of the vibrations) and the
    ranking of rollouts at random gains, which chatter and so amplify any last-bit
    difference, both enter here and in no single rollout at fixed gains.
    """
    from reports.config.costs import evaluate
    from reports.control.registry import search_bounds
    from reports.optimizers import minimize

    parameters = tuning.cost_parameters(tuning.cost)

    def cost(gains: np.ndarray) -> np.ndarray:
        results = sim.simulate_batch(gains)
        return np.array([evaluate(r, tuning.cost, parameters) for r in results])

    settings = tuning.optimizer_settings("sso") | {"n_iterations": None}  # the budget stops it
    bounds = search_bounds(kind, tuning)
    result = minimize("sso", cost, bounds, budget=budget, seed=tuning.seed, settings=settings)
    history = result.history
    iteration = np.asarray(history.iteration)
    stages = {}
    for k in (0, 1):
        stages[f"tune_positions_{k}"] = array_hash(np.asarray(history.x)[iteration == k])
        stages[f"tune_costs_{k}"] = array_hash(np.asarray(history.fun)[iteration == k])
    stages["tune_best"] = float(result.fun).hex()
    return stages


def _configuration(
    kind: str, condition_name: str, gains: np.ndarray, tune_budget: int = TUNE_BUDGET
) -> dict[str, Any]:
    """The stage hashes of one controller on one plant condition of Case I."""
    from reports.config.conditions import load_conditions
    from reports.config.scenarios import load_config
    from reports.control.simulators import make_simulator

    scenarios, tuning = load_config()
    case, condition = scenarios["I"], load_conditions()[condition_name]
    sim = make_simulator(kind, case, condition=condition)
    result = sim.simulate(gains)
    outputs = (result.p, result.theta_a, result.tau)
    stages = {
        "trajectory": array_hash(sim.t, sim.desired),
        "desired_joints": array_hash(sim.theta_desired, sim.dtheta_desired),
        "disturbance": array_hash(sim.disturbance),
        "noise": array_hash(sim.noise),
        "initial_state": array_hash(sim._x0),  # the very array the compiled rollout is fed
    }
    for n in PREFIXES:
        stages[f"periods_{n}"] = array_hash(*(a[:n] for a in outputs))
    stages["periods_all"] = array_hash(*outputs)
    rmse = result.metrics["rmse_cartesian"][0] if result.feasible else math.nan
    stages["rmse"] = float(rmse).hex()
    h = case.loop.control_period
    vm = make_simulator(kind, case, condition=condition, duration=10 * h, compiled=False)
    vm_result = vm.simulate_stepwise(gains)
    vm_outputs = (vm_result.p, vm_result.theta_a, vm_result.tau)
    stages["vm_periods_10"] = array_hash(*vm_outputs)
    same = all(np.array_equal(a[:10], b) for a, b in zip(outputs, vm_outputs, strict=True))
    stages |= _tuning_stages(kind, sim, tuning, tune_budget)
    return {
        "stages": stages,
        "rmse_mm": rmse * 1e3,
        "feasible": bool(result.feasible),
        "vm_equals_compiled_10": bool(same),
    }


def fingerprint(
    configurations: Sequence[tuple[str, str]] = CONFIGURATIONS,
    probe_size: int = PROBE_SIZE,
    gains: dict[str, Sequence[float]] | None = None,
    tune_budget: int = TUNE_BUDGET,
) -> dict[str, Any]:
    """The fingerprint of this machine: every stage of every configuration, probes, machine.

    Parameters
    ----------
    configurations : sequence of (str, str)
        ``(controller, plant condition)`` pairs on Case I.
    probe_size : int
        Arguments per probed math function.
    gains : dict of str to sequence of float, optional
        Gains by controller; a controller left out takes :func:`default_gains`.
    tune_budget : int
        Cost evaluations of the short SSO tuning (at least :data:`MIN_TUNE_BUDGET`).

    Returns
    -------
    dict
        ``format``, ``gains`` (by controller), ``configurations`` (``"kind/condition"`` ->
        stages, RMSE in mm, feasibility), ``probes`` (name -> hash) and ``machine``
        (:func:`machine_info`).
    """
    if tune_budget < MIN_TUNE_BUDGET:
        raise ValueError(
            f"tune_budget must be at least {MIN_TUNE_BUDGET} (SSO's first iteration), "
            f"got {tune_budget}"
        )
    chosen = default_gains() | {k: [float(g) for g in v] for k, v in (gains or {}).items()}
    used = {kind: chosen[kind] for kind, _ in configurations}
    return {
        "format": FORMAT,
        "gains": used,
        "configurations": {
            f"{kind}/{name}": _configuration(kind, name, np.asarray(used[kind]), tune_budget)
            for kind, name in configurations
        },
        "probes": probe_hashes(probe_size),
        "machine": machine_info(),
    }


def _load(path: str) -> dict[str, Any]:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: not a readable fingerprint JSON file ({error})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path}: not a fingerprint of format {FORMAT!r}")
    for key in ("configurations", "probes", "machine"):
        if not isinstance(data.get(key), dict):
            raise ValueError(f"{path}: its {key!r} is missing or not a table")
    for name, entry in data["configurations"].items():
        stages = entry.get("stages") if isinstance(entry, dict) else None
        missing = [s for s in STAGES if not isinstance(stages, dict) or s not in stages]
        if missing:
            raise ValueError(f"{path}: configuration {name!r} lacks the stages {missing}")
    return data


def _flatten(table: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(table, dict):
        return {prefix: table}
    flat: dict[str, Any] = {}
    for key, value in table.items():
        flat |= _flatten(value, f"{prefix}.{key}" if prefix else str(key))
    return flat


def compare(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """The first stage whose hashes differ between two fingerprints, and what else differs.

    Parameters
    ----------
    a, b : dict
        Two results of :func:`fingerprint` (or their JSON).

    Returns
    -------
    dict
        ``first_stage`` (None when every stage agrees), ``configurations`` (those where it
        differs), ``stages`` (configuration -> its differing stages, in pipeline order),
        ``probes`` (differing probe names) and ``machine`` (differing machine keys).

    Raises
    ------
    ValueError
        When the two fingerprints do not hold the same configurations or gains.
    """
    names_a, names_b = set(a["configurations"]), set(b["configurations"])
    if names_a != names_b:
        raise ValueError(
            f"the fingerprints hold other configurations: {sorted(names_a)} against "
            f"{sorted(names_b)}"
        )
    if a.get("gains") != b.get("gains"):
        raise ValueError("the fingerprints were made with other gains: compare like with like")
    stages = {
        name: [
            s
            for s in STAGES
            if a["configurations"][name]["stages"][s] != b["configurations"][name]["stages"][s]
        ]
        for name in sorted(names_a)
    }
    stages = {name: found for name, found in stages.items() if found}
    first = next((s for s in STAGES if any(s in found for found in stages.values())), None)
    machine_a, machine_b = _flatten(a["machine"]), _flatten(b["machine"])
    return {
        "first_stage": first,
        "configurations": [name for name, found in stages.items() if first in found],
        "stages": stages,
        "probes": sorted(
            k
            for k in set(a["probes"]) | set(b["probes"])
            if a["probes"].get(k) != b["probes"].get(k)
        ),  # fmt: skip
        "machine": sorted(
            k for k in set(machine_a) | set(machine_b) if machine_a.get(k) != machine_b.get(k)
        ),  # fmt: skip
    }


def _print_fingerprint(data: dict[str, Any], out: Callable[[str], object] = print) -> None:
    machine = data["machine"]
    flags = " ".join(f"{k}={'y' if v else 'n'}" for k, v in machine["cpu_flags"].items())
    out(f"CPU: {machine['cpu']} ({flags})")
    out(f"{machine['glibc']}, Python {machine['python']}, casadi {machine['casadi']}")
    numpy_info = machine["numpy"]
    out(f"numpy {numpy_info['version']}: baseline {' '.join(numpy_info['baseline'])}, "
        f"dispatched {' '.join(numpy_info['dispatch_found']) or 'none'}")  # fmt: skip
    out(numpy_info["show_runtime"])
    out(f"C compiler: {machine['compiler']}")
    for key, value in machine["environment"].items():
        out(f"{key}={value}")
    for kind, gains in data["gains"].items():
        out(f"{kind} gains: {gains}")
    names = list(data["configurations"])
    out(f"{'stage':<16}" + "".join(f"{n:>18}" for n in names))
    for stage in STAGES:
        row = [data["configurations"][n]["stages"][stage] for n in names]
        out(f"{stage:<16}" + "".join(f"{v:>18}" if len(v) <= 17 else f" {v}" for v in row))
    for name, entry in data["configurations"].items():
        out(f"{name}: RMSE {entry['rmse_mm']:.6f} mm, feasible {entry['feasible']}, first 10 "
            f"periods on the virtual machine bit-equal to the compiled code: "
            f"{entry['vm_equals_compiled_10']}")  # fmt: skip
    out("probes: " + ", ".join(f"{k} {v}" for k, v in data["probes"].items()))


def main(argv: Sequence[str] | None = None) -> int:
    """Print this machine's fingerprint (``--json``: as JSON), or compare two (``--compare``)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print the fingerprint as JSON")
    parser.add_argument(
        "--compare", nargs=2, metavar=("A.json", "B.json"),
        help="name the first stage whose hashes differ",
    )  # fmt: skip
    parser.add_argument(
        "--only", metavar="KIND/CONDITION", action="append",
        help="one configuration (repeatable), e.g. pd/ideal",
    )  # fmt: skip
    parser.add_argument(
        "--tuned", metavar="TUNE.json", action="append", default=[],
        help="gains of an it2rrr tune record (repeatable; default: the paper's IT2 gains)",
    )  # fmt: skip
    parser.add_argument(
        "--tune-budget", type=int, default=TUNE_BUDGET,
        help=f"evaluations of the short SSO tuning (default {TUNE_BUDGET})",
    )  # fmt: skip
    parser.add_argument(
        "--probe-size", type=int, default=PROBE_SIZE,
        help=f"arguments per probed math function (default {PROBE_SIZE})",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.compare:
        try:
            found = compare(_load(args.compare[0]), _load(args.compare[1]))
        except ValueError as error:
            print(f"cpu_fingerprint: {error}", file=sys.stderr)
            return 2
        if found["first_stage"] is None:
            print("every stage agrees")
        else:
            print(f"first differing stage: {found['first_stage']} "
                  f"(in {', '.join(found['configurations'])})")  # fmt: skip
            for name, stages in found["stages"].items():
                print(f"  {name}: {', '.join(stages)}")
        print(f"probes that differ: {', '.join(found['probes']) or 'none'}")
        print(f"machine keys that differ: {', '.join(found['machine']) or 'none'}")
        return 0 if found["first_stage"] is None else 1
    configurations = CONFIGURATIONS
    if args.only:
        known = {f"{k}/{c}": (k, c) for k, c in CONFIGURATIONS}
        unknown = [name for name in args.only if name not in known]
        if unknown:
            parser.error(f"--only {unknown[0]!r} is not one of {', '.join(known)}")
        configurations = tuple(known[name] for name in args.only)
    if args.probe_size < 1:
        parser.error(f"--probe-size must be at least 1, got {args.probe_size}")
    try:
        gains = tuned_gains(args.tuned)
    except (OSError, ValueError) as error:
        parser.error(f"--tuned: {error}")
    if args.tune_budget < MIN_TUNE_BUDGET:
        parser.error(f"--tune-budget must be at least {MIN_TUNE_BUDGET}, got {args.tune_budget}")
    data = fingerprint(configurations, args.probe_size, gains, args.tune_budget)
    if args.json:
        print(json.dumps(data, indent=1))
    else:
        _print_fingerprint(data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
