"""The vendored libm (model/portable_math/): its accuracy, its isolation from glibc, and the
acceptance test: a rollout, its inputs and a short tuning give the same bits under another
CPU's dispatch of glibc's libm and numpy."""

import ctypes
import ctypes.util
import json
import math
import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import model.codegen as codegen
from model import portable_math
from model.codegen import compile_function, find_compiler
from sso._core import portable_exp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # benchmarks/ is not an installed package
from benchmarks import cpu_fingerprint as fp  # noqa: E402

needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
N_ARGUMENTS = 100_000
# glibc's tanh goes through its own expm1 and is itself up to 3 ulp apart between its FMA
# and SSE2 variants (docs/guide/reproducibility.md); every other function is within 1 ulp.
ULP_TOLERANCE = {"tanh": 3}


def _arguments(name: str, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Seeded arguments over each function's domain, wide enough to reach every branch."""
    n = N_ARGUMENTS
    scale = 10.0 ** rng.uniform(-8, 3, n)  # tiny to large magnitudes
    if name in ("asin", "acos"):
        return (rng.uniform(-1.0, 1.0, n),)
    if name == "log":
        return (np.exp(rng.uniform(-700.0, 700.0, n)),)
    if name == "log1p":
        return (np.expm1(rng.uniform(-30.0, 700.0, n)),)
    if name in ("exp", "expm1"):
        return (rng.uniform(-740.0, 705.0, n),)
    if name in ("sinh", "cosh"):
        return (rng.uniform(-700.0, 700.0, n),)
    if name == "tanh":
        return (rng.uniform(-20.0, 20.0, n),)
    if name == "atan2":
        return (rng.standard_normal(n) * scale, rng.standard_normal(n) * scale[::-1])
    if name == "pow":
        return (np.exp(rng.uniform(-5.0, 5.0, n)), rng.uniform(-50.0, 50.0, n))
    return (rng.choice([-1.0, 1.0], n) * scale,)  # sin, cos, tan, atan


def _glibc(name: str, *args: np.ndarray) -> np.ndarray:
    """Python's math module: one call of the C library's libm per argument."""
    function = getattr(math, name)
    return np.array([function(*xs) for xs in zip(*(a.tolist() for a in args), strict=True)])


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance in units in the last place of finite float64 values of the same sign."""
    return np.abs(a.view(np.int64) - b.view(np.int64))


@needs_cc
@pytest.mark.parametrize("name", portable_math.UNARY + portable_math.BINARY)
def test_the_vendored_function_agrees_with_glibc_within_an_ulp(name):
    rng = np.random.default_rng([20261224, len(name), ord(name[0])])
    args = _arguments(name, rng)
    ours, theirs = portable_math.apply(name, *args), _glibc(name, *args)
    assert np.all(np.isfinite(ours)) and np.array_equal(np.signbit(ours), np.signbit(theirs))
    distance = _ulps(ours, theirs)
    assert distance.max() <= ULP_TOLERANCE.get(name, 1), (name, int(distance.max()))
    # Not glibc under another name: musl's own rounding shows on some arguments.
    if name not in ("log", "log1p"):  # both libraries carry ARM's log: equal everywhere
        assert np.count_nonzero(distance) > 0


SPECIAL = [0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, -5e-324, 2.2250738585072014e-308]


def _libm() -> ctypes.CDLL:
    """glibc's libm itself, whose functions return inf/NaN where Python's math raises."""
    return ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")


@needs_cc
@pytest.mark.skipif(not ctypes.util.find_library("m"), reason="no C libm to load")
@pytest.mark.parametrize("name", portable_math.UNARY + portable_math.BINARY)
def test_special_values_give_exactly_glibcs_results(name):
    function = getattr(_libm(), name)
    arity = 2 if name in portable_math.BINARY else 1
    function.restype, function.argtypes = ctypes.c_double, [ctypes.c_double] * arity
    # Pairs of the IEEE specials alone: atan2 of two subnormals is an ulp apart, not special.
    values = SPECIAL if arity == 1 else SPECIAL[:5]
    grid = np.array(np.meshgrid(*[values] * arity)).reshape(arity, -1)
    with np.errstate(all="ignore"):
        ours = portable_math.apply(name, *grid)
    theirs = np.array([function(*xs) for xs in zip(*grid.tolist(), strict=True)])
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(theirs))
    same = ~np.isnan(ours)
    # Bit for bit, the sign of a zero included.
    np.testing.assert_array_equal(ours[same].view(np.int64), theirs[same].view(np.int64))


@needs_cc
def test_huge_sine_and_cosine_arguments_are_reduced_exactly():
    x = np.array([1e22, -1e22, 2.0**1000, 1e300, 1.7976931348623157e308, -1e200, 2.0**60])
    for name in ("sin", "cos"):
        np.testing.assert_array_equal(portable_math.apply(name, x), _glibc(name, x))


def test_ssos_exp_agrees_with_glibc_within_an_ulp_and_exactly_on_special_values():
    rng = np.random.default_rng(2013)
    x = np.concatenate([rng.uniform(-745.0, 709.0, N_ARGUMENTS), rng.uniform(-1.0, 1.0, 1000)])
    distance = _ulps(portable_exp(x), _glibc("exp", x))
    assert distance.max() <= 1 and np.count_nonzero(distance) > 0
    special = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 1e-300, -1e-300, 710.0])
    special = np.concatenate([special, [-746.0, 709.78, -745.1, -708.5, -1e4]])
    theirs = np.array([_glibc_special("exp", v) for v in special.tolist()])
    ours = portable_exp(special)
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(theirs))
    same = ~np.isnan(ours)
    np.testing.assert_array_equal(ours[same].view(np.int64), theirs[same].view(np.int64))


def _glibc_special(name: str, *xs: float) -> float:
    function = getattr(_libm(), name)
    function.restype, function.argtypes = ctypes.c_double, [ctypes.c_double] * len(xs)
    return function(*xs)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 dispatch names")
def test_ssos_exp_takes_the_same_path_under_every_numpy_dispatch():
    code = (
        "import numpy as np, hashlib; from sso._core import portable_exp; "
        "x = -np.random.default_rng(1).uniform(0, 40, 200000); "
        "print(hashlib.sha256(portable_exp(x).tobytes()).hexdigest(), "
        "hashlib.sha256(np.exp(x).tobytes()).hexdigest())"
    )
    runs = []
    for disabled in ("", "AVX512_ICL", "X86_V4 AVX512_ICL", "X86_V3 X86_V4 AVX512_ICL"):
        env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
        env |= {"NPY_DISABLE_CPU_FEATURES": disabled} if disabled else {}
        run = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env
        )
        assert run.returncode == 0, run.stderr
        runs.append(run.stdout.split())
    assert len({ours for ours, _ in runs}) == 1, runs
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file() and "avx512f" in cpuinfo.read_text():  # numpy's own exp changes
        assert len({theirs for _, theirs in runs}) > 1, runs


def test_apply_names_the_unknown_function_and_the_wrong_argument_count():
    with pytest.raises(ValueError, match=r"no function 'sqrt'.*sin, cos"):
        portable_math.apply("sqrt", [1.0])
    with pytest.raises(ValueError, match=r"atan2 takes 2 argument\(s\), got 1"):
        portable_math.apply("atan2", [1.0])


@needs_cc
def test_apply_broadcasts_and_keeps_the_shape():
    y = portable_math.apply("atan2", np.ones((2, 1)), np.array([1.0, -1.0, 0.0]))
    assert y.shape == (2, 3) and y.dtype == np.float64
    np.testing.assert_array_equal(y[0], y[1])
    assert portable_math.sin(np.zeros((4, 5))).shape == (4, 5)


def test_without_a_compiler_it_raises_or_falls_back_with_a_warning(monkeypatch):
    monkeypatch.setattr(portable_math, "find_compiler", lambda: None)
    monkeypatch.setattr(portable_math, "_warned_fallback", set())
    portable_math._library.cache_clear()
    try:
        with pytest.raises(RuntimeError, match="needs a C compiler"):
            portable_math.exp([0.0, 1.0])
        with pytest.warns(RuntimeWarning, match="exp falls back to"):
            y = portable_math.exp(np.array([0.0, 1.0]), fallback=np.exp)
        np.testing.assert_array_equal(y, np.exp([0.0, 1.0]))
    finally:
        portable_math._library.cache_clear()


@needs_cc
def test_the_array_library_is_compiled_once_into_the_cache(tmp_path):
    code = "from model import portable_math; print(portable_math.cos([0.0])[0])"
    env = os.environ | {"IT2RRR_BUILD_DIR": str(tmp_path)}
    stamps = []
    for _ in range(2):
        run = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env
        )
        assert run.returncode == 0 and run.stdout.strip() == "1.0", run.stderr
        (library,) = (tmp_path / "codegen").glob("portable_math_arrays_*/*.so")
        manifest = json.loads((library.parent / "manifest.json").read_text())
        assert manifest["library_size"] == library.stat().st_size
        stamps.append(library.stat().st_mtime_ns)
    assert stamps[0] == stamps[1]  # the second process loaded the first's library


def _libm_function(name: str = "libm_user") -> ca.Function:
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    outputs = [ca.sin(x), ca.cos(x), ca.sin(x) * ca.cos(x), ca.atan2(y, x), ca.acos(y / 4)]
    outputs += [ca.tanh(x), ca.exp(y), ca.log(ca.fabs(x) + 1), ca.fabs(x) ** y, ca.tan(x)]
    outputs += [ca.asin(y / 4), ca.atan(x), ca.sqrt(ca.fabs(y))]
    return ca.Function(name, [x, y], [ca.vertcat(*outputs)], ["x", "y"], ["f"])


@needs_cc
@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm")
def test_a_compiled_library_imports_no_vendored_function_from_glibc(tmp_path):
    compile_function(_libm_function(), build_dir=tmp_path)
    (library,) = tmp_path.glob("libm_user_*/liblibm_user.so")
    undefined = subprocess.run(
        ["nm", "-D", "--undefined-only", str(library)], capture_output=True, text=True, check=True
    ).stdout.split()
    imported = {s.split("@")[0] for s in undefined}
    vendored = set(portable_math.UNARY + portable_math.BINARY) | {"sincos"}
    assert not imported & vendored, sorted(imported & vendored)
    # The vendored names are hidden: nothing outside the library can interpose on them.
    exported = subprocess.run(
        ["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True
    ).stdout
    assert "it2rrr_" not in exported and "libm_user" in exported


@needs_cc
def test_the_compiled_results_equal_the_vendored_functions_bit_for_bit(tmp_path):
    rng = np.random.default_rng(7)
    x, y = rng.uniform(-3.0, 3.0, 500), rng.uniform(-3.0, 3.0, 500)
    compiled = compile_function(_libm_function("libm_bits"), build_dir=tmp_path)
    f = np.asarray(compiled.map(x.size)(x, y))
    pm = portable_math.apply
    np.testing.assert_array_equal(f[0], pm("sin", x))
    np.testing.assert_array_equal(f[1], pm("cos", x))
    np.testing.assert_array_equal(f[2], pm("sin", x) * pm("cos", x))
    np.testing.assert_array_equal(f[3], pm("atan2", y, x))
    np.testing.assert_array_equal(f[4], pm("acos", y / 4))
    np.testing.assert_array_equal(f[5], pm("tanh", x))
    np.testing.assert_array_equal(f[6], pm("exp", y))
    np.testing.assert_array_equal(f[8], pm("pow", np.abs(x), y))
    # ... and glibc's (CasADi's virtual machine) to an ulp or so: the same functions.
    vm = np.asarray(_libm_function("libm_bits").map(x.size)(x, y))
    np.testing.assert_allclose(f, vm, rtol=1e-15, atol=1e-15)


@needs_cc
def test_an_edit_of_the_vendored_sources_rebuilds_the_library(tmp_path, monkeypatch):
    compile_function(_libm_function("libm_key"), build_dir=tmp_path)
    assert len(list(tmp_path.glob("libm_key_*"))) == 1
    monkeypatch.setattr(codegen, "portable_math_digest", lambda: "0" * 64)
    compile_function(_libm_function("libm_key"), build_dir=tmp_path)
    assert len(list(tmp_path.glob("libm_key_*"))) == 2


@needs_cc
def test_the_vendored_objects_are_built_once_and_rebuilt_when_gone():
    from model.codegen_compiler import portable_math_objects

    cc = find_compiler()
    objects = portable_math_objects(*cc)
    if shutil.which("ar") is not None:
        (archive,) = objects
        members = subprocess.run(["ar", "t", str(archive)], capture_output=True, text=True)
        names = set(members.stdout.split())
    else:
        names = {p.name for p in objects}
    assert names >= {"sin.o", "__rem_pio2_large.o", "exp_data.o"}
    assert portable_math_objects(*cc) is objects  # the same build, not a second one
    objects[0].unlink()  # a temporary-file cleaner
    again = portable_math_objects(*cc)
    assert again is not objects and all(p.is_file() for p in again)


# The rollout's numeric inputs, now evaluated by compiled Functions.


def _described(name: str):
    from model.builder import build_robot
    from model.description import load_robot

    return build_robot(load_robot(name))


def _circle(robot, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``t`` (n,), ``p_d`` and ``v_d`` (n, n_ee): a 2 mm circle about the description's start."""
    trajectory = robot.description.trajectory
    start = np.array([*trajectory.start, *(() if trajectory.phi is None else (trajectory.phi,))])
    t = np.linspace(0.0, 1.0, n)
    w = 2.0 * np.pi
    p_d = np.tile(start, (n, 1))
    v_d = np.zeros_like(p_d)
    p_d[:, 0] += 2e-3 * np.cos(w * t)
    p_d[:, 1] += 2e-3 * np.sin(w * t)
    v_d[:, 0], v_d[:, 1] = -2e-3 * w * np.sin(w * t), 2e-3 * w * np.cos(w * t)
    return t, p_d, v_d


@needs_cc
@pytest.mark.parametrize("name", ["paper_3rrr", "five_bar", "3rpr", "3rrr_platform"])
def test_the_inputs_take_their_sizes_from_the_robot_and_equal_the_virtual_machine(name):
    from model.closed_loop import LoopSettings
    from model.closed_loop_inputs import MAP_CHUNK, desired_joints, initial_state
    from model.conditions import Drive, Sensors

    robot = _described(name)
    n_act, n_ee = robot.actuated_coordinates.size1_out(0), robot.actuated_coordinates.size1_in(0)
    n = MAP_CHUNK + 300  # two calls, the second padded
    t, p_d, v_d = _circle(robot, n)
    theta, dtheta = desired_joints(robot, t, p_d, v_d)
    assert theta.shape == dtheta.shape == (n, n_act)
    # The same Functions on CasADi's virtual machine (glibc's libm): equal to an ulp or so.
    s_vm = np.asarray(robot.actuated_coordinates.map(n)(p_d.T)).T
    np.testing.assert_allclose(theta, s_vm, rtol=1e-14, atol=1e-15)
    j_vm = np.asarray(robot.jacobians.map(n)(p_d.T)[0]).reshape(n_act, n, n_ee)
    np.testing.assert_allclose(dtheta, np.einsum("ikj,kj->ki", j_vm, v_d), rtol=1e-12, atol=1e-15)
    # A differenced, filtered rate and a delayed command: three memories of n_act each.
    settings = LoopSettings(
        sensors=Sensors(
            velocity="difference", velocity_cutoff=200.0, encoder_counts=4096, noise_std=1e-5
        ),
        drive=Drive(delay_periods=1),
    )
    noise = np.full(n_act, 1e-5)
    x0 = initial_state(robot, settings, p_d[0], noise)
    assert x0.shape == (2 * n_ee + settings.loop_state_count(n_act),)
    np.testing.assert_array_equal(x0[:n_ee], p_d[0])
    np.testing.assert_array_equal(x0[n_ee : 2 * n_ee], 0.0)
    np.testing.assert_array_equal(x0[2 * n_ee + n_act :], 0.0)
    # The first measurement: whole encoder counts (the linear scale's on a prismatic joint).
    kinds = robot.actuated_kinds
    scale = robot.description.prismatic_drive.scale_resolution if "P" in kinds else None
    counts = np.array([settings.sensors.resolution if k == "R" else scale for k in kinds])
    measured = counts * np.floor((s_vm[0] + noise) / counts + 0.5)
    np.testing.assert_allclose(x0[2 * n_ee : 2 * n_ee + n_act], measured, rtol=1e-15, atol=0)


@needs_cc
def test_the_desired_angles_close_every_chain_and_their_rates_follow_the_path():
    # An independent numeric check on the paper's robot: each elbow A_i + L_a (cos, sin) of
    # the desired angle lies L_b from the desired point, and the rates match the angles'
    # central differences.
    from model import Robot3RRR
    from model.closed_loop_inputs import desired_joints

    robot = Robot3RRR()
    params = robot.params
    t, p_d, v_d = _circle(_described("paper_3rrr"), 4001)
    theta, dtheta = desired_joints(robot, t, p_d, v_d)
    for i in range(3):
        elbow = params.base_array[i] + params.active_link_length * np.column_stack(
            [np.cos(theta[:, i]), np.sin(theta[:, i])]
        )
        distance = np.linalg.norm(p_d - elbow, axis=1)
        np.testing.assert_allclose(distance, params.passive_link_length, rtol=0, atol=1e-12)
    h = t[1] - t[0]
    central = (theta[2:] - theta[:-2]) / (2.0 * h)
    np.testing.assert_allclose(dtheta[1:-1], central, rtol=0, atol=1e-6 * np.abs(dtheta).max())


def test_desired_joints_refuses_a_path_of_the_wrong_width():
    from model import Robot3RRR
    from model.closed_loop_inputs import desired_joints

    with pytest.raises(ValueError, match=r"p_d must have shape \(N >= 1, 2\).*got \(5, 3\)"):
        desired_joints(Robot3RRR(), np.zeros(5), np.zeros((5, 3)), np.zeros((5, 3)))


# The acceptance test: another CPU's dispatch emulated on this one.
EMULATED = {
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA",  # glibc's SSE2 libm, as without FMA
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL",  # numpy's baseline loops
}


def _glibc_version() -> tuple[int, ...]:
    try:
        text = os.confstr("CS_GNU_LIBC_VERSION") or ""
    except (AttributeError, ValueError, OSError):
        return ()
    parts = text.split()
    if len(parts) != 2 or parts[0] != "glibc":
        return ()
    return tuple(int(v) for v in parts[1].split(".")[:2])


def _fingerprint(environment: dict[str, str]) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in EMULATED} | environment
    run = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "cpu_fingerprint.py"), "--json",
         "--probe-size", "2000"],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=900,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


@needs_cc
@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="not x86-64")
@pytest.mark.skipif(
    not (2, 33) <= _glibc_version(), reason="glibc < 2.33 (or not glibc): no hwcaps tunables"
)
def test_another_cpus_dispatch_gives_the_same_rollouts_inputs_and_tuning():
    here, there = _fingerprint({}), _fingerprint(EMULATED)
    flags = here["machine"]["cpu_flags"]
    if flags.get("fma") and flags.get("avx2"):
        # The emulation took effect: glibc's libm itself gives other bits ...
        assert here["probes"]["math.sin"] != there["probes"]["math.sin"]
    # ... the vendored one does not, and every stage made with it agrees (CasADi's virtual
    # machine, fp.VM_STAGES, calls glibc's libm through libcasadi and may differ).
    for name in ("portable.sin", "portable.cos", "portable.atan2", "portable.acos", "sso.exp"):
        assert here["probes"][name] == there["probes"][name]
    for configuration, entry in here["configurations"].items():
        other = there["configurations"][configuration]["stages"]
        differ = [s for s in fp.STAGES if s not in fp.VM_STAGES and entry["stages"][s] != other[s]]
        assert differ == [], (configuration, differ)
