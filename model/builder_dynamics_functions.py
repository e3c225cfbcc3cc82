"""The dynamics Functions of :class:`model.builder.RobotModel`, as a mixin class it inherits.

:class:`RobotModelDynamics` holds the reduced task-space dynamics of a described robot with a
point end effector and RRR legs (the mass and Coriolis matrices, the kinetic energy, the
forward and inverse dynamics, the state derivative) and its constrained joint-space form,
each a CasADi SX Function built lazily on first access and cached on the instance, with the
names, inputs and outputs of the paper robot's (:class:`model.robot.Robot3RRR`). It reads
the legs' symbols (``_reduced``, ``joint_space``), the actuated joints and the description
from the :class:`~model.builder.RobotModel` it is mixed into, which builds them and the
kinematics.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca

from model.builder_dynamics import (
    LegJointSpace,
    LegReducedSymbols,
    constrained_dynamics_legs_expr,
)
from model.description import RobotDescription
from model.dynamics import solve_2x2
from model.kinematics import _sx_function

__all__ = ["RobotModelDynamics"]


class RobotModelDynamics:
    """The dynamics Functions of :class:`model.builder.RobotModel` (a mixin, not built alone).

    Attributes
    ----------
    description : RobotDescription
        The robot (set by :class:`~model.builder.RobotModel`).
    leg_count : int
        k, the number of legs.
    actuated : tuple of (int, int)
        The actuated joints ``(leg, joint)``, in the order of the torques ``tau``.
    joint_space : LegJointSpace
        The open legs' joint-space Lagrangian terms.
    """

    # Set or built by RobotModel, which this class is mixed into.
    description: RobotDescription
    leg_count: int
    actuated: tuple[tuple[int, int], ...]
    joint_space: LegJointSpace
    _reduced: LegReducedSymbols

    # ------------------------------------------------------------------ reduced dynamics
    @cached_property
    def mass_matrix(self) -> ca.Function:
        """``p -> M (2x2, kg)``: the task-space mass matrix ``W^T M_q W``."""
        r = self._reduced
        return _sx_function("mass_matrix", [r.p], [r.mass], ["p"], ["M"])

    @cached_property
    def coriolis_matrix(self) -> ca.Function:
        """``(p, v) -> C (2x2, kg/s)`` with dM/dt - 2C skew-symmetric (Christoffel form)."""
        r = self._reduced
        return _sx_function("coriolis_matrix", [r.p, r.v], [r.coriolis], ["p", "v"], ["C"])

    @cached_property
    def kinetic_energy(self) -> ca.Function:
        """``(p, v) -> T (J)``: kinetic energy of the closed robot."""
        r = self._reduced
        return _sx_function("kinetic_energy", [r.p, r.v], [r.kinetic_energy], ["p", "v"], ["T"])

    @cached_property
    def forward_dynamics(self) -> ca.Function:
        """``(p, v, tau (n, N m)) -> a (2, m/s^2)``: ``M a + C v = J_a^T (tau - tau_f)``."""
        r = self._reduced
        return _sx_function(
            "forward_dynamics", [r.p, r.v, r.tau], [r.acceleration], ["p", "v", "tau"], ["a"]
        )

    @cached_property
    def state_derivative(self) -> ca.Function:
        """``(x = [p; v] (4), tau (n, N m)) -> xdot = [v; a] (4)``, the ODE to integrate."""
        x = ca.SX.sym("x", 4)
        tau = ca.SX.sym("tau", len(self.actuated))
        acceleration = self.forward_dynamics(x[0:2], x[2:4], tau)
        return _sx_function(
            "state_derivative", [x, tau], [ca.vertcat(x[2:4], acceleration)], ["x", "tau"],
            ["xdot"],
        )  # fmt: skip

    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """``(p, v, a, preload (n - 2, N m)) -> tau (n, N m)``.

        Redundant (n = 3, one preload): the minimum-norm solution
        ``J_a (J_a^T J_a)^{-1} (M a + C v + J_a^T tau_f)`` of ``J_a^T tau = M a + C v +
        J_a^T tau_f`` (a viscous friction torque already lies in the range of J_a and is added
        directly; a Coulomb one is projected onto it) plus ``preload`` along the unit
        ``n = (j_x x j_y) / |j_x x j_y|`` of the null space of ``J_a^T`` (j_x, j_y the
        columns of J_a, cross product in R^3), continuous over every singularity-free
        region; preload changes no acceleration, it only loads the closed loops. Not
        redundant (n = 2, no preload, the input empty; a scalar 0 is accepted): the one solution
        ``J_a^-T (M a + C v) + tau_f``, friction included exactly.

        Raises
        ------
        NotImplementedError
            Two or more redundant actuators (no preload direction defined yet).
        """
        r = self._reduced
        redundancy = len(self.actuated) - 2
        if redundancy > 1:
            raise NotImplementedError(
                f"{self.description.name!r} has {redundancy} redundant actuators: the "
                "inverse dynamics defines a preload direction for one"
            )
        preload = ca.SX.sym("preload", redundancy)
        jacobian_active = r.jacobian_active
        task_force = r.mass @ r.a + r.bias
        friction = r.friction
        drive = self.description.revolute_drive
        if redundancy == 0:
            tau = solve_2x2(jacobian_active.T, task_force) + friction
        else:
            gram = jacobian_active.T @ jacobian_active
            null_direction = ca.cross(jacobian_active[:, 0], jacobian_active[:, 1])
            null_direction = null_direction / ca.norm_2(null_direction)
            if drive is not None and drive.coulomb > 0.0:
                # tanh(J_a v) leaves the range of J_a: project the friction torque onto it.
                task_force = task_force + jacobian_active.T @ friction
                tau = jacobian_active @ solve_2x2(gram, task_force) + preload * null_direction
            else:
                tau = (
                    jacobian_active @ solve_2x2(gram, task_force)
                    + friction
                    + preload * null_direction
                )
        return _sx_function(
            "inverse_dynamics",
            [r.p, r.v, r.a, preload],
            [tau],
            ["p", "v", "a", "preload"],
            ["tau"],
        )

    # ------------------------------------------------------------------ constrained form (a)
    @cached_property
    def constrained_dynamics(self) -> ca.Function:
        """``(q (2k), qdot (2k), tau (n)) -> qddot (2k, rad/s^2), lambda (2k - 2, N)``."""
        size = 2 * self.leg_count
        q = ca.SX.sym("q", size)
        qdot = ca.SX.sym("qdot", size)
        tau = ca.SX.sym("tau", len(self.actuated))
        qddot, multipliers = constrained_dynamics_legs_expr(
            q, qdot, tau, self.joint_space, self.actuated, self.description.revolute_drive
        )
        return _sx_function(
            "constrained_dynamics",
            [q, qdot, tau],
            [qddot, multipliers],
            ["q", "qdot", "tau"],
            ["qddot", "lambda"],
        )
