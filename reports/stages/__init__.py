"""Pipeline stages, one module per ``it2rrr`` subcommand.

Each module exposes ``add_parser(subparsers)`` (registers its subcommand and sets
``func=run``) and ``run(args) -> int``; each writes its outputs atomically.
"""

import json
import os
import tempfile
from pathlib import Path
from typing import Any

STAGES = ("simulate", "tune", "figures", "tables", "render", "export", "beyond")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and an atomic rename.

    Parameters
    ----------
    path : path-like
        Destination; its folder is created when missing.
    data : bytes
        The whole content.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; outputs are ordinary readable files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as indented JSON, atomically (see :func:`atomic_write_bytes`)."""
    atomic_write_bytes(path, (json.dumps(obj, indent=2, allow_nan=False) + "\n").encode())


def read_tuned(path: str | os.PathLike[str], controller: str, stage: str) -> dict[str, Any]:
    """Read a ``tune_*.json`` written by ``it2rrr tune`` for ``controller``.

    Parameters
    ----------
    path : path-like
        The file.
    controller : {"t1", "it2"}
        The controller its gains must belong to.
    stage : str
        The calling subcommand, named in the error message.

    Returns
    -------
    dict
        The file's content, with ``gains`` checked by
        :func:`reports.scenarios.validate_gains` (a list of 9 floats).

    Raises
    ------
    SystemExit
        With a message naming the file, when it is missing, not JSON, of another
        controller, or holds invalid gains.
    """
    from reports.scenarios import validate_gains

    try:
        tuned = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise SystemExit(f"it2rrr {stage}: cannot read gains from {path}: {error}") from None
    if tuned.get("controller") != controller:
        raise SystemExit(
            f"it2rrr {stage}: {path} holds gains of {tuned.get('controller')!r}, not {controller!r}"
        )
    try:
        tuned["gains"] = [float(g) for g in validate_gains(tuned.get("gains", []))]
    except ValueError as error:
        raise SystemExit(f"it2rrr {stage}: {path}: {error}") from None
    return tuned
