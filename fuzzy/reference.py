"""Plain-numpy reference implementation of both controllers (test oracle and benchmark).

Written literally, independently of the CasADi graphs in :mod:`fuzzy.inference`: all 49
rules are fired and aggregated one by one, the centroid is a direct sum, and the type
reducers follow their published algorithms step by step. Only the triangle formula
(:func:`fuzzy.sets.triangle`) is shared, as the single definition of a membership grade.

Shapes: inputs broadcast to shape S; aggregated sets are ``(N, K)`` arrays for
``N = prod(S)`` samples and K output points. NaN inputs propagate to NaN outputs
(``np.minimum``/``np.maximum`` propagate NaN).

Type reducers here: ``brute_force`` (every switch point of eq. 38 by direct sums,
O(K^2)), ``closed_form`` (prefix sums, vectorised), ``km`` (paper Figure 8, data-dependent
stopping), ``ekm`` (Wu and Mendel 2009, incremental sums), ``eiasc`` (Wu and Nie 2011).
The iterative ones loop in Python per sample and also report their iteration counts.

In the CasADi graphs (:mod:`fuzzy.inference`) the same reducers exist as: ``closed_form``
(default), ``km`` (unrolled ``max_iterations`` times, NaN if not converged), ``ekm``
(KM's update from EKM's initial switch points, unrolled likewise; the incremental-sum
EKM with data-dependent stopping is the numpy one here) and ``eiasc`` (unrolled over all
K - 1 positions, always exact).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from fuzzy.reference_reduction import (
    REDUCERS,
    reduce_brute_force,
    reduce_closed_form,
    reduce_eiasc,
    reduce_ekm,
    reduce_km,
)
from fuzzy.sets import Partition, output_grid

__all__ = [
    "saturate",
    "rule_firing",
    "aggregate_rules",
    "aggregate_by_consequent",
    "centroid",
    "reduce_brute_force",
    "reduce_closed_form",
    "reduce_km",
    "reduce_ekm",
    "reduce_eiasc",
    "REDUCERS",
    "t1_aggregate",
    "it2_aggregate",
    "t1_reference",
    "it2_reference",
]


def saturate(x: Any) -> np.ndarray:
    """Clip to [-1, 1] (NaN stays NaN, ``+-inf -> +-1``).

    Parameters
    ----------
    x : array_like

    Returns
    -------
    numpy.ndarray, same shape
    """
    return np.clip(np.asarray(x, dtype=float), -1.0, 1.0)


def rule_firing(
    e: np.ndarray, de: np.ndarray, error: Partition, error_rate: Partition
) -> np.ndarray:
    """Firing strength of every rule, ``w[r, c] = min(mu_rate_r(de), mu_err_c(e))``.

    Parameters
    ----------
    e, de : numpy.ndarray, shape (N,)
        Saturated inputs.
    error, error_rate : Partition
        Input sets.

    Returns
    -------
    numpy.ndarray, shape (n_rate, n_error, N)
    """
    mu_e = error.grades(e)  # (n_err, N)
    mu_de = error_rate.grades(de)  # (n_rate, N)
    return np.minimum(mu_de[:, None, :], mu_e[None, :, :])


def aggregate_rules(
    firing: np.ndarray,
    table: Sequence[Sequence[str]],
    output: Partition,
    y: np.ndarray,
) -> np.ndarray:
    """Literal Mamdani aggregation: ``max`` over all rules of ``min(w_rule, mu_conseq(y))``.

    Parameters
    ----------
    firing : numpy.ndarray, shape (n_rate, n_error, N)
        Rule firing strengths.
    table : rule table, shape (n_rate, n_error)
        Consequent labels.
    output : Partition
        Output sets.
    y : numpy.ndarray, shape (K,)
        Output grid.

    Returns
    -------
    numpy.ndarray, shape (N, K)
    """
    grades = output.grades(y)  # (n_out, K)
    agg = np.zeros((firing.shape[2], len(y)))
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            implied = np.minimum(firing[r, c][:, None], grades[output.index(label)][None, :])
            agg = np.maximum(agg, implied)
    return agg


def aggregate_by_consequent(
    firing: np.ndarray,
    table: Sequence[Sequence[str]],
    output: Partition,
    y: np.ndarray,
) -> np.ndarray:
    """Aggregation through ``F_l = max`` of the rules with consequent ``l`` (7 x K terms).

    The identity used by the CasADi graphs; tested equal to :func:`aggregate_rules`.

    Parameters
    ----------
    firing, table, output, y : numpy.ndarray, sequence, Partition, numpy.ndarray
        As :func:`aggregate_rules`.

    Returns
    -------
    numpy.ndarray, shape (N, K)
    """
    grades = output.grades(y)
    strengths = np.zeros((len(output.labels), firing.shape[2]))
    for r, row in enumerate(table):
        for c, label in enumerate(row):
            l = output.index(label)
            strengths[l] = np.maximum(strengths[l], firing[r, c])
    return np.max(np.minimum(strengths[:, :, None], grades[:, None, :]), axis=0)


def centroid(y: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Discrete centroid ``sum_k y_k mu_k / sum_k mu_k``.

    Parameters
    ----------
    y : numpy.ndarray, shape (K,)
    mu : numpy.ndarray, shape (N, K)

    Returns
    -------
    numpy.ndarray, shape (N,)
    """
    return (mu @ y) / mu.sum(axis=1)


def _flat_inputs(e: Any, de: Any) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    e_b, de_b = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(de, dtype=float))
    return saturate(e_b).ravel(), saturate(de_b).ravel(), e_b.shape


def t1_aggregate(e: Any, de: Any, settings: Any) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Aggregated T1 output set (literal 49-rule form).

    Parameters
    ----------
    e, de : array_like
        Inputs, broadcast to shape S.
    settings : fuzzy.T1Settings

    Returns
    -------
    (y, mu, S) : numpy.ndarray (K,), numpy.ndarray (N, K), tuple
    """
    e_f, de_f, shape = _flat_inputs(e, de)
    y = output_grid(settings.n_points)
    w = rule_firing(e_f, de_f, settings.error, settings.error_rate)
    return y, aggregate_rules(w, settings.rule_table, settings.output, y), shape


def t1_reference(e: Any, de: Any, settings: Any) -> np.ndarray:
    """Type-1 controller output ``u`` (numpy reference).

    Parameters
    ----------
    e, de : array_like
        Scaled error and error rate, broadcast to shape S.
    settings : fuzzy.T1Settings

    Returns
    -------
    numpy.ndarray, shape S
    """
    y, mu, shape = t1_aggregate(e, de, settings)
    return centroid(y, mu).reshape(shape)


def it2_aggregate(
    e: Any, de: Any, settings: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple]:
    """Aggregated IT2 lower and upper output sets (literal 49-rule form).

    Parameters
    ----------
    e, de : array_like
        Inputs, broadcast to shape S.
    settings : fuzzy.IT2Settings

    Returns
    -------
    (y, lower, upper, S) : (K,), (N, K), (N, K), tuple
    """
    e_f, de_f, shape = _flat_inputs(e, de)
    y = output_grid(settings.n_points)
    sets = []
    for side in ("lower_partition", "upper_partition"):
        w = rule_firing(
            e_f, de_f, getattr(settings.error, side), getattr(settings.error_rate, side)
        )
        sets.append(aggregate_rules(w, settings.rule_table, getattr(settings.output, side), y))
    return y, sets[0], sets[1], shape


def it2_reference(
    e: Any, de: Any, settings: Any, reducer: str = "closed_form"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """IT2 controller outputs ``(u, y_l, y_r)`` (numpy reference).

    Parameters
    ----------
    e, de : array_like
        Scaled error and error rate, broadcast to shape S.
    settings : fuzzy.IT2Settings
    reducer : str
        A key of :data:`REDUCERS`.

    Returns
    -------
    (u, y_l, y_r) : numpy.ndarray, each shape S
    """
    y, lower, upper, shape = it2_aggregate(e, de, settings)
    with np.errstate(invalid="ignore"):
        y_l, y_r = REDUCERS[reducer](y, lower, upper)
    return tuple(v.reshape(shape) for v in ((y_l + y_r) / 2.0, y_l, y_r))
