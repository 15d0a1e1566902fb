"""Conformance on the original framework's problems: tampbt's plans validate and are no
longer than the FF plans the Kautham TAMP framework recorded (`.ff` files)."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import KAUTHAM
from tampbt.task import PLANNERS, Plan, PlanStatus, load_task, solve, validate_plan

pytestmark = pytest.mark.skipif(not KAUTHAM.exists(), reason="../shared is absent")


def _reference_cases() -> list[tuple[Path, Path, Path]]:
    cases = []
    for plan_file in sorted(KAUTHAM.rglob("ff-domains/*.ff")):
        problem = plan_file.with_suffix("")
        domains = sorted(plan_file.parent.glob("manipulationdomain*.pddl"))
        # DeanPaula problems go with the DeanPaula domain where there is one.
        domain = next((d for d in domains if "DeanPaula" in d.name and "DeanPaula" in
                       problem.name), domains[0])
        cases.append((domain, problem, plan_file))
    return cases


CASES = _reference_cases() if KAUTHAM.exists() else []


def test_all_three_scenarios_are_covered() -> None:
    folders = {case[1].parent.parent.name for case in CASES}
    assert {"Table_Rooms_R2", "Tiago-kitchen", "Tiago_warehouse"} <= folders
    assert len(CASES) >= 6


@pytest.mark.parametrize("planner", list(PLANNERS))
@pytest.mark.parametrize("case", CASES, ids=[c[1].name for c in CASES])
def test_plan_validates_and_is_no_longer_than_reference(case, planner: str) -> None:
    domain, problem, plan_file = case
    task = load_task(domain, problem)
    reference = Plan.parse(plan_file.read_text())
    validate_plan(task, reference)  # the reference itself is valid under our semantics
    result = solve(task, planner=planner, timeout_s=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan is not None
    validate_plan(task, result.plan)
    assert len(result.plan) <= len(reference)


def test_duplicate_object_is_merged_with_a_warning_naming_the_line() -> None:
    problem = next(KAUTHAM.rglob("manipulation_problem_redcan_DeanPaula"))
    domain = problem.parent / "manipulationdomainDeanPaula.pddl"
    task = load_task(domain, problem)
    assert len(task.warnings) == 1
    assert f"{problem}:7: warning: object 'counterA' declared twice (first at line 6)" in (
        task.warnings[0])
    assert task.objects["countera"] == "location"
    assert "countera" in task.problem_text and task.problem_text.count("countera -") <= 1
