"""One SSO search: the initial population, an iteration's moves and mating, the stop test."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._evaluate import Evaluator
from ._settings import Settings
from ._state import _State

FloatArray = NDArray[np.float64]


class _Search:
    """One run: settings, evaluator and the state it advances."""

    def __init__(self, settings: Settings, evaluator: Evaluator) -> None:
        self.s = settings
        self.evaluate = evaluator
        self.lb = np.asarray(settings.lower)
        self.ub = np.asarray(settings.upper)
        self.span = self.ub - self.lb
        if settings.distance == "normalized":
            self.radius = 0.5  # eq. (53) in the unit cube: sum(1) / (2 d)
        else:
            self.radius = float(self.span.sum() / (2 * settings.dim))

    def dist_coords(self, x: FloatArray) -> FloatArray:
        """Coordinates in which distances are measured."""
        if self.s.distance == "normalized":
            return (x - self.lb) / self.span
        return x

    def into_box(self, x: FloatArray) -> FloatArray:
        """Bring moved positions back into the bounds (clip or reflect)."""
        if self.s.boundary == "reflect":
            t = np.mod((x - self.lb) / self.span, 2.0)
            t = np.where(t > 1.0, 2.0 - t, t)
            x = self.lb + t * self.span
        return np.clip(x, self.lb, self.ub)

    def initial(self, rng: np.random.Generator) -> _State:
        """Draw the sexes and the initial population and evaluate it (iteration 0)."""
        n, d = self.s.n_spiders, self.s.dim
        n_f = _core.female_count(n, float(rng.random()))
        x = self.lb + rng.random((n, d)) * self.span
        x = np.clip(x, self.lb, self.ub)
        j, failed = self.evaluate(x)
        state = _State(x=x, j=j, n_f=n_f, rng=rng)
        state.record(x, j, failed, brood=False)
        state.end_iteration()
        return state

    def step(self, st: _State) -> None:
        """One iteration: move, evaluate, mate, replace."""
        n, d = self.s.n_spiders, self.s.dim
        rng = st.rng
        st.nit += 1
        w = _core.weights(st.j)
        draws = rng.random((n, 4))
        noise = rng.random((n, d))
        x = _core.move(st.x, self.dist_coords(st.x), w, st.n_f, self.s.pf, draws, noise)
        x = self.into_box(x)
        j, failed = self.evaluate(x)
        st.record(x, j, failed, brood=False)
        st.x, st.j = x, j

        w = _core.weights(j)
        males = _core.dominant_males(w, st.n_f)
        if males.size:
            r = rng.random((males.size, d))
            sets = _core.mating_sets(self.dist_coords(x), st.n_f, males, self.radius)
            broods = [
                _core.brood(x, w, np.append(females, m), r[k])
                for k, (m, females) in enumerate(zip(males, sets, strict=True))
                if females.size
            ]
            if self.s.max_nfev is not None:
                broods = broods[: max(0, self.s.max_nfev - st.nfev)]
            if broods:
                xb = np.array(broods)
                jb, fb = self.evaluate(xb)
                st.record(xb, jb, fb, brood=True)
                xs, js = st.x.copy(), st.j.copy()
                for k in range(xb.shape[0]):
                    worst = int(np.argmax(js))
                    if jb[k] < js[worst]:
                        xs[worst] = xb[k]
                        js[worst] = jb[k]
                st.x, st.j = xs, js
        st.end_iteration()

    def stop_status(self, st: _State) -> int | None:
        """Status code if the run must stop before the next iteration, else None."""
        if self.s.f_target is not None and st.best_f <= self.s.f_target:
            return 1
        if st.nit >= self.s.n_iterations:
            return 0
        if self.s.max_nfev is not None and st.nfev + self.s.n_spiders > self.s.max_nfev:
            return 2
        return None
