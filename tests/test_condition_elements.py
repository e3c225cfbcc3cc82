"""What each plant-condition element does: sensors, drive, friction, mismatch, the loop state."""

import dataclasses

import casadi as ca
import numpy as np
import pytest
from _condition_cases import GAINS, ROBOT, SHORT, _open_loop_law, _pd_law, _same, _simulate

from model import Robot3RRR
from model.closed_loop_inputs import initial_state
from model.conditions import Drive, Friction, Mismatch, PlantCondition, Sensors
from model.reference_numpy import forward_dynamics as reference_forward_dynamics
from model.simulation import ClosedLoopSimulator, LoopSettings, build_step


def test_measured_angles_are_whole_encoder_counts():
    sensors = Sensors(encoder_counts=4096, noise_std=1e-3, noise_seed=3, velocity="difference")
    settings = LoopSettings(sensors=sensors)
    step = build_step(ROBOT, _pd_law(), settings)
    sim = ClosedLoopSimulator(ROBOT, _pd_law(), SHORT, settings=settings, compiled=False)
    x = np.concatenate([sim._x0[0:4], [1.0], sim._x0[4:]])
    counts = []
    for k in range(200):
        out = step(x, sim.theta_desired[k], sim.dtheta_desired[k], sim.desired[k],
                   sim.disturbance[k], sim.noise[k], GAINS)  # fmt: skip
        x = np.asarray(out[0]).ravel()
        theta_true, theta_m = np.asarray(out[2]).ravel(), np.asarray(out[6]).ravel()
        counts.append(theta_m / sensors.resolution)
        assert np.all(np.abs(theta_m - theta_true) <= 0.5 * sensors.resolution + 5e-3)
    counts = np.array(counts)
    np.testing.assert_allclose(counts, np.round(counts), rtol=0, atol=1e-9)
    assert len(np.unique(np.round(counts[:, 0]))) > 1  # the counts do change


def test_noise_is_seeded_and_reproducible():
    def run(seed):
        sensors = Sensors(noise_std=1e-4, noise_seed=seed)
        return _simulate(PlantCondition(sensors=sensors))

    (sim_a, a), (_, b), (sim_c, c) = run(5), run(5), run(6)
    assert _same(a, b) and not _same(a, c)
    assert np.array_equal(sim_a.noise, run(5)[0].noise)
    assert sim_a.noise.std() == pytest.approx(1e-4, rel=0.1)
    assert not np.array_equal(sim_a.noise, sim_c.noise)


def test_differenced_rate_starts_at_rest_and_filter_smooths_it():
    quantised = Sensors(encoder_counts=8192, velocity="difference")
    filtered = dataclasses.replace(quantised, velocity_cutoff=100.0)
    raw = _simulate(PlantCondition(sensors=quantised))[1]
    smooth = _simulate(PlantCondition(sensors=filtered))[1]
    assert raw.feasible and smooth.feasible
    # At rest the first measurement repeats itself: no rate, so a pure D law gives no
    # torque at t = 0 (the desired rate is zero there too).
    _, rate_only = _simulate(PlantCondition(sensors=quantised), gains=[0.0, 10.0])
    assert np.array_equal(rate_only.tau[0], np.zeros(3)) and rate_only.tau[1:].any()
    assert smooth.metrics["chattering_max"][0] < raw.metrics["chattering_max"][0]


def test_saturation_bounds_the_applied_torque_and_is_counted():
    limit = 0.2
    free = _simulate(PlantCondition())[1]
    assert np.max(np.abs(free.tau)) > limit  # the limit binds
    result = _simulate(PlantCondition(drive=Drive(torque_limit=limit)))[1]
    assert np.max(np.abs(result.tau)) <= limit
    fraction = result.metrics["saturated_fraction"][0]
    assert 0 < fraction < 1 and fraction == pytest.approx(np.mean(result.saturated))
    assert np.all(np.abs(result.tau[result.saturated]).max(axis=1) == limit)


def test_delay_shifts_the_applied_torque_by_one_period_in_open_loop():
    _, prompt = _simulate(PlantCondition(), law=_open_loop_law(), gains=[3.0, 0.0])
    _, late = _simulate(PlantCondition(drive=Drive(delay_periods=1)), law=_open_loop_law(),
                        gains=[3.0, 0.0])  # fmt: skip
    assert np.array_equal(late.tau[0], np.zeros(3))
    assert np.array_equal(late.tau[1:], prompt.tau[:-1])
    assert not np.array_equal(late.p, prompt.p)


def test_friction_takes_energy_out_of_an_unforced_robot_monotonically():
    plant = Robot3RRR(PlantCondition(friction=Friction(viscous=0.02, coulomb=0.05))
                      .plant_parameters(ROBOT.params))  # fmt: skip
    e, de, k = ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", 1)
    zero = ca.Function("zero", [e, de, k], [ca.DM.zeros(3) * k], ["e", "de", "gains"], ["tau"])
    settings = LoopSettings()
    energies = {}
    for name, robot in (("friction", plant), ("none", ROBOT)):
        step = build_step(robot, zero, settings)
        x = np.array([0.135, 0.30, 0.25, -0.15, 1.0])
        values = []
        for _ in range(400):
            values.append(float(robot.kinetic_energy(x[0:2], x[2:4])))
            z3 = np.zeros(3)
            x = np.asarray(step(x, z3, z3, np.zeros(6), z3, z3, [0.0])[0]).ravel()
        energies[name] = np.array(values)
    assert np.all(np.diff(energies["friction"]) < 0)
    assert energies["friction"][-1] < 0.8 * energies["friction"][0]
    # Without friction RK4 keeps the energy to a small drift, so the loss is the friction's.
    assert np.ptp(energies["none"]) < 1e-6 * energies["none"][0]


def test_coulomb_friction_matches_the_numpy_reference_and_inverts():
    params = ROBOT.params.replace(active_joint_friction=0.01, active_joint_coulomb_friction=0.08,
                                  coulomb_velocity_scale=0.05)  # fmt: skip
    robot = Robot3RRR(params)
    rng = np.random.default_rng(0)
    p = np.array([0.135, 0.30]) + rng.uniform(-0.03, 0.03, (20, 2))
    v = rng.uniform(-0.3, 0.3, (20, 2))
    tau = rng.uniform(-1, 1, (20, 3))
    ours = np.array(
        [np.asarray(robot.forward_dynamics(*row)).ravel() for row in zip(p, v, tau, strict=True)]
    )
    np.testing.assert_allclose(ours, reference_forward_dynamics(params, p, v, tau), rtol=1e-10)
    for pk, vk, ak in zip(p, v, ours, strict=True):
        torque = robot.inverse_dynamics(pk, vk, ak, 0.0)
        np.testing.assert_allclose(np.asarray(robot.forward_dynamics(pk, vk, torque)).ravel(), ak,
                                   rtol=1e-9, atol=1e-12)  # fmt: skip


def test_mismatch_changes_the_dynamics_and_the_nominal_parameters_reproduce_them():
    nominal = ROBOT.params
    assert PlantCondition(mismatch=Mismatch()).plant_parameters(nominal) is nominal
    neutral = Mismatch(mass_scale=1.0, active_length_offset=0.0)
    assert PlantCondition(mismatch=neutral).plant_parameters(nominal) == nominal
    state = ([0.14, 0.31], [0.1, -0.2], [0.3, -0.1, 0.2])
    a_nominal = np.asarray(ROBOT.forward_dynamics(*state)).ravel()
    for mismatch in (Mismatch(mass_scale=1.2), Mismatch(payload=0.3), Mismatch(rotor_inertia=3e-3),
                     Mismatch(active_length_offset=5e-4)):  # fmt: skip
        plant = PlantCondition(mismatch=mismatch).plant_parameters(nominal)
        a = np.asarray(Robot3RRR(plant).forward_dynamics(*state)).ravel()
        assert not np.allclose(a, a_nominal, rtol=1e-4), mismatch
    scaled = PlantCondition(mismatch=Mismatch(mass_scale=2.0)).plant_parameters(nominal)
    assert scaled.active_link_inertia == 2 * nominal.active_link_inertia
    # The desired joints come from the model, not the plant: a length offset is an error.
    offset = PlantCondition(mismatch=Mismatch(active_length_offset=5e-4))
    sim, _ = _simulate(offset)
    ideal_sim, _ = _simulate(PlantCondition())
    assert np.array_equal(sim.theta_desired, ideal_sim.theta_desired)
    plant_joints, _ = sim.robot.inverse_kinematics(sim.p_desired[-1])
    assert np.max(np.abs(np.asarray(plant_joints).ravel() - sim.theta_desired[-1])) > 1e-4


def test_initial_state_layout_follows_the_settings():
    sensors = Sensors(encoder_counts=1000, velocity="difference", velocity_cutoff=50.0)
    settings = LoopSettings(sensors=sensors, drive=Drive(delay_periods=1))
    assert settings.n_loop_states == 9
    x0 = initial_state(ROBOT, settings, np.array([0.135, 0.30]), np.zeros(3))
    assert x0.shape == (13,)
    np.testing.assert_allclose(x0[4:7] / sensors.resolution, np.round(x0[4:7] / sensors.resolution),
                               atol=1e-9)  # fmt: skip
    assert np.array_equal(x0[7:], np.zeros(6))
