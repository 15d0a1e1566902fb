"""Subcommands of the motion stage: ``plan-motion`` and ``snapshot``."""

from __future__ import annotations

import argparse
import re
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.cli.common import Progress, print_json
from tampbt.cli.kautham import add_direct_arguments, import_scene
from tampbt.errors import InputError, UsageError

if TYPE_CHECKING:
    from tampbt.geometry.scene import PlannerConfig
    from tampbt.motion.trajectory import Trajectory


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plan-motion`` and ``snapshot``."""
    p = subparsers.add_parser(
        "plan-motion",
        help="plan a collision-free trajectory in a scene (OMPL)",
        description="Plan a collision-free, time-parameterised trajectory. SCENE is a scene "
        "file or a built-in scene (panda-table, kuka-table, bartender). CONF is "
        "comma-separated values of the planned group's joints (for a mobile base: x,y,yaw).",
    )
    p.add_argument("scene", metavar="SCENE")
    p.add_argument("--from", dest="start", default="home", metavar="home|CONF",
                   help="start configuration (default: home)")
    p.add_argument("--to", dest="goal", metavar="CONF|OBJECT:GRASP|QUERY",
                   help="goal: a configuration, a named grasp of an object (e.g. cube_red:top),"
                   " or the name of a query in the scene (default: the scene's first query)")
    p.add_argument("--group", choices=("arm", "base", "all"),
                   help="which joints to plan (default: the query's group, else arm)")
    p.add_argument("--planner", metavar="NAME", help="OMPL planner (default: the scene's)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="planner parameter, e.g. range=0.5 (repeatable)")
    p.add_argument("--time-limit", type=float, metavar="S", help="planning time limit (s)")
    p.add_argument("--seed", type=int, metavar="N", help="random seed (default: the scene's)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("-o", "--output", metavar="FILE.csv|FILE.json",
                   help="also write the trajectory to a readable file: CSV (a header "
                   "'t,<joint>,...', one row per sample) or JSON (joint_names, times, "
                   "positions; what Trajectory.from_json reads)")
    p.add_argument("--verbose", action="store_true", help="progress lines on stderr")
    p.set_defaults(handler=plan_motion)

    s = subparsers.add_parser(
        "snapshot",
        help="render a scene to a PNG picture (offscreen)",
        description="Render SCENE (file or built-in name) with pybullet's TinyRenderer. A "
        "ktmpb tampconfig or a Kautham problem file is imported into a temporary folder "
        "first (a problem file: its scene alone, the robot at its query's init; "
        "docs/kautham.md).",
    )
    s.add_argument("scene", metavar="SCENE")
    add_direct_arguments(s)
    s.add_argument("-o", "--output", default="scene.png", metavar="FILE.png")
    s.add_argument("--at", metavar="CONF", help="robot configuration (all values; default home)")
    s.add_argument("--width", type=int, default=1024)
    s.add_argument("--height", type=int, default=768)
    s.add_argument("--yaw", type=float, help="camera yaw (degrees)")
    s.add_argument("--pitch", type=float, help="camera pitch (degrees)")
    s.add_argument("--distance", type=float, help="camera distance (m)")
    s.set_defaults(handler=snapshot)


def _params(items: list[str]) -> tuple[tuple[str, float], ...]:
    out = []
    for item in items:
        m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(\S+)\s*", item)
        if not m:
            raise UsageError(f"--param {item!r} must be NAME=VALUE")
        try:
            out.append((m.group(1), float(m.group(2))))
        except ValueError:
            raise UsageError(f"--param {item!r}: value must be a number") from None
    return tuple(out)


def plan_motion(args: argparse.Namespace) -> int:
    """Handler of ``plan-motion``."""
    from tampbt.geometry.world import CollisionWorld
    from tampbt.motion.planner import MotionPlanner
    from tampbt.motion.queries import resolve_query
    from tampbt.scenarios import load_scene

    progress = Progress(not args.verbose)
    if args.output is not None and not args.output.endswith((".csv", ".json")):
        raise UsageError(f"--output {args.output!r}: the name must end in .csv or .json",
                         hint="e.g. -o reach.csv")
    scene = load_scene(args.scene)
    config = _planner_config(scene.planner, args)
    scene = replace(scene, planner=config)
    progress(f"loading scene {scene.name}")
    with CollisionWorld(scene) as world:
        planner = MotionPlanner(world, config)
        query = resolve_query(scene, world, args.goal, args.start, args.group, config.seed,
                              progress)
        progress(f"planning {query.group} with {config.name}")
        trajectory = planner.plan(query.start, query.goal, group=query.group)
        stats = planner.last_stats
        assert stats is not None
        progress(f"found: {stats.waypoints_after} waypoints, {trajectory.duration:.2f} s motion")
    result = {
        "scene": scene.name,
        "planner": config.name,
        "seed": config.seed,
        "group": query.group,
        "start": [float(v) for v in query.start[query.idx]],
        "goal": [float(v) for v in query.goal[query.idx]],
        "target": query.target,
        "stats": {
            "planning_time_s": stats.planning_time,
            "simplify_time_s": stats.simplify_time,
            "timing_time_s": stats.timing_time,
            "collision_checks": stats.collision_checks,
            "path_length_before": stats.length_before,
            "path_length_after": stats.length_after,
            "waypoints_before": stats.waypoints_before,
            "waypoints_after": stats.waypoints_after,
        },
        "duration_s": trajectory.duration,
        "trajectory": trajectory.to_dict(),
        "encoded": trajectory.encode(),
    }
    if args.output is not None:
        _write_trajectory(trajectory, args.output)
        result["output"] = args.output
    if args.json:
        print_json(result)
    else:
        print(f"{config.name}: planned in {stats.planning_time * 1000:.1f} ms "
              f"(+{stats.simplify_time * 1000:.1f} ms simplify), path length "
              f"{stats.length_before:.3f} -> {stats.length_after:.3f}, "
              f"{len(trajectory.times)} samples over {trajectory.duration:.2f} s")
        print(trajectory.encode())
    return 0


def _planner_config(config: PlannerConfig, args: argparse.Namespace) -> PlannerConfig:
    """The scene's planner with ``--planner``, ``--param``, ``--seed``, ``--time-limit``."""
    from tampbt.motion.planner import available_planners, planner_parameters

    if args.planner is not None:
        if args.planner not in available_planners():
            raise UsageError(f"unknown planner {args.planner!r}",
                             hint=f"available: {', '.join(available_planners())}")
        keep = tuple((k, v) for k, v in config.params if k in planner_parameters(args.planner))
        config = replace(config, name=args.planner, params=keep, param_lines=())
    if args.param:
        extra = _params(args.param)
        names = {k for k, _ in extra}
        config = replace(config, params=tuple((k, v) for k, v in config.params if k not in names)
                         + extra, param_lines=())
    if args.seed is not None:
        config = replace(config, seed=args.seed)
    if args.time_limit is not None:
        if args.time_limit <= 0:
            raise UsageError("--time-limit must be positive")
        config = replace(config, time_limit=args.time_limit)
    return config


def _write_trajectory(trajectory: Trajectory, path: str) -> None:
    """``trajectory`` as CSV or JSON at ``path``, written whole or not at all."""
    if path.endswith(".json"):
        text = trajectory.to_json() + "\n"
    else:
        rows = [",".join(("t", *trajectory.joint_names))]
        rows += [",".join(repr(float(v)) for v in (t, *q))
                 for t, q in zip(trajectory.times, trajectory.positions, strict=True)]
        text = "\n".join(rows) + "\n"
    target = Path(path)
    partial = target.with_name(f".{target.name}.partial")
    try:
        partial.write_text(text, encoding="utf-8")
        partial.replace(target)
    except OSError as error:
        partial.unlink(missing_ok=True)
        raise UsageError(f"cannot write {path}: {error.strerror or error}",
                         hint="pass a writable path with -o") from None


def snapshot(args: argparse.Namespace) -> int:
    """Handler of ``snapshot``."""
    from tampbt.geometry.render import save_snapshot
    from tampbt.geometry.world import CollisionWorld
    from tampbt.motion.queries import parse_conf
    from tampbt.scenarios import load_scene

    if args.width < 16 or args.height < 16 or args.width > 4096 or args.height > 4096:
        raise UsageError("--width and --height must be between 16 and 4096")
    with tempfile.TemporaryDirectory(prefix="tampbt-kautham-") as tmp:
        # a Kautham file's import is only needed while the scene loads its models
        try:
            scene = load_scene(import_scene(args.scene, args, Path(tmp) / "imported"))
            world = CollisionWorld(scene)
        except InputError as error:  # one in the imported files names the Kautham file
            from tampbt.kautham.importer import staged_error

            raise staged_error(error, Path(tmp), Path(args.scene)) from None
    with world:
        if args.at:
            world.set_configuration(parse_conf(args.at, world.dof, "--at", world.names))
        camera = {k: v for k, v in (("yaw", args.yaw), ("pitch", args.pitch),
                                     ("distance", args.distance)) if v is not None}
        path = save_snapshot(world, args.output, args.width, args.height, **camera)
    print(path)
    return 0
