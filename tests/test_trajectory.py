import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from model.trajectory import PROFILES, WaypointTrajectory, time_law

SQUARE = WaypointTrajectory(
    start=(0.135, 0.30),
    waypoints=((0.10, 0.27), (0.17, 0.27), (0.17, 0.33), (0.10, 0.33), (0.10, 0.27)),
)


def test_quintic_boundary_conditions():
    s, ds, dds = time_law(np.array([0.0, 1.0]), "quintic")
    np.testing.assert_allclose(s, [0.0, 1.0])
    np.testing.assert_allclose(ds, [0.0, 0.0])
    np.testing.assert_allclose(dds, [0.0, 0.0])
    s, ds, dds = time_law(np.array([0.5]), "quintic")
    assert (
        s[0] == pytest.approx(0.5) and ds[0] == pytest.approx(1.875) and dds[0] == pytest.approx(0)
    )


def test_quintic_is_the_default_time_law():
    u = np.linspace(-0.1, 1.1, 25)
    np.testing.assert_array_equal(np.stack(time_law(u)), np.stack(time_law(u, "quintic")))
    assert WaypointTrajectory(start=(0.135, 0.30), waypoints=((0.10, 0.27),)).profile == "quintic"


def test_square_timing_and_corners():
    assert SQUARE.duration == pytest.approx(3.0)
    ends = np.cumsum(SQUARE.segment_duration)
    p, v, a = SQUARE.sample(np.concatenate([[0.0], ends, [3.0]]))
    np.testing.assert_allclose(p[:-1], SQUARE.corners, atol=1e-15)
    np.testing.assert_allclose(p[-1], SQUARE.corners[-1])
    assert np.all(v == 0.0) and np.all(a == 0.0)
    t = np.linspace(0, 3, 30001)
    _, v, _ = SQUARE.sample(t)
    peak = np.max(np.linalg.norm(v, axis=1))
    assert peak == pytest.approx(1.875 * 0.07 / 0.5, rel=1e-6)  # 0.2625 m/s on a 0.07 m side
    assert 0.216 <= peak <= 0.3  # the paper's velocity range


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 2.999))
def test_velocity_and_acceleration_are_derivatives(t0):
    h = 1e-6
    p, v, a = SQUARE.sample([t0 - h, t0, t0 + h])
    np.testing.assert_allclose((p[2] - p[0]) / (2 * h), v[1], atol=1e-6)
    np.testing.assert_allclose((v[2] - v[0]) / (2 * h), a[1], atol=2e-3)


def test_acceleration_is_continuous():
    t = np.linspace(0, 3, 60001)
    _, _, a = SQUARE.sample(t)
    assert np.max(np.abs(np.diff(a, axis=0))) < 1e-2  # no jumps: peak |a| is about 1.6 m/s^2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"waypoints": ()}, "at least one waypoint"),
        ({"waypoints": ((0.1, np.nan),)}, "waypoint 0"),
        ({"segment_duration": 0.0}, "segment_duration"),
        ({"segment_duration": (0.5, 0.5)}, "2 values for 1 waypoints"),
        ({"hold_duration": -1.0}, "hold_duration"),
        ({"start": (0.1, 0.2, 0.3)}, "start"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    base = {"start": (0.135, 0.30), "waypoints": ((0.10, 0.27),)}
    with pytest.raises(ValueError, match=match):
        WaypointTrajectory(**{**base, **kwargs})


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_every_profile_is_rest_to_rest_and_monotone(profile):
    u = np.linspace(0, 1, 1001)
    s, ds, dds = time_law(u, profile)
    assert s[0] == 0.0 and s[-1] == pytest.approx(1.0)
    assert ds[0] == 0.0 and ds[-1] == 0.0 and np.all(ds >= -1e-12)
    h = 1e-6
    mid = np.array([0.3, 0.7])
    up, _, _ = time_law(mid + h, profile)
    down, _, _ = time_law(mid - h, profile)
    np.testing.assert_allclose((up - down) / (2 * h), time_law(mid, profile)[1], rtol=1e-6)


def test_cubic_acceleration_steps_where_quintic_is_continuous():
    for profile, jumps in (("cubic", True), ("quintic", False)):
        _, _, dds = time_law(np.array([1e-9, 1 - 1e-9]), profile)
        assert bool(np.max(np.abs(dds)) > 1.0) is jumps, profile
    with pytest.raises(ValueError, match="unknown profile"):
        WaypointTrajectory(start=(0.1, 0.3), waypoints=((0.1, 0.27),), profile="linear")
