"""Elementwise math over float64 arrays through the vendored libm: the same bits on any CPU.

numpy's ``exp`` takes an AVX-512 path on CPUs that have it and an AVX2 or SSE path
elsewhere, and these differ by an ulp on ~4 % of arguments; its ``sin`` and ``cos`` call
glibc's libm, whose FMA variants differ from its SSE2 ones. The functions here evaluate
the vendored copy of musl's libm (:file:`model/portable_math/`, the one every compiled
rollout links, :mod:`model.codegen`), which has no CPU dispatch: a tuning that uses them
takes the same path on every x86-64 CPU.

The entry points live in a small C library compiled once into the codegen cache (keyed by
its source, the vendored libm's and the compiler) and loaded with :mod:`ctypes`; without a
C compiler every call raises :class:`RuntimeError`.

Examples
--------
>>> import numpy as np
>>> from model import portable_math
>>> float(portable_math.exp(np.array([0.0]))[0])
1.0
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import os
import subprocess
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from model.codegen_compiler import (
    PORTABLE_MATH_DIR,
    PORTABLE_MATH_FLAGS,
    find_compiler,
    portable_math_digest,
    portable_math_objects,
)
from model.codegen_files import _atomic_write_text, _temp_path
from model.codegen_folders import (
    _unusable_fallback,
    _unwritable,
    default_build_dir,
    fallback_build_dir,
)
from model.codegen_library import _cached_problem, _sha256_file

__all__ = ["UNARY", "BINARY", "apply", "sin", "cos", "exp"]

#: The one-argument functions of the vendored libm, by their C names.
UNARY: tuple[str, ...] = (
    "sin", "cos", "tan", "asin", "acos", "atan", "exp", "expm1", "log", "log1p",
    "sinh", "cosh", "tanh",
)  # fmt: skip
#: The two-argument ones: ``atan2(y, x)`` and ``pow(x, y)``.
BINARY: tuple[str, ...] = ("atan2", "pow")
_SOURCE = PORTABLE_MATH_DIR / "it2rrr_arrays.c"
_LIBRARY = "libit2rrr_portable_math.so"
_DOUBLES = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")


def _writable_root() -> Path:
    """The codegen cache, or its per-user fallback when it cannot be written."""
    root = default_build_dir().resolve()
    if _unwritable(root) is None:
        return root
    fallback = fallback_build_dir().resolve()
    why = _unusable_fallback(fallback)
    if why is not None:
        raise RuntimeError(
            f"model.portable_math: neither the codegen cache {root} nor {fallback} can be "
            f"written ({why})"
        )
    return fallback


def _build(cc_path: str, cc_version: str) -> Path:
    """The array library, compiled into the cache unless a verified copy is there."""
    source = _SOURCE.read_text()
    key = hashlib.sha256(
        "\0".join([source, portable_math_digest(), cc_path, cc_version]).encode()
    ).hexdigest()
    entry = f"portable_math_arrays_{key[:16]}"

    def verified(root: Path) -> bool:
        return _cached_problem(root / entry / _LIBRARY, root / entry / "manifest.json", key) is None

    # A verified copy in the configured cache serves even when that folder is read-only.
    configured = default_build_dir().resolve()
    if verified(configured):
        return configured / entry / _LIBRARY
    root = _writable_root()
    if root != configured and verified(root):
        return root / entry / _LIBRARY
    folder = root / entry
    objects = portable_math_objects(cc_path, cc_version)
    folder.mkdir(parents=True, exist_ok=True)
    library = folder / _LIBRARY
    tmp = _temp_path(library)
    try:
        command = [cc_path, *PORTABLE_MATH_FLAGS, "-shared", "-I", str(PORTABLE_MATH_DIR)]
        command += [str(_SOURCE), *map(str, objects), "-o", str(tmp)]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(
                f"model.portable_math: {' '.join(command)} failed with status "
                f"{result.returncode}:\n{result.stderr[-4000:]}"
            )
        size, sha = _sha256_file(tmp)
        os.chmod(tmp, 0o755)  # mkstemp creates 0600
        os.replace(tmp, library)
    finally:
        tmp.unlink(missing_ok=True)
    manifest = {
        "key_sha256": key,
        "compiler": cc_path,
        "compiler_version": cc_version,
        "portable_math_sha256": portable_math_digest(),
        "library_size": size,
        "library_sha256": sha,
    }
    _atomic_write_text(folder / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return library


@functools.cache
def _library() -> ctypes.CDLL:
    compiler = find_compiler()
    if compiler is None:
        raise RuntimeError(
            "model.portable_math needs a C compiler to build the vendored libm (set $CC or "
            "install cc); numpy's own functions differ between CPUs by an ulp"
        )
    library = ctypes.CDLL(str(_build(*compiler)))
    for name in UNARY:
        entry = getattr(library, f"it2rrr_{name}_array")
        entry.argtypes = [_DOUBLES, _DOUBLES, ctypes.c_size_t]
        entry.restype = None
    for name in BINARY:
        entry = getattr(library, f"it2rrr_{name}_array")
        entry.argtypes = [_DOUBLES, _DOUBLES, _DOUBLES, ctypes.c_size_t]
        entry.restype = None
    return library


_warned_fallback: set[str] = set()


def apply(
    name: str, *args: ArrayLike, fallback: Callable[..., ArrayLike] | None = None
) -> NDArray[np.float64]:
    """One vendored libm function, elementwise over float64 arrays (broadcast together).

    Parameters
    ----------
    name : str
        A C name of :data:`UNARY` (one argument) or :data:`BINARY` (two: ``atan2(y, x)``,
        ``pow(x, y)``).
    *args : array_like
        The arguments, converted to float64 and broadcast to one shape.
    fallback : callable, optional
        Evaluates the same function where the library cannot be built (no C compiler), with
        a warning once per process (e.g. ``numpy.exp``: right to an ulp, but not the same
        bits on every CPU). Without it, that case raises.

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape of ``args``.

    Raises
    ------
    ValueError
        For an unknown ``name`` or the wrong number of arguments.
    RuntimeError
        When no C compiler can build the library.
    """
    arity = 1 if name in UNARY else 2 if name in BINARY else None
    if arity is None:
        raise ValueError(
            f"model.portable_math has no function {name!r}: choose one of "
            f"{', '.join(UNARY + BINARY)}"
        )
    if len(args) != arity:
        raise ValueError(f"{name} takes {arity} argument(s), got {len(args)}")
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
    inputs = [np.ascontiguousarray(a) for a in arrays]
    try:
        library = _library()
    except RuntimeError as error:
        if fallback is None:
            raise
        if name not in _warned_fallback:
            warnings.warn(f"{error}: {name} falls back to {fallback!r}", RuntimeWarning, 2)
            _warned_fallback.add(name)
        return np.asarray(fallback(*inputs), dtype=np.float64)
    out = np.empty(inputs[0].shape, dtype=np.float64)
    getattr(library, f"it2rrr_{name}_array")(*inputs, out, out.size)
    return out


def sin(x: ArrayLike, *, fallback: Callable[..., ArrayLike] | None = None) -> NDArray[np.float64]:
    """Sine, elementwise, through the vendored libm.

    Parameters
    ----------
    x : array_like
        Angles, rad.
    fallback : callable, optional
        Used where no C compiler exists, with a warning (:func:`apply`); else that raises.

    Returns
    -------
    numpy.ndarray
        float64, the shape of ``x``.
    """
    return apply("sin", x, fallback=fallback)


def cos(x: ArrayLike, *, fallback: Callable[..., ArrayLike] | None = None) -> NDArray[np.float64]:
    """Cosine, elementwise, through the vendored libm.

    Parameters
    ----------
    x : array_like
        Angles, rad.
    fallback : callable, optional
        Used where no C compiler exists, with a warning (:func:`apply`); else that raises.

    Returns
    -------
    numpy.ndarray
        float64, the shape of ``x``.
    """
    return apply("cos", x, fallback=fallback)


def exp(x: ArrayLike, *, fallback: Callable[..., ArrayLike] | None = None) -> NDArray[np.float64]:
    """Exponential, elementwise, through the vendored libm.

    Parameters
    ----------
    x : array_like
        Exponents (dimensionless).
    fallback : callable, optional
        Used where no C compiler exists, with a warning (:func:`apply`); else that raises.

    Returns
    -------
    numpy.ndarray
        float64, the shape of ``x``.
    """
    return apply("exp", x, fallback=fallback)
