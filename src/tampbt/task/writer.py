"""Writing problems: the same task with a new initial state (and optionally a new goal).

Replanning rewrites the problem from the perceived state, so the written file must parse
again and stay readable and diffable: objects grouped by type, one init atom per line,
sorted.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from tampbt.atomic import write_text_atomic
from tampbt.task.model import State
from tampbt.task.problem import PlanningTask


def problem_text(task: PlanningTask, init: State, goal: str | None = None,
                 name: str | None = None, comment: str | None = None) -> str:
    """PDDL text of ``task``'s problem with ``init`` as the initial state."""
    task.check_state(init)
    by_type: dict[str, list[str]] = defaultdict(list)
    for obj, type_name in sorted(task.objects.items()):
        if obj not in task.constants:
            by_type[type_name].append(obj)
    lines = []
    if comment:
        lines += [f"; {line}" for line in comment.splitlines()]
    lines.append(f"(define (problem {name or task.problem_name})")
    lines.append(f"  (:domain {task.domain_name})")
    lines.append("  (:objects")
    for type_name in sorted(by_type):
        lines.append(f"    {' '.join(by_type[type_name])} - {type_name}")
    lines.append("  )")
    lines.append("  (:init")
    lines += [f"    {atom}" for atom in sorted(init.atoms)]
    lines.append("  )")
    lines.append(f"  (:goal {goal or task.goal_text})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def write_problem(task: PlanningTask, init: State, path: str | Path, goal: str | None = None,
                  comment: str | None = None) -> Path:
    """Write the problem atomically (temporary file, then rename): never half-written."""
    target = Path(path)
    text = problem_text(task, init, goal=goal, comment=comment)
    target.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(target, text)
