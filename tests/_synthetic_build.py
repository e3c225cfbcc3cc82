"""Tests of the report stages (figures, tables, render) on synthetic build folders.

The synthetic inputs follow the file contract of the tune and simulate stages exactly
(names, arrays, shapes, units, metric names) but their numbers are made up: they only
ever live in pytest's tmp folders, never in the real report.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reports.control.laws import GAIN_NAMES
from reports.control.registry import CONTROLLERS as REGISTRY
from reports.control.registry import report_controllers
from reports.files.paths import history_path, paper_sim_path, sim_path, tune_path
from reports.paper.data import paper_gains
from reports.records.typed import SimRecord, TuneRecord, made_with

#: The controllers the report pipeline builds (the registry's in_report entries).
CONTROLLERS = {name: REGISTRY[name] for name in report_controllers()}

N_SAMPLES = 2200  # 1.1 s at 0.5 ms: reaches the zoomed-torque window, cheap to draw
DT = 5e-4
BOUNDS = (0.01, 50.0)
SQUARE = np.array([[0.10, 0.27], [0.17, 0.27], [0.17, 0.33], [0.10, 0.33], [0.10, 0.27]])


# --------------------------------------------------------------------------- synthetic data
def _desired(n: int) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, 4.0, n)
    seg = np.minimum(s.astype(int), 3)
    u = (s - seg)[:, None]
    p = SQUARE[seg] + u * (SQUARE[seg + 1] - SQUARE[seg])
    theta = np.stack([1.3 + 2 * p[:, 0], 3.4 - 3 * p[:, 1], -0.8 + p.sum(axis=1)], axis=1)
    return p, theta


def _metrics(a: dict[str, np.ndarray]) -> dict[str, dict[str, float | str]]:
    e_p = a["p_desired"] - a["p"]
    e_q = a["theta_a_desired"] - a["theta_a"]
    tau = a["tau"]
    m: dict[str, tuple[float, str]] = {
        "rmse_x": (np.sqrt(np.mean(e_p[:, 0] ** 2)), "m"),
        "rmse_y": (np.sqrt(np.mean(e_p[:, 1] ** 2)), "m"),
        "rmse_cartesian": (np.sqrt(np.mean(np.sum(e_p**2, axis=1))), "m"),
        "rmse_joint": (np.sqrt(np.mean(np.sum(e_q**2, axis=1))), "rad"),
    }
    for j in range(3):
        m[f"rmse_theta_{j + 1}"] = (np.sqrt(np.mean(e_q[:, j] ** 2)), "rad")
        m[f"tau_rms_{j + 1}"] = (np.sqrt(np.mean(tau[:, j] ** 2)), "N m")
        m[f"tau_peak_{j + 1}"] = (np.max(np.abs(tau[:, j])), "N m")
        m[f"effort_{j + 1}"] = (np.sum(tau[:, j] ** 2) * DT, "N^2 m^2 s")
        m[f"chattering_{j + 1}"] = (np.sqrt(np.mean(np.diff(tau[:, j]) ** 2)), "N m")
    m["chattering_max"] = (max(m[f"chattering_{j}"][0] for j in (1, 2, 3)), "N m")
    return {k: {"value": float(v), "unit": u} for k, (v, u) in m.items()}


def write_synthetic_build(build: Path, seed: int = 0) -> Path:
    """Write tune_* and sim_* records of every registered controller, with made-up numbers."""
    rng = np.random.default_rng(seed)
    build.mkdir(parents=True, exist_ok=True)
    made = made_with(None)
    p_d, q_d = _desired(N_SAMPLES)
    t = np.arange(N_SAMPLES) * DT
    # IT2 tracks best, then the PD, then T1; torques in the same order; any other controller
    # of the report between IT2 and the PD
    amplitude = {"t1": 2e-3, "it2": 5e-4, "pd": 1e-3}
    torque = {"t1": 2.0, "it2": 1.0, "pd": 1.5}
    amplitude = {c: amplitude.get(c, 7e-4) for c in CONTROLLERS}
    torque = {c: torque.get(c, 1.2) for c in CONTROLLERS}
    for c, spec in CONTROLLERS.items():
        gains = rng.uniform(1.0, 40.0, 9)
        if c in ("t1", "it2"):
            gains[8 if c == "it2" else 0] = BOUNDS[1 if c == "it2" else 0]  # one on a bound
        gains = np.append(gains, [0.25, 0.6, 0.3, 0.9][: len(spec.gain_names) - 9])
        best = np.sort(rng.uniform(1e-4, 1e-2, 5))[::-1]
        tune = TuneRecord(
            controller=c,
            optimizer="sso",
            gains=tuple(gains.tolist()),
            gain_names=spec.gain_names,
            cost=float(best[-1]),
            cost_name="rmse_cartesian",
            cost_unit="m",
            case="I",
            seed=2013,
            budget=40,
            bounds=BOUNDS,
            optimizer_settings={"n_spiders": 6, "pf": 0.7, "n_iterations": 4},
            best_cost_history=tuple(best.tolist()),
            nfev=40,
            nit=4,
            n_failed=1,
            wall_time_s=1.5,
            compile_time_s=0.5,
            rollouts_per_s=40.0,
            message="iteration budget reached",
            cost_parameters={},
            made=made,
        )
        tune.write(tune_path(build, c))
        np.savez(
            history_path(tune_path(build, c)),
            positions=rng.uniform(0.01, 50, (40, len(spec.gain_names))),
            costs=np.append(rng.uniform(1e-4, 1e-1, 39), np.inf),
            iteration=np.repeat(np.arange(5), 8)[:40],
        )
        for case in ("I", "II"):
            dist = np.zeros((N_SAMPLES, 3))
            if case == "II":
                dist[:] = 0.5 * np.sin(10 * t)[:, None]
            a = amplitude[c] * (2.0 if case == "II" else 1.0)
            wobble = np.sin(2 * np.pi * 3 * t)[:, None]
            arrays = {
                "t": t,
                "p_desired": p_d,
                "p": p_d + a * wobble * np.array([1.0, 0.5]),
                "theta_a_desired": q_d,
                "theta_a": q_d + 5 * a * wobble * np.ones(3),
                "tau": torque[c] * np.cos(4 * t)[:, None] * np.array([1, 2, 3])
                + rng.normal(0.0, 0.01, (N_SAMPLES, 3)),
                "disturbance": dist,
            }
            np.savez(sim_path(build, c, case), **arrays)
            record = SimRecord(
                controller=c,
                case=case,
                gains=tuple(gains.tolist()),
                gain_names=GAIN_NAMES,
                gains_source=str(tune_path(build, c)),
                feasible=True,
                reason=None,
                wall_time_s=0.05,
                metrics=_metrics(arrays),
                made=made,
            )
            record.write(sim_path(build, c, case, ".json"))
            if spec.paper_table is None:
                continue
            # the paper's gains: here T1 tracks better and IT2 is infeasible in Case II
            arrays = dict(arrays, p=p_d + 0.3 * (arrays["p"] - p_d) * (10 if c == "it2" else 1))
            np.savez(paper_sim_path(build, c, case, ".npz"), **arrays)
            bad = c == "it2" and case == "II"
            SimRecord(
                controller=c,
                case=case,
                gains=tuple(paper_gains(c)),
                gain_names=GAIN_NAMES,
                gains_source="paper",
                feasible=not bad,
                reason="left the workspace at t = 0.2 s" if bad else None,
                wall_time_s=0.05,
                metrics=_metrics(arrays),
                made=made,
            ).write(paper_sim_path(build, c, case))
    return build
