"""The worker side of a study: one task's tuning and held-out evaluations, in any process.

:func:`run_task` tunes one task (:class:`reports.study.runner.Task`) on simulators built once
per process (:func:`cached_simulator`), each realization of a random condition its own
(:mod:`reports.study.realizations`), and returns its record: the best gains, the metrics of
:data:`reports.study.runner.METRICS` on the tuning case (:func:`measure`) and on every
held-out evaluation. :func:`rollout_seconds` times one rollout for the study's estimate.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import socket
import threading
import time
from typing import Any

import numpy as np

from reports.config.conditions import load_conditions, parse_conditions
from reports.config.costs import (
    COSTS,
    REALIZABLE_COST,
    batch_costs,
    evaluate,
    realizability_violation,
)
from reports.config.scenarios import parse_config
from reports.control.registry import controller, search_bounds
from reports.control.simulators import make_simulator
from reports.optimizers import minimize
from reports.study.realizations import mean_run, robust_costs
from reports.study.runner import METRICS, RECORD_SCHEMA, Task, code_version

__all__ = [
    "STIFFNESS_STEP", "cached_simulator", "measure", "rollout_seconds", "run_task",
    "small_signal_stiffness",
]  # fmt: skip

_LOCK = threading.Lock()  # CasADi objects must not be created from two threads at once
_CONFIGS: dict[str, tuple[dict, Any]] = {}
_SIMULATORS: dict[tuple, Any] = {}
_VERSION: list[str] = []


def _worker_version() -> str:
    """The code version of this process, computed once (its sources do not change)."""
    with _LOCK:
        if not _VERSION:
            _VERSION.append(code_version())
        return _VERSION[0]


def _simulator(
    kind: str, scenario: Any, condition_name: str, duration: float | None, config: dict | None,
    realization: int = 0,
):  # fmt: skip
    """The simulator of a controller on a scenario under a named condition's realization.

    The condition is read from the task's own scenario file (``config``; None: the default).
    """
    conditions = load_conditions() if config is None else parse_conditions(config, "study task")
    if condition_name not in conditions:
        raise ValueError(f"unknown condition {condition_name!r}; known: {list(conditions)}")
    condition = conditions[condition_name].realization(realization)
    return make_simulator(kind, scenario, condition=condition, duration=duration)


def cached_simulator(task: Task, case: str, condition: str, realization: int = 0) -> Any:
    """The simulator, in this process, of the task's controller on (case, condition), built once.

    Parameters
    ----------
    task : Task
        Supplies the controller, the duration and the scenario file.
    case : str
        A case of the scenario file.
    condition : str
        A plant condition.
    realization : int
        The condition's realization (:meth:`model.conditions.PlantCondition.realization`).
    """
    config_key = hashlib.sha256(task.config.encode()).hexdigest()
    key = (task.controller, case, condition, realization, task.duration, config_key)
    with _LOCK:
        if key not in _SIMULATORS:
            if config_key not in _CONFIGS:
                _CONFIGS[config_key] = parse_config(json.loads(task.config), "study task")
            scenarios, _ = _CONFIGS[config_key]
            _SIMULATORS[key] = _simulator(task.controller, scenarios[case], condition,
                                          task.duration, json.loads(task.config),
                                          realization)  # fmt: skip
        return _SIMULATORS[key]


#: The error step of the central difference of :func:`small_signal_stiffness`, rad: small
#: against any gain's saturating error (1 / K_p >= 1 / 50 rad) and far above rounding.
STIFFNESS_STEP = 1e-7


def small_signal_stiffness(law: Any, gains: np.ndarray) -> float | None:
    """The worst joint's torque per radian of error at rest: dtau_j / de_j at e = de = 0.

    The slope near zero error of the law as tuned, by a central difference of
    :data:`STIFFNESS_STEP`: with the encoder's count it gives the torque step one count
    toggles, the chattering of a stiff controller on a real sensor.

    Parameters
    ----------
    law : casadi.Function
        The control law ``(e, de, gains) -> tau``.
    gains : numpy.ndarray
        The tuned gains.

    Returns
    -------
    float or None
        N m/rad; None for a law with a context input (model-based), which has no error slope.
    """
    if law.n_in() != 3:
        return None
    slopes = []
    for j in range(3):
        e = np.zeros(3)
        e[j] = STIFFNESS_STEP
        up, down = (float(np.asarray(law(s * e, np.zeros(3), gains)).ravel()[j]) for s in (1, -1))
        slopes.append(abs(up - down) / (2.0 * STIFFNESS_STEP))
    return max(slopes)


def measure(
    result: Any, cost_name: str, parameters: dict[str, float], bounds: dict[str, float]
) -> dict[str, Any]:
    """The metrics of :data:`METRICS` of one rollout (None for each when it is infeasible).

    Parameters
    ----------
    result : model.simulation.SimulationResult
        One rollout.
    cost_name : str
        The task's cost, a key of :data:`reports.config.costs.COSTS`.
    parameters : dict
        The cost's parameters (``TuningSettings.cost_parameters(cost_name)``).
    bounds : dict
        The drive's bounds, the parameters of
        :data:`reports.config.costs.REALIZABLE_COST`, for ``realizability_violation``.
    """
    out: dict[str, Any] = {"feasible": bool(result.feasible), "reason": result.reason}
    if not result.feasible:
        return out | {name: None for name in METRICS} | {"cost": math.inf}
    m = result.metrics
    error = np.linalg.norm(result.p_desired - result.p, axis=1)
    return out | {
        "cost": evaluate(result, cost_name, parameters),
        "rmse_cartesian": m["rmse_cartesian"][0],
        "max_error": float(error.max()),
        "rmse_joint": m["rmse_joint"][0],
        "tau_rms": max(m[f"tau_rms_{i}"][0] for i in (1, 2, 3)),
        "tau_peak": max(m[f"tau_peak_{i}"][0] for i in (1, 2, 3)),
        "chattering_max": m["chattering_max"][0],
        "chattering_peak": m["chattering_peak_max"][0],
        "saturated_fraction": m["saturated_fraction"][0],
        "realizability_violation": realizability_violation(m, **bounds),
    }


def run_task(task: Task, rollout_threads: int = 1) -> dict[str, Any]:
    """Tune, evaluate, and return the task's record (a JSON-able dict).

    Parameters
    ----------
    task : Task
        The tuning to do.
    rollout_threads : int
        Threads of each batch of rollouts in this process (the results do not depend on it).

    Returns
    -------
    dict
        ``schema``, ``key``, ``code_version``, ``task`` (the cell), ``result`` (gains, best
        cost, counts, the best cost so far after every evaluation, the metrics on the tuning
        case and on every held-out evaluation) and ``timing`` (wall time, host, process).

    Raises
    ------
    RuntimeError
        When this process runs other code than the task was made for (a worker with another
        checkout), or when the best gains, simulated again, do not give the optimizer's best
        cost (a non-deterministic rollout).
    """
    start = time.perf_counter()
    if task.code_version != _worker_version():
        raise RuntimeError(
            f"task {task.file_name} was made for code version {task.code_version}, this worker "
            f"({socket.gethostname()}, pid {os.getpid()}) runs {_worker_version()}"
        )
    simulators = [cached_simulator(task, task.case, task.condition, k) for k in task.realizations]
    _, tuning = _CONFIGS[hashlib.sha256(task.config.encode()).hexdigest()]
    parameters = json.loads(task.cost_parameters)
    bounds = tuning.cost_parameters(REALIZABLE_COST)
    names = [name for name in METRICS if name != "cost"]

    def batch_cost(gains: np.ndarray) -> np.ndarray:
        costs = [batch_costs(sim, gains, task.cost_name, parameters, rollout_threads)
                 for sim in simulators]  # fmt: skip
        return robust_costs(np.array(costs))

    def run_on(sims: list[Any], indices: tuple[int, ...]) -> dict[str, Any]:
        runs = [measure(sim.simulate(best), task.cost_name, parameters, bounds) for sim in sims]
        cost = float(robust_costs(np.array([[r["cost"]] for r in runs]))[0])
        return mean_run(runs, indices, cost, names)

    result = minimize(
        task.optimizer, batch_cost, search_bounds(task.controller, tuning), budget=task.budget,
        seed=task.seed, settings=json.loads(task.settings),
    )  # fmt: skip
    best = np.asarray(result.x, dtype=float)
    tuned = run_on(simulators, task.realizations)
    if math.isfinite(result.fun) and tuned["cost"] != result.fun:
        raise RuntimeError(
            f"task {task.file_name}: the best gains give {tuned['cost']!r} simulated again, "
            f"the optimizer recorded {result.fun!r}: the rollout is not deterministic"
        )
    evaluations = []
    for (case, condition), indices in zip(task.evaluate, task.held_out, strict=True):
        sims = [cached_simulator(task, case, condition, k) for k in indices]
        evaluations.append({"case": case, "condition": condition, **run_on(sims, indices)})
    return {
        "schema": RECORD_SCHEMA,
        "key": task.key,
        "code_version": task.code_version,
        "task": task.cell(),
        "result": {
            "gains": best.tolist(),
            "gain_names": list(controller(task.controller).gain_names),
            "stiffness": small_signal_stiffness(simulators[0].control_law, best),
            "best_cost": float(result.fun),
            "cost_unit": COSTS[task.cost_name].unit,
            "nfev": int(result.nfev),
            "nit": int(result.nit),
            "n_failed": int(result.n_failed),
            "message": result.message,
            "best_so_far": np.minimum.accumulate(result.history.fun).tolist(),
            "tuned": tuned,
            "evaluations": evaluations,
        },
        "timing": {
            "wall_time_s": time.perf_counter() - start,
            "rollouts": (int(result.nfev) + 1) * len(simulators)
            + sum(len(e["realizations"]) for e in evaluations),
            "host": socket.gethostname(),
            "pid": os.getpid(),
        },
    }


def rollout_seconds(task: Task, n: int = 4) -> float:
    """Measure one rollout of the task's tuning simulator in this process, one thread, s.

    Parameters
    ----------
    task : Task
        Supplies the controller, the tuning case and condition, the duration.
    n : int
        Rollouts timed (after one untimed warm-up), at the middle of the search box.
    """
    simulator = cached_simulator(task, task.case, task.condition)
    _, tuning = _CONFIGS[hashlib.sha256(task.config.encode()).hexdigest()]
    middle = np.array([(lo + hi) / 2 for lo, hi in search_bounds(task.controller, tuning)])
    simulator.simulate_batch(middle[None, :], n_threads=1)
    start = time.perf_counter()
    simulator.simulate_batch(np.tile(middle, (n, 1)), n_threads=1)
    return (time.perf_counter() - start) / n
