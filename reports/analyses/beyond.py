"""The study beyond the paper: gain sets, their runs on perturbed robots, tables, findings.

Used by ``it2rrr beyond`` (:mod:`reports.stages.beyond`), which draws and writes them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from model import Robot3RRR
from model.conditions import Mismatch, PlantCondition
from model.simulation import computed_torque_law
from reports.config.units import M_TO_MM
from reports.control.registry import PAPER_PAIR, controller, report_controllers
from reports.control.simulators import make_simulator, scenario_simulator
from reports.files.paths import tune_path
from reports.files.tables import col
from reports.paper.data import paper_gains
from reports.records.typed import TuneRecord

CT_LABEL = "Computed torque"
CT_BANDWIDTH = 2 * np.pi * 20.0  # rad/s
CT_GAINS = (CT_BANDWIDTH**2, 2 * CT_BANDWIDTH)  # k_p (1/s^2), k_d (1/s): critically damped
CT_COLOR = "0.35"
PAYLOADS = (0.0, 0.25, 0.5, 1.0)  # kg at the end-effector
HEAVY_LINKS = 1.3  # link-mass factor of the "heavier links" robot


def label_of(kind: str) -> str:
    """Return the label of a registered controller, or of the computed-torque baseline."""
    return CT_LABEL if kind == "ct" else controller(kind).label


def color_of(kind: str) -> str:
    """Return the colour of a registered controller, or of the computed-torque baseline."""
    return CT_COLOR if kind == "ct" else controller(kind).color


@dataclass(frozen=True)
class GainSet:
    """One gain vector under study: which controller, how it was obtained."""

    kind: str
    source: str  # "paper_cost", "ripple_cost" or "paper_gains"
    gains: tuple[float, ...]

    @property
    def label(self) -> str:
        """Row label for tables and legends."""
        what = {
            "paper_cost": "tuned, paper's cost",
            "ripple_cost": "tuned, ripple-limited cost",
            "paper_gains": "paper's Tables 3-4 gains",
            "baseline": "nominal model, 20 Hz",
        }[self.source]
        return f"{label_of(self.kind)}, {what}"


def gain_sets(build: Path) -> list[GainSet]:
    """Every gain vector studied: both tunings of every controller, and the paper's gains."""
    sets = []
    for kind in report_controllers():
        for source, path in (
            ("paper_cost", tune_path(build, kind)),
            ("ripple_cost", build / f"tune_{kind}_ripple.json"),
        ):
            sets.append(GainSet(kind, source, TuneRecord.read(path, kind).gains))
        if controller(kind).paper_table:
            sets.append(GainSet(kind, "paper_gains", tuple(paper_gains(kind))))
    sets.append(GainSet("ct", "baseline", CT_GAINS))
    return sets


def perturbed_plants() -> dict[str, PlantCondition]:
    """The plants of the robustness question, as model mismatches of the nominal robot.

    ``nominal``; an end-effector payload of each of :data:`PAYLOADS` (kg); every link
    :data:`HEAVY_LINKS` times heavier (inertias with it). The tuning and every model-based
    law see the nominal robot (:mod:`model.conditions`).
    """
    plants = {"nominal": PlantCondition(name="nominal")}
    for m in PAYLOADS[1:]:
        name = f"payload {m:g} kg"
        plants[name] = PlantCondition(name=name, mismatch=Mismatch(payload=m))
    name = f"links x{HEAVY_LINKS:g}"
    plants[name] = PlantCondition(name=name, mismatch=Mismatch(mass_scale=HEAVY_LINKS))
    return plants


def _simulator(kind: str, scenario, condition: PlantCondition):
    if kind != "ct":
        return make_simulator(kind, scenario, condition=condition)
    law = computed_torque_law(Robot3RRR())
    return scenario_simulator(law, scenario, condition=condition)


def _summary(result) -> dict[str, float | bool]:
    if not result.feasible:
        return {"feasible": False}
    m = result.metrics
    return {
        "feasible": True,
        "rmse_cartesian": m["rmse_cartesian"][0],
        "rmse_joint": m["rmse_joint"][0],
        "ripple": m["chattering_max"][0],
        "tau_rms": max(m[f"tau_rms_{i}"][0] for i in (1, 2, 3)),
        "effort": sum(m[f"effort_{i}"][0] for i in (1, 2, 3)),
    }


def run_all(sets: list[GainSet], scenarios, robots: dict[str, PlantCondition]) -> dict:
    """Simulate every gain set on every (plant, case); one compiled rollout per plant/kind."""
    runs: dict[tuple[str, str, str, str], dict] = {}
    series: dict[tuple[str, str], Any] = {}
    kinds = list(dict.fromkeys(s.kind for s in sets))
    for robot_name, robot in robots.items():
        for kind in kinds:
            members = [s for s in sets if s.kind == kind]
            gains = np.array([s.gains for s in members])
            cases = ("I", "II") if robot_name == "nominal" else ("II",)
            for case in cases:
                simulator = _simulator(kind, scenarios[case], robot)
                for member, result in zip(members, simulator.simulate_batch(gains), strict=True):
                    runs[(robot_name, case, kind, member.source)] = _summary(result)
                    if robot_name == "nominal" and case == "I":
                        series[(kind, member.source)] = result
    return {"runs": runs, "series": series}


def rmse_mm(run: dict) -> float | None:
    """Return a run's Cartesian RMSE in mm (None when infeasible)."""
    return run["rmse_cartesian"] * M_TO_MM if run.get("feasible") else None


def costs_table(
    sets: list[GainSet], runs: dict, ripple_limit: float, period_ms: float
) -> dict[str, Any]:
    """The six gain sets on the nominal robot, Cases I and II."""
    rows = []
    for s in sets:
        one, two = (
            runs[("nominal", "I", s.kind, s.source)],
            runs[("nominal", "II", s.kind, s.source)],
        )
        rows.append(
            {
                "gains": s.label,
                "rmse_I": rmse_mm(one),
                "rmse_II": rmse_mm(two),
                "ripple_I": one.get("ripple"),
                "tau_rms_I": one.get("tau_rms"),
                "effort_I": one.get("effort"),
                "within_limit": bool(one.get("feasible") and one["ripple"] <= ripple_limit),
            }
        )
    columns = [
        col("gains", "Gains", None),
        col("rmse_I", "Case I RMSE", "mm"),
        col("rmse_II", "Case II RMSE", "mm"),
        col("ripple_I", "Case I torque ripple (worst joint)", "N m"),
        col("tau_rms_I", "Case I RMS torque (worst joint)", "N m"),
        col("effort_I", "Case I effort (sum of joints)", "N^2 m^2 s"),
        col("within_limit", f"Ripple <= {ripple_limit:g} N m", None),
    ]
    return {
        "id": "beyond_costs",
        "title": "Tuned with the paper's cost, with the ripple-limited cost, and the paper's gains",
        "paper_ref": None,
        "columns": columns,
        "rows": rows,
        "notes": [
            f"Torque ripple: RMS change of a joint's torque from one {period_ms:g} ms control "
            "period to "
            "the next (the chattering measure), worst of the three joints.",
            "Both SSO tunings use the paper's Table 2 budget and the same seed; only the cost "
            "differs.",
        ],
    }


def robustness_table(sets: list[GainSet], runs: dict, robots: dict[str, PlantCondition]):
    """Case II RMSE on robots the tuning never saw, and the relative degradation."""
    columns = [col("gains", "Gains", None)]
    for name in robots:
        columns.append(col(name, f"RMSE, {name}", "mm"))
    columns.append(col("worst_increase", "Worst increase over nominal", "%"))
    rows = []
    for s in sets:
        row: dict[str, Any] = {"gains": s.label}
        values = {}
        for name in robots:
            values[name] = rmse_mm(runs[(name, "II", s.kind, s.source)])
            row[name] = values[name]
        others = [v for k, v in values.items() if k != "nominal"]
        if values["nominal"] is not None and all(v is not None for v in others):
            row["worst_increase"] = 100.0 * (max(others) / values["nominal"] - 1.0)
        else:
            row["worst_increase"] = None
        rows.append(row)
    return {
        "id": "beyond_robustness",
        "title": "Case II on robots the tuning never saw: end-effector payloads, heavier links",
        "paper_ref": None,
        "columns": columns,
        "rows": rows,
        "notes": [
            f"'payload m kg': a point mass m at the end-effector; 'links x{HEAVY_LINKS:g}': "
            f"every link {100 * (HEAVY_LINKS - 1):.0f} % heavier (inertias scale with it). "
            "All gains were tuned on the nominal robot.",
            "An empty cell is a rollout that left the workspace or diverged.",
        ],
    }


def findings(sets: list[GainSet], runs: dict, ripple_limit: float) -> dict[str, str]:
    """The two questions answered in sentences, from the numbers, keyed by what they answer."""
    out: dict[str, str] = {}
    first, second = PAPER_PAIR
    baseline = [s for s in sets if s.kind == "ct"]
    for source, what in (
        ("paper_cost", "the paper's cost"),
        ("ripple_cost", "the ripple-limited cost"),
    ):
        for case in ("I", "II"):
            key = f"{source}_case{case}"
            t1 = runs[("nominal", case, first, source)]
            it2 = runs[("nominal", case, second, source)]
            if not (t1.get("feasible") and it2.get("feasible")):
                out[key] = f"Tuned with {what}, Case {case}: a rollout is infeasible."
                continue
            better = "IT2" if it2["rmse_cartesian"] < t1["rmse_cartesian"] else "T1"
            out[key] = (
                f"Tuned with {what}, Case {case}: {better} has the lower Cartesian RMSE "
                f"(T1 {t1['rmse_cartesian'] * M_TO_MM:.4g} mm, IT2 "
                f"{it2['rmse_cartesian'] * M_TO_MM:.4g} mm; worst-joint torque ripple T1 "
                f"{t1['ripple']:.3g} N m, IT2 {it2['ripple']:.3g} N m)."
            )
    for s in baseline:
        one, two = (
            runs[("nominal", "I", s.kind, s.source)],
            runs[("nominal", "II", s.kind, s.source)],
        )
        if one.get("feasible") and two.get("feasible"):
            out["computed_torque"] = (
                f"The model-based baseline ({s.label}) reaches "
                f"{one['rmse_cartesian'] * M_TO_MM:.3g} mm in Case I and "
                f"{two['rmse_cartesian'] * M_TO_MM:.3g} mm in Case II, with a torque ripple of "
                f"{one['ripple']:.3g} N m."
            )
    return out
