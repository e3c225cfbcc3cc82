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

The Pinocchio model itself is :class:`reports.verify.pinocchio_model.PinocchioRobot`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from model import Robot3RRR, RobotParameters
from reports.verify.pinocchio_model import PinocchioRobot

__all__ = ["ACCELERATION_FLOOR", "AGREEMENT_TOLERANCE", "CrosscheckResult", "ROBOTS",
           "crosscheck", "sample_states"]  # fmt: skip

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
