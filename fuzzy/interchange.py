"""What the ``.fis`` (:mod:`fuzzy.fis`) and FML (:mod:`fuzzy.fml`) readers and writers share.

Both write one joint's controller on the normalised universe ``[-1, 1]`` with the joint's
gains ``(K_p, K_d, K_o)`` (1/rad, s/rad, N m), every number as the shortest text that reads
back to the same double, and read it back as an :class:`InterchangeController`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from fuzzy.controllers import IT2Controller, IT2Settings, T1Controller, T1Settings
from fuzzy.sets import IT2Partition, Partition, Triangle

__all__ = [
    "GAIN_KEYS",
    "InterchangeController",
    "settings_of",
    "check_gains",
    "number_text",
    "finite_number",
    "extension_values",
    "lower_foot",
    "lag_for",
    "lags_of",
    "lower_triangle",
    "format_errors",
    "build_partition",
    "build_controller",
    "read_text",
]

#: The gains' names, in their order: ``(K_p, K_d, K_o)`` in 1/rad, s/rad and N m.
GAIN_KEYS = ("K_p", "K_d", "K_o")
#: The largest K (output grid points) the readers accept: far beyond any controller's K = 101
#: (ours, MATLAB's default), a few MB of arrays; more (200000000: over 10 GB) is refused.
MAX_POINTS = 100_001


@dataclass(frozen=True)
class InterchangeController:
    """A controller read from an interchange file (``.fis`` or FML).

    Parameters
    ----------
    settings : fuzzy.T1Settings or fuzzy.IT2Settings
        Every set, the rule table, K and (IT2) the type reducer.
    gains : (float, float, float) or None
        ``(K_p, K_d, K_o)`` in 1/rad, s/rad and N m, or None when the file has none.
    name : str
        The system's name in the file.
    """

    settings: T1Settings | IT2Settings
    gains: tuple[float, float, float] | None
    name: str

    @property
    def kind(self) -> str:
        """``"t1"`` or ``"it2"``."""
        return "it2" if isinstance(self.settings, IT2Settings) else "t1"

    @cached_property
    def controller(self) -> T1Controller | IT2Controller:
        """The rebuilt controller (built once, on first access)."""
        return (IT2Controller if self.kind == "it2" else T1Controller).from_settings(self.settings)


def settings_of(controller: Any) -> T1Settings | IT2Settings:
    """Settings of a controller, or the settings themselves.

    Parameters
    ----------
    controller : T1Controller, IT2Controller, T1Settings or IT2Settings
        The controller.

    Returns
    -------
    T1Settings or IT2Settings
    """
    settings = getattr(controller, "settings", controller)
    if not isinstance(settings, T1Settings | IT2Settings):
        raise ValueError(f"expected a T1/IT2 controller or its settings, got {controller!r}")
    return settings


def check_gains(gains: Any) -> tuple[float, float, float] | None:
    """``(K_p, K_d, K_o)`` as three finite floats, or None.

    Parameters
    ----------
    gains : sequence of 3 numbers or None
        The joint's gains (1/rad, s/rad, N m).

    Returns
    -------
    tuple of float or None
    """
    if gains is None:
        return None
    values = tuple(float(g) for g in gains)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"gains must be three finite numbers (K_p, K_d, K_o), got {gains!r}")
    return values  # type: ignore[return-value]


def number_text(x: float) -> str:
    """The shortest text that ``float`` reads back to the same double (``repr``).

    Parameters
    ----------
    x : float
        A number (any unit; the text carries no unit).

    Returns
    -------
    str
        For example ``"0.1"``, ``"-1.0"``, ``"1e-300"``.
    """
    return repr(float(x))


def finite_number(raw: str, fail: Callable[[str], NoReturn]) -> float:
    """A number read from text, finite.

    Parameters
    ----------
    raw : str
        The text (any unit).
    fail : callable
        ``fail(what)`` raises the reader's format error, with ``what`` ``"a number"`` when
        ``raw`` is not a number and ``"finite"`` when it is infinite or NaN.

    Returns
    -------
    float
    """
    try:
        value = float(raw)
    except ValueError:
        fail("a number")
    if not math.isfinite(value):
        fail("finite")
    return value


def extension_values(settings: T1Settings | IT2Settings, gains: Any) -> dict[str, str]:
    """What neither format has a field for, as text, in the order ``.fis`` writes it.

    Parameters
    ----------
    settings : T1Settings or IT2Settings
        The controller's settings.
    gains : (float, float, float) or None
        ``(K_p, K_d, K_o)`` in 1/rad, s/rad and N m (checked, see :func:`check_gains`).

    Returns
    -------
    dict of str to str
        ``K_p``, ``K_d``, ``K_o`` (when there are gains, see :func:`number_text`), then
        ``n_points`` (K) and, for IT2, ``type_reducer`` and ``max_iterations`` (when set).
    """
    values = {}
    if gains is not None:
        values.update(zip(GAIN_KEYS, map(number_text, gains), strict=True))
    values["n_points"] = str(settings.n_points)
    if isinstance(settings, IT2Settings):
        values["type_reducer"] = settings.type_reducer
        if settings.max_iterations is not None:
            values["max_iterations"] = str(settings.max_iterations)
    return values


def lower_foot(foot: float, apex: float, lag: float) -> float:
    """MATLAB's lower-MF foot for a lag: ``foot + lag (apex - foot)`` (either side).

    Parameters
    ----------
    foot, apex : float
        A foot and the apex of the upper triangle (dimensionless).
    lag : float
        The lag, in [0, 1): the upper grade at which the lower MF starts rising.

    Returns
    -------
    float
        The lower triangle's foot on that side.
    """
    return foot + lag * (apex - foot)


def lag_for(foot: float, apex: float, target: float, what: str) -> float:
    """The lag that rebuilds ``target`` exactly through :func:`lower_foot`.

    Parameters
    ----------
    foot, apex : float
        A foot and the apex of the upper triangle (dimensionless).
    target : float
        The lower triangle's foot on the same side (dimensionless).
    what : str
        The set's name, for error messages.

    Returns
    -------
    float
        The lag, in [0, 1).

    Raises
    ------
    ValueError
        When ``target`` is outside the upper support or no double rebuilds it.
    """
    guess = (target - foot) / (apex - foot)
    if not 0.0 <= guess < 1.0:
        raise ValueError(f"{what}: the lower foot {target!r} is not inside the upper support")
    lag = guess
    for _ in range(64):  # the rebuilt foot is monotone in the lag: walk towards the target
        if lower_foot(foot, apex, lag) == target:
            return lag
        low = lower_foot(foot, apex, lag) < target
        lag = float(np.nextafter(lag, np.inf if low == (apex > foot) else -np.inf))
    raise ValueError(f"{what}: no lag rebuilds the lower foot {target!r} exactly")


def lags_of(upper: Triangle, lower: Triangle, what: str) -> tuple[float, float]:
    """MATLAB's ``[LagL LagR]`` of a lower triangle under an upper one.

    Parameters
    ----------
    upper : fuzzy.sets.Triangle
        The upper MF (dimensionless breakpoints).
    lower : fuzzy.sets.Triangle
        The lower MF, with the upper apex.
    what : str
        The set's name, for error messages.

    Returns
    -------
    (float, float)
        The left and the right lag, each in [0, 1), that rebuild the lower feet exactly.

    Raises
    ------
    ValueError
        When the apexes differ or a lower foot cannot be rebuilt (see :func:`lag_for`).
    """
    if lower.peak != upper.peak:
        raise ValueError(f"{what}: MATLAB's lower MF shares the upper apex {upper.peak!r}")
    return (
        lag_for(upper.left, upper.peak, lower.left, what),
        lag_for(upper.right, upper.peak, lower.right, what),
    )


def lower_triangle(abc: Sequence[float], scale: float, lags: Sequence[float]) -> Triangle:
    """The lower MF that MATLAB's ``[a b c],Scale,[LagL LagR]`` describes.

    Parameters
    ----------
    abc : sequence of 3 floats
        The upper triangle's feet and apex ``[a, b, c]`` (dimensionless).
    scale : float
        The lower triangle's height, in (0, 1].
    lags : sequence of 1 or 2 floats
        ``[LagL, LagR]``, each in [0, 1); one lag stands for both sides.

    Returns
    -------
    fuzzy.sets.Triangle
        Apex ``b``, height ``scale``, feet ``lower_foot(a, b, LagL)`` and
        ``lower_foot(c, b, LagR)``.
    """
    if len(lags) not in (1, 2) or not all(0.0 <= g < 1.0 for g in lags):
        raise ValueError("the lag must be one or two numbers in [0, 1)")
    lag_l, lag_r = lags if len(lags) == 2 else (lags[0], lags[0])
    a, b, c = abc
    return Triangle(lower_foot(a, b, lag_l), b, lower_foot(c, b, lag_r), scale)


@contextmanager
def format_errors(
    own: type[ValueError], fail: Callable[[str], NoReturn], prefix: str = ""
) -> Iterator[None]:
    """Turn a ValueError raised inside into the reader's format error.

    Parameters
    ----------
    own : type
        The reader's format error (a ValueError subclass): raised inside, it passes unchanged.
    fail : callable
        ``fail(message)`` raises the reader's format error; called with ``prefix`` and the
        text of any other ValueError (a set that refuses what was read).
    prefix : str
        Put before the error's text.
    """
    try:
        yield
    except ValueError as error:
        if isinstance(error, own):
            raise
        fail(f"{prefix}{error}")


def build_partition(
    labels: Sequence[str],
    uppers: Sequence[Triangle],
    lowers: Sequence[Triangle] | None,
    fail: Callable[[str], NoReturn],
) -> Partition | IT2Partition:
    """A read variable's partition: type-1, or interval type-2 when it has lower MFs.

    Parameters
    ----------
    labels : sequence of str
        The labels, in order.
    uppers : sequence of fuzzy.sets.Triangle
        One set per label (the upper MFs for IT2), on the normalised universe.
    lowers : sequence of fuzzy.sets.Triangle or None
        The lower MFs, one per label, or None for a type-1 partition.
    fail : callable
        ``fail(message)`` raises the reader's format error; called when the partition
        refuses the sets.

    Returns
    -------
    fuzzy.Partition or fuzzy.IT2Partition
    """
    try:
        if lowers is None:
            return Partition(tuple(labels), tuple(uppers))
        return IT2Partition(tuple(labels), tuple(uppers), tuple(lowers))
    except ValueError as error:
        fail(str(error))


def build_controller(
    it2: bool,
    fields: Mapping[str, Any],
    gains: tuple[float, ...] | None,
    name: str,
    fail: Callable[[str], NoReturn],
) -> InterchangeController:
    """The read controller, from the settings' fields.

    Parameters
    ----------
    it2 : bool
        Whether the fields are of :class:`fuzzy.IT2Settings` (else :class:`fuzzy.T1Settings`).
    fields : mapping of str to object
        The settings' keyword arguments: partitions, ``rule_table``, ``n_points``, ...
    gains : tuple of 3 floats or None
        ``(K_p, K_d, K_o)`` in 1/rad, s/rad and N m, or None.
    name : str
        The system's name in the file.
    fail : callable
        ``fail(message)`` raises the reader's format error; called when the settings refuse
        the fields.

    Returns
    -------
    InterchangeController
    """
    try:
        settings = (IT2Settings if it2 else T1Settings)(**fields)
    except ValueError as error:
        fail(str(error))
    return InterchangeController(settings, gains, name)  # type: ignore[arg-type]


def read_text(path: str | Path, error: type[ValueError]) -> tuple[str, str]:
    """A file's UTF-8 text and its name, or ``error`` saying why it cannot be read.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    error : type
        The reader's format error (a ValueError subclass), raised with ``"{path}: cannot be
        read: ..."`` for an unreadable file or text that is not UTF-8.

    Returns
    -------
    (str, str)
        The text, and the path as text (for the reader's messages).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot be read: {exc}") from None
    return text, str(path)
