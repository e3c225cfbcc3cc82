"""The machine side of the CPU fingerprint: hashes of arrays, of the math functions, the machine.

:func:`array_hash` is the digest every stage of :mod:`benchmarks.cpu_fingerprint` is printed
as. :func:`probe_values` and :func:`probe_hashes` run the scalar math functions (Python's
``math``, which calls the C library's ``libm`` as CasADi's virtual machine does), numpy's
vectorised ones and the vendored libm that the compiled code links
(:mod:`model.portable_math`) on seeded arguments, so that two machines whose rollouts part
can be told apart by their libm or their numpy SIMD loops (the ``portable.*`` and
``sso.exp`` probes must agree everywhere); :func:`machine_info` describes the CPU, the
flags glibc and numpy dispatch on, glibc, numpy and its SIMD dispatch
(``numpy.show_runtime``), the C compiler and the dispatch settings of the environment.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import math
import os
import platform
import sys
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.machine import compiler_line, cpu_model

__all__ = [
    "DISPATCH_ENV",
    "DISPATCH_FLAGS",
    "PROBE_SEED",
    "PROBE_SIZE",
    "array_hash",
    "machine_info",
    "probe_hashes",
    "probe_values",
]

#: The CPU flags glibc's libm and numpy choose their code by (``/proc/cpuinfo`` names).
DISPATCH_FLAGS: tuple[str, ...] = ("sse4_2", "avx", "fma", "fma4", "avx2", "avx512f", "avx512dq")
#: Environment variables that change the dispatch, recorded with the fingerprint.
DISPATCH_ENV: tuple[str, ...] = (
    "GLIBC_TUNABLES",
    "NPY_DISABLE_CPU_FEATURES",
    "NPY_ENABLE_CPU_FEATURES",
    "LD_PRELOAD",
    "IT2RRR_BUILD_DIR",
)
PROBE_SEED = 20261224
PROBE_SIZE = 20_000


def array_hash(*arrays: np.ndarray) -> str:
    """First 16 hex digits of the SHA-256 of the arrays' float64 bytes and shapes.

    Parameters
    ----------
    *arrays : numpy.ndarray
        Hashed in order, each as C-ordered little-endian float64 after its shape.
    """
    digest = hashlib.sha256()
    for array in arrays:
        array = np.ascontiguousarray(array, dtype="<f8")
        digest.update(repr(array.shape).encode())
        digest.update(array.tobytes())
    return digest.hexdigest()[:16]


def _probe_arguments(n: int) -> dict[str, tuple[np.ndarray, ...]]:
    """Seeded arguments of each probed function, in the ranges the loop evaluates them on."""
    rng = np.random.default_rng(PROBE_SEED)
    wide, unit = rng.uniform(-10.0, 10.0, n), rng.uniform(-1.0, 1.0, (2, n))
    positive, exponent = rng.uniform(1e-3, 1e3, n), rng.uniform(-3.0, 3.0, n)
    return {
        "sin": (wide,), "cos": (wide,), "tan": (wide,),
        "atan2": (unit[0], unit[1]), "acos": (unit[0],), "asin": (unit[0],), "atan": (wide,),
        "exp": (rng.uniform(-20.0, 20.0, n),), "log": (positive,),
        "pow": (positive, exponent), "sqrt": (positive,),
    }  # fmt: skip


_NUMPY_NAMES = {"atan2": "arctan2", "acos": "arccos", "asin": "arcsin", "atan": "arctan"}
_NUMPY_NAMES |= {"pow": "power"}


def probe_values(n: int = PROBE_SIZE) -> dict[str, np.ndarray]:
    """Each probed function on ``n`` seeded arguments, by ``math`` (libm) and by numpy.

    Parameters
    ----------
    n : int
        Arguments per function.

    Returns
    -------
    dict of str to numpy.ndarray, shape (n,)
        Keyed ``math.NAME`` (one libm call per argument), ``numpy.NAME`` (numpy's
        vectorised loop, SIMD-dispatched by CPU) and, where a C compiler exists,
        ``portable.NAME`` (the vendored libm, :mod:`model.portable_math`; not ``sqrt``),
        and ``sso.exp`` (SSO's exp from IEEE operations alone).
    """
    from model import portable_math
    from model.codegen import find_compiler
    from sso._core import portable_exp

    if n < 1:
        raise ValueError(f"the probe needs at least one argument per function, got n = {n}")
    values = {}
    for name, args in _probe_arguments(n).items():
        scalar = getattr(math, name)
        columns = [a.tolist() for a in args]
        values[f"math.{name}"] = np.array([scalar(*xs) for xs in zip(*columns, strict=True)])
        values[f"numpy.{name}"] = getattr(np, _NUMPY_NAMES.get(name, name))(*args)
        if find_compiler() is not None and name in portable_math.UNARY + portable_math.BINARY:
            values[f"portable.{name}"] = portable_math.apply(name, *args)
    values["sso.exp"] = portable_exp(_probe_arguments(n)["exp"][0])
    return values


def probe_hashes(n: int = PROBE_SIZE) -> dict[str, str]:
    """:func:`array_hash` of each :func:`probe_values` and of ``numpy.einsum`` as the loop uses it.

    Parameters
    ----------
    n : int
        Arguments per function.
    """
    hashes = {key: array_hash(v) for key, v in probe_values(n).items()}
    rng = np.random.default_rng(PROBE_SEED + 1)  # the desired joint rates' contraction
    j_a, v_d = rng.standard_normal((3, n, 2)), rng.standard_normal((n, 2))
    hashes["numpy.einsum"] = array_hash(np.einsum("ikj,kj->ki", j_a, v_d))
    return hashes


def _cpu_flags() -> dict[str, bool]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    line = next((x for x in text.splitlines() if x.startswith("flags")), "")
    present = set(line.split(":", 1)[-1].split())
    return {flag: flag in present for flag in DISPATCH_FLAGS}


def _numpy_runtime() -> dict[str, Any]:
    from numpy._core._multiarray_umath import (
        __cpu_baseline__,
        __cpu_dispatch__,
        __cpu_features__,
    )

    shown = io.StringIO()
    with contextlib.redirect_stdout(shown), contextlib.redirect_stderr(shown):
        np.show_runtime()  # prints; its SIMD lines are what numpy dispatches on
    return {
        "version": np.__version__,
        "baseline": list(__cpu_baseline__),
        "dispatch": list(__cpu_dispatch__),
        "dispatch_found": [f for f in __cpu_dispatch__ if __cpu_features__.get(f)],
        "show_runtime": shown.getvalue().strip(),
    }


def machine_info() -> dict[str, Any]:
    """The CPU, its dispatch flags, glibc, numpy's SIMD dispatch, the compiler, the settings."""
    import casadi

    try:
        glibc = os.confstr("CS_GNU_LIBC_VERSION") or "unknown"
    except (AttributeError, ValueError, OSError):
        glibc = " ".join(platform.libc_ver()) or "unknown"
    return {
        "cpu": cpu_model(),
        "cpu_flags": _cpu_flags(),
        "glibc": glibc,
        "python": sys.version.split()[0],
        "numpy": _numpy_runtime(),
        "casadi": casadi.__version__,
        "compiler": compiler_line(),
        "environment": {k: os.environ[k] for k in DISPATCH_ENV if k in os.environ},
    }
