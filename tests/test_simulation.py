"""The compiled closed loop: plant, trajectory and kinematics together; failures; accuracy."""

import warnings

import casadi as ca
import numpy as np
import pytest

from model import Robot3RRR
from model.metrics import METRIC_UNITS
from model.simulation import ClosedLoopSimulator, LoopSettings, build_step
from model.trajectory import WaypointTrajectory

ROBOT = Robot3RRR()
SQUARE = WaypointTrajectory(
    start=(0.135, 0.30),
    waypoints=((0.10, 0.27), (0.17, 0.27), (0.17, 0.33), (0.10, 0.33), (0.10, 0.27)),
)


def _pd_law() -> ca.Function:
    e, de, k = ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", 2)
    return ca.Function("pd", [e, de, k], [k[0] * e + k[1] * de], ["e", "de", "gains"], ["tau"])


def _zero_law() -> ca.Function:
    e, de, k = ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", 1)
    return ca.Function("zero", [e, de, k], [ca.DM.zeros(3) * k], ["e", "de", "gains"], ["tau"])


@pytest.fixture(scope="module")
def pd_sim():
    return ClosedLoopSimulator(ROBOT, _pd_law(), SQUARE)


def _feedforward_error(control_period: float) -> float:
    """Open-loop tracking with the exact inverse-dynamics torque fed in as the disturbance."""
    settings = LoopSettings(control_period=control_period)

    def inverse_dynamics_torque(t):
        p, v, a = SQUARE.sample(t)
        n = t.size
        tau = ROBOT.inverse_dynamics.map(n)(p.T, v.T, a.T, np.zeros((1, n)))
        return np.asarray(tau).T

    sim = ClosedLoopSimulator(
        ROBOT, _zero_law(), SQUARE, disturbance=inverse_dynamics_torque, settings=settings
    )
    result = sim.simulate([0.0])
    assert result.feasible
    return float(np.max(np.linalg.norm(result.p - result.p_desired, axis=1)))


def test_feedforward_inverse_dynamics_tracks_the_trajectory():
    # Midpoint-sampled torques held over each period: the drift is second order in h.
    coarse, fine = _feedforward_error(1e-3), _feedforward_error(5e-4)
    assert fine < 5e-6  # m, over a 0.07 m square in 3 s, with no feedback at all
    assert 2.5 < coarse / fine < 6.0


def test_zero_gains_and_no_disturbance_leave_the_robot_at_rest(pd_sim):
    result = pd_sim.simulate([0.0, 0.0])
    assert result.feasible
    np.testing.assert_array_equal(result.p, np.tile(SQUARE.start, (result.t.size, 1)))
    np.testing.assert_array_equal(result.tau, 0.0)


def test_compiled_rollout_equals_python_step_loop(pd_sim):
    gains = [600.0, 12.0]
    compiled, stepwise = pd_sim.simulate(gains), pd_sim.simulate_stepwise(gains)
    np.testing.assert_allclose(compiled.p, stepwise.p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(compiled.tau, stepwise.tau, rtol=0, atol=1e-9)
    np.testing.assert_allclose(compiled.theta_a, stepwise.theta_a, rtol=0, atol=1e-12)


def test_pd_tracks_the_square_and_metrics_are_consistent(pd_sim):
    result = pd_sim.simulate([600.0, 12.0])
    m = result.metrics
    assert result.feasible and m["rmse_cartesian"][0] < 1e-3
    assert m["rmse_cartesian"][0] == pytest.approx(np.hypot(m["rmse_x"][0], m["rmse_y"][0]))
    assert list(m) == list(METRIC_UNITS) and all(unit for _, unit in m.values())
    assert m["chattering_max"] == (max(m[f"chattering_{i}"][0] for i in (1, 2, 3)), "N m")
    t = result.t
    assert t[0] == 0.0 and t.size == 6000 and np.allclose(np.diff(t), 5e-4)


def test_batch_flags_infeasible_members_and_keeps_the_others(pd_sim):
    gains = np.array([[600.0, 12.0], [1e6, 0.0], [300.0, 6.0]])
    results = pd_sim.simulate_batch(gains)
    assert [r.feasible for r in results] == [True, False, True]
    assert "stopped at t =" in results[1].reason
    assert np.all(np.isfinite(results[1].p)), "a failed rollout is frozen, not NaN"
    single = pd_sim.simulate(gains[2])
    np.testing.assert_array_equal(results[2].p, single.p)


def test_doubling_substeps_changes_metrics_negligibly():
    gains = [600.0, 12.0]
    base = ClosedLoopSimulator(ROBOT, _pd_law(), SQUARE).simulate(gains).metrics
    fine = (
        ClosedLoopSimulator(ROBOT, _pd_law(), SQUARE, settings=LoopSettings(substeps=2))
        .simulate(gains)
        .metrics
    )
    for name in ("rmse_cartesian", "rmse_joint", "tau_rms_1", "effort_2", "chattering_3"):
        assert fine[name][0] == pytest.approx(base[name][0], rel=1e-6, abs=1e-12), name


def test_bad_inputs_get_clear_errors(pd_sim):
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        pd_sim.simulate([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="finite"):
        pd_sim.simulate([np.nan, 1.0])
    with pytest.raises(TypeError, match="casadi.Function"):
        ClosedLoopSimulator(ROBOT, lambda e, de, k: e, SQUARE)
    e, de, k = ca.SX.sym("e", 2), ca.SX.sym("de", 2), ca.SX.sym("k")
    bad = ca.Function("bad", [e, de, k], [e + de * k])
    with pytest.raises(ValueError, match=r"shape \(3, 1\)"):
        build_step(ROBOT, bad, LoopSettings())
    outside = WaypointTrajectory(start=(0.135, 0.30), waypoints=((2.0, 2.0),))
    with pytest.raises(ValueError, match="leaves the workspace"):
        ClosedLoopSimulator(ROBOT, _pd_law(), outside, compiled=False)
    with pytest.raises(ValueError, match="substeps"):
        LoopSettings(substeps=0)
    with pytest.raises(ValueError, match="control_period"):
        LoopSettings(control_period=-1.0)


def test_computed_torque_law_tracks_and_rejects_the_disturbance():
    from model.simulation import computed_torque_law

    def disturbance(t):
        return np.repeat(0.5 * np.sin(10 * t)[:, None], 3, axis=1)

    omega = 2 * np.pi * 20.0  # 20 Hz bandwidth, critically damped
    gains = [omega**2, 2 * omega]
    exact = ClosedLoopSimulator(ROBOT, computed_torque_law(ROBOT), SQUARE).simulate(gains)
    assert exact.feasible and exact.metrics["rmse_cartesian"][0] < 1e-6  # ZOH only
    disturbed = ClosedLoopSimulator(
        ROBOT, computed_torque_law(ROBOT), SQUARE, disturbance=disturbance
    ).simulate(gains)
    # 0.5 N m through a 1.5 kg task-space inertia and a 20 Hz loop: about 1e-5 m.
    assert 1e-6 < disturbed.metrics["rmse_cartesian"][0] < 1e-4
    wrong_model = Robot3RRR(end_effector_mass=0.5)  # the law believes in a payload
    mismatched = ClosedLoopSimulator(ROBOT, computed_torque_law(wrong_model), SQUARE)
    assert (
        mismatched.simulate(gains).metrics["rmse_cartesian"][0]
        > 10 * exact.metrics["rmse_cartesian"][0]
    )


def test_context_input_must_have_the_documented_shape():
    e, de, k, c = (ca.SX.sym(n, s) for n, s in (("e", 3), ("de", 3), ("k", 1), ("c", 4)))
    bad = ca.Function("bad", [e, de, k, c], [e * k + c[0]])
    with pytest.raises(ValueError, match="context"):
        build_step(ROBOT, bad, LoopSettings())


def _old_per_member_metrics(sim, result):
    """The pre-vectorisation path: per member, on time-contiguous (column-major) arrays."""
    from model.metrics import tracking_metrics

    class Series:
        t, p_desired, theta_a_desired = sim.t, sim.p_desired, sim.theta_desired
        p, theta_a, tau = (np.asfortranarray(a) for a in (result.p, result.theta_a, result.tau))

    return tracking_metrics(Series, sim.settings.control_period)


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_batch_equals_serial_single_rollouts_bit_for_bit(pd_sim, workers):
    gains = np.array([[600.0, 12.0], [1e6, 0.0], [300.0, 6.0], [450.0, 9.0], [800.0, 20.0]])
    batch = pd_sim.simulate_batch(gains, n_threads=workers)
    for row, result in zip(gains, batch, strict=True):
        single = pd_sim.simulate(row)
        assert result.feasible == single.feasible and result.reason == single.reason
        for name in ("p", "theta_a", "tau"):
            np.testing.assert_array_equal(getattr(result, name), getattr(single, name))
        assert result.metrics == single.metrics


def test_vectorised_metrics_equal_the_per_member_path(pd_sim):
    gains = np.array([[600.0, 12.0], [300.0, 6.0], [50.0, 1.0]])
    for result in pd_sim.simulate_batch(gains, n_threads=2):
        assert result.feasible
        assert result.metrics == _old_per_member_metrics(pd_sim, result)  # bit for bit


def test_batch_metrics_mark_nonfinite_members_without_warning():
    from model.metrics import batch_tracking_metrics

    n_steps = 50
    t = np.arange(n_steps) * 1e-3
    p = np.zeros((2, n_steps, 2))
    tau = np.ones((2, n_steps, 3))
    tau[1, 10] = np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = batch_tracking_metrics(
            t,
            p,
            np.zeros((n_steps, 2)),
            np.zeros((2, n_steps, 3)),
            np.zeros((n_steps, 3)),
            tau,
            1e-3,
        )
    assert np.isfinite(m["tau_rms_1"][0][0]) and not np.isfinite(m["tau_rms_1"][0][1])


def test_simulator_works_from_threads_and_after_pickling(pd_sim):
    import pickle
    from concurrent.futures import ThreadPoolExecutor

    gains = np.array([[600.0, 12.0], [300.0, 6.0], [450.0, 9.0]])
    reference = pd_sim.simulate_batch(gains, n_threads=1)
    with ThreadPoolExecutor(3) as pool:
        runs = list(pool.map(lambda k: pd_sim.simulate_batch(gains, n_threads=2), range(4)))
    for run in runs:
        for a, b in zip(run, reference, strict=True):
            np.testing.assert_array_equal(a.p, b.p)
    clone = pickle.loads(pickle.dumps(pd_sim))
    np.testing.assert_array_equal(clone.simulate_batch(gains, n_threads=2)[1].tau, reference[1].tau)


def test_failed_evaluation_is_a_clear_error(pd_sim, monkeypatch):
    from model import simulation

    real = simulation._Slot.__init__

    class Failing:  # the real buffer (which must stay alive) reporting a failed evaluation
        def __init__(self, buffer):
            self.buffer = buffer

        def ret(self):
            return 1

    def broken(self, *args):
        real(self, *args)
        self.buffer = Failing(self.buffer)

    monkeypatch.setattr(simulation._Slot, "__init__", broken)
    monkeypatch.setattr(pd_sim, "_slots", {})
    with pytest.raises(simulation.RolloutEvaluationError, match="batch member"):
        pd_sim.simulate_batch(np.array([[600.0, 12.0], [300.0, 6.0]]), n_threads=2)
    with pytest.raises(ValueError, match="n_threads"):
        pd_sim.simulate_batch(np.array([[600.0, 12.0]]), n_threads=0)
