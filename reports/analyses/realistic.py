"""Under realistic conditions: every controller on every named plant condition, two ways.

Each registered controller is evaluated on each condition of the scenario file
(:mod:`reports.config.conditions`) with two gain vectors: the one tuned on the ideal plant
(``DIR/tune_C.json``: how well a tuning transfers) and the one tuned on the condition
itself (``DIR/conditions/tune_C_K.json``, same optimizer, budget, seed and cost: the best
the controller reaches there). The computed-torque baseline of :mod:`reports.analyses.beyond`
runs beside them with its fixed gains; it reads the true end-effector state, so it shows
what a model-based law does with an exact measurement, under the same drive and plant.

Used by ``it2rrr realistic`` (:mod:`reports.stages.realistic`), which draws and writes them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from model.simulation import computed_torque_law
from reports.analyses.beyond import CT_GAINS, label_of
from reports.config.units import M_TO_MM
from reports.control.laws import GAIN_NAMES, joint_gains, surface_slopes
from reports.control.registry import controller, report_controllers
from reports.control.simulators import make_simulator, scenario_simulator
from reports.files.paths import condition_tune_path, tune_path
from reports.files.tables import col, table
from reports.records.typed import Made, TuneRecord

#: The two ways a controller's gains are obtained for a condition.
TUNED_ON = {"ideal": "the ideal plant", "condition": "the condition itself", "fixed": "fixed"}
#: The metrics kept per run (unit in SI).
RUN_METRICS = {
    "rmse_cartesian": "m",
    "tau_rms": "N m",
    "ripple": "N m",
    "saturated_fraction": "1",
}


def _metrics(result: Any) -> dict[str, float | None]:
    if not result.feasible:
        return {name: None for name in RUN_METRICS}
    m = result.metrics
    return {
        "rmse_cartesian": m["rmse_cartesian"][0],
        "tau_rms": max(m[f"tau_rms_{i}"][0] for i in (1, 2, 3)),
        "ripple": m["chattering_max"][0],
        "saturated_fraction": m["saturated_fraction"][0],
    }


def stiffness(kind: str, gains: Any) -> float | None:
    """Mean small-signal stiffness of the three joints, ``|K_o K_p dFLC/de|`` (N m/rad).

    Parameters
    ----------
    kind : str
        A registered controller.
    gains : sequence of float
        Its tuned vector.
    """
    s_e, _ = surface_slopes(controller(kind).surface(gains))
    k_p, _, k_o = joint_gains(np.asarray(gains, dtype=float)[: len(GAIN_NAMES)])
    return float(np.mean(np.abs(k_o * k_p * s_e)))


def condition_runs(build: Path, conditions: list[str], made: Made) -> list[dict[str, Any]]:
    """Simulate every controller on every condition and case, both ways (see module docs).

    Parameters
    ----------
    build : Path
        The build folder with ``tune_C.json`` and ``conditions/tune_C_K.json``.
    conditions : list of str
        Condition names of ``made``'s scenario file (``ideal`` first, for reference).
    made : Made
        The configuration of the build.

    Returns
    -------
    list of dict
        One per (condition, controller, tuned_on, case): the metrics of
        :data:`RUN_METRICS` (None when infeasible), the gains and, for a fuzzy or linear
        controller, its small-signal stiffness.
    """
    scenarios, _ = made.scenarios()
    runs: list[dict[str, Any]] = []
    for name in conditions:
        condition = made.condition(name)
        for kind in report_controllers():
            sources = {"ideal": TuneRecord.read(tune_path(build, kind), kind).gains}
            if name != "ideal":
                path = condition_tune_path(build, kind, name)
                sources["condition"] = TuneRecord.read(path, kind).gains
            for case, scenario in scenarios.items():
                sim = make_simulator(kind, scenario, condition=condition)
                results = sim.simulate_batch(np.array(list(sources.values())))
                for (tuned_on, gains), result in zip(sources.items(), results, strict=True):
                    runs.append(
                        {
                            "condition": name,
                            "controller": kind,
                            "tuned_on": tuned_on,
                            "case": case,
                            "gains": list(gains),
                            "feasible": result.feasible,
                            "stiffness": stiffness(kind, gains),
                            **_metrics(result),
                        }
                    )
        for case, scenario in scenarios.items():
            sim = scenario_simulator(
                computed_torque_law(sim.model_robot), scenario, condition=condition
            )
            result = sim.simulate(np.array(CT_GAINS))
            runs.append(
                {
                    "condition": name,
                    "controller": "ct",
                    "tuned_on": "fixed",
                    "case": case,
                    "gains": list(CT_GAINS),
                    "feasible": result.feasible,
                    "stiffness": None,
                    **_metrics(result),
                }
            )
    return runs


def _mm(value: float | None) -> float | None:
    return None if value is None else value * M_TO_MM


def _pct(value: float | None) -> float | None:
    return None if value is None else 100.0 * value


def _find(runs: list[dict], **where: Any) -> dict | None:
    return next((r for r in runs if all(r[k] == v for k, v in where.items())), None)


def realistic_table(runs: list[dict], descriptions: dict[str, str]) -> dict[str, Any]:
    """One row per (condition, controller, way): Case I and II RMSE, torque, ripple, saturation.

    Parameters
    ----------
    runs : list of dict
        :func:`condition_runs`.
    descriptions : dict of str to str
        Each condition's description.
    """
    rows = []
    keys = dict.fromkeys((r["condition"], r["controller"], r["tuned_on"]) for r in runs)
    for condition, kind, tuned_on in keys:
        one = _find(runs, condition=condition, controller=kind, tuned_on=tuned_on, case="I")
        two = _find(runs, condition=condition, controller=kind, tuned_on=tuned_on, case="II")
        rows.append(
            {
                "condition": condition,
                "controller": label_of(kind),
                "tuned_on": TUNED_ON[tuned_on],
                "rmse_I": _mm(one["rmse_cartesian"]),
                "rmse_II": _mm(two["rmse_cartesian"]),
                "tau_rms_I": one["tau_rms"],
                "ripple_I": one["ripple"],
                "saturated_I": _pct(one["saturated_fraction"]),
                "saturated_II": _pct(two["saturated_fraction"]),
                "stiffness": one["stiffness"],
            }
        )
    columns = [
        col("condition", "Condition", None),
        col("controller", "Controller", None),
        col("tuned_on", "Tuned on", None),
        col("rmse_I", "RMSE Case I", "mm"),
        col("rmse_II", "RMSE Case II", "mm"),
        col("tau_rms_I", "RMS torque, worst joint, Case I", "N m"),
        col("ripple_I", "Torque ripple per period, worst joint, Case I", "N m"),
        col("saturated_I", "Periods in saturation, Case I", "%"),
        col("saturated_II", "Periods in saturation, Case II", "%"),
        col("stiffness", "Small-signal stiffness |K_o K_p dFLC/de|, mean", "N m/rad"),
    ]
    notes = [f"{name}: {text}." for name, text in descriptions.items()]
    notes.append(
        "'the ideal plant': the gains of the main tuning, evaluated on the condition; "
        "'the condition itself': tuned again on it with the same optimizer, budget, "
        "seed and cost (one seed: the statistics over seeds are the study's)."
    )
    return table(
        "realistic", "Every controller under every plant condition", columns, rows, notes=notes
    )


def _rmse(runs: list[dict], condition: str, kind: str, tuned_on: str) -> float:
    run = _find(runs, condition=condition, controller=kind, tuned_on=tuned_on, case="I")
    return math.inf if run is None or run["rmse_cartesian"] is None else run["rmse_cartesian"]


def verdicts(runs: list[dict]) -> dict[str, str]:
    """One sentence per condition: who wins there (tuned on it), by how much, and why.

    Parameters
    ----------
    runs : list of dict
        :func:`condition_runs`.
    """
    out = {}
    for condition in dict.fromkeys(r["condition"] for r in runs):
        tuned_on = "ideal" if condition == "ideal" else "condition"
        kinds = list(report_controllers())
        scores = {k: _rmse(runs, condition, k, tuned_on) for k in kinds}
        ranked = sorted(scores, key=scores.get)
        best, second = ranked[0], ranked[1]
        run = {
            k: _find(
                runs,
                condition=condition,
                controller=k,
                case="I",
                tuned_on="fixed" if k == "ct" else tuned_on,
            )
            for k in [*kinds, "ct"]
        }

        def describe(k: str, run: dict = run) -> str:
            r = run[k]
            if r is None or r["rmse_cartesian"] is None:
                return f"{label_of(k)} infeasible"
            text = f"{label_of(k)} {_mm(r['rmse_cartesian']):.3g} mm (ripple {r['ripple']:.2g} N m"
            if r["saturated_fraction"]:
                text += f", {_pct(r['saturated_fraction']):.0f} % saturated"
            if r["stiffness"] is not None:
                text += f", stiffness {r['stiffness']:.3g} N m/rad"
            return text + ")"

        if not math.isfinite(scores[best]):
            out[condition] = f"{condition}: every controller is infeasible."
            continue
        ratio = scores[second] / scores[best]
        t1, it2 = scores.get("t1", math.inf), scores.get("it2", math.inf)
        pair = ("IT2 beats T1" if it2 < t1 else "T1 beats IT2") if math.isfinite(t1 + it2) else ""
        if pair:
            gap = abs(t1 - it2) / max(t1, it2) * 100
            pair = f"; {pair} by {gap:.2g} % of the larger RMSE"
        transfer = ""
        if condition != "ideal":
            losses = [
                _rmse(runs, condition, k, "ideal") / scores[k]
                for k in kinds
                if math.isfinite(scores[k]) and scores[k] > 0
            ]
            finite = [v for v in losses if math.isfinite(v)]
            if finite:
                transfer = (
                    f"; the ideal-plant tunings, run here unchanged, have "
                    f"{min(finite):.2g}-{max(finite):.2g} times the RMSE of these"
                )
        out[condition] = (
            f"{condition} (Case I, one seed): {label_of(best)} wins among the tuned "
            f"controllers, with {100 * (1 - 1 / ratio):.2g} % less RMSE than {label_of(second)}"
            f"{pair}{transfer}. "
            "Evidence: "
            + "; ".join(describe(k) for k in ranked)
            + ". For reference, "
            + describe("ct")
            + ", untuned and reading the true end-effector state."
        )
    return out
