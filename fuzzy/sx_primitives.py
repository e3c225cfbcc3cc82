"""Branch-free SX ``min``/``max`` and the balanced-tree reduction the inference graphs use."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca


def _if_else_zero(condition: ca.SX, value: ca.SX) -> ca.SX:
    """``condition ? value : 0`` as one SX instruction (C: a compare-and-mask, no branch)."""
    return ca.SX.binary(ca.OP_IF_ELSE_ZERO, condition, value)


def _is_zero(x: Any) -> bool:
    return isinstance(x, int | float) and x == 0.0


def minimum(a: ca.SX, b: ca.SX) -> ca.SX:
    """``min(a, b)`` for finite operands, inlined in C (no libm call, no branch).

    ``(a < b ? a : 0) + (b <= a ? b : 0)``: exact, since exactly one term is non-zero
    for ordered operands and adding an exact zero changes no finite value (only the sign
    of a zero, which no result depends on). Two independent compares, each used once,
    compile to compare-and-mask instructions (a shared compare makes gcc branch). NaN
    operands only occur for NaN controller inputs, which :func:`nan_guard` maps to NaN.

    Parameters
    ----------
    a, b : casadi.SX
        The operands, finite.
    """
    return _if_else_zero(a < b, a) + _if_else_zero(b <= a, b)


def maximum(a: Any, b: ca.SX) -> ca.SX:
    """``max(a, b)`` as :func:`minimum`; ``max(0, b)`` is the single ``b > 0 ? b : 0``.

    Parameters
    ----------
    a : casadi.SX or float
        The first operand (a literal 0 gives the shorter form).
    b : casadi.SX
        The second operand.
    """
    if _is_zero(a):
        return _if_else_zero(b > 0.0, b)
    return _if_else_zero(b < a, a) + _if_else_zero(a <= b, b)


def _tree(op, items: Sequence[ca.SX]) -> ca.SX:
    """Reduce with a balanced binary tree (shorter dependency chains in the C code)."""
    items = list(items)
    while len(items) > 1:
        nxt = [op(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
        if len(items) % 2:
            nxt.append(items[-1])
        items = nxt
    return items[0]
