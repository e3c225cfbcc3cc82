"""The equations of motion of the planar parallel robots, and two pieces the builders share.

The derivation, implemented for any described robot with a point end effector by
:mod:`model.builder_dynamics` (and for a platform by :mod:`model.builder_platform_dynamics`):
one Lagrangian, the kinetic energy of every link (and of an optional point mass at the end
effector) in the open-chain coordinates ``q = [theta_a; theta_b]``, the angles entering
through their unit vectors ``(cos q, sin q)``. No gravity (horizontal plane), so the
Lagrangian is that kinetic energy. Everything else is obtained by differentiating it with
CasADi:

* joint-space mass matrix ``M_q = d^2 T / d qdot^2``;
* bias (Coriolis and centrifugal) force ``h = d/dt(dT/dqdot) - dT/dq - M_q qddot
  = (d^2 T / d qdot dq) qdot - dT/dq``;
* Christoffel-symbol Coriolis matrix ``C_q = (dM_q/dt + dM_q qdot/dq - (dM_q qdot/dq)^T) / 2``,
  for which ``C_q qdot = h`` and ``dM_q/dt - 2 C_q`` is skew-symmetric;
* form (a), index-1 KKT system with the loop-closure constraints ``Phi(q) = 0``::

      [ M_q     Phi_q^T ] [ qddot   ]   [ Q - h                      ]
      [ Phi_q   0       ] [ -lambda ] = [ -d/dt(Phi_q) qdot          ]

  i.e. ``M_q qddot + h = Q + Phi_q^T lambda``; Baumgarte-free (no drift correction);
* form (b), the reduced task-space form, by projecting onto the constraint manifold with
  ``W = dq/dp`` (from inverse kinematics): with ``qdot = W v`` and ``qddot = W a + Wdot v``,
  premultiplying by ``W^T`` removes the constraint forces (``Phi_q W = 0``)::

      M(p) a + C(p, v) v = J_a^T (tau - tau_f(s_dot)),
      M = W^T M_q W,   C = W^T M_q Wdot + W^T C_q(q, W v) W.

Generalised force ``Q``: actuation and friction on the actuated joints only, passive joints
free. For the paper's 3-RRR (:class:`model.robot.Robot3RRR`, built by
:class:`model.builder.RobotModel`) ``q = [theta_a_1..3, theta_b_1..3]`` (6) and the friction
is :func:`friction_torque` of its parameters.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from model.parameters import RobotParameters

__all__ = ["friction_torque", "solve_2x2"]


def friction_torque(theta_a_dot: Any, params: RobotParameters, tanh: Any = ca.tanh) -> Any:
    """Friction torque of the active joints: viscous plus smooth Coulomb.

    ``f theta_a_dot + f_c tanh(theta_a_dot / v_c)`` with ``f = active_joint_friction``,
    ``f_c = active_joint_coulomb_friction`` and ``v_c = coulomb_velocity_scale``. The Coulomb
    term is left out of the expression when ``f_c = 0``, so a robot without it has exactly the
    viscous model's graph.

    Parameters
    ----------
    theta_a_dot : SX or numpy.ndarray, shape (3,) or (..., 3)
        Active joint rates in rad/s.
    params : RobotParameters
        The friction coefficients.
    tanh : callable
        The backend's tanh (``casadi.tanh`` or ``numpy.tanh``).

    Returns
    -------
    same type as ``theta_a_dot``
        The torque the friction takes from each active joint, N m.
    """
    torque = params.active_joint_friction * theta_a_dot
    if params.active_joint_coulomb_friction > 0.0:
        scale = params.coulomb_velocity_scale
        torque = torque + params.active_joint_coulomb_friction * tanh(theta_a_dot / scale)
    return torque


def solve_2x2(matrix: ca.SX, rhs: ca.SX) -> ca.SX:
    """Solve a 2x2 linear system by Cramer's rule (cheap and branch-free).

    Parameters
    ----------
    matrix : SX, shape (2, 2)
        Non-singular matrix.
    rhs : SX, shape (2, 1) or (2, k)
        Right-hand side.

    Returns
    -------
    SX, same shape as ``rhs``
        ``matrix^{-1} rhs``; NaN/inf when ``matrix`` is singular.
    """
    determinant = matrix[0, 0] * matrix[1, 1] - matrix[0, 1] * matrix[1, 0]
    adjugate = ca.blockcat([[matrix[1, 1], -matrix[0, 1]], [-matrix[1, 0], matrix[0, 0]]])
    return (adjugate @ rhs) / determinant
