"""A Markdown report of a TAMP solution, for people."""

from __future__ import annotations

from tampbt.tamp.problem import TampProblem
from tampbt.tamp.solution import TampSolution
from tampbt.task.monitor import PlanMonitor, kernels_as_text


def plan_report(problem: TampProblem, solution: TampSolution) -> str:
    """Plan, per-action motions, timings and tries (grasps or placement spots tried until
    one worked), backtracking, and the monitoring kernels."""
    lines = [f"# TAMP plan: {problem.config.path}", "",
             f"Planner `{solution.planner}`; task planning {solution.timings['task_s']:.3f} s, "
             f"motion planning {solution.timings['motion_s']:.3f} s.", ""]
    if solution.backtracking:
        lines += ["## Fed back to task planning", ""]
        lines += [f"- {reason}" for reason in solution.backtracking] + [""]
    lines += ["## Actions", "",
              "| # | node | action | motions | duration (s) | plan time (ms) | tries |",
              "|---|---|---|---|---|---|---|"]
    for step in solution.steps:
        motions = ", ".join(m.name for m in step.motions) or "-"
        duration = sum(t.duration for t in step.trajectories())
        lines.append(f"| {step.index} | {step.node_name} | `{step.action}` | {motions} | "
                     f"{duration:.2f} | {step.plan_time_s * 1000:.0f} | {step.tries} |")
    monitor = PlanMonitor(problem.task, solution.plan)
    lines += ["", "## Plan monitoring kernels", "",
              "Step *i* may run when kernel *i* holds in the perceived state "
              f"(kernel {len(solution.plan) + 1} is the goal).", ""]
    lines += [f"{i}. {text}" for i, text in enumerate(kernels_as_text(monitor), start=1)]
    return "\n".join(lines) + "\n"
