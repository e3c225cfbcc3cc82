"""Membership-function and control-surface figures (Agg, no pyplot state)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from fuzzy import IT2Controller, T1Controller  # noqa: E402
from fuzzy.plots import (  # noqa: E402
    plot_control_surface,
    plot_membership_functions,
    plot_surface_difference,
)

T1 = T1Controller()
IT2 = IT2Controller()


def test_membership_functions_it2_shades_the_fou():
    ax = plot_membership_functions(IT2)
    assert isinstance(ax.figure, Figure)
    assert len(ax.lines) == 14  # upper and lower MF per label
    shaded = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(shaded) == 7
    upper_pb = ax.lines[-2].get_ydata()
    assert upper_pb.max() == pytest.approx(1.0) and ax.lines[-1].get_ydata().max() <= 0.8


def test_membership_functions_t1_on_given_axes():
    fig = Figure()
    ax = fig.add_subplot()
    out = plot_membership_functions(T1, ax=ax, variable="output")
    assert out is ax and len(ax.lines) == 7 and not ax.collections
    with pytest.raises(ValueError, match="unknown variable"):
        plot_membership_functions(T1, variable="speed")


def test_control_surfaces_and_difference(tmp_path):
    ax3 = plot_control_surface(IT2, n=11)
    assert ax3.name == "3d"
    ax2 = Figure().add_subplot()
    plot_control_surface(T1, ax=ax2, n=11)
    diff = plot_surface_difference(T1, IT2, n=11)
    # The drawn difference is the controllers' difference.
    g = np.linspace(-1, 1, 11)
    e, de = np.meshgrid(g, g)
    want = IT2(e, de) - T1(e, de)
    assert np.abs(want).max() > 1e-3
    levels = np.asarray(diff.collections[0].levels)
    assert levels[0] <= want.min() and levels[-1] >= want.max()
    assert levels[-1] - levels[0] < 1.5 * (want.max() - want.min())
    diff.figure.savefig(tmp_path / "diff.png")
    ax3.figure.savefig(tmp_path / "surf.png")
    assert (tmp_path / "diff.png").stat().st_size > 1000
