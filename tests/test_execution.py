"""End to end: generated trees executed in the pybullet simulation, perturbed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.bt import read_btlog
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.task import load_task

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = str(TASKS / "bartender_tamp.xml")
REARRANGE = str(TASKS / "rearrange_tamp.xml")


def _run(config: str, *perturbations: str, tmp: Path | None = None, **options):
    opts = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                      record_dir=tmp, snapshots=tmp is not None, max_wall_s=120, **options)
    return run_scenario(config, opts)


def _kinds(result) -> list[str]:
    return [e["kind"] for e in result.events]


def test_bartender_nominal_never_replans(tmp_path: Path) -> None:
    result = _run(BARTENDER, tmp=tmp_path)
    assert result.outcome == "success" and result.goal_verified
    assert result.replans == {"motion": 0, "task": 0}
    assert len(result.plan) == 8 and result.tree_status == "SUCCESS"
    # recorded: pictures, a Groot2 log, the trace, the summary
    assert {p.name for p in (tmp_path / "snapshots").iterdir()} == {"00_start.png", "01_end.png"}
    log = read_btlog(tmp_path / "run-1.btlog")
    assert len(log.transitions) > 100
    assert (tmp_path / "trace-1.jsonl").read_text().count("\n") > 100
    assert json.loads((tmp_path / "summary.json").read_text())["outcome"] == "success"


def test_step_done_externally_is_skipped_without_replanning() -> None:
    result = _run(REARRANGE, "relocate:cube_red=shelf_left_top@0.5")
    assert result.outcome == "success", result.reason
    assert result.replans["task"] == 0  # the running pick is halted, PICK3 starts from there
    assert "skip" in _kinds(result)
    assert not any("PLACE2" in e["message"] for e in result.events)


def test_undone_step_is_redone_without_replanning_the_task() -> None:
    result = _run(BARTENDER, "drop@1")
    assert result.outcome == "success", result.reason
    assert result.replans["task"] == 0
    assert "back" in _kinds(result)


def test_nudge_is_recovered_by_replan_motion() -> None:
    result = _run(BARTENDER, "nudge@1")
    assert result.outcome == "success", result.reason
    assert result.replans == {"motion": 1, "task": 0}
    assert result.replan_motion_ms  # it ran; its speed is measured by bench/robustness.py


def test_relocation_is_recovered_by_replan_tasks(tmp_path: Path) -> None:
    result = _run(BARTENDER, "relocate:drink_juice@8", tmp=tmp_path)
    assert result.outcome == "success", result.reason
    assert result.replans["task"] == 1
    assert any("pick rob juice table" in step for step in result.plan)
    # the rewritten problem is in the run folder, parses, and says where the juice is
    rewritten = tmp_path / "replan-1" / "problem.pddl"
    task = load_task(TASKS / "bartender_domain.pddl", rewritten)
    assert "(on juice table)" in {str(a) for a in task.init.atoms}
    assert (tmp_path / "replan-1" / "bt" / "main.xml").is_file()
    assert "drink_juice" in (tmp_path / "replan-1" / "scene.xml").read_text()


def test_obstacle_on_the_path_is_driven_around() -> None:
    result = _run(BARTENDER, "obstacle@1")
    assert result.outcome == "success", result.reason
    assert result.replans["motion"] >= 1 and result.replans["task"] == 0


def test_goal_reached_externally_ends_at_once() -> None:
    result = _run(BARTENDER, "goal@3")
    assert result.outcome == "success"
    assert result.sim_time_s < 4 and result.replans == {"motion": 0, "task": 0}


def test_removed_drink_is_a_clean_failure_with_the_reason() -> None:
    result = _run(BARTENDER, "remove@1")
    assert result.outcome == "failure"
    assert result.reason == "goal unreachable: drink_cola removed"
    assert result.sim_time_s < 5


def test_replan_bound_is_enforced() -> None:
    result = _run(BARTENDER, "nudge@1", max_motion_replans=0)
    assert result.outcome == "failure"
    assert "motion replanning bound (0) exceeded" in result.reason


def test_every_run_is_bounded_in_time() -> None:
    result = _run(BARTENDER, max_sim_s=4)
    assert result.outcome == "failure"
    assert result.reason == "timed out after 4 s of simulated time"


def test_open_loop_baseline_misses_a_nudged_object() -> None:
    result = _run(REARRANGE, "nudge@0.5", open_loop=True)
    assert result.outcome == "failure" and not result.goal_verified


def test_run_cli_json(tmp_path: Path) -> None:
    done = run_cli("run", "rearrange", "--record", str(tmp_path / "r"), "--json")
    assert done.returncode == 0, done.stderr
    payload = json.loads(done.stdout)
    assert payload["outcome"] == "success"
    assert set(payload) >= {"outcome", "reason", "replans", "sim_time_s", "wall_time_s"}
    assert payload["replans"] == {"motion": 0, "task": 0}


@pytest.mark.parametrize(("flag", "needle"), [
    ("bogus@1", "unknown perturbation 'bogus'"),
    ("nudge@soon", "bad time 'soon'"),
])
def test_run_cli_bad_perturbation(tmp_path: Path, flag: str, needle: str) -> None:
    done = run_cli("run", "rearrange", "--perturb", flag, "--record", str(tmp_path / "r"))
    assert_one_line_error(done, needle)
    assert done.returncode == 2


def test_run_cli_unwritable_record_folder() -> None:
    done = run_cli("run", "rearrange", "--record", "/proc/tampbt-cannot-write-here")
    assert_one_line_error(done, "cannot write the record folder /proc/tampbt-cannot-write-here")


def test_unwritable_picture_paths_are_one_line_errors() -> None:
    for args in (("snapshot", "panda-table", "-o", "/proc/tampbt-x/s.png"),
                 ("render", "src/tampbt/generate/examples/rearrange.xml", "-o",
                  "/proc/tampbt-x/t.png")):
        assert_one_line_error(run_cli(*args), "/proc/tampbt-x")


def test_demo_command_runs_as_the_readme_says(tmp_path: Path) -> None:
    """`make demo` is `tampbt demo`: the bartender with a nudge and a relocation."""
    out = tmp_path / "demo"
    result = run_cli("demo", "-o", str(out), timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "outcome: success" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["replans"] == {"motion": 1, "task": 1}
    assert (out / "replan-1" / "bt" / "main.xml").exists()
    assert (out / "run-1.btlog").exists() and (out / "snapshots").is_dir()
