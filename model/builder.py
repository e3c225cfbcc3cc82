"""The symbolic model of a described robot: :class:`RobotModel` from a :class:`RobotDescription`.

``RobotModel(load_robot("five_bar"))`` builds, from a description (:mod:`model.description`),
the CasADi SX Functions of a planar parallel robot with ``k`` legs and any set of actuated
joints (base joints, elbows), for a point end effector with RRR legs; a platform end effector
(RRR or RPR legs) is :class:`model.builder_platform.PlatformRobotModel`, and
:func:`build_robot` returns the right one for any description. The paper's 3-RRR,
:class:`model.robot.Robot3RRR`, is this class on the paper's description with the numbers of
its :class:`~model.parameters.RobotParameters`.

Symbolic Functions never raise on bad values: NaN in gives NaN out, out of reach gives NaN.
Functions are built lazily on first access and cached on the instance.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from model.builder_dynamics import LegJointSpace, LegReducedSymbols
from model.builder_dynamics_functions import RobotModelDynamics
from model.builder_kinematics import (
    actuated_joints,
    all_branches,
    forward_kinematics_legs_expr,
    inverse_kinematics_legs_expr,
    loop_closure_legs_expr,
    to_actuated_expr,
    validate_leg_branch,
)
from model.builder_platform import PlatformRobotModel
from model.description import RobotDescription
from model.kinematics import _sx_function, singularity_margin_expr

__all__ = ["RobotModel", "build_robot"]


def build_robot(description: RobotDescription) -> RobotModel | PlatformRobotModel:
    """The symbolic model of any described robot.

    Parameters
    ----------
    description : RobotDescription
        The robot (:func:`model.description.load_robot`).

    Returns
    -------
    RobotModel or PlatformRobotModel
        :class:`RobotModel` for a point end effector,
        :class:`model.builder_platform.PlatformRobotModel` for a platform.

    Raises
    ------
    TypeError
        ``description`` is not a RobotDescription.
    NotImplementedError
        What neither models (a point end effector with an RPR leg, an actuated joint at the
        point).
    """
    if not isinstance(description, RobotDescription):
        raise TypeError(f"description must be a RobotDescription, got {type(description).__name__}")
    if description.end_effector == "platform":
        return PlatformRobotModel(description)
    return RobotModel(description)


class RobotModel(RobotModelDynamics):
    """A planar parallel robot built from its description (point end effector, RRR legs).

    Parameters
    ----------
    description : RobotDescription
        The robot, as :func:`model.description.load_robot` reads it.

    Attributes
    ----------
    description : RobotDescription
        The robot.
    leg_count : int
        k, the number of legs.
    actuated : tuple of (int, int)
        The actuated joints ``(leg, joint)`` from 0 (joint 0 at the base, 1 the elbow), in the
        order of the torques ``tau`` and of the actuated coordinates.
    branch : tuple of int
        The working mode: the elbow sign per leg.
    branches : tuple of tuple of int
        Every elbow branch (``2**k``), the working mode's order of :data:`ALL_BRANCHES`.

    Raises
    ------
    TypeError
        ``description`` is not a RobotDescription.
    NotImplementedError
        A platform end effector (:class:`model.builder_platform.PlatformRobotModel` models
        it), a P joint, or an actuated joint at the end-effector point.

    Notes
    -----
    ``n`` actuated joints, ``k`` legs; ``s`` (``theta_a`` below) are the actuated joint
    coordinates: the absolute angle of a base joint, the relative angle
    ``theta_b - theta_a`` of an elbow (:mod:`model.builder_kinematics`). The Functions from
    ``mass_matrix`` down are inherited from
    :class:`~model.builder_dynamics_functions.RobotModelDynamics`.

    ========================  ==================================================================
    forward_kinematics        theta_a (n, rad, the actuated coordinates) -> p (2, m)
    inverse_kinematics        p (2, m) -> theta_a (k, rad), theta_b (k, rad) on ``branch``
    actuated_coordinates      p (2, m) -> s (n, rad), the actuated joints' coordinates
    jacobians                 p -> J_a (n x 2, ds/dp, rad/m), J_b (k x 2, d theta_b/dp, rad/m)
    joint_velocities          p, v (2, m/s) -> theta_a_dot, theta_b_dot (k, rad/s)
    joint_accelerations       p, v, a (2, m/s^2) -> theta_a_ddot, theta_b_ddot (k, rad/s^2)
    singularity_margin        p -> sin_margin (1), cond_Ja (1); sin_margin NaN out of reach
    mass_matrix               p -> M (2x2, kg)
    coriolis_matrix           p, v -> C (2x2, kg/s)
    kinetic_energy            p, v -> T (1, J)
    forward_dynamics          p, v, tau (n, N m) -> a (2, m/s^2)
    state_derivative          x = [p; v] (4), tau (n) -> xdot = [v; a] (4)
    inverse_dynamics          p, v, a, preload (n - 2, N m) -> tau (n, N m)
    constrained_dynamics      q (2k, rad), qdot (2k), tau (n) -> qddot (2k), lambda (2k - 2, N)
    loop_closure              q (2k) -> Phi (2k - 2, m)
    ========================  ==================================================================
    """

    def __init__(self, description: RobotDescription) -> None:
        if not isinstance(description, RobotDescription):
            raise TypeError(
                f"description must be a RobotDescription, got {type(description).__name__}"
            )
        _check_point_rrr(description)
        self.description: RobotDescription = description
        self.leg_count: int = len(description.legs)
        self.actuated: tuple[tuple[int, int], ...] = actuated_joints(description.legs)
        self.branch: tuple[int, ...] = validate_leg_branch(description.working_mode, self.leg_count)
        self.branches: tuple[tuple[int, ...], ...] = all_branches(self.leg_count)

    def __repr__(self) -> str:
        return f"RobotModel({self.description.name!r} from {self.description.source!r})"

    def __reduce__(self) -> tuple[type[RobotModel], tuple[RobotDescription]]:
        # The description pickles; the SX graphs are rebuilt lazily where it is unpickled.
        return (RobotModel, (self.description,))

    # ------------------------------------------------------------------ shared expressions
    @cached_property
    def joint_space(self) -> LegJointSpace:
        """Joint-space Lagrangian terms (mass matrix, bias, constraints) of the open legs."""
        payload = self.description.payload
        return LegJointSpace(self.description.legs, payload.mass if payload else 0.0)

    @cached_property
    def _reduced(self) -> LegReducedSymbols:
        return LegReducedSymbols(
            self.description.legs,
            self.branch,
            self.actuated,
            self.description.revolute_drive,
            self.joint_space,
        )

    # ------------------------------------------------------------------ kinematics
    @cached_property
    def forward_kinematics(self) -> ca.Function:
        """``theta_a (n, rad) -> p (2, m)`` on the working mode, in closed form.

        See :func:`model.builder_kinematics.forward_kinematics_legs_expr`.
        """
        return self._forward_kinematics_function(self.branch, "forward_kinematics")

    def forward_kinematics_on(self, branch: tuple[int, ...]) -> ca.Function:
        """Forward kinematics of one elbow branch (it matters for two driven legs only).

        Parameters
        ----------
        branch : tuple of int
            Elbow sign per leg.

        Returns
        -------
        casadi.Function
            ``theta_a (n, rad) -> p (2, m)``. With two driven legs, on a tie the intersection
            on the side where the branch's inverse kinematics puts the workspace's centre.

        Raises
        ------
        NotImplementedError
            A leg driven at both joints, or fewer than two driven legs.
        """
        branch = validate_leg_branch(branch, self.leg_count)
        cache = self.__dict__.setdefault("_fk_cache", {})
        if branch not in cache:
            name = f"forward_kinematics_{_suffix(branch)}"
            cache[branch] = self._forward_kinematics_function(branch, name)
        return cache[branch]

    def _forward_kinematics_function(self, branch: tuple[int, ...], name: str) -> ca.Function:
        theta_act = ca.SX.sym("theta_a", len(self.actuated))
        p = forward_kinematics_legs_expr(
            theta_act, self.description.legs, self.actuated, branch, self._side(branch)
        )
        return _sx_function(name, [theta_act], [p], ["theta_a"], ["p"])

    def _side(self, branch: tuple[int, ...]) -> int:
        """+1 when the workspace centre lies left of the first two driven legs' circle centres."""
        workspace = self.description.workspace
        centre = np.array([np.mean(workspace.x), np.mean(workspace.y)])
        theta_a = np.asarray(self.inverse_kinematics_on(branch)(centre)[0]).ravel()
        driven = sorted({leg for leg, _ in self.actuated})[:2]
        centres = []
        for leg_index in driven:
            leg = self.description.legs[leg_index]
            joints = [joint for index, joint in self.actuated if index == leg_index]
            elbow = np.asarray(leg.base) + leg.links[0].length * np.array(
                [np.cos(theta_a[leg_index]), np.sin(theta_a[leg_index])]
            )
            centres.append(elbow if joints[0] == 0 else np.asarray(leg.base))
        if len(centres) < 2:
            return 1
        (x1, y1), (x2, y2) = centres
        cross = (x2 - x1) * (centre[1] - y1) - (y2 - y1) * (centre[0] - x1)
        return 1 if cross >= 0.0 else -1

    @cached_property
    def inverse_kinematics(self) -> ca.Function:
        """``p (2, m) -> theta_a (k, rad), theta_b (k, rad)`` on the working mode."""
        return self.inverse_kinematics_on(self.branch)

    def inverse_kinematics_on(self, branch: tuple[int, ...]) -> ca.Function:
        """Inverse kinematics on any elbow branch of :attr:`branches`.

        Parameters
        ----------
        branch : tuple of int
            Elbow sign per leg.

        Returns
        -------
        casadi.Function
            ``p (2, m) -> theta_a (k, rad), theta_b (k, rad)``; NaN where out of reach.
        """
        branch = validate_leg_branch(branch, self.leg_count)
        cache = self.__dict__.setdefault("_ik_cache", {})
        if branch not in cache:
            p = ca.SX.sym("p", 2)
            theta_a, theta_b = inverse_kinematics_legs_expr(p, self.description.legs, branch)
            cache[branch] = _sx_function(
                f"inverse_kinematics_{_suffix(branch)}",
                [p],
                [theta_a, theta_b],
                ["p"],
                ["theta_a", "theta_b"],
            )
        return cache[branch]

    @property
    def actuated_kinds(self) -> tuple[str, ...]:
        """The type of each actuated joint, in the order of ``tau``: ``"R"`` for every one."""
        return tuple("R" for _ in self.actuated)

    @cached_property
    def actuated_coordinates(self) -> ca.Function:
        """``p (2, m) -> s (n, rad)``: the actuated joints' coordinates on the working mode.

        A base joint's absolute angle, an elbow's relative angle ``theta_b - theta_a``
        (:func:`model.builder_kinematics.to_actuated_expr`); ``theta_a`` itself when every
        leg is driven at its base (the paper's robot, the five-bar). NaN out of reach.
        """
        r = self._reduced
        s = to_actuated_expr(ca.vertcat(r.theta_a, r.theta_b), self.actuated)
        return _sx_function("actuated_coordinates", [r.p], [s], ["p"], ["s"])

    @cached_property
    def jacobians(self) -> ca.Function:
        """``p -> J_a (n x 2), J_b (k x 2)``, rad/m: ``s_dot = J_a v``, ``theta_b_dot = J_b v``."""
        r = self._reduced
        return _sx_function(
            "jacobians", [r.p], [r.jacobian_active, r.jacobian_distal], ["p"], ["J_a", "J_b"]
        )

    @cached_property
    def joint_velocities(self) -> ca.Function:
        """``(p (2, m), v (2, m/s)) -> theta_a_dot, theta_b_dot`` (k each, rad/s)."""
        r, k = self._reduced, self.leg_count
        return _sx_function(
            "joint_velocities",
            [r.p, r.v],
            [r.qdot[0:k], r.qdot[k : 2 * k]],
            ["p", "v"],
            ["theta_a_dot", "theta_b_dot"],
        )

    @cached_property
    def joint_accelerations(self) -> ca.Function:
        """``(p, v, a (2, m/s^2)) -> theta_a_ddot, theta_b_ddot`` (k each, rad/s^2)."""
        r, k = self._reduced, self.leg_count
        return _sx_function(
            "joint_accelerations",
            [r.p, r.v, r.a],
            [r.qddot[0:k], r.qddot[k : 2 * k]],
            ["p", "v", "a"],
            ["theta_a_ddot", "theta_b_ddot"],
        )

    @cached_property
    def singularity_margin(self) -> ca.Function:
        """``p -> sin_margin, cond_Ja``: min over legs of |sin(theta_b - theta_a)|, cond(J_a).

        A point that any one leg cannot reach has no margin: ``sin_margin`` is NaN there
        (not the margin of the other legs), so ``margin > threshold`` is false and the
        closed-loop rollout of :mod:`model.simulation` stops.
        """
        r = self._reduced
        sin_margin, cond_ja = singularity_margin_expr(r.theta_a, r.theta_b, r.jacobian_active)
        return _sx_function(
            "singularity_margin", [r.p], [sin_margin, cond_ja], ["p"], ["sin_margin", "cond_Ja"]
        )

    @cached_property
    def loop_closure(self) -> ca.Function:
        """``q (2k, rad) -> Phi (2k - 2, m)``: ``[C_1 - C_2; ...; C_1 - C_k]``."""
        q = ca.SX.sym("q", 2 * self.leg_count)
        phi = loop_closure_legs_expr(q, self.description.legs)
        return _sx_function("loop_closure", [q], [phi], ["q"], ["Phi"])


def _suffix(branch: tuple[int, ...]) -> str:
    return "".join("p" if sign > 0 else "m" for sign in branch)


def _check_point_rrr(description: RobotDescription) -> None:
    """Refuse what RobotModel does not model (a platform, a P joint, a driven end joint).

    Parameters
    ----------
    description : RobotDescription
        The robot to build.

    Raises
    ------
    NotImplementedError
        For a platform end effector, a leg other than RRR, or an actuated joint at the point.
    """
    where = f"{description.source}: {description.name!r}"
    if description.end_effector != "point":
        raise NotImplementedError(
            f"{where} has a {description.end_effector} end effector: RobotModel models a "
            "point end effector; build a platform with model.builder_platform."
            "PlatformRobotModel (or model.builder.build_robot for either)"
        )
    for index, leg in enumerate(description.legs, start=1):
        if leg.topology != "RRR":
            raise NotImplementedError(
                f"{where}: leg[{index}] is {leg.topology}: RobotModel models a point end "
                "effector on RRR legs; P joints are modelled with a platform end effector "
                "(model.builder_platform.PlatformRobotModel)"
            )
        if leg.joints[2].actuated:
            raise NotImplementedError(
                f"{where}: leg[{index}]'s joint at the end-effector point is actuated: it turns "
                "one distal link against another leg's, which the builder does not model"
            )
