"""Kind ``nudge``: the next object to pick slides 3.5 cm, in a direction drawn from the
run's seed. Its pose no longer matches the plan: the Pick's pre-condition fails and
ReplanMotion plans a new grasp motion."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from tampbt.execution.perturbations.base import (
    Effect,
    PerturbationKind,
    Strike,
    object_labels,
    object_target,
)
from tampbt.geometry.pose import Pose

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext

DISTANCE_M = 0.035
"""How far the object slides (m)."""


def apply(ctx: ExecutionContext, strike: Strike) -> Effect:
    """Slide the target (default: the next object to pick) by :data:`DISTANCE_M`."""
    label = object_target(ctx, strike.perturbation)
    if label is None:
        return Effect(False, "nudge: nothing left to pick, no effect")
    pose = ctx.backend.object_pose(label)
    angle = float(strike.rng.uniform(0, 2 * math.pi))
    offset = DISTANCE_M * np.array([math.cos(angle), math.sin(angle), 0.0])
    moved = Pose(tuple(np.add(pose.position, offset)), pose.quaternion)
    ctx.world_control().set_object_pose(label, moved)
    return Effect(True, f"nudged {label} by 3.5 cm")


KIND = PerturbationKind(
    name="nudge", doc="the next object to pick slides 3.5 cm",
    recovery="ReplanMotion (new grasp)", window=(0.5, 2.5), apply=apply,
    targets=object_labels)
