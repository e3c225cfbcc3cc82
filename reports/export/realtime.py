"""The real-time budget of the exported controllers: time per period, code size, stack use.

:func:`reports.export.c_sources.harness_source` writes ``realtime.c``, which times the three joint
controllers of one control period, ``n`` periods in a row, with
``clock_gettime(CLOCK_MONOTONIC)`` around each period, on the controllers' inputs ``(e, de)``
read from the C closed loop's output (:mod:`reports.export.c_loop`), cycled. Usage::

    ./realtime CONTROLLER N_PERIODS DURATIONS LOOP_OUTPUT...

``CONTROLLER`` is an exported fuzzy controller or ``none`` (an empty period: the timer's own
overhead); ``DURATIONS`` is a file that receives the ``N_PERIODS`` durations as native-endian
int64 nanoseconds, or ``-`` for none. It prints one line
``n_periods median_ns p99.9_ns worst_ns`` (nearest-rank percentiles). The first
:data:`WARMUP_PERIODS` periods run untimed (cold caches, lazy binding of libm).

:func:`measure` links it, runs it and computes the statistics with numpy;
:func:`code_footprint` reads ``size``, ``nm`` and the ``-fstack-usage`` file of each exported
function compiled alone; :mod:`reports.page.realtime` makes the report's table of the
record.
The numbers describe the machine that produced them (:func:`machine`), a shared
general-purpose computer, not a real-time target.
"""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reports.export.c_loop import C_FLAGS, compile_program
from reports.export.c_sources import WARMUP_PERIODS

__all__ = [
    "REALTIME_PERIODS",
    "machine",
    "measure",
    "code_footprint",
    "PROGRAMS",
]

#: Periods timed per controller by ``it2rrr export``.
REALTIME_PERIODS = 1_000_000
#: The percentile reported beside the median and the worst period, %.
PERCENTILE = 99.9


def machine(cc: str, flags: Sequence[str]) -> dict[str, str]:
    """Describe the machine and the compiler that produce the measurements.

    Parameters
    ----------
    cc : str
        The C compiler used.
    flags : sequence of str
        Its flags.

    Returns
    -------
    dict
        ``cpu`` (the first ``model name`` of ``/proc/cpuinfo``, else the platform's
        processor), ``cores``, ``compiler`` (first line of ``cc --version``), ``flags``,
        ``os`` and ``python_platform``.
    """
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    return {"cpu": cpu, "cores": str(os.cpu_count()),
            "compiler": version.splitlines()[0] if version else cc,
            "flags": " ".join(flags), "os": f"{platform.system()} {platform.release()}",
            "python_platform": platform.platform()}  # fmt: skip


def _statistics(ns: np.ndarray) -> dict[str, float]:
    """Median, 99.9th percentile (nearest rank: an observed period), worst and mean, us."""
    us = ns.astype(float) / 1000.0
    return {"median_us": float(np.percentile(us, 50.0, method="inverted_cdf")),
            "p999_us": float(np.percentile(us, PERCENTILE, method="inverted_cdf")),
            "worst_us": float(us.max()), "mean_us": float(us.mean())}  # fmt: skip


def measure(
    objects: Mapping[str, Path],
    controllers: Mapping[str, bool],
    loop_outputs: Mapping[str, Sequence[str | os.PathLike[str]]],
    *,
    cc: str,
    cases: Sequence[str] = (),
    n_periods: int = REALTIME_PERIODS,
    flags: Sequence[str] = C_FLAGS,
    control_period: float = 5e-4,
) -> dict[str, Any]:
    """Link an export's ``realtime``, time every controller, and measure every function.

    Parameters
    ----------
    objects : mapping of str to Path
        :func:`reports.export.c_loop.compile_objects` of the export's sources (``realtime``, the
        joint controllers and the other exported functions), compiled with ``flags``.
    controllers : mapping of str to bool
        The controllers to time, name to whether it is interval Type-2.
    loop_outputs : mapping of str to sequence of path-like
        Per controller, outputs of its C closed loop: their ``(e, de)`` are its inputs (the
        empty period reads the first controller's).
    cc : str
        The C compiler (it links).
    cases : sequence of str
        The cases the loop outputs ran (named in the record).
    n_periods : int
        Timed periods per controller (at least 1).
    flags : sequence of str
        The flags the objects were compiled with (recorded).
    control_period : float
        The budget, s.

    Returns
    -------
    dict
        ``measured`` (True), ``machine`` (:func:`machine`), ``n_periods``,
        ``warmup_periods``, ``control_period_us``, ``timer_overhead`` (an empty period) and
        ``controllers``: per controller ``median_us``, ``p999_us``, ``worst_us``,
        ``mean_us``, ``worst_share_of_period``, ``periods_over_budget`` (timed periods
        longer than the control period) and ``harness_printed`` (the harness's own
        nearest-rank ``median_ns``, ``p999_ns``, ``worst_ns``); ``functions``:
        :func:`code_footprint` of every exported function.

    Raises
    ------
    ValueError
        For ``n_periods < 1``.
    RuntimeError
        When linking or a run fails.
    """
    if isinstance(n_periods, bool) or int(n_periods) != n_periods or n_periods < 1:
        raise ValueError(f"n_periods must be an integer >= 1, got {n_periods!r}")
    record: dict[str, Any] = {
        "measured": True, "machine": machine(cc, flags), "n_periods": int(n_periods),
        "warmup_periods": WARMUP_PERIODS, "control_period_us": control_period * 1e6,
        "inputs": "each controller's (e, de) in its own C closed loop, "
        + " and ".join(f"Case {c}" for c in cases) + ", cycled",
        "percentile": PERCENTILE, "controllers": {},
    }  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        joints = [objects[n] for n in sorted(objects) if "_joint" in n]
        program = compile_program(cc, [objects["realtime"], *joints], Path(tmp) / "rt", flags)
        for name in ("none", *controllers):
            durations = Path(tmp) / f"{name}.bin"
            files = loop_outputs[name if name != "none" else next(iter(controllers))]
            command = [str(program), name, str(int(n_periods)), str(durations)]
            done = subprocess.run(command + [str(p) for p in files],
                                  capture_output=True, text=True)  # fmt: skip
            if done.returncode != 0:
                raise RuntimeError(f"realtime {name} failed: {done.stderr.strip()}")
            printed = [int(v) for v in done.stdout.split()]
            ns = np.fromfile(durations, dtype=np.int64)
            if ns.size != n_periods or len(printed) != 4:
                raise RuntimeError(f"realtime {name}: expected {n_periods} durations")
            stats = _statistics(ns)
            stats["periods_over_budget"] = int(np.count_nonzero(ns > control_period * 1e9))
            stats["harness_printed"] = dict(
                zip(("n_periods", "median_ns", "p999_ns", "worst_ns"), printed, strict=True)
            )
            if name == "none":
                record["timer_overhead"] = stats
            else:
                stats["worst_share_of_period"] = stats["worst_us"] / record["control_period_us"]
                record["controllers"][name] = stats
    record["functions"] = {
        name: code_footprint(obj) for name, obj in sorted(objects.items()) if name not in PROGRAMS
    }
    return record


#: The export's programs (each with a main), not exported functions.
PROGRAMS = frozenset({"main", "closed_loop", "realtime"})
# GCC's .su line: "file:line:column:function<TAB>bytes<TAB>qualifiers"; a function may carry
# a clone suffix (name.constprop.0, name.isra.0).
_SU_LINE = re.compile(
    r"^.*:(?P<function>[A-Za-z_][A-Za-z0-9_.]*)\t(?P<bytes>\d+)\t(?P<kind>[a-z,]+)$"
)


def code_footprint(obj: str | os.PathLike[str]) -> dict[str, Any]:
    """Code size and stack use of one exported function, from its object and ``.su`` file.

    Parameters
    ----------
    obj : path-like
        ``name.o``, an exported ``name.c`` compiled alone with ``-fstack-usage``
        (:func:`reports.export.c_loop.compile_objects`), ``name.su`` beside it; its public
        function is ``name``.

    Returns
    -------
    dict
        ``text_bytes``, ``data_bytes``, ``bss_bytes`` of the object file (``size``);
        ``entry_symbol_bytes``, the machine code of ``name`` itself (``nm``);
        ``stack_bytes``, the stack frame of ``name`` (``.su``); ``stack_bound_bytes``, the
        sum of the frames of every function of the file, a bound on the deepest call chain
        (the generated code has no recursion), not counting libm nor, on x86-64, the
        128-byte red zone a leaf function may use below its frame; ``stack_kind``, GCC's
        qualifiers (``static``: fixed frames).

    Raises
    ------
    RuntimeError
        When ``size`` or ``nm`` is missing or fails, or the object lacks ``name``.
    """
    obj = Path(obj)
    name = obj.stem
    for tool in ("size", "nm"):
        if shutil.which(tool) is None:
            raise RuntimeError(f"{tool} (binutils) is not on PATH: cannot measure code size")
    sizes = _run(["size", "-B", str(obj)]).splitlines()[1].split()
    symbols = {}
    for line in _run(["nm", "-S", "--defined-only", str(obj)]).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tT":
            symbols[parts[3]] = int(parts[1], 16)
    frames = {}
    su = obj.with_suffix(".su")
    if not su.is_file():
        raise RuntimeError(f"{su} is missing: compile {name}.c with -fstack-usage")
    for number, line in enumerate(su.read_text().splitlines(), 1):
        match = _SU_LINE.match(line.rstrip("\n"))
        if match is None:
            raise RuntimeError(f"{su}:{number}: not a stack-usage line: {line!r}")
        frames[match["function"]] = (int(match["bytes"]), match["kind"])
    if name not in symbols or name not in frames:
        raise RuntimeError(f"{obj}: the object defines no function {name}")
    return {"text_bytes": int(sizes[0]), "data_bytes": int(sizes[1]), "bss_bytes": int(sizes[2]),
            "entry_symbol_bytes": symbols[name], "stack_bytes": frames[name][0],
            "stack_bound_bytes": sum(b for b, _ in frames.values()),
            "stack_kind": sorted({k for _, k in frames.values()})}  # fmt: skip


def _run(command: list[str]) -> str:
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()}")
    return done.stdout
