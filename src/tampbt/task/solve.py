"""The front door of task planning: run a backend, validate what it returns."""

from __future__ import annotations

from dataclasses import replace

from tampbt.task.planners import DEFAULT_PLANNER, DEFAULT_TIMEOUT_S, PlannerResult, run_planner
from tampbt.task.problem import PlanningTask
from tampbt.task.shorten import shorten_plan
from tampbt.task.validate import validate_plan


def solve(task: PlanningTask, planner: str = DEFAULT_PLANNER,
          timeout_s: float = DEFAULT_TIMEOUT_S, shorten: bool = True) -> PlannerResult:
    """Plan with ``planner`` within ``timeout_s`` seconds of wall clock.

    A SOLVED result's plan has been simulated from the initial state and reaches the goal;
    a plan that does not raises :class:`tampbt.task.InvalidPlanError` (a planner bug, never
    silently used). With ``shorten`` (default) detours and loops are then removed
    (:mod:`tampbt.task.shorten`), and the shorter plan is validated again.
    """
    result = run_planner(task, planner, timeout_s)
    if result.plan is None:
        return result
    validate_plan(task, result.plan)
    if not shorten:
        return result
    shorter = shorten_plan(task, result.plan)
    validate_plan(task, shorter)
    if len(shorter) == len(result.plan):
        return result
    note = f"post-processing removed {len(result.plan) - len(shorter)} detour step(s)"
    return replace(result, plan=shorter, message=(result.message + "; " + note).strip("; "))
