"""Our own ktmpb configurations for public Kautham problems (examples/kautham/), run end to
end through the CLI: imported, planned and simulated with the goal verified, no unplanned
contact, and every object upright at the end.

The Kautham problems are not in this repository: set TAMPBT_KAUTHAM_ROOT to a checkout of
github.com/iocroblab/kautham (or its demos/ folder); without it these tests skip."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from tampbt.geometry.pose import Pose

ROOT = os.environ.get("TAMPBT_KAUTHAM_ROOT")
EXAMPLES = {
    # configuration, the moved object, what the configuration shows
    "chess/tampconfig_pawn.xml": "pawnB1",  # fixed UR3, Robotiq linkage, lowered, Retractarm
    "ur3e/tampconfig_wood.xml": "wood_piece",  # fixed UR3e, RG6 linkage, lowered
    "tx90/tampconfig_can.xml": "can",  # fixed TX90, Robotiq linkage, Inventor .wrl models
}


def _root() -> Path:
    if not ROOT:
        pytest.skip("set TAMPBT_KAUTHAM_ROOT to a Kautham checkout to run the examples")
    root = Path(ROOT)
    root = root.parent if root.name == "demos" else root
    if not (root / "demos" / "models").is_dir():
        pytest.skip(f"TAMPBT_KAUTHAM_ROOT={ROOT} holds no demos/models")
    return root


@pytest.mark.parametrize("config", sorted(EXAMPLES))
def test_our_configurations_run(config: str, tmp_path: Path) -> None:
    root = _root()
    record = tmp_path / "record"
    done = subprocess.run(
        [sys.executable, "-m", "tampbt", "run", str(REPO / "examples" / "kautham" / config),
         "--search", str(root), "--record", str(record)],
        capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((record / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"]
    assert summary["unplanned_contacts"] == []
    assert list((record / "snapshots").glob("*_end.png"))
    states = [json.loads(line) for line in (record / "states.jsonl").read_text().splitlines()]
    states = [s for s in states if s.get("type") == "state"]
    first, last = states[0]["objects"], states[-1]["objects"]
    label = EXAMPLES[config]
    start, end = (Pose.of(first[label][:3], first[label][3:]),
                  Pose.of(last[label][:3], last[label][3:]))
    # upright: the object's own vertical is where it was (it may turn about it)
    tilt = _tilt(start, end)
    assert tilt < np.radians(5), f"{label} tipped {np.degrees(tilt):.1f} deg"
    assert end.translation_distance(start) > 0.03  # it was moved


def _tilt(start: Pose, end: Pose) -> float:
    """The angle between where the object's frame axes point up at the start and at the
    end (a turn about the vertical is no tilt)."""
    up = (0.0, 0.0, 1.0)
    a = np.asarray(start.inverse().transform_point(up)) - np.asarray(
        start.inverse().transform_point((0.0, 0.0, 0.0)))
    b = np.asarray(end.inverse().transform_point(up)) - np.asarray(
        end.inverse().transform_point((0.0, 0.0, 0.0)))
    cos = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return float(np.arccos(min(1.0, max(-1.0, cos))))
