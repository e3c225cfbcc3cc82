"""Mutable state of an SSO run: its history, and its checkpoint payload to resume it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._result import SSOHistory, _frozen
from ._settings import Settings

FloatArray = NDArray[np.float64]


@dataclass
class _State:
    """Mutable state of a run; everything needed to resume it exactly."""

    x: FloatArray
    j: FloatArray
    n_f: int
    rng: np.random.Generator
    nit: int = 0
    nfev: int = 0
    n_failed: int = 0
    best_x: FloatArray | None = None
    best_f: float = math.inf
    h_x: list[FloatArray] = field(default_factory=list)
    h_f: list[FloatArray] = field(default_factory=list)
    h_it: list[int] = field(default_factory=list)
    h_n: list[int] = field(default_factory=list)
    h_failed: list[NDArray[np.bool_]] = field(default_factory=list)
    h_brood: list[bool] = field(default_factory=list)
    best_hist: list[float] = field(default_factory=list)
    nfev_hist: list[int] = field(default_factory=list)

    def record(self, x: FloatArray, f: FloatArray, failed: NDArray[np.bool_], brood: bool) -> None:
        """Account for a batch of evaluations."""
        n = x.shape[0]
        if n == 0:
            return
        self.nfev += n
        self.n_failed += int(np.count_nonzero(failed))
        self.h_x.append(x.copy())
        self.h_f.append(f.copy())
        self.h_failed.append(failed.copy())
        self.h_it.append(self.nit)
        self.h_n.append(n)
        self.h_brood.append(brood)
        k = int(np.argmin(f))
        if f[k] < self.best_f:
            self.best_f = float(f[k])
            self.best_x = x[k].copy()

    def end_iteration(self) -> None:
        """Close the history of the current iteration."""
        self.best_hist.append(self.best_f)
        self.nfev_hist.append(self.nfev)

    def to_payload(self, signature: dict[str, Any]) -> dict[str, Any]:
        """Picklable representation (the generator as its bit-generator state)."""
        d = {k: v for k, v in self.__dict__.items() if k != "rng"}
        d["rng_state"] = self.rng.bit_generator.state
        d["rng_class"] = type(self.rng.bit_generator).__name__
        return {"signature": signature, "state": d}

    @classmethod
    def from_payload(cls, payload: dict[str, Any], settings: Settings) -> _State:
        """Inverse of :meth:`to_payload`.

        Raises
        ------
        ValueError
            If the state is not one that :meth:`to_payload` writes for ``settings``
            (missing or extra fields, an unknown generator, wrong shapes).
        """
        try:
            d = dict(payload["state"])
            name = d.pop("rng_class")
            bitgen_class = getattr(np.random, name, None) if isinstance(name, str) else None
            if not (
                isinstance(bitgen_class, type) and issubclass(bitgen_class, np.random.BitGenerator)
            ):
                raise ValueError(f"rng_class {name!r} is not a numpy BitGenerator")
            bitgen = bitgen_class()
            bitgen.state = d.pop("rng_state")
            state = cls(rng=np.random.Generator(bitgen), **d)
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f"{type(exc).__name__}: {exc}") from exc
        n, dim = settings.n_spiders, settings.dim
        x, j = np.asarray(state.x), np.asarray(state.j)
        if x.shape != (n, dim) or j.shape != (n,):
            raise ValueError(
                f"population of shape {x.shape} and costs of shape {j.shape}, expected "
                f"({n}, {dim}) and ({n},)"
            )
        if isinstance(state.n_f, bool) or not isinstance(state.n_f, (int, np.integer)):
            raise ValueError(f"n_f={state.n_f!r} is not an integer")
        if not 1 <= state.n_f < n:
            raise ValueError(f"n_f={state.n_f!r} is not a female count in [1, {n - 1}]")
        return state

    def history(self, dim: int) -> SSOHistory:
        """Assemble the history arrays."""
        if self.h_x:
            hx = np.concatenate(self.h_x)
            hf = np.concatenate(self.h_f)
            hfail = np.concatenate(self.h_failed)
        else:
            hx, hf, hfail = np.empty((0, dim)), np.empty(0), np.empty(0, dtype=bool)
        counts = np.asarray(self.h_n, dtype=np.int64)
        return SSOHistory(
            best_fun=_frozen(np.asarray(self.best_hist, dtype=float)),
            nfev=_frozen(np.asarray(self.nfev_hist, dtype=np.int64)),
            x=_frozen(hx),
            fun=_frozen(hf),
            iteration=_frozen(np.repeat(np.asarray(self.h_it, dtype=np.int64), counts)),
            failed=_frozen(hfail),
            brood=_frozen(np.repeat(np.asarray(self.h_brood, dtype=bool), counts)),
        )
