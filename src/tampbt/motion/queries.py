"""A motion query as ``tampbt plan-motion`` takes it, resolved against a scene and its world.

The goal is a configuration of the planned group (comma-separated values), a named grasp of
an object (``cube_red:top``: the arm's goal found by IK), or the name of one of the scene's
``<query>`` elements (the default: its first one); the start is ``home``, a configuration,
or the query's start.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tampbt.errors import InputError, UsageError
from tampbt.geometry.scene import MAX_JOINT_VALUE, Query, Scene

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld

__all__ = ["MotionQuery", "parse_conf", "resolve_query"]


@dataclass(frozen=True)
class MotionQuery:
    """A resolved query: full start and goal configurations, the group planned (and its
    configuration indices), and for a grasp goal the object, grasp and pose reached."""

    group: str
    idx: list[int]
    start: np.ndarray
    goal: np.ndarray
    target: dict[str, Any] | None = None


def parse_conf(text: str, n: int, what: str, names: tuple[str, ...]) -> list[float]:
    """``n`` comma-separated joint values (``names``); UsageError naming ``what``."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"{what} {text!r} is not a comma-separated list of numbers") from None
    if len(values) != n:
        raise UsageError(f"{what} needs {n} values ({', '.join(names)}), got {len(values)}")
    # the same bound as the scene's joint values: absurd numbers stall pybullet's C code
    if not all(math.isfinite(v) and abs(v) <= MAX_JOINT_VALUE for v in values):
        raise UsageError(f"{what} {text!r}: every value must be finite and within "
                         f"+-{MAX_JOINT_VALUE:g}", hint="values are metres and radians")
    return values


def _is_grasp_goal(goal_text: str) -> bool:
    return ":" in goal_text and not re.fullmatch(r"[-+0-9.,eE\s]+", goal_text)


def _scene_query(scene: Scene, goal_text: str | None) -> Query | None:
    if goal_text is None:
        if not scene.queries:
            raise UsageError("--to is needed: the scene has no <query>")
        return scene.queries[0]
    return next((q for q in scene.queries if q.name == goal_text), None)


def resolve_query(scene: Scene, world: CollisionWorld, goal_text: str | None,
                  start_text: str = "home", group: str | None = None, seed: int = 0,
                  progress: Callable[[str], None] = lambda _: None) -> MotionQuery:
    """The query of ``--to goal_text --from start_text [--group group]`` in ``world``
    (``seed``: the IK's of a grasp goal; ``progress`` hears of the IK)."""
    query = _scene_query(scene, goal_text)
    group = group or (query.group if query else "arm")
    idx = world.group_indices(group)
    names = tuple(world.names[i] for i in idx)
    start = world.home.copy()
    if start_text != "home":
        start[idx] = parse_conf(start_text, len(idx), "--from", names)
    elif query is not None and query.start is not None:
        start[idx] = parse_conf(",".join(map(str, query.start)), len(idx), "query start", names)
    goal = start.copy()
    if query is not None:
        goal[idx] = parse_conf(",".join(map(str, query.goal)), len(idx),
                               f"goal of query {query.name!r}", names)
    elif goal_text is not None and _is_grasp_goal(goal_text):
        return _grasp_query(scene, world, goal_text, start, seed, progress)
    else:
        assert goal_text is not None  # _scene_query returned the first query otherwise
        goal[idx] = parse_conf(goal_text, len(idx), "--to", names)
    return MotionQuery(group, idx, start, goal)


def _grasp_query(scene: Scene, world: CollisionWorld, goal_text: str, start: np.ndarray,
                 seed: int, progress: Callable[[str], None]) -> MotionQuery:
    """An ``OBJECT:GRASP`` goal: the arm's configuration (IK) reaching the grasp."""
    from tampbt.geometry.ik import solve_ik

    label, _, grasp_name = goal_text.partition(":")
    try:
        body = scene.object(label)
        grasp = body.grasp(grasp_name)
    except KeyError as error:
        raise InputError(str(error.args[0]), file=scene.path) from None
    world.set_configuration(start)
    pose = world.object_pose(label) @ grasp.pose
    progress(f"IK for {label}:{grasp_name}")
    goal = solve_ik(world, pose, rng_seed=seed)
    target = {"object": label, "grasp": grasp_name,
              "position": list(pose.position), "quaternion": list(pose.quaternion)}
    return MotionQuery("arm", world.group_indices("arm"), start, goal, target)
