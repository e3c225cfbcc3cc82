"""Desired end-effector trajectories: rest-to-rest polynomial moves through waypoints.

A :class:`WaypointTrajectory` starts at rest at ``start``, moves to each waypoint in turn
along a straight line, and holds the last waypoint for ``hold_duration``. The time law of
each move is a rest-to-rest polynomial ``s(u)``, ``u`` the normalised time:

* ``"quintic"`` (default) ``10 u^3 - 15 u^4 + 6 u^5``: zero velocity and acceleration at
  both ends, so the acceleration is continuous, as the paper asks of a high-speed robot;
* ``"cubic"`` ``3 u^2 - 2 u^3``: continuous velocity, acceleration steps at the corners;
* ``"septic"`` ``35 u^4 - 84 u^5 + 70 u^6 - 20 u^7``: continuous jerk as well.

Examples
--------
>>> from model.trajectory import WaypointTrajectory
>>> square = WaypointTrajectory(start=(0.135, 0.30), waypoints=((0.10, 0.27), (0.17, 0.27)))
>>> square.duration
1.5
>>> p, v, a = square.sample([0.0, 0.25, 1.5])
>>> p.shape
(3, 2)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["PROFILES", "WaypointTrajectory", "time_law"]

# Coefficients of s(u) = sum c_k u^k, lowest power first.
PROFILES: dict[str, tuple[float, ...]] = {
    "cubic": (0.0, 0.0, 3.0, -2.0),
    "quintic": (0.0, 0.0, 0.0, 10.0, -15.0, 6.0),
    "septic": (0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0),
}


def time_law(u: np.ndarray, profile: str = "quintic") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Evaluate a rest-to-rest time law of :data:`PROFILES` and its derivatives.

    Parameters
    ----------
    u : array_like
        Normalised time in [0, 1]; values outside are clipped (rest before and after).
    profile : str
        A key of :data:`PROFILES`.

    Returns
    -------
    s, ds, dds : numpy.ndarray
        Path fraction in [0, 1] and its first and second derivatives with respect to ``u``
        (zero outside the open interval).
    """
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}; choose from {sorted(PROFILES)}")
    law = np.polynomial.Polynomial(PROFILES[profile])
    u = np.asarray(u, dtype=float)
    inside = (u > 0.0) & (u < 1.0)
    u = np.clip(u, 0.0, 1.0)
    return law(u), np.where(inside, law.deriv(1)(u), 0.0), np.where(inside, law.deriv(2)(u), 0.0)


def _point(value: Sequence[float], what: str) -> tuple[float, float]:
    point = np.asarray(value, dtype=float)
    if point.shape != (2,) or not np.all(np.isfinite(point)):
        raise ValueError(f"{what} must be a finite (x, y) pair in metres, got {value!r}")
    return float(point[0]), float(point[1])


@dataclass(frozen=True)
class WaypointTrajectory:
    """Straight rest-to-rest moves from ``start`` through ``waypoints``, then a hold.

    Parameters
    ----------
    start : (float, float)
        Initial end-effector position, m; the robot is at rest there at t = 0.
    waypoints : sequence of (float, float)
        Positions reached in turn, m; one move per waypoint.
    segment_duration : float or sequence of float
        Duration of each move, s (one value for all moves, or one per waypoint).
    hold_duration : float
        Time spent at rest on the last waypoint, s.
    profile : str
        Time law of every move, a key of :data:`PROFILES` (default ``"quintic"``).
    """

    start: tuple[float, float]
    waypoints: tuple[tuple[float, float], ...]
    segment_duration: float | tuple[float, ...] = 0.5
    hold_duration: float = 0.5
    profile: str = "quintic"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "start"))
        points = tuple(_point(w, f"waypoint {i}") for i, w in enumerate(tuple(self.waypoints)))
        if not points:
            raise ValueError("a trajectory needs at least one waypoint")
        object.__setattr__(self, "waypoints", points)
        durations = np.atleast_1d(np.asarray(self.segment_duration, dtype=float))
        if durations.size == 1:
            durations = np.repeat(durations, len(points))
        if durations.shape != (len(points),):
            raise ValueError(
                f"segment_duration has {durations.size} values for {len(points)} waypoints"
            )
        if not np.all(np.isfinite(durations)) or np.any(durations <= 0.0):
            raise ValueError(
                f"segment_duration must be positive and finite, got {self.segment_duration!r}"
            )
        if self.profile not in PROFILES:
            raise ValueError(f"unknown profile {self.profile!r}; choose from {sorted(PROFILES)}")
        if not np.isfinite(self.hold_duration) or self.hold_duration < 0.0:
            raise ValueError(f"hold_duration must be >= 0 s, got {self.hold_duration!r}")
        object.__setattr__(self, "segment_duration", tuple(float(d) for d in durations))

    @property
    def duration(self) -> float:
        """Total duration, s: every move plus the final hold."""
        return float(sum(self.segment_duration) + self.hold_duration)

    @property
    def corners(self) -> np.ndarray:
        """The start and every waypoint, shape (n_waypoints + 1, 2), m."""
        return np.array((self.start, *self.waypoints))

    def sample(self, t: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired position, velocity and acceleration at the times ``t``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s. Before 0 the trajectory rests at ``start``; after the last move it
            rests at the last waypoint.

        Returns
        -------
        p, v, a : numpy.ndarray, shape (n, 2)
            Position (m), velocity (m/s) and acceleration (m/s^2).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1:
            raise ValueError(f"t must be one-dimensional, got shape {t.shape}")
        corners = self.corners
        p = np.repeat(corners[:1], t.size, axis=0)
        v = np.zeros_like(p)
        a = np.zeros_like(p)
        begin = 0.0
        for k, duration in enumerate(self.segment_duration):
            delta = corners[k + 1] - corners[k]
            s, ds, dds = time_law((t - begin) / duration, self.profile)
            started = t >= begin
            p[started] = corners[k] + s[started, None] * delta
            moving = started & (t < begin + duration)
            v[moving] = ds[moving, None] * delta / duration
            a[moving] = dds[moving, None] * delta / duration**2
            begin += duration
        return p, v, a
