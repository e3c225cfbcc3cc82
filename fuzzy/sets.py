"""Triangular fuzzy sets, partitions of the normalised universe, and the output grid.

Everything lives on the normalised, dimensionless universe ``[-1, 1]`` shared by the
error, the error rate and the output. A :class:`Partition` is a Type-1 family of
labelled triangles; an :class:`IT2Partition` pairs upper and lower triangles per label
(the footprint of uncertainty lies between them).

The triangle formula :func:`triangle` is the single source of truth for membership
values: the CasADi graphs, the output-grid constants and the numpy reference all call
it, with the element-wise ``minimum``/``maximum`` of their backend.

Default sets (the paper's Figure 10 is not in its text; this is the project's own
assumption): centres ``-1, -2/3, -1/3, 0, 1/3, 2/3, 1``; Type-1 sets and IT2
upper sets have half-width 1/3 and height 1 (NB and PB are whole triangles whose outer
half lies outside the universe); IT2 lower sets have half-width 0.2 and height 0.8.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzy.triangles import Triangle, triangle

__all__ = [
    "LABELS",
    "UNIVERSE",
    "Triangle",
    "Partition",
    "IT2Partition",
    "triangle",
    "output_grid",
    "default_centres",
]

#: The seven linguistic labels, from most negative to most positive.
LABELS: tuple[str, ...] = ("NB", "NM", "NS", "Z", "PS", "PM", "PB")

#: Rounding slack allowed when checking that a lower MF is below its upper MF.
_FOU_TOLERANCE = 1e-12

#: The normalised universe of discourse of every variable (dimensionless).
UNIVERSE: tuple[float, float] = (-1.0, 1.0)


def default_centres(n: int = 7) -> tuple[float, ...]:
    """Return ``n`` equally spaced centres on [-1, 1], exactly antisymmetric.

    Parameters
    ----------
    n : int
        Number of centres (>= 2).

    Returns
    -------
    tuple of float, length n
        ``(2 i - (n - 1)) / (n - 1)``; the integer numerator makes ``c[n-1-i] == -c[i]``
        hold bit for bit.
    """
    return tuple((2 * i - (n - 1)) / (n - 1) for i in range(n))


def _check_labels(labels: Sequence[str]) -> tuple[str, ...]:
    labels = tuple(labels)
    if len(labels) < 2:
        raise ValueError(f"a partition needs at least 2 labels, got {labels}")
    if len(set(labels)) != len(labels):
        raise ValueError(f"partition labels must be unique, got {labels}")
    if not all(isinstance(label, str) and label for label in labels):
        raise ValueError(f"partition labels must be non-empty strings, got {labels}")
    return labels


def _first_uncovered(sets: Sequence[Triangle]) -> float | None:
    """Return a point of [-1, 1] where every set is 0, or None if the sets cover it.

    Each triangle is positive exactly on its open support ``(left, right)``, so the
    uncovered part of the universe is closed and every connected piece of it contains a
    foot or an end of the universe: checking those points is exact.
    """
    pts = {UNIVERSE[0], UNIVERSE[1]}
    for tri in sets:
        pts.update(p for p in tri.breakpoints() if UNIVERSE[0] <= p <= UNIVERSE[1])
    for p in sorted(pts):
        if max(float(t(p)) for t in sets) <= 0.0:
            return p
    return None


@dataclass(frozen=True)
class Partition:
    """A labelled family of Type-1 triangular sets on the universe [-1, 1].

    Parameters
    ----------
    labels : tuple of str, length n
        Linguistic labels (unique), e.g. :data:`LABELS`.
    sets : tuple of Triangle, length n
        One triangle per label.

    Raises
    ------
    ValueError
        On a length mismatch or duplicate labels.
    """

    labels: tuple[str, ...]
    sets: tuple[Triangle, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "labels", _check_labels(self.labels))
        object.__setattr__(self, "sets", tuple(self.sets))
        if len(self.sets) != len(self.labels):
            raise ValueError(f"partition has {len(self.labels)} labels but {len(self.sets)} sets")
        if not all(isinstance(s, Triangle) for s in self.sets):
            raise ValueError("partition sets must be Triangle instances")

    @classmethod
    def uniform(
        cls,
        labels: Sequence[str] = LABELS,
        half_width: float | None = None,
        height: float = 1.0,
    ) -> Partition:
        """Equally spaced isosceles triangles centred on :func:`default_centres`.

        Parameters
        ----------
        labels : sequence of str, length n
            Labels, most negative first.
        half_width : float, optional
            Half-width of every triangle; default the centre spacing ``2 / (n - 1)``
            (1/3 for seven labels, the paper's default).
        height : float
            Apex grade of every triangle.

        Returns
        -------
        Partition
        """
        labels = _check_labels(labels)
        centres = default_centres(len(labels))
        if half_width is None:
            half_width = 2.0 / (len(labels) - 1)
        return cls(labels, tuple(Triangle.symmetric(c, half_width, height) for c in centres))

    def index(self, label: str) -> int:
        """Return the position of a set, given its label.

        Parameters
        ----------
        label : str
            One of :attr:`labels`.

        Returns
        -------
        int
            Its position in :attr:`sets`.

        Raises
        ------
        ValueError
            If ``label`` is unknown (the message names it and the known labels).
        """
        try:
            return self.labels.index(label)
        except ValueError:
            raise ValueError(f"unknown label {label!r}; known labels are {self.labels}") from None

    def uncovered_point(self) -> float | None:
        """Return a point of [-1, 1] where every set is 0, or None if the universe is covered."""
        return _first_uncovered(self.sets)

    def grades(self, x: Any) -> np.ndarray:
        """Evaluate every set on numpy input.

        Parameters
        ----------
        x : array_like, shape S
            Points.

        Returns
        -------
        numpy.ndarray, shape (n,) + S
            ``grades[i]`` is the membership of ``x`` in set ``i``.
        """
        x = np.asarray(x, dtype=float)
        return np.stack([t(x) for t in self.sets])

    def is_antisymmetric(self) -> bool:
        """Return True if set ``i`` is the exact mirror image of set ``n - 1 - i``."""
        n = len(self.sets)
        return all(self.sets[i] == self.sets[n - 1 - i].mirrored() for i in range(n))


@dataclass(frozen=True)
class IT2Partition:
    """A labelled family of interval Type-2 triangular sets (upper and lower MFs).

    Parameters
    ----------
    labels : tuple of str, length n
        Linguistic labels (unique).
    upper : tuple of Triangle, length n
        Upper membership functions.
    lower : tuple of Triangle, length n
        Lower membership functions; each must lie at or below its upper one on the whole
        universe [-1, 1] (up to a rounding tolerance of 1e-12).

    Raises
    ------
    ValueError
        On a length mismatch, or when a lower MF exceeds its upper MF somewhere on the
        universe (the message names the label and the point).
    """

    labels: tuple[str, ...]
    upper: tuple[Triangle, ...]
    lower: tuple[Triangle, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "labels", _check_labels(self.labels))
        object.__setattr__(self, "upper", tuple(self.upper))
        object.__setattr__(self, "lower", tuple(self.lower))
        n = len(self.labels)
        if len(self.upper) != n or len(self.lower) != n:
            raise ValueError(
                f"IT2 partition has {n} labels but {len(self.upper)} upper and "
                f"{len(self.lower)} lower sets"
            )
        for label, up, lo in zip(self.labels, self.upper, self.lower, strict=True):
            if not isinstance(up, Triangle) or not isinstance(lo, Triangle):
                raise ValueError("IT2 partition sets must be Triangle instances")
            # Both are piecewise linear: checking every corner (and the ends) is exact.
            pts = {UNIVERSE[0], UNIVERSE[1]}
            pts.update(p for t in (up, lo) for p in t.breakpoints())
            pts = [p for p in sorted(pts) if UNIVERSE[0] <= p <= UNIVERSE[1]]
            for p in pts:
                if float(lo(p)) > float(up(p)) + _FOU_TOLERANCE:
                    raise ValueError(
                        f"lower membership function of {label!r} is above its upper one at "
                        f"x = {p:g} ({float(lo(p)):g} > {float(up(p)):g})"
                    )

    @classmethod
    def uniform(
        cls,
        labels: Sequence[str] = LABELS,
        upper_half_width: float | None = None,
        upper_height: float = 1.0,
        lower_half_width: float = 0.2,
        lower_height: float = 0.8,
    ) -> IT2Partition:
        """Equally spaced isosceles upper and lower triangles with shared centres.

        Parameters
        ----------
        labels : sequence of str, length n
            Labels, most negative first.
        upper_half_width : float, optional
            Half-width of the upper MFs; default the centre spacing (1/3 for 7 labels).
        upper_height : float
            Apex grade of the upper MFs.
        lower_half_width : float
            Half-width of the lower MFs (paper default assumption 0.2).
        lower_height : float
            Apex grade of the lower MFs (default assumption 0.8).

        Returns
        -------
        IT2Partition
        """
        up = Partition.uniform(labels, upper_half_width, upper_height)
        lo = Partition.uniform(labels, lower_half_width, lower_height)
        return cls(up.labels, up.sets, lo.sets)

    @classmethod
    def from_type1(cls, partition: Partition) -> IT2Partition:
        """IT2 partition whose lower MFs equal its upper MFs (a Type-1 partition in disguise).

        Parameters
        ----------
        partition : Partition

        Returns
        -------
        IT2Partition
        """
        return cls(partition.labels, partition.sets, partition.sets)

    @property
    def upper_partition(self) -> Partition:
        """The upper MFs as a Type-1 :class:`Partition`."""
        return Partition(self.labels, self.upper)

    @property
    def lower_partition(self) -> Partition:
        """The lower MFs as a Type-1 :class:`Partition`."""
        return Partition(self.labels, self.lower)

    def index(self, label: str) -> int:
        """Return the position of a set, given its label (the same in both partitions).

        Parameters
        ----------
        label : str
            One of :attr:`labels`.

        Returns
        -------
        int
            Its position in the upper and lower partitions.

        Raises
        ------
        ValueError
            If ``label`` is unknown (the message names it and the known labels).
        """
        return self.upper_partition.index(label)

    def is_antisymmetric(self) -> bool:
        """Return True if upper and lower sets are both exactly mirror-symmetric."""
        return self.upper_partition.is_antisymmetric() and self.lower_partition.is_antisymmetric()


def output_grid(n_points: int) -> np.ndarray:
    """Return the K discretisation points of the output universe.

    Parameters
    ----------
    n_points : int
        K >= 2.

    Returns
    -------
    numpy.ndarray, shape (K,)
        ``y_k = (2 k - (K - 1)) / (K - 1)``, from -1 to 1, exactly antisymmetric
        (``y[K-1-k] == -y[k]`` bit for bit), strictly increasing.
    """
    if int(n_points) != n_points or n_points < 2:
        raise ValueError(f"the number of output points K must be an integer >= 2, got {n_points}")
    k = np.arange(int(n_points), dtype=float)
    return (2.0 * k - (n_points - 1)) / (n_points - 1)
