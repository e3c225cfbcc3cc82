"""Type-1 and interval Type-2 PD-like Mamdani fuzzy controllers.

Both controllers map the normalised error ``e`` and error rate ``de`` (dimensionless,
saturated to [-1, 1]) to a normalised output ``u`` in [-1, 1], through: triangular
fuzzification, the rule base of the paper's Table 1 (``min`` for AND), ``min``
implication, ``max`` aggregation over K output points, then the discrete centroid (T1) or
Karnik-Mendel type reduction to ``[y_l, y_r]`` and ``u = (y_l + y_r) / 2`` (IT2).

NaN handling: a NaN input gives NaN outputs (``u``, ``y_l``, ``y_r``); ``+-inf``
saturates to ``+-1`` like any input beyond the universe.

Examples
--------
>>> from fuzzy import T1Controller, IT2Controller
>>> t1, it2 = T1Controller(), IT2Controller()
>>> float(t1(0.0, 0.0)), float(it2(0.0, 0.0))
(0.0, 0.0)
>>> u, y_l, y_r = it2.function(0.3, -0.1)
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from fuzzy import inference
from fuzzy.controller_settings import (
    DEFAULT_IT2_PARTITION,
    DEFAULT_T1_PARTITION,
    TYPE_REDUCERS,
    IT2Settings,
    T1Settings,
)
from fuzzy.rules import rules_by_consequent
from fuzzy.sets import output_grid, triangle

__all__ = [
    "T1Settings",
    "IT2Settings",
    "T1Controller",
    "IT2Controller",
    "TYPE_REDUCERS",
    "DEFAULT_T1_PARTITION",
    "DEFAULT_IT2_PARTITION",
]


def _supports(partition: Any) -> list[tuple[float, float]]:
    """Numeric open supports of a partition's sets (or known supersets of them)."""
    given = getattr(partition, "supports", None)
    return list(given) if given is not None else [(t.left, t.right) for t in partition.sets]


def _strengths(e_s: ca.SX, de_s: ca.SX, error: Any, rate: Any, groups):
    """Firing strength per output label from the saturated inputs.

    ``error`` and ``rate`` are partitions, or any object with ``sets`` (each with ``left,
    peak, right, height``, possibly symbolic) and numeric ``supports`` that contain them.
    """
    return inference.rule_strengths(
        [triangle(e_s, t, inference.minimum, inference.maximum) for t in error.sets],
        [triangle(de_s, t, inference.minimum, inference.maximum) for t in rate.sets],
        groups,
        _supports(error),
        _supports(rate),
    )


def _max_height(*partitions: Any) -> float:
    """Upper bound on any firing strength: min over inputs of their largest apex.

    A partition with a numeric ``max_height`` attribute (symbolic heights) gives that bound.
    """
    return min(getattr(p, "max_height", None) or max(t.height for t in p.sets) for p in partitions)


class _Controller:
    """Shared machinery: settings, CasADi functions, numpy evaluation, C export."""

    _settings_class: ClassVar[type]
    _name: ClassVar[str]
    output_names: ClassVar[tuple[str, ...]]

    def __init__(self, **settings: Any) -> None:
        self.settings = self._settings_class(**settings)
        self.y = output_grid(self.settings.n_points)
        self.y.setflags(write=False)
        self._groups = rules_by_consequent(self.settings.rule_table, self._output_labels())
        e, de = ca.SX.sym("e"), ca.SX.sym("de")
        outputs = self._graph(e, de)
        self.function = ca.Function(
            self._name, [e, de], list(outputs), ["e", "de"], list(self.output_names)
        )
        k_p, k_d, k_o = ca.SX.sym("k_p"), ca.SX.sym("k_d"), ca.SX.sym("k_o")
        u = self.function(k_p * e, k_d * de)
        u = u[0] if isinstance(u, tuple | list) else u
        self.pd_function = ca.Function(
            self._name + "_pd",
            [e, de, k_p, k_d, k_o],
            [k_o * u],
            ["e", "de", "k_p", "k_d", "k_o"],
            ["u"],
        )
        self._maps: dict[int, ca.Function] = {}

    @classmethod
    def from_settings(cls, settings: Any) -> _Controller:
        """Build a controller from a settings object.

        Parameters
        ----------
        settings : T1Settings or IT2Settings
            Settings of this controller's type.

        Returns
        -------
        T1Controller or IT2Controller
        """
        if not isinstance(settings, cls._settings_class):
            want, got = cls._settings_class.__name__, type(settings).__name__
            raise ValueError(f"{cls.__name__} needs {want}, got {got}")
        return cls(**{f.name: getattr(settings, f.name) for f in fields(settings)})

    def __reduce__(self):
        """Pickle by settings (the CasADi graphs are rebuilt on load)."""
        return (type(self).from_settings, (self.settings,))

    # -- subclass hooks -------------------------------------------------------------
    def _output_labels(self) -> tuple[str, ...]:
        return self.settings.output.labels

    def _graph(self, e: ca.SX, de: ca.SX) -> tuple[ca.SX, ...]:  # pragma: no cover
        raise NotImplementedError

    # -- evaluation -----------------------------------------------------------------
    def evaluate(self, e: Any, de: Any) -> tuple[np.ndarray, ...]:
        """Evaluate every output of :attr:`function` on numpy arrays (CasADi VM).

        Parameters
        ----------
        e, de : array_like
            Scaled error and error rate (dimensionless), broadcast together to shape S.

        Returns
        -------
        tuple of numpy.ndarray, each shape S
            One array per entry of :attr:`output_names`.
        """
        e_b, de_b = np.broadcast_arrays(np.asarray(e, dtype=float), np.asarray(de, dtype=float))
        shape = e_b.shape
        n = int(np.prod(shape, dtype=int))
        if n == 0:
            return tuple(np.zeros(shape) for _ in self.output_names)
        fmap = self._maps.get(n)
        if fmap is None:
            if len(self._maps) >= 8:
                self._maps.clear()
            fmap = self._maps[n] = self.function.map(n)
        res = fmap(e_b.reshape(1, n), de_b.reshape(1, n))
        res = res if isinstance(res, tuple | list) else (res,)
        return tuple(np.asarray(r, dtype=float).reshape(shape) for r in res)

    def __call__(self, e: Any, de: Any) -> np.ndarray:
        """Crisp output ``u`` on numpy arrays.

        Parameters
        ----------
        e, de : array_like
            Scaled error and error rate (dimensionless, saturated to [-1, 1]),
            broadcast together to shape S.

        Returns
        -------
        numpy.ndarray, shape S
            ``u`` in [-1, 1] (NaN where an input is NaN).
        """
        return self.evaluate(e, de)[0]

    def export_c(
        self, directory: Any, name: str, gains: tuple[float, float, float] | None = None
    ) -> tuple[Any, Any]:
        """Write a self-contained C99 source/header pair ``name.c``/``name.h``.

        Parameters
        ----------
        directory : str or os.PathLike
            Destination folder (created if missing).
        name : str
            C identifier used for the files and the entry point.
        gains : (k_p, k_d, k_o) or None
            If given, the PD gains are baked in; otherwise they are arguments.

        Returns
        -------
        (pathlib.Path, pathlib.Path)
            Paths of the ``.c`` and ``.h`` files. See :func:`fuzzy.export.export_c` for
            the C signatures.
        """
        from fuzzy.export import export_c

        return export_c(self, directory, name, gains)

    def __repr__(self) -> str:
        shown = ", ".join(
            f"{f.name}={getattr(self.settings, f.name)!r}"
            for f in fields(self.settings)
            if f.name in ("n_points", "type_reducer")
        )
        return f"{type(self).__name__}({shown})"


class T1Controller(_Controller):
    """Type-1 PD-like Mamdani fuzzy controller.

    Parameters
    ----------
    **settings
        Keywords of :class:`T1Settings` (every one optional; the defaults build the
        paper's controller).

    Attributes
    ----------
    settings : T1Settings
    y : numpy.ndarray, shape (K,)
        Output grid.
    function : casadi.Function
        SX ``t1_flc(e, de) -> u``, scalar in and out; inputs saturate to [-1, 1].
    pd_function : casadi.Function
        SX ``t1_flc_pd(e, de, k_p, k_d, k_o) -> u = k_o * FLC(sat(k_p e), sat(k_d de))``.
    """

    _settings_class = T1Settings
    _name = "t1_flc"
    output_names = ("u",)
    settings: T1Settings

    def _graph(self, e: ca.SX, de: ca.SX) -> tuple[ca.SX, ...]:
        s = self.settings
        e_s, de_s = inference.saturate(e), inference.saturate(de)
        strengths = _strengths(e_s, de_s, s.error, s.error_rate, self._groups)
        agg = inference.aggregate(
            strengths, s.output.grades(self.y), _max_height(s.error, s.error_rate)
        )
        u = inference.centroid(agg, self.y)
        return (inference.nan_guard(u, e_s, de_s),)


class IT2Controller(_Controller):
    """Interval Type-2 PD-like Mamdani fuzzy controller.

    Parameters
    ----------
    **settings
        Keywords of :class:`IT2Settings` (every one optional; the defaults build the
        paper's controller with the closed-form Karnik-Mendel reducer).

    Attributes
    ----------
    settings : IT2Settings
    y : numpy.ndarray, shape (K,)
        Output grid.
    function : casadi.Function
        SX ``it2_flc(e, de) -> (u, y_l, y_r)``, scalars; ``u = (y_l + y_r) / 2``.
    pd_function : casadi.Function
        SX ``it2_flc_pd(e, de, k_p, k_d, k_o) -> u = k_o * FLC(sat(k_p e), sat(k_d de))``.
    """

    _settings_class = IT2Settings
    _name = "it2_flc"
    output_names = ("u", "y_l", "y_r")
    settings: IT2Settings

    def _graph(self, e: ca.SX, de: ca.SX, lower_inputs: Any = None) -> tuple[ca.SX, ...]:
        # lower_inputs: (error, rate) lower sets replacing the settings' (see fuzzy.fou).
        s = self.settings
        e_s, de_s = inference.saturate(e), inference.saturate(de)
        sides = []
        for side in ("upper", "lower"):
            err = getattr(s.error, side + "_partition")
            rate = getattr(s.error_rate, side + "_partition")
            if side == "lower" and lower_inputs is not None:
                err, rate = lower_inputs
            out = getattr(s.output, side + "_partition")
            strengths = _strengths(e_s, de_s, err, rate, self._groups)
            sides.append(inference.aggregate(strengths, out.grades(self.y), _max_height(err, rate)))
        upper, lower = sides
        reducer = s.type_reducer
        if reducer == "closed_form":
            y_l, y_r = inference.km_closed_form(self.y, lower, upper)
        elif reducer in ("km", "ekm"):
            n_iter = s.max_iterations if s.max_iterations is not None else s.n_points + 1
            y_l, y_r = inference.km_iterative(
                self.y, lower, upper, n_iter, enhanced=reducer == "ekm"
            )
        else:
            y_l, y_r = inference.eiasc(self.y, lower, upper)
        u = (y_l + y_r) / 2.0
        return tuple(inference.nan_guard(v, e_s, de_s) for v in (u, y_l, y_r))
