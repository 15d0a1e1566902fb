"""The ``tampbt`` command line: argument parsing, progress and exit codes; no logic.

Each stage has its own module here with a ``register(subparsers)`` function that adds its
subcommands; a subcommand's handler takes the parsed arguments and returns the exit code.
User errors (:class:`tampbt.errors.TampbtError`) print as one line ``error: ...`` and exit
non-zero; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from tampbt import __version__
from tampbt.errors import TampbtError

EPILOG = """\
exit codes:
  0  success (plan found, run succeeded)
  1  the command ran but the task was not achieved (unsolvable, run failed)
  2  bad input or bad flag (the message names the file, line and fix)
  3  a planner failed or timed out
  4  execution could not go on
pipeline:
  plan-task     PDDL domain + problem -> validated action plan
  plan-motion   scene -> collision-free trajectory (OMPL)
  snapshot      scene -> PNG picture
  plan          TAMP config -> BehaviorTree.CPP XML with encoded motions
  run           execute the trees in simulation, with perturbations
  render        BehaviorTree.CPP XML -> PNG/SVG diagram
  demo          the bartender, perturbed, with pictures
"""

# Registration order is the order in `tampbt --help`.
_COMMAND_MODULES = ("task", "motion", "tamp", "run", "bt", "demo")


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad flag as one line and exit code 2 (its default, kept)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"error: {message} (see `{self.prog} --help`)", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The full parser with every stage's subcommands registered."""
    import importlib

    parser = _Parser(
        prog="tampbt",
        description="Task and motion planning that generates BehaviorTree.CPP v4 behavior "
        "trees with the motions encoded, and runs them robustly in simulation.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"tampbt {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks for errors")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _COMMAND_MODULES:
        module = importlib.import_module(f"tampbt.cli.{name}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tampbt`` console script; returns the exit code."""
    os.environ.setdefault("PYTHONHASHSEED", "0")
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.handler(args))
    except TampbtError as error:
        if args.debug:
            raise
        print(f"error: {error}", file=sys.stderr)
        return error.exit_code
    except OSError as error:
        # a path the user gave cannot be read or written: their fix, not a tampbt bug
        if args.debug:
            raise
        where = f"{error.filename}: " if error.filename else ""
        print(f"error: {where}{error.strerror or error} (hint: check the path and its "
              "permissions)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
