"""Compiled C (casadi.external) = CasADi VM = exported standalone C."""

import ctypes
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from fuzzy import IT2Controller, T1Controller
from fuzzy.export import standalone_c
from model.codegen import compile_function

CC = shutil.which("cc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc) on PATH")

T1 = T1Controller()
IT2 = IT2Controller()


def _inputs(seed, n=300):
    rng = np.random.default_rng(seed)
    e, de = rng.uniform(-1.5, 1.5, (2, n))
    e[:4] = [0.0, 1.0, -7.0, np.inf]
    de[:4] = [0.0, -1.0, 0.25, 0.5]
    return e, de


def _eval(f, n, *args):
    out = f.map(n)(*[np.atleast_2d(a) for a in args])
    out = out if isinstance(out, tuple | list) else (out,)
    return [np.asarray(o).ravel() for o in out]


@pytest.mark.parametrize(
    "controller",
    [T1, IT2, IT2Controller(n_points=51)],
    ids=["t1", "it2", "it2_k51"],
)
def test_compiled_c_equals_vm(controller):
    e, de = _inputs(0)
    n = len(e)
    compiled = compile_function(controller.function)
    vm = _eval(controller.function, n, e, de)
    cc = _eval(compiled, n, e, de)
    for a, b in zip(vm, cc, strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    # The compiled C matches the controller's own numpy evaluation.
    for a, b in zip(controller.evaluate(e, de), cc, strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    nan = compiled(np.nan, 0.2)
    assert np.isnan(float(nan if not isinstance(nan, tuple) else nan[0]))
    pd = compile_function(controller.pd_function)
    k = np.array([[2.0, 0.5, -3.0]]).T
    np.testing.assert_allclose(
        _eval(pd, n, e, de, *[np.full(n, v) for v in k.ravel()])[0],
        _eval(controller.pd_function, n, e, de, *[np.full(n, v) for v in k.ravel()])[0],
        rtol=0,
        atol=1e-12,
    )


def _build(tmp_path, controller, name, gains):
    c_path, h_path = controller.export_c(tmp_path, name, gains=gains)
    assert c_path.name == f"{name}.c" and h_path.name == f"{name}.h"
    src = c_path.read_text()
    assert "casadi.h" not in src and "malloc" not in src
    assert f"{name}(" in h_path.read_text()
    # Plain C99, warnings are errors, object only: the header alone is the interface.
    strict = subprocess.run(
        [
            CC,
            "-c",
            "-std=c99",
            "-Wall",
            "-pedantic",
            "-Werror",
            str(c_path),
            "-o",
            str(tmp_path / f"{name}.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert strict.returncode == 0, strict.stderr
    so = tmp_path / f"lib{name}.so"
    subprocess.run(
        [CC, "-std=c99", "-O2", "-shared", "-fPIC", str(c_path), "-o", str(so), "-lm"], check=True
    )
    fn = getattr(ctypes.CDLL(str(so)), name)
    fn.restype = ctypes.c_double
    return fn


@pytest.mark.parametrize("gains", [None, (2.5, 0.4, -1.7)], ids=["gain_args", "baked"])
def test_exported_t1_equals_python(tmp_path, gains):
    fn = _build(tmp_path, T1, "t1_ctl", gains)
    e, de = _inputs(1)
    rng = np.random.default_rng(2)
    ks = rng.uniform(-3, 3, (len(e), 3)) if gains is None else np.tile(gains, (len(e), 1))
    for a, b, (k_p, k_d, k_o) in zip(e, de, ks, strict=True):
        args = [a, b] if gains is not None else [a, b, k_p, k_d, k_o]
        got = fn(*map(ctypes.c_double, args))
        want = float(T1.pd_function(a, b, k_p, k_d, k_o))
        assert abs(got - want) <= 1e-12
    nan_args = [np.nan, 0.1] + ([] if gains is not None else [1.0, 1.0, 1.0])
    assert np.isnan(fn(*map(ctypes.c_double, nan_args)))


@pytest.mark.parametrize("gains", [None, (1.5, 0.3, 2.0)], ids=["gain_args", "baked"])
def test_exported_it2_equals_python(tmp_path, gains):
    fn = _build(tmp_path, IT2, "it2_ctl", gains)
    e, de = _inputs(3)
    rng = np.random.default_rng(4)
    ks = rng.uniform(-3, 3, (len(e), 3)) if gains is None else np.tile(gains, (len(e), 1))
    y_l, y_r = ctypes.c_double(), ctypes.c_double()
    for a, b, (k_p, k_d, k_o) in zip(e, de, ks, strict=True):
        args = [a, b] if gains is not None else [a, b, k_p, k_d, k_o]
        got = fn(*map(ctypes.c_double, args), ctypes.byref(y_l), ctypes.byref(y_r))
        want = float(IT2.pd_function(a, b, k_p, k_d, k_o))
        _, wl, wr = (float(v) for v in IT2.function(k_p * a, k_d * b))
        assert abs(got - want) <= 1e-12
        assert abs(y_l.value - wl) <= 1e-12 and abs(y_r.value - wr) <= 1e-12
    # NULL interval pointers are allowed.
    args = [0.3, -0.2] + ([] if gains is not None else [1.0, 1.0, 1.0])
    assert fn(*map(ctypes.c_double, args), None, None) == pytest.approx(
        float(IT2.pd_function(0.3, -0.2, *(gains or (1.0, 1.0, 1.0)))), abs=1e-12
    )


def test_export_rejects_bad_names_and_gains(tmp_path):
    with pytest.raises(ValueError, match="C identifier"):
        T1.export_c(tmp_path, "3abc")
    with pytest.raises(ValueError, match="three finite numbers"):
        T1.export_c(tmp_path, "ok", gains=(1.0, 2.0))


def _small_function(kind):
    sym = ca.SX.sym if kind == "sx" else ca.MX.sym
    s, v, m = sym("s"), sym("v", 3), sym("m", 2, 2)
    y = ca.vertcat(s * ca.sin(v[0]) + v[1] * v[2], ca.fmax(v[0], s) - ca.sqrt(v[2] ** 2 + 1))
    z = ca.mtimes(m, ca.vertcat(v[0], s)) + ca.exp(-s)
    return ca.Function(f"small_{kind}", [s, v, m], [y, z], ["s", "v", "m"], ["y", "z"])


@pytest.mark.parametrize("kind", ["sx", "mx"])
def test_standalone_c_compiles_strictly_and_reproduces_the_function(tmp_path, kind):
    function = _small_function(kind)
    source, header = standalone_c(function, "small", "y and z of a small test function.")
    prototype = (
        "int small(double s, const double v[3], const double m[4], double y[2], double z[2])"
    )
    assert f"{prototype};" in header and "#ifndef SMALL_H" in header
    assert "issue" not in source.lower() and "casadi.h" not in source and "malloc" not in source
    (tmp_path / "small.c").write_text(source)
    (tmp_path / "small.h").write_text(header)
    strict = subprocess.run(
        [
            CC,
            "-c",
            "-std=c99",
            "-Wall",
            "-pedantic",
            "-Werror",
            str(tmp_path / "small.c"),
            "-o",
            str(tmp_path / "small.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert strict.returncode == 0, strict.stderr
    so = tmp_path / "libsmall.so"
    subprocess.run(
        [
            CC,
            "-std=c99",
            "-O2",
            "-shared",
            "-fPIC",
            str(tmp_path / "small.c"),
            "-o",
            str(so),
            "-lm",
        ],
        check=True,
    )
    small = ctypes.CDLL(str(so)).small
    small.restype = ctypes.c_int
    vec = ctypes.c_double * 3
    mat, out = ctypes.c_double * 4, ctypes.c_double * 2
    rng = np.random.default_rng(5)
    for _ in range(50):
        s, v, m = rng.normal(), rng.normal(size=3), rng.normal(size=(2, 2))
        y, z = out(), out()
        status = small(ctypes.c_double(s), vec(*v), mat(*m.ravel(order="F")), y, z)
        want_y, want_z = (np.asarray(o).ravel() for o in function(s, v, m))
        assert status == 0
        np.testing.assert_allclose(np.array(y), want_y, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.array(z), want_z, rtol=0, atol=1e-12)


def test_standalone_c_rejects_unusable_names():
    x = ca.SX.sym("x")
    with pytest.raises(ValueError, match="C identifier"):
        standalone_c(ca.Function("f", [x], [x], ["x"], ["y"]), "int", "doc")
    with pytest.raises(ValueError, match="C identifier"):
        standalone_c(ca.Function("f", [x], [x], ["w"], ["y"]), "f_c", "doc")
    with pytest.raises(ValueError, match="distinct"):
        standalone_c(ca.Function("f", [x], [x], ["x"], ["f_c"]), "f_c", "doc")
    sparse = ca.SX.sym("d", ca.Sparsity.diag(2))
    with pytest.raises(ValueError, match="dense"):
        standalone_c(ca.Function("f", [sparse], [sparse], ["d"], ["y"]), "f_c", "doc")
