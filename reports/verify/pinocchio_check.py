"""Our reduced forward dynamics checked against Pinocchio's constrained rigid-body dynamics.

The same planar 3-RRR robot is built a second time, as a Pinocchio model: three serial chains
from the base, each a revolute joint about the world z axis at ``A_i`` carrying the active bar
(mass ``m_a``, centre of mass ``r_a`` along the bar, inertia ``J_a`` about it), then a revolute
joint at ``B_i`` carrying the passive bar (``m_b``, ``r_b``, ``J_b``). The third revolute of each
chain, at ``C``, is the loop closure itself: two ``CONTACT_3D`` rigid constraints hold the tips
of chains 2 and 3 on the tip of chain 1. A point constraint leaves the relative rotation free,
which is exactly a revolute joint about z in the plane. The z rows of those constraints are
identically zero (every joint turns about z), so the constraint set is redundant; Pinocchio's
proximal solver (:func:`pinocchio.constraintDynamics`) handles that, and the check verifies
that its solution closes the loops (``closure_residual``). The end-effector point mass ``m_e``
is attached to the tip of chain 1. Ours sits on the mean of the three tips; both equal ``p`` on
the closed robot, so the constrained motion is the same.

For each seeded state ``(p, v, tau)`` the joint state comes from our inverse kinematics and
joint velocities, and Pinocchio's own forward kinematics must confirm it: all three tips at
``p`` moving at ``v``, or :class:`ValueError`. Pinocchio then solves its constrained dynamics
with ``tau`` minus the friction torque on the active joints, and the end-effector acceleration
is the classical acceleration of chain 1's tip. Pinocchio knows nothing of our Lagrangian, of
``W = dq/dp`` or of the reduction: it shares with us only the parameters and the joint state.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

from model import Robot3RRR, RobotParameters

__all__ = [
    "ACCELERATION_FLOOR",
    "AGREEMENT_TOLERANCE",
    "CrosscheckResult",
    "PinocchioRobot",
    "ROBOTS",
    "active_joint_friction",
    "crosscheck",
    "import_pinocchio",
    "sample_states",
]

#: m/s^2: the relative error is |a_ours - a_pin| / max(|a_pin|, floor). Far below the
#: accelerations the sampled torques produce (0.27 to 12 m/s^2 for the default seed), so it
#: only keeps a near-zero |a_pin| from turning a round-off difference into a large ratio.
ACCELERATION_FLOOR = 1e-3
#: Worst relative error accepted as agreement: both sides solve well-conditioned systems in
#: double precision (4e-15 observed for the default seed); a modelling difference (a doubled
#: mass or inertia, a friction left out) gives 1e-2 or more.
AGREEMENT_TOLERANCE = 1e-9
#: Positions (m) are drawn uniformly in this box, (x range, y range), which holds the paper's
#: square [0.10, 0.17] x [0.27, 0.33] with 0.1 m or more around it ...
SAMPLE_BOX = ((0.0, 0.27), (0.16, 0.44))
#: ... and kept when min_i |sin(theta_b_i - theta_a_i)| reaches this margin (the closed-loop
#: rollout stops at 0.05): well-conditioned states, where a disagreement is the model's fault.
MIN_SIN_MARGIN = 0.3
#: m/s and N m: |v| <= 0.5 m/s (the square's peak speed is 0.26 m/s), |tau_i| <= 2 N m.
MAX_SPEED = 0.5
MAX_TORQUE = 2.0
DEFAULT_SEED = 20240917
DEFAULT_STATES = 100
#: m and m/s: how closely Pinocchio's forward kinematics must reproduce p and v from our
#: joint state (our inverse kinematics is exact to round-off, about 1e-16 m).
CONSISTENCY_TOLERANCE = 1e-9
#: Proximal solver settings: absolute and relative accuracy, proximal weight mu, iterations.
PROXIMAL_SETTINGS = (1e-13, 1e-13, 1e-9, 100)

#: The robots checked: the default, and one with a payload, unequal link lengths, masses and
#: inertias off the uniform-bar model, viscous friction and another elbow branch.
ROBOTS: dict[str, RobotParameters] = {
    "default": RobotParameters(),
    "payload": RobotParameters(
        passive_link_length=0.26,
        active_link_mass=1.4,
        passive_link_mass=0.35,
        active_link_com=0.10,
        passive_link_com=0.15,
        active_link_inertia=0.0075,
        passive_link_inertia=0.0021,
        end_effector_mass=0.25,
        active_joint_friction=0.02,
        branch=(1, -1, 1),
    ),
}


def import_pinocchio() -> ModuleType:
    """Return the ``pinocchio`` module, imported only when asked for (ImportError if absent).

    The rest of the toolkit never needs Pinocchio (package ``pin``).
    """
    return importlib.import_module("pinocchio")


def sample_states(
    robot: Robot3RRR, n_states: int, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Draw ``n_states`` well-conditioned states of ``robot``, the same ones for the same seed.

    Parameters
    ----------
    robot : Robot3RRR
        Decides which positions are kept (:data:`MIN_SIN_MARGIN` on its branch).
    n_states : int
        How many, >= 1.
    seed : int
        Seed of ``numpy.random.default_rng``, >= 0.

    Returns
    -------
    p, v, tau : numpy.ndarray, shapes (n, 2), (n, 2), (n, 3)
        Positions (m) uniform in :data:`SAMPLE_BOX` (by rejection), velocities (m/s) of uniform
        direction and speed in [0, :data:`MAX_SPEED`], torques (N m) uniform in
        [-:data:`MAX_TORQUE`, :data:`MAX_TORQUE`].
    """
    if isinstance(n_states, bool) or not isinstance(n_states, int) or n_states < 1:
        raise ValueError(f"n_states={n_states!r} must be a positive integer")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed={seed!r} must be a non-negative integer")
    rng = np.random.default_rng(seed)
    low, high = np.array(SAMPLE_BOX).T
    positions: list[np.ndarray] = []
    for _ in range(1000 * n_states):
        candidate = rng.uniform(low, high)
        if float(robot.singularity_margin(candidate)[0]) >= MIN_SIN_MARGIN:  # NaN: unreachable
            positions.append(candidate)
            if len(positions) == n_states:
                break
    else:
        raise ValueError(
            f"fewer than {n_states} positions of {SAMPLE_BOX} have a singularity margin of "
            f"{MIN_SIN_MARGIN} for {robot.params!r}"
        )
    heading = rng.uniform(-math.pi, math.pi, n_states)
    speed = rng.uniform(0.0, MAX_SPEED, n_states)
    velocities = speed[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    torques = rng.uniform(-MAX_TORQUE, MAX_TORQUE, (n_states, 3))
    return np.array(positions), velocities, torques


class PinocchioRobot:
    """The 3-RRR as a Pinocchio model: three chains, two loop-closure point constraints.

    Joint order (Pinocchio's ``q``, 6 angles): ``[a_1, b_1, a_2, b_2, a_3, b_3]`` where ``a_i``
    is the absolute angle ``theta_a_i`` of the active bar and ``b_i = theta_b_i - theta_a_i``
    the passive bar's angle relative to it (a serial chain's coordinates).

    Parameters
    ----------
    params : RobotParameters
        Geometry, inertia, end-effector mass and friction.
    """

    def __init__(self, params: RobotParameters) -> None:
        pin = import_pinocchio()
        self._pin = pin
        self.params = params
        model = pin.Model()
        model.gravity = pin.Motion.Zero()  # a horizontal plane, as in our model
        along_bar = lambda length: pin.SE3(np.eye(3), np.array([length, 0.0, 0.0]))  # noqa: E731
        self.tip_frames = []
        tips = []  # (joint, placement on it) of each chain's tip C_i
        for i, (base_x, base_y) in enumerate(params.base_joints):
            base = pin.SE3(np.eye(3), np.array([base_x, base_y, 0.0]))
            active = model.addJoint(0, pin.JointModelRZ(), base, f"active_{i + 1}")
            elbow = along_bar(params.active_link_length)
            passive = model.addJoint(active, pin.JointModelRZ(), elbow, f"passive_{i + 1}")
            for joint, which in ((active, "active"), (passive, "passive")):
                model.appendBodyToJoint(joint, _bar_inertia(pin, params, which), pin.SE3.Identity())
            tip = along_bar(params.passive_link_length)
            if i == 0 and params.end_effector_mass > 0.0:
                point_mass = pin.Inertia(
                    params.end_effector_mass, tip.translation, np.zeros((3, 3))
                )
                model.appendBodyToJoint(passive, point_mass, pin.SE3.Identity())
            frame = pin.Frame(f"tip_{i + 1}", passive, 0, tip, pin.FrameType.OP_FRAME)
            self.tip_frames.append(model.addFrame(frame))
            tips.append((passive, tip))
        self.model = model
        self.data = model.createData()
        # C_2 and C_3 held on C_1: a point constraint leaves the bars free to turn about z.
        (joint_1, tip_1), *others = tips
        self.constraints = pin.StdVec_RigidConstraintModel()
        point, local = pin.ContactType.CONTACT_3D, pin.ReferenceFrame.LOCAL
        for joint_k, tip_k in others:
            closure = pin.RigidConstraintModel(point, model, joint_1, tip_1, joint_k, tip_k, local)
            self.constraints.append(closure)
        self.constraint_data = pin.StdVec_RigidConstraintData()
        for constraint in self.constraints:
            self.constraint_data.append(constraint.createData())
        pin.initConstraintDynamics(model, self.data, self.constraints, self.constraint_data)

    @staticmethod
    def joint_state(
        theta_a: np.ndarray, theta_b: np.ndarray, theta_a_dot: np.ndarray, theta_b_dot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Map our absolute bar angles and rates to Pinocchio's chain coordinates.

        Parameters
        ----------
        theta_a, theta_b : numpy.ndarray, shape (3,)
            Absolute active and passive bar angles, rad.
        theta_a_dot, theta_b_dot : numpy.ndarray, shape (3,)
            Their rates, rad/s.

        Returns
        -------
        q, qdot : numpy.ndarray, shape (6,)
            ``[a_1, b_1, ...]`` in rad and rad/s (see the class docstring).
        """
        q = np.ravel(np.column_stack([theta_a, theta_b - theta_a]))
        qdot = np.ravel(np.column_stack([theta_a_dot, theta_b_dot - theta_a_dot]))
        return q, qdot

    def tips(self, q: np.ndarray, qdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of the three chain tips, from Pinocchio's kinematics.

        Parameters
        ----------
        q, qdot : numpy.ndarray, shape (6,)
            Chain coordinates (rad) and rates (rad/s).

        Returns
        -------
        positions, velocities : numpy.ndarray, shape (3, 2)
            World x, y of each tip in m and m/s.
        """
        pin = self._pin
        pin.forwardKinematics(self.model, self.data, q, qdot)
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        positions, velocities = [], []
        for frame in self.tip_frames:
            positions.append(pin.updateFramePlacement(self.model, self.data, frame).translation)
            velocities.append(pin.getFrameVelocity(self.model, self.data, frame, world).linear)
        return np.array(positions)[:, :2], np.array(velocities)[:, :2]

    def forward_dynamics(
        self, q: np.ndarray, qdot: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, float]:
        """End-effector acceleration from Pinocchio's constrained dynamics.

        Parameters
        ----------
        q, qdot : numpy.ndarray, shape (6,)
            Chain coordinates (rad) and rates (rad/s) of a closed robot.
        tau : numpy.ndarray, shape (3,)
            Active joint torques, N m; the friction of the active joints
            (:func:`active_joint_friction`) is subtracted.

        Returns
        -------
        a : numpy.ndarray, shape (2,)
            Classical acceleration of chain 1's tip, m/s^2.
        closure_residual : float
            Largest difference between the classical accelerations of the three tips, m/s^2
            (zero when the solution keeps the loops closed).
        """
        pin = self._pin
        torque = np.zeros(6)
        torque[0::2] = tau - active_joint_friction(self.params, qdot[0::2])
        settings = pin.ProximalSettings(*PROXIMAL_SETTINGS)
        qddot = pin.constraintDynamics(
            self.model, self.data, q, qdot, torque, self.constraints, self.constraint_data,
            settings,
        )  # fmt: skip
        if settings.iter >= settings.max_iter:
            raise RuntimeError(
                f"Pinocchio's proximal solver did not converge in {settings.max_iter} "
                f"iterations at q={q}: residual {settings.absolute_residual:.3g}"
            )
        pin.forwardKinematics(self.model, self.data, q, qdot, qddot)
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        accelerations = np.array(
            [
                pin.getFrameClassicalAcceleration(self.model, self.data, frame, world).linear[:2]
                for frame in self.tip_frames
            ]
        )
        residual = float(np.max(np.linalg.norm(accelerations[1:] - accelerations[0], axis=1)))
        return accelerations[0], residual

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix of the open chains from Pinocchio's CRBA.

        Parameters
        ----------
        q : numpy.ndarray, shape (6,)
            Chain coordinates, rad.

        Returns
        -------
        numpy.ndarray, shape (6, 6)
            Symmetric, kg m^2.
        """
        upper = np.triu(self._pin.crba(self.model, self.data, q))  # CRBA fills the upper half
        return upper + np.triu(upper, 1).T


def active_joint_friction(params: RobotParameters, rate: np.ndarray) -> np.ndarray:
    """Torque the active joints lose to friction, written here again in numpy.

    Viscous ``f rate``, plus the smooth Coulomb term ``f_c tanh(rate / v_c)`` when the
    parameters carry one (``active_joint_coulomb_friction``, ``coulomb_velocity_scale``).

    Parameters
    ----------
    params : RobotParameters
        Friction coefficients.
    rate : numpy.ndarray, shape (3,)
        Active joint rates, rad/s.

    Returns
    -------
    numpy.ndarray, shape (3,)
        N m.
    """
    torque = params.active_joint_friction * rate
    coulomb = getattr(params, "active_joint_coulomb_friction", 0.0)
    if coulomb > 0.0:
        torque = torque + coulomb * np.tanh(rate / params.coulomb_velocity_scale)
    return torque


def _bar_inertia(pin: ModuleType, params: RobotParameters, which: str) -> Any:
    """Spatial inertia of a bar along its x axis; only the z moment acts in the plane."""
    mass = getattr(params, f"{which}_link_mass")
    com = np.array([getattr(params, f"{which}_link_com"), 0.0, 0.0])
    return pin.Inertia(mass, com, np.diag([0.0, 0.0, getattr(params, f"{which}_link_inertia")]))


@dataclass(frozen=True)
class CrosscheckResult:
    """Worst disagreements between our reduced model and Pinocchio over seeded states.

    Parameters
    ----------
    n_states : int
        States compared.
    seed : int
        Their seed.
    worst_relative_error : float
        max |a_ours - a_pin| / max(|a_pin|, :data:`ACCELERATION_FLOOR`), dimensionless.
    worst_absolute_error : float
        max |a_ours - a_pin|, m/s^2.
    worst_state : dict
        ``p`` (m), ``v`` (m/s), ``tau`` (N m) of the state with the worst relative error.
    worst_mass_matrix_error : float
        max ||M_ours - W^T M_pin W||_F / ||W^T M_pin W||_F over the states (task-space mass
        matrix; W maps v to Pinocchio's joint rates), dimensionless.
    worst_closure_residual : float
        Largest difference of the three tips' accelerations in Pinocchio's solution, m/s^2.
    acceleration_range : tuple of float
        Smallest and largest |a_pin|, m/s^2 (the scale the errors are relative to).
    """

    n_states: int
    seed: int
    worst_relative_error: float
    worst_absolute_error: float
    worst_state: dict[str, list[float]]
    worst_mass_matrix_error: float
    worst_closure_residual: float
    acceleration_range: tuple[float, float]


def crosscheck(
    robot: Robot3RRR,
    *,
    n_states: int = DEFAULT_STATES,
    seed: int = DEFAULT_SEED,
    pinocchio_params: RobotParameters | None = None,
) -> CrosscheckResult:
    """Compare ``robot.forward_dynamics`` and its mass matrix with Pinocchio's on seeded states.

    Parameters
    ----------
    robot : Robot3RRR
        Our model.
    n_states : int
        How many states (:func:`sample_states`).
    seed : int
        Their seed.
    pinocchio_params : RobotParameters, optional
        Parameters of the Pinocchio model; default ``robot.params``. Anything else must be
        detected as a disagreement (the check's own test).

    Returns
    -------
    CrosscheckResult

    Raises
    ------
    ImportError
        Pinocchio is not installed.
    ValueError
        Pinocchio's kinematics does not put all three tips at ``p`` moving at ``v`` for our
        joint state (a geometry that differs between the two models).
    """
    reference = PinocchioRobot(robot.params if pinocchio_params is None else pinocchio_params)
    positions, velocities, torques = sample_states(robot, n_states, seed)
    theta_a, theta_b = robot.ik(positions)
    ours = np.asarray(robot.forward_dynamics.map(n_states)(positions.T, velocities.T, torques.T)).T
    # The map stacks the 2x2 matrices side by side: [M_0, M_1, ...].
    ours_mass = np.asarray(robot.mass_matrix.map(n_states)(positions.T))
    ours_mass = ours_mass.reshape(2, n_states, 2).transpose(1, 0, 2)
    theirs = np.empty((n_states, 2))
    closure = np.empty(n_states)
    mass_error = np.empty(n_states)
    for k in range(n_states):
        p, v = positions[k], velocities[k]
        # Joint rates are linear in v: the columns for v = e_x, e_y are W, and W v is qdot.
        rate_a, rate_b = (np.asarray(r) for r in robot.joint_velocities.map(3)(
            p, np.column_stack([v, [1.0, 0.0], [0.0, 1.0]])))  # fmt: skip
        columns = [reference.joint_state(theta_a[k], theta_b[k], rate_a[:, j], rate_b[:, j])
                   for j in range(3)]  # fmt: skip
        q, qdot = columns[0]
        tips, tip_velocities = reference.tips(q, qdot)
        position_gap = float(np.max(np.abs(tips - p)))
        velocity_gap = float(np.max(np.abs(tip_velocities - v)))
        if not max(position_gap, velocity_gap) <= CONSISTENCY_TOLERANCE:
            raise ValueError(
                f"state {k} (p={p.tolist()} m, v={v.tolist()} m/s): Pinocchio's chain tips "
                f"miss p by {position_gap:.3g} m and v by {velocity_gap:.3g} m/s for our joint "
                "state, so the two models' geometries differ"
            )
        theirs[k], closure[k] = reference.forward_dynamics(q, qdot, torques[k])
        w = np.column_stack([columns[1][1], columns[2][1]])
        reduced_mass = w.T @ reference.mass_matrix(q) @ w
        mass_error[k] = np.linalg.norm(ours_mass[k] - reduced_mass) / np.linalg.norm(reduced_mass)
    difference = np.linalg.norm(ours - theirs, axis=1)
    magnitude = np.linalg.norm(theirs, axis=1)
    relative = difference / np.maximum(magnitude, ACCELERATION_FLOOR)
    worst = int(np.argmax(np.where(np.isnan(relative), np.inf, relative)))
    return CrosscheckResult(
        n_states=n_states,
        seed=seed,
        worst_relative_error=float(np.max(relative)),  # NaN propagates: never hidden
        worst_absolute_error=float(np.max(difference)),
        worst_state={
            "p": positions[worst].tolist(),
            "v": velocities[worst].tolist(),
            "tau": torques[worst].tolist(),
        },
        worst_mass_matrix_error=float(np.max(mass_error)),
        worst_closure_residual=float(np.max(closure)),
        acceleration_range=(float(np.min(magnitude)), float(np.max(magnitude))),
    )
