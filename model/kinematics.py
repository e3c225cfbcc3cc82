"""Kinematics of the planar parallel robots: conventions, and the pieces the builders share.

Conventions (all angles absolute, from the world x axis, counter-clockwise, rad), written
for the paper's 3-RRR and generalised to ``k`` legs by :mod:`model.builder_kinematics`:

* chain i: ``B_i = A_i + L_a e(theta_a_i)``, ``C_i = B_i + L_b e(theta_b_i)`` with
  ``e(t) = (cos t, sin t)``; the closed robot has ``C_1 = C_2 = C_3 = p``;
* generalised coordinates of the open chains: ``q = [theta_a_1..3, theta_b_1..3]`` (6).

Inverse kinematics (paper eqs. 16-18, generalised to L_a != L_b): with ``d_i = |p - A_i|`` and
``phi_i = atan2(p - A_i)`` in (-pi, pi],

    alpha_A = acos((L_a^2 + d^2 - L_b^2) / (2 L_a d))   (angle at A between A->C and A->B)
    alpha_C = acos((L_b^2 + d^2 - L_a^2) / (2 L_b d))   (angle at C between C->A and B->C)
    theta_a = phi + sigma alpha_A,   theta_b = phi - sigma alpha_C.

For L_a = L_b = L both reduce to ``psi = acos(d / 2L)``, the equal-length form. Outside the
reach the ``acos`` argument leaves [-1, 1] and the expressions evaluate to NaN (no exception
inside a symbolic function); the numeric helpers of :class:`model.robot.Robot3RRR` raise instead.

Forward kinematics (paper eqs. 13-15): the three circles ``|C - B_i| = L_b`` subtracted
pairwise give a linear system whose solution is the circumcentre of ``B_1, B_2, B_3``.

:mod:`model.builder_kinematics` builds every robot's expressions (the paper's
:class:`model.robot.Robot3RRR` too) and uses :func:`unit` and :func:`singularity_margin_expr`
from here, and every builder makes its Functions with ``_sx_function``;
:func:`inverse_kinematics_expr` and :func:`joint_directions_expr` are the builder's
expressions for the paper's robot of given :class:`~model.parameters.RobotParameters`.
"""

from __future__ import annotations

import casadi as ca

from model.parameters import RobotParameters

__all__ = ["inverse_kinematics_expr", "joint_directions_expr", "singularity_margin_expr", "unit"]


def _sx_function(
    name: str,
    inputs: list[ca.SX],
    outputs: list[ca.SX],
    input_names: list[str],
    output_names: list[str],
) -> ca.Function:
    """Build a named SX Function after common-subexpression elimination.

    Differentiating the kinetic energy and the inverse kinematics repeats identical subtrees
    (the same products of joint directions appear in many derivative terms); ``casadi.cse``
    merges them, which shortens the compiled code and the virtual machine's instruction list.
    Every Function of the builders (:mod:`model.builder`, :mod:`model.builder_platform`) is
    made here.
    """
    return ca.Function(name, inputs, ca.cse(outputs), input_names, output_names)


def unit(angle: ca.SX) -> ca.SX:
    """Return the unit vector (cos, sin) of an angle.

    Parameters
    ----------
    angle : SX, scalar
        Angle in rad.

    Returns
    -------
    SX, shape (2, 1)
        Dimensionless direction.
    """
    return ca.vertcat(ca.cos(angle), ca.sin(angle))


def inverse_kinematics_expr(
    p: ca.SX, params: RobotParameters, branch: tuple[int, int, int]
) -> tuple[ca.SX, ca.SX]:
    """Joint angles reaching the end-effector position ``p`` on one elbow branch.

    The paper's eqs. 16-18 (module docstring) on the robot of ``params``:
    :func:`model.builder_kinematics.inverse_kinematics_legs_expr` of its three legs.

    Parameters
    ----------
    p : SX, shape (2, 1)
        End-effector position (x, y) in m.
    params : RobotParameters
        Geometry.
    branch : tuple of three ints in {+1, -1}
        Elbow sign sigma_i per chain.

    Returns
    -------
    theta_a, theta_b : SX, shape (3, 1)
        Absolute active and passive bar angles in rad (not wrapped; phi in (-pi, pi]).
    """
    # Imported here: model.builder_kinematics imports this module's primitives.
    from model.builder_kinematics import inverse_kinematics_legs_expr

    return inverse_kinematics_legs_expr(p, _legs(params), branch)


def joint_directions_expr(
    p: ca.SX, params: RobotParameters, branch: tuple[int, int, int]
) -> tuple[ca.SX, ca.SX]:
    """Cosines and sines of the IK joint angles, computed without trigonometric functions.

    Same geometry as :func:`inverse_kinematics_expr`: ``e(theta_a) = R(sigma alpha_A) u`` and
    ``e(theta_b) = R(-sigma alpha_C) u`` with ``u = (p - A) / d`` and R a rotation, where
    ``cos alpha`` comes from the law of cosines and ``sin alpha = sqrt(1 - cos^2 alpha) >= 0``
    (:func:`model.builder_kinematics.joint_directions_legs_expr` of the three legs).

    Parameters
    ----------
    p : SX, shape (2, 1)
        End-effector position in m.
    params : RobotParameters
        Geometry.
    branch : tuple of three ints in {+1, -1}
        Elbow sign per chain.

    Returns
    -------
    cos_q, sin_q : SX, shape (6, 1)
        ``cos`` and ``sin`` of ``q = [theta_a; theta_b]``; NaN where out of reach.
    """
    from model.builder_kinematics import joint_directions_legs_expr

    return joint_directions_legs_expr(p, _legs(params), branch)


def _legs(params: RobotParameters) -> tuple:
    from model.description import description_from_parameters

    return description_from_parameters(params).legs


def singularity_margin_expr(
    theta_a: ca.SX, theta_b: ca.SX, jacobian_active: ca.SX
) -> tuple[ca.SX, ca.SX]:
    """Distance from singular configurations.

    ``|sin(theta_b_i - theta_a_i)|`` is zero when chain i is stretched or folded (its elbow
    cannot move the tip along the chain); the robot's Jacobians divide by it. ``cond(J_a)`` is
    the 2-norm condition number of the n x 2 active Jacobian, from the eigenvalues of
    ``J_a^T J_a`` in closed form.

    Parameters
    ----------
    theta_a, theta_b : SX, shape (k, 1)
        Joint angles in rad, one per leg (k = 3 for the paper's robot).
    jacobian_active : SX, shape (n, 2)
        ``J_a`` in rad/m, one row per actuated joint.

    Returns
    -------
    sin_margin : SX, scalar
        ``min_i |sin(theta_b_i - theta_a_i)|``, dimensionless in [0, 1]. NaN when any chain's
        angles are NaN (a point out of that chain's reach): such a point has no margin, and a
        NaN compares false with every threshold. ``mmin`` alone would skip the NaN chain
        (``fmin`` ignores NaN) and report the margin of the chains that do reach.
    cond_ja : SX, scalar
        Condition number of ``J_a`` (>= 1; inf at a singularity).
    """
    sines = ca.fabs(ca.sin(theta_b - theta_a))
    # |sin| <= 1 holds for every finite angle and is false for NaN: all chains reach.
    every_chain_reaches = sines[0] <= 1.0
    for i in range(1, sines.numel()):
        every_chain_reaches = ca.logic_and(every_chain_reaches, sines[i] <= 1.0)
    sin_margin = ca.if_else(every_chain_reaches, ca.mmin(sines), float("nan"))
    gram = jacobian_active.T @ jacobian_active
    half_trace = 0.5 * (gram[0, 0] + gram[1, 1])
    determinant = gram[0, 0] * gram[1, 1] - gram[0, 1] * gram[1, 0]
    spread = ca.sqrt(ca.fmax(half_trace * half_trace - determinant, 0.0))
    cond_ja = ca.sqrt((half_trace + spread) / (half_trace - spread))
    return sin_margin, cond_ja
