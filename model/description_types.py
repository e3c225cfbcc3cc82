"""The parts of a robot description: the frozen dataclasses that ``load_robot`` builds.

A :class:`RobotDescription` is the robot: its end effector (:data:`COORDINATES`), its legs
(:class:`Leg`, each :class:`Joint` and :class:`Link` from the base), the :class:`Platform`
and :class:`Payload`, the :class:`Workspace` box, the :class:`Trajectory` of its task and the
drives of its actuated joints (:class:`RevoluteDrive`, :class:`PrismaticDrive`) and the search
box of their controllers' gains (:class:`GainBox`), all in SI units; its properties give the
degrees of freedom, the Grübler-Kutzbach mobility and the redundancy.
:func:`model.description.load_robot` reads them from a TOML file; the format, and how each
number is measured, is the docstring of :mod:`model.description`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "COORDINATES",
    "GainBox",
    "Joint",
    "Leg",
    "Link",
    "Payload",
    "Platform",
    "PrismaticDrive",
    "RevoluteDrive",
    "RobotDescription",
    "Trajectory",
    "Workspace",
]

#: The end effectors and the coordinates each gives the robot (its degrees of freedom).
COORDINATES = {"point": ("x", "y"), "platform": ("x", "y", "phi")}

Point = tuple[float, float]
Interval = tuple[float, float]


@dataclass(frozen=True)
class Joint:
    """One joint of a leg.

    Attributes
    ----------
    joint_type : str
        ``"R"`` (revolute) or ``"P"`` (prismatic).
    actuated : bool
        Whether a drive moves it.
    """

    joint_type: str
    actuated: bool


@dataclass(frozen=True)
class Link:
    """One link of a leg, between two joints (:mod:`model.description` says how each is measured).

    Attributes
    ----------
    length : float
        m: after an R joint, to the next joint; after a P joint, the rod's own length.
    mass, com, inertia : float
        kg; m along the link, from the joint before it (from the next joint for a rod);
        kg m^2 about the centre of mass.
    stroke : tuple of float or None
        ``(min, max)``, m, the next joint's travel beyond a P joint (a rod only, else None).
    """

    length: float
    mass: float
    com: float
    inertia: float
    stroke: Interval | None = None


@dataclass(frozen=True)
class Leg:
    """One leg: joints and links from a base anchor to the end effector.

    Attributes
    ----------
    base : tuple of float
        ``(x, y)``, m, the first joint on the base.
    joints, links : tuple
        :class:`Joint` in order from the base (the last at the end effector) and the
        :class:`Link` between each two.
    attachment : tuple of float or None
        ``(x, y)``, m, the last joint in the platform frame (a platform only, else None).
    """

    base: Point
    joints: tuple[Joint, ...]
    links: tuple[Link, ...]
    attachment: Point | None = None

    @property
    def topology(self) -> str:
        """The joint types from the base, ``"RRR"`` or ``"RPR"``."""
        return "".join(joint.joint_type for joint in self.joints)

    @property
    def actuated_joint_count(self) -> int:
        """How many of the leg's joints are actuated."""
        return sum(joint.actuated for joint in self.joints)


@dataclass(frozen=True)
class Platform:
    """The moving platform of a 3-DOF robot.

    Attributes
    ----------
    mass, inertia : float
        kg; kg m^2 about the centre of mass.
    com : tuple of float
        ``(x, y)``, m, the centre of mass in the platform frame.
    """

    mass: float
    inertia: float
    com: Point


@dataclass(frozen=True)
class Payload:
    """A point mass carried by the end effector.

    Attributes
    ----------
    mass : float
        kg.
    position : tuple of float
        ``(x, y)``, m, in the platform frame (``(0, 0)``: at the end-effector point).
    """

    mass: float
    position: Point = (0.0, 0.0)


@dataclass(frozen=True)
class Workspace:
    """The box of poses every leg must reach.

    Attributes
    ----------
    x, y : tuple of float
        ``(min, max)``, m, of the end-effector point (the platform frame's origin).
    phi : tuple of float or None
        ``(min, max)``, rad, of the platform's orientation (None for a point).
    """

    x: Interval
    y: Interval
    phi: Interval | None = None


@dataclass(frozen=True)
class Trajectory:
    """A rest-to-rest move through waypoints, the time law of :mod:`model.trajectory`.

    Attributes
    ----------
    start : tuple of float
        ``(x, y)``, m, the rest at t = 0.
    waypoints : tuple of tuple of float
        ``(x, y)``, m, each reached in turn along a straight line.
    segment_duration, hold_duration : float
        s, of each move and of the rest at the last waypoint.
    profile : str
        The time law, a key of :data:`model.trajectory.PROFILES`.
    phi : float or None
        rad, the platform's constant orientation (None for a point).
    """

    start: Point
    waypoints: tuple[Point, ...]
    segment_duration: float
    hold_duration: float
    profile: str
    phi: float | None = None


@dataclass(frozen=True)
class RevoluteDrive:
    """The drive of every actuated R joint.

    Attributes
    ----------
    torque_limit, viscous, coulomb, coulomb_velocity : float
        N m at the joint; N m s/rad; N m and rad/s, the smooth Coulomb model's level and scale.
    encoder_counts : int
        Counts per joint turn.
    """

    torque_limit: float
    viscous: float
    coulomb: float
    coulomb_velocity: float
    encoder_counts: int


@dataclass(frozen=True)
class PrismaticDrive:
    """The drive of every actuated P joint.

    Attributes
    ----------
    force_limit, viscous, coulomb, coulomb_velocity : float
        N; N s/m; N and m/s, the smooth Coulomb model's level and scale.
    scale_resolution : float
        m per count of the linear scale.
    """

    force_limit: float
    viscous: float
    coulomb: float
    coulomb_velocity: float
    scale_resolution: float


@dataclass(frozen=True)
class GainBox:
    """The search box of every actuated joint's PD-like controller, per gain kind.

    The same for every actuated joint (they share one joint type, :attr:`joint_type`); the
    tuning searches each joint's ``K_p``, ``K_d`` and ``K_o`` in ``p``, ``d`` and ``o``
    (:func:`reports.control.registry.search_bounds`).

    Attributes
    ----------
    p, d, o : tuple of float
        ``(min, max)`` of ``K_p``, ``K_d`` and ``K_o``: for R joints in 1/rad, s/rad and
        N m, for P joints in 1/m, s/m and N (:attr:`units`).
    joint_type : str
        ``"R"`` or ``"P"``: the type of every actuated joint, which gives the units.
    """

    p: Interval
    d: Interval
    o: Interval
    joint_type: str

    @property
    def units(self) -> dict[str, str]:
        """The unit of each gain kind, ``{"p": ..., "d": ..., "o": ...}``."""
        if self.joint_type == "P":
            return {"p": "1/m", "d": "s/m", "o": "N"}
        return {"p": "1/rad", "d": "s/rad", "o": "N m"}


@dataclass(frozen=True)
class RobotDescription:
    """A planar parallel robot, as read and checked from its description.

    Attributes
    ----------
    name, description : str
        What the file's ``[robot]`` says.
    end_effector : str
        ``"point"`` or ``"platform"``.
    legs : tuple of Leg
        In the order of the file.
    working_mode : tuple of int
        Per leg: an RRR leg's elbow sign (+1 or -1), +1 for an RPR leg.
    workspace : Workspace
        The box every leg reaches.
    trajectory : Trajectory
        The task, inside the box.
    platform : Platform or None
        The platform (None for a point).
    payload : Payload or None
        The mass carried, if the file gives one.
    revolute_drive, prismatic_drive : RevoluteDrive or PrismaticDrive or None
        The drive of each actuated joint type (None where no joint of that type is actuated).
    source : str
        The file (or label) it was read from.
    gain_box : GainBox or None
        The search box of the joints' controller gains (None if the file gives none).
    """

    name: str
    description: str
    end_effector: str
    legs: tuple[Leg, ...]
    working_mode: tuple[int, ...]
    workspace: Workspace
    trajectory: Trajectory
    platform: Platform | None
    payload: Payload | None
    revolute_drive: RevoluteDrive | None
    prismatic_drive: PrismaticDrive | None
    source: str
    gain_box: GainBox | None = None

    @property
    def coordinates(self) -> tuple[str, ...]:
        """The end effector's coordinates, ``("x", "y")`` or ``("x", "y", "phi")``."""
        return COORDINATES[self.end_effector]

    @property
    def dof(self) -> int:
        """Degrees of freedom: 2 for a point, 3 for a platform."""
        return len(self.coordinates)

    @property
    def body_count(self) -> int:
        """``n`` of the mobility: the base, every link and the platform."""
        platform = 1 if self.end_effector == "platform" else 0
        return 1 + platform + sum(len(leg.links) for leg in self.legs)

    @property
    def joint_count(self) -> int:
        """``j`` of the mobility: the point, shared by ``k`` legs, counts ``k - 1`` joints."""
        joints = sum(len(leg.joints) for leg in self.legs)
        return joints - 1 if self.end_effector == "point" else joints

    @property
    def mobility(self) -> int:
        """Grübler-Kutzbach ``M = 3 (n - 1) - 2 j`` (equal to :attr:`dof` once loaded)."""
        return 3 * (self.body_count - 1) - 2 * self.joint_count

    @property
    def actuated_joint_count(self) -> int:
        """Actuated joints of all legs."""
        return sum(leg.actuated_joint_count for leg in self.legs)

    @property
    def redundancy(self) -> int:
        """Actuated joints beyond the degrees of freedom (0: non-redundant)."""
        return self.actuated_joint_count - self.dof

    @property
    def is_redundant(self) -> bool:
        """Whether the robot has more actuated joints than degrees of freedom."""
        return self.redundancy > 0
