"""``it2rrr export``: the tuned controllers and the robot's dynamics as standalone C.

Writes into ``DIR/export/``:

* ``{c}_joint{1,2,3}.c/.h`` for every fuzzy controller ``c`` of the registry: each
  joint's tuned PD-like fuzzy controller with its gains (and, for a controller whose sets
  are tuned, its sets) baked in (see :mod:`fuzzy.export` for the signatures).
  Table 1 is written for ``e = measured - desired``: call them with
  ``e = theta_measured - theta_desired`` (rad) and ``de`` its rate (rad/s); they return
  the joint torque, N m.
* ``robot_forward_dynamics.c/.h``: ``int robot_forward_dynamics(const double p[2],
  const double v[2], const double tau[3], double a[2])``, the end-effector acceleration
  (m/s^2) of the default robot.
* ``robot_inverse_dynamics.c/.h``: ``int robot_inverse_dynamics(const double p[2],
  const double v[2], const double a[2], double preload, double tau[3])``, the
  minimum-norm torques (N m) plus ``preload`` along the null space of J_a^T.
* ``robot_inverse_kinematics``, ``robot_jacobians``, ``robot_state_derivative`` (``.c/.h``):
  what the closed loop needs (signatures in their headers, see
  :func:`fuzzy.export.standalone_c`).
* ``main.c`` (one control period of the loop, printed), ``Makefile`` and ``manifest.json``.

Every function above is C99, needs only ``<math.h>`` (link with ``-lm``), allocates nothing and
has no static state. Beside them:

* ``closed_loop.c`` and ``trajectory_case{I,II}.txt``: the whole closed loop in C, from the
  exported files only, and the desired joints and disturbance of each case
  (``./closed_loop it2 trajectory_caseI.txt``; the table and the output are described in
  :mod:`reports.export.c_loop`);
* ``realtime.c``: the timing harness of the real-time budget (:mod:`reports.export.realtime`),
  and ``inputs_grid_{c}.txt``, inputs over and past each controller's input square
  (:func:`reports.export.realtime.input_grid`) to time it on every kind of input;
* ``closed_loop_check.json``: the C loop of every fuzzy controller on every case against the
  Python rollout of the same tuned gains (largest position and torque differences over
  every period; tolerance 1e-9 m and 1e-6 N m);
* ``realtime.json``: the time of the three joint controllers of one period over 10^6
  periods back to back (median, 99.9th percentile, worst) against the control period, over
  up to 10^4 periods of a periodic task (sleeping to each release, under ``SCHED_FIFO``
  where permitted, with its deadline misses) and on the input grid, the code size and stack
  use of every exported function, and the machine that measured them. ``manifest.json``
  gives each joint's operation count (:func:`fuzzy.export.operation_count`).

Both JSON files say ``"compiled": false`` / ``"measured": false`` with the reason when no C
compiler is found (``$CC``, else ``cc``): nothing is then run. The exit status is 1 when the
C loop departs from the Python loop beyond the tolerance.

``--robot NAME`` exports a described robot other than the paper's into
``DIR/robots/NAME/export/`` instead (:mod:`reports.export.described`): its joint controllers
(tuned from ``DIR/robots/NAME/tune_{c}.json`` where ``it2rrr tune --robot NAME`` wrote one,
else with the gains as arguments), its dynamics and kinematics, the manifest and, for the
tuned controllers, its own C closed loop with its check against the Python loop
(:mod:`reports.export.described_loop`; exit status 1 beyond the tolerance, as above); the
real-time harness is the paper robot's only.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from fuzzy.export import export_function, operation_count, standalone_c
from model import Robot3RRR
from model.codegen import find_compiler
from model.codegen_compiler import PORTABLE_MATH_DIR, PORTABLE_MATH_FLAGS, portable_math_sources
from model.description import list_robots
from reports.config.scenarios import load_config
from reports.control.registry import CONTROLLERS, joint_output_gains
from reports.control.robots import PAPER_ROBOT, ROBOT_HELP, robot_setup
from reports.control.simulators import make_simulator
from reports.export.c_loop import (
    C_FLAGS,
    check_loop,
    compile_objects,
    compile_program,
    loop_inputs,
    trajectory_table,
    unsupported_loop,
)
from reports.export.c_sources import closed_loop_source, harness_source
from reports.export.described import export_described
from reports.export.realtime import REALTIME_PERIODS, input_grid, measure
from reports.files.io import atomic_write_bytes, write_json_atomic
from reports.files.paths import tune_path
from reports.records.typed import TuneRecord
from reports.stages import add_build_argument
from reports.stages.export_fis import write_interchange


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``export``."""
    parser = subparsers.add_parser(
        "export",
        help="write the tuned controllers and the robot dynamics as standalone C",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_build_argument(parser)
    parser.add_argument(
        "--realtime-periods", type=int, default=REALTIME_PERIODS,
        help=f"control periods timed per controller (default {REALTIME_PERIODS:,})",
    )  # fmt: skip
    parser.add_argument("--robot", choices=list_robots(), default=PAPER_ROBOT, help=ROBOT_HELP)
    parser.set_defaults(func=run)
    return parser


MAIN_C = r"""/* One control period of the 3-RRR loop with the exported tuned IT2 controllers.
 * Build: make; run: ./example */
#include <stdio.h>
#include "it2_joint1.h"
#include "it2_joint2.h"
#include "it2_joint3.h"
#include "robot_forward_dynamics.h"
#include "robot_inverse_dynamics.h"

int main(void) {
  /* Measured minus desired active-joint angles (rad) and rates (rad/s). */
  const double e[3] = {0.01, -0.02, 0.005};
  const double de[3] = {-0.1, 0.05, 0.2};
  double tau[3], a[2], tau_id[3];
  const double p[2] = {0.135, 0.30}, v[2] = {0.1, -0.05}, a_des[2] = {1.0, -0.5};
  tau[0] = it2_joint1(e[0], de[0], NULL, NULL);
  tau[1] = it2_joint2(e[1], de[1], NULL, NULL);
  tau[2] = it2_joint3(e[2], de[2], NULL, NULL);
  robot_forward_dynamics(p, v, tau, a);
  robot_inverse_dynamics(p, v, a_des, 0.0, tau_id);
  printf("tau %.17g %.17g %.17g\n", tau[0], tau[1], tau[2]);
  printf("a %.17g %.17g\n", a[0], a[1]);
  printf("tau_id %.17g %.17g %.17g\n", tau_id[0], tau_id[1], tau_id[2]);
  return 0;
}
"""

MAKEFILE = """CC ?= cc
CFLAGS ?= -O2 -std=c99 -Wall
JOINTS := $(patsubst %.c,%.o,$(wildcard *_joint*.c))
LOOP_ROBOT := robot_inverse_kinematics.o robot_jacobians.o robot_state_derivative.o
CONTROLLERS := @CONTROLLERS@
CASES := @CASES@
PERIODS ?= 1000000

# The libm of the project's compiled rollouts, a copy of musl's (portable_math/, its README
# and COPYRIGHT): by default these programs call it too, and compute what the Python loop
# computes, bit for bit, on any CPU. PORTABLE_MATH=0 builds with the target's own libm.
PORTABLE_MATH ?= 1
ifeq ($(PORTABLE_MATH),1)
MATH := $(patsubst %.c,%.o,$(wildcard portable_math/*.c))
MATH_FLAGS := -D_POSIX_C_SOURCE=200809L -include portable_math/portable_math.h
endif

all: example closed_loop realtime

%.o: %.c
\t$(CC) $(CFLAGS) $(MATH_FLAGS) -c $< -o $@

portable_math/%.o: portable_math/%.c
\t$(CC) @MATH_CFLAGS@ -include portable_math/musl_names.h -Iportable_math -c $< -o $@

example: main.o $(JOINTS) robot_forward_dynamics.o robot_inverse_dynamics.o $(MATH)
\t$(CC) $(CFLAGS) -o $@ $^ -lm

# The closed loop: ./closed_loop CONTROLLER trajectory_caseI.txt
closed_loop: closed_loop.o $(JOINTS) $(LOOP_ROBOT) $(MATH)
\t$(CC) $(CFLAGS) -o $@ $^ -lm

# Every controller on every case: loop_CONTROLLER_caseCASE.txt
loops: closed_loop
\tfor c in $(CONTROLLERS); do for k in $(CASES); do \\
\t  ./closed_loop $$c trajectory_case$$k.txt > loop_$${c}_case$$k.txt || exit 1; done; done

realtime: realtime.o $(JOINTS) $(MATH)
\t$(CC) $(CFLAGS) -o $@ $^ -lm

# Time each controller on its own loop's inputs: n_periods median_ns p99.9_ns worst_ns;
# PERIOD_NS=500000 makes it a periodic task (SCHED_FIFO where permitted), misses counted.
timing: realtime loops
\tfor c in none $(CONTROLLERS); do i=$${c#none}; i=$${i:-$(firstword $(CONTROLLERS))}; \\
\t  printf '%s ' $$c; ./realtime $(if $(PERIOD_NS),-p $(PERIOD_NS) -f 80) $$c $(PERIODS) - \\
\t  $(foreach k,$(CASES),loop_$${i}_case$(k).txt) || exit 1; done

clean:
\trm -f *.o portable_math/*.o example closed_loop realtime loop_*.txt

.PHONY: all loops timing clean
"""


def _write_portable_math(out: Path) -> None:
    """Copy the vendored libm (musl's sources, licence and README) into ``out/portable_math``."""
    folder = out / "portable_math"
    notes = [PORTABLE_MATH_DIR / name for name in ("COPYRIGHT", "README.md")]
    headers = sorted(PORTABLE_MATH_DIR.glob("*.h"))
    for source in [*portable_math_sources(), *headers, *notes]:
        atomic_write_bytes(folder / source.name, source.read_bytes())


CHECK_FILE = "closed_loop_check.json"
REALTIME_FILE = "realtime.json"


def _write_controllers(build: Path, out: Path, manifest: dict[str, Any]) -> dict[str, Any]:
    """Write every fuzzy controller's joints; return ``{kind: (tuned vector, is_it2)}``."""
    tuned = {}
    for kind, spec in CONTROLLERS.items():
        if not spec.is_fuzzy or not spec.in_report:
            continue  # the linear PD needs no export: tau = K_o sat(K_p e + K_d de)
        record = TuneRecord.read(tune_path(build, kind), kind)
        k_p, k_d, k_o = joint_output_gains(kind, record.gains)
        controller = spec.fuzzy(record.gains)  # a controller with tuned sets needs them
        with tempfile.TemporaryDirectory() as tmp:
            for joint in range(3):
                name = f"{kind}_joint{joint + 1}"
                baked = (k_p[joint], k_d[joint], k_o[joint])
                c_path, h_path = controller.export_c(tmp, name, gains=baked)
                atomic_write_bytes(out / c_path.name, c_path.read_bytes())
                atomic_write_bytes(out / h_path.name, h_path.read_bytes())
                operations = operation_count(export_function(controller, name, baked))
                manifest["controllers"][name] = dict(
                    zip(("k_p", "k_d", "k_o"), baked, strict=True), operations=operations
                )
        tuned[kind] = (list(record.gains), len(controller.output_names) == 3)
        grid = input_grid(k_p, k_d)
        text = "# e1 e2 e3 de1 de2 de3 (rad, rad/s): the input square and past it, for ./realtime\n"
        text += "".join(" ".join(f"{v:.17g}" for v in row) + "\n" for row in grid)
        atomic_write_bytes(out / f"inputs_grid_{kind}.txt", text.encode())
    return tuned


def _robot_functions(robot: Robot3RRR) -> dict[str, tuple[Any, str]]:
    """The exported robot functions: C name -> (casadi.Function, what it computes)."""
    return {
        "robot_forward_dynamics": (
            robot.forward_dynamics,
            "end-effector acceleration a (m/s^2) from position p (m), velocity v (m/s) and "
            "active-joint torques tau (N m); returns 0 on success.",
        ),
        "robot_inverse_dynamics": (
            robot.inverse_dynamics,
            "minimum-norm active-joint torques tau (N m) for p (m), v (m/s), a (m/s^2), plus "
            "preload (N m) along the null space of J_a^T; returns 0 on success.",
        ),
        "robot_inverse_kinematics": (
            robot.inverse_kinematics,
            "active and passive joint angles theta_a, theta_b (rad) of end-effector position p "
            "(m) on the robot's elbow branch; NaN out of reach; returns 0 on success.",
        ),
        "robot_jacobians": (
            robot.jacobians,
            "joint Jacobians J_a, J_b (3x2, rad/m, column-major) at position p (m), with "
            "theta_dot = J p_dot; returns 0 on success.",
        ),
        "robot_state_derivative": (
            robot.state_derivative,
            "xdot = [v; a] (m/s, m/s^2) of the state x = [p; v] (m, m/s) under active-joint "
            "torques tau (N m): the ODE of the closed loop; returns 0 on success.",
        ),
    }


def _run_c(
    sources: list[Path], tuned: dict[str, Any], scenarios: dict[str, Any],
    tables: dict[str, Path], realtime_periods: int,
) -> tuple[dict[str, Any], dict[str, Any]]:  # fmt: skip
    """Build and run the closed loop and the harness from ``sources``; return both records."""
    compiler = find_compiler()
    reasons = [r for s in scenarios.values() if (r := unsupported_loop(s.loop)) is not None]
    if compiler is None:
        reasons.insert(0, "no C compiler found ($CC, else cc, on PATH)")
    if reasons:
        why = reasons[0] + ": nothing was compiled or run"
        return {"compiled": False, "reason": why}, {"measured": False, "reason": why}
    cc, version = compiler
    gains = {kind: entry[0] for kind, entry in tuned.items()}
    kinds = {kind: entry[1] for kind, entry in tuned.items()}
    period = next(iter(scenarios.values())).loop.control_period
    with tempfile.TemporaryDirectory() as work:
        objects = compile_objects(cc, sources, work)
        program = compile_program(cc, loop_inputs(objects), Path(work) / "closed_loop")
        check, outputs = check_loop(program, gains, scenarios, tables, work)
        check.update(compiler=version, flags=" ".join(C_FLAGS))
        grids = {kind: sources[0].parent / f"inputs_grid_{kind}.txt" for kind in kinds}
        realtime = measure(objects, kinds, outputs, cc=cc, cases=list(scenarios),
                           n_periods=realtime_periods, control_period=period,
                           input_grids=grids)  # fmt: skip
    return check, realtime


def _operations_per_period(manifest: dict[str, Any]) -> dict[str, int]:
    """Per controller, the operations of its three joints: one control period's arithmetic."""
    totals: dict[str, int] = {}
    for name, entry in manifest["controllers"].items():
        kind = name.rsplit("_joint", 1)[0]
        totals[kind] = totals.get(kind, 0) + entry["operations"]["total"]
    return totals


def export(build: Path, *, run_c: bool = True, realtime_periods: int = REALTIME_PERIODS) -> Path:
    """Write every exported file into ``build/export`` and return that folder.

    Parameters
    ----------
    build : Path
        The build folder (holds ``tune_{c}.json`` of every registered controller).
    run_c : bool
        Also build and run the C closed loop and the real-time harness, and write
        ``closed_loop_check.json`` and ``realtime.json`` (needs a C compiler; without one
        both say so).
    realtime_periods : int
        Control periods timed per controller.

    Returns
    -------
    Path
        ``build/export``.
    """
    out = Path(build).resolve() / "export"  # absolute: the compiler runs in a temporary folder
    manifest: dict[str, Any] = {"controllers": {}, "robot": {}}
    tuned = _write_controllers(build, out, manifest)
    robot = Robot3RRR()
    for name, (function, doc) in _robot_functions(robot).items():
        source, header = standalone_c(function, name, doc)
        atomic_write_bytes(out / f"{name}.c", source.encode())
        atomic_write_bytes(out / f"{name}.h", header.encode())
        manifest["robot"][name] = {"inputs": function.name_in(), "outputs": function.name_out()}
    manifest["robot_parameters"] = repr(robot.params)
    kinds = {kind: entry[1] for kind, entry in tuned.items()}
    # The cases of the scenario file, as it2rrr simulate runs them.
    scenarios, _ = load_config()
    tables = {}
    for case, scenario in scenarios.items():
        tables[case] = out / f"trajectory_case{case}.txt"
        simulator = make_simulator(next(iter(tuned)), scenario, compiled=False)
        text = trajectory_table(simulator, f"Case {case}, {scenario.description}")
        atomic_write_bytes(tables[case], text.encode())
    atomic_write_bytes(out / "closed_loop.c", closed_loop_source(kinds).encode())
    atomic_write_bytes(out / "realtime.c", harness_source(kinds).encode())
    atomic_write_bytes(out / "main.c", MAIN_C.encode())
    _write_portable_math(out)
    makefile = MAKEFILE.replace("@CONTROLLERS@", " ".join(kinds))
    makefile = makefile.replace("@MATH_CFLAGS@", " ".join(PORTABLE_MATH_FLAGS))
    atomic_write_bytes(out / "Makefile", makefile.replace("@CASES@", " ".join(tables)).encode())
    manifest["closed_loop"] = {
        "source": "closed_loop.c", "harness": "realtime.c", "flags": " ".join(C_FLAGS),
        "tables": {case: path.name for case, path in tables.items()},
    }  # fmt: skip
    if run_c:
        stems = [*manifest["controllers"], *manifest["robot"], "closed_loop", "realtime"]
        sources = [out / f"{stem}.c" for stem in stems]
        check, realtime = _run_c(sources, tuned, scenarios, tables, realtime_periods)
        if realtime.get("measured"):
            realtime["operations_per_period"] = _operations_per_period(manifest)
        write_json_atomic(out / CHECK_FILE, check)
        write_json_atomic(out / REALTIME_FILE, realtime)
        manifest["closed_loop"].update(check=CHECK_FILE, realtime=REALTIME_FILE)
    # The tuned fuzzy controllers for other tools: MATLAB .fis and IEEE 1855 FML, per joint.
    manifest["interchange"] = {
        kind: [path.name for path in write_interchange(kind, entry[0], out)]
        for kind, entry in tuned.items()
    }
    write_json_atomic(out / "manifest.json", manifest)
    return out


def run(args: argparse.Namespace) -> int:
    """Export, build and run the C closed loop and the harness; return the exit status."""
    if args.realtime_periods < 1:
        print(f"it2rrr export: --realtime-periods must be >= 1, got {args.realtime_periods}",
              file=sys.stderr)  # fmt: skip
        return 2
    if args.robot != PAPER_ROBOT:
        return _run_described(args)
    out = export(args.build, realtime_periods=args.realtime_periods)
    print(f"standalone C written to {out}/ (build everything with: make -C {out})")
    check = json.loads((out / CHECK_FILE).read_text())
    if not check["compiled"]:
        print(f"C closed loop not checked and real-time budget not measured: {check['reason']}")
        return 0
    for kind, cases in check["runs"].items():
        for case, r in cases.items():
            print(f"C loop {kind} Case {case}: max |p_C - p_Python| = "
                  f"{r['max_position_error_m']:.3g} m, max |tau_C - tau_Python| = "
                  f"{r['max_torque_error_Nm']:.3g} N m")  # fmt: skip
    realtime = json.loads((out / REALTIME_FILE).read_text())
    for kind, s in realtime["controllers"].items():
        print(f"C timing {kind}, three joints per period over {realtime['n_periods']:,} periods: "
              f"median {s['median_us']:.2f} us, {realtime['percentile']:g}th percentile "
              f"{s['p999_us']:.1f} us, worst {s['worst_us']:.0f} us (period "
              f"{realtime['control_period_us']:g} us)")  # fmt: skip
    if not check["within_tolerance"]:
        print(f"it2rrr export: the C closed loop departs from the Python loop beyond the "
              f"tolerance, see {out / CHECK_FILE}", file=sys.stderr)  # fmt: skip
        return 1
    return 0


def _run_described(args: argparse.Namespace) -> int:
    """``export --robot NAME`` of a robot other than the paper's; return the exit status."""
    out = export_described(args.build, robot_setup(args.robot), write_interchange)
    manifest = json.loads((out / "manifest.json").read_text())
    for kind, entry in manifest["controllers"].items():
        how = f"tuned ({entry['record']})" if entry["tuned"] else "gains as arguments"
        print(f"{kind}: {len(entry['joints'])} joint controllers, {how}")
    print(f"standalone C of robot {args.robot} written to {out}/")
    loop = manifest["closed_loop"]
    if not loop["generated"]:
        print(f"C closed loop not generated: {loop['reason']}")
        return 0
    check = json.loads((out / loop["check"]).read_text())
    if not check["compiled"]:
        print(f"C closed loop not checked: {check['reason']}")
        return 0
    for kind, cases in check["runs"].items():
        for case, r in cases.items():
            print(f"C loop {kind} Case {case}: max |p_C - p_Python| = "
                  f"{r['max_position_error']:.3g}, max |tau_C - tau_Python| = "
                  f"{r['max_torque_error']:.3g}")  # fmt: skip
    if not check["within_tolerance"]:
        print(f"it2rrr export: the C closed loop departs from the Python loop beyond the "
              f"tolerance, see {out / loop['check']}", file=sys.stderr)  # fmt: skip
        return 1
    return 0
