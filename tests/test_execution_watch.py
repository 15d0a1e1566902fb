"""Safety while moving, and honest run metrics (issue 12, items 1 and 3).

End to end on the built-in scenes: boxes that appear on the route of a running drive,
nudges during a reach, combined perturbations; every run must reach the goal with zero
unplanned contacts. Then the metrics: contacts reported from the simulator, perturbations
that change nothing reported as not applied, recovery per perturbation.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tampbt.execution.contacts import ContactLog, planned
from tampbt.execution.context import ExecutionContext
from tampbt.execution.lookahead import trajectory_from
from tampbt.execution.nodes import replan_motion
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import RobotContact
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = str(TASKS / "bartender_tamp.xml")
REARRANGE = str(TASKS / "rearrange_tamp.xml")


def _run(config: str, *perturbations: str, seed: int = 0, tmp: Path | None = None, **kw):
    options = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                         seed=seed, record_dir=tmp, snapshots=tmp is not None,
                         max_wall_s=120, **kw)
    return run_scenario(config, options)


def _messages(result, kind: str) -> list[str]:
    return [e["message"] for e in result.events if e["kind"] == kind]


# --------------------------------------------------------------------------- item 1
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_second_box_on_the_running_drive_stops_the_robot_before_it(seed: int) -> None:
    """The issue's case: a box on later drives, then one on the route of the drive under
    way. The robot stops, replans around it, and touches nothing."""
    result = _run(BARTENDER, "obstacle@1", "obstacle:ahead@9", seed=seed)
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []
    assert all(p["applied"] for p in result.perturbations)
    assert result.replans["task"] == 0 and result.replans["motion"] <= 3


@pytest.mark.parametrize("seed", [0, 1])
def test_box_ahead_of_the_drive_halts_it_and_replans_from_where_it_stopped(seed: int) -> None:
    result = _run(BARTENDER, "obstacle:ahead@8", seed=seed)
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []
    stopped = [m for m in _messages(result, "skill_failed") if "path ahead is blocked" in m]
    assert stopped, result.events  # the running drive saw it, not the collision check
    assert not any("collides" in e["message"] for e in result.events)


def test_issue_case_two_default_obstacles_succeeds_without_contact() -> None:
    result = _run(BARTENDER, "obstacle@1", "obstacle@9")
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []
    assert not any("collides" in e["message"] for e in result.events)


def test_one_obstacle_replans_every_blocked_later_drive_at_once() -> None:
    """One box across the shelf-counter route blocks three later drives: one replanning
    of all three when the box is seen, not one per drive as each starts."""
    result = _run(BARTENDER, "obstacle@1")
    assert result.outcome == "success", result.reason
    batch = [m for m in _messages(result, "replan_motion") if "at once" in m]
    assert len(batch) == 1
    assert all(step in batch[0] for step in ("MOVE3", "MOVE5", "MOVE7"))
    assert result.replans["motion"] == 1
    assert not _messages(result, "skill_failed")


@pytest.mark.parametrize("at", [3.5, 4.2])
@pytest.mark.parametrize("seed", [0, 1])
def test_nudge_during_the_reach_is_safe(at: float, seed: int) -> None:
    """PICK2's reach runs from 3.2 s to 4.6 s: the cola slides while the hand approaches."""
    result = _run(BARTENDER, f"nudge@{at}", seed=seed)
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []
    assert result.replans["motion"] >= 1


def test_replan_motion_that_would_repeat_itself_fails_at_once_with_the_reason() -> None:
    problem = load_tamp_problem(BARTENDER)
    manager = TampManager(problem)
    solution = manager.solve()
    backend = SimBackend(problem.scene)
    try:
        ctx = ExecutionContext(problem, solution, backend, SimPerception(backend), manager,
                               Path("."))
        assert replan_motion(ctx, 1, "pre-condition failed").name == "RUNNING"
        assert ctx.failure is None and len(ctx.pending) == 1
        # nothing moved, nothing changed: the same attempt again is refused
        assert replan_motion(ctx, 1, "pre-condition failed").name == "FAILURE"
        assert ctx.failure is not None and "made no progress" in ctx.failure
        assert ctx.replans.motion == 1  # the bound was not burnt
    finally:
        backend.close()
        manager.close()


def test_trajectory_from_keeps_the_rest_of_the_path() -> None:
    traj = Trajectory(("a", "b"), ((0.0, 0.0), (1.0, 2.0), (2.0, 4.0)), (0.0, 1.0, 2.0))
    rest = trajectory_from(traj, 0.5)
    assert rest.times == (0.0, 0.5, 1.5)
    assert np.allclose(rest.start, (0.5, 1.0)) and rest.end == traj.end
    assert trajectory_from(traj, 0.0) is traj
    assert trajectory_from(traj, 5.0).positions == (traj.end,)


# --------------------------------------------------------------------------- item 3
def test_open_loop_playback_into_a_nudged_drink_reports_the_contacts(tmp_path: Path) -> None:
    result = _run(BARTENDER, "nudge@4", open_loop=True, tmp=tmp_path)
    assert result.outcome == "failure"
    assert result.unplanned_contacts, "the hand hits the counter with nothing in it"
    first = result.unplanned_contacts[0]
    assert first["robot"].startswith("panda_") and first["depth_mm"] > 0.5
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["unplanned_contacts"] == result.unplanned_contacts


def _contact(part: str, other: str, held: bool = False, resting: bool = False):
    return RobotContact(1.0, part, held, other, other.split(":")[0], 0.002, resting)


def test_planned_contacts_are_the_steps_object_and_the_held_objects_support() -> None:
    from tampbt.tamp.solution import ActionSolution
    from tampbt.task import GroundAction

    # the step says what it grasps (its kind's planner records it): that makes the contact planned
    pick = ActionSolution(2, GroundAction.parse("(pick rob cola shelf)"), "pick", "drink_cola",
                          None, "g", None, None, (), grasps="drink_cola")
    move = ActionSolution(3, GroundAction.parse("(move rob shelf counter)"), "move", None,
                          "at_counter", None, None, None, (), base_goal="at_counter")
    assert planned(_contact("panda_leftfinger", "drink_cola"), pick)
    assert planned(_contact("drink_cola", "shelf", held=True, resting=True), pick)
    assert not planned(_contact("drink_cola", "shelf", held=True, resting=False), pick)
    assert not planned(_contact("panda_leftfinger", "shelf"), pick)
    assert not planned(_contact("panda_hand", "drink_juice"), pick)
    assert not planned(_contact("drink_cola", "counter", held=True, resting=True), move)
    assert not planned(_contact("platform", "obstacle_1"), None)


def test_contact_log_merges_consecutive_windows_into_one_episode() -> None:
    log = ContactLog()
    for t in (1.0, 1.05, 1.1):
        log.add([RobotContact(t, "panda_hand", False, "counter", "counter", 0.001 * t,
                              False)], None, 0.05)
    log.add([RobotContact(3.0, "panda_hand", False, "counter", "counter", 0.001, False)],
            None, 0.05)
    assert [(e.start, e.end) for e in log.episodes] == [(1.0, 1.1), (3.0, 3.0)]
    assert log.episodes[0].depth == pytest.approx(0.0011)


def test_perturbation_with_nothing_to_act_on_is_reported_as_not_applied() -> None:
    # rearrange's Panda has a fixed base: no drive for a box to block
    result = _run(REARRANGE, "obstacle@1")
    assert result.outcome == "success", result.reason
    [record] = result.perturbations
    assert record["applied"] is False and "no effect" in record["effect"]
    assert record["recovery_s"] is None and not result.perturbed
    assert result.recovery_s is None


def test_perturbation_that_never_became_applicable_is_reported() -> None:
    result = _run(BARTENDER, "drop@200")  # the run ends long before: nothing to drop
    assert result.outcome == "success"
    [record] = result.perturbations
    assert record["applied"] is False and record["effect"].startswith("never applicable")


def test_each_perturbation_gets_its_own_recovery_time() -> None:
    result = _run(BARTENDER, "nudge@1", "obstacle:ahead@8")
    assert result.outcome == "success", result.reason
    first, second = result.perturbations
    assert first["applied"] and second["applied"]
    assert first["recovery_s"] is not None and second["recovery_s"] is not None
    assert first["goal_after_s"] > second["goal_after_s"] > 0
    assert result.recovery_s == first["recovery_s"]


def test_trace_has_simulated_and_wall_time(tmp_path: Path) -> None:
    result = _run(REARRANGE, tmp=tmp_path)
    assert result.outcome == "success"
    lines = [json.loads(line) for line in (tmp_path / "trace-1.jsonl").read_text().splitlines()]
    assert {"t", "sim_t", "tick"} <= set(lines[0])
    sim = [r["sim_t"] for r in lines]
    # the run goes on after the tree's last transition while the world comes to rest
    rested = result.settled["waited_s"]
    assert sim == sorted(sim) and sim[-1] == pytest.approx(result.sim_time_s - rested, abs=0.1)


def test_goal_perturbation_serves_every_object_on_a_free_spot() -> None:
    """Three cubes onto a tray that just holds them, before the robot has any: each on a
    free spot, all inside the tray, so the run ends at once as a success."""
    result = _run(str(Path(__file__).parent / "data" / "tray" / "fill_tamp.xml"), "goal@0.5")
    assert result.outcome == "success", result.reason
    [record] = result.perturbations
    assert record["applied"] and record["effect"].count("cube") == 3
    assert result.replans == {"motion": 0, "task": 0}


def test_each_btlog_segment_embeds_the_tree_as_it_runs(tmp_path: Path) -> None:
    """A .btlog carries the tree once, in its header: after the nudge's ReplanMotion a new
    segment begins whose header has PICK2's new trajectory, which the first one lacks."""
    from tampbt.bt import read_btlog

    result = _run(BARTENDER, "nudge@1", tmp=tmp_path)
    assert result.outcome == "success" and result.replans["motion"] == 1, result.reason
    first, second = read_btlog(tmp_path / "run-1.btlog"), read_btlog(tmp_path / "run-2.btlog")
    assert not (tmp_path / "run-3.btlog").exists()
    summary = json.loads((tmp_path / "summary.json").read_text())
    replanned = [e for e in summary["events"] if e["kind"] == "replan_motion"]
    assert len(replanned) == 1 and "PICK2" in replanned[0]["message"]
    import re

    def trajectories(text: str) -> set[str]:
        return set(re.findall(r'trajectory="(tj1:[^"]+)"', text))

    planned = trajectories((tmp_path / "bt" / "actions" / "PICK2.xml").read_text())
    assert planned <= trajectories(first.xml)  # the first header: PICK2 as planned
    assert not planned <= trajectories(second.xml)  # the second: PICK2 replanned
    assert (tmp_path / "trace-2.jsonl").exists() and len(second.transitions) > 10
    sim = [json.loads(line)["sim_t"] for line in (tmp_path / "trace-2.jsonl").read_text(
        ).splitlines()]
    assert sim[0] >= 1.0  # the second segment begins after the nudge
