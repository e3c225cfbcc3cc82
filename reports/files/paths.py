"""The build folder's file names, and paths relative to the checkout.

The one place that knows what each stage's output is called; every stage and reader builds
its paths here.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "REPO_ROOT", "repo_relative", "tune_path", "condition_tune_path", "history_path", "sim_path",
    "paper_sim_path",
]  # fmt: skip

#: The checkout (the folder holding ``reports/``).
REPO_ROOT: Path = Path(__file__).resolve().parents[2]


def repo_relative(path: str | os.PathLike[str]) -> str:
    """Return ``path`` relative to the checkout when it lies inside it.

    Parameters
    ----------
    path : path-like
        Any path.
    """
    try:
        return str(Path(path).resolve().relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def tune_path(build: Path, controller: str) -> Path:
    """Path of the tuning record of ``controller``.

    Parameters
    ----------
    build : Path
        The build folder.
    controller : str
        Registered controller name.
    """
    return Path(build) / f"tune_{controller}.json"


def condition_tune_path(build: Path, controller: str, condition: str) -> Path:
    """Path of the tuning record of ``controller`` tuned on plant ``condition``.

    Parameters
    ----------
    build : Path
        The build folder.
    controller : str
        Registered controller name.
    condition : str
        A condition of the scenario file (``[condition.NAME]``).
    """
    return Path(build) / "conditions" / f"tune_{controller}_{condition}.json"


def history_path(tune_json: Path) -> Path:
    """Path of the tuning history (every evaluated position) beside ``tune_json``.

    Parameters
    ----------
    tune_json : Path
        A ``tune_*.json``.
    """
    return tune_json.with_name(f"{tune_json.stem}_history.npz")


def sim_path(build: Path, controller: str, case: str, suffix: str = ".npz") -> Path:
    """Path of the simulation of ``controller`` on ``case`` (``.npz`` or ``.json``).

    Parameters
    ----------
    build : Path
        The build folder.
    controller : str
        Registered controller name.
    case : str
        ``"I"`` or ``"II"``.
    suffix : str
        ``".npz"`` or ``".json"``.
    """
    return Path(build) / f"sim_{controller}_case{case}{suffix}"


def paper_sim_path(build: Path, controller: str, case: str, suffix: str = ".json") -> Path:
    """Path of the simulation of ``controller`` on ``case`` with the paper's own gains.

    Parameters
    ----------
    build : Path
        The build folder.
    controller : str
        Registered controller name.
    case : str
        ``"I"`` or ``"II"``.
    suffix : str
        ``".json"`` or ``".npz"``.
    """
    return Path(build) / f"papergains_{controller}_case{case}{suffix}"
