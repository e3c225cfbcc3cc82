"""Typed build records: what ``it2rrr tune`` and ``it2rrr simulate`` write, and read back.

:class:`TuneRecord` (``tune_*.json``) and :class:`SimRecord` (``sim_*.json``) each carry a
schema version and the scenario configuration and loop settings they were made with
(:class:`Made`), so that later stages never re-read a default file. Non-finite numbers
follow the rule of :mod:`reports.files.io`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reports.control.laws import validate_gains
from reports.control.registry import controller as controller_spec
from reports.files.io import num, read_json, write_json_atomic
from reports.files.paths import repo_relative

__all__ = ["SCHEMA_VERSION", "Made", "TuneRecord", "SimRecord", "made_with"]

#: Version of the records' layout; a record of another version is refused with a clear error.
#: 3: a tuning record stores its cost's parameters (``cost_parameters``, from the scenario
#: file's ``[cost.NAME]``) instead of the ripple limit.
SCHEMA_VERSION = 3


@dataclass(frozen=True)
class Made:
    """What a record was made with: the scenario configuration and its loop settings.

    Parameters
    ----------
    config_path : str
        The scenario file (repo-relative when inside the checkout).
    config : dict
        Its parsed content, so that later stages rebuild the very same scenarios.
    loop : dict
        The loop settings (:class:`model.simulation.LoopSettings`) of the run.
    """

    config_path: str
    config: dict[str, Any]
    loop: dict[str, Any]

    def scenarios(self) -> tuple[dict[str, Any], Any]:
        """Return ``(scenarios, tuning)`` rebuilt from the stored configuration."""
        from reports.config.scenarios import parse_config

        return parse_config(self.config, self.config_path)

    def condition(self, name: str) -> Any:
        """Return the plant condition ``name`` rebuilt from the stored configuration.

        Parameters
        ----------
        name : str
            A ``[condition.NAME]`` of the configuration.

        Raises
        ------
        ValueError
            For a name the configuration does not define, listing those it does.
        """
        from reports.config.conditions import parse_conditions

        conditions = parse_conditions(self.config, self.config_path)
        if name not in conditions:
            raise ValueError(
                f"{self.config_path}: unknown condition {name!r}; defined: {list(conditions)}"
            )
        return conditions[name]


def made_with(config_path: str | os.PathLike[str] | None) -> Made:
    """Return the :class:`Made` of a run configured by ``config_path`` (None: the default).

    Parameters
    ----------
    config_path : path-like or None
        The scenario file (None: ``reports/config/scenarios.toml``).
    """
    from reports.config.scenarios import DEFAULT_CONFIG, parse_config, read_config

    path = Path(config_path) if config_path is not None else DEFAULT_CONFIG
    config, _ = read_config(path)  # one-line errors naming the file (read_text)
    scenarios, _ = parse_config(config, str(path))
    loop = next(iter(scenarios.values())).loop
    return Made(repo_relative(path), config, dataclasses.asdict(loop))


def _check_schema(data: dict[str, Any], path: Path, kind: str) -> None:
    version = data.get("schema_version")
    if version != SCHEMA_VERSION:
        raise ValueError(
            f"{path}: a {kind} record of schema version {version!r}, this code reads version "
            f"{SCHEMA_VERSION}: rebuild it (make report)"
        )


class _Record:
    """What every record shares: its JSON file, written atomically, read with its schema."""

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write the record as JSON, atomically.

        Parameters
        ----------
        path : path-like
            Destination.
        """
        return write_json_atomic(path, self)

    @staticmethod
    def _load(path: str | os.PathLike[str], kind: str) -> tuple[Path, dict[str, Any]]:
        path = Path(path)
        data = read_json(path)
        _check_schema(data, path, kind)
        return path, data


@dataclass(frozen=True)
class TuneRecord(_Record):
    """One tuning, written by ``it2rrr tune`` as ``tune_*.json``.

    Parameters
    ----------
    controller : str
        Registered controller name.
    optimizer : str
        Registered optimizer name.
    gains : tuple of float
        The best gains, order ``gain_names``.
    gain_names : tuple of str
        The gains' names.
    cost : float
        The best cost (NaN when no evaluation was feasible), unit ``cost_unit``.
    cost_name, cost_unit : str
        Which cost, in which unit.
    case : str
        The scenario tuned on.
    seed : int
        The optimizer's seed.
    budget : int
        The evaluation budget (for the paper's Table 2 run: the cap it never reaches).
    bounds : tuple of float
        The box ``(lower, upper)`` of every gain.
    optimizer_settings : dict
        The optimizer's own settings.
    best_cost_history : tuple of float
        Best cost so far after each iteration (NaN before any feasible one).
    nfev, nit, n_failed : int
        Evaluations, iterations, failed (infeasible) evaluations.
    wall_time_s, compile_time_s, rollouts_per_s : float
        Timings of the run, s and 1/s.
    message : str
        The optimizer's closing message.
    cost_parameters : dict
        The parameters the cost was evaluated with, ``{parameter: value}`` in the units of
        its entry of :data:`reports.config.costs.COSTS` (e.g. ``{"ripple_limit": 0.05}``,
        N m, for the ripple-limited cost; empty for a cost without parameters).
    made : Made
        Configuration and loop settings.
    condition : str
        The plant condition tuned on (``[condition.NAME]`` of the configuration).
    schema_version : int
        :data:`SCHEMA_VERSION`.
    """

    controller: str
    optimizer: str
    gains: tuple[float, ...]
    gain_names: tuple[str, ...]
    cost: float
    cost_name: str
    cost_unit: str
    case: str
    seed: int
    budget: int
    bounds: tuple[float, float]
    optimizer_settings: dict[str, Any]
    best_cost_history: tuple[float, ...]
    nfev: int
    nit: int
    n_failed: int
    wall_time_s: float
    compile_time_s: float
    rollouts_per_s: float
    message: str
    cost_parameters: dict[str, float]
    made: Made
    condition: str = "ideal"
    schema_version: int = SCHEMA_VERSION

    @classmethod
    def given(cls, controller: str, gains: Any, made: Made | None = None) -> TuneRecord:
        """Return a record of gains given by hand, not tuned (optimizer ``"given"``).

        Parameters
        ----------
        controller : str
            Registered controller name.
        gains : sequence of float
            The 9 gains.
        made : Made, optional
            Default: the default scenario file.
        """
        from reports.control.laws import GAIN_NAMES

        made = made if made is not None else made_with(None)
        _, tuning = made.scenarios()
        return cls(controller=controller, optimizer="given",
                   gains=tuple(float(g) for g in validate_gains(gains)), gain_names=GAIN_NAMES,
                   cost=math.nan, cost_name=tuning.cost, cost_unit="m", case="I",
                   seed=tuning.seed, budget=0, bounds=tuning.bounds, optimizer_settings={},
                   best_cost_history=(), nfev=0, nit=0, n_failed=0, wall_time_s=0.0,
                   compile_time_s=0.0, rollouts_per_s=0.0, message="gains given by hand",
                   cost_parameters=tuning.cost_parameters(tuning.cost),
                   made=made)  # fmt: skip

    @classmethod
    def read(cls, path: str | os.PathLike[str], controller: str | None = None) -> TuneRecord:
        """Read a record, checking its schema and gains (and its controller, when given).

        Parameters
        ----------
        path : path-like
            A ``tune_*.json``.
        controller : str, optional
            The controller the gains must belong to.

        Raises
        ------
        ValueError
            Naming the file: missing, not JSON, another schema, another controller, or
            invalid gains.
        """
        path, data = cls._load(path, "tuning")
        if controller is not None and data.get("controller") != controller:
            raise ValueError(
                f"{path} holds gains of {data.get('controller')!r}, not {controller!r}"
            )
        try:
            check = controller_spec(data["controller"]).check_gains
            gains = tuple(float(g) for g in check(data["gains"]))
            return cls(
                **{
                    **data,
                    "gains": gains,
                    "made": Made(**data["made"]),
                    "cost": num(data["cost"]),
                    "gain_names": tuple(data["gain_names"]),
                    "bounds": tuple(data["bounds"]),
                    "best_cost_history": tuple(num(c) for c in data["best_cost_history"]),
                }
            )
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"{path}: not a valid tuning record: {error}") from None


@dataclass(frozen=True)
class SimRecord(_Record):
    """One closed-loop simulation, written by ``it2rrr simulate`` beside its ``.npz``.

    Parameters
    ----------
    controller : str
        Registered controller name.
    case : str
        The scenario.
    gains : tuple of float
        The gains simulated.
    gain_names : tuple of str
        Their names.
    gains_source : str
        Where they came from: a ``tune_*.json`` path, ``"paper"`` or ``"command line"``.
    feasible : bool
        The rollout stayed in the workspace and converged.
    reason : str or None
        Why not, when infeasible.
    wall_time_s : float
        s.
    metrics : dict
        ``{name: {"value": float, "unit": str}}`` (:func:`model.metrics.tracking_metrics`).
    made : Made
        Configuration and loop settings.
    condition : str
        The plant condition simulated (``[condition.NAME]`` of the configuration).
    schema_version : int
        :data:`SCHEMA_VERSION`.
    """

    controller: str
    case: str
    gains: tuple[float, ...]
    gain_names: tuple[str, ...]
    gains_source: str
    feasible: bool
    reason: str | None
    wall_time_s: float
    metrics: dict[str, dict[str, Any]]
    made: Made
    condition: str = "ideal"
    schema_version: int = SCHEMA_VERSION

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> SimRecord:
        """Read a record, checking its schema (a clear ``ValueError`` naming the file)."""
        path, data = cls._load(path, "simulation")
        try:
            return cls(
                **{
                    **data,
                    "made": Made(**data["made"]),
                    "gains": tuple(data["gains"]),
                    "gain_names": tuple(data["gain_names"]),
                }
            )
        except (KeyError, TypeError) as error:
            raise ValueError(f"{path}: not a valid simulation record: {error}") from None

    def metric(self, name: str) -> float:
        """Return metric ``name`` in its stored unit (NaN when absent or null).

        Parameters
        ----------
        name : str
            A metric of :func:`model.metrics.tracking_metrics`.
        """
        entry = self.metrics.get(name)
        return math.nan if entry is None else num(entry.get("value"))
