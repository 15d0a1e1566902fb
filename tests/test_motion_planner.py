"""Planning on the built-in scenes: every planner solves, every result is dense-checked."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from tampbt.errors import InputError, PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner, available_planners, check_trajectory
from tampbt.motion.trajectory import Trajectory
from tampbt.scenarios import load_scene


@pytest.fixture(scope="module")
def world() -> Iterator[CollisionWorld]:
    w = CollisionWorld(load_scene("panda-table"))
    yield w
    w.close()


def default_goal(world: CollisionWorld) -> np.ndarray:
    return np.array(world.scene.queries[0].goal)


def assert_valid(world: CollisionWorld, traj: Trajectory, start: np.ndarray, goal: np.ndarray,
                 idx: list[int]) -> None:
    check_trajectory(world, traj, resolution=0.005)
    assert np.allclose(traj.start, start[idx])
    assert np.allclose(traj.end, goal[idx])
    assert traj.times[0] == 0.0 and traj.duration > 0


@pytest.mark.parametrize("name", available_planners())
def test_every_planner_solves_default_query(world: CollisionWorld, name: str) -> None:
    planner = MotionPlanner(world).with_planner(name)
    goal = default_goal(world)
    traj = planner.plan(world.home, goal, time_limit=10)
    assert_valid(world, traj, world.home, goal, world.group_indices("arm"))
    assert planner.last_stats is not None and planner.last_stats.collision_checks > 0


def test_deterministic(world: CollisionWorld) -> None:
    planner = MotionPlanner(world)
    a = planner.plan(world.home, default_goal(world))
    b = planner.plan(world.home, default_goal(world))
    assert a.encode() == b.encode()


def test_pick_queries_are_valid(world: CollisionWorld) -> None:
    planner = MotionPlanner(world)
    for label in world.object_labels:
        world.set_configuration(world.home)
        pose = world.object_pose(label) @ world.scene.object(label).grasp("top").pose
        goal = solve_ik(world, pose)
        traj = planner.plan(world.home, goal)
        assert_valid(world, traj, world.home, goal, world.group_indices("arm"))
        reached = world.end_effector_pose(np.array(traj.end))
        assert reached.translation_distance(pose) < 1e-3
    world.set_configuration(world.home)


def test_start_in_collision_names_links(world: CollisionWorld) -> None:
    bad = np.array([0.0, 1.5, 0.0, -0.5, 0.0, 1.5, 0.0])
    with pytest.raises(PlanningError, match=r"start configuration is in collision: panda/panda_\w+"
                                            r" with table"):
        MotionPlanner(world).plan(bad, world.home)


def test_goal_out_of_limits(world: CollisionWorld) -> None:
    goal = world.home.copy()
    goal[3] = 1.0
    with pytest.raises(PlanningError, match=r"panda_joint4=1\.0000 not in"):
        MotionPlanner(world).plan(world.home, goal)


def test_bad_planner_config(world: CollisionWorld) -> None:
    with pytest.raises(InputError, match="unknown planner 'Dijkstra'"):
        MotionPlanner(world).with_planner("Dijkstra")
    with pytest.raises(InputError, match="no parameter 'bogus'"):
        MotionPlanner(world).with_planner("RRTConnect", bogus=1.0)
    with pytest.raises(InputError, match="bad value"):
        MotionPlanner(world).with_planner("RRTConnect", range=-1.0)


def test_carrying_an_object_plans_around_the_shelf(world: CollisionWorld) -> None:
    scene = world.scene
    grasp = scene.object("cube_red").grasp("top")
    before = world.object_pose("cube_red")
    world.set_configuration(world.home)
    pick = solve_ik(world, before @ grasp.pose)
    world.attach("cube_red", grasp.pose)
    try:
        place_pose = scene.region("shelf_left_top").pose
        from tampbt.geometry.pose import Pose

        target = Pose((place_pose.position[0], place_pose.position[1], 0.857)) @ grasp.pose
        place = solve_ik(world, target)
        traj = MotionPlanner(world).plan(pick, place)
        assert_valid(world, traj, pick, place, world.group_indices("arm"))
    finally:
        world.detach("cube_red")
        world.set_object_pose("cube_red", before)
        world.set_configuration(world.home)


def test_mobile_base_moves_around_the_table() -> None:
    with CollisionWorld(load_scene("bartender")) as w:
        planner = MotionPlanner(w)
        for query in w.scene.queries:
            goal = w.home.copy()
            goal[:3] = query.goal
            traj = planner.plan(w.home, goal, group="base")
            assert traj.joint_names == ("base_x", "base_y", "base_yaw")
            check_trajectory(w, traj, resolution=0.01)
            end = np.array(traj.end)
            assert np.allclose(end[:2], query.goal[:2])
            assert abs(np.angle(np.exp(1j * (end[2] - query.goal[2])))) < 1e-9
        # The arm plans with the base parked at the shelf.
        at_shelf = w.home.copy()
        at_shelf[:3] = [1.0, 0.0, 0.0]
        w.set_configuration(at_shelf)
        pose = w.object_pose("drink_water") @ w.scene.object("drink_water").grasp("top").pose
        grasp_q = solve_ik(w, pose)
        traj = planner.plan(at_shelf, grasp_q, group="arm")
        check_trajectory(w, traj, resolution=0.01)
