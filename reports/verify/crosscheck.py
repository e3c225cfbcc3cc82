"""The record of the check against Pinocchio, and its table and sentence for the report.

:func:`crosscheck_record` runs :func:`reports.verify.pinocchio_check.crosscheck` on every robot
of :data:`reports.verify.pinocchio_check.ROBOTS`, or says why it could not run (``ran: false``,
when ``pin`` is missing): nothing is measured, nothing is made up.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from model import Robot3RRR, RobotParameters
from reports.files.tables import col, table
from reports.verify.pinocchio_check import (
    ACCELERATION_FLOOR,
    AGREEMENT_TOLERANCE,
    DEFAULT_SEED,
    DEFAULT_STATES,
    MAX_SPEED,
    MAX_TORQUE,
    MIN_SIN_MARGIN,
    ROBOTS,
    SAMPLE_BOX,
    crosscheck,
)
from reports.verify.pinocchio_model import import_pinocchio

__all__ = ["TITLE", "crosscheck_record", "crosscheck_table", "crosscheck_summary"]

#: Title of the result table.
TITLE = "Reduced forward dynamics against Pinocchio's constrained dynamics"


def _parameters(params: RobotParameters) -> dict[str, Any]:
    """The constructor fields of ``params`` (SI units, as in :mod:`model.parameters`)."""
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params) if f.init}


def crosscheck_record(n_states: int = DEFAULT_STATES, seed: int = DEFAULT_SEED) -> dict[str, Any]:
    """Run the check on every robot of :data:`ROBOTS`, or say why it could not run.

    Parameters
    ----------
    n_states : int
        States per robot, >= 1.
    seed : int
        Their seed, >= 0 (the same states for the same seed and robot).

    Returns
    -------
    dict
        ``ran`` (bool) and ``reason`` (str, when not run; then nothing is measured). When run:
        per robot its parameters and :class:`reports.verify.pinocchio_check.CrosscheckResult`; the
        worst relative and absolute (m/s^2) errors over all robots; ``agrees`` (worst
        relative error <= :data:`AGREEMENT_TOLERANCE`, false for NaN); Pinocchio's version.
    """
    from reports.files.provenance import git_commit, package_versions

    record: dict[str, Any] = {
        "check": TITLE,
        "n_states": n_states,
        "seed": seed,
        "git_commit": git_commit(),
        "versions": package_versions(("casadi", "numpy", "pin")),
    }
    try:
        pin = import_pinocchio()
    except ImportError as error:
        return {"ran": False, "reason": f"pinocchio cannot be imported ({error})", **record}
    robots = []
    for name, params in ROBOTS.items():
        result = crosscheck(Robot3RRR(params), n_states=n_states, seed=seed)
        robots.append({"name": name, "parameters": _parameters(params),
                       **dataclasses.asdict(result)})  # fmt: skip
    worst = max((r["worst_relative_error"] for r in robots), key=_nan_first)
    return {
        "ran": True,
        "reason": None,
        **record,
        "pinocchio_version": pin.__version__,
        "acceleration_floor_m_s2": ACCELERATION_FLOOR,
        "agreement_tolerance": AGREEMENT_TOLERANCE,
        "sampling": {
            "box_m": SAMPLE_BOX,
            "min_sin_margin": MIN_SIN_MARGIN,
            "max_speed_m_s": MAX_SPEED,
            "max_torque_N_m": MAX_TORQUE,
        },
        "worst_relative_error": worst,
        "worst_absolute_error_m_s2": max(
            (r["worst_absolute_error"] for r in robots), key=_nan_first
        ),
        "agrees": bool(worst <= AGREEMENT_TOLERANCE),  # false for NaN
        "robots": robots,
    }


def _nan_first(value: float) -> float:
    """Sort key under which NaN is the largest error: a failed comparison is never hidden."""
    return math.inf if math.isnan(value) else value


def crosscheck_table(record: dict[str, Any]) -> dict[str, Any]:
    """Return the check as a result table (:func:`reports.paper.tables.table`), a row per robot.

    Parameters
    ----------
    record : dict
        As :func:`crosscheck_record` returns it or as read back from its JSON; one with
        ``ran`` false gives no rows and a note saying why.
    """
    columns = [
        col("robot", "Robot", None),
        col("n_states", "States", None),
        col("worst_relative_error", "Worst relative error of a", None),
        col("worst_absolute_error", "Worst absolute error of a", "m/s^2"),
        col("worst_mass_matrix_error", "Worst relative error of M", None),
        col("worst_closure_residual", "Loop-closure residual in Pinocchio", "m/s^2"),
    ]
    if not record.get("ran"):
        notes = [f"Not run: {record.get('reason')}."]
        return table("crosscheck", TITLE, columns, [], notes=notes)
    rows = [{"robot": r["name"], **{c["key"]: r[c["key"]] for c in columns[1:]}}
            for r in record["robots"]]  # fmt: skip
    sampling = record["sampling"]
    notes = [
        f"Pinocchio {record['pinocchio_version']}: three serial chains joined at the end "
        "effector by two point (CONTACT_3D) loop-closure constraints, solved by "
        "pinocchio.constraintDynamics; the end-effector mass sits on chain 1's tip.",
        f"a is the end-effector acceleration; relative error |a_ours - a_pin| / "
        f"max(|a_pin|, {record['acceleration_floor_m_s2']:g} m/s^2). M is the task-space mass "
        "matrix, relative error in the Frobenius norm.",
        f"States seeded with {record['seed']}: positions in the box {sampling['box_m']} m with "
        f"singularity margin >= {sampling['min_sin_margin']:g}, |v| <= "
        f"{sampling['max_speed_m_s']:g} m/s, |tau_i| <= {sampling['max_torque_N_m']:g} N m.",
    ]
    return table("crosscheck", TITLE, columns, rows, notes=notes)


def crosscheck_summary(record: dict[str, Any]) -> str:
    """Return one sentence for the report page: what the check found, or why it did not run.

    Parameters
    ----------
    record : dict
        As :func:`crosscheck_record` returns it or as read back from its JSON.
    """
    if not record.get("ran"):
        return f"The check against Pinocchio was not run: {record.get('reason')}."
    worst = record["worst_relative_error"]  # None once read back from JSON when it was NaN
    worst_text = f"{worst:.1e}" if worst is not None and math.isfinite(worst) else "NaN"
    verdict = "agrees with" if record.get("agrees") else "does NOT agree with"
    return (
        f"Our reduced forward dynamics {verdict} the constrained dynamics of Pinocchio "
        f"{record['pinocchio_version']} on {record['n_states']} seeded states of each of "
        f"{len(record['robots'])} robots: worst relative error of the end-effector "
        f"acceleration {worst_text} (tolerance {record['agreement_tolerance']:g})."
    )
