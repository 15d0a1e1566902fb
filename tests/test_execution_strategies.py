"""Execution strategies side by side (issue 14, item 2): the same perturbation under
``trees``, ``literal``, ``replan-always`` and ``open-loop``, each with the behaviour that
sets it apart; then the literal monitor on its own, and the options and CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import assert_one_line_error, run_cli
from tampbt.errors import UsageError
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import STRATEGIES, RunOptions, RunResult, run_scenario
from tampbt.task import Plan, State, load_task, validate_plan
from tampbt.task.monitor import LiteralMonitor, PlanMonitor

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = str(TASKS / "bartender_tamp.xml")
REARRANGE = str(TASKS / "rearrange_tamp.xml")
RELOCATE_DONE = "relocate:cube_red=shelf_left_top@0.5"  # PLACE2's effect, done by someone else


def _run(config: str, strategy: str, *perturbations: str, **options) -> RunResult:
    opts = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                      strategy=strategy, snapshots=False, max_wall_s=120, **options)
    return run_scenario(config, opts)


def _kinds(result: RunResult) -> list[str]:
    return [e["kind"] for e in result.events]


def _applied(result: RunResult) -> None:
    assert result.perturbations and all(p["applied"] for p in result.perturbations), \
        result.perturbations


# --------------------------------------------------------------------------- end to end
def test_every_strategy_is_recorded_and_runs_the_nominal_task_without_replanning() -> None:
    for strategy in STRATEGIES:
        result = _run(REARRANGE, strategy)
        assert result.outcome == "success", (strategy, result.reason)
        assert result.strategy == strategy
        assert result.replans == {"motion": 0, "task": 0}, (strategy, result.events)


@pytest.mark.parametrize("strategy", ["literal", "replan-always"])
def test_nominal_bartender_with_its_drives_never_replans(strategy: str) -> None:
    """Driving between regions (robot-at sticky, passing other regions) is the move's own
    progress, not a change the literal or replan-always checks react to."""
    result = _run(BARTENDER, strategy)
    assert result.outcome == "success", result.reason
    assert result.replans == {"motion": 0, "task": 0}, result.events


def test_step_done_externally_trees_skip_literal_and_replan_always_replan_the_task() -> None:
    trees = _run(REARRANGE, "trees", RELOCATE_DONE)
    literal = _run(REARRANGE, "literal", RELOCATE_DONE)
    always = _run(REARRANGE, "replan-always", RELOCATE_DONE)
    for result in (trees, literal, always):
        _applied(result)
        assert result.outcome == "success", (result.strategy, result.reason)
    assert trees.replans["task"] == 0 and "skip" in _kinds(trees)
    # literal: the state after PLACE2 is not the one PICK1 expects: no skipping
    assert literal.replans["task"] == 1 and "skip" not in _kinds(literal)
    why = next(e["message"] for e in literal.events if e["kind"] == "replan_tasks")
    assert "not the one the plan expects at step 1" in why and "(in cube_red shelf_left)" in why
    assert always.replans == {"motion": 0, "task": 1}, always.events
    # the new plans only serve the blue cube: the red one is where the goal wants it
    assert literal.plan == always.plan == trees.plan[2:]


def test_nudge_trees_and_literal_replan_the_motion_replan_always_the_task() -> None:
    results = {s: _run(BARTENDER, s, "nudge@1") for s in STRATEGIES}
    for result in results.values():
        _applied(result)
    # the nudge changes no symbolic atom: literal reacts at the motion level, like trees
    for strategy in ("trees", "literal"):
        assert results[strategy].outcome == "success", results[strategy].reason
        assert results[strategy].replans == {"motion": 1, "task": 0}
    always = results["replan-always"]
    assert always.outcome == "success", always.reason
    assert always.replans == {"motion": 0, "task": 1}
    assert "replan_motion" not in _kinds(always)
    open_loop = results["open-loop"]
    assert open_loop.outcome == "failure" and not open_loop.goal_verified
    assert open_loop.replans == {"motion": 0, "task": 0} and open_loop.strategy == "open-loop"


def test_drop_trees_redo_the_pick_literal_replans_the_task() -> None:
    trees = _run(BARTENDER, "trees", "drop@1")
    literal = _run(BARTENDER, "literal", "drop@1")
    for result in (trees, literal):
        _applied(result)
        assert result.outcome == "success", (result.strategy, result.reason)
    assert trees.replans["task"] == 0 and "back" in _kinds(trees)
    assert literal.replans["task"] == 1 and "back" not in _kinds(literal)


def test_replan_always_replans_a_falling_object_once() -> None:
    """The dropped can falls over several ticks (the world changes on more than one of
    them): one replanning once it rests, so a bound of 1 is enough."""
    result = _run(BARTENDER, "replan-always", "drop@1", max_task_replans=1)
    _applied(result)
    assert result.outcome == "success", result.reason
    assert result.replans == {"motion": 0, "task": 1}, result.events
    assert result.unplanned_contacts == []
    drop = result.perturbations[0]["t"]
    replanned = next(e["t"] for e in result.events if e["kind"] == "replan_tasks")
    assert replanned > drop  # it waited for the can to come to rest


def test_literal_replans_when_someone_else_reaches_the_goal_and_finds_nothing_to_do() -> None:
    trees = _run(BARTENDER, "trees", "goal@3")
    literal = _run(BARTENDER, "literal", "goal@3")
    assert trees.outcome == literal.outcome == "success"
    assert trees.replans["task"] == 0
    assert literal.replans["task"] == 1
    assert any("nothing left to plan" in e["message"] for e in literal.events)
    assert literal.sim_time_s < 4


# --------------------------------------------------------------------------- the monitor
def _rearrange() -> tuple:
    task = load_task(TASKS / "rearrange_domain.pddl", TASKS / "rearrange_problem.pddl")
    plan = Plan.parse("(pick panda cube_red table)\n(place panda cube_red shelf_left)\n"
                      "(pick panda cube_blue table)\n(place panda cube_blue shelf_right)")
    return task, plan, validate_plan(task, plan).states


def test_literal_monitor_accepts_only_the_expected_state_or_the_next_one() -> None:
    task, plan, states = _rearrange()
    monitor = LiteralMonitor(task, plan)
    assert monitor.current_step(states[0]).step == 1  # not started: step 1
    for i in range(1, len(plan) + 1):
        assert monitor.current_step(states[i - 1], executing=i).step == i
        assert monitor.current_step(states[i], executing=i).step == i + 1  # step i done
    # the kernels skip a step done by someone else and redo an undone one; literal replans
    kernels = PlanMonitor(task, plan)
    assert kernels.current_step(states[2], executing=1).step == 3
    assert monitor.current_step(states[2], executing=1).replan_needed
    assert kernels.current_step(states[0]).step == 1
    check = monitor.current_step(states[0], executing=2)
    assert check.replan_needed and "missing (holding panda cube_red)" in check.reason
    assert monitor.current_step(states[4], executing=5).step == 5  # the goal state holds


def test_literal_monitor_compares_only_perceivable_predicates() -> None:
    task, plan, states = _rearrange()
    monitor = LiteralMonitor(task, plan, compared=frozenset({"in", "holding"}))
    # hand-empty is not compared: a state that differs only there still fits
    blind = State(frozenset(a for a in states[0].atoms if a.predicate != "hand-empty"))
    assert monitor.current_step(blind, executing=1).step == 1
    assert LiteralMonitor(task, plan).current_step(blind, executing=1).replan_needed


def test_literal_monitor_lets_a_drive_pass_through_other_regions() -> None:
    task = load_task(TASKS / "bartender_domain.pddl", TASKS / "bartender_problem.pddl")
    plan = Plan.parse("(move rob start shelf)\n(pick rob cola shelf)")
    monitor = LiteralMonitor(task, plan)
    s0 = task.init
    passing = State(frozenset(a for a in s0.atoms if a.predicate != "robot-at")
                    | State.of(["(robot-at rob table)"]).atoms)
    robot = frozenset({"robot-at"})
    assert monitor.current_step(passing, executing=1, free_predicates=robot).step == 1
    assert monitor.current_step(passing, executing=1).replan_needed
    # free only while the step moves the robot: at the pick it must be at the shelf
    s1 = task.apply(s0, plan[0])
    off = State((s1.atoms - State.of(["(robot-at rob shelf)"]).atoms)
                | State.of(["(robot-at rob table)"]).atoms)
    assert monitor.current_step(off, executing=2, free_predicates=robot).replan_needed


_TASK, _PLAN, _STATES = _rearrange()
_ATOMS = sorted({a for s in _STATES for a in s.atoms})


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.sets(st.sampled_from(_ATOMS)), st.integers(1, len(_PLAN) + 1))
def test_literal_monitor_answers_a_step_only_for_the_two_states_it_may_be_in(
        atoms: set, at: int) -> None:
    state = State(frozenset(atoms))
    check = LiteralMonitor(_TASK, _PLAN).current_step(state, executing=at)
    if check.step is None:
        assert check.reason and state.atoms not in (
            _STATES[at - 1].atoms, _STATES[min(at, len(_PLAN))].atoms)
    elif check.step == at:
        assert state.atoms == _STATES[at - 1].atoms
    else:
        assert check.step == at + 1 and state.atoms == _STATES[at].atoms


# --------------------------------------------------------------------------- options, CLI
def test_run_options_strategy_and_the_open_loop_alias() -> None:
    assert RunOptions().strategy == "trees" and not RunOptions().open_loop
    assert RunOptions(open_loop=True).strategy == "open-loop"
    assert RunOptions(strategy="open-loop").open_loop
    with pytest.raises(UsageError, match="unknown strategy 'kernels'"):
        RunOptions(strategy="kernels")
    with pytest.raises(UsageError, match="contradicts strategy 'literal'"):
        RunOptions(strategy="literal", open_loop=True)


def test_run_cli_strategy_goes_into_the_summary(tmp_path: Path) -> None:
    done = run_cli("run", "rearrange", "--strategy", "literal", "--perturb", RELOCATE_DONE,
                   "--record", str(tmp_path / "r"), "--json")
    assert done.returncode == 0, done.stderr
    payload = json.loads(done.stdout)
    assert payload["strategy"] == "literal" and payload["replans"]["task"] == 1
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["strategy"] == "literal"


def test_run_cli_unknown_strategy_is_a_one_line_error(tmp_path: Path) -> None:
    done = run_cli("run", "rearrange", "--strategy", "kernels", "--record", str(tmp_path / "r"))
    assert_one_line_error(done, "--strategy", "'kernels'", "replan-always")
    assert done.returncode == 2 and not (tmp_path / "r").exists()
    assert "replan-always" in run_cli("run", "--help").stdout
