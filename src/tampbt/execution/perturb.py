"""Perturbations: the world changing under the robot while it executes; here, *when*.

Written ``KIND[:TARGET][@TIME_S]`` or ``KIND[:TARGET]#TICK`` on the command line (``nudge@4``,
``relocate:drink_juice@2``, ``relocate:cube_red=shelf_left_top@1`` (into that scene
region), ``remove:drink_cola``, ``obstacle:ahead@8``) or as entries of a campaign file
(:class:`Perturbation`). When no target is given the kind chooses what makes the
perturbation bite: the next object the plan will pick, the object in the gripper, the path
of the next base motion.

What each kind does, and the recovery expected of it, is its module in
:mod:`tampbt.execution.perturbations` (``PERTURBATIONS``, listed by ``tampbt run --help``).
The :class:`Injector` decides when: at its time or tick, again at every tick while the kind
cannot act yet (a drop while nothing is held), and as never applied if the run ends first.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from tampbt.execution.context import ExecutionContext
from tampbt.execution.perturbations import KINDS, PERTURBATIONS, Perturbation, Strike
from tampbt.execution.perturbations.obstacle import AHEAD_M

__all__ = ["AHEAD_M", "KINDS", "PERTURBATIONS", "RECOVERABLE", "Applied", "Injector",
           "Perturbation"]

RECOVERABLE = tuple(k for k in KINDS if PERTURBATIONS[k].recoverable(None, None))
"""The kinds whose usual target leaves the goal reachable (all but ``remove``)."""


@dataclass(frozen=True)
class Applied:
    """A perturbation whose time came: when (simulated s), what it did, and whether it
    changed the world at all (``changed=False``: it had nothing to act on, e.g. a relocate
    with no other region; reported apart, never counted as a recovery)."""

    perturbation: Perturbation
    time: float
    effect: str
    changed: bool


class Injector:
    """Applies perturbations to a simulation when their time comes (see module doc)."""

    def __init__(self, perturbations: list[Perturbation], seed: int = 0) -> None:
        self.waiting = list(perturbations)
        self.applied: list[Applied] = []
        self.rng = np.random.default_rng(seed)
        self._held_label: str | None = None
        self._first_due: dict[int, float] = {}
        self._grasp_started = 0.0

    def add(self, perturbations: list[Perturbation], now: float) -> None:
        """Queue ``perturbations`` to apply from ``now`` on (asked for during the run)."""
        for p in perturbations:
            self.waiting.append(Perturbation(p.kind, p.target, max(p.at, now),
                                             variant=p.variant))

    def due(self, now: float, ctx: ExecutionContext) -> list[Applied]:
        """Apply every perturbation whose time has come."""
        held = ctx.backend.held_object()
        if held != self._held_label:  # a new grasp (or a release) starts now
            self._held_label, self._grasp_started = held, now
        done = []
        for p in list(self.waiting):
            if not p.is_due(now, ctx.tick):
                continue
            strike = Strike(p, self.rng, partial(self._due_since, p, now),
                            self._held_label, self._grasp_started, len(self.applied))
            effect = p.entry.apply(ctx, strike)
            if effect is None:
                continue  # not applicable yet (e.g. drop while nothing is held): retry
            self.waiting.remove(p)
            applied = Applied(p, now, effect.message, changed=effect.changed)
            self.applied.append(applied)
            done.append(applied)
        return done

    def never_applied(self, now: float) -> list[Applied]:
        """The perturbations still waiting when the run ended, as not applied."""
        return [Applied(p, now, f"never applicable: {p.entry.never}", changed=False)
                for p in self.waiting]

    def _due_since(self, p: Perturbation, now: float) -> float:
        """When ``p`` became due (for a tick-timed one: the first time it was checked)."""
        if p.tick is None:
            return p.at
        return self._first_due.setdefault(id(p), now)
