"""The vectorised NumPy batch baseline: a whole batch of closed-loop rollouts at once.

:func:`simulate_numpy_batch` is what a competent NumPy user would write to run many gain
vectors together: every array carries the batch on its leading axis, the only Python loops
are over the time steps and the RK4 stages, and the fuzzy inference runs over (batch, joint)
with the rule base as arrays (a one-hot consequent matrix). It simulates exactly what the
compiled rollout (:class:`model.simulation.ClosedLoopSimulator`) does: the same desired
joint trajectory, disturbance sampled at mid-period, error ``desired - measured`` wrapped
by ``atan2(sin, cos)`` and fed to Table 1 with the minus sign (see
:mod:`reports.control.registry`), RK4 with the torque held over each control period, and the
same failure detection (a member that leaves the workspace, nears a singularity or
diverges is frozen and flagged).

Reused, as :mod:`reports.verify.numpy_loop` does: the robot equations of
:mod:`model.reference_numpy` (already vectorised over a leading axis), the triangle
formula :func:`fuzzy.sets.triangle`, and :func:`fuzzy.reference.centroid` and
:func:`fuzzy.reference.reduce_closed_form` (the exact Karnik-Mendel interval over every
switch point by prefix sums, vectorised over rows). Written here instead: the membership
grades of all sets at once (``Partition.grades`` loops over the sets), the firing and
consequent aggregation of all rules at once (``fuzzy.reference.aggregate_rules`` loops over
the 49 rules), and the loop setup (inline in ``simulate_numpy``, not a helper there).

``main()`` (``python -m benchmarks bench_numpy_batch``) times a batch of 30 on the full
Case I (6,000 steps) with this function and with the compiled ``simulate_batch`` of the same
gains (its first call excluded so that no compile time is counted), and
prints both and the ratio numpy / compiled; the target is a ratio of at least 15x. The
compiled batch runs on ``simulate_batch``'s 2 threads, the numpy one on one core: the CPU
times are printed too.
"""

from __future__ import annotations

import functools
from types import SimpleNamespace
from typing import Any

import numpy as np

from benchmarks.timing import best_of
from fuzzy.reference import centroid, reduce_closed_form
from fuzzy.sets import output_grid, triangle
from model import reference_numpy as robot_reference
from model.parameters import RobotParameters
from reports.config.scenarios import Scenario, load_config
from reports.control.laws import GAIN_NAMES
from reports.control.registry import controller
from reports.control.simulators import make_simulator
from reports.verify.numpy_loop import loop_inputs

__all__ = ["simulate_numpy_batch", "main"]

#: The ratio numpy batch / compiled batch that the benchmark prints as its target.
TARGET_RATIO = 15.0
#: Batch of the benchmark: 30 members from half to one and a half times a smooth gain vector.
BENCH_GAINS = (
    np.tile([30.0, 30, 30, 1, 1, 1, 40, 40, 40], (30, 1)) * np.linspace(0.5, 1.5, 30)[:, None]
)


def _triangles(sets: Any) -> SimpleNamespace:
    """The triangles of a partition as arrays, for :func:`fuzzy.sets.triangle` (duck-typed)."""
    return SimpleNamespace(
        **{f: np.array([getattr(s, f) for s in sets]) for f in ("left", "peak", "right", "height")}
    )


def _grades(x: np.ndarray, sets: SimpleNamespace) -> np.ndarray:
    """Grades of ``x`` (...,) in every set: shape (..., n_sets), the shared triangle formula."""
    return triangle(x[..., None], sets, np.minimum, np.maximum)


class _BatchFLC:
    """A fuzzy controller evaluated on (batch, joint) arrays, its rule base as arrays.

    Parameters
    ----------
    kind : {"t1", "it2"}
        Which registered controller; its settings come from
        ``reports.control.registry.controller(kind).fuzzy().settings``.
    """

    def __init__(self, kind: str) -> None:
        spec = controller(kind)
        if spec.fuzzy is None:
            raise ValueError(f"controller {kind!r} has no fuzzy sets")
        s = spec.fuzzy().settings
        self.kind = kind
        self.y = output_grid(s.n_points)
        labels = s.output.labels
        # consequent[l, r * n_error + c]: rule (rate r, error c) concludes output label l.
        flat = [label for row in s.rule_table for label in row]
        self.consequent = np.array([[lab == out for lab in flat] for out in labels])
        if kind == "t1":
            parts = [(s.error, s.error_rate, s.output)]
        else:  # lower sets first, then upper
            parts = [
                tuple(getattr(p, side) for p in (s.error, s.error_rate, s.output))
                for side in ("lower_partition", "upper_partition")
            ]
        self.sides = [
            (_triangles(err.sets), _triangles(rate.sets), out.grades(self.y))
            for err, rate, out in parts
        ]

    def _aggregate(self, x_e: np.ndarray, x_de: np.ndarray, side: tuple) -> np.ndarray:
        """Aggregated output set, shape (n, 3, K), of saturated inputs (n, 3)."""
        err, rate, out_grades = side
        mu_e, mu_de = _grades(x_e, err), _grades(x_de, rate)  # (n, 3, 7)
        firing = np.minimum(mu_de[..., :, None], mu_e[..., None, :])  # (n, 3, rate, error)
        firing = firing.reshape(*firing.shape[:-2], -1)  # (n, 3, 49)
        # F_l = max of the firing of the rules concluding l (0 if none), then Mamdani max-min.
        strength = np.max(np.where(self.consequent, firing[..., None, :], 0.0), axis=-1)
        return np.max(np.minimum(strength[..., :, None], out_grades), axis=-2)

    def __call__(self, x_e: np.ndarray, x_de: np.ndarray) -> np.ndarray:
        """Normalised output u (n, 3) of the saturated inputs x_e, x_de (n, 3)."""
        shape, k = x_e.shape, len(self.y)
        sets = [self._aggregate(x_e, x_de, side).reshape(-1, k) for side in self.sides]
        if self.kind == "t1":
            return centroid(self.y, sets[0]).reshape(shape)
        y_l, y_r = reduce_closed_form(self.y, *sets)
        return ((y_l + y_r) / 2.0).reshape(shape)


@functools.cache
def _flc(kind: str) -> _BatchFLC:
    return _BatchFLC(kind)


def _check_batch(gains_batch: Any) -> np.ndarray:
    gains = np.asarray(gains_batch, dtype=float)
    gains = gains[None, :] if gains.ndim == 1 else gains
    if gains.ndim != 2 or gains.shape[1] != len(GAIN_NAMES):
        raise ValueError(f"gains_batch must have shape (n, {len(GAIN_NAMES)}), got {gains.shape}")
    if not np.all(np.isfinite(gains)) or np.any(gains < 0):
        raise ValueError("gains must be finite and >= 0")
    return gains


def simulate_numpy_batch(
    kind: str,
    scenario: Scenario,
    gains_batch: np.ndarray,
    duration: float | None = None,
    *,
    params: RobotParameters | None = None,
) -> dict[str, np.ndarray]:
    """Simulate one closed-loop rollout per gain vector, the whole batch at once, in numpy.

    Parameters
    ----------
    kind : {"t1", "it2"}
        Which fuzzy controller (its registered settings).
    scenario : Scenario
        Trajectory, disturbance and loop settings (e.g. from ``load_config()``).
    gains_batch : array_like, shape (n, 9)
        One gain vector per row, in the order K_p1..3, K_d1..3, K_o1..3.
    duration : float, optional
        Simulated time, s (default: the whole scenario).
    params : RobotParameters, optional
        Robot parameters (default: the documented defaults, as ``make_simulator``).

    Returns
    -------
    dict of numpy.ndarray
        ``t`` (N,) s; ``p`` (n, N, 2) m; ``theta_a`` (n, N, 3) rad; ``tau`` (n, N, 3) N m
        (controller torques held over each period, without the disturbance); ``alive``
        (n, N) bool, the state at the start of each period is valid; ``feasible`` (n,) bool.
        Row k describes the state at the start of period k, as ``SimulationResult``.
    """
    gains = _check_batch(gains_batch)
    params = params if params is not None else RobotParameters()
    flc = _flc(kind)
    loop = scenario.loop
    h = loop.control_period
    t, theta_d, dtheta_d, disturbance = loop_inputs(scenario, params, duration)
    n_steps = t.size
    k_p, k_d, k_o = gains[:, 0:3], gains[:, 3:6], gains[:, 6:9]
    n = gains.shape[0]

    def derivative(x: np.ndarray, torque: np.ndarray) -> np.ndarray:
        a = robot_reference.forward_dynamics(params, x[:, 0:2], x[:, 2:4], torque)
        return np.concatenate([x[:, 2:4], a], axis=1)

    x = np.tile([*scenario.trajectory.start, 0.0, 0.0], (n, 1))
    alive = np.ones(n, dtype=bool)
    p_out, theta_out = np.empty((n, n_steps, 2)), np.empty((n, n_steps, 3))
    tau_out, alive_out = np.empty((n, n_steps, 3)), np.empty((n, n_steps), dtype=bool)
    sub = h / loop.substeps
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # failing members
        for k in range(n_steps):
            theta, theta_b = robot_reference.inverse_kinematics(params, x[:, 0:2])
            dtheta, _ = robot_reference.joint_rates(params, theta, theta_b, x[:, 2:4])
            diff = theta_d[k] - theta
            e = np.arctan2(np.sin(diff), np.cos(diff))  # wrapped as the compiled step does
            de = dtheta_d[k] - dtheta
            # Table 1 is written for measured - desired (see reports.control.registry).
            tau = k_o * flc(np.clip(-k_p * e, -1.0, 1.0), np.clip(-k_d * de, -1.0, 1.0))
            p_out[:, k], theta_out[:, k], tau_out[:, k], alive_out[:, k] = (
                x[:, 0:2],
                theta,
                tau,
                alive,
            )
            u = tau + disturbance[k]
            x_new = x
            for _ in range(loop.substeps):
                k1 = derivative(x_new, u)
                k2 = derivative(x_new + 0.5 * sub * k1, u)
                k3 = derivative(x_new + 0.5 * sub * k2, u)
                k4 = derivative(x_new + sub * k3, u)
                x_new = x_new + (sub / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
            # Failure detection of model.simulation.build_step (NaN compares false: dead).
            theta_n, theta_bn = robot_reference.inverse_kinematics(params, x_new[:, 0:2])
            margin = np.min(np.abs(np.sin(theta_bn - theta_n)), axis=1)
            speed2 = np.sum(x_new[:, 2:4] ** 2, axis=1)
            alive = alive & (margin > loop.min_singularity_margin) & (speed2 < loop.max_speed**2)
            x = np.where(alive[:, None], x_new, x)
    feasible = np.all(alive_out, axis=1) & np.all(np.isfinite(tau_out), axis=(1, 2))
    return {
        "t": t,
        "p": p_out,
        "theta_a": theta_out,
        "tau": tau_out,
        "alive": alive_out,
        "feasible": feasible,
    }


def main() -> None:
    """Time the numpy batch and the compiled batch of the same 30 gains on the full Case I."""
    scenarios, _ = load_config()
    case = scenarios["I"]
    gains = BENCH_GAINS
    n_steps = int(round(case.trajectory.duration / case.loop.control_period))
    print(
        f"batch of {gains.shape[0]} on Case I, all {n_steps} steps (not scaled); compiled: "
        "make_simulator().simulate_batch, 2 threads, first call excluded"
    )
    print(
        f"{'':>4} {'numpy wall':>10} {'(cpu)':>7} {'compiled wall':>13} {'(cpu)':>7} "
        f"{'numpy/compiled':>14} {'(cpu)':>6} {'target':>7}"
    )
    for kind in ("it2", "t1"):
        _flc(kind)  # build the rule arrays once, outside the timing
        numpy_wall, numpy_cpu = best_of(lambda k=kind: simulate_numpy_batch(k, case, gains), 1)
        sim = make_simulator(kind, case)
        sim.simulate_batch(gains)  # first call: loads the library, maps the batch
        wall, cpu = best_of(lambda sim=sim: sim.simulate_batch(gains), 3)
        ratio = numpy_wall / wall
        verdict = "met" if ratio >= TARGET_RATIO else "not met"
        print(
            f"{kind:>4} {numpy_wall:8.2f} s {numpy_cpu:5.1f} s {wall:11.3f} s {cpu:5.2f} s "
            f"{ratio:13.1f}x {numpy_cpu / cpu:5.1f}x {TARGET_RATIO:5.0f}x  ({verdict})"
        )
    print(
        "ratio = numpy wall / compiled wall (target >= 15x); (cpu) the same in CPU time, "
        "which does not credit the compiled batch's second thread and is robust to other load"
    )


if __name__ == "__main__":
    main()
