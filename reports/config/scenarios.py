"""The paper's scenarios (Cases I and II) and the reader of the scenario file.

Everything here is read from ``reports/config/scenarios.toml`` (or a file of the same layout)
so that each assumption about the scenarios is written once; no value falls back silently to
a code default. The file's ``[tuning]`` table is read by :mod:`reports.config.tuning`, its
``[cost.NAME]`` tables by :mod:`reports.config.costs` (a cost parameter the file leaves out
takes its entry's documented default), its ``[condition.NAME]`` tables by
:mod:`reports.config.conditions`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from model import portable_math
from model.simulation import LoopSettings
from model.trajectory import WaypointTrajectory
from reports.config.strict import number as _number
from reports.config.strict import require as _require
from reports.config.strict import table as _table
from reports.config.tuning import TuningSettings, parse_tuning
from reports.files.io import parse_toml, read_text

__all__ = ["DEFAULT_CONFIG", "Scenario", "load_config", "read_config", "parse_config"]

DEFAULT_CONFIG = Path(__file__).with_name("scenarios.toml")


@dataclass(frozen=True)
class Scenario:
    """One of the paper's cases: a trajectory and an optional harmonic torque disturbance.

    Parameters
    ----------
    name : str
        ``"I"`` or ``"II"`` in the paper.
    description : str
        One line for tables and plots.
    trajectory : WaypointTrajectory
        Desired end-effector path.
    disturbance_amplitude : float
        Amplitude of ``A sin(w t)`` added on each active joint, N m (0: none).
    disturbance_frequency : float
        Its angular frequency ``w``, rad/s.
    loop : LoopSettings
        Control period and RK4 substeps.
    """

    name: str
    description: str
    trajectory: WaypointTrajectory
    disturbance_amplitude: float
    disturbance_frequency: float
    loop: LoopSettings

    def disturbance(self, t: np.ndarray) -> np.ndarray:
        """Disturbance torque at the times ``t`` (n,), s: shape (n, 3), N m.

        Parameters
        ----------
        t : numpy.ndarray, shape (n,)
            Times, s.
        """
        value = self.disturbance_amplitude * portable_math.sin(
            self.disturbance_frequency * np.asarray(t), fallback=np.sin
        )
        return np.repeat(value[:, None], 3, axis=1)


def load_config(path: str | Path | None = None) -> tuple[dict[str, Scenario], TuningSettings]:
    """Read the scenarios and the tuning settings from a TOML file.

    Parameters
    ----------
    path : path-like, optional
        Default: ``reports/config/scenarios.toml``.

    Returns
    -------
    scenarios : dict of str to Scenario
        Keyed by case name (``"I"``, ``"II"``).
    tuning : TuningSettings

    Raises
    ------
    ValueError
        On a missing key, a malformed value, or a file that is not valid TOML.
    """
    config, where = read_config(path)
    return parse_config(config, where)


def read_config(path: str | Path | None = None) -> tuple[dict[str, Any], str]:
    """Read a scenario file's TOML content.

    Parameters
    ----------
    path : path-like, optional
        Default: ``reports/config/scenarios.toml``.

    Returns
    -------
    config : dict
        What ``tomllib`` parsed.
    where : str
        The path, for error messages.

    Raises
    ------
    ValueError
        For a file that is not valid TOML, not a file, unreadable or not UTF-8, naming it.
    FileNotFoundError
        When the file does not exist.
    """
    path = Path(path) if path is not None else DEFAULT_CONFIG
    return parse_toml(read_text(path, "scenario file"), path), str(path)


def parse_config(
    config: dict[str, Any], where: str = "config"
) -> tuple[dict[str, Scenario], TuningSettings]:
    """Build the scenarios and the tuning settings from a parsed scenario file.

    Parameters
    ----------
    config : dict
        The TOML content (as ``tomllib`` returns it, or as a build record stores it).
    where : str
        Named in error messages (the file).

    Returns
    -------
    scenarios : dict of str to Scenario
    tuning : TuningSettings

    Raises
    ------
    ValueError
        On a missing key or a malformed value, naming the table and the key.
    """
    traj = _table(config, "trajectory", where)
    loop_table = _table(config, "loop", where)
    at = f"{where} [trajectory]"
    try:
        trajectory = WaypointTrajectory(
            start=tuple(_require(traj, "start", at)),
            waypoints=tuple(tuple(w) for w in _require(traj, "waypoints", at)),
            segment_duration=_require(traj, "segment_duration", at),
            hold_duration=_require(traj, "hold_duration", at),
            profile=_require(traj, "profile", at),
        )
    except (TypeError, ValueError) as error:
        raise ValueError(f"{at}: {error}") from None
    try:
        loop = LoopSettings(**loop_table)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{where} [loop]: {error}") from None
    scenarios = {}
    for name, case in _table(config, "case", where).items():
        at = f"{where} [case.{name}]"
        scenarios[name] = Scenario(
            name=name,
            description=str(_require(case, "description", at)),
            trajectory=trajectory,
            disturbance_amplitude=float(_number(case, "disturbance_amplitude", at)),
            disturbance_frequency=float(_number(case, "disturbance_frequency", at)),
            loop=loop,
        )
    if not scenarios:
        raise ValueError(f"{where}: [case] names no case")
    tuning = parse_tuning(_table(config, "tuning", where), where, config.get("cost"))
    return scenarios, tuning
