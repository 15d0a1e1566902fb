"""State-dependent forbids (tampbt.task.forbid): an action with no feasible motion in one
symbolic state stays allowed in the others, where forbidding it everywhere leaves no plan."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampbt.task import Atom, GroundAction, PlanningTask, PlanStatus, load_task, solve
from tampbt.task.forbid import (
    StateForbid,
    fluent_atoms,
    forbid_actions,
    forbid_in_states,
    violated,
)
from tampbt.task.sexpr import SList, parse, to_nested

# Two boxes in room 2 to be carried to room 1 (Table_Rooms in miniature). The door is
# static; the rest changes.
DOMAIN = """(define (domain boxes)
  (:requirements :strips :typing)
  (:types robot room box)
  (:predicates (at ?r - robot ?x - room) (in ?b - box ?x - room) (holding ?r - robot ?b - box)
               (free ?r - robot) (door ?x - room ?y - room))
  (:action move :parameters (?r - robot ?from - room ?to - room)
    :precondition (and (at ?r ?from) (door ?from ?to))
    :effect (and (at ?r ?to) (not (at ?r ?from))))
  (:action pick :parameters (?r - robot ?b - box ?x - room)
    :precondition (and (at ?r ?x) (in ?b ?x) (free ?r))
    :effect (and (holding ?r ?b) (not (in ?b ?x)) (not (free ?r))))
  (:action place :parameters (?r - robot ?b - box ?x - room)
    :precondition (and (at ?r ?x) (holding ?r ?b))
    :effect (and (in ?b ?x) (free ?r) (not (holding ?r ?b)))))
"""
PROBLEM = """(define (problem two) (:domain boxes)
  (:objects rob - robot room1 room2 - room small big - box)
  (:init (at rob room1) (in small room2) (in big room2) (free rob)
         (door room1 room2) (door room2 room1))
  (:goal (and (in small room1) (in big room1))))
"""
BACK = GroundAction("move", ("rob", "room2", "room1"))


@pytest.fixture()
def task(tmp_path: Path) -> PlanningTask:
    (tmp_path / "domain.pddl").write_text(DOMAIN)
    (tmp_path / "problem.pddl").write_text(PROBLEM)
    return load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")


def carrying(task: PlanningTask, box: str) -> StateForbid:
    """``BACK`` forbidden while ``box`` is carried and the other box is still in room 2
    (the big box blocks the way back, say)."""
    state = task.init
    for text in ("(move rob room1 room2)", f"(pick rob {box} room2)"):
        state = task.apply(state, GroundAction.parse(text))
    return StateForbid(BACK, state)


def test_fluent_atoms_leave_the_static_ones_out(task: PlanningTask) -> None:
    fluents = fluent_atoms(task)
    assert Atom("at", ("rob", "room2")) in fluents
    assert Atom("holding", ("rob", "big")) in fluents
    assert not any(atom.predicate == "door" for atom in fluents)


@pytest.mark.parametrize("planner", ["ff", "lama-first"])
def test_static_forbid_unsolvable_state_forbid_solves(task: PlanningTask, planner: str
                                                      ) -> None:
    assert solve(forbid_actions(task, [BACK]), planner=planner).status is \
        PlanStatus.UNSOLVABLE
    unforbidden = solve(task, planner=planner).plan
    assert unforbidden is not None and unforbidden.lines()[1] == "(pick rob big room2)"
    forbid = carrying(task, "big")
    fluents = fluent_atoms(task)
    result = solve(forbid_in_states(task, [], [forbid], fluents), planner=planner)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    plan = result.plan.lines()
    # small first: the way back is used twice, never while big is carried with small in
    # room 2
    assert plan[:2] == ["(move rob room1 room2)", "(pick rob small room2)"]
    assert plan.count(str(BACK)) == 2 and len(plan) == 8
    assert violated(task, result.plan.actions, [forbid], fluents) is None
    # the plan found without the forbid breaks it, and the check says where
    assert violated(task, unforbidden.actions, [forbid], fluents) == f"step 3 {BACK}"


def test_forbidden_in_both_states_leaves_no_plan(task: PlanningTask) -> None:
    # exact states: forbidding the way back in both first-carry states is what blocks it
    both = [carrying(task, "small"), carrying(task, "big")]
    assert solve(forbid_in_states(task, [], both)).status is PlanStatus.UNSOLVABLE
    assert solve(forbid_in_states(task, [], both[:1])).status is PlanStatus.SOLVED


def test_same_forbids_same_files(task: PlanningTask) -> None:
    forbids = [carrying(task, "small"), carrying(task, "big")]
    first = forbid_in_states(task, [], forbids)
    again = forbid_in_states(task, [], forbids)
    assert first.planner_domain_text == again.planner_domain_text
    assert first.planner_problem_text == again.planner_problem_text
    derived = [item for item in parse(first.planner_domain_text, "domain").items
               if isinstance(item, SList) and item.head() == ":derived"]
    assert [to_nested(d)[1][0] for d in derived] == ["tampbt-blocked-move"]


def test_strips_backends_get_the_positive_static_form(task: PlanningTask) -> None:
    # pyperplan reads STRIPS only: the static forbid as "allowed" facts, the same verdicts
    positive = forbid_actions(task, [BACK], positive=True)
    assert ":negative-preconditions" not in positive.domain_text
    assert "(tampbt-allowed-move rob room1 room2)" in positive.problem_text
    assert "(tampbt-allowed-move rob room2 room1)" not in positive.problem_text
    for planner in ("pyperplan", "ff"):
        assert solve(positive, planner=planner).status is PlanStatus.UNSOLVABLE
    pick_small = forbid_actions(task, [GroundAction("place", ("rob", "small", "room2"))],
                                positive=True)
    result = solve(pick_small, planner="pyperplan")
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert len(result.plan) == 8
    # and the state form is beyond it
    state_form = forbid_in_states(task, [], [carrying(task, "big")])
    assert solve(state_form, planner="pyperplan").status is PlanStatus.ERROR


def test_disjunctive_goal_state_forbid(tmp_path: Path) -> None:
    # an (or ...) goal: the translator compiles it into axioms of its own, which are no
    # atoms of the state (they were once written into the guard)
    (tmp_path / "domain.pddl").write_text(DOMAIN.replace(":typing", ":typing :disjunctive-preconditions"))
    (tmp_path / "problem.pddl").write_text(PROBLEM.replace(
        "(:goal (and (in small room1) (in big room1)))",
        "(:goal (or (in small room1) (in big room1)))"))
    task = load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    fluents = fluent_atoms(task)
    assert {a.predicate for a in fluents} == {"at", "in", "holding", "free"}
    result = solve(forbid_in_states(task, [], [carrying(task, "big")], fluents))
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert result.plan.lines()[1] == "(pick rob small room2)" and len(result.plan) == 4


def test_state_descriptions_are_ground(task: PlanningTask) -> None:
    # the objects move to the domain's :constants, so each forbid's fact lists the action's
    # arguments only and its state is ground atoms (with the objects as variables bound by
    # the fact the translator's exploration grew as forbids x atoms x reachable atoms)
    forbidden = forbid_in_states(task, [], [carrying(task, "small"), carrying(task, "big")])
    # the planners' text, laid out by to_text: compared with its whitespace collapsed
    domain = " ".join(forbidden.planner_domain_text.split())
    problem = " ".join(forbidden.planner_problem_text.split())
    assert "(:constants rob - robot room1 - room room2 - room small - box big - box)" in domain
    assert "(:objects" not in problem
    assert "(tampbt-forbidden-move-in-1 rob room2 room1)" in problem
    assert "exists" not in domain and "?tampbt" not in domain
    assert "(and (tampbt-forbidden-move-in-2 ?r ?from ?to) (at rob room2) (holding rob big)" \
        in domain


def test_domain_constants_kept_with_the_moved_objects(tmp_path: Path) -> None:
    # a domain that names its robot as a constant: the problem's objects join it there
    (tmp_path / "domain.pddl").write_text(DOMAIN.replace(
        "(:types robot room box)", "(:types robot room box)\n  (:constants rob - robot)"))
    (tmp_path / "problem.pddl").write_text(PROBLEM.replace("rob - robot ", ""))
    task = load_task(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    forbidden = forbid_in_states(task, [], [carrying(task, "big")])
    assert "(:constants rob - robot room1 - room room2 - room small - box big - box)" in \
        forbidden.planner_domain_text
    result = solve(forbidden)
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert result.plan.lines()[:2] == ["(move rob room1 room2)", "(pick rob small room2)"]
