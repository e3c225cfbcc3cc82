"""Checks of compiled shared libraries against their manifests, and their loading."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import casadi as ca

_NOT_CACHED = "not cached"
# ELF; Mach-O 32/64-bit, little-endian; Mach-O universal.
_LIBRARY_MAGIC = (b"\x7fELF", b"\xce\xfa\xed\xfe", b"\xcf\xfa\xed\xfe", b"\xca\xfe\xba\xbe")


def _sha256_file(path: Path) -> tuple[int, str]:
    """Size in bytes and SHA-256 (hex) of a file, read in one pass."""
    digest = hashlib.sha256()
    size = 0
    with open(path, "rb") as handle:
        while chunk := handle.read(1 << 20):
            digest.update(chunk)
            size += len(chunk)
    return size, digest.hexdigest()


def _cached_problem(library: Path, manifest_path: Path, key: str) -> str | None:
    """Why a cached library must not be loaded; None when it matches its manifest.

    Only the manifest and the file's bytes are read: nothing is ``dlopen``-ed, so a
    truncated or overwritten library is caught before it can crash the process.
    """
    try:
        manifest = json.loads(manifest_path.read_text())
    except FileNotFoundError:
        return _NOT_CACHED if not library.exists() else "its manifest.json is missing"
    except (OSError, ValueError) as exc:
        return f"its manifest.json is unreadable ({exc})"
    if not isinstance(manifest, dict) or manifest.get("key_sha256") != key:
        return "its manifest.json does not describe this cache entry"
    size, sha = manifest.get("library_size"), manifest.get("library_sha256")
    if not isinstance(size, int) or not isinstance(sha, str):
        return "its manifest.json records no library size and SHA-256 (older cache format)"
    try:
        actual_size = library.stat().st_size
        if actual_size != size:
            return f"it is {actual_size} bytes but its manifest.json records {size}"
        _, actual_sha = _sha256_file(library)
    except FileNotFoundError:
        return "it is missing"
    except OSError as exc:
        return f"it is unreadable ({exc})"
    if actual_sha != sha:
        return "its SHA-256 differs from the one in its manifest.json"
    return None


def _output_problem(path: Path) -> str | None:
    """Why a freshly compiled file is not a shared library (checked before any dlopen)."""
    try:
        size = path.stat().st_size
        with open(path, "rb") as handle:
            head = handle.read(4)
    except OSError as exc:
        return f"the compiler's output is unreadable ({exc})"
    if size == 0:
        return "the compiler exited 0 but wrote an empty file"
    if head not in _LIBRARY_MAGIC:
        return "the compiler's output is not a shared library (no ELF/Mach-O header)"
    return None


def _load(name: str, path: Path, function: ca.Function) -> tuple[ca.Function | None, str | None]:
    """``casadi.external`` with the entry point checked; (Function, None) or (None, reason)."""
    try:
        loaded = ca.external(name, str(path))
    except RuntimeError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return None, f"casadi.external cannot load it ({first})"
    if loaded.name_in() != function.name_in() or loaded.name_out() != function.name_out():
        return None, f"its entry point {name!r} has other inputs or outputs"
    return loaded, None
