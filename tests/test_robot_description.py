"""Robot descriptions (model.description): the four robots load, and every mistake is refused.

Each refusal is planted in a copy of a shipped robot's parsed table and must come back as one
line naming the file and the key; the mobility, the actuation count and the reach are each
shown to fail on a planted description; hypothesis perturbs the four robots' numbers and keys
and every result either loads (and then satisfies the checks) or is that one-line ValueError.
"""

import copy
import json
import math
import re
import tempfile
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from model.description import (
    ROBOTS_FOLDER,
    RobotDescription,
    description_from_mapping,
    list_robots,
    load_robot,
    to_robot_parameters,
)
from model.description_reach import box_distance_range, leg_reach, swept_distance_range
from model.parameters import RobotParameters

ROOT = Path(__file__).resolve().parents[1]
FOUR = ("paper_3rrr", "five_bar", "3rpr", "3rrr_platform")
WHERE = "planted.toml"


def _raw(name: str) -> dict:
    return tomllib.loads((ROBOTS_FOLDER / f"{name}.toml").read_text(encoding="utf-8"))


def _refused(data: dict, *fragments: str) -> str:
    """Load ``data``; it must be refused with one line naming the file and each fragment."""
    with pytest.raises(ValueError) as caught:
        description_from_mapping(data, WHERE)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{WHERE}: "), message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return message


# --- the four robots ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, dof, mobility, actuated, redundant, legs",
    [
        ("paper_3rrr", 2, 2, 3, True, "RRR RRR RRR"),
        ("five_bar", 2, 2, 2, False, "RRR RRR"),
        ("3rpr", 3, 3, 3, False, "RPR RPR RPR"),
        ("3rrr_platform", 3, 3, 3, False, "RRR RRR RRR"),
    ],
)
def test_the_four_robots_load(name, dof, mobility, actuated, redundant, legs):
    robot = load_robot(name)
    assert name in list_robots() and robot.name == name
    assert (robot.dof, robot.mobility, robot.actuated_joint_count) == (dof, mobility, actuated)
    assert robot.is_redundant is redundant and robot.redundancy == actuated - dof
    assert " ".join(leg.topology for leg in robot.legs) == legs
    assert load_robot(ROBOTS_FOLDER / f"{name}.toml") == robot  # by path too


def test_the_paper_robot_is_robot_parameters_defaults():
    assert to_robot_parameters(load_robot("paper_3rrr")) == RobotParameters()


def test_the_paper_robots_trajectory_is_the_scenario_files():
    scenario = tomllib.loads((ROOT / "reports/config/scenarios.toml").read_text())["trajectory"]
    path = load_robot("paper_3rrr").trajectory
    assert path.start == tuple(scenario["start"])
    assert path.waypoints == tuple(tuple(p) for p in scenario["waypoints"])
    assert (path.segment_duration, path.hold_duration, path.profile) == (
        scenario["segment_duration"],
        scenario["hold_duration"],
        scenario["profile"],
    )


@pytest.mark.parametrize("name", ["five_bar", "3rpr", "3rrr_platform"])
def test_only_the_point_3rrr_converts_to_robot_parameters(name):
    with pytest.raises(NotImplementedError, match=name):
        to_robot_parameters(load_robot(name))


def test_a_3rrr_with_unlike_legs_does_not_convert():
    data = _raw("paper_3rrr")
    data["leg"][1]["link"][0]["mass"] = 1.5
    with pytest.raises(NotImplementedError, match=r"leg\[2\]"):
        to_robot_parameters(description_from_mapping(data, WHERE))


_NUMBER = re.compile(r"^\s*[a-z_]+\s*=\s*[-\[\d]")


def numbers_without_reason(text: str) -> list[str]:
    """Lines giving a number with no comment on them or on the line just above."""
    lines = text.splitlines()
    return [
        f"{k + 1}: {line}"
        for k, line in enumerate(lines)
        if _NUMBER.match(line) and "#" not in line and not lines[k - 1].lstrip().startswith("#")
    ]


@pytest.mark.parametrize("name", FOUR)
def test_every_number_of_a_robot_file_has_its_reason_beside_it(name):
    text = (ROBOTS_FOLDER / f"{name}.toml").read_text(encoding="utf-8")
    assert not numbers_without_reason(text), f"{name}.toml: numbers without a comment"


def test_a_number_without_a_reason_is_caught():
    text = "[link]\nmass = 1.0  # kg, ours\n# m, a uniform bar\ncom = 0.5\nlength = 1.0\n"
    assert numbers_without_reason(text) == ["5: length = 1.0"]


# --- refusals: keys, types, numbers ---------------------------------------------------------


def _set(data: dict, path: tuple, value) -> dict:
    data = copy.deepcopy(data)
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


_DELETE = object()
LINK = ("leg", 0, "link", 0)

REFUSALS = [
    # (robot, path, value, fragments of the message)
    ("paper_3rrr", (*LINK, "colour"), "red", ["leg[1].link[1].colour", "unknown key"]),
    ("paper_3rrr", ("robot", "extra"), 1, ["robot.extra", "unknown key"]),
    ("paper_3rrr", ("extra",), {}, ["extra", "unknown key"]),
    ("paper_3rrr", ("leg", 1, "link", 0, "mass"), _DELETE, ["leg[2].link[1].mass", "missing key"]),
    ("five_bar", ("workspace",), _DELETE, ["workspace", "missing key"]),
    ("3rpr", ("platform",), _DELETE, ["platform", "missing key"]),
    ("3rpr", ("leg", 2, "attachment"), _DELETE, ["leg[3].attachment", "missing key"]),
    ("3rpr", ("leg", 0, "link", 1, "stroke"), _DELETE, ["leg[1].link[2].stroke", "missing"]),
    ("paper_3rrr", ("robot", "end_effector"), 3, ["robot.end_effector", "string"]),
    ("paper_3rrr", ("robot", "end_effector"), "tool", ["robot.end_effector", "point, platform"]),
    ("paper_3rrr", (*LINK, "mass"), "1.0", ["leg[1].link[1].mass", "must be a number"]),
    ("paper_3rrr", (*LINK, "mass"), True, ["leg[1].link[1].mass", "bool"]),
    ("paper_3rrr", ("leg", 0, "joint", 0, "actuated"), 1, ["leg[1].joint[1].actuated", "true"]),
    ("paper_3rrr", ("leg", 0, "joint", 1, "type"), "S", ["leg[1].joint[2].type", "R, P"]),
    ("paper_3rrr", ("leg", 0, "base"), [0.1], ["leg[1].base", "two numbers"]),
    ("five_bar", ("drive", "R", "encoder_counts"), 4.5, ["drive.R.encoder_counts", "integer"]),
    ("five_bar", ("trajectory", "profile"), "linear", ["trajectory.profile", "quintic"]),
    ("paper_3rrr", (*LINK, "mass"), math.nan, ["leg[1].link[1].mass", "finite"]),
    ("paper_3rrr", (*LINK, "length"), math.inf, ["leg[1].link[1].length", "finite"]),
    ("paper_3rrr", ("leg", 2, "base"), [0.1, -math.inf], ["leg[3].base[2]", "finite"]),
    ("paper_3rrr", (*LINK, "mass"), 10**400, ["leg[1].link[1].mass", "too large"]),
    ("paper_3rrr", (*LINK, "length"), -0.244, ["leg[1].link[1].length", "positive"]),
    ("paper_3rrr", ("leg", 1, "link", 1, "mass"), -0.5, ["leg[2].link[2].mass", "positive"]),
    ("paper_3rrr", (*LINK, "inertia"), -1e-3, ["leg[1].link[1].inertia", "not negative"]),
    ("3rpr", ("platform", "inertia"), -1e-4, ["platform.inertia", "not negative"]),
    ("five_bar", ("drive", "R", "viscous"), -1.0, ["drive.R.viscous", "not negative"]),
    ("paper_3rrr", (*LINK, "com"), 0.3, ["leg[1].link[1].com", "off its link"]),
    ("paper_3rrr", (*LINK, "com"), -0.01, ["leg[1].link[1].com", "not negative"]),
    ("3rpr", ("leg", 1, "link", 1, "com"), 0.3, ["leg[2].link[2].com", "next joint"]),
    ("3rpr", ("leg", 0, "link", 1, "stroke"), [0.2, 0.1], ["leg[1].link[2].stroke", "min < max"]),
    ("3rpr", ("leg", 0, "link", 1, "length"), 0.15, ["leg[1].link[2].length", "cylinder"]),
    ("3rpr", ("workspace", "phi"), [-4.0, 0.2], ["workspace.phi", "[-pi, pi]"]),
    ("paper_3rrr", ("robot", "format"), 2, ["robot.format", "format 1"]),
    ("five_bar", ("platform",), {"mass": 1.0}, ["platform", "end_effector"]),
    ("five_bar", ("leg", 0, "attachment"), [0.0, 0.0], ["leg[1].attachment", "unknown key"]),
    ("five_bar", ("trajectory", "phi"), 0.0, ["trajectory.phi", "unknown key"]),
    ("five_bar", ("drive", "P"), _raw("3rpr")["drive"]["P"], ["drive.P", "no P joint"]),
    ("3rpr", ("drive", "P"), _DELETE, ["drive.P", "missing"]),
    ("3rpr", ("drive", "Q"), {}, ["drive.Q", "unknown key"]),
    ("five_bar", ("leg", 1, "base"), [0.06, 0.0], ["leg[2].base", "coincides with leg[1]"]),
    ("five_bar", ("trajectory", "waypoints", 1), [0.5, 0.3], ["trajectory.waypoints[2]", "box"]),
    ("3rpr", ("trajectory", "phi"), 0.5, ["trajectory.phi", "outside"]),
    ("paper_3rrr", ("robot", "working_mode"), [1, 1], ["robot.working_mode", "one per leg"]),
    ("paper_3rrr", ("robot", "working_mode", 0), 0, ["robot.working_mode[1]", "+1 or -1"]),
    ("3rpr", ("robot", "working_mode", 1), -1, ["robot.working_mode[2]", "one working mode"]),
    ("paper_3rrr", ("robot", "working_mode", 2), True, ["robot.working_mode[3]", "integer"]),
    ("five_bar", ("leg", 0, "joint", 2, "type"), "P", ["leg[1].joint[3].type", "R joint"]),
    ("five_bar", ("leg", 0, "link"), [], ["leg[1].link", "non-empty"]),
    ("five_bar", ("leg",), [], ["leg", "non-empty"]),
]


@pytest.mark.parametrize(
    "name, path, value, fragments", REFUSALS, ids=[" ".join(r[3]) for r in REFUSALS]
)
def test_a_mistake_is_refused_naming_the_key(name, path, value, fragments):
    _refused(_set(_raw(name), path, value), *fragments)


def test_a_leg_needs_one_link_between_each_two_joints():
    data = _raw("five_bar")
    data["leg"][0]["link"].pop()
    _refused(data, "leg[1].link", "1 links for 3 joints")


# --- the mechanism: mobility, actuation, reach ----------------------------------------------


def _with_extra_joint(data: dict, leg: int) -> dict:
    """A leg one R joint and one link longer (RRRR): the loop gains a degree of freedom."""
    data = copy.deepcopy(data)
    data["leg"][leg]["joint"].insert(1, {"type": "R", "actuated": False})
    data["leg"][leg]["link"].insert(1, dict(data["leg"][leg]["link"][0]))
    return data


def test_the_mobility_check_refuses_an_extra_joint():
    message = _refused(_with_extra_joint(_raw("five_bar"), 0), "leg", "mobility")
    assert "3 (6 - 1) - 2 x 6 = 3, expected 2" in message  # n = 6 bodies, j = 6 joints


def test_the_mobility_check_refuses_a_missing_joint_on_a_platform():
    data = _raw("3rpr")
    data["leg"][0]["joint"].pop(1)  # RPR -> RR
    data["leg"][0]["link"].pop(1)
    message = _refused(data, "leg", "mobility")
    assert "= 2, expected 3" in message and "x, y, phi" in message


def test_a_leg_type_of_the_right_mobility_but_unsupported_is_refused():
    data = _with_extra_joint(_raw("five_bar"), 0)  # RRRR and ...
    data["leg"][1]["joint"].pop(1)  # ... RR: M = 3 (5 - 1) - 2 x 5 = 2
    data["leg"][1]["link"].pop(1)
    _refused(data, "leg[1].joint", "RRRR leg is not supported")


def test_underactuation_is_refused():
    data = _set(_raw("five_bar"), ("leg", 1, "joint", 0, "actuated"), False)
    _refused(data, "leg", "underactuated: 1 actuated joints for 2 degrees of freedom")
    data = _set(_raw("3rpr"), ("leg", 2, "joint", 1, "actuated"), False)
    _refused(data, "underactuated: 2 actuated joints for 3")


def test_redundant_actuation_loads_and_is_reported():
    assert load_robot("paper_3rrr").is_redundant
    assert not load_robot("five_bar").is_redundant
    data = _set(_raw("five_bar"), ("leg", 0, "joint", 1, "actuated"), True)  # an elbow motor
    robot = description_from_mapping(data, WHERE)
    assert robot.is_redundant and robot.redundancy == 1 and robot.actuated_joint_count == 3


def test_a_leg_too_short_for_the_box_is_refused():
    data = _raw("five_bar")
    for link in data["leg"][0]["link"]:
        link["length"], link["com"] = 0.15, 0.075  # reach 0.30 m, the far corner 0.36 m
    _refused(data, "leg[1]", "cannot reach the workspace box", "[0, 0.3] m")


def test_the_inner_reach_is_checked_at_an_edges_nearest_point_not_only_the_corners():
    # Base below the box's middle: the nearest point is the bottom edge's midpoint, 0.26 m
    # away, where every corner is at least 0.2639 m: an inner reach of 0.261 m must fail.
    data = _raw("five_bar")
    data["leg"][0]["base"] = [0.135, 0.0]
    first, second = data["leg"][0]["link"]
    first.update(length=0.331, com=0.1)
    second.update(length=0.07, com=0.035)
    corners = [math.dist((0.135, 0.0), (x, y)) for x in (0.09, 0.18) for y in (0.26, 0.34)]
    assert min(corners) > 0.261 and max(corners) < 0.401
    _refused(data, "leg[1]", "cannot reach", "[0.26, ")


def test_a_stroke_too_short_for_the_box_is_refused():
    data = _raw("3rpr")
    data["leg"][1]["link"][1].update(stroke=[0.02, 0.15], length=0.2)  # |B - A| <= 0.37 m
    _refused(data, "leg[2]", "cannot reach", "cylinder + stroke")


def test_the_platforms_orientations_count_in_the_reach():
    # Leg 1's anchor 0.1 m from the centre, towards its base joint: within +-0.2 rad the leg
    # reaches the box, but turned round (phi = pi) it needs 0.50 m, past its 0.488 m.
    data = _set(_raw("3rrr_platform"), ("leg", 0, "attachment"), [-0.0866025, -0.05])
    assert description_from_mapping(data, WHERE).workspace.phi == (-0.2, 0.2)
    _refused(_set(data, ("workspace", "phi"), [-3.0, 3.0]), "leg[1]", "cannot reach")


def test_box_distance_range_matches_a_dense_grid():
    xs = [0.09 + 0.09 * k / 400 for k in range(401)]
    ys = [0.26 + 0.08 * k / 400 for k in range(401)]
    for anchor in [(0.135, 0.0), (-0.165, 0.126795), (0.12, 0.3), (0.5, 0.5)]:
        distances = [math.dist(anchor, (x, y)) for x in xs for y in ys]
        near, far = box_distance_range(anchor, (0.09, 0.18), (0.26, 0.34))
        # exact: no grid point nearer or farther, and the grid within its step of both
        assert near <= min(distances) + 1e-12 and far >= max(distances) - 1e-12
        assert near == pytest.approx(min(distances), abs=2.5e-4)
        assert far == pytest.approx(max(distances), abs=1e-12)  # a corner is on the grid


def test_swept_distance_range_matches_a_dense_grid():
    anchor, offset = (0.435, 0.126795), (0.0433013, -0.025)
    near, far = swept_distance_range(anchor, offset, (0.09, 0.18), (0.26, 0.34), (-0.2, 0.2))
    distances = []
    for k in range(201):
        phi = -0.2 + 0.4 * k / 200
        c, s = math.cos(phi), math.sin(phi)
        b = (c * offset[0] - s * offset[1], s * offset[0] + c * offset[1])
        for x in (0.09 + 0.09 * i / 60 for i in range(61)):
            for y in (0.26 + 0.08 * j / 60 for j in range(61)):
                distances.append(math.dist(anchor, (x + b[0], y + b[1])))
    assert near <= min(distances) + 1e-9 and far >= max(distances) - 1e-9
    assert near == pytest.approx(min(distances), abs=2e-4)
    assert far == pytest.approx(max(distances), abs=2e-4)


# --- files ----------------------------------------------------------------------------------


def test_a_file_that_is_not_a_description_is_refused(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\n")
    with pytest.raises(ValueError, match=r"bad\.toml: not valid TOML"):
        load_robot(bad)
    bad.write_bytes(b"\xff\xfe")
    with pytest.raises(ValueError, match="not UTF-8"):
        load_robot(bad)
    bad.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_robot(bad)
    with pytest.raises(ValueError, match="cannot read"):
        load_robot(tmp_path / "absent.toml")
    with pytest.raises(ValueError, match="unknown robot 'six_bar': the robots are 3rpr"):
        load_robot("six_bar")


# --- hypothesis: perturbed robots load or are refused in one line ---------------------------


def _leaves(node, path=()):
    """Every path into the nested tables and arrays, the root's children first."""
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, value in items:
        yield (*path, key)
        if isinstance(value, (dict, list)):
            yield from _leaves(value, (*path, key))


SPECIAL = [0, 0.0, -0.0, 1, -1, 1e-300, 1e300, -1e300, 10**30, 10**400, math.nan, math.inf,
           -math.inf, True, False, "0.1", "", [], {}, [0.1], [0.1, 0.2, 0.3],
           [[0.1, 0.2]]]  # fmt: skip


@st.composite
def perturbed_robots(draw):
    data = _raw(draw(st.sampled_from(FOUR)))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_leaves(data))
        path = draw(st.sampled_from(paths))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        value = parent[path[-1]]
        action = draw(st.sampled_from(["scale", "scale", "scale", "special", "delete", "add"]))
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if action == "scale" and number and abs(value) < 1e300:  # a special huge int stays
            parent[path[-1]] = value * draw(st.floats(-3.0, 3.0, allow_nan=False))
        elif action == "special":
            parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(SPECIAL)))
        elif action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif action == "add" and isinstance(value, dict):
            value[draw(st.sampled_from(["extra", "mass", "phi", "R", "P", "stroke"]))] = 0.5
    return data


def _check_outcome(load, where: str) -> RobotDescription | None:
    """Run ``load``: a robot that satisfies the checks, or one line starting ``where``."""
    try:
        robot = load()
    except ValueError as error:
        message = str(error)
        assert "\n" not in message and message.startswith(f"{where}: "), message
        return None
    assert robot.mobility == robot.dof and robot.actuated_joint_count >= robot.dof
    for leg in robot.legs:  # a loaded robot reaches its box: the corners at least
        low, high = leg_reach(leg)
        if leg.attachment is None:
            for x in robot.workspace.x:
                for y in robot.workspace.y:
                    assert low - 1e-9 <= math.dist(leg.base, (x, y)) <= high + 1e-9
    return robot


@settings(max_examples=300, deadline=None)
@given(perturbed_robots())
def test_a_perturbed_robot_loads_or_is_refused_in_one_line(data):
    _check_outcome(lambda: description_from_mapping(data, WHERE), WHERE)


def _toml(table: dict, prefix: str = "") -> list[str]:
    """A minimal TOML writer for the tables above (scalars, arrays, tables, arrays of tables)."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float) and not math.isfinite(v):
            return "nan" if math.isnan(v) else "inf" if v > 0 else "-inf"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        return "[" + ", ".join(value(x) for x in v) + "]"

    def is_tables(v) -> bool:
        return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)

    lines = [
        f"{k} = {value(v)}" for k, v in table.items() if not (isinstance(v, dict) or is_tables(v))
    ]
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            lines += [f"[{name}]", *_toml(v, f"{name}.")]
        elif is_tables(v):
            for item in v:
                lines += [f"[[{name}]]", *_toml(item, f"{name}.")]
    return lines


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(perturbed_robots())
def test_a_perturbed_robot_file_loads_or_is_refused_naming_it(data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "perturbed.toml"
        path.write_text("\n".join(_toml(data)) + "\n", encoding="utf-8")
        _check_outcome(lambda: load_robot(path), str(path))


def test_the_toml_writer_round_trips_a_robot():
    for name in FOUR:
        assert tomllib.loads("\n".join(_toml(_raw(name)))) == _raw(name)


# --- the search box of the joints' gains ([gains]) ------------------------------------------


def test_every_robot_has_a_gain_box_in_its_actuators_units():
    for name in FOUR:
        robot = load_robot(name)
        box = robot.gain_box
        assert box is not None, name
        kinds = {j.joint_type for leg in robot.legs for j in leg.joints if j.actuated}
        assert {box.joint_type} == kinds
        for low, high in (box.p, box.d, box.o):
            assert 0.0 <= low < high < math.inf
        expected = ("1/m", "s/m", "N") if box.joint_type == "P" else ("1/rad", "s/rad", "N m")
        assert tuple(box.units.values()) == expected


def test_the_paper_robots_gain_box_is_the_scenario_files_table_2():
    from reports.config.scenarios import load_config

    _, tuning = load_config()
    box = load_robot("paper_3rrr").gain_box
    assert box.p == box.d == box.o == tuning.bounds == (0.01, 50.0)


def test_a_drive_limited_gain_box_stops_at_the_drives_limit():
    for name in ("five_bar", "3rrr_platform"):
        robot = load_robot(name)
        assert robot.gain_box.o[1] == robot.revolute_drive.torque_limit
    rpr = load_robot("3rpr")
    assert rpr.gain_box.o[1] == rpr.prismatic_drive.force_limit


@pytest.mark.parametrize(
    "gains, fragments",
    [
        ({"p": [0.01, 50.0], "d": [0.01, 50.0], "o": [0.01, 1.3], "q": [0.0, 1.0]},
         ("gains.q", "unknown key", "known here: d, o, p")),
        ({"p": [0.01, 50.0], "d": [0.01, 50.0]}, ("gains.o", "missing key")),
        ({"p": [0.01, math.nan], "d": [0.01, 50.0], "o": [0.01, 1.3]},
         ("gains.p[2]", "must be finite")),
        ({"p": [0.01, 50.0], "d": [-math.inf, 50.0], "o": [0.01, 1.3]},
         ("gains.d[1]", "must be finite")),
        ({"p": [0.01, 50.0], "d": [0.01, 50.0], "o": [1.3, 0.01]},
         ("gains.o", "min < max")),
        ({"p": [5.0, 5.0], "d": [0.01, 50.0], "o": [0.01, 1.3]}, ("gains.p", "min < max")),
        ({"p": [-1.0, 50.0], "d": [0.01, 50.0], "o": [0.01, 1.3]},
         ("gains.p[1]", "not negative")),
        ({"p": [0.01, 50.0, 60.0], "d": [0.01, 50.0], "o": [0.01, 1.3]},
         ("gains.p", "two numbers")),
        ({"p": "wide", "d": [0.01, 50.0], "o": [0.01, 1.3]}, ("gains.p", "two numbers")),
        ([1, 2], ("gains", "must be a table")),
    ],
)  # fmt: skip
def test_a_bad_gain_box_is_refused_naming_the_key(gains, fragments):
    data = _raw("five_bar")
    data["gains"] = gains
    _refused(data, *fragments)


def test_a_robot_without_a_gain_box_loads_without_one():
    data = _raw("five_bar")
    del data["gains"]
    assert description_from_mapping(data, WHERE).gain_box is None


def test_a_gain_box_for_mixed_actuators_is_refused():
    data = _raw("3rpr")
    data["leg"][0]["joint"][0]["actuated"] = True  # the trunnion R joint too: 4 actuators
    data["leg"][0]["joint"][1]["actuated"] = False  # and not its screw: R and P actuated
    data["drive"]["R"] = _raw("five_bar")["drive"]["R"]
    _refused(data, "gains", "types P, R", "mixes their units")
