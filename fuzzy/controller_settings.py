"""The frozen settings of the T1 and IT2 controllers, their defaults and their validation."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzy.rules import RULE_TABLE, validate_rule_table
from fuzzy.sets import IT2Partition, Partition, output_grid

#: Type-1 default sets: seven triangles, half-width 1/3, height 1 (our assumption, documented
#: in :mod:`fuzzy.sets`).
DEFAULT_T1_PARTITION: Partition = Partition.uniform()

#: IT2 default sets: upper as the T1 sets, lower half-width 0.2 and height 0.8.
DEFAULT_IT2_PARTITION: IT2Partition = IT2Partition.uniform()

#: Selectable IT2 type reducers. All are exact; ``closed_form`` is the default.
TYPE_REDUCERS: tuple[str, ...] = ("closed_form", "km", "ekm", "eiasc")


def _check_points(n_points: Any) -> int:
    if isinstance(n_points, bool) or not isinstance(n_points, int | np.integer):
        raise ValueError(f"n_points (K) must be an integer >= 2, got {n_points!r}")
    if n_points < 2:
        raise ValueError(f"n_points (K) must be at least 2, got {n_points}")
    return int(n_points)


def _check_covers(name: str, partition: Partition) -> None:
    point = partition.uncovered_point()
    if point is not None:
        raise ValueError(
            f"the {name} sets leave part of the universe [-1, 1] uncovered: every set is 0 at "
            f"x = {point:g}, so no rule could fire there"
        )


def _check_output(name: str, partition: Partition, table, y: np.ndarray) -> None:
    grades = partition.grades(y)
    used = {label for row in table for label in row}
    for l, label in enumerate(partition.labels):
        if label in used and not np.any(grades[l] > 0.0):
            raise ValueError(
                f"the {name} set {label!r} is 0 at all K = {len(y)} output points, so a rule "
                "with that consequent could never contribute to the output"
            )


@dataclass(frozen=True)
class T1Settings:
    """Settings of the Type-1 controller (all on the normalised, dimensionless universe).

    Parameters
    ----------
    error : Partition
        Sets of the scaled error ``e`` (default: seven triangles, half-width 1/3).
    error_rate : Partition
        Sets of the scaled error rate ``de`` (same default).
    output : Partition
        Sets of the output ``u`` (same default).
    rule_table : tuple of tuple of str, shape (n_rate, n_error)
        Consequent labels, rows = error rate, columns = error (default Table 1).
    n_points : int
        K, the number of output points on [-1, 1] (default 101, MATLAB's default).

    Raises
    ------
    ValueError
        Wrong rule-table shape, unknown label, uncovered universe, an output set that is 0
        at every output point, or K < 2; the message names the problem.
    """

    error: Partition = DEFAULT_T1_PARTITION
    error_rate: Partition = DEFAULT_T1_PARTITION
    output: Partition = DEFAULT_T1_PARTITION
    rule_table: tuple[tuple[str, ...], ...] = RULE_TABLE
    n_points: int = 101

    def __post_init__(self) -> None:
        for name in ("error", "error_rate", "output"):
            if not isinstance(getattr(self, name), Partition):
                raise ValueError(f"{name} must be a fuzzy.Partition")
        object.__setattr__(self, "n_points", _check_points(self.n_points))
        table = validate_rule_table(
            self.rule_table, self.error.labels, self.error_rate.labels, self.output.labels
        )
        object.__setattr__(self, "rule_table", table)
        _check_covers("error", self.error)
        _check_covers("error-rate", self.error_rate)
        _check_output("output", self.output, table, output_grid(self.n_points))


@dataclass(frozen=True)
class IT2Settings:
    """Settings of the interval Type-2 controller (normalised, dimensionless universe).

    Parameters
    ----------
    error : IT2Partition
        Upper and lower sets of the scaled error (default: upper half-width 1/3 height 1,
        lower half-width 0.2 height 0.8).
    error_rate : IT2Partition
        Sets of the scaled error rate (same default).
    output : IT2Partition
        Sets of the output (same default).
    rule_table : tuple of tuple of str, shape (n_rate, n_error)
        Consequent labels, rows = error rate, columns = error (default Table 1).
    n_points : int
        K, the number of output points (default 101).
    type_reducer : {"closed_form", "km", "ekm", "eiasc"}
        Karnik-Mendel implementation in the CasADi graph: ``closed_form`` (default; every
        switch point via prefix sums, branch-free), ``km`` (paper Figure 8, unrolled
        ``max_iterations`` times), ``ekm`` (same update, EKM initial switch points),
        ``eiasc`` (sequential scan, unrolled K - 1 steps). All give the same interval.
    max_iterations : int or None
        Unrolled iterations for ``km``/``ekm``; None means ``K + 1``, which always
        suffices. An estimate that has not converged gives NaN, never a wrong value.

    Raises
    ------
    ValueError
        As :class:`T1Settings`, plus: a lower MF above its upper one (raised by
        :class:`IT2Partition`), lower sets leaving the universe uncovered (the lower
        firing interval must never be empty), an unknown type reducer, or a bad
        ``max_iterations``.
    """

    error: IT2Partition = DEFAULT_IT2_PARTITION
    error_rate: IT2Partition = DEFAULT_IT2_PARTITION
    output: IT2Partition = DEFAULT_IT2_PARTITION
    rule_table: tuple[tuple[str, ...], ...] = RULE_TABLE
    n_points: int = 101
    type_reducer: str = "closed_form"
    max_iterations: int | None = None

    def __post_init__(self) -> None:
        for name in ("error", "error_rate", "output"):
            if not isinstance(getattr(self, name), IT2Partition):
                raise ValueError(f"{name} must be a fuzzy.IT2Partition")
        object.__setattr__(self, "n_points", _check_points(self.n_points))
        table = validate_rule_table(
            self.rule_table, self.error.labels, self.error_rate.labels, self.output.labels
        )
        object.__setattr__(self, "rule_table", table)
        y = output_grid(self.n_points)
        for name, part in (("error", self.error), ("error-rate", self.error_rate)):
            _check_covers(f"{name} upper", part.upper_partition)
            _check_covers(f"{name} lower", part.lower_partition)
        _check_output("output upper", self.output.upper_partition, table, y)
        _check_output("output lower", self.output.lower_partition, table, y)
        if self.type_reducer not in TYPE_REDUCERS:
            raise ValueError(
                f"unknown type_reducer {self.type_reducer!r}; choose one of {TYPE_REDUCERS}"
            )
        if self.max_iterations is not None:
            m = self.max_iterations
            if isinstance(m, bool) or not isinstance(m, int | np.integer) or m < 1:
                raise ValueError(f"max_iterations must be a positive integer or None, got {m!r}")
