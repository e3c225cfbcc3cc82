"""benchmarks.compiled_call: the compiled entry point on NumPy buffers, as the Function."""

import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from fuzzy import IT2Controller
from model.codegen import compile_function, find_compiler

# benchmarks/ is not an installed package: importable from the checkout's root.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from benchmarks.compiled_call import CompiledCall, library_path  # noqa: E402

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler")


def test_equals_the_compiled_function_bit_for_bit():
    n = 1000
    mapped = IT2Controller().function.map(n)
    e, de = np.random.default_rng(4).uniform(-1.3, 1.3, (2, n))
    outputs = np.full((3, n), np.nan)
    call = CompiledCall(mapped)
    call.bind([e, de], list(outputs))
    call()
    want = np.vstack([np.asarray(r).ravel() for r in compile_function(mapped)(e[None], de[None])])
    assert np.array_equal(outputs.view(np.uint64), want.view(np.uint64))
    assert call.library == library_path(mapped) and call.library.is_file()


def test_vector_inputs_in_column_major_order():
    x = ca.SX.sym("x", 2, 2)
    f = ca.Function("cc_transpose_test", [x], [x.T @ ca.DM([1.0, 10.0])], ["x"], ["y"])
    matrix = np.array([[1.0, 2.0], [3.0, 4.0]])
    y = np.zeros(2)
    call = CompiledCall(f)
    call.bind([np.ascontiguousarray(matrix.T).ravel()], [y])  # CasADi's column-major order
    call()
    np.testing.assert_array_equal(y, matrix.T @ [1.0, 10.0])


def test_refuses_wrong_buffers_and_an_unbound_call():
    x = ca.SX.sym("x", 3)
    f = ca.Function("cc_double_test", [x], [2 * x], ["x"], ["y"])
    call = CompiledCall(f)
    with pytest.raises(RuntimeError, match="bind the input and output arrays first"):
        call()
    with pytest.raises(ValueError, match="takes 1 inputs and 1 outputs, got 2 and 1"):
        call.bind([np.zeros(3), np.zeros(3)], [np.zeros(3)])
    with pytest.raises(ValueError, match="'x' needs a C-contiguous float64 array of 3"):
        call.bind([np.zeros(4)], [np.zeros(3)])
    with pytest.raises(ValueError, match="'y' needs a C-contiguous float64 array of 3"):
        call.bind([np.zeros(3)], [np.zeros(3, dtype=np.float32)])
    with pytest.raises(ValueError, match="'x' needs"):
        call.bind([np.zeros(6)[::2]], [np.zeros(3)])


def test_a_function_never_compiled_has_no_library():
    x = ca.SX.sym("x")
    never = ca.Function("cc_never_compiled_test_function", [x], [x + 0.5])
    with pytest.raises(FileNotFoundError, match="cc_never_compiled_test_function"):
        library_path(never)
