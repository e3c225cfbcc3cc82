"""Registry of gain optimizers behind one protocol, all on exactly the same evaluation budget.

Every optimizer minimises a *batch* cost ``cost(X) -> f`` (X of shape (n, d) float64 in the
units of the box, f of shape (n,); ``+inf`` for an infeasible point) in a box, and knows
nothing else of the problem.  Each evaluation is an expensive simulation, so the budget is
counted in evaluations.  One private wrapper between the library and the cost:

* counts the evaluations and cuts the batch that would cross the budget (the rows past it
  are never evaluated), so every optimizer spends exactly ``budget`` evaluations, unless the
  callback stops it (or SSO's deliberate ``n_iterations`` cap); a library that stops on its
  own before (convergence) is restarted with a seed spawned from
  ``np.random.SeedSequence(seed)``;
* clips the points to the box, turns NaN, inf and a raising call into ``+inf`` (failed);
* records every (x, f, iteration) and the best ever evaluated, from which the result is
  built (never from the library's own result);
* evaluates each batch in one call, or on an executor with one ``submit`` per row;
* keeps the checkpoint as a replay log: every evaluated X and f, rewritten atomically after
  every evaluated batch; a resumed run starts again from the same seed and is served the
  logged costs (checked point by point) until the log is exhausted.

One optimizer is one private module (``_sso.py``, ``_de.py``, ``_cmaes.py``, ``_random.py``)
over :mod:`._base`: its settings dataclass (checked with :mod:`._settings`), its
:class:`Optimizer` subclass (``name``, ``label``, ``order``, ``small`` test settings, the
``extra`` of ``pyproject.toml`` and the ``modules`` it needs beyond the core install) and
``OPTIMIZER``, an instance of it. The package imports every one of its modules and
registers each ``OPTIMIZER`` (:data:`OPTIMIZERS`); a library outside the core install is
imported inside ``_search`` only, after :meth:`Optimizer.require` has checked it.

Examples
--------
>>> import numpy as np
>>> from reports.optimizers import minimize
>>> res = minimize("random", lambda X: (X**2).sum(axis=1), [(-1.0, 1.0)] * 2, budget=50,
...                seed=0)
>>> res.nfev, res.optimizer
(50, 'random')
"""

from __future__ import annotations

import importlib
import os
import pkgutil
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from typing import Any

from ._base import Optimizer
from ._results import BatchCost, IterationInfo, OptimizeHistory, OptimizeResult


def _discover() -> dict[str, Optimizer]:
    """Every module of this package that defines ``OPTIMIZER``, in ``order``, then by name."""
    found: list[Optimizer] = []
    for info in pkgutil.iter_modules(__path__):
        entry = getattr(importlib.import_module(f"{__name__}.{info.name}"), "OPTIMIZER", None)
        if entry is None:
            continue
        if not isinstance(entry, Optimizer):
            raise TypeError(f"{__name__}.{info.name}.OPTIMIZER is not an Optimizer")
        found.append(entry)
    found.sort(key=lambda opt: (opt.order, opt.name))
    if len({opt.name for opt in found}) != len(found):
        raise ValueError(f"two optimizer modules register the same name: {[o.name for o in found]}")
    return {opt.name: opt for opt in found}


#: The registered optimizers by name, in the order of their ``order`` (the report's order:
#: ``sso``, ``de``, ``cmaes``, ``random``). Each is one private module of this package
#: (``_sso.py``, ``_de.py``, ...) that defines its settings dataclass, an
#: :class:`Optimizer` subclass and ``OPTIMIZER``, an instance of it; adding an optimizer is
#: adding such a module, nothing else (its settings class is exported here by its name).
OPTIMIZERS: dict[str, Optimizer] = _discover()

# Each optimizer's settings dataclass under its own name (``SSOSettings``, ``DESettings``...).
globals().update({opt.settings.__name__: opt.settings for opt in OPTIMIZERS.values()})

__all__ = [
    "OPTIMIZERS",
    *sorted(opt.settings.__name__ for opt in OPTIMIZERS.values()),
    "IterationInfo",
    "OptimizeHistory",
    "OptimizeResult",
    "Optimizer",
    "minimize",
    "optimizer_label",
]


def minimize(
    name: str,
    cost: BatchCost,
    bounds: Sequence[tuple[float, float]],
    *,
    budget: int,
    seed: int,
    executor: Executor | None = None,
    callback: Callable[[IterationInfo], bool | None] | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    settings: Any = None,
    progress: bool = False,
) -> OptimizeResult:
    """Run the optimizer registered as ``name``; see :meth:`Optimizer.minimize`.

    Parameters
    ----------
    name : str
        A key of :data:`OPTIMIZERS` (``"sso"``, ``"de"``, ``"cmaes"``, ``"random"``...).
    cost : callable
        Batch cost ``cost(X) -> f``, X of shape (n, d), f of shape (n,).
    bounds : sequence of (low, high) pairs
        The box, finite with low < high.
    budget : int
        Exact number of evaluations to spend.
    seed : int
        Non-negative seed; the same seed gives a bit-identical result.
    executor : concurrent.futures.Executor, optional
        Evaluates each batch with one ``submit`` per row.
    callback : callable, optional
        ``callback(info: IterationInfo)`` after every iteration; True stops the run.
    checkpoint : str or os.PathLike, optional
        Replay log to resume an interrupted run from.
    settings : dataclass instance or dict, optional
        Settings of the optimizer (e.g. a TOML table).
    progress : bool, optional
        One line per iteration on stderr.

    Returns
    -------
    OptimizeResult
        Best point ever evaluated, counts and the history.

    Raises
    ------
    ValueError
        For an unknown ``name`` (the choices are listed), bad bounds, budget or settings.
    reports.files.extras.MissingExtraError
        When the optimizer's library (an extra of ``pyproject.toml``) is not installed.
    """
    if name not in OPTIMIZERS:
        raise ValueError(f"unknown optimizer {name!r}; choose one of {sorted(OPTIMIZERS)}")
    return OPTIMIZERS[name].minimize(
        cost, bounds, budget, seed, executor, callback, checkpoint,
        settings=settings, progress=progress,
    )  # fmt: skip


def optimizer_label(name: str) -> str:
    """Return the table label of optimizer ``name`` (the name itself when unregistered).

    Parameters
    ----------
    name : str
        An optimizer's name, as a record or a study's table holds it.
    """
    return OPTIMIZERS[name].label if name in OPTIMIZERS else name
