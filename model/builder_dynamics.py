"""Equations of motion of a described robot (point end effector, k RRR legs), from one Lagrangian.

Every link with its own mass, centre of mass and inertia from the description, any set of
actuated R joints, ``k`` legs; the paper's 3-RRR (:class:`model.robot.Robot3RRR`) is one of
them. The derivation is that of :mod:`model.dynamics` (read its docstring): the kinetic
energy in open-chain coordinates ``q = [theta_a; theta_b]`` (2k), the joint-space mass
matrix, bias and Christoffel Coriolis matrix by differentiation, the KKT form (a) with the
loop closures of :func:`model.builder_kinematics.loop_closure_legs_expr`, and the reduced
task-space form (b) through ``W = dq/dp``. The actuated joint coordinates ``s`` (see
:mod:`model.builder_kinematics`) receive the torques: the generalised force is
``Q = S^T (tau - tau_f(s_dot))`` with ``s = S q``, so ``W^T Q = J_a^T (tau - tau_f)``.

The operation order of each expression is that of the dedicated three-chain model the paper's
robot had before it was built here: reordering one changes the bits of the compiled rollouts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca

from model.builder_kinematics import (
    ActuatedJoint,
    inverse_kinematics_legs_expr,
    joint_directions_legs_expr,
    loop_closure_legs_expr,
    to_actuated_expr,
)
from model.description import Leg, RevoluteDrive
from model.dynamics import solve_2x2

__all__ = [
    "LegJointSpace",
    "LegReducedSymbols",
    "drive_friction_torque",
    "generalised_force_legs_expr",
    "kinetic_energy_legs_expr",
]


def kinetic_energy_legs_expr(
    cos_q: ca.SX, sin_q: ca.SX, qdot: ca.SX, legs: Sequence[Leg], point_mass: float
) -> ca.SX:
    """Kinetic energy of every link of k open RRR legs, plus a point mass at the point.

    Each link contributes
    ``m |v_com|^2 / 2 + J omega^2 / 2``, the centre-of-mass velocity differentiated along the
    circle coordinates; the point mass rides on the mean of the legs' tips (p on the
    constraint manifold).

    Parameters
    ----------
    cos_q, sin_q : SX, shape (2k, 1)
        Cosines and sines of ``q = [theta_a; theta_b]``.
    qdot : SX, shape (2k, 1)
        Joint rates in rad/s.
    legs : sequence of Leg
        k RRR legs, their links' length, mass, com (m from the joint before) and inertia
        (kg m^2 about the com).
    point_mass : float
        kg, the payload at the point (0: none).

    Returns
    -------
    SX, scalar
        Kinetic energy in J.
    """
    leg_count = len(legs)
    circle = ca.vertcat(cos_q, sin_q)
    circle_rate = ca.vertcat(-sin_q * qdot, cos_q * qdot)

    def direction(k: int) -> ca.SX:
        return ca.vertcat(cos_q[k], sin_q[k])

    energy = ca.SX(0)
    tips = []
    for i, leg in enumerate(legs):
        proximal, distal = leg.links
        base = ca.DM(leg.base)
        com_active = base + proximal.com * direction(i)
        passive_joint = base + proximal.length * direction(i)
        com_passive = passive_joint + distal.com * direction(leg_count + i)
        tips.append(passive_joint + distal.length * direction(leg_count + i))
        velocity_active = ca.jtimes(com_active, circle, circle_rate)
        velocity_passive = ca.jtimes(com_passive, circle, circle_rate)
        energy += 0.5 * proximal.mass * ca.sumsqr(velocity_active)
        energy += 0.5 * proximal.inertia * qdot[i] ** 2
        energy += 0.5 * distal.mass * ca.sumsqr(velocity_passive)
        energy += 0.5 * distal.inertia * qdot[leg_count + i] ** 2
    if point_mass > 0.0:
        tip_sum = tips[0]
        for tip in tips[1:]:
            tip_sum = tip_sum + tip
        velocity_tip = ca.jtimes(tip_sum / float(leg_count), circle, circle_rate)
        energy += 0.5 * point_mass * ca.sumsqr(velocity_tip)
    return energy


def drive_friction_torque(rate: Any, drive: RevoluteDrive | None, tanh: Any = ca.tanh) -> Any:
    """Friction torque of the actuated joints: viscous plus smooth Coulomb, from the drive.

    ``f s_dot + f_c tanh(s_dot / v_c)``, the model of :func:`model.dynamics.friction_torque`
    with the description's ``[drive.R]`` coefficients; the Coulomb term is left out when
    ``f_c = 0`` (and everything when there is no drive).

    Parameters
    ----------
    rate : SX or numpy.ndarray, shape (n_act,)
        Actuated joint rates in rad/s.
    drive : RevoluteDrive or None
        ``viscous`` (N m s/rad), ``coulomb`` (N m), ``coulomb_velocity`` (rad/s).
    tanh : callable
        The backend's tanh.

    Returns
    -------
    same type as ``rate``
        N m, the torque the friction takes from each actuated joint.
    """
    viscous = drive.viscous if drive is not None else 0.0
    torque = viscous * rate
    if drive is not None and drive.coulomb > 0.0:
        torque = torque + drive.coulomb * tanh(rate / drive.coulomb_velocity)
    return torque


def generalised_force_legs_expr(
    active_force: ca.SX, actuated: Sequence[ActuatedJoint], leg_count: int
) -> ca.SX:
    """``Q = S^T f`` on q from the net actuated-joint torques ``f = tau - tau_f``.

    Parameters
    ----------
    active_force : SX, shape (n_act, 1)
        N m per actuated joint.
    actuated : sequence of (int, int)
        :func:`model.builder_kinematics.actuated_joints`.
    leg_count : int
        k.

    Returns
    -------
    SX, shape (2k, 1)
        N m: a base joint's torque on its theta_a; an elbow's on theta_b, and its reaction
        (minus it) on the theta_a of the link carrying its motor.
    """
    if list(actuated) == [(i, 0) for i in range(leg_count)]:
        return ca.vertcat(active_force, ca.SX.zeros(leg_count))
    force: list[ca.SX] = [ca.SX(0)] * (2 * leg_count)
    for row, (leg_index, joint) in enumerate(actuated):
        if joint == 0:
            force[leg_index] = force[leg_index] + active_force[row]
        else:
            force[leg_count + leg_index] = force[leg_count + leg_index] + active_force[row]
            force[leg_index] = force[leg_index] - active_force[row]
    return ca.vertcat(*force)


class LegJointSpace:
    """Joint-space Lagrangian terms of k open RRR legs as CasADi SX Functions.

    The ``*_circle`` Functions take the joint angles as their cosines and sines, which lets the
    reduced model feed them unit vectors computed algebraically from the geometry (no
    trigonometric calls in the compiled hot path); the others take q.

    Parameters
    ----------
    legs : sequence of Leg
        k RRR legs.
    point_mass : float
        kg at the end-effector point.

    Attributes
    ----------
    kinetic_energy_circle, mass_matrix_circle, bias_circle, coriolis_matrix_circle : Function
        ``(cos_q, sin_q[, qdot]) ->`` T (J), M_q (2k x 2k, kg m^2), h (2k, N m), C_q (kg m^2/s).
    kinetic_energy, mass_matrix, bias, coriolis_matrix : casadi.Function
        The same of the angles: ``(q, qdot) -> T``; ``q -> M_q``; ``(q, qdot) -> h``;
        ``(q, qdot) -> C_q`` with ``C_q qdot = h``.
    constraint, constraint_jacobian, constraint_drift : casadi.Function
        ``q -> Phi`` (2 (k - 1), m); ``q -> Phi_q`` (m/rad); ``(q, qdot) -> d/dt(Phi_q) qdot``.
    """

    def __init__(self, legs: Sequence[Leg], point_mass: float) -> None:
        size = 2 * len(legs)
        cos_q = ca.SX.sym("cos_q", size)
        sin_q = ca.SX.sym("sin_q", size)
        qdot = ca.SX.sym("qdot", size)
        circle = ca.vertcat(cos_q, sin_q)
        circle_rate = ca.vertcat(-sin_q * qdot, cos_q * qdot)
        circle_per_angle = ca.vertcat(ca.diag(-sin_q), ca.diag(cos_q))

        energy = kinetic_energy_legs_expr(cos_q, sin_q, qdot, legs, point_mass)
        momentum = ca.gradient(energy, qdot)
        mass = ca.hessian(energy, qdot)[0]
        energy_per_angle = circle_per_angle.T @ ca.gradient(energy, circle)
        bias = ca.jtimes(momentum, circle, circle_rate) - energy_per_angle
        rate_jacobian = ca.jacobian(mass @ qdot, circle) @ circle_per_angle
        mass_rate = ca.reshape(ca.jtimes(ca.vec(mass), circle, circle_rate), size, size)
        coriolis = 0.5 * (mass_rate + rate_jacobian - rate_jacobian.T)

        names = ["cos_q", "sin_q"]
        self.kinetic_energy_circle = ca.Function(
            "joint_kinetic_energy_circle", [cos_q, sin_q, qdot], [energy], [*names, "qdot"], ["T"]
        )
        self.mass_matrix_circle = ca.Function(
            "joint_mass_matrix_circle", [cos_q, sin_q], [mass], names, ["M_q"]
        )
        self.bias_circle = ca.Function(
            "joint_bias_circle", [cos_q, sin_q, qdot], [bias], [*names, "qdot"], ["h"]
        )
        self.coriolis_matrix_circle = ca.Function(
            "joint_coriolis_matrix_circle", [cos_q, sin_q, qdot], [coriolis], [*names, "qdot"],
            ["C_q"],
        )  # fmt: skip

        q = ca.SX.sym("q", size)
        qd = ca.SX.sym("qdot", size)
        cq = ca.cos(q)
        sq = ca.sin(q)
        self.kinetic_energy = ca.Function(
            "joint_kinetic_energy", [q, qd], [self.kinetic_energy_circle(cq, sq, qd)],
            ["q", "qdot"], ["T"],
        )  # fmt: skip
        self.mass_matrix = ca.Function(
            "joint_mass_matrix", [q], [self.mass_matrix_circle(cq, sq)], ["q"], ["M_q"]
        )
        self.bias = ca.Function(
            "joint_bias", [q, qd], [self.bias_circle(cq, sq, qd)], ["q", "qdot"], ["h"]
        )
        self.coriolis_matrix = ca.Function(
            "joint_coriolis_matrix", [q, qd], [self.coriolis_matrix_circle(cq, sq, qd)],
            ["q", "qdot"], ["C_q"],
        )  # fmt: skip
        phi = loop_closure_legs_expr(q, legs)
        phi_q = ca.jacobian(phi, q)
        drift = ca.jtimes(phi_q @ qd, q, qd)
        self.constraint = ca.Function("loop_closure", [q], [phi], ["q"], ["Phi"])
        self.constraint_jacobian = ca.Function(
            "loop_closure_jacobian", [q], [phi_q], ["q"], ["Phi_q"]
        )
        self.constraint_drift = ca.Function(
            "loop_closure_drift", [q, qd], [drift], ["q", "qdot"], ["drift"]
        )


def constrained_dynamics_legs_expr(
    q: ca.SX,
    qdot: ca.SX,
    tau: ca.SX,
    joint: LegJointSpace,
    actuated: Sequence[ActuatedJoint],
    drive: RevoluteDrive | None,
) -> tuple[ca.SX, ca.SX]:
    """Form (a): ``qddot`` and the multipliers from the KKT system.

    The sign of lambda: ``M_q qddot + h = Q + Phi_q^T lambda``, so that with
    ``Phi = [C_1 - C_2; ...; C_1 - C_k]`` the tip of leg 1 receives the force
    ``lambda[0:2] + ... + lambda[2k-4:2k-2]`` from the end-effector joint and leg ``i > 1``
    receives ``-lambda[2i-4:2i-2]`` (world frame, N).

    Parameters
    ----------
    q, qdot : SX, shape (2k, 1)
        rad, rad/s.
    tau : SX, shape (n_act, 1)
        N m on the actuated joints.
    joint : LegJointSpace
        The joint-space terms.
    actuated : sequence of (int, int)
        The actuated joints.
    drive : RevoluteDrive or None
        The friction.

    Returns
    -------
    qddot : SX, shape (2k, 1)
        rad/s^2.
    multipliers : SX, shape (2 (k - 1), 1)
        N, the forces of the loop closures ``[C_1 - C_2; ...; C_1 - C_k]``.
    """
    size = q.numel()
    closures = size - 2
    mass = joint.mass_matrix(q)
    phi_q = joint.constraint_jacobian(q)
    rates = to_actuated_expr(qdot, actuated)
    active_force = tau - drive_friction_torque(rates, drive)
    force = generalised_force_legs_expr(active_force, actuated, size // 2) - joint.bias(q, qdot)
    kkt = ca.blockcat([[mass, phi_q.T], [phi_q, ca.SX.zeros(closures, closures)]])
    rhs = ca.vertcat(force, -joint.constraint_drift(q, qdot))
    solution = ca.solve(kkt, rhs)
    return solution[0:size], -solution[size:]


class LegReducedSymbols:
    """Reduced-model expressions in (p, v, a, tau), shared by the Functions of one robot.

    Parameters
    ----------
    legs : sequence of Leg
        k RRR legs.
    branch : sequence of int
        The working mode.
    actuated : sequence of (int, int)
        The actuated joints.
    drive : RevoluteDrive or None
        The friction.
    joint : LegJointSpace
        The joint-space terms.

    Attributes
    ----------
    p, v, a, tau : SX
        Symbols: m, m/s, m/s^2 (2 each); N m (n_act).
    theta_a, theta_b, q, qdot, qddot : SX
        The IK angles (k each, rad), q (2k), its rates and accelerations.
    w, jacobian_active, jacobian_distal : SX
        ``W = dq/dp`` (2k x 2), ``J_a = ds/dp`` (n_act x 2), ``d theta_b / dp`` (k x 2), rad/m.
    mass, bias, coriolis, kinetic_energy, acceleration : SX
        M (2x2, kg), C v (2, N), C (2x2, kg/s), T (J), the forward dynamics' a (2, m/s^2).
    actuated_rate, friction : SX
        ``s_dot = J_a v`` (n_act, rad/s) and its friction torque (N m).
    """

    def __init__(
        self,
        legs: Sequence[Leg],
        branch: Sequence[int],
        actuated: Sequence[ActuatedJoint],
        drive: RevoluteDrive | None,
        joint: LegJointSpace,
    ) -> None:
        leg_count = len(legs)
        size = 2 * leg_count
        self.p = ca.SX.sym("p", 2)
        self.v = ca.SX.sym("v", 2)
        self.a = ca.SX.sym("a", 2)
        self.tau = ca.SX.sym("tau", len(actuated))
        theta_a, theta_b = inverse_kinematics_legs_expr(self.p, legs, branch)
        self.theta_a = theta_a
        self.theta_b = theta_b
        self.q = ca.vertcat(theta_a, theta_b)
        # W from the position IK itself, so velocity and acceleration levels agree with it.
        self.w = ca.jacobian(self.q, self.p)
        self.jacobian_active = to_actuated_expr(self.w, actuated)
        self.jacobian_distal = self.w[leg_count:size, :]
        self.qdot = self.w @ self.v
        self.w_dot_v = ca.jtimes(self.qdot, self.p, self.v)
        self.w_dot = ca.reshape(ca.jtimes(ca.vec(self.w), self.p, self.v), size, 2)
        self.qddot = self.w @ self.a + self.w_dot_v

        # The joint-space terms need only cos q and sin q: take them from the geometry.
        cos_q, sin_q = joint_directions_legs_expr(self.p, legs, branch)
        mass_q = joint.mass_matrix_circle(cos_q, sin_q)
        self.mass = self.w.T @ mass_q @ self.w
        self.bias = self.w.T @ (mass_q @ self.w_dot_v + joint.bias_circle(cos_q, sin_q, self.qdot))
        self.coriolis = (
            self.w.T @ mass_q @ self.w_dot
            + self.w.T @ joint.coriolis_matrix_circle(cos_q, sin_q, self.qdot) @ self.w
        )
        self.kinetic_energy = joint.kinetic_energy_circle(cos_q, sin_q, self.qdot)

        self.actuated_rate = to_actuated_expr(self.qdot, actuated)
        self.friction = drive_friction_torque(self.actuated_rate, drive)
        active_force = self.tau - self.friction
        self.acceleration = solve_2x2(self.mass, self.jacobian_active.T @ active_force - self.bias)
