"""The model's Functions compiled to C agree with CasADi's virtual machine to 1e-12."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from model import Robot3RRR, rk4_step
from model.codegen import compile_function, find_compiler

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")

ROBOT = Robot3RRR(end_effector_mass=0.1, active_joint_friction=0.02)
N_POINTS = 50


def model_bundle(robot: Robot3RRR) -> ca.Function:
    """Every symbolic Function of the robot in one Function, so one compile covers them all."""
    p = ca.SX.sym("p", 2)
    v = ca.SX.sym("v", 2)
    a = ca.SX.sym("a", 2)
    tau = ca.SX.sym("tau", 3)
    preload = ca.SX.sym("preload")
    theta_a, theta_b = robot.inverse_kinematics(p)
    q = ca.vertcat(theta_a, theta_b)
    qdot = ca.vertcat(*robot.joint_velocities(p, v))
    outputs = {
        "p_fk": robot.forward_kinematics(theta_a),
        "q": q,
        "J": ca.vertcat(*robot.jacobians(p)),
        "qddot": ca.vertcat(*robot.joint_accelerations(p, v, a)),
        "margin": ca.vertcat(*robot.singularity_margin(p)),
        "M": robot.mass_matrix(p),
        "C": robot.coriolis_matrix(p, v),
        "T": robot.kinetic_energy(p, v),
        "a_fd": robot.forward_dynamics(p, v, tau),
        "tau_id": robot.inverse_dynamics(p, v, a, preload),
        "kkt": ca.vertcat(*robot.constrained_dynamics(q, qdot, tau)),
        "x_next": rk4_step(robot.state_derivative, 2)(ca.vertcat(p, v), tau, 1e-3),
    }
    return ca.Function(
        "model_bundle",
        [p, v, a, tau, preload],
        list(outputs.values()),
        ["p", "v", "a", "tau", "preload"],
        list(outputs),
    )


@pytest.fixture(scope="module")
def random_inputs() -> list[np.ndarray]:
    rng = np.random.default_rng(2)
    centre = np.array([0.135, 0.30])
    return [
        (centre + rng.uniform(-0.08, 0.08, (N_POINTS, 2))).T,
        rng.uniform(-0.5, 0.5, (2, N_POINTS)),
        rng.uniform(-10.0, 10.0, (2, N_POINTS)),
        rng.uniform(-3.0, 3.0, (3, N_POINTS)),
        rng.uniform(-1.0, 1.0, (1, N_POINTS)),
    ]


def assert_same(compiled_outputs, vm_outputs, names):
    for name, compiled, vm in zip(names, compiled_outputs, vm_outputs, strict=True):
        compiled = np.asarray(compiled)
        vm = np.asarray(vm)
        assert np.all(np.isfinite(vm)), name
        scale = np.maximum(np.abs(vm), 1.0)
        assert np.max(np.abs(compiled - vm) / scale) < 1e-12, name


def test_compiled_model_equals_virtual_machine(tmp_path_factory, random_inputs):
    bundle = model_bundle(ROBOT)
    compiled = compile_function(bundle, build_dir=tmp_path_factory.mktemp("codegen"))
    assert not compiled.is_a("SXFunction"), "expected a compiled external Function"
    assert compiled.name_in() == bundle.name_in()
    assert compiled.name_out() == bundle.name_out()
    batch_vm = bundle.map(N_POINTS)
    batch_compiled = compiled.map(N_POINTS)
    assert_same(batch_compiled(*random_inputs), batch_vm(*random_inputs), bundle.name_out())


def test_compiled_state_derivative_batch_equals_virtual_machine(tmp_path_factory, random_inputs):
    # The simulator's hot path: state_derivative mapped over a batch, compiled as one Function.
    batch = ROBOT.state_derivative.map(N_POINTS)
    compiled = compile_function(batch, build_dir=tmp_path_factory.mktemp("codegen_map"))
    x = np.vstack(random_inputs[0:2])
    assert_same([compiled(x, random_inputs[3])], [batch(x, random_inputs[3])], ["xdot"])


def test_compiled_function_propagates_nan(tmp_path_factory):
    compiled = compile_function(
        ROBOT.forward_dynamics, build_dir=tmp_path_factory.mktemp("codegen_nan")
    )
    assert np.all(np.isnan(np.asarray(compiled([np.nan, 0.3], [0.0, 0.0], [0.0, 0.0, 0.0]))))
