"""Kind ``relocate``: the next object to pick is carried to another region (or, written
``relocate:LABEL=REGION``, into that scene region). The plan no longer fits the world:
ReplanTasks rewrites the problem from perception and plans again.

The object is put down where it fits, as someone carrying it would: the region's centre
when that is free, else the region's best free spot (the footprint test the planner's
place uses, :func:`~tampbt.execution.perturbations.base.centre_first`); never into
another object. A region with no room is passed over for the next one; with none left
(or a named region full) the perturbation is reported as not applied, with the reason."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.errors import UsageError
from tampbt.execution.perturbations.base import (
    Effect,
    PerturbationKind,
    Strike,
    centre_first,
    object_labels,
    object_target,
)
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import scene_region, support_z

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext
    from tampbt.geometry.scene import Region


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Move the target onto a free spot of its region, or of the first other region that
    is no goal's and has room."""
    p = strike.perturbation
    label = object_target(ctx, p)
    if label is None:
        return Effect(False, "relocate: nothing left to pick, no effect")
    into = p.target.split("=", 1)[1] if p.target and "=" in p.target else None
    target = _into(ctx, label, into) if into else _other_region(ctx, label)
    if isinstance(target, str):
        return Effect(False, f"relocate: {target}, no effect")
    ctx.world_control().set_object_pose(label, target[1])
    return Effect(True, f"relocated {label} to {target[0]}")


def _other_region(ctx: ExecutionContext, label: str) -> tuple[str, Pose] | str:
    """A free spot in a region the object is not in, and that is no goal region; or why
    there is none."""
    goal = ctx.problem.task.goal_objects
    seen = ctx.observe().object_poses
    pose = ctx.backend.object_pose(label)
    full = []
    for binding in ctx.problem.config.objects.values():
        if binding.kind != "region" or binding.pddl in goal:
            continue
        region = scene_region(ctx.problem.scene, binding.scene, seen)
        if region.on == label:
            continue  # a region on the object itself moves with it
        if region.contains(pose.position, 0.01) or region.size[2] == 0:
            continue
        spot = _spot(ctx, label, region, pose)
        if spot is not None:
            return binding.scene, spot
        full.append(binding.scene)
    if full:
        return f"no free spot for {label} in {', '.join(full)}"
    return f"no other region for {label}"


def _into(ctx: ExecutionContext, label: str, region_name: str) -> tuple[str, Pose] | str:
    """A free spot for ``label`` in the named region, or why there is none."""
    try:
        region = scene_region(ctx.problem.scene, region_name, ctx.observe().object_poses)
    except KeyError as error:
        raise UsageError(f"relocate: {error.args[0]}") from None
    spot = _spot(ctx, label, region, ctx.backend.object_pose(label))
    if spot is None:
        return f"no free spot for {label} in {region.name}"
    return region.name, spot


def _spot(ctx: ExecutionContext, label: str, region: Region, pose: Pose) -> Pose | None:
    """``label`` resting in ``region`` as high above the region's bottom as it is above
    its support now, orientation kept: at the centre if free, else the best free spot."""
    seen = ctx.observe().object_poses
    height = pose.position[2] - support_z(ctx.problem.scene, pose.position, seen)
    # where the objects really are: the world, not perception, decides what is in the way
    poses = {other: ctx.backend.object_pose(other) for other in ctx.backend.object_labels}
    spot = centre_first(ctx, label, region, poses, height)
    return None if spot is None else Pose(spot, pose.quaternion)


KIND = PerturbationKind(
    name="relocate", doc="the next object to pick moves to another region",
    recovery="ReplanTasks", window=(3.0, 12.0), apply=apply, targets=object_labels)
