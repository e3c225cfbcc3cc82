"""``it2rrr tables``: every number of the report, ours beside the paper's, in ``results.json``.

Reads the tune and simulate outputs of a build folder and the paper's published numbers
(``reports/paper_data.json``), and writes ``DIR/results.json``: the paper's Tables 2-8 with
our values beside theirs, torque / effort / chattering, the robustness measure, the
paper's claims each decided on our numbers (with the evidence), the assumptions we made
where the paper is silent, the inconsistencies found in the paper, and provenance.

Units: ours are SI underneath; the RMSE tables show ours in mm and degrees because that
is our *interpretation* of the paper's unit-less Tables 5-8 (see ``units_interpretation``).
Improvements are computed the paper's way, ``(T1 - IT2) / T1 * 100``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reports.stages.provenance import (
    CASES,
    CONTROLLERS,
    GAIN_NAMES,
    LABELS,
    REPO_ROOT,
    BuildInputs,
    load_build,
    load_paper_data,
    provenance,
    read_json,
    write_json_atomic,
)

SCHEMA_VERSION = 1
M_TO_MM = 1e3
RAD_TO_DEG = 180.0 / math.pi
#: Relative tolerance (of the bound range) within which a tuned gain "sits on a bound".
BOUND_TOL = 1e-3
#: Relative tolerance (of the bound range) within which a tuned gain is "near a bound".
NEAR_BOUND_TOL = 1e-2
#: Step of the central difference for the slopes of the fuzzy surface at the origin.
SLOPE_STEP = 1e-5
#: Printed and recomputed improvements further apart than this (percentage points) are flagged.
IMPROVEMENT_TOL_PP = 0.05

UNITS_INTERPRETATION = (
    "The paper prints no unit in Tables 5-8. Read as metres and radians, its Cartesian RMSE "
    "values (up to 0.59) would exceed the 0.07 m side of the square several times over, "
    "so we read them as millimetres and its joint RMSE values as degrees. This is our "
    "interpretation, not something the paper states; our own values are computed in SI "
    "and shown in mm and degrees."
)


# --------------------------------------------------------------------------- small helpers
def improvement(t1: float, it2: float) -> float:
    """Return the paper's improvement ``(t1 - it2) / t1 * 100`` (NaN when undefined)."""
    if not (math.isfinite(t1) and math.isfinite(it2)) or t1 == 0.0:
        return math.nan
    return (t1 - it2) / t1 * 100.0


def col(key: str, label: str, unit: str | None) -> dict[str, Any]:
    """Return one column description of a result table."""
    return {"key": key, "label": label, "unit": unit}


def table(table_id: str, title: str, columns: list[dict[str, Any]], rows: list[dict[str, Any]],
          *, paper_ref: str | None = None, notes: Sequence[str] = (), **extra: Any
          ) -> dict[str, Any]:
    """Return a result table: columns with units, rows keyed by column key, notes."""
    return {"id": table_id, "title": title, "paper_ref": paper_ref, "columns": columns,
            "rows": rows, "notes": list(notes), **extra}


def _is_true(values: Sequence[bool | None]) -> bool:
    return all(v is True for v in values)


def num(value: Any) -> float:
    """Return ``value`` as a float, NaN for None (JSON null) or anything non-numeric."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _finite(*values: float) -> bool:
    return all(isinstance(v, int | float) and math.isfinite(v) for v in values)


# --------------------------------------------------------------------------- Table 2
def table2(paper: dict[str, Any], inputs: BuildInputs) -> dict[str, Any]:
    """Return the SSO settings: the paper's Table 2 beside ours, per controller."""
    ours: dict[str, dict[str, Any]] = {}
    for c in CONTROLLERS:
        tune = inputs.tune[c]
        s = tune.get("settings", {})
        low, high = s.get("bounds", [math.nan, math.nan])
        ours[c] = {"n_spiders": s.get("n_spiders"), "dimension": len(tune["gains"]),
                   "upper_bound": high, "lower_bound": low, "n_iterations": s.get("n_iterations"),
                   "pf": s.get("pf"), "seed": tune.get("seed")}
    rows = [{"parameter": r["parameter_printed"], "key": r["key"], "paper": r["value"],
             **{f"ours_{c}": ours[c][r["key"]] for c in CONTROLLERS}}
            for r in paper["table2"]["rows"]]
    rows += [{"parameter": name, "key": key, "paper": None,
              **{f"ours_{c}": ours[c][key] for c in CONTROLLERS}}
             for name, key in (("Female attraction probability PF", "pf"),
                               ("Random seed", "seed"))]
    quick = any(r["paper"] is not None and any(r[f"ours_{c}"] != r["paper"] for c in CONTROLLERS)
                for r in rows)
    notes = ["The paper gives no PF and no seed (null)."]
    if quick:
        notes.append("Our settings differ from the paper's (a reduced budget such as "
                     "make report QUICK=1, or a changed configuration): the tuned gains are not "
                     "those of the paper's 30 spiders x 30 iterations.")
    columns = [col("parameter", "Parameter", None), col("paper", "Paper", "-"),
               *(col(f"ours_{c}", f"Ours ({LABELS[c]})", "-") for c in CONTROLLERS)]
    return table("table2", paper["table2"]["title"], columns, rows, paper_ref="Table 2",
                 notes=notes, reduced_budget=quick)


# --------------------------------------------------------------------------- Tables 3 and 4
GAIN_UNITS: dict[str, str] = {"p": "1/rad", "d": "s/rad", "o": "N m"}


def gains_at_bounds(gains: Sequence[float], bounds: Sequence[float]) -> dict[str, str]:
    """Return the gains on (or near) an SSO bound.

    Returns
    -------
    dict
        ``{gain name: "lower" | "upper" | "near lower" | "near upper"}``: on a bound means
        within :data:`BOUND_TOL`, near within :data:`NEAR_BOUND_TOL`, of the bound range.
    """
    low, high = float(bounds[0]), float(bounds[1])
    span = high - low
    out: dict[str, str] = {}
    for name, g in zip(GAIN_NAMES, gains, strict=True):
        for tol, prefix in ((BOUND_TOL * span, ""), (NEAR_BOUND_TOL * span, "near ")):
            if g <= low + tol:
                out[name] = f"{prefix}lower"
                break
            if g >= high - tol:
                out[name] = f"{prefix}upper"
                break
    return out


def gains_table(number: int, paper: dict[str, Any], inputs: BuildInputs, controller: str
                ) -> dict[str, Any]:
    """Return Table 3 (T1) or Table 4 (IT2): tuned gains, ours beside the paper's."""
    printed = paper[f"table{number}"]
    tune = inputs.tune[controller]
    ours = dict(zip(tune.get("gain_names", GAIN_NAMES), tune["gains"], strict=True))
    bounds = tune.get("settings", {}).get("bounds", [0.01, 50.0])
    on_bound = gains_at_bounds([ours[n] for n in GAIN_NAMES], bounds)
    rows = [{"description": r["description"], "symbol": r["key"],
             "symbol_printed": r["symbol_printed"], "unit_ours": GAIN_UNITS[r["key"][2]],
             "paper": r["value"], "ours": ours[r["key"]], "on_bound": on_bound.get(r["key"])}
            for r in printed["rows"]]
    columns = [col("description", "Gain", None), col("symbol", "Symbol", None),
               col("paper", "Paper", "as printed (none)"), col("ours", "Ours", "see unit_ours"),
               col("unit_ours", "Our unit", None), col("on_bound", "On SSO bound", None)]
    notes = [f"Our gains: SSO on Case I, cost {tune.get('cost_name')} = "
             f"{num(tune.get('cost')) * M_TO_MM:.4g} mm, seed {tune.get('seed')}.",
             "The FLC inputs are K_p e and K_d de with e in rad and de in rad/s, so we read "
             "K_p in 1/rad, K_d in s/rad and K_o in N m; the paper prints no units.",
             f"'On SSO bound': within {BOUND_TOL:g} x (upper - lower) of a bound of "
             f"{list(bounds)}; 'near': within {NEAR_BOUND_TOL:g} x (upper - lower)."]
    return table(f"table{number}", printed["title"], columns, rows,
                 paper_ref=f"Table {number}", notes=notes, controller=controller)


# --------------------------------------------------------------------------- Tables 5-8
RMSE_SPACES: dict[str, dict[str, Any]] = {
    "cartesian": {"metric": {"x": "rmse_x", "y": "rmse_y", "combined": "rmse_cartesian"},
                  "scale": M_TO_MM, "unit": "mm", "si": "m"},
    "joint": {"metric": {"theta_1": "rmse_theta_1", "theta_2": "rmse_theta_2",
                         "theta_3": "rmse_theta_3", "combined": "rmse_joint"},
              "scale": RAD_TO_DEG, "unit": "deg", "si": "rad"},
}


def rmse_table(number: int, paper: dict[str, Any], inputs: BuildInputs) -> dict[str, Any]:
    """Return one of the RMSE Tables 5-8, ours (mm or deg) beside the paper's (as printed)."""
    printed = paper[f"table{number}"]
    space, case = printed["space"], printed["case"]
    spec = RMSE_SPACES[space]
    printed_rows = {r["key"]: r for r in printed["rows"]}
    rows = []
    for key, metric in spec["metric"].items():
        si = {c: inputs.sim(c, case).metric(metric) for c in CONTROLLERS}
        ours = {c: si[c] * spec["scale"] for c in CONTROLLERS}
        p = printed_rows.get(key)
        rows.append({
            "quantity": p["label_printed"] if p else f"{key} (not in the paper)",
            "key": key,
            "paper_t1": p["t1"] if p else None,
            "paper_it2": p["it2"] if p else None,
            "paper_improvement_printed_pct": p["improvement_pct"] if p else None,
            "paper_improvement_recomputed_pct": improvement(p["t1"], p["it2"]) if p else None,
            "ours_t1": ours["t1"], "ours_it2": ours["it2"],
            "ours_improvement_pct": improvement(ours["t1"], ours["it2"]),
            "ours_t1_si": si["t1"], "ours_it2_si": si["it2"],
        })
    u, si_unit = spec["unit"], spec["si"]
    columns = [col("quantity", "Error", None),
               col("paper_t1", "Paper T1", "as printed (none)"),
               col("paper_it2", "Paper IT2", "as printed (none)"),
               col("paper_improvement_printed_pct", "Paper improvement, printed", "%"),
               col("paper_improvement_recomputed_pct", "Paper improvement, recomputed", "%"),
               col("ours_t1", "Ours T1", u), col("ours_it2", "Ours IT2", u),
               col("ours_improvement_pct", "Ours improvement", "%"),
               col("ours_t1_si", "Ours T1 (SI)", si_unit),
               col("ours_it2_si", "Ours IT2 (SI)", si_unit)]
    notes = [f"Ours in {u}: our interpretation of the paper's unit-less values (see "
             "units_interpretation).",
             "Improvement = (T1 - IT2) / T1 x 100, as the paper computes it; 'recomputed' "
             "applies that formula to the paper's own printed RMSE values."]
    return table(f"table{number}", printed["title"], columns, rows,
                 paper_ref=f"Table {number}", notes=notes, case=case, space=space)


# --------------------------------------------------------------------------- torque, robustness
TORQUE_QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("tau_rms", "RMS torque", "N m"),
    ("tau_peak", "peak |torque|", "N m"),
    ("effort", "effort (integral of tau^2)", "N^2 m^2 s"),
    ("chattering", "chattering (RMS torque change per control period)", "N m"),
)


def torque_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return torque RMS / peak, effort and chattering per case and joint, T1 beside IT2."""
    rows = []
    for case in CASES:
        for key, label, unit in TORQUE_QUANTITIES:
            for j in (1, 2, 3):
                v = {c: inputs.sim(c, case).metric(f"{key}_{j}") for c in CONTROLLERS}
                rows.append({"case": case, "quantity": label, "key": key, "joint": j,
                             "unit": unit, "t1": v["t1"], "it2": v["it2"],
                             "improvement_pct": improvement(v["t1"], v["it2"])})
    columns = [col("case", "Case", None), col("quantity", "Quantity", None),
               col("joint", "Joint", None), col("unit", "Unit", None),
               col("t1", "T1", "see unit"), col("it2", "IT2", "see unit"),
               col("improvement_pct", "Improvement (T1 - IT2) / T1", "%")]
    notes = ["Controller torques only (the Case II disturbance is not included).",
             "The paper shows torques only as plots (Figs 16 and 21), no numbers."]
    return table("torque", "Torque, effort and chattering", columns, rows,
                 paper_ref="Figs 16, 21", notes=notes)


def deviation_variances(inputs: BuildInputs, controller: str) -> dict[str, float]:
    """Return the variance over time of Case II minus Case I, per axis (mm^2) and joint (deg^2)."""
    nominal = inputs.sim(controller, "I").arrays
    disturbed = inputs.sim(controller, "II").arrays
    n = min(len(nominal["t"]), len(disturbed["t"]))
    dp = (disturbed["p"][:n] - nominal["p"][:n]) * M_TO_MM
    dq = np.angle(np.exp(1j * (disturbed["theta_a"][:n] - nominal["theta_a"][:n]))) * RAD_TO_DEG
    out = {"x": float(np.var(dp[:, 0])), "y": float(np.var(dp[:, 1]))}
    out.update({f"theta_{j + 1}": float(np.var(dq[:, j])) for j in range(3)})
    out["cartesian_total"] = out["x"] + out["y"]
    out["joint_total"] = sum(out[f"theta_{j}"] for j in (1, 2, 3))
    return out


def robustness_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return the paper's robustness measure: variance of (disturbed - nominal), T1 vs IT2."""
    var = {c: deviation_variances(inputs, c) for c in CONTROLLERS}
    units = {"x": "mm^2", "y": "mm^2", "cartesian_total": "mm^2"}
    rows = [{"quantity": key, "unit": units.get(key, "deg^2"), "t1": var["t1"][key],
             "it2": var["it2"][key], "improvement_pct": improvement(var["t1"][key],
                                                                    var["it2"][key])}
            for key in var["t1"]]
    columns = [col("quantity", "Deviation of", None), col("unit", "Unit", None),
               col("t1", "T1 variance", "see unit"), col("it2", "IT2 variance", "see unit"),
               col("improvement_pct", "Improvement (T1 - IT2) / T1", "%")]
    notes = ["Variance over time of the Case II response minus the Case I response of the same "
             "controller (same gains): the paper's robustness measure, which it describes but "
             "never reports as a number. A smaller variance = more robust."]
    return table("robustness", "Robustness to the disturbance", columns, rows,
                 paper_ref="Case II text", notes=notes)


def tuning_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return the tuning summary: final cost, evaluations, iterations, failures, wall time."""
    rows = []
    for c in CONTROLLERS:
        t = inputs.tune[c]
        rows.append({"controller": LABELS[c], "cost": num(t.get("cost")) * M_TO_MM,
                     "cost_name": t.get("cost_name"), "nfev": t.get("nfev"),
                     "nit": t.get("nit"), "n_failed": t.get("n_failed"), "seed": t.get("seed"),
                     "wall_time_s": t.get("wall_time_s")})
    columns = [col("controller", "Controller", None), col("cost_name", "Cost", None),
               col("cost", "Final cost", "mm"), col("nfev", "Evaluations", "-"),
               col("nit", "Iterations", "-"), col("n_failed", "Failed evaluations", "-"),
               col("seed", "Seed", "-"), col("wall_time_s", "Wall time", "s")]
    return table("tuning", "SSO tuning runs", columns, rows, paper_ref=None,
                 notes=["The paper reports neither its cost value, evaluations nor run time."])


def feasibility_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return whether each simulation stayed feasible (and why not)."""
    runs = [("ours (SSO)", inputs.sims), ("paper (Tables 3-4)", inputs.paper_sims)]
    rows = [{"gains": label, "controller": LABELS[c], "case": k,
             "feasible": bool(sims[(c, k)].info.get("feasible", False)),
             "reason": sims[(c, k)].info.get("reason"),
             "wall_time_s": sims[(c, k)].info.get("wall_time_s")}
            for label, sims in runs for c in CONTROLLERS for k in CASES if (c, k) in sims]
    columns = [col("gains", "Gains", None), col("controller", "Controller", None),
               col("case", "Case", None),
               col("feasible", "Feasible", None), col("reason", "Reason", None),
               col("wall_time_s", "Wall time", "s")]
    return table("feasibility", "Simulations", columns, rows)


def gains_comparison_table(inputs: BuildInputs) -> dict[str, Any]:
    """Return our model under our SSO gains beside our model under the paper's own gains."""
    sources = [("ours (SSO)", inputs)]
    with_paper = inputs.with_paper_gains()
    if with_paper is not None:
        sources.append(("paper (Tables 3-4)", with_paper))
    rows = []
    for label, source in sources:
        for c in CONTROLLERS:
            for k in CASES:
                run = source.sim(c, k)
                rows.append({
                    "gains": label, "controller": LABELS[c], "case": k,
                    "feasible": bool(run.info.get("feasible", False)),
                    "rmse_x": run.metric("rmse_x") * M_TO_MM,
                    "rmse_y": run.metric("rmse_y") * M_TO_MM,
                    "rmse_cartesian": run.metric("rmse_cartesian") * M_TO_MM,
                    "rmse_joint": run.metric("rmse_joint") * RAD_TO_DEG,
                    "effort": sum(run.metric(f"effort_{j}") for j in (1, 2, 3)),
                    "tau_peak": max(run.metric(f"tau_peak_{j}") for j in (1, 2, 3)),
                    "chattering": max(run.metric(f"chattering_{j}") for j in (1, 2, 3)),
                })
    columns = [col("gains", "Gains", None), col("controller", "Controller", None),
               col("case", "Case", None), col("feasible", "Feasible", None),
               col("rmse_x", "RMSE x", "mm"), col("rmse_y", "RMSE y", "mm"),
               col("rmse_cartesian", "RMSE combined", "mm"),
               col("rmse_joint", "Joint RMSE combined", "deg"),
               col("effort", "Effort, sum of joints", "N^2 m^2 s"),
               col("tau_peak", "Peak |torque|, largest joint", "N m"),
               col("chattering", "Chattering, largest joint", "N m")]
    notes = ["'paper' rows: the paper's own tuned gains (its Tables 3-4) simulated on our model, "
             "without any tuning; they show whether the paper's ranking depends on its gains "
             "rather than on the type of the fuzzy sets."]
    if with_paper is None:
        notes.append("The paper-gain simulations were not run in this build.")
    return table("gains_comparison", "Our model with our gains and with the paper's gains",
                 columns, rows, paper_ref="Tables 3-4", notes=notes)


def paper_gain_tables(paper: dict[str, Any], inputs: BuildInputs
                      ) -> dict[str, dict[str, Any]] | None:
    """Return Tables 5-8, torque and robustness recomputed with the paper's gains (or None)."""
    with_paper = inputs.with_paper_gains()
    if with_paper is None:
        return None
    return {**{f"table{n}": rmse_table(n, paper, with_paper) for n in (5, 6, 7, 8)},
            "torque": torque_table(with_paper), "robustness": robustness_table(with_paper)}


# --------------------------------------------------------------------------- evidence
def flc_slopes(controller: Callable[[Any, Any], Any], h: float = SLOPE_STEP
               ) -> tuple[float, float]:
    """Return (dFLC/de, dFLC/dde) at the origin by central differences on the normalised FLC."""
    def u(e: float, de: float) -> float:
        return float(np.asarray(controller(np.array([e]), np.array([de])), dtype=float).ravel()[0])

    return (u(h, 0.0) - u(-h, 0.0)) / (2 * h), (u(0.0, h) - u(0.0, -h)) / (2 * h)


def default_controllers() -> dict[str, Any]:
    """Build the T1 and IT2 controllers exactly as the simulations do (reports.scenarios)."""
    from reports.scenarios import make_controller

    return {c: make_controller(c) for c in CONTROLLERS}


def small_signal_table(paper: dict[str, Any], inputs: BuildInputs,
                       controllers: dict[str, Any]) -> dict[str, Any]:
    """Return each controller's small-signal gains at the origin, our gains and the paper's."""
    rows = []
    for c in CONTROLLERS:
        s_e, s_de = flc_slopes(controllers[c])
        number = 3 if c == "t1" else 4
        sources = {"ours": dict(zip(GAIN_NAMES, inputs.tune[c]["gains"], strict=True)),
                   "paper": {r["key"]: r["value"] for r in paper[f"table{number}"]["rows"]}}
        for source, g in sources.items():
            for j in (1, 2, 3):
                kp, kd, ko = g[f"K_p{j}"], g[f"K_d{j}"], g[f"K_o{j}"]
                rows.append({
                    "controller": LABELS[c], "gains": source, "joint": j,
                    "flc_slope_e": s_e, "flc_slope_de": s_de,
                    "kp_small_signal": ko * kp * s_e, "kd_small_signal": ko * kd * s_de,
                    "saturation_error_deg": RAD_TO_DEG / kp if kp > 0 else math.inf,
                    "saturation_rate_deg_s": RAD_TO_DEG / kd if kd > 0 else math.inf,
                    "max_torque": ko})
    columns = [col("controller", "Controller", None), col("gains", "Gains", None),
               col("joint", "Joint", None), col("flc_slope_e", "dFLC/de (0,0)", "-"),
               col("flc_slope_de", "dFLC/dde (0,0)", "-"),
               col("kp_small_signal", "K_o K_p dFLC/de", "N m/rad"),
               col("kd_small_signal", "K_o K_d dFLC/dde", "N m s/rad"),
               col("saturation_error_deg", "Error that saturates the input, 1/K_p", "deg"),
               col("saturation_rate_deg_s", "Rate that saturates the input, 1/K_d", "deg/s"),
               col("max_torque", "Largest torque, K_o", "N m")]
    notes = ["Slopes of the normalised fuzzy surface at the origin by central differences "
             f"(step {SLOPE_STEP:g}); near zero error each controller acts as a PD with these "
             "gains. Table 1 decreases in e, so the slopes are negative; the simulation feeds "
             "the FLC measured - desired, so the loop stiffness is |K_o K_p dFLC/de|.",
             "'paper' rows: the paper's Tables 3-4 gains on our controllers."]
    return table("small_signal", "Small-signal gains near the origin", columns, rows,
                 notes=notes)


# --------------------------------------------------------------------------- claims
def _lower(tab: dict[str, Any], keys: Sequence[str], t1: str = "ours_t1", it2: str = "ours_it2"
           ) -> dict[str, Any]:
    rows = {r["key"]: r for r in tab["rows"]}
    verdicts = {}
    for k in keys:
        a, b = rows[k][t1], rows[k][it2]
        verdicts[k] = bool(a > b) if _finite(a, b) else None
    return {"per_item": verdicts, "values": {k: {"t1": rows[k][t1], "it2": rows[k][it2]}
                                              for k in keys}}


def _claim(claim_id: str, statement: str, paper_ref: str, criterion: str, unit: str,
           decided: dict[str, Any], evidence: dict[str, Any], infeasible: Sequence[str] = ()
           ) -> dict[str, Any]:
    verdicts = list(decided["per_item"].values())
    return {"id": claim_id, "statement": statement, "paper_ref": paper_ref,
            "criterion": criterion, "unit": unit, "holds": _is_true(verdicts),
            "decidable": all(v is not None for v in verdicts) and not infeasible,
            "infeasible_runs": list(infeasible),
            "per_item": decided["per_item"], "numbers": decided["values"],
            "evidence": evidence}


def _infeasible(feasible: dict[tuple[str, str], bool], cases: Sequence[str]) -> list[str]:
    return [f"{LABELS[c]} case {k}" for c in CONTROLLERS for k in cases
            if not feasible.get((c, k), True)]


def claims(tables: dict[str, dict[str, Any]], evidence: dict[str, Any],
           feasible: dict[tuple[str, str], bool] | None = None) -> list[dict[str, Any]]:
    """Decide each of the paper's claims on our numbers; attach the numbers and evidence.

    Parameters
    ----------
    tables
        Tables 5-8, ``torque`` and ``robustness`` (see :func:`build_results`).
    evidence
        The evidence summary attached to each claim.
    feasible
        ``{(controller, case): bool}``; a claim that rests on an infeasible run (a rollout
        stopped early, whose metrics describe only its beginning) is marked not decidable.
    """
    feasible = feasible or {}
    out = []
    for number, case, space in ((5, "I", "cartesian"), (6, "I", "joint"),
                                (7, "II", "cartesian"), (8, "II", "joint")):
        tab = tables[f"table{number}"]
        keys = [r["key"] for r in tab["rows"]]
        unit = RMSE_SPACES[space]["unit"]
        out.append(_claim(
            f"rmse_{space}_case{case}",
            f"IT2 has a lower {space} RMSE than T1 in Case {case}.", f"Table {number}",
            f"IT2 RMSE < T1 RMSE on every {'axis' if space == 'cartesian' else 'joint'} and "
            "combined", unit, _lower(tab, keys), evidence, _infeasible(feasible, [case])))
    torque = tables["torque"]
    effort = {}
    for case in CASES:
        rows = [r for r in torque["rows"] if r["case"] == case and r["key"] == "effort"]
        effort[f"case{case}"] = {c: sum(r[c] for r in rows) for c in CONTROLLERS}
    decided = {"per_item": {k: bool(v["t1"] > v["it2"]) if _finite(v["t1"], v["it2"]) else None
                            for k, v in effort.items()},
               "values": effort}
    out.append(_claim("torque", "IT2 needs less torque (control effort) than T1.",
                      "Figs 16, 21; Conclusions",
                      "IT2's effort (sum over the three joints of the integral of tau^2) < T1's, "
                      "in Case I and in Case II; per-joint RMS and peak in the torque table",
                      "N^2 m^2 s", decided, evidence, _infeasible(feasible, CASES)))
    rob = tables["robustness"]
    out.append(_claim("robustness", "IT2 is more robust to the disturbance than T1.",
                      "Case II text; Conclusions",
                      "variance of (Case II - Case I) smaller for IT2, in Cartesian space (x+y) "
                      "and in joint space (sum over joints)",
                      "mm^2 / deg^2", _lower({"rows": [dict(r, key=r["quantity"])
                                                       for r in rob["rows"]]},
                                             ["cartesian_total", "joint_total"], "t1", "it2"),
                      evidence, _infeasible(feasible, CASES)))
    return out


def attach_paper_gain_verdicts(ours: list[dict[str, Any]],
                               with_paper: list[dict[str, Any]] | None) -> list[dict[str, Any]]:
    """Add to each claim its verdict when both controllers use the paper's own gains."""
    for i, claim in enumerate(ours):
        other = with_paper[i] if with_paper is not None else None
        claim["with_paper_gains"] = None if other is None else {
            "holds": other["holds"], "decidable": other["decidable"],
            "infeasible_runs": other["infeasible_runs"],
            "per_item": other["per_item"], "numbers": other["numbers"]}
    return ours


def evidence_summary(inputs: BuildInputs, tables: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Collect the evidence used to explain the claims: gains on bounds, slopes, chattering."""
    bounds = {c: gains_at_bounds(inputs.tune[c]["gains"],
                                 inputs.tune[c].get("settings", {}).get("bounds", [0.01, 50.0]))
              for c in CONTROLLERS}
    ss = {f"{r['controller']}_{r['gains']}_joint{r['joint']}": {
        "kp_small_signal": r["kp_small_signal"], "kd_small_signal": r["kd_small_signal"]}
        for r in tables["small_signal"]["rows"]}
    chat = {f"case{k}": {c: [inputs.sim(c, k).metric(f"chattering_{j}") for j in (1, 2, 3)]
                         for c in CONTROLLERS} for k in CASES}
    return {"gains_on_bounds": bounds, "small_signal_gains": ss,
            "small_signal_units": {"kp_small_signal": "N m/rad", "kd_small_signal": "N m s/rad"},
            "chattering_N_m": chat,
            "infeasible_runs": [f"{r['controller']} case {r['case']} with {r['gains']} gains: "
                                f"{r['reason']}"
                                for r in tables["feasibility"]["rows"] if not r["feasible"]],
            "paper_gains_simulated": inputs.with_paper_gains() is not None}


# --------------------------------------------------------------------------- paper checks
def improvement_inconsistencies(paper: dict[str, Any]) -> list[dict[str, Any]]:
    """Return the printed improvements that disagree with the paper's own RMSE values."""
    out = []
    for number in (5, 6, 7, 8):
        for r in paper[f"table{number}"]["rows"]:
            recomputed = improvement(r["t1"], r["it2"])
            if abs(recomputed - r["improvement_pct"]) > IMPROVEMENT_TOL_PP:
                out.append({"table": number, "row": r["label_printed"], "t1": r["t1"],
                            "it2": r["it2"], "printed_pct": r["improvement_pct"],
                            "recomputed_pct": recomputed})
    return out


def start_point_check(paper: dict[str, Any]) -> dict[str, Any]:
    """Check whether the paper's start point is reachable by every chain of our geometry."""
    from model.parameters import RobotParameters

    robot = RobotParameters()
    start = np.asarray(paper["text"]["start_point_printed_m"], dtype=float)
    reach = robot.active_link_length + robot.passive_link_length
    dist = np.linalg.norm(robot.base_array - start, axis=1)
    from reports.scenarios import load_config

    ours = list(load_config()[0][CASES[0]].trajectory.start)
    return {"start_m": start.tolist(), "our_start_m": ours, "reach_m": reach,
            "distance_to_base_joints_m": dist.tolist(),
            "unreachable_chains": [int(i) + 1 for i in np.flatnonzero(dist >= reach)]}


def paper_inconsistencies(paper: dict[str, Any]) -> list[dict[str, Any]]:
    """Return the paper's inconsistencies, the computable ones computed from its numbers."""
    from model.parameters import RobotParameters

    t4 = {r["key"]: r["value"] for r in paper["table4"]["rows"]}
    t5 = {r["key"]: r for r in paper["table5"]["rows"]}
    t6 = {r["key"]: r for r in paper["table6"]["rows"]}
    link = RobotParameters().active_link_length
    j1 = t6["theta_1"]["t1"]
    side = abs(paper["text"]["square_corners_m"][1][0] - paper["text"]["square_corners_m"][0][0])
    sp = start_point_check(paper)
    bad = improvement_inconsistencies(paper)
    items = [
        {"id": "rmse_magnitudes", "title": "RMSE magnitudes and missing units",
         "detail": f"Tables 5-8 print no units. Read as metres, Table 5's T1 y RMSE of "
                   f"{t5['y']['t1']} would be {t5['y']['t1'] / side:.1f} times the {side:.2f} m "
                   f"side of the square; read as radians, Table 6's T1 joint-1 RMSE of {j1} "
                   f"({math.degrees(j1):.1f} deg) would swing a {link} m active link by about "
                   f"{j1 * link * 1e3:.0f} mm, again more than the square. We read mm and "
                   "degrees (an interpretation).",
         "data": {"square_side_m": side, "table5_t1_y": t5["y"]["t1"],
                  "table6_t1_joint1": j1, "active_link_length_m": link}},
        {"id": "improvement_percentages", "title": "Printed improvements vs the printed RMSE",
         "detail": f"{len(bad)} printed improvement percentages differ from (T1 - IT2) / T1 x 100 "
                   "applied to the paper's own values by more than "
                   f"{IMPROVEMENT_TOL_PP} percentage points.", "data": bad},
        {"id": "table4_K_o2", "title": "Table 4's K_o2",
         "detail": f"K_o2 = {t4['K_o2']} repeats the digits of K_d3 = {t4['K_d3']} and is two "
                   f"orders below K_o1 = {t4['K_o1']} and K_o3 = {t4['K_o3']}: probably a "
                   "copy error.", "data": {"K_o2": t4["K_o2"], "K_d3": t4["K_d3"]}},
        {"id": "S_ab_cos", "title": "S_ab printed as cos",
         "detail": "Below eqs. 28-29 S_abi is defined as cos(theta_a - theta_b), the same as "
                   "C_abi; the Coriolis matrix needs sin(theta_a - theta_b) (eq. 26)."},
        {"id": "table1_sign", "title": "Sign of Table 1 against the printed error",
         "detail": "Table 1 maps (e = PB, de = Z) to NM, i.e. it is written for e = measured - "
                   "desired; with the printed e = desired - measured the loop is a positive "
                   "feedback. We feed the FLC measured - desired (reports/scenarios.py)."},
        {"id": "start_point", "title": "Unreachable start point",
         "detail": "x(0) = y(0) = 0.125 m: on our geometry "
                   + "; ".join(f"chain {i} cannot reach it (its base joint is "
                               f"{sp['distance_to_base_joints_m'][i - 1]:.3f} m away, reach "
                               f"{sp['reach_m']:.3f} m)" for i in sp["unreachable_chains"])
                   + f"; it is also off the square. We start at rest at {sp['our_start_m']} m.",
         "data": sp},
        {"id": "sso_weights", "title": "Maximisation in the SSO weights",
         "detail": "Eqs. 45-47 define best = max J and worst = min J (maximisation) while the "
                   "tuning minimises the tracking error; we use best = min J, worst = max J."},
        {"id": "female_repulsion_sign", "title": "Sign of the female repulsion move (eq. 51)",
         "detail": "Eq. 51 prints + alpha Vibc (s_c - f); Cuevas et al. (2013) have - alpha Vibc "
                   "(s_c - f) - beta Vibb (s_b - f). We follow the original article."},
        {"id": "figure_colours", "title": "Figure colours",
         "detail": "Figs 13/18 name T1 red and IT2 black, Figs 14/15 T1 blue and IT2 red, Fig 19 "
                   "T1 red and IT2 blue: the legends contradict each other."},
    ]
    return items


# --------------------------------------------------------------------------- assumptions
def _jsonable_fields(obj: Any) -> dict[str, Any]:
    if dataclasses.is_dataclass(obj):
        return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)
                if not f.name.startswith("_")}
    return {k: v for k, v in vars(obj).items() if not k.startswith("_")
            and isinstance(v, int | float | str | tuple | list | bool)}


def _repo_relative(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def _sets_summary(sets: Sequence[dict[str, float]]) -> dict[str, list[float]]:
    return {"peaks": [round(t["peak"], 6) for t in sets],
            "half_widths": [round(t["peak"] - t["left"], 6) for t in sets],
            "heights": [t["height"] for t in sets]}


def _controller_description(controller: Any) -> dict[str, Any]:
    """Summarise a fuzzy controller's settings (sets, rule table, K, type reducer)."""
    desc: dict[str, Any] = {"class": type(controller).__name__}
    settings = getattr(controller, "settings", None)
    if not dataclasses.is_dataclass(settings):
        return desc
    for name, value in dataclasses.asdict(settings).items():
        if isinstance(value, dict) and "labels" in value:
            part = {"labels": list(value["labels"])}
            for kind in ("sets", "upper", "lower"):
                if kind in value:
                    part[kind] = _sets_summary(value[kind])
            desc[name] = part
        elif name == "rule_table":
            desc[name] = [" ".join(row) for row in value]
        else:
            desc[name] = value
    return desc


def assumptions(inputs: BuildInputs, controllers: dict[str, Any]) -> dict[str, Any]:
    """Collect, at run time, every value the paper leaves out and what we chose."""
    from model.parameters import RobotParameters
    from reports.scenarios import DEFAULT_CONFIG, load_config

    scenarios, tuning = load_config()
    first = scenarios[CASES[0]]
    return {
        "config_file": _repo_relative(DEFAULT_CONFIG),
        "robot": _jsonable_fields(RobotParameters()),
        "robot_units": "SI: m, kg, kg m^2, N m s/rad",
        "trajectory": _jsonable_fields(first.trajectory),
        "loop": _jsonable_fields(first.loop),
        "integrator": f"fixed-step RK4, {first.loop.substeps} substep(s) per control period, "
                      "zero-order hold on the controller output",
        "disturbance": {k: {"amplitude_N_m": s.disturbance_amplitude,
                            "frequency_rad_s": s.disturbance_frequency}
                        for k, s in scenarios.items()},
        "tuning": _jsonable_fields(tuning),
        "tuning_used": {c: {"seed": inputs.tune[c].get("seed"),
                            "cost_name": inputs.tune[c].get("cost_name"),
                            "settings": inputs.tune[c].get("settings")} for c in CONTROLLERS},
        "controllers": {c: _controller_description(controllers[c]) for c in CONTROLLERS},
        "error_sign": "the FLC is fed measured - desired (Table 1's convention)",
    }


# --------------------------------------------------------------------------- assembly
def stage_wall_times(inputs: BuildInputs) -> dict[str, float | None]:
    """Return the wall time of each earlier stage, s, as recorded in its outputs."""
    times: dict[str, float | None] = {f"tune_{c}": inputs.tune[c].get("wall_time_s")
                                      for c in CONTROLLERS}
    times.update({f"simulate_{c}_case{k}": inputs.sim(c, k).info.get("wall_time_s")
                  for c in CONTROLLERS for k in CASES})
    manifest = inputs.build / "figures" / "manifest.json"
    times["figures"] = read_json(manifest).get("wall_time_s") if manifest.exists() else None
    return times


def _feasibility(sims: dict[tuple[str, str], Any]) -> dict[tuple[str, str], bool]:
    return {key: bool(run.info.get("feasible", False)) for key, run in sims.items()}


def build_results(build: str | Path, controllers: dict[str, Any] | None = None
                  ) -> dict[str, Any]:
    """Compute every table, claim and note and write ``build/results.json``.

    Parameters
    ----------
    build
        Build folder holding the tune and simulate outputs.
    controllers
        ``{"t1": ..., "it2": ...}`` callables ``u = FLC(e, de)`` on the normalised universe;
        default: the controllers the simulations use (:func:`default_controllers`).

    Returns
    -------
    dict
        The content of ``results.json``.
    """
    start = time.perf_counter()
    build = Path(build)
    inputs = load_build(build)
    paper = load_paper_data()
    controllers = controllers if controllers is not None else default_controllers()
    tables = {"table2": table2(paper, inputs),
              "table3": gains_table(3, paper, inputs, "t1"),
              "table4": gains_table(4, paper, inputs, "it2"),
              **{f"table{n}": rmse_table(n, paper, inputs) for n in (5, 6, 7, 8)},
              "torque": torque_table(inputs), "robustness": robustness_table(inputs),
              "small_signal": small_signal_table(paper, inputs, controllers),
              "tuning": tuning_table(inputs), "feasibility": feasibility_table(inputs),
              "gains_comparison": gains_comparison_table(inputs)}
    evidence = evidence_summary(inputs, tables)
    with_paper = paper_gain_tables(paper, inputs)
    verdicts_paper = (claims(with_paper, evidence, _feasibility(inputs.paper_sims))
                      if with_paper is not None else None)
    times = stage_wall_times(inputs)
    results = {
        "schema_version": SCHEMA_VERSION,
        "build_dir": str(build.resolve()),
        "units_interpretation": UNITS_INTERPRETATION,
        "improvement_formula": "(T1 - IT2) / T1 * 100",
        "tables": tables,
        "claims": attach_paper_gain_verdicts(
            claims(tables, evidence, _feasibility(inputs.sims)), verdicts_paper),
        "evidence": evidence,
        "paper_inconsistencies": paper_inconsistencies(paper),
        "assumptions": assumptions(inputs, controllers),
        "provenance": {**provenance(),
                       "seeds": {c: inputs.tune[c].get("seed") for c in CONTROLLERS},
                       "stage_wall_time_s": times},
    }
    times["tables"] = time.perf_counter() - start
    write_json_atomic(build / "results.json", results)
    return results


# --------------------------------------------------------------------------- CLI
def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``it2rrr tables``."""
    parser = subparsers.add_parser(
        "tables", help="compute every table and claim into DIR/results.json",
        description="Put our numbers beside the paper's Tables 2-8, decide its claims, and "
                    "write DIR/results.json (every number with its unit).",
    )
    parser.add_argument("--build", type=Path, default=Path("reports/build"), metavar="DIR",
                        help="build folder (default: reports/build)")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the tables stage; print a one-line summary."""
    results = build_results(args.build)
    held = sum(c["holds"] and c["decidable"] for c in results["claims"])
    print(f"tables: {Path(args.build) / 'results.json'} "
          f"({len(results['tables'])} tables; {held}/{len(results['claims'])} of the paper's "
          f"claims hold on our model; "
          f"{results['provenance']['stage_wall_time_s']['tables']:.1f} s)")
    return 0
