"""The C programs of the export, as text: the closed loop and the real-time harness.

Both are generated for the exported fuzzy controllers of the registry, and call nothing but
the exported files (the joint controllers ``{c}_joint{1,2,3}`` and, for the loop,
:data:`LOOP_FUNCTIONS`). :mod:`reports.export.c_loop` documents the loop's table and output,
:mod:`reports.export.realtime` the harness.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = [
    "TABLE_FORMAT",
    "LOOP_FUNCTIONS",
    "WARMUP_PERIODS",
    "dispatch_source",
    "closed_loop_source",
    "harness_source",
]

#: Version of the trajectory table's layout (see :mod:`reports.export.c_loop`).
TABLE_FORMAT = 1
#: The robot functions the loop needs, exported by ``it2rrr export`` beside the controllers.
LOOP_FUNCTIONS: tuple[str, ...] = (
    "robot_inverse_kinematics",
    "robot_jacobians",
    "robot_state_derivative",
)
#: Untimed periods of the harness before the timed ones (cold caches, lazy binding of libm).
WARMUP_PERIODS = 1000


def dispatch_source(controllers: Mapping[str, bool]) -> str:
    """C text that includes the joint controllers and looks one up by name.

    It defines ``typedef void (*control_law)(const double e[3], const double de[3],
    double tau[3])``, one ``control_<name>`` per controller (its three joints) and
    ``static control_law find_law(const char *name)`` (NULL for an unknown name).

    Parameters
    ----------
    controllers : mapping of str to bool
        Controller name (``t1``) to whether it is interval Type-2 (its joint functions then
        take the ``y_l``, ``y_r`` out-pointers, passed NULL here).

    Returns
    -------
    str
        C99 text, to be pasted after the standard includes.
    """
    lines = [f'#include "{name}_joint{j}.h"' for name in controllers for j in (1, 2, 3)]
    lines += [
        "",
        "/* The three joint controllers of one control period: e = measured - desired (rad),",
        " * de its rate (rad/s), tau the joint torques (N m). */",
        "typedef void (*control_law)(const double e[3], const double de[3], double tau[3]);",
    ]
    for name, is_it2 in controllers.items():
        extra = ", NULL, NULL" if is_it2 else ""
        lines += [
            "",
            f"static void control_{name}(const double e[3], const double de[3], double tau[3]) {{",
            *(f"  tau[{j}] = {name}_joint{j + 1}(e[{j}], de[{j}]{extra});" for j in range(3)),
            "}",
        ]
    entries = ", ".join(f'{{"{name}", control_{name}}}' for name in controllers)
    lines += [
        "",
        "static const struct {",
        "  const char *name;",
        "  control_law law;",
        f"}} LAWS[] = {{{entries}}};",
        "",
        "static control_law find_law(const char *name) {",
        "  size_t i;",
        "  for (i = 0; i < sizeof LAWS / sizeof LAWS[0]; ++i)",
        "    if (strcmp(LAWS[i].name, name) == 0) return LAWS[i].law;",
        "  return NULL;",
        "}",
        "",
        "static void list_laws(FILE *stream) {",
        "  size_t i;",
        "  for (i = 0; i < sizeof LAWS / sizeof LAWS[0]; ++i)",
        '    fprintf(stream, " %s", LAWS[i].name);',
        '  fprintf(stream, "\\n");',
        "}",
    ]
    return "\n".join(lines) + "\n"


_LOOP_BODY = r"""
#define LINE_MAX_CHARS 4096

static void die(const char *what, const char *path, long line) {
  if (line > 0) fprintf(stderr, "closed_loop: %s:%ld: %s\n", path, line, what);
  else fprintf(stderr, "closed_loop: %s: %s\n", path, what);
  exit(1);
}

/* The next line that is not a comment or blank into buf; 0 at the end of the file. */
static int next_line(FILE *file, char *buf, const char *path, long *line) {
  while (fgets(buf, LINE_MAX_CHARS, file) != NULL) {
    const char *c = buf;
    ++*line;
    if (strchr(buf, '\n') == NULL && !feof(file)) die("line too long", path, *line);
    while (*c == ' ' || *c == '\t') ++c;
    if (*c != '#' && *c != '\n' && *c != '\r' && *c != '\0') return 1;
  }
  return 0;
}

/* Exactly n numbers from buf into x; 0 when the line holds more, fewer or non-numbers. */
static int parse_numbers(const char *buf, double *x, int n) {
  char *end;
  int i;
  for (i = 0; i < n; ++i) {
    x[i] = strtod(buf, &end);
    if (end == buf) return 0;
    buf = end;
  }
  while (*buf == ' ' || *buf == '\t' || *buf == '\n' || *buf == '\r') ++buf;
  return *buf == '\0';
}

static void ode(const double x[4], const double u[3], double xdot[4]) {
  if (robot_state_derivative(x, u, xdot) != 0) {
    fprintf(stderr, "closed_loop: robot_state_derivative failed\n");
    exit(1);
  }
}

/* Classical RK4 with `substeps` equal substeps, u held (model/integrator.py, same order of
 * operations so that the results agree with the Python loop to rounding). */
static void rk4(double x[4], const double u[3], double dt, int substeps) {
  const double h = dt / substeps;
  double k1[4], k2[4], k3[4], k4[4], s[4];
  int n, i;
  for (n = 0; n < substeps; ++n) {
    ode(x, u, k1);
    for (i = 0; i < 4; ++i) s[i] = x[i] + 0.5 * h * k1[i];
    ode(s, u, k2);
    for (i = 0; i < 4; ++i) s[i] = x[i] + 0.5 * h * k2[i];
    ode(s, u, k3);
    for (i = 0; i < 4; ++i) s[i] = x[i] + h * k3[i];
    ode(s, u, k4);
    for (i = 0; i < 4; ++i) x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

static double wrap(double angle) { return atan2(sin(angle), cos(angle)); }

int main(int argc, char **argv) {
  static char buf[LINE_MAX_CHARS];
  double head[5], row[9], x[4], theta_a[3], theta_b[3], J_a[6], J_b[6];
  double e[3], de[3], tau[3], u[3];
  long line = 0, n_steps, k;
  int substeps, i;
  double period;
  control_law law;
  FILE *table;
  if (argc != 3) {
    fprintf(stderr, "usage: %s CONTROLLER TABLE\ncontrollers:", argv[0]);
    list_laws(stderr);
    return 2;
  }
  law = find_law(argv[1]);
  if (law == NULL) {
    fprintf(stderr, "closed_loop: unknown controller '%s'; choose from", argv[1]);
    list_laws(stderr);
    return 2;
  }
  table = fopen(argv[2], "r");
  if (table == NULL) die("cannot open the trajectory table", argv[2], 0);
  if (!next_line(table, buf, argv[2], &line) || !parse_numbers(buf, head, 5))
    die("expected 'n_steps control_period substeps p0_x p0_y'", argv[2], line);
  n_steps = (long)head[0];
  period = head[1];
  substeps = (int)head[2];
  if (n_steps < 1 || (double)n_steps != head[0] || !(period > 0.0) || substeps < 1 ||
      (double)substeps != head[2])
    die("n_steps and substeps must be integers >= 1 and control_period > 0 s", argv[2], line);
  x[0] = head[3];
  x[1] = head[4];
  x[2] = 0.0;
  x[3] = 0.0;
  printf("# t p_x p_y theta_a1 theta_a2 theta_a3 tau1 tau2 tau3 e1 e2 e3 de1 de2 de3\n");
  printf("# s m m rad rad rad N_m N_m N_m rad rad rad rad/s rad/s rad/s\n");
  printf("# controller %s, e = measured - desired (the controllers' input)\n", argv[1]);
  for (k = 0; k < n_steps; ++k) {
    if (!next_line(table, buf, argv[2], &line))
      die("fewer rows than n_steps", argv[2], line);
    if (!parse_numbers(buf, row, 9))
      die("expected 9 numbers: theta_d[3] dtheta_d[3] d[3]", argv[2], line);
    if (robot_inverse_kinematics(x, theta_a, theta_b) != 0 || robot_jacobians(x, J_a, J_b) != 0) {
      fprintf(stderr, "closed_loop: kinematics failed at period %ld\n", k);
      return 1;
    }
    for (i = 0; i < 3; ++i) {
      /* J_a is 3x2, column-major. The Python law computes e = wrap(theta_d - theta_a) and
       * de = dtheta_d - J_a v and negates both for the controllers: the same here. */
      e[i] = -wrap(row[i] - theta_a[i]);
      de[i] = -(row[3 + i] - (J_a[i] * x[2] + J_a[3 + i] * x[3]));
    }
    law(e, de, tau);
    printf("%.17g %.17g %.17g", k * period, x[0], x[1]);
    for (i = 0; i < 3; ++i) printf(" %.17g", theta_a[i]);
    for (i = 0; i < 3; ++i) printf(" %.17g", tau[i]);
    for (i = 0; i < 3; ++i) printf(" %.17g", e[i]);
    for (i = 0; i < 3; ++i) printf(" %.17g", de[i]);
    printf("\n");
    for (i = 0; i < 3; ++i) u[i] = tau[i] + row[6 + i];
    rk4(x, u, period, substeps);
    for (i = 0; i < 4; ++i)
      if (!isfinite(x[i])) {
        fprintf(stderr, "closed_loop: the state is not finite after period %ld\n", k);
        return 1;
      }
  }
  fclose(table);
  return 0;
}
"""


def closed_loop_source(controllers: Mapping[str, bool]) -> str:
    """Return the text of ``closed_loop.c`` for the exported fuzzy controllers.

    Parameters
    ----------
    controllers : mapping of str to bool
        Controller name to whether it is interval Type-2, as in :func:`dispatch_source`.

    Returns
    -------
    str
        C99 source; build it with the joint controllers and :data:`LOOP_FUNCTIONS`
        (``cc -O2 -std=c99 closed_loop.c *_joint*.c robot_*.c -lm``).
    """
    names = ", ".join(controllers)
    head = (
        "/* closed_loop.c: the 3-RRR closed loop from the exported C files only (written by\n"
        " * it2rrr export). Usage: ./closed_loop CONTROLLER TABLE, controllers: "
        f"{names}.\n"
        " * TABLE is a trajectory table (trajectory_case*.txt, format "
        f"{TABLE_FORMAT}); the output, one line\n"
        " * per control period, is described in reports/export/c_loop.py. */\n"
        "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n"
    )
    robot = "".join(f'#include "{name}.h"\n' for name in LOOP_FUNCTIONS)
    return head + robot + dispatch_source(controllers) + _LOOP_BODY


_HARNESS_BODY = r"""
static void no_law(const double e[3], const double de[3], double tau[3]) {
  (void)e; (void)de;
  tau[0] = tau[1] = tau[2] = 0.0;
}

static int by_value(const void *a, const void *b) {
  const long long x = *(const long long *)a, y = *(const long long *)b;
  return (x > y) - (x < y);
}

/* The nearest-rank percentile (per mille) of n sorted values. */
static long long rank(const long long *sorted, long n, long per_mille) {
  long r = (per_mille * n + 999) / 1000;
  return sorted[r < 1 ? 0 : r - 1];
}

/* Append the (e, de) columns of a closed-loop output file to *rows. */
static void read_inputs(const char *path, double **rows, long *n, long *capacity) {
  char buf[4096];
  double v[15];
  long line = 0;
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    fprintf(stderr, "realtime: cannot open %s\n", path);
    exit(1);
  }
  while (fgets(buf, sizeof buf, f) != NULL) {
    char *c = buf, *end;
    int i;
    ++line;
    if (buf[0] == '#' || buf[0] == '\n') continue;
    for (i = 0; i < 15; ++i) {
      v[i] = strtod(c, &end);
      if (end == c) {
        fprintf(stderr, "realtime: %s:%ld: expected the 15 columns of closed_loop\n", path, line);
        exit(1);
      }
      c = end;
    }
    if (*n == *capacity) {
      *capacity = *capacity ? 2 * *capacity : 8192;
      *rows = realloc(*rows, (size_t)*capacity * 6 * sizeof **rows);
      if (*rows == NULL) {
        fprintf(stderr, "realtime: out of memory\n");
        exit(1);
      }
    }
    for (i = 0; i < 6; ++i) (*rows)[6 * *n + i] = v[9 + i];
    ++*n;
  }
  fclose(f);
}

int main(int argc, char **argv) {
  control_law law;
  double *inputs = NULL, tau[3];
  volatile double sink = 0.0;
  long n_inputs = 0, capacity = 0, n_periods, k;
  long long *ns;
  char *end;
  int i;
  if (argc < 5) {
    fprintf(stderr, "usage: %s CONTROLLER|none N_PERIODS DURATIONS|- LOOP_OUTPUT...\n", argv[0]);
    return 2;
  }
  law = strcmp(argv[1], "none") == 0 ? no_law : find_law(argv[1]);
  if (law == NULL) {
    fprintf(stderr, "realtime: unknown controller '%s'; choose from none", argv[1]);
    list_laws(stderr);
    return 2;
  }
  n_periods = strtol(argv[2], &end, 10);
  if (*end != '\0' || n_periods < 1) {
    fprintf(stderr, "realtime: N_PERIODS must be an integer >= 1, got '%s'\n", argv[2]);
    return 2;
  }
  for (i = 4; i < argc; ++i) read_inputs(argv[i], &inputs, &n_inputs, &capacity);
  if (n_inputs == 0) {
    fprintf(stderr, "realtime: the loop output holds no period\n");
    return 1;
  }
  ns = malloc((size_t)n_periods * sizeof *ns);
  if (ns == NULL) {
    fprintf(stderr, "realtime: out of memory for %ld durations\n", n_periods);
    return 1;
  }
  for (k = 0; k < WARMUP_PERIODS; ++k) {
    const double *row = inputs + 6 * (k % n_inputs);
    law(row, row + 3, tau);
    sink += tau[0] + tau[1] + tau[2];
  }
  for (k = 0; k < n_periods; ++k) {
    const double *row = inputs + 6 * (k % n_inputs);
    struct timespec start, stop;
    clock_gettime(CLOCK_MONOTONIC, &start);
    law(row, row + 3, tau);
    clock_gettime(CLOCK_MONOTONIC, &stop);
    sink += tau[0] + tau[1] + tau[2];
    ns[k] = (long long)(stop.tv_sec - start.tv_sec) * 1000000000LL + (stop.tv_nsec - start.tv_nsec);
  }
  if (strcmp(argv[3], "-") != 0) {
    FILE *out = fopen(argv[3], "wb");
    if (out == NULL || fwrite(ns, sizeof *ns, (size_t)n_periods, out) != (size_t)n_periods ||
        fclose(out) != 0) {
      fprintf(stderr, "realtime: cannot write %s\n", argv[3]);
      return 1;
    }
  }
  qsort(ns, (size_t)n_periods, sizeof *ns, by_value);
  printf("%ld %lld %lld %lld\n", n_periods, rank(ns, n_periods, 500), rank(ns, n_periods, 999),
         ns[n_periods - 1]);
  free(ns);
  free(inputs);
  return 0; /* the volatile sink kept every call */
}
"""


def harness_source(controllers: Mapping[str, bool]) -> str:
    """Return the text of ``realtime.c`` for the exported fuzzy controllers.

    Parameters
    ----------
    controllers : mapping of str to bool
        Controller name to whether it is interval Type-2 (see
        :func:`reports.export.c_loop.dispatch_source`).

    Returns
    -------
    str
        C99 source with POSIX timers; build it with the joint controllers
        (``cc -O2 -std=c99 realtime.c *_joint*.c -lm``).
    """
    head = (
        "/* realtime.c: time the exported joint controllers of one control period (written by\n"
        " * it2rrr export; see reports/export/realtime.py). */\n"
        "#define _POSIX_C_SOURCE 199309L\n"
        "#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n#include <time.h>\n"
        f"\n#define WARMUP_PERIODS {WARMUP_PERIODS}\n"
    )
    return head + dispatch_source(controllers) + _HARNESS_BODY
