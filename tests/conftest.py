"""Shared test fixtures: where ../shared is, the CLI runner, example PDDL files."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

REPO = Path(__file__).resolve().parents[1]

# Property tests draw the same examples on every run and machine (no example database
# carried between runs): a run's outcome does not depend on which random cases it met.
settings.register_profile("tampbt", derandomize=True, database=None)
settings.load_profile("tampbt")
SHARED = REPO.parent / "shared"
KAUTHAM = SHARED / "fixtures" / "kautham"


# Files that hold machine-wide resources (the CI's ROS master on 11311, network
# namespaces, a Ray cluster, browsers and X servers, Ctrl-C timing, worker pools of their
# own): under pytest-xdist (`make test` runs `-n 2 --dist loadgroup`) they run one
# after another on one worker while the other workers take the rest.
ONE_AT_A_TIME = {"test_ros.py", "test_ros_control.py", "test_campaign_ray.py",
                 "test_campaign.py", "test_view.py", "test_screenshot.py", "test_gui.py",
                 "test_groot2.py", "test_hardening_inputs.py"}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.name in ONE_AT_A_TIME:
            item.add_marker(pytest.mark.xdist_group("one-at-a-time"))


@pytest.fixture
def bullet() -> Iterator[int]:
    """A pybullet DIRECT client of the test's own, disconnected after it."""
    import pybullet as p

    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


@pytest.fixture(autouse=True)
def _seed_everything() -> None:
    random.seed(0)
    np.random.seed(0)


def run_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run ``tampbt ARGS...`` in a fresh process, as a user would."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.run(
        [sys.executable, "-m", "tampbt", *args],
        capture_output=True, text=True, timeout=timeout, env=env, cwd=REPO,
    )


def assert_one_line_error(result: subprocess.CompletedProcess[str], *needles: str) -> str:
    """A user error: non-zero exit, no traceback, one ``error:`` line naming the problem."""
    assert result.returncode != 0, result.stdout
    assert "Traceback" not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


# ------------------------------------------------------------------ real BehaviorTree.CPP

def btcpp_dir() -> Path:
    """Where tools/btcpp_check/build.sh builds BehaviorTree.CPP 4.8.2 (the script's
    defaults: $TAMPBT_BTCPP_DIR, else $XDG_CACHE_HOME/tampbt/btcpp-4.8.2)."""
    if os.environ.get("TAMPBT_BTCPP_DIR"):
        return Path(os.environ["TAMPBT_BTCPP_DIR"])
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "tampbt" / "btcpp-4.8.2"


def btcpp_harness() -> Path:
    """The tools/btcpp_check harness binary, brought up to date with harness.cpp by build.sh
    (quick when the library is built; the library itself is never built from the tests).
    Skips when the library is not built, fails instead under TAMPBT_REQUIRE_BTCPP=1 (CI)."""
    library = btcpp_dir() / "build" / "libbehaviortree_cpp.so"
    if not library.is_file():
        reason = (f"BehaviorTree.CPP 4.8.2 is not built ({library} missing): run "
                  "tools/btcpp_check/build.sh (a few minutes) to check trees in the real library")
        if os.environ.get("TAMPBT_REQUIRE_BTCPP", "") == "1":
            pytest.fail(f"TAMPBT_REQUIRE_BTCPP=1 but {reason}")
        pytest.skip(reason)
    result = subprocess.run(["bash", str(REPO / "tools" / "btcpp_check" / "build.sh")],
                            capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, result.stderr
    assert "building BehaviorTree.CPP" not in result.stderr, "a present build was not reused"
    path = Path(result.stdout.strip().splitlines()[-1])
    assert path.is_file(), result.stdout
    return path


def assert_trees_load_in_btcpp(harness: Path, folder: Path) -> None:
    """A generated tree set (``folder/main.xml`` and ``folder/actions/*.xml``) loads in the
    real BehaviorTree.CPP: the main tree loads and ticks to SUCCESS with every custom node
    succeeding, and every action file registers on its own."""
    run = subprocess.run([str(harness), "tree", str(folder / "main.xml")],
                         capture_output=True, text=True, timeout=300, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "LOADED OK" in run.stdout and "failures: 0" in run.stdout, run.stdout
    assert "tickOnce [all-SUCCESS] -> SUCCESS" in run.stdout, run.stdout
    files = sorted((folder / "actions").glob("*.xml"))
    assert files, f"no action files in {folder / 'actions'}"
    run = subprocess.run([str(harness), "file", *map(str, files)], capture_output=True,
                         text=True, timeout=300, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.count("REGISTERED OK") == len(files), run.stdout


def replay_motions_collision_free(scene_file: Path, solution: object, group: str | None = None
                                  ) -> int:
    """Every planned motion of ``solution`` (a TampSolution), with objects attached and
    detached as its gripper commands say, within limits and collision-free in the scene
    (dense check); ``group``: every trajectory must be of it. Returns how many were
    checked; nothing is left attached."""
    from tampbt.geometry.scene import read_scene
    from tampbt.geometry.world import CollisionWorld
    from tampbt.motion.planner import check_trajectory

    checked = 0
    with CollisionWorld(read_scene(scene_file)) as world:
        for step in solution.steps:  # type: ignore[attr-defined]
            for motion in step.motions:
                if motion.name == "close":
                    assert step.object and step.nominal_pose and step.grasp_pose
                    world.set_object_pose(step.object, step.nominal_pose)
                    world.attach(step.object, step.grasp_pose)
                elif motion.name == "open":
                    assert step.object
                    world.detach(step.object)
                else:
                    assert motion.trajectory is not None
                    assert group is None or motion.group == group, motion
                    check_trajectory(world, motion.trajectory, resolution=0.01)
                    world.set_configuration(motion.trajectory.positions[-1])
                    checked += 1
        assert not world.attached
    return checked
