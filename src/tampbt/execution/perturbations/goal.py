"""Kind ``goal``: someone else achieves the goal, putting every goal object that is not
in the hand into its goal region; the trees see the goal hold and succeed without more
motion.

Each object goes onto a free spot of its region (the footprint test the planner's place
uses). Stacked goals are built from the bottom up: an object whose goal region is on
another object (``(on block_b on_block_a)`` in a tower) is served after that object, and
only when that object is where the goal wants it (or, when the goal does not place it,
wherever it stands) and not in the hand; else it is left, and the effect says why in one
sentence per object."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.execution.perturbations.base import Effect, PerturbationKind, Strike, free_spots_in
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import scene_region, support_z

if TYPE_CHECKING:
    from collections.abc import Mapping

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


def goal_regions(ctx: ExecutionContext) -> list[tuple[str, str]]:
    """(object label, region name) of each :func:`placements` atom, bottom up: an object
    whose goal region is on another goal object after that object (stable otherwise)."""
    pairs = [(ctx.problem.scene_label(a.args[0]), ctx.problem.scene_label(a.args[1]))
             for a in placements(ctx)]
    wanted = first_regions(pairs)

    def depth(label: str, seen: frozenset[str] = frozenset()) -> int:
        below = ctx.problem.scene.region(wanted[label]).on
        if below is None or below not in wanted or below in seen:
            return 0  # on a fixed region, on an object the goal leaves where it is, a cycle
        return 1 + depth(below, seen | {label})

    return sorted(pairs, key=lambda pair: depth(pair[0]))


def first_regions(pairs: list[tuple[str, str]]) -> dict[str, str]:
    """Each object's first goal region in ``pairs`` (object label, region name)."""
    out: dict[str, str] = {}
    for label, region in pairs:
        out.setdefault(label, region)
    return out


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Put each goal object on a free spot of its goal region, the lower ones first."""
    sim = ctx.backend
    moved: list[str] = []
    left: list[str] = []
    held = sim.held_object()
    poses = {label: sim.object_pose(label) for label in sim.object_labels}
    wanted = goal_regions(ctx)
    for label, region_name in wanted:
        if label not in poses or held == label:
            continue
        region = scene_region(ctx.problem.scene, region_name, poses)
        pose = poses[label]
        if region.contains(pose.position, 0.01):
            continue  # already there
        why = _unsupported(ctx, region.on, first_regions(wanted), poses, held)
        if why is None:
            height = pose.position[2] - support_z(ctx.problem.scene, pose.position,
                                                  ctx.observe().object_poses)
            spots = free_spots_in(ctx, label, region, poses, height)
            if spots:
                poses[label] = Pose(spots[0], pose.quaternion)
                ctx.world_control().set_object_pose(label, poses[label])
                moved.append(label)
                continue
            why = f"has no free spot in {region_name}"
        left.append(f"{label} {why}")
    if not moved:
        why = ("; ".join(left) if left else "nothing left to serve")
        return Effect(False, f"goal: {why}, no effect")
    served = "someone served " + ", ".join(moved)
    return Effect(True, served + (f" ({'; '.join(left)})" if left else ""))


def _unsupported(ctx: ExecutionContext, support: str | None, wanted: Mapping[str, str],
                 poses: Mapping[str, Pose], held: str | None) -> str | None:
    """Why an object cannot be put on ``support`` (the object its goal region is on; None
    for a fixed region) now, or ``None`` when it can: the support must be seen, not in the
    hand, and where the goal wants it, if the goal places it."""
    if support is None:
        return None
    if support not in poses:
        return f"goes on {support}, which is gone"
    if support == held:
        return f"goes on {support}, which is in the hand"
    target = wanted.get(support)
    if target is not None and not scene_region(ctx.problem.scene, target, poses).contains(
            poses[support].position, 0.01):
        return f"goes on {support}, which is not in {target} yet"
    return None


KIND = PerturbationKind(
    name="goal", doc="someone else achieves the goal",
    recovery="SUCCESS, no more motion", window=(2.0, 25.0), apply=apply)
