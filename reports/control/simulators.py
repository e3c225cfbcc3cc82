"""Closed-loop simulators of the registered controllers (or of any law) on a scenario.

``model`` knows nothing of fuzzy logic and ``fuzzy`` nothing of the robot; this module and
:mod:`reports.control.registry` join them. The robot is the paper's by default; any described
robot's model (:func:`reports.control.robots.robot_setup`) gets a law of one joint controller
per actuated joint.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import casadi as ca
import numpy as np

from model import Robot3RRR
from model.closed_loop import actuated_size
from model.conditions import PlantCondition
from model.simulation import ClosedLoopSimulator
from reports.config.scenarios import Scenario
from reports.control.registry import controller

__all__ = ["make_simulator", "scenario_simulator"]


def make_simulator(
    kind: str,
    scenario: Scenario,
    *,
    robot: Robot3RRR | None = None,
    duration: float | None = None,
    compiled: bool = True,
    law: ca.Function | None = None,
    condition: PlantCondition | None = None,
) -> ClosedLoopSimulator:
    """A compiled closed-loop simulator of the registered controller ``kind`` on ``scenario``.

    Parameters
    ----------
    kind : str
        A key of :data:`reports.control.registry.CONTROLLERS`.
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    robot : Robot3RRR or a described robot's model, optional
        Default: the documented default robot. Another model (``robot_setup(name).model``)
        gets the law of its actuated joints, ``spec.law(n_joints)``.
    duration : float, optional
        Simulate only the first ``duration`` seconds (default: the whole trajectory).
    compiled : bool
        Generate and compile C (default) or use CasADi's virtual machine.
    law : casadi.Function, optional
        Use this control law instead of the registered one (e.g. a fuzzy law with
        another error sign, :func:`reports.control.registry.fuzzy_control_law`).
    condition : model.conditions.PlantCondition, optional
        The plant condition (:mod:`reports.config.conditions`); default: the ideal plant.
    """
    spec = controller(kind)
    if law is None:
        law = spec.law() if robot is None else spec.law(n_joints=actuated_size(robot))
    return scenario_simulator(
        law, scenario, robot=robot, duration=duration, compiled=compiled,
        gains_check=spec.check_gains, condition=condition,
    )  # fmt: skip


def scenario_simulator(
    law: ca.Function,
    scenario: Scenario,
    *,
    robot: Robot3RRR | None = None,
    duration: float | None = None,
    compiled: bool = True,
    gains_check: Callable[[np.ndarray], object] | None = None,
    condition: PlantCondition | None = None,
) -> ClosedLoopSimulator:
    """A compiled closed-loop simulator of any control law on ``scenario``.

    Parameters
    ----------
    law : casadi.Function
        ``(e, de, gains[, context]) -> tau``, see :mod:`model.simulation`.
    scenario : Scenario
        Trajectory, disturbance and loop settings.
    robot : Robot3RRR or a described robot's model, optional
        The plant (default: the documented default robot). A described robot other than
        :class:`Robot3RRR` takes the scenario's disturbance on each of its actuated joints.
    duration : float, optional
        Simulate only the first ``duration`` seconds (default: the whole trajectory).
    compiled : bool
        Generate and compile C (default) or use CasADi's virtual machine.
    gains_check : callable, optional
        Refuses gain vectors the law does not admit (see :class:`ClosedLoopSimulator`).
    condition : model.conditions.PlantCondition, optional
        The plant condition: its sensors and drive join the loop settings, its friction and
        mismatch make the plant differ from ``robot``, which stays the model the desired
        joint angles come from. Default: the ideal plant.

    Raises
    ------
    ValueError
        For a condition the loop cannot honour (a ``velocity_cutoff`` above the Nyquist
        frequency of the scenario's control period, :meth:`PlantCondition.check_period`) or
        a plant it cannot build (:meth:`PlantCondition.plant_parameters`, defined on the
        paper's robot's parameters only).
    """
    disturbance = scenario.disturbance if scenario.disturbance_amplitude != 0.0 else None
    model = robot if robot is not None else Robot3RRR()
    plant, settings = model, scenario.loop
    if disturbance is not None and not isinstance(model, Robot3RRR):
        n_act = actuated_size(model)
        # The scenario's disturbance is the same on every joint: its first column, n_act times.
        disturbance = _on_joints(scenario.disturbance, n_act)
    if condition is not None:
        condition.check_period(settings.control_period)
        settings = dataclasses.replace(settings, sensors=condition.sensors, drive=condition.drive)
        if condition.changes_plant():
            if not isinstance(model, Robot3RRR):
                name = getattr(getattr(model, "description", None), "name", type(model).__name__)
                raise ValueError(
                    f"condition {condition.name!r} perturbs the plant's RobotParameters, which "
                    f"robot {name!r} does not have"
                )
            plant = Robot3RRR(condition.plant_parameters(model.params))
    return ClosedLoopSimulator(
        plant,
        law,
        scenario.trajectory,
        disturbance=disturbance,
        settings=settings,
        compiled=compiled,
        duration=duration,
        gains_check=gains_check,
        model_robot=model,
    )


def _on_joints(disturbance: Callable[[np.ndarray], np.ndarray], n_act: int) -> Callable:
    """``d(t)`` of the scenario (its columns equal), on ``n_act`` joints."""

    def on_joints(t: np.ndarray) -> np.ndarray:
        return np.repeat(np.asarray(disturbance(t))[:, :1], n_act, axis=1)

    return on_joints
