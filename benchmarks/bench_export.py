"""Cost of one call of the exported standalone C (make export), timed by a C harness.

Exports the controllers with fixed demonstration gains (the cost does not depend on them)
and the robot's dynamics, compiles a timing loop with ``cc -O2``, and prints microseconds
per call beside the compiled CasADi path called from Python (which pays Python overhead).
"""

import subprocess
import tempfile
import time
from pathlib import Path

from reports.control.registry import CONTROLLERS, controller
from reports.records.typed import TuneRecord
from reports.stages.export import export

FUZZY = [name for name, spec in CONTROLLERS.items() if spec.fuzzy is not None]

GAINS = [30.0, 30.0, 30.0, 1.0, 1.0, 1.0, 40.0, 40.0, 40.0]
CALLS = 200_000

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "t1_joint1.h"
#include "it2_joint1.h"
#include "robot_forward_dynamics.h"
#include "robot_inverse_dynamics.h"

static double now(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(void) {
  const int n = %d;
  volatile double sink = 0;
  double p[2] = {0.135, 0.30}, v[2] = {0.1, -0.05}, tau[3] = {0.1, -0.2, 0.3}, a[2];
  double t0 = now();
  for (int i = 0; i < n; ++i) sink += t1_joint1(1e-3 * (i %% 100) - 0.05, 0.01);
  double t1 = now();
  for (int i = 0; i < n; ++i) sink += it2_joint1(1e-3 * (i %% 100) - 0.05, 0.01, NULL, NULL);
  double t2 = now();
  for (int i = 0; i < n; ++i) {
    tau[0] = 1e-3 * (i %% 100); robot_forward_dynamics(p, v, tau, a); sink += a[0];
  }
  double t3 = now();
  for (int i = 0; i < n; ++i) {
    a[0] = 1e-3 * (i %% 100); robot_inverse_dynamics(p, v, a, 0.0, tau); sink += tau[0];
  }
  double t4 = now();
  printf("t1_joint1 %%.4f\nit2_joint1 %%.4f\n", 1e6 * (t1 - t0) / n, 1e6 * (t2 - t1) / n);
  printf("robot_forward_dynamics %%.4f\n", 1e6 * (t3 - t2) / n);
  printf("robot_inverse_dynamics %%.4f\n", 1e6 * (t4 - t3) / n);
  return sink == 12345.0;
}
"""


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        build = Path(tmp)
        for kind in FUZZY:
            TuneRecord.given(kind, GAINS).write(build / f"tune_{kind}.json")
        out = export(build)
        (out / "bench.c").write_text(HARNESS % CALLS)
        sources = ["bench.c", "t1_joint1.c", "it2_joint1.c", "robot_forward_dynamics.c",
                   "robot_inverse_dynamics.c"]  # fmt: skip
        subprocess.run(["cc", "-O2", "-std=c99", "-o", "bench", *sources, "-lm"], cwd=out,
                       check=True)  # fmt: skip
        timings = subprocess.run([str(out / "bench")], capture_output=True, text=True).stdout
    law = controller("it2").fuzzy().pd_function
    start = time.perf_counter()
    for _ in range(2000):
        law(0.01, 0.01, 30.0, 1.0, 40.0)
    python_call = (time.perf_counter() - start) / 2000 * 1e6
    print(f"standalone C, one call, {CALLS} calls timed (cc -O2):")
    for line in timings.splitlines():
        name, us = line.split()
        print(f"  {name:<24} {float(us):8.3f} us")
    print(f"  (IT2 through CasADi's VM from Python: {python_call:.1f} us per call)")


if __name__ == "__main__":
    main()
