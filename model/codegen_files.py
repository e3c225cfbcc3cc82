"""Atomic writes into the codegen cache and the sweep of temporaries left by killed compiles."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

#: Temporaries (``.{name}.{random}.tmp``) older than this, in seconds, are left over from a
#: killed compile and are deleted by the next compile into the same cache.
STALE_TEMP_SECONDS = 600.0
_TMP_SUFFIX = ".tmp"


def _temp_path(path: Path) -> Path:
    """Create an empty temporary file beside ``path``, named ``.{name}.{random}.tmp``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=_TMP_SUFFIX)
    os.close(fd)
    return Path(tmp)


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = _temp_path(path)
    try:
        tmp.write_text(text)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _remove_stale_temporaries(root: Path) -> None:
    """Delete temporaries older than :data:`STALE_TEMP_SECONDS` left in the cache entries.

    Only this module's names are touched: ``.{name}.{random}.tmp`` and, from releases
    before the ``.tmp`` suffix, ``.lib{name}.{random}.so`` and ``.manifest.json.{random}``.
    """
    cutoff = time.time() - STALE_TEMP_SECONDS
    for pattern in (f"*/.*{_TMP_SUFFIX}", "*/.lib*.so", "*/.manifest.json.*"):
        for path in root.glob(pattern):
            try:
                if path.is_file() and path.stat().st_mtime < cutoff:
                    path.unlink()
            except OSError:
                pass  # another process removed or renamed it first
