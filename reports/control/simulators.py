"""Closed-loop simulators of the registered controllers (or of any law) on a scenario.

``model`` knows nothing of fuzzy logic and ``fuzzy`` nothing of the robot; this module and
:mod:`reports.control.registry` join them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import casadi as ca
import numpy as np

from model import Robot3RRR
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
    robot : Robot3RRR, optional
        Default: the documented default robot.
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
        law = spec.law()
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
    robot : Robot3RRR, optional
        The plant (default: the documented default robot).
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
        a plant it cannot build (:meth:`PlantCondition.plant_parameters`).
    """
    disturbance = scenario.disturbance if scenario.disturbance_amplitude != 0.0 else None
    model = robot if robot is not None else Robot3RRR()
    plant, settings = model, scenario.loop
    if condition is not None:
        condition.check_period(settings.control_period)
        settings = dataclasses.replace(settings, sensors=condition.sensors, drive=condition.drive)
        if condition.changes_plant():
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
