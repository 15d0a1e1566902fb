"""The perturbation kinds: one module per kind, each exporting a
:class:`~tampbt.execution.perturbations.base.PerturbationKind` (docs/execution.md,
"Perturbations").

``PERTURBATIONS`` maps each name ``--perturb`` takes (``nudge``, ``obstacle:ahead``) to its
kind; the CLI help, the campaign's kinds, windows and recoverability and the live view's
buttons are generated from it. :class:`Perturbation` is a perturbation as written, with its
one parser; :mod:`tampbt.execution.perturb` decides when each strikes.

Adding a kind: a module here whose ``KIND`` gives its name, doc, expected recovery,
campaign window, targets and ``apply``, listed in ``registry._ENTRIES`` (the order the
CLI, campaign and view show them in); a variant of a kind (``KIND:VARIANT``) is an entry
of its own, listed after its kind.
"""

from __future__ import annotations

from tampbt.execution.perturbations.base import Effect, PerturbationKind, Strike
from tampbt.execution.perturbations.registry import KINDS, PERTURBATIONS, VARIANTS
from tampbt.execution.perturbations.spec import Perturbation

__all__ = ["KINDS", "PERTURBATIONS", "VARIANTS", "Effect", "Perturbation",
           "PerturbationKind", "Strike", "help_lines"]


def help_lines(indent: str = "  ") -> list[str]:
    """One line per registry entry, ``name  what happens  -> expected recovery`` (the
    ``tampbt run --help`` table)."""
    width = max(len(name) for name in PERTURBATIONS) + 2
    doc_width = max(len(e.doc) for e in PERTURBATIONS.values()) + 2
    return [f"{indent}{name:<{width}}{e.doc:<{doc_width}}-> {e.recovery}"
            for name, e in PERTURBATIONS.items()]
