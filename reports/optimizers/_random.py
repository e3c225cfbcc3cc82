"""Uniform random search, the baseline every optimizer should beat."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._base import Optimizer
from ._budget import _Budget
from ._settings import set_fields, setting_int


@dataclass(frozen=True)
class RandomSettings:
    """Settings of uniform random search.

    Attributes
    ----------
    batch_size : int
        Points drawn and evaluated per iteration, at least 1.
    """

    batch_size: int = 30

    def __post_init__(self) -> None:
        set_fields(self, batch_size=setting_int("random", "batch_size", self.batch_size, 1))


class RandomSearch(Optimizer):
    """Uniform random search: batches of ``batch_size`` points from ``default_rng(seed)``."""

    name, label, settings, order = "random", "random search", RandomSettings, 40
    small = {"batch_size": 11}

    def _search(self, b: _Budget, s: RandomSettings, seed: int) -> str | None:
        rng = np.random.default_rng(seed)
        while True:
            b.evaluate(b.lower + rng.random((s.batch_size, b.dim)) * (b.upper - b.lower))
            b.end_iteration()


OPTIMIZER = RandomSearch()
