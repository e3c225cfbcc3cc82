"""``it2rrr study``: the statistical study, a grid of tunings over seeds.

Reads a study file (``reports/study/specs/*.toml``, see :mod:`reports.study.spec`), runs one
tuning per (controller, optimizer, condition, cost, seed) with its held-out evaluations on a
local process pool (``--workers N``, default: every core) or on the workers of a Dask
scheduler (``--scheduler tcp://host:8786``, started by the user's own ``dask scheduler`` and
``dask worker`` processes), and writes into ``--out DIR`` (default
``reports/build/study/<study name>``):

* ``DIR/tasks/*.json``: one record per finished tuning, written the moment it arrives; a
  rerun skips the finished ones, so a killed study loses only the tasks in flight;
* ``DIR/results.parquet``: one row per tuning and one per held-out evaluation;
* ``DIR/figures/*.png`` and ``DIR/summary.json``: the statistics (paired Wilcoxon tests with
  Holm's correction, Hodges-Lehmann shifts with bootstrap intervals, Friedman tests of the
  optimizers), the tables and the verdicts.

Needs the ``study`` extra (``pip install 'it2rrr[study]'``) and the extra of each optimizer
the study names (``optimizers`` for DE and CMA-ES); a missing one is said before any work.

``--verify N`` runs nothing new: it reruns N finished tasks chosen at random (the seed is
printed; ``--verify-seed`` repeats a choice) and requires each new record equal, bit for bit,
to the stored one: a check that a study's results come from this code on this machine. With
no finished task in the study folder it verifies the study's committed results instead
(``reports/results/NAME``, :mod:`reports.study.published`), row by row.

``--publish`` copies a complete run's table and summary into ``reports/results/NAME`` with
their provenance (code version, the study and scenario files' SHA-256, the CPU), to be
committed. ``--from-published`` writes the report's study folder (``--out``) from the
committed results: the statistics and figures recomputed from the table, and, with
``--verify N``, N of its tasks rerun here, the outcome recorded for the page (a difference is
shown there, not an error: single runs may differ in their last digits between CPU kinds).

Exit status: 0 when every task has its record (or every verified task agrees), 1 when some
tasks failed (the others are kept; a rerun retries the failed ones) or a verified task
differs, 2 for a bad study file or output folder, a missing extra, a budget above the cap
without ``--force``, nothing to verify, or a Dask scheduler that cannot be reached or has no
worker; 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import secrets
import sys
from pathlib import Path

import numpy as np

from reports.files.io import check_writable
from reports.files.paths import REPO_ROOT
from reports.stages import positive_int
from reports.study.execute import require_extras, run_study
from reports.study.published import (
    publish,
    published_folder,
    report_summary,
    verify_published,
)
from reports.study.runner import make_tasks
from reports.study.spec import load_spec
from reports.study.store import table_rows, write_table

DEFAULT_OUT = REPO_ROOT / "reports" / "build" / "study"


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``study``."""
    parser = subparsers.add_parser(
        "study",
        help="the statistical study: tunings over seeds, a Parquet table, paired statistics",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--spec", required=True, help="study file, or a name of reports/study/specs"
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a Dask scheduler (tcp://host:8786)")
    where.add_argument("--workers", type=positive_int, help="local processes (default: every core)")
    parser.add_argument("--out", type=Path, help="study folder (default reports/build/study/NAME)")
    parser.add_argument("--rollout-threads", type=positive_int, help="threads per task's rollouts")
    parser.add_argument(
        "--recheck", action="store_true", help="rerun finished tasks; refuse a different result"
    )
    parser.add_argument(
        "--verify", type=positive_int, metavar="N",
        help="rerun N finished tasks chosen at random, require their records bit-identical",
    )  # fmt: skip
    parser.add_argument("--verify-seed", type=int, help="the seed of --verify's choice")
    published = parser.add_mutually_exclusive_group()
    published.add_argument(
        "--publish", action="store_true",
        help="copy a complete run's table and summary into reports/results/NAME, to commit",
    )  # fmt: skip
    published.add_argument(
        "--from-published", action="store_true",
        help="write the report's study folder (--out) from reports/results/NAME",
    )  # fmt: skip
    parser.add_argument(
        "--compare", metavar="NAME",
        help="with --from-published: compare with the committed study NAME seed by seed",
    )  # fmt: skip
    parser.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    parser.add_argument(
        "--force", action="store_true",
        help="run a budget above the cap (reports.study.spec.MAX_BUDGET evaluations per tuning)",
    )  # fmt: skip
    parser.add_argument(
        "--estimate", type=positive_int, nargs="+", metavar="N",
        help="print the study's size and its wall time on N rollouts at once (e.g. 1 2 32 "
        "workers), run nothing",
    )  # fmt: skip
    parser.set_defaults(func=run)
    return parser


def print_estimates(spec, out: Path, tasks, slots: list[int]) -> None:
    """Print the study's size and its wall-time estimate on each number of ``slots``."""
    from reports.study.execute import estimate
    from reports.study.store import finished

    done = finished(out, tasks)
    est = estimate(tasks, done, 1)  # measured once; the estimate scales as 1 / slots
    rates = ", ".join(f"{c} {1e3 * v:.1f} ms ({est['how'][c]})"
                      for c, v in est["seconds_per_rollout"].items())  # fmt: skip
    print(f"study {spec.name}: {est['tasks']} tunings ({est['pending']} to run), "
          f"{est['rollouts']:,} rollouts; per rollout, one thread: {rates}")  # fmt: skip
    for n in slots:
        print(f"  on {n} worker(s): about {est['wall_time_s'] / n / 3600:.2f} h")


def run(args: argparse.Namespace) -> int:
    """Run the study, write its table, statistics, figures and summary; return the status."""
    try:
        return _run(args)
    except KeyboardInterrupt:
        print("it2rrr study: interrupted; the finished tasks' records are kept (a rerun "
              "runs the rest)", file=sys.stderr)  # fmt: skip
        return 130


def verify(spec, out: Path, tasks, args: argparse.Namespace) -> int:
    """Rerun ``args.verify`` finished tasks at random; 0 when each record is the stored one."""
    from reports.study.store import RecordConflictError, finished

    done = [t for t in tasks if t.key in finished(out, tasks)]
    if not done:
        print(f"it2rrr study: nothing to verify: {out} holds no finished task of {spec.name}",
              file=sys.stderr)  # fmt: skip
        return 2
    seed = _seed(args)
    chosen = np.random.default_rng(seed).choice(len(done), min(args.verify, len(done)),
                                                replace=False)  # fmt: skip
    sample = [done[i] for i in sorted(chosen)]
    print(f"study {spec.name}: verifying {len(sample)} of {len(done)} finished tasks "
          f"(--verify-seed {seed})")  # fmt: skip
    try:
        run_ = run_study(spec, out, tasks=sample, workers=args.workers, scheduler=args.scheduler,
                         rollout_threads=args.rollout_threads, recheck=True,
                         progress=not args.no_progress)  # fmt: skip
    except RecordConflictError as error:
        print(f"it2rrr study: verification failed: {error}", file=sys.stderr)
        return 1
    if run_.failures:
        for task, error in run_.failures:
            print(f"it2rrr study: task {task.file_name} failed: {error}", file=sys.stderr)
        return 1
    print(f"study {spec.name}: {len(sample)} tasks verified, each record bit-identical")
    return 0


def _seed(args: argparse.Namespace) -> int:
    return args.verify_seed if args.verify_seed is not None else secrets.randbits(32)


def _run_options(args: argparse.Namespace) -> dict:
    return {"workers": args.workers, "scheduler": args.scheduler,
            "rollout_threads": args.rollout_threads, "progress": not args.no_progress}  # fmt: skip


def publish_run(spec, out: Path) -> int:
    """``--publish``: the complete run in ``out`` into ``reports/results/NAME``."""
    try:
        dest = publish(spec, out)
    except (ValueError, FileNotFoundError) as error:
        print(f"it2rrr study: cannot publish: {error}", file=sys.stderr)
        return 2
    print(f"study {spec.name}: published into {dest} (commit it)")
    return 0


def verify_committed(spec, tasks, args: argparse.Namespace) -> int:
    """``--verify N`` against the committed results; 0 when every rerun row is the published."""
    folder = published_folder(spec.name)
    seed = _seed(args)
    print(f"study {spec.name}: verifying {args.verify} tasks of the committed results {folder} "
          f"(--verify-seed {seed})")  # fmt: skip
    result = verify_published(spec, tasks, folder, args.verify, seed, **_run_options(args))
    if result["reason"]:
        print(f"it2rrr study: nothing to verify: {result['reason']}", file=sys.stderr)
        return 2
    for entry in result["tasks"]:
        if not entry["identical"]:
            print(f"it2rrr study: {entry['file_name']} differs: {entry['difference']}",
                  file=sys.stderr)  # fmt: skip
    across = result["across_versions"]
    print(f"study {spec.name}: {result['identical']} of {result['checked']} tasks bit-identical "
          f"to the committed results on this {result['cpu']}"
          + (f" (committed by code version {across}, rerun by {tasks[0].code_version})"
             if across else ""))  # fmt: skip
    return 0 if result["identical"] == result["checked"] else 1


def from_published(spec, out: Path, tasks, args: argparse.Namespace) -> int:
    """``--from-published``: the report's study folder from the committed results."""
    folder = published_folder(spec.name)
    if not (folder / "results.parquet").is_file():
        print(f"it2rrr study: {folder} holds no committed results of {spec.name}",
              file=sys.stderr)  # fmt: skip
        return 2
    verification = None
    if args.verify:
        verification = verify_published(spec, tasks, folder, args.verify, _seed(args),
                                        **_run_options(args))  # fmt: skip
    compare = None
    if args.compare:
        compare = published_folder(args.compare)
        if not (compare / "results.parquet").is_file():
            print(f"it2rrr study: {compare} holds no committed results to compare with",
                  file=sys.stderr)  # fmt: skip
            return 2
    summary = report_summary(spec, folder, out, verification, compare)
    state = "matches" if summary["published"]["matches"] else "differs from"
    print(f"study {spec.name}: the committed results of code version "
          f"{summary['published']['code_version']} ({state} this checkout's) into "
          f"{out / 'summary.json'}")  # fmt: skip
    return 0


def _run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec, force=args.force)
    require_extras(spec, args.scheduler)
    out = args.out if args.out is not None else DEFAULT_OUT / spec.name
    check_writable(out / "summary.json")
    tasks = make_tasks(spec)
    if args.estimate:
        print_estimates(spec, out, tasks, args.estimate)
        return 0
    if args.publish:
        return publish_run(spec, out)
    if args.from_published:
        return from_published(spec, out, tasks, args)
    if args.verify:
        from reports.study.store import finished

        if not finished(out, tasks) and published_folder(spec.name).is_dir():
            return verify_committed(spec, tasks, args)
        return verify(spec, out, tasks, args)
    # What the end of the run needs, imported at its start: a run of hours must not meet a
    # newer version of its own sources when it writes its summary.
    import reports.study.plots  # noqa: F401
    from reports.study.summary import write_summary

    run_ = run_study(
        spec, out, tasks=tasks, workers=args.workers, scheduler=args.scheduler,
        rollout_threads=args.rollout_threads, recheck=args.recheck,
        progress=not args.no_progress,
    )  # fmt: skip
    rows = table_rows(tasks, run_.records)
    write_table(out, rows)
    summary = write_summary(out, spec, tasks, rows, run_)
    for task, error in run_.failures:
        print(f"it2rrr study: task {task.file_name} failed: {error}", file=sys.stderr)
    print(
        f"study {spec.name}: {len(run_.records)}/{len(tasks)} tunings ({run_.n_run} run now, "
        f"{run_.n_skipped} kept) in {run_.wall_time_s:.1f} s, {run_.rollouts_per_s:.0f} "
        f"rollouts/s; {len(summary['verdicts'])} comparisons; {out / 'summary.json'}"
    )
    return 0 if run_.complete else 1
