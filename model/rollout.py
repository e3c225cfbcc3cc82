"""The rollout: one control period (:func:`model.closed_loop.build_step`) repeated over the steps.

``rollout_function`` wraps the step in ``mapaccum``; the constant inputs (the gains) are passed
once and repeated inside the graph, so that a rollout is one call of one Function.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["rollout_function"]


def rollout_function(step: ca.Function, n_steps: int, n_gains: int) -> ca.Function:
    """The whole rollout of ``n_steps`` control periods, as one Function.

    Parameters
    ----------
    step : casadi.Function
        One control period (:func:`model.closed_loop.build_step`).
    n_steps : int
        Number of control periods.
    n_gains : int
        Length of the control law's gain vector.

    Returns
    -------
    casadi.Function
        ``closed_loop_rollout_N(x0, theta_d, dtheta_d, desired, d, noise, gains) -> (p,
        theta_a, tau, alive, saturated)``, every series with one column per period.
    """
    # The constant inputs are passed once and repeated inside the graph (see the notes).
    accumulate = step.mapaccum("closed_loop_steps", n_steps)
    n_x = step.size1_in(0) - 1  # the state without its alive flag
    x0 = ca.MX.sym("x0", n_x)
    theta_d = ca.MX.sym("theta_d", 3, n_steps)
    dtheta_d = ca.MX.sym("dtheta_d", 3, n_steps)
    desired = ca.MX.sym("desired", 6, n_steps)
    d = ca.MX.sym("d", 3, n_steps)
    noise = ca.MX.sym("noise", 3, n_steps)
    gains = ca.MX.sym("gains", n_gains)
    start = ca.vertcat(x0[0:4], 1, x0[4:])
    _, p, theta, tau, alive, saturated, _ = accumulate(
        start, theta_d, dtheta_d, desired, d, noise, ca.repmat(gains, 1, n_steps)
    )
    return ca.Function(
        f"closed_loop_rollout_{n_steps}",
        [x0, theta_d, dtheta_d, desired, d, noise, gains],
        [p, theta, tau, alive, saturated],
        ["x0", "theta_d", "dtheta_d", "desired", "d", "noise", "gains"],
        ["p", "theta_a", "tau", "alive", "saturated"],
    )
