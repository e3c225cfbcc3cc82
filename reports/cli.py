"""The ``it2rrr`` command line: one subcommand per pipeline stage.

Run ``it2rrr --help`` for the list, ``it2rrr SUBCOMMAND --help`` for each one's options.
Bad arguments print a usage message and exit with status 2 (argparse's convention).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from reports.stages import STAGES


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


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the chosen stage, return its exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError) as error:  # found past argparse: config, gains, files
        parser.exit(2, f"it2rrr {args.command}: error: {error}\n")


if __name__ == "__main__":
    sys.exit(main())
