"""The robot a stage runs on: the paper's, or any described robot of ``model/robots/*.toml``.

``robot_setup(name)`` reads the description (:func:`model.description.load_robot`), builds
its model (:func:`model.builder.build_robot`) and gives what the stages need of it: the
number of actuated joints (the control laws take one joint controller each), its default
trajectory (its ``[trajectory]``, the square and time law the scenario file's cases run
on), its search box (its ``[gains]``), the realizable cost's bounds from its own drive, and
which plant conditions it admits.

The paper's robot (:data:`PAPER_ROBOT`) keeps the path the stages always had: the model
:class:`model.Robot3RRR`, the scenario file's trajectory, the scenario file's Table 2 box and
cost parameters, every condition; its outputs are bit-identical to those without
``--robot``. For another robot, a condition that perturbs the plant (friction or mismatch,
which :class:`model.conditions.PlantCondition` applies to the paper's
:class:`model.parameters.RobotParameters`) is refused, and so, for prismatic actuators, are a
torque limit and an angle noise (in N m and rad) and a torque disturbance (Case II's, N m).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from model.closed_loop import actuated_size
from model.description import RobotDescription, list_robots, load_robot
from model.trajectory import WaypointTrajectory
from reports.config.costs import REALIZABLE_COST
from reports.control.registry import search_bounds

__all__ = [
    "PAPER_ROBOT", "ROBOT_HELP", "PoseTrajectory", "RobotSetup", "robot_build", "robot_setup",
]  # fmt: skip

#: The paper's robot: the default of every stage's ``--robot``.
PAPER_ROBOT = "paper_3rrr"
#: The help of the stages' ``--robot`` option.
ROBOT_HELP = (
    "a described robot of model/robots/*.toml (default: the paper's paper_3rrr); its own "
    "trajectory, search box and drive"
)


@dataclass(frozen=True)
class PoseTrajectory:
    """A platform's path: a waypoint path of its point at a constant orientation ``phi``.

    The simulator's view of a trajectory (``start``, ``duration``, ``sample``) with the
    platform's third coordinate: poses ``(x, y, phi)``, m and rad.

    Parameters
    ----------
    path : model.trajectory.WaypointTrajectory
        The path of the platform's frame origin.
    phi : float
        The platform's orientation along it, rad.
    """

    path: WaypointTrajectory
    phi: float

    @property
    def start(self) -> tuple[float, float, float]:
        """The pose at rest at t = 0: ``(x, y, phi)``, m and rad."""
        return (*self.path.start, self.phi)

    @property
    def duration(self) -> float:
        """The path's duration, s."""
        return self.path.duration

    @property
    def corners(self) -> np.ndarray:
        """The path's corners ``(x, y)``, m, shape (k, 2)."""
        return self.path.corners

    def sample(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose, velocity and acceleration at the times ``t``.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times, s.

        Returns
        -------
        tuple of numpy.ndarray, each shape (N, 3)
            ``(x, y, phi)`` in m and rad, their rates and accelerations.
        """
        p, v, a = self.path.sample(t)
        zero = np.zeros((p.shape[0], 1))
        return (np.hstack([p, np.full_like(zero, self.phi)]), np.hstack([v, zero]),
                np.hstack([a, zero]))  # fmt: skip


def _trajectory(description: RobotDescription) -> WaypointTrajectory | PoseTrajectory:
    law = description.trajectory
    path = WaypointTrajectory(
        start=law.start, waypoints=law.waypoints, segment_duration=law.segment_duration,
        hold_duration=law.hold_duration, profile=law.profile,
    )  # fmt: skip
    return path if law.phi is None else PoseTrajectory(path, law.phi)


@dataclass(frozen=True)
class RobotSetup:
    """A robot of the pipeline: its description, its model and what the stages take of it.

    Parameters
    ----------
    description : model.description.RobotDescription
        The robot as described.
    model : object or None
        The model the stages simulate (:func:`model.builder.build_robot`); None for the
        paper's robot, whose stages build :class:`model.Robot3RRR` themselves.
    n_joints : int
        Actuated joints: the law's joint controllers.
    """

    description: RobotDescription
    model: Any
    n_joints: int

    @property
    def name(self) -> str:
        """The robot's name (``five_bar``)."""
        return self.description.name

    @property
    def is_paper(self) -> bool:
        """Whether this is the paper's robot, on the stages' historical path."""
        return self.model is None

    @property
    def joint_type(self) -> str:
        """``"R"`` or ``"P"``, the type of the actuated joints (``"R+P"`` for both)."""
        kinds = sorted({j.joint_type for leg in self.description.legs for j in leg.joints
                        if j.actuated})  # fmt: skip
        return "+".join(kinds)

    def scenario(self, scenario: Any) -> Any:
        """The scenario on this robot: the case's disturbance and loop on its trajectory.

        Parameters
        ----------
        scenario : reports.config.scenarios.Scenario
            A case of the scenario file.

        Raises
        ------
        ValueError
            A torque disturbance (N m) on prismatic actuators, naming the case and robot.
        """
        if self.is_paper:
            return scenario
        if scenario.disturbance_amplitude != 0.0 and self.joint_type != "R":
            raise ValueError(
                f"case {scenario.name}'s disturbance is a torque (N m); robot {self.name!r} "
                f"has {self.joint_type} actuators: run it on a case without disturbance"
            )
        return dataclasses.replace(scenario, trajectory=_trajectory(self.description))

    def check_condition(self, name: str, condition: Any) -> None:
        """Refuse a plant condition this robot cannot be simulated under.

        Parameters
        ----------
        name : str
            The condition's name, for the message.
        condition : model.conditions.PlantCondition
            The condition.

        Raises
        ------
        ValueError
            One line naming the condition and the robot.
        """
        if self.is_paper:
            return
        why = ""
        if condition.mismatch.is_distribution or condition.changes_plant():
            why = ("perturbs the plant (friction, mismatch or a drawn plant), which is "
                   "defined on the paper's RobotParameters only")  # fmt: skip
        elif self.joint_type != "R" and math.isfinite(condition.drive.torque_limit):
            why = f"limits the torque to {condition.drive.torque_limit:g} N m, not a force"
        elif self.joint_type != "R" and condition.sensors.noise_std > 0:
            why = f"adds an angle noise of {condition.sensors.noise_std:g} rad, not a length"
        if why:
            raise ValueError(f"condition {name!r} {why}: it does not apply to robot {self.name!r}")

    def search_bounds(self, kind: str, tuning: Any) -> list[tuple[float, float]]:
        """The search box of controller ``kind`` on this robot.

        Parameters
        ----------
        kind : str
            A registered controller.
        tuning : reports.config.tuning.TuningSettings
            The scenario file's tuning settings (the paper's robot: its Table 2 box).

        Raises
        ------
        ValueError
            A robot whose description has no ``[gains]`` table.
        """
        if self.is_paper:
            return search_bounds(kind, tuning)
        box = self.description.gain_box
        if box is None:
            raise ValueError(
                f"{self.description.source}: robot {self.name!r} has no [gains] table, so "
                "its controllers have no search box"
            )
        return search_bounds(kind, tuning, box, self.n_joints)

    def cost_parameters(self, cost: str, parameters: Mapping[str, float]) -> dict[str, float]:
        """The cost's parameters on this robot: the realizable cost's bounds from its drive.

        The scenario file's realizable bounds are the paper drive's (its RMS limit the
        nominal torque, its ripple limit a fraction of it); on a robot whose description
        gives its drive's limit (``torque_limit`` or ``force_limit``), the RMS limit is that
        limit and the ripple limit the same fraction of it. Every other cost, and the
        paper's robot, keep ``parameters``.

        Parameters
        ----------
        cost : str
            A key of :data:`reports.config.costs.COSTS`.
        parameters : Mapping
            The scenario file's parameters of that cost.
        """
        values = dict(parameters)
        limit = self.drive_limit
        if self.is_paper or cost != REALIZABLE_COST or limit is None:
            return values
        ratio = values["ripple_limit"] / values["rms_torque_limit"]
        values.update(rms_torque_limit=limit, ripple_limit=ratio * limit)
        return values

    @property
    def drive_limit(self) -> float | None:
        """The actuators' continuous limit, N m or N, from the description (None if mixed)."""
        if self.joint_type == "R" and self.description.revolute_drive is not None:
            return self.description.revolute_drive.torque_limit
        if self.joint_type == "P" and self.description.prismatic_drive is not None:
            return self.description.prismatic_drive.force_limit
        return None

    @property
    def effort_unit(self) -> str:
        """The actuators' output unit: ``"N m"`` for R joints, ``"N"`` for P joints."""
        return "N" if self.joint_type == "P" else "N m"


def robot_build(build: str | os.PathLike[str], name: str = PAPER_ROBOT) -> Path:
    """The build folder of robot ``name``'s records: ``build`` itself for the paper's robot.

    Every other robot's tunings and exports live in ``build/robots/NAME/`` (``tune_c.json``,
    ``export/``), so they never overwrite the paper's.

    Parameters
    ----------
    build : path-like
        The build folder (``reports/build``).
    name : str
        A described robot.
    """
    return Path(build) if name == PAPER_ROBOT else Path(build) / "robots" / name


def robot_setup(name: str = PAPER_ROBOT) -> RobotSetup:
    """The robot ``name`` of :func:`model.description.list_robots`, ready for the stages.

    Parameters
    ----------
    name : str
        A described robot (default: the paper's).

    Returns
    -------
    RobotSetup
        Its description, model (None for the paper's robot) and joint count.

    Raises
    ------
    ValueError
        An unknown name, listing the known robots.
    """
    known = list_robots()
    if name not in known:
        raise ValueError(f"unknown robot {name!r}: the robots are {', '.join(known)}")
    description = load_robot(name)
    if name == PAPER_ROBOT:
        return RobotSetup(description, None, description.actuated_joint_count)
    from model.builder import build_robot

    model = build_robot(description)
    return RobotSetup(description, model, actuated_size(model))
