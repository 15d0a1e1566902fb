"""Our plan validator agrees with unified-planning's SequentialPlanValidator."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from tampbt.task import GroundAction, InvalidPlanError, Plan, load_task, solve, validate_plan
from tampbt.task.examples import blocksworld, pick_and_place, tray_delivery, write_example

up = pytest.importorskip("unified_planning")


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


def _ours(task, plan: Plan) -> bool:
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


@pytest.mark.parametrize("example", ["blocksworld", "pick_and_place", "tray_delivery"])
def test_validator_agrees_with_unified_planning(tmp_path: Path, example: str) -> None:
    texts = {"blocksworld": blocksworld(4), "pick_and_place": pick_and_place(3),
             "tray_delivery": tray_delivery()}[example]
    domain, problem = write_example(texts, tmp_path, example)
    task = load_task(domain, problem)
    # UP reads the normalised files (requirements completed), as the planners do.
    norm_domain, norm_problem = tmp_path / "nd.pddl", tmp_path / "np.pddl"
    norm_domain.write_text(task.domain_text)
    norm_problem.write_text(task.problem_text)
    plan = solve(task, "ff").plan
    rng = random.Random(7)
    verdicts = []
    for candidate in _mutations(plan, rng, sorted(task.objects)):
        try:
            for step in candidate:
                task.check_ground_action(step)
        except Exception:
            continue  # ill-typed steps: UP refuses to even build them
        ours = _ours(task, candidate)
        theirs = _up_verdict(norm_domain, norm_problem, candidate)
        assert ours == theirs, f"disagree on {candidate.lines()}: ours={ours} up={theirs}"
        verdicts.append(ours)
    assert True in verdicts and False in verdicts  # both kinds were exercised
