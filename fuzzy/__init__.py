"""Type-1 and interval Type-2 PD-like Mamdani fuzzy controllers as CasADi Functions.

Public API
----------
``T1Controller``, ``IT2Controller``
    The controllers (``controller(e, de) -> u``, ``.function``, ``.pd_function``,
    ``.export_c``); see :mod:`fuzzy.controllers`.
``T1Settings``, ``IT2Settings``
    Their frozen settings dataclasses (every keyword documented there).
``RULE_TABLE``, ``LABELS``
    The paper's Table 1 (rows = error rate, columns = error) and the seven labels.
``Triangle``, ``Partition``, ``IT2Partition``
    Fuzzy sets on the normalised universe [-1, 1].

This package imports neither ``model`` nor ``sso`` nor ``reports``.
"""

from fuzzy.controllers import (
    DEFAULT_IT2_PARTITION,
    DEFAULT_T1_PARTITION,
    TYPE_REDUCERS,
    IT2Controller,
    IT2Settings,
    T1Controller,
    T1Settings,
)
from fuzzy.rules import RULE_TABLE
from fuzzy.sets import LABELS, IT2Partition, Partition, Triangle, output_grid

__all__ = [
    "T1Controller",
    "IT2Controller",
    "T1Settings",
    "IT2Settings",
    "RULE_TABLE",
    "LABELS",
    "TYPE_REDUCERS",
    "Triangle",
    "Partition",
    "IT2Partition",
    "DEFAULT_T1_PARTITION",
    "DEFAULT_IT2_PARTITION",
    "output_grid",
]
