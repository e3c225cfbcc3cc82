"""Generic fixed-step Runge-Kutta 4 integrator as a CasADi Function."""

from __future__ import annotations

import numbers

import casadi as ca


def rk4_step(ode: ca.Function, n_substeps: int = 1) -> ca.Function:
    """Build one classical RK4 step (with optional equal substeps) of ``xdot = ode(x, u)``.

    Parameters
    ----------
    ode : casadi.Function
        Two inputs ``(x (n,), u (m,))`` and first output ``xdot (n,)``; for example
        ``Robot3RRR().state_derivative`` (x = [p; v], u = tau).
    n_substeps : int
        Number of RK4 substeps of length ``dt / n_substeps`` inside one call (>= 1).

    Returns
    -------
    casadi.Function
        ``rk4_<ode name>(x (n,), u (m,), dt (s)) -> x_next (n,)``, SX-based (``ode`` is inlined
        when it is SX-based), with ``u`` held constant over the step (zero-order hold).

    Raises
    ------
    TypeError
        ``ode`` is not a casadi.Function or ``n_substeps`` not an integer.
    ValueError
        ``ode`` does not have two vector inputs and a first output shaped like ``x``, or
        ``n_substeps < 1``.
    """
    if not isinstance(ode, ca.Function):
        raise TypeError(f"ode must be a casadi.Function, got {type(ode).__name__}")
    if isinstance(n_substeps, bool) or not isinstance(n_substeps, numbers.Integral):
        raise TypeError(f"n_substeps must be an integer, got {n_substeps!r}")
    if n_substeps < 1:
        raise ValueError(f"n_substeps={n_substeps} must be at least 1")
    if ode.n_in() != 2 or ode.n_out() < 1:
        raise ValueError(
            f"ode {ode.name()!r} must have inputs (x, u) and output xdot, "
            f"got {ode.n_in()} inputs and {ode.n_out()} outputs"
        )
    n_state = ode.size1_in(0)
    if ode.size2_in(0) != 1 or ode.size_out(0) != (n_state, 1):
        raise ValueError(
            f"ode {ode.name()!r}: x must be a column ({ode.size_in(0)}) and xdot must match it "
            f"(got {ode.size_out(0)})"
        )
    x = ca.SX.sym("x", n_state)
    u = ca.SX.sym("u", ode.sparsity_in(1))
    dt = ca.SX.sym("dt")
    h = dt / int(n_substeps)
    state = x
    for _ in range(int(n_substeps)):
        k1 = ode(state, u)
        k2 = ode(state + 0.5 * h * k1, u)
        k3 = ode(state + 0.5 * h * k2, u)
        k4 = ode(state + h * k3, u)
        state = state + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function(f"rk4_{ode.name()}", [x, u, dt], [state], ["x", "u", "dt"], ["x_next"])
