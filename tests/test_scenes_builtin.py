"""Every built-in scene loads by name, stands collision-free at home and solves its queries."""

from __future__ import annotations

import numpy as np
import pytest

from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner, check_trajectory
from tampbt.scenarios import builtin_scene_names, load_scene, scene_path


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


def test_scenes_say_which_object_a_region_sits_on(capsys: pytest.CaptureFixture[str]) -> None:
    """``tampbt scenes``: a region given on an object is named with its object, in the text
    and in --json (``regions_on``, next to the unchanged ``regions`` list of names)."""
    import json

    from tampbt.cli import main

    assert main(["scenes", "--json"]) == 0
    scenes = {s["name"]: s for s in json.loads(capsys.readouterr().out)}
    tower = scenes["tower-table"]
    assert tower["regions"] == ["table_area", "tower_base", "on_block_a", "on_block_b",
                                "on_block_c"]
    assert tower["regions_on"] == {"on_block_a": "block_a", "on_block_b": "block_b",
                                   "on_block_c": "block_c"}
    assert scenes["panda-table"]["regions_on"] == {}  # fixed regions only
    assert main(["scenes"]) == 0
    text = capsys.readouterr().out.split("tower-table", 1)[1]
    regions = next(line for line in text.splitlines() if line.strip().startswith("regions"))
    assert regions.split() == ["regions", "table_area", "tower_base", "on_block_a", "(on",
                               "block_a)", "on_block_b", "(on", "block_b)", "on_block_c",
                               "(on", "block_c)"]
