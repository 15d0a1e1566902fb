"""IK answers on joints that span more than a turn are the turn nearest to where the arm
is: the same pose, and a motion that does not swing the arm once round (the UR3e of the
public Kautham demos met its place target with the shoulder one turn away, and no path
could get there past its desk and wall)."""

from __future__ import annotations

import math

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.scenarios import load_scene


def test_wide_joints_take_the_nearest_turn() -> None:
    scene = load_scene("xarm-table")
    with CollisionWorld(scene) as world:
        wide = [i for i in world.group_indices("arm")
                if world.upper[i] - world.lower[i] > 2 * math.pi]
        assert wide, "the xArm6 has joints spanning +-2 pi"
        home = world.home.copy()
        world.set_configuration(home)
        start = world.end_effector_pose(home)
        rng = np.random.default_rng(3)
        solved = 0
        for _ in range(12):
            offset = rng.uniform(-0.12, 0.12, size=3)
            target = Pose.of(np.asarray(start.position) + offset, start.quaternion)
            world.set_configuration(home)
            try:
                # seeds anywhere in the joint ranges: answers on any turn
                arm = world.group_indices("arm")
                seeds = [rng.uniform(world.lower[arm], world.upper[arm]) for _ in range(8)]
                q = solve_ik(world, target, seeds=seeds)
            except PlanningError:  # an unreachable target says nothing here
                continue
            solved += 1
            reached = world.end_effector_pose(q)
            assert reached.translation_distance(target) < 2e-3
            for i in wide:
                assert abs(q[i] - home[i]) <= math.pi + 1e-9, (i, q[i], home[i])
                assert world.lower[i] <= q[i] <= world.upper[i]
        assert solved >= 6
