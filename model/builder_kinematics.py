"""Symbolic kinematics of a described robot: a point end effector and k RRR legs.

The kinematics of :mod:`model.kinematics` (its docstring writes them for the paper's three
identical chains) for any number of legs, each with its own links and actuated joints, read
from a :class:`~model.description.RobotDescription`. Conventions are those of
:mod:`model.kinematics`:

* leg i: ``B_i = A_i + L1_i e(theta_a_i)``, ``C_i = B_i + L2_i e(theta_b_i)``, absolute angles
  from the world x axis, counter-clockwise; the closed robot has ``C_1 = ... = C_k = p``;
* open-chain coordinates ``q = [theta_a_1..k, theta_b_1..k]`` (2k, rad);
* actuated joint coordinates ``s`` (one per actuated joint, legs in the file's order, joints
  from the base): the absolute angle ``theta_a_i`` for a base joint, the relative angle
  ``theta_b_i - theta_a_i`` for an elbow (its motor rides on the proximal link). For the
  paper's 3-RRR and the five-bar, driven at their base joints, ``s = theta_a``.

The operation order of each expression is that of the dedicated three-chain model the paper's
robot had before it was built here: reordering one changes the bits of the compiled rollouts.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import casadi as ca

from model.description import Leg
from model.dynamics import solve_2x2
from model.kinematics import unit

__all__ = [
    "actuated_joints",
    "all_branches",
    "forward_kinematics_legs_expr",
    "inverse_kinematics_legs_expr",
    "joint_directions_legs_expr",
    "leg_tips_expr",
    "loop_closure_legs_expr",
    "to_actuated_expr",
    "validate_leg_branch",
]

#: ``(leg index, joint index)`` from 0: joint 0 at the base, joint 1 the elbow.
ActuatedJoint = tuple[int, int]
#: ``(centre (2, m), radius (m), leg index, whether the centre is the leg's elbow)``.
_Circle = tuple[ca.SX, "ca.SX | float", int, bool]


def all_branches(leg_count: int) -> tuple[tuple[int, ...], ...]:
    """Every elbow branch of ``leg_count`` RRR legs, in the order of ``ALL_BRANCHES``.

    Parameters
    ----------
    leg_count : int
        k, the number of legs.

    Returns
    -------
    tuple of tuple of int
        The ``2**k`` sign tuples, first leg's sign varying slowest.
    """
    return tuple(itertools.product((1, -1), repeat=leg_count))


def validate_leg_branch(value: object, leg_count: int) -> tuple[int, ...]:
    """Check an elbow branch: ``leg_count`` signs, each +1 or -1.

    Parameters
    ----------
    value : object
        The branch given.
    leg_count : int
        k, the number of legs.

    Returns
    -------
    tuple of int
        The branch.

    Raises
    ------
    ValueError
        Not a sequence of ``leg_count`` entries each +1 or -1 (a bool is refused).
    """
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != leg_count:
        raise ValueError(f"branch must be {leg_count} signs (+1 or -1), got {value!r}")
    for sign in value:
        if isinstance(sign, bool) or sign not in (1, -1):
            raise ValueError(f"branch must be {leg_count} signs (+1 or -1), got {value!r}")
    return tuple(int(sign) for sign in value)


def actuated_joints(legs: Sequence[Leg]) -> tuple[ActuatedJoint, ...]:
    """The actuated joints, in the order of the actuated coordinates ``s``.

    Parameters
    ----------
    legs : sequence of Leg
        RRR legs whose end joint is not actuated (:class:`model.builder.RobotModel` checks).

    Returns
    -------
    tuple of (int, int)
        ``(leg, joint)`` from 0, legs in order, joints from the base.
    """
    return tuple(
        (leg_index, joint_index)
        for leg_index, leg in enumerate(legs)
        for joint_index, joint in enumerate(leg.joints[:2])
        if joint.actuated
    )


def to_actuated_expr(in_q: ca.SX, actuated: Sequence[ActuatedJoint]) -> ca.SX:
    """``S x``: the rows of the actuated coordinates of a quantity given in q's rows.

    ``s = S q`` is linear, so ``J_a = S W`` and ``s_dot = S qdot``: a base joint's row is
    the theta_a row itself, an elbow's the theta_b row minus the theta_a row.

    Parameters
    ----------
    in_q : SX, shape (2k, m)
        Rows ordered as ``q = [theta_a; theta_b]``: ``W = dq/dp`` (rad/m), ``qdot`` (rad/s).
    actuated : sequence of (int, int)
        :func:`actuated_joints`.

    Returns
    -------
    SX, shape (len(actuated), m)
        ``J_a`` (rad/m, ``s_dot = J_a p_dot``) or ``s_dot`` (rad/s).
    """
    leg_count = in_q.size1() // 2
    rows = [
        in_q[i, :] if joint == 0 else in_q[leg_count + i, :] - in_q[i, :] for i, joint in actuated
    ]
    return ca.vertcat(*rows)


def _lengths(leg: Leg) -> tuple[float, float]:
    return leg.links[0].length, leg.links[1].length


def inverse_kinematics_legs_expr(
    p: ca.SX, legs: Sequence[Leg], branch: Sequence[int]
) -> tuple[ca.SX, ca.SX]:
    """Joint angles of every leg reaching ``p`` on one elbow branch (per-leg link lengths).

    The law of cosines of the paper's eqs. 16-18 (:mod:`model.kinematics`), each leg with its
    own lengths; NaN out of a leg's reach.

    Parameters
    ----------
    p : SX, shape (2, 1)
        End-effector position in m.
    legs : sequence of Leg
        k RRR legs.
    branch : sequence of int
        Elbow sign per leg.

    Returns
    -------
    theta_a, theta_b : SX, shape (k, 1)
        Absolute proximal and distal angles in rad (phi in (-pi, pi], not wrapped).
    """
    theta_a = []
    theta_b = []
    for leg, sigma in zip(legs, branch, strict=True):
        length_a, length_b = _lengths(leg)
        base_x, base_y = leg.base
        dx = p[0] - base_x
        dy = p[1] - base_y
        distance_sq = dx * dx + dy * dy
        distance = ca.sqrt(distance_sq)
        phi = ca.atan2(dy, dx)
        if length_a == length_b:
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


def joint_directions_legs_expr(
    p: ca.SX, legs: Sequence[Leg], branch: Sequence[int]
) -> tuple[ca.SX, ca.SX]:
    """Cosines and sines of the IK angles without trigonometric calls, per-leg lengths.

    The geometry of :func:`inverse_kinematics_legs_expr`: ``e(theta_a) = R(sigma alpha_A) u``
    and ``e(theta_b) = R(-sigma alpha_C) u`` with ``u = (p - A) / d`` and R a rotation, where
    ``cos alpha`` comes from the law of cosines and ``sin alpha = sqrt(1 - cos^2 alpha) >= 0``.
    Compiled dynamics use these instead of ``cos(atan2(.) + acos(.))``, which saves six
    transcendental calls per leg and evaluation (18 on the paper's robot).

    Parameters
    ----------
    p : SX, shape (2, 1)
        End-effector position in m.
    legs : sequence of Leg
        k RRR legs.
    branch : sequence of int
        Elbow sign per leg.

    Returns
    -------
    cos_q, sin_q : SX, shape (2k, 1)
        ``cos`` and ``sin`` of ``q = [theta_a; theta_b]``; NaN out of reach.
    """
    cos_a, sin_a, cos_b, sin_b = [], [], [], []
    for leg, sigma in zip(legs, branch, strict=True):
        length_a, length_b = _lengths(leg)
        base_x, base_y = leg.base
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


def leg_tips_expr(q: ca.SX, legs: Sequence[Leg]) -> list[ca.SX]:
    """Tip ``C_i`` of each open leg.

    Parameters
    ----------
    q : SX, shape (2k, 1)
        ``[theta_a; theta_b]`` in rad.
    legs : sequence of Leg
        k RRR legs.

    Returns
    -------
    list of k SX, shape (2, 1)
        ``C_i`` in m.
    """
    leg_count = len(legs)
    return [
        ca.DM(leg.base) + _lengths(leg)[0] * unit(q[i]) + _lengths(leg)[1] * unit(q[leg_count + i])
        for i, leg in enumerate(legs)
    ]


def loop_closure_legs_expr(q: ca.SX, legs: Sequence[Leg]) -> ca.SX:
    """The loop closures ``Phi(q) = 0``: every leg's tip on the first's.

    Parameters
    ----------
    q : SX, shape (2k, 1)
        ``[theta_a; theta_b]`` in rad.
    legs : sequence of Leg
        k RRR legs.

    Returns
    -------
    SX, shape (2 (k - 1), 1)
        ``[C_1 - C_2; ...; C_1 - C_k]`` in m.
    """
    first, *others = leg_tips_expr(q, legs)
    return ca.vertcat(*(first - tip for tip in others))


def _circles(
    theta_act: ca.SX, legs: Sequence[Leg], actuated: Sequence[ActuatedJoint]
) -> list[_Circle]:
    """The circle each driven leg puts the point on (a ``_Circle``).

    A leg driven at its base puts ``p`` on the circle of radius L2 about its elbow ``B``; a
    leg driven at its elbow, on the circle of radius ``|C - A|`` (law of cosines in the
    relative angle) about its base. A leg with no drive gives none.
    """
    driven: dict[int, list[tuple[int, int]]] = {}
    for row, (leg_index, joint) in enumerate(actuated):
        driven.setdefault(leg_index, []).append((joint, row))
    circles: list[_Circle] = []
    for leg_index, joints in sorted(driven.items()):
        leg = legs[leg_index]
        length_a, length_b = _lengths(leg)
        if len(joints) > 1:
            raise NotImplementedError(
                f"forward kinematics of a leg driven at both joints (leg[{leg_index + 1}]): "
                "its tip is then fixed, which the circle solution does not use"
            )
        joint, row = joints[0]
        if joint == 0:
            elbow = ca.DM(leg.base) + length_a * unit(theta_act[row])
            circles.append((elbow, length_b, leg_index, True))
        else:
            reach_sq = (
                length_a**2 + length_b**2 + 2.0 * length_a * length_b * ca.cos(theta_act[row])
            )
            circles.append((ca.DM(leg.base), ca.sqrt(reach_sq), leg_index, False))
    return circles


def forward_kinematics_legs_expr(
    theta_act: ca.SX,
    legs: Sequence[Leg],
    actuated: Sequence[ActuatedJoint],
    branch: Sequence[int],
    side: int,
) -> ca.SX:
    """End-effector position from the actuated coordinates, in closed form.

    Every driven leg puts ``p`` on a circle (``|p - c_i| = r_i``, see ``_circles``); the circles
    subtracted pairwise from the first are linear in ``p``:
    ``2 (c_i - c_1) . p = (|c_i|^2 - r_i^2) - (|c_1|^2 - r_1^2)``.

    * three circles: the solution of two of them, written as the circumcentre of the paper's
      eqs. 13-15 (:mod:`model.kinematics`; exactly them for three legs of equal distal length
      driven at their bases); for inconsistent angles it does not close the loops;
    * more than three: the least-squares solution of the k - 1 linear equations (normal
      equations), exact for consistent angles;
    * two (the five-bar): the two intersections ``m +- h n`` of the circles (n the left normal
      of ``c_1 -> c_2``); the one taken is the one whose elbow signs (``sign of (C - A) x (B -
      A)``, +1 for an elbow counter-clockwise of ``A -> C``) match ``branch`` on more legs driven
      at their base; on a tie (no leg driven at its base, or both candidates match alike), the
      intersection on ``side``. NaN where the circles do not meet.

    Parameters
    ----------
    theta_act : SX, shape (n_act, 1)
        Actuated joint coordinates in rad.
    legs : sequence of Leg
        k RRR legs.
    actuated : sequence of (int, int)
        :func:`actuated_joints`.
    branch : sequence of int
        Elbow sign per leg (used with two circles).
    side : int
        +1 or -1: the intersection taken on a tie, left (+1) or right of ``c_1 -> c_2``.

    Returns
    -------
    SX, shape (2, 1)
        ``p`` in m.

    Raises
    ------
    NotImplementedError
        A leg driven at both joints, or fewer than two driven legs.
    """
    circles = _circles(theta_act, legs, actuated)
    if len(circles) < 2:
        raise NotImplementedError("forward kinematics needs at least two driven legs")
    base_driven = all(joint == 0 for _, joint in actuated)
    equal_radii = base_driven and len({_lengths(legs[c[2]])[1] for c in circles}) == 1
    if len(circles) == 3 and equal_radii:
        # Exactly the three-chain circumcentre (paper eqs. 13-15), same operations.
        return _circumcentre([circle[0] for circle in circles])
    if len(circles) == 2:
        return _two_circle_point(circles, legs, branch, side)
    # Equal radii cancel in the differences: leave them out rather than round them.
    powers = [
        ca.sumsqr(centre) - (0.0 if equal_radii else radius * radius)
        for centre, radius, _, _ in circles
    ]
    first = circles[0][0]
    rows = ca.vertcat(*(2.0 * (circle[0] - first).T for circle in circles[1:]))
    rhs = ca.vertcat(*(power - powers[0] for power in powers[1:]))
    if len(circles) == 3:
        return solve_2x2(rows, rhs)
    return solve_2x2(rows.T @ rows, rows.T @ rhs)


def _circumcentre(points: list[ca.SX]) -> ca.SX:
    """Circumcentre of three points (the paper's eqs. 14-15); inf or NaN if collinear."""
    (x1, y1), (x2, y2), (x3, y3) = ((b[0], b[1]) for b in points)
    norm1 = x1 * x1 + y1 * y1
    norm2 = x2 * x2 + y2 * y2
    norm3 = x3 * x3 + y3 * y3
    determinant = 2.0 * (x1 * (y2 - y3) + x2 * (y3 - y1) + x3 * (y1 - y2))
    x = (norm1 * (y2 - y3) + norm2 * (y3 - y1) + norm3 * (y1 - y2)) / determinant
    y = (norm1 * (x3 - x2) + norm2 * (x1 - x3) + norm3 * (x2 - x1)) / determinant
    return ca.vertcat(x, y)


def _two_circle_point(
    circles: list[_Circle],
    legs: Sequence[Leg],
    branch: Sequence[int],
    side: int,
) -> ca.SX:
    """The intersection of two circles on the branch's side (see the caller)."""
    (centre_1, radius_1, _, _), (centre_2, radius_2, _, _) = circles
    offset = centre_2 - centre_1
    distance = ca.norm_2(offset)
    along = offset / distance
    normal = ca.vertcat(-along[1], along[0])
    # Distance from centre_1 to the chord's midpoint, and the chord's half-length.
    to_chord = (radius_1 * radius_1 - radius_2 * radius_2 + distance * distance) / (2.0 * distance)
    half_chord = ca.sqrt(radius_1 * radius_1 - to_chord * to_chord)
    midpoint = centre_1 + to_chord * along
    left = midpoint + half_chord * normal
    right = midpoint - half_chord * normal

    def matches(point: ca.SX) -> ca.SX:
        count = ca.SX(0)
        for centre, _, leg_index, centred_on_elbow in circles:
            if not centred_on_elbow:
                continue
            to_point = point - ca.DM(legs[leg_index].base)
            to_elbow = centre - ca.DM(legs[leg_index].base)
            cross = to_point[0] * to_elbow[1] - to_point[1] * to_elbow[0]
            count += ca.if_else(branch[leg_index] * cross > 0.0, 1.0, 0.0)
        return count

    score_left = matches(left)
    score_right = matches(right)
    on_tie = left if side > 0 else right
    return ca.if_else(
        score_left > score_right, left, ca.if_else(score_right > score_left, right, on_tie)
    )
