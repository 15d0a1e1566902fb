"""Plan monitoring: kernels (regressed suffix conditions) on hand-checked plans."""

from __future__ import annotations

import pytest

from conftest import KAUTHAM
from tampbt.task import Plan, State, load_task, solve, validate_plan
from tampbt.task.examples import tray_delivery, write_example
from tampbt.task.monitor import PlanMonitor

KITCHEN = KAUTHAM / ("andacas-task_and_motion_planning@b48ebbe1/ktmpb/ktmpb_interfaces/demos/"
                     "OMPL_geo_demos/Tiago-kitchen/ff-domains")
needs_shared = pytest.mark.skipif(not KAUTHAM.exists(), reason="../shared is absent")


def _set(*atoms: str) -> set[str]:
    return set(atoms)


@needs_shared
def test_kernels_of_the_tiago_kitchen_reference_plan() -> None:
    task = load_task(KITCHEN / "manipulationdomain.pddl", KITCHEN / "manipulation_problem_redcan")
    plan = Plan.parse((KITCHEN / "manipulation_problem_redcan.ff").read_text())
    monitor = PlanMonitor(task, plan)
    kernels = [{str(lit) for lit in monitor.kernel(i)} for i in range(1, 5)]
    assert kernels[0] == _set("(handempty)", "(in redcan countera)", "(at tiago countera)")
    assert kernels[1] == _set("(holding tiago redcan)", "(at tiago countera)")
    assert kernels[2] == _set("(holding tiago redcan)", "(at tiago counterb)")
    assert kernels[3] == _set("(in redcan counterb)")


@needs_shared
def test_current_step_follows_skips_and_goes_back() -> None:
    task = load_task(KITCHEN / "manipulationdomain.pddl", KITCHEN / "manipulation_problem_redcan")
    plan = Plan.parse((KITCHEN / "manipulation_problem_redcan.ff").read_text())
    monitor = PlanMonitor(task, plan)
    states = validate_plan(task, plan).states
    # a world that moves as planned advances one step at a time
    assert [monitor.current_step(s).step for s in states] == [1, 2, 3, 4]
    # someone carried the robot (holding the can) to counter B: skip the move
    carried = State.of(["(at tiago counterb)", "(holding tiago redcan)", "(in redcan countera)"])
    assert monitor.current_step(carried).step == 3
    # the can was put back on counter A after the pick: go back to step 1
    undone = State.of(["(at tiago countera)", "(handempty)", "(in redcan countera)"])
    assert monitor.current_step(undone).step == 1
    # goal reached externally
    assert monitor.current_step(State.of(["(in redcan counterb)"])).step == 4
    # the can vanished: no suffix can work
    gone = State.of(["(at tiago countera)", "(handempty)"])
    check = monitor.current_step(gone)
    assert check.replan_needed and "(in redcan countera)" in check.reason


@needs_shared
@pytest.mark.parametrize("problem", sorted(p.name for p in KAUTHAM.rglob("ff-domains/*.ff"))
                         if KAUTHAM.exists() else [])
def test_every_reference_plan_state_sequence_is_monotone(problem: str) -> None:
    plan_file = next(KAUTHAM.rglob(f"ff-domains/{problem}"))
    domain = sorted(plan_file.parent.glob("manipulationdomain*.pddl"))[0]
    task = load_task(domain, plan_file.with_suffix(""))
    plan = Plan.parse(plan_file.read_text())
    monitor = PlanMonitor(task, plan)
    steps = [monitor.current_step(s).step for s in validate_plan(task, plan).states]
    assert steps[0] == 1 and steps[-1] == len(plan) + 1
    assert steps == sorted(steps)  # never backwards, never replanning along the plan


def test_adl_plan_kernels_by_simulation(tmp_path) -> None:
    task = load_task(*write_example(tray_delivery(), tmp_path, "adl"))
    plan = solve(task, "ff").plan
    monitor = PlanMonitor(task, plan)
    assert monitor.kernels is None  # conditional effects: checked by simulation
    states = validate_plan(task, plan).states
    assert [monitor.current_step(s).step for s in states][-1] == len(plan) + 1
    assert monitor.current_step(states[0]).step == 1
    cracked = states[0].with_changes(add=[next(iter(State.of(["(cracked vase)"])))])
    assert monitor.current_step(cracked).replan_needed


@needs_shared
def test_running_step_tolerates_its_own_effects_only_after_visible_progress() -> None:
    task = load_task(KITCHEN / "manipulationdomain.pddl", KITCHEN / "manipulation_problem_redcan")
    plan = Plan.parse((KITCHEN / "manipulation_problem_redcan.ff").read_text())
    monitor = PlanMonitor(task, plan)
    # step 2 (move countera -> counterb) is driving: the robot is at neither counter
    driving = State.of(["(holding tiago redcan)", "(in redcan countera)"])
    assert monitor.current_step(driving).replan_needed
    assert monitor.current_step(driving, executing=2, free_predicates=frozenset({"at"})).step == 2
    # step 1 (pick) under way, the can gone from the counter but not in the hand: no progress
    vanished = State.of(["(at tiago countera)", "(handempty)"])
    assert monitor.current_step(vanished, executing=1).replan_needed
    # the pick has visibly progressed (held): its deleted literals may be false
    grasped = State.of(["(at tiago countera)", "(holding tiago redcan)"])
    assert monitor.current_step(grasped, executing=1).step == 2
