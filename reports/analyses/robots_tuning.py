"""The controllers tuned on every described robot other than the paper's (``it2rrr robots``).

For each robot, :func:`tune_on_robot` tunes T1, IT2 and the PD (:data:`TUNED_CONTROLLERS`)
with CMA-ES at the paper's budget (the scenario file's ``[tuning] budget``, 1,000
evaluations) and seed, on the ideal plant and Case I run on the robot's own trajectory, with
the realizable cost (:data:`reports.config.costs.REALIZABLE_COST`): each rollout stops at its
first broken bound, so one tuning takes seconds. The bounds are the robot's own drive's when
its description gives its limit (:meth:`reports.control.robots.RobotSetup.cost_parameters`:
the RMS limit its ``torque_limit`` or ``force_limit``, the ripple limit the same fraction of
it as the scenario file's), else the scenario file's, the paper drive's, and the row says so.
The tuned gains are then simulated over the whole case for the table
(:func:`tuning_table`): RMSE, ripple, RMS effort, saturated share and whether the drive can
follow them. Everything is seeded and deterministic; the wall times are recorded beside it.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from reports.config.costs import REALIZABLE_COST, batch_costs
from reports.config.realizability import realizability_violation
from reports.control.registry import controller
from reports.control.robots import robot_setup
from reports.control.simulators import make_simulator
from reports.files.tables import col, table

__all__ = ["TUNED_CONTROLLERS", "TUNING_OPTIMIZER", "TUNING_TITLE", "tune_on_robot",
           "tuning_table"]  # fmt: skip

#: The controllers tuned on each robot, in the table's order.
TUNED_CONTROLLERS: tuple[str, ...] = ("t1", "it2", "pd")
#: The optimizer of every tuning here.
TUNING_OPTIMIZER = "cmaes"
#: The title of the record's tuning table.
TUNING_TITLE = (
    "T1, IT2 and the PD tuned on the other robots (CMA-ES, realizable cost, ideal plant, Case I)"
)


def tune_on_robot(name: str, kind: str, made: Any, *, budget: int | None = None) -> dict[str, Any]:
    """Tune controller ``kind`` on robot ``name`` and measure its tuned rollout.

    Parameters
    ----------
    name : str
        A described robot other than the paper's.
    kind : str
        A registered controller.
    made : reports.records.typed.Made
        The scenario configuration (its Case I, tuning settings and realizable cost).
    budget : int, optional
        Cost evaluations (default: the configuration's ``[tuning] budget``).

    Returns
    -------
    dict
        ``robot``, ``controller``, ``gains`` and ``gain_names``, ``cost`` (m), ``budget``,
        ``seed``, ``bounds`` (the cost's parameters) and ``drive_bounds`` (``"robot"`` or
        ``"paper"``), the tuned rollout's ``metrics`` (``{name: value}``), ``realizable``
        (the whole rollout keeps every bound), ``feasible`` and ``wall_time_s``.
    """
    from reports.optimizers import OPTIMIZERS, minimize

    start = time.perf_counter()
    scenarios, tuning = made.scenarios()
    setup = robot_setup(name)
    parameters = setup.cost_parameters(REALIZABLE_COST, tuning.cost_parameters(REALIZABLE_COST))
    scenario = setup.scenario(scenarios["I"])
    simulator = make_simulator(kind, scenario, robot=setup.model)
    OPTIMIZERS[TUNING_OPTIMIZER].require()
    budget = tuning.budget if budget is None else budget
    result = minimize(
        TUNING_OPTIMIZER,
        lambda gains: batch_costs(simulator, gains, REALIZABLE_COST, parameters),
        setup.search_bounds(kind, tuning),
        budget=budget,
        seed=tuning.seed,
        settings=tuning.optimizer_settings(TUNING_OPTIMIZER),
    )
    rollout = simulator.simulate(np.asarray(result.x))
    metrics = {key: float(value) for key, (value, _) in rollout.metrics.items()}
    violation = realizability_violation(
        rollout.metrics, parameters["ripple_limit"], parameters["saturation_limit"],
        parameters["rms_torque_limit"],
    )  # fmt: skip
    return {
        "robot": name,
        "controller": kind,
        "gains": [float(g) for g in result.x],
        "gain_names": list(controller(kind).names(setup.n_joints)),
        "cost": float(result.fun),
        "budget": int(budget),
        "nfev": int(result.nfev),
        "seed": int(tuning.seed),
        "bounds": parameters,
        "drive_bounds": "paper" if setup.drive_limit is None else "robot",
        "effort_unit": setup.effort_unit,
        "feasible": bool(rollout.feasible),
        "metrics": metrics,
        "realizable": bool(rollout.feasible and violation == 0.0),
        "wall_time_s": time.perf_counter() - start,
    }


def _worst(metrics: dict[str, float], prefix: str) -> float:
    values = [v for k, v in metrics.items() if k.startswith(prefix) and k[len(prefix) :].isdigit()]
    return max(values) if values else float("nan")


def tuning_table(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The tuning table, one row per robot and controller (:func:`reports.files.tables.table`).

    Parameters
    ----------
    rows : list of dict
        :func:`tune_on_robot`'s results.
    """
    columns = [
        col("robot", "Robot", None),
        col("controller", "Controller", None),
        col("rmse_cartesian", "RMSE", "m"),
        col("ripple", "Ripple (largest change per period)", "N m or N"),
        col("tau_rms", "RMS effort, worst joint", "N m or N"),
        col("saturated_fraction", "Saturated share", None),
        col("realizable", "Realizable", None),
        col("drive_bounds", "Bounds of", None),
    ]
    body = [
        {
            "robot": r["robot"],
            "controller": controller(r["controller"]).label,
            "rmse_cartesian": r["metrics"]["rmse_cartesian"],
            "ripple": r["metrics"]["chattering_peak_max"],
            "tau_rms": _worst(r["metrics"], "tau_rms_"),
            "saturated_fraction": r["metrics"]["saturated_fraction"],
            "realizable": "yes" if r["realizable"] else "no",
            "drive_bounds": "its drive" if r["drive_bounds"] == "robot" else "the paper's drive",
        }
        for r in rows
    ]
    units = sorted({f"{r['robot']}: {r['effort_unit']}" for r in rows})
    notes = [
        f"Each controller tuned by {TUNING_OPTIMIZER} with the realizable cost "
        f"({REALIZABLE_COST}), one seed, on the ideal plant and Case I on the robot's own "
        "trajectory ([trajectory] of its description), in the search box of its [gains] table; "
        "the rows are the tuned gains simulated over the whole case.",
        "Ripple: the largest change of any joint's effort over one control period; RMS effort: "
        "the worst joint's; saturated share: the share of periods at the drive's limit (none "
        "on the ideal plant). Efforts in N m for revolute actuators, N for prismatic ones: "
        + "; ".join(units)
        + ".",
        "Realizable: the whole tuned rollout keeps the drive's bounds (RMS effort, ripple, "
        "saturated share). 'Its drive': the bounds from the robot's own drive limit in its "
        "description, the ripple limit the same fraction of it as the scenario file's; 'the "
        "paper's drive': the scenario file's bounds applied as they are.",
    ]
    if rows:
        first = rows[0]
        notes.append(f"Budget {first['budget']:,} evaluations, seed {first['seed']}, every row.")
    return table("robots_tuning", TUNING_TITLE, columns, body, notes=notes)
