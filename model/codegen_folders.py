"""Where the codegen cache lives, its per-user fallback, and whether a folder can hold it."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from model.codegen_files import _TMP_SUFFIX


def default_build_dir() -> Path:
    """Return the folder that holds generated code and compiled libraries.

    ``$IT2RRR_BUILD_DIR`` when set; otherwise ``build/codegen`` in the source checkout
    (the folder holding ``pyproject.toml``), else ``~/.cache/it2rrr/codegen``.

    Returns
    -------
    pathlib.Path
        The folder (not created by this call).
    """
    env = os.environ.get("IT2RRR_BUILD_DIR")
    if env:
        return Path(env).expanduser().resolve() / "codegen"
    root = Path(__file__).resolve().parents[1]
    if (root / "pyproject.toml").is_file():
        return root / "build" / "codegen"
    return Path.home() / ".cache" / "it2rrr" / "codegen"


def fallback_build_dir() -> Path:
    """The per-user cache used when the configured one is not writable.

    Returns
    -------
    pathlib.Path
        ``{tempfile.gettempdir()}/it2rrr-codegen-{uid}`` (not created by this call).
    """
    user = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    return Path(tempfile.gettempdir()) / f"it2rrr-codegen-{user}"


def _unwritable(folder: Path) -> str | None:
    """Why ``folder`` cannot hold new cache entries (it is created if missing), or None."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".write-probe.", suffix=_TMP_SUFFIX)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def _unusable_fallback(folder: Path) -> str | None:
    """Why the shared-temp fallback cache is unsafe or unwritable, or None."""
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        info = folder.stat()
    except OSError as exc:
        return exc.strerror or str(exc)
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return "it belongs to another user"
    if info.st_mode & 0o022:
        return "other users can write to it"
    return _unwritable(folder)
