"""The paper's planar 3-RRR robot: :class:`Robot3RRR`, a name for its described model.

``Robot3RRR(params)`` is :class:`model.builder.RobotModel` of the paper's description with the
numbers of ``params`` (:func:`model.description.description_from_parameters`): every
symbolic attribute is an SX-based ``casadi.Function`` with named inputs and outputs, built by
the generic builder, so ``Robot3RRR()`` and ``RobotModel(load_robot("paper_3rrr"))`` are one
model with one graph per Function. Call a Function with numpy arrays
(``robot.forward_dynamics(p, v, tau)``) or with SX/MX symbols, in which case it inlines into
the caller's graph. Symbolic Functions never raise on bad values: NaN in gives NaN out, and
points out of reach give NaN (``acos`` of an argument beyond 1). The numeric helpers
:meth:`Robot3RRR.ik` and :meth:`Robot3RRR.fk` check their input and raise
:class:`WorkspaceError` or ``ValueError`` with the reason.

Functions are built lazily on first access and cached on the instance. The independent
checks of this model are :mod:`model.reference_numpy` (the paper's closed forms in numpy)
and Pinocchio (:mod:`reports.verify.pinocchio_check`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from model.builder import RobotModel
from model.description import description_from_parameters
from model.numeric_kinematics import WorkspaceError as WorkspaceError
from model.numeric_kinematics import _checked_fk, _checked_ik
from model.parameters import ALL_BRANCHES, RobotParameters, validate_branch

__all__ = ["Robot3RRR", "WorkspaceError"]


class Robot3RRR(RobotModel):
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
    description : RobotDescription
        The paper's description with these numbers, which the builder reads.

    Raises
    ------
    TypeError
        ``params`` is not a RobotParameters.
    ValueError
        An override or a parameter :class:`~model.parameters.RobotParameters` refuses.

    Notes
    -----
    Shapes and units of the symbolic Functions (inputs -> outputs), those of
    :class:`model.builder.RobotModel` with three legs driven at their base joints:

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

    ``inverse_dynamics`` gives the minimum-norm torques plus ``preload`` along the unit
    ``n = (j_x x j_y) / |j_x x j_y|`` of the null space of ``J_a^T`` (j_x, j_y the columns
    of J_a); for the default robot at the workspace centre (0.135, 0.30) ``n`` is
    (1, 1, 1) / sqrt(3) to within 1e-6, so a positive preload adds equal positive
    (counter-clockwise) torques to all three motors and changes no acceleration.
    """

    #: The 8 elbow branches (the builder's :attr:`branches` of three legs, the same order).
    branches: tuple[tuple[int, ...], ...] = ALL_BRANCHES

    def __init__(self, params: RobotParameters | None = None, **overrides: object) -> None:
        if params is None:
            params = RobotParameters(**overrides)  # type: ignore[arg-type]
        elif not isinstance(params, RobotParameters):
            raise TypeError(f"params must be a RobotParameters, got {type(params).__name__}")
        elif overrides:
            params = params.replace(**overrides)
        self.params: RobotParameters = params
        super().__init__(description_from_parameters(params))

    def __repr__(self) -> str:
        return f"Robot3RRR({self.params!r})"

    def __reduce__(self) -> tuple[type[Robot3RRR], tuple[RobotParameters]]:  # type: ignore[override]
        # Pickle the parameters only (SX graphs do not pickle without a CasADi context); the
        # Functions are rebuilt lazily in the receiving process.
        return (Robot3RRR, (self.params,))

    def inverse_kinematics_on(self, branch: tuple[int, ...]) -> ca.Function:
        """Inverse kinematics on any of the 8 elbow branches.

        Parameters
        ----------
        branch : tuple of three ints in {+1, -1}
            Elbow sign per chain.

        Returns
        -------
        casadi.Function
            ``p (2, m) -> theta_a (3, rad), theta_b (3, rad)``; NaN where out of reach.

        Raises
        ------
        ValueError
            ``branch`` is not three signs, each +1 or -1.
        """
        return super().inverse_kinematics_on(validate_branch(branch))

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
