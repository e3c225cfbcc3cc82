"""The build folder's file names and contents: what each stage reads.

The report stages read what ``it2rrr tune`` and ``it2rrr simulate`` wrote (typed records,
:mod:`reports.records.typed`, and time series) and the paper's published numbers. This module is
the one place that knows the file names.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reports.control.registry import paper_controllers, report_controllers
from reports.files.io import read_npz
from reports.files.paths import history_path, paper_sim_path, sim_path, tune_path
from reports.records.typed import Made, SimRecord, TuneRecord

__all__ = ["CASES", "SimRun", "BuildInputs", "load_build", "read_sim"]

CASES: tuple[str, ...] = ("I", "II")


@dataclass
class SimRun:
    """One closed-loop simulation: its record and its time series.

    Parameters
    ----------
    record : SimRecord
        The ``.json`` record.
    arrays : dict of str to numpy.ndarray
        The time series of the ``.npz`` file (SI units: s, m, rad, N m).
    """

    record: SimRecord
    arrays: dict[str, np.ndarray]

    def metric(self, name: str) -> float:
        """Return metric ``name`` in its stored unit (NaN when absent).

        Parameters
        ----------
        name : str
            A metric of :func:`model.metrics.tracking_metrics`.
        """
        return self.record.metric(name)


@dataclass
class BuildInputs:
    """Everything the tune and simulate stages wrote into a build folder.

    Parameters
    ----------
    build : Path
        The folder.
    controllers : tuple of str
        The controllers loaded, in report order.
    tune : dict of str to TuneRecord
        Each controller's tuning.
    history : dict
        Each controller's evaluated positions and costs (when written).
    sims : dict
        ``{(controller, case): SimRun}`` with the tuned gains.
    paper_sims : dict
        The same with the paper's own gains, for the controllers the paper tuned.
    """

    build: Path
    controllers: tuple[str, ...] = ()
    tune: dict[str, TuneRecord] = field(default_factory=dict)
    history: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    sims: dict[tuple[str, str], SimRun] = field(default_factory=dict)
    paper_sims: dict[tuple[str, str], SimRun] = field(default_factory=dict)

    def sim(self, controller: str, case: str) -> SimRun:
        """Return the simulation of ``controller`` on ``case``.

        Parameters
        ----------
        controller : str
            Registered controller name.
        case : str
            ``"I"`` or ``"II"``.
        """
        return self.sims[(controller, case)]

    def made(self) -> Made:
        """Return what the simulations were made with (the first one's configuration)."""
        return next(iter(self.sims.values())).record.made

    def with_paper_gains(self) -> BuildInputs | None:
        """Return the paper-tuned controllers with their paper-gain simulations (or None)."""
        paper = paper_controllers(self.controllers)
        if not paper or any((c, k) not in self.paper_sims for c in paper for k in CASES):
            return None
        return BuildInputs(build=self.build, controllers=paper, tune=self.tune,
                           history=self.history, sims=dict(self.paper_sims))  # fmt: skip


def read_sim(json_path: Path) -> SimRun:
    """Read one simulation: the record and the ``.npz`` beside it.

    Parameters
    ----------
    json_path : Path
        The ``sim_*.json`` (or ``papergains_*.json``) record.
    """
    return SimRun(SimRecord.read(json_path), read_npz(json_path.with_suffix(".npz")))


def load_build(
    build: str | os.PathLike[str], controllers: tuple[str, ...] | None = None
) -> BuildInputs:
    """Load the tune and simulate outputs of a build folder.

    Parameters
    ----------
    build : path-like
        The build folder (``reports/build`` or ``reports/build/quick``).
    controllers : tuple of str, optional
        Which controllers (default: every registered one, :mod:`reports.control.registry`).

    Returns
    -------
    BuildInputs
    """
    root = Path(build)
    names = tuple(controllers) if controllers is not None else report_controllers()
    inputs = BuildInputs(build=root, controllers=names)
    for c in names:
        inputs.tune[c] = TuneRecord.read(tune_path(root, c), c)
        hist = history_path(tune_path(root, c))
        if hist.exists():
            inputs.history[c] = read_npz(hist)
        for k in CASES:
            inputs.sims[(c, k)] = read_sim(sim_path(root, c, k, ".json"))
            paper = paper_sim_path(root, c, k)
            if paper.exists():
                inputs.paper_sims[(c, k)] = read_sim(paper)
    return inputs
