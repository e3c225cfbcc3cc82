"""A compiled CasADi Function's C entry point, called on NumPy buffers through ctypes.

``casadi.external`` Functions called from Python convert every NumPy input to a CasADi
matrix and every output back: for a ``map`` over 100,000 scalar inputs that costs 65-90 ns
per element on the 2-core AMD EPYC, an eighth to a fifth of the IT2 controller call
itself, and none of it is the compiled code (a rollout, which calls the controller from
C, never pays it). The hand-written C reference (:mod:`benchmarks.c_reference`) is timed
as one ctypes call on preallocated arrays; :class:`CompiledCall` times the compiled
Function the same way: the library that :func:`model.codegen.compile_function` built
(found by its manifest's source hash), its entry point ``name(arg, res, iw, w, mem)``
called once on NumPy arrays bound in advance.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import numpy as np

from model.codegen import compile_function, default_build_dir, fallback_build_dir, generate_source

__all__ = ["library_path", "CompiledCall"]

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def library_path(function: ca.Function) -> Path:
    """The shared library :func:`model.codegen.compile_function` built for ``function``.

    Parameters
    ----------
    function : casadi.Function
        A Function already compiled (its library is in the build cache).

    Returns
    -------
    pathlib.Path
        The newest cached library whose manifest records this Function's generated
        source (SHA-256) and whose size and SHA-256 match that manifest.

    Raises
    ------
    FileNotFoundError
        When no such library is cached (compile the Function first).
    """
    name = function.name()
    source_sha = hashlib.sha256(generate_source(function).encode()).hexdigest()
    found = []
    for root in (default_build_dir(), fallback_build_dir()):
        for manifest_path in Path(root).glob(f"{name}_*/manifest.json"):
            try:
                manifest = json.loads(manifest_path.read_text())
            except (OSError, ValueError):
                continue
            library = manifest_path.parent / str(manifest.get("library", ""))
            if manifest.get("source_sha256") != source_sha or not library.is_file():
                continue
            data = library.read_bytes()
            if len(data) == manifest.get("library_size") and (
                hashlib.sha256(data).hexdigest() == manifest.get("library_sha256")
            ):
                found.append((manifest_path.stat().st_mtime, library))
    if not found:
        raise FileNotFoundError(f"no compiled library of {name!r} in the build cache")
    return max(found)[1]


class CompiledCall:
    """One compiled Function, called through its C entry point on bound NumPy buffers.

    Parameters
    ----------
    function : casadi.Function
        Compiled here by :func:`model.codegen.compile_function` (a cached library is reused).

    Attributes
    ----------
    function : casadi.Function
        The Function.
    library : pathlib.Path
        Its shared library.
    """

    def __init__(self, function: ca.Function) -> None:
        compiled = compile_function(function)
        if not compiled.is_a("External"):
            raise RuntimeError(f"{function.name()!r} could not be compiled (no C compiler?)")
        self.function = function
        self.library = library_path(function)
        self._lib = ctypes.CDLL(str(self.library))
        self._entry = getattr(self._lib, function.name())
        self._entry.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
        self._entry.restype = ctypes.c_int
        sizes = [ctypes.c_longlong() for _ in range(4)]
        getattr(self._lib, function.name() + "_work")(*(ctypes.byref(s) for s in sizes))
        n_arg, n_res, n_iw, n_w = (max(int(s.value), 1) for s in sizes)
        self._arg = (_DOUBLE_P * n_arg)()
        self._res = (_DOUBLE_P * n_res)()
        self._iw = np.zeros(n_iw, dtype=np.int64)
        self._w = np.zeros(n_w)
        self._bound: tuple[list[np.ndarray], list[np.ndarray]] | None = None

    def bind(self, inputs: Sequence[np.ndarray], outputs: Sequence[np.ndarray]) -> None:
        """Point the entry point at these arrays (kept alive here until the next bind).

        Parameters
        ----------
        inputs : sequence of numpy.ndarray
            One C-contiguous float64 array per input, of the input's number of elements
            (column-major order, as CasADi stores matrices).
        outputs : sequence of numpy.ndarray
            Likewise per output; overwritten by each call.

        Raises
        ------
        ValueError
            On a wrong number of arrays, or an array of the wrong size, type or layout
            (the message names the input or output).
        """
        f = self.function
        if len(inputs) != f.n_in() or len(outputs) != f.n_out():
            raise ValueError(
                f"{f.name()} takes {f.n_in()} inputs and {f.n_out()} outputs, "
                f"got {len(inputs)} and {len(outputs)}"
            )
        ports = [(f.name_in(i), f.numel_in(i), a) for i, a in enumerate(inputs)]
        ports += [(f.name_out(i), f.numel_out(i), a) for i, a in enumerate(outputs)]
        for label, size, array in ports:
            ok = isinstance(array, np.ndarray) and array.dtype == np.float64
            if not (ok and array.flags.c_contiguous and array.size == size):
                raise ValueError(
                    f"{f.name()}: {label!r} needs a C-contiguous float64 array of {size} "
                    f"elements, got {getattr(array, 'dtype', type(array))} of "
                    f"{getattr(array, 'size', '?')}"
                )
        for i, array in enumerate(inputs):
            self._arg[i] = array.ctypes.data_as(_DOUBLE_P)
        for i, array in enumerate(outputs):
            self._res[i] = array.ctypes.data_as(_DOUBLE_P)
        self._bound = (list(inputs), list(outputs))

    def __call__(self) -> None:
        """Evaluate once on the bound arrays.

        Raises
        ------
        RuntimeError
            When nothing is bound, or the entry point returns a non-zero status.
        """
        if self._bound is None:
            raise RuntimeError(f"{self.function.name()}: bind the input and output arrays first")
        status = self._entry(self._arg, self._res, self._iw.ctypes.data, self._w.ctypes.data, 0)
        if status:
            raise RuntimeError(f"{self.function.name()} returned status {status}")
