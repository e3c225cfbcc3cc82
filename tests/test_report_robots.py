"""The report's section 'Other robots': the analysis, the ``it2rrr robots`` stage, the page.

Every described robot's parallel margin (the builder's Jacobian, or its ``parallel_margin``)
must equal the margin of the actuation wrenches drawn from the legs' geometry alone; the NaN
of the grid must be exactly where a leg's distance to its end falls outside its reach; the
legs drawn must close on the pose; the moving mass must be the TOML file's masses summed.
"""

from __future__ import annotations

import json
import math
import sys
import tomllib

import numpy as np
import pytest

from model.builder import build_robot
from model.description import ROBOTS_FOLDER, list_robots, load_robot
from reports.analyses.robot_geometry import (
    leg_joints,
    margin_grid,
    margins_at,
    platform_anchors,
    trajectory_poses,
    unit_row_margin,
)
from reports.analyses.robot_records import robots_record
from reports.analyses.robots import ik_agreement, pinocchio_agreement, survey_robot
from reports.files.io import write_json_atomic
from reports.verify.pinocchio_described import sample_poses

#: A point robot and a platform robot, the two the slower tests survey.
SURVEYED = ("paper_3rrr", "3rpr")
#: Few grid points and states: the tests check the machinery, the stage measures.
POINTS, STATES, IK_POSES = 15, 3, 2


@pytest.fixture(scope="module")
def surveys():
    return {
        name: survey_robot(name, points=POINTS, n_states=STATES, ik_poses=IK_POSES)
        for name in SURVEYED
    }


def _reaches(description, pose) -> bool:
    """Whether every leg reaches its end at ``pose``, from the TOML's lengths alone."""
    if description.end_effector == "platform":
        ends = platform_anchors(description, np.asarray(pose))
    else:
        ends = [np.asarray(pose[:2])] * len(description.legs)
    for leg, end in zip(description.legs, ends, strict=True):
        distance = math.dist(leg.base, end)
        first, second = leg.links
        if leg.topology == "RRR":
            low, high = abs(first.length - second.length), first.length + second.length
        else:
            low, high = (first.length + s for s in second.stroke)
        if not low <= distance <= high:
            return False
    return True


def _wrench_margin(robot, pose) -> float:
    """The parallel margin from the drawn legs: each actuator's force line through its end.

    A base-driven RRR leg pushes along its distal link (a two-force member between two
    passive joints), an RPR leg along itself; a platform's row adds the force's moment about
    the pose's origin divided by the characteristic length.
    """
    rows = []
    for joints in leg_joints(robot, pose):
        _, middle, end = joints
        direction = (end - middle) / np.linalg.norm(end - middle)
        if robot.description.end_effector == "platform":
            arm = end - pose[:2]
            moment = arm[0] * direction[1] - arm[1] * direction[0]
            rows.append([*direction, moment / robot.characteristic_length])
        else:
            rows.append(direction)
    unit = np.array(rows)
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    return math.sqrt(max(float(np.linalg.det(unit.T @ unit)), 0.0))


@pytest.mark.parametrize("name", list_robots())
def test_the_parallel_margin_is_the_actuation_wrenches(name):
    description = load_robot(name)
    robot = build_robot(description)
    for pose in sample_poses(description, 6, seed=7):
        serial, parallel = margins_at(robot, pose)
        assert 0.0 < serial <= 1.0
        assert parallel == pytest.approx(_wrench_margin(robot, pose), abs=1e-12)


@pytest.mark.parametrize("name", list_robots())
def test_the_legs_drawn_close_on_the_pose(name):
    description = load_robot(name)
    robot = build_robot(description)
    pose = trajectory_poses(description)[0]
    ends = (
        platform_anchors(description, pose)
        if description.end_effector == "platform"
        else [pose[:2]] * len(description.legs)
    )
    for leg, (base, middle, end), target in zip(
        description.legs, leg_joints(robot, pose), ends, strict=True
    ):
        np.testing.assert_allclose(base, leg.base, atol=0.0)
        assert math.dist(base, middle) == pytest.approx(leg.links[0].length, abs=1e-12)
        np.testing.assert_allclose(end, target, atol=1e-12)
        if leg.topology == "RRR":
            assert math.dist(middle, end) == pytest.approx(leg.links[1].length, abs=1e-12)
        else:
            travel = math.dist(middle, end)
            assert leg.links[1].stroke[0] <= travel <= leg.links[1].stroke[1]


@pytest.mark.parametrize("name", SURVEYED)
def test_the_grid_is_nan_exactly_out_of_reach(surveys, name):
    survey = surveys[name]
    d = survey.description
    for grid in (survey.overview, survey.zoom):
        assert grid.margin.shape == (POINTS, POINTS)
        for j, y in enumerate(grid.y):
            for i, x in enumerate(grid.x):
                pose = [x, y] + ([grid.phi] if grid.phi is not None else [])
                value = grid.margin[j, i]
                if _reaches(d, pose):
                    assert np.isfinite(value) and value >= 0.0, (x, y)
                else:
                    assert np.isnan(value), (x, y)
    assert np.isnan(survey.overview.margin).any(), "the overview reaches past every leg's reach"
    assert np.isfinite(survey.overview.margin).any()
    box = d.workspace
    inside = np.logical_and.outer(
        (survey.zoom.y >= box.y[0]) & (survey.zoom.y <= box.y[1]),
        (survey.zoom.x >= box.x[0]) & (survey.zoom.x <= box.x[1]),
    )
    assert inside.any() and np.all(np.isfinite(survey.zoom.margin[inside]))
    assert survey.box_margin_min == pytest.approx(float(np.min(survey.zoom.margin[inside])))


@pytest.mark.parametrize("name", SURVEYED)
def test_the_margin_along_the_task_is_positive(surveys, name):
    survey = surveys[name]
    spec = survey.description.trajectory
    assert survey.path.shape[1] == survey.description.dof
    np.testing.assert_allclose(survey.path[0, :2], spec.start)
    np.testing.assert_allclose(survey.path[-1, :2], spec.waypoints[-1])
    assert np.all(survey.path_parallel_margin > 0.0)
    assert np.all(survey.path_serial_margin > 0.0)


@pytest.mark.parametrize("name", SURVEYED)
def test_the_facts_are_the_descriptions(surveys, name):
    facts = surveys[name].facts
    raw = tomllib.loads((ROBOTS_FOLDER / f"{name}.toml").read_text(encoding="utf-8"))
    masses = [link["mass"] for leg in raw["leg"] for link in leg["link"]]
    masses += [raw.get("platform", {}).get("mass", 0.0), raw.get("payload", {}).get("mass", 0.0)]
    actuated = sum(j["actuated"] for leg in raw["leg"] for j in leg["joint"])
    dof = 3 if raw["robot"]["end_effector"] == "platform" else 2
    assert facts["moving_mass_kg"] == pytest.approx(sum(masses))
    assert (facts["legs"], facts["actuators"], facts["dof"]) == (len(raw["leg"]), actuated, dof)
    assert facts["redundancy"] == actuated - dof
    assert facts["ik_branches"] == len(build_robot(load_robot(name)).branches)


def test_the_record_is_valid_json_with_a_row_and_a_figure_per_robot(surveys, tmp_path):
    record = robots_record(list(surveys.values()), points=POINTS)
    path = write_json_atomic(tmp_path / "robots.json", record)  # strict JSON: no NaN
    back = json.loads(path.read_text())
    assert [r["name"] for r in back["robots"]] == list(SURVEYED)
    assert [row["robot"] for row in back["tables"]["robots"]["rows"]] == list(SURVEYED)
    assert [f["id"] for f in back["figures"]] == [f"robots_{n}" for n in SURVEYED]
    for robot in back["robots"]:
        assert robot["trajectory"]["parallel_margin_min"] > 0.0
        assert 0.0 < robot["overview"]["reachable_share"] < 1.0
        assert robot["ik"]["agrees"] is True and robot["ik"]["branches"] >= 1
    assert back["agrees"] is True


def test_a_grid_needs_two_points_and_the_right_orientation():
    robot = build_robot(load_robot("3rpr"))
    with pytest.raises(ValueError, match="points=1"):
        margin_grid(robot, (0.1, 0.2), (0.2, 0.3), 1, 0.0)
    with pytest.raises(ValueError, match="give phi"):
        margin_grid(robot, (0.1, 0.2), (0.2, 0.3), 3)
    with pytest.raises(ValueError, match="phi must be None"):
        margin_grid(build_robot(load_robot("five_bar")), (0.1, 0.2), (0.2, 0.3), 3, 0.0)
    assert math.isnan(unit_row_margin(np.array([[1.0, 0.0], [0.0, 0.0]])))


def test_without_pinocchio_or_scipy_the_checks_say_they_did_not_run(monkeypatch):
    description = load_robot("five_bar")
    monkeypatch.setitem(sys.modules, "pinocchio", None)  # as if not installed
    monkeypatch.setitem(sys.modules, "scipy.optimize", None)
    pin = pinocchio_agreement(description, n_states=2)
    ik = ik_agreement(description, n_poses=2)
    assert pin["ran"] is False and "pinocchio" in pin["reason"]
    assert "worst_relative_error" not in pin
    assert ik["ran"] is False and "scipy" in ik["reason"] and "worst_error" not in ik


def test_the_stage_writes_its_record_and_figures_and_the_page_shows_them(tmp_path, capsys):
    from reports.cli import main
    from reports.page.sections import robots_html

    out = tmp_path / "build" / "robots.json"
    argv = ["robots", "--out", str(out), "--states", "2", "--grid", "7", "--no-tuning"]
    assert main([*argv, "--robot", "five_bar", "--robot", "3rrr_platform"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("robots: five_bar, 3rrr_platform: ") and " s\n" in printed
    record = json.loads(out.read_text())
    assert record["grid_points"] == 7 and record["wall_time_s"] > 0.0
    for entry in record["figures"]:
        assert (out.parent / "figures" / entry["file"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    html = robots_html(out.parent)
    assert "id='table-robots'" in html
    for name in ("five_bar", "3rrr_platform"):
        assert f"id='fig-robots_{name}'" in html and f"<td>{name}</td>" in html
    assert "were not tuned on these robots (ran: false: --no-tuning)" in html
    assert record["tuning"] == {**record["tuning"], "ran": False, "rows": []}
    assert "it2rrr robots" in robots_html(tmp_path / "elsewhere")  # no record: says how


def test_the_stage_refuses_a_one_point_grid(tmp_path, capsys):
    from reports.cli import main

    with pytest.raises(SystemExit) as exit:
        main(["robots", "--out", str(tmp_path / "robots.json"), "--grid", "1"])
    assert exit.value.code == 2 and "at least 2 points" in capsys.readouterr().err
    assert not (tmp_path / "robots.json").exists()
