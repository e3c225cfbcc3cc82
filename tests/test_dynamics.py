"""Dynamics of the 3-RRR model: structure, energy, forms (a) and (b), inverse dynamics."""

from __future__ import annotations

import math
import pickle

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from model import Robot3RRR, rk4_step
from model import reference_numpy as ref

ROBOT = Robot3RRR()
# Every optional term switched on, and unequal links on another branch.
LOADED = Robot3RRR(
    end_effector_mass=0.3,
    active_joint_friction=0.05,
    passive_link_length=0.27,
    branch=(1, -1, 1),
)
ROBOTS = pytest.mark.parametrize("robot", [ROBOT, LOADED], ids=["default", "loaded"])
CENTRE = np.array([0.135, 0.30])

coordinates = st.floats(-0.1, 0.1)
points = st.tuples(coordinates, coordinates).map(lambda d: CENTRE + np.array(d))


def physical(low: float, high: float) -> st.SearchStrategy[float]:
    """Floats in [low, high], with magnitudes below 1e-12 (no physical meaning) set to 0.

    Hypothesis otherwise draws values such as 7e-294, whose products underflow to
    subnormal numbers: two exact forms then differ at 1e-7 relative for reasons of
    floating point, not of mechanics.
    """
    return st.floats(low, high).map(lambda x: 0.0 if abs(x) < 1e-12 else x)


velocities = st.tuples(physical(-0.5, 0.5), physical(-0.5, 0.5)).map(np.array)
accelerations = st.tuples(physical(-15.0, 15.0), physical(-15.0, 15.0)).map(np.array)
torques = st.tuples(*[physical(-3.0, 3.0)] * 3).map(np.array)

SETTINGS = settings(max_examples=30, deadline=None)


def as_vector(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def well_conditioned(robot: Robot3RRR, p: np.ndarray) -> bool:
    sin_margin, _ = robot.singularity_margin(p)
    return float(sin_margin) > 0.1


# ---------------------------------------------------------------------------- reference value
def test_forward_dynamics_reference_value():
    a = as_vector(ROBOT.forward_dynamics(CENTRE, [0.3, -0.2], [1.0, -2.0, 0.5]))
    np.testing.assert_allclose(a, [-2.980173400931, 7.017821684970], rtol=0, atol=1e-11)


@ROBOTS
@SETTINGS
@given(p=points, v=velocities, tau=torques)
def test_forward_dynamics_matches_independent_numpy_path(robot, p, v, tau):
    assume(well_conditioned(robot, p))
    expected = ref.forward_dynamics(robot.params, p[None], v[None], tau[None])[0]
    actual = as_vector(robot.forward_dynamics(p, v, tau))
    np.testing.assert_allclose(actual, expected, rtol=1e-10, atol=1e-10)


# ---------------------------------------------------------------------------- mass matrix
@ROBOTS
@SETTINGS
@given(p=points)
def test_mass_matrix_is_spd_and_equals_polarised_kinetic_energy(robot, p):
    assume(well_conditioned(robot, p))
    mass = np.asarray(robot.mass_matrix(p))
    np.testing.assert_allclose(mass, mass.T, rtol=0, atol=1e-14 * np.abs(mass).max())
    assert np.all(np.linalg.eigvalsh(mass) > 0)

    # Independent numeric path: T from the bars' centre-of-mass velocities in numpy, with joint
    # rates from the loop equation. T = v^T M v / 2 is quadratic, so polarisation is exact:
    # M_ij = T(e_i + e_j) - T(e_i) - T(e_j).
    params = robot.params
    theta_a, theta_b = ref.inverse_kinematics(params, p[None])

    def energy(v: np.ndarray) -> float:
        rate_a, rate_b = ref.joint_rates(params, theta_a, theta_b, v[None])
        return ref.kinetic_energy_from_bars(params, theta_a, theta_b, rate_a, rate_b, v[None])[0]

    unit = np.eye(2)
    numeric = np.array(
        [
            [energy(unit[i] + unit[j]) - energy(unit[i]) - energy(unit[j]) for j in range(2)]
            for i in range(2)
        ]
    )
    np.testing.assert_allclose(mass, numeric, rtol=1e-10, atol=1e-12 * np.abs(mass).max())


def test_mass_matrix_at_centre_is_isotropic():
    # The base is symmetric about the centre, and the three chains are 120 degrees apart, so the
    # task-space inertia there is a multiple of the identity (up to the base's 6-digit rounding).
    mass = np.asarray(ROBOT.mass_matrix(CENTRE))
    assert abs(mass[0, 1]) < 1e-5 * mass[0, 0]
    assert mass[0, 0] == pytest.approx(mass[1, 1], rel=1e-5)


@ROBOTS
@SETTINGS
@given(p=points, v=velocities)
def test_mass_derivative_minus_twice_coriolis_is_skew_symmetric(robot, p, v):
    assume(well_conditioned(robot, p))
    # dM/dt by forward-mode AD of the mass-matrix Function itself (C is built another way:
    # Christoffel symbols of the joint-space M_q plus W^T M_q dW/dt).
    p_sym = ca.SX.sym("p", 2)
    v_sym = ca.SX.sym("v", 2)
    mass_sym = robot.mass_matrix(p_sym)
    mass_rate_sym = ca.reshape(ca.jtimes(ca.vec(mass_sym), p_sym, v_sym), 2, 2)
    mass_rate = np.asarray(ca.Function("mdot", [p_sym, v_sym], [mass_rate_sym])(p, v))
    # Cross-check that AD derivative against central differences (loose: truncation error).
    step = 1e-6
    numeric = (
        np.asarray(robot.mass_matrix(p + step * v)) - np.asarray(robot.mass_matrix(p - step * v))
    ) / (2 * step)
    np.testing.assert_allclose(mass_rate, numeric, atol=1e-5 * max(1.0, np.abs(mass_rate).max()))
    coriolis = np.asarray(robot.coriolis_matrix(p, v))
    skew = mass_rate - 2 * coriolis
    scale = max(np.abs(mass_rate).max(), np.abs(coriolis).max(), 1e-12)
    np.testing.assert_allclose(skew + skew.T, 0.0, atol=1e-11 * scale)


@ROBOTS
@SETTINGS
@given(p=points, v=velocities, tau=torques)
def test_equation_of_motion_holds_with_coriolis_matrix(robot, p, v, tau):
    assume(well_conditioned(robot, p))
    a = as_vector(robot.forward_dynamics(p, v, tau))
    mass = np.asarray(robot.mass_matrix(p))
    coriolis = np.asarray(robot.coriolis_matrix(p, v))
    jacobian_a = np.asarray(robot.jacobians(p)[0])
    drive = jacobian_a.T @ (tau - robot.params.active_joint_friction * jacobian_a @ v)
    np.testing.assert_allclose(mass @ a + coriolis @ v, drive, rtol=1e-10, atol=1e-10)


# ---------------------------------------------------------------------------- energy
@ROBOTS
@SETTINGS
@given(p=points, v=velocities, tau=torques)
def test_power_balance(robot, p, v, tau):
    # d/dt (v^T M v / 2) along the motion equals the power of the net active torques.
    assume(well_conditioned(robot, p))
    a = as_vector(robot.forward_dynamics(p, v, tau))
    step = 1e-6

    def energy(t: float) -> float:
        return float(robot.kinetic_energy(p + v * t + 0.5 * a * t * t, v + a * t))

    energy_rate = (energy(step) - energy(-step)) / (2 * step)
    rate_a = as_vector(robot.joint_velocities(p, v)[0])
    power = float((tau - robot.params.active_joint_friction * rate_a) @ rate_a)
    assert energy_rate == pytest.approx(power, rel=1e-6, abs=1e-8)


def test_kinetic_energy_is_half_v_m_v():
    v = np.array([0.3, -0.2])
    p = CENTRE + np.array([0.02, -0.03])
    mass = np.asarray(ROBOT.mass_matrix(p))
    assert float(ROBOT.kinetic_energy(p, v)) == pytest.approx(0.5 * v @ mass @ v, rel=1e-13)


@pytest.mark.parametrize(
    ("p0", "v0"),
    [((0.135, 0.30), (0.3, -0.2)), ((0.15, 0.28), (-0.25, 0.35)), ((0.11, 0.32), (0.1, 0.4))],
)
def test_energy_is_conserved_without_torque(p0, v0):
    # Over 0.3 s with tau = 0 and no friction the energy must stay constant; a wrong Coriolis
    # sign changes it at first order. RK4 at dt = 0.1 ms has a local error ~1e-16.
    steps = 3000
    dt = 0.3 / steps
    step = rk4_step(ROBOT.state_derivative)
    trajectory = step.mapaccum(steps)
    x0 = np.array([*p0, *v0])
    states = np.asarray(trajectory(x0, np.zeros((3, steps)), np.full((1, steps), dt)))
    energy = ROBOT.kinetic_energy.map(steps)(states[0:2], states[2:4])
    energy = np.concatenate([[float(ROBOT.kinetic_energy(x0[0:2], x0[2:4]))], as_vector(energy)])
    assert np.all(np.isfinite(energy))
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-6
    # The end-effector really moved (the test would be vacuous at rest).
    assert np.linalg.norm(states[0:2, -1] - x0[0:2]) > 0.02


def test_friction_dissipates_energy():
    steps = 1000
    step = rk4_step(Robot3RRR(active_joint_friction=0.05).state_derivative)
    x0 = np.array([0.135, 0.30, 0.3, -0.2])
    states = np.asarray(step.mapaccum(steps)(x0, np.zeros((3, steps)), 1e-4))
    energy = as_vector(ROBOT.kinetic_energy.map(steps)(states[0:2], states[2:4]))
    assert np.all(np.diff(energy) < 0)


SYM_Q = ca.SX.sym("q", 6)
SYM_QDOT = ca.SX.sym("qdot", 6)


def chain1_tip(robot: Robot3RRR) -> ca.SX:
    """Tip C_1 of chain 1 in the symbols SYM_Q, typed independently of model.kinematics."""
    params = robot.params
    base = params.base_array[0]
    return ca.vertcat(
        base[0]
        + params.active_link_length * ca.cos(SYM_Q[0])
        + params.passive_link_length * ca.cos(SYM_Q[3]),
        base[1]
        + params.active_link_length * ca.sin(SYM_Q[0])
        + params.passive_link_length * ca.sin(SYM_Q[3]),
    )


# ---------------------------------------------------------------------------- forms (a) and (b)
@ROBOTS
@SETTINGS
@given(p=points, v=velocities, tau=torques)
def test_constrained_and_reduced_forms_agree(robot, p, v, tau):
    assume(well_conditioned(robot, p))
    theta_a, theta_b = robot.inverse_kinematics(p)
    rate_a, rate_b = robot.joint_velocities(p, v)
    q = ca.vertcat(theta_a, theta_b)
    qdot = ca.vertcat(rate_a, rate_b)
    qddot, multipliers = robot.constrained_dynamics(q, qdot, tau)
    qddot = as_vector(qddot)

    a = as_vector(robot.forward_dynamics(p, v, tau))
    accel_a, accel_b = robot.joint_accelerations(p, v, a)
    expected = np.concatenate([as_vector(accel_a), as_vector(accel_b)])
    np.testing.assert_allclose(qddot, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())

    # The end-effector acceleration recovered from form (a): d^2/dt^2 of chain 1's tip.
    jacobian_tip = np.asarray(
        ca.Function("tip", [SYM_Q], [ca.jacobian(chain1_tip(robot), SYM_Q)])(q)
    )
    tip_rate = ca.Function(
        "tip_drift",
        [SYM_Q, SYM_QDOT],
        [ca.jtimes(ca.jacobian(chain1_tip(robot), SYM_Q) @ SYM_QDOT, SYM_Q, SYM_QDOT)],
    )
    a_from_constrained = jacobian_tip @ qddot + as_vector(tip_rate(q, qdot))
    np.testing.assert_allclose(a_from_constrained, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())

    # The multipliers make the open-chain equations hold exactly.
    joint = robot.joint_space
    residual = (
        np.asarray(joint.mass_matrix(q)) @ qddot
        + as_vector(joint.bias(q, qdot))
        - np.concatenate([tau - robot.params.active_joint_friction * as_vector(rate_a), [0, 0, 0]])
        - np.asarray(joint.constraint_jacobian(q)).T @ as_vector(multipliers)
    )
    assert np.max(np.abs(residual)) < 1e-9 * max(1.0, np.abs(tau).max())


def test_joint_space_coriolis_matrix_reproduces_bias_and_paper_terms():
    # C_q qdot = h (Christoffel form vs Lagrange), and the per-chain terms equal the paper's
    # eqs. (28)-(29) with S_ab = sin(theta_a - theta_b).
    rng = np.random.default_rng(7)
    q = rng.uniform(-math.pi, math.pi, 6)
    qdot = rng.normal(size=6)
    joint = ROBOT.joint_space
    coriolis = np.asarray(joint.coriolis_matrix(q, qdot))
    np.testing.assert_allclose(coriolis @ qdot, as_vector(joint.bias(q, qdot)), atol=1e-13)
    alpha, beta, gamma = ref.chain_constants(ROBOT.params)
    mass = np.asarray(joint.mass_matrix(q))
    for i in range(3):
        c_ab = math.cos(q[i] - q[3 + i])
        s_ab = math.sin(q[i] - q[3 + i])
        assert mass[i, i] == pytest.approx(alpha, rel=1e-13)
        assert mass[3 + i, 3 + i] == pytest.approx(beta, rel=1e-13)
        assert mass[i, 3 + i] == pytest.approx(gamma * c_ab, rel=1e-12, abs=1e-15)
        bias = as_vector(joint.bias(q, qdot))
        assert bias[i] == pytest.approx(gamma * s_ab * qdot[3 + i] ** 2, rel=1e-12, abs=1e-15)
        assert bias[3 + i] == pytest.approx(-gamma * s_ab * qdot[i] ** 2, rel=1e-12, abs=1e-15)
    # No coupling between chains in the open-chain mass matrix.
    assert np.count_nonzero(np.abs(mass) > 0) == 12


# ---------------------------------------------------------------------------- inverse dynamics
@ROBOTS
@SETTINGS
@given(p=points, v=velocities, a=accelerations, preload=physical(-2.0, 2.0))
def test_inverse_then_forward_dynamics_returns_the_acceleration(robot, p, v, a, preload):
    assume(well_conditioned(robot, p))
    tau = as_vector(robot.inverse_dynamics(p, v, a, preload))
    a_back = as_vector(robot.forward_dynamics(p, v, tau))
    np.testing.assert_allclose(a_back, a, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(a).max()))


@ROBOTS
@SETTINGS
@given(p=points, v=velocities, a=accelerations, preload=st.floats(0.1, 2.0))
def test_inverse_dynamics_is_minimum_norm_plus_null_space_preload(robot, p, v, a, preload):
    assume(well_conditioned(robot, p))
    base = as_vector(robot.inverse_dynamics(p, v, a, 0.0))
    loaded = as_vector(robot.inverse_dynamics(p, v, a, preload))
    jacobian_a = np.asarray(robot.jacobians(p)[0])
    null = (loaded - base) / preload
    assert np.linalg.norm(null) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(jacobian_a.T @ null, 0.0, atol=1e-9)
    # Minimum norm: any other solution differs by a multiple of `null`, and `base` has no
    # component along it (friction torques lie in range(J_a) because theta_a_dot = J_a v).
    assert abs(base @ null) < 1e-9 * max(1.0, np.linalg.norm(base))
    # Independent check against numpy's least-norm solver.
    rate_a = jacobian_a @ v
    mass = np.asarray(robot.mass_matrix(p))
    coriolis = np.asarray(robot.coriolis_matrix(p, v))
    rhs = mass @ a + coriolis @ v + jacobian_a.T @ (robot.params.active_joint_friction * rate_a)
    least_norm = np.linalg.lstsq(jacobian_a.T, rhs, rcond=None)[0]
    np.testing.assert_allclose(base, least_norm, rtol=1e-9, atol=1e-9)


def test_preload_direction_convention_at_centre():
    base = as_vector(ROBOT.inverse_dynamics(CENTRE, [0, 0], [0, 0], 0.0))
    loaded = as_vector(ROBOT.inverse_dynamics(CENTRE, [0, 0], [0, 0], 1.0))
    np.testing.assert_allclose(base, 0.0, atol=1e-15)
    np.testing.assert_allclose(loaded, np.full(3, 1 / math.sqrt(3)), atol=1e-6)


# ---------------------------------------------------------------------------- state derivative
def test_state_derivative_stacks_velocity_and_acceleration():
    x = np.array([0.14, 0.31, 0.2, -0.1])
    tau = np.array([0.5, -1.0, 0.2])
    xdot = as_vector(ROBOT.state_derivative(x, tau))
    np.testing.assert_allclose(xdot[0:2], x[2:4], rtol=0, atol=0)
    np.testing.assert_allclose(xdot[2:4], as_vector(ROBOT.forward_dynamics(x[0:2], x[2:4], tau)))
    assert ROBOT.state_derivative.name_in() == ["x", "tau"]
    assert ROBOT.state_derivative.name_out() == ["xdot"]


def test_functions_inline_into_symbolic_graphs_and_propagate_nan():
    x = ca.SX.sym("x", 4)
    tau = ca.SX.sym("tau", 3)
    graph = ROBOT.state_derivative(x, tau)
    assert isinstance(graph, ca.SX)
    assert not ca.Function("g", [x, tau], [graph]).has_free()
    nan_out = as_vector(ROBOT.forward_dynamics([math.nan, 0.3], [0.0, 0.0], [0.0, 0.0, 0.0]))
    assert np.all(np.isnan(nan_out))
    out_of_reach = as_vector(ROBOT.forward_dynamics([1.0, 1.0], [0.0, 0.0], [0.0, 0.0, 0.0]))
    assert np.all(np.isnan(out_of_reach))


def test_function_names_and_signatures():
    expected = {
        "forward_kinematics": (["theta_a"], ["p"]),
        "inverse_kinematics": (["p"], ["theta_a", "theta_b"]),
        "jacobians": (["p"], ["J_a", "J_b"]),
        "joint_velocities": (["p", "v"], ["theta_a_dot", "theta_b_dot"]),
        "joint_accelerations": (["p", "v", "a"], ["theta_a_ddot", "theta_b_ddot"]),
        "singularity_margin": (["p"], ["sin_margin", "cond_Ja"]),
        "mass_matrix": (["p"], ["M"]),
        "coriolis_matrix": (["p", "v"], ["C"]),
        "kinetic_energy": (["p", "v"], ["T"]),
        "forward_dynamics": (["p", "v", "tau"], ["a"]),
        "state_derivative": (["x", "tau"], ["xdot"]),
        "inverse_dynamics": (["p", "v", "a", "preload"], ["tau"]),
        "constrained_dynamics": (["q", "qdot", "tau"], ["qddot", "lambda"]),
    }
    for attribute, (inputs, outputs) in expected.items():
        function = getattr(ROBOT, attribute)
        assert isinstance(function, ca.Function)
        assert function.is_a("SXFunction"), attribute
        assert function.name_in() == inputs and function.name_out() == outputs, attribute


def test_robot_pickles_by_parameters():
    robot = Robot3RRR(end_effector_mass=0.2)
    assert robot.forward_dynamics.n_in() == 3  # built Functions must not break pickling
    clone = pickle.loads(pickle.dumps(robot))
    assert clone.params == robot.params
    args = (CENTRE, [0.1, 0.2], [0.3, -0.1, 0.2])
    np.testing.assert_array_equal(
        as_vector(clone.forward_dynamics(*args)), as_vector(robot.forward_dynamics(*args))
    )
