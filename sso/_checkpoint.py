"""Atomic save and load of the search state (pickle, temp file then ``os.replace``)."""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

#: Format version of the checkpoint files written by this module.
FORMAT_VERSION = 1


def save(path: str | os.PathLike[str], payload: dict[str, Any]) -> None:
    """Write ``payload`` to ``path`` atomically.

    The data goes to a temporary file in the same directory, is flushed and
    synced, then renamed over ``path`` with :func:`os.replace`, so that
    ``path`` always holds either the previous or the new complete state,
    even if the process is killed while writing.

    Parameters
    ----------
    path : str or os.PathLike
        Destination file.
    payload : dict
        Picklable state.
    """
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    data = pickle.dumps({"format": FORMAT_VERSION, **payload}, protocol=pickle.HIGHEST_PROTOCOL)
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, target)


def load(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """Read a state written by :func:`save`.

    Parameters
    ----------
    path : str or os.PathLike
        Checkpoint file.

    Returns
    -------
    dict or None
        The payload, or None if the file does not exist.

    Raises
    ------
    ValueError
        If the file exists but is not a checkpoint of this format.
    """
    target = Path(path)
    if not target.exists():
        return None
    try:
        with open(target, "rb") as fh:
            payload = pickle.load(fh)
    except Exception as exc:
        raise ValueError(f"{target} is not a readable SSO checkpoint: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT_VERSION:
        raise ValueError(f"{target} is not an SSO checkpoint of format {FORMAT_VERSION}")
    return payload
