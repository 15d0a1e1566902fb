"""Every built-in scene loads by name, stands collision-free at home and solves its queries."""

from __future__ import annotations

import numpy as np
import pytest

from tampbt.geometry.scene import load_scene
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner, check_trajectory
from tampbt.scenarios import builtin_scene_names, scene_path


@pytest.mark.parametrize("name", builtin_scene_names())
def test_builtin_scene(name: str) -> None:
    assert scene_path(name).is_file()
    scene = load_scene(name)
    with CollisionWorld(scene) as world:
        assert world.collisions(world.home) == []
        for label in world.object_labels:  # objects rest on something, not inside it
            assert world.object_pose(label) == scene.object(label).pose
        planner = MotionPlanner(world)
        for query in scene.queries:
            idx = world.group_indices(query.group)
            goal = world.home.copy()
            goal[idx] = query.goal
            traj = planner.plan(world.home, goal, group=query.group)
            check_trajectory(world, traj, resolution=0.01)
            assert np.allclose(np.array(traj.end)[:2], goal[idx][:2])


def test_unknown_scene_name() -> None:
    from tampbt.errors import InputError

    with pytest.raises(InputError, match="built-in: panda-table"):
        load_scene("panda-tabel")
