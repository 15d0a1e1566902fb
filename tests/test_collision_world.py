"""The collision world's public API: its robot model, the body factory it is built with,
bodies added and removed, link poses, and the named pybullet fields it reads."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tampbt.errors import InputError
from tampbt.geometry.bullet import (
    contact_points,
    joint_info,
    joint_positions,
    joint_states,
    link_state,
)
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body
from tampbt.geometry.world import PLANNING, BodyFactory, CollisionWorld
from tampbt.robot.sim import SimBackend
from tampbt.scenarios import load_scene, scene_path

PANDA_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))


@pytest.fixture(scope="module")
def world() -> Iterator[CollisionWorld]:
    w = CollisionWorld(load_scene("panda-table"))
    yield w
    w.close()


def test_named_fields_are_pybullets_tuples(world: CollisionWorld) -> None:
    """Each named field is the raw tuple's entry the pybullet guide gives for it."""
    p, cid, rid = world.bullet, world.client, world.robot_id
    j = world.robot_model.arm_joints[3]
    raw = p.getJointInfo(rid, j, physicsClientId=cid)
    info = joint_info(p, cid, rid, j)
    assert (info.joint_index, info.name, info.type) == (raw[0], raw[1].decode(), raw[2])
    assert (info.lower_limit, info.upper_limit) == (raw[8], raw[9])
    assert (info.max_force, info.max_velocity) == (raw[10], raw[11])
    assert (info.link_name, info.parent_index) == (raw[12].decode(), raw[16])
    assert info.parent_frame_position == raw[14]
    world.set_configuration(world.home)
    raw_link = p.getLinkState(rid, j, computeForwardKinematics=True, physicsClientId=cid)
    state = link_state(p, cid, rid, j)
    assert (state.com_position, state.frame_position) == (raw_link[0], raw_link[4])
    assert state.frame_orientation == raw_link[5]
    raw_joint = p.getJointState(rid, j, physicsClientId=cid)
    (named,) = joint_states(p, cid, rid, [j])
    assert (named.position, named.velocity) == (raw_joint[0], raw_joint[1])
    assert joint_positions(p, cid, rid, [j]) == [raw_joint[0]]
    world.set_configuration([0.0, 1.5, 0.0, -0.5, 0.0, 1.5, 0.0])  # the hand in the table
    p.performCollisionDetection(physicsClientId=cid)
    raw_contacts = p.getContactPoints(physicsClientId=cid)
    contacts = contact_points(p, cid)
    assert raw_contacts and len(contacts) == len(raw_contacts)
    for c, r in zip(contacts, raw_contacts, strict=True):
        assert (c.body_a, c.body_b, c.link_a, c.link_b) == r[1:5]
        assert (c.normal_on_b, c.distance) == (r[7], r[8])
    assert min(c.distance for c in contacts) < 0  # penetrating: negative distance
    world.set_configuration(world.home)


def test_robot_model_from_the_scene_and_the_urdf(world: CollisionWorld) -> None:
    model = world.robot_model
    assert model.names == PANDA_JOINTS and model.base_dof == 0 and model.dof == 7
    assert [model.joints[j].name for j in model.arm_joints] == list(PANDA_JOINTS)
    for slot, j in enumerate(model.arm_joints):
        info = model.joints[j]
        assert model.lower[slot] == info.lower_limit and model.upper[slot] == info.upper_limit
        assert model.max_velocity[slot] == info.max_velocity  # velocity_scale 1
        assert model.max_force[slot] == info.max_force
    assert np.all(model.max_acceleration == 3.0)  # the scene's acceleration
    assert model.joints[model.ee_link].link_name == "panda_grasptarget"
    assert model.link_index["panda_grasptarget"] == model.ee_link
    assert [model.joints[j].name for j in model.gripper_joints] == [
        "panda_finger_joint1", "panda_finger_joint2"]
    assert set(model.gripper_joints) <= set(model.touch_links)
    # pybullet's IK works over the non-fixed joints: the arm and the fingers.
    assert model.movable_joints == sorted([*model.arm_joints, *model.gripper_joints])
    assert model.group_indices("arm") == list(range(7))
    # The world answers with the model's values.
    assert world.names == model.names and world.ee_link == model.ee_link
    assert world.lower is model.lower and world.arm_joint_indices == list(model.arm_joints)


def test_mobile_robot_model_puts_the_base_first() -> None:
    with CollisionWorld(load_scene("bartender")) as w:
        model = w.robot_model
        assert model.base_dof == 3 and model.names == ("base_x", "base_y", "base_yaw",
                                                       *PANDA_JOINTS)
        assert list(model.lower[:2]) == [-2.5, -2.0] and list(model.upper[:2]) == [2.5, 2.0]
        assert list(model.max_velocity[:3]) == [0.6, 0.6, 1.2]
        assert list(model.max_acceleration[:3]) == [0.6, 0.6, 0.6]
        assert model.group_indices("base") == [0, 1, 2]
        assert list(model.home[:3]) == [0.0, -1.3, 0.0]
        assert w.body_id("panda_base") == w.platform


class _Recording(BodyFactory):
    """Everything collides; movable objects counted; no self-collision filter."""

    filter_self_collisions = False

    def __init__(self) -> None:
        self.masks: list[tuple[int, int]] = []
        self.movable: list[str] = []

    def collision_mask(self, group: int, mask: int) -> int:
        self.masks.append((group, mask))
        return 0xFFFF

    def movable_body(self, world: CollisionWorld, body: Body) -> int | None:
        self.movable.append(body.label)
        return None  # built static, as planning does


def test_body_factory_hooks_decide_the_loading(world: CollisionWorld) -> None:
    factory = _Recording()
    scene = load_scene("panda-table")
    with CollisionWorld(scene, bodies=factory) as w:
        assert factory.movable == [o.label for o in scene.objects]
        # One mask per body: obstacles, objects, the robot.
        assert len(factory.masks) == len(scene.obstacles) + len(scene.objects) + 1
        assert w.disabled_self_pairs == frozenset()
        # Groups do not filter now: the shelves standing on the table touch it.
        p, cid = w.bullet, w.client
        p.performCollisionDetection(physicsClientId=cid)
        touching = {c.body_b for c in contact_points(p, cid, bodyA=w.body_id("table"))}
        assert w.body_id("shelf_left") in touching
    # Planning's factory: obstacles are never checked against each other, the robot's
    # link pairs that cannot matter are off.
    assert world.disabled_self_pairs
    p, cid = world.bullet, world.client
    world.set_configuration(world.home)
    p.performCollisionDetection(physicsClientId=cid)
    assert not contact_points(p, cid, bodyA=world.body_id("table"),
                              bodyB=world.body_id("shelf_left"))
    assert PLANNING.collision_mask(2, 1) == 1


def test_boxes_added_and_objects_removed() -> None:
    with CollisionWorld(load_scene("panda-table")) as w:
        hand = w.end_effector_pose(w.home)
        box = w.add_box("crate", (0.1, 0.1, 0.1), Pose(hand.position))
        assert w.body_id("crate") == box and w.body_names()[box] == "crate"
        found = w.collisions(w.home)
        assert any("crate" in (c.body_a, c.body_b) for c in found)
        with pytest.raises(ValueError, match="already"):
            w.add_box("crate", (0.1, 0.1, 0.1), Pose())
        w.attach("cube_blue")
        w.remove_object("cube_blue")
        assert "cube_blue" not in w.object_labels and not w.attached
        with pytest.raises(KeyError, match="known"):
            w.object_pose("cube_blue")
        with pytest.raises(KeyError, match="no body"):
            w.body_id("cube_blue")


def test_link_frames_and_body_poses(world: CollisionWorld) -> None:
    q = world.home.copy()
    q[0] = 0.4
    world.set_configuration(q)
    assert world.link_frame(world.ee_link).translation_distance(world.end_effector_pose()) == 0
    base = world.link_frame(-1)
    assert base.position == pytest.approx((0.0, 0.0, 0.625))  # the scene's mounting
    cube = world.object_body("cube_red")
    pose = world.body_pose(cube)
    world.set_body_pose(cube, Pose((0.5, 0.0, 0.7)))
    assert world.object_pose("cube_red").position == pytest.approx((0.5, 0.0, 0.7))
    world.set_body_pose(cube, pose)
    world.set_configuration(world.home)


def test_the_simulation_composes_a_collision_world() -> None:
    scene = load_scene("panda-table")
    with SimBackend(scene) as sim, CollisionWorld(scene) as planning:
        w = sim.world
        assert type(w) is CollisionWorld
        p = w.bullet
        cube = w.object_body("cube_blue")
        # Physics: the object has its scene mass; the planning world's is static.
        assert p.getDynamicsInfo(cube, -1, physicsClientId=w.client)[0] == pytest.approx(0.05)
        assert p.getDynamicsInfo(planning.object_body("cube_blue"), -1,
                                 physicsClientId=planning.client)[0] == 0
        # Same robot model from the same scene.
        assert w.robot_model.arm_joints == planning.robot_model.arm_joints
        assert np.array_equal(w.robot_model.upper, planning.robot_model.upper)
        sim.add_obstacle("wall", (0.1, 0.1, 0.1), Pose((0.3, 0.4, 0.9)))
        assert "wall" in w.body_names().values()
        sim.remove_object("cube_red")
        assert "cube_red" not in w.object_labels


def test_robot_model_names_the_scene_file_on_a_bad_joint(tmp_path: Path) -> None:
    text = scene_path("panda-table").read_text().replace("panda_joint7\"", "panda_joint9\"")
    bad = tmp_path / "scene.xml"
    bad.write_text(text)
    with pytest.raises(InputError, match="no joint 'panda_joint9'") as err:
        CollisionWorld(load_scene(bad))
    assert err.value.file is not None and err.value.file.endswith("scene.xml")
    assert err.value.line == 4  # the <robot> element
