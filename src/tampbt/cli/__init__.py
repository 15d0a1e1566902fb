"""The ``tampbt`` command line: argument parsing, progress and exit codes; no logic.

Each stage has its own module here with a ``register(subparsers)`` function that adds its
subcommands; a subcommand's handler takes the parsed arguments and returns the exit code.
User errors (:class:`tampbt.errors.TampbtError`) print as one line ``error: ...`` and exit
non-zero; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys
from collections.abc import Sequence
from typing import NoReturn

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
  snapshot      scene (or a ktmpb tampconfig, a Kautham problem) -> PNG picture
  plan          TAMP config (or a ktmpb tampconfig) -> BehaviorTree.CPP XML with
                encoded motions
  run           execute the trees in simulation (or over ROS), with perturbations;
                --view (browser page), --groot (Groot2), --gui (pybullet's window)
  view          replay a recorded run in the browser page; --screenshot to a PNG
  sim-server    serve the simulation as ROS interfaces (for run --backend ros)
  campaign      robustness campaign: strategies x perturbations x seeds, local or Ray
  render        BehaviorTree.CPP XML -> PNG/SVG diagram
  scenes        the built-in scenes: robots, objects, regions, labels
  import-kautham  a ktmpb/Kautham problem -> scene, tamp.xml, PDDL (docs/kautham.md)
  demo          the bartender, perturbed, with pictures
"""

# Every subcommand: the module that registers it and its line in `tampbt --help` (the
# same line as the module's own add_parser help; tests/test_cli_startup.py holds them
# equal). The order is the order in `tampbt --help`. Only the module of the command
# given is imported: `tampbt --help` and `tampbt plan-task` load no geometry, no planner.
COMMANDS: dict[str, tuple[str, str]] = {
    "plan-task": ("task", "plan a PDDL task (validated plan out)"),
    "plan-motion": ("motion", "plan a collision-free trajectory in a scene (OMPL)"),
    "snapshot": ("motion", "render a scene to a PNG picture (offscreen)"),
    "plan": ("tamp", "plan a TAMP problem and write its BTs"),
    "run": ("run", "execute the trees in simulation"),
    "view": ("view", "replay a recorded run in the browser"),
    "sim-server": ("ros", "serve the simulation over ROS 1"),
    "campaign": ("campaign", "robustness campaign: strategies x perturbations x seeds"),
    "render": ("bt", "BehaviorTree.CPP XML -> PNG/SVG diagram"),
    "demo": ("demo", "the bartender, perturbed, with pictures"),
    "scenes": ("scenes", "list the built-in scenes"),
    "import-kautham": ("kautham", "import a ktmpb/Kautham problem into tampbt files"),
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad flag as one line and exit code 2 (its default, kept)."""

    json_errors = False  # set by main() when --json is on the command line

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        hint = f"see `{self.prog} --help`"
        print(f"error: {message} ({hint})", file=sys.stderr)
        if _Parser.json_errors:
            _print_error_json(message, None, None, None, hint)
        raise SystemExit(2)


def _print_error_json(message: str, file: str | None, line: int | None, column: int | None,
                      hint: str | None) -> None:
    """The ``--json`` form of an error, on stdout (the one-line form still goes to stderr)."""
    from tampbt.cli.common import print_json

    print_json({"status": "error", "message": message, "file": file, "line": line,
                "column": column, "hint": hint})


def _command_word(words: Sequence[str]) -> str | None:
    """The subcommand in ``words``: the first word that is not a global option."""
    return next((w for w in words if not w.startswith("-")), None)


def build_parser(words: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser for ``tampbt WORDS``: the subcommand named in ``words`` registered by
    its module, every other one by its help line alone (enough for `tampbt --help` and
    for refusing an unknown command). ``words=None``: every module registered."""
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
    given = None if words is None else _command_word(words)
    given_module = COMMANDS[given][0] if given in COMMANDS else None
    for name, (module_name, help_line) in COMMANDS.items():
        if name in subparsers.choices:
            continue  # registered with another command of its module
        if words is None or module_name == given_module:
            importlib.import_module(f"tampbt.cli.{module_name}").register(subparsers)
        else:
            subparsers.add_parser(name, help=help_line)
    return parser


def entry_point() -> NoReturn:
    """The ``tampbt`` command (console script and ``python -m tampbt``): :func:`main`, then
    exit with its code; Ctrl-C at any moment ends it with ``interrupted`` and exit 130.

    Once the command has ended, a Ctrl-C while the interpreter shuts down exits at once
    with the command's own code (while threads are joined), or is ignored (during the exit
    handlers and the interpreter's teardown): the work is done, so neither a traceback
    nor a death by signal would tell the truth."""
    try:
        code = main()
    except KeyboardInterrupt:  # before the command's handler runs (arguments, imports)
        print("interrupted", file=sys.stderr)
        code = 130
    sys.stdout.flush()
    sys.stderr.flush()
    signal.signal(signal.SIGINT, lambda *_: os._exit(code))
    # atexit runs handlers last-registered first: this one before any library's, so
    # from here to the exit Python's own default handler (a traceback) is never restored
    atexit.register(signal.signal, signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``tampbt ARGV`` (default ``sys.argv[1:]``) in this process; the exit code."""
    os.environ.setdefault("PYTHONHASHSEED", "0")
    words = list(sys.argv[1:] if argv is None else argv)
    _Parser.json_errors = "--json" in words
    parser = build_parser(words)
    args = parser.parse_args(words)
    as_json = bool(getattr(args, "json", False))
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.handler(args))
    except TampbtError as error:
        if args.debug:
            raise
        print(f"error: {error}", file=sys.stderr)
        if as_json:
            _print_error_json(error.message, error.file, error.line, error.column, error.hint)
        return error.exit_code
    except OSError as error:
        # a path the user gave cannot be read or written: their fix, not a tampbt bug
        if args.debug:
            raise
        where = f"{error.filename}: " if error.filename else ""
        hint = "check the path and its permissions"
        print(f"error: {where}{error.strerror or error} (hint: {hint})", file=sys.stderr)
        if as_json:
            _print_error_json(str(error.strerror or error),
                              str(error.filename) if error.filename else None, None, None, hint)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    entry_point()
