"""Kind ``drop``: the gripper lets go of its object 0.2 s into a grasp made at or after
the perturbation's time (while lifting); the object falls back onto its support and the
pick is redone (the plan's step goes back)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tampbt.execution.perturbations.base import (
    Effect,
    PerturbationKind,
    Strike,
    object_labels,
)

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext

AFTER_GRASP_S = 0.2
"""How long after the grasp the object falls (simulated s)."""


def apply(ctx: ExecutionContext, strike: Strike) -> Effect | None:
    """Open the hand on the held object (the target, if given); ``None`` (try again)
    until such a grasp is :data:`AFTER_GRASP_S` old."""
    held, target = strike.held, strike.perturbation.target
    # the order matters: due_since() fixes a tick-timed drop's time when first asked
    if (held is None or (target and held != target)
            or strike.grasp_started < strike.due_since()
            or ctx.backend.time - strike.grasp_started < AFTER_GRASP_S):
        return None
    ctx.world_control().drop_held()
    return Effect(True, f"dropped {held}")


KIND = PerturbationKind(
    name="drop", doc="the gripper lets go just after grasping",
    recovery="the pick is redone", window=(1.0, 15.0), apply=apply, targets=object_labels,
    never="nothing was grasped after its time")
