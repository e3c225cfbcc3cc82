"""Benchmark cost functions, in batch form, with an optional shifted optimum.

Each function takes ``X`` of shape (n, d) (or a single point of shape (d,))
and returns the costs of shape (n,) (or a float).  :func:`problem` builds
the centred or shifted variants used by the tests and the benchmark.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def _rows(x: ArrayLike) -> tuple[FloatArray, bool]:
    a = np.asarray(x, dtype=float)
    return np.atleast_2d(a), a.ndim == 1


def _out(v: FloatArray, single: bool) -> FloatArray | float:
    return float(v[0]) if single else v


def sphere(x: ArrayLike) -> FloatArray | float:
    """Sphere, ``sum x_i^2``; minimum 0 at 0.

    Parameters
    ----------
    x : array_like, shape (n, d) or (d,)
        Points.

    Returns
    -------
    ndarray of shape (n,), or float for a single point
        Costs.
    """
    a, single = _rows(x)
    return _out(np.einsum("ij,ij->i", a, a), single)


def rosenbrock(x: ArrayLike) -> FloatArray | float:
    """Rosenbrock, ``sum 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2``; minimum 0 at 1.

    Parameters
    ----------
    x : array_like, shape (n, d) or (d,)
        Points.

    Returns
    -------
    ndarray of shape (n,), or float for a single point
        Costs.
    """
    a, single = _rows(x)
    v = np.sum(100.0 * (a[:, 1:] - a[:, :-1] ** 2) ** 2 + (1.0 - a[:, :-1]) ** 2, axis=1)
    return _out(v, single)


def rastrigin(x: ArrayLike) -> FloatArray | float:
    """Rastrigin, ``10 d + sum x_i^2 - 10 cos(2 pi x_i)``; minimum 0 at 0.

    Parameters
    ----------
    x : array_like, shape (n, d) or (d,)
        Points.

    Returns
    -------
    ndarray of shape (n,), or float for a single point
        Costs.
    """
    a, single = _rows(x)
    v = 10.0 * a.shape[1] + np.sum(a * a - 10.0 * np.cos(2.0 * np.pi * a), axis=1)
    return _out(v, single)


def ackley(x: ArrayLike) -> FloatArray | float:
    """Ackley; minimum 0 at 0.

    Parameters
    ----------
    x : array_like, shape (n, d) or (d,)
        Points.

    Returns
    -------
    ndarray of shape (n,), or float for a single point
        Costs.
    """
    a, single = _rows(x)
    d = a.shape[1]
    s1 = np.sqrt(np.sum(a * a, axis=1) / d)
    s2 = np.sum(np.cos(2.0 * np.pi * a), axis=1) / d
    v = -20.0 * np.exp(-0.2 * s1) - np.exp(s2) + 20.0 + np.e
    return _out(np.maximum(v, 0.0), single)


#: The standard box (per coordinate) and natural optimum of each function.
FUNCTIONS: dict[str, tuple[Callable[[ArrayLike], FloatArray | float], float, float, float]] = {
    "sphere": (sphere, -5.12, 5.12, 0.0),
    "rosenbrock": (rosenbrock, -5.0, 10.0, 1.0),
    "rastrigin": (rastrigin, -5.12, 5.12, 0.0),
    "ackley": (ackley, -32.768, 32.768, 0.0),
}

#: Where the shifted optimum lies, as fractions of each side of the box.
SHIFT_FRACTIONS = (0.82, 0.21, 0.74, 0.15, 0.88, 0.3, 0.69, 0.12, 0.77)


@dataclass(frozen=True)
class Problem:
    """A test problem: batch cost function, box and known optimum.

    Attributes
    ----------
    name : str
        E.g. ``"sphere"`` or ``"sphere-shifted"``.
    bounds : ndarray, shape (d, 2)
        The box.
    optimum : ndarray, shape (d,)
        The minimiser; the minimum is 0.
    """

    name: str
    bounds: FloatArray
    optimum: FloatArray
    _base: Callable[[ArrayLike], FloatArray | float]
    _offset: FloatArray

    def __call__(self, x: ArrayLike) -> FloatArray | float:
        """Cost of ``x`` (shape (n, d) or (d,))."""
        return self._base(np.asarray(x, dtype=float) - self._offset)


def problem(name: str, dim: int = 9, shifted: bool = False) -> Problem:
    """Build a test problem.

    Parameters
    ----------
    name : {"sphere", "rosenbrock", "rastrigin", "ackley"}
        Base function.
    dim : int
        Dimension (at most 9 when shifted).
    shifted : bool
        Move the optimum from its natural place (the centre of the box for
        Sphere, Rastrigin and Ackley) to ``low + SHIFT_FRACTIONS * (high -
        low)``, far from the centre.

    Returns
    -------
    Problem
        Callable batch cost function with its box and optimum.
    """
    base, low, high, natural = FUNCTIONS[name]
    bounds = np.tile([low, high], (dim, 1)).astype(float)
    if shifted:
        if dim > len(SHIFT_FRACTIONS):
            raise ValueError(f"shifted problems have at most {len(SHIFT_FRACTIONS)} dimensions")
        optimum = low + np.asarray(SHIFT_FRACTIONS[:dim]) * (high - low)
    else:
        optimum = np.full(dim, natural)
    offset = optimum - natural
    label = f"{name}-shifted" if shifted else name
    return Problem(name=label, bounds=bounds, optimum=optimum, _base=base, _offset=offset)
