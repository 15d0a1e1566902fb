"""``tampbt run``: execute the generated trees in simulation, with perturbations."""

from __future__ import annotations

import argparse
from pathlib import Path

from tampbt.cli.common import Progress, non_negative_float, positive_float, print_json
from tampbt.cli.kautham import add_direct_arguments, import_tampconfig
from tampbt.execution.context import STRATEGIES
from tampbt.execution.observe import RunObserver
from tampbt.execution.perturbations import PERTURBATIONS, Perturbation, help_lines
from tampbt.scenarios import EXAMPLES, resolve_config

RUN_HELP = """\
Plans the task and motions, generates the behavior trees, and ticks them against a
pybullet simulation of the scene. Perception derives the symbolic state from the
simulated geometry; when the world changes the trees replan the motion of one action
(ReplanMotion) or the whole task (ReplanTasks), edit themselves and go on.

SCENARIO is a TAMP configuration file (docs/tamp.md), a ktmpb tampconfig (imported into
RECORD/imported/ first, with --search and --problem as import-kautham takes them;
docs/kautham.md) or a built-in example:
  {EXAMPLES}

perturbations (--perturb KIND[:OBJECT][@TIME_S] or KIND[:OBJECT]#TICK, repeatable;
time in simulated seconds; what each does -> the recovery expected):
{PERTURBATION_LINES}
A perturbation with nothing to act on (a relocate with no other region, an obstacle for
a fixed arm, a drop when nothing is grasped) is reported as not applied.

While a trajectory runs, every change of the perceived world is checked against the rest
of its path: a blocked path stops the robot before the obstacle and replans the step;
later steps the change blocks are replanned at once.

strategies (--strategy NAME, default trees; recorded in summary.json as "strategy"):
  trees          the generated trees; the Task Level pre-condition is the plan-suffix
                 monitor (triangle-table kernels): a step done by someone else is
                 skipped, an undone step redone, ReplanTasks only when no suffix fits
  literal        the same trees; the perceived state must EQUAL the state the plan
                 expects at its current step (or the next one), else ReplanTasks
  replan-always  the same trees; every change of the world not in the plan (an object
                 moved, appeared, vanished; a step undone or done by someone else; a
                 motion node asking for ReplanMotion) replans the whole task, once the
                 world has come to rest (the robot waits standing still)
  open-loop      no trees: the planned motions and gripper commands played in order,
                 no checks, no replanning (the baseline)

recorded in DIR (--record, default out/run): trace-N.jsonl (every status change),
run-N.btlog (replay in Groot2; a new segment N begins at each ReplanMotion and ReplanTasks,
so each file shows the tree as it ran), snapshots/*.png (start, each perturbation and
replanning, end), replan-N/ (rewritten problem.pddl, scene.xml, tamp.xml and the new
trees), bt/ (the first trees), states.jsonl (the world over time, for `tampbt view DIR`),
summary.json; --gif adds run.gif.

watching a run live:
  --view [PORT]   serve a browser page (default port 8080) with the 3D scene as it
                  runs, the running step's planned path, the tree with live node
                  statuses, the event log and buttons that inject each perturbation
                  kind on the spot; the run is paced to wall-clock time
  --groot [PORT]  publish the tree to Groot2 (or btview) with BehaviorTree.CPP's Groot2
                  protocol on PORT and PORT+1 (default 1667/1668)
  --gui           open pybullet's own window on the simulation (needs a display)
  a recorded run replays with `tampbt view DIR`

The outcome is checked in the simulator's final state (objects really at their goals),
not only by the tree's status, and a run is a success only if it is safe: any unplanned
contact (a robot link, the platform or the held object touching anything but the object
being grasped and its support) makes it a failure. Exit code 0 on success, 1 on failure.

example:
  tampbt run bartender --perturb nudge@1 --perturb relocate:drink_juice@8 --record out/run
""".format(EXAMPLES=", ".join(EXAMPLES), PERTURBATION_LINES="\n".join(help_lines()))


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``run``."""
    parser = subparsers.add_parser("run", help="execute the trees in simulation",
                                   description=RUN_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", metavar="SCENARIO")
    parser.add_argument("--perturb", action="append", default=[], metavar="KIND[@T|#TICK]",
                        help="inject a perturbation (" + ", ".join(PERTURBATIONS) + ")")
    parser.add_argument("--strategy", choices=STRATEGIES, default="trees", metavar="NAME",
                        help="how execution reacts to the world: " + ", ".join(STRATEGIES)
                        + " (default trees; see above)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random source")
    parser.add_argument("--record", metavar="DIR", default="out/run",
                        help="folder for traces and pictures (default out/run)")
    parser.add_argument("--gif", action="store_true", help="also write run.gif")
    parser.add_argument("--noise", type=non_negative_float, default=0.0, metavar="M",
                        help="perception position noise, std dev in metres (default 0)")
    parser.add_argument("--max-sim-time", type=positive_float, default=300.0, metavar="S",
                        help="end the run after this much simulated time (default 300)")
    parser.add_argument("--view", type=_port, nargs="?", const=8080, default=None,
                        metavar="PORT", help="serve a live browser view (default port 8080)")
    parser.add_argument("--groot", type=_port, nargs="?", const=1667, default=None,
                        metavar="PORT", help="publish to Groot2 on PORT and PORT+1 "
                        "(default 1667)")
    parser.add_argument("--gui", action="store_true",
                        help="open pybullet's window on the simulation (needs a display)")
    parser.add_argument("--backend", choices=("sim", "ros"), default="sim",
                        help="sim: the pybullet simulation in process (default); ros: the "
                        "robot over ROS 1 on ROS_MASTER_URI, e.g. tampbt sim-server "
                        "(docs/ros.md)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_direct_arguments(parser)
    parser.set_defaults(handler=run)


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a port number") from None
    if not 1 <= port <= 65534:
        raise argparse.ArgumentTypeError(f"port {port} is outside 1..65534")
    return port


def run(args: argparse.Namespace) -> int:
    """Handler of ``tampbt run``."""
    from tampbt.execution.runner import RunOptions, run_scenario

    perturbations = [Perturbation.parse(text) for text in args.perturb]
    if args.gui:  # before planning and before the record folder is made
        from tampbt.robot.sim import require_display

        require_display()
    progress = Progress(quiet=args.json)
    config = import_tampconfig(resolve_config(args.scenario), args,
                               Path(args.record) / "imported", progress)
    options = RunOptions(perturbations=perturbations, seed=args.seed,
                         record_dir=Path(args.record), gif=args.gif,
                         position_noise=args.noise, max_sim_s=args.max_sim_time,
                         strategy=args.strategy, gui=args.gui, backend=args.backend)
    observers: list[RunObserver] = []
    if args.groot is not None:
        from tampbt.execution.groot import GrootObserver

        observers.append(GrootObserver(port=args.groot, say=progress))
    if args.view is not None:
        from tampbt.view.live import LiveView

        observers.append(LiveView(port=args.view, say=progress))
    result = run_scenario(config, options, progress=progress, observers=observers)
    if args.json:
        print_json(result.to_json())
    else:
        print(f"outcome: {result.outcome} ({result.reason}); strategy {result.strategy}")
        print(f"replans: motion {result.replans['motion']}, task {result.replans['task']}; "
              f"simulated {result.sim_time_s:.1f} s in {result.wall_time_s:.1f} s")
        for p in result.perturbations:
            recovered = (f", recovered in {p['recovery_s']:.2f} s"
                         if p["recovery_s"] is not None else "")
            state = "applied" if p["applied"] else "NOT APPLIED"
            print(f"perturbation {p['spec']} at t={p['t']:.2f} s: {state}: "
                  f"{p['effect']}{recovered}")
        contacts = result.unplanned_contacts
        print(f"unplanned contacts: {len(contacts)}" + "".join(
            f"\n  t={c['t']:.2f} s {c['robot']} with {c['other']} ({c['depth_mm']} mm deep, "
            f"during {c['step']})" for c in contacts[:5]))
        print(f"recorded in {result.record_dir}/ (snapshots/, trace-N.jsonl, run-N.btlog, "
              "summary.json)")
    return 0 if result.outcome == "success" else 1
