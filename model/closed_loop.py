"""The closed loop, symbolically: one control period as a CasADi Function, and its inputs.

:func:`build_step` builds one control period on SX (the joint angles from the inverse
kinematics, what the sensors make of them, the control law with a zero-order hold, what
the drive applies, RK4 of the reduced dynamics, the disturbance, failure detection);
``model.rollout`` repeats it with ``mapaccum`` over the steps. The control-law
contract is in :mod:`model.simulation`, which evaluates these Functions compiled. The
sensors and the drive (:mod:`model.conditions`) are built into the graph only when they
are switched on, so the ideal settings give the ideal loop's graph.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from model.conditions import Drive, Sensors
from model.integrator import rk4_step

__all__ = ["CONTEXT_SIZE", "LoopSettings", "build_step", "computed_torque_law"]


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
    def n_loop_states(self) -> int:
        """Number of the loop's own states beside the plant's: the sensor and drive memory.

        The previous measured angle (3) for a differenced rate, the filtered rate (3) for a
        low-pass filter, the previous command (3) for a delay.
        """
        differenced = self.sensors.velocity == "difference"
        filtered = self.sensors.velocity_cutoff > 0
        return 3 * (int(differenced) + int(filtered) + self.drive.delay_periods)


def _wrap(angle: ca.SX) -> ca.SX:
    return ca.atan2(ca.sin(angle), ca.cos(angle))


def _measure(theta: ca.SX, noise: ca.SX, sensors: Sensors) -> ca.SX:
    """The measured angles: the true ones plus noise, rounded to whole encoder counts."""
    measured = theta + noise if sensors.noise_std > 0 else theta
    if sensors.encoder_counts:
        count = sensors.resolution
        measured = count * ca.floor(measured / count + 0.5)
    return measured


def build_step(robot, control_law: ca.Function, settings: LoopSettings) -> ca.Function:
    """One control period of the closed loop, as an SX Function.

    Parameters
    ----------
    robot : model.Robot3RRR
        The plant: supplies ``inverse_kinematics``, ``jacobians``, ``singularity_margin``
        and ``state_derivative``.
    control_law : casadi.Function
        ``(e, de, gains) -> tau``, see the module docstring.
    settings : LoopSettings
        Sampling period, substeps, failure thresholds, sensors and drive.

    Returns
    -------
    casadi.Function
        ``step(x, theta_d, dtheta_d, desired, d, noise, gains) -> (x_next, p, theta_a, tau,
        alive, saturated, theta_m)`` with ``x = [p; v; alive; z]`` (5 + n_loop_states):
        position (m), velocity (m/s), a 0/1 flag and the loop's own states (see
        :meth:`LoopSettings.n_loop_states`; :func:`initial_state` gives their start);
        ``desired = [p_d; v_d; a_d]`` (6,) the desired end-effector motion; ``noise`` (3,)
        the angle noise of this sample, rad. The other outputs describe the period: the
        true joint angles and the measured ones (rad), the torque the drives apply over it
        (N m, without the disturbance), and 1 when the command exceeded the torque limit.
    """
    _check_law(control_law)
    n_gains = control_law.size1_in(2)
    sensors, drive, h = settings.sensors, settings.drive, settings.control_period
    x = ca.SX.sym("x", 5 + settings.n_loop_states)
    theta_d = ca.SX.sym("theta_d", 3)
    dtheta_d = ca.SX.sym("dtheta_d", 3)
    desired = ca.SX.sym("desired", 6)
    d = ca.SX.sym("d", 3)
    noise = ca.SX.sym("noise", 3)
    gains = ca.SX.sym("gains", n_gains)
    p, v, alive = x[0:2], x[2:4], x[4]
    memory = iter(ca.vertsplit(x[5:], 3) if settings.n_loop_states else ())
    z_next = []
    theta_a, _ = robot.inverse_kinematics(p)
    theta_m = _measure(theta_a, noise, sensors)
    e = _wrap(theta_d - theta_m)
    if sensors.velocity == "true":
        j_a, _ = robot.jacobians(p)
        rate = j_a @ v
    else:
        theta_previous = next(memory)
        rate = _wrap(theta_m - theta_previous) / h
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
    x_new = integrate(x[0:4], tau + d, h)
    margin, _ = robot.singularity_margin(x_new[0:2])
    speed2 = ca.sumsqr(x_new[2:4])
    # Comparisons with NaN are false, so a NaN anywhere also ends the rollout here.
    ok = alive * (margin > settings.min_singularity_margin) * (speed2 < settings.max_speed**2)
    x_next = ca.vertcat(ca.if_else(ok, x_new, x[0:4]), ok, *z_next)
    return ca.Function(
        "closed_loop_step",
        [x, theta_d, dtheta_d, desired, d, noise, gains],
        [x_next, p, theta_a, tau, alive, saturated, theta_m],
        ["x", "theta_d", "dtheta_d", "desired", "d", "noise", "gains"],
        ["x_next", "p", "theta_a", "tau", "alive", "saturated", "theta_m"],
    )


#: Length of a law's ``context`` input: measured angles and rates (3 + 3), desired motion (6).
CONTEXT_SIZE = 12


def computed_torque_law(robot) -> ca.Function:
    """A task-space computed-torque law on the measured state: the model-based baseline.

    ``tau = inverse_dynamics(p, v, a_d + k_p (p_d - p) + k_d (v_d - v))``, the minimum-norm
    torques that give the end-effector the commanded acceleration, so that with an exact
    model, exact sensors and continuous control the error obeys ``e'' + k_d e' + k_p e = 0``.
    ``p`` and ``v`` are what the controller can know, estimated with its own model from the
    measured joints, as the fuzzy controllers' inputs are: ``p`` the closed-form forward
    kinematics of the measured active angles, ``v`` the least-squares solution of
    ``J_a(p) v = rate`` for the three measured rates (the same rate estimate as the other
    controllers').

    Parameters
    ----------
    robot : model.Robot3RRR
        The model the law inverts (it may differ from the simulated plant).

    Returns
    -------
    casadi.Function
        ``(e, de, gains, context) -> tau`` with ``gains = [k_p (1/s^2), k_d (1/s)]`` and
        ``context = [theta_m; rate; p_d; v_d; a_d]`` (:data:`CONTEXT_SIZE`, see the module
        docstring of :mod:`model.simulation`); ``e`` and ``de`` are unused.
    """
    e, de = ca.SX.sym("e", 3), ca.SX.sym("de", 3)
    gains, context = ca.SX.sym("gains", 2), ca.SX.sym("context", CONTEXT_SIZE)
    theta_m, rate = context[0:3], context[3:6]
    p_d, v_d, a_d = context[6:8], context[8:10], context[10:12]
    p = robot.forward_kinematics(theta_m)
    j_a, _ = robot.jacobians(p)
    v = ca.solve(j_a.T @ j_a, j_a.T @ rate)
    command = a_d + gains[0] * (p_d - p) + gains[1] * (v_d - v)
    tau = robot.inverse_dynamics(p, v, command, 0.0)
    return ca.Function(
        "computed_torque", [e, de, gains, context], [tau], ["e", "de", "gains", "context"], ["tau"]
    )


def _check_law(control_law: ca.Function) -> None:
    if not isinstance(control_law, ca.Function):
        raise TypeError(f"control_law must be a casadi.Function, got {type(control_law)!r}")
    if control_law.n_in() not in (3, 4) or control_law.n_out() < 1:
        raise ValueError(
            "control_law must take (e, de, gains) or (e, de, gains, context) and return tau "
            f"first, got inputs {control_law.name_in()} and outputs {control_law.name_out()}"
        )
    if control_law.n_in() == 4 and control_law.sparsity_in(3).shape != (CONTEXT_SIZE, 1):
        raise ValueError(
            f"control_law input 3 (context) must have shape ({CONTEXT_SIZE}, 1), "
            f"got {control_law.sparsity_in(3).shape}"
        )
    for i, name in enumerate(("e", "de")):
        if control_law.sparsity_in(i).shape != (3, 1):
            raise ValueError(
                f"control_law input {i} ({name}) must have shape (3, 1), "
                f"got {control_law.sparsity_in(i).shape}"
            )
    if control_law.sparsity_out(0).shape != (3, 1):
        raise ValueError(
            f"control_law output 0 (tau) must have shape (3, 1), "
            f"got {control_law.sparsity_out(0).shape}"
        )
