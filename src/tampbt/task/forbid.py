"""Forbidding ground actions in a task: how geometric failures are fed back to task planning.

Two kinds of forbid, both written into a rewritten task:

* **everywhere** (static): ``(pick rob cola shelf)`` can never be applied. Its schema gets
  the precondition ``(not (tampbt-forbidden-pick ?r ?d ?p))`` and the problem lists the
  forbidden groundings (or, for STRIPS-only backends, ``(tampbt-allowed-pick ?r ?d ?p)``
  and the other groundings). Used for ``<configurations only="true">`` (an unconfigured
  action has no motion in any state) and with backends that cannot read the state form.
* **in a state**: the action had no feasible motion in the symbolic state ``S`` in which it
  was tried; it stays allowed elsewhere (a move blocked by a box is feasible once the box
  has gone). Each such forbid ``i`` gets a static fact ``(tampbt-forbidden-move-in-i rob a
  b)``; the derived predicate ``(tampbt-blocked-move ?r ?f ?t)`` holds when one of the facts
  holds together with ``S``'s description, and the schema gets ``(not (tampbt-blocked-move
  ?r ?f ?t))``. ``S`` is described by its fluent atoms only (those some action changes; the
  static ones are the same in every state): the reachable fluent atoms true in ``S``, and
  the negation of those false in it, so the guard matches ``S`` exactly: ground atoms,
  for which the planner's files declare the problem's objects as the domain's
  ``:constants`` (Fast Downward reads object names in a domain only there). A derived
  predicate keeps the rewritten task linear in the number of forbids (a disjunctive
  precondition would be split into exponentially many action copies). Fast Downward
  (``ff``, ``lama-first``) reads it; pyperplan (STRIPS) does not: see
  :data:`STATE_FORBID_PLANNERS`.

Both edit the task's checked s-expressions and build the new task in memory
(:meth:`PlanningTask.with_forbidden` is the entry point); no file is read or written.
"""

from __future__ import annotations

import contextlib
import copy
import io
import itertools
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from tampbt.task.model import Atom, GroundAction, State
from tampbt.task.problem import PlanningTask, atom_expression, problem_expression
from tampbt.task.sexpr import SExpr, SList, Symbol, to_text

STATE_FORBID_PLANNERS = frozenset({"ff", "lama-first"})
"""Backends that read the state-dependent forbid (derived predicates, negative and
disjunctive conditions: Fast Downward). The others get the static forbid instead."""


def _symbol(text: str) -> Symbol:
    return Symbol(text, text, 0, 0)


def forbidden_predicate(action_name: str) -> str:
    return f"tampbt-forbidden-{action_name}"


def _conjoin(action: SList, at: int, guard: SList) -> None:
    """``guard`` added to the precondition at ``action.items[at]``: into its ``and`` when it
    is one (pyperplan reads no nested ``and``)."""
    precondition = action.items[at]
    if isinstance(precondition, SList) and precondition.head() == "and":
        precondition.items.append(guard)
    else:
        action.items[at] = SList([_symbol("and"), precondition, guard])


def allowed_predicate(action_name: str) -> str:
    return f"tampbt-allowed-{action_name}"


def forbid_actions(task: PlanningTask, actions: Sequence[GroundAction], *,
                   positive: bool = False) -> PlanningTask:
    """The same task in which ``actions`` can never be applied (built in memory).

    With ``positive`` the task stays STRIPS (for pyperplan): instead of ``(not
    (tampbt-forbidden-pick ...))`` the schema gets ``(tampbt-allowed-pick ?r ?d ?p)`` and
    the problem lists every well-typed grounding but the forbidden ones."""
    by_schema: dict[str, list[GroundAction]] = defaultdict(list)
    for action in actions:
        by_schema[action.name].append(action)
    domain = task.domain_expression()
    predicate = allowed_predicate if positive else forbidden_predicate
    for item in domain.items:
        if not isinstance(item, SList):
            continue
        if item.head() == ":predicates":
            for name in by_schema:
                params = [p for p, _ in task.action_parameters(name)]
                item.items.append(SList([_symbol(predicate(name)), *map(_symbol, params)]))
        if item.head() == ":action" and item.items[1].text in by_schema:  # type: ignore[union-attr]
            name = item.items[1].text  # type: ignore[union-attr]
            params = [p for p, _ in task.action_parameters(name)]
            guard = SList([_symbol(predicate(name)), *map(_symbol, params)])
            if not positive:
                guard = SList([_symbol("not"), guard])
            keys = [getattr(x, "text", None) for x in item.items]
            if ":precondition" in keys:
                _conjoin(item, keys.index(":precondition") + 1, guard)
            else:
                item.items[2:2] = [_symbol(":precondition"), guard]
        if not positive and item.head() == ":requirements" and not any(
                getattr(x, "text", "") == ":negative-preconditions" for x in item.items):
            item.items.append(_symbol(":negative-preconditions"))
    if positive:
        facts = []
        for name, forbidden in by_schema.items():
            domains = [task.objects_of_type(t) for _, t in task.action_parameters(name)]
            banned = {tuple(a.args) for a in forbidden}
            facts += [Atom(predicate(name), args)
                      for args in itertools.product(*domains) if args not in banned]
    else:
        facts = [Atom(predicate(a.name), a.args) for a in actions]
    problem = problem_expression(task, task.init)
    _init_section(problem).items[1:1] = [atom_expression(fact) for fact in facts]
    return task.rewritten(problem, domain)


def _init_section(problem: SList) -> SList:
    section = next((item for item in problem.items if isinstance(item, SList)
                    and item.head() == ":init"), None)
    if section is None:  # load_task's checks make one
        raise ValueError(f"{problem.line}: no (:init section")
    return section


@dataclass(frozen=True)
class StateForbid:
    """``action`` forbidden in the symbolic state ``state`` only."""

    action: GroundAction
    state: State

    def __str__(self) -> str:
        return f"{self.action} in {self.state}"


def blocked_predicate(action_name: str) -> str:
    return f"tampbt-blocked-{action_name}"


def fluent_atoms(task: PlanningTask) -> frozenset[Atom]:
    """The fluent atoms reachable from the initial state (delete-relaxed, as Fast Downward's
    translator grounds them): atoms of the predicates some action changes."""
    from fast_downward.translate import instantiate, normalize

    fd_task = copy.deepcopy(task._fd_task)  # normalised in place below
    with contextlib.redirect_stdout(io.StringIO()):  # its timers print
        normalize.normalize(fd_task)  # the exploration needs it (an (or ...) goal, say)
        _, facts, *_ = instantiate.explore(fd_task)
    declared = {name.lower() for name in task.predicates}  # not the translator's axioms
    return frozenset(Atom(f.predicate.lower(), tuple(a.lower() for a in f.args))
                     for f in facts if isinstance(f.predicate, str)
                     and f.predicate.lower() in declared and not f.predicate.startswith("tampbt-"))


def _described(state: State, fluents: frozenset[Atom]) -> tuple[list[Atom], list[Atom]]:
    """The fluent atoms true in ``state`` and those false in it, sorted (so that the same
    forbids give the same planner input)."""
    true = {Atom(a.predicate.lower(), tuple(x.lower() for x in a.args)) for a in state}
    return sorted(fluents & true), sorted(fluents - true)


def state_literals(state: State, fluents: frozenset[Atom]) -> list[str]:
    """``state`` described by the fluent atoms: the true ones, then the false ones negated."""
    true, false = _described(state, fluents)
    return [str(a) for a in true] + [f"(not {a})" for a in false]


def state_description(state: State, fluents: frozenset[Atom]) -> list[SExpr]:
    """:func:`state_literals` as s-expressions."""
    true, false = _described(state, fluents)
    return [*map(atom_expression, true),
            *(SList([_symbol("not"), atom_expression(a)]) for a in false)]


def forbid_in_states(task: PlanningTask, static: Sequence[GroundAction],
                     in_states: Sequence[StateForbid],
                     fluents: frozenset[Atom] | None = None) -> PlanningTask:
    """``task`` with ``static`` forbidden everywhere and each of ``in_states`` forbidden in
    its state (see the module docstring). The returned task's own model has the static
    forbids only (the plan validator reads it); the planners get the state guards too
    (``planner_domain_text``): :func:`violated` checks a plan against them."""
    base = forbid_actions(task, static) if static else task
    if not in_states:
        return base
    fluents = fluent_atoms(task) if fluents is None else fluents
    by_schema: dict[str, list[tuple[int, StateForbid]]] = defaultdict(list)
    for index, forbid in enumerate(in_states, start=1):
        by_schema[forbid.action.name].append((index, forbid))
    domain, problem = base.planner_expressions()
    # The state descriptions name objects, which Fast Downward reads in the domain only as
    # :constants: the problem's objects move there (same order, so the same grounding).
    # Ground descriptions keep the translator's exploration linear in their size; with the
    # objects as variables bound by the forbid's fact, each state atom's join was tried on
    # every reachable atom of its predicate: forbids x atoms x reachable atoms (31x the
    # unforbidden time on bartender with 40 drinks and 20 forbids, bench/forbid.py).
    _objects_to_constants(domain, problem)
    facts, derived = _state_guards(task, by_schema, fluents)
    _init_section(problem).items[1:1] = facts
    for item in domain.items:
        if isinstance(item, SList):
            _guard_section(task, item, by_schema)
    # the derived predicates go after the predicates' declaration: first action's place
    at = next((i for i, item in enumerate(domain.items) if isinstance(item, SList)
               and item.head() == ":action"), len(domain.items))
    domain.items[at:at] = derived
    return replace(base, planner_domain=to_text(domain) + "\n",
                   planner_problem=to_text(problem) + "\n")


def _objects_to_constants(domain: SList, problem: SList) -> None:
    """The problem's ``:objects`` declared as the domain's ``:constants`` instead (after
    the domain's own, or in a new section before the predicates)."""
    objects = [item for item in problem.items if isinstance(item, SList)
               and item.head() == ":objects"]
    problem.items = [item for item in problem.items if all(item is not o for o in objects)]
    moved = [x for section in objects for x in section.items[1:]]
    constants = [item for item in domain.items if isinstance(item, SList)
                 and item.head() == ":constants"]
    if constants:
        constants[0].items.extend(moved)
    elif moved:
        at = next((i for i, item in enumerate(domain.items) if isinstance(item, SList)
                   and item.head() in (":predicates", ":functions", ":action", ":derived")),
                  len(domain.items))
        domain.items.insert(at, SList([_symbol(":constants"), *moved]))


def _state_guards(task: PlanningTask, by_schema: Mapping[str, list[tuple[int, StateForbid]]],
                  fluents: frozenset[Atom]) -> tuple[list[SExpr], list[SExpr]]:
    """Per forbid ``i`` its static fact ``(tampbt-forbidden-A-in-i args)`` for :init; per
    schema ``A`` the derived ``(tampbt-blocked-A ?params)``: one forbid's fact and its
    state's description."""
    facts: list[SExpr] = []
    derived: list[SExpr] = []
    for name, entries in by_schema.items():
        variables = [_symbol(p) for p, _ in task.action_parameters(name)]
        cases: list[SExpr] = [_symbol("or")]
        for index, forbid in entries:
            fact = f"{forbidden_predicate(name)}-in-{index}"
            facts.append(SList([_symbol(fact), *map(_symbol, forbid.action.args)]))
            cases.append(SList([_symbol("and"), SList([_symbol(fact), *variables]),
                                *state_description(forbid.state, fluents)]))
        derived.append(SList([_symbol(":derived"),
                              SList([_symbol(blocked_predicate(name)), *variables]),
                              SList(cases)]))
    return facts, derived


def _guard_section(task: PlanningTask, item: SList,
                   by_schema: Mapping[str, list[tuple[int, StateForbid]]]) -> None:
    """One domain section edited for the state guards: ``:predicates`` declares the
    blocked and per-forbid predicates, a forbidden schema's ``:action`` gets ``(not
    (tampbt-blocked-A ...))`` in its precondition, ``:requirements`` what they need."""
    if item.head() == ":predicates":
        for name, entries in by_schema.items():
            params = [p for p, _ in task.action_parameters(name)]
            item.items.append(SList([_symbol(blocked_predicate(name)),
                                     *map(_symbol, params)]))
            for index, _ in entries:
                item.items.append(SList([_symbol(f"{forbidden_predicate(name)}-in-{index}"),
                                         *map(_symbol, params)]))
    if item.head() == ":action" and item.items[1].text in by_schema:  # type: ignore[union-attr]
        name = item.items[1].text  # type: ignore[union-attr]
        params = [p for p, _ in task.action_parameters(name)]
        guard = SList([_symbol("not"), SList([_symbol(blocked_predicate(name)),
                                              *map(_symbol, params)])])
        keys = [getattr(x, "text", None) for x in item.items]
        if ":precondition" in keys:
            _conjoin(item, keys.index(":precondition") + 1, guard)
        else:
            item.items[2:2] = [_symbol(":precondition"), guard]
    if item.head() == ":requirements":
        have = {getattr(x, "text", "") for x in item.items}
        for requirement in (":negative-preconditions", ":disjunctive-preconditions",
                            ":derived-predicates"):
            if requirement not in have:
                item.items.append(_symbol(requirement))


def violated(task: PlanningTask, plan: Sequence[GroundAction],
             in_states: Sequence[StateForbid], fluents: frozenset[Atom]) -> str | None:
    """None when no step of ``plan`` (from ``task``'s initial state) applies an action in a
    state where it is forbidden, else that step."""
    keys = {(f.action, frozenset(state_literals(f.state, fluents))) for f in in_states}
    state = task.init
    for index, action in enumerate(plan, start=1):
        if (action, frozenset(state_literals(state, fluents))) in keys:
            return f"step {index} {action}"
        state = task.apply(state, action)
    return None
