"""The generic RK4 step: validation, exactness on a linear ODE, order 4, agreement with CVODES."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from model import Robot3RRR, rk4_step

ROBOT = Robot3RRR(active_joint_friction=0.02, end_effector_mass=0.1)
X0 = np.array([0.13, 0.31, 0.25, -0.3])
TAU = np.array([0.8, -0.5, 0.3])
HORIZON = 0.2  # s


def cvodes_reference(ode: ca.Function, x0: np.ndarray, u: np.ndarray, horizon: float) -> np.ndarray:
    x = ca.SX.sym("x", ode.size1_in(0))
    u_sym = ca.SX.sym("u", ode.size1_in(1))
    problem = {"x": x, "p": u_sym, "ode": ode(x, u_sym)}
    integrator = ca.integrator(
        "reference", "cvodes", problem, 0.0, horizon, {"abstol": 1e-12, "reltol": 1e-12}
    )
    return np.asarray(integrator(x0=x0, p=u)["xf"]).ravel()


def rk4_solution(ode: ca.Function, steps: int, substeps: int = 1) -> np.ndarray:
    step = rk4_step(ode, substeps)
    trajectory = step.mapaccum(steps)
    states = np.asarray(trajectory(X0, np.tile(TAU[:, None], (1, steps)), HORIZON / steps))
    return states[:, -1]


def test_rk4_matches_cvodes_on_the_robot():
    reference = cvodes_reference(ROBOT.state_derivative, X0, TAU, HORIZON)
    final = rk4_solution(ROBOT.state_derivative, 2000)
    # The motion is not trivial: the end-effector travels more than a centimetre.
    assert np.linalg.norm(reference[0:2] - X0[0:2]) > 0.01
    np.testing.assert_allclose(final, reference, rtol=0, atol=1e-10)


def test_rk4_converges_with_order_four():
    reference = cvodes_reference(ROBOT.state_derivative, X0, TAU, HORIZON)
    step_counts = np.array([10, 20, 40, 80])
    errors = np.array(
        [np.max(np.abs(rk4_solution(ROBOT.state_derivative, n) - reference)) for n in step_counts]
    )
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(errors > 1e-11), "errors must stay above the reference's own accuracy"
    assert np.all((orders > 3.6) & (orders < 4.4)), orders


def test_substeps_equal_repeated_single_steps():
    single = rk4_step(ROBOT.state_derivative)
    multi = rk4_step(ROBOT.state_derivative, n_substeps=4)
    dt = 0.01
    x = X0.copy()
    for _ in range(4):
        x = np.asarray(single(x, TAU, dt / 4)).ravel()
    np.testing.assert_allclose(np.asarray(multi(X0, TAU, dt)).ravel(), x, rtol=1e-15, atol=1e-15)


def test_rk4_on_scalar_linear_ode_has_fifth_order_local_error():
    x = ca.SX.sym("x")
    u = ca.SX.sym("u")
    rate = -3.0
    ode = ca.Function("decay", [x, u], [rate * x + u], ["x", "u"], ["xdot"])
    step = rk4_step(ode)
    assert step.name() == "rk4_decay"
    assert step.name_in() == ["x", "u", "dt"] and step.name_out() == ["x_next"]

    def local_error(dt: float) -> float:
        exact = 1.5 * math.exp(rate * dt) + 0.7 * (math.exp(rate * dt) - 1.0) / rate
        return abs(float(step(1.5, 0.7, dt)) - exact)

    ratio = local_error(0.02) / local_error(0.01)
    assert 30.0 < ratio < 34.0  # 2^5 = 32


def test_rk4_inlines_into_symbolic_graphs():
    step = rk4_step(ROBOT.state_derivative)
    assert step.is_a("SXFunction")
    x = ca.SX.sym("x", 4)
    assert isinstance(step(x, TAU, 0.001), ca.SX)


@pytest.mark.parametrize(
    ("ode", "substeps", "error", "message"),
    [
        ("not a function", 1, TypeError, "must be a casadi.Function"),
        (None, 0, ValueError, "n_substeps=0 must be at least 1"),
        (None, 2.5, TypeError, "n_substeps must be an integer"),
        (None, True, TypeError, "n_substeps must be an integer"),
    ],
)
def test_rk4_rejects_bad_arguments(ode, substeps, error, message):
    ode = ROBOT.state_derivative if ode is None else ode
    with pytest.raises(error, match=message):
        rk4_step(ode, substeps)


def test_rk4_rejects_odes_with_wrong_signature():
    x = ca.SX.sym("x", 2)
    one_input = ca.Function("f", [x], [x])
    with pytest.raises(ValueError, match="must have inputs"):
        rk4_step(one_input)
    u = ca.SX.sym("u")
    wrong_output = ca.Function("g", [x, u], [x[0] * u])
    with pytest.raises(ValueError, match="xdot must match"):
        rk4_step(wrong_output)
