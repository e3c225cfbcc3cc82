"""The paper's inconsistencies, found from its own numbers, and the assumptions we made.

The prose of each inconsistency is data: :data:`STATIC_INCONSISTENCIES` for what needs no
computation, and one function per computed check. :func:`assumptions` collects, from a
build's records, every value the paper leaves out and what we chose.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from reports.control.registry import controller
from reports.paper.tables import RMSE_TABLES, improvement
from reports.records.build_inputs import CASES, BuildInputs

#: Printed and recomputed improvements further apart than this (percentage points) are flagged.
IMPROVEMENT_TOL_PP = 0.05

#: Inconsistencies that need no computation: id, title, detail.
STATIC_INCONSISTENCIES: tuple[dict[str, str], ...] = (
    {"id": "S_ab_cos", "title": "S_ab printed as cos",
     "detail": "Below eqs. 28-29 S_abi is defined as cos(theta_a - theta_b), the same as "
               "C_abi; the Coriolis matrix needs sin(theta_a - theta_b) (eq. 26)."},
    {"id": "table1_sign", "title": "Sign of Table 1 against the printed error",
     "detail": "Table 1 maps (e = PB, de = Z) to NM, i.e. it is written for e = measured - "
               "desired; with the printed e = desired - measured the loop is a positive "
               "feedback. We feed the FLC measured - desired (reports/control/laws.py)."},
    {"id": "sso_weights", "title": "Maximisation in the SSO weights",
     "detail": "Eqs. 45-47 define best = max J and worst = min J (maximisation) while the "
               "tuning minimises the tracking error; we use best = min J, worst = max J."},
    {"id": "female_repulsion_sign", "title": "Sign of the female repulsion move (eq. 51)",
     "detail": "Eq. 51 prints + alpha Vibc (s_c - f); Cuevas et al. (2013) have - alpha Vibc "
               "(s_c - f) - beta Vibb (s_b - f). We follow the original article."},
    {"id": "figure_colours", "title": "Figure colours",
     "detail": "Figs 13/18 name T1 red and IT2 black, Figs 14/15 T1 blue and IT2 red, Fig 19 "
               "T1 red and IT2 blue: the legends contradict each other."},
)  # fmt: skip


def improvement_inconsistencies(paper: dict[str, Any]) -> list[dict[str, Any]]:
    """Return the printed improvements that disagree with the paper's own RMSE values."""
    out = []
    for number in RMSE_TABLES:
        for r in paper[f"table{number}"]["rows"]:
            recomputed = improvement(r["t1"], r["it2"])
            if abs(recomputed - r["improvement_pct"]) > IMPROVEMENT_TOL_PP:
                out.append(
                    {
                        "table": number,
                        "row": r["label_printed"],
                        "t1": r["t1"],
                        "it2": r["it2"],
                        "printed_pct": r["improvement_pct"],
                        "recomputed_pct": recomputed,
                    }
                )
    return out


def start_point_check(paper: dict[str, Any], our_start: Sequence[float]) -> dict[str, Any]:
    """Check whether the paper's start point is reachable by every chain of our geometry."""
    from model.parameters import RobotParameters

    robot = RobotParameters()
    start = np.asarray(paper["text"]["start_point_printed_m"], dtype=float)
    reach = robot.active_link_length + robot.passive_link_length
    dist = np.linalg.norm(robot.base_array - start, axis=1)
    ours = [float(v) for v in our_start]
    return {
        "start_m": start.tolist(),
        "our_start_m": ours,
        "reach_m": reach,
        "distance_to_base_joints_m": dist.tolist(),
        "unreachable_chains": [int(i) + 1 for i in np.flatnonzero(dist >= reach)],
    }


def paper_inconsistencies(paper: dict[str, Any], our_start: Sequence[float]
                          ) -> list[dict[str, Any]]:  # fmt: skip
    """Return the paper's inconsistencies, the computable ones computed from its numbers."""
    from model.parameters import RobotParameters

    t4 = {r["key"]: r["value"] for r in paper["table4"]["rows"]}
    t5 = {r["key"]: r for r in paper["table5"]["rows"]}
    t6 = {r["key"]: r for r in paper["table6"]["rows"]}
    link = RobotParameters().active_link_length
    j1 = t6["theta_1"]["t1"]
    side = abs(paper["text"]["square_corners_m"][1][0] - paper["text"]["square_corners_m"][0][0])
    sp = start_point_check(paper, our_start)
    bad = improvement_inconsistencies(paper)
    items = [
        {
            "id": "rmse_magnitudes",
            "title": "RMSE magnitudes and missing units",
            "detail": f"Tables 5-8 print no units. Read as metres, Table 5's T1 y RMSE of "
            f"{t5['y']['t1']} would be {t5['y']['t1'] / side:.1f} times the {side:.2f} m "
            f"side of the square; read as radians, Table 6's T1 joint-1 RMSE of {j1} "
            f"({math.degrees(j1):.1f} deg) would swing a {link} m active link by about "
            f"{j1 * link * 1e3:.0f} mm, again more than the square. We read mm and "
            "degrees (an interpretation).",
            "data": {
                "square_side_m": side,
                "table5_t1_y": t5["y"]["t1"],
                "table6_t1_joint1": j1,
                "active_link_length_m": link,
            },
        },
        {
            "id": "improvement_percentages",
            "title": "Printed improvements vs the printed RMSE",
            "detail": f"{len(bad)} printed improvement percentages differ from "
            "(T1 - IT2) / T1 x 100 applied to the paper's own values by more than "
            f"{IMPROVEMENT_TOL_PP} percentage points.",
            "data": bad,
        },
        {
            "id": "table4_K_o2",
            "title": "Table 4's K_o2",
            "detail": f"K_o2 = {t4['K_o2']} repeats the digits of K_d3 = {t4['K_d3']} and is two "
            f"orders below K_o1 = {t4['K_o1']} and K_o3 = {t4['K_o3']}: probably a "
            "copy error.",
            "data": {"K_o2": t4["K_o2"], "K_d3": t4["K_d3"]},
        },
        {
            "id": "start_point",
            "title": "Unreachable start point",
            "detail": "x(0) = y(0) = 0.125 m: on our geometry "
            + "; ".join(
                f"chain {i} cannot reach it (its base joint is "
                f"{sp['distance_to_base_joints_m'][i - 1]:.3f} m away, reach "
                f"{sp['reach_m']:.3f} m)"
                for i in sp["unreachable_chains"]
            )
            + f"; it is also off the square. We start at rest at {sp['our_start_m']} m.",
            "data": sp,
        },
    ]
    return items + [dict(item) for item in STATIC_INCONSISTENCIES]


# --------------------------------------------------------------------------- assumptions
def _jsonable_fields(obj: Any) -> dict[str, Any]:
    if dataclasses.is_dataclass(obj):
        return {
            f.name: getattr(obj, f.name)
            for f in dataclasses.fields(obj)
            if not f.name.startswith("_")
        }
    return {
        k: v
        for k, v in vars(obj).items()
        if not k.startswith("_") and isinstance(v, int | float | str | tuple | list | bool)
    }


def _sets_summary(sets: Sequence[dict[str, float]]) -> dict[str, list[float]]:
    return {
        "peaks": [round(t["peak"], 6) for t in sets],
        "half_widths": [round(t["peak"] - t["left"], 6) for t in sets],
        "heights": [t["height"] for t in sets],
    }


def _controller_description(name: str) -> dict[str, Any]:
    """Summarise a controller: its description and a fuzzy one's sets, rules, K, reducer."""
    spec = controller(name)
    desc: dict[str, Any] = {"description": spec.description}
    if spec.fuzzy is None:
        return desc
    fuzzy = spec.fuzzy()
    desc["class"] = type(fuzzy).__name__
    settings = getattr(fuzzy, "settings", None)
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


def assumptions(inputs: BuildInputs) -> dict[str, Any]:
    """Collect every value the paper leaves out and what we chose, from the build's records."""
    from model.parameters import RobotParameters

    made = inputs.made()
    scenarios, tuning = made.scenarios()
    first = scenarios[CASES[0]]
    return {
        "config_file": made.config_path,
        "robot": _jsonable_fields(RobotParameters()),
        "robot_units": "SI: m, kg, kg m^2, N m s/rad",
        "trajectory": _jsonable_fields(first.trajectory),
        "loop": dict(made.loop),
        "integrator": f"fixed-step RK4, {made.loop['substeps']} substep(s) per control period, "
                      "zero-order hold on the controller output",
        "disturbance": {k: {"amplitude_N_m": s.disturbance_amplitude,
                            "frequency_rad_s": s.disturbance_frequency}
                        for k, s in scenarios.items()},
        "tuning": _jsonable_fields(tuning),
        "tuning_used": {c: {"optimizer": inputs.tune[c].optimizer, "seed": inputs.tune[c].seed,
                            "cost_name": inputs.tune[c].cost_name,
                            "budget": inputs.tune[c].budget, "bounds": inputs.tune[c].bounds,
                            "settings": inputs.tune[c].optimizer_settings}
                        for c in inputs.controllers},
        "controllers": {c: _controller_description(c) for c in inputs.controllers},
        "error_sign": "the FLC is fed measured - desired (Table 1's convention)",
    }  # fmt: skip
