"""Matplotlib figures of the controllers: membership functions and control surfaces.

All functions draw on a given Axes or create a new :class:`matplotlib.figure.Figure`
(no pyplot state, no ``plt.show``), so they work under the Agg backend; each returns the
Axes it drew on (``ax.figure`` is the Figure).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from fuzzy.sets import IT2Partition, Partition

__all__ = ["plot_membership_functions", "plot_control_surface", "plot_surface_difference"]

_VARIABLES = ("error", "error_rate", "output")
_TITLES = {"error": "error $e$", "error_rate": r"error rate $\dot e$", "output": "output $u$"}


def plot_membership_functions(
    controller: Any, ax: Axes | None = None, variable: str = "error", n: int = 601
) -> Axes:
    """Plot a variable's membership functions (IT2: upper and lower, FOU shaded).

    Parameters
    ----------
    controller : T1Controller or IT2Controller
    ax : matplotlib.axes.Axes, optional
        Target axes; a new Figure is created when omitted.
    variable : {"error", "error_rate", "output"}
        Which partition to draw.
    n : int
        Number of abscissae on the universe [-1, 1].

    Returns
    -------
    matplotlib.axes.Axes
    """
    if variable not in _VARIABLES:
        raise ValueError(f"unknown variable {variable!r}; choose one of {_VARIABLES}")
    if ax is None:
        ax = Figure(figsize=(6.0, 3.0)).add_subplot()
    part = getattr(controller.settings, variable)
    x = np.linspace(-1.0, 1.0, n)
    colors = [f"C{i}" for i in range(10)]
    if isinstance(part, IT2Partition):
        for i, (label, up, lo) in enumerate(zip(part.labels, part.upper, part.lower, strict=True)):
            c = colors[i % len(colors)]
            mu_u, mu_l = up(x), lo(x)
            ax.fill_between(x, mu_l, mu_u, color=c, alpha=0.25, linewidth=0)
            ax.plot(x, mu_u, color=c, linewidth=1.2, label=label)
            ax.plot(x, mu_l, color=c, linewidth=1.0, linestyle="--")
        ax.set_title(
            f"IT2 sets of the {_TITLES[variable]} (solid: upper, dashed: lower, FOU shaded)"
        )
    elif isinstance(part, Partition):
        for i, (label, tri) in enumerate(zip(part.labels, part.sets, strict=True)):
            ax.plot(x, tri(x), color=colors[i % len(colors)], linewidth=1.2, label=label)
        ax.set_title(f"T1 sets of the {_TITLES[variable]}")
    else:  # pragma: no cover - settings validation forbids it
        raise TypeError(f"not a partition: {part!r}")
    ax.set_xlim(-1.0, 1.0)
    ax.set_ylim(0.0, 1.2)
    ax.set_xlabel(_TITLES[variable] + " (normalised)")
    ax.set_ylabel("membership grade")
    ax.legend(ncol=len(part.labels), fontsize="small", loc="upper center", frameon=False)
    return ax


def _surface(controller: Any, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    g = np.linspace(-1.0, 1.0, n)
    e, de = np.meshgrid(g, g)
    return e, de, np.asarray(controller(e, de))


def _draw(
    ax: Axes,
    e: np.ndarray,
    de: np.ndarray,
    z: np.ndarray,
    cmap: str,
    label: str,
    centred: bool = False,
) -> Any:
    if hasattr(ax, "plot_surface"):
        art = ax.plot_surface(e, de, z, cmap=cmap, linewidth=0, antialiased=True)
        ax.set_zlabel(label)
    else:
        levels: Any = 21
        if centred:  # symmetric colour scale around 0
            top = float(np.nanmax(np.abs(z))) or 1.0
            levels = np.linspace(-top, top, 21)
        art = ax.contourf(e, de, z, levels=levels, cmap=cmap)
        ax.set_aspect("equal")
    ax.set_xlabel("error $e$")
    ax.set_ylabel(r"error rate $\dot e$")
    return art


def plot_control_surface(controller: Any, ax: Axes | None = None, n: int = 41) -> Axes:
    """Plot ``u(e, de)`` over the input square [-1, 1]^2.

    Parameters
    ----------
    controller : T1Controller or IT2Controller
    ax : matplotlib.axes.Axes, optional
        A 3-D axes gives a surface, a 2-D axes filled contours; a new Figure with 3-D
        axes is created when omitted.
    n : int
        Grid points per input.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = Figure(figsize=(5.0, 4.0)).add_subplot(projection="3d")
    e, de, u = _surface(controller, n)
    art = _draw(ax, e, de, u, "viridis", "$u$")
    if not hasattr(ax, "plot_surface"):
        ax.figure.colorbar(art, ax=ax, label="$u$")
    kind = "IT2" if len(controller.output_names) == 3 else "T1"
    ax.set_title(f"{kind} control surface")
    return ax


def plot_surface_difference(t1: Any, it2: Any, ax: Axes | None = None, n: int = 41) -> Axes:
    """Plot ``u_IT2(e, de) - u_T1(e, de)`` over [-1, 1]^2 as filled contours.

    Parameters
    ----------
    t1 : T1Controller
    it2 : IT2Controller
    ax : matplotlib.axes.Axes, optional
        Target axes (2-D gives contours, 3-D a surface); a new Figure when omitted.
    n : int
        Grid points per input.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = Figure(figsize=(5.0, 4.0)).add_subplot()
    e, de, u1 = _surface(t1, n)
    _, _, u2 = _surface(it2, n)
    art = _draw(ax, e, de, u2 - u1, "coolwarm", r"$u_{IT2} - u_{T1}$", centred=True)
    if not hasattr(ax, "plot_surface"):
        ax.figure.colorbar(art, ax=ax, label=r"$u_{IT2} - u_{T1}$")
    ax.set_title("IT2 minus T1 control surface")
    return ax
