"""Kind ``relocate``: the next object to pick is carried to another region (or, written
``relocate:LABEL=REGION``, into that scene region). The plan no longer fits the world:
ReplanTasks rewrites the problem from perception and plans again."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.errors import UsageError
from tampbt.execution.perturbations.base import (
    Effect,
    PerturbationKind,
    Strike,
    object_labels,
    object_target,
)
from tampbt.geometry.regions import resting_pose_in, scene_region, support_z

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext
    from tampbt.geometry.pose import Pose


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Move the target into its region, or the first other region that is no goal's."""
    p = strike.perturbation
    label = object_target(ctx, p)
    if label is None:
        return Effect(False, "relocate: nothing left to pick, no effect")
    pose = ctx.backend.object_pose(label)
    into = p.target.split("=", 1)[1] if p.target and "=" in p.target else None
    target = _into(ctx, into, pose) if into else _other_region(ctx, label, pose)
    if target is None:
        return Effect(False, f"relocate: no other region for {label}, no effect")
    ctx.world_control().set_object_pose(label, target[1])
    return Effect(True, f"relocated {label} to {target[0]}")


def _other_region(ctx: ExecutionContext, label: str, pose: Pose) -> tuple[str, Pose] | None:
    """A spot in a region the object is not in, and that is no goal region."""
    goal = ctx.problem.task.goal_objects
    seen = ctx.observe().object_poses
    for binding in ctx.problem.config.objects.values():
        if binding.kind != "region" or binding.pddl in goal:
            continue
        region = scene_region(ctx.problem.scene, binding.scene, seen)
        if region.on == label:
            continue  # a region on the object itself moves with it
        if region.contains(pose.position, 0.01) or region.size[2] == 0:
            continue
        support = support_z(ctx.problem.scene, pose.position, ctx.observe().object_poses)
        return binding.scene, resting_pose_in(region, pose, support)
    return None


def _into(ctx: ExecutionContext, region_name: str, pose: Pose) -> tuple[str, Pose]:
    try:
        region = scene_region(ctx.problem.scene, region_name, ctx.observe().object_poses)
    except KeyError as error:
        raise UsageError(f"relocate: {error.args[0]}") from None
    support = support_z(ctx.problem.scene, pose.position, ctx.observe().object_poses)
    return region.name, resting_pose_in(region, pose, support)


KIND = PerturbationKind(
    name="relocate", doc="the next object to pick moves to another region",
    recovery="ReplanTasks", window=(3.0, 12.0), apply=apply, targets=object_labels)
