"""The ``it2rrr`` command line: one subcommand per pipeline stage.

Run ``it2rrr --help`` for the list, ``it2rrr SUBCOMMAND --help`` for each one's options.
Bad arguments print a usage message and exit with status 2 (argparse's convention). A
command that needs an extra of ``pyproject.toml`` that is not installed says which one, in
one line, before any work, and exits with status 2 too.
"""

from __future__ import annotations

import os
import platform
import sys

# Before numpy is imported: the CMA-ES of the cma package multiplies through OpenBLAS, whose
# kernels (chosen by CPU model) round differently, and takes numpy's exp, whose AVX-512 loop
# differs from its AVX2 and baseline ones by an ulp; both would make a tuning another one on
# another x86-64 CPU. One kernel and the baseline loops for every it2rrr process (and the
# study's workers, which inherit the environment); a value set by the user is kept.
if platform.machine().lower() in ("x86_64", "amd64") and "numpy" not in sys.modules:
    os.environ.setdefault("OPENBLAS_CORETYPE", "Nehalem")
    os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V3 X86_V4 AVX512_ICL AVX512_SPR")

import argparse  # noqa: E402
import importlib  # noqa: E402
from collections.abc import Sequence  # noqa: E402

from reports.files.extras import MissingExtraError, extra_of  # noqa: E402
from reports.stages import STAGES  # noqa: E402


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every available stage registered."""
    parser = argparse.ArgumentParser(
        prog="it2rrr",
        description="Fuzzy control of a 3-RRR parallel robot: reproduce and extend the paper.",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    for name in STAGES:
        importlib.import_module(f"reports.stages.{name}").add_parser(subparsers)
    return parser


#: Options whose value may start with "-" (a negative number): argparse would otherwise take
#: ``--gains -1,2`` for a missing value followed by an option.
VALUE_OPTIONS = ("--gains", "--seed")


def _join_values(argv: Sequence[str]) -> list[str]:
    """Write ``--option -value`` as ``--option=-value`` for :data:`VALUE_OPTIONS`."""
    out: list[str] = []
    it = iter(argv)
    for token in it:
        if token in VALUE_OPTIONS:
            value = next(it, None)
            out.append(token if value is None else f"{token}={value}")
        else:
            out.append(token)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the chosen stage, return its exit status.

    Exit status: 0 on success, 2 for bad arguments, configuration or files, or a missing
    extra (one line on stderr, no traceback), 3 for an infeasible run (``simulate`` without
    ``--allow-infeasible``, or a tuning where every rollout was infeasible), 130 on Ctrl-C
    (one line).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after ``it2rrr``.
    """
    try:
        parser = build_parser()  # imports every stage: a Ctrl-C may come here already
        args = parser.parse_args(_join_values(sys.argv[1:] if argv is None else argv))
    except KeyboardInterrupt:
        print("it2rrr: interrupted", file=sys.stderr)
        return 130
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:  # a stage with more to say (study) says it itself
        print(f"it2rrr {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, FileNotFoundError, MissingExtraError) as error:  # config, gains, files
        parser.exit(2, f"it2rrr {args.command}: error: {error}\n")
    except ModuleNotFoundError as error:  # an extra's module a command did not check first
        if error.name is None or (extra := extra_of(error.name)) is None:
            raise
        missing = MissingExtraError(extra, (error.name.split(".")[0],))
        parser.exit(2, f"it2rrr {args.command}: error: {missing}\n")


if __name__ == "__main__":
    sys.exit(main())
