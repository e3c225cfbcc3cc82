"""The Karnik-Mendel scan that tests against the best sums gives the previous scan's bits.

The previous scan (kept here, :func:`_previous_scan`) carried every switch point's running
sums beside the best ones, tested against the running sums and added the increments
multiplied by the 0/1 test; :func:`fuzzy.type_reduction._km_scan` tests against the best
sums and adds ``if_else(test, increment, 0)``. Both graphs are built and compiled and their
outputs compared bit for bit on 10^5 seeded inputs over [-1.25, 1.25]^2 (saturated ones,
the switch-point extremes and special values included), for the IT2 controller, its PD
law and the tunable-FOU law at several gains and FOUs; the compiled controllers are
compared with CasADi's virtual machine bit for bit, and with the numpy reference of
:mod:`fuzzy.reference` to the tolerance of the other reference tests.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import fuzzy.type_reduction as type_reduction
from fuzzy import IT2Controller, T1Controller
from fuzzy import reference as ref
from fuzzy.export import operation_count
from fuzzy.fou import controller_with_fou, fou_pd_function
from model.codegen import compile_function, find_compiler

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler")

N = 100_000
GAINS = [(1.0, 1.0, 1.0), (30.0, 1.0, 40.0), (0.7, 3.3, 1.7)]
FOUS = [(0.2, 0.8, 0.2, 0.8), (1 / 3, 1.0, 0.18, 0.1)]


def _previous_scan(y, d, yd, num, den, rightward_max: bool) -> ca.SX:
    """The scan before: running sums tested, masked increments summed beside them."""
    best_num, best_den = num, den
    for k in range(1, len(y) - 1):
        p = float(y[k]) * den
        better = num < p if rightward_max else p < num
        best_num = best_num + better * yd[k]
        best_den = best_den + better * d[k]
        num, den = num + yd[k], den + d[k]
    return best_num / best_den


def _inputs() -> tuple[np.ndarray, np.ndarray]:
    """10^5 inputs on [-1.25, 1.25]^2: the fine grid on [-1, 1]^2 (every switch point,
    both ends included), special values, the rest seeded uniform."""
    fine = np.linspace(-1.0, 1.0, 101)
    ge, gde = (a.ravel() for a in np.meshgrid(fine, fine))
    special = np.array([0.0, -0.0, 1.0, -1.0, 1.25, -1.25, 1 / 3, -2 / 3, 0.2, -0.2, 5e-324])
    se, sde = (a.ravel() for a in np.meshgrid(special, special))
    rng = np.random.default_rng(20241224)
    rest = N - ge.size - se.size
    e = np.concatenate([ge, se, rng.uniform(-1.25, 1.25, rest)])
    de = np.concatenate([gde, sde, rng.uniform(-1.25, 1.25, rest)])
    return e, de


E, DE = _inputs()


def _outputs(function: ca.Function, *args: np.ndarray) -> np.ndarray:
    """A mapped Function's outputs on row inputs (vectors as (n,), FOUs as (4, n))."""
    result = function(*(a.reshape(1, -1) if a.ndim == 1 else a for a in args))
    result = result if isinstance(result, tuple | list) else (result,)
    return np.stack([np.asarray(r, dtype=float).ravel() for r in result])


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture(scope="module")
def previous():
    """The IT2 controller and the FOU law built with the previous scan."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(type_reduction, "_km_scan", _previous_scan)
        return IT2Controller(), fou_pd_function()


def _gain_args(gains):
    return [np.full(E.size, g) for g in gains]


def test_the_previous_scan_is_the_graph_it_replaces(previous):
    before = operation_count(previous[0].function)
    after = operation_count(IT2Controller().function)
    # The same tests and min/max; each masked product became a select; the running sums,
    # two additions per step and end (fewer where CasADi drops the addition of a zero),
    # are gone.
    for op in ("lt", "fmin", "fmax", "sub", "div"):
        assert before[op] == after[op], op
    assert before["mul"] - after["mul"] == after["if_else_zero"] - before["if_else_zero"] > 390
    assert 380 < before["add"] - after["add"] <= 2 * 2 * 99


def test_it2_controller_has_the_previous_bits(previous):
    old, _ = previous
    want = _outputs(compile_function(old.function.map(N)), E, DE)
    got = _outputs(compile_function(IT2Controller().function.map(N)), E, DE)
    assert _same_bits(got, want)
    assert np.ptp(want[0]) > 1.5 and not np.isnan(want).any()


@pytest.mark.parametrize("gains", GAINS)
def test_it2_pd_law_has_the_previous_bits(previous, gains):
    old, _ = previous
    args = (E, DE, *_gain_args(gains))
    want = _outputs(compile_function(old.pd_function.map(N)), *args)
    assert _same_bits(_outputs(compile_function(IT2Controller().pd_function.map(N)), *args), want)


@pytest.mark.parametrize("fou", FOUS)
@pytest.mark.parametrize("gains", GAINS[1:])
def test_fou_law_has_the_previous_bits(previous, gains, fou):
    _, old = previous
    fou_args = np.tile(np.asarray(fou)[:, None], (1, E.size))
    args = (E, DE, *_gain_args(gains), fou_args)
    want = _outputs(compile_function(old.map(N)), *args)
    assert _same_bits(_outputs(compile_function(fou_pd_function().map(N)), *args), want)


@pytest.mark.parametrize("make", [T1Controller, IT2Controller], ids=["t1", "it2"])
def test_compiled_controller_equals_the_virtual_machine(make):
    n = 20_000  # the virtual machine is slow; the first rows hold every switch point
    function = make().function.map(n)
    args = (E[:n], DE[:n])
    assert _same_bits(_outputs(compile_function(function), *args), _outputs(function, *args))


def test_compiled_fou_law_equals_the_virtual_machine():
    n = 20_000
    function = fou_pd_function().map(n)
    fou_args = np.tile(np.asarray(FOUS[1])[:, None], (1, n))
    args = (E[:n], DE[:n], *(np.full(n, g) for g in GAINS[1]), fou_args)
    assert _same_bits(_outputs(compile_function(function), *args), _outputs(function, *args))


def test_compiled_controllers_match_the_numpy_reference():
    it2, t1 = IT2Controller(), T1Controller()
    got = _outputs(compile_function(it2.function.map(N)), E, DE)
    want = np.stack(ref.it2_reference(E, DE, it2.settings, "closed_form"))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    got = _outputs(compile_function(t1.function.map(N)), E, DE)[0]
    np.testing.assert_allclose(got, ref.t1_reference(E, DE, t1.settings), rtol=0, atol=1e-13)


@pytest.mark.parametrize("fou", FOUS)
def test_compiled_fou_law_matches_the_numpy_reference(fou):
    k_p, k_d, k_o = GAINS[2]
    fou_args = np.tile(np.asarray(fou)[:, None], (1, E.size))
    got = _outputs(compile_function(fou_pd_function().map(N)), E, DE, *_gain_args(GAINS[2]),
                   fou_args)[0]  # fmt: skip
    settings = controller_with_fou(fou).settings
    want = k_o * ref.it2_reference(k_p * E, k_d * DE, settings, "closed_form")[0]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * k_o)
