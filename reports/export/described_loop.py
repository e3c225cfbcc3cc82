"""The closed loop in C of a described robot, from its exported files, checked against Python.

The loop of :mod:`model.simulation` on the ideal plant, as :mod:`reports.export.c_loop`'s
for the paper's 3-RRR, with the robot's sizes: ``n_act`` actuated joints of kinds R or P,
``n_ee`` end-effector coordinates (``x, y`` or ``x, y, phi``). Each period measures the
actuated coordinates ``s = robot_actuated_coordinates(x)`` (rad, or m for a prismatic
joint), feeds every joint controller ``e_i = -wrap(theta_d_i - s_i)`` (no wrap on a P
joint) and ``de_i = -(dtheta_d_i - (J_a v)_i)`` (the negations of the Python law: the
controllers take ``measured - desired``), holds the torques plus the disturbance over the
period and integrates RK4 of ``robot_state_derivative``.

``./closed_loop CONTROLLER TABLE`` prints, after ``#`` comment lines, one line per period:
``t``, the pose (``n_ee``), ``s`` (``n_act``), ``tau`` (``n_act``, N m or N), ``e`` and
``de`` (``n_act`` each), every number with ``%.17g``; the table (:func:`loop_table`) holds
``n_steps control_period substeps`` and the start pose, then per period ``theta_d[n_act]
dtheta_d[n_act] d[n_act]``. Only a tuned controller (its gains baked in) has a loop; a robot
with none gets no ``closed_loop.c``.
"""

from __future__ import annotations

import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reports.export.c_loop import (
    C_FLAGS,
    POSITION_TOLERANCE,
    TORQUE_TOLERANCE,
    compile_objects,
    compile_program,
    loop_differences,
    unsupported_loop,
)
from reports.export.c_sources import PROGRAMS_DIR

__all__ = [
    "LOOP_ROBOT_FUNCTIONS", "cases_on", "check_described_loop", "loop_source", "loop_table",
]  # fmt: skip

#: The robot functions the described loop calls (each exported as ``NAME.c``/``NAME.h``).
LOOP_ROBOT_FUNCTIONS = ("robot_actuated_coordinates", "robot_jacobians", "robot_state_derivative")


def _dispatch(controllers: Mapping[str, bool], n_act: int) -> list[str]:
    """Each tuned controller's ``n_act`` joints as one ``control_<name>`` and their lookup."""
    lines = [f'#include "{name}_joint{j}.h"' for name in controllers for j in range(1, n_act + 1)]
    lines += ["", "typedef void (*control_law)(const double *e, const double *de, double *tau);"]
    for name, is_it2 in controllers.items():
        extra = ", NULL, NULL" if is_it2 else ""
        signature = f"static void control_{name}(const double *e, const double *de, double *tau)"
        lines += ["", signature + " {",
                  *(f"  tau[{j}] = {name}_joint{j + 1}(e[{j}], de[{j}]{extra});"
                    for j in range(n_act)), "}"]  # fmt: skip
    entries = ", ".join(f'{{"{name}", control_{name}}}' for name in controllers)
    lines += [
        "", "static const struct {", "  const char *name;", "  control_law law;",
        f"}} LAWS[] = {{{entries}}};", "",
        "static control_law find_law(const char *name) {", "  size_t i;",
        "  for (i = 0; i < sizeof LAWS / sizeof LAWS[0]; ++i)",
        "    if (strcmp(LAWS[i].name, name) == 0) return LAWS[i].law;", "  return NULL;", "}",
    ]  # fmt: skip
    return lines


# The loop after the table's helpers of programs/closed_loop.c.in (die, next_line,
# parse_numbers, is_count, check_output), with the robot's sizes as macros.
_MAIN = r"""
static void ode(const double *x, const double *u, double *xdot) {
  if (robot_state_derivative(x, u, xdot) != 0) {
    fprintf(stderr, "closed_loop: robot_state_derivative failed\n");
    exit(1);
  }
}

/* Classical RK4 with `substeps` equal substeps, u held (model/integrator.py's order). */
static void rk4(double *x, const double *u, double dt, int substeps) {
  const double h = dt / substeps;
  double k1[N_X], k2[N_X], k3[N_X], k4[N_X], s[N_X];
  int n, i;
  for (n = 0; n < substeps; ++n) {
    ode(x, u, k1);
    for (i = 0; i < N_X; ++i) s[i] = x[i] + 0.5 * h * k1[i];
    ode(s, u, k2);
    for (i = 0; i < N_X; ++i) s[i] = x[i] + 0.5 * h * k2[i];
    ode(s, u, k3);
    for (i = 0; i < N_X; ++i) s[i] = x[i] + h * k3[i];
    ode(s, u, k4);
    for (i = 0; i < N_X; ++i) x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

static double wrap(double angle) { return atan2(sin(angle), cos(angle)); }

int main(int argc, char **argv) {
  static char buf[LINE_MAX_CHARS];
  double head[3 + N_EE], row[3 * N_ACT], x[N_X], s[N_ACT], J_a[N_ACT * N_EE], J_other[N_OTHER];
  double e[N_ACT], de[N_ACT], tau[N_ACT], u[N_ACT], rate;
  long line = 0, n_steps, k;
  int substeps, i, j, status;
  double period;
  control_law law;
  FILE *table;
  if (argc != 3) {
    fprintf(stderr, "usage: %s CONTROLLER TABLE\n", argv[0]);
    return 2;
  }
  law = find_law(argv[1]);
  if (law == NULL) {
    fprintf(stderr, "closed_loop: unknown controller '%s'\n", argv[1]);
    return 2;
  }
  table = fopen(argv[2], "r");
  if (table == NULL) {
    fprintf(stderr, "closed_loop: %s: cannot open the trajectory table: %s\n", argv[2],
            strerror(errno));
    return 2;
  }
  if (!next_line(table, buf, argv[2], &line)) die("expected the header", argv[2], line);
  status = parse_numbers(buf, head, 3 + N_EE);
  if (status <= 0) die("expected 'n_steps control_period substeps p0[N_EE]'", argv[2], line);
  if (!is_count(head[0], MAX_STEPS) || !(head[1] > 0.0) || !is_count(head[2], MAX_SUBSTEPS))
    die("n_steps must be an integer in [1, 1e9], substeps an integer in [1, 1e6] and "
        "control_period > 0 s", argv[2], line);
  n_steps = (long)head[0];
  period = head[1];
  substeps = (int)head[2];
  for (i = 0; i < N_EE; ++i) {
    x[i] = head[3 + i];
    x[N_EE + i] = 0.0;
  }
  printf("# t pose[%d] s[%d] tau[%d] e[%d] de[%d], controller %s\n", N_EE, N_ACT, N_ACT, N_ACT,
         N_ACT, argv[1]);
  for (k = 0; k < n_steps; ++k) {
    if (!next_line(table, buf, argv[2], &line)) die("fewer rows than n_steps", argv[2], line);
    status = parse_numbers(buf, row, 3 * N_ACT);
    if (status <= 0) die("expected theta_d, dtheta_d and d of every joint", argv[2], line);
    if (robot_actuated_coordinates(x, s) != 0 || robot_jacobians(x, J_a, J_other) != 0) {
      fprintf(stderr, "closed_loop: kinematics failed at period %ld\n", k);
      return 1;
    }
    for (i = 0; i < N_ACT; ++i) {
      /* J_a is N_ACT x N_EE, column-major: the rate is J_a v. */
      rate = 0.0;
      for (j = 0; j < N_EE; ++j) rate += J_a[i + N_ACT * j] * x[N_EE + j];
      e[i] = REVOLUTE[i] ? -wrap(row[i] - s[i]) : -(row[i] - s[i]);
      de[i] = -(row[N_ACT + i] - rate);
    }
    law(e, de, tau);
    printf("%.17g", k * period);
    for (i = 0; i < N_EE; ++i) printf(" %.17g", x[i]);
    for (i = 0; i < N_ACT; ++i) printf(" %.17g", s[i]);
    for (i = 0; i < N_ACT; ++i) printf(" %.17g", tau[i]);
    for (i = 0; i < N_ACT; ++i) printf(" %.17g", e[i]);
    for (i = 0; i < N_ACT; ++i) printf(" %.17g", de[i]);
    printf("\n");
    if (ferror(stdout)) check_output();
    for (i = 0; i < N_ACT; ++i) u[i] = tau[i] + row[2 * N_ACT + i];
    rk4(x, u, period, substeps);
    for (i = 0; i < N_X; ++i)
      if (!isfinite(x[i])) {
        fprintf(stderr, "closed_loop: the state is not finite after period %ld\n", k);
        return 1;
      }
  }
  fclose(table);
  check_output();
  return 0;
}
"""


def _helpers() -> str:
    """The table's reading helpers of the paper's loop (everything before its ``ode``)."""
    body = (PROGRAMS_DIR / "closed_loop.c.in").read_text(encoding="utf-8")
    return body.split("static void ode(", 1)[0]


def loop_source(
    controllers: Mapping[str, bool], kinds: Sequence[str], n_ee: int, n_other: int, name: str
) -> str:
    """Return the text of a described robot's ``closed_loop.c``.

    Parameters
    ----------
    controllers : mapping of str to bool
        Tuned controller name to whether it is interval Type-2.
    kinds : sequence of str
        ``"R"`` or ``"P"`` per actuated joint (an R joint's error is wrapped).
    n_ee : int
        End-effector coordinates.
    n_other : int
        Entries of ``robot_jacobians``' second output (the passive joints' Jacobian).
    name : str
        The robot, for the opening comment.
    """
    n_act = len(kinds)
    revolute = ", ".join("1" if kind == "R" else "0" for kind in kinds)
    head = [
        f"/* closed_loop.c: the closed loop of robot {name} from its exported C files only",
        " * (written by it2rrr export --robot; reports/export/described_loop.py). */",
        "#include <errno.h>", "#include <math.h>", "#include <stdio.h>", "#include <stdlib.h>",
        "#include <string.h>",
        *(f'#include "{function}.h"' for function in LOOP_ROBOT_FUNCTIONS),
        f"#define N_ACT {n_act}", f"#define N_EE {n_ee}", "#define N_X (2 * N_EE)",
        f"#define N_OTHER {n_other}",
        f"static const int REVOLUTE[N_ACT] = {{{revolute}}};",
    ]  # fmt: skip
    return "\n".join(head + _dispatch(controllers, n_act)) + "\n" + _helpers() + _MAIN


def loop_table(simulator: Any, description: str) -> str:
    """The trajectory table of a Python simulator on a described robot (module docstring).

    Parameters
    ----------
    simulator : model.simulation.ClosedLoopSimulator
        Supplies the desired actuated coordinates and rates and the disturbance (N, n_act),
        the loop settings and the start pose.
    description : str
        One line on the case, written as a comment.
    """
    settings = simulator.settings
    rows = np.hstack([simulator.theta_desired, simulator.dtheta_desired, simulator.disturbance])
    if not np.all(np.isfinite(rows)):
        raise ValueError("the desired joints or the disturbance are not finite")
    start = [repr(float(c)) for c in simulator.trajectory.start]
    lines = [
        f"# it2rrr closed-loop trajectory table of a described robot: {description}",
        "# n_steps control_period (s) substeps start pose, then per control period:",
        "# theta_d[n_act] dtheta_d[n_act] d[n_act]",
        " ".join([str(rows.shape[0]), repr(float(settings.control_period)),
                  str(settings.substeps), *start]),
    ]  # fmt: skip
    lines += [" ".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def _run(program: Path, kind: str, table: Path, n_act: int, n_ee: int) -> dict[str, np.ndarray]:
    done = subprocess.run([str(program), kind, str(table)], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{program} {kind} {table} failed: {done.stderr.strip()}")
    rows = [line.split() for line in done.stdout.splitlines() if not line.startswith("#")]
    width = 1 + n_ee + 4 * n_act
    if not rows or any(len(row) != width for row in rows):
        raise RuntimeError(f"{program} printed no time series of {width} columns")
    data = np.array(rows, dtype=float)
    return {"p": data[:, 1 : 1 + n_ee], "theta_a": data[:, 1 + n_ee : 1 + n_ee + n_act],
            "tau": data[:, 1 + n_ee + n_act : 1 + n_ee + 2 * n_act]}  # fmt: skip


def check_described_loop(
    cc: str,
    sources: Sequence[Path],
    simulators: Mapping[str, Mapping[str, Any]],
    gains: Mapping[str, Sequence[float]],
    tables: Mapping[str, Path],
) -> dict[str, Any]:
    """Build a described robot's ``closed_loop`` and compare it with the Python rollouts.

    Parameters
    ----------
    cc : str
        The C compiler.
    sources : sequence of Path
        ``closed_loop.c``, the tuned joint controllers and :data:`LOOP_ROBOT_FUNCTIONS`.
    simulators : mapping
        ``{kind: {case: ClosedLoopSimulator}}``, the Python loops on the robot.
    gains : mapping of str to sequence of float
        Per tuned controller, its decision vector.
    tables : mapping of str to Path
        The trajectory table of each case.

    Returns
    -------
    dict
        ``compiled`` (True), ``tolerance``, ``runs`` (``{kind: {case: {n_steps,
        max_position_error, max_torque_error, python_feasible, within_tolerance}}}``) and
        ``within_tolerance`` (every run).
    """
    runs: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory() as work:
        objects = compile_objects(cc, sources, work, C_FLAGS)
        program = compile_program(cc, list(objects.values()), Path(work) / "closed_loop")
        for kind, cases in simulators.items():
            runs[kind] = {}
            for case, simulator in cases.items():
                reason = unsupported_loop(simulator.settings)
                if reason is not None:
                    raise ValueError(f"Case {case}: {reason}")
                result = simulator.simulate(np.asarray(gains[kind], dtype=float))
                n_act, n_ee = result.tau.shape[1], result.p.shape[1]
                series = _run(program, kind, tables[case], n_act, n_ee)
                position, _, torque, ok = loop_differences(series, result)
                runs[kind][case] = {
                    "n_steps": int(result.p.shape[0]), "max_position_error": position,
                    "max_torque_error": torque, "python_feasible": bool(result.feasible),
                    "within_tolerance": ok,
                }  # fmt: skip
    return {
        "compiled": True,
        "tolerance": {"position": POSITION_TOLERANCE, "torque": TORQUE_TOLERANCE},
        "runs": runs,
        "within_tolerance": all(r["within_tolerance"] for c in runs.values() for r in c.values()),
    }


def cases_on(setup: Any, scenarios: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario file's cases the robot admits (a torque disturbance not on a P robot).

    Parameters
    ----------
    setup : reports.control.robots.RobotSetup
        The robot.
    scenarios : mapping of str to Scenario
        The scenario file's cases.
    """
    admitted = {}
    for case, scenario in scenarios.items():
        try:
            admitted[case] = setup.scenario(scenario)
        except ValueError:
            continue  # Case II's torque on prismatic actuators: not a case of this robot
    return admitted
