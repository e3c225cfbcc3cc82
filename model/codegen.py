"""Compile CasADi Functions to C shared libraries, cached by content.

One generated-code folder (``build/codegen`` by default), one sub-folder per compiled
Function, named ``{function name}_{hash}``, holding the generated source, the shared
library and a ``manifest.json`` (content hash, compiler, flags, CasADi version, and the
library's size and SHA-256). The hash covers the generated C source, the compiler's
identity, the flags and the vendored libm's sources, so an unchanged Function is never
compiled twice and a changed one never reuses a stale library.

The generated C is compiled with ``-include portable_math.h``: its calls to ``sin``,
``cos``, ``atan2``, ``acos``, ``tanh``, ``exp``, ... go to a vendored copy of musl's libm
(:file:`model/portable_math/`, compiled once per process into objects by
:func:`model.codegen_compiler.portable_math_objects` and linked into every library, its
symbols hidden), not to glibc's, whose FMA/AVX2 variants, chosen at load time by the CPU,
differ from its SSE2 ones by an ulp. A library's results are so the same bits on every
x86-64 CPU (for the default flags, which carry no target instruction set).

The cache is not trusted blindly: a library is ``dlopen``-ed only when its size and
SHA-256 match its manifest, so a truncated or overwritten file is caught before it can
crash the process; it is then compiled once more, and when that fails too the Function
runs on CasADi's virtual machine, with a warning. A new library is compiled under a
temporary name (``.lib{name}.so.{random}.tmp``), checked (non-empty, a shared library, its
entry point loads) and only then renamed into place; the manifest is written last, also
atomically, so two processes compiling the same Function at once never see a half-written
file. Temporaries left by a killed compile are deleted by a later compile once they are
:data:`STALE_TEMP_SECONDS` old. When the cache folder is not writable, a per-user folder
in the system's temporary directory is used instead (:func:`fallback_build_dir`), with a
warning. Without a C compiler the Function is returned unchanged (CasADi's virtual
machine) and a warning is issued once per process.

Examples
--------
>>> import casadi as ca
>>> from model.codegen import compile_function
>>> x = ca.SX.sym("x")
>>> square = ca.Function("square", [x], [x * x], ["x"], ["y"])
>>> compiled = compile_function(square)
>>> float(compiled(3.0))
9.0
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from model.codegen_compiler import (
    PORTABLE_MATH_HEADER,
    _resolve_flags,
    find_compiler,
    portable_math_digest,
    portable_math_objects,
)
from model.codegen_files import STALE_TEMP_SECONDS as STALE_TEMP_SECONDS
from model.codegen_files import (
    _atomic_write_text,
    _remove_stale_temporaries,
    _temp_path,
)
from model.codegen_folders import (
    _unusable_fallback,
    _unwritable,
    default_build_dir,
    fallback_build_dir,
)
from model.codegen_library import (
    _NOT_CACHED,
    _cached_problem,
    _load,
    _output_problem,
    _sha256_file,
)

__all__ = [
    "compile_function",
    "generate_source",
    "inline_helpers",
    "default_build_dir",
    "fallback_build_dir",
    "find_compiler",
    "CompilerError",
    "DEFAULT_FLAGS",
    "NATIVE_FLAGS",
]

# -O3 alone, measured against -O3 -march=native on the 6,000-step IT2 rollout (2-core Xeon
# with AVX-512 and FMA): native is ~20% faster only through FMA contraction, which moves
# positions by ~6e-17 m and torques by ~2e-12 N m; with -ffp-contract=off it is bit-identical
# to -O3 and no faster. -O3 keeps today's bits and runs on any x86-64. Pass
# NATIVE_FLAGS to opt in: the resolved CPU target then enters the cache key.
DEFAULT_FLAGS: tuple[str, ...] = ("-O3",)
NATIVE_FLAGS: tuple[str, ...] = ("-O3", "-march=native")
_warned_no_compiler = False
_warned_fallback: set[tuple[str, str]] = set()


class CompilerError(RuntimeError):
    """The C compiler failed on CasADi-generated code (its output is in the message)."""


# CasADi defines its scalar helpers (casadi_fmin, casadi_fabs, casadi_copy, ...) with external
# linkage: in a shared library each call is then an interposable PLT call, and fmin/fmax are
# libm calls (gcc inlines them only under -ffinite-math-only, which drops NaN checks). Made
# static inline, and fmin/fmax minsd/maxsd on SSE2 (C99's result for every input, NaN
# included: a NaN y gives x, a NaN x gives y, as minsd does), the helpers inline. With the
# fmin/fmax graphs of fuzzy.sx_primitives (2-core AMD EPYC, -O3): IT2 call 1.45-1.63 us ->
# 1.03-1.08 us, T1 0.74 -> 0.30 us, bit-identical; minsd without the NaN test: ~5% faster.
_HELPER_DEFINITION = re.compile(r"^(casadi_real|casadi_int|void|int) (casadi_\w+)\(", re.MULTILINE)
_MIN_MAX_BODY = re.compile(
    r"^(casadi_real casadi_(fmin|fmax)\(casadi_real x, casadi_real y\) \{\n)"
    r"(.*?)^\}",
    re.MULTILINE | re.DOTALL,
)
_SSE2_INCLUDE = "#if defined(__SSE2__)\n#include <emmintrin.h>\n#endif\n"
_SSE2_MIN_MAX = (
    "#if defined(__SSE2__)\n"
    "  if (y != y) return x;\n"
    "  return _mm_cvtsd_f64(_mm_{op}_sd(_mm_set_sd(x), _mm_set_sd(y)));\n"
    "#else\n"
)


def inline_helpers(source: str) -> str:
    """CasADi's generated C with its helper functions static inline, fmin/fmax SSE2 on x86.

    Every helper CasADi defines with external linkage (``casadi_fmin``, ``casadi_fabs``,
    ``casadi_copy``, ...) becomes ``static inline``; ``casadi_fmin``/``casadi_fmax`` compute
    ``minsd``/``maxsd`` where ``__SSE2__`` is defined (after a predictable NaN test on ``y``,
    so the result is C99's for every input, as in CasADi's virtual machine) and keep CasADi's
    own body (libm ``fmin``/``fmax``) elsewhere. Entry points and their export marks are
    untouched. The result is C99 (``cc -std=c99 -Wall -pedantic`` clean).

    Parameters
    ----------
    source : str
        C generated by ``casadi.CodeGenerator``.

    Returns
    -------
    str
        The same C with the helpers rewritten (unchanged if it defines none).
    """

    def sse2_body(match: re.Match[str]) -> str:
        op = "min" if match[2] == "fmin" else "max"
        return f"{match[1]}{_SSE2_MIN_MAX.format(op=op)}{match[3]}#endif\n}}"

    # The bodies first, while the helpers are still external: a second pass changes nothing.
    source, n_min_max = _MIN_MAX_BODY.subn(sse2_body, source)
    if n_min_max:
        source = source.replace("#include <math.h>\n", "#include <math.h>\n" + _SSE2_INCLUDE, 1)
    return _HELPER_DEFINITION.sub(r"static inline \1 \2(", source)


def generate_source(function: ca.Function, *, with_export: bool = True) -> str:
    """CasADi's generated C for one Function, as text (nothing is written to disk).

    Parameters
    ----------
    function : casadi.Function
        Any code-generatable Function.
    with_export : bool
        Mark the entry points for export from a shared library (False for code that is
        compiled into a program, as the standalone export does).

    Returns
    -------
    str
        The C source, its helpers rewritten by :func:`inline_helpers`; its entry point is
        named after ``function``.
    """
    with tempfile.TemporaryDirectory() as tmp:
        # casadi_int stays 'long long': 'int' segfaults through casadi.external (casadi #2616).
        options = {"with_header": False, "with_export": with_export}
        generator = ca.CodeGenerator(f"{function.name()}.c", options)
        generator.add(function)
        generator.generate(tmp + os.sep)
        return inline_helpers((Path(tmp) / f"{function.name()}.c").read_text())


def compile_function(
    function: ca.Function,
    *,
    build_dir: str | os.PathLike[str] | None = None,
    flags: Sequence[str] = DEFAULT_FLAGS,
) -> ca.Function:
    """Generate C for a CasADi Function, compile it once, and load it back.

    A cached library is loaded only when its size and SHA-256 match its ``manifest.json``;
    otherwise (or when the manifest is missing or corrupt) it is compiled once more, and if
    that also fails the check the Function is returned uncompiled with a warning. A fresh
    library is checked (non-empty, a shared library, its entry point loads) under a
    temporary name before it is renamed into place; the manifest is written last.

    Parameters
    ----------
    function : casadi.Function
        Any code-generatable Function (SX or MX; no plugin integrators).
    build_dir : path-like, optional
        Cache folder; default :func:`default_build_dir`. When it cannot be written, the
        per-user :func:`fallback_build_dir` is used instead, with a warning.
    flags : sequence of str
        Optimisation flags passed to the compiler in addition to ``-fPIC -shared``
        (:data:`DEFAULT_FLAGS`; :data:`NATIVE_FLAGS` for this CPU's instruction set).
        ``-march=native`` is dropped, with a warning, when the compiler rejects it.

    Returns
    -------
    casadi.Function
        A ``casadi.external`` Function with the same name, inputs and outputs, or
        ``function`` itself (with a warning) when no C compiler is available, no cache
        folder is writable, or the compiler's output fails the check.

    Raises
    ------
    CompilerError
        When the compiler exists but rejects the generated code.
    """
    global _warned_no_compiler
    if not isinstance(function, ca.Function):
        raise TypeError(f"compile_function expects a casadi.Function, got {type(function)!r}")
    compiler = find_compiler()
    if compiler is None:
        if not _warned_no_compiler:
            warnings.warn(
                "no C compiler found (set $CC or install cc): using CasADi's virtual "
                "machine, which is 10-100x slower",
                RuntimeWarning,
                stacklevel=2,
            )
            _warned_no_compiler = True
        return function
    cc_path, cc_version = compiler
    flags, native_target = _resolve_flags(cc_path, tuple(flags))
    source = generate_source(function)
    # The key covers the flags and, for -march=native, the CPU they resolve to, so a cache
    # folder shared between machines never hands one CPU's instructions to another.
    # (An unchanged default-flag key keeps the libraries already in the cache valid.)
    target = [native_target] if native_target is not None else []
    # The vendored libm's sources join it too: an edit there rebuilds every library.
    math_digest = portable_math_digest()
    key = hashlib.sha256(
        "\0".join(
            [source, cc_path, cc_version, *flags, *target, ca.__version__, math_digest]
        ).encode()
    ).hexdigest()
    name = function.name()
    entry = f"{name}_{key[:16]}"
    root = (Path(build_dir) if build_dir is not None else default_build_dir()).resolve()

    # A verified library in the configured cache is used even when that folder is read-only.
    problem = _cached_problem(root / entry / f"lib{name}.so", root / entry / "manifest.json", key)
    if problem is None:
        loaded, problem = _load(name, root / entry / f"lib{name}.so", function)
        if loaded is not None:
            return loaded
    why = _unwritable(root)
    if why is not None:
        fallback = fallback_build_dir().resolve()
        why_fallback = "it is the same folder" if fallback == root else _unusable_fallback(fallback)
        if why_fallback is not None:
            warnings.warn(
                f"codegen cache {root} is not writable ({why}) and neither is the fallback "
                f"{fallback} ({why_fallback}): {name!r} runs on CasADi's virtual machine, "
                "which is 10-100x slower",
                RuntimeWarning,
                stacklevel=2,
            )
            return function
        if (str(root), str(fallback)) not in _warned_fallback:
            warnings.warn(
                f"codegen cache {root} is not writable ({why}): using {fallback} instead",
                RuntimeWarning,
                stacklevel=2,
            )
            _warned_fallback.add((str(root), str(fallback)))
        root = fallback
        library = root / entry / f"lib{name}.so"
        problem = _cached_problem(library, root / entry / "manifest.json", key)
        if problem is None:
            loaded, problem = _load(name, library, function)
            if loaded is not None:
                return loaded

    # Compile (again, once, if the cached copy failed its check).
    _remove_stale_temporaries(root)
    folder = root / entry
    library = folder / f"lib{name}.so"
    manifest_path = folder / "manifest.json"
    folder.mkdir(parents=True, exist_ok=True)
    source_path = folder / f"{name}.c"
    _atomic_write_text(source_path, source)
    tmp_lib = _temp_path(library)
    try:
        try:
            objects = portable_math_objects(cc_path, cc_version)
        except RuntimeError as exc:
            raise CompilerError(str(exc)) from None
        command = [cc_path, *flags, "-fPIC", "-shared", "-include", str(PORTABLE_MATH_HEADER)]
        command += [str(source_path), *map(str, objects), "-o", str(tmp_lib), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise CompilerError(
                f"{' '.join(command)} failed with status {result.returncode}:\n"
                f"{result.stderr[-4000:]}"
            )
        failure = _output_problem(tmp_lib)
        if failure is None:
            probe, failure = _load(name, tmp_lib, function)
            del probe  # unload before the rename
        if failure is None:
            size, sha = _sha256_file(tmp_lib)
            os.chmod(tmp_lib, 0o755)  # mkstemp creates 0600
            os.replace(tmp_lib, library)
    finally:
        tmp_lib.unlink(missing_ok=True)
    if failure is None:
        manifest = {
            "function": name,
            "source_sha256": hashlib.sha256(source.encode()).hexdigest(),
            "key_sha256": key,
            "compiler": cc_path,
            "compiler_version": cc_version,
            "flags": [*flags, "-fPIC", "-shared"],
            "native_target": native_target,
            "portable_math_sha256": math_digest,
            "casadi": ca.__version__,
            "inputs": function.name_in(),
            "outputs": function.name_out(),
            "library": library.name,
            "library_size": size,
            "library_sha256": sha,
        }
        _atomic_write_text(manifest_path, json.dumps(manifest, indent=2) + "\n")
        loaded, failure = _load(name, library, function)
        if loaded is not None:
            return loaded
    # Nothing that failed its check stays in the cache to be tried again by the next run.
    for stale in (manifest_path, library):
        try:
            stale.unlink(missing_ok=True)
        except OSError:
            pass
    before = "" if problem == _NOT_CACHED else f"the cached copy failed its check ({problem}); "
    warnings.warn(
        f"compiled library {library} is unusable: {before}{failure}. {name!r} runs on "
        "CasADi's virtual machine, which is 10-100x slower",
        RuntimeWarning,
        stacklevel=2,
    )
    return function
