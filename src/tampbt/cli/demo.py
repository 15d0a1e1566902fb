"""``tampbt demo``: the README's main command, on a built-in example (no outside files)."""

from __future__ import annotations

import argparse

from tampbt.cli.run import register as register_run
from tampbt.cli.run import run

DEMO_HELP = """\
The bartender: a mobile Panda serves a cola and a juice from the shelf to the counter
(Move, Pick, Place). While it works, the cola is nudged (its pose changes: the Pick
replans its motion) and the juice is moved to the side table (the plan no longer fits:
the task is replanned). Everything is recorded in OUT (default out/demo): pictures in
OUT/snapshots/, the trees in OUT/bt/ and OUT/replan-1/bt/, traces, summary.json.
Equivalent to: tampbt run bartender --perturb nudge@1 --perturb relocate:drink_juice@8
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``demo``."""
    parser = subparsers.add_parser("demo", help="the bartender, perturbed, with pictures",
                                   description=DEMO_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default="out/demo", metavar="OUT",
                        help="output folder (default out/demo)")
    parser.add_argument("--gif", action="store_true", help="also write OUT/run.gif")
    parser.set_defaults(handler=demo)


def demo(args: argparse.Namespace) -> int:
    """Handler of ``tampbt demo``."""
    # through `run`'s own parser, so the demo gets every option's default
    parser = argparse.ArgumentParser(prog="tampbt")
    register_run(parser.add_subparsers())
    run_args = parser.parse_args(["run", "bartender", "--perturb", "nudge@1", "--perturb",
                                  "relocate:drink_juice@8", "--record", args.output,
                                  *(["--gif"] if args.gif else [])])
    code = run(run_args)
    print(f"look at: {args.output}/snapshots/*.png (start, perturbations, replanning, end); "
          f"trees: {args.output}/bt/main.xml (render: tampbt render "
          f"{args.output}/bt/main.xml -o tree.png); Groot2 replay: {args.output}/run-N.btlog "
          "(one per tree edit, in order); replay in the browser: tampbt view "
          f"{args.output}")
    return code
