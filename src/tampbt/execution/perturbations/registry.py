"""The perturbation registry, built once from an explicit list of the kinds' modules."""

from __future__ import annotations

from tampbt.execution.perturbations import drop, goal, nudge, obstacle, relocate, remove
from tampbt.execution.perturbations.base import PerturbationKind

_ENTRIES = (nudge.KIND, relocate.KIND, remove.KIND, drop.KIND, obstacle.KIND,
            obstacle.AHEAD, goal.KIND)
"""In the order the CLI help, the campaign and the view's buttons list them."""


def _by_name(entries: tuple[PerturbationKind, ...]) -> dict[str, PerturbationKind]:
    registry: dict[str, PerturbationKind] = {}
    for entry in entries:
        if entry.name in registry:
            raise ValueError(f"perturbation kind {entry.name!r} registered twice")
        if entry.variant is not None and entry.kind not in registry:
            raise ValueError(f"variant {entry.name!r} registered before its kind")
        registry[entry.name] = entry
    return registry


PERTURBATIONS: dict[str, PerturbationKind] = _by_name(_ENTRIES)
"""Every perturbation kind and variant by name (``nudge``, ``obstacle:ahead``, ...)."""
KINDS: tuple[str, ...] = tuple(e.name for e in _ENTRIES if e.variant is None)
"""The kinds (what ``--perturb`` takes before ``:``), without their variants."""
VARIANTS: dict[str, tuple[str, ...]] = {
    kind: tuple(e.variant for e in _ENTRIES if e.kind == kind and e.variant is not None)
    for kind in KINDS}
"""Each kind's variants (``{"obstacle": ("ahead",), "nudge": (), ...}``)."""
