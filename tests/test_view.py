"""The browser view: `tampbt run --view` (live page, perturbation buttons), the state
recording every run writes (states.jsonl), `tampbt view RUN_DIR` replays and their
headless screenshots, the forward kinematics of the drawn paths, the tree diagram.

The browser tests need Debian's chromium and chromium-driver (CI installs them) and skip
cleanly without them.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.errors import TampbtError
from tampbt.execution.perturb import Perturbation
from tampbt.execution.record import PATH_SAMPLES, STATES_FILE
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.geometry.world import CollisionWorld
from tampbt.scenarios import load_scene
from tampbt.view.diagram import NodeRow, diagram_dot, render_svg
from tampbt.view.kinematics import UrdfKinematics, resolve_mesh_path, robot_model
from tampbt.view.page import PANEL_PX, camera_eye
from tampbt.view.replay import load_recording

TASKS = REPO / "src" / "tampbt" / "scenarios" / "tasks"
REARRANGE = str(TASKS / "rearrange_tamp.xml")  # fixed Panda, two picks, 13 s simulated
BARTENDER = str(TASKS / "bartender_tamp.xml")  # mobile Panda, two picks, 32 s simulated

_NO_BROWSER = "needs Debian's chromium and chromium-driver (apt-get install chromium " \
    "chromium-driver)"


def needs_browser(test):  # type: ignore[no-untyped-def]
    """Skip without Chromium; fail instead under TAMPBT_REQUIRE_BROWSER=1 (CI)."""
    if shutil.which("chromium") and shutil.which("chromedriver"):
        return test
    if os.environ.get("TAMPBT_REQUIRE_BROWSER") == "1":
        def missing(*_args: object, **_kwargs: object) -> None:
            pytest.fail("TAMPBT_REQUIRE_BROWSER=1 but " + _NO_BROWSER)
        missing.__name__ = test.__name__
        return missing
    return pytest.mark.skip(reason=_NO_BROWSER)(test)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _pixels(png: bytes | Path) -> np.ndarray:
    from PIL import Image

    source = io.BytesIO(png) if isinstance(png, bytes) else png
    return np.asarray(Image.open(source).convert("RGB"), dtype=np.int16)


def _scene_part(image: np.ndarray) -> np.ndarray:
    """The 3D view: the page left of the column of panels."""
    return image[:, : image.shape[1] - PANEL_PX - 10]


def _changed(a: np.ndarray, b: np.ndarray, threshold: int = 40) -> int:
    return int((np.abs(a - b).sum(axis=2) > threshold).sum())


# --------------------------------------------------------------------------- kinematics


def test_package_mesh_paths_resolve_next_to_the_urdf(tmp_path: Path) -> None:
    (tmp_path / "robot" / "meshes").mkdir(parents=True)
    mesh = tmp_path / "robot" / "meshes" / "link.obj"
    mesh.write_text("")
    urdf_dir = tmp_path / "robot"
    # pybullet_data's style (package:// then a path from the URDF's folder) and ROS's
    # (package://PKG/...) both land on the file
    assert resolve_mesh_path("package://meshes/link.obj", urdf_dir) == str(mesh)
    assert resolve_mesh_path("package://robot/meshes/link.obj", urdf_dir) == str(mesh)
    assert resolve_mesh_path("meshes/link.obj", urdf_dir) == str(mesh)
    assert resolve_mesh_path(f"file://{mesh}", urdf_dir) == str(mesh)


@pytest.mark.parametrize("scene_name", ["bartender", "panda-table", "xarm-table",
                                        "kuka-gripper"])
def test_forward_kinematics_matches_pybullet(scene_name: str) -> None:
    """The view's kinematics (yourdfpy for a URDF, its own pybullet client for kuka-gripper's
    SDF) put the end effector where the collision world does."""
    scene = load_scene(scene_name)
    model = robot_model(scene.robot)
    rng = np.random.default_rng(0)
    with CollisionWorld(scene) as world:
        names = world.names
        for _ in range(5):
            q = np.array(scene.robot.home_configuration, dtype=float)
            q += rng.uniform(-0.4, 0.4, size=len(q))
            values = dict(zip(names, q, strict=True))
            base = tuple(q[:3]) if scene.robot.mobile_base else None
            ours = model.link_position(scene.robot.end_effector, values, base)
            theirs = np.array(world.end_effector_pose(q).position)
            assert np.allclose(ours, theirs, atol=1e-6), (ours, theirs)


def test_an_sdf_robot_is_drawn_from_pybullet_and_an_unreadable_one_said_not_drawn(
        tmp_path: Path) -> None:
    """kuka-gripper's robot is an SDF file (yourdfpy reads URDF only): the page draws it
    from what pybullet reads, its links following the joints; a robot file nothing reads
    leaves the page up without the robot, saying so (a run is never stopped by its view)."""
    from dataclasses import replace

    import pybullet_data

    from tampbt.geometry.pose import Pose
    from tampbt.geometry.scene import Body
    from tampbt.view.page import Frame, RunPage, start_server, stop_server

    # the table left out (turning its textured mesh into glTF takes seconds); an SDF
    # obstacle instead: pybullet_data's WSG-50 gripper, drawn at its joints' zero
    gripper = Path(pybullet_data.getDataPath()) / "gripper" / "wsg50_one_motor_gripper_new.sdf"
    scene = load_scene("kuka-gripper")
    scene = replace(scene, obstacles=(Body("wsg50", Pose.of((0.5, 0.3, 0.7)), str(gripper)),))
    server = start_server(_free_port())
    try:
        page = RunPage(server, scene, "kuka")
        assert page.urdf is None and page.bullet is not None and page.note == ""
        assert len(page._links) == 15  # the base link and 14 more
        # its 9 links' frames, posed, and its 10 visuals (7 meshes, 3 boxes) in them
        handle = server.scene.get_handle_by_name
        assert all(handle(f"/obstacles/wsg50/link_{i}") is not None for i in range(9))
        assert handle("/obstacles/wsg50/link_1/visual_0") is not None  # WSG50_110.stl
        assert handle("/obstacles/wsg50/link_8/visual_9") is not None  # a finger tip
        tip = page._links[6]  # lbr_iiwa_link_7, the end effector
        home = dict(zip(scene.robot.joints, scene.robot.home, strict=True))
        page.show(Frame(0.0, home, None, {}))
        at_home = np.array(tip.position)
        page.show(Frame(1.0, {**home, "J0": 1.0}, None, {}))
        turned = np.array(tip.position)
        # J0 turns the arm about the base's vertical axis: same height, 1 rad round it
        assert turned[2] == pytest.approx(at_home[2], abs=1e-6)
        a, b = at_home[:2], turned[:2]
        angle = np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b)
        assert angle == pytest.approx(1.0, abs=1e-6)
        broken = tmp_path / "broken.sdf"
        broken.write_text("<sdf version='1.6'></sdf>\n")
        unreadable = replace(scene, robots=(replace(scene.robot, urdf=str(broken)),))
        page = RunPage(server, unreadable, "broken")
        assert page.urdf is None and page.bullet is None
        assert page.note == "robot not drawn: broken.sdf holds 0 models"
    finally:
        stop_server(server)


def test_camera_eye_is_pybullet_yaw_pitch_camera() -> None:
    import pybullet

    view = np.array(pybullet.computeViewMatrixFromYawPitchRoll(
        [0.0, 0.0, 0.4], 5.2, -110, -38, 0, 2)).reshape(4, 4).T
    eye = -view[:3, :3].T @ view[:3, 3]
    assert np.allclose(camera_eye(-110, -38, 5.2, (0.0, 0.0, 0.4)), eye, atol=1e-5)


# --------------------------------------------------------------------------- diagram


def test_diagram_opens_only_the_running_step() -> None:
    rows = [NodeRow(1, None, "→ plan", "box", "plan"),
            NodeRow(2, 1, "PICK1", "box3d", "PICK1"), NodeRow(3, 2, "reach", "box", "reach"),
            NodeRow(4, 1, "PLACE2", "box3d", "PLACE2"), NodeRow(5, 4, "put", "box", "put")]
    dot = diagram_dot(rows, {2: "SUCCESS", 4: "RUNNING", 5: "RUNNING"},
                      collapsed=["PICK1", "PLACE2"], focus="PLACE2")
    assert "n4 -> n5" in dot and "n2 -> n3" not in dot and "n3 [" not in dot
    assert 'n4 [label="PLACE2", shape=box3d, fillcolor="#ffd966", penwidth=2.5]' in dot
    assert 'n2 [label="PICK1", shape=box3d, fillcolor="#93c47d"]' in dot
    svg = render_svg(dot)
    assert svg.startswith('<svg width="100%"') and "PLACE2" in svg


# --------------------------------------------------------------------------- recording


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """A rearrangement run nudged at 1 s (a ReplanMotion), recorded."""
    folder = tmp_path_factory.mktemp("run")
    result = run_scenario(REARRANGE, RunOptions(
        perturbations=[Perturbation.parse("nudge@1")], record_dir=folder, seed=0,
        max_wall_s=120))
    assert result.outcome == "success", result.reason
    return folder, result.to_json()


def test_every_run_records_states_for_replay(recorded: tuple[Path, dict]) -> None:
    folder, summary = recorded
    lines = [json.loads(line) for line in (folder / STATES_FILE).read_text().splitlines()]
    header = lines[0]
    assert header["type"] == "header" and header["version"] == 1
    assert header["names"] == [f"panda_joint{i}" for i in range(1, 8)]
    assert Path(header["scene"]).is_file()
    states = [r for r in lines if r["type"] == "state"]
    times = np.array([s["t"] for s in states])
    assert abs(times[-1] - summary["sim_time_s"]) < 0.051  # the last tick is recorded
    gaps = np.diff(times)
    assert np.all(gaps > 0) and np.all(gaps <= 0.1 + 1e-6)  # every 0.1 s (ticks of 0.05)
    assert all(len(s["q"]) == 7 and len(s["fingers"]) == 2 for s in states)
    # a tree per trace segment (the first tree, the one ReplanMotion edited)
    trees = [r for r in lines if r["type"] == "tree"]
    assert [t["segment"] for t in trees] == [1, 2]
    assert (folder / "trace-2.jsonl").is_file() and not (folder / "trace-3.jsonl").exists()
    assert states[0]["segment"] == 0  # the world at the start, before the first tree
    assert {s["segment"] for s in states[1:]} == {1, 2}
    # the events are those of summary.json
    events = [{k: r[k] for k in ("t", "kind", "message")} for r in lines
              if r["type"] == "event"]
    assert events == summary["events"]
    # a path per step of the plan, once more for the replanned pick
    paths = [r for r in lines if r["type"] == "path"]
    assert [p["step"] for p in paths] == [1, 1, 2, 3, 4]
    assert all(0 < len(p["samples"]) <= PATH_SAMPLES * 4 for p in paths)
    # the cube held in the middle of the pick-and-place is recorded as held
    assert {s["held"] for s in states} == {None, "cube_red", "cube_blue"}


def test_recording_replays_world_path_and_tree_statuses(recorded: tuple[Path, dict]) -> None:
    folder, summary = recorded
    rec = load_recording(folder)
    assert rec.end == pytest.approx(summary["sim_time_s"], abs=0.051)
    # mid PLACE2: the red cube is held, PLACE2 runs, its path ends over the shelf
    placing = next(s for s in rec.states if s["node"] == "PLACE2")
    t = placing["t"] + 0.5
    frame = rec.frame_at(t)
    assert frame.held == "cube_red" and frame.step.startswith("PLACE2")
    tree, statuses, focus = rec.statuses_at(t)
    assert tree is not None and focus == "PLACE2"
    running = {row.name for row in tree.rows if statuses.get(row.uid) == "RUNNING"}
    assert {"PLACE2", "task_level_behavior"} <= running
    assert not {"PICK1", "PICK3"} & running
    # the path is the end effector's: it starts where the hand was when PLACE2 began
    points = rec.path_at(t)
    assert points is not None and points.shape[1] == 3 and len(points) > 10
    start = rec.state_at(next(p["t"] for p in rec.paths if p["step"] == 2))
    model = UrdfKinematics(rec.scene.robot)
    hand = model.link_position(rec.scene.robot.end_effector,
                               dict(zip(rec.names, start["q"], strict=True)), None)
    assert np.linalg.norm(points[0] - hand) < 0.02
    # the events shown at a time are those up to it
    assert [e["kind"] for e in rec.events_until(1.0)] == ["perturbation"]
    assert "replan_motion" in [e["kind"] for e in rec.events_until(rec.end)]
    dot = rec.diagram_at(t)
    assert dot is not None and "#ffd966" in dot  # running nodes are drawn yellow


def _nested(inner: st.SearchStrategy) -> st.SearchStrategy:
    return st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner,
                                                         max_size=3)


_JSON = st.recursive(st.none() | st.booleans() | st.integers(-10**6, 10**6)
                     | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=8),
                     _nested, max_leaves=8)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_damaged_recordings_are_input_errors_or_replay(recorded: tuple[Path, dict],
                                                      data: st.DataObject) -> None:
    """Any one damaged line of states.jsonl: load_recording raises a TampbtError naming
    the line, or the recording replays at every time without another exception."""
    lines = (recorded[0] / STATES_FILE).read_text().splitlines()
    n = data.draw(st.integers(0, len(lines) - 1), label="line")
    how = data.draw(st.sampled_from(["cut", "value", "drop"]), label="how")
    if how == "cut":
        lines[n] = lines[n][: data.draw(st.integers(0, max(len(lines[n]) - 1, 0)))]
    else:
        record = json.loads(lines[n])
        key = data.draw(st.sampled_from(sorted(record)), label="key")
        if how == "value":
            record[key] = data.draw(_JSON, label="value")
        else:
            del record[key]
        lines[n] = json.dumps(record)
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / STATES_FILE).write_text("\n".join(lines) + "\n")
        try:
            rec = load_recording(folder)
        except TampbtError as error:
            assert error.line is None or 1 <= error.line <= len(lines)
            return
        for t in np.linspace(0, rec.end, 7):
            rec.frame_at(float(t))
            rec.diagram_at(float(t))
            rec.path_at(float(t))
            rec.events_until(float(t))


# --------------------------------------------------------------------------- CLI errors


def test_view_bad_run_folders_are_one_line_errors(tmp_path: Path,
                                                  recorded: tuple[Path, dict]) -> None:
    assert_one_line_error(run_cli("view", str(tmp_path / "nope"), timeout=60),
                          "no run folder", "--record")
    assert_one_line_error(run_cli("view", str(tmp_path), timeout=60), "no states.jsonl")
    damaged = tmp_path / "damaged"
    shutil.copytree(recorded[0], damaged)
    lines = (damaged / STATES_FILE).read_text().splitlines()
    lines[3] = lines[3][: len(lines[3]) // 2]
    (damaged / STATES_FILE).write_text("\n".join(lines) + "\n")
    assert_one_line_error(run_cli("view", str(damaged), timeout=60),
                          f"{STATES_FILE}:4:", "not a states.jsonl record")
    end = load_recording(recorded[0]).end
    error = assert_one_line_error(run_cli("view", str(recorded[0]), "--screenshot",
                                          str(tmp_path / "x.png"), "--at", "999", timeout=60),
                                  "after the end of the run")
    assert f"{end:.2f}" in error
    assert not (tmp_path / "x.png").exists()
    assert_one_line_error(run_cli("view", str(recorded[0]), "--size", "big", timeout=60),
                          "not a size like 1280x800")


def test_view_port_in_use_is_one_line_error(recorded: tuple[Path, dict]) -> None:
    with socket.socket() as busy:
        busy.bind(("0.0.0.0", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert_one_line_error(run_cli("view", str(recorded[0]), "--port", str(port),
                                      timeout=60), f"port {port}", "another port")
        assert_one_line_error(run_cli("run", REARRANGE, "--view", str(port),
                                      "--record", str(recorded[0].parent / "busy"),
                                      timeout=60), f"port {port}")


# --------------------------------------------------------------------------- browser


@needs_browser
def test_replay_screenshot_shows_the_run_at_the_time_asked(
        tmp_path: Path, recorded: tuple[Path, dict]) -> None:
    folder = recorded[0]
    early, late = tmp_path / "early.png", tmp_path / "late.png"
    for out, at in ((early, "0.5"), (late, "4.0")):
        result = run_cli("view", str(folder), "--screenshot", str(out), "--at", at,
                         "--size", "960x600", timeout=150)
        assert result.returncode == 0, result.stderr
        assert f"wrote {out}" in result.stdout
    a, b = _pixels(early), _pixels(late)
    assert a.shape == (600, 960, 3)
    for image in (a, b):  # not blank: many colours in the 3D view
        colours = np.unique(_scene_part(image).reshape(-1, 3), axis=0)
        assert len(colours) > 200
    # at 4.0 s the arm is placing the red cube, at 0.5 s it reaches for it: it moved
    assert _changed(_scene_part(a), _scene_part(b)) > 2000


def _drawn(driver, limit_s: float = 60.0) -> np.ndarray:  # type: ignore[no-untyped-def]
    """A screenshot once the 3D view is drawn (many colours)."""
    deadline = time.monotonic() + limit_s
    while True:
        picture = _pixels(driver.get_screenshot_as_png())
        if len(np.unique(_scene_part(picture).reshape(-1, 3), axis=0)) > 200 or \
                time.monotonic() > deadline:
            return picture
        time.sleep(0.2)


def _until_changed(driver, before: np.ndarray, pixels: int,  # type: ignore[no-untyped-def]
                   limit_s: float = 60.0) -> np.ndarray:
    """A screenshot once more than ``pixels`` of the 3D view differ from ``before``."""
    deadline = time.monotonic() + limit_s
    while True:
        picture = _pixels(driver.get_screenshot_as_png())
        if _changed(_scene_part(before), _scene_part(picture)) > pixels or \
                time.monotonic() > deadline:
            return picture
        time.sleep(0.2)


@needs_browser
def test_live_page_nudge_button_is_applied_and_replanned(tmp_path: Path) -> None:
    """The Must-show test: the run's page in headless Chromium, the nudge button clicked,
    the run records the nudge and a ReplanMotion; the page shows the robot.

    The bartender: a nudge clicked any time before the juice is picked (about 17 s into
    the run) is one the run must replan for, so a slow browser still clicks in time."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    from tampbt.view.screenshot import open_page

    port = _free_port()
    record = tmp_path / "run"
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "tampbt", "run", BARTENDER, "--view", str(port),
         "--record", str(record)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, env=env, cwd=REPO)
    try:
        assert proc.stdout is not None
        lines = []
        while not any("view: http://localhost" in line for line in lines):
            line = proc.stdout.readline()
            assert line, "".join(lines)  # the run ended before serving the page
            lines.append(line)
        with open_page(f"http://localhost:{port}", width=960, height=600) as driver:
            button = WebDriverWait(driver, 60).until(lambda d: d.find_element(
                By.XPATH, "//button[normalize-space()='nudge']"))
            button.click()
            # the robot on the page: hiding it changes the 3D view (polled: a loaded
            # machine draws late; the bound only ends a hang)
            shown = _drawn(driver)
            toggle = driver.find_element(
                By.XPATH, "//*[normalize-space()='show robot']/following::input[1]")
            toggle.click()
            hidden = _until_changed(driver, shown, 3000)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, "".join(lines) + out
    summary = json.loads((record / "summary.json").read_text())
    nudges = [p for p in summary["perturbations"] if p["kind"] == "nudge"]
    assert len(nudges) == 1 and nudges[0]["applied"], summary["perturbations"]
    assert summary["replans"]["motion"] >= 1
    assert any(e["kind"] == "replan_motion" for e in summary["events"])
    # the page is drawn (many colours) and the robot is in it
    colours = np.unique(_scene_part(shown).reshape(-1, 3), axis=0)
    assert len(colours) > 200
    assert _changed(_scene_part(shown), _scene_part(hidden)) > 3000


def test_a_header_whose_finger_names_are_not_names(recorded: tuple[Path, dict]) -> None:
    # found by the property test above: a finger name that is a list broke every frame
    lines = (recorded[0] / STATES_FILE).read_text().splitlines()
    header = json.loads(lines[0])
    header["fingers"] = [["panda_finger_joint1"]]
    lines[0] = json.dumps(header)
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / STATES_FILE).write_text("\n".join(lines) + "\n")
        with pytest.raises(TampbtError) as err:
            load_recording(folder)
    assert err.value.line == 1 and "fingers must be a list of joint names" in str(err.value)
