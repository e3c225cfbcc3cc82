"""The registry of controllers: the one place where every controller of the pipeline is named.

Each entry of :data:`CONTROLLERS` gives a controller's control-law factory (a CasADi
``law(e, de, gains) -> tau`` for :class:`model.simulation.ClosedLoopSimulator`), its gain
names, its label and colour for tables and figures, and the paper's gain table when the paper
tuned it, and its roles: whether it is fuzzy (:attr:`Controller.is_fuzzy`), a baseline the
others are compared against (``baseline``), and in the report (``in_report``). Every
command-line choice, figure legend, table column, ``report.mk``'s lists (``it2rrr list make``)
and the tests' sets are read from here: adding a controller is one entry below, its law
written beside it from the blocks of :mod:`reports.control.laws` (the shared gain vector,
the sign convention, one joint's call per joint).

Every law is built for a number of actuated joints, ``spec.law(n_joints=3)`` (the paper's
robot, the default: 9 gains, the names of :data:`GAIN_NAMES`); ``spec.names(n)`` are its
decision variables and ``spec.check_gains(vector, n)`` checks them (without ``n``, the joints
are read from the vector's length). :func:`search_bounds` gives the search box: the scenario
file's Table 2 box for every gain, or a robot's own box per gain kind
(:attr:`model.description.RobotDescription.gain_box`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from reports.control.laws import (
    GAIN_KINDS,
    GAIN_NAMES,
    GAIN_UNITS,
    PAPER_JOINTS,
    SLOPE_STEP,
    check_joint_count,
    fuzzy_control_law,
    gain_names,
    joint_gains,
    joint_law,
    law_symbols,
    named_law,
    surface_slopes,
    unit_slope_scale,
    validate_gains,
)

__all__ = [
    "GAIN_NAMES",
    "GAIN_UNITS",
    "SLOPE_STEP",
    "PAPER_PAIR",
    "Controller",
    "CONTROLLERS",
    "controller",
    "controller_names",
    "check_joint_gains",
    "joint_count",
    "report_controllers",
    "search_bounds",
    "surface_slopes",
    "unit_slope_scale",
    "joint_output_gains",
    "joint_gains",
    "validate_gains",
    "fuzzy_control_law",
    "pd_control_law",
    "fou_control_law",
]

#: The paper compares these two controllers; its improvement is (first - second) / first.
PAPER_PAIR: tuple[str, str] = ("t1", "it2")


def _pd_surface(x: Any, y: Any) -> np.ndarray:
    """The PD's normalised map in Table 1's convention (inputs measured - desired)."""
    return -np.clip(np.asarray(x, dtype=float) + np.asarray(y, dtype=float), -1.0, 1.0)


def _joints_of(size: int, n_own: int, n_joints: int | None) -> int:
    """The joints of a vector of ``size`` values: ``n_joints``, else read from the size.

    A size that fits no joint count gives the paper's 3, so the message names its 9 gains.
    """
    if n_joints is not None:
        return check_joint_count(n_joints)
    joints, rest = divmod(size - n_own, 3)
    return joints if rest == 0 and joints >= 1 else PAPER_JOINTS


def check_joint_gains(gains: Any, n_joints: int | None = None) -> np.ndarray:
    """Check the gains of a law without variables of its own; return them as an array.

    Parameters
    ----------
    gains : sequence of float
        ``3 n_joints`` gains, order :func:`reports.control.laws.gain_names`.
    n_joints : int, optional
        Actuated joints; None reads them from the length (3 when it fits none).

    Raises
    ------
    ValueError
        As :func:`validate_gains`.
    """
    array = np.asarray(gains, dtype=float).ravel()
    return validate_gains(array, _joints_of(array.size, 0, n_joints))


@dataclass(frozen=True)
class Controller:
    """One controller of the pipeline.

    Parameters
    ----------
    name : str
        Identifier used in file names and on the command line (``t1``).
    label : str
        Name in tables and legends (``T1``).
    color : str
        Matplotlib colour of its lines in every figure.
    description : str
        One line for the report.
    law : callable
        ``law(n_joints=3) -> casadi.Function`` ``(e, de, gains) -> tau``: one joint
        controller per actuated joint (3: the paper's robot).
    surface : callable
        ``surface(gains=None) -> u(x, y)``: the controller's normalised map of the scaled inputs
        ``x = K_p (measured - desired)``, ``y = K_d (rate)`` to ``u`` in [-1, 1], in Table
        1's sign convention (decreasing); for control surfaces and small-signal gains. A
        controller whose sets are tuned (``it2_fou``) needs its tuned vector ``gains``;
        without it, its untuned sets.
    fuzzy : callable or None
        ``fuzzy(gains=None) -> fuzzy controller`` (the sets of the tuned vector ``gains``,
        as ``surface``) for the membership-function figure and the C export; None for a
        controller without fuzzy sets.
    paper_table : str or None
        Key of the paper's tuned-gain table in ``reports/paper/paper_data.json`` (``table3``), or
        None when the paper did not tune this controller.
    baseline : bool
        A baseline: what the fuzzy controllers are compared against (the linear PD), a row
        of the report's baselines table and a pair of the study's tests. Independent of
        whether a controller is fuzzy (:attr:`is_fuzzy`).
    gain_names : tuple of str
        The decision variables on the paper's robot, in order: the shared 9-gain structure
        :data:`GAIN_NAMES`, then the controller's own (see ``extra_bounds``); :meth:`names`
        gives them for any number of joints.
    extra_bounds : tuple of (float, float)
        The search box of each decision variable after the joints' gains (none by default).
    check_gains : callable
        ``check_gains(vector, n_joints=None)`` raises ``ValueError`` for a vector the law
        does not admit and returns it as an array; ``n_joints`` None reads the joints from
        the vector's length (default :func:`check_joint_gains`).
    output_scale : callable or None
        ``output_scale() -> float``, the factor the law applies to every ``K_o`` (the
        equal-stiffness variants); None: 1. The export bakes it into ``K_o``
        (:func:`joint_output_gains`).
    in_report : bool
        Tuned, simulated and shown by ``make report`` (``it2rrr list controllers
        --in-report``); the others are for ``it2rrr tune``/``simulate`` and studies.
    """

    name: str
    label: str
    color: str
    description: str
    law: Callable[..., ca.Function]
    surface: Callable[..., Callable[[Any, Any], Any]]
    fuzzy: Callable[..., Any] | None = None
    paper_table: str | None = None
    baseline: bool = False
    gain_names: tuple[str, ...] = GAIN_NAMES
    extra_bounds: tuple[tuple[float, float], ...] = ()
    check_gains: Callable[..., np.ndarray] = check_joint_gains
    output_scale: Callable[[], float] | None = None
    in_report: bool = True

    @property
    def own_names(self) -> tuple[str, ...]:
        """The controller's own decision variables, after the joints' gains (the FOU's)."""
        return self.gain_names[len(GAIN_NAMES) :]

    def names(self, n_joints: int = PAPER_JOINTS) -> tuple[str, ...]:
        """The decision variables of the law of ``n_joints`` joints, in order.

        Parameters
        ----------
        n_joints : int
            Actuated joints (3: :attr:`gain_names`).
        """
        return gain_names(n_joints) + self.own_names

    @property
    def is_fuzzy(self) -> bool:
        """Whether the controller has fuzzy sets (``fuzzy`` is given): .fis/FML, MF figures."""
        return self.fuzzy is not None


def _t1(gains: Any = None) -> Any:
    from fuzzy import T1Controller

    return T1Controller()


def _it2(gains: Any = None) -> Any:
    from fuzzy import IT2Controller

    return IT2Controller()


def _it2_fou(gains: Any = None) -> Any:
    """The IT2 controller of the tuned FOU (the last 4 entries); the paper's FOU without gains."""
    from fuzzy import IT2Controller
    from fuzzy.fou import FOU_NAMES, controller_with_fou

    if gains is None:
        return IT2Controller()
    return controller_with_fou(np.asarray(gains, dtype=float)[-len(FOU_NAMES) :])


def _unit(factory: Callable[..., Any]) -> tuple[Callable[[], float], Callable[..., Any]]:
    """The output scale and the scaled surface of a fuzzy controller's unit-slope variant."""

    def scale() -> float:
        return unit_slope_scale(factory())

    def surface(gains: Any = None) -> Callable[[Any, Any], Any]:
        base, factor = factory(gains), scale()
        return lambda x, y: factor * np.asarray(base(x, y), dtype=float)

    return scale, surface


_T1_UNIT, _IT2_UNIT = _unit(_t1), _unit(_it2)


def _check_fou_gains(gains: Any, n_joints: int | None = None) -> np.ndarray:
    from fuzzy.fou import FOU_NAMES, check_fou

    array = np.asarray(gains, dtype=float).ravel()
    n = _joints_of(array.size, len(FOU_NAMES), n_joints)
    names = gain_names(n) + FOU_NAMES
    if array.size != len(names):
        raise ValueError(f"expected {len(names)} values ({', '.join(names)}), got {array.size}")
    validate_gains(array[: 3 * n], n)
    check_fou(array[3 * n :])
    return array


def _fou_names() -> tuple[tuple[str, ...], tuple[tuple[float, float], ...]]:
    from fuzzy.fou import FOU_BOUNDS, FOU_NAMES

    return GAIN_NAMES + FOU_NAMES, FOU_BOUNDS


def fou_control_law(n_joints: int = PAPER_JOINTS) -> ca.Function:
    """The IT2 controllers of the joints with their input FOU as 4 more gains.

    Parameters
    ----------
    n_joints : int
        Actuated joints (3: the paper's robot).

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau`` with gains ``gain_names(n_joints) + FOU_NAMES``: the
        joints' gains, then the FOU ``[w_e, h_e, w_de, h_de]`` shared by every joint
        (:mod:`fuzzy.fou`). Fed ``measured - desired`` as :func:`fuzzy_control_law`.
    """
    from fuzzy.fou import FOU_NAMES, fou_pd_function

    return joint_law("it2_fou_pd_law", fou_pd_function(), len(FOU_NAMES), n_joints=n_joints)


def pd_control_law(n_joints: int = PAPER_JOINTS) -> ca.Function:
    """The linear PD with the fuzzy controllers' gain structure, as a control law.

    ``tau_i = K_o_i * sat(K_p_i e_i + K_d_i de_i)`` with ``sat`` clipping to [-1, 1], as
    the fuzzy controllers' normalised output is bounded; ``e = desired - measured`` (rad,
    or m for a prismatic joint), so this is a negative feedback.

    Parameters
    ----------
    n_joints : int
        Actuated joints (3: the paper's robot, 9 gains).

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau`` with gains in the order :func:`gain_names`.
    """
    e, de, gains = law_symbols(n_joints)
    k_p, k_d, k_o = joint_gains(gains, n_joints)
    tau = k_o * ca.fmin(ca.fmax(k_p * e + k_d * de, -1.0), 1.0)
    return named_law("linear_pd_law", e, de, gains, tau)


#: Every controller, in report order. One entry per controller; see the module docstring.
CONTROLLERS: dict[str, Controller] = {
    "t1": Controller(
        name="t1", label="T1", color="#1f77b4",
        description="PD-like Type-1 Mamdani fuzzy controller (the paper's Table 1 rules)",
        law=lambda n_joints=PAPER_JOINTS: fuzzy_control_law(_t1(), n_joints=n_joints),
        surface=_t1, fuzzy=_t1, paper_table="table3",
    ),
    "it2": Controller(
        name="it2", label="IT2", color="#d62728",
        description="PD-like interval Type-2 Mamdani fuzzy controller, Karnik-Mendel",
        law=lambda n_joints=PAPER_JOINTS: fuzzy_control_law(_it2(), n_joints=n_joints),
        surface=_it2, fuzzy=_it2, paper_table="table4",
    ),
    "pd": Controller(
        name="pd", label="PD", color="#2ca02c",
        description="linear PD with the same gains, tau = K_o sat(K_p e + K_d de)",
        law=pd_control_law,
        surface=lambda gains=None: _pd_surface, baseline=True,
    ),
    "it2_fou": Controller(
        name="it2_fou", label="IT2 (tuned FOU)", color="#9467bd",
        description="the IT2 controller with its lower-MF half-width and height of each input "
        "tuned with the gains (fuzzy.fou)",
        law=fou_control_law, surface=_it2_fou, fuzzy=_it2_fou,
        gain_names=_fou_names()[0], extra_bounds=_fou_names()[1], check_gains=_check_fou_gains,
    ),
    "t1_unit": Controller(
        name="t1_unit", label="T1 (unit slope)", color="#17becf",
        description="T1 with its output scaled to a unit slope at the origin: K_o K_p is its "
        "small-signal stiffness, as for the PD and IT2 (unit slope)",
        law=lambda n_joints=PAPER_JOINTS: fuzzy_control_law(
            _t1(), output_scale=_T1_UNIT[0](), n_joints=n_joints),
        surface=_T1_UNIT[1], fuzzy=_t1, output_scale=_T1_UNIT[0], in_report=False,
    ),
    "it2_unit": Controller(
        name="it2_unit", label="IT2 (unit slope)", color="#ff7f0e",
        description="IT2 with its output scaled to a unit slope at the origin: K_o K_p is its "
        "small-signal stiffness, as for the PD and T1 (unit slope)",
        law=lambda n_joints=PAPER_JOINTS: fuzzy_control_law(
            _it2(), output_scale=_IT2_UNIT[0](), n_joints=n_joints),
        surface=_IT2_UNIT[1], fuzzy=_it2, output_scale=_IT2_UNIT[0], in_report=False,
    ),
}  # fmt: skip


def controller_names() -> tuple[str, ...]:
    """Return the names of every registered controller, in report order."""
    return tuple(CONTROLLERS)


def report_controllers() -> tuple[str, ...]:
    """Return the controllers that ``make report`` tunes and shows (``in_report``), in order."""
    return tuple(name for name, spec in CONTROLLERS.items() if spec.in_report)


def paper_controllers(names: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """Return the controllers (of ``names``, default the report's) whose gains the paper published.

    Parameters
    ----------
    names : tuple of str, optional
        Controller names (default: :func:`report_controllers`).
    """
    return tuple(c for c in (names or report_controllers()) if controller(c).paper_table)


def joint_count(name: str, gains: Any) -> int:
    """The actuated joints of controller ``name``'s decision vector ``gains`` (by its length).

    Parameters
    ----------
    name : str
        A registered controller.
    gains : sequence of float
        Its decision vector (checked: :attr:`Controller.check_gains`).
    """
    spec = controller(name)
    vector = spec.check_gains(gains)
    return (vector.size - len(spec.own_names)) // 3


def joint_output_gains(name: str, gains: Any) -> tuple[Any, Any, Any]:
    """Each joint's ``(K_p, K_d, K_o)`` as the joint's fuzzy controller receives them.

    ``K_o`` times the controller's ``output_scale`` (the equal-stiffness variants), which the
    exported C and the .fis/FML files bake in. The joints are read from the vector's length.

    Parameters
    ----------
    name : str
        A registered controller.
    gains : sequence of float
        Its decision vector.
    """
    n_joints = joint_count(name, gains)
    k_p, k_d, k_o = joint_gains(np.asarray(gains, dtype=float), n_joints)
    spec = controller(name)
    return k_p, k_d, k_o if spec.output_scale is None else spec.output_scale() * k_o


def controller(name: str) -> Controller:
    """Return the registered controller ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`CONTROLLERS`.

    Raises
    ------
    ValueError
        For an unknown name, listing the registered ones.
    """
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose from {list(CONTROLLERS)}") from None


def search_bounds(
    name: str, tuning: Any, box: Any = None, n_joints: int = PAPER_JOINTS
) -> list[tuple[float, float]]:
    """Return the search box of controller ``name``, one ``(low, high)`` per decision variable.

    Parameters
    ----------
    name : str
        A registered controller.
    tuning : reports.config.tuning.TuningSettings
        Supplies ``bounds``, the box of every gain when ``box`` is None (the paper's Table 2);
        the controller's own variables have their own boxes (``extra_bounds``).
    box : model.description.GainBox, optional
        A robot's box per gain kind (its ``p``, ``d`` and ``o`` intervals), which replaces
        ``tuning.bounds``.
    n_joints : int
        Actuated joints (3: the paper's robot, 9 gains).

    Returns
    -------
    list of tuple
        In the order of the controller's :meth:`Controller.names` for ``n_joints``.
    """
    spec = controller(name)
    n = check_joint_count(n_joints)
    if box is None:
        joints = [tuning.bounds] * (3 * n)
    else:
        joints = [tuple(getattr(box, kind)) for kind in GAIN_KINDS for _ in range(n)]
    return joints + list(spec.extra_bounds)
