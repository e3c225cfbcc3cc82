"""The named plant conditions of the scenario file (its ``[condition.NAME]`` tables).

Each table sets some of the keys below; every key belongs to one element of
:class:`model.conditions.PlantCondition` (a key left out keeps its ideal default), and
``combine = [names]`` starts from other conditions (in order; a key set twice is an error,
so a combination never hides a conflict). The condition ``ideal`` must exist and be ideal.

==========================  ==========  ========================================
key                         element     meaning (unit)
==========================  ==========  ========================================
encoder_counts              sensors     counts per joint revolution (0: exact)
noise_std                   sensors     white angle noise, rad
noise_seed                  sensors     seed of the noise sequence
velocity                    sensors     ``"true"`` or ``"difference"``
velocity_cutoff             sensors     low-pass cut-off on the differenced rate, Hz
torque_limit                drive       per-joint torque limit, N m
delay_periods               drive       0 or 1 period of computation delay
viscous                     friction    N m s/rad
coulomb                     friction    smooth Coulomb level, N m
coulomb_velocity            friction    its velocity scale, rad/s
mass_scale                  mismatch    factor on link masses and inertias
active_length_offset        mismatch    m
passive_length_offset       mismatch    m
payload                     mismatch    end-effector point mass, kg
rotor_inertia               mismatch    reflected rotor inertia per active joint, kg m^2
==========================  ==========  ========================================
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from model.conditions import Drive, Friction, Mismatch, PlantCondition, Sensors

__all__ = ["IDEAL", "CONDITION_KEYS", "load_conditions", "parse_conditions", "report_conditions"]

#: The name of the ideal condition, which every scenario file defines.
IDEAL = "ideal"

_ELEMENTS: dict[str, type] = {
    "sensors": Sensors, "drive": Drive, "friction": Friction, "mismatch": Mismatch,
}  # fmt: skip
#: Every key a condition table may set, and the element it belongs to.
CONDITION_KEYS: dict[str, str] = {
    f.name: element for element, kind in _ELEMENTS.items() for f in dataclasses.fields(kind)
}


def _settings(name: str, tables: dict[str, Any], where: str, seen: tuple[str, ...]) -> dict:
    at = f"{where} [condition.{name}]"
    if name in seen:
        raise ValueError(f"{at}: combine forms a cycle: {' -> '.join((*seen, name))}")
    if name not in tables:
        raise ValueError(f"{where}: unknown condition {name!r}; defined: {sorted(tables)}")
    table = tables[name]
    if not isinstance(table, dict):
        raise ValueError(f"{at}: expected a table, got {table!r}")
    settings: dict[str, Any] = {}
    combine = table.get("combine", [])
    if not isinstance(combine, list) or not all(isinstance(c, str) for c in combine):
        raise ValueError(f"{at}: combine must be a list of condition names, got {combine!r}")
    for part in combine:
        for key, value in _settings(part, tables, where, (*seen, name)).items():
            if key in settings:
                raise ValueError(f"{at}: {key} is set by two of the combined conditions")
            settings[key] = value
    for key, value in table.items():
        if key in ("combine", "description"):
            continue
        if key not in CONDITION_KEYS:
            raise ValueError(f"{at}: unknown key {key!r}; known: {sorted(CONDITION_KEYS)}")
        if key in settings:
            raise ValueError(f"{at}: {key} is already set by a combined condition")
        settings[key] = value
    return settings


def parse_conditions(config: dict[str, Any], where: str = "config") -> dict[str, PlantCondition]:
    """Build the named conditions of a parsed scenario file.

    Parameters
    ----------
    config : dict
        The TOML content (as ``tomllib`` returns it, or as a build record stores it).
    where : str
        Named in error messages (the file).

    Returns
    -------
    dict of str to model.conditions.PlantCondition
        In file order.

    Raises
    ------
    ValueError
        For a missing ``[condition]`` table or ``ideal`` condition, an unknown key or
        condition name, a key set twice, a cycle of ``combine``, a missing description or
        a value the element refuses, naming the condition and the key.
    """
    tables = config.get("condition")
    if not isinstance(tables, dict) or not tables:
        raise ValueError(f"{where}: missing [condition.NAME] tables")
    conditions = {}
    for name in tables:
        settings = _settings(name, tables, where, ())
        at = f"{where} [condition.{name}]"
        description = tables[name].get("description")
        if not isinstance(description, str) or not description:
            raise ValueError(f"{at}: needs a description (a non-empty string)")
        parts = {}
        for element, kind in _ELEMENTS.items():
            own = {k: v for k, v in settings.items() if CONDITION_KEYS[k] == element}
            try:
                parts[element] = kind(**own)
            except (TypeError, ValueError) as error:
                raise ValueError(f"{at}: {error}") from None
        conditions[name] = PlantCondition(name=name, description=description, **parts)
    if IDEAL not in conditions:
        raise ValueError(f"{where}: the condition {IDEAL!r} must be defined")
    if not conditions[IDEAL].is_ideal:
        raise ValueError(f"{where} [condition.{IDEAL}]: must set nothing but a description")
    return conditions


def load_conditions(path: str | Path | None = None) -> dict[str, PlantCondition]:
    """Read the named conditions of a scenario file.

    Parameters
    ----------
    path : path-like, optional
        Default: ``reports/config/scenarios.toml``.

    Returns
    -------
    dict of str to model.conditions.PlantCondition
    """
    from reports.config.scenarios import read_config

    return parse_conditions(*read_config(path))


def report_conditions(path: str | Path | None = None) -> tuple[str, ...]:
    """Return the conditions ``make report`` tunes on besides the ideal plant, in file order.

    Parameters
    ----------
    path : path-like, optional
        Default: ``reports/config/scenarios.toml``.
    """
    return tuple(name for name in load_conditions(path) if name != IDEAL)
