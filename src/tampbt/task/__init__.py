"""Task planning: PDDL in, validated FF-style plans out.

Typical use::

    task = load_task("domain.pddl", "problem.pddl")
    result = solve(task, planner="ff", timeout_s=10)   # validated before it is returned
    for step in result.plan: ...

Everything symbolic the later stages need is here too: :class:`State` and its diff,
:meth:`PlanningTask.failed_precondition`, :meth:`PlanningTask.apply`, and
:func:`write_problem` to rewrite the initial state for replanning.
"""

from tampbt.task.model import Atom, GroundAction, Literal, Plan, State, StateDiff, parse_literals
from tampbt.task.planners import (
    DEFAULT_PLANNER,
    PLANNERS,
    PlannerResult,
    PlanStatus,
    run_planner,
)
from tampbt.task.problem import PlanningTask, load_task
from tampbt.task.solve import solve
from tampbt.task.validate import InvalidPlanError, ValidatedPlan, validate_plan
from tampbt.task.writer import problem_text, write_problem

__all__ = [
    "DEFAULT_PLANNER",
    "PLANNERS",
    "Atom",
    "GroundAction",
    "InvalidPlanError",
    "Literal",
    "Plan",
    "PlanStatus",
    "PlannerResult",
    "PlanningTask",
    "State",
    "StateDiff",
    "ValidatedPlan",
    "load_task",
    "parse_literals",
    "problem_text",
    "run_planner",
    "solve",
    "validate_plan",
    "write_problem",
]
