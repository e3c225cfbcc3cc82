"""The compile cache survives corrupt libraries, lying compilers, kills and read-only folders.

Each test reproduces one measured failure of the cache and checks its defined outcome.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from model import codegen

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(
    codegen.find_compiler() is None, reason="no C compiler on this machine"
)


def _tiny(name: str = "tiny") -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function(name, [x], [ca.sin(x) * 2], ["x"], ["y"])


def _entry(root: Path, name: str = "tiny") -> Path:
    (folder,) = [p for p in root.iterdir() if p.name.startswith(f"{name}_")]
    return folder


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.name.startswith(".")]


def _assert_compiled(g: ca.Function) -> None:
    assert not g.is_a("SXFunction"), "expected a compiled external Function"
    assert float(g(0.5)) == pytest.approx(2 * np.sin(0.5), abs=1e-15)


def _assert_manifest_matches(folder: Path) -> dict:
    manifest = json.loads((folder / "manifest.json").read_text())
    library = folder / manifest["library"]
    data = library.read_bytes()
    assert manifest["library_size"] == len(data) > 0
    import hashlib

    assert manifest["library_sha256"] == hashlib.sha256(data).hexdigest()
    return manifest


def _replace_bytes(path: Path, data: bytes) -> None:
    """New contents under a new inode: never truncate a file this process may have mapped."""
    path.unlink()
    path.write_bytes(data)


@pytest.fixture
def fake_cc(tmp_path, monkeypatch):
    """Install ``$CC`` as a shell script; returns a function taking the script's body."""

    def install(body: str) -> Path:
        script = tmp_path / "bin" / "fakecc"
        script.parent.mkdir(exist_ok=True)
        script.write_text(
            '#!/bin/sh\nif [ "$1" = "--version" ]; then echo "fakecc 1.0"; exit 0; fi\n' + body
        )
        script.chmod(0o755)
        monkeypatch.setenv("CC", str(script))
        codegen.find_compiler.cache_clear()
        return script

    yield install
    codegen.find_compiler.cache_clear()


# -- manifest ------------------------------------------------------------------------------


def test_manifest_records_library_size_and_sha256(tmp_path):
    _assert_compiled(codegen.compile_function(_tiny(), build_dir=tmp_path))
    folder = _entry(tmp_path)
    manifest = _assert_manifest_matches(folder)
    assert manifest["library"] == "libtiny.so"
    assert not _temporaries(folder)


def test_build_dir_from_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("IT2RRR_BUILD_DIR", str(tmp_path))
    _assert_compiled(codegen.compile_function(_tiny()))
    _assert_manifest_matches(_entry(tmp_path / "codegen"))


# -- row 1: truncated library --------------------------------------------------------------


def test_truncated_library_is_never_loaded_and_is_recompiled(tmp_path):
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    library = _entry(tmp_path) / "libtiny.so"
    data = library.read_bytes()
    _replace_bytes(library, data[: len(data) // 2])
    # A later run, in its own process: were the half library dlopen-ed, the bus error
    # (exit 135) would kill that process, not pytest.
    script = (
        "import warnings, casadi as ca, sys\n"
        "warnings.simplefilter('error')\n"
        "from model.codegen import compile_function\n"
        "x = ca.SX.sym('x')\n"
        "f = ca.Function('tiny', [x], [ca.sin(x) * 2], ['x'], ['y'])\n"
        f"g = compile_function(f, build_dir={str(tmp_path)!r})\n"
        "print(g.is_a('SXFunction'), float(g(0.5)))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    is_vm, value = result.stdout.split()
    assert is_vm == "False" and float(value) == pytest.approx(2 * np.sin(0.5))
    assert library.read_bytes() != data[: len(data) // 2]
    _assert_manifest_matches(_entry(tmp_path))


def test_size_check_runs_before_any_load(tmp_path, monkeypatch):
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    library = _entry(tmp_path) / "libtiny.so"
    data = library.read_bytes()
    _replace_bytes(library, data[: len(data) // 2])
    loaded = []
    real_external = ca.external
    monkeypatch.setattr(
        codegen.ca, "external", lambda n, p: loaded.append(Path(p)) or real_external(n, p)
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _assert_compiled(codegen.compile_function(_tiny(), build_dir=tmp_path))
    assert loaded and all(p.name != "libtiny.so" for p in loaded[:-1])
    assert loaded[-1] == library.resolve(), "only the rebuilt, re-hashed library is loaded"


# -- row 2: garbage library ----------------------------------------------------------------


@pytest.mark.parametrize("same_size", [True, False])
def test_garbage_library_is_recompiled(tmp_path, same_size):
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    library = _entry(tmp_path) / "libtiny.so"
    size = library.stat().st_size
    _replace_bytes(library, os.urandom(size if same_size else 100))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _assert_compiled(codegen.compile_function(_tiny(), build_dir=tmp_path))
    _assert_manifest_matches(_entry(tmp_path))


@pytest.mark.parametrize("damage", ["deleted", "garbage", "old format", "other key"])
def test_missing_or_corrupt_manifest_is_recompiled(tmp_path, damage):
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    manifest_path = _entry(tmp_path) / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    if damage == "deleted":
        manifest_path.unlink()
    elif damage == "garbage":
        manifest_path.write_bytes(b"\x00{not json")
    elif damage == "old format":
        del manifest["library_size"], manifest["library_sha256"]
        manifest_path.write_text(json.dumps(manifest))
    else:
        manifest["key_sha256"] = "0" * 64
        manifest_path.write_text(json.dumps(manifest))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _assert_compiled(codegen.compile_function(_tiny(), build_dir=tmp_path))
    _assert_manifest_matches(_entry(tmp_path))


def test_failed_recompile_falls_back_to_vm_with_one_warning(tmp_path, fake_cc):
    # A compiler that works while the marker file exists, and then writes nothing.
    marker = tmp_path / "works"
    marker.touch()
    fake_cc(f'if [ -e "{marker}" ]; then exec cc "$@"; fi\nexit 0\n')
    build = tmp_path / "cache"
    _assert_compiled(codegen.compile_function(_tiny(), build_dir=build))
    library = _entry(build) / "libtiny.so"
    _replace_bytes(library, b"garbage" * 10)
    marker.unlink()
    f = _tiny()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        g = codegen.compile_function(f, build_dir=build)
    assert g is f
    assert len(caught) == 1
    message = str(caught[0].message)
    assert str(library) in message and "virtual machine" in message
    assert "manifest" in message and "empty file" in message, "both reasons are named"
    folder = _entry(build)
    assert not (folder / "libtiny.so").exists() and not (folder / "manifest.json").exists()
    assert not _temporaries(folder)


# -- row 3: a compiler that exits 0 and writes nothing -------------------------------------


@pytest.mark.parametrize(
    ("body", "reason"),
    [
        ("exit 0\n", "empty file"),
        (
            'for a; do [ "$prev" = "-o" ] && echo garbage > "$a"; prev=$a; done\nexit 0\n',
            "not a shared library",
        ),
    ],
    ids=["writes nothing", "writes garbage"],
)
def test_lying_compiler_gives_vm_fallback_and_caches_nothing(tmp_path, fake_cc, body, reason):
    fake_cc(body)
    build = tmp_path / "cache"
    f = _tiny()
    with pytest.warns(RuntimeWarning, match=reason) as record:
        g = codegen.compile_function(f, build_dir=build)
    assert g is f
    assert len(record) == 1 and "libtiny.so" in str(record[0].message)
    folder = _entry(build)
    assert not (folder / "libtiny.so").exists()
    assert not (folder / "manifest.json").exists()
    assert not _temporaries(folder)


# -- row 4: killed mid-compile -------------------------------------------------------------


def test_stale_temporaries_are_removed_by_the_next_compile(tmp_path):
    codegen.compile_function(_tiny("other"), build_dir=tmp_path)
    folder = _entry(tmp_path, "other")
    old = time.time() - codegen.STALE_TEMP_SECONDS - 60
    stale = [
        folder / ".libother.so.abc123.tmp",  # this module's pattern
        folder / ".libother.k9x2q1.so",  # the pattern of releases before the .tmp suffix
        folder / ".manifest.json.z8y7",
    ]
    for path in stale:
        path.write_bytes(b"\x7fELF half")
        os.utime(path, (old, old))
    fresh = folder / ".libother.so.fresh1.tmp"  # perhaps another process compiling now
    fresh.write_bytes(b"")
    unrelated = folder / ".keep-me"
    unrelated.write_bytes(b"")
    os.utime(unrelated, (old, old))
    codegen.compile_function(_tiny(), build_dir=tmp_path)  # any compile into this cache
    assert not any(p.exists() for p in stale)
    assert fresh.exists() and unrelated.exists()


def test_cached_hit_does_not_sweep(tmp_path):
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    stale = _entry(tmp_path) / ".libtiny.so.abc123.tmp"
    stale.write_bytes(b"")
    old = time.time() - codegen.STALE_TEMP_SECONDS - 60
    os.utime(stale, (old, old))
    codegen.compile_function(_tiny(), build_dir=tmp_path)
    assert stale.exists(), "a cache hit writes nothing"


def test_compiler_error_leaves_no_temporaries(tmp_path):
    with pytest.raises(codegen.CompilerError):
        codegen.compile_function(_tiny(), build_dir=tmp_path, flags=("--no-such-flag-xyz",))
    assert not _temporaries(_entry(tmp_path))


# -- row 5: a read-only cache folder -------------------------------------------------------


@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    """Point ``tempfile.gettempdir()`` (and so the fallback cache) into ``tmp_path``."""
    tmp = tmp_path / "systmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.setattr(codegen, "_warned_fallback", set())
    return tmp


def _check_fallback(build: Path, private_tmp: Path, compile_call) -> None:
    fallback = codegen.fallback_build_dir()
    assert fallback.parent == private_tmp
    with pytest.warns(RuntimeWarning, match="not writable") as record:
        g = compile_call()
    _assert_compiled(g)
    assert len(record) == 1
    message = str(record[0].message)
    assert str(build) in message and str(fallback) in message
    _assert_manifest_matches(_entry(fallback))
    assert fallback.stat().st_mode & 0o777 == 0o700
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per process; the fallback is a cache hit
        _assert_compiled(compile_call())


def test_unwritable_cache_under_a_regular_file_uses_the_fallback(tmp_path, private_tmp):
    # Unwritable even for root, who ignores permission bits (CI runs as root).
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    build = blocker / "cache"
    _check_fallback(build, private_tmp, lambda: codegen.compile_function(_tiny(), build_dir=build))


@pytest.mark.skipif(
    hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores permission bits"
)
def test_read_only_build_dir_from_environment_uses_the_fallback(tmp_path, private_tmp, monkeypatch):
    build = tmp_path / "ro"
    build.mkdir()
    build.chmod(0o555)
    monkeypatch.setenv("IT2RRR_BUILD_DIR", str(build))
    try:
        _check_fallback(build / "codegen", private_tmp, lambda: codegen.compile_function(_tiny()))
    finally:
        build.chmod(0o755)


@pytest.mark.skipif(
    hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores permission bits"
)
def test_read_only_cache_with_a_valid_entry_is_used_without_warning(tmp_path):
    build = tmp_path / "cache"
    codegen.compile_function(_tiny(), build_dir=build)
    folders = [build, _entry(build)]
    for folder in folders:
        folder.chmod(0o555)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            _assert_compiled(codegen.compile_function(_tiny(), build_dir=build))
    finally:
        for folder in folders:
            folder.chmod(0o755)


def test_unusable_fallback_too_gives_vm_with_a_warning(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setattr(codegen, "fallback_build_dir", lambda: blocker / "tmp" / "fallback")
    f = _tiny()
    with pytest.warns(RuntimeWarning, match="neither is the fallback") as record:
        g = codegen.compile_function(f, build_dir=blocker / "cache")
    assert g is f and len(record) == 1
    assert str(blocker / "cache") in str(record[0].message)


def test_fallback_writable_by_others_is_refused(tmp_path, private_tmp):
    fallback = codegen.fallback_build_dir()
    fallback.mkdir()
    fallback.chmod(0o777)
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    f = _tiny()
    with pytest.warns(RuntimeWarning, match="other users can write"):
        assert codegen.compile_function(f, build_dir=blocker / "cache") is f
    assert not list(fallback.iterdir())
