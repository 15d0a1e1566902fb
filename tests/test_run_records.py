"""Run records: each task replanning's folder can be planned again on its own (issue 12,
item 5), and the `<start>` element that makes it possible."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = TASKS / "bartender_tamp.xml"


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
