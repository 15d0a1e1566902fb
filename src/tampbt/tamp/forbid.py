"""Feeding geometric failures back to task planning: forbid grounded actions.

An action found geometrically infeasible (``(pick rob cola shelf)``: no reachable grasp)
is forbidden in a rewritten task: its schema gets the precondition
``(not (tampbt-forbidden-pick ?r ?d ?p))`` and the problem lists the forbidden groundings.
The rewritten files are ordinary PDDL, so every planner backend reads them.
"""

from __future__ import annotations

import tempfile
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

from tampbt.task import GroundAction, PlanningTask, load_task, problem_text
from tampbt.task.sexpr import SList, Symbol, parse, to_text


def _symbol(text: str) -> Symbol:
    return Symbol(text, text, 0, 0)


def forbidden_predicate(action_name: str) -> str:
    return f"tampbt-forbidden-{action_name}"


def forbid_actions(task: PlanningTask, actions: Sequence[GroundAction],
                   folder: Path | None = None) -> PlanningTask:
    """The same task in which ``actions`` can never be applied (its files are written
    into ``folder``, default a temporary one: the task keeps their text in memory)."""
    by_schema: dict[str, list[GroundAction]] = defaultdict(list)
    for action in actions:
        by_schema[action.name].append(action)
    domain = parse(task.domain_text, str(task.domain_file))
    for item in domain.items:
        if not isinstance(item, SList):
            continue
        if item.head() == ":predicates":
            for name in by_schema:
                params = [p for p, _ in task.action_parameters(name)]
                item.items.append(SList([_symbol(forbidden_predicate(name)),
                                         *map(_symbol, params)]))
        if item.head() == ":action" and item.items[1].text in by_schema:  # type: ignore[union-attr]
            name = item.items[1].text  # type: ignore[union-attr]
            params = [p for p, _ in task.action_parameters(name)]
            guard = SList([_symbol("not"), SList([_symbol(forbidden_predicate(name)),
                                                  *map(_symbol, params)])])
            keys = [getattr(x, "text", None) for x in item.items]
            if ":precondition" in keys:
                at = keys.index(":precondition") + 1
                item.items[at] = SList([_symbol("and"), item.items[at], guard])
            else:
                item.items[2:2] = [_symbol(":precondition"), guard]
        if item.head() == ":requirements" and not any(
                getattr(x, "text", "") == ":negative-preconditions" for x in item.items):
            item.items.append(_symbol(":negative-preconditions"))
    if folder is None:
        with tempfile.TemporaryDirectory(prefix="tampbt-forbid-") as tmp:
            return forbid_actions(task, actions, Path(tmp))
    folder.mkdir(parents=True, exist_ok=True)
    domain_file = folder / "domain.pddl"
    domain_file.write_text(to_text(domain) + "\n")
    problem_file = folder / "problem.pddl"
    problem_file.write_text(problem_text(task, task.init).replace("  (:init\n", "  (:init\n" + "".join(
        f"    ({forbidden_predicate(a.name)} {' '.join(a.args)})\n" for a in actions), 1))
    return load_task(domain_file, problem_file)
