"""Strict readers of TOML values: a missing key or a wrong type is an error naming both."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["require", "table", "number"]


def require(table: dict, key: str, where: str) -> Any:
    """Return ``table[key]``, else an error naming ``where`` and the key.

    Parameters
    ----------
    table : dict
        A TOML table.
    key : str
        The key.
    where : str
        The file and table, for the message.
    """
    if not isinstance(table, dict):
        raise ValueError(f"{where}: expected a table, got {table!r}")
    if key not in table:
        raise ValueError(f"{where}: missing key {key!r}")
    return table[key]


def table(config: dict, key: str, where: str) -> dict:
    """Return the sub-table ``config[key]``, else an error naming ``where`` and the key.

    Parameters
    ----------
    config : dict
        A TOML table.
    key : str
        The key of the sub-table.
    where : str
        The file and table, for the message.
    """
    value = require(config, key, where)
    if not isinstance(value, dict):
        raise ValueError(f"{where}: [{key}] must be a table, got {value!r}")
    return value


def number(table: dict, key: str, where: str, *, integer: bool = False) -> float | int:
    """Return a finite real number (an integer when asked) from ``table``, else a clear error.

    Parameters
    ----------
    table : dict
        A TOML table.
    key : str
        The key.
    where : str
        The file and table, for the message.
    integer : bool
        Require an integer.
    """
    value = require(table, key, where)
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds) or not math.isfinite(value):
        what = "an integer" if integer else "a finite number"
        raise ValueError(f"{where}: {key} must be {what}, got {value!r}")
    return value
