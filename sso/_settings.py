"""Validated settings of one SSO run and the checks of the keywords that make them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

Boundary = Literal["clip", "reflect"]
Distance = Literal["normalized", "raw"]


@dataclass(frozen=True)
class Settings:
    """Validated settings of one run of :func:`minimize` (internal: it takes keywords).

    Attributes
    ----------
    lower, upper : tuple of float
        The box.
    n_spiders : int
        Population size ``N``.
    n_iterations : int
        Maximum number of iterations.
    pf : float
        Probability of the attraction move of a female.
    max_nfev : int or None
        Evaluation budget.
    f_target : float or None
        Stop once a cost at or below this is found.
    boundary : {"clip", "reflect"}
        How moved positions are brought back into the box.
    distance : {"normalized", "raw"}
        Space in which distances and the mating radius are measured.
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    n_spiders: int = 30
    n_iterations: int = 30
    pf: float = 0.7
    max_nfev: int | None = None
    f_target: float | None = None
    boundary: Boundary = "clip"
    distance: Distance = "normalized"

    @property
    def dim(self) -> int:
        """Number of variables ``d``."""
        return len(self.lower)

    def signature(self) -> dict[str, Any]:
        """Return the settings that a checkpoint must share with the run resuming it."""
        return {
            "lower": self.lower,
            "upper": self.upper,
            "n_spiders": self.n_spiders,
            "pf": self.pf,
            "boundary": self.boundary,
            "distance": self.distance,
        }


def _parse_bounds(bounds: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if hasattr(bounds, "lb") and hasattr(bounds, "ub"):  # e.g. scipy.optimize.Bounds
        lb = np.atleast_1d(np.asarray(bounds.lb, dtype=float))
        ub = np.atleast_1d(np.asarray(bounds.ub, dtype=float))
        if lb.shape != ub.shape or lb.ndim != 1:
            raise ValueError("bounds.lb and bounds.ub must be 1-D and of equal length")
        arr = np.stack([lb, ub], axis=1)
    else:
        try:
            arr = np.asarray(bounds, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                "bounds must be a sequence of (low, high) pairs or an array of shape (d, 2)"
            ) from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(
            "bounds must be a sequence of (low, high) pairs or an array of shape (d, 2), "
            f"got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("bounds must be finite")
    bad = np.flatnonzero(arr[:, 0] >= arr[:, 1])
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"bounds must have low < high; variable {i} has ({arr[i, 0]}, {arr[i, 1]})"
        )
    with np.errstate(over="ignore"):
        span = arr[:, 1] - arr[:, 0]
    bad = np.flatnonzero(~np.isfinite(span))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"bounds of variable {i}, ({arr[i, 0]}, {arr[i, 1]}), have a span high - low that "
            f"overflows to {span[i]}: the span must be finite (below {np.finfo(float).max:.4g})"
        )
    return tuple(map(float, arr[:, 0])), tuple(map(float, arr[:, 1]))


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)
