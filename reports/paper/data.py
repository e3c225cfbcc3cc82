"""The paper's published numbers (``reports/paper/paper_data.json``) and its tuned gains."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from reports.control.laws import GAIN_NAMES
from reports.control.registry import controller as spec_of

__all__ = ["PAPER_DATA", "load_paper_data", "paper_gains", "paper_gains_csv"]

PAPER_DATA: Path = Path(__file__).resolve().parent / "paper_data.json"


def load_paper_data(path: Path = PAPER_DATA) -> dict[str, Any]:
    """Return the paper's published numbers (``reports/paper/paper_data.json``).

    Parameters
    ----------
    path : Path
        Default: ``reports/paper/paper_data.json``.
    """
    return json.loads(Path(path).read_text(encoding="utf-8"))


def paper_gains(controller: str, paper: dict[str, Any] | None = None) -> list[float]:
    """Return the paper's tuned gains of ``controller`` (its Table 3 or 4), in gain order.

    Parameters
    ----------
    controller : str
        Registered controller name.
    paper : dict, optional
        The paper's numbers (default: :func:`load_paper_data`).

    Raises
    ------
    ValueError
        For a controller the paper did not tune.
    """
    table = spec_of(controller).paper_table
    if table is None:
        raise ValueError(f"the paper published no gains of controller {controller!r}")
    paper = paper if paper is not None else load_paper_data()
    rows = {r["key"]: r["value"] for r in paper[table]["rows"]}
    return [float(rows[name]) for name in GAIN_NAMES]


def paper_gains_csv(controller: str) -> str:
    """Return :func:`paper_gains` as ``it2rrr simulate --gains`` expects it (comma-separated).

    Parameters
    ----------
    controller : str
        A controller the paper tuned.
    """
    return ",".join(repr(g) for g in paper_gains(controller))
