"""The control laws of the registered controllers, and their shared gain vector.

Every law is a CasADi ``law(e, de, gains) -> tau`` for
:class:`model.simulation.ClosedLoopSimulator`; the registry (:mod:`reports.control.registry`) names
them. All of them share the paper's 9-gain structure, gains in the order :data:`GAIN_NAMES`:
``K_p1..3, K_d1..3, K_o1..3``, one ``(K_p, K_d, K_o)`` per active joint (:func:`joint_gains`).

Sign convention
---------------
Table 1 maps (e = PB, de = Z) to NM: a large positive error asks for a negative output.
It is therefore written for ``e = measured - desired``. The simulator passes the control
law ``e = desired - measured`` (the usual convention, and the one the paper prints), so
each joint's torque is ``tau_i = K_o_i * FLC(sat(-K_p_i e_i), sat(-K_d_i de_i))``, a
negative feedback. Feeding the FLC ``+e`` as printed makes a positive feedback that drives
the robot out of its workspace (``error_sign=+1``, kept only to show that in a test). The
linear PD takes ``e = desired - measured`` directly: ``tau_i = K_o_i sat(K_p_i e_i + K_d_i
de_i)``, also a negative feedback.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np

__all__ = [
    "GAIN_NAMES", "GAIN_UNITS", "SLOPE_STEP", "joint_gains", "validate_gains", "surface_slopes",
    "unit_slope_scale", "fuzzy_control_law", "joint_law", "law_symbols", "named_law",
]  # fmt: skip

GAIN_NAMES: tuple[str, ...] = (
    "K_p1", "K_p2", "K_p3", "K_d1", "K_d2", "K_d3", "K_o1", "K_o2", "K_o3",
)  # fmt: skip
#: Units of the gains by kind, as the FLC inputs K_p e (e in rad) and K_d de (rad/s) read them.
GAIN_UNITS: dict[str, str] = {"p": "1/rad", "d": "s/rad", "o": "N m"}
#: Step of the central differences that give a normalised surface's slopes at the origin.
SLOPE_STEP = 1e-5


def surface_slopes(surface: Callable[[Any, Any], Any], h: float = SLOPE_STEP
                   ) -> tuple[float, float]:  # fmt: skip
    """Return ``(du/dx, du/dy)`` at the origin of a normalised map, by central differences.

    Parameters
    ----------
    surface : callable
        ``u(x, y)`` on numpy arrays (a controller's :attr:`Controller.surface`).
    h : float
        The step (dimensionless).
    """

    def u(e: float, de: float) -> float:
        return float(np.asarray(surface(np.array([e]), np.array([de])), dtype=float).ravel()[0])

    return (u(h, 0.0) - u(-h, 0.0)) / (2 * h), (u(0.0, h) - u(0.0, -h)) / (2 * h)


def unit_slope_scale(surface: Callable[[Any, Any], Any]) -> float:
    """The output factor that gives ``surface`` a unit slope in the error at the origin.

    ``1 / |du/dx(0, 0)|``: the T1 surface of Table 1 falls 1.53 times faster than the PD's
    (slope -1), the IT2 surface about as fast, so under the same gain box the T1 controller gets
    more small-signal stiffness ``K_o K_p |du/dx|`` for free; scaled by this factor every
    controller's stiffness is ``K_o K_p`` (the equal-stiffness variants ``t1_unit``,
    ``it2_unit``).

    Parameters
    ----------
    surface : callable
        ``u(x, y)``, a controller's normalised map.
    """
    slope, _ = surface_slopes(surface)
    if not (np.isfinite(slope) and slope != 0.0):
        raise ValueError(f"the surface has slope {slope} at the origin: no unit-slope scale")
    return 1.0 / abs(slope)


def joint_gains(gains: Any) -> tuple[Any, Any, Any]:
    """Split a 9-gain vector into ``(K_p, K_d, K_o)``, each of the 3 joints.

    Parameters
    ----------
    gains : numpy array or casadi.SX / MX of 9 entries, or a sequence
        In the order :data:`GAIN_NAMES`.

    Returns
    -------
    tuple
        ``(K_p, K_d, K_o)``: slices of 3 entries each, of the type of ``gains``.
    """
    return gains[0:3], gains[3:6], gains[6:9]


def validate_gains(gains: Sequence[float] | np.ndarray) -> np.ndarray:
    """Check a 9-gain vector (order :data:`GAIN_NAMES`) and return it as an array.

    Parameters
    ----------
    gains : sequence of float or numpy.ndarray
        The 9 gains.

    Returns
    -------
    numpy.ndarray, shape (9,)

    Raises
    ------
    ValueError
        Wrong length, NaN or infinite entries, or negative gains, naming the offender.
    """
    array = np.asarray(gains, dtype=float).ravel()
    if array.size != len(GAIN_NAMES):
        raise ValueError(
            f"expected {len(GAIN_NAMES)} gains ({', '.join(GAIN_NAMES)}), got {array.size}"
        )
    for name, value in zip(GAIN_NAMES, array, strict=True):
        if not math.isfinite(value):
            raise ValueError(f"gain {name} is {value}: gains must be finite")
        if value < 0:
            raise ValueError(f"gain {name} = {value} is negative: gains must be >= 0")
    return array


def law_symbols() -> tuple[ca.SX, ca.SX, ca.SX]:
    """Return the symbols ``(e, de, gains)`` of a law: 3 errors, 3 rates, the 9 gains."""
    return ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", len(GAIN_NAMES))


def named_law(name: str, e: ca.SX, de: ca.SX, gains: ca.SX, tau: ca.SX) -> ca.Function:
    """Return ``tau(e, de, gains)`` as the named ``casadi.Function`` the simulator takes.

    Parameters
    ----------
    name : str
        The Function's name (it names the generated C).
    e, de, gains : casadi.SX
        The inputs, as :func:`law_symbols` makes them.
    tau : casadi.SX
        The 3 joint torques, N m.
    """
    return ca.Function(name, [e, de, gains], [tau], ["e", "de", "gains"], ["tau"])


def fuzzy_control_law(
    fuzzy_controller: Any, *, error_sign: int = -1, output_scale: float = 1.0
) -> ca.Function:
    """The paper's three joint fuzzy controllers as one control law for the simulator.

    Parameters
    ----------
    fuzzy_controller : fuzzy.T1Controller or fuzzy.IT2Controller
        Supplies ``pd_function(e, de, k_p, k_d, k_o) -> u``.
    error_sign : {-1, +1}
        -1 (default) feeds the FLC ``measured - desired``, the convention Table 1 is
        written for (see the module docstring); +1 feeds it the printed
        ``desired - measured`` and gives a positive feedback.
    output_scale : float
        Factor on every joint's output gain ``K_o`` (1; :func:`unit_slope_scale` for the
        equal-stiffness variants).

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau`` with gains in the order :data:`GAIN_NAMES`.
    """
    if error_sign not in (-1, 1):
        raise ValueError(f"error_sign must be -1 or +1, got {error_sign!r}")
    name = "fuzzy_pd_law" if output_scale == 1.0 else "fuzzy_pd_law_scaled"
    return joint_law(name, fuzzy_controller.pd_function, 0, error_sign, output_scale)


def joint_law(
    name: str, pd: ca.Function, n_shared: int, error_sign: int = -1, output_scale: float = 1.0
) -> ca.Function:
    """Return the law of three joints, each one call of ``pd(e, de, k_p, k_d, k_o[, shared])``.

    Parameters
    ----------
    name : str
        The law's name.
    pd : casadi.Function
        One joint's PD-like controller.
    n_shared : int
        Decision variables after the 9 gains that every joint's call receives (the FOU).
    error_sign : {-1, +1}
        The sign of the error and rate fed to ``pd`` (see the module docstring).
    output_scale : float
        Factor on every ``K_o``.
    """
    e, de = ca.SX.sym("e", 3), ca.SX.sym("de", 3)
    gains = ca.SX.sym("gains", len(GAIN_NAMES) + n_shared)
    k_p, k_d, k_o = joint_gains(gains)
    if output_scale != 1.0:
        k_o = output_scale * k_o
    shared = [gains[len(GAIN_NAMES) :]] if n_shared else []
    # One joint's controller as a call, not inlined three times: the generated C holds its
    # body once, which keeps a rollout step in the instruction cache (a 6,000-step IT2
    # rollout: about 22 ms against 29 ms inlined, bit-identical results).
    joint = ca.Function(
        f"{pd.name()}_joint", pd.sx_in(), pd.call(pd.sx_in()), pd.name_in(), pd.name_out(),
        {"never_inline": True},
    )  # fmt: skip
    tau = ca.vertcat(
        *(
            joint(error_sign * e[i], error_sign * de[i], k_p[i], k_d[i], k_o[i], *shared)[0]
            for i in range(3)
        )
    )
    return named_law(name, e, de, gains, tau)
