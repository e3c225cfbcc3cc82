"""Robot3RRR is the generic builder's model of the paper's description, with its parameters.

``Robot3RRR(params)`` builds ``description_from_parameters(params)`` with
:class:`model.builder.RobotModel`: its Functions must equal, bit for bit, those of the model
built from the paper's TOML file, and for a perturbed plant (the report's ``realistic``
condition) those of a TOML file with the perturbed numbers written into it (read and checked
by the file's own reader, a path independent of ``description_from_parameters``).
"""

from __future__ import annotations

import pickle
import tomllib

import numpy as np
import pytest

from model import Robot3RRR, RobotParameters
from model.builder import RobotModel
from model.description import (
    ROBOTS_FOLDER,
    description_from_mapping,
    description_from_parameters,
    load_robot,
    to_robot_parameters,
)
from reports.config.conditions import load_conditions

NAMES = [
    "forward_kinematics", "inverse_kinematics", "jacobians", "joint_velocities",
    "joint_accelerations", "singularity_margin", "mass_matrix", "coriolis_matrix",
    "kinetic_energy", "forward_dynamics", "state_derivative", "inverse_dynamics",
    "constrained_dynamics", "loop_closure", "actuated_coordinates",
]  # fmt: skip

#: The report's realistic plant: heavier links, lengths off by a fraction of a mm, a payload,
#: viscous and Coulomb friction, the rotor's inertia (reports/config/scenarios.toml).
REALISTIC = load_conditions()["realistic"]
PERTURBED = REALISTIC.plant_parameters(RobotParameters())


def vector(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def planted(params: RobotParameters) -> RobotModel:
    """The paper's TOML file with the numbers of ``params`` written in, read and checked."""
    data = tomllib.loads((ROBOTS_FOLDER / "paper_3rrr.toml").read_text(encoding="utf-8"))
    for leg, base in zip(data["leg"], params.base_joints, strict=True):
        leg["base"] = list(base)
        for link, bar in zip(leg["link"], ("active", "passive"), strict=True):
            for key in ("length", "mass", "com", "inertia"):
                link[key] = getattr(params, f"{bar}_link_{key}")
    data["payload"]["mass"] = params.end_effector_mass
    data["drive"]["R"].update(
        viscous=params.active_joint_friction,
        coulomb=params.active_joint_coulomb_friction,
        coulomb_velocity=params.coulomb_velocity_scale,
    )
    data["robot"]["working_mode"] = list(params.branch)
    return RobotModel(description_from_mapping(data, "planted paper_3rrr.toml"))


def calls(robot: RobotModel, rng: np.random.Generator) -> dict[str, tuple]:
    """The arguments of every Function at one seeded state of the workspace box."""
    box = robot.description.workspace
    p = np.array([rng.uniform(*box.x), rng.uniform(*box.y)])
    v, a = rng.uniform(-0.5, 0.5, 2), rng.uniform(-15.0, 15.0, 2)
    tau, preload = rng.uniform(-3.0, 3.0, 3), rng.uniform(-1.0, 1.0)
    theta_a, theta_b = robot.inverse_kinematics(p)
    q = np.concatenate([vector(theta_a), vector(theta_b)])
    qdot = np.concatenate([vector(x) for x in robot.joint_velocities(p, v)])
    single = {"mass_matrix", "inverse_kinematics", "jacobians", "singularity_margin"}
    arguments = {name: (p,) for name in single | {"actuated_coordinates"}}
    arguments.update(
        forward_dynamics=(p, v, tau), inverse_dynamics=(p, v, a, preload),
        coriolis_matrix=(p, v), kinetic_energy=(p, v), forward_kinematics=(vector(theta_a),),
        state_derivative=(np.concatenate([p, v]), tau), joint_velocities=(p, v),
        joint_accelerations=(p, v, a), constrained_dynamics=(q, qdot, tau), loop_closure=(q,),
    )  # fmt: skip
    return arguments


def assert_bit_identical(ours: RobotModel, theirs: RobotModel, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(100):
        for name, arguments in calls(theirs, rng).items():
            mine, expected = getattr(ours, name)(*arguments), getattr(theirs, name)(*arguments)
            mine, expected = (x if isinstance(x, tuple) else (x,) for x in (mine, expected))
            for a, b in zip(mine, expected, strict=True):
                assert vector(a).tobytes() == vector(b).tobytes(), name


@pytest.mark.parametrize("params", [RobotParameters(), PERTURBED], ids=["paper", "realistic plant"])
def test_robot_3rrr_is_the_builder_of_its_description_bit_for_bit(params):
    robot = Robot3RRR(params)
    assert isinstance(robot, RobotModel)
    reference = RobotModel(load_robot("paper_3rrr")) if params == RobotParameters() else None
    reference = reference or planted(params)
    for name in NAMES:  # one graph: the serialised Functions are the same bytes
        assert getattr(robot, name).serialize() == getattr(reference, name).serialize(), name
    assert_bit_identical(robot, reference, seed=20240601)


def test_the_perturbed_plant_differs_from_the_paper_robot():
    # The realistic plant is another robot: the bit-for-bit test above compares two models
    # that could tell it apart.
    p, v, tau = np.array([0.135, 0.30]), np.array([0.1, -0.2]), np.array([0.3, -0.1, 0.2])
    nominal = vector(Robot3RRR().forward_dynamics(p, v, tau))
    perturbed = vector(Robot3RRR(PERTURBED).forward_dynamics(p, v, tau))
    assert np.max(np.abs(perturbed - nominal)) > 1e-3 * np.max(np.abs(nominal))


@pytest.mark.parametrize(
    "params",
    [
        RobotParameters(),
        PERTURBED,
        RobotParameters(passive_link_length=0.27, end_effector_mass=0.3, branch=(1, -1, 1)),
    ],
    ids=["paper", "realistic plant", "unequal links"],
)
def test_description_from_parameters_inverts_to_robot_parameters(params):
    description = description_from_parameters(params)
    assert to_robot_parameters(description) == params
    paper = load_robot("paper_3rrr")
    for kept in ("name", "workspace", "trajectory", "end_effector"):
        assert getattr(description, kept) == getattr(paper, kept)
    assert description.revolute_drive.torque_limit == paper.revolute_drive.torque_limit
    if params == RobotParameters():
        assert description == paper
    else:
        assert description != paper and repr(params) in description.source


def test_description_from_parameters_refuses_other_input():
    with pytest.raises(TypeError, match="params must be a RobotParameters, got dict"):
        description_from_parameters({"active_link_length": 0.244})  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="params must be a RobotParameters, got str"):
        Robot3RRR("paper_3rrr")  # type: ignore[arg-type]


def test_robot_3rrr_pickles_as_its_parameters():
    robot = Robot3RRR(PERTURBED, branch=(1, -1, 1))
    assert robot.params == PERTURBED.replace(branch=(1, -1, 1))
    data = pickle.dumps(robot)
    assert b"SX" not in data  # no graph, the parameters only
    copy_of = pickle.loads(data)
    assert type(copy_of) is Robot3RRR and copy_of.params == robot.params
    assert repr(copy_of) == repr(robot) == f"Robot3RRR({robot.params!r})"
    p, v, tau = np.array([0.12, 0.31]), np.array([0.2, 0.1]), np.array([0.5, -0.2, 0.1])
    ours, theirs = copy_of.forward_dynamics(p, v, tau), robot.forward_dynamics(p, v, tau)
    assert vector(ours).tobytes() == vector(theirs).tobytes()


def test_the_branch_is_checked_as_three_signs():
    robot = Robot3RRR()
    assert robot.inverse_kinematics_on((1, -1, 1)).name() == "inverse_kinematics_pmp"
    with pytest.raises(ValueError, match=r"branch\[1\]=0 in branch=\(1, 0, 1\) must be \+1 or -1"):
        robot.inverse_kinematics_on((1, 0, 1))
