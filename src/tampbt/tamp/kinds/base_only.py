"""Pick and place for a base-only robot (a mobile base, no arm, an attach gripper).

The built-in kinds ``pick`` and ``place`` hand over to these when the planned robot has a
``<mobile_base>`` and no planned joints (docs/robots.md, "A robot without an arm"):

* pick: a grasp is the base frame's pose in the object's frame (x, y, yaw of the
  ``<grasp>``; by default one beside each face, :func:`tampbt.geometry.scene.base_grasps`).
  The base drives there (OMPL over x, y, yaw, collision-free); the object must then lie
  within the gripper's ``reach`` of the robot, else the grasp fails with the gap; it is
  attached rigidly (it travels with the base, its collisions checked while it is held).
  Motions: ``approach`` (base), ``close`` (attach).
* place: spots of the region as for an arm place (the object kept at the height it is
  carried at), each with the object's yaw in hand, then turned; the base pose follows from
  the grasp. Motions: ``transport`` (base), ``open`` (detach: the object stays where it is).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import Pose, wrap_angle
from tampbt.geometry.regions import scene_region
from tampbt.tamp.kinds.base import ActionInfeasible, MotionState, MotionTools
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld
    from tampbt.tamp.config import ActionGeometry
    from tampbt.tamp.solution import ActionSolution


def planar(pose: Pose) -> tuple[float, float, float]:
    """(x, y, yaw) of a pose on the floor (its height and tilt dropped)."""
    return (float(pose.position[0]), float(pose.position[1]), pose.yaw())


def base_configuration(world: CollisionWorld, q: np.ndarray, base: Pose) -> np.ndarray:
    """``q`` with the base at ``base`` (yaw kept off the SE2 bound, as for a move)."""
    from tampbt.tamp.kinds.move import base_goal

    goal = q.copy()
    goal[0:3] = base_goal(*planar(base))
    if world.lower[2] == world.upper[2]:  # a fixed yaw: exactly its value, even +-pi
        goal[2] = world.lower[2]
    return goal


def _reach(world: CollisionWorld) -> float:
    gripper = world.spec.gripper
    return gripper.reach if gripper is not None else 0.0


def pick(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
         geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """Drive the base to the first grasp that gives a collision-free drive and puts the
    object within reach, then attach it."""
    from tampbt.tamp.kinds import pick as pick_kind  # pick imports this module
    from tampbt.tamp.solution import ActionSolution, Motion

    world = tools.world
    label, object_pose, grasps = pick_kind.target_and_grasps(tools, action, roles, geometry, g)
    search = tools.search()
    search.noun = "grasp"
    failures = []
    reach = _reach(world)
    for grasp in grasps:
        if search.expired():
            break
        search.tried += 1
        goal = base_configuration(world, g.q, object_pose @ grasp.pose)
        try:
            if not world.within_limits(goal):
                raise ActionInfeasible(action, f"base pose ({goal[0]:.2f}, {goal[1]:.2f}, "
                                       f"{goal[2]:.2f}) is outside the base limits",
                                       "unreachable")
            drive = tools.connect(action, "approach", g.q, goal, group="base")
            world.set_configuration(goal)
            gap = world.object_distance(label, limit=1.0)
            if gap > reach:
                raise ActionInfeasible(action, f"the robot stops {gap:.3f} m from {label}, "
                                       f"beyond the gripper's reach {reach:g} m",
                                       "unreachable")
        except ActionInfeasible as error:
            world.set_configuration(g.q)
            failures.append(f"{grasp.name}: {error.reason}")
            search.fail(error, f"grasp {grasp.name}")
            continue
        held = object_pose.inverse() @ world.end_effector_pose(goal)
        world.attach(label, held)
        g.q, g.held, g.grasp = goal, label, held
        return ActionSolution(
            index=index, action=action, kind="pick", object=label, region=None, grasps=label,
            grasp=grasp.name, grasp_pose=held, nominal_pose=object_pose,
            motions=(drive, Motion("close", "gripper", None)))
    details = f" ({'; '.join(failures)})" if failures else ""
    raise ActionInfeasible(
        action, f"no reachable grasp of {label} for the base-only robot: {search.tried} of "
        f"{len(grasps)} grasp(s) tried ({search.counts()}){details}; change: the object's "
        f"<grasp> (the base frame in the object frame), the gripper's reach=, or free the "
        f"object's surroundings ({tools.where(geometry)})")


def place(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
          geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """Drive to the first free spot of the region (object at its carried height) whose
    base pose is reachable collision-free, then detach."""
    from tampbt.tamp.kinds.place import footprint, free_spots, keep_upright, neighbours
    from tampbt.tamp.solution import ActionSolution, Motion

    problem, world = tools.problem, tools.world
    label = problem.scene_label(roles["object"])
    if g.held != label or g.grasp is None:
        raise ActionInfeasible(action, f"the robot does not hold {label}")
    region = scene_region(problem.scene, problem.scene_label(roles["region"]), g.poses)
    start = g.q.copy()
    world.set_configuration(start)
    held = world.object_pose(label)
    base_in_object = held.inverse() @ Pose.planar(*start[0:3])
    bottom = region.pose.position[2] - region.size[2] / 2
    spots = free_spots(region, footprint(problem, label), neighbours(problem, label, g.poses),
                       held.position[2] - bottom, (float(start[0]), float(start[1]), 0.0))
    from tampbt.tamp.kinds import place as place_kind  # place imports this module

    chosen = spots.chosen(place_kind.settings(geometry).placements)
    if not chosen:
        raise ActionInfeasible(action, f"no free spot for {label} in {region.name}: all "
                               f"{spots.total} spots overlap another object")
    search = tools.search()
    search.noun = "spot"
    for number, position in enumerate(chosen, start=1):
        if search.expired():
            break
        search.tried += 1
        for turn in (0.0, math.pi / 2, -math.pi / 2, math.pi):
            yaw = wrap_angle(held.yaw() + turn)
            placement = Pose(position, keep_upright(held, yaw))
            goal = base_configuration(world, start, placement @ base_in_object)
            try:
                if not world.within_limits(goal):
                    raise ActionInfeasible(action, "base pose outside the base limits",
                                           "unreachable")
                transport = tools.connect(action, "transport", start, goal, group="base")
            except ActionInfeasible as error:
                search.fail(error, f"spot {number} ({position[0]:.3f}, {position[1]:.3f}) "
                                   f"yaw {math.degrees(yaw):.0f} deg")
                continue
            world.set_configuration(goal)
            world.detach(label)
            placed = world.object_pose(label)
            g.poses[label], g.held, g.grasp, g.q = placed, None, None, goal
            return ActionSolution(
                index=index, action=action, kind="place", object=label,
                releases=label, releases_into=region.name, region=region.name, grasp=None, grasp_pose=None, nominal_pose=placed,
                motions=(transport, Motion("open", "gripper", None)))
    world.set_configuration(start)
    raise ActionInfeasible(
        action, f"no feasible placement of {label} in {region.name} for the base-only "
        f"robot: {search.tried} of {len(chosen)} spots tried ({search.counts()}); last: "
        f"{search.last}; change: a larger or nearer region, or raise placements= on "
        f"{tools.where(geometry)}")
