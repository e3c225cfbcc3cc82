"""Closed-loop simulation of the robot under any sampled joint-space control law.

The whole rollout (desired joint trajectory, inverse kinematics, control law with a
zero-order hold, RK4 integration of the reduced dynamics, disturbance, failure detection)
is one CasADi Function: a single control period is built on SX, repeated with
``mapaccum`` over the steps, generated to C and compiled (:mod:`model.codegen`).

The control law is any ``casadi.Function`` with inputs ``(e, de, gains)`` and output
``tau``: ``e = theta_desired - theta_measured`` (3,), rad, wrapped to (-pi, pi];
``de`` its rate (3,), rad/s; ``gains`` (n_gains,); ``tau`` (3,), N m on the active joints.
A law may take a fourth input, ``context`` (12,): ``[theta_m; rate; p_d; v_d; a_d]``, the
measured active angles (rad) and their rate estimate (rad/s), the same the other laws' ``e``
and ``de`` are made of, and the desired end-effector position (m), velocity (m/s) and
acceleration (m/s^2), for model-based laws such as :func:`computed_torque_law` (which
estimate the end-effector state from the measured joints with their own model). This module
knows nothing of fuzzy logic: a PD, a computed-torque or a fuzzy law plugs in the same way.

A rollout that leaves the workspace, comes within ``min_singularity_margin`` of a
singularity or diverges is frozen at its last valid state from then on and flagged
infeasible: failure is an outcome, not an exception, so one bad member never spoils a batch.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable

import casadi as ca
import numpy as np

from model._workers import _shared_executor, _Slot, default_workers
from model.closed_loop import (
    CONTEXT_SIZE,
    LoopSettings,
    _check_law,
    build_step,
    computed_torque_law,
)
from model.closed_loop_inputs import _flat, desired_joints, initial_state
from model.codegen import compile_function
from model.rollout import HardBounds, rollout_function
from model.rollout_memory import check_rollout_memory
from model.simulation_result import SimulationResult, _batch_results
from model.trajectory import WaypointTrajectory

__all__ = [
    "CONTEXT_SIZE",
    "LoopSettings",
    "SimulationResult",
    "ClosedLoopSimulator",
    "build_step",
    "computed_torque_law",
    "default_workers",
    "RolloutEvaluationError",
    "check_rollout_memory",
]


Disturbance = Callable[[np.ndarray], np.ndarray]


class RolloutEvaluationError(RuntimeError):
    """The compiled rollout returned a non-zero status (CasADi's evaluation failed)."""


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
    model_robot : model.Robot3RRR, optional
        The model the controller was designed on, which turns the desired end-effector path
        into desired joint angles (default: the plant itself). With a plant that differs
        from it (:mod:`model.conditions`), the tracking error measures the mismatch too.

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
        model_robot=None,
    ) -> None:
        _check_law(control_law, robot)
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
        self.n_steps = check_rollout_memory(duration, h)  # before any buffer is allocated
        if self.n_steps < 1:
            raise ValueError(f"duration {duration} s is shorter than one control period ({h} s)")
        self.t = np.arange(self.n_steps) * h
        p_d, v_d, a_d = trajectory.sample(self.t)
        self.p_desired = p_d
        self.desired = np.hstack([p_d, v_d, a_d])  # (N, 6): [p_d, v_d, a_d]
        self.model_robot = robot if model_robot is None else model_robot
        self.theta_desired, self.dtheta_desired = desired_joints(
            self.model_robot, self.t, p_d, v_d, build_dir=build_dir
        )
        n_act = self.theta_desired.shape[1]  # the actuated joints
        if disturbance is None:
            self.disturbance = np.zeros((self.n_steps, n_act))
        else:
            self.disturbance = np.asarray(disturbance(self.t + 0.5 * h), dtype=float)
            if self.disturbance.shape != (self.n_steps, n_act):
                raise ValueError(
                    f"disturbance(t) must return shape ({self.n_steps}, {n_act}), "
                    f"got {self.disturbance.shape}"
                )
        sensors = self.settings.sensors
        # The noise is an input of the rollout, drawn once here from its own seed.
        self.noise = np.zeros((self.n_steps, n_act))
        if sensors.noise_std > 0:
            rng = np.random.default_rng(sensors.noise_seed)
            self.noise = sensors.noise_std * rng.standard_normal((self.n_steps, n_act))
        self.step = build_step(robot, control_law, self.settings)
        rollout = rollout_function(self.step, self.n_steps, self.n_gains)
        self._build_dir = build_dir
        self.function = compile_function(rollout, build_dir=build_dir) if compiled else rollout
        self._stopping: ca.Function | None = None  # built on the first call with bounds
        self._x0 = initial_state(
            robot, self.settings, np.asarray(trajectory.start), self.noise[0], build_dir=build_dir
        )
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
                self.noise,
            )
        )
        self._slots: dict[str, list[_Slot]] = {}
        self._slots_lock = threading.Lock()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_slots"], state["_slots_lock"]  # buffers and locks do not pickle
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._slots, self._slots_lock = {}, threading.Lock()

    def _stopping_function(self) -> ca.Function:
        """The rollout that stops at the first period breaking a hard bound (built once)."""
        with self._slots_lock:
            if self._stopping is None:
                rollout = rollout_function(self.step, self.n_steps, self.n_gains, stop=True)
                self._stopping = (compile_function(rollout, build_dir=self._build_dir)
                                  if self.compiled else rollout)  # fmt: skip
            return self._stopping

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
        self, gains: np.ndarray, n_threads: int | None = None, bounds: HardBounds | None = None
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
        bounds : model.rollout.HardBounds, optional
            Stop each rollout after the first period that breaks one of these bounds
            (:func:`model.rollout.first_breach`): its result has ``stopped_at`` set and no
            metrics, and its series past that period are frozen. Every period up to it is
            bit-identical to the full rollout's. Default: run every period.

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
        if bounds is not None and not isinstance(bounds, HardBounds):
            raise TypeError(f"bounds must be a model.rollout.HardBounds, got {bounds!r}")
        stopping = bounds is not None and bounds.active
        function = self._stopping_function() if stopping else self.function
        workers = default_workers() if n_threads is None else int(n_threads)
        if workers < 1:
            raise ValueError(f"n_threads must be >= 1, got {n_threads!r}")
        workers = min(workers, n) if self.compiled else 1
        # Time-contiguous batch arrays, (n, k, N): each member's series is a (N, k) view
        # with contiguous columns, the layout the metrics sum along.
        p, theta, tau = (np.empty((n, function.size1_out(i), n_steps)) for i in (0, 1, 2))
        alive, saturated, broken = (np.empty((n, n_steps)) for _ in range(3))
        members = itertools.count()  # next() is atomic: workers pick rows as they free up
        failed = threading.Event()

        def work() -> None:
            slot = self._checkout_slot(function)
            if stopping:
                slot.bounds[:] = bounds.loop_values()
            try:
                while not failed.is_set() and (k := next(members)) < n:
                    slot.gains[:] = gains[k]
                    slot.evaluate()
                    status = slot.buffer.ret()
                    if status != 0:
                        failed.set()
                        raise RolloutEvaluationError(
                            f"{function.name()} failed (CasADi status {status}) on batch "
                            f"member {k}, gains {gains[k].tolist()}"
                        )
                    out = slot.outputs
                    p[k], theta[k], tau[k] = out[0].T, out[1].T, out[2].T
                    alive[k], saturated[k] = out[3], out[4]
                    if stopping:
                        broken[k] = out[5]
            finally:
                self._release_slot(function, slot)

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
        return self._results(p, theta, tau, alive, saturated, workers,
                             broken if stopping else None)  # fmt: skip

    def _checkout_slot(self, function: ca.Function) -> _Slot:
        with self._slots_lock:
            free = self._slots.setdefault(function.name(), [])
            if free:
                return free.pop()
        return _Slot(function, self._constants, self.n_gains)

    def _release_slot(self, function: ca.Function, slot: _Slot) -> None:
        with self._slots_lock:
            self._slots[function.name()].append(slot)

    def simulate_stepwise(self, gains: np.ndarray) -> SimulationResult:
        """Slow path for checking: a plain Python loop over the (uncompiled) step Function.

        Parameters
        ----------
        gains : array_like, shape (n_gains,)
            The control law's gains.
        """
        gains = self._check_gains(gains)[0]
        n_pose = 2 * self.step.size1_out(1)  # the pose and its velocity
        x = np.concatenate([self._x0[0:n_pose], [1.0], self._x0[n_pose:]])
        rows = []
        for k in range(self.n_steps):
            x_next, p, theta, tau, alive, saturated, _ = self.step(
                x,
                self.theta_desired[k],
                self.dtheta_desired[k],
                self.desired[k],
                self.disturbance[k],
                self.noise[k],
                gains,
            )
            rows.append((_flat(p), _flat(theta), _flat(tau), float(alive), float(saturated)))
            x = _flat(x_next)
        p, theta, tau, alive, saturated = (np.array(c) for c in zip(*rows, strict=True))
        series = (a.T[None] for a in (p, theta, tau))
        return self._results(*series, alive[None], saturated[None])[0]

    def _results(
        self, p, theta, tau, alive, saturated, workers: int = 1, broken=None
    ) -> list[SimulationResult]:
        """One result per member from time-last batch arrays (n, k, N), ``alive`` (n, N)."""
        return _batch_results(self, p, theta, tau, alive, saturated, workers, broken)
