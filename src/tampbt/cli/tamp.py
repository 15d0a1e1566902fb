"""``tampbt plan``: TAMP configuration -> BehaviorTree.CPP XML with the motions encoded."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tampbt.cli.common import Progress, print_json
from tampbt.cli.kautham import add_direct_arguments, import_tampconfig
from tampbt.scenarios import EXAMPLES, resolve_config
from tampbt.task import PLANNERS

if TYPE_CHECKING:
    from tampbt.tamp.solution import TampSolution

PLAN_HELP = """\
Plans the task (FF-style planner) and every action's motions (OMPL), feeding actions
without a feasible motion back to task planning, then writes the behavior trees:

  OUT/main.xml            Task Level Behavior (the entry point; includes the rest)
  OUT/execute_plan.xml    Execute ActionPlan: the indexed actions in plan order
  OUT/actions/*.xml       one Action Level Behavior per action, trajectories encoded
  OUT/solution.json       the TAMP solution (plan, trajectories, grasps, poses, timings)
  OUT/report.md           a plan report to read
  OUT/record/             what was planned: domain, problem, scene and tamp.xml written from
                          the values read (tampbt plan OUT/record/tamp.xml plans it again)
  OUT/main.png, OUT/<first pick>.png   diagrams of the main tree and one action tree

CONFIG is a TAMP configuration file (docs/tamp.md), a ktmpb tampconfig (imported into
OUT/imported/ first, with --search and --problem as import-kautham takes them;
docs/kautham.md) or a built-in example:
  bartender   a mobile Panda serves drinks from a shelf to a counter (Move, Pick, Place)
  rearrange   a fixed Panda tidies cubes from the table onto two shelves
  xarm        an xArm6 with its linkage gripper puts boxes on trays (pybullet_data's URDF)
  kuka        a KUKA iiwa with a gripper puts boxes on trays (pybullet_data's SDF)
  bar         the bartender pours a cola at the counter: user-defined kinds approach,
              pour and retract (tamp.xml <kinds>)
  bar-configured  the cola to the counter, every action given its configurations (no IK)
  tower       a fixed Panda stacks three blocks into a tower (regions on top of objects)
  rooms       a cart without an arm carries two crates between rooms (attach gripper)
`tampbt scenes` lists the built-in scenes with their robots, objects and regions.

example:
  tampbt plan bartender -o out && tampbt render out/main.xml -o out/tree.svg
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plan``."""
    parser = subparsers.add_parser("plan", help="plan a TAMP problem and write its BTs",
                                   description=PLAN_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config", metavar="CONFIG_OR_EXAMPLE",
                        help="TAMP configuration file, ktmpb tampconfig, or: "
                        + ", ".join(EXAMPLES))
    parser.add_argument("-o", "--output", required=True, metavar="OUT", help="output folder")
    parser.add_argument("--planner", choices=list(PLANNERS), default="ff")
    parser.add_argument("--single-file", action="store_true", help="all trees in main.xml")
    parser.add_argument("--format", type=int, choices=(3, 4), default=4,
                        help="BehaviorTree.CPP XML format (default 4)")
    parser.add_argument("--templates", metavar="DIR", help="folder overriding BT templates")
    parser.add_argument("--no-pictures", action="store_true", help="skip the PNG diagrams")
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    add_direct_arguments(parser)
    parser.set_defaults(handler=plan)


def _pictures(solution: TampSolution, files: dict[str, str]) -> dict[str, bytes]:
    """PNG diagrams of the main tree and of the first pick's tree (name -> bytes), drawn
    from the trees written to a scratch folder, so that they are written with the trees
    in one step: an interrupt while they are drawn leaves no trees without pictures."""
    import tempfile

    from tampbt.bt import read_file, to_graphviz
    from tampbt.generate import write_files

    first_pick = next((s.node_name for s in solution.steps if s.grasps is not None),
                      solution.steps[0].node_name if solution.steps else None)
    with tempfile.TemporaryDirectory(prefix="tampbt-pictures-") as scratch:
        trees = {name: text for name, text in files.items() if name.endswith(".xml") and not name.startswith("record/")}
        document = read_file(write_files(trees, Path(scratch) / "trees").main)
        return {name: to_graphviz(document, main_tree_id=tree_id).pipe(format="png")
                for tree_id, name in (("MainTree", "main.png"),
                                      (first_pick, f"{first_pick}.png"))
                if tree_id is not None}


def plan(args: argparse.Namespace) -> int:
    """Handler of ``tampbt plan``."""
    from tampbt.generate import generate_text, write_files
    from tampbt.tamp.manager import solve_tamp
    from tampbt.tamp.problem import load_tamp_problem
    from tampbt.tamp.record import record_texts
    from tampbt.tamp.report import plan_report

    progress = Progress(quiet=args.json)
    config = import_tampconfig(resolve_config(args.config), args,
                               Path(args.output) / "imported", progress)
    progress(f"reading {config}")
    problem = load_tamp_problem(config)
    for warning in problem.task.warnings:
        progress(warning)
    solution = solve_tamp(problem, planner=args.planner, progress=progress)
    progress("generating behavior trees")
    files = generate_text(solution, problem.task, single_file=args.single_file,
                          format=args.format, templates_dir=args.templates)
    files["solution.json"] = solution.to_json() + "\n"
    files["report.md"] = plan_report(problem, solution)
    record = record_texts(problem.task, problem.task.init, problem.scene, problem.config,
                          Path(args.output).resolve() / "record",
                          comment=f"the problem planned from {config}")
    files.update({f"record/{name}": text for name, text in record.items()})
    pictures = {} if args.no_pictures else _pictures(solution, files)
    written = write_files({**files, **pictures}, args.output)
    summary: dict[str, Any] = {
        "status": "solved", "config": config, "plan": solution.plan.lines(),
        "length": len(solution.plan), "main": str(written.main),
        "files": [str(p) for p in written.files],
        "timings": {k: round(v, 4) for k, v in solution.timings.items()},
        "backtracking": list(solution.backtracking),
    }
    if args.json:
        print_json(summary)
    else:
        for line in solution.plan:
            print(line)
        progress(f"wrote {len(summary['files'])} files to {args.output}/ "
                 f"(entry point {written.main})")
    return 0
