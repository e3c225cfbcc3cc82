"""Operation counts of a CasADi Function's generated code, grouped by kind.

:func:`fuzzy.export.operation_count` counts one call's instructions by operation (the
generated code of an SX Function is straight-line: every call executes every one, so the
count is the worst case and every case); this groups them into arithmetic, comparisons and
selections (``if_else``) for the benchmark's report.
"""

from __future__ import annotations

import casadi as ca

from fuzzy.export import operation_count

__all__ = ["KINDS", "operation_counts"]

#: CasADi operations by kind (``fuzzy.export.operation_count``'s names): floating-point
#: arithmetic, comparisons, selections (``if_else``); any other operation counts as ``other``.
KINDS: dict[str, tuple[str, ...]] = {
    "arithmetic": ("add", "sub", "mul", "div", "neg", "fabs", "sq", "sqrt", "fmin", "fmax",
                   "fmod", "pow", "sin", "cos", "twice"),
    "comparison": ("lt", "le", "eq", "ne", "not", "and", "or"),
    "selection": ("if_else_zero",),
}  # fmt: skip


def operation_counts(function: ca.Function) -> dict[str, int]:
    """Count one call's operations by kind (:data:`KINDS`), with their total.

    Parameters
    ----------
    function : casadi.Function
        An SX Function.

    Returns
    -------
    dict of str to int
        ``arithmetic``, ``comparison``, ``selection``, ``other`` and ``total`` (the sum of
        the four, :func:`fuzzy.export.operation_count`'s total).
    """
    ops = operation_count(function)
    kind_of = {op: kind for kind, members in KINDS.items() for op in members}
    counts = dict.fromkeys([*KINDS, "other"], 0)
    for op, n in ops.items():
        if op != "total":
            counts[kind_of.get(op, "other")] += n
    counts["total"] = ops["total"]
    return counts
