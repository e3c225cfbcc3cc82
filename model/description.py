"""A planar parallel robot as a description: a TOML file and its strict loader.

``load_robot("paper_3rrr")`` reads ``model/robots/paper_3rrr.toml`` (``list_robots()`` names
them all), ``load_robot(path)`` any file; :func:`description_from_mapping` checks a table
already parsed. Every mistake is one ``ValueError`` of one line naming the file and the key
(indices counted from 1, in the order of the file's ``[[leg]]`` tables): an unknown, missing
or mistyped key, a number that is not finite, a negative length, mass or inertia, a centre of
mass off its link, a mechanism of the wrong mobility, fewer actuators than degrees of freedom,
a leg that cannot reach the workspace box, a working mode that does not match the legs. The
dataclasses it builds are :mod:`model.description_types`' (importable from here too).

**The format.** SI units, angles in rad; every key is required unless said optional.

``[robot]``: ``format = 1``; ``name``; ``description``; ``end_effector = "point"`` (2 DOF:
``x, y``; every leg ends at the point) or ``"platform"`` (3 DOF: ``x, y, phi``; each leg ends
at its own anchor on the platform); ``working_mode``, one entry per leg: the elbow sign of an
RRR leg (+1 or -1, as :mod:`model.kinematics`: ``theta_1 = atan2(B - A) + sign alpha``, the
elbow counter-clockwise of the line from the base anchor ``A`` to the leg's end ``B`` for +1),
and +1 for an RPR leg (one working mode: the leg's length is ``|B - A|``).

``[[leg]]``, one per leg: ``base = [x, y]`` (m, the first joint on the base); ``attachment =
[x, y]`` (platform only: the last joint in the platform frame, m); ``[[leg.joint]]`` in order
from the base, each ``type = "R"`` or ``"P"`` and ``actuated = true | false``; one
``[[leg.link]]`` between two joints, each with ``length`` (m), ``mass`` (kg, > 0), ``com`` (m)
and ``inertia`` (kg m^2, about the centre of mass). A link after an R joint spans ``length`` to
the next joint, its ``com`` measured from the R joint, in ``[0, length]``. A link after a P
joint is the sliding rod: ``stroke = [min, max]`` (m, min >= 0) is the travel of the next joint
beyond the P joint, which sits at the far end of the link before it (the cylinder's mouth);
``length`` is the rod's own length, its ``com`` measured from the next joint; the rod stays in
the cylinder (``length >= max``) and clear of the base joint (``length <= cylinder length +
min``). The last joint is an R joint at the end effector. Supported legs: RRR and RPR.

``[platform]`` (platform only): ``mass`` (kg, > 0), ``inertia`` (kg m^2, about the centre of
mass), ``com = [x, y]`` (m, platform frame). ``[payload]`` (optional): ``mass`` (kg) carried at
the point, or for a platform at ``position = [x, y]`` (m, platform frame).

``[workspace]``: the box ``x = [min, max]``, ``y = [min, max]`` (m) of the end-effector point
(the platform's frame origin), and for a platform ``phi = [min, max]`` (rad, within
``[-pi, pi]``). Every leg must reach every pose of it: an RRR leg's ``|B - A|`` within
``[|L1 - L2|, L1 + L2]``, an RPR leg's within ``cylinder length + stroke``.

``[trajectory]``, the time law of ``reports/config/scenarios.toml``: ``start = [x, y]``,
``waypoints = [[x, y], ...]`` (m, inside the box), ``segment_duration`` (s, > 0),
``hold_duration`` (s, >= 0), ``profile`` (a key of :data:`model.trajectory.PROFILES`), and for
a platform ``phi`` (rad, its constant orientation, inside the workspace's range).

``[drive.R]`` if an R joint is actuated: ``torque_limit`` (N m), ``viscous`` (N m s/rad),
``coulomb`` (N m), ``coulomb_velocity`` (rad/s, the smooth Coulomb model's scale of
:mod:`model.dynamics`), ``encoder_counts`` (counts per joint turn). ``[drive.P]`` if a P joint
is actuated: ``force_limit`` (N), ``viscous`` (N s/m), ``coulomb`` (N), ``coulomb_velocity``
(m/s), ``scale_resolution`` (m per count). A drive for a joint type nothing actuates is
refused.

``[gains]`` (optional): the search box of every actuated joint's PD-like controller
(:mod:`reports.control.laws`), ``p = [min, max]``, ``d = [min, max]``, ``o = [min, max]``, the
boxes of ``K_p``, ``K_d`` and ``K_o`` (finite, not negative, ``min < max``): in 1/rad, s/rad
and N m when the actuated joints are R joints, in 1/m, s/m and N when they are P joints (a
robot actuating both kinds has no single box and is refused a ``[gains]`` table).

Mobility: ``M = 3 (n - 1) - 2 j`` (Grübler-Kutzbach, planar) with ``n`` the bodies (base,
links, the platform) and ``j`` the one-DOF joints, where the point end effector is one joint
shared by the legs (``k`` legs meeting count ``k - 1``); ``M`` must equal the end effector's
coordinates (2 or 3). More actuated joints than that is redundant actuation, allowed and
reported by :attr:`RobotDescription.is_redundant` (the paper's 3-RRR: 3 actuators, 2 DOF).
"""

from __future__ import annotations

import dataclasses
import functools
import os
from pathlib import Path
from typing import Any

# The parts of a description, defined there and importable from here as before.
from model.description_types import (
    COORDINATES,
    GainBox,
    Joint,
    Leg,
    Link,
    Payload,
    Platform,
    PrismaticDrive,
    RevoluteDrive,
    RobotDescription,
    Trajectory,
    Workspace,
)
from model.parameters import RobotParameters

__all__ = [
    "COORDINATES",
    "FORMAT",
    "ROBOTS_FOLDER",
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
    "description_from_mapping",
    "description_from_parameters",
    "list_robots",
    "load_robot",
    "to_robot_parameters",
]

#: The folder of the robots shipped with the package, one ``NAME.toml`` each.
ROBOTS_FOLDER = Path(__file__).resolve().parent / "robots"
#: The version of the format above; a file of another ``[robot] format`` is refused.
FORMAT = 1


def list_robots() -> list[str]:
    """The names of the robots shipped in :data:`ROBOTS_FOLDER`, sorted.

    Returns
    -------
    list of str
        Each a name :func:`load_robot` accepts (``"paper_3rrr"``).
    """
    return sorted(path.stem for path in ROBOTS_FOLDER.glob("*.toml"))


def load_robot(path_or_name: str | os.PathLike[str]) -> RobotDescription:
    """Read and check a robot description.

    Parameters
    ----------
    path_or_name : str or path-like
        A name of :func:`list_robots` (no folder, no ``.toml``) or the path of a TOML file.

    Returns
    -------
    RobotDescription
        The robot, every check of the module docstring passed.

    Raises
    ------
    ValueError
        One line naming the file and the key: an unknown name, a file that cannot be read or
        is not TOML, or any mistake of the description.
    """
    text = os.fspath(path_or_name)
    if isinstance(path_or_name, str) and not text.endswith(".toml") and "/" not in text:
        path = ROBOTS_FOLDER / f"{text}.toml"
        if os.sep in text or not path.is_file():
            known = ", ".join(list_robots())
            raise ValueError(f"unknown robot {text!r}: the robots are {known} (or a .toml path)")
    else:
        path = Path(text)
    # The reader imports this module (FORMAT, the dataclasses), so it is imported here.
    from model.description_checks import read_description, read_toml

    return read_description(read_toml(path), str(path))


def description_from_mapping(data: dict[str, Any], where: str) -> RobotDescription:
    """Check a description already parsed from TOML and build it.

    Parameters
    ----------
    data : dict
        The parsed file: the tables of the module docstring.
    where : str
        The file (or any label), the start of every message.

    Returns
    -------
    RobotDescription
        The robot.

    Raises
    ------
    ValueError
        One line ``"{where}: {key}: {reason}"`` for the first mistake found.
    """
    # The reader imports this module (FORMAT, the dataclasses), so it is imported here.
    from model.description_checks import read_description

    return read_description(data, where)


def to_robot_parameters(description: RobotDescription) -> RobotParameters:
    """The :class:`~model.parameters.RobotParameters` of a point-ended 3-RRR description.

    The legs' links become the active and passive bars (the same in every leg), the bases the
    base joints, the payload the end-effector mass, the revolute drive's friction the joint
    friction and the working mode the branch. Every number is passed explicitly, so no field
    counts as derived from the uniform-bar model (``RobotParameters.replace`` keeps them). The
    drive's torque limit and encoder are plant conditions (:mod:`model.conditions`), not
    parameters, and are left out.

    Parameters
    ----------
    description : RobotDescription
        A robot with a point end effector and three RRR legs, each actuated at its base joint
        alone, all three with the same links.

    Returns
    -------
    RobotParameters
        The parameters (validated by their own constructor).

    Raises
    ------
    NotImplementedError
        For any other robot: :mod:`model.robot` models the point-ended 3-RRR only.
    """
    legs = description.legs
    shape = [(leg.topology, tuple(joint.actuated for joint in leg.joints)) for leg in legs]
    if description.end_effector != "point" or shape != [("RRR", (True, False, False))] * 3:
        raise NotImplementedError(
            f"{description.source}: to_robot_parameters converts a point-ended 3-RRR actuated "
            f"at each base joint (model.robot's robot); {description.name!r} has a "
            f"{description.end_effector} end effector and legs "
            f"{', '.join(leg.topology for leg in legs)}"
        )
    active, passive = legs[0].links
    for index, leg in enumerate(legs[1:], start=2):
        if leg.links != (active, passive):
            raise NotImplementedError(
                f"{description.source}: leg[{index}]'s links differ from leg[1]'s, but "
                "RobotParameters has one active and one passive bar for all three chains"
            )
    drive = description.revolute_drive
    assert drive is not None  # an actuated R joint has a drive (checked on loading)
    return RobotParameters(
        active_link_length=active.length,
        passive_link_length=passive.length,
        base_joints=tuple(leg.base for leg in legs),  # type: ignore[arg-type]
        active_link_mass=active.mass,
        passive_link_mass=passive.mass,
        active_link_com=active.com,
        passive_link_com=passive.com,
        active_link_inertia=active.inertia,
        passive_link_inertia=passive.inertia,
        end_effector_mass=description.payload.mass if description.payload else 0.0,
        active_joint_friction=drive.viscous,
        active_joint_coulomb_friction=drive.coulomb,
        coulomb_velocity_scale=drive.coulomb_velocity,
        branch=description.working_mode,  # type: ignore[arg-type]
    )


#: The robot :func:`description_from_parameters` describes: the paper's 3-RRR.
PAPER_ROBOT = "paper_3rrr"


@functools.cache
def _paper_description() -> RobotDescription:
    # Read and checked once per process: every Robot3RRR starts from it.
    return load_robot(PAPER_ROBOT)


def description_from_parameters(params: RobotParameters) -> RobotDescription:
    """The description of the paper's 3-RRR with the numbers of ``params``.

    The inverse of :func:`to_robot_parameters`: the active and passive bars become every
    leg's two links, the base joints the legs' bases, the end-effector mass the payload, the
    joint friction the revolute drive's and the branch the working mode. Everything
    :class:`~model.parameters.RobotParameters` does not hold (the name, the workspace, the
    trajectory, the drive's torque limit and encoder) is ``model/robots/paper_3rrr.toml``'s.
    ``to_robot_parameters(description_from_parameters(params)) == params``, and
    ``description_from_parameters(RobotParameters())`` is ``load_robot("paper_3rrr")``.

    The result is not re-checked as a file is (:func:`load_robot`): ``params`` validated
    itself (positive lengths and masses, centres of mass on their links, chains that can
    meet), and a perturbed plant (:meth:`model.conditions.PlantCondition.plant_parameters`)
    keeps the paper's workspace box even where its legs reach it less comfortably.

    Parameters
    ----------
    params : RobotParameters
        The paper's robot's numbers (SI units, :mod:`model.parameters`).

    Returns
    -------
    RobotDescription
        A point end effector on three RRR legs, each actuated at its base joint; its
        ``source`` is the paper's file, or ``"RobotParameters(...) on <file>"`` when
        ``params`` differs from the file's numbers.

    Raises
    ------
    TypeError
        ``params`` is not a RobotParameters.
    """
    if not isinstance(params, RobotParameters):
        raise TypeError(f"params must be a RobotParameters, got {type(params).__name__}")
    paper = _paper_description()
    active = Link(
        length=params.active_link_length,
        mass=params.active_link_mass,
        com=params.active_link_com,  # type: ignore[arg-type]  # filled in by RobotParameters
        inertia=params.active_link_inertia,  # type: ignore[arg-type]
    )
    passive = Link(
        length=params.passive_link_length,
        mass=params.passive_link_mass,
        com=params.passive_link_com,  # type: ignore[arg-type]
        inertia=params.passive_link_inertia,  # type: ignore[arg-type]
    )
    joints = (Joint("R", True), Joint("R", False), Joint("R", False))
    legs = tuple(
        Leg(base=base, joints=joints, links=(active, passive)) for base in params.base_joints
    )
    drive = paper.revolute_drive
    assert drive is not None  # the paper's file drives its base joints
    described = dataclasses.replace(
        paper,
        legs=legs,
        working_mode=params.branch,
        payload=Payload(mass=params.end_effector_mass),
        revolute_drive=dataclasses.replace(
            drive,
            viscous=params.active_joint_friction,
            coulomb=params.active_joint_coulomb_friction,
            coulomb_velocity=params.coulomb_velocity_scale,
        ),
    )
    if described == paper:
        return paper
    return dataclasses.replace(described, source=f"{params!r} on {paper.source}")
