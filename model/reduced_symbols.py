"""The reduced-model expressions in (p, v, a, tau) that the Functions of one robot share."""

from __future__ import annotations

import casadi as ca

from model.dynamics import JointSpaceDynamics, generalised_force_expr, solve_2x2
from model.kinematics import inverse_kinematics_expr, joint_directions_expr
from model.parameters import RobotParameters


class _ReducedSymbols:
    """Reduced-model expressions in (p, v, a, tau) shared by the Functions of one robot."""

    def __init__(self, params: RobotParameters, joint: JointSpaceDynamics) -> None:
        self.p = ca.SX.sym("p", 2)
        self.v = ca.SX.sym("v", 2)
        self.a = ca.SX.sym("a", 2)
        self.tau = ca.SX.sym("tau", 3)
        theta_a, theta_b = inverse_kinematics_expr(self.p, params, params.branch)
        self.theta_a = theta_a
        self.theta_b = theta_b
        self.q = ca.vertcat(theta_a, theta_b)
        # W = dq/dp from the position IK itself, so velocity and acceleration levels cannot
        # disagree with it.
        self.w = ca.jacobian(self.q, self.p)
        self.jacobian_active = self.w[0:3, :]
        self.jacobian_passive = self.w[3:6, :]
        self.qdot = self.w @ self.v
        # d/dt(W) v with v held fixed: the velocity-product part of qddot = W a + Wdot v.
        self.w_dot_v = ca.jtimes(self.qdot, self.p, self.v)
        self.w_dot = ca.reshape(ca.jtimes(ca.vec(self.w), self.p, self.v), 6, 2)
        self.qddot = self.w @ self.a + self.w_dot_v

        # The joint-space terms only need cos q and sin q: take them from the geometry, so the
        # dynamics contain no trigonometric calls (W's derivatives of atan2/acos are algebraic).
        cos_q, sin_q = joint_directions_expr(self.p, params, params.branch)
        mass_q = joint.mass_matrix_circle(cos_q, sin_q)
        self.mass = self.w.T @ mass_q @ self.w
        # W^T (M_q Wdot v + h): the reduced Coriolis/centrifugal force C(p, v) v, in N.
        self.bias = self.w.T @ (mass_q @ self.w_dot_v + joint.bias_circle(cos_q, sin_q, self.qdot))
        self.coriolis = (
            self.w.T @ mass_q @ self.w_dot
            + self.w.T @ joint.coriolis_matrix_circle(cos_q, sin_q, self.qdot) @ self.w
        )
        self.kinetic_energy = joint.kinetic_energy_circle(cos_q, sin_q, self.qdot)

        theta_a_dot = self.qdot[0:3]
        active_force = generalised_force_expr(self.tau, theta_a_dot, params)[0:3]
        self.acceleration = solve_2x2(self.mass, self.jacobian_active.T @ active_force - self.bias)
