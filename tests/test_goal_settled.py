"""The goal is verified when the world has settled (issue 22, item 1): the last action
finishes its retreat, every object comes to rest, upright and where it was put; an object
that tips or slides away, or still moves at the time-out, fails the run with the reason."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.execution.settle import (
    REST_ANGULAR_RAD_S,
    REST_LINEAR_M_S,
    Uprights,
    settle,
    tilt_deg,
)
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import UPRIGHT_TOLERANCE_DEG, parse_scene
from tampbt.geometry.scene_writer import scene_xml
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.sim import SimBackend
from tampbt.scenarios import EXAMPLES
from tampbt.tamp.problem import TampProblem, load_tamp_problem

REARRANGE = EXAMPLES["rearrange"]


def _tilted(pose: Pose, degrees: float, lift: float = 0.01) -> Pose:
    """``pose`` turned ``degrees`` about its own x axis and lifted ``lift`` m."""
    half = math.radians(degrees) / 2
    turned = pose @ Pose((0.0, 0.0, 0.0), (math.sin(half), 0.0, 0.0, math.cos(half)))
    x, y, z = turned.position
    return Pose((x, y, z + lift), turned.quaternion)


class _Recording(SimBackend):
    """The simulation, remembering each trajectory followed, each release and the robot's
    configuration when the run closes it."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.followed: list[tuple[float, Trajectory]] = []
        self.opened: list[float] = []
        self.final: np.ndarray | None = None

    def follow_trajectory(self, trajectory: Trajectory):  # type: ignore[no-untyped-def]
        self.followed.append((self.time, trajectory))
        return super().follow_trajectory(trajectory)

    def open_gripper(self):  # type: ignore[no-untyped-def]
        self.opened.append(self.time)
        return super().open_gripper()

    def close(self) -> None:
        if self.final is None:
            self.final = self.configuration()
        super().close()


class _TipsAtRelease(_Recording):
    """The first object the gripper lets go is knocked over as it is released."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self.releasing: str | None = None
        self.tipped: str | None = None

    def open_gripper(self):  # type: ignore[no-untyped-def]
        if self.tipped is None and self.releasing is None:
            self.releasing = self.held_object()
        return super().open_gripper()

    def advance(self, dt: float) -> None:
        super().advance(dt)
        label = self.releasing
        if label is not None and self.tipped is None and self.held_object() is None:
            self.tipped = label
            self.world_control.set_object_pose(label, _tilted(self.object_pose(label), 60))


class _KeepsSpinning(_Recording):
    """Once the last retreat is done (the tree has ended), ``cube_blue`` is kept spinning
    about the vertical, as on a turntable: a world that never comes to rest."""

    def advance(self, dt: float) -> None:
        super().advance(dt)
        if len(self.opened) >= 2 and self.held_object() is None and self.followed:
            last_start, last = self.followed[-1]
            if last_start > self.opened[-1] and self.time > last_start + last.duration + 0.2:
                world = self.world
                world.bullet.resetBaseVelocity(world.object_body("cube_blue"), [0, 0, 0],
                                               [0, 0, 3.0], physicsClientId=world.client)


def _factory(cls: type[_Recording], made: list[_Recording]):  # type: ignore[no-untyped-def]
    def make(problem: TampProblem, options: RunOptions) -> _Recording:
        backend = cls(problem.scene, seed=options.seed)
        made.append(backend)
        return backend
    return make


def _options(tmp_path: Path, **kwargs: object) -> RunOptions:
    return RunOptions(record_dir=tmp_path / "run", snapshots=False, **kwargs)  # type: ignore[arg-type]


def test_the_last_place_retreats_before_the_run_ends(tmp_path: Path) -> None:
    made: list[_Recording] = []
    result = run_scenario(str(REARRANGE), _options(tmp_path),
                          backend_factory=_factory(_Recording, made))
    assert result.outcome == "success", result.reason
    backend = made[0]
    assert backend.final is not None
    last_release = backend.opened[-1]
    start, retreat = backend.followed[-1]
    assert start > last_release  # a motion ran after the last release: the retreat
    # the robot ends where the retreat ends, not at the release pose
    index = {n: i for i, n in enumerate(backend.names)}
    final = np.array([backend.final[index[n]] for n in retreat.joint_names])
    assert np.max(np.abs(final - np.array(retreat.end))) < 0.02
    assert np.max(np.abs(np.array(retreat.start) - np.array(retreat.end))) > 0.05
    # the goal was verified once the world had rested, after the retreat
    assert result.settled["at_rest"] is True and result.settled["problems"] == []
    assert result.settled["waited_s"] >= 0.5
    assert result.sim_time_s >= start + retreat.duration + 0.5 - 1e-6


def test_an_object_that_tips_over_after_its_release_is_a_failure(tmp_path: Path) -> None:
    made: list[_Recording] = []
    result = run_scenario(str(REARRANGE), _options(tmp_path),
                          backend_factory=_factory(_TipsAtRelease, made))
    assert result.outcome == "failure"
    assert made[0].tipped == "cube_red"
    assert "cube_red tipped over: tilted" in result.reason, result.reason
    degrees = float(result.reason.split("tilted ")[1].split(" degrees")[0])
    assert degrees > UPRIGHT_TOLERANCE_DEG
    assert "t=" in result.reason
    assert not result.goal_verified


def test_an_object_still_moving_at_the_time_out_is_a_failure(tmp_path: Path) -> None:
    made: list[_Recording] = []
    result = run_scenario(str(REARRANGE), _options(tmp_path, settle_timeout_s=1.5),
                          backend_factory=_factory(_KeepsSpinning, made))
    assert result.outcome == "failure" and result.tree_status == "SUCCESS"
    assert "cube_blue still moving" in result.reason, result.reason
    assert "did not come to rest" in result.reason
    assert "timed out" not in result.reason  # campaigns count it a failure, not a time-out
    assert result.settled["at_rest"] is False
    assert result.settled["waited_s"] == pytest.approx(1.5, abs=0.06)
    assert not result.goal_verified


# ---------------------------------------------------------------------- settle() itself
@pytest.fixture
def world() -> Iterator[SimBackend]:
    backend = SimBackend(load_tamp_problem(str(REARRANGE)).scene, seed=0)
    yield backend
    backend.close()


class _NoTwists:
    """A backend that measures poses only (as over ROS)."""

    def __init__(self, backend: SimBackend) -> None:
        self._backend = backend

    def __getattr__(self, name: str) -> object:
        return getattr(self._backend, name)

    def object_twist(self, label: str) -> None:
        return None


def _start(backend: SimBackend) -> Uprights:
    """Every object's pose now, each with the default tolerance."""
    poses = {label: backend.object_pose(label) for label in backend.object_labels}
    return Uprights(poses, {label: UPRIGHT_TOLERANCE_DEG for label in poses})


@pytest.mark.parametrize("twists", [True, False], ids=["twists", "poses"])
def test_a_cube_knocked_over_is_judged_once_at_rest(world: SimBackend, twists: bool) -> None:
    uprights = _start(world)
    world.world_control.set_object_pose("cube_red", _tilted(world.object_pose("cube_red"), 60))
    backend = world if twists else _NoTwists(world)
    began = world.time
    settled = settle(backend, uprights, world.advance, 0.05)  # type: ignore[arg-type]
    assert settled.at_rest
    assert settled.waited_s >= 0.5 and settled.time == pytest.approx(world.time)
    assert world.time - began < 5.0
    assert len(settled.problems) == 1, settled.problems
    assert settled.problems[0].startswith("cube_red tipped over: tilted 90 degrees")
    twist = world.object_twist("cube_red")
    assert np.linalg.norm(twist[0]) < REST_LINEAR_M_S
    assert np.linalg.norm(twist[1]) < REST_ANGULAR_RAD_S


def test_a_world_still_falling_at_the_time_out_fails(world: SimBackend) -> None:
    uprights = _start(world)
    world.world_control.set_object_pose("cube_red", _tilted(world.object_pose("cube_red"), 60))
    settled = settle(world, uprights, world.advance, 0.05, timeout_s=0.1)
    assert not settled.at_rest
    assert settled.problems[0].startswith("cube_red still moving")
    assert "0.1 s after the execution ended" in settled.problems[0]


def test_a_quiet_world_is_at_rest_after_the_rest_time(world: SimBackend) -> None:
    settled = settle(world, _start(world), world.advance, 0.05)
    assert settled.at_rest and settled.problems == []
    assert settled.waited_s == pytest.approx(0.5, abs=1e-6)


def test_tilt_ignores_turns_about_the_vertical() -> None:
    start = Pose((0, 0, 0), (0, 0, 0, 1))
    half = math.radians(40) / 2
    assert tilt_deg(start, Pose((1, 2, 0), (0, 0, math.sin(half), math.cos(half)))) < 1e-6
    assert tilt_deg(start, _tilted(start, 32)) == pytest.approx(32)


def test_a_released_object_that_slid_away_is_named_with_the_drift() -> None:
    at = Pose((0.5, 0.0, 0.7), (0, 0, 0, 1))
    uprights = Uprights({"can": at}, {"can": UPRIGHT_TOLERANCE_DEG})
    uprights.release("can", at, 12.5)
    assert uprights.drifted("can", Pose((0.51, 0.0, 0.69), (0, 0, 0, 1))) is None
    why = uprights.drifted("can", Pose((0.53, 0.04, 0.7), (0, 0, 0, 1)))
    assert why == "can slid 5.0 cm after its release at t=12.50 s (at most 2 cm)"


# ---------------------------------------------------------------------- scene.xml
PANDA_TABLE = Path(EXAMPLES["rearrange"]).parents[1] / "panda_table.xml"
_SCENE = (PANDA_TABLE.read_text()
          .replace('label="cube_red"', 'label="cube_red" upright_tolerance="25"')
          .replace('label="can_green"', 'label="can_green" upright="false"'))


def test_scene_objects_carry_their_upright_tolerance(tmp_path: Path) -> None:
    scene = parse_scene(_SCENE, str(PANDA_TABLE), PANDA_TABLE.parent)
    tolerance = {o.label: o.upright_tolerance for o in scene.objects}
    assert tolerance == {"cube_red": 25.0, "can_green": None, "cube_blue": UPRIGHT_TOLERANCE_DEG}
    again = parse_scene(scene_xml(scene), str(tmp_path / "scene.xml"), tmp_path)
    assert {o.label: o.upright_tolerance for o in again.objects} == tolerance
    start = {o.label: o.pose for o in scene.objects}
    uprights = Uprights.of(scene, start)
    assert uprights.tipped("cube_red", _tilted(start["cube_red"], 20, 0)) is None
    assert "tilted 30 degrees (tolerance 25)" in (uprights.tipped(
        "cube_red", _tilted(start["cube_red"], 30, 0)) or "")
    assert uprights.tipped("can_green", _tilted(start["can_green"], 120, 0)) is None
    assert uprights.tipped("cube_blue", _tilted(start["cube_blue"], 12, 0)) is not None


def test_upright_false_takes_no_tolerance(tmp_path: Path) -> None:
    bad = _SCENE.replace('upright="false"', 'upright="false" upright_tolerance="5"')
    assert bad != _SCENE
    with pytest.raises(Exception, match="takes no upright_tolerance"):
        parse_scene(bad, str(PANDA_TABLE), PANDA_TABLE.parent)


def test_a_slide_is_measured_from_where_others_last_put_it() -> None:
    """Moved by a perturbation (a nudge) is no slide of its own; taken again by the
    gripper, it is no longer where it was put."""
    at = Pose((0.5, 0.0, 0.7), (0, 0, 0, 1))
    nudged = Pose((0.535, 0.0, 0.7), (0, 0, 0, 1))
    uprights = Uprights({"can": at}, {"can": UPRIGHT_TOLERANCE_DEG})
    uprights.release("can", at, 3.0)
    assert uprights.drifted("can", nudged) is not None
    uprights.moved_by_others({"can": nudged})
    assert uprights.drifted("can", nudged) is None
    uprights.grasped("can")
    assert uprights.drifted("can", at) is None and "can" not in uprights.released
