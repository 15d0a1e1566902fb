"""Bad inputs that used to get through (issue 12, item 4): each is refused with one clear line
naming the file and line, or handled as the user expects, through the public CLI and API."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.errors import InputError, PlanningError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import parse_scene

SCENARIOS = REPO / "src" / "tampbt" / "scenarios"
PANDA_TABLE = (SCENARIOS / "panda_table.xml").read_text()


def _rearrange(folder: Path, scene_text: str = PANDA_TABLE) -> Path:
    """The built-in rearrangement, copied into ``folder`` with its own scene file."""
    for name in ("rearrange_domain.pddl", "rearrange_problem.pddl"):
        (folder / name).write_text((SCENARIOS / "tasks" / name).read_text())
    (folder / "scene.xml").write_text(scene_text)
    config = (SCENARIOS / "tasks" / "rearrange_tamp.xml").read_text()
    config = config.replace('scene="panda-table"', 'scene="scene.xml"')
    (folder / "tamp.xml").write_text(config)
    return folder / "tamp.xml"


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


# --------------------------------------------------------------- absurd but finite numbers


def test_object_far_away_is_an_error_not_a_picture_without_it(tmp_path: Path) -> None:
    text = PANDA_TABLE.replace('<object label="cube_red" xyz="0.55 -0.15 0.645"',
                               '<object label="cube_red" xyz="1e308 -0.15 0.645"')
    scene = tmp_path / "scene.xml"
    scene.write_text(text)
    png = tmp_path / "shot.png"
    line = _line_of(text, "1e308")
    assert_one_line_error(run_cli("snapshot", str(scene), "-o", str(png)),
                          f"{scene}:{line}:", "'xyz'", "1e+308", "1000")
    assert not png.exists()


def test_robot_far_up_fails_at_once_naming_the_scene_line(tmp_path: Path) -> None:
    text = PANDA_TABLE.replace('xyz="0 0 0.625"', 'xyz="0 0 1e308"', 1)
    config = _rearrange(tmp_path, text)
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), timeout=60)
    assert_one_line_error(result, f"{tmp_path / 'scene.xml'}:{_line_of(text, '1e308')}:")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("old", "new", "needle"), [
    ('<box size="0.04 0.04 0.04" rgba="0.85', '<box size="0.04 1e5 0.04" rgba="0.85', "'size'"),
    ('<cylinder radius="0.025"', '<cylinder radius="500"', "'radius'"),
    ('<cylinder radius="0.025" length="0.08"', '<cylinder radius="0.025" length="0"', "'length'"),
    ('<region name="table_area" xyz="0.55 0 0.645" size="0.4 0.6 0.04"/>',
     '<region name="table_area" xyz="0.55 0 0.645" size="0.4 600 0.04"/>', "'size'"),
    ('<home values="0 -0.785 0', '<home values="1e9 -0.785 0', "'values'"),
    ('mass="0.05"', 'mass="1e12"', "'mass'"),
    ('time_limit="5"', 'time_limit="1e20"', "'time_limit'"),
    ('resolution="0.02"', 'resolution="1e6"', "'resolution'"),
    ('<param name="range" value="1.0"/>', '<param name="range" value="1e300"/>', "'value'"),
    ('<box size="0.30 0.20 0.02" xyz="0 0 0.20"', '<box size="0.30 0.20 0.02" xyz="0 0 -2e3"',
     "'xyz'"),
])
def test_scene_numbers_are_bounded(old: str, new: str, needle: str) -> None:
    assert old in PANDA_TABLE
    text = PANDA_TABLE.replace(old, new, 1)
    with pytest.raises(InputError) as info:
        parse_scene(text, "scene.xml", SCENARIOS)
    assert info.value.file == "scene.xml"
    changed = next(i for i, (a, b) in enumerate(zip(PANDA_TABLE.splitlines(),
                                                    text.splitlines(), strict=True), 1) if a != b)
    assert info.value.line == changed
    assert needle in info.value.message


def test_mobile_base_numbers_are_bounded() -> None:
    text = (SCENARIOS / "bartender.xml").read_text()
    start = text.index("<mobile_base")
    end = text.index(">", start)
    tag = text[start:end]
    assert ' home="' in tag
    bad = tag.split(' home="')[0] + ' home="5000 0 0"'
    rest = tag.split(' home="')[1].split('"', 1)[1]
    text = text[:start] + bad + rest + text[end:]
    with pytest.raises(InputError) as info:
        parse_scene(text, "bar.xml", SCENARIOS)
    assert "'home'" in info.value.message and info.value.line == _line_of(text, "<mobile_base")


def test_limits_are_documented() -> None:
    doc = (REPO / "docs" / "scene.md").read_text()
    assert "## Limits" in doc and "1000 m" in doc and "100 m" in doc


def test_ik_refuses_absurd_and_unreachable_targets_at_once() -> None:
    from tampbt.geometry.ik import solve_ik
    from tampbt.geometry.scene import load_scene
    from tampbt.geometry.world import CollisionWorld

    with CollisionWorld(load_scene("panda-table")) as world:
        home = world.configuration()
        for position in ((0.0, 0.0, 1e308), (float("nan"), 0.0, 0.0)):
            with pytest.raises(PlanningError, match="unreachable"):
                solve_ik(world, Pose(position))
        with pytest.raises(PlanningError, match="reaches at most 1"):
            solve_ik(world, Pose((0.0, 0.0, 50.0), (1.0, 0.0, 0.0, 0.0)))
        assert np.allclose(world.configuration(), home)
        # a target within reach still solves (the fast refusal does not over-reach)
        cube = world.object_pose("cube_red") @ load_scene("panda-table").object(
            "cube_red").grasp("top").pose
        q = solve_ik(world, cube)
        assert world.end_effector_pose(q).translation_distance(cube) < 2e-3


# --------------------------------------------------------------------------- Ctrl-C


def _interrupt(args: list[str], wait_for: str, cwd: Path) -> tuple[int, str, float]:
    """Start ``tampbt ARGS``, send SIGINT once ``wait_for`` is on stderr (plus 1 s); return
    the exit code, stderr and the seconds from the signal to the exit."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen([sys.executable, "-m", "tampbt", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    seen = ""
    while wait_for not in seen:
        line = proc.stderr.readline()
        assert line, f"ended before {wait_for!r}: {seen}"
        seen += line
    time.sleep(1.0)
    assert proc.poll() is None, "the command must still be working when interrupted"
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, rest = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError("still running 30 s after SIGINT") from None
    return proc.returncode, seen + rest, time.monotonic() - sent


def _assert_interrupted(code: int, stderr: str, seconds: float) -> None:
    assert code == 130, stderr
    assert "Traceback" not in stderr, stderr
    assert stderr.rstrip().splitlines()[-1] == "interrupted"
    # The work left would take a minute; "promptly" is generous to a loaded machine.
    assert seconds < 15, seconds


def test_ctrl_c_during_motion_planning_of_tamp_plan(tmp_path: Path) -> None:
    # An optimizing planner that uses its whole (long) time limit on every motion.
    scene = PANDA_TABLE.replace('<planner name="RRTConnect" time_limit="5"',
                                '<planner name="RRTstar" optimize="true" time_limit="120"')
    config = _rearrange(tmp_path, scene)
    code, stderr, seconds = _interrupt(["plan", str(config), "-o", str(tmp_path / "out")],
                                       "planning motions", tmp_path)
    _assert_interrupted(code, stderr, seconds)
    assert not (tmp_path / "out" / "main.xml").exists()


def test_ctrl_c_during_task_planning_stops_the_planner_too(tmp_path: Path) -> None:
    from tampbt.task.examples import blocksworld, write_example

    domain, problem = write_example(blocksworld(60), tmp_path, "bw")
    code, stderr, seconds = _interrupt(
        ["plan-task", str(domain), str(problem), "--planner", "pyperplan", "--timeout", "300"],
        "", tmp_path)
    _assert_interrupted(code, stderr, seconds)
    # the planner's own process (its own session) was killed, not left running orphaned
    time.sleep(0.5)
    listing = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout
    assert str(problem) not in listing
