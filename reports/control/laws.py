"""The control laws of the registered controllers, and their shared gain vector.

Every law is a CasADi ``law(e, de, gains) -> tau`` for
:class:`model.simulation.ClosedLoopSimulator`; the registry (:mod:`reports.control.registry`) names
them. All of them share the paper's gain structure, one ``(K_p, K_d, K_o)`` per actuated joint
(:func:`joint_gains`), in the order :func:`gain_names` gives for ``n`` joints: ``K_p1..n,
K_d1..n, K_o1..n``; the paper's robot has 3 (:data:`GAIN_NAMES`, 9 gains). Every law of ``n``
joints is ``n`` calls of the same one-joint function (:func:`joint_law`), so a robot's law
differs from the paper's only in its number of calls.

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

Units
-----
The gains' units follow the joint's kind: for a revolute joint ``K_p`` in 1/rad, ``K_d`` in
s/rad and ``K_o`` in N m (:data:`GAIN_UNITS`); for a prismatic joint the error is in m and the
output a force, so ``K_p`` in 1/m, ``K_d`` in s/m and ``K_o`` in N (:data:`PRISMATIC_GAIN_UNITS`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np

__all__ = [
    "GAIN_KINDS", "GAIN_NAMES", "GAIN_UNITS", "PAPER_JOINTS", "PRISMATIC_GAIN_UNITS", "SLOPE_STEP",
    "check_joint_count", "gain_names", "joint_gains", "validate_gains", "surface_slopes",
    "unit_slope_scale", "fuzzy_control_law", "joint_law", "law_symbols", "named_law",
]  # fmt: skip

#: The paper's robot's actuated joints: the default of every law and gain vector here.
PAPER_JOINTS = 3
#: The kinds of gain of one joint, in the order of the vector: ``K_p``, ``K_d``, ``K_o``.
GAIN_KINDS: tuple[str, ...] = ("p", "d", "o")


def check_joint_count(n_joints: object) -> int:
    """Return ``n_joints`` if it is a count of actuated joints (an int >= 1), else refuse it.

    Parameters
    ----------
    n_joints : int
        The actuated joints a law or gain vector is for.

    Raises
    ------
    ValueError
        For a bool, a non-integer or a count below 1, naming the value.
    """
    if isinstance(n_joints, bool) or not isinstance(n_joints, (int, np.integer)):
        raise ValueError(f"n_joints must be an integer >= 1, got {n_joints!r:.40}")
    if n_joints < 1:
        raise ValueError(f"n_joints must be an integer >= 1, got {n_joints}")
    return int(n_joints)


def gain_names(n_joints: int = PAPER_JOINTS) -> tuple[str, ...]:
    """The gain names of ``n_joints`` actuated joints: ``K_p1..n, K_d1..n, K_o1..n``.

    Parameters
    ----------
    n_joints : int
        Actuated joints (3 for the paper's robot, :data:`GAIN_NAMES`).

    Returns
    -------
    tuple of str
        ``3 n_joints`` names, joint index from 1.
    """
    n = check_joint_count(n_joints)
    return tuple(f"K_{kind}{i}" for kind in GAIN_KINDS for i in range(1, n + 1))


#: The paper's 9 gains: ``K_p1..3, K_d1..3, K_o1..3``.
GAIN_NAMES: tuple[str, ...] = gain_names(PAPER_JOINTS)
#: Units of the gains of a revolute joint by kind, as the FLC inputs K_p e (e in rad) and
#: K_d de (rad/s) read them and as K_o scales the output to a torque.
GAIN_UNITS: dict[str, str] = {"p": "1/rad", "d": "s/rad", "o": "N m"}
#: Units of the gains of a prismatic joint by kind: its error is in m, its output a force.
PRISMATIC_GAIN_UNITS: dict[str, str] = {"p": "1/m", "d": "s/m", "o": "N"}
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


def joint_gains(gains: Any, n_joints: int = PAPER_JOINTS) -> tuple[Any, Any, Any]:
    """Split a gain vector into ``(K_p, K_d, K_o)``, each of the ``n_joints`` joints.

    Parameters
    ----------
    gains : numpy array or casadi.SX / MX of at least ``3 n_joints`` entries, or a sequence
        In the order :func:`gain_names`; entries past ``3 n_joints`` (a controller's own
        variables) are left out.
    n_joints : int
        Actuated joints (3: the paper's robot).

    Returns
    -------
    tuple
        ``(K_p, K_d, K_o)``: slices of ``n_joints`` entries each, of the type of ``gains``.
    """
    n = check_joint_count(n_joints)
    return gains[0:n], gains[n : 2 * n], gains[2 * n : 3 * n]


def validate_gains(gains: Sequence[float] | np.ndarray, n_joints: int = PAPER_JOINTS) -> np.ndarray:
    """Check a gain vector of ``n_joints`` joints (order :func:`gain_names`), return an array.

    Parameters
    ----------
    gains : sequence of float or numpy.ndarray
        The ``3 n_joints`` gains (9 for the paper's robot).
    n_joints : int
        Actuated joints.

    Returns
    -------
    numpy.ndarray, shape (3 n_joints,)

    Raises
    ------
    ValueError
        Wrong length, NaN or infinite entries, or negative gains, naming the offender.
    """
    names = gain_names(n_joints)
    array = np.asarray(gains, dtype=float).ravel()
    if array.size != len(names):
        raise ValueError(f"expected {len(names)} gains ({', '.join(names)}), got {array.size}")
    for name, value in zip(names, array, strict=True):
        if not math.isfinite(value):
            raise ValueError(f"gain {name} is {value}: gains must be finite")
        if value < 0:
            raise ValueError(f"gain {name} = {value} is negative: gains must be >= 0")
    return array


def law_symbols(n_joints: int = PAPER_JOINTS) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Return the symbols ``(e, de, gains)`` of a law: ``n`` errors, ``n`` rates, ``3 n`` gains.

    Parameters
    ----------
    n_joints : int
        Actuated joints (3: the paper's robot, 9 gains).
    """
    n = check_joint_count(n_joints)
    return ca.SX.sym("e", n), ca.SX.sym("de", n), ca.SX.sym("gains", 3 * n)


def named_law(name: str, e: ca.SX, de: ca.SX, gains: ca.SX, tau: ca.SX) -> ca.Function:
    """Return ``tau(e, de, gains)`` as the named ``casadi.Function`` the simulator takes.

    Parameters
    ----------
    name : str
        The Function's name (it names the generated C).
    e, de, gains : casadi.SX
        The inputs, as :func:`law_symbols` makes them.
    tau : casadi.SX
        The joint torques (N m) or forces (N), one per actuated joint.
    """
    return ca.Function(name, [e, de, gains], [tau], ["e", "de", "gains"], ["tau"])


def fuzzy_control_law(
    fuzzy_controller: Any,
    *,
    error_sign: int = -1,
    output_scale: float = 1.0,
    n_joints: int = PAPER_JOINTS,
) -> ca.Function:
    """One joint fuzzy controller per actuated joint as one control law for the simulator.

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
    n_joints : int
        Actuated joints (3: the paper's robot).

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau`` with gains in the order :func:`gain_names`.
    """
    if error_sign not in (-1, 1):
        raise ValueError(f"error_sign must be -1 or +1, got {error_sign!r}")
    name = "fuzzy_pd_law" if output_scale == 1.0 else "fuzzy_pd_law_scaled"
    return joint_law(
        name, fuzzy_controller.pd_function, 0, error_sign, output_scale, n_joints=n_joints
    )


def joint_law(
    name: str,
    pd: ca.Function,
    n_shared: int,
    error_sign: int = -1,
    output_scale: float = 1.0,
    *,
    n_joints: int = PAPER_JOINTS,
) -> ca.Function:
    """Return the law of ``n_joints`` joints, each a call of ``pd(e, de, k_p, k_d, k_o[, shared])``.

    Parameters
    ----------
    name : str
        The law's name.
    pd : casadi.Function
        One joint's PD-like controller.
    n_shared : int
        Decision variables after the ``3 n_joints`` gains that every joint's call receives
        (the FOU).
    error_sign : {-1, +1}
        The sign of the error and rate fed to ``pd`` (see the module docstring).
    output_scale : float
        Factor on every ``K_o``.
    n_joints : int
        Actuated joints (3: the paper's robot).

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau``, ``e``, ``de`` and ``tau`` of ``n_joints`` entries,
        ``gains`` of ``3 n_joints + n_shared``.
    """
    n = check_joint_count(n_joints)
    e, de = ca.SX.sym("e", n), ca.SX.sym("de", n)
    gains = ca.SX.sym("gains", 3 * n + n_shared)
    k_p, k_d, k_o = joint_gains(gains, n)
    if output_scale != 1.0:
        k_o = output_scale * k_o
    shared = [gains[3 * n :]] if n_shared else []
    # One joint's controller as a call, not inlined per joint: the generated C holds its
    # body once, which keeps a rollout step in the instruction cache (a 6,000-step IT2
    # rollout: about 22 ms against 29 ms inlined, bit-identical results).
    joint = ca.Function(
        f"{pd.name()}_joint", pd.sx_in(), pd.call(pd.sx_in()), pd.name_in(), pd.name_out(),
        {"never_inline": True},
    )  # fmt: skip
    tau = ca.vertcat(
        *(
            joint(error_sign * e[i], error_sign * de[i], k_p[i], k_d[i], k_o[i], *shared)[0]
            for i in range(n)
        )
    )
    return named_law(name, e, de, gains, tau)
