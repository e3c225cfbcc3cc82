"""Compile CasADi Functions to C shared libraries, cached by content.

One generated-code folder (``build/codegen`` by default), one sub-folder per compiled
Function, named ``{function name}_{hash}``, holding the generated source, the shared
library and a ``manifest.json`` (content hash, compiler, flags, CasADi version). The hash
covers the generated C source, the compiler's identity and the flags, so an unchanged
Function is never compiled twice and a changed one never reuses a stale library.

Every file is written under a temporary name and renamed into place, so a process never
loads a half-written library, even when two processes compile the same Function at once.
Without a C compiler the Function is returned unchanged (CasADi's virtual machine) and a
warning is issued once per process.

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

import functools
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

__all__ = [
    "compile_function",
    "generate_source",
    "default_build_dir",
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


class CompilerError(RuntimeError):
    """The C compiler failed on CasADi-generated code (its output is in the message)."""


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


def _atomic_write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(fd, "w") as handle:
        handle.write(text)
    os.chmod(tmp, 0o644)  # mkstemp creates 0600
    os.replace(tmp, path)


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
        The C source; its entry point is named after ``function``.
    """
    with tempfile.TemporaryDirectory() as tmp:
        # casadi_int stays 'long long': 'int' segfaults through casadi.external (casadi #2616).
        options = {"with_header": False, "with_export": with_export}
        generator = ca.CodeGenerator(f"{function.name()}.c", options)
        generator.add(function)
        generator.generate(tmp + os.sep)
        return (Path(tmp) / f"{function.name()}.c").read_text()


def compile_function(
    function: ca.Function,
    *,
    build_dir: str | os.PathLike[str] | None = None,
    flags: Sequence[str] = DEFAULT_FLAGS,
) -> ca.Function:
    """Generate C for a CasADi Function, compile it once, and load it back.

    Parameters
    ----------
    function : casadi.Function
        Any code-generatable Function (SX or MX; no plugin integrators).
    build_dir : path-like, optional
        Cache folder; default :func:`default_build_dir`.
    flags : sequence of str
        Optimisation flags passed to the compiler in addition to ``-fPIC -shared``
        (:data:`DEFAULT_FLAGS`; :data:`NATIVE_FLAGS` for this CPU's instruction set).
        ``-march=native`` is dropped, with a warning, when the compiler rejects it.

    Returns
    -------
    casadi.Function
        A ``casadi.external`` Function with the same name, inputs and outputs, or
        ``function`` itself (with a one-time warning) when no C compiler is available.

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
    key = hashlib.sha256(
        "\0".join([source, cc_path, cc_version, *flags, *target, ca.__version__]).encode()
    ).hexdigest()
    name = function.name()
    folder = Path(build_dir) if build_dir is not None else default_build_dir()
    folder = folder.resolve() / f"{name}_{key[:16]}"
    library = folder / f"lib{name}.so"
    if not library.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        source_path = folder / f"{name}.c"
        _atomic_write_text(source_path, source)
        fd, tmp_lib = tempfile.mkstemp(dir=folder, prefix=f".lib{name}.", suffix=".so")
        os.close(fd)
        command = [cc_path, *flags, "-fPIC", "-shared", str(source_path), "-o", tmp_lib, "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            os.unlink(tmp_lib)
            raise CompilerError(
                f"{' '.join(command)} failed with status {result.returncode}:\n"
                f"{result.stderr[-4000:]}"
            )
        os.replace(tmp_lib, library)
        manifest = {
            "function": name,
            "source_sha256": hashlib.sha256(source.encode()).hexdigest(),
            "key_sha256": key,
            "compiler": cc_path,
            "compiler_version": cc_version,
            "flags": [*flags, "-fPIC", "-shared"],
            "native_target": native_target,
            "casadi": ca.__version__,
            "inputs": function.name_in(),
            "outputs": function.name_out(),
        }
        _atomic_write_text(folder / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return ca.external(name, str(library))
