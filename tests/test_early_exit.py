"""Early exits on hard bounds: a rollout that breaks one stops there, and no cost changes.

A cost with hard bounds (the realizable cost) is decided at the first period that certainly
breaks one (model.rollout.first_breach). The stopping rollout watches the bounds inside the
loop and skips every later period; the costs, and so whole tunings, must be bit-identical to
those of whole rollouts.
"""

import math

import numpy as np
import pytest

from model.rollout import RMS_STOP_MARGIN, HardBounds, first_breach
from reports.config.conditions import load_conditions
from reports.config.costs import REALIZABLE_COST, batch_costs, evaluate
from reports.config.scenarios import load_config
from reports.control.registry import search_bounds
from reports.control.simulators import make_simulator
from reports.optimizers import minimize

SCENARIOS, TUNING = load_config()
CONDITIONS = load_conditions()
PARAMETERS = TUNING.cost_parameters(REALIZABLE_COST)
BOUNDS = HardBounds(
    PARAMETERS["ripple_limit"], PARAMETERS["rms_torque_limit"], PARAMETERS["saturation_limit"]
)


def _box_gains(kind: str, n: int, seed: int) -> np.ndarray:
    low, high = np.array(search_bounds(kind, TUNING)).T
    return low + (high - low) * np.random.default_rng(seed).random((n, low.size))


@pytest.fixture(scope="module", params=[("it2", "sensors"), ("pd", "ideal"), ("pd", "realistic")])
def simulator(request):
    kind, condition = request.param
    return kind, make_simulator(kind, SCENARIOS["I"], condition=CONDITIONS[condition])


def _gains(kind: str) -> np.ndarray:
    # Random gains of the box, and gentle ones that keep the bounds for a while or for good.
    gentle = np.array(search_bounds(kind, TUNING))[:, 0] + 0.02
    low = np.tile(gentle, (6, 1)) * np.linspace(1.0, 40.0, 6)[:, None]
    return np.vstack([_box_gains(kind, 10, 7), low])


def test_stopping_rollouts_give_the_costs_of_whole_rollouts_bit_for_bit(simulator):
    kind, sim = simulator
    gains = _gains(kind)
    whole = sim.simulate_batch(gains)
    stopped = sim.simulate_batch(gains, bounds=BOUNDS)
    for full, short in zip(whole, stopped, strict=True):
        assert evaluate(short, REALIZABLE_COST, PARAMETERS) == evaluate(
            full, REALIZABLE_COST, PARAMETERS
        )
        end = full.failed_at if full.failed_at is not None else len(full.t)
        breach = first_breach(full.tau[:end], full.saturated[:end], BOUNDS, len(full.t))
        # The loop stops exactly where the series first break a bound (or runs to its end).
        assert short.stopped_at == breach
        last = len(full.t) if breach is None else breach + 1
        np.testing.assert_array_equal(short.tau[:last], full.tau[:last])
        np.testing.assert_array_equal(short.p[:last], full.p[:last])
        if breach is not None:
            assert short.metrics == {}
            assert evaluate(short, REALIZABLE_COST, PARAMETERS) >= 1.0
    costs = batch_costs(sim, gains, REALIZABLE_COST, PARAMETERS)
    expected = [evaluate(r, REALIZABLE_COST, PARAMETERS) for r in whole]
    np.testing.assert_array_equal(costs, expected)
    assert any(r.stopped_at is not None for r in stopped)
    if kind == "pd":  # gentle PD gains keep the bounds to the end
        assert any(r.stopped_at is None and r.feasible for r in stopped)


def test_bounds_that_never_break_run_the_whole_rollout_bit_for_bit(simulator):
    kind, sim = simulator
    gains = _gains(kind)[-3:]
    loose = HardBounds(ripple=1e9, rms=1e9, saturated_fraction=1.0 - 1e-12)
    assert loose.active
    for full, watched in zip(sim.simulate_batch(gains), sim.simulate_batch(gains, bounds=loose),
                             strict=True):  # fmt: skip
        assert watched.stopped_at is None
        assert watched.feasible == full.feasible and watched.failed_at == full.failed_at
        if full.feasible:
            np.testing.assert_array_equal(watched.tau, full.tau)
            np.testing.assert_array_equal(watched.p, full.p)
            assert watched.metrics == full.metrics


def test_a_tuning_with_early_exits_is_the_same_tuning():
    sim = make_simulator("pd", SCENARIOS["I"], condition=CONDITIONS["ideal"])
    box = search_bounds("pd", TUNING)

    def whole(gains):
        return np.array(
            [evaluate(r, REALIZABLE_COST, PARAMETERS) for r in sim.simulate_batch(gains)]
        )

    def short(gains):
        return batch_costs(sim, gains, REALIZABLE_COST, PARAMETERS)

    a = minimize("cmaes", whole, box, budget=60, seed=5)
    b = minimize("cmaes", short, box, budget=60, seed=5)
    assert a.fun == b.fun
    np.testing.assert_array_equal(a.x, b.x)


def test_a_stopped_rollout_has_no_metrics_for_a_cost_without_bounds():
    sim = make_simulator("pd", SCENARIOS["I"])
    harsh = _box_gains("pd", 1, 3)
    result = sim.simulate_batch(harsh, bounds=HardBounds(ripple=1e-6))[0]
    assert result.stopped_at is not None and result.metrics == {}
    with pytest.raises(ValueError, match="needs whole rollouts"):
        evaluate(result, "rmse_cartesian")


def test_first_breach_names_the_period_of_each_bound():
    tau = np.zeros((10, 3))
    tau[4, 1] = 1.0  # a torque step of 1 N m at period 4 (and back at 5)
    assert first_breach(tau, np.zeros(10), HardBounds(ripple=0.5)) == 4
    assert first_breach(tau, np.zeros(10), HardBounds(ripple=1.0)) is None  # at the bound
    # RMS over 10 periods: 1 N m once is sqrt(1/10) = 0.316 N m.
    assert first_breach(tau, np.zeros(10), HardBounds(rms=0.3)) == 4
    assert first_breach(tau, np.zeros(10), HardBounds(rms=0.32)) is None
    saturated = np.array([0, 1, 0, 1, 1, 0, 0, 0, 0, 0])
    assert first_breach(tau * 0, saturated, HardBounds(saturated_fraction=0.25)) == 4
    assert first_breach(tau, saturated, HardBounds()) is None  # no active bound
    # Over a longer rollout the same prefix is further from the bounds it sums over.
    assert first_breach(tau, np.zeros(10), HardBounds(rms=0.3), n_steps=100) is None


def test_the_loop_checks_the_rms_a_margin_above_the_bound():
    values = HardBounds(rms=2.0).loop_values()
    assert values[1] == 2.0 * (1.0 + RMS_STOP_MARGIN) and values[0] == math.inf


@pytest.mark.parametrize(
    "kwargs",
    [{"ripple": 0.0}, {"ripple": -1.0}, {"rms": float("nan")}, {"saturated_fraction": 1.5},
     {"saturated_fraction": -0.1}, {"ripple": "1"}],
)  # fmt: skip
def test_bad_bounds_are_refused_by_name(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        HardBounds(**kwargs)


def test_simulate_batch_refuses_bounds_of_another_type():
    sim = make_simulator("pd", SCENARIOS["I"])
    with pytest.raises(TypeError, match="HardBounds"):
        sim.simulate_batch(_box_gains("pd", 1, 0), bounds={"ripple": 0.3})
