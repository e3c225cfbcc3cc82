"""The rollout: one control period (:func:`model.closed_loop.build_step`) repeated over the steps.

:func:`rollout_function` wraps the step in ``mapaccum``; the constant inputs (the gains) are
passed once and repeated inside the graph, so that a rollout is one call of one Function.

A drive can follow only a command within its bounds (:class:`HardBounds`: the torque change
per period, the RMS torque, the share of periods at the torque limit). A tuning that treats
them as constraints needs no more of a rollout than the period at which a bound is certainly
broken: :func:`rollout_function` with ``stop=True`` watches the bounds inside the loop and
skips every later period (a CasADi ``Switch``: the step is not evaluated at all), and
:func:`first_breach` finds the same period from a rollout's series, so that a cost defined
from it is the same whether the rollout stopped there or ran to its end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["HardBounds", "first_breach", "rollout_function"]

#: The RMS bound is checked inside the loop on a running sum, in another order of additions
#: than numpy's; inside the loop it counts as broken only this much (relative) above the bound,
#: so the loop never stops before :func:`first_breach` does (the sums differ by about N eps).
RMS_STOP_MARGIN = 1e-9


@dataclass(frozen=True)
class HardBounds:
    """What a drive can follow, as hard bounds on a rollout's applied torques.

    Parameters
    ----------
    ripple : float
        Bound on every actuated joint's change of torque over one period, ``|tau_k -
        tau_(k-1)|``, N m (N for a prismatic joint); broken at the first period above it.
    rms : float
        Bound on every joint's RMS torque over the whole rollout, N m; broken at the first
        period whose running sum of squares already exceeds ``rms^2 N`` (N periods).
    saturated_fraction : float
        Bound on the share of periods whose command exceeded the torque limit, in [0, 1];
        broken at the first period whose count already exceeds ``saturated_fraction N``.

    A bound of ``inf`` (or 1 for the share) never breaks.
    """

    ripple: float = math.inf
    rms: float = math.inf
    saturated_fraction: float = 1.0

    def __post_init__(self) -> None:
        for name in ("ripple", "rms"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0):  # NaN fails too
                raise ValueError(f"HardBounds.{name} must be > 0 (inf for none), got {value!r}")
        share = self.saturated_fraction
        if not (isinstance(share, int | float) and 0.0 <= share <= 1.0):
            raise ValueError(f"HardBounds.saturated_fraction must lie in [0, 1], got {share!r}")

    @property
    def active(self) -> bool:
        """Whether any bound can break."""
        return math.isfinite(self.ripple) or math.isfinite(self.rms) or self.saturated_fraction < 1

    def loop_values(self) -> np.ndarray:
        """The monitored rollout's ``bounds`` input: ``[ripple, rms (1 + margin), share]``."""
        return np.array([self.ripple, self.rms * (1.0 + RMS_STOP_MARGIN), self.saturated_fraction])


def first_breach(
    tau: np.ndarray, saturated: np.ndarray, bounds: HardBounds, n_steps: int | None = None
) -> int | None:
    """The first period at which a rollout's series certainly break ``bounds``, or None.

    The numpy twin of the check inside :func:`rollout_function` with ``stop=True``: the
    same comparisons on the same numbers (the RMS bound without the loop's margin, so that
    this period is never later than the one the loop stops after).

    Parameters
    ----------
    tau : numpy.ndarray, shape (K, n_act)
        The applied torques of the first K periods (a prefix of the rollout will do).
    saturated : numpy.ndarray, shape (K,)
        1 (or True) where the command exceeded the torque limit.
    bounds : HardBounds
        The bounds.
    n_steps : int, optional
        The periods of the whole rollout, N (default K): the RMS and the share are over N.

    Returns
    -------
    int or None
        The index of the first period at which a bound is broken, None if none is.
    """
    tau = np.asarray(tau, dtype=float)
    n = tau.shape[0] if n_steps is None else int(n_steps)
    if tau.shape[0] == 0 or not bounds.active:
        return None
    broken = np.zeros(tau.shape[0], dtype=bool)
    with np.errstate(invalid="ignore"):
        broken[1:] |= np.any(np.abs(np.diff(tau, axis=0)) > bounds.ripple, axis=1)
        sums = np.cumsum(tau * tau, axis=0)
        broken |= np.any(np.sqrt(sums / n) > bounds.rms, axis=1)
        counts = np.cumsum(np.asarray(saturated, dtype=float))
        broken |= counts / n > bounds.saturated_fraction
    return int(np.argmax(broken)) if broken.any() else None


def rollout_function(
    step: ca.Function, n_steps: int, n_gains: int, stop: bool = False
) -> ca.Function:
    """The whole rollout of ``n_steps`` control periods, as one Function.

    Parameters
    ----------
    step : casadi.Function
        One control period (:func:`model.closed_loop.build_step`).
    n_steps : int
        Number of control periods.
    n_gains : int
        Length of the control law's gain vector.
    stop : bool
        Watch :class:`HardBounds` inside the loop and skip every period after the first that
        breaks one, or after the rollout failed (default False: every period is evaluated).

    Returns
    -------
    casadi.Function
        ``closed_loop_rollout_N(x0, theta_d, dtheta_d, desired, d, noise, gains) -> (p,
        theta_a, tau, alive, saturated)``, every series with one column per period. With
        ``stop``, named ``closed_loop_stopping_rollout_N``, a last input ``bounds`` (3,)
        (:meth:`HardBounds.loop_values`) and a last output ``broken``: 1 from the period that
        broke a bound on. A skipped period repeats the last state, with zero torques and
        angles.
    """
    n_x = step.size1_in(0) - 1  # the state without its alive flag
    n_ee, n_act = step.size1_out(1), step.size1_out(3)
    sizes = [step.size1_in(i) for i in range(1, 6)]
    x0 = ca.MX.sym("x0", n_x)
    names = ("theta_d", "dtheta_d", "desired", "d", "noise")
    series = [ca.MX.sym(name, size, n_steps) for name, size in zip(names, sizes, strict=True)]
    gains = ca.MX.sym("gains", n_gains)
    start = ca.vertcat(x0[0 : 2 * n_ee], 1, x0[2 * n_ee :])
    names_in = ["x0", "theta_d", "dtheta_d", "desired", "d", "noise", "gains"]
    names_out = ["p", "theta_a", "tau", "alive", "saturated"]
    if not stop:
        # The constant inputs are passed once and repeated inside the graph (see the notes).
        accumulate = step.mapaccum("closed_loop_steps", n_steps)
        _, p, theta, tau, alive, saturated, _ = accumulate(
            start, *series, ca.repmat(gains, 1, n_steps)
        )
        return ca.Function(
            f"closed_loop_rollout_{n_steps}",
            [x0, *series, gains],
            [p, theta, tau, alive, saturated],
            names_in,
            names_out,
        )
    watched = _watched_step(step, n_steps, n_ee, n_act)
    accumulate = watched.mapaccum("closed_loop_watched_steps", n_steps)
    bounds = ca.MX.sym("bounds", 3)
    # The watch's state: the previous torques (NaN: no change at the first period), the
    # running sums of squares, the count of saturated periods, the broken flag.
    watch0 = ca.vertcat(ca.DM.nan(n_act), ca.DM.zeros(n_act + 2))
    _, p, theta, tau, alive, saturated, broken = accumulate(
        ca.vertcat(start, watch0), *series, ca.repmat(gains, 1, n_steps),
        ca.repmat(bounds, 1, n_steps),
    )  # fmt: skip
    return ca.Function(
        f"closed_loop_stopping_rollout_{n_steps}",
        [x0, *series, gains, bounds],
        [p, theta, tau, alive, saturated, broken],
        [*names_in, "bounds"],
        [*names_out, "broken"],
    )


def _watched_step(step: ca.Function, n_steps: int, n_ee: int, n_act: int) -> ca.Function:
    """The step and the watch of the bounds, skipped once a bound broke or the rollout failed."""
    n_x = step.size1_in(0)
    inputs = [ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(step.n_in())]
    bounds = ca.SX.sym("bounds", 3)
    xe = ca.SX.sym("xe", n_x + 2 * n_act + 2)
    x, previous, sums = xe[:n_x], xe[n_x : n_x + n_act], xe[n_x + n_act : n_x + 2 * n_act]
    count = xe[n_x + 2 * n_act]
    args = [x, *inputs[1:]]
    x_next, p, theta, tau, alive, saturated, _ = step.call(args)
    sums_next = sums + tau * tau
    count_next = count + saturated
    # Comparisons with NaN are false: no change of torque at the first period.
    ripple = ca.sum1(ca.fabs(tau - previous) > bounds[0]) > 0
    rms = ca.sum1(ca.sqrt(sums_next / n_steps) > bounds[1]) > 0
    share = count_next / n_steps > bounds[2]
    broken = (ripple + rms + share) > 0
    xe_next = ca.vertcat(x_next, tau, sums_next, count_next, broken)
    running = ca.Function(
        "closed_loop_watched_step",
        [xe, *inputs[1:], bounds],
        [xe_next, p, theta, tau, alive, saturated, broken],
    )
    # A skipped period: the state as it was, zero torques and angles, still broken/failed.
    frozen = ca.Function(
        "closed_loop_skipped_step",
        [xe, *inputs[1:], bounds],
        [xe, xe[0:n_ee], ca.SX.zeros(n_act), ca.SX.zeros(n_act), x[2 * n_ee],
         ca.SX(0.0), xe[-1]],
    )  # fmt: skip
    switch = ca.Function.conditional("closed_loop_watch", [running], frozen)
    xm = ca.MX.sym("xe", xe.sparsity())
    names = [*(step.name_in(i) for i in range(1, step.n_in())), "bounds"]
    rest = [ca.MX.sym(n, s.sparsity()) for n, s in zip(names, [*inputs[1:], bounds], strict=True)]
    # Run the period while the rollout is alive and no bound broke (index 0), else skip it.
    index = xm[-1] + (1 - xm[2 * n_ee])
    out = switch(index, xm, *rest)
    return ca.Function(
        "closed_loop_watched_period", [xm, *rest], out,
        ["xe", *names],
        ["xe_next", "p", "theta_a", "tau", "alive", "saturated", "broken"],
    )  # fmt: skip
