"""pybullet's own window on the simulation (SimBackend(gui=True), ``tampbt run --gui``), checked
under a private Xvfb server with pictures of its screen. Skips without Xvfb unless
TAMPBT_REQUIRE_BROWSER=1 (CI), where a missing Xvfb is a failure. The checks that need no
display (no display is one clear error; the wall-clock pacing) always run."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import ImageGrab

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.errors import UsageError
from tampbt.motion.trajectory import Trajectory
from tampbt.robot import sim as sim_module
from tampbt.robot.backend import SkillStatus
from tampbt.robot.sim import GUI_SIZE, SimBackend
from tampbt.scenarios import load_scene

SCREEN = f"{GUI_SIZE[0]}x{GUI_SIZE[1]}x24"


@pytest.fixture(scope="module")
def xdisplay() -> Iterator[str]:
    """A private Xvfb server's display (``:N``); the number is the first free one, chosen
    by Xvfb itself (-displayfd), so parallel test runs do not collide."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        if os.environ.get("TAMPBT_REQUIRE_BROWSER") == "1":
            pytest.fail("TAMPBT_REQUIRE_BROWSER=1 but Xvfb is missing (apt-get install xvfb)")
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    read_end, write_end = os.pipe()
    server = subprocess.Popen(
        [xvfb, "-displayfd", str(write_end), "-screen", "0", SCREEN, "-nolisten", "tcp"],
        pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as numbers:
        number = numbers.readline().strip()
    if not number:
        server.kill()
        server.wait()
        pytest.fail("Xvfb did not start")
    try:
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def grab(display: str) -> np.ndarray:
    """The X screen as an RGB array."""
    return np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))


def shows_a_scene(picture: np.ndarray) -> bool:
    """Not Xvfb's empty black screen, not one colour: something is drawn all over."""
    return bool(picture.mean() > 40 and picture.std() > 10)


def grab_until(display: str, wanted: object, bound_s: float = 20.0) -> np.ndarray:
    """Screen pictures until ``wanted(picture)`` holds: the window's thread draws on its own
    time (a bound, not a timing: the test fails only if the window never draws it)."""
    end = time.monotonic() + bound_s
    while True:
        picture = grab(display)
        if wanted(picture) or time.monotonic() > end:  # type: ignore[operator]
            return picture
        time.sleep(0.2)


# --------------------------------------------------------------------------- no display


def test_no_display_is_a_usage_error(monkeypatch: pytest.MonkeyPatch) -> None:
    if not sys.platform.startswith("linux"):
        pytest.skip("only X servers can be missing")
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(UsageError, match="no display: run under xvfb-run or set DISPLAY"):
        SimBackend(load_scene("panda-table"), gui=True)


def test_cli_without_display_fails_before_writing(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DISPLAY", ":1999")  # nothing listens there
    out = tmp_path / "run"
    result = run_cli("run", "rearrange", "--gui", "--record", str(out))
    assert result.returncode == 2
    assert_one_line_error(result, "no display", "DISPLAY=:1999")
    assert not out.exists()  # found out before planning, nothing half-written


# --------------------------------------------------------------------------- pacing


class _Clock:
    """A wall clock under the test's control: the pacing arithmetic without waiting."""

    def __init__(self) -> None:
        self.now = 100.0
        self.slept: list[float] = []

    def perf_counter(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds


def test_pace_keeps_simulated_time_to_the_wall_clock(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock()
    monkeypatch.setattr(sim_module, "_wall_clock", clock.perf_counter)
    monkeypatch.setattr(sim_module, "_sleep", clock.sleep)
    with SimBackend(load_scene("panda-table"), pace=2.0) as sim:
        start = sim.time
        sim.advance(1.0)  # the first frame anchors; then every frame waits its share
        assert sum(clock.slept) == pytest.approx((sim.time - start) / 2.0 - 1 / 30 / 2.0)
        clock.now += 5.0  # planning took 5 s: the simulation is behind ...
        clock.slept.clear()
        sim.advance(0.5)
        # ... and goes on at pace from there, without racing to catch up
        assert sum(clock.slept) == pytest.approx(0.5 / 2.0 - 1 / 30 / 2.0)
    with SimBackend(load_scene("panda-table")) as fast:
        assert fast.pace == 0.0
        clock.slept.clear()
        fast.advance(1.0)
        assert clock.slept == []
    with pytest.raises(ValueError, match="pace"):
        SimBackend(load_scene("panda-table"), pace=-1.0)


# --------------------------------------------------------------------------- the window


def test_window_shows_the_simulation_and_follows_it(xdisplay: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DISPLAY", xdisplay)
    scene = load_scene("bartender")
    assert shows_a_scene(grab(xdisplay)) is False  # Xvfb's empty screen
    with SimBackend(scene, gui=True, pace=0) as shown, SimBackend(scene) as twin:
        before = grab_until(xdisplay, shows_a_scene)
        assert before.shape == (GUI_SIZE[1], GUI_SIZE[0], 3)
        assert shows_a_scene(before), "pybullet's window did not draw the scene"
        # The robot drives and moves its arm, in the window's simulation and in a DIRECT
        # twin: the window changes nothing in the physics.
        names = shown.names
        q0 = shown.configuration()
        q1 = q0.copy()
        q1[0] += 0.6
        q1[4] += 0.5
        drive = Trajectory(names, (tuple(q0), tuple(q1)), (0.0, 1.5))
        for sim in (shown, twin):
            handle = sim.follow_trajectory(drive)
            while handle.state().status is SkillStatus.RUNNING:
                sim.advance(0.05)
            assert handle.state().status is SkillStatus.SUCCEEDED
        assert np.array_equal(shown.configuration(), twin.configuration())
        for label in twin.object_labels:
            a, b = shown.object_pose(label), twin.object_pose(label)
            assert np.array_equal(a.position, b.position), label
            assert np.array_equal(a.quaternion, b.quaternion), label
        assert shown.time == twin.time

        def moved(picture: np.ndarray) -> bool:
            return bool((np.abs(picture.astype(int) - before).sum(axis=2) > 30).mean() > 0.001)

        after = grab_until(xdisplay, moved)
        assert moved(after), "the window did not follow the robot"
        assert shows_a_scene(after)


def test_one_window_per_process(xdisplay: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DISPLAY", xdisplay)
    scene = load_scene("panda-table")
    with SimBackend(scene, gui=True, pace=0), pytest.raises(UsageError,
                                                            match="one GUI client per process"):
        SimBackend(scene, gui=True, pace=0)
    with SimBackend(scene, gui=True) as again:  # closed: a new one opens
        assert again.gui
        assert again.pace == 1.0  # a window is paced to real time unless told otherwise


def test_cli_run_gui_under_xvfb(xdisplay: str, tmp_path: Path) -> None:
    """``tampbt run rearrange --gui`` end to end: the window shows the run while it goes,
    the run succeeds exactly as without a window, and --json's stdout stays clean."""
    env = {**os.environ, "PYTHONHASHSEED": "0", "DISPLAY": xdisplay}
    out = tmp_path / "run"
    command = [sys.executable, "-m", "tampbt", "run", "rearrange", "--gui", "--json",
               "--record", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=env, cwd=REPO)
    seen: np.ndarray | None = None
    while process.poll() is None:  # real time: the run lasts its simulated 13 s
        picture = grab(xdisplay)
        if shows_a_scene(picture):
            seen = picture
        time.sleep(0.5)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0, stderr
    summary = json.loads(stdout)  # nothing but the JSON on stdout
    assert summary["outcome"] == "success"
    assert seen is not None, "no picture of the window during the run"
    direct = run_cli("run", "rearrange", "--json", "--record", str(tmp_path / "direct"))
    plain = json.loads(direct.stdout)
    for key in ("outcome", "sim_time_s", "replans", "unplanned_contacts", "perturbations"):
        assert summary[key] == plain[key], key
