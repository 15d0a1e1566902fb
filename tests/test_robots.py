"""Robots beyond the Panda: built-in scenes per robot run nominally and perturbed, revolute
and mimic fingers grasp in simulation, SRDF allowed collisions, the tool-centre point,
the no-gripper load-time error, ``tampbt scenes``, and a robot that is not built in."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.errors import InputError
from tampbt.execution.observe import RunObserver
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import parse_scene
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import SkillStatus
from tampbt.robot.sim import SimBackend
from tampbt.scenarios import load_scene

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"

# Each fixed-base built-in robot's task (the mobile Panda's bartender is run nominal, nudged
# and dropped in test_execution.py). A drop@1 lets go of the first object just after its
# grasp, drop@7 of the second one.
CASES = [
    ("rearrange", "panda fixed", ()),
    ("rearrange", "panda fixed", ("nudge@1",)),
    ("rearrange", "panda fixed", ("drop@1",)),
    ("xarm", "xarm6", ()),
    ("xarm", "xarm6", ("nudge@1",)),
    ("xarm", "xarm6", ("drop@1",)),
    ("kuka", "kuka iiwa", ()),
    ("kuka", "kuka iiwa", ("nudge@1",)),
    ("kuka", "kuka iiwa", ("drop@1",)),
    ("kuka", "kuka iiwa", ("drop@7",)),
]

# Where each task's goal puts its objects: (scene, {object: region}, the resting height of
# their origins minus the region centre's height). panda-table's shelf regions stand at
# z = 0.86, 5 mm above where a 4 cm cube rests on the shelf (0.855): a place there lets go
# 5 mm up. The others follow docs/scene.md: the region centre at the resting height.
PLACED = {
    "rearrange": ("panda-table", {"cube_red": "shelf_left_top", "cube_blue": "shelf_right_top"},
                  -0.005),
    "xarm": ("xarm-table", {"box_red": "tray_left", "box_green": "tray_right"}, 0.0),
    "kuka": ("kuka-gripper", {"box_orange": "tray_right", "box_purple": "tray_left"}, 0.0),
}
UPRIGHT_DEG = 3.0  # a placed object tilted more than this does not stand on its region
RESTING_M = 0.003  # its origin this close to the region's resting height (docs/scene.md)


def _tilt_deg(pose: Pose) -> float:
    """Angle between the object's z axis and the world's vertical."""
    qx, qy = pose.quaternion[0], pose.quaternion[1]
    return math.degrees(2.0 * math.asin(min(1.0, math.hypot(qx, qy))))


class _FinalPoses(RunObserver):
    """The simulator's object poses after the last tick (the state the goal is checked in)."""

    def started(self, ctx, backend) -> None:  # type: ignore[no-untyped-def]
        self.backend = backend
        self.poses: dict[str, Pose] = {}

    def ticked(self, tree, status, ctx) -> None:  # type: ignore[no-untyped-def]
        self.poses = {label: self.backend.object_pose(label)
                      for label in self.backend.object_labels}


@pytest.mark.parametrize(("task", "robot", "perturbations"), CASES,
                         ids=[f"{c[0]}-{'+'.join(c[2]) or 'nominal'}" for c in CASES])
def test_builtin_robot_task_succeeds_in_simulation(task: str, robot: str,
                                                   perturbations: tuple[str, ...]) -> None:
    opts = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                      snapshots=False, max_wall_s=120)
    final = _FinalPoses()
    result = run_scenario(str(TASKS / f"{task}_tamp.xml"), opts, observers=[final])
    assert result.outcome == "success", result.reason
    assert result.goal_verified  # the goal checked in the simulator's final state
    assert result.unplanned_contacts == []
    if perturbations:
        assert result.perturbed  # the perturbation really changed the world
        assert result.replans["motion"] + result.replans["task"] >= 1
    # Every placed object stands upright on its region, not leaning on the fingers.
    scene_name, placed, rest_dz = PLACED[task]
    scene = load_scene(scene_name)
    for label, region_name in placed.items():
        pose, region = final.poses[label], scene.region(region_name)
        assert _tilt_deg(pose) < UPRIGHT_DEG, (label, _tilt_deg(pose))
        assert region.contains(pose.position, 0.0), (label, pose.position)
        assert abs(pose.position[2] - region.pose.position[2] - rest_dz) < RESTING_M, (
            label, pose)


def _wait(backend: SimBackend, skill, limit: float = 3.0):
    t = 0.0
    while skill.running and t < limit:
        backend.advance(0.05)
        t += 0.05
    return skill.state()


def test_revolute_mimic_fingers_close_on_an_object_and_hold_it() -> None:
    # xArm6: one revolute drive joint, five mimic joints from the URDF (linkage fingers).
    scene = load_scene("xarm-table")
    world = CollisionWorld(scene)
    assert len(world.gripper_mimics) == 5
    world.close()
    backend = SimBackend(scene, seed=0)
    try:
        _move(backend, _configurations_over("xarm-table", "box_red", (0.08, 0.0)))
        state = _wait(backend, backend.close_gripper())
        assert state.status is SkillStatus.SUCCEEDED, state.message
        assert backend.held_object() == "box_red"
        opening = float(backend.gripper_opening()[0])
        assert 0.2 < opening < 0.8  # stopped on the 4 cm box, not fully closed (0.85)
        linkage = backend.world.joint_positions([m.joint for m in backend.world.gripper_mimics])
        assert np.allclose(linkage, opening, atol=0.01)  # mimics follow
        # lift: the held box follows the gripper up
        before = backend.object_pose("box_red").position[2]
        q = backend.configuration()
        q2 = q.copy()
        q2[1] -= 0.25  # joint2 back: the arm rises
        traj = Trajectory(backend.names, (tuple(q), tuple(q2)), (0.0, 2.0))
        state = _wait(backend, backend.follow_trajectory(traj), 5.0)
        assert state.status is SkillStatus.SUCCEEDED, state.message
        assert backend.held_object() == "box_red"
        assert backend.object_pose("box_red").position[2] > before + 0.03
    finally:
        backend.close()


def test_fingers_closing_on_nothing_fail() -> None:
    backend = SimBackend(load_scene("xarm-table"), seed=0)
    try:
        state = _wait(backend, backend.close_gripper())
        assert state.status is SkillStatus.FAILED
        assert backend.held_object() is None
    finally:
        backend.close()


def _configurations_over(scene_name: str, label: str, heights: tuple[float, ...],
                         shift: tuple[float, float] = (0.0, 0.0)) -> list[np.ndarray]:
    """IK configurations putting the tool centre at the object's ``top`` grasp raised by
    each of ``heights`` (m), moved by ``shift`` (world x, y) off the object."""
    scene = load_scene(scene_name)
    target = scene.object(label).pose @ scene.object(label).grasp("top").pose
    out: list[np.ndarray] = []
    with CollisionWorld(scene) as world:
        for dz in heights:
            x, y, z = target.position
            q = solve_ik(world, Pose((x + shift[0], y + shift[1], z + dz), target.quaternion),
                         seeds=[out[-1][-len(world.arm_joint_indices):]] if out else 20,
                         collision_free=False)
            world.set_configuration(q)
            out.append(q)
    return out


def _move(backend: SimBackend, path: list[np.ndarray], seconds: float = 1.0) -> None:
    q = backend.configuration()
    for target in path:
        traj = Trajectory(backend.names, (tuple(q), tuple(target)), (0.0, seconds))
        state = _wait(backend, backend.follow_trajectory(traj), seconds + 2.0)
        assert state.status is SkillStatus.SUCCEEDED, state.message
        q = target


# (scene, object, the world axis the jaws close along for its top grasp)
GRIPPERS = [("kuka-gripper", "box_orange", 0), ("xarm-table", "box_red", 1),
            ("panda-table", "cube_red", 1)]


@pytest.mark.parametrize(("scene_name", "label", "axis"), GRIPPERS, ids=[g[0] for g in GRIPPERS])
@pytest.mark.parametrize("offset", [0.0, 0.008], ids=["centred", "8mm-off"])
def test_jaws_close_symmetrically_centre_the_object_and_stop_on_it(
        scene_name: str, label: str, axis: int, offset: float) -> None:
    # The two jaws are one mechanism (mirrored fingers, or a linkage's opposite side tied to
    # its driver): they centre the object between them and stop on it, without pushing it
    # away or tilting it; jaws pressing each on its own drifted with the box between them.
    backend = SimBackend(load_scene(scene_name), seed=0)
    try:
        shift = (offset, 0.0) if axis == 0 else (0.0, offset)
        _move(backend, _configurations_over(scene_name, label, (0.08, 0.0), shift))
        before = backend.object_pose(label)
        start = backend.time
        state = _wait(backend, backend.close_gripper())
        assert state.status is SkillStatus.SUCCEEDED, state.message
        assert backend.time - start < 1.0  # stopped on the object, well before the timeout
        after = backend.object_pose(label)
        assert _tilt_deg(after) < 2.0
        # along the closing axis the box ends at the tool centre (pushed there when it was
        # off), across it where it stood (a box pushed 8 mm turns a little: 3 mm)
        expected = np.add(before.position[:2], shift)
        assert abs(after.position[axis] - expected[axis]) < 0.002, (after, expected)
        assert abs(after.position[1 - axis] - expected[1 - axis]) < 0.003, (after, expected)
    finally:
        backend.close()


@pytest.mark.parametrize(("scene_name", "label", "axis"), GRIPPERS, ids=[g[0] for g in GRIPPERS])
def test_opening_lets_go_without_kicking_the_object(scene_name: str, label: str,
                                                    axis: int) -> None:
    # The fingers sit a little inside a held object (their contacts are off while it is
    # held); switched back on at the release they kicked it out from between them.
    backend = SimBackend(load_scene(scene_name), seed=0)
    try:
        over, at, lifted, low = _configurations_over(scene_name, label,
                                                     (0.08, 0.0, 0.05, 0.008))
        _move(backend, [over, at])
        assert _wait(backend, backend.close_gripper()).status is SkillStatus.SUCCEEDED
        rest_z = backend.object_pose(label).position[2]
        _move(backend, [lifted, low])
        released = backend.object_pose(label)
        state = _wait(backend, backend.open_gripper())
        assert state.status is SkillStatus.SUCCEEDED, state.message
        backend.advance(0.5)
        pose = backend.object_pose(label)
        assert _tilt_deg(pose) < 1.0
        assert abs(pose.position[2] - rest_z) < 0.002  # resting on the table again
        shift = np.hypot(pose.position[0] - released.position[0],
                         pose.position[1] - released.position[1])
        assert shift < 0.003, shift
    finally:
        backend.close()


PANDA = """<?xml version="1.0"?>
<scene name="s">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" end_effector="panda_hand"
         {extra}>
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -0.785 0 -2.356 0 1.571 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2"/>
  </robot>
  <object label="cube" xyz="0.5 0 0.02"><box size="0.04 0.04 0.04"/>
    <grasp name="top" xyz="0 0 0" quat="1 0 0 0"/></object>
</scene>
"""

SRDF = """<?xml version="1.0"?>
<robot name="panda">
  <group name="arm"><chain base_link="panda_link0" tip_link="panda_hand"/></group>
  <disable_collisions link1="panda_link1" link2="panda_link5" reason="Never"/>
  <disable_collisions link1="panda_link2" link2="panda_link6" reason="Never"/>
</robot>
"""


def test_srdf_disable_collisions_are_read_and_switched_off(tmp_path: Path) -> None:
    (tmp_path / "panda.srdf").write_text(SRDF)
    # self_samples=0: only adjacency and the home contacts would be off without the SRDF
    text = PANDA.format(extra='srdf="panda.srdf"').replace(
        "</scene>", '<collision self_samples="0"/></scene>')
    scene = parse_scene(text, str(tmp_path / "s.xml"), tmp_path)
    assert [p[:2] for p in scene.robot.allowed_collisions] == [
        ("panda_link1", "panda_link5"), ("panda_link2", "panda_link6")]
    plain = parse_scene(text.replace('srdf="panda.srdf"', ""), "s.xml", tmp_path)
    with CollisionWorld(scene) as world, CollisionWorld(plain) as base:
        pair = tuple(sorted((world.link_index["panda_link1"], world.link_index["panda_link5"])))
        assert pair in world.disabled_self_pairs
        assert pair not in base.disabled_self_pairs


def test_srdf_unknown_link_names_the_srdf_line(tmp_path: Path) -> None:
    (tmp_path / "panda.srdf").write_text(SRDF.replace("panda_link6", "panda_link66"))
    scene = parse_scene(PANDA.format(extra='srdf="panda.srdf"'), "s.xml", tmp_path)
    with pytest.raises(InputError) as err:
        CollisionWorld(scene)
    assert err.value.line == 5 and "panda_link66" in str(err.value)
    assert str(tmp_path / "panda.srdf") in str(err.value.file)


def test_tcp_offset_reexpresses_grasps_for_the_end_effector_link(tmp_path: Path) -> None:
    plain = parse_scene(PANDA.format(extra=""), "s.xml", tmp_path)
    with_tcp = parse_scene(PANDA.format(extra='tcp="0 0 0.1034"'), "s.xml", tmp_path)
    g0 = plain.object("cube").grasp("top").pose
    g1 = with_tcp.object("cube").grasp("top").pose
    # the grasp names the tool centre; the hand link stands 10.34 cm back along its z (up)
    assert np.allclose(g1.position, np.add(g0.position, (0, 0, 0.1034)), atol=1e-9)
    with pytest.raises(InputError, match="tcp must be"):
        parse_scene(PANDA.format(extra='tcp="0 0"'), "s.xml", tmp_path)


def test_tcp_link_is_the_planned_end_effector(tmp_path: Path) -> None:
    scene = parse_scene(PANDA.format(extra='tcp="panda_grasptarget"'), "s.xml", tmp_path)
    with CollisionWorld(scene) as world:
        assert world.ee_link == world.link_index["panda_grasptarget"]


NO_GRIPPER_TAMP = """<?xml version="1.0"?>
<tamp name="kuka-no-gripper" seed="0">
  <files domain="{tasks}/robots_domain.pddl" problem="problem.pddl" scene="kuka-table"/>
  <objects>
    <robot pddl="iiwa" scene="iiwa"/>
    <object pddl="box_orange" scene="box_orange"/>
    <region pddl="table" scene="table_area"/>
    <region pddl="shelf" scene="shelf_top"/>
  </objects>
  <predicates>
    <predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="hand-empty" test="hand-empty"/>
  </predicates>
  <actions>
    <pick name="pick" robot="?r" object="?i" region="?a"/>
    <place name="place" robot="?r" object="?i" region="?a"/>
  </actions>
</tamp>
"""

NO_GRIPPER_PROBLEM = """(define (problem p) (:domain robots)
  (:objects iiwa - robot box_orange - item table shelf - area)
  (:init (hand-empty iiwa) (in box_orange table))
  (:goal (in box_orange shelf)))
"""


def test_pick_for_a_robot_without_gripper_is_refused_at_load(tmp_path: Path) -> None:
    config = tmp_path / "tamp.xml"
    config.write_text(NO_GRIPPER_TAMP.format(tasks=TASKS))
    (tmp_path / "problem.pddl").write_text(NO_GRIPPER_PROBLEM)
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"))
    line = assert_one_line_error(result, f"{config}:16", "needs a gripper", "iiwa",
                                 "kuka_table.xml")
    assert "<gripper" in result.stderr  # the hint says what to add
    assert not (tmp_path / "out").exists(), line


def test_scenes_json_lists_robots_objects_regions() -> None:
    result = run_cli("scenes", "--json")
    assert result.returncode == 0, result.stderr
    scenes = {s["name"]: s for s in json.loads(result.stdout)}
    assert {"panda-table", "kuka-table", "kuka-gripper", "xarm-table", "bartender"} <= set(scenes)
    xarm = scenes["xarm-table"]
    assert xarm["robots"][0]["gripper"] == ["drive_joint"]
    assert xarm["objects"] == ["box_red", "box_green"]
    assert "tray_left" in xarm["regions"]
    assert scenes["bartender"]["robots"][0]["kind"] == "mobile"
    assert scenes["kuka-table"]["robots"][0]["gripper"] is None
    text = run_cli("scenes")
    assert text.returncode == 0 and "xarm-table" in text.stdout


# docs/robots.md, written out: the xArm6 copied to a folder of one's own, its scene and task.
OWN_SCENE = """<?xml version="1.0"?>
<scene name="my-xarm">
  <robot name="arm" urdf="robots/xarm/xarm6_with_gripper.urdf" xyz="0 0 0.625"
         end_effector="link6" tcp="0 0 0.16" velocity_scale="0.5">
    <joints names="joint1 joint2 joint3 joint4 joint5 joint6"/>
    <home values="0 -0.6 -0.5 0 1.1 0"/>
    <gripper joints="drive_joint" open="0" closed="0.85" force="2"
             touch_links="xarm_gripper_base_link"/>
  </robot>
  <obstacle name="table" xyz="0.45 0 0.6125">
    <box size="0.9 1.2 0.025" rgba="0.7 0.55 0.4 1"/>
  </obstacle>
  <object label="block" xyz="0.4 -0.1 0.655" mass="0.05">
    <box size="0.04 0.04 0.06" rgba="0.2 0.4 0.9 1"/>
  </object>
  <region name="start" xyz="0.4 -0.1 0.655" size="0.1 0.1 0.06"/>
  <region name="goal" xyz="0.35 0.25 0.655" size="0.1 0.1 0.06"/>
</scene>
"""

OWN_DOMAIN = """(define (domain mine) (:requirements :strips :typing)
  (:types robot item area - object)
  (:predicates (in ?i - item ?a - area) (holding ?r - robot ?i - item) (free ?r - robot))
  (:action pick :parameters (?r - robot ?i - item ?a - area)
    :precondition (and (in ?i ?a) (free ?r))
    :effect (and (holding ?r ?i) (not (in ?i ?a)) (not (free ?r))))
  (:action place :parameters (?r - robot ?i - item ?a - area)
    :precondition (holding ?r ?i)
    :effect (and (in ?i ?a) (free ?r) (not (holding ?r ?i)))))
"""

OWN_PROBLEM = """(define (problem move-block) (:domain mine)
  (:objects arm - robot block - item start goal - area)
  (:init (free arm) (in block start))
  (:goal (in block goal)))
"""

OWN_TAMP = """<?xml version="1.0"?>
<tamp name="mine" seed="0">
  <files domain="domain.pddl" problem="problem.pddl" scene="scene.xml"/>
  <objects>
    <robot pddl="arm" scene="arm"/>
    <object pddl="block" scene="block"/>
    <region pddl="start" scene="start"/>
    <region pddl="goal" scene="goal"/>
  </objects>
  <predicates>
    <predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/>
    <predicate name="free" test="hand-empty"/>
  </predicates>
  <actions>
    <pick name="pick" robot="?r" object="?i" region="?a"/>
    <place name="place" robot="?r" object="?i" region="?a"/>
  </actions>
</tamp>
"""


def test_a_robot_that_is_not_built_in_plans_and_runs(tmp_path: Path) -> None:
    shutil.copytree(Path(pybullet_data.getDataPath()) / "xarm", tmp_path / "robots" / "xarm")
    for name, text in (("scene.xml", OWN_SCENE), ("domain.pddl", OWN_DOMAIN),
                       ("problem.pddl", OWN_PROBLEM), ("tamp.xml", OWN_TAMP)):
        (tmp_path / name).write_text(text)
    scene = load_scene(tmp_path / "scene.xml")
    assert scene.robot.urdf.startswith(str(tmp_path.resolve()))
    result = run_scenario(str(tmp_path / "tamp.xml"),
                          RunOptions(perturbations=[Perturbation.parse("nudge@1")],
                                     snapshots=False, max_wall_s=120))
    assert result.outcome == "success", result.reason
    assert result.goal_verified and result.unplanned_contacts == []
