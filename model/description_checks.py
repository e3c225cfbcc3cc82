"""Reading a robot description strictly, and the checks of its mechanism.

:func:`read_description` turns a parsed TOML table into a
:class:`~model.description.RobotDescription` (the format is documented in
:mod:`model.description`, its keys, units and signs are :data:`FIELDS`), refusing the first
mistake with a one-line ``ValueError`` ``"{file}: {key}: {reason}"``, the key dotted with
indices from 1 (``leg[2].link[1].com``). The reach is checked by :mod:`model.description_reach`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

from model.description import (
    COORDINATES,
    FORMAT,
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
from model.description_reach import box_distance_range, leg_reach, swept_distance_range
from model.trajectory import PROFILES

__all__ = ["FIELDS", "SUPPORTED_LEGS", "read_description", "read_toml"]

#: The leg types whose reach is checked (and so the only ones a description may have).
SUPPORTED_LEGS = ("RRR", "RPR")

Point = tuple[float, float]
Interval = tuple[float, float]

# A field is (kind, unit, sign): kind "real", "point" [x, y], "points" [[x, y], ...],
# "interval" [min, max], "int", "ints", "str", "bool", "tables" ([[...]]) or a tuple of the
# strings allowed; sign "+" refuses <= 0, "0+" refuses < 0 (for a point or an interval, each
# number).
#: Every table's keys: ``{table: {key: (kind, unit, sign)}}``; a table's name ending in
#: ``+platform`` lists the keys a platform end effector adds.
FIELDS: dict[str, dict[str, tuple[Any, str, str]]] = {
    "robot": {"format": ("int", "", "+"), "name": ("str", "", ""),
              "description": ("str", "", ""), "end_effector": (tuple(COORDINATES), "", ""),
              "working_mode": ("ints", "", "")},
    "leg": {"base": ("point", "m", ""), "joint": ("tables", "", ""), "link": ("tables", "", "")},
    "leg+platform": {"attachment": ("point", "m", "")},
    "joint": {"type": (("R", "P"), "", ""), "actuated": ("bool", "", "")},
    "link": {"length": ("real", "m", "+"), "mass": ("real", "kg", "+"), "com": ("real", "m", "0+"),
             "inertia": ("real", "kg m^2", "0+")},
    "rod": {"stroke": ("interval", "m", "0+")},
    "platform": {"mass": ("real", "kg", "+"), "inertia": ("real", "kg m^2", "0+"),
                 "com": ("point", "m", "")},
    "payload": {"mass": ("real", "kg", "0+")},
    "payload+platform": {"position": ("point", "m", "")},
    "workspace": {"x": ("interval", "m", ""), "y": ("interval", "m", "")},
    "workspace+platform": {"phi": ("interval", "rad", "")},
    "trajectory": {"start": ("point", "m", ""), "waypoints": ("points", "m", ""),
                   "segment_duration": ("real", "s", "+"), "hold_duration": ("real", "s", "0+"),
                   "profile": (tuple(PROFILES), "", "")},
    "trajectory+platform": {"phi": ("real", "rad", "")},
    "drive.R": {"torque_limit": ("real", "N m", "+"), "viscous": ("real", "N m s/rad", "0+"),
                "coulomb": ("real", "N m", "0+"), "coulomb_velocity": ("real", "rad/s", "+"),
                "encoder_counts": ("int", "", "+")},
    "drive.P": {"force_limit": ("real", "N", "+"), "viscous": ("real", "N s/m", "0+"),
                "coulomb": ("real", "N", "0+"), "coulomb_velocity": ("real", "m/s", "+"),
                "scale_resolution": ("real", "m per count", "+")},
    "gains": {"p": ("interval", "1/rad or 1/m", "0+"), "d": ("interval", "s/rad or s/m", "0+"),
              "o": ("interval", "N m or N", "0+")},
}  # fmt: skip


_TABLE = ("table", "", "")


def _refuse(where: str, path: str, reason: str) -> ValueError:
    return ValueError(" ".join(f"{where}: {path}: {reason}".split()))


def _show(value: object) -> str:
    """A value for a message: its type and its repr cut at 40 characters."""
    return f"{type(value).__name__} {value!r:.40}"


def _real(value: object, where: str, path: str, unit: str, sign: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _refuse(where, path, f"must be a number ({unit}), got {_show(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise _refuse(where, path, "the integer is too large for a float") from None
    if not math.isfinite(number):
        raise _refuse(where, path, f"must be finite, got {number!r}")
    if (sign == "+" and number <= 0.0) or (sign == "0+" and number < 0.0):
        which = "positive" if sign == "+" else "not negative"
        raise _refuse(where, path, f"must be {which}, got {number!r} {unit}")
    return number


def _value(field: tuple[Any, str, str], value: object, where: str, path: str) -> Any:
    """Read one value of the kind ``field`` gives, or refuse it naming ``path``."""
    kind, unit, sign = field
    if kind == "real":
        return _real(value, where, path, unit, sign)
    if kind in ("point", "interval"):
        if not isinstance(value, list) or len(value) != 2:
            raise _refuse(where, path, f"must be two numbers [a, b] ({unit}), got {_show(value)}")
        pair = tuple(_real(v, where, f"{path}[{k}]", unit, sign) for k, v in enumerate(value, 1))
        if kind == "interval" and not pair[0] < pair[1]:
            raise _refuse(where, path, f"must be [min, max] with min < max, got {list(pair)}")
        return pair
    if kind in ("points", "ints", "tables"):
        if not isinstance(value, list) or not value:
            raise _refuse(where, path, f"must be a non-empty array, got {_show(value)}")
        item = {"points": ("point", unit, sign), "ints": ("int", "", ""), "tables": _TABLE}
        return tuple(_value(item[kind], v, where, f"{path}[{k}]") for k, v in enumerate(value, 1))
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise _refuse(where, path, f"must be an integer, got {_show(value)}")
        if sign == "+" and value <= 0:
            raise _refuse(where, path, f"must be positive, got {value!r:.40}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise _refuse(where, path, f"must be true or false, got {_show(value)}")
        return value
    if kind == "table":
        if not isinstance(value, dict):
            raise _refuse(where, path, f"must be a table, got {_show(value)}")
        return value
    if not isinstance(value, str) or not value.strip() or "\n" in value:
        raise _refuse(where, path, f"must be a non-empty one-line string, got {_show(value)}")
    if kind != "str" and value not in kind:
        raise _refuse(where, path, f"must be one of {', '.join(kind)}, got {value!r:.40}")
    return value


def _read(value: object, where: str, path: str, *tables: str) -> dict[str, Any]:
    """The table at ``path`` read by the fields of ``tables`` (of :data:`FIELDS`), all required."""
    table = _value(_TABLE, value, where, path)
    fields = {key: field for name in tables for key, field in FIELDS[name].items()}
    for key in fields:
        if key not in table:
            raise _refuse(where, f"{path}.{key}", "missing key")
    for key in table:
        if key not in fields:
            known = ", ".join(sorted(fields))
            raise _refuse(where, f"{path}.{key}", f"unknown key (known here: {known})")
    return {key: _value(field, table[key], where, f"{path}.{key}") for key, field in fields.items()}


def read_toml(path: Path) -> dict[str, Any]:
    """Read a TOML file, every failure a one-line ``ValueError`` naming it.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    dict
        What ``tomllib`` parsed.
    """
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as error:
        raise ValueError(f"{path}: cannot read the robot description: {error.strerror}") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not UTF-8 text: {error.reason} at byte {error.start}") from None
    try:
        return tomllib.loads(text)
    except ValueError as error:  # TOMLDecodeError, and int()'s digit limit
        raise ValueError(" ".join(f"{path}: not valid TOML: {error}".split())) from None
    except RecursionError:
        raise ValueError(f"{path}: not valid TOML: arrays or tables nested too deeply") from None


def _leg(value: object, where: str, path: str, platform: bool) -> Leg:
    leg = _read(value, where, path, "leg", *(("leg+platform",) * platform))
    joints = []
    for k, table in enumerate(leg["joint"], start=1):
        joint = _read(table, where, f"{path}.joint[{k}]", "joint")
        joints.append(Joint(joint_type=joint["type"], actuated=joint["actuated"]))
    if len(joints) < 2 or len(leg["link"]) != len(joints) - 1:
        raise _refuse(
            where,
            f"{path}.link",
            f"{len(leg['link'])} links for {len(joints)} joints: "
            "a leg has at least two joints and one link between each two",
        )
    if joints[-1].joint_type != "R":
        raise _refuse(
            where,
            f"{path}.joint[{len(joints)}].type",
            "the last joint, at the end effector, must be an R joint",
        )
    links = []
    for k, table in enumerate(leg["link"], start=1):
        rod = joints[k - 1].joint_type == "P"
        link = Link(**_read(table, where, f"{path}.link[{k}]", "link", *(("rod",) if rod else ())))
        if link.com > link.length:
            start = "the next joint" if rod else "its joint"
            raise _refuse(
                where,
                f"{path}.link[{k}].com",
                f"{link.com!r} m from {start} lies off "
                f"its link of length {link.length!r} m: it must be in [0, length]",
            )
        links.append(link)
    return Leg(leg["base"], tuple(joints), tuple(links), leg.get("attachment"))


def read_description(data: dict[str, Any], where: str) -> RobotDescription:
    """Check a parsed description and build it (the reader behind ``load_robot``).

    Parameters
    ----------
    data : dict
        The parsed file: the tables of :mod:`model.description`'s format.
    where : str
        The file (or any label), the start of every message.

    Returns
    -------
    RobotDescription
        The robot, every check passed.
    """
    data = _value(_TABLE, data, where, "(file)")
    if "robot" not in data:
        raise _refuse(where, "robot", "missing key")
    robot = _read(data["robot"], where, "robot", "robot")
    if robot["format"] != FORMAT:
        raise _refuse(
            where, "robot.format", f"this loader reads format {FORMAT}, not {robot['format']}"
        )
    platform = robot["end_effector"] == "platform"
    if not platform and "platform" in data:
        raise _refuse(where, "platform", 'only a robot with end_effector = "platform" has one')
    required = {"robot", "leg", "workspace", "trajectory", "drive", *(["platform"] * platform)}
    optional = {"payload", "gains"}
    missing, unknown = sorted(required - set(data)), sorted(set(data) - required - optional)
    if missing:
        raise _refuse(where, missing[0], "missing key")
    if unknown:
        known = ", ".join(sorted(required | optional))
        raise _refuse(where, unknown[0], f"unknown key (known here: {known})")
    drive = _value(_TABLE, data["drive"], where, "drive")
    unknown = sorted(set(drive) - {"R", "P"})
    if unknown:
        raise _refuse(where, f"drive.{unknown[0]}", "unknown key (known here: P, R)")

    def read(name: str) -> dict[str, Any]:
        """The top-level table ``name``, with the keys a platform adds."""
        more = (f"{name}+platform",) if platform and f"{name}+platform" in FIELDS else ()
        return _read(data[name], where, name, name, *more)

    workspace = read("workspace")
    if platform and not -math.pi <= workspace["phi"][0] < workspace["phi"][1] <= math.pi:
        raise _refuse(
            where, "workspace.phi", f"{list(workspace['phi'])} rad must lie within [-pi, pi]"
        )
    legs = _value(("tables", "", ""), data["leg"], where, "leg")
    description = RobotDescription(
        name=robot["name"],
        description=robot["description"],
        end_effector=robot["end_effector"],
        legs=tuple(_leg(table, where, f"leg[{k}]", platform) for k, table in enumerate(legs, 1)),
        working_mode=robot["working_mode"],
        workspace=Workspace(**workspace),
        trajectory=Trajectory(**read("trajectory")),
        platform=Platform(**read("platform")) if platform else None,
        payload=Payload(**read("payload")) if "payload" in data else None,
        revolute_drive=RevoluteDrive(**_read(drive["R"], where, "drive.R", "drive.R"))
        if "R" in drive
        else None,
        prismatic_drive=PrismaticDrive(**_read(drive["P"], where, "drive.P", "drive.P"))
        if "P" in drive
        else None,
        source=where,
    )
    _check_mechanism(description)
    _check_reach(description)
    if "gains" in data:
        description = dataclasses.replace(description, gain_box=_gain_box(data, description))
    return description


def _gain_box(data: dict[str, Any], robot: RobotDescription) -> GainBox:
    """The ``[gains]`` table: one box per gain kind, in the units of the actuated joints."""
    where = robot.source
    kinds = sorted({j.joint_type for leg in robot.legs for j in leg.joints if j.actuated})
    if len(kinds) != 1:
        raise _refuse(
            where, "gains", f"actuated joints of types {', '.join(kinds)}: one box per gain "
            "kind mixes their units (1/rad and 1/m), so such a robot has no [gains] table",
        )  # fmt: skip
    return GainBox(**_read(data["gains"], where, "gains", "gains"), joint_type=kinds[0])


def _check_mechanism(robot: RobotDescription) -> None:
    """Mobility, leg types, rods, working mode, actuation, drives and distinct anchors."""
    where, legs = robot.source, robot.legs
    if len(legs) < 2:
        raise _refuse(where, "leg", f"{len(legs)} leg: a parallel robot has at least two")
    if robot.mobility != robot.dof:
        n, j = robot.body_count, robot.joint_count
        raise _refuse(
            where,
            "leg",
            f"the mechanism's mobility M = 3 (n - 1) - 2 j = 3 ({n} - 1) "
            f"- 2 x {j} = {robot.mobility}, expected {robot.dof} (the "
            f"{robot.end_effector}'s coordinates {', '.join(robot.coordinates)})",
        )
    for k, leg in enumerate(legs, start=1):
        if leg.topology not in SUPPORTED_LEGS:
            raise _refuse(
                where,
                f"leg[{k}].joint",
                f"an {leg.topology} leg is not supported (supported: {', '.join(SUPPORTED_LEGS)})",
            )
        if leg.topology == "RPR":
            cylinder, rod = leg.links
            low, high = rod.stroke  # type: ignore[misc]
            if not high <= rod.length <= cylinder.length + low:
                raise _refuse(
                    where,
                    f"leg[{k}].link[2].length",
                    f"the rod of {rod.length!r} m "
                    f"must be at least the stroke's max {high!r} m (to stay in the "
                    f"cylinder) and at most the cylinder's length plus the stroke's "
                    f"min {cylinder.length + low!r} m (to clear the base joint)",
                )
    if len(robot.working_mode) != len(legs):
        raise _refuse(
            where,
            "robot.working_mode",
            f"{len(robot.working_mode)} entries for {len(legs)} legs: one per leg",
        )
    for k, (leg, mode) in enumerate(zip(legs, robot.working_mode, strict=True), start=1):
        allowed = (1, -1) if leg.topology == "RRR" else (1,)
        if mode not in allowed:
            what = "an elbow sign, +1 or -1" if len(allowed) == 2 else "+1, its one working mode"
            raise _refuse(
                where,
                f"robot.working_mode[{k}]",
                f"{mode} does not match leg[{k}] ({leg.topology}): it takes {what}",
            )
    if robot.actuated_joint_count < robot.dof:
        raise _refuse(
            where,
            "leg",
            f"underactuated: {robot.actuated_joint_count} actuated "
            f"joints for {robot.dof} degrees of freedom",
        )
    actuated = {joint.joint_type for leg in legs for joint in leg.joints if joint.actuated}
    for kind, drive in (("R", robot.revolute_drive), ("P", robot.prismatic_drive)):
        if kind in actuated and drive is None:
            raise _refuse(where, f"drive.{kind}", f"missing key: an actuated {kind} joint needs it")
        if kind not in actuated and drive is not None:
            raise _refuse(where, f"drive.{kind}", f"no {kind} joint is actuated: remove this drive")
    for name, points in (
        ("base", [leg.base for leg in legs]),
        ("attachment", [leg.attachment for leg in legs]),
    ):
        for k, point in enumerate(points, start=1):
            for i in range(1, k):
                if point is not None and math.dist(point, points[i - 1]) <= 1e-9:
                    raise _refuse(
                        where,
                        f"leg[{k}].{name}",
                        f"{list(point)} m coincides with "
                        f"leg[{i}].{name}: the legs' anchors must be distinct",
                    )


def _check_reach(robot: RobotDescription) -> None:
    """Every leg reaches every pose of the box; the trajectory lies in it."""
    where, box = robot.source, robot.workspace
    for k, leg in enumerate(robot.legs, start=1):
        low, high = leg_reach(leg)
        if leg.attachment is None:
            near, far = box_distance_range(leg.base, box.x, box.y)
        else:
            near, far = swept_distance_range(leg.base, leg.attachment, box.x, box.y, box.phi)  # type: ignore[arg-type]
        if not (low <= near and far <= high):  # written so that a NaN is refused too
            formula = "L1 + L2 and |L1 - L2|" if leg.topology == "RRR" else "cylinder + stroke"
            raise _refuse(
                where,
                f"leg[{k}]",
                f"cannot reach the workspace box: the distance from "
                f"its base to its last joint runs over [{near:.6g}, {far:.6g}] m on the "
                f"box, outside its reach [{low:.6g}, {high:.6g}] m ({formula})",
            )
    path = robot.trajectory
    for key, point in (
        ("start", path.start),
        *((f"waypoints[{k}]", p) for k, p in enumerate(path.waypoints, 1)),
    ):
        if not (box.x[0] <= point[0] <= box.x[1] and box.y[0] <= point[1] <= box.y[1]):
            raise _refuse(
                where,
                f"trajectory.{key}",
                f"{list(point)} m lies outside the workspace "
                f"box x = {list(box.x)}, y = {list(box.y)} m",
            )
    if path.phi is not None and box.phi is not None and not box.phi[0] <= path.phi <= box.phi[1]:
        raise _refuse(
            where,
            "trajectory.phi",
            f"{path.phi!r} rad lies outside the workspace's phi = {list(box.phi)} rad",
        )
