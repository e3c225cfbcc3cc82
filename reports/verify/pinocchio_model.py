"""The 3-RRR as a Pinocchio model: three serial chains and two loop-closure point constraints.

Built from the same :class:`model.RobotParameters` as our reduced model, and nothing else of
it (see :mod:`reports.verify.pinocchio_check` for the check). Pinocchio (package ``pin``) is
imported only when a model is built.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import numpy as np

from model import RobotParameters

__all__ = ["PROXIMAL_SETTINGS", "PinocchioRobot", "active_joint_friction", "import_pinocchio"]

#: Proximal solver settings: absolute and relative accuracy, proximal weight mu, iterations.
PROXIMAL_SETTINGS = (1e-13, 1e-13, 1e-9, 100)


def import_pinocchio() -> ModuleType:
    """Return the ``pinocchio`` module, imported only when asked for (ImportError if absent).

    The rest of the toolkit never needs Pinocchio (package ``pin``).
    """
    return importlib.import_module("pinocchio")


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
