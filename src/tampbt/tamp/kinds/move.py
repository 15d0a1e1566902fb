"""Kind ``move``: drive the mobile base to a region.

Roles: ``to`` (required), ``robot``, ``from``. No attributes of its own. Motions: stow (arm
home, when it is not) and drive (base, arm at home) to the pose of the target's base
region (``<region base=...>``); none for a fixed base. Template ``move.xml``. Geometric
test: ``robot-at-region`` (robot, region), also the run-time condition ``RobotAtRegion``
(:func:`robot_at_region`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import wrap_angle
from tampbt.geometry.regions import scene_region
from tampbt.tamp.kinds.base import (
    ActionInfeasible,
    Kind,
    MotionState,
    MotionTools,
    PredicateTestSpec,
    no_attributes,
)
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.scene import Region
    from tampbt.tamp.config import ActionGeometry, ObjectBinding
    from tampbt.tamp.problem import GeometricState, TampProblem
    from tampbt.tamp.solution import ActionSolution, Motion

BASE_TOLERANCE = 0.05
"""How far (m) outside its base region a base still counts as in it."""


def robot_at_region(region: Region | None, base: tuple[float, float, float] | None) -> bool:
    """The mobile base stands in ``region`` (always true for a fixed base: ``base`` None;
    a region None, no base region, is never reached)."""
    if base is None:
        return True  # a fixed base reaches everything it is configured for
    if region is None:
        return False
    return region.contains((base[0], base[1], region.pose.position[2]), BASE_TOLERANCE)


def _at_region(problem: TampProblem, b: Mapping[str, ObjectBinding], roles: Mapping[str, str],
               g: GeometricState) -> bool:
    if g.base is None:
        return True
    name = problem.base_region(roles["region"])
    return robot_at_region(scene_region(problem.scene, name, g.object_poses) if name else None,
                           g.base)


def plan(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
         geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """Stow the arm if needed, then drive the base to the target's base region."""
    from tampbt.tamp.solution import ActionSolution

    problem, world = tools.problem, tools.world
    region_name = problem.base_region(roles["to"])
    if world.spec.mobile_base is None:
        return ActionSolution(index=index, action=action, kind="move", object=None,
                              region=region_name, grasp=None, grasp_pose=None,
                              nominal_pose=None, motions=(), base_goal=region_name)
    if region_name is None:
        raise ActionInfeasible(action, f"region {roles['to']} has no base region")
    region = scene_region(problem.scene, region_name, g.poses)
    motions = []
    stow = stow_arm(tools, action, g)
    if stow is not None:
        motions.append(stow)
    goal = g.q.copy()
    goal[0:3] = base_goal(region.pose.position[0], region.pose.position[1], region.pose.yaw())
    motions.append(tools.connect(action, "drive", g.q, goal, group="base"))
    g.q = goal
    world.set_configuration(goal)
    return ActionSolution(index=index, action=action, kind="move", object=None,
                          region=region_name, grasp=None, grasp_pose=None,
                          nominal_pose=None, motions=tuple(motions), base_goal=region_name)


def stow_arm(tools: MotionTools, action: GroundAction, g: MotionState) -> Motion | None:
    """The motion bringing the arm home before the base drives (None when it is home);
    ``g`` is updated."""
    arm = tools.world.group_indices("arm")
    if not arm or np.max(np.abs(g.q[arm] - tools.home[arm])) <= 1e-3:  # none: base-only
        return None
    # the base drives with the arm at home (e.g. replanned after the arm stopped
    # mid-motion): stow it first
    stowed = tools.arm_home(g.q)
    motion = tools.connect(action, "stow", g.q, stowed)
    g.q = stowed
    return motion


def base_goal(x: float, y: float, yaw: float) -> tuple[float, float, float]:
    """A base goal OMPL accepts: yaw exactly +-pi sits on the SE2 bound, which OMPL
    rejects as an invalid goal."""
    wrapped = max(-math.pi + 1e-6, min(math.pi - 1e-6, wrap_angle(yaw)))
    return (x, y, wrapped)


KIND = Kind(
    name="move", required=("to",), optional=("robot", "from"), attributes=(),
    parse=no_attributes, plan=plan, template="move.xml", drives_base=True,
    tests=(PredicateTestSpec("robot-at-region", ("robot", "region"), _at_region,
                             "the mobile base stands in the region's base region (always "
                             "true for a fixed base)"),),
    doc="drive (base, arm at home)")
