"""Symbolic kinematics of the planar 3-RRR robot (CasADi SX expressions).

Conventions (all angles absolute, from the world x axis, counter-clockwise, rad):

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

The functions below build expressions from given SX symbols; :mod:`model.robot` wraps them in
named ``casadi.Function`` objects.
"""

from __future__ import annotations

import casadi as ca

from model.parameters import RobotParameters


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
    length_a = params.active_link_length
    length_b = params.passive_link_length
    theta_a = []
    theta_b = []
    for (base_x, base_y), sigma in zip(params.base_joints, branch, strict=True):
        dx = p[0] - base_x
        dy = p[1] - base_y
        distance_sq = dx * dx + dy * dy
        distance = ca.sqrt(distance_sq)
        phi = ca.atan2(dy, dx)
        if length_a == length_b:
            # The equal-length form psi = acos(d / 2L): one acos serves both angles.
            angle_at_a = ca.acos(distance / (2.0 * length_a))
            angle_at_c = angle_at_a
        else:
            angle_at_a = ca.acos(
                (length_a**2 + distance_sq - length_b**2) / (2.0 * length_a * distance)
            )
            angle_at_c = ca.acos(
                (length_b**2 + distance_sq - length_a**2) / (2.0 * length_b * distance)
            )
        theta_a.append(phi + sigma * angle_at_a)
        theta_b.append(phi - sigma * angle_at_c)
    return ca.vertcat(*theta_a), ca.vertcat(*theta_b)


def joint_directions_expr(
    p: ca.SX, params: RobotParameters, branch: tuple[int, int, int]
) -> tuple[ca.SX, ca.SX]:
    """Cosines and sines of the IK joint angles, computed without trigonometric functions.

    Same geometry as :func:`inverse_kinematics_expr`: ``e(theta_a) = R(sigma alpha_A) u`` and
    ``e(theta_b) = R(-sigma alpha_C) u`` with ``u = (p - A) / d`` and R a rotation, where
    ``cos alpha`` comes from the law of cosines and ``sin alpha = sqrt(1 - cos^2 alpha) >= 0``.
    Compiled dynamics use these instead of ``cos(atan2(.) + acos(.))``, which saves 18
    transcendental calls per evaluation.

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
    length_a = params.active_link_length
    length_b = params.passive_link_length
    cos_a, sin_a, cos_b, sin_b = [], [], [], []
    for (base_x, base_y), sigma in zip(params.base_joints, branch, strict=True):
        dx = p[0] - base_x
        dy = p[1] - base_y
        distance_sq = dx * dx + dy * dy
        distance = ca.sqrt(distance_sq)
        ux = dx / distance
        uy = dy / distance
        if length_a == length_b:
            cos_at_a = distance / (2.0 * length_a)
            cos_at_c = cos_at_a
        else:
            cos_at_a = (length_a**2 + distance_sq - length_b**2) / (2.0 * length_a * distance)
            cos_at_c = (length_b**2 + distance_sq - length_a**2) / (2.0 * length_b * distance)
        sin_at_a = sigma * ca.sqrt(1.0 - cos_at_a * cos_at_a)
        sin_at_c = sigma * ca.sqrt(1.0 - cos_at_c * cos_at_c)
        cos_a.append(cos_at_a * ux - sin_at_a * uy)
        sin_a.append(sin_at_a * ux + cos_at_a * uy)
        cos_b.append(cos_at_c * ux + sin_at_c * uy)
        sin_b.append(cos_at_c * uy - sin_at_c * ux)
    return ca.vertcat(*cos_a, *cos_b), ca.vertcat(*sin_a, *sin_b)


def passive_joints_expr(theta_a: ca.SX, params: RobotParameters) -> list[ca.SX]:
    """Positions of the passive joints B_i (paper eq. 5).

    Parameters
    ----------
    theta_a : SX, shape (3, 1)
        Active bar angles in rad.
    params : RobotParameters
        Geometry.

    Returns
    -------
    list of three SX, shape (2, 1)
        B_1, B_2, B_3 in m.
    """
    return [
        ca.DM(base) + params.active_link_length * unit(theta_a[i])
        for i, base in enumerate(params.base_joints)
    ]


def forward_kinematics_expr(theta_a: ca.SX, params: RobotParameters) -> ca.SX:
    """End-effector position from the three active angles (paper eqs. 13-15).

    The three circles |C - B_i| = L_b are subtracted pairwise into the linear system (13), whose
    solution (14)-(15) is the circumcentre of B_1, B_2, B_3. For active angles that are
    consistent (produced by one end-effector position) it is that position; for inconsistent
    angles it is still the circumcentre, which does not close the loops. NaN when the B_i are
    collinear (zero determinant).

    Parameters
    ----------
    theta_a : SX, shape (3, 1)
        Active bar angles in rad.
    params : RobotParameters
        Geometry.

    Returns
    -------
    SX, shape (2, 1)
        End-effector position (x, y) in m.
    """
    (x1, y1), (x2, y2), (x3, y3) = ((b[0], b[1]) for b in passive_joints_expr(theta_a, params))
    norm1 = x1 * x1 + y1 * y1
    norm2 = x2 * x2 + y2 * y2
    norm3 = x3 * x3 + y3 * y3
    # Signed determinant (the paper prints it between bars; the sign must follow the numerator).
    determinant = 2.0 * (x1 * (y2 - y3) + x2 * (y3 - y1) + x3 * (y1 - y2))
    x = (norm1 * (y2 - y3) + norm2 * (y3 - y1) + norm3 * (y1 - y2)) / determinant
    y = (norm1 * (x3 - x2) + norm2 * (x1 - x3) + norm3 * (x2 - x1)) / determinant
    return ca.vertcat(x, y)


def chain_tips_expr(q: ca.SX, params: RobotParameters) -> list[ca.SX]:
    """Tip C_i of each open serial chain.

    Parameters
    ----------
    q : SX, shape (6, 1)
        ``[theta_a_1..3, theta_b_1..3]`` in rad.
    params : RobotParameters
        Geometry.

    Returns
    -------
    list of three SX, shape (2, 1)
        C_1, C_2, C_3 in m.
    """
    return [
        ca.DM(base)
        + params.active_link_length * unit(q[i])
        + params.passive_link_length * unit(q[3 + i])
        for i, base in enumerate(params.base_joints)
    ]


def loop_closure_expr(q: ca.SX, params: RobotParameters) -> ca.SX:
    """Return the four loop-closure constraints Phi(q) = 0 (all three chain tips coincide).

    Parameters
    ----------
    q : SX, shape (6, 1)
        Joint angles in rad.
    params : RobotParameters
        Geometry.

    Returns
    -------
    SX, shape (4, 1)
        ``[C_1 - C_2; C_1 - C_3]`` in m.
    """
    tip1, tip2, tip3 = chain_tips_expr(q, params)
    return ca.vertcat(tip1 - tip2, tip1 - tip3)


def singularity_margin_expr(
    theta_a: ca.SX, theta_b: ca.SX, jacobian_active: ca.SX
) -> tuple[ca.SX, ca.SX]:
    """Distance from singular configurations.

    ``|sin(theta_b_i - theta_a_i)|`` is zero when chain i is stretched or folded (its elbow
    cannot move the tip along the chain); the robot's Jacobians divide by it. ``cond(J_a)`` is
    the 2-norm condition number of the 3x2 active Jacobian, from the eigenvalues of
    ``J_a^T J_a`` in closed form.

    Parameters
    ----------
    theta_a, theta_b : SX, shape (3, 1)
        Joint angles in rad.
    jacobian_active : SX, shape (3, 2)
        ``J_a`` in rad/m.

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
