"""Forward dynamics of the 3-RRR model over 10,000 states: compiled C vs CasADi VM vs numpy.

Also reports the cold generate-and-compile time of the model (every symbolic Function of the
robot bundled into one Function, compiled into a fresh temporary build folder, so no cache
helps). Our targets: <= 1 microsecond per state compiled on one core; cold compile
under 10 s. Nothing here is asserted: numbers are printed only.
"""

from __future__ import annotations

import tempfile
import time

import casadi as ca
import numpy as np

from model import Robot3RRR, rk4_step
from model import reference_numpy as ref
from model.codegen import compile_function

N_STATES = 10_000


def best_time(call, repeats: int = 7) -> float:
    """Best wall time (s) of ``repeats`` calls, after one warm-up call."""
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def cpu_and_wall(call) -> tuple[float, float]:
    """CPU and wall time (s) of one call, to show the map really runs on one core."""
    cpu = time.process_time()
    wall = time.perf_counter()
    call()
    return time.process_time() - cpu, time.perf_counter() - wall


def model_bundle(robot: Robot3RRR) -> ca.Function:
    """All of the robot's symbolic Functions in one Function (one cold compile)."""
    p = ca.SX.sym("p", 2)
    v = ca.SX.sym("v", 2)
    a = ca.SX.sym("a", 2)
    tau = ca.SX.sym("tau", 3)
    preload = ca.SX.sym("preload")
    theta_a, theta_b = robot.inverse_kinematics(p)
    q = ca.vertcat(theta_a, theta_b)
    qdot = ca.vertcat(*robot.joint_velocities(p, v))
    outputs = [
        robot.forward_kinematics(theta_a),
        *robot.jacobians(p),
        *robot.joint_accelerations(p, v, a),
        *robot.singularity_margin(p),
        robot.mass_matrix(p),
        robot.coriolis_matrix(p, v),
        robot.kinetic_energy(p, v),
        robot.forward_dynamics(p, v, tau),
        robot.inverse_dynamics(p, v, a, preload),
        *robot.constrained_dynamics(q, qdot, tau),
        rk4_step(robot.state_derivative)(ca.vertcat(p, v), tau, 1e-3),
    ]
    return ca.Function("model_bundle", [p, v, a, tau, preload], outputs)


def main() -> None:
    """Print per-state times and ratios, and the cold compile times."""
    robot = Robot3RRR()
    rng = np.random.default_rng(0)
    p = np.array([0.135, 0.30]) + rng.uniform(-0.035, 0.035, (N_STATES, 2))
    v = rng.uniform(-0.3, 0.3, (N_STATES, 2))
    tau = rng.uniform(-2.0, 2.0, (N_STATES, 3))

    build_started = time.perf_counter()
    batch_vm = robot.forward_dynamics.map(N_STATES)
    build_time = time.perf_counter() - build_started

    with tempfile.TemporaryDirectory(prefix="it2rrr_bench_") as build_dir:
        start = time.perf_counter()
        batch_compiled = compile_function(batch_vm, build_dir=build_dir)
        cold_forward = time.perf_counter() - start
        start = time.perf_counter()
        bundle = model_bundle(robot)
        compile_function(bundle, build_dir=build_dir)
        cold_bundle = time.perf_counter() - start
        start = time.perf_counter()
        compile_function(bundle, build_dir=build_dir)
        warm_bundle = time.perf_counter() - start

        args = (p.T, v.T, tau.T)
        a_vm = np.asarray(batch_vm(*args)).T
        a_c = np.asarray(batch_compiled(*args)).T
        a_np = ref.forward_dynamics(robot.params, p, v, tau)
        agreement_c = np.max(np.abs(a_c - a_vm) / np.maximum(np.abs(a_vm), 1.0))
        agreement_np = np.max(np.abs(a_np - a_vm) / np.maximum(np.abs(a_vm), 1.0))

        # Evaluation proper: arguments already CasADi DMs. Converting numpy arrays to DM and
        # back is timed separately, because it costs more than the compiled evaluation itself.
        dm_args = [ca.DM(arg) for arg in args]
        t_compiled = best_time(lambda: batch_compiled(*dm_args))
        t_vm = best_time(lambda: batch_vm(*dm_args), repeats=3)
        t_numpy = best_time(lambda: ref.forward_dynamics(robot.params, p, v, tau))
        t_compiled_numpy_io = best_time(lambda: np.asarray(batch_compiled(*args)))
        cpu, wall = cpu_and_wall(lambda: [batch_compiled(*dm_args) for _ in range(20)])

    per_state = {
        name: t / N_STATES * 1e9
        for name, t in (
            ("compiled C", t_compiled),
            ("CasADi VM", t_vm),
            ("numpy", t_numpy),
            ("compiled C, numpy in/out", t_compiled_numpy_io),
        )
    }
    print(
        f"forward dynamics over {N_STATES} states (Function.map, serial), "
        f"{robot.forward_dynamics.n_instructions()} VM instructions per state"
    )
    for name, nanoseconds in per_state.items():
        ratio = nanoseconds / per_state["compiled C"]
        print(f"  {name:<25s} {nanoseconds:9.1f} ns/state   {ratio:6.1f} x compiled")
    print(
        f"  compiled CPU/wall over 20 batches: {cpu / wall:.2f} (1.00 = one core, < 1 = contended)"
    )
    print(f"  max relative difference to VM: compiled {agreement_c:.1e}, numpy {agreement_np:.1e}")
    verdict = "met" if per_state["compiled C"] <= 1000 else "MISSED"
    print(f"  target <= 1000 ns/state compiled: {verdict}")
    print(f"symbolic build of the mapped Function: {build_time * 1e3:.1f} ms")
    print(f"cold generate+compile, forward dynamics map({N_STATES}): {cold_forward:.2f} s")
    print(
        f"cold generate+compile, whole model bundle: {cold_bundle:.2f} s "
        f"(target < 10 s: {'met' if cold_bundle < 10 else 'MISSED'}); "
        f"cached reload {warm_bundle * 1e3:.0f} ms"
    )


if __name__ == "__main__":
    main()
