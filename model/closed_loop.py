"""The closed loop, symbolically: one control period as a CasADi Function, and its inputs.

:func:`build_step` builds one control period on SX, for any described robot (the actuated
joints' coordinates from the inverse kinematics, what the sensors make of them, the control
law with a zero-order hold, what the drive applies, RK4 of the reduced dynamics, the
disturbance, failure detection); ``model.rollout`` repeats it with ``mapaccum`` over the
steps. The control-law contract is in :mod:`model.simulation`, which evaluates these
Functions compiled. The sensors and the drive (:mod:`model.conditions`) are built into the
graph only when they are switched on, so the ideal settings give the ideal loop's graph.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from model.conditions import Drive, Sensors
from model.integrator import rk4_step

__all__ = [
    "CONTEXT_SIZE",
    "LoopSettings",
    "actuated_size",
    "build_step",
    "computed_torque_law",
    "context_size",
    "end_effector_size",
]


@dataclass(frozen=True)
class LoopSettings:
    """Settings of the sampled closed loop.

    Parameters
    ----------
    control_period : float
        Sampling period of the controller, s; the paper's 0.5 ms.
    substeps : int
        RK4 substeps per control period. One is enough: doubling it changes every
        metric of the paper's scenarios by less than 1e-6 relative (see the substep study
        in ``tests/test_simulation.py`` and the README).
    min_singularity_margin : float
        Smallest admissible ``min_i |sin(theta_b_i - theta_a_i)|`` (a chain stretched
        or folded flat); below it the rollout stops as infeasible. 0.05 is about 2.9 deg.
    max_speed : float
        End-effector speed, m/s, above which the rollout is declared diverged (the paper's
        robot moves at 0.3 m/s at most).
    sensors : model.conditions.Sensors
        What the controller measures (default: the exact angles and the true rates).
    drive : model.conditions.Drive
        What the drives apply (default: the command itself, at once, unlimited).
    """

    control_period: float = 5e-4
    substeps: int = 1
    min_singularity_margin: float = 0.05
    max_speed: float = 20.0
    sensors: Sensors = field(default_factory=Sensors)
    drive: Drive = field(default_factory=Drive)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.control_period) and self.control_period > 0):
            raise ValueError(f"control_period must be > 0 s, got {self.control_period!r}")
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {self.substeps!r}")
        if not (0.0 <= self.min_singularity_margin < 1.0):
            raise ValueError(
                f"min_singularity_margin must lie in [0, 1), got {self.min_singularity_margin!r}"
            )
        if not (self.max_speed > 0):
            raise ValueError(f"max_speed must be > 0 m/s, got {self.max_speed!r}")
        if not isinstance(self.sensors, Sensors) or not isinstance(self.drive, Drive):
            raise ValueError("sensors and drive must be model.conditions.Sensors and Drive")

    @property
    def loop_memories(self) -> int:
        """How many memories of one value per actuated joint the loop keeps.

        The previous measured coordinate for a differenced rate, the filtered rate for a
        low-pass filter, the previous command for a delay: 0 to 3.
        """
        differenced = self.sensors.velocity == "difference"
        filtered = self.sensors.velocity_cutoff > 0
        return int(differenced) + int(filtered) + self.drive.delay_periods

    def loop_state_count(self, n_act: int) -> int:
        """Number of the loop's own states beside the plant's, for ``n_act`` actuated joints.

        Parameters
        ----------
        n_act : int
            The robot's actuated joints (:func:`actuated_size`).

        Returns
        -------
        int
            ``n_act`` per memory (:attr:`loop_memories`), in the order previous measurement,
            filtered rate, previous command.
        """
        return n_act * self.loop_memories

    @property
    def n_loop_states(self) -> int:
        """The loop's own states for the paper's robot (3 actuated joints): 3 per memory."""
        return self.loop_state_count(3)


def _wrap(angle: ca.SX) -> ca.SX:
    return ca.atan2(ca.sin(angle), ca.cos(angle))


def _wrap_angles(value: ca.SX, kinds: tuple[str, ...]) -> ca.SX:
    """Wrap the rows of revolute coordinates to (-pi, pi]; a prismatic one (m) is left alone."""
    if all(kind == "R" for kind in kinds):
        return _wrap(value)
    rows = [_wrap(value[i]) if kind == "R" else value[i] for i, kind in enumerate(kinds)]
    return ca.vertcat(*rows)


def _measure(
    theta: ca.SX, noise: ca.SX, sensors: Sensors, resolution: ca.DM | float | None = None
) -> ca.SX:
    """The measured coordinates: the true ones plus noise, rounded to whole encoder counts.

    ``resolution`` is one count per coordinate (rad, or m for a prismatic joint's scale);
    default the encoder's :attr:`~model.conditions.Sensors.resolution` for every one.
    """
    measured = theta + noise if sensors.noise_std > 0 else theta
    if sensors.encoder_counts:
        count = sensors.resolution if resolution is None else resolution
        measured = count * ca.floor(measured / count + 0.5)
    return measured


def end_effector_size(robot) -> int:
    """``n_ee``, the robot's end-effector coordinates: 2 for a point (x, y), 3 for a platform.

    Parameters
    ----------
    robot : model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The robot (its ``state_derivative`` takes ``[pose; velocity]``).

    Returns
    -------
    int
        Half the length of the robot's state.
    """
    return robot.state_derivative.size1_in(0) // 2


def actuated_size(robot) -> int:
    """``n_act``, the robot's actuated joints: the length of ``tau`` and of its coordinates.

    Parameters
    ----------
    robot : model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The robot.

    Returns
    -------
    int
        The rows of the actuated Jacobian ``J_a`` (3 for the paper's robot).
    """
    return robot.jacobians.size1_out(0)


def context_size(robot) -> int:
    """The length of a law's ``context`` input for ``robot``: ``2 n_act + 3 n_ee``.

    Parameters
    ----------
    robot : model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The robot.

    Returns
    -------
    int
        The measured coordinates and their rates (``n_act`` each), the desired pose, velocity
        and acceleration (``n_ee`` each); :data:`CONTEXT_SIZE` (12) for the paper's robot.
    """
    return 2 * actuated_size(robot) + 3 * end_effector_size(robot)


def _encoder_counts(robot, kinds: tuple[str, ...], sensors: Sensors) -> ca.DM | None:
    """One count per actuated coordinate: the encoder's for R, the linear scale's for P."""
    if all(kind == "R" for kind in kinds):
        return None
    scale = robot.description.prismatic_drive.scale_resolution
    return ca.DM([sensors.resolution if kind == "R" else scale for kind in kinds])


def build_step(robot, control_law: ca.Function, settings: LoopSettings) -> ca.Function:
    """One control period of the closed loop, as an SX Function.

    Parameters
    ----------
    robot : model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The plant (:class:`model.robot.Robot3RRR` for the paper's robot): supplies
        ``actuated_coordinates``, ``actuated_kinds``, ``jacobians``, ``singularity_margin``
        and ``state_derivative``. ``n_act`` actuated joints (:func:`actuated_size`), ``n_ee``
        end-effector coordinates (:func:`end_effector_size`).
    control_law : casadi.Function
        ``(e, de, gains[, context]) -> tau``, ``e``, ``de`` and ``tau`` of shape (n_act,),
        ``context`` of :func:`context_size`; see :mod:`model.simulation`.
    settings : LoopSettings
        Sampling period, substeps, failure thresholds, sensors and drive.

    Returns
    -------
    casadi.Function
        ``step(x, theta_d, dtheta_d, desired, d, noise, gains) -> (x_next, p, theta_a, tau,
        alive, saturated, theta_m)`` with ``x = [p; v; alive; z]``
        (``2 n_ee + 1 + settings.loop_state_count(n_act)``): the pose (m, and rad for a
        platform's phi), its velocity, a 0/1 flag and the loop's own states
        (:meth:`LoopSettings.loop_state_count`; :func:`model.closed_loop_inputs.initial_state`
        gives their start); ``theta_d``, ``dtheta_d``, ``d`` and ``noise`` (n_act,) the desired
        actuated coordinates and rates, the disturbance (N m, or N on a prismatic joint) and
        the measurement noise of this sample; ``desired = [p_d; v_d; a_d]`` (3 n_ee,) the
        desired end-effector motion. The other outputs describe the period: the true actuated
        coordinates and the measured ones (rad, or m for a prismatic joint), what the drives
        apply over it (without the disturbance), and 1 when the command exceeded the limit.
        Only revolute coordinates are wrapped to (-pi, pi] in the error and the differenced
        rate.

    Raises
    ------
    TypeError, ValueError
        A law that is not a Function or whose shapes do not fit the robot (see
        :func:`_check_law`).
    """
    _check_law(control_law, robot)
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    kinds = tuple(robot.actuated_kinds)
    n_gains = control_law.size1_in(2)
    sensors, drive, h = settings.sensors, settings.drive, settings.control_period
    x = ca.SX.sym("x", 2 * n_ee + 1 + settings.loop_state_count(n_act))
    theta_d = ca.SX.sym("theta_d", n_act)
    dtheta_d = ca.SX.sym("dtheta_d", n_act)
    desired = ca.SX.sym("desired", 3 * n_ee)
    d = ca.SX.sym("d", n_act)
    noise = ca.SX.sym("noise", n_act)
    gains = ca.SX.sym("gains", n_gains)
    p, v, alive = x[0:n_ee], x[n_ee : 2 * n_ee], x[2 * n_ee]
    memory = iter(ca.vertsplit(x[2 * n_ee + 1 :], n_act) if settings.loop_memories else ())
    z_next = []
    theta_a = robot.actuated_coordinates(p)
    theta_m = _measure(theta_a, noise, sensors, _encoder_counts(robot, kinds, sensors))
    e = _wrap_angles(theta_d - theta_m, kinds)
    if sensors.velocity == "true":
        j_a = robot.jacobians(p)[0]
        rate = j_a @ v
    else:
        theta_previous = next(memory)
        rate = _wrap_angles(theta_m - theta_previous, kinds) / h
        z_next.append(theta_m)
        if sensors.velocity_cutoff > 0:
            # First-order low pass, exact for an input held over the period.
            pole = math.exp(-2.0 * math.pi * sensors.velocity_cutoff * h)
            rate = pole * next(memory) + (1.0 - pole) * rate
            z_next.append(rate)
    de = dtheta_d - rate
    if control_law.n_in() == 4:
        # What a model-based law may know: the measured joints, not the plant's true state.
        tau = control_law(e, de, gains, ca.vertcat(theta_m, rate, desired))
    else:
        tau = control_law(e, de, gains)
    saturated = ca.SX(0.0)
    if math.isfinite(drive.torque_limit):
        limit = drive.torque_limit
        saturated = ca.mmax(ca.fabs(tau)) > limit
        tau = ca.fmin(ca.fmax(tau, -limit), limit)
    if drive.delay_periods:
        tau, command = next(memory), tau
        z_next.append(command)
    # The dynamics as a call, not inlined into each of RK4's four stages: the generated C
    # holds them once and the step stays in the instruction cache (bit-identical results;
    # a 6,000-step IT2 rollout about 17 ms against 22 ms with the stages inlined).
    ode = robot.state_derivative
    ode = ca.Function(
        f"{ode.name()}_call", ode.sx_in(), ode.call(ode.sx_in()), ode.name_in(),
        ode.name_out(), {"never_inline": True},
    )  # fmt: skip
    integrate = rk4_step(ode, settings.substeps)
    x_new = integrate(x[0 : 2 * n_ee], tau + d, h)
    margins = robot.singularity_margin(x_new[0:n_ee])
    margin = margins[0]
    speed2 = ca.sumsqr(x_new[n_ee : n_ee + 2])  # the point's linear speed, m/s
    # Comparisons with NaN are false, so a NaN anywhere also ends the rollout here.
    ok = alive * (margin > settings.min_singularity_margin) * (speed2 < settings.max_speed**2)
    if "parallel_margin" in robot.singularity_margin.name_out():
        # A platform also stops at a parallel (type II) singularity.
        parallel = margins[robot.singularity_margin.index_out("parallel_margin")]
        ok = ok * (parallel > settings.min_singularity_margin)
    x_next = ca.vertcat(ca.if_else(ok, x_new, x[0 : 2 * n_ee]), ok, *z_next)
    return ca.Function(
        "closed_loop_step",
        [x, theta_d, dtheta_d, desired, d, noise, gains],
        [x_next, p, theta_a, tau, alive, saturated, theta_m],
        ["x", "theta_d", "dtheta_d", "desired", "d", "noise", "gains"],
        ["x_next", "p", "theta_a", "tau", "alive", "saturated", "theta_m"],
    )


#: Length of a law's ``context`` input for the paper's robot: measured angles and rates
#: (3 + 3), desired motion (6); :func:`context_size` gives any robot's.
CONTEXT_SIZE = 12


def computed_torque_law(robot) -> ca.Function:
    """A task-space computed-torque law on the measured state: the model-based baseline.

    ``tau = inverse_dynamics(p, v, a_d + k_p (p_d - p) + k_d (v_d - v))``, the minimum-norm
    torques that give the end-effector the commanded acceleration, so that with an exact
    model, exact sensors and continuous control the error obeys ``e'' + k_d e' + k_p e = 0``.
    ``p`` and ``v`` are what the controller can know, estimated with its own model from the
    measured joints, as the fuzzy controllers' inputs are: ``p`` the forward kinematics of the
    measured actuated coordinates (closed form for a point, Newton from the workspace's centre
    for a platform), ``v`` the least-squares solution of ``J_a(p) v = rate`` for the measured
    rates (the same rate estimate as the other controllers'). A redundant robot's preload is 0.

    Parameters
    ----------
    robot : model.builder.RobotModel or model.builder_platform.PlatformRobotModel
        The model the law inverts (it may differ from the simulated plant); ``n_act``
        actuated joints, ``n_ee`` end-effector coordinates (:func:`actuated_size`,
        :func:`end_effector_size`).

    Returns
    -------
    casadi.Function
        ``(e, de, gains, context) -> tau`` with ``gains = [k_p (1/s^2), k_d (1/s)]`` and
        ``context = [theta_m; rate; p_d; v_d; a_d]`` (:func:`context_size`, 12 for the paper's
        robot, see the module docstring of :mod:`model.simulation`); ``e``, ``de`` and
        ``tau`` of shape (n_act,); ``e`` and ``de`` are unused.

    Raises
    ------
    NotImplementedError
        A robot whose inverse dynamics is not defined (two or more redundant actuators).
    """
    n_act, n_ee = actuated_size(robot), end_effector_size(robot)
    e, de = ca.SX.sym("e", n_act), ca.SX.sym("de", n_act)
    gains, context = ca.SX.sym("gains", 2), ca.SX.sym("context", context_size(robot))
    theta_m, rate = context[0:n_act], context[n_act : 2 * n_act]
    start = 2 * n_act
    p_d = context[start : start + n_ee]
    v_d = context[start + n_ee : start + 2 * n_ee]
    a_d = context[start + 2 * n_ee : start + 3 * n_ee]
    p = robot.forward_kinematics(theta_m)
    j_a = robot.jacobians(p)[0]
    v = ca.solve(j_a.T @ j_a, j_a.T @ rate)
    command = a_d + gains[0] * (p_d - p) + gains[1] * (v_d - v)
    redundancy = n_act - n_ee
    preload = 0.0 if redundancy == 1 else ca.DM.zeros(redundancy)
    tau = robot.inverse_dynamics(p, v, command, preload)
    return ca.Function(
        "computed_torque", [e, de, gains, context], [tau], ["e", "de", "gains", "context"], ["tau"]
    )


def _check_law(control_law: ca.Function, robot=None) -> None:
    """Refuse a law that is not a Function or whose shapes do not fit the robot.

    ``robot`` None checks against the paper's robot (3 actuated joints, a point).
    """
    if not isinstance(control_law, ca.Function):
        raise TypeError(f"control_law must be a casadi.Function, got {type(control_law)!r}")
    if control_law.n_in() not in (3, 4) or control_law.n_out() < 1:
        raise ValueError(
            "control_law must take (e, de, gains) or (e, de, gains, context) and return tau "
            f"first, got inputs {control_law.name_in()} and outputs {control_law.name_out()}"
        )
    if robot is None:
        n_act, n_context, which = 3, CONTEXT_SIZE, "the paper's robot"
    else:
        n_act, n_context = actuated_size(robot), context_size(robot)
        description = getattr(robot, "description", None)
        which = repr(description.name) if description is not None else type(robot).__name__
    actuators = f"{which} has n_act = {n_act} actuated joints"
    if control_law.n_in() == 4 and control_law.sparsity_in(3).shape != (n_context, 1):
        raise ValueError(
            f"control_law input 3 (context) must have shape ({n_context}, 1) "
            f"(2 n_act + 3 n_ee; {actuators}), got {control_law.sparsity_in(3).shape}"
        )
    for i, name in enumerate(("e", "de")):
        if control_law.sparsity_in(i).shape != (n_act, 1):
            raise ValueError(
                f"control_law input {i} ({name}) must have shape ({n_act}, 1) ({actuators}), "
                f"got {control_law.sparsity_in(i).shape}"
            )
    if control_law.sparsity_out(0).shape != (n_act, 1):
        raise ValueError(
            f"control_law output 0 (tau) must have shape ({n_act}, 1) ({actuators}), "
            f"got {control_law.sparsity_out(0).shape}"
        )
