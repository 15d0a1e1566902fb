"""What every perturbation kind is made of (:class:`PerturbationKind`), and the helpers
several kinds share.

A kind is one module of this package. The injector (:mod:`tampbt.execution.perturb`)
decides *when* a perturbation strikes; the kind decides *what* it does, through
:attr:`PerturbationKind.apply`, given the run's context and a :class:`Strike` (the
perturbation and the injector's state it may use).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, NamedTuple

from tampbt.errors import UsageError
from tampbt.geometry.regions import supports

if TYPE_CHECKING:
    import numpy as np

    from tampbt.execution.context import ExecutionContext
    from tampbt.execution.perturbations.spec import Perturbation
    from tampbt.geometry.pose import Pose
    from tampbt.geometry.scene import Region
    from tampbt.tamp.problem import TampProblem


class Effect(NamedTuple):
    """What a perturbation did: whether it changed the world at all (``False``: it had
    nothing to act on, reported as not applied) and a sentence saying what happened."""

    changed: bool
    message: str


@dataclass(frozen=True)
class Strike:
    """A perturbation whose time has come, with the injector's state a kind may use."""

    perturbation: Perturbation
    rng: np.random.Generator
    """The run's perturbation generator (seeded by the run's seed)."""
    due_since: Callable[[], float]
    """When the perturbation became due (simulated s; for a tick-timed one, the first time
    this is asked)."""
    held: str | None
    """The object in the gripper as the injector last saw it."""
    grasp_started: float
    """When the current grasp (or release) began (simulated s)."""
    applied_before: int
    """How many perturbations were applied before this one (names new bodies)."""


Vec3 = tuple[float, float, float]
Apply = Callable[["ExecutionContext", Strike], "Effect | None"]
Targets = Callable[["ExecutionContext"], tuple[str, ...]]
Recoverable = Callable[["TampProblem | None", "str | None"], bool]


def always_recoverable(problem: TampProblem | None, target: str | None) -> bool:
    """Whatever it aims at, the goal can still be reached."""
    return True


def no_targets(ctx: ExecutionContext) -> tuple[str, ...]:
    """A kind that takes no target: it finds what to act on itself."""
    return ()


def object_labels(ctx: ExecutionContext) -> tuple[str, ...]:
    """A kind aimed at an object: any object perception reports."""
    return tuple(ctx.backend.object_labels)


@dataclass(frozen=True)
class PerturbationKind:
    """One perturbation kind: the whole contract between a kind's module and the rest.

    ``name`` is what ``--perturb`` takes before ``:``/``@`` (``nudge``), or
    ``KIND:VARIANT`` for a variant of a kind that works differently (``obstacle:ahead``);
    ``doc`` says what happens and ``recovery`` what recovery the trees are expected to
    make (both one line: the CLI help and docs show them); ``window`` is when a campaign
    strikes with it by default (simulated s, fitted to the bartender). ``apply`` changes
    the world: an :class:`Effect`, or ``None`` when it cannot act yet and must be tried
    again at the next tick. ``targets`` lists what an explicit ``:TARGET`` may name in a
    run (empty: it takes none). ``recoverable(problem, target)`` says whether the goal can
    still be reached afterwards (``problem`` ``None`` or ``target`` ``None``: not known
    which object it strikes, so the answer for the kind's usual target). ``never`` says
    why one still waiting when the run ends never applied."""

    name: str
    doc: str
    recovery: str
    window: tuple[float, float]
    apply: Apply
    targets: Targets = no_targets
    recoverable: Recoverable = always_recoverable
    never: str = "its time never came"

    @property
    def kind(self) -> str:
        """The kind's name without its variant (``obstacle`` for ``obstacle:ahead``)."""
        return self.name.partition(":")[0]

    @property
    def variant(self) -> str | None:
        """The variant (``ahead`` for ``obstacle:ahead``), ``None`` for a plain kind."""
        return self.name.partition(":")[2] or None


# ---------------------------------------------------------------------- shared helpers
def next_pick(ctx: ExecutionContext) -> str | None:
    """The next object the plan will pick that is not in the gripper, if any."""
    check = ctx.cursor.monitor.current_step(ctx.symbolic_state())
    first = check.step or 1
    held = ctx.backend.held_object()
    for step in ctx.cursor.solution.steps[first - 1:]:
        if step.grasps is not None and step.grasps != held:
            return step.grasps
    return None


def object_target(ctx: ExecutionContext, p: Perturbation) -> str | None:
    """The object ``p`` strikes: its target (the part before ``=``) or the next object to
    pick; ``None`` when there is none left. A UsageError for a target the kind's
    ``targets`` do not list (no such object in the scene)."""
    label = p.target.split("=", 1)[0] if p.target else next_pick(ctx)
    targets = p.entry.targets(ctx)
    if label is not None and label not in targets:
        raise UsageError(f"perturbation {p}: no object {label!r} in the scene",
                         hint="objects: " + ", ".join(targets))
    return label


def free_spots_in(ctx: ExecutionContext, label: str, region: Region,
                  poses: Mapping[str, Pose], height: float) -> tuple[Vec3, ...]:
    """Where ``label`` can rest in ``region``, ``height`` above its bottom, among the other
    objects at ``poses``, best first: the planner's footprint test (place's free-spot
    search), the objects the region stands on (a tower's lower blocks) not counted as in
    the way, since they are under the spot, not beside it."""
    below = set(supports(ctx.problem.scene, region, poses))
    others = {k: v for k, v in poses.items() if k not in below}
    return ctx.manager.spots(label, region, others, height).free


def centre_first(ctx: ExecutionContext, label: str, region: Region,
                 poses: Mapping[str, Pose], height: float) -> Vec3 | None:
    """The region's centre if ``label`` fits there, else its best free spot
    (:func:`free_spots_in`); ``None`` when the region has no room for it."""
    centre = replace(region, size=(0.0, 0.0, region.size[2]))  # a grid of one: the centre
    for spots in (free_spots_in(ctx, label, centre, poses, height),
                  free_spots_in(ctx, label, region, poses, height)):
        if spots:
            return spots[0]
    return None
