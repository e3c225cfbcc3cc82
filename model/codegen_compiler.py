"""The system C compiler: locating it, resolving ``-march=native``, building the vendored libm."""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
import warnings
from pathlib import Path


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
    version = compiler_version(path)
    return None if version is None else (path, version)


@functools.cache
def compiler_version(path: str) -> str | None:
    """The first line of a C compiler's ``--version`` output.

    Parameters
    ----------
    path : str
        The compiler.

    Returns
    -------
    str or None
        The line (``"unknown"`` when it prints nothing), None when it does not run.
    """
    try:
        out = subprocess.run([path, "--version"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.splitlines()[0] if out.stdout else "unknown"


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


#: The vendored copy of musl's libm (:file:`model/portable_math/`, its README says which
#: commit and what changed) that every compiled library links instead of glibc's libm.
PORTABLE_MATH_DIR = Path(__file__).resolve().with_name("portable_math")
#: Force-included before generated C: sends its libm calls to the vendored functions.
PORTABLE_MATH_HEADER = PORTABLE_MATH_DIR / "portable_math.h"
# No FMA contraction and no builtin folding (gcc would fold sin(constant) with MPFR, and so
# correctly rounded, unlike musl at run time), no errno, no target flags: the same
# instructions for every x86-64 CPU, whatever flags the generated code is compiled with.
#: How the vendored libm is compiled (here and by the exported Makefile).
PORTABLE_MATH_FLAGS = (
    "-O2",
    "-std=c99",
    "-fPIC",
    "-ffp-contract=off",
    "-fno-builtin",
    "-fno-math-errno",
    "-fvisibility=hidden",
)
# The project's own C in that folder (the array entry points of model.portable_math), not musl.
_OWN_SOURCE_PREFIX = "it2rrr_"


def portable_math_sources() -> list[Path]:
    """The vendored libm's own C sources (musl's), without the project's entry points."""
    return sorted(
        p for p in PORTABLE_MATH_DIR.glob("*.c") if not p.name.startswith(_OWN_SOURCE_PREFIX)
    )


@functools.cache
def portable_math_digest() -> str:
    """SHA-256 (hex) of the vendored libm's C sources and headers and of its build flags.

    It joins the cache key of every compiled library, so an edit there rebuilds them.

    Returns
    -------
    str
        64 hex digits.
    """
    digest = hashlib.sha256("\0".join(PORTABLE_MATH_FLAGS).encode() + b"\0")
    files = sorted([*PORTABLE_MATH_DIR.glob("*.c"), *PORTABLE_MATH_DIR.glob("*.h")])
    if not portable_math_sources() or not PORTABLE_MATH_HEADER.is_file():
        raise FileNotFoundError(f"the vendored libm is missing from {PORTABLE_MATH_DIR}")
    for path in files:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


_objects: dict[tuple[str, str, str], list[Path]] = {}
_objects_lock = threading.Lock()


def portable_math_objects(cc_path: str, cc_version: str) -> list[Path]:
    """The vendored libm compiled into position-independent objects, once per process.

    The objects live in a private temporary folder, removed when the process exits; they
    are rebuilt when a file of them has gone (a temporary-file cleaner). Not in the codegen
    cache: compiling the 31 small files takes ~0.65 s, against the seconds of a rollout's
    own compile, and a cache entry of objects would be one more thing to verify.

    Parameters
    ----------
    cc_path, cc_version : str
        The compiler, as :func:`find_compiler` gives it.

    Returns
    -------
    list of pathlib.Path
        A static archive of the objects (``ar``), else the objects themselves, to be linked
        into a shared library (all their symbols are hidden). A compiler that exits 0
        without writing them is left to the library's own checks.

    Raises
    ------
    RuntimeError
        When the compiler rejects the vendored sources (its output is in the message).
    """
    key = (cc_path, cc_version, portable_math_digest())
    with _objects_lock:
        objects = _objects.get(key)
        if objects is not None and all(p.is_file() for p in objects):
            return objects
        sources = portable_math_sources()
        folder = Path(tempfile.mkdtemp(prefix="it2rrr-portable-math-"))
        atexit.register(shutil.rmtree, folder, True)
        command = [
            cc_path,
            *PORTABLE_MATH_FLAGS,
            "-include",
            str(PORTABLE_MATH_DIR / "musl_names.h"),
            "-I",
            str(PORTABLE_MATH_DIR),
            "-c",
            *map(str, sources),
        ]
        result = subprocess.run(command, capture_output=True, text=True, cwd=folder)
        if result.returncode != 0:
            raise RuntimeError(
                f"{' '.join(command)} failed with status {result.returncode}:\n"
                f"{result.stderr[-4000:]}"
            )
        objects = [folder / f"{source.stem}.o" for source in sources]
        # As an archive, a library links only the objects it calls (-35 kB for one that
        # calls none); without ar, or when it fails, the objects themselves.
        archiver = shutil.which(os.environ.get("AR", "ar"))
        if archiver is not None:
            archive = folder / "libit2rrr_math.a"
            made = subprocess.run(
                [archiver, "rcs", str(archive), *map(str, objects)], capture_output=True
            )
            if made.returncode == 0 and archive.is_file():
                objects = [archive]
        _objects[key] = objects
        return objects
