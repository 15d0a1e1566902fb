"""A perturbation as written: ``KIND[:TARGET][@TIME_S]`` or ``KIND[:TARGET]#TICK``.

:meth:`Perturbation.parse` is the one parser of that text (the command line, campaign
files, the live view's buttons). ``TARGET`` is a variant when the kind has one of that
name (``obstacle:ahead``), else what it aims at (an object label; ``relocate`` also
takes ``LABEL=REGION``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tampbt.errors import UsageError
from tampbt.execution.perturbations.base import PerturbationKind
from tampbt.execution.perturbations.registry import KINDS, PERTURBATIONS, VARIANTS

if TYPE_CHECKING:
    from tampbt.tamp.problem import TampProblem


@dataclass(frozen=True)
class Perturbation:
    """One perturbation: ``kind``, optional ``target`` label or ``variant``, and when: at
    simulated time ``at`` (s), or at tick ``tick`` when that is given.

    A ``target`` that names one of the kind's variants is taken as the variant, so
    ``Perturbation("obstacle", "ahead")`` is ``obstacle:ahead``."""

    kind: str
    target: str | None = None
    at: float = 2.0
    tick: int | None = None
    variant: str | None = None

    def __post_init__(self) -> None:
        if self.variant is None and self.target in VARIANTS.get(self.kind, ()):
            object.__setattr__(self, "variant", self.target)
            object.__setattr__(self, "target", None)

    @property
    def name(self) -> str:
        """The registry name: ``KIND`` or ``KIND:VARIANT``."""
        return f"{self.kind}:{self.variant}" if self.variant else self.kind

    @property
    def entry(self) -> PerturbationKind:
        """The kind's registry entry (KeyError for a kind nobody registered)."""
        return PERTURBATIONS[self.name]

    def __str__(self) -> str:
        text = self.name + (f":{self.target}" if self.target else "")
        return f"{text}#{self.tick}" if self.tick is not None else f"{text}@{self.at:g}"

    def is_due(self, now: float, tick: int) -> bool:
        """Whether its time (or tick) has come."""
        return tick >= self.tick if self.tick is not None else now >= self.at

    def recoverable(self, problem: TampProblem | None = None) -> bool:
        """Whether the goal can still be reached after it (see
        :attr:`PerturbationKind.recoverable`)."""
        return self.entry.recoverable(problem, self.target)

    @staticmethod
    def parse(text: str) -> Perturbation:
        """``KIND[:TARGET][@TIME_S|#TICK]``; UsageError naming the fix on bad input."""
        if "#" in text:
            spec, _, tick_text = text.partition("#")
            base = Perturbation.parse(spec)
            try:
                tick = int(tick_text)
            except ValueError:
                raise UsageError(f"bad tick {tick_text!r} in {text!r}",
                                 hint="a whole number of ticks, e.g. nudge#20") from None
            if tick < 0:
                raise UsageError(f"the tick of {text!r} must be >= 0")
            return Perturbation(base.kind, base.target, 0.0, tick, base.variant)
        spec, _, when = text.partition("@")
        kind, _, target = spec.partition(":")
        kind = kind.strip().lower()
        if kind not in KINDS:
            raise UsageError(f"unknown perturbation {kind!r} in {text!r}",
                             hint="kinds: " + ", ".join(KINDS) + "; syntax KIND[:TARGET][@TIME_S]")
        at = 2.0
        if when:
            try:
                at = float(when)
            except ValueError:
                raise UsageError(f"bad time {when!r} in {text!r}",
                                 hint="seconds of simulated time, e.g. nudge@3.5") from None
            if not (at >= 0 and math.isfinite(at)):
                raise UsageError(f"the time of {text!r} must be >= 0")
        return Perturbation(kind, target.strip() or None, at)
