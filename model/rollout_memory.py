"""How much memory one rollout needs, checked before a simulator allocates any of it."""

from __future__ import annotations

import math
import os

__all__ = ["FLOATS_PER_STEP", "check_rollout_memory"]


#: Float64 values a simulator holds per control step for one rollout, counted from the
#: buffers it allocates: in ``ClosedLoopSimulator.__init__`` the time (1), the desired
#: path, velocity and acceleration (6), their stacked copy (6), the desired joint angles
#: and rates (6), disturbance and noise (6) and their contiguous constant copies (up to 18);
#: per rollout a worker slot (10, model/_workers.py), the batch arrays of ``simulate_many``
#: (10) and the result's series (about 17, model/simulation_result.py). About 80.
FLOATS_PER_STEP = 80


def _memory_cap() -> int:
    """Return the physical memory of the machine, bytes (64 GiB when the OS does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 64 * 2**30


def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024:
            return f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PiB"


def check_rollout_memory(duration: float, control_period: float) -> int:
    """Return the number of control steps of ``duration``; refuse one that cannot fit.

    The estimate is simple and honest, not a measurement: steps x
    :data:`FLOATS_PER_STEP` x 8 bytes, against this machine's physical memory (the cap),
    checked before any buffer is allocated.

    Parameters
    ----------
    duration : float
        Simulated time, s.
    control_period : float
        The loop's control period, s.

    Raises
    ------
    ValueError
        When one rollout would need more memory than the cap (both are said).
    """
    try:
        steps = duration / control_period
    except OverflowError:  # an integer duration past the float range
        steps = math.inf
    if not math.isfinite(steps):  # a duration of 1e308 s overflows here, before round()
        try:
            shown = f"{duration:g}"
        except OverflowError:
            shown = "beyond 1e308"
        raise ValueError(
            f"duration {shown} s is more control periods of {control_period:g} s than a "
            "float holds; shorten the duration"
        )
    n_steps = int(round(steps))
    need, cap = n_steps * FLOATS_PER_STEP * 8, _memory_cap()
    if need > cap:
        raise ValueError(
            f"duration {duration:g} s is {n_steps:,} control periods of {control_period:g} s: "
            f"one rollout would need about {_bytes(need)} of memory (about {FLOATS_PER_STEP} "
            f"floats per step), more than this machine's {_bytes(cap)}; shorten the duration"
        )
    return n_steps
