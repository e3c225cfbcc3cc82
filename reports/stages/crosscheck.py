"""``it2rrr crosscheck``: our reduced forward dynamics against Pinocchio's, on seeded states.

Builds the robot a second time as a Pinocchio model (three serial chains joined at the end
effector by loop-closure constraints, see :mod:`reports.verify.pinocchio_check`) and compares the
end-effector accelerations of both on ``--states`` seeded states of each robot of
:data:`reports.verify.pinocchio_check.ROBOTS`, the default one and one with a payload and unequal
masses. Writes ``--out`` (JSON, atomically): ``ran``, the worst relative and absolute errors,
the task-space mass matrices' worst relative error, the number of states, the seed, the robot
parameters and Pinocchio's version.

Without Pinocchio (package ``pin``, the ``crosscheck`` extra) the record says ``ran: false``
and why, the stage prints that the check was not run and how to install the extra, and
exits 0: nothing is measured, nothing is made up. A
disagreement is a result, not an error: the record says ``agrees: false`` and the stage
still exits 0, so that the report shows it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from reports.files.extras import missing
from reports.files.io import check_writable, write_json_atomic
from reports.stages import positive_int
from reports.verify.crosscheck import crosscheck_record, crosscheck_summary
from reports.verify.pinocchio_check import DEFAULT_SEED, DEFAULT_STATES


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} must be a non-negative integer")
    return value


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``crosscheck``.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The ``it2rrr`` command line's subcommands (from ``add_subparsers``).
    """
    parser = subparsers.add_parser(
        "crosscheck",
        help="check the robot's reduced dynamics against Pinocchio's constrained dynamics",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", type=Path, default=Path("reports/build/crosscheck.json"),
                        help="the JSON record to write (default: %(default)s)")  # fmt: skip
    parser.add_argument("--states", type=positive_int, default=DEFAULT_STATES,
                        help="seeded states per robot (default: %(default)s)")  # fmt: skip
    parser.add_argument("--seed", type=_seed, default=DEFAULT_SEED,
                        help="seed of the states (default: %(default)s)")  # fmt: skip
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the check, write the record; return the exit status (0, also when not run).

    Parameters
    ----------
    args : argparse.Namespace
        ``out`` (path), ``states`` (int) and ``seed`` (int) from :func:`add_parser`.
    """
    out = check_writable(args.out)
    record = crosscheck_record(args.states, args.seed)
    write_json_atomic(out, record)
    print(crosscheck_summary(record))
    if not record["ran"]:
        print(f"crosscheck: the check was NOT run; {out} says why (ran: false)")
        if missing("crosscheck"):
            print("crosscheck: it needs the 'crosscheck' extra: pip install 'it2rrr[crosscheck]'")
    else:
        print(f"crosscheck: written to {out}")
    return 0
