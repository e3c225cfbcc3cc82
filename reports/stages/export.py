"""``it2rrr export``: the tuned controllers and the robot's dynamics as standalone C.

Writes into ``DIR/export/``:

* ``{c}_joint{1,2,3}.c/.h`` for every fuzzy controller ``c`` of the registry: each
  joint's tuned PD-like fuzzy controller with its gains baked in (see :mod:`fuzzy.export`
  for the signatures).
  Table 1 is written for ``e = measured - desired``: call them with
  ``e = theta_measured - theta_desired`` (rad) and ``de`` its rate (rad/s); they return
  the joint torque, N m.
* ``robot_forward_dynamics.c/.h``: ``int robot_forward_dynamics(const double p[2],
  const double v[2], const double tau[3], double a[2])``, the end-effector acceleration
  (m/s^2) of the default robot.
* ``robot_inverse_dynamics.c/.h``: ``int robot_inverse_dynamics(const double p[2],
  const double v[2], const double a[2], double preload, double tau[3])``, the
  minimum-norm torques (N m) plus ``preload`` along the null space of J_a^T.
* ``main.c`` (one control period of the loop, printed), ``Makefile`` and ``manifest.json``.

Every file is C99, needs only ``<math.h>`` (link with ``-lm``), allocates nothing and has
no static state.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from fuzzy.export import standalone_c
from model import Robot3RRR
from reports.artifacts import tune_path
from reports.controllers import CONTROLLERS, joint_gains
from reports.files import atomic_write_bytes, write_json_atomic
from reports.records import TuneRecord


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``export``."""
    parser = subparsers.add_parser(
        "export",
        help="write the tuned controllers and the robot dynamics as standalone C",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--build", type=Path, default=Path("reports/build"), help="build folder")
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
SOURCES := $(wildcard *_joint*.c) robot_forward_dynamics.c robot_inverse_dynamics.c

example: main.c $(SOURCES)
\t$(CC) $(CFLAGS) -o $@ $^ -lm

clean:
\trm -f example
"""


def export(build: Path) -> Path:
    """Write every exported file into ``build/export`` and return that folder."""
    out = build / "export"
    manifest: dict[str, object] = {"controllers": {}, "robot": {}}
    for kind, spec in CONTROLLERS.items():
        if spec.fuzzy is None:
            continue  # the linear PD needs no export: tau = K_o sat(K_p e + K_d de)
        k_p, k_d, k_o = joint_gains(TuneRecord.read(tune_path(build, kind), kind).gains)
        controller = spec.fuzzy()
        with tempfile.TemporaryDirectory() as tmp:
            for joint in range(3):
                name = f"{kind}_joint{joint + 1}"
                baked = (k_p[joint], k_d[joint], k_o[joint])
                c_path, h_path = controller.export_c(tmp, name, gains=baked)
                atomic_write_bytes(out / c_path.name, c_path.read_bytes())
                atomic_write_bytes(out / h_path.name, h_path.read_bytes())
                manifest["controllers"][name] = {"k_p": baked[0], "k_d": baked[1], "k_o": baked[2]}
    robot = Robot3RRR()
    functions = {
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
    }
    for name, (function, doc) in functions.items():
        source, header = standalone_c(function, name, doc)
        atomic_write_bytes(out / f"{name}.c", source.encode())
        atomic_write_bytes(out / f"{name}.h", header.encode())
        manifest["robot"][name] = {
            "inputs": function.name_in(),
            "outputs": function.name_out(),
        }
    manifest["robot_parameters"] = repr(robot.params)
    atomic_write_bytes(out / "main.c", MAIN_C.encode())
    atomic_write_bytes(out / "Makefile", MAKEFILE.encode())
    write_json_atomic(out / "manifest.json", manifest)
    return out


def run(args: argparse.Namespace) -> int:
    """Export; return the exit status."""
    out = export(args.build)
    print(f"standalone C written to {out}/ (build the example with: make -C {out})")
    return 0
