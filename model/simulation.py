"""Closed-loop simulation of the robot under any sampled joint-space control law.

The whole rollout (desired joint trajectory, inverse kinematics, control law with a
zero-order hold, RK4 integration of the reduced dynamics, disturbance, failure detection)
is one CasADi Function: a single control period is built on SX, repeated with
``mapaccum`` over the steps, generated to C and compiled (:mod:`model.codegen`).

The control law is any ``casadi.Function`` with inputs ``(e, de, gains)`` and output
``tau``: ``e = theta_desired - theta_measured`` (3,), rad, wrapped to (-pi, pi];
``de`` its rate (3,), rad/s; ``gains`` (n_gains,); ``tau`` (3,), N m on the active joints.
A law may take a fourth input, ``context`` (10,): ``[p; v; p_d; v_d; a_d]``, the measured
and desired end-effector position (m), velocity (m/s) and desired acceleration (m/s^2), for
model-based laws such as :func:`computed_torque_law`. This module knows nothing of fuzzy
logic: a PD, a computed-torque or a fuzzy law plugs in the same way.

A rollout that leaves the workspace, comes within ``min_singularity_margin`` of a
singularity or diverges is frozen at its last valid state from then on and flagged
infeasible: failure is an outcome, not an exception, so one bad member never spoils a batch.
"""

from __future__ import annotations

import itertools
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from model.codegen import compile_function
from model.integrator import rk4_step
from model.metrics import batch_tracking_metrics
from model.trajectory import WaypointTrajectory

__all__ = [
    "LoopSettings",
    "SimulationResult",
    "ClosedLoopSimulator",
    "build_step",
    "computed_torque_law",
    "default_workers",
    "RolloutEvaluationError",
]


@dataclass(frozen=True)
class LoopSettings:
    """Settings of the sampled closed loop.

    Parameters
    ----------
    control_period : float
        Sampling period of the controller, s; the paper's 0.5 ms.
    substeps : int
        RK4 substeps per control period. One is enough: doubling it changes every
        metric of the paper's scenarios by less than 1e-6 relative (see the substep study
        in ``tests/test_simulation.py`` and the README).
    min_singularity_margin : float
        Smallest admissible ``min_i |sin(theta_b_i - theta_a_i)|`` (a chain stretched
        or folded flat); below it the rollout stops as infeasible. 0.05 is about 2.9 deg.
    max_speed : float
        End-effector speed, m/s, above which the rollout is declared diverged (the paper's
        robot moves at 0.3 m/s at most).
    """

    control_period: float = 5e-4
    substeps: int = 1
    min_singularity_margin: float = 0.05
    max_speed: float = 20.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.control_period) and self.control_period > 0):
            raise ValueError(f"control_period must be > 0 s, got {self.control_period!r}")
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {self.substeps!r}")
        if not (0.0 <= self.min_singularity_margin < 1.0):
            raise ValueError(
                f"min_singularity_margin must lie in [0, 1), got {self.min_singularity_margin!r}"
            )
        if not (self.max_speed > 0):
            raise ValueError(f"max_speed must be > 0 m/s, got {self.max_speed!r}")


def _wrap(angle: ca.SX) -> ca.SX:
    return ca.atan2(ca.sin(angle), ca.cos(angle))


def build_step(robot, control_law: ca.Function, settings: LoopSettings) -> ca.Function:
    """One control period of the closed loop, as an SX Function.

    Parameters
    ----------
    robot : model.Robot3RRR
        Supplies ``inverse_kinematics``, ``jacobians``, ``singularity_margin`` and
        ``state_derivative``.
    control_law : casadi.Function
        ``(e, de, gains) -> tau``, see the module docstring.
    settings : LoopSettings
        Sampling period, substeps and failure thresholds.

    Returns
    -------
    casadi.Function
        ``step(x, theta_d, dtheta_d, desired, d, gains) -> (x_next, p, theta_a, tau, alive)``
        with ``x = [p; v; alive]`` (5,): position (m), velocity (m/s) and a 0/1 flag;
        ``desired = [p_d; v_d; a_d]`` (6,) the desired end-effector motion; the other outputs
        describe the state at the start of the period.
    """
    _check_law(control_law)
    n_gains = control_law.size1_in(2)
    x = ca.SX.sym("x", 5)
    theta_d = ca.SX.sym("theta_d", 3)
    dtheta_d = ca.SX.sym("dtheta_d", 3)
    desired = ca.SX.sym("desired", 6)
    d = ca.SX.sym("d", 3)
    gains = ca.SX.sym("gains", n_gains)
    p, v, alive = x[0:2], x[2:4], x[4]
    theta_a, _ = robot.inverse_kinematics(p)
    j_a, _ = robot.jacobians(p)
    e = _wrap(theta_d - theta_a)
    de = dtheta_d - j_a @ v
    if control_law.n_in() == 4:
        tau = control_law(e, de, gains, ca.vertcat(p, v, desired))
    else:
        tau = control_law(e, de, gains)
    # The dynamics as a call, not inlined into each of RK4's four stages: the generated C
    # holds them once and the step stays in the instruction cache (bit-identical results;
    # a 6,000-step IT2 rollout about 17 ms against 22 ms with the stages inlined).
    ode = robot.state_derivative
    ode = ca.Function(
        f"{ode.name()}_call", ode.sx_in(), ode.call(ode.sx_in()), ode.name_in(),
        ode.name_out(), {"never_inline": True},
    )  # fmt: skip
    integrate = rk4_step(ode, settings.substeps)
    x_new = integrate(x[0:4], tau + d, settings.control_period)
    margin, _ = robot.singularity_margin(x_new[0:2])
    speed2 = ca.sumsqr(x_new[2:4])
    # Comparisons with NaN are false, so a NaN anywhere also ends the rollout here.
    ok = alive * (margin > settings.min_singularity_margin) * (speed2 < settings.max_speed**2)
    x_next = ca.vertcat(ca.if_else(ok, x_new, x[0:4]), ok)
    return ca.Function(
        "closed_loop_step",
        [x, theta_d, dtheta_d, desired, d, gains],
        [x_next, p, theta_a, tau, alive],
        ["x", "theta_d", "dtheta_d", "desired", "d", "gains"],
        ["x_next", "p", "theta_a", "tau", "alive"],
    )


def computed_torque_law(robot) -> ca.Function:
    """A task-space computed-torque law: the model-based baseline.

    ``tau = inverse_dynamics(p, v, a_d + k_p (p_d - p) + k_d (v_d - v))``, the minimum-norm
    torques that give the end-effector the commanded acceleration, so that with an exact
    model and continuous control the error obeys ``e'' + k_d e' + k_p e = 0``.

    Parameters
    ----------
    robot : model.Robot3RRR
        The model the law inverts (it may differ from the simulated plant).

    Returns
    -------
    casadi.Function
        ``(e, de, gains, context) -> tau`` with ``gains = [k_p (1/s^2), k_d (1/s)]`` and
        ``context = [p; v; p_d; v_d; a_d]`` (see the module docstring); ``e`` and ``de`` are
        unused.
    """
    e, de = ca.SX.sym("e", 3), ca.SX.sym("de", 3)
    gains, context = ca.SX.sym("gains", 2), ca.SX.sym("context", 10)
    p, v, p_d, v_d, a_d = (context[i : i + 2] for i in range(0, 10, 2))
    command = a_d + gains[0] * (p_d - p) + gains[1] * (v_d - v)
    tau = robot.inverse_dynamics(p, v, command, 0.0)
    return ca.Function(
        "computed_torque", [e, de, gains, context], [tau], ["e", "de", "gains", "context"], ["tau"]
    )


def _check_law(control_law: ca.Function) -> None:
    if not isinstance(control_law, ca.Function):
        raise TypeError(f"control_law must be a casadi.Function, got {type(control_law)!r}")
    if control_law.n_in() not in (3, 4) or control_law.n_out() < 1:
        raise ValueError(
            "control_law must take (e, de, gains) or (e, de, gains, context) and return tau "
            f"first, got inputs {control_law.name_in()} and outputs {control_law.name_out()}"
        )
    if control_law.n_in() == 4 and control_law.sparsity_in(3).shape != (10, 1):
        raise ValueError(
            "control_law input 3 (context) must have shape (10, 1), "
            f"got {control_law.sparsity_in(3).shape}"
        )
    for i, name in enumerate(("e", "de")):
        if control_law.sparsity_in(i).shape != (3, 1):
            raise ValueError(
                f"control_law input {i} ({name}) must have shape (3, 1), "
                f"got {control_law.sparsity_in(i).shape}"
            )
    if control_law.sparsity_out(0).shape != (3, 1):
        raise ValueError(
            f"control_law output 0 (tau) must have shape (3, 1), "
            f"got {control_law.sparsity_out(0).shape}"
        )


@dataclass(frozen=True)
class SimulationResult:
    """Time series of one closed-loop rollout, one row per control period from t = 0.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times, s.
    p, p_desired : numpy.ndarray, shape (N, 2)
        Measured and desired end-effector positions, m.
    theta_a, theta_a_desired : numpy.ndarray, shape (N, 3)
        Measured and desired active joint angles, rad (the same branch and unwrapped
        convention, so their difference is the tracking error).
    tau : numpy.ndarray, shape (N, 3)
        Controller torques held over each period, N m (without the disturbance).
    disturbance : numpy.ndarray, shape (N, 3)
        External torque on the active joints over each period, N m.
    feasible : bool
        False when the rollout left the workspace, met a singularity or diverged.
    reason : str or None
        Why it is infeasible, with the time it happened.
    metrics : dict
        ``name -> (value, unit)`` of :func:`model.metrics.tracking_metrics`; empty when
        infeasible.
    """

    t: np.ndarray
    p: np.ndarray
    p_desired: np.ndarray
    theta_a: np.ndarray
    theta_a_desired: np.ndarray
    tau: np.ndarray
    disturbance: np.ndarray
    feasible: bool
    reason: str | None = None
    metrics: dict[str, tuple[float, str]] = field(default_factory=dict, compare=False)

    def arrays(self) -> dict[str, np.ndarray]:
        """The time series as a dict of arrays (the ``.npz`` layout of ``it2rrr simulate``)."""
        names = ("t", "p", "p_desired", "theta_a", "theta_a_desired", "tau", "disturbance")
        return {name: getattr(self, name) for name in names}


Disturbance = Callable[[np.ndarray], np.ndarray]


class RolloutEvaluationError(RuntimeError):
    """The compiled rollout returned a non-zero status (CasADi's evaluation failed)."""


def default_workers() -> int:
    """Cores this process may run on (its CPU affinity), the default worker count."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# Creating CasADi objects (SX/MX/DM, Functions, FunctionBuffers) is not thread-safe:
# every creation this module does from a possibly concurrent caller happens under this lock.
# Evaluating a compiled Function through a FunctionBuffer is thread-safe (each buffer has its
# own work memory) and releases the GIL, so rollouts run in parallel in plain threads.
_CASADI_LOCK = threading.Lock()
_EXECUTOR_LOCK = threading.Lock()
_executor: ThreadPoolExecutor | None = None
_executor_size = 0


def _shared_executor(size: int) -> ThreadPoolExecutor:
    """A process-wide pool of at least ``size`` idle threads, created on first use.

    Its threads only wait for rollouts and are joined by ``concurrent.futures`` at
    interpreter exit; a forked child starts without one (see ``_forget_executor``).
    """
    global _executor, _executor_size
    with _EXECUTOR_LOCK:
        if _executor is None or _executor_size < size:
            old = _executor
            _executor = ThreadPoolExecutor(max_workers=size, thread_name_prefix="it2rrr-rollout")
            _executor_size = size
            if old is not None:
                old.shutdown(wait=False)  # lets the rollouts it already runs finish
        return _executor


def _forget_executor() -> None:
    global _executor, _executor_size, _EXECUTOR_LOCK
    _executor, _executor_size, _EXECUTOR_LOCK = None, 0, threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_executor)


class _Slot:
    """One FunctionBuffer of the rollout, bound once to arrays it owns.

    The buffer keeps raw pointers, so it only ever points at this slot's arrays (the
    constant inputs, its ``gains`` and its outputs, one rollout in CasADi's layout: (N, k)
    row-major is (k, N) column-major): no pointer outlives the array it points into.
    """

    def __init__(self, function: ca.Function, constants: tuple[np.ndarray, ...], n_gains: int):
        n_steps = constants[1].shape[0]
        self.constants = constants
        self.gains = np.zeros(n_gains)
        self.p, self.theta, self.tau = (np.empty((n_steps, k)) for k in (2, 3, 3))
        self.alive = np.empty(n_steps)
        with _CASADI_LOCK:
            self.buffer, self.evaluate = function.buffer()
        for i, array in enumerate((*constants, self.gains)):
            self.buffer.set_arg(i, memoryview(array))
        for i, array in enumerate((self.p, self.theta, self.tau, self.alive)):
            self.buffer.set_res(i, memoryview(array))


class ClosedLoopSimulator:
    """A compiled closed-loop rollout of one trajectory under one control law.

    Parameters
    ----------
    robot : model.Robot3RRR
        The plant.
    control_law : casadi.Function
        ``(e, de, gains) -> tau``, see the module docstring.
    trajectory : model.trajectory.WaypointTrajectory
        Desired end-effector path; the robot starts at rest at ``trajectory.start``.
    disturbance : callable, optional
        ``d(t)`` with t of shape (N,), s, returning (N, 3) N m on the active joints;
        sampled at the middle of each control period and held over it.
    settings : LoopSettings, optional
        Sampling period, substeps, failure thresholds.
    compiled : bool
        Generate and compile C (default); False runs CasADi's virtual machine.
    build_dir : path-like, optional
        Compile cache folder (see :func:`model.codegen.compile_function`).
    duration : float, optional
        Simulated time, s (default ``trajectory.duration``); past the trajectory's end
        the desired position rests on its last waypoint.
    gains_check : callable, optional
        ``gains_check(row)`` raises ``ValueError`` for a gain vector the control law does not
        admit (e.g. negative gains); called on every row before any rollout.

    Examples
    --------
    >>> import casadi as ca
    >>> from model import Robot3RRR
    >>> from model.trajectory import WaypointTrajectory
    >>> from model.simulation import ClosedLoopSimulator
    >>> e, de, k = ca.SX.sym("e", 3), ca.SX.sym("de", 3), ca.SX.sym("gains", 2)
    >>> pd = ca.Function("pd", [e, de, k], [k[0] * e + k[1] * de], ["e", "de", "gains"], ["tau"])
    >>> path = WaypointTrajectory(start=(0.135, 0.30), waypoints=((0.10, 0.27),))
    >>> sim = ClosedLoopSimulator(Robot3RRR(), pd, path)
    >>> result = sim.simulate([400.0, 10.0])
    >>> bool(result.feasible), result.metrics["rmse_cartesian"][1]
    (True, 'm')
    """

    def __init__(
        self,
        robot,
        control_law: ca.Function,
        trajectory: WaypointTrajectory,
        *,
        disturbance: Disturbance | None = None,
        settings: LoopSettings | None = None,
        compiled: bool = True,
        build_dir=None,
        duration: float | None = None,
        gains_check: Callable[[np.ndarray], object] | None = None,
    ) -> None:
        _check_law(control_law)
        self.gains_check = gains_check
        self.robot = robot
        self.control_law = control_law
        self.trajectory = trajectory
        self.settings = settings if settings is not None else LoopSettings()
        self.n_gains = control_law.size1_in(2)
        h = self.settings.control_period
        duration = trajectory.duration if duration is None else float(duration)
        if not np.isfinite(duration):
            raise ValueError(f"duration must be finite, got {duration!r}")
        self.n_steps = int(round(duration / h))
        if self.n_steps < 1:
            raise ValueError(f"duration {duration} s is shorter than one control period ({h} s)")
        self.t = np.arange(self.n_steps) * h
        p_d, v_d, a_d = trajectory.sample(self.t)
        self.p_desired = p_d
        self.desired = np.hstack([p_d, v_d, a_d])  # (N, 6): [p_d, v_d, a_d]
        self.theta_desired, self.dtheta_desired = _desired_joints(robot, self.t, p_d, v_d)
        if disturbance is None:
            self.disturbance = np.zeros((self.n_steps, 3))
        else:
            self.disturbance = np.asarray(disturbance(self.t + 0.5 * h), dtype=float)
            if self.disturbance.shape != (self.n_steps, 3):
                raise ValueError(
                    f"disturbance(t) must return shape ({self.n_steps}, 3), "
                    f"got {self.disturbance.shape}"
                )
        self.step = build_step(robot, control_law, self.settings)
        rollout = _rollout_function(self.step, self.n_steps, self.n_gains)
        self.function = compile_function(rollout, build_dir=build_dir) if compiled else rollout
        self._x0 = np.array([*trajectory.start, 0.0, 0.0])
        self.compiled = self.function is not rollout
        # The constant inputs in CasADi's layout ((k, N) column-major is (N, k) row-major),
        # bound once to each evaluation buffer: nothing is tiled or converted per call.
        self._constants = tuple(
            np.ascontiguousarray(a, dtype=float)
            for a in (
                self._x0,
                self.theta_desired,
                self.dtheta_desired,
                self.desired,
                self.disturbance,
            )
        )
        self._slots: list[_Slot] = []
        self._slots_lock = threading.Lock()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_slots"], state["_slots_lock"]  # buffers and locks do not pickle
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._slots, self._slots_lock = [], threading.Lock()

    def _check_gains(self, gains: np.ndarray) -> np.ndarray:
        gains = np.asarray(gains, dtype=float)
        if gains.ndim == 1:
            gains = gains[None, :]
        if gains.ndim != 2 or gains.shape[1] != self.n_gains:
            raise ValueError(
                f"gains must have shape ({self.n_gains},) or (n, {self.n_gains}), "
                f"got {np.shape(gains)}"
            )
        if not np.all(np.isfinite(gains)):
            raise ValueError("gains must be finite (got NaN or inf)")
        if self.gains_check is not None:
            for row in gains:
                self.gains_check(row)
        return np.ascontiguousarray(gains)

    def simulate(self, gains: np.ndarray) -> SimulationResult:
        """Run one rollout (in the calling thread).

        Parameters
        ----------
        gains : array_like, shape (n_gains,)
            The control law's gains (a single row of shape (1, n_gains) is accepted too).

        Raises
        ------
        ValueError
            For gains of another shape (including zero rows) or not finite.
        """
        gains = self._check_gains(gains)
        if gains.shape[0] != 1:
            raise ValueError(
                f"simulate runs one rollout: gains must have shape ({self.n_gains},) or "
                f"(1, {self.n_gains}), got {gains.shape}; use simulate_batch for several"
            )
        return self.simulate_batch(gains, n_threads=1)[0]

    def simulate_batch(
        self, gains: np.ndarray, n_threads: int | None = None
    ) -> list[SimulationResult]:
        """Run one rollout per gain vector, spread over worker threads.

        Every rollout is one evaluation of the same compiled Function on its own work
        memory, so the results are bit-identical to :meth:`simulate` of each row, whatever
        the worker count or the order in which the workers pick the rows.

        Parameters
        ----------
        gains : array_like, shape (n, n_gains)
            One gain vector per row. A batch of ``n = 0`` rows (shape ``(0, n_gains)``)
            returns an empty list without evaluating anything.
        n_threads : int, optional
            Worker threads (the calling thread is one of them); default
            :func:`default_workers`, at most n. CasADi's virtual machine (``compiled=False``
            or no C compiler) always runs in the calling thread alone.

        Raises
        ------
        RolloutEvaluationError
            When CasADi reports a failed evaluation (not an infeasible rollout: those are
            results with ``feasible=False``).
        """
        gains = self._check_gains(gains)
        n, n_steps = gains.shape[0], self.n_steps
        if n == 0:  # nothing to run (CasADi cannot map over zero members)
            return []
        workers = default_workers() if n_threads is None else int(n_threads)
        if workers < 1:
            raise ValueError(f"n_threads must be >= 1, got {n_threads!r}")
        workers = min(workers, n) if self.compiled else 1
        # Time-contiguous batch arrays, (n, k, N): each member's series is a (N, k) view
        # with contiguous columns, the layout the metrics sum along.
        p, theta, tau = (np.empty((n, k, n_steps)) for k in (2, 3, 3))
        alive = np.empty((n, n_steps))
        members = itertools.count()  # next() is atomic: workers pick rows as they free up
        failed = threading.Event()

        def work() -> None:
            slot = self._checkout_slot()
            try:
                while not failed.is_set() and (k := next(members)) < n:
                    slot.gains[:] = gains[k]
                    slot.evaluate()
                    status = slot.buffer.ret()
                    if status != 0:
                        failed.set()
                        raise RolloutEvaluationError(
                            f"{self.function.name()} failed (CasADi status {status}) on batch "
                            f"member {k}, gains {gains[k].tolist()}"
                        )
                    p[k], theta[k], tau[k] = slot.p.T, slot.theta.T, slot.tau.T
                    alive[k] = slot.alive
            finally:
                self._release_slot(slot)

        if workers == 1:
            work()
        else:
            futures = [_shared_executor(workers - 1).submit(work) for _ in range(workers - 1)]
            try:
                work()
            finally:
                errors = [f.exception() for f in futures]  # waits for every worker
            for error in errors:
                if error is not None:
                    raise error
        return self._results(p, theta, tau, alive, workers)

    def _checkout_slot(self) -> _Slot:
        with self._slots_lock:
            if self._slots:
                return self._slots.pop()
        return _Slot(self.function, self._constants, self.n_gains)

    def _release_slot(self, slot: _Slot) -> None:
        with self._slots_lock:
            self._slots.append(slot)

    def simulate_stepwise(self, gains: np.ndarray) -> SimulationResult:
        """Slow path for checking: a plain Python loop over the (uncompiled) step Function.

        Parameters
        ----------
        gains : array_like, shape (n_gains,)
            The control law's gains.
        """
        gains = self._check_gains(gains)[0]
        x = np.array([*self._x0, 1.0])
        rows = []
        for k in range(self.n_steps):
            x_next, p, theta, tau, alive = self.step(
                x,
                self.theta_desired[k],
                self.dtheta_desired[k],
                self.desired[k],
                self.disturbance[k],
                gains,
            )
            rows.append((_flat(p), _flat(theta), _flat(tau), float(alive)))
            x = _flat(x_next)
        p, theta, tau, alive = (np.array(c) for c in zip(*rows, strict=True))
        return self._results(*(a.T[None] for a in (p, theta, tau)), alive[None])[0]

    def _results(self, p, theta, tau, alive, workers: int = 1) -> list[SimulationResult]:
        """One result per member from time-last batch arrays (n, k, N) and ``alive`` (n, N)."""
        dead = alive < 0.5
        feasible = ~dead.any(axis=1) & np.isfinite(tau).all(axis=(1, 2))
        first_dead = np.where(dead.any(axis=1), np.argmax(dead, axis=1), 0)

        def metrics_of(members: slice) -> dict[str, tuple[np.ndarray, str]]:
            # Each member's metrics depend on its own rows only: any split is bit-identical.
            return batch_tracking_metrics(
                self.t,
                np.swapaxes(p[members], 1, 2),
                self.p_desired,
                np.swapaxes(theta[members], 1, 2),
                self.theta_desired,
                np.swapaxes(tau[members], 1, 2),
                self.settings.control_period,
            )

        # numpy releases the GIL in its loops: the metrics of the chunks run in parallel.
        bounds = np.linspace(0, p.shape[0], max(1, min(workers, p.shape[0])) + 1).astype(int)
        chunks = [slice(a, b) for a, b in itertools.pairwise(bounds)]
        if len(chunks) == 1:
            parts = [metrics_of(chunks[0])]
        else:
            futures = [_shared_executor(len(chunks) - 1).submit(metrics_of, c) for c in chunks[1:]]
            parts = [metrics_of(chunks[0]), *(f.result() for f in futures)]
        metrics = {
            name: (np.concatenate([part[name][0] for part in parts]), unit)
            for name, (_, unit) in parts[0].items()
        }
        results = []
        for k in range(p.shape[0]):
            reason = None
            if not feasible[k]:
                reason = (
                    f"stopped at t = {self.t[first_dead[k]]:.4f} s: the end-effector left the "
                    "workspace, came within the singularity margin, or diverged"
                )
            result = SimulationResult(
                t=self.t,
                p=p[k].T,
                p_desired=self.p_desired,
                theta_a=theta[k].T,
                theta_a_desired=self.theta_desired,
                tau=tau[k].T,
                disturbance=self.disturbance,
                feasible=bool(feasible[k]),
                reason=reason,
            )
            if feasible[k]:
                result.metrics.update(
                    {name: (float(v[k]), unit) for name, (v, unit) in metrics.items()}
                )
            results.append(result)
        return results


def _flat(value) -> np.ndarray:
    return np.asarray(value, dtype=float).ravel()


def _unreachable_reason(robot, point: np.ndarray) -> str:
    """Which chain of ``robot`` cannot reach ``point`` (m), or '' if all reach it."""
    params = getattr(robot, "params", None)
    if params is None:
        return ""
    reach = params.active_link_length + params.passive_link_length
    hole = abs(params.active_link_length - params.passive_link_length)
    for chain, distance in enumerate(np.linalg.norm(point - params.base_array, axis=1)):
        if distance > reach:
            return (
                f": chain {chain + 1} cannot reach it (|p - A{chain + 1}| = {distance:.6g} m "
                f"> L_a + L_b = {reach:.6g} m)"
            )
        if distance < hole:
            return (
                f": chain {chain + 1} cannot reach it (|p - A{chain + 1}| = {distance:.6g} m "
                f"< |L_a - L_b| = {hole:.6g} m)"
            )
    return ""


def _desired_joints(
    robot, t: np.ndarray, p_d: np.ndarray, v_d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Desired joint angles and rates; ValueError at the first desired point out of reach.

    The singularity margin is NaN where any chain cannot reach the point, and 0 on a
    singularity; the first sample (in time) with either is named, with its time ``t`` (s).
    """
    margin, _ = robot.singularity_margin.map(p_d.shape[0])(p_d.T)
    margin = _flat(margin)
    unreachable = ~(margin > 0.0)  # NaN (a chain out of reach) or exactly singular
    if np.any(unreachable):
        bad = int(np.argmax(unreachable))  # the first one in time
        point = tuple(float(c) for c in p_d[bad])
        raise ValueError(
            f"the robot cannot follow the desired trajectory: it leaves the workspace at "
            f"t = {t[bad]:.6g} s, p_d = {point} m (singularity margin {margin[bad]:.3g})"
            f"{_unreachable_reason(robot, p_d[bad])}"
        )
    theta, _ = robot.inverse_kinematics.map(p_d.shape[0])(p_d.T)
    j_a, _ = robot.jacobians.map(p_d.shape[0])(p_d.T)
    j_a = np.asarray(j_a).reshape(3, p_d.shape[0], 2)  # horzcat of (3, 2) blocks
    dtheta = np.einsum("ikj,kj->ki", j_a, v_d)
    return np.asarray(theta).T, dtheta


def _rollout_function(step: ca.Function, n_steps: int, n_gains: int) -> ca.Function:
    # The constant inputs are passed once and repeated inside the graph (see the notes).
    accumulate = step.mapaccum("closed_loop_steps", n_steps)
    x0 = ca.MX.sym("x0", 4)
    theta_d = ca.MX.sym("theta_d", 3, n_steps)
    dtheta_d = ca.MX.sym("dtheta_d", 3, n_steps)
    desired = ca.MX.sym("desired", 6, n_steps)
    d = ca.MX.sym("d", 3, n_steps)
    gains = ca.MX.sym("gains", n_gains)
    _, p, theta, tau, alive = accumulate(
        ca.vertcat(x0, 1), theta_d, dtheta_d, desired, d, ca.repmat(gains, 1, n_steps)
    )
    return ca.Function(
        f"closed_loop_rollout_{n_steps}",
        [x0, theta_d, dtheta_d, desired, d, gains],
        [p, theta, tau, alive],
        ["x0", "theta_d", "dtheta_d", "desired", "d", "gains"],
        ["p", "theta_a", "tau", "alive"],
    )
