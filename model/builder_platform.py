"""The symbolic model of a described robot with a moving platform: :class:`PlatformRobotModel`.

``PlatformRobotModel(load_robot("3rpr"))`` builds, from a description with a platform end
effector (:mod:`model.description`) and RRR or RPR legs, the CasADi SX Functions that
:class:`model.builder.RobotModel` has for a point end effector, with the same names where
they make sense, in the pose ``x = [x, y, phi]`` (m, m, rad). :func:`model.builder.build_robot`
returns the one class or the other for any description.

Symbolic Functions never raise on bad values: NaN in gives NaN out, out of reach gives NaN
(a P joint beyond its stroke too). Functions are built lazily on first access and cached.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from model.builder_platform_dynamics import (
    PlatformJointSpace,
    PlatformReducedSymbols,
    actuated_friction_expr,
    constrained_dynamics_platform_expr,
)
from model.builder_platform_kinematics import (
    PlatformJoint,
    cond_3_expr,
    inverse_kinematics_platform_expr,
    joint_coordinate_rows,
    leg_branches,
    loop_closure_platform_expr,
    newton_forward_kinematics_expr,
    parallel_margin_expr,
    serial_margin_expr,
)
from model.description import RobotDescription
from model.kinematics import _sx_function

__all__ = ["PlatformRobotModel"]


class PlatformRobotModel:
    """A planar parallel robot with a moving platform, built from its description.

    Parameters
    ----------
    description : RobotDescription
        A platform end effector, k RRR or RPR legs (any joints actuated, redundancy allowed).

    Attributes
    ----------
    description : RobotDescription
        The robot.
    leg_count : int
        k.
    actuated : tuple of (int, int, str)
        The actuated joints ``(leg, joint, type)`` from 0 (joint 0 at the base, 2 at the
        platform), in the order of ``tau`` and of the actuated coordinates ``s``.
    passive : tuple of (int, int, str)
        The other joints, in the order of the passive Jacobian's rows.
    branch : tuple of int
        The working mode.
    branches : tuple of tuple of int
        Every working mode (both elbow signs of each RRR leg).
    characteristic_length : float
        m, the largest anchor radius ``|b_i|``: the phi column of ``J_a`` is divided by it in
        ``cond_Ja`` and the parallel margin.

    Raises
    ------
    TypeError
        ``description`` is not a RobotDescription.
    ValueError
        Its end effector is not a platform (use :class:`model.builder.RobotModel`).

    Notes
    -----
    ``n`` actuated joints, ``k`` legs; ``q = [u; w; x, y, phi]``
    (:mod:`model.builder_platform_kinematics`).

    ========================  ==================================================================
    forward_kinematics        s (n, rad or m) -> x (3), Newton from the workspace's centre
    forward_kinematics_from   s, start (3) -> x (3), Newton from ``start`` (a warm start)
    inverse_kinematics        x (3) -> q (2k, [u; w]), joints (3k, every joint's coordinate)
    actuated_coordinates      x (3) -> s (n, rad or m), the actuated joints' coordinates
    jacobians                 x -> J_a (n x 3, ds/dx), J_p (3k - n x 3, passive joints' d/dx)
    joint_velocities          x, v (3) -> qdot (2k), joint_rates (3k)
    joint_accelerations       x, v, a (3) -> qddot (2k), joint_accelerations (3k)
    singularity_margin        x -> sin_margin, parallel_margin, cond_Ja (1 each)
    mass_matrix               x -> M (3x3)
    coriolis_matrix           x, v -> C (3x3), dM/dt - 2C skew-symmetric
    kinetic_energy            x, v -> T (1, J)
    forward_dynamics          x, v, tau (n, N m or N) -> a (3)
    state_derivative          state = [x; v] (6), tau (n) -> [v; a] (6)
    inverse_dynamics          x, v, a, preload (n - 3) -> tau (n)
    constrained_dynamics      q (2k + 3), qdot, tau (n) -> qddot (2k + 3), lambda (2k, N)
    loop_closure              q (2k + 3) -> Phi (2k, m)
    ========================  ==================================================================
    """

    def __init__(self, description: RobotDescription) -> None:
        if not isinstance(description, RobotDescription):
            raise TypeError(
                f"description must be a RobotDescription, got {type(description).__name__}"
            )
        if description.end_effector != "platform" or description.platform is None:
            raise ValueError(
                f"{description.source}: {description.name!r} has a {description.end_effector} "
                "end effector: PlatformRobotModel models a platform (model.builder.RobotModel "
                "a point, model.builder.build_robot either)"
            )
        self.description: RobotDescription = description
        legs = description.legs
        self.leg_count: int = len(legs)
        rows, joints = joint_coordinate_rows(legs)
        flags = [joint.actuated for leg in legs for joint in leg.joints]
        self._rows = rows
        self.actuated: tuple[PlatformJoint, ...] = tuple(
            j for j, f in zip(joints, flags, strict=True) if f
        )
        self.passive: tuple[PlatformJoint, ...] = tuple(
            j for j, f in zip(joints, flags, strict=True) if not f
        )
        self._selection = rows[np.array(flags)]
        self._passive_rows = rows[~np.array(flags)]
        self.branches: tuple[tuple[int, ...], ...] = leg_branches(legs)
        self.branch: tuple[int, ...] = self._validate_branch(description.working_mode)
        self.characteristic_length: float = max(
            float(np.hypot(*leg.attachment))
            for leg in legs  # type: ignore[misc]
        )

    def __repr__(self) -> str:
        return f"PlatformRobotModel({self.description.name!r} from {self.description.source!r})"

    def __reduce__(self) -> tuple[type[PlatformRobotModel], tuple[RobotDescription]]:
        return (PlatformRobotModel, (self.description,))

    def _validate_branch(self, branch: object) -> tuple[int, ...]:
        try:
            value = tuple(branch)  # type: ignore[arg-type]
        except TypeError:
            value = ()
        if any(isinstance(sign, bool) for sign in value) or value not in self.branches:
            topologies = ", ".join(leg.topology for leg in self.description.legs)
            raise ValueError(
                f"branch must be one sign per leg ({topologies}): +1 or -1 for an RRR leg, "
                f"+1 for an RPR leg; got {branch!r}"
            )
        return tuple(int(sign) for sign in value)

    # ------------------------------------------------------------------ shared expressions
    @cached_property
    def joint_space(self) -> PlatformJointSpace:
        """Joint-space Lagrangian terms of the open legs and the free platform."""
        d = self.description
        return PlatformJointSpace(d.legs, d.platform, d.payload)  # type: ignore[arg-type]

    @cached_property
    def _friction(self) -> ca.Function:
        rate = ca.SX.sym("s_dot", len(self.actuated))
        d = self.description
        torque = actuated_friction_expr(rate, self.actuated, d.revolute_drive, d.prismatic_drive)
        return ca.Function("drive_friction", [rate], [torque], ["s_dot"], ["tau_f"])

    @cached_property
    def _reduced(self) -> PlatformReducedSymbols:
        return PlatformReducedSymbols(
            self.description.legs,
            self.branch,
            self._selection,
            self._passive_rows,
            self._friction,
            self.joint_space,
        )

    @property
    def _centre(self) -> np.ndarray:
        box = self.description.workspace
        return np.array([np.mean(box.x), np.mean(box.y), np.mean(box.phi)])  # type: ignore[arg-type]

    # ------------------------------------------------------------------ kinematics
    def inverse_kinematics_on(self, branch: tuple[int, ...]) -> ca.Function:
        """Inverse kinematics on any working mode of :attr:`branches`.

        Parameters
        ----------
        branch : tuple of int
            Per leg: an RRR leg's elbow sign (+1 or -1), +1 for an RPR leg.

        Returns
        -------
        casadi.Function
            ``x (3) -> q (2k), joints (3k)``: the open-chain coordinates ``[u; w]`` and every
            joint's chain coordinate (leg by leg, joints from the base); NaN out of reach.
        """
        branch = self._validate_branch(branch)
        cache = self.__dict__.setdefault("_ik_cache", {})
        if branch not in cache:
            x = ca.SX.sym("x", 3)
            u, w = inverse_kinematics_platform_expr(x, self.description.legs, branch)
            joints = ca.DM(self._rows) @ ca.vertcat(u, w, x)
            cache[branch] = _sx_function(
                f"inverse_kinematics_{_suffix(branch)}",
                [x],
                [ca.vertcat(u, w), joints],
                ["x"],
                ["q", "joints"],
            )
        return cache[branch]

    @cached_property
    def inverse_kinematics(self) -> ca.Function:
        """``x (3) -> q (2k), joints (3k)`` on the working mode."""
        return self.inverse_kinematics_on(self.branch)

    def _actuated_of_pose(self, branch: tuple[int, ...]) -> ca.Function:
        x = ca.SX.sym("x", 3)
        u, w = inverse_kinematics_platform_expr(x, self.description.legs, branch)
        s = ca.DM(self._selection) @ ca.vertcat(u, w, x)
        return ca.Function("actuated_of_pose", [x], [s, ca.jacobian(s, x)])

    def forward_kinematics_on(self, branch: tuple[int, ...]) -> ca.Function:
        """Forward kinematics on one working mode, by Newton from a given start.

        Parameters
        ----------
        branch : tuple of int
            The working mode.

        Returns
        -------
        casadi.Function
            ``(s (n), start (3)) -> x (3)``: the pose whose inverse kinematics on ``branch``
            gives ``s`` (:func:`~model.builder_platform_kinematics.newton_forward_kinematics_expr`),
            NaN where Newton does not converge on it.
        """
        branch = self._validate_branch(branch)
        cache = self.__dict__.setdefault("_fk_cache", {})
        if branch not in cache:
            s = ca.SX.sym("s", len(self.actuated))
            start = ca.SX.sym("start", 3)
            angular = [kind == "R" for _, _, kind in self.actuated]
            x = newton_forward_kinematics_expr(s, start, self._actuated_of_pose(branch), angular)
            cache[branch] = _sx_function(
                f"forward_kinematics_{_suffix(branch)}", [s, start], [x], ["s", "start"], ["x"]
            )
        return cache[branch]

    @cached_property
    def forward_kinematics_from(self) -> ca.Function:
        """``(s (n), start (3)) -> x (3)`` on the working mode, Newton from ``start``."""
        return self.forward_kinematics_on(self.branch)

    @cached_property
    def forward_kinematics(self) -> ca.Function:
        """``s (n) -> x (3)`` on the working mode, Newton from the workspace box's centre."""
        s = ca.SX.sym("s", len(self.actuated))
        x = self.forward_kinematics_from(s, ca.DM(self._centre))
        return ca.Function("forward_kinematics", [s], [x], ["s"], ["x"])

    @property
    def actuated_kinds(self) -> tuple[str, ...]:
        """The type of each actuated joint, in the order of ``tau``: ``"R"`` or ``"P"``."""
        return tuple(kind for _, _, kind in self.actuated)

    @cached_property
    def actuated_coordinates(self) -> ca.Function:
        """``x (3) -> s (n)``: the actuated joints' coordinates on the working mode.

        An R joint's angle (rad; a base joint's absolute angle, the others relative), a P
        joint's extension (m), as the rows of :attr:`actuated` select them from every
        joint's coordinate. NaN out of reach.
        """
        r = self._reduced
        s = ca.DM(self._selection) @ ca.vertcat(r.u, r.w, r.x)
        return _sx_function("actuated_coordinates", [r.x], [s], ["x"], ["s"])

    @cached_property
    def jacobians(self) -> ca.Function:
        """``x -> J_a (n x 3), J_p (3k - n x 3)``: ``s_dot = J_a v``, passive rates ``J_p v``."""
        r = self._reduced
        return _sx_function(
            "jacobians", [r.x], [r.jacobian_active, r.jacobian_passive], ["x"], ["J_a", "J_p"]
        )

    @cached_property
    def joint_velocities(self) -> ca.Function:
        """``(x, v) -> qdot (2k), joint_rates (3k)``: open-chain and every joint's rate."""
        r, k = self._reduced, self.leg_count
        return _sx_function(
            "joint_velocities",
            [r.x, r.v],
            [r.qdot[0 : 2 * k], ca.DM(self._rows) @ r.qdot],
            ["x", "v"],
            ["qdot", "joint_rates"],
        )

    @cached_property
    def joint_accelerations(self) -> ca.Function:
        """``(x, v, a) -> qddot (2k), joint_accelerations (3k)``."""
        r, k = self._reduced, self.leg_count
        return _sx_function(
            "joint_accelerations",
            [r.x, r.v, r.a],
            [r.qddot[0 : 2 * k], ca.DM(self._rows) @ r.qddot],
            ["x", "v", "a"],
            ["qddot", "joint_accelerations"],
        )

    @cached_property
    def singularity_margin(self) -> ca.Function:
        """``x -> sin_margin, parallel_margin, cond_Ja``.

        ``sin_margin``: the legs' serial margin
        (:func:`~model.builder_platform_kinematics.serial_margin_expr`, NaN out of reach);
        ``parallel_margin``: :func:`~model.builder_platform_kinematics.parallel_margin_expr`;
        ``cond_Ja``: the condition number of ``J_a`` with its phi column divided by
        :attr:`characteristic_length`.
        """
        r = self._reduced
        scale = ca.diag(ca.DM([1.0, 1.0, 1.0 / self.characteristic_length]))
        scaled = r.jacobian_active @ scale
        return _sx_function(
            "singularity_margin",
            [r.x],
            [
                serial_margin_expr(r.u, r.w, self.description.legs),
                parallel_margin_expr(scaled),
                cond_3_expr(scaled),
            ],
            ["x"],
            ["sin_margin", "parallel_margin", "cond_Ja"],
        )

    @cached_property
    def loop_closure(self) -> ca.Function:
        """``q (2k + 3) -> Phi (2k, m)``: ``[tip_1 - B_1; ...; tip_k - B_k]``."""
        q = ca.SX.sym("q", 2 * self.leg_count + 3)
        phi = loop_closure_platform_expr(q, self.description.legs)
        return _sx_function("loop_closure", [q], [phi], ["q"], ["Phi"])

    # ------------------------------------------------------------------ reduced dynamics
    @cached_property
    def mass_matrix(self) -> ca.Function:
        """``x -> M (3x3)``: ``W^T M_q W`` (kg, kg m, kg m^2 blocks)."""
        r = self._reduced
        return _sx_function("mass_matrix", [r.x], [r.mass], ["x"], ["M"])

    @cached_property
    def coriolis_matrix(self) -> ca.Function:
        """``(x, v) -> C (3x3)`` with dM/dt - 2C skew-symmetric (Christoffel form)."""
        r = self._reduced
        return _sx_function("coriolis_matrix", [r.x, r.v], [r.coriolis], ["x", "v"], ["C"])

    @cached_property
    def kinetic_energy(self) -> ca.Function:
        """``(x, v) -> T (J)``: kinetic energy of the closed robot."""
        r = self._reduced
        return _sx_function("kinetic_energy", [r.x, r.v], [r.kinetic_energy], ["x", "v"], ["T"])

    @cached_property
    def forward_dynamics(self) -> ca.Function:
        """``(x, v, tau (n)) -> a (3)``: ``M a + C v = J_a^T (tau - tau_f)``."""
        r = self._reduced
        return _sx_function(
            "forward_dynamics", [r.x, r.v, r.tau], [r.acceleration], ["x", "v", "tau"], ["a"]
        )

    @cached_property
    def state_derivative(self) -> ca.Function:
        """``(state = [x; v] (6), tau (n)) -> [v; a] (6)``, the ODE to integrate."""
        state = ca.SX.sym("state", 6)
        tau = ca.SX.sym("tau", len(self.actuated))
        acceleration = self.forward_dynamics(state[0:3], state[3:6], tau)
        return _sx_function(
            "state_derivative", [state, tau], [ca.vertcat(state[3:6], acceleration)],
            ["x", "tau"], ["xdot"],
        )  # fmt: skip

    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """``(x, v, a, preload (n - 3)) -> tau (n)``, N m on R joints and N on P joints.

        Not redundant (n = 3, the preload empty): the one solution
        ``J_a^-T (M a + C v) + tau_f``. One redundant actuator (n = 4):
        ``J_a (J_a^T J_a)^-1 (M a + C v + J_a^T tau_f) + preload n``, the least-norm efforts
        whose net part ``tau - tau_f`` drives the motion, plus ``preload`` along the unit
        null vector ``n`` of ``J_a^T`` (the generalised cross product of ``J_a``'s columns).

        Raises
        ------
        NotImplementedError
            Two or more redundant actuators (no preload direction defined).
        """
        r = self._reduced
        redundancy = len(self.actuated) - 3
        if redundancy > 1:
            raise NotImplementedError(
                f"{self.description.name!r} has {redundancy} redundant actuators: the "
                "inverse dynamics defines a preload direction for one"
            )
        preload = ca.SX.sym("preload", redundancy)
        task_force = r.mass @ r.a + r.bias
        jacobian = r.jacobian_active
        if redundancy == 0:
            tau = ca.solve(jacobian.T, task_force) + r.friction
        else:
            cofactors = [
                (-1) ** row * ca.det(ca.vertcat(*(jacobian[j, :] for j in range(4) if j != row)))
                for row in range(4)
            ]
            null_direction = ca.vertcat(*cofactors)
            null_direction = null_direction / ca.norm_2(null_direction)
            gram = jacobian.T @ jacobian
            tau = (
                jacobian @ ca.solve(gram, task_force + jacobian.T @ r.friction)
                + preload * null_direction
            )
        return _sx_function(
            "inverse_dynamics", [r.x, r.v, r.a, preload], [tau], ["x", "v", "a", "preload"],
            ["tau"],
        )  # fmt: skip

    # ------------------------------------------------------------------ constrained form
    @cached_property
    def constrained_dynamics(self) -> ca.Function:
        """``(q, qdot (2k + 3), tau (n)) -> qddot (2k + 3), lambda (2k, N)``, the KKT form."""
        size = 2 * self.leg_count + 3
        q = ca.SX.sym("q", size)
        qdot = ca.SX.sym("qdot", size)
        tau = ca.SX.sym("tau", len(self.actuated))
        qddot, multipliers = constrained_dynamics_platform_expr(
            q, qdot, tau, self.joint_space, self._selection, self._friction
        )
        return _sx_function(
            "constrained_dynamics", [q, qdot, tau], [qddot, multipliers], ["q", "qdot", "tau"],
            ["qddot", "lambda"],
        )  # fmt: skip


def _suffix(branch: tuple[int, ...]) -> str:
    return "".join("p" if sign > 0 else "m" for sign in branch)
