"""Our plan validator agrees with unified-planning's SequentialPlanValidator.

unified-planning reads the ORIGINAL files from disk, never the text tampbt's reader
normalised: a reader bug (say, dropping negative preconditions) then reaches only our
side, and the two verdicts differ.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from conftest import KAUTHAM
from tampbt.task import (
    GroundAction,
    InvalidPlanError,
    Plan,
    PlanningTask,
    load_task,
    solve,
    validate_plan,
)
from tampbt.task.examples import blocksworld, pick_and_place, tray_delivery, write_example

up = pytest.importorskip("unified_planning")

# Negative preconditions on a predicate and on equality, both of which a wrong plan breaks.
GUARDED_DOMAIN = """\
(define (domain guarded)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room)
  (:predicates (at ?r - room) (locked ?r - room) (visited ?r - room))
  (:action go
    :parameters (?from - room ?to - room)
    :precondition (and (at ?from) (not (locked ?to)) (not (= ?from ?to)))
    :effect (and (at ?to) (not (at ?from)) (visited ?to)))
  (:action unlock
    :parameters (?r - room)
    :precondition (and (locked ?r) (not (at ?r)))
    :effect (not (locked ?r))))
"""
GUARDED_PROBLEM = """\
(define (problem visit)
  (:domain guarded)
  (:objects a b c - room)
  (:init (at a) (locked c))
  (:goal (and (visited b) (visited c))))
"""

EXAMPLES = {
    "blocksworld": lambda: blocksworld(4),
    "pick_and_place": lambda: pick_and_place(3),
    "tray_delivery": tray_delivery,
    "guarded": lambda: (GUARDED_DOMAIN, GUARDED_PROBLEM),
}
# Plans that reach the goal only if a negative precondition is ignored.
BREAKS_A_NEGATIVE_PRECONDITION = {
    "tray_delivery": ["(load cup kitchen)", "(load plate kitchen)", "(load vase kitchen)",
                      "(carry kitchen kitchen)", "(carry kitchen table)",
                      "(unload-all table)"],
    "guarded": ["(go a c)", "(go c b)"],
}


def _up_verdict(domain: Path, problem: Path, plan: Plan) -> bool:
    from unified_planning.engines import SequentialPlanValidator
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.shortcuts import get_environment

    get_environment().credits_stream = None
    problem_up = PDDLReader().parse_problem(str(domain), str(problem))
    actions = []
    for step in plan:
        action = problem_up.action(step.name)
        actions.append(ActionInstance(action, [problem_up.object(a) for a in step.args]))
    with SequentialPlanValidator(problem_kind=problem_up.kind) as validator:
        return bool(validator.validate(problem_up, SequentialPlan(actions)).status.name == "VALID")


def _ours(task: PlanningTask, plan: Plan) -> bool:
    try:
        validate_plan(task, plan)
    except InvalidPlanError:
        return False
    return True


def _mutations(plan: Plan, rng: random.Random, objects: list[str]) -> list[Plan]:
    steps = list(plan.actions)
    out = [plan, Plan(tuple(steps[:-1]))]
    for _ in range(6):
        mutated = list(steps)
        i = rng.randrange(len(mutated))
        kind = rng.choice(["swap", "drop", "arg"])
        if kind == "swap" and len(mutated) > 1:
            j = rng.randrange(len(mutated))
            mutated[i], mutated[j] = mutated[j], mutated[i]
        elif kind == "drop":
            del mutated[i]
        else:
            args = list(mutated[i].args)
            if args:
                args[rng.randrange(len(args))] = rng.choice(objects)
            mutated[i] = GroundAction(mutated[i].name, tuple(args))
        out.append(Plan(tuple(mutated)))
    return out


def _well_typed(task: PlanningTask, plan: Plan) -> bool:
    try:
        for step in plan:
            task.check_ground_action(step)
    except Exception:
        return False  # ill-typed steps: UP refuses to even build them
    return True


def _compare(domain: Path, problem: Path, candidates: list[Plan]) -> list[bool]:
    """Both verdicts on every well-typed candidate; UP reads ``domain`` and ``problem``."""
    task = load_task(domain, problem)
    verdicts = []
    for candidate in candidates:
        if not _well_typed(task, candidate):
            continue
        ours = _ours(task, candidate)
        theirs = _up_verdict(domain, problem, candidate)
        assert ours == theirs, f"disagree on {candidate.lines()}: ours={ours} up={theirs}"
        verdicts.append(ours)
    return verdicts


@pytest.mark.parametrize("example", list(EXAMPLES))
def test_validator_agrees_with_unified_planning(tmp_path: Path, example: str) -> None:
    domain, problem = write_example(EXAMPLES[example](), tmp_path, example)
    task = load_task(domain, problem)
    plan = solve(task, "ff").plan
    assert plan is not None
    candidates = _mutations(plan, random.Random(7), sorted(task.objects))
    if example in BREAKS_A_NEGATIVE_PRECONDITION:
        candidates.append(Plan.parse("\n".join(BREAKS_A_NEGATIVE_PRECONDITION[example])))
    verdicts = _compare(domain, problem, candidates)
    assert True in verdicts and False in verdicts  # both kinds were exercised


@pytest.mark.parametrize("example", list(BREAKS_A_NEGATIVE_PRECONDITION))
def test_a_plan_that_ignores_a_negative_precondition_is_refused_by_both(
        tmp_path: Path, example: str) -> None:
    domain, problem = write_example(EXAMPLES[example](), tmp_path, example)
    wrong = Plan.parse("\n".join(BREAKS_A_NEGATIVE_PRECONDITION[example]))
    assert _compare(domain, problem, [wrong]) == [False]


def _kautham_cases() -> list[tuple[Path, Path, Path]]:
    cases = []
    for plan_file in sorted(KAUTHAM.rglob("ff-domains/*.ff")):
        problem = plan_file.with_suffix("")
        if "DeanPaula" in problem.name:
            continue  # declares an object twice: tampbt merges it, unified-planning refuses
        domain = sorted(plan_file.parent.glob("manipulationdomain*.pddl"))[0]
        cases.append((domain, problem, plan_file))
    return cases


KAUTHAM_CASES = _kautham_cases() if KAUTHAM.exists() else []


@pytest.mark.skipif(not KAUTHAM.exists(), reason="../shared is absent")
@pytest.mark.parametrize("case", KAUTHAM_CASES, ids=[c[1].name for c in KAUTHAM_CASES])
def test_validator_agrees_on_the_original_frameworks_files(case: tuple[Path, Path, Path]
                                                          ) -> None:
    domain, problem, plan_file = case
    reference = Plan.parse(plan_file.read_text())
    task = load_task(domain, problem)
    candidates = _mutations(reference, random.Random(11), sorted(task.objects))
    verdicts = _compare(domain, problem, candidates)
    assert verdicts[0] is True  # the framework's own FF plan
