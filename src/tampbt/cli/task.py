"""``tampbt plan-task``: PDDL domain + problem -> a validated action plan."""

from __future__ import annotations

import argparse
import sys
import time

from tampbt.cli.common import positive_float, print_json
from tampbt.task import DEFAULT_PLANNER, PLANNERS, PlanStatus, load_task, solve

PLAN_TASK_HELP = """\
Reads the PDDL domain and problem, checks them (every error names the file, line and
column), runs the planner within the time limit, validates the plan by simulating it from
the initial state, and prints one (ACTION ARG ...) per line, then the length and time.

planners:
  ff          FF's algorithm (EHC + hFF + helpful actions, then GBFS) on Fast Downward
  lama-first  Fast Downward's LAMA, first solution
  pyperplan   pure Python EHC + hFF (STRIPS with typing only)

exit codes:
  0  solved         1  proven unsolvable      2  bad input or flag
  3  timed out or planner error

example:
  tampbt plan-task domain.pddl problem.pddl --planner ff --timeout 10 --json
"""

_EXIT = {PlanStatus.SOLVED: 0, PlanStatus.UNSOLVABLE: 1, PlanStatus.TIMEOUT: 3,
         PlanStatus.ERROR: 3}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plan-task``."""
    parser = subparsers.add_parser(
        "plan-task", help="plan a PDDL task (validated plan out)", description=PLAN_TASK_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("domain", help="PDDL domain file")
    parser.add_argument("problem", help="PDDL problem file")
    parser.add_argument("--planner", choices=list(PLANNERS), default=DEFAULT_PLANNER,
                        help=f"planner backend (default: {DEFAULT_PLANNER})")
    parser.add_argument("--timeout", type=positive_float, default=30.0, metavar="S",
                        help="wall-clock limit in seconds (default: 30)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=plan_task)


def plan_task(args: argparse.Namespace) -> int:
    """Handler of ``tampbt plan-task``."""
    start = time.perf_counter()
    task = load_task(args.domain, args.problem)
    for warning in task.warnings:
        print(warning, file=sys.stderr)
    result = solve(task, planner=args.planner, timeout_s=args.timeout)
    total = time.perf_counter() - start
    if args.json:
        payload = result.to_json()
        payload["time_s"] = round(total, 4)
        payload["warnings"] = list(task.warnings)
        print_json(payload)
        return _EXIT[result.status]
    if result.status is PlanStatus.SOLVED and result.plan is not None:
        for line in result.plan.lines():
            print(line)
        print(f"; length {len(result.plan)}, {total:.3f} s ({result.planner}), plan validated")
        return 0
    print(f"{result.status}: {args.problem}: {result.message} ({result.planner}, "
          f"{total:.3f} s)", file=sys.stderr)
    return _EXIT[result.status]
