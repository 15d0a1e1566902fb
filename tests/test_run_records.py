"""Run records: each task replanning's folder can be planned again on its own (issue 12,
item 5), and the `<start>` element that makes it possible."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.execution.observe import RunObserver
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import Runner, RunOptions, run_scenario
from tampbt.geometry.scene import read_scene
from tampbt.kautham.importer import import_kautham
from tampbt.scenarios import builtin_scene_path
from tampbt.tamp.config import read_config
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = TASKS / "bartender_tamp.xml"
KITCHEN = (Path(__file__).resolve().parents[2] / "shared" / "fixtures" / "kautham"
           / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
           / "demos" / "OMPL_geo_demos" / "Tiago-kitchen")


def test_replan_folder_plans_again_on_its_own(tmp_path: Path) -> None:
    # the juice moves while the robot carries the cola: replanned mid-task, holding it
    result = run_scenario(str(BARTENDER), RunOptions(
        perturbations=[Perturbation.parse("relocate:drink_juice@8")], record_dir=tmp_path,
        max_wall_s=120))
    assert result.outcome == "success" and result.replans["task"] == 1, result.reason
    folder = tmp_path / "replan-1"
    assert "(holding rob cola)" in (folder / "problem.pddl").read_text()
    out = tmp_path / "again"
    planned = run_cli("plan", str(folder / "tamp.xml"), "-o", str(out))
    assert planned.returncode == 0, planned.stderr
    again = json.loads((out / "solution.json").read_text())
    assert again["plan"] == result.plan  # the same plan the run switched to
    # and it starts where the robot was, holding the cola: no pick of it first
    assert not again["plan"][0].startswith("(pick rob cola")


def _with_start(tmp_path: Path, start: str) -> str:
    text = BARTENDER.read_text().replace("</tamp>", f"  {start}\n</tamp>")
    for name in ("bartender_domain.pddl", "bartender_problem.pddl"):
        text = text.replace(f'"{name}"', f'"{TASKS / name}"')
    path = tmp_path / "tamp.xml"
    path.write_text(text)
    return str(path)


def test_start_state_is_the_managers_initial_state(tmp_path: Path) -> None:
    config = _with_start(tmp_path, '<start configuration="0 -1.3 0 0.1 -1.2 0 -2.6 0 1.5 0.785"/>')
    problem = load_tamp_problem(config)
    manager = TampManager(problem)
    try:
        state = manager.initial_state()
        assert state.q[3] == pytest.approx(0.1) and state.held is None
    finally:
        manager.close()


@pytest.mark.parametrize(("start", "needle"), [
    ('<start held="drink_cola"/>', "'held' and 'grasp' together"),
    ('<start held="drink_cola" grasp="0 0 0"/>', "needs 7 numbers"),
    ('<start held="drink_gin" grasp="0 0 0 0 0 0 1"/>', "no such object"),
    ('<start configuration="1 2 3"/>', "the robot has 10"),
    ('<start configuration="0 -1.3 0 0 -1.2 0 -2.6 0 1.5 0.785" held="drink_cola" '
     'grasp="0 0 0 0 0 0 1"/>', "PDDL and scene disagree"),
])
def test_bad_start_states_are_one_line_errors(tmp_path: Path, start: str, needle: str) -> None:
    config = _with_start(tmp_path, start)
    line = assert_one_line_error(run_cli("plan", config, "-o", str(tmp_path / "out")), needle)
    assert "tamp.xml" in line or "problem" in line
    assert not (tmp_path / "out").exists()


# ------------------------------------------------- records written from typed values (issue 19)
class _RemoveInputs(RunObserver):
    """Once the run has planned: its input files are deleted, and reading a task, a scene
    or a configuration from any file fails."""

    def __init__(self, paths: list[Path], monkeypatch: pytest.MonkeyPatch) -> None:
        self.paths, self.monkeypatch = paths, monkeypatch

    def started(self, ctx, backend) -> None:
        for path in self.paths:
            path.unlink()

        def refuse(*args: object, **kwargs: object) -> None:
            raise AssertionError(f"a file was read while running: {args[:2]}")

        for target in ("tampbt.task.problem.load_task", "tampbt.task.reader.read",
                       "tampbt.tamp.config.read_config", "tampbt.geometry.scene.read_scene",
                       "tampbt.scenarios.load_scene", "tampbt.tamp.problem.load_tamp_problem"):
            self.monkeypatch.setattr(target, refuse)


def test_replan_tasks_reads_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for name in ("bartender_domain.pddl", "bartender_problem.pddl"):
        shutil.copy(TASKS / name, inputs / name)
    scene = builtin_scene_path("bartender")
    assert scene is not None
    shutil.copy(scene, inputs / "scene.xml")
    config = inputs / "tamp.xml"
    config.write_text(BARTENDER.read_text().replace('scene="bartender"', 'scene="scene.xml"'))
    problem = load_tamp_problem(str(config))
    record = tmp_path / "run"
    runner = Runner(problem, RunOptions(
        perturbations=[Perturbation.parse("relocate:drink_juice@8")], record_dir=record,
        max_wall_s=120), observers=[_RemoveInputs(list(inputs.iterdir()), monkeypatch)])
    result = runner.run()
    assert not any(inputs.iterdir())
    assert result.outcome == "success" and result.replans["task"] == 1, result.reason
    monkeypatch.undo()
    # the record was written again, from the typed values, and plans on its own
    again = run_cli("plan", str(record / "replan-1" / "tamp.xml"), "-o", str(tmp_path / "again"))
    assert again.returncode == 0, again.stderr
    assert json.loads((tmp_path / "again" / "solution.json").read_text())["plan"] == result.plan


def _planned_again(folder: Path, out: Path) -> dict:
    """``tampbt plan FOLDER/tamp.xml --json``: its summary (``status``, ``plan`` or
    ``message``)."""
    planned = run_cli("plan", str(folder / "tamp.xml"), "-o", str(out), "--json",
                      "--no-pictures", timeout=300)
    assert "Traceback" not in planned.stderr, planned.stderr
    return json.loads(planned.stdout)


def test_a_record_holds_the_obstacle_that_appeared(tmp_path: Path) -> None:
    # rooms: the crate nudged, then a box on the way back; the run replans the task and
    # finds no drive around it. The record used to lack the box and planned fine.
    # Whether a drive around it is found within the planner's time limit depends on the
    # machine's speed (one exists: found in 4-6 s of a 5 s limit), so the outcome is not
    # asserted; replan-always replans the task on the box whatever the motions do, and
    # what its record holds is.
    result = run_scenario(str(TASKS / "rooms_tamp.xml"), RunOptions(
        strategy="replan-always",
        perturbations=[Perturbation.parse("nudge@1"), Perturbation.parse("obstacle@3")],
        record_dir=tmp_path / "run", max_wall_s=300))
    assert result.replans["task"] >= 2, result.reason  # the nudge's, then the box's
    folder = tmp_path / "run" / f"replan-{result.replans['task']}"
    recorded = read_scene(folder / "scene.xml")
    added = [b for b in recorded.obstacles if b.label.startswith("obstacle")]
    assert len(added) == 1 and added[0].shapes[0].kind == "box"
    # the recorded world loads the box where the run put it
    from tampbt.geometry.world import CollisionWorld

    with CollisionWorld(recorded) as world:
        box = world.body_id(added[0].label)
        assert world.body_pose(box).translation_distance(added[0].pose) < 1e-6


def test_a_record_says_which_objects_are_gone(tmp_path: Path) -> None:
    # water (which the goal does not need) is taken away; replanning at rest rewrites the
    # task. The record used to keep it on the shelf: "PDDL and scene disagree".
    result = run_scenario(str(BARTENDER), RunOptions(
        strategy="replan-always", perturbations=[Perturbation.parse("remove:drink_water@1")],
        record_dir=tmp_path / "run", max_wall_s=300))
    assert result.outcome == "success" and result.replans["task"] == 1, result.reason
    folder = tmp_path / "run" / "replan-1"
    config = read_config(str(folder / "tamp.xml"))
    assert config.start is not None and config.start.absent == ("drink_water",)
    assert "(on water" not in (folder / "problem.pddl").read_text()
    again = _planned_again(folder, tmp_path / "again")
    assert again["status"] == "solved" and again["plan"] == result.plan, again


@pytest.mark.skipif(not KITCHEN.is_dir(), reason="../shared/fixtures/kautham absent")
def test_an_imported_kautham_scenarios_record_plans_on_its_own(tmp_path: Path) -> None:
    # its models are relative to the imported folder (they did not resolve from the record),
    # and its configured actions carry what they were first planned for (planned_for)
    import_kautham(KITCHEN / "tampconfig_no_pose_right.xml", tmp_path / "imported")
    result = run_scenario(str(tmp_path / "imported" / "tamp.xml"), RunOptions(
        strategy="replan-always", perturbations=[Perturbation.parse("nudge@1")],
        record_dir=tmp_path / "run", max_wall_s=300))
    assert result.outcome == "success" and result.replans["task"] == 1, result.reason
    folder = tmp_path / "run" / "replan-1"
    for robot in read_scene(folder / "scene.xml").robots:
        assert Path(robot.urdf).is_file()
    assert "planned_for=" in (folder / "tamp.xml").read_text()
    again = _planned_again(folder, tmp_path / "again")
    assert again["status"] == "solved" and again["plan"] == result.plan, again
