"""``tampbt demo``: the README's main command, on a built-in example (no outside files)."""

from __future__ import annotations

import argparse

from tampbt.cli.tamp import plan

DEMO_HELP = """\
Plans the built-in bartender (a mobile Panda serves a cola and a juice from the shelf to
the counter: Move, Pick and Place) at the task and motion levels and writes its
BehaviorTree.CPP trees, solution, report and diagrams to OUT (default out/demo).
Executing the trees in simulation with perturbations is the next stage (tampbt run).
"""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``demo``."""
    parser = subparsers.add_parser("demo", help="run the built-in demo (bartender)",
                                   description=DEMO_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default="out/demo", metavar="OUT",
                        help="output folder (default out/demo)")
    parser.add_argument("--example", default="bartender", choices=("bartender", "rearrange"))
    parser.set_defaults(handler=demo)


def demo(args: argparse.Namespace) -> int:
    """Handler of ``tampbt demo``: ``tampbt plan EXAMPLE -o OUT``, then where to look."""
    plan_args = argparse.Namespace(
        config=args.example, output=args.output, planner="ff", single_file=False, format=4,
        templates=None, no_pictures=False, json=False)
    code = plan(plan_args)
    if code == 0:
        print(f"\nlook at: {args.output}/main.png (Task Level Behavior), "
              f"{args.output}/report.md (plan, motions, monitoring kernels); "
              f"entry point for BehaviorTree.CPP/Groot2: {args.output}/main.xml")
    return code
