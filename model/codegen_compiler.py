"""The system C compiler: locating it and resolving ``-march=native`` for it."""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import warnings


@functools.cache
def find_compiler() -> tuple[str, str] | None:
    """Locate the system C compiler.

    Returns
    -------
    tuple of (str, str) or None
        Absolute path of ``$CC`` (default ``cc``) and the first line of its ``--version``
        output, or None when no compiler is found.
    """
    path = shutil.which(os.environ.get("CC", "cc"))
    if path is None:
        return None
    try:
        out = subprocess.run([path, "--version"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    version = out.stdout.splitlines()[0] if out.stdout else "unknown"
    return path, version


@functools.cache
def _native_target(cc_path: str) -> str | None:
    """What ``-march=native`` means to this compiler here, or None if it rejects the flag."""
    try:
        out = subprocess.run(
            [cc_path, "-march=native", "-Q", "--help=target"],
            capture_output=True,
            text=True,
            check=True,
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "-march=":
            return parts[1]
    return "unknown"  # accepted, but not gcc's report format (e.g. clang)


def _resolve_flags(cc_path: str, flags: tuple[str, ...]) -> tuple[tuple[str, ...], str | None]:
    """Drop ``-march=native`` where the compiler rejects it; return the flags and the target."""
    if "-march=native" not in flags:
        return flags, None
    target = _native_target(cc_path)
    if target is None:
        warnings.warn(
            f"{cc_path} rejects -march=native: compiling for the generic target",
            RuntimeWarning,
            stacklevel=3,
        )
        return tuple(f for f in flags if f != "-march=native"), None
    return flags, target
