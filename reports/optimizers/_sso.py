"""Social Spider Optimization, the paper's optimizer: :func:`sso.minimize` under a budget."""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import sso

from ._base import Optimizer, box
from ._budget import _Budget
from ._settings import set_fields, setting_float, setting_int

#: sso.minimize's own defaults (the paper's N = 30 and Cuevas et al.'s PF = 0.7), stated there.
_SSO_DEFAULTS = inspect.signature(sso.minimize).parameters


@dataclass(frozen=True)
class SSOSettings:
    """Settings of :func:`sso.minimize` under a budget.

    Attributes
    ----------
    n_spiders : int
        Population size N (paper: 30), at least 2; also the smallest budget.
    pf : float
        Probability of the attraction move of a female, in [0, 1] (paper: 0.7).
    n_iterations : int or None
        None: iterate until the budget is spent.  An int caps the iterations as well (the
        paper's "30 spiders x 30 iterations"): SSO may then end below the budget and is not
        restarted.
    """

    n_spiders: int = _SSO_DEFAULTS["n_spiders"].default
    pf: float = _SSO_DEFAULTS["pf"].default
    n_iterations: int | None = None

    def __post_init__(self) -> None:
        set_fields(
            self,
            n_spiders=setting_int("sso", "n_spiders", self.n_spiders, 2),
            pf=setting_float("sso", "pf", self.pf, 0.0, 1.0),
            n_iterations=setting_int("sso", "n_iterations", self.n_iterations, 0, True),
        )


class SSO(Optimizer):
    """Social Spider Optimization, :func:`sso.minimize` (vectorized, seeded with ``seed``).

    Iteration 0 is the initial population; each further iteration is SSO's (moves, then
    broods).  With ``n_iterations`` set and a budget SSO does not reach, the run is
    bit-identical to calling ``sso.minimize`` directly with the same settings and seed.
    """

    name, label, settings, order = "sso", "SSO", SSOSettings, 10
    small = {"n_spiders": 10}

    def min_budget(self, settings: Any = None) -> int:
        """Smallest budget: one initial population, ``n_spiders`` evaluations.

        Parameters
        ----------
        settings : SSOSettings, dict or None
            The settings (None: the defaults).

        Returns
        -------
        int
            ``n_spiders``.
        """
        return int(self.parse_settings(settings).n_spiders)

    def _search(self, b: _Budget, s: SSOSettings, seed: int) -> str | None:
        b.first_batch_is_iteration = True
        cap = s.n_iterations
        sso.minimize(
            b.evaluate, box(b), n_spiders=s.n_spiders, pf=s.pf, seed=seed, vectorized=True,
            n_iterations=b.budget if cap is None else cap, reraise=True,
            callback=lambda _info: b.end_iteration(),
        )  # fmt: skip
        if b.remaining:  # only with a cap: SSO never stops on its own otherwise
            return (
                f"SSO completed its n_iterations = {cap} iterations (a deliberate cap, not "
                f"restarted): {b.nfev} of {b.budget} evaluations spent."
            )
        return None


OPTIMIZER = SSO()
