"""The report's plots: each draws one figure of a build's tune and simulate records.

Conventions throughout: each controller in its registered colour, the desired path in
black dashed; Cartesian quantities in mm, joint angles in degrees, torques in N m, time in
s. Errors are ``e = desired - actual``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from reports.config.units import M_TO_MM, RAD_TO_DEG  # noqa: E402
from reports.control.registry import PAPER_PAIR, controller  # noqa: E402
from reports.records.build_inputs import BuildInputs  # noqa: E402

DESIRED_STYLE: dict[str, Any] = {"color": "black", "linestyle": "--", "linewidth": 1.0}


# --------------------------------------------------------------------------- helpers
def _label(name: str) -> str:
    return controller(name).label


def _color(name: str) -> str:
    return controller(name).color


def _time(inputs: BuildInputs, controller: str, case: str) -> np.ndarray:
    return np.asarray(inputs.sim(controller, case).arrays["t"], dtype=float)


def _legend(fig: Figure, ax: plt.Axes) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(
            handles, labels, loc="outside upper right", ncol=len(labels), fontsize=8, frameon=False
        )


# --------------------------------------------------------------------------- Cartesian / joints
def draw_xy(inputs: BuildInputs, case: str) -> Figure:
    """Draw the x-y path of both controllers against the desired square, mm."""
    fig, ax = plt.subplots(figsize=(6.0, 5.2), layout="constrained")
    ref = inputs.sim(inputs.controllers[0], case).arrays["p_desired"] * M_TO_MM
    ax.plot(ref[:, 0], ref[:, 1], label="desired", **DESIRED_STYLE)
    for c in inputs.controllers:
        p = inputs.sim(c, case).arrays["p"] * M_TO_MM
        width = 2.4 if c == inputs.controllers[0] else 1.0  # the first drawn stays visible below
        ax.plot(p[:, 0], p[:, 1], color=_color(c), linewidth=width, label=_label(c))
        ax.plot(p[0, 0], p[0, 1], "o", color=_color(c), markersize=4)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Case {case}: end-effector path")
    return fig


def draw_xt(inputs: BuildInputs, case: str) -> Figure:
    """Draw x(t) and y(t) of both controllers with the desired ones, mm over s."""
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.5), sharex=True, layout="constrained")
    for j, (ax, name) in enumerate(zip(axes, ("x", "y"), strict=True)):
        t = _time(inputs, inputs.controllers[0], case)
        ref = inputs.sim(inputs.controllers[0], case).arrays["p_desired"][:, j] * M_TO_MM
        ax.plot(t, ref, label="desired", **DESIRED_STYLE)
        for c in inputs.controllers:
            ax.plot(
                _time(inputs, c, case),
                inputs.sim(c, case).arrays["p"][:, j] * M_TO_MM,
                color=_color(c),
                linewidth=1.0,
                label=_label(c),
            )
        ax.set_ylabel(f"{name} (mm)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    _legend(fig, axes[0])
    fig.suptitle(f"Case {case}: Cartesian position")
    return fig


def draw_cartesian_errors(inputs: BuildInputs, case: str) -> Figure:
    """Draw the Cartesian errors e_x, e_y = desired - actual, mm over s."""
    return _error_rows(
        inputs, case, ("x", "y"), lambda a, j: (a["p_desired"][:, j] - a["p"][:, j]) * M_TO_MM,
        "e_{} (mm)", f"Case {case}: Cartesian errors (desired - actual)", height=5.5,
    )  # fmt: skip


def draw_joint_errors(inputs: BuildInputs, case: str) -> Figure:
    """Draw the active-joint errors desired - actual, degrees over s."""

    def error(a: dict[str, np.ndarray], j: int) -> np.ndarray:
        return np.angle(np.exp(1j * (a["theta_a_desired"][:, j] - a["theta_a"][:, j]))) * RAD_TO_DEG

    return _error_rows(
        inputs, case, ("theta1", "theta2", "theta3"), error, "e_{} (deg)",
        f"Case {case}: active-joint errors (desired - actual)", height=7.0,
    )  # fmt: skip


def _error_rows(
    inputs: BuildInputs,
    case: str,
    names: Sequence[str],
    error: Callable[[dict[str, np.ndarray], int], np.ndarray],
    ylabel: str,
    title: str,
    height: float,
) -> Figure:
    """One row of axes per error component, both controllers in each, zero line dashed."""
    fig, axes = plt.subplots(
        len(names), 1, figsize=(8.0, height), sharex=True, layout="constrained"
    )
    for j, (ax, name) in enumerate(zip(axes, names, strict=True)):
        for c in inputs.controllers:
            ax.plot(
                _time(inputs, c, case),
                error(inputs.sim(c, case).arrays, j),
                color=_color(c),
                linewidth=1.0,
                label=_label(c),
            )
        ax.axhline(0.0, **DESIRED_STYLE)
        ax.set_ylabel(ylabel.format(name))
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    _legend(fig, axes[0])
    fig.suptitle(title)
    return fig


def draw_torques(inputs: BuildInputs, case: str) -> Figure:
    """Draw the controller torques (and the disturbance, if any), N m over s."""
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 7.0), sharex=True, layout="constrained")
    for j, ax in enumerate(axes):
        for c in inputs.controllers:
            a = inputs.sim(c, case).arrays
            ax.plot(
                _time(inputs, c, case),
                a["tau"][:, j],
                color=_color(c),
                linewidth=0.8,
                label=_label(c),
            )
        dist = inputs.sim(inputs.controllers[0], case).arrays.get("disturbance")
        if dist is not None and np.any(dist[:, j] != 0.0):
            ax.plot(
                _time(inputs, inputs.controllers[0], case),
                dist[:, j],
                color="0.5",
                linestyle=":",
                linewidth=1.0,
                label="disturbance",
            )
        ax.set_ylabel(f"tau_{j + 1} (N m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    _legend(fig, axes[0])
    fig.suptitle(f"Case {case}: active-joint torques from the controllers")
    return fig


#: Window of the zoomed torque figure, s: long enough for a few cycles of any chattering.
ZOOM_WINDOW_S: tuple[float, float] = (1.0, 1.04)


def draw_torque_zoom(inputs: BuildInputs, case: str) -> Figure:
    """Draw the torques over a short window, held per control period, N m over s."""
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 6.0), sharex=True, layout="constrained")
    lo, hi = ZOOM_WINDOW_S
    for j, ax in enumerate(axes):
        for c in inputs.controllers:
            t = _time(inputs, c, case)
            sel = (t >= lo) & (t <= hi)
            ax.plot(
                t[sel],
                inputs.sim(c, case).arrays["tau"][sel, j],
                color=_color(c),
                linewidth=0.9,
                drawstyle="steps-post",
                label=_label(c),
            )
        ax.set_ylabel(f"tau_{j + 1} (N m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    _legend(fig, axes[0])
    period_ms = inputs.made().loop["control_period"] * 1e3
    fig.suptitle(f"Case {case}: torques, zoom on {hi - lo:.2f} s (one step per {period_ms:g} ms)")
    return fig


def draw_deviation(inputs: BuildInputs) -> Figure:
    """Draw the disturbed (Case II) minus nominal (Case I) response, mm and deg over s."""
    fig, axes = plt.subplots(5, 1, figsize=(8.0, 10.0), sharex=True, layout="constrained")
    names = ("x (mm)", "y (mm)", "theta1 (deg)", "theta2 (deg)", "theta3 (deg)")
    for c in inputs.controllers:
        nominal, disturbed = inputs.sim(c, "I").arrays, inputs.sim(c, "II").arrays
        n = min(len(nominal["t"]), len(disturbed["t"]))
        t = np.asarray(disturbed["t"][:n])
        dev_p = (disturbed["p"][:n] - nominal["p"][:n]) * M_TO_MM
        dev_q = np.angle(np.exp(1j * (disturbed["theta_a"][:n] - nominal["theta_a"][:n])))
        series = [dev_p[:, 0], dev_p[:, 1], *(dev_q[:, j] * RAD_TO_DEG for j in range(3))]
        for ax, y in zip(axes, series, strict=True):
            ax.plot(t, y, color=_color(c), linewidth=0.9, label=_label(c))
    for ax, name in zip(axes, names, strict=True):
        ax.axhline(0.0, **DESIRED_STYLE)
        ax.set_ylabel(f"d{name}", fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    _legend(fig, axes[0])
    fig.suptitle("Deviation caused by the disturbance: Case II minus Case I")
    return fig


# --------------------------------------------------------------------------- tuning
def draw_convergence(inputs: BuildInputs) -> Figure:
    """Draw the best cost per optimizer iteration (and every evaluated cost), mm, log scale."""
    fig, ax = plt.subplots(figsize=(7.0, 4.5), layout="constrained")
    n = len(inputs.controllers)
    offsets = np.linspace(-0.12, 0.12, n) if n > 1 else [0.0]
    for offset, c in zip(offsets, inputs.controllers, strict=True):
        tune = inputs.tune[c]
        scale = M_TO_MM if tune.cost_unit == "m" else 1.0
        hist = inputs.history.get(c)
        if hist is not None and "costs" in hist:
            costs = np.asarray(hist["costs"], dtype=float) * scale
            it = np.asarray(hist.get("iteration", np.zeros_like(costs)), dtype=float)
            ok = np.isfinite(costs) & (costs > 0)
            ax.scatter(it[ok] + offset, costs[ok], s=6, color=_color(c), alpha=0.3, linewidths=0)
        best = np.asarray(tune.best_cost_history, dtype=float) * scale
        ax.plot(
            np.arange(len(best)),
            best,
            "-o",
            color=_color(c),
            markersize=3,
            label=f"{_label(c)} best so far",
        )
    ax.set_yscale("log")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("optimizer iteration")
    first = inputs.tune[inputs.controllers[0]]
    unit = "mm" if first.cost_unit == "m" else first.cost_unit
    name = first.cost_name
    ax.set_ylabel(f"{name} ({unit})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Tuning convergence (dots: every evaluated gain vector)")
    return fig


# --------------------------------------------------------------------------- fuzzy (Fig. 10)
def draw_membership(inputs: BuildInputs) -> Figure:
    """Draw the membership functions of the T1 and IT2 controllers (upper, lower, FOU)."""
    from fuzzy.plots import plot_membership_functions

    fuzzy = [c for c in inputs.controllers if controller(c).fuzzy is not None]
    fig, axes = plt.subplots(
        1, len(fuzzy), figsize=(5.5 * len(fuzzy), 3.8), layout="constrained", squeeze=False
    )
    for ax, c in zip(axes[0], fuzzy, strict=True):
        plot_membership_functions(controller(c).fuzzy(inputs.tune[c].gains), ax=ax)
        shared = (
            "error sets, tuned FOU" if controller(c).extra_bounds else "sets (same for e, de, u)"
        )
        ax.set_title(f"{_label(c)} {shared}")
        ax.set_xlabel("normalised universe (-)")
        ax.set_ylabel("membership (-)")
    return fig


def draw_surfaces(inputs: BuildInputs) -> Figure:
    """Draw the control surfaces FLC(e, de) of T1 and IT2 and their difference."""
    from fuzzy.plots import plot_surface_difference

    names = inputs.controllers
    n = len(names) + 1
    fig = plt.figure(figsize=(5.0 * n, 5.0))
    fig.subplots_adjust(left=0.02, right=0.96, bottom=0.1, top=0.9, wspace=0.12)
    for i, c in enumerate(names):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        x, y = np.meshgrid(np.linspace(-1.0, 1.0, 41), np.linspace(-1.0, 1.0, 41))
        surface = controller(c).surface(inputs.tune[c].gains)
        u = np.asarray(surface(x, y), dtype=float).reshape(x.shape)
        ax.plot_surface(x, y, u, cmap="viridis", linewidth=0, antialiased=True)
        ax.set_xlabel("scaled error K_p e (-)")
        ax.set_ylabel("scaled rate K_d de (-)")
        ax.set_zlabel("u (-)")
        ax.set_title("")
        ax.view_init(elev=28, azim=-135)
        ax.text2D(
            0.5,
            1.02,
            f"{_label(c)} control surface u(e, de) (normalised)",
            transform=ax.transAxes,
            ha="center",
            fontsize=11,
        )
    ax = fig.add_subplot(1, n, n)
    first, second = PAPER_PAIR
    plot_surface_difference(controller(first).surface(), controller(second).surface(), ax=ax, n=41)
    ax.set_title("IT2 minus T1 (normalised)")
    return fig
