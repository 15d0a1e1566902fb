"""Issue 22, items 4 and 5: reasons that are true, counts that do not flatter, the
planner's progress during a run, and nothing left in the temporary folder.

* a motion the planner did not find within its time limit is reported as such, naming
  the limit and where it is set, and campaigns count such runs apart;
* a backtracking chain says each cause once;
* a campaign group where no perturbation was applied has no rate (n/a), and removing an
  object the goal does not need is recoverable;
* the TAMP manager's progress reaches the run's progress output, throttled;
* runs and campaigns leave no ``tampbt-*`` folder behind, also on Ctrl-C.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from conftest import REPO, assert_one_line_error
from tampbt.evaluation.report import (
    campaign_problem,
    summarize,
    table,
    text_report,
    write_results,
)
from tampbt.evaluation.spec import Campaign, Group
from tampbt.execution.observe import RunObserver
from tampbt.execution.replan import no_plan_reason
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.execution.throttle import Throttled
from tampbt.scenarios import resolve_config
from tampbt.tamp.manager import NoTampSolution, chain_of_reasons, solve_tamp
from tampbt.tamp.problem import load_tamp_problem

SCENARIOS = REPO / "src" / "tampbt" / "scenarios"
TASKS = SCENARIOS / "tasks"


def _env(tmp: Path) -> dict[str, str]:
    """The user's environment with its temporary folder at ``tmp`` (fresh, empty)."""
    tmp.mkdir(parents=True, exist_ok=True)
    return {**os.environ, "PYTHONHASHSEED": "0", "TMPDIR": str(tmp)}


def _left_behind(tmp: Path) -> list[str]:
    return sorted(p.name for p in tmp.iterdir() if p.name.startswith("tampbt-"))


# ------------------------------------------------------------------ reasons that are true
def _rooms_with_time_limit(tmp_path: Path, limit: str) -> tuple[Path, Path]:
    """The rooms task with its scene's planner limited to ``limit`` seconds: the tamp.xml
    and the scene.xml."""
    scene = tmp_path / "scene.xml"
    text = (SCENARIOS / "rooms.xml").read_text()
    assert 'time_limit="5"' in text
    scene.write_text(text.replace('time_limit="5"', f'time_limit="{limit}"'))
    for name in ("rooms_domain.pddl", "rooms_problem.pddl"):
        shutil.copy(TASKS / name, tmp_path / name)
    config = tmp_path / "tamp.xml"
    config.write_text((TASKS / "rooms_tamp.xml").read_text().replace(
        'scene="rooms"', f'scene="{scene}"'))
    return config, scene


def _line_of(path: Path, needle: str) -> int:
    return next(n for n, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


def test_a_motion_not_found_in_time_names_the_limit_and_where_it_is_set(tmp_path: Path
                                                                        ) -> None:
    """A drive the planner could not find within 0.1 ms: the reason says so, with the
    scene's <planner> line and the action's budget= line, not "unreachable" and not
    OMPL's "Approximate solution"."""
    config, scene = _rooms_with_time_limit(tmp_path, "0.0001")
    with pytest.raises(NoTampSolution) as raised:
        solve_tamp(load_tamp_problem(str(config)))
    error = raised.value
    assert error.timed_out
    planner_line = _line_of(scene, "<planner")
    move_line = _line_of(config, "<move")
    assert (f"no path for 'drive' within 0.0001 s (the limit: <planner time_limit=\"0.0001\"> "
            f"in {scene} line {planner_line}; or budget= on <move name=\"move\"> ({config} "
            f"line {move_line}))") in error.message
    assert "Approximate" not in error.message and "unreachable" not in error.message


def test_the_plan_command_reports_the_time_out_on_one_line(tmp_path: Path) -> None:
    config, scene = _rooms_with_time_limit(tmp_path, "0.0001")
    result = subprocess.run([sys.executable, "-m", "tampbt", "plan", str(config), "-o",
                             str(tmp_path / "out")], capture_output=True, text=True,
                            timeout=120, env=_env(tmp_path / "tmp"), cwd=tmp_path)
    line = assert_one_line_error(result, "within 0.0001 s", f"{scene} line")
    assert line.count("no path for 'drive'") == 1, line


def test_a_chain_says_each_cause_once() -> None:
    """The same action failing for the same reason in several states is one entry."""
    a, b = "(move cart room2 room1)", "(pick cart crate1 room2)"
    x = "no path for 'drive' within 5 s (the limit: ...); change: raise that limit"
    chain = chain_of_reasons([(a, x), (a, x), (b, "no reachable grasp"), (a, x), (a, "y")])
    assert chain == (f"{a} infeasible 3 times (in 3 states): {x}; then {b} infeasible: "
                     f"no reachable grasp; then {a} infeasible: y")
    assert chain_of_reasons([(a, x), (a, x)]) == f"{a} infeasible twice (in 2 states): {x}"
    assert chain_of_reasons([]) == ""


def test_a_replanning_that_ran_out_of_time_does_not_say_unreachable() -> None:
    timed_out = NoTampSolution("no TAMP solution: (move a b) infeasible: no path for "
                               "'drive' within 5 s", timed_out=True)
    clean = NoTampSolution("no TAMP solution: task planning: unsolvable", timed_out=False)
    assert no_plan_reason(timed_out, []).startswith(
        "no plan found from the perceived state within the time limits: no TAMP solution")
    assert no_plan_reason(clean, []).startswith("goal unreachable from the perceived state")
    assert no_plan_reason(timed_out, ["drink_cola removed"]) == \
        "goal unreachable: drink_cola removed"


# ------------------------------------------------------------------ counts that do not flatter
def _record(group: str, seed: int, **fields: object) -> dict:
    return {"id": f"{group}-{seed}", "group": group, "strategy": "trees", "seed": seed,
            "outcome": "success", "reason": "goal reached and verified in the simulator",
            "replans": {"motion": 0, "task": 0}, "applied": True, "contacts": 0,
            "recovery_s": None, "goal_after_s": 1.0, "replanning_s": 0.0, "wall_s": 1.0,
            **fields}


def test_a_group_where_nothing_was_applied_is_na_in_table_json_and_plot(tmp_path: Path
                                                                        ) -> None:
    campaign = Campaign("rearrange", (0, 1), ("trees",),
                        (Group("obstacle:ahead", kinds=("obstacle:ahead",)),
                         Group("nudge", kinds=("nudge",))))
    records = [_record("obstacle:ahead", s, applied=False) for s in (0, 1)] + [
        _record("nudge", s) for s in (0, 1)]
    result, pictures = write_results(campaign, records, tmp_path)
    ahead, nudge = result["groups"]
    assert ahead["success"] is None and ahead["success_low"] is None
    assert ahead["runs"] == 0 and ahead["not_applied"] == 2
    assert nudge["success"] == 1.0
    written = json.loads((tmp_path / "campaign.json").read_text())
    assert written["groups"][0]["success"] is None
    line = next(r for r in table(result["groups"]).splitlines()
                if r.startswith("obstacle:ahead"))
    assert "n/a" in line and "%" not in line, line
    assert (tmp_path / "success.png").stat().st_size > 0 and pictures
    only_na = write_results(Campaign("rearrange", (0,), ("trees",),
                                     (Group("obstacle:ahead", kinds=("obstacle:ahead",)),)),
                            records[:1], tmp_path)[0]
    assert only_na["strategies"]["trees"]["success"] is None
    assert "trees: n/a" in text_report(only_na)


def test_planner_time_outs_are_counted_apart_from_clean_failures() -> None:
    campaign = Campaign("rooms", (0, 1, 2), ("trees",), (Group("obstacle", kinds=("obstacle",)),))
    records = [
        _record("obstacle", 0, outcome="failure", planner_timeout=True,
                reason="no plan found from the perceived state within the time limits: ..."),
        _record("obstacle", 1, outcome="failure", planner_timeout=False,
                reason="goal unreachable from the perceived state: ..."),
        _record("obstacle", 2)]
    row, = summarize(campaign, records)
    assert row["planner_timeouts"] == 1 and row["clean_failures"] == 1
    head, _, line = table([row]).splitlines()
    assert "plan t/o" in head
    column = head.index("plan t/o") + len("plan t/o")
    assert line[:column].rstrip().endswith("1"), (head, line)


def test_removing_an_object_the_goal_does_not_need_is_recoverable_and_counts() -> None:
    """rearrange's goal needs cube_red and cube_blue, not can_green."""
    problem = campaign_problem("rearrange")
    assert problem is not None
    needless, needed = Group("remove:can_green", perturb=("remove:can_green@1",)), \
        Group("remove:cube_red", perturb=("remove:cube_red@1",))
    campaign = Campaign("rearrange", (0,), ("trees",), (needless, needed))
    records = [_record("remove:can_green", 0),
               _record("remove:cube_red", 0, outcome="failure",
                       reason="goal unreachable: cube_red removed")]
    result = write_results(campaign, records, Path(tempfile.mkdtemp()), problem)[0]
    recoverable = {r["group"]: r["recoverable"] for r in result["groups"]}
    assert recoverable == {"remove:can_green": True, "remove:cube_red": False}
    assert result["strategies"]["trees"]["runs"] == 1  # the needless removal counts
    assert result["strategies"]["trees"]["success"] == 1.0
    # without the problem a removal is not known to be recoverable
    assert not any(r["recoverable"] for r in summarize(campaign, records))
    assert campaign_problem(str(tempfile.gettempdir()) + "/no-such-config.xml") is None


# ------------------------------------------------------------------ progress while planning
def test_throttled_says_at_most_one_line_per_interval() -> None:
    said: list[str] = []
    now = [0.0]
    say = Throttled(said.append, interval_s=2.0, prefix="planning: ", clock=lambda: now[0])
    for t, message in [(0.0, "  task plan 1"), (0.5, "a"), (1.9, "b"), (2.0, "   c"),
                       (3.0, "d"), (10.0, "e")]:
        now[0] = t
        say(message)
    assert said == ["planning: task plan 1", "planning: c", "planning: e"]


# ------------------------------------------------------------------ nothing left behind
class _Interrupt(RunObserver):
    """Ctrl-C as the execution starts (after planning)."""

    def started(self, ctx, backend) -> None:  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt


def test_a_run_without_record_folder_leaves_nothing_and_says_what_planning_does(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    said: list[str] = []
    result = run_scenario(resolve_config("rooms"), RunOptions(snapshots=False),
                          progress=said.append)
    assert result.outcome == "success", result.reason
    assert result.record_dir is None
    assert _left_behind(tmp_path) == []
    assert any(m.startswith("planning: task plan 1 (of at most") for m in said), said
    with pytest.raises(KeyboardInterrupt):
        run_scenario(resolve_config("rooms"), RunOptions(snapshots=False),
                     observers=[_Interrupt()])
    assert _left_behind(tmp_path) == []


def test_a_run_and_a_two_run_campaign_leave_no_temporary_folder(tmp_path: Path) -> None:
    """Through the CLI as a user runs them; the campaign's group is never applicable
    (rearrange's arm has no base to put an obstacle ahead of): its rate is n/a."""
    tmp = tmp_path / "tmp"
    env = _env(tmp)
    run = subprocess.run([sys.executable, "-m", "tampbt", "run", "rooms", "--json"],
                         capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    assert json.loads(run.stdout)["outcome"] == "success"  # stdout: the JSON alone
    assert _left_behind(tmp) == []
    out = tmp_path / "campaign"
    campaign = subprocess.run(
        [sys.executable, "-m", "tampbt", "campaign", "rearrange", "--kinds", "obstacle:ahead",
         "--seeds", "2", "--strategies", "trees", "-o", str(out)],
        capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    assert campaign.returncode == 0, campaign.stderr[-3000:]
    assert _left_behind(tmp) == []
    row = json.loads((out / "campaign.json").read_text())["groups"][0]
    assert row["not_applied"] == 2 and row["success"] is None
    line = next(r for r in campaign.stdout.splitlines() if r.startswith("obstacle:ahead"))
    assert " n/a " in line and "100%" not in line, line


def _interrupt_when(process: subprocess.Popen, ready: object, limit: float) -> None:
    """Wait (at most ``limit`` s, only a bound on a hang) until ``ready()`` is true, then
    Ctrl-C the command's process group, as a terminal does."""
    deadline = time.monotonic() + limit
    while not ready():  # type: ignore[operator]
        assert process.poll() is None, "the command ended before the interrupt"
        assert time.monotonic() < deadline, "the event to interrupt on never came"
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)


def _wait(process: subprocess.Popen) -> None:
    try:
        process.wait(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


def test_an_interrupted_run_leaves_no_temporary_folder(tmp_path: Path) -> None:
    """Ctrl-C once the run has printed its first progress line (task planning under way,
    the planner's own temporary files included)."""
    tmp = tmp_path / "tmp"
    process = subprocess.Popen([sys.executable, "-m", "tampbt", "run", "rooms"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               env=_env(tmp), cwd=tmp_path, start_new_session=True)
    try:
        assert process.stderr is not None
        first = process.stderr.readline()  # blocks until the first progress line
        assert first.startswith("["), first
        _interrupt_when(process, lambda: True, 1)
    finally:
        _wait(process)
    # (how it exits is issue 22's Ctrl-C item; here: what it leaves)
    assert _left_behind(tmp) == []


def test_an_interrupted_campaign_leaves_no_temporary_folder(tmp_path: Path) -> None:
    """Ctrl-C while a campaign run is under way: its run folder is deleted."""
    tmp = tmp_path / "tmp"
    process = subprocess.Popen(
        [sys.executable, "-m", "tampbt", "campaign", "rooms", "--kinds", "nudge", "--seeds",
         "2", "--strategies", "trees", "-o", str(tmp_path / "campaign")],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=_env(tmp), cwd=tmp_path,
        start_new_session=True)
    try:
        # the event: a run's temporary folder exists (the run is under way; the workers'
        # folders are in the campaign's own tampbt-campaign-* folder)
        _interrupt_when(process, lambda: any(tmp.glob("tampbt-campaign-*/tampbt-run-*")),
                        240)
    finally:
        _wait(process)
    deadline = time.monotonic() + 30  # the workers end after the campaign process
    while _left_behind(tmp) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _left_behind(tmp) == []
