"""Collision truth, attached objects, object poses and IK on the built-in scenes."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.scenarios import load_scene

THROUGH_TABLE = [0.0, 1.5, 0.0, -0.5, 0.0, 1.5, 0.0]
SELF_COLLIDING = [1.08, 1.17, -0.42, -0.76, 2.25, 0.31, 2.08]


@pytest.fixture(scope="module")
def world() -> Iterator[CollisionWorld]:
    w = CollisionWorld(load_scene("panda-table"))
    yield w
    w.close()


def test_home_is_free(world: CollisionWorld) -> None:
    assert not world.in_collision(world.home)
    assert world.collisions(world.home) == []


def test_arm_through_table_collides(world: CollisionWorld) -> None:
    contacts = world.collisions(THROUGH_TABLE)
    assert contacts
    assert "table" in {c.body_b for c in contacts} | {c.body_a for c in contacts}
    assert any(c.link_a == "panda_hand" for c in contacts)


def test_self_collision_detected(world: CollisionWorld) -> None:
    contacts = world.collisions(SELF_COLLIDING)
    assert contacts and all(c.body_a == c.body_b == "panda" for c in contacts)


def test_fast_checker_agrees(world: CollisionWorld) -> None:
    free = world.make_checker(world.group_indices("arm"))
    rng = np.random.default_rng(0)
    for q in rng.uniform(world.lower, world.upper, size=(200, 7)):
        assert free(list(q)) == (not world.in_collision(q))
    world.set_configuration(world.home)


def test_carried_object_hits_shelf(world: CollisionWorld) -> None:
    scene = world.scene
    grasp = scene.object("can_green").grasp("top")
    before = world.object_pose("can_green")
    inside_board = Pose((0.35, 0.45, 0.855))  # the can's bottom 2 cm into the shelf board
    q = solve_ik(world, inside_board @ grasp.pose, collision_free=False)
    assert not world.in_collision(q)  # the arm alone clears the board
    world.set_object_pose("can_green", inside_board)
    world.attach("can_green", grasp.pose)
    try:
        contacts = world.collisions(q)
        assert {frozenset((c.body_a, c.body_b)) for c in contacts} == {
            frozenset(("can_green", "shelf_left"))}
        # The held can moves with the hand: lifted 10 cm, it is free again, and the
        # fingers touching it never count.
        lifted = solve_ik(world, Pose((0.35, 0.45, 0.955)) @ grasp.pose)
        assert not world.in_collision(lifted)
        assert world.object_pose("can_green").translation_distance(Pose((0.35, 0.45, 0.955))) < 1e-3
        # Moving it down through the board: some state on the way collides.
        free = world.make_checker(world.group_indices("arm"))
        states = [lifted + s * (q - lifted) for s in np.linspace(0, 1, 30)]
        assert not all(free(list(x)) for x in states)
    finally:
        world.detach("can_green")
        world.set_object_pose("can_green", before)
        world.set_configuration(world.home)
    assert not world.in_collision(world.home)


def test_ik_round_trip(world: CollisionWorld) -> None:
    rng = np.random.default_rng(7)
    done = 0
    while done < 8:
        q = rng.uniform(world.lower, world.upper)
        if world.in_collision(q):
            continue
        target = world.end_effector_pose(q)
        world.set_configuration(world.home)
        found = solve_ik(world, target, rng_seed=done)
        reached = world.end_effector_pose(found)
        assert reached.translation_distance(target) <= 1e-3
        assert reached.angle_distance(target) <= 1e-2
        assert world.within_limits(found)
        assert not world.in_collision(found)
        done += 1
    world.set_configuration(world.home)


def test_ik_failures_say_why(world: CollisionWorld) -> None:
    world.set_configuration(world.home)
    with pytest.raises(PlanningError, match="unreachable"):
        solve_ik(world, Pose((2.0, 0.0, 1.0)), seeds=4)
    with pytest.raises(PlanningError, match=r"only in collision \(panda/panda_\w+ with table"):
        solve_ik(world, Pose((0.5, 0.0, 0.6), (1.0, 0.0, 0.0, 0.0)), seeds=4)


def test_object_poses_by_label(world: CollisionWorld) -> None:
    p = world.object_pose("cube_blue")
    assert p.position == pytest.approx((0.45, 0.1, 0.645))
    world.set_object_pose("cube_blue", Pose((0.5, 0.2, 0.645)))
    assert world.object_pose("cube_blue").position == pytest.approx((0.5, 0.2, 0.645))
    world.set_object_pose("cube_blue", p)
    with pytest.raises(KeyError, match="known"):
        world.object_pose("teapot")


def test_mobile_base_moves_robot() -> None:
    with CollisionWorld(load_scene("bartender")) as w:
        assert w.names[:3] == ("base_x", "base_y", "base_yaw")
        assert not w.in_collision(w.home)
        q = w.home.copy()
        q[:3] = [1.75, 0.0, 0.0]  # inside the shelf
        contacts = w.collisions(q)
        assert any("shelf" in (c.body_a, c.body_b) for c in contacts)
        q[:3] = [1.0, 0.0, 0.0]
        ee_a = w.end_effector_pose(q)
        q[:3] = [0.0, 0.0, 0.0]
        ee_b = w.end_effector_pose(q)
        assert ee_a.position[0] - ee_b.position[0] == pytest.approx(1.0, abs=1e-6)


def test_two_worlds_are_independent() -> None:
    scene = load_scene("panda-table")
    with CollisionWorld(scene) as a, CollisionWorld(scene) as b:
        a.set_configuration(THROUGH_TABLE)
        b.set_configuration(b.home)
        assert a.in_collision() and not b.in_collision()
