"""The parts of the simulation backend (tampbt.robot.sim): the frame it gives pybullet's
window, its world control (an object of its own, not the backend), closing after a
failed set-up, and the seams between the parts (no raw pybullet of the collision world,
no reach-ins)."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterator
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

import tampbt.robot.sim.backend as backend_module
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.robot.backend import WorldControl
from tampbt.robot.sim import SimBackend, SimFrame, SimWorldControl
from tampbt.robot.sim.grasp import couple_fingers
from tampbt.scenarios import load_scene

PACKAGE = Path(backend_module.__file__).parent


@pytest.fixture(scope="module")
def table_sim() -> Iterator[SimBackend]:
    sim = SimBackend(load_scene("panda-table"), seed=0)
    yield sim
    sim.close()


# --------------------------------------------------------------------------- the frame


def test_frame_is_the_simulation_as_it_stands(table_sim: SimBackend) -> None:
    frame = table_sim.frame()
    assert isinstance(frame, SimFrame)
    assert frame.time == table_sim.time
    assert frame.base is None  # a fixed base
    world = table_sim.world
    assert len(frame.joints) == len(world.moving_joint_indices)
    # the arm joints and the fingers are among the moving joints, measured alike
    moving = world.moving_joint_indices
    arm = [frame.joints[moving.index(j)] for j in world.arm_joint_indices]
    assert np.allclose(arm, table_sim.configuration(), atol=0.011)  # LIMIT_SLACK clip
    fingers = [frame.joints[moving.index(j)] for j in world.gripper_joint_indices]
    assert fingers == table_sim.gripper_opening().tolist()
    assert set(frame.object_poses) == set(table_sim.object_labels)
    for label, pose in frame.object_poses.items():
        assert pose == table_sim.object_pose(label)
    with pytest.raises(dataclasses.FrozenInstanceError):
        frame.time = 1.0


def test_frame_of_a_mobile_base_is_where_it_was_put() -> None:
    with SimBackend(load_scene("bartender"), seed=0) as sim:
        frame = sim.frame()
        assert frame.base is not None
        assert frame.base == sim.base_pose()


# --------------------------------------------------------------------------- world control


def test_world_control_is_its_own_object(table_sim: SimBackend) -> None:
    control = table_sim.world_control
    assert isinstance(control, SimWorldControl)
    assert control is not table_sim
    assert control is table_sim.world_control  # one per simulation
    typed: WorldControl = control  # mypy checks that it implements the protocol
    assert typed.drop_held() is None  # nothing held
    assert typed.take_contacts() == []  # mounted at rest: nothing to report


def test_world_control_changes_the_simulation() -> None:
    with SimBackend(load_scene("panda-table"), seed=0) as sim:
        control = sim.world_control
        moved = Pose((0.45, 0.2, sim.object_pose("cube_blue").position[2]))
        control.set_object_pose("cube_blue", moved)
        assert np.allclose(sim.object_pose("cube_blue").position, moved.position)
        control.remove_object("cube_red")
        assert control.was_removed("cube_red")
        assert "cube_red" not in sim.object_labels
        assert "cube_red" not in sim.frame().object_poses
        with pytest.raises(KeyError, match="was removed"):
            sim.object_pose("cube_red")
        control.add_obstacle("wall", (0.1, 0.1, 0.1), Pose((0.3, 0.4, 0.9)))
        assert "wall" in sim.world.body_names().values()
        with pytest.raises(ValueError, match="already a body"):
            control.add_obstacle("wall", (0.1, 0.1, 0.1), Pose())
        sim.advance(0.1)


# --------------------------------------------------------------------------- close


class _Recorded(CollisionWorld):
    made: ClassVar[list[CollisionWorld]] = []

    def __init__(self, *args: object, **kwargs: object) -> None:
        _Recorded.made.append(self)
        super().__init__(*args, **kwargs)


def test_a_failed_set_up_closes_what_it_built(monkeypatch: pytest.MonkeyPatch) -> None:
    _Recorded.made.clear()
    monkeypatch.setattr(backend_module, "CollisionWorld", _Recorded)

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("hand broke")

    monkeypatch.setattr(backend_module, "Hand", broken)
    with pytest.raises(RuntimeError, match="hand broke"):
        SimBackend(load_scene("panda-table"), seed=0)
    [world] = _Recorded.made
    assert world.client is None  # disconnected


def test_a_failed_window_closes_the_physics(monkeypatch: pytest.MonkeyPatch) -> None:
    _Recorded.made.clear()
    monkeypatch.setattr(backend_module, "CollisionWorld", _Recorded)
    monkeypatch.setattr(backend_module, "require_display", lambda: None)

    def no_window(*args: object, **kwargs: object) -> None:
        raise RuntimeError("no window")

    monkeypatch.setattr(backend_module, "SimWindow", no_window)
    with pytest.raises(RuntimeError, match="no window"):
        SimBackend(load_scene("panda-table"), seed=0, gui=True)
    [world] = _Recorded.made
    assert world.client is None


def test_close_twice_and_bad_arguments() -> None:
    sim = SimBackend(load_scene("panda-table"), seed=0)
    sim.close()
    sim.close()
    with pytest.raises(ValueError, match="physics_hz"):
        SimBackend(load_scene("panda-table"), physics_hz=0)


# --------------------------------------------------------------------------- parts


def test_jaws_are_geared_on_two_fingered_hands(table_sim: SimBackend) -> None:
    hand = table_sim.hand
    pair = couple_fingers(table_sim.world, hand.fingers, hand.open_position,
                          hand.closed_position)
    assert pair is not None
    a, b, ratio, _ = pair
    assert {a, b} == set(hand.fingers) and ratio == -1.0  # mirror images


def test_parts_do_not_reach_in() -> None:
    for path in sorted(PACKAGE.glob("*.py")):
        text = path.read_text()
        # the collision world's raw pybullet module is not the simulation's API
        assert not re.search(r"\.bullet\b(?! import)", text), path.name
        # no part reads another's (or the backend's) privates
        for owner in ("sim", "backend", "world", "self._world", "self._backend", "hand"):
            hits = re.findall(rf"\b{re.escape(owner)}\._[a-z]\w*", text)
            assert not hits, (path.name, hits)
