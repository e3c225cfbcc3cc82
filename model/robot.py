"""The planar 3-RRR robot: named CasADi Functions for kinematics and dynamics, plus numeric helpers.

Every symbolic attribute of :class:`Robot3RRR` is an SX-based ``casadi.Function`` with named inputs
and outputs. Call it with numpy arrays (``robot.forward_dynamics(p, v, tau)``) or with SX/MX
symbols, in which case it inlines into the caller's graph. Symbolic Functions never raise on bad
values: NaN in gives NaN out, and points out of reach give NaN (``acos`` of an argument beyond 1).
The numeric helpers :meth:`Robot3RRR.ik` and :meth:`Robot3RRR.fk` check their input and raise
:class:`WorkspaceError` or ``ValueError`` with the reason.

Functions are built lazily on first access and cached on the instance.
"""

from __future__ import annotations

from functools import cached_property

import casadi as ca
import numpy as np

from model.dynamics import (
    JointSpaceDynamics,
    constrained_dynamics_expr,
    friction_torque,
    solve_2x2,
)
from model.kinematics import (
    forward_kinematics_expr,
    inverse_kinematics_expr,
    loop_closure_expr,
    singularity_margin_expr,
)
from model.numeric_kinematics import WorkspaceError as WorkspaceError
from model.numeric_kinematics import _checked_fk, _checked_ik
from model.parameters import ALL_BRANCHES, RobotParameters, validate_branch
from model.reduced_symbols import _ReducedSymbols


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
    """
    return ca.Function(name, inputs, ca.cse(outputs), input_names, output_names)


class Robot3RRR:
    """Planar 3-RRR parallel robot, redundantly actuated (3 motors, 2 degrees of freedom).

    Parameters
    ----------
    params : RobotParameters, optional
        Parameter set; defaults to ``RobotParameters()`` (our assumptions, documented in
        :mod:`model.parameters`).
    **overrides
        Field overrides applied on top of ``params`` (for example ``end_effector_mass=0.2``).

    Attributes
    ----------
    params : RobotParameters
        The validated parameters (frozen).
    branches : tuple of tuple of int
        The 8 elbow branches, each three signs in {+1, -1}.

    Notes
    -----
    Shapes and units of the symbolic Functions (inputs -> outputs):

    ========================  ==================================================================
    forward_kinematics        theta_a (3, rad) -> p (2, m)
    inverse_kinematics        p (2, m) -> theta_a (3, rad), theta_b (3, rad) on ``params.branch``
    jacobians                 p -> J_a (3x2, rad/m), J_b (3x2, rad/m)
    joint_velocities          p, v (2, m/s) -> theta_a_dot, theta_b_dot (3, rad/s)
    joint_accelerations       p, v, a (2, m/s^2) -> theta_a_ddot, theta_b_ddot (3, rad/s^2)
    singularity_margin        p -> sin_margin (1), cond_Ja (1); sin_margin NaN out of reach
    mass_matrix               p -> M (2x2, kg)
    coriolis_matrix           p, v -> C (2x2, kg/s)
    kinetic_energy            p, v -> T (1, J)
    forward_dynamics          p, v, tau (3, N m) -> a (2, m/s^2)
    state_derivative          x = [p; v] (4), tau (3) -> xdot = [v; a] (4)
    inverse_dynamics          p, v, a, preload (1, N m) -> tau (3, N m)
    constrained_dynamics      q (6, rad), qdot (6, rad/s), tau (3) -> qddot (6), lambda (4, N)
    loop_closure              q (6) -> Phi (4, m)
    ========================  ==================================================================
    """

    branches: tuple[tuple[int, int, int], ...] = ALL_BRANCHES

    def __init__(self, params: RobotParameters | None = None, **overrides: object) -> None:
        if params is None:
            params = RobotParameters(**overrides)  # type: ignore[arg-type]
        elif not isinstance(params, RobotParameters):
            raise TypeError(f"params must be a RobotParameters, got {type(params).__name__}")
        elif overrides:
            params = params.replace(**overrides)
        self.params: RobotParameters = params

    def __repr__(self) -> str:
        return f"Robot3RRR({self.params!r})"

    def __reduce__(self) -> tuple[type[Robot3RRR], tuple[RobotParameters]]:
        # Pickle the parameters only (SX graphs do not pickle without a CasADi context); the
        # Functions are rebuilt lazily in the receiving process.
        return (Robot3RRR, (self.params,))

    # ------------------------------------------------------------------ shared expressions
    @cached_property
    def joint_space(self) -> JointSpaceDynamics:
        """Joint-space Lagrangian terms (mass matrix, bias, constraints) of the open chains."""
        return JointSpaceDynamics(self.params)

    @cached_property
    def _reduced(self) -> _ReducedSymbols:
        return _ReducedSymbols(self.params, self.joint_space)

    # ------------------------------------------------------------------ kinematics
    @cached_property
    def forward_kinematics(self) -> ca.Function:
        """``theta_a (3, rad) -> p (2, m)``: closed-form FK (paper eqs. 13-15)."""
        theta_a = ca.SX.sym("theta_a", 3)
        return _sx_function(
            "forward_kinematics",
            [theta_a],
            [forward_kinematics_expr(theta_a, self.params)],
            ["theta_a"],
            ["p"],
        )

    @cached_property
    def inverse_kinematics(self) -> ca.Function:
        """``p (2, m) -> theta_a (3, rad), theta_b (3, rad)`` on the robot's branch."""
        return self.inverse_kinematics_on(self.params.branch)

    def inverse_kinematics_on(self, branch: tuple[int, int, int]) -> ca.Function:
        """Inverse kinematics on any of the 8 elbow branches.

        Parameters
        ----------
        branch : tuple of three ints in {+1, -1}
            Elbow sign per chain.

        Returns
        -------
        casadi.Function
            ``p (2, m) -> theta_a (3, rad), theta_b (3, rad)``; NaN where out of reach.
        """
        branch = validate_branch(branch)
        cache = self.__dict__.setdefault("_ik_cache", {})
        if branch not in cache:
            p = ca.SX.sym("p", 2)
            theta_a, theta_b = inverse_kinematics_expr(p, self.params, branch)
            suffix = "".join("p" if sign > 0 else "m" for sign in branch)
            cache[branch] = _sx_function(
                f"inverse_kinematics_{suffix}",
                [p],
                [theta_a, theta_b],
                ["p"],
                ["theta_a", "theta_b"],
            )
        return cache[branch]

    @cached_property
    def jacobians(self) -> ca.Function:
        """``p -> J_a (3x2), J_b (3x2)`` in rad/m with theta_dot = J p_dot."""
        r = self._reduced
        return _sx_function(
            "jacobians", [r.p], [r.jacobian_active, r.jacobian_passive], ["p"], ["J_a", "J_b"]
        )

    @cached_property
    def joint_velocities(self) -> ca.Function:
        """``(p (2, m), v (2, m/s)) -> theta_a_dot, theta_b_dot`` (3 each, rad/s)."""
        r = self._reduced
        return _sx_function(
            "joint_velocities",
            [r.p, r.v],
            [r.qdot[0:3], r.qdot[3:6]],
            ["p", "v"],
            ["theta_a_dot", "theta_b_dot"],
        )

    @cached_property
    def joint_accelerations(self) -> ca.Function:
        """``(p, v, a (2, m/s^2)) -> theta_a_ddot, theta_b_ddot`` (3 each, rad/s^2)."""
        r = self._reduced
        return _sx_function(
            "joint_accelerations",
            [r.p, r.v, r.a],
            [r.qddot[0:3], r.qddot[3:6]],
            ["p", "v", "a"],
            ["theta_a_ddot", "theta_b_ddot"],
        )

    @cached_property
    def singularity_margin(self) -> ca.Function:
        """``p -> sin_margin, cond_Ja``: min_i |sin(theta_b_i - theta_a_i)| and cond(J_a).

        A point that any one chain cannot reach has no margin: ``sin_margin`` is NaN there
        (not the margin of the other chains), so ``margin > threshold`` is false and the
        closed-loop rollout of :mod:`model.simulation` stops.
        """
        r = self._reduced
        sin_margin, cond_ja = singularity_margin_expr(r.theta_a, r.theta_b, r.jacobian_active)
        return _sx_function(
            "singularity_margin", [r.p], [sin_margin, cond_ja], ["p"], ["sin_margin", "cond_Ja"]
        )

    @cached_property
    def loop_closure(self) -> ca.Function:
        """``q (6, rad) -> Phi (4, m)``: ``[C_1 - C_2; C_1 - C_3]``, zero on a closed robot."""
        q = ca.SX.sym("q", 6)
        return _sx_function(
            "loop_closure", [q], [loop_closure_expr(q, self.params)], ["q"], ["Phi"]
        )

    # ------------------------------------------------------------------ reduced dynamics
    @cached_property
    def mass_matrix(self) -> ca.Function:
        """``p -> M (2x2, kg)``: task-space mass matrix W^T M_q W (symmetric positive definite)."""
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
        """``(p (2, m), v (2, m/s), tau (3, N m)) -> a (2, m/s^2)`` from the reduced form (b).

        Solves ``M(p) a + C(p, v) v = J_a^T (tau - tau_f(theta_a_dot))`` by Cramer's rule, with
        the friction torque ``tau_f`` of :func:`model.dynamics.friction_torque`.
        """
        r = self._reduced
        return _sx_function(
            "forward_dynamics", [r.p, r.v, r.tau], [r.acceleration], ["p", "v", "tau"], ["a"]
        )

    @cached_property
    def state_derivative(self) -> ca.Function:
        """``(x = [p; v] (4), tau (3, N m)) -> xdot = [v; a] (4)``, the ODE to integrate."""
        x = ca.SX.sym("x", 4)
        tau = ca.SX.sym("tau", 3)
        acceleration = self.forward_dynamics(x[0:2], x[2:4], tau)
        return _sx_function(
            "state_derivative",
            [x, tau],
            [ca.vertcat(x[2:4], acceleration)],
            ["x", "tau"],
            ["xdot"],
        )

    @cached_property
    def inverse_dynamics(self) -> ca.Function:
        """``(p, v, a, preload (N m)) -> tau (3, N m)``: minimum-norm torques plus preload.

        The minimum-norm solution of ``J_a^T tau = M a + C v + J_a^T tau_f`` (``tau_f`` the
        friction torque, :func:`model.dynamics.friction_torque`) is
        ``J_a (J_a^T J_a)^{-1} (M a + C v + J_a^T tau_f)``; a viscous friction torque
        ``f theta_a_dot`` already lies in the range of J_a (``theta_a_dot = J_a v``), so it is
        added directly. ``preload`` multiplies the unit vector
        ``n = (j_x x j_y) / |j_x x j_y|`` spanning the null space of ``J_a^T``, where j_x, j_y are
        the columns of J_a (cross product in R^3). This sign convention is continuous over every
        singularity-free region; for the default robot at the workspace centre (0.135, 0.30)
        ``n`` is (1, 1, 1) / sqrt(3) to within 1e-6, so a positive preload adds equal positive
        (counter-clockwise) torques to all three motors. Preload changes no acceleration: it
        only loads the closed loops internally.
        """
        r = self._reduced
        preload = ca.SX.sym("preload")
        jacobian_active = r.jacobian_active
        task_force = r.mass @ r.a + r.bias
        gram = jacobian_active.T @ jacobian_active
        friction = friction_torque(r.qdot[0:3], self.params)
        null_direction = ca.cross(jacobian_active[:, 0], jacobian_active[:, 1])
        null_direction = null_direction / ca.norm_2(null_direction)
        if self.params.active_joint_coulomb_friction > 0.0:
            # tanh(J_a v) leaves the range of J_a: project the friction torque onto it.
            task_force = task_force + jacobian_active.T @ friction
            tau = jacobian_active @ solve_2x2(gram, task_force) + preload * null_direction
        else:
            tau = (
                jacobian_active @ solve_2x2(gram, task_force) + friction + preload * null_direction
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
        """``(q (6), qdot (6), tau (3)) -> qddot (6, rad/s^2), lambda (4, N)``: KKT form (a).

        See :func:`model.dynamics.constrained_dynamics_expr` for the sign of lambda.
        """
        q = ca.SX.sym("q", 6)
        qdot = ca.SX.sym("qdot", 6)
        tau = ca.SX.sym("tau", 3)
        qddot, multipliers = constrained_dynamics_expr(q, qdot, tau, self.joint_space, self.params)
        return _sx_function(
            "constrained_dynamics",
            [q, qdot, tau],
            [qddot, multipliers],
            ["q", "qdot", "tau"],
            ["qddot", "lambda"],
        )

    # ------------------------------------------------------------------ numeric helpers
    def ik(
        self,
        p: np.ndarray,
        *,
        branch: tuple[int, int, int] | None = None,
        singularity_tolerance: float = 1e-3,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Solve the inverse kinematics numerically, with workspace checks.

        Parameters
        ----------
        p : array_like, shape (2,) or (n, 2)
            End-effector position(s) in m.
        branch : tuple of three ints, optional
            Elbow branch; defaults to ``params.branch``.
        singularity_tolerance : float
            Refuse configurations with ``|sin(theta_b_i - theta_a_i)|`` below this value; a
            finite real number in [0, 1) (0 refuses only exact singularities). NaN, inf, a
            negative value, a value >= 1 or a bool raise ``ValueError``: each would silently
            switch the check off or refuse every point.

        Returns
        -------
        theta_a, theta_b : numpy.ndarray, shape (3,) or (n, 3)
            Joint angles in rad (phi in (-pi, pi], not wrapped further).

        Raises
        ------
        ValueError
            Wrong shape or non-finite input, or ``singularity_tolerance`` outside [0, 1).
        WorkspaceError
            A chain cannot reach the point, or is within ``singularity_tolerance`` of a
            singularity; the message names the chain and the margin.
        """
        return _checked_ik(self, p, branch, singularity_tolerance)

    def fk(self, theta_a: np.ndarray) -> np.ndarray:
        """Solve the forward kinematics numerically (paper eqs. 13-15), with checks.

        Parameters
        ----------
        theta_a : array_like, shape (3,) or (n, 3)
            Active joint angles in rad.

        Returns
        -------
        numpy.ndarray, shape (2,) or (n, 2)
            End-effector position(s) in m. For inconsistent angles this is the circumcentre of
            the passive joints B_i; check ``loop_closure`` when that matters.

        Raises
        ------
        ValueError
            Wrong shape, non-finite input, or collinear passive joints (no unique solution).
        """
        return _checked_fk(self, theta_a)
