"""The paper's scenarios, the wiring of its 9-gain fuzzy PD controllers, and the tuning cost.

Everything here is read from ``reports/scenarios.toml`` (or a file of the same layout) so
that each assumption about the scenarios is written once. ``model`` knows nothing of
fuzzy logic and ``fuzzy`` nothing of the robot; this module joins them.

Sign convention
---------------
Table 1 maps (e = PB, de = Z) to NM: a large positive error asks for a negative output.
It is therefore written for ``e = measured - desired``. The simulator passes the control
law ``e = desired - measured`` (the usual convention, and the one the paper prints), so
each joint's torque is ``tau_i = K_o_i * FLC(sat(-K_p_i e_i), sat(-K_d_i de_i))``, a
negative feedback. Feeding the FLC ``+e`` as printed makes a positive feedback that drives
the robot out of its workspace (``error_sign=+1``, kept only to show that in a test).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from model import Robot3RRR
from model.simulation import ClosedLoopSimulator, LoopSettings, SimulationResult
from model.trajectory import WaypointTrajectory

__all__ = [
    "GAIN_NAMES",
    "COSTS",
    "DEFAULT_CONFIG",
    "Scenario",
    "TuningSettings",
    "load_config",
    "make_controller",
    "fuzzy_control_law",
    "validate_gains",
    "make_simulator",
    "scenario_simulator",
    "cost",
]

GAIN_NAMES: tuple[str, ...] = (
    "K_p1", "K_p2", "K_p3", "K_d1", "K_d2", "K_d3", "K_o1", "K_o2", "K_o3",
)  # fmt: skip
COSTS: dict[str, str] = {
    "rmse_cartesian": "m",
    "rmse_cartesian_ripple_limited": "m",
    "rmse_joint": "rad",
    "ise": "m^2 s",
    "iae": "m s",
    "itae": "m s^2",
}
DEFAULT_CONFIG = Path(__file__).with_name("scenarios.toml")


@dataclass(frozen=True)
class Scenario:
    """One of the paper's cases: a trajectory and an optional harmonic torque disturbance.

    Parameters
    ----------
    name : str
        ``"I"`` or ``"II"`` in the paper.
    description : str
        One line for tables and plots.
    trajectory : WaypointTrajectory
        Desired end-effector path.
    disturbance_amplitude : float
        Amplitude of ``A sin(w t)`` added on each active joint, N m (0: none).
    disturbance_frequency : float
        Its angular frequency ``w``, rad/s.
    loop : LoopSettings
        Control period and RK4 substeps.
    """

    name: str
    description: str
    trajectory: WaypointTrajectory
    disturbance_amplitude: float
    disturbance_frequency: float
    loop: LoopSettings

    def disturbance(self, t: np.ndarray) -> np.ndarray:
        """Disturbance torque at the times ``t`` (n,), s: shape (n, 3), N m."""
        value = self.disturbance_amplitude * np.sin(self.disturbance_frequency * np.asarray(t))
        return np.repeat(value[:, None], 3, axis=1)


@dataclass(frozen=True)
class TuningSettings:
    """SSO settings of the tuning stage (the paper's Table 2, and the quick budget).

    Parameters
    ----------
    n_spiders, n_iterations : int
        Population and iterations (the paper: 30 and 30).
    lower_bound, upper_bound : float
        The box of every gain (the paper: 0.01 and 50).
    cost : str
        The tuning cost, a key of :data:`COSTS`.
    seed : int
        SSO's seed.
    quick_n_spiders, quick_n_iterations : int
        The budget of ``make report QUICK=1``.
    ripple_limit : float
        Torque ripple limit of the ripple-limited cost, N m.
    """

    n_spiders: int
    n_iterations: int
    lower_bound: float
    upper_bound: float
    cost: str
    seed: int
    quick_n_spiders: int
    quick_n_iterations: int
    ripple_limit: float = 0.05


def _require(table: dict, key: str, where: str):
    if key not in table:
        raise ValueError(f"{where}: missing key {key!r}")
    return table[key]


def load_config(path: str | Path | None = None) -> tuple[dict[str, Scenario], TuningSettings]:
    """Read the scenarios and the tuning settings from a TOML file.

    Parameters
    ----------
    path : path-like, optional
        Default: ``reports/scenarios.toml``.

    Returns
    -------
    scenarios : dict of str to Scenario
        Keyed by case name (``"I"``, ``"II"``).
    tuning : TuningSettings

    Raises
    ------
    ValueError
        On a missing key, a malformed value, or a file that is not valid TOML.
    """
    path = Path(path) if path is not None else DEFAULT_CONFIG
    try:
        config = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: not valid TOML: {error}") from error
    where = str(path)
    traj = _require(config, "trajectory", where)
    loop_table = config.get("loop", {})
    try:
        trajectory = WaypointTrajectory(
            start=tuple(_require(traj, "start", f"{where} [trajectory]")),
            waypoints=tuple(tuple(w) for w in _require(traj, "waypoints", f"{where} [trajectory]")),
            segment_duration=traj.get("segment_duration", 0.5),
            hold_duration=traj.get("hold_duration", 0.5),
            profile=traj.get("profile", "quintic"),
        )
        loop = LoopSettings(**loop_table)
    except TypeError as error:
        raise ValueError(f"{where}: {error}") from error
    scenarios = {}
    for name, case in _require(config, "case", where).items():
        scenarios[name] = Scenario(
            name=name,
            description=str(case.get("description", f"Case {name}")),
            trajectory=trajectory,
            disturbance_amplitude=float(case.get("disturbance_amplitude", 0.0)),
            disturbance_frequency=float(case.get("disturbance_frequency", 0.0)),
            loop=loop,
        )
    tuning_table = _require(config, "tuning", where)
    try:
        tuning = TuningSettings(**tuning_table)
    except TypeError as error:
        raise ValueError(f"{where} [tuning]: {error}") from error
    if tuning.cost not in COSTS:
        raise ValueError(
            f"{where} [tuning]: unknown cost {tuning.cost!r}; choose from {list(COSTS)}"
        )
    return scenarios, tuning


def make_controller(kind: str, min_max: str = "fmin"):
    """Build the paper's T1 or IT2 fuzzy controller with the default sets.

    Parameters
    ----------
    kind : {"t1", "it2"}
        Which controller.
    min_max : {"fmin", "select", "arithmetic"}
        How min and max are written in the graph (see :class:`fuzzy.T1Settings`): the
        outputs are bit-identical; ``"select"`` runs about 1.6 times faster compiled and
        compiles about 5 times longer, so it pays only over many rollouts (tuning).
    """
    from fuzzy import IT2Controller, T1Controller

    controllers = {"t1": T1Controller, "it2": IT2Controller}
    if kind not in controllers:
        raise ValueError(f"unknown controller {kind!r}; choose from {sorted(controllers)}")
    return controllers[kind](min_max=min_max)


def fuzzy_control_law(controller, *, error_sign: int = -1) -> ca.Function:
    """The paper's three joint controllers as one control law for the simulator.

    Parameters
    ----------
    controller : fuzzy.T1Controller or fuzzy.IT2Controller
        Supplies ``pd_function(e, de, k_p, k_d, k_o) -> u``.
    error_sign : {-1, +1}
        -1 (default) feeds the FLC ``measured - desired``, the convention Table 1 is
        written for (see the module docstring); +1 feeds it the printed
        ``desired - measured`` and gives a positive feedback.

    Returns
    -------
    casadi.Function
        ``law(e, de, gains) -> tau`` with gains in the paper's order :data:`GAIN_NAMES`.
    """
    if error_sign not in (-1, 1):
        raise ValueError(f"error_sign must be -1 or +1, got {error_sign!r}")
    e = ca.SX.sym("e", 3)
    de = ca.SX.sym("de", 3)
    gains = ca.SX.sym("gains", 9)
    tau = ca.vertcat(
        *(
            controller.pd_function(
                error_sign * e[i], error_sign * de[i], gains[i], gains[3 + i], gains[6 + i]
            )[0]
            for i in range(3)
        )
    )
    return ca.Function("fuzzy_pd_law", [e, de, gains], [tau], ["e", "de", "gains"], ["tau"])


def validate_gains(gains: Sequence[float] | np.ndarray) -> np.ndarray:
    """Check a 9-gain vector (paper order :data:`GAIN_NAMES`) and return it as an array.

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


def make_simulator(
    kind: str,
    scenario: Scenario,
    *,
    robot: Robot3RRR | None = None,
    duration: float | None = None,
    compiled: bool = True,
    error_sign: int = -1,
    min_max: str = "fmin",
) -> ClosedLoopSimulator:
    """A compiled closed-loop simulator of controller ``kind`` on ``scenario``.

    Parameters
    ----------
    kind : {"t1", "it2"}
        Which fuzzy controller.
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    robot : Robot3RRR, optional
        Default: the documented default robot.
    duration : float, optional
        Simulate only the first ``duration`` seconds (default: the whole trajectory).
    compiled : bool
        Generate and compile C (default) or use CasADi's virtual machine.
    error_sign : {-1, +1}
        See :func:`fuzzy_control_law`.
    min_max : str
        See :func:`make_controller` (bit-identical results either way).
    """
    law = fuzzy_control_law(make_controller(kind, min_max), error_sign=error_sign)
    return scenario_simulator(law, scenario, robot=robot, duration=duration, compiled=compiled)


def scenario_simulator(
    law: ca.Function,
    scenario: Scenario,
    *,
    robot: Robot3RRR | None = None,
    duration: float | None = None,
    compiled: bool = True,
) -> ClosedLoopSimulator:
    """A compiled closed-loop simulator of any control law on ``scenario``.

    Parameters
    ----------
    law : casadi.Function
        ``(e, de, gains[, context]) -> tau``, see :mod:`model.simulation`.
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    robot : Robot3RRR, optional
        The plant (default: the documented default robot).
    duration : float, optional
        Simulate only the first ``duration`` seconds (default: the whole trajectory).
    compiled : bool
        Generate and compile C (default) or use CasADi's virtual machine.
    """
    disturbance = scenario.disturbance if scenario.disturbance_amplitude != 0.0 else None
    return ClosedLoopSimulator(
        robot if robot is not None else Robot3RRR(),
        law,
        scenario.trajectory,
        disturbance=disturbance,
        settings=scenario.loop,
        compiled=compiled,
        duration=duration,
    )


def cost(
    result: SimulationResult, name: str = "rmse_cartesian", *, ripple_limit: float = 0.05
) -> float:
    """Tuning cost of one rollout, +inf if it is infeasible.

    Parameters
    ----------
    result : SimulationResult
        One rollout.
    name : str
        A key of :data:`COSTS`: a metric of :func:`model.metrics.tracking_metrics`, or
        ``"rmse_cartesian_ripple_limited"`` (ours, beyond the paper): the Cartesian RMSE
        where every joint's torque ripple (``chattering_i``, the RMS torque change per
        control period) stays within ``ripple_limit``, multiplied by the worst ratio
        ``chattering_i / ripple_limit`` where it does not. It is continuous at the limit, so
        the optimiser sees how far outside a gain vector lies.
    ripple_limit : float
        Torque ripple limit, N m (default 0.05: a tenth of the Case II disturbance).

    Returns
    -------
    float
        The cost, in the unit :data:`COSTS` gives.
    """
    if name not in COSTS:
        raise ValueError(f"unknown cost {name!r}; choose from {list(COSTS)}")
    if not result.feasible:
        return math.inf
    if name == "rmse_cartesian_ripple_limited":
        if not ripple_limit > 0:
            raise ValueError(f"ripple_limit must be > 0 N m, got {ripple_limit!r}")
        ripple = max(result.metrics[f"chattering_{i}"][0] for i in (1, 2, 3))
        return result.metrics["rmse_cartesian"][0] * max(1.0, ripple / ripple_limit)
    return result.metrics[name][0]
