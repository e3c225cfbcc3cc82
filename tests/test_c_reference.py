"""The hand-written C reference of one IT2 call (benchmarks/c_reference) against the controller."""

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzy import IT2Controller
from fuzzy.fou import FOU_BOUNDS, controller_with_fou
from model.codegen import DEFAULT_FLAGS, compile_function, find_compiler

# benchmarks/ is not an installed package: importable from the checkout's root (as under
# `python -m pytest`, which `make test` runs) but not on sys.path under a bare `pytest`.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.c_reference import CReference, compile_command  # noqa: E402

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")

CONTROLLER = IT2Controller()
N_BATCH = 1_000  # the size benchmarks/bench_c_reference.py compiles its map for
# The C follows the graph's operations and summation order, so it agrees bit for bit; the
# tolerance the brief sets (1e-15, a few ulp of outputs in [-1, 1]) leaves room for a
# compiler that contracts a multiply-add differently.
ATOL = 1e-15


@pytest.fixture(scope="module")
def reference():
    return CReference(CONTROLLER)


@pytest.fixture(scope="module")
def compiled():
    return compile_function(CONTROLLER.function.map(N_BATCH))


def _special_inputs() -> np.ndarray:
    """Corners, saturation edges, set feet and peaks of both partitions, their neighbours."""
    s = CONTROLLER.settings.error
    knots = {0.0, 1.0, -1.0, 1.25, -1.25, 3.0, -3.0}
    for part in (s.upper_partition, s.lower_partition):
        for t in part.sets:
            knots.update((t.left, t.peak, t.right))
    knots = sorted(k for x in knots for k in (x, np.nextafter(x, -9.0), np.nextafter(x, 9.0)))
    e, de = np.meshgrid(knots, knots[::3])
    return np.stack([e.ravel(), de.ravel()])


def _compiled_outputs(compiled, e: np.ndarray, de: np.ndarray) -> np.ndarray:
    out = []
    for start in range(0, e.size, N_BATCH):
        a, b = np.zeros(N_BATCH), np.zeros(N_BATCH)
        chunk = slice(start, min(start + N_BATCH, e.size))
        n = chunk.stop - chunk.start
        a[:n], b[:n] = e[chunk], de[chunk]
        out.append(np.vstack([np.asarray(r).ravel() for r in compiled(a[None], b[None])])[:, :n])
    return np.hstack(out)


def test_built_with_the_projects_compiler_and_flags(tmp_path):
    command = compile_command(tmp_path / "x.c", tmp_path / "x.so")
    assert command[0] == find_compiler()[0]
    assert command[1 : 1 + len(DEFAULT_FLAGS)] == list(DEFAULT_FLAGS)
    assert "-shared" in command and "-fPIC" in command and command[-1] == "-lm"


def test_equals_the_compiled_controller_on_random_and_special_inputs(reference, compiled):
    rng = np.random.default_rng(3)
    random = rng.uniform(-1.5, 1.5, (2, 3 * N_BATCH))  # a third or so saturated
    e, de = np.hstack([random, _special_inputs()])
    ours = np.stack(reference(e, de))
    theirs = _compiled_outputs(compiled, e, de)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=ATOL)
    assert np.ptp(ours[0]) > 1.5  # the outputs span the universe: saturated inputs included
    assert np.any(np.abs(e) > 1) and np.any(np.abs(de) > 1)


@settings(max_examples=200, deadline=None)
@given(
    e=st.floats(-0.2, 0.2),
    de=st.floats(-2.0, 2.0),
    gains=st.tuples(st.floats(0.0, 50.0), st.floats(0.0, 50.0), st.floats(0.0, 50.0)),
)
def test_gain_scaled_call_equals_the_pd_function(reference, e, de, gains):
    # e in rad and de in rad/s times gains up to 50: scaled inputs up to +-10 and +-100,
    # mostly saturated, as in a rollout with large gains.
    k_p, k_d, k_o = gains
    ours = reference.pd(e, de, k_p, k_d, k_o)
    theirs = float(CONTROLLER.pd_function(e, de, k_p, k_d, k_o))
    assert abs(ours - theirs) <= ATOL * max(1.0, k_o)


@settings(max_examples=10, deadline=None)
@given(fou=st.tuples(*(st.floats(low, high) for low, high in FOU_BOUNDS)))
def test_any_fou_equals_that_controller(fou):
    controller = controller_with_fou(fou)
    e, de = np.random.default_rng(5).uniform(-1.2, 1.2, (2, 400))
    ours = np.stack(CReference(controller)(e, de))
    np.testing.assert_allclose(ours, np.stack(controller.evaluate(e, de)), rtol=0, atol=ATOL)


def test_nan_in_nan_out_and_infinities_saturate(reference):
    u, y_l, y_r = reference([np.nan, 0.3, np.inf, -np.inf], [0.1, np.nan, 0.2, -0.2])
    assert np.all(np.isnan(u[:2])) and np.all(np.isnan(y_l[:2])) and np.all(np.isnan(y_r[:2]))
    saturated = reference([1.0, -1.0], [0.2, -0.2])
    np.testing.assert_array_equal(u[2:], saturated[0])


def test_rejects_settings_it_is_not_compiled_for():
    with pytest.raises(ValueError, match="compiled for 7 sets and K = 101"):
        CReference(IT2Controller(n_points=51))


def test_same_bits_as_the_compiled_controller_on_1e5_inputs(reference, compiled):
    # The C keeps every switch point's running sums beside the best ones and tests against
    # them; the graph tests against the best sums. Same decisions, same sums: same bits,
    # on the fine grid of [-1, 1]^2 (every switch point of both ends) and seeded inputs on
    # [-1.25, 1.25]^2.
    fine = np.linspace(-1.0, 1.0, 101)
    ge, gde = (a.ravel() for a in np.meshgrid(fine, fine))
    rng = np.random.default_rng(11)
    e = np.concatenate([ge, rng.uniform(-1.25, 1.25, 100_000 - ge.size)])
    de = np.concatenate([gde, rng.uniform(-1.25, 1.25, 100_000 - ge.size)])
    ours = np.stack(reference(e, de))
    theirs = _compiled_outputs(compiled, e, de)
    assert np.array_equal(ours.view(np.uint64), theirs.view(np.uint64))
    assert not np.isnan(ours).any()
