"""The base class of the registered optimizers: one ``minimize`` for all.

An optimizer is one private module of :mod:`reports.optimizers` that defines its settings
dataclass, an :class:`Optimizer` subclass and ``OPTIMIZER``, an instance of it; the package
registers every such module by itself (see its docstring).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from typing import Any, ClassVar

import numpy as np

from reports.files.extras import require_extra

from ._budget import _BadCost, _Budget, _BudgetExhausted, _Stop, check_int, parse_bounds
from ._results import BatchCost, IterationInfo, OptimizeResult


class Optimizer:
    """Base of the registered optimizers: one ``minimize`` for all, on an equal budget.

    Subclasses set ``name`` (registry key), ``label`` (for tables), ``settings`` (a frozen
    dataclass type whose defaults are the optimizer's defaults), ``order`` (its place in the
    registry), ``small`` (settings of a small test run) and implement ``_search``, which
    drives the library through the budget wrapper.  An optimizer that needs a library
    outside the core install names its extra of ``pyproject.toml`` and the modules it
    imports (``extra``, ``modules``), and imports them inside ``_search`` only.
    """

    #: Registry key (``it2rrr tune --optimizer NAME``, the study files, the records).
    name: ClassVar[str]
    #: Name in tables and figures.
    label: ClassVar[str]
    #: The settings dataclass; its defaults are the optimizer's.
    settings: ClassVar[type]
    #: Place in :data:`reports.optimizers.OPTIMIZERS` (ascending; the report's order).
    order: ClassVar[int]
    #: The extra of ``pyproject.toml`` the optimizer needs (None: the core install).
    extra: ClassVar[str | None] = None
    #: The modules of ``extra`` that ``_search`` imports.
    modules: ClassVar[tuple[str, ...]] = ()
    #: Settings of a small test run: a budget of about 140 evaluations means several
    #: iterations and a last batch cut by the budget.
    small: ClassVar[dict[str, Any]] = {}
    #: Settings under which a constant cost makes the library stop on its own before the
    #: budget, so that it is restarted (None: it never stops on its own).
    small_flat: ClassVar[dict[str, Any] | None] = None

    def require(self) -> None:
        """Check that the libraries of this optimizer are installed, before any work.

        Raises
        ------
        reports.files.extras.MissingExtraError
            When a module of its extra is missing; the message names the extra to install.
        """
        if self.extra is not None:
            require_extra(self.extra, *self.modules)

    def min_budget(self, settings: Any = None) -> int:
        """Smallest budget this optimizer accepts.

        Parameters
        ----------
        settings : dataclass instance, dict or None
            The optimizer's settings (None: the defaults).

        Returns
        -------
        int
            Minimum number of evaluations.
        """
        return 1

    def parse_settings(self, settings: Any = None) -> Any:
        """Validate settings given as None (defaults), an instance or a dict (a TOML table).

        Parameters
        ----------
        settings : dataclass instance, mapping or None
            The settings; a mapping may hold a subset of the fields.

        Returns
        -------
        dataclass instance
            The validated settings.

        Raises
        ------
        ValueError
            For an unknown key or a value of the wrong type or range (the key is named).
        """
        cls = self.settings
        if settings is None or isinstance(settings, cls):
            return settings if settings is not None else cls()
        if not isinstance(settings, Mapping):
            raise TypeError(f"settings of {self.name} must be a {cls.__name__} or a dict")
        names = [f.name for f in dataclasses.fields(cls)]
        if unknown := sorted(set(settings) - set(names)):
            raise ValueError(f"unknown {self.name} setting(s) {unknown}; valid keys: {names}")
        return cls(**settings)

    def minimize(
        self,
        cost: BatchCost,
        bounds: Sequence[tuple[float, float]],
        budget: int,
        seed: int,
        executor: Executor | None = None,
        callback: Callable[[IterationInfo], bool | None] | None = None,
        checkpoint: str | os.PathLike[str] | None = None,
        *,
        settings: Any = None,
        progress: bool = False,
    ) -> OptimizeResult:
        """Minimise a batch cost in a box with exactly ``budget`` evaluations.

        Parameters
        ----------
        cost : callable
            ``cost(X) -> f``: X of shape (n, d) float64 in the units of ``bounds``, f of shape
            (n,); inf or NaN marks a failed (infeasible) point, and a call that raises fails
            its whole batch.  Both count in ``n_failed`` and never become the result.
        bounds : sequence of (low, high) pairs
            The box, length d, finite with low < high.
        budget : int
            Number of evaluations, at least :meth:`min_budget`.  Spent exactly: a batch that
            would cross it is cut (the rows past it are never evaluated) and a library that
            stops on its own earlier is restarted with a new seed.
        seed : int
            Non-negative; the same seed, settings and cost give a bit-identical result.
        executor : concurrent.futures.Executor, optional
            Evaluates each batch as one ``submit(cost, X[i:i+1])`` per row (in order); the
            result is identical to the run without it.
        callback : callable, optional
            ``callback(info: IterationInfo)`` after every completed iteration (not after a
            last one cut short by the budget); returning True stops the run early.
        checkpoint : str or os.PathLike, optional
            Replay log (``.npz``) rewritten atomically after every evaluated batch.  If it
            exists, the run starts again from scratch with the logged costs served instead of
            evaluated, so a resumed run ends bit-identical to an uninterrupted one; a log of
            another run (optimizer, settings, bounds, budget, seed) raises ValueError.  The
            file is left in place at the end.
        settings : dataclass instance or dict, optional
            The optimizer's settings (default: its ``settings()``).
        progress : bool, optional
            Print one line per iteration on stderr.

        Returns
        -------
        OptimizeResult
            Built from the record of every evaluation (best ever evaluated).

        Raises
        ------
        reports.files.extras.MissingExtraError
            When the optimizer's library is not installed (checked first).
        """
        self.require()
        lower, upper = parse_bounds(bounds)
        s = self.parse_settings(settings)
        budget = check_int("budget", budget, 1)
        if budget < (need := self.min_budget(s)):
            raise ValueError(f"budget {budget} is below the {need} evaluations {self.label} needs")
        seed = check_int("seed", seed, 0)
        if not callable(cost):
            raise TypeError("cost must be callable")
        if executor is not None and not hasattr(executor, "submit"):
            raise TypeError("executor must be a concurrent.futures.Executor")
        if callback is not None and not callable(callback):
            raise TypeError("callback must be callable")
        path = None if checkpoint is None else os.fspath(checkpoint)
        if path is not None and not os.path.isdir(os.path.dirname(os.path.abspath(path))):
            raise ValueError(f"the folder of checkpoint {path} does not exist")
        signature = {
            "optimizer": self.name,
            "settings": dataclasses.asdict(s),
            "bounds": np.stack([lower, upper], axis=1).tolist(),
            "budget": budget,
            "seed": seed,
        }
        b = _Budget(cost, lower, upper, budget, executor, callback, path, signature, progress)
        try:
            end = self._search(b, s, seed) or f"Budget of {budget} evaluations spent."
        except _BudgetExhausted:
            end = f"Budget of {budget} evaluations spent."
        except _Stop:
            end = f"Stopped by the callback after iteration {b.iteration - 1}: "
            end += f"{b.nfev} of {budget} evaluations spent."
        except _BadCost as exc:
            raise exc.error from None
        return b.result(end)

    def _search(self, b: _Budget, settings: Any, seed: int) -> str | None:
        """Drive the library through ``b.evaluate`` until it raises; a str ends the run early."""
        raise NotImplementedError


def box(b: _Budget) -> list[tuple[float, float]]:
    """The box of ``b`` as the (low, high) pairs a library takes.

    Parameters
    ----------
    b : _Budget
        The budget wrapper of the run.
    """
    return [(float(lo), float(hi)) for lo, hi in zip(b.lower, b.upper, strict=True)]
