"""Plan monitoring: which step of a plan does the perceived state correspond to?

The paper's Task Level pre-condition is "the perceived state equals the initial state used
for planning". What it means is that the world is still consistent with the plan: the
conditions the remaining plan suffix needs hold. These are the *kernels* of the plan's
triangle table: kernel ``i`` is the regression of the goal through steps ``i..n`` (the
preconditions of step ``i`` plus whatever later steps and the goal need that steps
``i..`` do not produce themselves). If kernel ``i`` holds in a state, executing steps
``i..n`` from that state reaches the goal.

:meth:`PlanMonitor.current_step` returns the highest ``i`` whose kernel holds (1-based;
``n + 1`` means the goal holds). A world that moves as planned advances it one step at a
time; a step done by someone else skips ahead; an undone step goes back; ``None`` means no
suffix of the plan can work from here and the task must be replanned.

For plans whose actions have only conjunctive preconditions and unconditional effects the
kernels are literal sets (fast to check, and they say which literal fails). Otherwise
(ADL: disjunctions, quantifiers, conditional effects) kernel ``i`` is checked exactly by
simulating the suffix from the state.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from tampbt.task.model import Atom, Literal, Plan, State
from tampbt.task.problem import PlanningTask


@dataclass(frozen=True)
class StepCheck:
    """The result of checking a perceived state against the plan."""

    step: int | None  # highest step whose kernel holds, n + 1 = goal reached, None = none
    reason: str = ""  # when step is None: why the first step's kernel fails

    @property
    def replan_needed(self) -> bool:
        return self.step is None


class StepMonitor(Protocol):
    """What the Task Level pre-condition asks of a monitor (:class:`PlanMonitor`,
    :class:`LiteralMonitor`)."""

    def current_step(self, state: State, executing: int | None = None,
                     free_predicates: frozenset[str] = frozenset()) -> StepCheck:
        """The step the perceived state corresponds to, or None (replan the task)."""
        ...

    def goal_reached(self, state: State) -> bool:
        """Whether the goal holds."""
        ...


class PlanMonitor:
    """The kernels of a plan, and the step a perceived state corresponds to."""

    def __init__(self, task: PlanningTask, plan: Plan) -> None:
        self.task = task
        self.plan = plan
        self.kernels: list[frozenset[Literal]] | None = _regress(task, plan)
        self._effects_cache: dict[int, tuple[frozenset[Atom], frozenset[Atom]]] = {}

    def kernel(self, step: int) -> frozenset[Literal] | None:
        """Literals of kernel ``step`` (1-based, up to n + 1), or None for ADL plans."""
        return None if self.kernels is None else self.kernels[step - 1]

    def kernel_failure(self, step: int, state: State, relaxed: bool = False,
                       free_predicates: frozenset[str] = frozenset()) -> str | None:
        """None when kernel ``step`` holds in ``state``, else the first failing literal
        (``relaxed``, ``free_predicates``: see :meth:`current_step`)."""
        if self.kernels is not None:
            changed: frozenset[Atom] = frozenset()
            progressed = False
            if relaxed and step <= len(self.plan):
                adds, deletes = self._effects(step)
                changed = adds | deletes
                progressed = any(atom in state.atoms for atom in adds
                                 if atom.predicate not in free_predicates)
            for literal in sorted(self.kernels[step - 1], key=str):
                if _holds(literal, state):
                    continue
                if literal.atom in changed and (
                        progressed or literal.atom.predicate in free_predicates):
                    continue
                return str(literal)
            return None
        return _simulate_suffix(self.task, self.plan, step, state)

    def _effects(self, step: int) -> tuple[frozenset[Atom], frozenset[Atom]]:
        cached = self._effects_cache.get(step)
        if cached is None:
            action = self.plan.actions[step - 1]
            cached = self._effects_cache[step] = self.task.effects(self.task.init, action)
        return cached

    def current_step(self, state: State, executing: int | None = None,
                     free_predicates: frozenset[str] = frozenset()) -> StepCheck:
        """The highest step whose kernel holds in ``state``, or why none does.

        ``executing``: the step whose action is under way. Its own effects change while
        it runs, so a literal of its kernel over an atom the action adds or deletes may be
        false once the action has visibly progressed (one of its add effects holds: the
        object is held, so it is no longer on the shelf). Literals of
        ``free_predicates`` (where the robot itself is: a base between two regions is at
        neither) are not checked for the executing step at all.
        """
        for step in range(len(self.plan) + 1, 0, -1):
            relaxed = step == executing
            if self.kernel_failure(step, state, relaxed, free_predicates) is None:
                return StepCheck(step)
        at = executing if executing is not None and executing <= len(self.plan) + 1 else 1
        return StepCheck(None, f"no step of the plan can run from here: step {at} needs "
                         f"{self.kernel_failure(at, state, True, free_predicates)}")

    def goal_reached(self, state: State) -> bool:
        return self.task.goal_holds(state)


class LiteralMonitor:
    """The paper's Task Level pre-condition taken literally: the perceived state must
    *equal* the state the plan expects at this point (same interface as
    :class:`PlanMonitor`).

    The plan's states ``s0..sn`` are progressed from the initial state. At step ``i``
    (``executing``; ``None`` = the plan has not started, step 1) the perceived state must
    equal ``s(i-1)`` (step ``i`` not done yet: ``i``) or ``s(i)`` (step ``i`` done:
    ``i + 1``, so a pick is done at the grasp, as its effects hold). Anything else needs
    ReplanTasks: no step done by someone else is skipped, no undone step redone. Only the
    ``compared`` predicates (the perceivable ones) are compared; the others are
    bookkeeping nobody can see. While a step that moves the robot runs (its effects change
    atoms of ``free_predicates``), those atoms are not compared against ``s(i-1)``: a base
    between regions, or passing through another one, is in the middle of its own step.
    """

    def __init__(self, task: PlanningTask, plan: Plan, init: State | None = None,
                 compared: frozenset[str] | None = None) -> None:
        self.task = task
        self.plan = plan
        self.compared = compared
        state = init if init is not None else task.init
        states = [state]
        for action in plan.actions:
            state = task.apply(state, action)
            states.append(state)
        self.states: list[frozenset[Atom]] = [self._seen(s) for s in states]
        self._moved: list[frozenset[str]] = []  # predicates each step changes
        for before, after in zip(self.states, self.states[1:], strict=False):
            self._moved.append(frozenset(a.predicate for a in before ^ after))

    def _seen(self, state: State) -> frozenset[Atom]:
        if self.compared is None:
            return state.atoms
        return frozenset(a for a in state.atoms if a.predicate in self.compared)

    def expected(self, step: int) -> frozenset[Atom]:
        """The compared atoms of ``s(step - 1)``: the state in which step ``step`` starts."""
        return self.states[step - 1]

    def current_step(self, state: State, executing: int | None = None,
                     free_predicates: frozenset[str] = frozenset()) -> StepCheck:
        """``executing`` (the step the plan is at) when the state equals ``s(i-1)``,
        ``executing + 1`` when it equals ``s(i)``, else None with the difference."""
        n = len(self.plan)
        at = min(max(executing or 1, 1), n + 1)
        seen = self._seen(state)
        if at <= n and seen == self.states[at]:
            return StepCheck(at + 1)
        expected = self.states[at - 1]
        if seen == expected:
            return StepCheck(at)
        free = free_predicates & self._moved[at - 1] if at <= n else frozenset()
        if free and _without(seen, free) == _without(expected, free):
            return StepCheck(at)
        extra = sorted(str(a) for a in _without(seen - expected, free))
        missing = sorted(str(a) for a in _without(expected - seen, free))
        parts = ([f"missing {' '.join(missing)}"] if missing else []) + (
            [f"unexpected {' '.join(extra)}"] if extra else [])
        return StepCheck(None, f"the perceived state is not the one the plan expects at step "
                         f"{at}: " + "; ".join(parts))

    def goal_reached(self, state: State) -> bool:
        return self.task.goal_holds(state)


def _without(atoms: frozenset[Atom], predicates: frozenset[str]) -> frozenset[Atom]:
    return frozenset(a for a in atoms if a.predicate not in predicates)


def _holds(literal: Literal, state: State) -> bool:
    if literal.atom.predicate == "=":
        return (literal.atom.args[0] == literal.atom.args[1]) == literal.positive
    return literal.holds_in(state)


def _regress(task: PlanningTask, plan: Plan) -> list[frozenset[Literal]] | None:
    """Kernels 1..n+1 by regression, or None when some step is not conjunctive STRIPS."""
    goal = task.goal_literals()
    if goal is None:
        return None
    kernels = [frozenset(goal)]
    current: set[Literal] = set(goal)
    for action in reversed(plan.actions):
        pre = task.conjunctive_precondition(action)
        effects = task.unconditional_effects(action)
        if pre is None or effects is None:
            return None
        adds = {lit.atom for lit in effects if lit.positive}
        deletes = {lit.atom for lit in effects if not lit.positive}
        kept = set()
        for literal in current:
            atom = literal.atom
            if literal.positive and atom in adds:
                continue  # this step achieves it
            if not literal.positive and atom in deletes and atom not in adds:
                continue  # this step makes it false
            kept.add(literal)
        current = kept | set(pre)
        kernels.append(frozenset(current))
    kernels.reverse()
    return kernels


def _simulate_suffix(task: PlanningTask, plan: Plan, step: int, state: State) -> str | None:
    for action in plan.actions[step - 1:]:
        failed = task.failed_precondition(state, action)
        if failed is not None:
            return f"{failed} (for {action})"
        state = task.apply(state, action)
    return task.goal_failure(state)


def kernels_as_text(monitor: PlanMonitor) -> Sequence[str]:
    """One line per kernel, for reports."""
    if monitor.kernels is None:
        return ["(ADL plan: kernels checked by simulating each suffix)"]
    return [" ".join(sorted(str(lit) for lit in kernel)) for kernel in monitor.kernels]
