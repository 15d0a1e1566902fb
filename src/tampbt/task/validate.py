"""Plan validation: every plan is simulated from the initial state before it is used."""

from __future__ import annotations

from dataclasses import dataclass

from tampbt.errors import PlanningError
from tampbt.task.model import Plan, State
from tampbt.task.problem import PlanningTask


class InvalidPlanError(PlanningError):
    """A plan that does not execute or does not reach the goal."""


@dataclass(frozen=True)
class ValidatedPlan:
    """A plan with the state before each step and after the last (``len(plan) + 1`` states)."""

    plan: Plan
    states: tuple[State, ...]


def validate_plan(task: PlanningTask, plan: Plan, init: State | None = None) -> ValidatedPlan:
    """Simulate ``plan`` from ``init`` (default: the task's initial state).

    Raises :class:`InvalidPlanError` naming the first inapplicable step and its failed
    literal, or the goal literal that is false at the end.
    """
    state = task.init if init is None else init
    states = [state]
    for index, action in enumerate(plan, start=1):
        failed = task.failed_precondition(state, action)
        if failed is not None:
            raise InvalidPlanError(
                f"invalid plan: step {index} {action} is not applicable: {failed} is false",
                file=task.problem_file,
            )
        state = task.apply(state, action)
        states.append(state)
    failed_goal = task.goal_failure(state)
    if failed_goal is not None:
        raise InvalidPlanError(
            f"invalid plan: after {len(plan)} step(s) the goal does not hold: "
            f"{failed_goal} is false",
            file=task.problem_file,
        )
    return ValidatedPlan(plan, tuple(states))
