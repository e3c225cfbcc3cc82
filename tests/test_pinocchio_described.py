"""Every described robot against Pinocchio (reports.verify.pinocchio_described).

The four shipped robots and planted variants (a payload, a moved centre of mass, an
elbow-driven leg, a redundant fourth leg): Pinocchio's constrained dynamics, built from the
description alone, must give the builder's accelerations and task-space mass matrix on 100
seeded states each, and a changed mass or geometry must be caught. The closed-form inverse
kinematics of every branch must equal a numerical solve.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib

import pytest

from model.description import ROBOTS_FOLDER, description_from_mapping, list_robots, load_robot

pytest.importorskip("pinocchio")

from reports.verify.pinocchio_described import (  # noqa: E402
    AGREEMENT_TOLERANCE,
    IK_TOLERANCE,
    crosscheck_described,
    ik_crosscheck,
    sample_poses,
)


def _planted(name: str, change) -> object:
    data = tomllib.loads((ROBOTS_FOLDER / f"{name}.toml").read_text(encoding="utf-8"))
    change(data)
    return description_from_mapping(data, f"planted {name}.toml")


def _payload_and_com(data: dict) -> None:
    data["payload"] = {"mass": 0.3, "position": [0.01, -0.02]}
    data["platform"]["com"] = [0.005, 0.01]
    data["robot"]["working_mode"] = [1, -1, 1]


def _elbow_driven(data: dict) -> None:
    data["leg"][1]["joint"][0]["actuated"] = False
    data["leg"][1]["joint"][1]["actuated"] = True


def _base_driven_rpr(data: dict) -> None:
    # The 3-RPR driven at its base joints (the "3-RPR with actuated base joints").
    data["leg"][0]["joint"][0]["actuated"] = True
    data["leg"][0]["joint"][1]["actuated"] = False
    data["drive"]["R"] = {"torque_limit": 1.3, "viscous": 0.001, "coulomb": 0.05,
                          "coulomb_velocity": 0.01, "encoder_counts": 4096}  # fmt: skip
    data.pop("gains")  # one box per gain kind cannot hold both R and P units


def _fourth_leg(data: dict) -> None:
    leg = copy.deepcopy(data["leg"][0])
    leg["base"], leg["attachment"] = [0.135, -0.05], [0.02, 0.0]
    data["leg"].append(leg)
    data["robot"]["working_mode"] = [1, 1, 1, 1]


def _point_payload(data: dict) -> None:
    data["payload"] = {"mass": 0.25}
    data["drive"]["R"].update(viscous=0.02, coulomb=0.01)


PLANTED = {
    "3rrr_platform+payload": ("3rrr_platform", _payload_and_com),
    "3rrr_platform+elbow": ("3rrr_platform", _elbow_driven),
    "3rpr+base_driven": ("3rpr", _base_driven_rpr),
    "3rpr+fourth_leg": ("3rpr", _fourth_leg),
    "five_bar+payload": ("five_bar", _point_payload),
}


@pytest.mark.parametrize("name", list_robots())
def test_every_shipped_robot_agrees_with_pinocchio(name):
    result = crosscheck_described(load_robot(name))
    assert result.n_states == 100
    assert result.worst_relative_error < AGREEMENT_TOLERANCE
    assert result.worst_mass_matrix_error < 1e-12
    assert result.worst_consistency_gap < 1e-12
    low, high = result.acceleration_range
    assert low > 0.1  # the states move: an agreement at rest would prove little
    assert result.worst_closure_residual < 1e-9 * high


@pytest.mark.parametrize("name", list(PLANTED))
def test_planted_variants_agree_with_pinocchio(name):
    result = crosscheck_described(_planted(*PLANTED[name]), n_states=30)
    assert result.worst_relative_error < AGREEMENT_TOLERANCE
    assert result.worst_mass_matrix_error < 1e-12


@pytest.mark.parametrize(
    ("name", "field"),
    [("3rpr", "platform"), ("3rrr_platform", "link"), ("five_bar", "link")],
)
def test_a_changed_mass_is_detected(name, field):
    ours = load_robot(name)
    if field == "platform":
        changed = dataclasses.replace(
            ours, platform=dataclasses.replace(ours.platform, inertia=ours.platform.inertia * 1.2)
        )
    else:
        leg = ours.legs[1]
        links = (leg.links[0], dataclasses.replace(leg.links[1], mass=leg.links[1].mass * 1.2))
        legs = (ours.legs[0], dataclasses.replace(leg, links=links), *ours.legs[2:])
        changed = dataclasses.replace(ours, legs=legs)
    result = crosscheck_described(ours, n_states=10, pinocchio_description=changed)
    assert result.worst_relative_error > 1e-4


def test_a_changed_geometry_is_refused():
    ours = load_robot("3rpr")
    leg = ours.legs[2]
    moved = dataclasses.replace(leg, attachment=(leg.attachment[0] + 0.001, leg.attachment[1]))
    changed = dataclasses.replace(ours, legs=(*ours.legs[:2], moved))
    with pytest.raises(ValueError, match="geometries differ"):
        crosscheck_described(ours, n_states=3, pinocchio_description=changed)


@pytest.mark.parametrize("name", [*list_robots(), "3rpr+base_driven"])
def test_inverse_kinematics_equals_a_numerical_solve_on_every_branch(name):
    description = _planted(*PLANTED[name]) if name in PLANTED else load_robot(name)
    worst = ik_crosscheck(description)
    # Two elbow branches per RRR leg, one per RPR leg.
    kinds = ["".join(joint.joint_type for joint in leg.joints) for leg in description.legs]
    assert len(worst) == math.prod(2 if kind == "RRR" else 1 for kind in kinds)
    assert max(worst.values()) < IK_TOLERANCE


def test_samples_are_seeded_and_bad_counts_refused():
    robot = load_robot("3rpr")
    assert (sample_poses(robot, 5, 1) == sample_poses(robot, 5, 1)).all()
    box = robot.workspace
    poses = sample_poses(robot, 200, 2)
    assert poses.shape == (200, 3)
    assert box.phi[0] <= poses[:, 2].min() and poses[:, 2].max() <= box.phi[1]
    with pytest.raises(ValueError, match="count=0"):
        sample_poses(robot, 0, 1)
    with pytest.raises(ValueError, match="seed=-1"):
        sample_poses(robot, 3, -1)
