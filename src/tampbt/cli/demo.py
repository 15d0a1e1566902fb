"""``tampbt demo``: the README's main command, on the built-in example (no outside files)."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from tampbt.cli.common import Progress
from tampbt.task import load_task, solve
from tampbt.task.examples import pick_and_place, write_example

DEMO_HELP = """\
Runs the pipeline on the built-in example. Today: task planning of a pick-and-place
problem (one robot, three regions) with the default planner, printing the validated plan.
"""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``demo``."""
    parser = subparsers.add_parser("demo", help="run the built-in demo", description=DEMO_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", type=int, default=3, help="objects to move (default 3)")
    parser.set_defaults(handler=demo)


def demo(args: argparse.Namespace) -> int:
    """Handler of ``tampbt demo``."""
    progress = Progress()
    with tempfile.TemporaryDirectory(prefix="tampbt-demo-") as tmp:
        domain, problem = write_example(pick_and_place(args.objects), Path(tmp), "demo")
        progress(f"task planning: move {args.objects} objects from r1/r2 to r3 (planner ff)")
        task = load_task(domain, problem)
        result = solve(task)
    if result.plan is None:
        progress(f"{result.status}: {result.message}")
        return 1
    for index, step in enumerate(result.plan, start=1):
        print(f"{index:3d}  {step}")
    progress(f"plan of {len(result.plan)} steps found and validated in {result.time_s:.3f} s")
    return 0
