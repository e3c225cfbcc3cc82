"""Kinematics of the 3-RRR model: IK/FK round trips, closure, Jacobians, bad input, parameters."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from model import ALL_BRANCHES, Robot3RRR, RobotParameters, WorkspaceError
from model import reference_numpy as ref
from model.kinematics import joint_directions_expr

ROBOT = Robot3RRR()
# A robot with unequal links and another branch, so the L_a != L_b formulas are exercised too.
UNEQUAL = Robot3RRR(passive_link_length=0.30, branch=(1, -1, 1))
CENTRE = np.array([0.135, 0.30])

coordinates = st.floats(-0.13, 0.13, allow_nan=False, allow_infinity=False)
points = st.tuples(coordinates, coordinates).map(lambda d: CENTRE + np.array(d))
velocities = st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)).map(np.array)

SETTINGS = settings(max_examples=40, deadline=None)


def as_vector(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def wrapped_difference(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * (np.asarray(first) - np.asarray(second))))


def margin_on(robot: Robot3RRR, p: np.ndarray, branch) -> float:
    theta_a, theta_b = robot.inverse_kinematics_on(branch)(p)
    return float(np.min(np.abs(np.sin(as_vector(theta_b) - as_vector(theta_a)))))


# ---------------------------------------------------------------------------- reference value
def test_inverse_kinematics_reference_value_at_centre():
    theta_a, _ = ROBOT.inverse_kinematics(CENTRE)
    expected = np.radians([74.777, 194.777, -45.223])
    # The reference is given to 1e-3 degree; compare modulo 2 pi.
    assert np.all(np.abs(wrapped_difference(as_vector(theta_a), expected)) < np.radians(1e-3))


def test_inverse_kinematics_matches_paper_form_for_equal_links():
    # theta_a = phi + psi, psi = acos(|C - A| / 2L), computed here by hand for chain 2.
    offset = CENTRE - np.array([0.435, 0.126795])
    psi = math.acos(math.hypot(*offset) / (2 * 0.244))
    phi = math.atan2(offset[1], offset[0])
    theta_a, theta_b = ROBOT.inverse_kinematics(CENTRE)
    assert as_vector(theta_a)[1] == pytest.approx(phi + psi, abs=1e-12)
    assert as_vector(theta_b)[1] == pytest.approx(phi - psi, abs=1e-12)


# ---------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("robot", [ROBOT, UNEQUAL], ids=["equal", "unequal"])
@SETTINGS
@given(p=points)
def test_forward_of_inverse_is_identity_on_every_reachable_branch(robot, p):
    checked = 0
    for branch in robot.branches:
        margin = margin_on(robot, p, branch)
        if not margin > 0.05:  # unreachable (NaN) or too close to a singularity
            continue
        theta_a, theta_b = robot.inverse_kinematics_on(branch)(p)
        np.testing.assert_allclose(as_vector(robot.forward_kinematics(theta_a)), p, atol=1e-12)
        closure = as_vector(robot.loop_closure(ca.vertcat(theta_a, theta_b)))
        assert np.max(np.abs(closure)) < 1e-12
        checked += 1
    assume(checked > 0)


@pytest.mark.parametrize("robot", [ROBOT, UNEQUAL], ids=["equal", "unequal"])
@SETTINGS
@given(
    sign=st.sampled_from([1, -1]),
    delta_a=st.floats(-0.3, 0.3),
    delta_b=st.floats(-0.3, 0.3),
)
def test_inverse_of_forward_is_identity(robot, sign, delta_a, delta_b):
    # Build the pose forwards from chain 1's two angles (an independent path): near the pose of
    # the workspace centre on that elbow branch, perturbed; chain 1's tip then fixes p.
    params = robot.params
    branch = (sign, *params.branch[1:])
    centre_a, centre_b = robot.inverse_kinematics_on(branch)(CENTRE)
    theta_a1 = float(centre_a[0]) + delta_a
    theta_b1 = float(centre_b[0]) + delta_b
    base = params.base_array
    p = (
        base[0]
        + params.active_link_length * np.array([math.cos(theta_a1), math.sin(theta_a1)])
        + params.passive_link_length * np.array([math.cos(theta_b1), math.sin(theta_b1)])
    )
    assume(margin_on(robot, p, branch) > 0.05)
    theta_a, theta_b = robot.inverse_kinematics_on(branch)(p)
    assert abs(wrapped_difference(as_vector(theta_a)[0], theta_a1)) < 1e-10
    assert abs(wrapped_difference(as_vector(theta_b)[0], theta_b1)) < 1e-10
    p_back = as_vector(robot.forward_kinematics(theta_a))
    np.testing.assert_allclose(p_back, p, atol=1e-12)
    theta_a_back, _ = robot.inverse_kinematics_on(branch)(p_back)
    assert np.max(np.abs(wrapped_difference(as_vector(theta_a_back), as_vector(theta_a)))) < 1e-10


def test_all_eight_branches_are_distinct_and_valid():
    assert len(set(ROBOT.branches)) == 8 == len(ALL_BRANCHES)
    solutions = {
        tuple(np.round(as_vector(ROBOT.inverse_kinematics_on(b)(CENTRE)[0]), 9))
        for b in ROBOT.branches
    }
    assert len(solutions) == 8


# ---------------------------------------------------------------------------- velocity level
@pytest.mark.parametrize("robot", [ROBOT, UNEQUAL], ids=["equal", "unequal"])
@SETTINGS
@given(p=points)
def test_jacobians_equal_finite_differences_of_position_ik(robot, p):
    assume(margin_on(robot, p, robot.params.branch) > 0.1)
    jacobian_a, jacobian_b = (np.asarray(m) for m in robot.jacobians(p))
    # Near-singular points have large second derivatives: a small step keeps the O(step^2)
    # truncation error below the tolerance (round-off is ~1e-16 / step ~ 1e-9).
    step = 1e-7
    numeric = np.zeros((6, 2))
    for column in range(2):
        offset = np.zeros(2)
        offset[column] = step
        plus = np.concatenate([as_vector(x) for x in robot.inverse_kinematics(p + offset)])
        minus = np.concatenate([as_vector(x) for x in robot.inverse_kinematics(p - offset)])
        numeric[:, column] = (plus - minus) / (2 * step)
    np.testing.assert_allclose(np.vstack([jacobian_a, jacobian_b]), numeric, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("robot", [ROBOT, UNEQUAL], ids=["equal", "unequal"])
@SETTINGS
@given(p=points, v=velocities, a=velocities)
def test_joint_rates_and_accelerations_match_loop_equation_path(robot, p, v, a):
    assume(margin_on(robot, p, robot.params.branch) > 0.1)
    params = robot.params
    theta_a, theta_b = ref.inverse_kinematics(params, p[None])
    rate_a, rate_b = ref.joint_rates(params, theta_a, theta_b, v[None])
    accel_a, accel_b = ref.joint_accelerations(params, theta_a, theta_b, rate_a, rate_b, a[None])
    sym_rate_a, sym_rate_b = robot.joint_velocities(p, v)
    sym_accel_a, sym_accel_b = robot.joint_accelerations(p, v, a)
    np.testing.assert_allclose(as_vector(sym_rate_a), rate_a[0], rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(as_vector(sym_rate_b), rate_b[0], rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(as_vector(sym_accel_a), accel_a[0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(as_vector(sym_accel_b), accel_b[0], rtol=1e-9, atol=1e-9)


@SETTINGS
@given(p=points, v=velocities, a=velocities)
def test_joint_accelerations_are_time_derivatives_of_joint_velocities(p, v, a):
    assume(margin_on(ROBOT, p, ROBOT.params.branch) > 0.1)
    step = 2e-5

    def rates_at(t: float) -> np.ndarray:
        position = p + v * t + 0.5 * a * t * t
        velocity = v + a * t
        return np.concatenate([as_vector(x) for x in ROBOT.joint_velocities(position, velocity)])

    def central_difference(h: float) -> np.ndarray:
        return (rates_at(h) - rates_at(-h)) / (2 * h)

    # Richardson extrapolation cancels the O(h^2) error, which is large near singularities.
    numeric = (4 * central_difference(step / 2) - central_difference(step)) / 3
    symbolic = np.concatenate([as_vector(x) for x in ROBOT.joint_accelerations(p, v, a)])
    np.testing.assert_allclose(symbolic, numeric, rtol=1e-6, atol=1e-6)


@SETTINGS
@given(p=points, v=velocities, a=velocities)
def test_joint_accelerations_are_second_derivatives_of_position_ik(p, v, a):
    assume(margin_on(ROBOT, p, ROBOT.params.branch) > 0.1)
    step = 1e-4

    def angles_at(t: float) -> np.ndarray:
        position = p + v * t + 0.5 * a * t * t
        return np.concatenate([as_vector(x) for x in ROBOT.inverse_kinematics(position)])

    def second_difference(h: float) -> np.ndarray:
        return (angles_at(h) - 2 * angles_at(0.0) + angles_at(-h)) / h**2

    # Richardson extrapolation cancels the O(h^2) error, which is large near singularities.
    numeric = (4 * second_difference(step / 2) - second_difference(step)) / 3
    symbolic = np.concatenate([as_vector(x) for x in ROBOT.joint_accelerations(p, v, a)])
    np.testing.assert_allclose(symbolic, numeric, rtol=1e-5, atol=1e-4)


@pytest.mark.parametrize("robot", [ROBOT, UNEQUAL], ids=["equal", "unequal"])
def test_algebraic_joint_directions_equal_cos_sin_of_ik_angles(robot):
    p_sym = ca.SX.sym("p", 2)
    rng = np.random.default_rng(3)
    for branch in robot.branches:
        cos_q, sin_q = joint_directions_expr(p_sym, robot.params, branch)
        directions = ca.Function("directions", [p_sym], [cos_q, sin_q])
        for p in CENTRE + rng.uniform(-0.1, 0.1, (5, 2)):
            if not margin_on(robot, p, branch) > 1e-3:
                continue
            q = np.concatenate([as_vector(x) for x in robot.inverse_kinematics_on(branch)(p)])
            cos_value, sin_value = (as_vector(x) for x in directions(p))
            np.testing.assert_allclose(cos_value, np.cos(q), atol=1e-13)
            np.testing.assert_allclose(sin_value, np.sin(q), atol=1e-13)


def test_velocity_ik_is_jacobian_times_velocity():
    v = np.array([0.2, -0.1])
    jacobian_a, jacobian_b = (np.asarray(m) for m in ROBOT.jacobians(CENTRE))
    rate_a, rate_b = ROBOT.joint_velocities(CENTRE, v)
    np.testing.assert_allclose(as_vector(rate_a), jacobian_a @ v, rtol=1e-14)
    np.testing.assert_allclose(as_vector(rate_b), jacobian_b @ v, rtol=1e-14)


# ---------------------------------------------------------------------------- singularity margin
@SETTINGS
@given(p=points)
def test_singularity_margin_matches_numpy(p):
    assume(margin_on(ROBOT, p, ROBOT.params.branch) > 0.02)
    sin_margin, cond_ja = ROBOT.singularity_margin(p)
    theta_a, theta_b = ref.inverse_kinematics(ROBOT.params, p[None])
    assert float(sin_margin) == pytest.approx(np.min(np.abs(np.sin(theta_b - theta_a))), rel=1e-12)
    jacobian_a = np.asarray(ROBOT.jacobians(p)[0])
    assert float(cond_ja) == pytest.approx(np.linalg.cond(jacobian_a), rel=1e-8)


def test_condition_number_stays_low_over_the_paper_square():
    # Our design claim (model/parameters.py, active_link_length) for the paper's square
    # (0.10..0.17 m) x (0.27..0.33 m), Case I.
    xs, ys = np.meshgrid(np.linspace(0.10, 0.17, 15), np.linspace(0.27, 0.33, 13))
    conds = [
        float(ROBOT.singularity_margin([x, y])[1])
        for x, y in zip(xs.ravel(), ys.ravel(), strict=True)
    ]
    # Measured maximum 1.2229 (at a corner): "about 1.22" holds; isotropic (cond 1) at the centre.
    assert 1.0 <= min(conds) < 1.0 + 1e-5 and max(conds) < 1.23


# ---------------------------------------------------------------------------- bad input
def test_ik_outside_workspace_names_chain_and_margin():
    with pytest.raises(WorkspaceError, match=r"out of reach of chain 3.*exceeds"):
        ROBOT.ik([0.135, 0.0])
    assert issubclass(WorkspaceError, ValueError)


def test_ik_near_singularity_names_chain_and_margin():
    # Chain 1 almost fully stretched towards +x.
    reach = 2 * 0.244
    near = np.array([-0.165 + reach * math.cos(0.3), 0.126795 + reach * math.sin(0.3)]) * 1.0
    direction = (near - np.array([-0.165, 0.126795])) / reach
    p = np.array([-0.165, 0.126795]) + direction * (reach - 1e-9)
    with pytest.raises(
        WorkspaceError, match=r"singularity of chain 1: \|sin\(theta_b - theta_a\)\|"
    ):
        ROBOT.ik(p)


# A smaller base (side 0.3 m) where each base joint is within reach of the other chains and
# the passive joints can line up.
SMALL = Robot3RRR(base_joints=((0.0, 0.0), (0.3, 0.0), (0.15, 0.26)))


def test_ik_on_base_joint_is_singular():
    with pytest.raises(WorkspaceError, match=r"singularity of chain 1"):
        SMALL.ik([0.0, 0.0])


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([0.1, 0.2, 0.3], r"shape \(2,\) or \(n, 2\), got shape \(3,\)"),
        ([[0.1, 0.2, 0.3]], r"shape \(2,\) or \(n, 2\), got shape \(1, 3\)"),
        ([math.nan, 0.3], "must be finite"),
        ("abc", "must be numeric"),
    ],
)
def test_ik_rejects_bad_input(value, message):
    with pytest.raises(ValueError, match=message):
        ROBOT.ik(value)


def test_fk_rejects_bad_shape_and_collinear_passive_joints():
    with pytest.raises(ValueError, match=r"shape \(3,\) or \(n, 3\)"):
        ROBOT.fk([0.1, 0.2])
    # All three B_i on the line y = 0.13 m: the FK linear system (13) is singular. (The default
    # base is too tall for this: no line lies within L_a of all three of its joints.)
    length = SMALL.params.active_link_length
    angles = [math.asin((0.13 - y) / length) for _, y in SMALL.params.base_array]
    with pytest.raises(ValueError, match="collinear"):
        SMALL.fk(angles)


def test_numeric_helpers_batch_and_agree_with_functions():
    batch = CENTRE + np.array([[0.0, 0.0], [0.05, -0.03], [-0.04, 0.06]])
    theta_a, theta_b = ROBOT.ik(batch)
    assert theta_a.shape == (3, 3) and theta_b.shape == (3, 3)
    np.testing.assert_allclose(ROBOT.fk(theta_a), batch, atol=1e-12)
    single_a, single_b = ROBOT.ik(batch[1])
    np.testing.assert_allclose(single_a, theta_a[1], rtol=0, atol=0)
    np.testing.assert_allclose(single_b, theta_b[1], rtol=0, atol=0)


def test_symbolic_functions_propagate_nan_and_out_of_reach():
    assert np.all(np.isnan(as_vector(ROBOT.inverse_kinematics([math.nan, 0.3])[0])))
    assert np.all(np.isnan(as_vector(ROBOT.inverse_kinematics([5.0, 5.0])[0])))
    assert np.all(np.isnan(as_vector(ROBOT.forward_kinematics([0.0, math.nan, 0.0]))))


def test_inverse_kinematics_on_rejects_bad_branch():
    with pytest.raises(ValueError, match=r"branch\[1\]=0 .* must be \+1 or -1"):
        ROBOT.inverse_kinematics_on((1, 0, 1))


# ---------------------------------------------------------------------------- parameters
@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"active_link_length": -0.1}, r"active_link_length=-0.1 must be positive"),
        ({"passive_link_length": 0.0}, r"passive_link_length=0.0 must be positive"),
        ({"active_link_mass": math.nan}, r"active_link_mass=nan must be finite"),
        ({"passive_link_mass": math.inf}, r"passive_link_mass=inf must be finite"),
        ({"end_effector_mass": -1.0}, r"end_effector_mass=-1.0 must not be negative"),
        ({"active_joint_friction": -0.1}, r"active_joint_friction=-0.1 must not be negative"),
        ({"active_link_inertia": -1e-3}, r"active_link_inertia=-0.001 must not be negative"),
        ({"branch": (1, 1)}, r"branch=\(1, 1\) must be three signs"),
        ({"branch": (1, 2, 1)}, r"branch\[1\]=2"),
        ({"base_joints": ((0, 0), (1, 0))}, r"base_joints must have shape \(3, 2\)"),
        ({"base_joints": ((0, 0), (0, 0), (0.1, 0.2))}, r"A1 and A2 coincide"),
        ({"base_joints": ((0, 0), (0.3, math.nan), (0.1, 0.2))}, r"base_joints=.* must be finite"),
        (
            {"base_joints": ((0, 0), (2.0, 0), (1.0, 1.0))},
            r"smallest circle enclosing them has radius 1 m.*L_a \+ L_b = 0.488 m",
        ),
        ({"active_link_mass": "heavy"}, r"active_link_mass='heavy' is not a real number"),
    ],
)
def test_parameters_refuse_impossible_values(overrides, message):
    with pytest.raises(ValueError, match=message):
        RobotParameters(**overrides)


def test_unequal_links_with_no_common_annulus_are_refused():
    # Reach 0.5 m, hole 0.3 m: the circumcentre is reachable but too close to every A_i.
    with pytest.raises(ValueError, match="annulus"):
        RobotParameters(
            active_link_length=0.4,
            passive_link_length=0.1,
            base_joints=((0.0, 0.0), (0.3, 0.0), (0.15, 0.26)),
        )


def test_parameter_defaults_are_uniform_bars_and_follow_overrides():
    params = RobotParameters()
    assert params.active_link_com == pytest.approx(0.122)
    assert params.passive_link_inertia == pytest.approx(0.5 * 0.244**2 / 12)
    longer = params.replace(active_link_length=0.3)
    assert longer.active_link_com == pytest.approx(0.15)
    assert longer.active_link_inertia == pytest.approx(1.0 * 0.3**2 / 12)
    explicit = RobotParameters(active_link_com=0.1).replace(active_link_length=0.3)
    assert explicit.active_link_com == pytest.approx(0.1)
    robot = Robot3RRR(params, end_effector_mass=0.2)
    assert robot.params.end_effector_mass == 0.2 and params.end_effector_mass == 0.0
    with pytest.raises(TypeError, match="RobotParameters"):
        Robot3RRR({"active_link_length": 0.2})
