"""The browser view draws a region given on an object (``<region on>``) on that object as it
is now, in the live page and in replays, on the tower scene (three blocks; on_block_X sits
5 cm over block_X's origin). No browser: the poses the page sends are read off its handles.
"""

from __future__ import annotations

import json
import math
import socket
from pathlib import Path

import numpy as np
import pytest

from tampbt.execution.record import FORMAT_VERSION, STATES_FILE
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene import Scene
from tampbt.scenarios import load_scene, scene_path
from tampbt.view.page import Frame, moving_region_poses, start_server, stop_server
from tampbt.view.replay import ReplayView, load_recording

TOP = 0.05  # the tower scene's regions: the block's origin + 0.05 in its upright frame


@pytest.fixture(scope="module")
def tower() -> Scene:
    return load_scene("tower-table")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _yaw_of(pose: Pose) -> float:
    x, y, z, w = pose.quaternion
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _poses(tower: Scene) -> dict[str, Pose]:
    return {o.label: o.pose for o in tower.objects}


def test_regions_on_blocks_follow_moves_yaw_and_stacking_but_not_tilt(tower: Scene) -> None:
    # at the scene's poses: where they were declared; fixed regions are not listed
    at_start = moving_region_poses(tower, _poses(tower))
    assert set(at_start) == {"on_block_a", "on_block_b", "on_block_c"}
    for name, pose in at_start.items():
        assert np.allclose(pose.position, tower.region(name).pose.position)
    # block_a carried to the tower base and turned, block_b stacked on it and tilted (its
    # region stays level), block_c removed (its region stays where it was declared)
    poses = _poses(tower)
    poses["block_a"] = Pose.planar(0.47, -0.14, 0.6, 0.65)
    tilt = Pose.of((0.0, 0.0, 0.0), (math.sin(0.1), 0.0, 0.0, math.cos(0.1)))  # 11.5 deg roll
    poses["block_b"] = Pose.planar(0.47, -0.14, -0.4, 0.70) @ tilt
    del poses["block_c"]
    moved = moving_region_poses(tower, poses)
    assert np.allclose(moved["on_block_a"].position, (0.47, -0.14, 0.65 + TOP))
    assert _yaw_of(moved["on_block_a"]) == pytest.approx(0.6)
    assert np.allclose(moved["on_block_b"].position, (0.47, -0.14, 0.70 + TOP))
    assert _yaw_of(moved["on_block_b"]) == pytest.approx(-0.4)
    x, y, _, _ = moved["on_block_b"].quaternion
    assert abs(x) < 1e-9 and abs(y) < 1e-9  # level: no roll or pitch from the tilted block
    assert np.allclose(moved["on_block_c"].position, tower.region("on_block_c").pose.position)
    # the stacked block sits in the region of the block below it
    assert region_at(tower.region("on_block_a"), poses).contains(poses["block_b"].position)


def test_replay_and_live_page_draw_regions_on_their_blocks(tmp_path: Path,
                                                           tower: Scene) -> None:
    """A two-state recording of the tower scene (block_b stacked on block_a at the tower
    base at t=1): the replay at 1 and back at 0 draws on_block_a/on_block_b on the
    blocks; the live view's frames (RunPage.show) move them the same way."""
    start = {o.label: [*o.pose.position, *o.pose.quaternion] for o in tower.objects}
    stacked = dict(start, block_a=[0.47, -0.14, 0.65, 0, 0, 0, 1],
                   block_b=[0.47, -0.14, 0.70, 0, 0, 0, 1])
    # the tower scene without its table: turning the table's textured mesh into glTF takes
    # seconds and the regions do not need it
    scene_file = tmp_path / "tower_table.xml"
    text = scene_path("tower-table").read_text()
    table = next(line for line in text.splitlines() if '<obstacle name="table"' in line)
    scene_file.write_text(text.replace(table, ""))
    names = list(tower.robot.configuration_names)
    home = list(tower.robot.home_configuration)
    lines = [{"type": "header", "version": FORMAT_VERSION, "scene": str(scene_file),
              "names": names, "fingers": [], "objects": list(start), "steps": []}]
    lines += [{"type": "state", "t": t, "q": home, "fingers": [], "base": None,
               "objects": objects, "held": None, "step": None, "segment": 0}
              for t, objects in ((0.0, start), (1.0, stacked))]
    (tmp_path / STATES_FILE).write_text("".join(json.dumps(r) + "\n" for r in lines))
    server = start_server(_free_port())
    view = None
    try:
        view = ReplayView(server, load_recording(tmp_path), at=1.0)
        regions = view.page.regions
        assert np.allclose(regions["on_block_a"].position, (0.47, -0.14, 0.65 + TOP))
        assert np.allclose(regions["on_block_b"].position, (0.47, -0.14, 0.70 + TOP))
        view.show(0.0)
        assert np.allclose(regions["on_block_b"].position,
                           tower.region("on_block_b").pose.position)
        # a live frame (the backend's poses): block_a turned by 0.3 rad at the base
        table_area = np.array(regions["table_area"].position)
        poses = _poses(tower)
        poses["block_a"] = Pose.planar(0.47, -0.14, 0.3, 0.65)
        view.page.show(Frame(5.0, {}, None, poses))
        assert np.allclose(regions["on_block_a"].position, (0.47, -0.14, 0.65 + TOP))
        w, _, _, z = regions["on_block_a"].wxyz
        assert 2 * math.atan2(z, w) == pytest.approx(0.3)
        assert np.allclose(regions["table_area"].position, table_area)  # fixed regions stay
    finally:
        if view is not None:
            view.close()
        stop_server(server)
