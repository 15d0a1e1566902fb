"""Kind ``goal``: someone else achieves the goal, putting every goal object that is not
in the hand into its goal region; the trees see the goal hold and succeed without more
motion."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.execution.perturbations.base import Effect, PerturbationKind, Strike
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import scene_region, support_z

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext
    from tampbt.task.model import Atom


def placements(ctx: ExecutionContext) -> list[Atom]:
    """The goal's ``(pred object region)`` atoms of geometric ``object-in-region``
    predicates that must hold (positive, under conjunctions only: an atom under
    ``(not ...)`` or in one branch of an ``or`` is not served), in the order the
    configuration lists the predicates, then by object and region."""
    required = ctx.problem.task.goal.required_atoms()
    out: list[Atom] = []
    for pred, test in ctx.problem.config.predicates.items():
        if test.test == "object-in-region":
            out += sorted(a for a in required if a.predicate == pred and len(a.args) == 2)
    return out


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Put each goal object on a free spot of its goal region (the footprint test the
    planner uses)."""
    sim = ctx.backend
    moved, full = [], []
    poses = {label: sim.object_pose(label) for label in sim.object_labels}
    for atom in placements(ctx):
        obj, reg = atom.args
        label, region_name = ctx.problem.scene_label(obj), ctx.problem.scene_label(reg)
        if label not in poses or sim.held_object() == label:
            continue
        region = scene_region(ctx.problem.scene, region_name, poses)
        pose = poses[label]
        if region.contains(pose.position, 0.01):
            continue  # already there
        height = pose.position[2] - support_z(ctx.problem.scene, pose.position,
                                              ctx.observe().object_poses)
        spots = ctx.manager.spots(label, region, poses, height).free
        if not spots:
            full.append(label)
            continue
        poses[label] = Pose(spots[0], pose.quaternion)
        ctx.world_control().set_object_pose(label, poses[label])
        moved.append(label)
    if not moved:
        why = f"no free spot for {', '.join(full)}" if full else "nothing left to serve"
        return Effect(False, f"goal: {why}, no effect")
    return Effect(True, "someone served " + ", ".join(moved))


KIND = PerturbationKind(
    name="goal", doc="someone else achieves the goal",
    recovery="SUCCESS, no more motion", window=(2.0, 25.0), apply=apply)
