"""The operators of Social Spider Optimization, as pure numpy functions.

Every function here is deterministic given its arguments: the random numbers
are drawn by the caller (:mod:`sso._minimize`) in a fixed order and passed in,
so that the same generator state always gives the same search.

Notation follows Cuevas et al. (2013): ``N`` spiders, the first ``n_f`` of
which are females and the rest males; ``w`` are the weights (1 for the best
spider of the current population, 0 for the worst).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


# fdlibm's e_exp.c (Sun Microsystems, 1993; musl's exp until 2018, whose constants these are):
# ln 2 split into a high part with 32 trailing zero bits (k ln2_hi is exact for |k| < 2^20)
# and the rest, and the Remez coefficients of its rational approximation on [-ln2/2, ln2/2].
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
_EXP_P = (
    1.66666666666666019037e-01,
    -2.77777777770155933842e-03,
    6.61375632143793436117e-05,
    -1.65339022054652515390e-06,
    4.13813679705723846039e-08,
)
_EXP_OVERFLOW = 7.09782712893383973096e02  # above: inf
_EXP_UNDERFLOW = -7.45133219101941108420e02  # below: 0


def portable_exp(x: FloatArray) -> FloatArray:
    """``exp(x)`` elementwise from IEEE operations alone: the same bits on every CPU.

    fdlibm's algorithm and branches (< 1 ulp): ``x = k ln2 + r`` with ``|r| <= ln2 / 2``, a
    rational approximation of ``exp(r)``, then ``ldexp(., k)``. Every step is one correctly
    rounded numpy ``+ - * /``, ``trunc`` or ``ldexp``, which no SIMD level changes, where
    numpy's own ``exp`` has an AVX-512 loop that differs from its AVX2 one by an ulp on ~4 %
    of arguments.

    Parameters
    ----------
    x : numpy.ndarray of float64
        Any shape.

    Returns
    -------
    numpy.ndarray of float64
        The shape of ``x``; inf above ~709.78, 0 below ~-745.13, NaN where ``x`` is NaN.
    """
    x = np.asarray(x, dtype=np.float64)
    high = (x.view(np.uint64) >> np.uint64(32)).astype(np.int64) & 0x7FFFFFFF  # of |x|
    with np.errstate(invalid="ignore", over="ignore"):
        # k = round(x / ln 2) beyond 1.5 ln2, +-1 from 0.5 ln2 on, 0 within (as fdlibm).
        k = np.trunc(_INV_LN2 * x + np.copysign(0.5, x))
        k = np.where(high < 0x3FF0A2B2, np.sign(x), k)
        k = np.where((high > 0x3FD62E42) & (high < 0x7FF00000), k, 0.0)
        hi = x - k * _LN2_HI
        lo = k * _LN2_LO
        r = hi - lo
        rr = r * r
        p1, p2, p3, p4, p5 = _EXP_P
        c = r - rr * (p1 + rr * (p2 + rr * (p3 + rr * (p4 + rr * p5))))
        y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
        out = np.ldexp(y, k.astype(np.int64))
    out = np.where(high < 0x3E300000, 1.0 + x, out)  # |x| < 2^-28, +-0 included
    out = np.where(x > _EXP_OVERFLOW, np.inf, out)
    return np.where(x < _EXP_UNDERFLOW, 0.0, out)  # NaN stays NaN: every test is False


def female_count(n_spiders: int, u: float) -> int:
    """Count the females, eq. (43): ``floor((0.9 - 0.25 u) N)``.

    Parameters
    ----------
    n_spiders : int
        Population size ``N`` (at least 2).
    u : float
        Uniform random number in [0, 1), drawn once per run.

    Returns
    -------
    int
        ``N_f``; the males are ``N_m = N - N_f`` (eq. 44).  For ``N >= 2``
        there is always at least one female and one male.
    """
    return int(math.floor((0.9 - 0.25 * u) * n_spiders))


def weights(costs: FloatArray) -> FloatArray:
    """Weights of the spiders for minimisation, eqs. (45)-(47).

    ``w_i = (worst - J_i) / (worst - best)`` with ``best = min J`` and
    ``worst = max J`` over the finite costs of the current population (the
    paper writes the formula for maximisation; this is the same ranking for
    minimisation), so ``w`` lies in [0, 1], the best spider weighs 1 and the
    worst 0.

    Parameters
    ----------
    costs : ndarray, shape (N,)
        Costs of the current population; a failed evaluation is ``+inf``.

    Returns
    -------
    ndarray, shape (N,)
        The weights.  A failed spider (non-finite cost) counts as the worst
        and weighs 0.  When every finite cost is equal (``best == worst``),
        the finite spiders all weigh 1; when no cost is finite, every spider
        weighs 1 (no information, so no preference).
    """
    finite = np.isfinite(costs)
    all_finite = bool(finite.all())
    if all_finite:
        jf = costs
    elif not finite.any():
        return np.ones(costs.shape)
    else:
        jf = np.where(finite, costs, costs[finite].max())
    best = float(jf.min())
    worst = float(jf.max())
    if worst == best:
        return finite.astype(np.float64)
    span = worst - best
    if math.isfinite(span):
        w = (worst - jf) / span
    else:  # the difference of two huge costs overflows: halve both first
        w = (0.5 * worst - 0.5 * jf) / (0.5 * worst - 0.5 * best)
    np.clip(w, 0.0, 1.0, out=w)
    if not all_finite:
        w[~finite] = 0.0
    return w


def median(v: FloatArray) -> float:
    """Return the median of a non-empty 1-D array (as ``np.median``, with less overhead).

    Parameters
    ----------
    v : ndarray, shape (m,)
        Values, m >= 1.

    Returns
    -------
    float
        The middle value, or the mean of the two middle values for even m.
    """
    s = np.sort(v)
    m = s.size
    return float(s[m // 2]) if m % 2 else float((s[m // 2 - 1] + s[m // 2]) / 2.0)


def squared_distances(u: FloatArray) -> FloatArray:
    """Squared Euclidean distances between all pairs of rows of ``u``.

    Parameters
    ----------
    u : ndarray, shape (N, d)
        Positions (normalised to the unit cube, or raw).

    Returns
    -------
    ndarray, shape (N, N)
        ``D2[i, j] = ||u_i - u_j||^2``, computed exactly from the
        differences (no Gram-matrix cancellation), symmetric, zero diagonal.
    """
    diff = u[:, None, :] - u[None, :, :]
    return np.einsum("ijk,ijk->ij", diff, diff)


def move(
    x: FloatArray,
    u: FloatArray,
    w: FloatArray,
    n_f: int,
    pf: float,
    draws: FloatArray,
    noise: FloatArray,
) -> FloatArray:
    """Apply the female and male cooperative operators, eqs. (50)-(52).

    Parameters
    ----------
    x : ndarray, shape (N, d)
        Positions in the original coordinates; the moves are made here.
    u : ndarray, shape (N, d)
        The same positions in the coordinates in which distances are
        measured (the unit cube by default); only used for vibrations and
        nearest-neighbour searches.
    w : ndarray, shape (N,)
        Weights of the current population.
    n_f : int
        Number of females (rows ``0 .. n_f - 1``); the rest are males.
    pf : float
        Probability of the attraction move of a female.
    draws : ndarray, shape (N, 4)
        Uniform numbers in [0, 1): column 0 is ``r_m`` (attraction when
        ``r_m < pf``), columns 1-3 are ``alpha``, ``beta``, ``delta``, one
        scalar per spider (males use ``alpha`` and ``delta`` only).
    noise : ndarray, shape (N, d)
        Uniform numbers in [0, 1): ``rand`` of the noise term
        ``delta (rand - 1/2)``, drawn per coordinate.

    Returns
    -------
    ndarray, shape (N, d)
        The moved positions, not yet brought back into the bounds.

    Notes
    -----
    Females: ``f + s (alpha Vibc (s_c - f) + beta Vibb (s_b - f))
    + delta (rand - 1/2)`` with ``s = +1`` (attraction, probability ``pf``)
    or ``s = -1`` (repulsion, as in the original article; the seed paper's
    eq. 51 prints ``+`` on the first term).  ``s_c`` is the nearest spider
    (either sex) with a strictly larger weight; the best spider has none and
    its ``Vibc`` term is absent.  ``s_b`` is the best spider of the current
    population.  Dominant males (weight strictly above the male median)
    move towards the nearest female with noise; the others move towards the
    weighted mean of the males, without noise (the plain mean when all male
    weights are 0).
    """
    n = x.shape[0]
    d2 = squared_distances(u)
    # exp(-d_ij^2) from IEEE operations alone: numpy's exp takes another SIMD path on a CPU
    # with AVX-512 than on one without, an ulp apart on ~4 % of arguments, and the search
    # amplifies that ulp into another tuning.
    ef = portable_exp(-d2)
    alpha = draws[:, 1]
    beta = draws[:, 2]
    delta = draws[:, 3]
    out = np.empty_like(x)

    # Females.
    xf = x[:n_f]
    heavier = w[None, :] > w[:n_f, None]  # (n_f, N): spider j weighs more than female i
    has_c = heavier.any(axis=1)
    c = np.where(heavier, d2[:n_f], np.inf).argmin(axis=1)
    rows = np.arange(n_f)
    vibc = np.where(has_c, w[c] * ef[rows, c], 0.0)
    b = int(np.argmax(w))
    vibb = w[b] * ef[:n_f, b]
    sign = np.where(draws[:n_f, 0] < pf, 1.0, -1.0)
    social = (alpha[:n_f] * vibc)[:, None] * (x[c] - xf) + (beta[:n_f] * vibb)[:, None] * (
        x[b] - xf
    )
    out[:n_f] = xf + sign[:, None] * social + delta[:n_f, None] * (noise[:n_f] - 0.5)

    # Males.
    xm = x[n_f:]
    wm = w[n_f:]
    dominant = wm > median(wm)
    nearest_f = d2[n_f:, :n_f].argmin(axis=1)
    mrows = np.arange(n - n_f)
    vibf = w[nearest_f] * ef[n_f + mrows, nearest_f]
    am = alpha[n_f:, None]
    dom_move = (
        xm + am * vibf[:, None] * (x[nearest_f] - xm) + delta[n_f:, None] * (noise[n_f:] - 0.5)
    )
    wsum = wm.sum()
    mean = (wm @ xm) / wsum if wsum > 0.0 else xm.mean(axis=0)
    nd_move = xm + am * (mean[None, :] - xm)
    out[n_f:] = np.where(dominant[:, None], dom_move, nd_move)
    return out


def dominant_males(w: FloatArray, n_f: int) -> IntArray:
    """Find the dominant males (indices into the population).

    Parameters
    ----------
    w : ndarray, shape (N,)
        Weights.
    n_f : int
        Number of females.

    Returns
    -------
    ndarray of int
        Indices ``i >= n_f`` with ``w_i`` strictly above the median male
        weight, in increasing order.
    """
    wm = w[n_f:]
    return np.flatnonzero(wm > median(wm)) + n_f


def mating_sets(u: FloatArray, n_f: int, males: IntArray, radius: float) -> list[IntArray]:
    """Females within the mating radius of each dominant male.

    Parameters
    ----------
    u : ndarray, shape (N, d)
        Positions in distance coordinates.
    n_f : int
        Number of females.
    males : ndarray of int
        Dominant males.
    radius : float
        Mating radius (eq. 53) in the same coordinates as ``u``.

    Returns
    -------
    list of ndarray of int
        For each male, the indices of the females ``f`` with
        ``||u_f - u_m|| <= radius``.
    """
    if males.size == 0:
        return []
    diff = u[males][:, None, :] - u[None, :n_f, :]
    d2 = np.einsum("ijk,ijk->ij", diff, diff)
    near = d2 <= radius * radius
    return [np.flatnonzero(row) for row in near]


def brood(x: FloatArray, w: FloatArray, members: IntArray, r: FloatArray) -> FloatArray:
    """One brood by roulette over the weights of the mating set, eq. (54).

    Parameters
    ----------
    x : ndarray, shape (N, d)
        Positions.
    w : ndarray, shape (N,)
        Weights.
    members : ndarray of int
        The mating set ``T^g`` (the females and the male).  Their weights
        sum to a positive number because a dominant male weighs more than
        the male median, hence more than 0.
    r : ndarray, shape (d,)
        Uniform numbers in [0, 1), one per coordinate.

    Returns
    -------
    ndarray, shape (d,)
        The brood: coordinate ``j`` is copied from member ``k`` chosen with
        probability ``w_k / sum(w)``, independently for each coordinate.
    """
    cum = np.cumsum(w[members])
    pick = np.searchsorted(cum, r * cum[-1], side="right")
    np.minimum(pick, members.size - 1, out=pick)
    return x[members[pick], np.arange(x.shape[1])]
