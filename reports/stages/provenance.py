"""Build-folder I/O shared by the report stages, and provenance.

The report stages (``figures``, ``tables``, ``render``) read what the ``tune`` and
``simulate`` stages wrote into the build folder and write their own outputs there.
This module is the one place that knows the file names, reads them, writes
atomically (through :func:`reports.stages.atomic_write_bytes`), and
collects provenance (git commit, package versions, machine).
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import sys
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from reports.stages import atomic_write_bytes

CONTROLLERS: tuple[str, ...] = ("t1", "it2")
CASES: tuple[str, ...] = ("I", "II")
LABELS: dict[str, str] = {"t1": "T1", "it2": "IT2"}
REPO_ROOT: Path = Path(__file__).resolve().parents[2]
PAPER_DATA: Path = Path(__file__).resolve().parents[1] / "paper_data.json"
GAIN_NAMES: tuple[str, ...] = (
    "K_p1", "K_p2", "K_p3", "K_d1", "K_d2", "K_d3", "K_o1", "K_o2", "K_o3",
)


# --------------------------------------------------------------------------- atomic writes
def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (temporary name, then rename)."""
    atomic_write_bytes(path, text.encode("utf-8"))
    return Path(path)


def write_json_atomic(path: str | os.PathLike[str], data: Any) -> Path:
    """Write ``data`` as strict JSON (non-finite floats become ``null``) atomically."""
    text = json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n"
    return write_text_atomic(path, text)


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and paths to JSON types; NaN and inf to None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


# --------------------------------------------------------------------------- reading inputs
@dataclass
class SimRun:
    """One closed-loop simulation written by ``it2rrr simulate``.

    Attributes
    ----------
    controller, case
        ``"t1"``/``"it2"`` and ``"I"``/``"II"``.
    arrays
        The time series of the ``.npz`` file (SI units: s, m, rad, N m).
    info
        The ``.json`` file beside it (gains, feasibility, metrics with units, wall time).
    """

    controller: str
    case: str
    arrays: dict[str, np.ndarray]
    info: dict[str, Any]

    def metric(self, name: str) -> float:
        """Return metric ``name`` in its stored unit (NaN when absent)."""
        entry = self.info.get("metrics", {}).get(name)
        if entry is None or entry.get("value") is None:
            return math.nan
        return float(entry["value"])


@dataclass
class BuildInputs:
    """Everything the tune and simulate stages wrote into a build folder."""

    build: Path
    tune: dict[str, dict[str, Any]] = field(default_factory=dict)
    history: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    sims: dict[tuple[str, str], SimRun] = field(default_factory=dict)
    #: The same simulations with the paper's own gains (Tables 3-4), when they were run.
    paper_sims: dict[tuple[str, str], SimRun] = field(default_factory=dict)

    def sim(self, controller: str, case: str) -> SimRun:
        """Return the simulation of ``controller`` on ``case``."""
        return self.sims[(controller, case)]

    def with_paper_gains(self) -> BuildInputs | None:
        """Return these inputs with the paper-gain simulations in place of ours (or None)."""
        if len(self.paper_sims) != len(CONTROLLERS) * len(CASES):
            return None
        return BuildInputs(build=self.build, tune=self.tune, history=self.history,
                           sims=dict(self.paper_sims))


def tune_path(build: Path, controller: str) -> Path:
    """Path of the tuning result of ``controller``."""
    return Path(build) / f"tune_{controller}.json"


def history_path(build: Path, controller: str) -> Path:
    """Path of the tuning history (every evaluated position) of ``controller``."""
    return Path(build) / f"tune_{controller}_history.npz"


def sim_path(build: Path, controller: str, case: str, suffix: str = ".npz") -> Path:
    """Path of the simulation of ``controller`` on ``case`` (``.npz`` or ``.json``)."""
    return Path(build) / f"sim_{controller}_case{case}{suffix}"


def read_json(path: Path) -> dict[str, Any]:
    """Read a JSON file, with a clear error naming the stage that should have written it."""
    if not path.exists():
        raise FileNotFoundError(
            f"{path} is missing: run the stage that writes it first (see reports/report.mk)"
        )
    return json.loads(path.read_text(encoding="utf-8"))


def read_npz(path: Path) -> dict[str, np.ndarray]:
    """Read every array of an ``.npz`` file into a dict."""
    if not path.exists():
        raise FileNotFoundError(
            f"{path} is missing: run the stage that writes it first (see reports/report.mk)"
        )
    with np.load(path, allow_pickle=False) as data:
        return {k: np.asarray(data[k]) for k in data.files}


def load_build(build: str | os.PathLike[str], *, require_history: bool = False) -> BuildInputs:
    """Load the tune and simulate outputs of a build folder.

    Parameters
    ----------
    build
        The build folder (``reports/build`` or ``reports/build/quick``).
    require_history
        Raise when a ``tune_*_history.npz`` is missing (otherwise it is optional).

    Returns
    -------
    BuildInputs
    """
    root = Path(build)
    inputs = BuildInputs(build=root)
    for c in CONTROLLERS:
        inputs.tune[c] = read_json(tune_path(root, c))
        hist = history_path(root, c)
        if hist.exists() or require_history:
            inputs.history[c] = read_npz(hist)
        for k in CASES:
            inputs.sims[(c, k)] = SimRun(
                controller=c,
                case=k,
                arrays=read_npz(sim_path(root, c, k)),
                info=read_json(sim_path(root, c, k, ".json")),
            )
            paper = paper_sim_path(root, c, k)
            if paper.exists():
                inputs.paper_sims[(c, k)] = SimRun(
                    controller=c, case=k, arrays=read_npz(paper.with_suffix(".npz")),
                    info=read_json(paper))
    return inputs


def load_paper_data(path: Path = PAPER_DATA) -> dict[str, Any]:
    """Return the paper's published numbers (``reports/paper_data.json``)."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def paper_gains(controller: str, paper: dict[str, Any] | None = None) -> list[float]:
    """Return the paper's tuned gains of ``controller`` (Table 3 or 4), :data:`GAIN_NAMES` order."""
    paper = paper if paper is not None else load_paper_data()
    table = paper["table3" if controller == "t1" else "table4"]
    rows = {r["key"]: r["value"] for r in table["rows"]}
    return [float(rows[name]) for name in GAIN_NAMES]


def paper_gains_csv(controller: str) -> str:
    """Return :func:`paper_gains` as ``it2rrr simulate --gains`` expects it (comma-separated)."""
    return ",".join(repr(g) for g in paper_gains(controller))


def paper_sim_path(build: Path, controller: str, case: str, suffix: str = ".json") -> Path:
    """Path of the simulation of ``controller`` on ``case`` with the paper's own gains."""
    return Path(build) / f"papergains_{controller}_case{case}{suffix}"


# --------------------------------------------------------------------------- provenance
def git_commit(repo: Path = REPO_ROOT) -> str:
    """Return ``git rev-parse HEAD`` of ``repo`` (``"unknown"`` outside a git checkout)."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True,
            timeout=10, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() or "unknown"


def git_dirty(repo: Path = REPO_ROOT) -> bool | None:
    """Return whether tracked files differ from HEAD (None when not a git checkout)."""
    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo,
            capture_output=True, text=True, timeout=10, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return bool(out.stdout.strip())


def package_versions(names: tuple[str, ...] = ("casadi", "numpy", "matplotlib", "nbconvert",
                                               "jinja2", "it2rrr")) -> dict[str, str]:
    """Return the installed version of each package (``"not installed"`` if absent)."""
    versions = {"python": platform.python_version()}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def machine() -> dict[str, Any]:
    """Describe the machine: platform, processor, CPU count, Python implementation."""
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or "unknown",
        "cpu_count": os.cpu_count(),
        "python_implementation": platform.python_implementation(),
        "python_executable": sys.executable,
    }


def provenance() -> dict[str, Any]:
    """Collect git commit, package versions and machine description."""
    return {
        "git_commit": git_commit(),
        "git_dirty": git_dirty(),
        "versions": package_versions(),
        "machine": machine(),
    }
