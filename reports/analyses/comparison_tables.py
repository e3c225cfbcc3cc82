"""Our tables beyond the paper's numbers, one column (or row) per registered controller.

Torque, robustness, tuning runs, feasibility, gains, small-signal gains, and every fuzzy
controller against the tuned linear baselines.

Same table layout as :mod:`reports.paper.tables`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from reports.config.units import M_TO_MM, RAD_TO_DEG
from reports.control.laws import GAIN_NAMES, SLOPE_STEP, surface_slopes
from reports.control.registry import PAPER_PAIR, controller
from reports.files.io import num
from reports.files.tables import col, table
from reports.paper.data import paper_gains
from reports.paper.tables import improvement, label
from reports.records.build_inputs import CASES, BuildInputs

#: Step of the central difference for the slopes of the normalised surface at the origin.

TORQUE_QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("tau_rms", "RMS torque", "N m"),
    ("tau_peak", "peak |torque|", "N m"),
    ("effort", "effort (integral of tau^2)", "N^2 m^2 s"),
    ("chattering", "chattering (RMS torque change per control period)", "N m"),
)


def _pair_improvement(values: dict[str, float]) -> float:
    first, second = PAPER_PAIR
    return improvement(values[first], values[second])


def torque_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return torque RMS / peak, effort and chattering per case and joint, per controller."""
    rows = []
    for case in CASES:
        for key, name, unit in TORQUE_QUANTITIES:
            for j in (1, 2, 3):
                v = {c: inputs.sim(c, case).metric(f"{key}_{j}") for c in inputs.controllers}
                rows.append(
                    {
                        "case": case,
                        "quantity": name,
                        "key": key,
                        "joint": j,
                        "unit": unit,
                        **v,
                        "improvement_pct": _pair_improvement(v),
                    }
                )
    columns = [col("case", "Case", None), col("quantity", "Quantity", None),
               col("joint", "Joint", None), col("unit", "Unit", None),
               *(col(c, label(c), "see unit") for c in inputs.controllers),
               col("improvement_pct", "Improvement (T1 - IT2) / T1", "%")]  # fmt: skip
    notes = [
        "Controller torques only (the Case II disturbance is not included).",
        "The paper shows torques only as plots (Figs 16 and 21), no numbers.",
    ]
    return table("torque", "Torque, effort and chattering", columns, rows,
                 paper_ref="Figs 16, 21", notes=notes)  # fmt: skip


def deviation_variances(inputs: BuildInputs, name: str) -> dict[str, float]:
    """Return the variance over time of Case II minus Case I, per axis (mm^2) and joint (deg^2)."""
    nominal = inputs.sim(name, "I").arrays
    disturbed = inputs.sim(name, "II").arrays
    n = min(len(nominal["t"]), len(disturbed["t"]))
    dp = (disturbed["p"][:n] - nominal["p"][:n]) * M_TO_MM
    dq = np.angle(np.exp(1j * (disturbed["theta_a"][:n] - nominal["theta_a"][:n]))) * RAD_TO_DEG
    out = {"x": float(np.var(dp[:, 0])), "y": float(np.var(dp[:, 1]))}
    out.update({f"theta_{j + 1}": float(np.var(dq[:, j])) for j in range(3)})
    out["cartesian_total"] = out["x"] + out["y"]
    out["joint_total"] = sum(out[f"theta_{j}"] for j in (1, 2, 3))
    return out


def robustness_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return the paper's robustness measure: variance of (disturbed - nominal), per controller."""
    var = {c: deviation_variances(inputs, c) for c in inputs.controllers}
    units = {"x": "mm^2", "y": "mm^2", "cartesian_total": "mm^2"}
    rows = []
    for key in var[inputs.controllers[0]]:
        v = {c: var[c][key] for c in inputs.controllers}
        rows.append(
            {
                "quantity": key,
                "unit": units.get(key, "deg^2"),
                **v,
                "improvement_pct": _pair_improvement(v),
            }
        )
    columns = [col("quantity", "Deviation of", None), col("unit", "Unit", None),
               *(col(c, f"{label(c)} variance", "see unit") for c in inputs.controllers),
               col("improvement_pct", "Improvement (T1 - IT2) / T1", "%")]  # fmt: skip
    notes = [
        "Variance over time of the Case II response minus the Case I response of the same "
        "controller (same gains): the paper's robustness measure, which it describes but "
        "never reports as a number. A smaller variance = more robust."
    ]
    return table("robustness", "Robustness to the disturbance", columns, rows,
                 paper_ref="Case II text", notes=notes)  # fmt: skip


def tuning_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return the tuning summary: final cost, evaluations, iterations, failures, wall time."""
    rows = []
    for c in inputs.controllers:
        t = inputs.tune[c]
        rows.append({"controller": label(c), "optimizer": t.optimizer,
                     "cost": num(t.cost) * M_TO_MM, "cost_name": t.cost_name, "nfev": t.nfev,
                     "nit": t.nit, "n_failed": t.n_failed, "seed": t.seed,
                     "wall_time_s": t.wall_time_s})  # fmt: skip
    columns = [col("controller", "Controller", None), col("optimizer", "Optimizer", None),
               col("cost_name", "Cost", None), col("cost", "Final cost", "mm"),
               col("nfev", "Evaluations", "-"), col("nit", "Iterations", "-"),
               col("n_failed", "Failed evaluations", "-"), col("seed", "Seed", "-"),
               col("wall_time_s", "Wall time", "s")]  # fmt: skip
    return table(
        "tuning",
        "Tuning runs",
        columns,
        rows,
        paper_ref=None,
        notes=["The paper reports neither its cost value, evaluations nor run time."],
    )


def _runs(inputs: BuildInputs) -> list[tuple[dict[str, Any], Any]]:
    """Every simulation, ours and (when run) with the paper's gains, with its row keys."""
    sources = [("ours (tuned)", inputs)]
    with_paper = inputs.with_paper_gains()
    if with_paper is not None:
        sources.append(("paper (Tables 3-4)", with_paper))
    return [
        ({"gains": name, "controller": label(c), "case": k}, source.sim(c, k))
        for name, source in sources
        for c in source.controllers
        for k in CASES
    ]


#: The columns that name a simulation in the tables of :func:`_runs`.
RUN_COLUMNS = [
    col("gains", "Gains", None),
    col("controller", "Controller", None),
    col("case", "Case", None),
    col("feasible", "Feasible", None),
]


def feasibility_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return whether each simulation stayed feasible (and why not)."""
    rows = [
        {**keys, "feasible": bool(run.record.feasible), "reason": run.record.reason,
         "wall_time_s": run.record.wall_time_s}
        for keys, run in _runs(inputs)
    ]  # fmt: skip
    columns = [*RUN_COLUMNS, col("reason", "Reason", None), col("wall_time_s", "Wall time", "s")]
    return table("feasibility", "Simulations", columns, rows)


def summary(run: Any) -> dict[str, Any]:
    """Return the headline numbers of one simulation (mm, deg, N m), for comparisons."""
    return {
        "feasible": bool(run.record.feasible),
        "rmse_x": run.metric("rmse_x") * M_TO_MM,
        "rmse_y": run.metric("rmse_y") * M_TO_MM,
        "rmse_cartesian": run.metric("rmse_cartesian") * M_TO_MM,
        "rmse_joint": run.metric("rmse_joint") * RAD_TO_DEG,
        "effort": sum(run.metric(f"effort_{j}") for j in (1, 2, 3)),
        "tau_peak": max(run.metric(f"tau_peak_{j}") for j in (1, 2, 3)),
        "chattering": run.metric("chattering_max"),
    }


SUMMARY_COLUMNS = [col("rmse_x", "RMSE x", "mm"), col("rmse_y", "RMSE y", "mm"),
                   col("rmse_cartesian", "RMSE combined", "mm"),
                   col("rmse_joint", "Joint RMSE combined", "deg"),
                   col("effort", "Effort, sum of joints", "N^2 m^2 s"),
                   col("tau_peak", "Peak |torque|, largest joint", "N m"),
                   col("chattering", "Chattering, largest joint", "N m")]  # fmt: skip


def gains_comparison_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return our model under our tuned gains beside our model under the paper's own gains."""
    rows = [{**keys, **summary(run)} for keys, run in _runs(inputs)]
    columns = [*RUN_COLUMNS, *SUMMARY_COLUMNS]
    notes = [
        "'paper' rows: the paper's own tuned gains (its Tables 3-4) simulated on our model, "
        "without any tuning; they show whether the paper's ranking depends on its gains "
        "rather than on the type of the fuzzy sets."
    ]
    if inputs.with_paper_gains() is None:
        notes.append("The paper-gain simulations were not run in this build.")
    return table("gains_comparison", "Our model with our gains and with the paper's gains",
                 columns, rows, paper_ref="Tables 3-4", notes=notes)  # fmt: skip


def baseline_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return every non-baseline controller against every tuned baseline (the linear PD)."""
    baselines = [c for c in inputs.controllers if controller(c).baseline]
    others = [c for c in inputs.controllers if not controller(c).baseline]
    rows = []
    for k in CASES:
        for c in others:
            for b in baselines:
                ours, base = summary(inputs.sim(c, k)), summary(inputs.sim(b, k))
                a, z = ours["rmse_cartesian"], base["rmse_cartesian"]
                ok = ours["feasible"] and base["feasible"] and math.isfinite(a + z)
                rows.append({"case": k, "controller": label(c), "baseline": label(b),
                             "rmse": a, "rmse_baseline": z,
                             "ratio": a / z if ok and z > 0 else None,
                             "beats_baseline": bool(a < z) if ok else None,
                             "chattering": ours["chattering"],
                             "chattering_baseline": base["chattering"]})  # fmt: skip
    columns = [
        col("case", "Case", None),
        col("controller", "Controller", None),
        col("baseline", "Baseline", None),
        col("rmse", "Controller RMSE", "mm"),
        col("rmse_baseline", "Baseline RMSE", "mm"),
        col("ratio", "RMSE ratio, controller / baseline", "-"),
        col("beats_baseline", "Lower RMSE than the baseline", None),
        col("chattering", "Controller chattering, largest joint", "N m"),
        col("chattering_baseline", "Baseline chattering, largest joint", "N m"),
    ]
    notes = [
        "Each baseline is tuned like the fuzzy controllers: same gain structure, box, "
        "cost, optimizer, budget and seed, on Case I."
    ]
    return table("baselines", "Does a fuzzy controller beat a tuned linear PD?", columns, rows,
                 notes=notes)  # fmt: skip


# --------------------------------------------------------------------------- small signal
def small_signal_table(paper: dict[str, Any], inputs: BuildInputs,
                       surfaces: dict[str, Any]) -> dict[str, Any]:  # fmt: skip
    """Return each controller's small-signal gains at the origin, our gains and the paper's."""
    rows = []
    for c in inputs.controllers:
        s_e, s_de = surface_slopes(surfaces[c])
        sources = {"ours": inputs.tune[c].gains}
        if controller(c).paper_table:
            sources["paper"] = tuple(paper_gains(c, paper))
        for source, gains in sources.items():
            g = dict(zip(GAIN_NAMES, gains[: len(GAIN_NAMES)], strict=True))
            for j in (1, 2, 3):
                kp, kd, ko = g[f"K_p{j}"], g[f"K_d{j}"], g[f"K_o{j}"]
                rows.append({
                    "controller": label(c), "gains": source, "joint": j,
                    "flc_slope_e": s_e, "flc_slope_de": s_de,
                    "kp_small_signal": ko * kp * s_e, "kd_small_signal": ko * kd * s_de,
                    "saturation_error_deg": RAD_TO_DEG / kp if kp > 0 else math.inf,
                    "saturation_rate_deg_s": RAD_TO_DEG / kd if kd > 0 else math.inf,
                    "max_torque": ko, "ko_unit_slope": ko * abs(s_e)})  # fmt: skip
    columns = [col("controller", "Controller", None), col("gains", "Gains", None),
               col("joint", "Joint", None), col("flc_slope_e", "dFLC/de (0,0)", "-"),
               col("flc_slope_de", "dFLC/dde (0,0)", "-"),
               col("kp_small_signal", "K_o K_p dFLC/de", "N m/rad"),
               col("kd_small_signal", "K_o K_d dFLC/dde", "N m s/rad"),
               col("saturation_error_deg", "Error that saturates the input, 1/K_p", "deg"),
               col("saturation_rate_deg_s", "Rate that saturates the input, 1/K_d", "deg/s"),
               col("max_torque", "Largest torque, K_o", "N m"),
               col("ko_unit_slope", "Output gain normalised to a unit slope, K_o |dFLC/de|",
                   "N m")]  # fmt: skip
    notes = [
        "Slopes of the normalised surface at the origin by central differences "
        f"(step {SLOPE_STEP:g}); near zero error each controller acts as a PD with these "
        "gains. Table 1 decreases in e, so the slopes are negative; the simulation feeds "
        "the FLC measured - desired, so the loop stiffness is |K_o K_p dFLC/de|. The "
        "linear PD's map is -sat(x + y) in the same convention: slopes -1.",
        "'paper' rows: the paper's Tables 3-4 gains on our controllers.",
        "Equal stiffness: T1's surface is steeper at the origin than IT2's, so under the same "
        "gain box it gets more stiffness for the same K_o. The last column is the output gain "
        "of the same controller with its surface scaled to a unit slope (the registered "
        "variants t1_unit and it2_unit tune on that footing: it2rrr tune --controller t1_unit).",
    ]
    return table("small_signal", "Small-signal gains near the origin", columns, rows,
                 notes=notes)  # fmt: skip
