"""SimulationResult and its assembly, with the tracking metrics, from a batch's time series."""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from model._workers import _shared_executor
from model.metrics import batch_tracking_metrics

if TYPE_CHECKING:
    from model.simulation import ClosedLoopSimulator


@dataclass(frozen=True)
class SimulationResult:
    """Time series of one closed-loop rollout, one row per control period from t = 0.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times, s.
    p, p_desired : numpy.ndarray, shape (N, 2)
        True and desired end-effector positions, m.
    theta_a, theta_a_desired : numpy.ndarray, shape (N, 3)
        True and desired active joint angles, rad (the same branch and unwrapped
        convention, so their difference is the tracking error; what the sensors measure
        enters only the controller).
    tau : numpy.ndarray, shape (N, 3)
        Torques the drives apply over each period, N m (without the disturbance): the
        control law's command, limited and delayed as the loop's drive settings say.
    disturbance : numpy.ndarray, shape (N, 3)
        External torque on the active joints over each period, N m.
    saturated : numpy.ndarray, shape (N,)
        True over the periods whose command exceeded the drive's torque limit on some joint.
    feasible : bool
        False when the rollout left the workspace, met a singularity or diverged.
    reason : str or None
        Why it is infeasible, with the time it happened.
    metrics : dict
        ``name -> (value, unit)`` of :func:`model.metrics.tracking_metrics`; empty when
        infeasible or stopped.
    failed_at : int or None
        The first period whose state is no longer valid (the step before it failed); the
        series from there on are not the robot's. None when feasible.
    stopped_at : int or None
        The period that broke a hard bound when the rollout was told to stop there
        (``ClosedLoopSimulator.simulate_batch(..., bounds=...)``): the series after it are
        frozen, and the result has no metrics. None for a rollout run to its end.
    """

    t: np.ndarray
    p: np.ndarray
    p_desired: np.ndarray
    theta_a: np.ndarray
    theta_a_desired: np.ndarray
    tau: np.ndarray
    disturbance: np.ndarray
    saturated: np.ndarray
    feasible: bool
    reason: str | None = None
    metrics: dict[str, tuple[float, str]] = field(default_factory=dict, compare=False)
    failed_at: int | None = None
    stopped_at: int | None = None

    def arrays(self) -> dict[str, np.ndarray]:
        """The time series as a dict of arrays (the ``.npz`` layout of ``it2rrr simulate``)."""
        names = ("t", "p", "p_desired", "theta_a", "theta_a_desired", "tau", "disturbance")
        return {name: getattr(self, name) for name in names}


def _batch_results(
    sim: ClosedLoopSimulator, p, theta, tau, alive, saturated, workers: int = 1, broken=None
) -> list[SimulationResult]:
    """One result per member from time-last batch arrays (n, k, N), ``alive`` (n, N).

    ``broken`` (n, N), from a rollout told to stop at a hard bound: 1 from the period that
    broke one on (None: every rollout ran to its end).
    """
    dead = alive < 0.5
    feasible = ~dead.any(axis=1) & np.isfinite(tau).all(axis=(1, 2))
    first_dead = np.where(dead.any(axis=1), np.argmax(dead, axis=1), 0)
    stopped = np.zeros(p.shape[0], dtype=bool)
    if broken is not None:
        stopped = (broken > 0.5).any(axis=1)
        first_broken = np.argmax(broken > 0.5, axis=1)
    # Metrics only of the members that get them: a stopped or an infeasible rollout has none.
    wanted = np.flatnonzero(feasible & ~stopped)
    slot = np.full(p.shape[0], -1)
    slot[wanted] = np.arange(wanted.size)

    def metrics_of(members: slice | np.ndarray) -> dict[str, tuple[np.ndarray, str]]:
        # Each member's metrics depend on its own rows only: any split is bit-identical.
        return batch_tracking_metrics(
            sim.t,
            np.swapaxes(p[members], 1, 2),
            sim.p_desired,
            np.swapaxes(theta[members], 1, 2),
            sim.theta_desired,
            np.swapaxes(tau[members], 1, 2),
            sim.settings.control_period,
            saturated[members] > 0.5,
        )

    # numpy releases the GIL in its loops: the metrics of the chunks run in parallel. When
    # every member is wanted the chunks are slices, views of the batch, not copies.
    bounds = np.linspace(0, wanted.size, max(1, min(workers, wanted.size)) + 1).astype(int)
    every = wanted.size == p.shape[0]
    chunks = [slice(a, b) if every else wanted[a:b] for a, b in itertools.pairwise(bounds)]
    metrics: dict[str, tuple[np.ndarray, str]] = {}
    if wanted.size:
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
                f"stopped at t = {sim.t[first_dead[k]]:.4f} s: the end-effector left the "
                "workspace, came within the singularity margin, or diverged"
            )
        result = SimulationResult(
            t=sim.t,
            p=p[k].T,
            p_desired=sim.p_desired,
            theta_a=theta[k].T,
            theta_a_desired=sim.theta_desired,
            tau=tau[k].T,
            disturbance=sim.disturbance,
            saturated=saturated[k] > 0.5,
            feasible=bool(feasible[k]),
            reason=reason,
        )
        if stopped[k]:
            result = dataclasses.replace(result, stopped_at=int(first_broken[k]))
        elif feasible[k]:
            result.metrics.update(
                {name: (float(v[slot[k]]), unit) for name, (v, unit) in metrics.items()}
            )
        if dead[k].any():
            result = dataclasses.replace(result, failed_at=int(first_dead[k]))
        results.append(result)
    return results
