"""Rewritten tasks in memory (issue 19, item 2): ``with_init`` and ``with_forbidden`` build
new typed tasks without files, equal to what reading back the written files gives; the goal
is a typed condition."""

from __future__ import annotations

import builtins
import io
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.task import Atom, GroundAction, PlanStatus, State, load_task, solve, write_problem
from tampbt.task.forbid import StateForbid, fluent_atoms
from tampbt.task.model import Condition, Literal

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
PAIRS = [("bartender_domain.pddl", "bartender_problem.pddl"),
         ("tower_domain.pddl", "tower_problem.pddl"),
         ("rooms_domain.pddl", "rooms_problem.pddl"),
         ("rearrange_domain.pddl", "rearrange_problem.pddl"),
         ("bar_domain.pddl", "bar_problem.pddl")]

# (either ...) types, a goal with a negation and a quantifier, a constant
EITHER_DOMAIN = """(define (domain either)
  (:requirements :strips :typing :negative-preconditions :universal-preconditions)
  (:types can bottle - thing place)
  (:constants home - place)
  (:predicates (on ?t - thing ?p - place) (dirty ?t - (either can bottle)) (clean ?p - place))
  (:action move :parameters (?t - (either can bottle) ?from ?to - place)
    :precondition (and (on ?t ?from) (not (dirty ?t)))
    :effect (and (on ?t ?to) (not (on ?t ?from))))
  (:action wash :parameters (?t - thing ?p - place)
    :precondition (on ?t ?p)
    :effect (and (not (dirty ?t)) (clean ?p))))
"""
EITHER_PROBLEM = """(define (problem mixed) (:domain either)
  (:objects cola - can gin - bottle shelf counter - place)
  (:init (on cola shelf) (on gin shelf) (dirty gin))
  (:goal (and (on cola counter) (not (on gin shelf)) (forall (?t - thing) (not (dirty ?t)))
              (or (clean shelf) (clean counter)))))
"""


@pytest.fixture()
def either(tmp_path: Path):
    (tmp_path / "domain.pddl").write_text(EITHER_DOMAIN)
    (tmp_path / "problem.pddl").write_text(EITHER_PROBLEM)
    return load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")


def _tasks(tmp_path: Path):
    yield load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    for domain, problem in PAIRS:
        yield load_task(TASKS / domain, TASKS / problem)


def _planner_inputs(task) -> tuple[str, str, str, str]:
    return (task.planner_domain_text, task.planner_problem_text, task.domain_text,
            task.problem_text)


def _reachable(task, steps: int) -> State:
    """The state after the first ``steps`` actions of a plan."""
    result = solve(task, planner="ff")
    assert result.plan is not None
    state = task.init
    for action in result.plan.actions[:steps]:
        state = task.apply(state, action)
    return state


def test_with_init_equals_the_written_problem_read_back(either, tmp_path: Path) -> None:
    (tmp_path / "domain.pddl").write_text(EITHER_DOMAIN)
    (tmp_path / "problem.pddl").write_text(EITHER_PROBLEM)
    for task in _tasks(tmp_path):
        state = _reachable(task, 2)
        in_memory = task.with_init(state)
        from_file = load_task(task.domain_file,
                              write_problem(task, state, tmp_path / "written.pddl"))
        assert _planner_inputs(in_memory) == _planner_inputs(from_file)
        assert in_memory.init == state == from_file.init
        assert in_memory.objects == task.objects and in_memory.goal == task.goal
        assert solve(in_memory).plan == solve(from_file).plan


def test_with_init_reads_and_writes_no_file(either, monkeypatch: pytest.MonkeyPatch) -> None:
    state = either.apply(either.init, GroundAction("wash", ("gin", "shelf")))

    def refuse(*args, **kwargs):
        raise AssertionError(f"a file was opened: {args[:1]}")

    monkeypatch.setattr(builtins, "open", refuse)
    monkeypatch.setattr(io, "open", refuse)
    monkeypatch.setattr(Path, "read_text", refuse)
    monkeypatch.setattr(Path, "write_text", refuse)
    rewritten = either.with_init(state, problem_file=Path("/nowhere/replan-1/problem.pddl"))
    forbidden = rewritten.with_forbidden([GroundAction("wash", ("cola", "shelf"))],
                                         [StateForbid(GroundAction("move", ("gin", "shelf",
                                                                            "counter")), state)])
    monkeypatch.undo()
    assert rewritten.init == state and rewritten.problem_file.name == "problem.pddl"
    assert "tampbt-blocked-move" in forbidden.planner_domain_text


def test_with_init_checks_the_state(either) -> None:
    with pytest.raises(Exception, match="unknown object 'vodka'"):
        either.with_init(State.of(["(on vodka shelf)"]))


def test_the_original_task_is_not_changed_by_rewriting(either) -> None:
    before = _planner_inputs(either)
    either.with_forbidden([GroundAction("wash", ("cola", "shelf"))])
    either.with_forbidden([], [StateForbid(GroundAction("wash", ("gin", "shelf")), either.init)])
    either.with_init(State.of(["(on cola counter)"]))
    assert _planner_inputs(either) == before


def _forbid_case(tmp_path: Path, goal_or: bool):
    problem = EITHER_PROBLEM if goal_or else EITHER_PROBLEM.replace(
        "(or (clean shelf) (clean counter))", "")
    (tmp_path / "domain.pddl").write_text(EITHER_DOMAIN)
    (tmp_path / "problem.pddl").write_text(problem)
    task = load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    wash = GroundAction("wash", ("gin", "shelf"))
    once = task.with_forbidden([], [StateForbid(wash, task.init)], fluents=fluent_atoms(task))
    result = solve(once, shorten=False)  # shortening reads the static forbids only
    return task, wash, result


def test_forbid_everywhere_and_in_a_state(tmp_path: Path) -> None:
    # gin is dirty and can be washed only where it stands: forbidding that everywhere
    # leaves no plan; forbidding it in the initial state only, the plan changes the state
    # first (moving cola) and washes gin then
    task, wash, result = _forbid_case(tmp_path, goal_or=False)
    assert solve(task.with_forbidden([wash])).status is PlanStatus.UNSOLVABLE
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert result.plan.actions[0] != wash and wash in result.plan.actions
    assert solve(task.with_forbidden([GroundAction("wash", ("cola", "shelf"))])).plan


@pytest.mark.xfail(strict=True, reason="known defect, as before the in-memory rewrite: with "
                   "an (or ...) in the goal Fast Downward applies the action in the state "
                   "it is forbidden in (the manager's violated() check then reports it)")
def test_forbid_in_a_state_with_a_disjunctive_goal(tmp_path: Path) -> None:
    _, wash, result = _forbid_case(tmp_path, goal_or=True)
    assert result.plan is not None and result.plan.actions[0] != wash


# ---------------------------------------------------------------------- the typed goal
def test_the_goal_is_a_typed_condition(either) -> None:
    goal = either.goal
    assert isinstance(goal, Condition) and goal.kind == "and"
    assert [part.kind for part in goal.parts] == ["literal", "literal", "forall", "or"]
    # the atoms that must be true: not the one under (not ...), nor under forall / or
    assert goal.required_atoms() == {Atom("on", ("cola", "counter"))}
    assert Literal(Atom("on", ("gin", "shelf")), False) in goal.literals()
    assert either.goal_objects == {"cola", "gin", "shelf", "counter"}
    assert str(goal).startswith("(and (on cola counter) (not (on gin shelf)) (forall")


def test_a_negated_goal_atom_is_not_required(tmp_path: Path) -> None:
    # a substring test of the goal's text took (on gin shelf) for a goal atom
    (tmp_path / "domain.pddl").write_text(EITHER_DOMAIN)
    (tmp_path / "problem.pddl").write_text(EITHER_PROBLEM.replace(
        "(:goal (and (on cola counter) (not (on gin shelf))", "(:goal (and (not (on gin shelf))"))
    task = load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    assert Atom("on", ("gin", "shelf")) not in task.goal.required_atoms()
    assert "(on gin shelf)" in task.goal_text  # what the old test matched


@given(st.lists(st.sampled_from(["(on cola shelf)", "(on cola counter)", "(on gin shelf)",
                                 "(on gin counter)", "(dirty gin)", "(dirty cola)",
                                 "(clean shelf)", "(clean counter)"]), unique=True))
@settings(max_examples=40, deadline=None)
def test_any_state_rewrites_to_the_same_task_as_its_file(tmp_path_factory, atoms) -> None:
    folder = tmp_path_factory.mktemp("either")
    (folder / "domain.pddl").write_text(EITHER_DOMAIN)
    (folder / "problem.pddl").write_text(EITHER_PROBLEM)
    task = load_task(folder / "domain.pddl", folder / "problem.pddl")
    state = State.of(atoms)
    from_file = load_task(folder / "domain.pddl", write_problem(task, state, folder / "w.pddl"))
    assert _planner_inputs(task.with_init(state)) == _planner_inputs(from_file)
    assert task.with_init(state).goal_holds(state) is task.goal_holds(state)
