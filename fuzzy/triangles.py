"""Triangular fuzzy sets: the :class:`Triangle` and the membership formula :func:`triangle`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


def triangle(
    x: Any,
    tri: Triangle,
    minimum: Callable[[Any, Any], Any],
    maximum: Callable[[Any, Any], Any],
) -> Any:
    """Evaluate a triangular membership function with a given backend.

    ``mu(x) = max(0, min((x - a) * h / (b - a), (c - x) * h / (c - b)))``.

    Parameters
    ----------
    x : array_like or casadi.SX
        Points on the universe (dimensionless), any shape the backend broadcasts.
    tri : Triangle
        The set.
    minimum, maximum : callable
        Element-wise min/max of the backend (``np.minimum``/``np.maximum`` or
        ``casadi.fmin``/``casadi.fmax``).

    Returns
    -------
    same type as ``x``
        Membership grades in ``[0, tri.height]``, same shape as ``x``.

    Notes
    -----
    The slopes are folded with the height into two constants, so a mirrored triangle
    evaluated at the mirrored point gives the bit-identical grade (``c - x`` and
    ``(-x) - (-c)`` round identically). ``np.maximum`` propagates NaN; ``casadi.fmax``
    (C99 ``fmax``) does not, which the controllers handle explicitly.
    """
    rising = tri.height / (tri.peak - tri.left)
    falling = tri.height / (tri.right - tri.peak)
    return maximum(0.0, minimum((x - tri.left) * rising, (tri.right - x) * falling))


@dataclass(frozen=True)
class Triangle:
    """A triangular fuzzy set.

    Parameters
    ----------
    left : float
        Left foot ``a`` (membership 0), dimensionless.
    peak : float
        Apex ``b`` (membership ``height``), ``left < peak < right``.
    right : float
        Right foot ``c`` (membership 0).
    height : float
        Apex grade, in ``(0, 1]``.

    Raises
    ------
    ValueError
        If the feet are not strictly ordered, a value is not finite, or the height is
        outside ``(0, 1]``.
    """

    left: float
    peak: float
    right: float
    height: float = 1.0

    def __post_init__(self) -> None:
        values = (self.left, self.peak, self.right, self.height)
        if not all(np.isfinite(float(v)) for v in values):
            raise ValueError(f"triangle parameters must be finite, got {values}")
        if not self.left < self.peak < self.right:
            raise ValueError(
                f"triangle needs left < peak < right, got ({self.left}, {self.peak}, {self.right})"
            )
        if not 0.0 < self.height <= 1.0:
            raise ValueError(f"triangle height must be in (0, 1], got {self.height}")

    @classmethod
    def symmetric(cls, centre: float, half_width: float, height: float = 1.0) -> Triangle:
        """Build an isosceles triangle.

        Parameters
        ----------
        centre : float
            Apex position (dimensionless).
        half_width : float
            Distance from apex to each foot (> 0).
        height : float
            Apex grade in ``(0, 1]``.

        Returns
        -------
        Triangle
        """
        return cls(centre - half_width, centre, centre + half_width, height)

    def mirrored(self) -> Triangle:
        """Return the triangle reflected through 0 (``x -> -x``).

        Returns
        -------
        Triangle
        """
        return Triangle(-self.right, -self.peak, -self.left, self.height)

    def __call__(self, x: Any) -> np.ndarray:
        """Evaluate on numpy input.

        Parameters
        ----------
        x : array_like
            Points, any shape.

        Returns
        -------
        numpy.ndarray
            Grades, same shape as ``x`` (NaN where ``x`` is NaN).
        """
        return triangle(np.asarray(x, dtype=float), self, np.minimum, np.maximum)

    def breakpoints(self) -> tuple[float, float, float]:
        """Return the three corners ``(left, peak, right)`` of the piecewise-linear graph."""
        return (self.left, self.peak, self.right)
