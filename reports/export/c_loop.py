"""The closed loop in C, from the exported files only, and its check against the Python loop.

``closed_loop.c`` (:func:`reports.export.c_sources.closed_loop_source`) is the loop of
:mod:`model.simulation` (measured joints from the inverse kinematics of the true
end-effector position, ``e = wrap(theta_d - theta_a)``, ``de = dtheta_d - J_a v``, the three
tuned joint controllers held over the period, RK4 of the reduced dynamics with the
disturbance added to the torque), calling nothing but the exported ``{c}_joint{1,2,3}``
controllers and ``robot_inverse_kinematics``, ``robot_jacobians`` and
``robot_state_derivative``. The exported controllers take ``e = measured - desired``
(Table 1's convention, see :mod:`reports.control.registry`), so the loop feeds them
``-wrap(theta_d - theta_a)`` and ``-(dtheta_d - J_a v)``, the negations the Python law
applies.

Usage: ``./closed_loop CONTROLLER TABLE`` prints one line per control period::

    t p_x p_y theta_a1 theta_a2 theta_a3 tau1 tau2 tau3 e1 e2 e3 de1 de2 de3

(s, m, rad, N m, then the controllers' inputs ``measured - desired`` in rad and rad/s), every
number with ``%.17g``, after comment lines starting with ``#``; ``p``, ``theta_a`` and ``e``
describe the state at the start of the period, ``tau`` the torque held over it (without the
disturbance), as :class:`model.simulation.SimulationResult` does.

The trajectory table (:func:`trajectory_table`, format 1) is text: comment lines starting with
``#``, then one line ``n_steps control_period substeps p0_x p0_y`` (s, m; the robot starts at
rest at ``p0``), then ``n_steps`` lines ``theta_d[3] dtheta_d[3] d[3]`` (rad, rad/s, N m: the
desired active joints and the disturbance torque of period ``k``, ``t = k control_period``),
every number as Python's ``repr`` writes it (the shortest text that reads back bit-exact).

The C loop is the ideal loop (exact sensors, ideal drives; :func:`unsupported_loop` says when
a scenario asks for more) and does not detect failures (workspace, singularity, divergence)
as the Python loop does; it stops with an error on a non-finite state.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from model.codegen_compiler import PORTABLE_MATH_HEADER, compiler_version, portable_math_objects
from reports.export.c_sources import LOOP_FUNCTIONS, TABLE_FORMAT

__all__ = [
    "C_FLAGS",
    "MATH_FLAGS",
    "POSITION_TOLERANCE",
    "TORQUE_TOLERANCE",
    "unsupported_loop",
    "trajectory_table",
    "compile_objects",
    "compile_program",
    "loop_inputs",
    "run_closed_loop",
    "compare",
    "loop_differences",
    "check_loop",
]

#: Flags of every C build of the export (the exported Makefile's default CFLAGS). Without
#: -ffast-math and without FMA contraction (-std=c99 turns GCC's off) the arithmetic is IEEE
#: and matches CasADi's compiled rollout to rounding.
C_FLAGS: tuple[str, ...] = ("-O2", "-std=c99", "-Wall")
#: What the checks add: the vendored libm the project's compiled rollouts call
#: (:mod:`model.codegen`), so that the C loop computes with the same sines and arc cosines as
#: the rollout it is compared with, on any CPU. The header includes <math.h> before the
#: sources' own lines, so the feature-test macro the real-time harness defines
#: (clock_nanosleep) is set here first, to the same value.
MATH_FLAGS: tuple[str, ...] = (
    "-D_POSIX_C_SOURCE=200809L", "-include", str(PORTABLE_MATH_HEADER),
)  # fmt: skip
#: Largest admissible difference of the C loop from the Python loop, per period: m, N m.
POSITION_TOLERANCE = 1e-9
TORQUE_TOLERANCE = 1e-6
#: Columns of the C loop's output, in order.
COLUMNS: tuple[str, ...] = (
    "t", "p_x", "p_y", "theta_a1", "theta_a2", "theta_a3", "tau1", "tau2", "tau3",
    "e1", "e2", "e3", "de1", "de2", "de3",
)  # fmt: skip


def unsupported_loop(settings: Any) -> str | None:
    """Why the C loop cannot reproduce a loop's settings, or None when it can.

    The C loop is the ideal one: exact angle measurements, the true joint rates, drives
    that apply the command at once and unlimited. Settings objects without sensor or drive
    models are ideal.

    Parameters
    ----------
    settings : model.simulation.LoopSettings
        The scenario's loop settings.

    Returns
    -------
    str or None
    """
    for part in ("sensors", "drive"):
        model = getattr(settings, part, None)
        if model is None:
            continue
        if not dataclasses.is_dataclass(model) or model != type(model)():
            return (
                f"the scenario's {part} ({model!r}) are not the ideal ones, and the C loop "
                "models ideal sensors and drives only"
            )
    return None


def trajectory_table(simulator, description: str) -> str:
    """Return the trajectory table (format :data:`TABLE_FORMAT`) of a Python simulator.

    The desired joints and the disturbance are the very arrays the Python rollout uses, so
    the C loop and the Python loop run on the same inputs, bit for bit.

    Parameters
    ----------
    simulator : model.simulation.ClosedLoopSimulator
        Supplies ``theta_desired`` and ``dtheta_desired`` (N, 3), ``disturbance`` (N, 3),
        ``settings`` (control period, substeps) and ``trajectory.start`` (m).
    description : str
        One line on the case, written as a comment.

    Returns
    -------
    str
        The table's text.
    """
    settings = simulator.settings
    rows = np.hstack([simulator.theta_desired, simulator.dtheta_desired, simulator.disturbance])
    if not np.all(np.isfinite(rows)):
        raise ValueError("the desired joints or the disturbance are not finite")
    start = [float(c) for c in simulator.trajectory.start]
    lines = [
        f"# it2rrr closed-loop trajectory table, format {TABLE_FORMAT}: {description}",
        "# n_steps control_period (s) substeps p0_x p0_y (m), then one row per control period:",
        "# theta_d[3] (rad) dtheta_d[3] (rad/s) d[3] (N m)",
        " ".join(
            [str(rows.shape[0]), repr(float(settings.control_period)), str(settings.substeps)]
            + [repr(c) for c in start]
        ),
    ]
    lines += [" ".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def compile_objects(
    cc: str,
    sources: Sequence[str | os.PathLike[str]],
    folder: str | os.PathLike[str],
    flags: Sequence[str] = C_FLAGS,
    portable_math: bool = True,
) -> dict[str, Path]:
    """Compile each C source alone into ``folder/stem.o``, with its ``stem.su`` beside it.

    ``-fstack-usage`` (GCC, Clang) writes each function's stack frame into the ``.su``
    file; it does not change the code. The sources compile in parallel, one per core.

    Parameters
    ----------
    cc : str
        The C compiler (e.g. ``model.codegen.find_compiler()[0]``).
    sources : sequence of path-like
        The ``.c`` files (distinct stems).
    folder : path-like
        Where the objects go (it must exist).
    flags : sequence of str
        Compiler flags (default :data:`C_FLAGS`).
    portable_math : bool
        Send the sources' libm calls to the vendored libm (:data:`MATH_FLAGS`, default);
        link the objects with :func:`compile_program` of the same setting.

    Returns
    -------
    dict of str to pathlib.Path
        Stem to object file, in the order of ``sources``.

    Raises
    ------
    RuntimeError
        When the compiler fails on a source, with its messages.
    """
    folder = Path(folder)
    flags = [*flags, *MATH_FLAGS] if portable_math else list(flags)

    def build(source: Path) -> Path:
        obj = folder / f"{source.stem}.o"
        command = [cc, *flags, "-fstack-usage", "-c", str(source), "-o", str(obj)]
        done = subprocess.run(command, capture_output=True, text=True, cwd=folder)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr.strip()}")
        return obj

    paths = [Path(s) for s in sources]
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        objects = list(pool.map(build, paths))
    return {p.stem: obj for p, obj in zip(paths, objects, strict=True)}


def compile_program(
    cc: str,
    inputs: Sequence[str | os.PathLike[str]],
    output: str | os.PathLike[str],
    flags: Sequence[str] = C_FLAGS,
    portable_math: bool = True,
) -> Path:
    """Compile and link C sources or objects into an executable, linked with ``-lm``.

    Parameters
    ----------
    cc : str
        The C compiler (e.g. ``model.codegen.find_compiler()[0]``).
    inputs : sequence of path-like
        The ``.c`` or ``.o`` files.
    output : path-like
        The executable to write.
    flags : sequence of str
        Compiler flags (default :data:`C_FLAGS`).
    portable_math : bool
        Compile sources against, and link, the vendored libm (default; the objects of
        :func:`compile_objects` must have been built the same way).

    Returns
    -------
    pathlib.Path
        ``output``.

    Raises
    ------
    RuntimeError
        When the compiler fails, with its messages.
    """
    math = _math_objects(cc) if portable_math else []
    flags = [*flags, *MATH_FLAGS] if portable_math else list(flags)
    command = [cc, *flags, "-o", str(output), *(str(s) for s in inputs), *map(str, math), "-lm"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr.strip()}")
    return Path(output)


def _math_objects(cc: str) -> list[Path]:
    return portable_math_objects(cc, compiler_version(cc) or "unknown")


def loop_inputs(objects: Mapping[str, Path]) -> list[Path]:
    """The objects ``closed_loop`` links: its own, the joint controllers, the robot functions.

    Parameters
    ----------
    objects : mapping of str to Path
        :func:`compile_objects` of an export's sources.

    Returns
    -------
    list of Path
    """
    names = ["closed_loop", *sorted(n for n in objects if "_joint" in n), *LOOP_FUNCTIONS]
    return [objects[n] for n in names]


def run_closed_loop(
    executable: str | os.PathLike[str],
    controller: str,
    table: str | os.PathLike[str],
    output: str | os.PathLike[str] | None = None,
) -> dict[str, np.ndarray]:
    """Run the C closed loop and read its time series.

    Parameters
    ----------
    executable : path-like
        The built ``closed_loop``.
    controller : str
        An exported fuzzy controller (``t1``).
    table : path-like
        A trajectory table.
    output : path-like, optional
        Also keep the program's output (the text) in this file.

    Returns
    -------
    dict of str to numpy.ndarray
        ``t`` (N,), s; ``p`` (N, 2), m; ``theta_a`` (N, 3), rad; ``tau`` (N, 3), N m;
        ``e`` and ``de`` (N, 3), the controllers' inputs (measured - desired), rad and rad/s.

    Raises
    ------
    RuntimeError
        When the program fails or prints something else than its time series.
    """
    done = subprocess.run([str(executable), controller, str(table)], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{executable} {controller} {table} failed: {done.stderr.strip()}")
    if output is not None:
        Path(output).write_text(done.stdout)
    rows = [line.split() for line in done.stdout.splitlines() if not line.startswith("#")]
    if not rows or any(len(row) != len(COLUMNS) for row in rows):
        raise RuntimeError(f"{executable} printed no time series of {len(COLUMNS)} columns")
    data = np.array(rows, dtype=float)
    return {"t": data[:, 0], "p": data[:, 1:3], "theta_a": data[:, 3:6], "tau": data[:, 6:9],
            "e": data[:, 9:12], "de": data[:, 12:15]}  # fmt: skip


def compare(c_series: Mapping[str, np.ndarray], result) -> dict[str, object]:
    """Largest differences of the C loop from the Python rollout, over every period.

    Parameters
    ----------
    c_series : mapping
        :func:`run_closed_loop`'s output.
    result : model.simulation.SimulationResult
        The Python rollout of the same controller, gains and case.

    Returns
    -------
    dict
        ``max_position_error_m``, ``max_joint_error_rad``, ``max_torque_error_Nm``,
        ``n_steps``, ``python_feasible`` and ``within_tolerance`` (positions within
        :data:`POSITION_TOLERANCE` and torques within :data:`TORQUE_TOLERANCE` at every
        period, and a feasible Python rollout).
    """
    position, joints, torque, ok = loop_differences(c_series, result)
    return {"n_steps": int(result.p.shape[0]), "max_position_error_m": position,
            "max_joint_error_rad": joints, "max_torque_error_Nm": torque,
            "python_feasible": bool(result.feasible), "within_tolerance": ok}  # fmt: skip


def loop_differences(
    c_series: Mapping[str, np.ndarray], result
) -> tuple[float, float, float, bool]:
    """The largest differences of a C loop's series from the Python rollout, and the verdict.

    Parameters
    ----------
    c_series : mapping
        ``p``, ``theta_a`` and ``tau`` of the C loop, one row per period.
    result : model.simulation.SimulationResult
        The Python rollout of the same controller, gains and case.

    Returns
    -------
    tuple
        The largest position, actuated-coordinate and effort differences, and whether the
        Python rollout is feasible with positions within :data:`POSITION_TOLERANCE` and
        efforts within :data:`TORQUE_TOLERANCE` at every period.

    Raises
    ------
    ValueError
        When the two loops ran different numbers of periods.
    """
    if c_series["p"].shape != result.p.shape:
        raise ValueError(
            f"the C loop ran {c_series['p'].shape[0]} periods, the Python loop {result.p.shape[0]}"
        )
    position = float(np.max(np.abs(c_series["p"] - result.p)))
    joints = float(np.max(np.abs(c_series["theta_a"] - result.theta_a)))
    torque = float(np.max(np.abs(c_series["tau"] - result.tau)))
    ok = bool(result.feasible and position <= POSITION_TOLERANCE and torque <= TORQUE_TOLERANCE)
    return position, joints, torque, ok


def check_loop(
    program: str | os.PathLike[str],
    gains: Mapping[str, Sequence[float]],
    scenarios: Mapping[str, Any],
    tables: Mapping[str, str | os.PathLike[str]],
    work: str | os.PathLike[str],
) -> tuple[dict[str, Any], dict[str, list[Path]]]:
    """Run an export's ``closed_loop`` and compare it with the Python rollouts.

    Parameters
    ----------
    program : path-like
        The built ``closed_loop`` (:func:`compile_program` of :func:`loop_inputs`).
    gains : mapping of str to sequence of float
        Per exported controller, the 9 gains baked into its joint files.
    scenarios : mapping of str to reports.config.scenarios.Scenario
        The cases, by name.
    tables : mapping of str to path-like
        The trajectory table of each case.
    work : path-like
        A scratch folder for the loop's outputs.

    Returns
    -------
    record : dict
        ``compiled`` (True), ``tolerance`` (m, N m), ``runs``
        (``{controller: {case: compare(...)}}``) and ``within_tolerance`` (every run).
    outputs : dict of str to list of Path
        Per controller, the loop's output files, one per case (the harness's inputs).

    Raises
    ------
    ValueError
        For a case whose loop settings the C loop does not model (:func:`unsupported_loop`).
    """
    from reports.control.simulators import make_simulator

    work = Path(work)
    runs: dict[str, dict[str, Any]] = {}
    outputs: dict[str, list[Path]] = {}
    for kind, row in gains.items():
        runs[kind], outputs[kind] = {}, []
        for case, scenario in scenarios.items():
            reason = unsupported_loop(scenario.loop)
            if reason is not None:
                raise ValueError(f"Case {case}: {reason}")
            result = make_simulator(kind, scenario).simulate(np.asarray(row, dtype=float))
            output = work / f"loop_{kind}_case{case}.txt"
            series = run_closed_loop(program, kind, tables[case], output)
            runs[kind][case] = compare(series, result)
            outputs[kind].append(output)
    record = {
        "compiled": True,
        "tolerance": {"position_m": POSITION_TOLERANCE, "torque_Nm": TORQUE_TOLERANCE},
        "runs": runs,
        "within_tolerance": all(r["within_tolerance"] for c in runs.values() for r in c.values()),
    }  # fmt: skip
    return record, outputs
