"""The optimizer registry: equal budgets, determinism, replay checkpoints, faults, bad input.

The costs, boxes, ``run`` and the result checks shared by the ``test_optimizer_*`` modules.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from reports.optimizers import OPTIMIZERS, OptimizeResult, minimize

ROOT = Path(__file__).resolve().parents[1]

NAMES = list(OPTIMIZERS)
BOX3 = [(-2.0, 3.0), (0.5, 4.0), (-1.0, 1.0)]
CENTRE3 = np.array([1.7, 1.1, -0.4])
BOX9 = [(0.01, 50.0)] * 9
CENTRE9 = np.linspace(8.0, 41.0, 9)  # off the centre 25 of the box
# Small populations so that budget 137 means many iterations and a cut last batch.
SMALL = {name: opt.small for name, opt in OPTIMIZERS.items()}
# The optimizers whose library stops on its own on a flat cost (and is restarted).
RESTARTED = [name for name, opt in OPTIMIZERS.items() if opt.small_flat is not None]


def sphere3(X):
    return ((np.asarray(X) - CENTRE3) ** 2).sum(axis=1)


def sphere9(X):
    return ((np.asarray(X) - CENTRE9) ** 2).sum(axis=1)


def rosenbrock3(X):
    X = np.asarray(X)
    return (100 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1 - X[:, :-1]) ** 2).sum(axis=1)


def run(name, cost=sphere3, budget=137, seed=0, **kw):
    kw.setdefault("settings", SMALL[name])
    return minimize(name, cost, BOX3, budget=budget, seed=seed, **kw)


def assert_same(a: OptimizeResult, b: OptimizeResult) -> None:
    """Bit-for-bit equality of every field, history included.

    ``n_evaluated`` counts the evaluations a call made for real, so a resumed run, served
    part of its evaluations from its checkpoint, has fewer; it is checked to be at most nfev.
    """
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "n_evaluated":
            assert 0 <= va <= a.nfev and 0 <= vb <= b.nfev
        elif f.name == "history":
            for g in dataclasses.fields(va):
                ha, hb = getattr(va, g.name), getattr(vb, g.name)
                assert ha.dtype == hb.dtype and np.array_equal(ha, hb), g.name
        elif isinstance(va, np.ndarray):
            assert np.array_equal(va, vb), f.name
        else:
            assert va == vb, f.name


def check_consistent(res: OptimizeResult, cost, bounds, budget: int | None) -> None:
    h = res.history
    if budget is not None:
        assert res.nfev == budget
    assert h.x.shape == (res.nfev, len(bounds)) and h.fun.shape == h.iteration.shape == (res.nfev,)
    assert h.best_fun.shape == (res.nit + 1,)
    assert h.iteration[0] == 0 and h.iteration[-1] == res.nit
    assert np.all(np.diff(h.iteration) >= 0) and np.all(np.diff(h.best_fun) <= 0)
    assert res.fun == h.best_fun[-1] == h.fun.min()
    lo, hi = np.array(bounds).T
    assert np.all(h.x >= lo) and np.all(h.x <= hi)
    assert np.all(res.x >= lo) and np.all(res.x <= hi)
    assert cost(res.x[None, :])[0] == res.fun
    assert res.n_failed == int(np.count_nonzero(np.isinf(h.fun)))
    for arr in (res.x, h.x, h.fun, h.iteration, h.best_fun):
        assert not arr.flags.writeable
