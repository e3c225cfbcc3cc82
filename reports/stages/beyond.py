"""``it2rrr beyond``: two questions the paper does not ask, answered on our model.

1. *Does the ranking survive a cost that forbids chattering?* The paper's position-only
   cost rewards gains that make the sampled loop chatter at the 2 kHz sampling rate. Both
   controllers are tuned again with the same SSO budget and seed on
   ``rmse_cartesian_ripple_limited`` (every joint's RMS torque change per control period at
   most ``ripple_limit``, see :func:`reports.scenarios.cost`), and the four tuned
   controllers are compared on Cases I and II.
2. *Is IT2 more robust to model uncertainty?* The usual argument for type-2 sets. Each
   tuned controller (and the paper's own gains) runs Case II on robots carrying an
   end-effector payload the tuning never saw, and on robots whose links are 30 % heavier.

3. *Does the ranking depend on SSO's seed?* The paper reports one tuning run per
   controller. Both controllers are tuned again from other seeds (``--seeds``), each with the
   paper's full budget, and the tuned pairs are compared seed by seed.

Beside them, a model-based baseline: task-space computed torque
(:func:`model.simulation.computed_torque_law`) on the nominal model, critically damped at a
20 Hz bandwidth (k_p = (2 pi 20)^2 1/s^2, k_d = 2 (2 pi 20) 1/s), sampled like the others;
on the perturbed robots its model is wrong, as the fuzzy controllers' tuning is.

Reads ``DIR/tune_{t1,it2}.json`` and ``DIR/tune_{t1,it2}_ripple.json``; writes
``DIR/figures/beyond_*.png`` and, last, ``DIR/beyond.json`` (tables in the layout of
``results.json``, a figure manifest, and findings as sentences).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from model import Robot3RRR  # noqa: E402
from model.simulation import computed_torque_law  # noqa: E402
from reports.artifacts import paper_gains, tune_path  # noqa: E402
from reports.controllers import PAPER_PAIR, controller, controller_names  # noqa: E402
from reports.files import write_json_atomic  # noqa: E402
from reports.paper_tables import col as _col  # noqa: E402
from reports.records import TuneRecord  # noqa: E402
from reports.scenarios import make_simulator, scenario_simulator  # noqa: E402
from reports.stages.figures import save_png  # noqa: E402
from reports.units import M_TO_MM  # noqa: E402

CT_LABEL = "Computed torque"
CT_BANDWIDTH = 2 * np.pi * 20.0  # rad/s
CT_GAINS = (CT_BANDWIDTH**2, 2 * CT_BANDWIDTH)  # k_p (1/s^2), k_d (1/s): critically damped
CT_COLOR = "0.35"
PAYLOADS = (0.0, 0.25, 0.5, 1.0)  # kg at the end-effector
HEAVY_LINKS = 1.3  # link-mass factor of the "heavier links" robot


def _label(kind: str) -> str:
    return CT_LABEL if kind == "ct" else controller(kind).label


def _color(kind: str) -> str:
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
        return f"{_label(self.kind)}, {what}"


def gain_sets(build: Path) -> list[GainSet]:
    """Every gain vector studied: both tunings of every controller, and the paper's gains."""
    sets = []
    for kind in controller_names():
        for source, path in (
            ("paper_cost", tune_path(build, kind)),
            ("ripple_cost", build / f"tune_{kind}_ripple.json"),
        ):
            sets.append(GainSet(kind, source, TuneRecord.read(path, kind).gains))
        if controller(kind).paper_table:
            sets.append(GainSet(kind, "paper_gains", tuple(paper_gains(kind))))
    sets.append(GainSet("ct", "baseline", CT_GAINS))
    return sets


def _simulator(kind: str, scenario, robot: Robot3RRR, nominal: Robot3RRR):
    if kind != "ct":
        return make_simulator(kind, scenario, robot=robot)
    return scenario_simulator(computed_torque_law(nominal), scenario, robot=robot)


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


def _run_all(sets: list[GainSet], scenarios, robots: dict[str, Robot3RRR]) -> dict:
    """Simulate every gain set on every (robot, case); one compiled rollout per robot/kind."""
    runs: dict[tuple[str, str, str, str], dict] = {}
    series: dict[tuple[str, str], Any] = {}
    kinds = list(dict.fromkeys(s.kind for s in sets))
    for robot_name, robot in robots.items():
        for kind in kinds:
            members = [s for s in sets if s.kind == kind]
            gains = np.array([s.gains for s in members])
            cases = ("I", "II") if robot_name == "nominal" else ("II",)
            for case in cases:
                simulator = _simulator(kind, scenarios[case], robot, robots["nominal"])
                for member, result in zip(members, simulator.simulate_batch(gains), strict=True):
                    runs[(robot_name, case, kind, member.source)] = _summary(result)
                    if robot_name == "nominal" and case == "I":
                        series[(kind, member.source)] = result
    return {"runs": runs, "series": series}


def _mm(run: dict) -> float | None:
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
                "rmse_I": _mm(one),
                "rmse_II": _mm(two),
                "ripple_I": one.get("ripple"),
                "tau_rms_I": one.get("tau_rms"),
                "effort_I": one.get("effort"),
                "within_limit": bool(one.get("feasible") and one["ripple"] <= ripple_limit),
            }
        )
    columns = [
        _col("gains", "Gains", None),
        _col("rmse_I", "Case I RMSE", "mm"),
        _col("rmse_II", "Case II RMSE", "mm"),
        _col("ripple_I", "Case I torque ripple (worst joint)", "N m"),
        _col("tau_rms_I", "Case I RMS torque (worst joint)", "N m"),
        _col("effort_I", "Case I effort (sum of joints)", "N^2 m^2 s"),
        _col("within_limit", f"Ripple <= {ripple_limit:g} N m", None),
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


def robustness_table(sets: list[GainSet], runs: dict, robots: dict[str, Robot3RRR]):
    """Case II RMSE on robots the tuning never saw, and the relative degradation."""
    columns = [_col("gains", "Gains", None)]
    for name in robots:
        columns.append(_col(name, f"RMSE, {name}", "mm"))
    columns.append(_col("worst_increase", "Worst increase over nominal", "%"))
    rows = []
    for s in sets:
        row: dict[str, Any] = {"gains": s.label}
        values = {}
        for name in robots:
            values[name] = _mm(runs[(name, "II", s.kind, s.source)])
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


def draw_payload(sets: list[GainSet], runs: dict, robots: dict[str, Robot3RRR]) -> plt.Figure:
    """Case II RMSE against payload for every gain set."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    styles = {"paper_cost": "-", "ripple_cost": "--", "paper_gains": ":"}
    payload_names = [n for n in robots if n.startswith("payload") or n == "nominal"]
    masses = [robots[n].params.end_effector_mass for n in payload_names]
    for s in sets:
        values = [_mm(runs[(n, "II", s.kind, s.source)]) for n in payload_names]
        values = [np.nan if v is None else v for v in values]
        color = _color(s.kind)
        ax.plot(masses, values, styles.get(s.source, "-."), marker="o", color=color, label=s.label)
    ax.set_xlabel("end-effector payload m_e [kg]")
    ax.set_ylabel("Case II Cartesian RMSE [mm]")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def draw_ripple_torques(series: dict) -> plt.Figure:
    """Joint-1 torque over 20 ms, tuned with each cost: what the ripple limit removes."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=False, layout="constrained")
    for ax, source, title in zip(
        axes, ("paper_cost", "ripple_cost"), ("paper's cost", "ripple-limited cost"), strict=True
    ):
        for kind in controller_names():
            result = series[(kind, source)]
            window = (result.t >= 1.0) & (result.t < 1.02)
            ax.step(result.t[window], result.tau[window, 0], where="post", color=_color(kind),
                    label=_label(kind))  # fmt: skip
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
        ax.set_title(f"tuned with the {title}")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("joint 1 torque tau_1 [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def seed_runs(build: Path, seeds: list[int], scenarios) -> list[dict[str, Any]]:
    """The main tuning and one per extra seed, each tuned pair simulated on Cases I and II."""
    tunes: dict[str, list[dict[str, Any]]] = {}
    kinds = controller_names()
    for kind in kinds:
        paths = [tune_path(build, kind)]
        paths += [build / "seeds" / f"tune_{kind}_seed{seed}.json" for seed in seeds]
        tunes[kind] = [TuneRecord.read(path, kind) for path in paths]
    rows = [{"seed": t.seed} for t in tunes[kinds[0]]]
    for kind in kinds:
        gains = np.array([t.gains for t in tunes[kind]])
        for case in ("I", "II"):
            results = make_simulator(kind, scenarios[case]).simulate_batch(gains)
            for row, tuned, result in zip(rows, tunes[kind], results, strict=True):
                summary = _summary(result)
                row[f"{kind}_rmse_{case}"] = _mm(summary)
                if case == "I":
                    row[f"{kind}_ripple"] = summary.get("ripple")
                    row[f"{kind}_history"] = list(tuned.best_cost_history)
                    row[f"{kind}_cost"] = tuned.cost
    return rows


def seeds_table(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One row per seed: every tuned controller on Cases I and II."""
    columns = [_col("seed", "Seed", None)]
    for kind in controller_names():
        columns += [
            _col(f"{kind}_rmse_I", f"{_label(kind)} Case I RMSE", "mm"),
            _col(f"{kind}_rmse_II", f"{_label(kind)} Case II RMSE", "mm"),
            _col(f"{kind}_ripple", f"{_label(kind)} torque ripple", "N m"),
        ]
    columns.append(_col("lower_I", "Lower Case I RMSE", None))
    shown = []
    for row in rows:
        t1, it2 = row[f"{PAPER_PAIR[0]}_rmse_I"], row[f"{PAPER_PAIR[1]}_rmse_I"]
        lower = None if t1 is None or it2 is None else ("T1" if t1 < it2 else "IT2")
        shown.append({c["key"]: row.get(c["key"]) for c in columns} | {"lower_I": lower})
    return {
        "id": "beyond_seeds",
        "title": "The tuning repeated from other SSO seeds (the paper's budget each time)",
        "paper_ref": "Table 2",
        "columns": columns,
        "rows": shown,
        "notes": [
            "The first row is the report's main tuning; the cost is the paper's (Cartesian "
            "RMSE on Case I), so Case I RMSE is the tuned cost itself.",
        ],
    }


def seed_finding(rows: list[dict[str, Any]]) -> str:
    """One sentence: in how many seeds T1 beats IT2, with every controller's median."""
    first, second = PAPER_PAIR
    pairs = [(r[f"{first}_rmse_I"], r[f"{second}_rmse_I"]) for r in rows]
    pairs = [(a, b) for a, b in pairs if a is not None and b is not None]
    wins = sum(a < b for a, b in pairs)
    medians = []
    for kind in controller_names():
        values = [r[f"{kind}_rmse_I"] for r in rows if r[f"{kind}_rmse_I"] is not None]
        medians.append(f"{_label(kind)} {np.median(values):.4g} mm" if values else "")
    medians = ", ".join(m for m in medians if m)
    return (
        f"Over {len(pairs)} seeds, tuned T1 has the lower Case I RMSE in {wins} and IT2 "
        f"in {len(pairs) - wins} (medians: {medians})."
    )


def draw_seed_convergence(rows: list[dict[str, Any]]) -> plt.Figure:
    """Best cost per SSO iteration, every seed, both controllers."""
    fig, ax = plt.subplots(figsize=(7.5, 4.0), layout="constrained")
    for row in rows:
        for kind in controller_names():
            history = np.array([np.nan if c is None else c for c in row[f"{kind}_history"]])
            ax.plot(history * M_TO_MM, color=_color(kind), alpha=0.8, linewidth=1.0,
                    label=_label(kind) if row is rows[0] else None)  # fmt: skip
    ax.set_xlabel("iteration")
    ax.set_ylabel("best Case I Cartesian RMSE [mm]")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def build_beyond(build: str | Path, seeds: list[int] | None = None) -> Path:
    """Run the study and write ``build/beyond.json`` (and its figures); return that path.

    Parameters
    ----------
    build : path-like
        The build folder.
    seeds : list of int, optional
        Extra SSO seeds whose tunings lie in ``build/seeds/`` (none: no seed study).
    """
    start = time.perf_counter()
    build = Path(build)
    sets = gain_sets(build)
    made = TuneRecord.read(tune_path(build, controller_names()[0])).made
    scenarios, tuning = made.scenarios()
    period_ms = made.loop["control_period"] * 1e3
    nominal = Robot3RRR()
    robots = {"nominal": nominal}
    for m in PAYLOADS[1:]:
        robots[f"payload {m:g} kg"] = Robot3RRR(nominal.params.replace(end_effector_mass=m))
    robots[f"links x{HEAVY_LINKS:g}"] = Robot3RRR(
        nominal.params.replace(
            active_link_mass=HEAVY_LINKS * nominal.params.active_link_mass,
            passive_link_mass=HEAVY_LINKS * nominal.params.passive_link_mass,
        )
    )
    simulated = _run_all(sets, scenarios, robots)
    runs = simulated["runs"]
    figures = [
        {
            "id": "beyond_payload",
            "file": "beyond_payload.png",
            "caption": "Case II Cartesian RMSE of every tuned controller against an end-effector "
            "payload it was not tuned for (log scale). Solid: SSO with the paper's cost; dashed: "
            "SSO with the ripple-limited cost; dotted: the paper's published gains; grey "
            "dash-dot: computed torque on the nominal model.",
        },
        {
            "id": "beyond_ripple_torque",
            "file": "beyond_ripple_torque.png",
            "caption": f"Joint-1 torque over 20 ms of Case I (held over each {period_ms:g} ms "
            "period): "
            "tuned with the paper's position-only cost (left) and with the ripple-limited "
            "cost (right).",
        },
    ]
    save_png(draw_payload(sets, runs, robots), build / "figures" / "beyond_payload.png")
    save_png(
        draw_ripple_torques(simulated["series"]), build / "figures" / "beyond_ripple_torque.png"
    )
    tables = {
        "beyond_costs": costs_table(sets, runs, tuning.ripple_limit, period_ms),
        "beyond_robustness": robustness_table(sets, runs, robots),
    }
    sentences = findings(sets, runs, tuning.ripple_limit)
    if seeds:
        rows = seed_runs(build, list(seeds), scenarios)
        tables["beyond_seeds"] = seeds_table(rows)
        sentences["seeds"] = seed_finding(rows)
        save_png(draw_seed_convergence(rows), build / "figures" / "beyond_seeds.png")
        figures.append(
            {
                "id": "beyond_seeds",
                "file": "beyond_seeds.png",
                "caption": "SSO convergence from every seed (best Case I RMSE so far, log "
                "scale): T1 and IT2, the paper's cost and budget.",
            }
        )
    result = {
        "ripple_limit": tuning.ripple_limit,
        "ripple_limit_unit": "N m",
        "tables": tables,
        "figures": figures,
        "findings": sentences,
        "seeds": [tuning.seed, *(seeds or [])],
        "gain_sets": [
            {"controller": s.kind, "source": s.source, "gains": list(s.gains)} for s in sets
        ],
        "wall_time_s": time.perf_counter() - start,
    }
    path = build / "beyond.json"
    write_json_atomic(path, result)
    return path


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``beyond``."""
    parser = subparsers.add_parser(
        "beyond",
        help="beyond the paper: chattering-free tuning and robustness to payload",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--build", type=Path, default=Path("reports/build"), help="build folder")
    parser.add_argument(
        "--seeds", type=int, nargs="*", default=[], help="extra seeds tuned in BUILD/seeds/"
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the study; return the exit status."""
    start = time.perf_counter()
    path = build_beyond(args.build, args.seeds)
    print(f"beyond: {path} ({time.perf_counter() - start:.1f} s)")
    return 0
