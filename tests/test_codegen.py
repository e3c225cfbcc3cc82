"""The compile cache: content-keyed, atomic, with a virtual-machine fallback."""

import casadi as ca
import numpy as np
import pytest

from model import codegen


def _poly(name: str = "poly", power: int = 3) -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function(
        name, [x], [ca.vertcat(x[0] ** power + ca.sin(x[1]), x[0] * x[1])], ["x"], ["y"]
    )


def test_compiled_equals_virtual_machine(tmp_path):
    f = _poly()
    g = codegen.compile_function(f, build_dir=tmp_path)
    assert g.name_in() == f.name_in() and g.name_out() == f.name_out()
    rng = np.random.default_rng(0)
    for x in rng.normal(size=(20, 2)):
        np.testing.assert_allclose(np.asarray(g(x)), np.asarray(f(x)), rtol=1e-14, atol=1e-14)


def test_second_compile_hits_cache_and_changed_function_does_not(tmp_path):
    codegen.compile_function(_poly(), build_dir=tmp_path)
    (folder,) = list(tmp_path.iterdir())
    stamp = (folder / "libpoly.so").stat().st_mtime_ns
    codegen.compile_function(_poly(), build_dir=tmp_path)
    assert (folder / "libpoly.so").stat().st_mtime_ns == stamp
    assert len(list(tmp_path.iterdir())) == 1
    codegen.compile_function(_poly(power=4), build_dir=tmp_path)
    assert len(list(tmp_path.iterdir())) == 2
    manifest = (folder / "manifest.json").read_text()
    assert '"casadi"' in manifest and '"compiler"' in manifest
    assert not [p for p in folder.iterdir() if p.name.startswith(".")], (
        "temporary files left behind"
    )


def test_falls_back_to_virtual_machine_without_compiler(tmp_path, monkeypatch):
    monkeypatch.setattr(codegen, "find_compiler", lambda: None)
    monkeypatch.setattr(codegen, "_warned_no_compiler", False)
    f = _poly()
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        g = codegen.compile_function(f, build_dir=tmp_path)
    assert g is f
    assert not list(tmp_path.iterdir())


def test_compiler_failure_is_reported(tmp_path):
    with pytest.raises(codegen.CompilerError, match="failed"):
        codegen.compile_function(_poly(), build_dir=tmp_path, flags=("--no-such-flag-xyz",))


def test_rejects_non_function():
    with pytest.raises(TypeError, match="casadi.Function"):
        codegen.compile_function("not a function")


def test_flags_are_in_the_manifest_and_the_key(tmp_path):
    import json

    codegen.compile_function(_poly(), build_dir=tmp_path)
    codegen.compile_function(_poly(), build_dir=tmp_path, flags=("-O2",))
    manifests = [json.loads((f / "manifest.json").read_text()) for f in tmp_path.iterdir()]
    assert len(manifests) == 2, "other flags, other cache entry"
    flags = sorted(m["flags"][0] for m in manifests)
    assert flags == ["-O2", "-O3"] and all("-fPIC" in m["flags"] for m in manifests)
    assert all(m["native_target"] is None for m in manifests)


def test_native_flags_record_the_target_or_fall_back(tmp_path):
    import json

    g = codegen.compile_function(_poly(), build_dir=tmp_path, flags=codegen.NATIVE_FLAGS)
    (folder,) = list(tmp_path.iterdir())
    manifest = json.loads((folder / "manifest.json").read_text())
    if manifest["native_target"] is not None:
        assert "-march=native" in manifest["flags"]
    else:
        assert "-march=native" not in manifest["flags"]
    np.testing.assert_allclose(np.asarray(g([0.5, 0.2])), np.asarray(_poly()([0.5, 0.2])))
