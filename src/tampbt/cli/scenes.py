"""``tampbt scenes``: the built-in scenes, their robots, objects, regions and labels."""

from __future__ import annotations

import argparse
from typing import Any

from tampbt.cli.common import print_json

SCENES_HELP = """\
Lists the built-in scenes (any command taking SCENE takes these names): for each, its
robots (URDF, planned joints, gripper, mobile base), the movable objects with their
labels (the names a PDDL problem and tamp.xml use), the obstacles and the regions; a
region given on an object (<region on="..">, which follows that object) is shown as
"NAME (on OBJECT)", and in --json under "regions_on" (region name -> object label).

example:
  tampbt scenes --json | python -c 'import json,sys; print(json.load(sys.stdin)[0]["name"])'
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``scenes``."""
    parser = subparsers.add_parser("scenes", help="list the built-in scenes",
                                   description=SCENES_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", action="store_true", help="print them as JSON")
    parser.set_defaults(handler=scenes)


def describe_builtin_scenes() -> list[dict[str, Any]]:
    """One record per built-in scene: name, file, robots, objects, obstacles, regions
    (names) and ``regions_on`` (the regions given on an object: region name -> object
    label)."""
    from pathlib import Path

    from tampbt.geometry.scene import BASE_ONLY_URDF, read_scene
    from tampbt.scenarios import builtin_scene_names, builtin_scene_path

    out = []
    for name in builtin_scene_names():
        path = builtin_scene_path(name)
        assert path is not None
        scene = read_scene(path)
        robots = []
        for r in scene.robots:
            robots.append({
                "name": r.name,
                # a base-only robot of platform shapes alone has no URDF of its own
                "urdf": None if Path(r.urdf) == BASE_ONLY_URDF else Path(r.urdf).name,
                "kind": "mobile" if r.mobile_base else "fixed",
                "joints": list(r.joints),
                "end_effector": r.tcp_link or r.end_effector,
                "gripper": list(r.gripper.joints) if r.gripper else None,
                "gripper_type": r.gripper.type if r.gripper else None,
            })
        out.append({
            "name": name,
            "file": path.name,
            "robots": robots,
            "objects": [o.label for o in scene.objects],
            "obstacles": [o.label for o in scene.obstacles],
            "regions": [g.name for g in scene.regions],
            "regions_on": {g.name: g.on for g in scene.regions if g.on is not None},
        })
    return out


def scenes(args: argparse.Namespace) -> int:
    """Handler of ``tampbt scenes``."""
    records = describe_builtin_scenes()
    if args.json:
        print_json(records)
        return 0
    for rec in records:
        print(f"{rec['name']}  ({rec['file']})")
        for r in rec["robots"]:
            grip = ("attach (no fingers)" if r["gripper_type"] == "attach"
                    else " ".join(r["gripper"]) if r["gripper"] else "no gripper")
            urdf = r["urdf"] or "platform shapes (no URDF)"
            print(f"  robot    {r['name']}: {urdf}, {r['kind']} base, "
                  f"{len(r['joints'])} joints, gripper: {grip}")
        print(f"  objects  {' '.join(rec['objects']) or '-'}")
        regions = [f"{g} (on {rec['regions_on'][g]})" if g in rec["regions_on"] else g
                   for g in rec["regions"]]
        print(f"  regions  {' '.join(regions) or '-'}")
        print(f"  obstacles {' '.join(rec['obstacles']) or '-'}")
    return 0
