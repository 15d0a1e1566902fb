"""The plan-motion and snapshot commands, and one clear line for each bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tampbt.cli import main
from tampbt.motion.trajectory import Trajectory
from tampbt.scenarios import scene_path

PANDA = scene_path("panda-table").read_text()


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "tampbt", *args], capture_output=True,
                          text=True, timeout=120)


def write(tmp_path: Path, text: str) -> str:
    path = tmp_path / "scene.xml"
    path.write_text(text)
    return str(path)


def one_error_line(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.stderr
    return lines[0]


def test_plan_motion_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan-motion", "panda-table", "--to", "cube_red:top", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    traj = Trajectory.decode(out["encoded"])
    assert traj == Trajectory.from_json(out["trajectory"])
    assert out["target"]["object"] == "cube_red"
    assert traj.joint_names[0] == "panda_joint1"


def test_plan_motion_conf_and_base(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan-motion", "panda-table", "--to", "0.3,0.6,0.2,-1.9,-0.15,2.5,1.3",
                 "--planner", "PRM", "--seed", "3", "--verbose"]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("tj1:")
    assert main(["plan-motion", "bartender", "--to", "drive_to_counter", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["group"] == "base"


def test_snapshot(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "scene.png"
    assert main(["snapshot", "kuka-table", "-o", str(out), "--width", "160",
                 "--height", "120"]) == 0
    image = Image.open(out)
    assert image.size == (160, 120)
    assert len(np.unique(np.asarray(image.convert("RGB")).reshape(-1, 3), axis=0)) > 20  # not a blank picture


def test_urdf_not_found(tmp_path: Path) -> None:
    path = write(tmp_path, PANDA.replace("pybullet_data:table/table.urdf", "furniture/table.urdf"))
    line = one_error_line(run("plan-motion", path))
    assert "URDF not found: furniture/table.urdf" in line
    assert f"{path}:12:" in line


def test_start_in_collision() -> None:
    line = one_error_line(run("plan-motion", "panda-table", "--from",
                              "0,1.5,0,-0.5,0,1.5,0"))
    assert "start configuration is in collision" in line
    assert "panda/panda_hand with table" in line


def test_goal_unreachable() -> None:
    result = run("plan-motion", "panda-table", "--to", "cube_red:top", "--from", "home")
    assert result.returncode == 0
    scene = PANDA.replace('<object label="cube_red" xyz="0.55 -0.15 0.645"',
                          '<object label="cube_red" xyz="1.15 -0.45 0.645"')
    # Beyond the Panda's reach (0.85 m) on the far table corner.
    line = one_error_line(run("plan-motion", write_tmp(scene), "--to", "cube_red:top"))
    assert "unreachable" in line


def write_tmp(text: str) -> str:
    import tempfile

    d = Path(tempfile.mkdtemp())
    return write(d, text)


def test_unknown_planner() -> None:
    line = one_error_line(run("plan-motion", "panda-table", "--planner", "Dijkstra"))
    assert "unknown planner 'Dijkstra'" in line and "RRTConnect" in line


def test_unknown_planner_in_scene(tmp_path: Path) -> None:
    path = write(tmp_path, PANDA.replace('<planner name="RRTConnect"', '<planner name="AStar"'))
    line = one_error_line(run("plan-motion", path))
    assert "unknown planner 'AStar'" in line and ":39:" in line


def test_bad_parameter(tmp_path: Path) -> None:
    path = write(tmp_path, PANDA.replace('<param name="range" value="1.0"/>',
                                         '<param name="rnage" value="1.0"/>'))
    line = one_error_line(run("plan-motion", path))
    assert "no parameter 'rnage'" in line and ":40:" in line
    line = one_error_line(run("plan-motion", "panda-table", "--param", "range=-2"))
    assert "bad value -2.0" in line


def test_malformed_xml(tmp_path: Path) -> None:
    path = write(tmp_path, PANDA.replace('<region name="table_area"', '<region <name="table_area"'))
    line = one_error_line(run("plan-motion", path))
    assert "malformed XML" in line and f"{path}:35:" in line


def test_unknown_element(tmp_path: Path) -> None:
    path = write(tmp_path, PANDA.replace("<region name=\"table_area\"", "<regoin name=\"table_area\""))
    line = one_error_line(run("snapshot", path, "-o", str(tmp_path / "x.png")))
    assert "unknown element <regoin>" in line and ":35:" in line


def test_bad_conf() -> None:
    line = one_error_line(run("plan-motion", "panda-table", "--to", "1,2"))
    assert "needs 7 values" in line


@pytest.mark.parametrize("suffix", ["csv", "json"])
def test_plan_motion_writes_a_readable_trajectory(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"reach.{suffix}"
    result = run("plan-motion", "panda-table", "--to", "cube_red:top", "-o", str(out),
                 "--json")
    assert result.returncode == 0, result.stderr
    encoded = Trajectory.decode(json.loads(result.stdout)["encoded"])
    if suffix == "json":
        written = Trajectory.from_json(out.read_text())
    else:
        lines = out.read_text().splitlines()
        header = lines[0].split(",")
        assert header == ["t", *encoded.joint_names]
        rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
        written = Trajectory.from_arrays(header[1:], rows[:, 1:], rows[:, 0])
    assert written.joint_names == encoded.joint_names
    assert np.allclose(written.array(), encoded.array()) and written.times == encoded.times


def test_plan_motion_output_errors_leave_no_file(tmp_path: Path) -> None:
    line = one_error_line(run("plan-motion", "panda-table", "-o", str(tmp_path / "x.txt")))
    assert ".csv or .json" in line
    line = one_error_line(run("plan-motion", "panda-table", "--to", "cube_red:top", "-o",
                              str(tmp_path / "missing" / "x.csv")))
    assert "cannot write" in line
    assert list(tmp_path.iterdir()) == []
