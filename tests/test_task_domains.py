"""Planning on the project's own domains: blocksworld, typed pick-and-place, ADL."""

from __future__ import annotations

import pytest

from tampbt.task import (
    PLANNERS,
    Atom,
    GroundAction,
    PlanStatus,
    State,
    load_task,
    solve,
    validate_plan,
)
from tampbt.task.examples import blocksworld, pick_and_place, tray_delivery, write_example

STRIPS_PLANNERS = list(PLANNERS)
FD_PLANNERS = ["ff", "lama-first"]


@pytest.fixture
def write(tmp_path):
    def _write(texts, stem="t"):
        return load_task(*write_example(texts, tmp_path, stem))
    return _write


@pytest.mark.parametrize("planner", STRIPS_PLANNERS)
@pytest.mark.parametrize("n", [3, 6])
def test_blocksworld_reversal(write, planner: str, n: int) -> None:
    task = write(blocksworld(n))
    result = solve(task, planner=planner, timeout_s=60)
    assert result.status is PlanStatus.SOLVED
    states = validate_plan(task, result.plan).states
    assert Atom("on", ("b2", "b1")) in states[-1]
    assert len(result.plan) >= 2 * (n - 1)


@pytest.mark.parametrize("planner", STRIPS_PLANNERS)
def test_typed_pick_and_place(write, planner: str) -> None:
    task = write(pick_and_place(4))
    assert task.is_of_type("rob", "robot") and not task.is_of_type("o1", "region")
    result = solve(task, planner=planner, timeout_s=60)
    assert result.status is PlanStatus.SOLVED
    final = validate_plan(task, result.plan).states[-1]
    assert all(Atom("in", (f"o{i}", "r3")) in final for i in range(1, 5))
    # every object is picked and placed once: 4 picks + 4 places + the moves
    names = [a.name for a in result.plan]
    assert names.count("pick") == 4 and names.count("place") == 4


@pytest.mark.parametrize("planner", FD_PLANNERS)
def test_adl_conditional_effects_and_forall(write, planner: str) -> None:
    task = write(tray_delivery())
    result = solve(task, planner=planner, timeout_s=60)
    assert result.status is PlanStatus.SOLVED
    assert "rush" not in [a.name for a in result.plan]  # rushing would crack the vase
    final = validate_plan(task, result.plan).states[-1]
    assert Atom("cracked", ("vase",)) not in final


def test_pyperplan_refuses_adl_with_a_clear_message(write) -> None:
    result = solve(write(tray_delivery()), planner="pyperplan")
    assert result.status is PlanStatus.ERROR
    assert "STRIPS" in result.message and ":conditional-effects" in result.message


def test_conditional_effect_semantics(write) -> None:
    task = write(tray_delivery())
    state = task.init
    for step in ["(load vase kitchen)", "(load cup kitchen)"]:
        state = task.apply(state, GroundAction.parse(step))
    rushed = task.apply(state, GroundAction.parse("(rush kitchen table)"))
    assert Atom("cracked", ("vase",)) in rushed and Atom("cracked", ("cup",)) not in rushed
    carried = task.apply(state, GroundAction.parse("(carry kitchen table)"))
    unloaded = task.apply(carried, GroundAction.parse("(unload-all table)"))
    diff = carried.diff(unloaded)
    assert diff.added == {Atom("at-item", ("vase", "table")), Atom("at-item", ("cup", "table"))}
    assert diff.removed == {Atom("on-tray", ("vase",)), Atom("on-tray", ("cup",))}


def test_failed_precondition_names_the_literal(write) -> None:
    task = write(pick_and_place(2))
    assert task.failed_precondition(task.init, GroundAction.parse("(pick rob o1 r1)")) is None
    assert task.failed_precondition(task.init, GroundAction.parse("(pick rob o2 r1)")) == (
        "(in o2 r1)")
    assert task.failed_precondition(task.init, GroundAction.parse("(place rob o1 r1)")) == (
        "(holding rob o1)")
    adl = write(tray_delivery(), "adl")
    assert adl.failed_precondition(adl.init, GroundAction.parse("(carry kitchen kitchen)")) == (
        "(not (= kitchen kitchen))")
    assert "exists" in adl.failed_precondition(adl.init,
                                               GroundAction.parse("(unload-all kitchen)"))


def test_invalid_plan_names_first_inapplicable_step(write) -> None:
    from tampbt.task import InvalidPlanError, Plan

    task = write(pick_and_place(2))
    plan = Plan.parse("(pick rob o1 r1)\n(pick rob o2 r2)\n")
    with pytest.raises(InvalidPlanError, match=r"step 2 \(pick rob o2 r2\).*\(robot-at rob r2\) is false"):
        validate_plan(task, plan)
    with pytest.raises(InvalidPlanError, match="goal does not hold"):
        validate_plan(task, Plan.parse("(pick rob o1 r1)"))


def test_state_diff_and_changes() -> None:
    a = State.of(["(in o1 r1)", "(hand-empty rob)"])
    b = a.with_changes(add=[Atom("holding", ("rob", "o1"))],
                       delete=[Atom("in", ("o1", "r1")), Atom("hand-empty", ("rob",))])
    diff = a.diff(b)
    assert diff.added == {Atom("holding", ("rob", "o1"))}
    assert diff.removed == {Atom("in", ("o1", "r1")), Atom("hand-empty", ("rob",))}
    assert "+ (holding rob o1)" in str(diff)
    assert not a.diff(a)


def test_plans_are_deterministic(write) -> None:
    task = write(pick_and_place(6))
    first = solve(task, "ff").plan
    assert all(solve(task, "ff").plan == first for _ in range(2))
