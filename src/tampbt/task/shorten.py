"""Plan post-processing: remove detours and loops that greedy search leaves in a plan.

Enforced hill-climbing commits to the first improving successor, so on ties it can take
a detour (``move a c; move c b`` where ``move a b`` does the same). Two cheap, sound
rewrites run until nothing changes:

* **state loops**: when the state before step i equals the state before step j, steps
  i..j-1 are dropped;
* **shortcuts**: a window of two or three steps is replaced by one action that is
  applicable where the window starts and reaches exactly the state where it ends.

Both keep every later state identical, so the rest of the plan stays valid; the result
is validated again anyway.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

from tampbt.task.model import GroundAction, Plan, State
from tampbt.task.problem import PlanningTask
from tampbt.task.validate import validate_plan

MAX_WINDOW = 3


def shorten_plan(task: PlanningTask, plan: Plan) -> Plan:
    """A plan no longer than ``plan`` that reaches the same final state."""
    actions = list(plan.actions)
    states = list(validate_plan(task, plan).states)
    changed = True
    while changed:
        changed = _drop_loop(actions, states) or _shortcut(task, actions, states)
    return Plan(tuple(actions))


def _drop_loop(actions: list[GroundAction], states: list[State]) -> bool:
    first_seen: dict[State, int] = {}
    for index, state in enumerate(states):
        earlier = first_seen.get(state)
        if earlier is not None:
            del actions[earlier:index]
            del states[earlier:index]
            return True
        first_seen[state] = index
    return False


def _shortcut(task: PlanningTask, actions: list[GroundAction], states: list[State]) -> bool:
    for window in range(MAX_WINDOW, 1, -1):
        for start in range(len(actions) - window + 1):
            source, target = states[start], states[start + window]
            for candidate in dict.fromkeys(_candidates(task, source, target)):
                if task.is_applicable(source, candidate) and task.apply(source, candidate) == (
                        target):
                    actions[start:start + window] = [candidate]
                    del states[start + 1:start + window]
                    return True
    return False


def _candidates(task: PlanningTask, source: State, target: State) -> Iterator[GroundAction]:
    """Ground actions whose unconditional add effects can produce every atom of
    ``target - source`` (found by unifying all of them jointly with the schema's adds)."""
    added = sorted(target.atoms - source.atoms)
    if not added:
        return
    for name in task.action_names:
        schema = task.fd_action(name)
        adds = [e.literal for e in schema.effects
                if not e.parameters and not e.literal.negated]
        if len(adds) < len(added) or not {a.predicate for a in added} <= {
                lit.predicate for lit in adds}:
            continue
        params = schema.parameters[: schema.num_external_parameters]
        for binding in _joint_bindings(added, adds, {}):
            if not all(task.is_of_type(binding[p.name], p.type_name)
                       for p in params if p.name in binding):
                continue  # the adds unify, but an argument has the wrong type
            free = [p for p in params if p.name not in binding]
            domains = [task.objects_of_type(p.type_name) for p in free]
            for values in itertools.product(*domains):
                full = {**binding, **{p.name: v for p, v in zip(free, values, strict=True)}}
                yield GroundAction(name, tuple(full[p.name] for p in params))


def _joint_bindings(atoms: list, literals: list, binding: dict[str, str]
                    ) -> Iterator[dict[str, str]]:
    if not atoms:
        yield binding
        return
    first, rest = atoms[0], atoms[1:]
    for literal in literals:
        if literal.predicate != first.predicate or len(literal.args) != len(first.args):
            continue
        extended = _unify(literal.args, first.args, binding)
        if extended is not None:
            yield from _joint_bindings(rest, literals, extended)


def _unify(pattern: list[str], values: tuple[str, ...], binding: dict[str, str]
           ) -> dict[str, str] | None:
    result = dict(binding)
    for term, value in zip(pattern, values, strict=True):
        if term.startswith("?"):
            if result.setdefault(term, value) != value:
                return None
        elif term != value:
            return None
    return result
