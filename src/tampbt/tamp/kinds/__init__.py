"""The action-kind registry: one module per built-in kind (docs/tamp.md, docs/kinds.md).

``KINDS`` maps a kind's name (the element of ``<actions>`` in tamp.xml) to its
:class:`~tampbt.tamp.kinds.base.Kind`; ``PREDICATE_TESTS`` every geometric test a kind
contributes. User-defined kinds (``<kind>`` in tamp.xml) are composed from primitives by
:mod:`tampbt.tamp.kinds.custom` and live in their configuration, not here.

Adding a built-in kind: a module here with a ``KIND`` (roles, attributes, planner,
template, tests), listed in ``_MODULES``, and its section in docs/tamp.md.
"""

from __future__ import annotations

from tampbt.tamp.kinds import arm, custom, move, pick, place
from tampbt.tamp.kinds.base import (
    ActionInfeasible,
    Kind,
    MotionState,
    MotionTools,
    PredicateTestSpec,
    Search,
)

_MODULES = (pick, place, move, arm)

KINDS: dict[str, Kind] = {m.KIND.name: m.KIND for m in _MODULES}
"""The built-in kinds by name."""

PREDICATE_TESTS: dict[str, PredicateTestSpec] = {
    t.name: t for t in (*[t for m in (place, pick, move, arm) for t in m.KIND.tests],
                        *custom.TESTS)}
"""Geometric tests a PDDL predicate can map to, by name."""

__all__ = ["KINDS", "PREDICATE_TESTS", "ActionInfeasible", "Kind", "MotionState",
           "MotionTools", "PredicateTestSpec", "Search"]
