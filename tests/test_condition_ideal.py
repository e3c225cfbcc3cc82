"""Conditions in the loop: each off is the ideal loop bit for bit; any is finite or flagged."""

import math

import numpy as np
import pytest
from _condition_cases import _same, _simulate
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from model.conditions import Drive, Friction, Mismatch, PlantCondition, Sensors
from reports.config.conditions import load_conditions

IDEAL = _simulate(PlantCondition())[1]


@pytest.mark.parametrize(
    "condition",
    [
        PlantCondition(sensors=Sensors(encoder_counts=0, noise_std=0.0, noise_seed=7)),
        PlantCondition(drive=Drive(torque_limit=math.inf, delay_periods=0)),
        PlantCondition(friction=Friction(viscous=0.0, coulomb=0.0, coulomb_velocity=0.5)),
        PlantCondition(mismatch=Mismatch(mass_scale=1.0, payload=0.0, rotor_inertia=0.0)),
    ],
    ids=["sensors", "drive", "friction", "mismatch"],
)
def test_each_element_at_zero_is_the_ideal_loop_bit_for_bit(condition):
    assert _same(_simulate(condition)[1], IDEAL)
    assert not IDEAL.saturated.any() and IDEAL.metrics["saturated_fraction"] == (0.0, "1")


def test_every_named_condition_but_ideal_changes_the_rollout():
    conditions = load_conditions()
    assert conditions["ideal"].is_ideal
    for name, condition in conditions.items():
        result = _simulate(condition)[1]
        assert result.feasible, name
        assert _same(result, IDEAL) == (name == "ideal"), name


conditions_strategy = st.builds(
    PlantCondition,
    sensors=st.builds(
        Sensors,
        encoder_counts=st.sampled_from([0, 512, 4096, 2**16]),
        noise_std=st.sampled_from([0.0, 1e-5, 1e-3]),
        noise_seed=st.integers(0, 2**31),
        velocity=st.just("difference"),
        velocity_cutoff=st.sampled_from([0.0, 20.0, 400.0]),
    )
    | st.just(Sensors()),
    drive=st.builds(Drive, torque_limit=st.sampled_from([math.inf, 0.05, 1.3]),
                    delay_periods=st.sampled_from([0, 1])),
    friction=st.builds(Friction, viscous=st.floats(0, 0.05), coulomb=st.floats(0, 0.3),
                       coulomb_velocity=st.sampled_from([1e-3, 0.01, 0.1])),
    mismatch=st.builds(Mismatch, mass_scale=st.floats(0.5, 2.0),
                       active_length_offset=st.floats(-1e-3, 1e-3),
                       passive_length_offset=st.floats(-1e-3, 1e-3),
                       payload=st.floats(0, 1.0), rotor_inertia=st.floats(0, 1e-2)),
)  # fmt: skip


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(condition=conditions_strategy, gain=st.floats(0.0, 5000.0))
def test_any_condition_gives_a_finite_or_flagged_outcome(condition, gain):
    _, result = _simulate(condition, gains=[gain, gain / 40])
    if result.feasible:
        assert np.isfinite(result.p).all() and np.isfinite(result.tau).all()
        assert all(math.isfinite(v) for v, _ in result.metrics.values())
        assert np.max(np.abs(result.tau)) <= condition.drive.torque_limit
    else:
        assert result.reason and result.metrics == {}
