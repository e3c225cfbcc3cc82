"""The compiled IT2 call against its limit, a hand-written C reference, and its worst case.

Three measurements of one IT2 controller call (K = 101, ``IT2Controller().function``
compiled by :func:`model.codegen.compile_function`, the C reference
:mod:`benchmarks.c_reference` built with the same compiler and flags), each by
:func:`benchmarks.timing.best_of` in this one process. Both are timed the same way: one
ctypes call of the library's entry point on preallocated NumPy arrays
(:class:`benchmarks.compiled_call.CompiledCall` for the compiled Function); the Python call
of the ``casadi.external`` Function, which converts its inputs and outputs (65-90 ns per
element), is printed beside it:

* per call, over a batch of random inputs on [-1.2, 1.2]^2 (saturated ones included): both
  times and the ratio compiled / C reference (target <= 1.5x), judged on CPU time, which
  other processes on the machine disturb less than wall time;
* the worst case against the median over a grid of the input square: 21 x 21 points on
  [-1.25, 1.25]^2 (the outer ring saturated) plus the inputs of a fine grid that put the
  Karnik-Mendel switch points of ``y_l`` and ``y_r`` at their extreme positions, each timed
  on a batch of identical calls, the grid timed in several passes and each point's least
  CPU time kept (load on the machine comes in bursts); target worst / median <= 1.3x;
* the same per call over sequences of inputs that move the Karnik-Mendel switch points
  differently (random, between the extremes in turn and at random, a smooth sweep, one
  input repeated): the compiled scan's selections are branches, predicted well when the
  switch points move little from one call to the next (target slowest / fastest <= 1.3x);
* the operation count of one compiled call (:func:`benchmarks.op_count.operation_counts`):
  the generated function has no loop and computes every operation on every call.
"""

from __future__ import annotations

import numpy as np

from benchmarks.c_reference import CReference
from benchmarks.compiled_call import CompiledCall
from benchmarks.op_count import operation_counts
from benchmarks.timing import best_of
from fuzzy import IT2Controller
from fuzzy.reference import it2_aggregate
from model.codegen import compile_function

__all__ = [
    "call_seconds",
    "switch_points",
    "grid_inputs",
    "grid_seconds",
    "sequence_seconds",
    "main",
]

#: Target ratios: compiled / C reference per call, and worst / median over the grid.
TARGET_RATIO = 1.5
TARGET_WORST = 1.3
N_CALLS = 100_000
N_SAME = 1_000  # identical calls per grid point
N_PASSES = 5


def call_seconds(n: int = N_CALLS, repeat: int = 7) -> dict[str, tuple[float, float]]:
    """Wall and CPU time per call, s, of the compiled IT2 call and of the C reference.

    Parameters
    ----------
    n : int
        Random inputs on [-1.2, 1.2]^2 per timed batch.
    repeat : int
        Batches timed per method; the least is kept (:func:`benchmarks.timing.best_of`).

    Returns
    -------
    dict
        ``{"casadi": (wall, cpu), "c": (wall, cpu), "casadi_python": (wall, cpu)}`` per
        call: the compiled map's entry point and the C reference's batch, each one ctypes
        call on the same preallocated arrays, and the compiled map called as a CasADi
        Function from Python (with its conversions of the arrays).
    """
    rng = np.random.default_rng(0)
    e, de = rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n)
    mapped = IT2Controller().function.map(n)
    compiled, direct = compile_function(mapped), CompiledCall(mapped)
    reference, out, out_casadi = CReference(), np.empty((3, n)), np.empty((3, n))
    direct.bind([e, de], list(out_casadi))
    args = (e[None, :], de[None, :])
    compiled(*args)  # first calls: load the libraries
    direct()
    reference.batch(e, de, out)
    times = {
        "casadi": best_of(direct, repeat),
        "c": best_of(lambda: reference.batch(e, de, out), repeat),
        "casadi_python": best_of(lambda: compiled(*args), repeat),
    }
    return {name: (wall / n, cpu / n) for name, (wall, cpu) in times.items()}


def switch_points(e: np.ndarray, de: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Karnik-Mendel switch points of ``y_l`` and ``y_r`` (0 .. K-2), per input.

    Switch point k puts the output points 0..k on the left of the switch; found as the
    optimal candidate of eq. (38) by the literal reference (:mod:`fuzzy.reference`).

    Parameters
    ----------
    e, de : numpy.ndarray, shape (n,)
        Normalised inputs.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Integer switch points of ``y_l`` and ``y_r``, each shape (n,).
    """
    y, lower, upper, _ = it2_aggregate(e, de, IT2Controller().settings)
    head = np.cumsum(upper * y, axis=1)[:, :-1], np.cumsum(upper, axis=1)[:, :-1]
    tail_yl = np.cumsum((lower * y)[:, ::-1], axis=1)[:, ::-1][:, 1:]
    tail_l = np.cumsum(lower[:, ::-1], axis=1)[:, ::-1][:, 1:]
    left = (head[0] + tail_yl) / (head[1] + tail_l)
    head_l = np.cumsum(lower * y, axis=1)[:, :-1], np.cumsum(lower, axis=1)[:, :-1]
    tail_yu = np.cumsum((upper * y)[:, ::-1], axis=1)[:, ::-1][:, 1:]
    tail_u = np.cumsum(upper[:, ::-1], axis=1)[:, ::-1][:, 1:]
    right = (head_l[0] + tail_yu) / (head_l[1] + tail_u)
    return np.argmin(left, axis=1), np.argmax(right, axis=1)


def grid_inputs() -> tuple[np.ndarray, np.ndarray]:
    """The timed inputs: a 21 x 21 grid on [-1.25, 1.25]^2 and the switch-point extremes.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``e`` and ``de``, each shape (n,).
    """
    axis = np.linspace(-1.25, 1.25, 21)
    e, de = (a.ravel() for a in np.meshgrid(axis, axis))
    fine = np.linspace(-1.0, 1.0, 101)
    fe, fde = (a.ravel() for a in np.meshgrid(fine, fine))
    k_l, k_r = switch_points(fe, fde)
    extremes = [np.argmin(k_l), np.argmax(k_l), np.argmin(k_r), np.argmax(k_r)]
    return np.concatenate([e, fe[extremes]]), np.concatenate([de, fde[extremes]])


def grid_seconds(e: np.ndarray, de: np.ndarray) -> dict[str, np.ndarray]:
    """CPU time per call, s, at each input, of both implementations.

    Each input is timed on :data:`N_SAME` identical calls, best of 3, in :data:`N_PASSES`
    passes over the whole grid, each in a new random order; the least time per input is
    kept. CPU time, not wall: a
    point timed while another process held the core would otherwise count as slow.

    Parameters
    ----------
    e, de : numpy.ndarray, shape (n,)
        The inputs.

    Returns
    -------
    dict
        ``{"casadi": (n,), "c": (n,)}``.
    """
    compiled = CompiledCall(IT2Controller().function.map(N_SAME))
    reference, out, out_casadi = CReference(), np.empty((3, N_SAME)), np.empty((3, N_SAME))
    a, b = np.empty(N_SAME), np.empty(N_SAME)
    compiled.bind([a, b], list(out_casadi))
    best = {"casadi": np.full(e.size, np.inf), "c": np.full(e.size, np.inf)}
    rng = np.random.default_rng(0)
    for _ in range(N_PASSES):
        for i in rng.permutation(e.size):  # a burst of load hits other points each pass
            a[:], b[:] = e[i], de[i]
            compiled()
            _, cpu = best_of(compiled, 3)
            best["casadi"][i] = min(best["casadi"][i], cpu / N_SAME)
            _, cpu = best_of(lambda: reference.batch(a, b, out), 3)
            best["c"][i] = min(best["c"][i], cpu / N_SAME)
    return best


def sequence_seconds(n: int = N_CALLS, repeat: int = 7) -> dict[str, tuple[float, float]]:
    """CPU time per call, s, over input sequences that move the switch points differently.

    Parameters
    ----------
    n : int
        Calls per sequence.
    repeat : int
        Timed batches per sequence and implementation; the least is kept.

    Returns
    -------
    dict
        ``{sequence: (casadi, c)}`` for ``random`` (uniform on [-1.2, 1.2]^2),
        ``extremes in turn`` and ``extremes at random`` (the inputs of the fine grid that
        put ``y_l``'s switch point first and last), ``smooth sweep`` (a slow Lissajous
        curve over [-1.1, 1.1]^2) and ``repeated`` (one input).
    """
    rng = np.random.default_rng(0)
    fine = np.linspace(-1.0, 1.0, 101)
    fe, fde = (a.ravel() for a in np.meshgrid(fine, fine))
    k_l, _ = switch_points(fe, fde)
    first, last = np.argmin(k_l), np.argmax(k_l)

    def extremes(pick_first: np.ndarray) -> np.ndarray:
        return np.stack([np.where(pick_first, fe[first], fe[last]),
                         np.where(pick_first, fde[first], fde[last])])  # fmt: skip

    sequences = {
        "random": rng.uniform(-1.2, 1.2, (2, n)),
        "extremes in turn": extremes(np.arange(n) % 2 == 0),
        "extremes at random": extremes(rng.random(n) < 0.5),
        "smooth sweep": 1.1
        * np.stack(
            [np.sin(np.linspace(0.0, 40.0, n)), np.cos(np.linspace(0.0, 57.0, n))]
        ),  # fmt: skip
        "repeated": np.tile([[0.3], [-0.2]], (1, n)),
    }
    compiled = CompiledCall(IT2Controller().function.map(n))
    reference, out, out_casadi = CReference(), np.empty((3, n)), np.empty((3, n))
    times = {}
    for name, (e, de) in sequences.items():
        e, de = np.ascontiguousarray(e), np.ascontiguousarray(de)
        compiled.bind([e, de], list(out_casadi))
        compiled()
        reference.batch(e, de, out)
        _, cpu = best_of(compiled, repeat)
        _, cpu_c = best_of(lambda e=e, de=de: reference.batch(e, de, out), repeat)
        times[name] = (cpu / n, cpu_c / n)
    return times


def main() -> None:
    """Print the per-call comparison, the worst case over the grid and the operation count."""
    times = call_seconds()
    (cw, cc), (rw, rc) = times["casadi"], times["c"]
    pw, pc = times["casadi_python"]
    ratio = cc / rc
    print(
        f"per call over {N_CALLS:,} random inputs on [-1.2, 1.2]^2, best of 7 (CPU; wall), "
        "each one ctypes call on preallocated arrays:"
    )
    print(
        f"  IT2 call: CasADi compiled vs C reference: {cc * 1e9:.0f} ns ({cw * 1e9:.0f}) vs "
        f"{rc * 1e9:.0f} ns ({rw * 1e9:.0f}): {ratio:.2f}x, target <= {TARGET_RATIO}x "
        f"({'met' if ratio <= TARGET_RATIO else 'MISSED'}; wall ratio {cw / rw:.2f}x)"
    )
    print(
        f"  the same compiled map called as a CasADi Function from Python: {pc * 1e9:.0f} ns "
        f"({pw * 1e9:.0f}), {pc / rc:.2f}x the C reference (its array conversions included)"
    )

    e, de = grid_inputs()
    k_l, k_r = switch_points(e, de)
    grid = grid_seconds(e, de)
    print(
        f"worst case over {e.size} inputs (21 x 21 on [-1.25, 1.25]^2, saturated ring "
        f"included, and the switch-point extremes: y_l at {k_l.min()}..{k_l.max()}, y_r at "
        f"{k_r.min()}..{k_r.max()} of 0..99), {N_SAME} identical calls each, CPU time, least "
        f"of {N_PASSES} passes x best of 3:"
    )
    for name, label in (("casadi", "CasADi compiled"), ("c", "C reference")):
        t = grid[name]
        worst = int(np.argmax(t))
        spread = t[worst] / np.median(t)
        print(
            f"  {label:<15} median {np.median(t) * 1e9:5.0f} ns, worst {t[worst] * 1e9:5.0f} ns "
            f"at (e, de) = ({e[worst]:+.3f}, {de[worst]:+.3f}), worst/median {spread:.2f}x, "
            f"target <= {TARGET_WORST}x ({'met' if spread <= TARGET_WORST else 'MISSED'})"
        )

    sequences = sequence_seconds()
    print(f"per call over sequences of {N_CALLS:,} inputs, CPU time, best of 7:")
    for name, (ours, theirs) in sequences.items():
        print(
            f"  {name:<19} CasADi compiled {ours * 1e9:5.0f} ns, C reference "
            f"{theirs * 1e9:5.0f} ns: {ours / theirs:.2f}x"
        )
    ours = [t for t, _ in sequences.values()]
    spread = max(ours) / min(ours)
    print(
        f"  CasADi compiled slowest / fastest sequence {spread:.2f}x, target <= {TARGET_WORST}x "
        f"({'met' if spread <= TARGET_WORST else 'MISSED'})"
    )

    counts = operation_counts(IT2Controller().function)
    print(
        f"operations of one compiled IT2 call (the same for every input): "
        f"{counts['total']} = {counts['arithmetic']} arithmetic + {counts['comparison']} "
        f"comparisons + {counts['selection']} selections"
        + (f" + {counts['other']} other" if counts["other"] else "")
    )


if __name__ == "__main__":
    main()
