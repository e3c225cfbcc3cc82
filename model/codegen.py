"""Compile CasADi Functions to C shared libraries, cached by content.

One generated-code folder (``build/codegen`` by default), one sub-folder per compiled
Function, named ``{function name}_{hash}``, holding the generated source, the shared
library and a ``manifest.json`` (content hash, compiler, flags, CasADi version, and the
library's size and SHA-256). The hash covers the generated C source, the compiler's
identity and the flags, so an unchanged Function is never compiled twice and a changed
one never reuses a stale library.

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

import functools
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

__all__ = [
    "compile_function",
    "generate_source",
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

#: Temporaries (``.{name}.{random}.tmp``) older than this, in seconds, are left over from a
#: killed compile and are deleted by the next compile into the same cache.
STALE_TEMP_SECONDS = 600.0
_TMP_SUFFIX = ".tmp"
_NOT_CACHED = "not cached"
# ELF; Mach-O 32/64-bit, little-endian; Mach-O universal.
_LIBRARY_MAGIC = (b"\x7fELF", b"\xce\xfa\xed\xfe", b"\xcf\xfa\xed\xfe", b"\xca\xfe\xba\xbe")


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
    key = hashlib.sha256(
        "\0".join([source, cc_path, cc_version, *flags, *target, ca.__version__]).encode()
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
        command = [cc_path, *flags, "-fPIC", "-shared", str(source_path), "-o", str(tmp_lib)]
        command.append("-lm")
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
