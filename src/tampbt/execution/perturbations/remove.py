"""Kind ``remove``: the next object to pick disappears (a drink no longer available).
When the goal needs it the run must fail cleanly; when it does not, nothing is lost."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.execution.perturbations.base import (
    Effect,
    PerturbationKind,
    Strike,
    object_labels,
    object_target,
)

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext
    from tampbt.tamp.problem import TampProblem


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Take the target (default: the next object to pick) out of the world."""
    label = object_target(ctx, strike.perturbation)
    if label is None:
        return Effect(False, "remove: nothing left to pick, no effect")
    ctx.world_control().remove_object(label)
    return Effect(True, f"removed {label}")


def goal_needs(problem: TampProblem, label: str) -> bool:
    """Whether the goal may need the scene object ``label``: its PDDL object is an
    argument of a positive literal of the goal (under ``(not ...)`` it is not needed:
    gone, it satisfies the negation), or the goal quantifies over objects (then any
    object may be needed)."""
    names = {b.pddl for b in problem.config.objects.values() if b.scene == label}
    for literal in problem.task.goal.literals():
        if not literal.positive:
            continue
        args = set(literal.atom.args)
        if args & names or any(a.startswith("?") for a in args):
            return True
    return False


def recoverable(problem: TampProblem | None, target: str | None) -> bool:
    """Recoverable only when the removed object is known and the goal does not need it
    (the default target, the next object to pick, is there to be served)."""
    return problem is not None and target is not None and not goal_needs(problem, target)


KIND = PerturbationKind(
    name="remove", doc="the next object to pick disappears",
    recovery="clean FAILURE if needed", window=(0.5, 10.0), apply=apply,
    targets=object_labels, recoverable=recoverable)
