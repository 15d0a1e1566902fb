"""Base-only robots: a mobile base without an arm that picks by attaching (docs/robots.md,
"A robot without an arm"), and the built-in ``rooms`` task (a cart carries two crates from
room 2 to room 1)."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import (
    REPO,
    assert_one_line_error,
    assert_trees_load_in_btcpp,
    btcpp_harness,
    replay_motions_collision_free,
    run_cli,
)
from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import BASE_ONLY_LINK, parse_scene, read_scene
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner, check_trajectory
from tampbt.robot.backend import SkillStatus
from tampbt.robot.sim import SimBackend
from tampbt.tamp.solution import TampSolution

SCENARIOS = REPO / "src" / "tampbt" / "scenarios"
ROOMS = SCENARIOS / "rooms.xml"
TASKS = SCENARIOS / "tasks"
PLAN = ["(move cart room1 room2)", "(pick cart crate1 room2)", "(move cart room2 room1)",
        "(place cart crate1 room1)", "(move cart room1 room2)", "(pick cart crate2 room2)",
        "(move cart room2 room1)", "(place cart crate2 room1)"]


@pytest.fixture(scope="module")
def rooms_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rooms") / "plan"
    result = run_cli("plan", "rooms", "-o", str(out), "--no-pictures")
    assert result.returncode == 0, result.stderr
    return out


def test_rooms_plans_eight_actions_with_collision_free_base_motions(rooms_plan: Path) -> None:
    solution = TampSolution.from_json((rooms_plan / "solution.json").read_text())
    assert [str(a.action) for a in solution.steps] == PLAN
    for step in solution.steps:
        if step.kind == "pick":  # drive beside the crate, attach it: no arm motions
            assert [m.name for m in step.motions] == ["approach", "close"]
            assert step.grasp in ("minus_x", "plus_x", "minus_y", "plus_y")
        elif step.kind == "place":
            assert [m.name for m in step.motions] == ["transport", "open"]
            region = read_scene(ROOMS).region("room1_area")
            assert step.nominal_pose is not None
            assert region.contains(step.nominal_pose.position, 0.01)
    replay_motions_collision_free(ROOMS, solution, group="base")


def test_rooms_trees_load_in_behaviortree_cpp(rooms_plan: Path) -> None:
    assert_trees_load_in_btcpp(btcpp_harness(), rooms_plan)


def _final_state(record: Path) -> dict[str, list[float]]:
    states = [json.loads(line) for line in (record / "states.jsonl").read_text().splitlines()]
    last = [s for s in states if s.get("type") == "state"][-1]
    assert last["held"] is None
    return dict(last["objects"])


@pytest.mark.parametrize("perturb", [None, "nudge@1"])
def test_rooms_runs_in_simulation(tmp_path: Path, perturb: str | None) -> None:
    record = tmp_path / "run"
    args = ["run", "rooms", "--record", str(record)]
    if perturb:
        args += ["--perturb", perturb]
    result = run_cli(*args, timeout=180)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((record / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"], summary["reason"]
    assert summary["plan"] == PLAN
    assert summary["unplanned_contacts"] == []
    if perturb:  # the nudged crate's grasp was derived again from where it lies
        assert summary["perturbations"][0]["applied"], summary["perturbations"]
        assert summary["replans"]["motion"] >= 1
    room1 = read_scene(ROOMS).region("room1_area")
    for label, pose in _final_state(record).items():
        assert room1.contains(pose[:3], 0.01), (label, pose)
        assert abs(pose[2] - 0.15) < 0.01, (label, pose)  # at rest on the floor, upright
        assert Pose.of(pose[:3], pose[3:]).angle_distance(
            Pose.planar(0, 0, Pose.of(pose[:3], pose[3:]).yaw())) < 0.05


CONFIGURED = """\
  <configurations only="true">
    <configured action="(move cart room1 room2)" base="1.5 0 0"/>
    <configured action="(move cart room2 room1)" base="-1.5 0 0"/>
    <configured action="(pick cart crate1 room2)" base="{pick1}"/>
    <configured action="(place cart crate1 room1)" base="-1.88 1.0 3.14159"/>
    <configured action="(pick cart crate2 room2)" base="1.33 -1.0 0"/>
    <configured action="(place cart crate2 room1)" base="-1.88 -1.0 3.14159"/>
  </configurations>
</tamp>
"""


def _configured(tmp_path: Path, pick1: str) -> Path:
    for name in ("rooms_domain.pddl", "rooms_problem.pddl"):
        shutil.copy(TASKS / name, tmp_path / name)
    text = (TASKS / "rooms_tamp.xml").read_text().replace("</tamp>\n", "")
    config = tmp_path / "tamp.xml"
    config.write_text(text + CONFIGURED.format(pick1=pick1))
    return config


def test_explicit_base_configurations_run_without_arm_configurations(tmp_path: Path) -> None:
    record = tmp_path / "run"
    result = run_cli("run", str(_configured(tmp_path, "1.33 1.0 0")), "--record", str(record),
                     timeout=180)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((record / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["plan"] == PLAN
    assert summary["unplanned_contacts"] == []
    finals = _final_state(record)
    # the crates end where the configured base poses put them: 0.47 m in front of the base
    for label, y in (("crate_a", 1.0), ("crate_b", -1.0)):
        assert math.dist(finals[label][:2], (-1.88 - 0.47, y)) < 0.02, finals[label]


def test_configured_pick_out_of_reach_names_the_gap(tmp_path: Path) -> None:
    result = run_cli("plan", str(_configured(tmp_path, "1.1 1.0 0")), "-o",
                     str(tmp_path / "out"))
    line = assert_one_line_error(result, "(pick cart crate1 room2)")
    assert "0.250 m from crate_a, beyond the gripper's reach 0.05 m" in line


# ---------------------------------------------------------------------- scene and sim units

def test_shapes_only_robot_is_its_platform_and_grasps_beside_the_object() -> None:
    scene = read_scene(ROOMS)
    cart = scene.robot
    assert cart.base_only and cart.joints == () and cart.end_effector == BASE_ONLY_LINK
    assert cart.gripper is not None and cart.gripper.attaches and cart.gripper.reach == 0.05
    grasp = scene.object("crate_a").grasp("minus_x").pose  # base frame in the crate frame
    assert grasp.position == pytest.approx((-(0.15 + 0.3 + 0.02), 0.0, 0.0))
    with CollisionWorld(scene) as world:
        assert world.names == ("base_x", "base_y", "base_yaw")
        world.set_configuration((1.33, 1.0, 0.0))
        assert world.object_distance("crate_a") == pytest.approx(0.02, abs=1e-3)
        assert world.end_effector_pose().position == pytest.approx((1.33, 1.0, 0.0))


def test_attach_gripper_in_simulation_needs_an_object_within_reach() -> None:
    scene = read_scene(ROOMS)
    with SimBackend(scene) as sim:  # at home, 3 m from the crates
        state = sim.close_gripper().state()
        assert state.status is SkillStatus.FAILED
        assert "no object within the attach gripper's reach 0.05 m" in state.message
        assert sim.held_object() is None
        assert sim.open_gripper().state().status is SkillStatus.SUCCEEDED


def test_a_urdf_without_movable_joints_rides_on_the_base(tmp_path: Path) -> None:
    (tmp_path / "cart.urdf").write_text(
        '<robot name="cart"><link name="body"><collision><origin xyz="0 0 0.11"/>'
        '<geometry><box size="0.6 0.45 0.2"/></geometry></collision></link></robot>')
    text = ROOMS.read_text().replace('<robot name="cart">',
                                     '<robot name="cart" urdf="cart.urdf" end_effector="body">')
    text = text.replace('<box size="0.6 0.45 0.2" xyz="0 0 0.11" rgba="0.2 0.4 0.8 1"/>', "")
    text = text.replace('<box size="0.1 0.3 0.1" xyz="0.2 0 0.26" rgba="0.9 0.9 0.9 1"/>', "")
    scene = parse_scene(text, str(tmp_path / "rooms.xml"), tmp_path)
    with CollisionWorld(scene) as world:
        world.set_configuration((0.0, 0.0, 0.0))  # in the middle wall's door
        assert not world.in_collision()
        world.set_configuration((0.0, 1.0, 0.0))  # the URDF's box inside the wall
        assert world.in_collision()
        world.set_configuration((1.33, 1.0, 0.0))  # its front 2 cm from crate_a
        assert world.object_distance("crate_a") == pytest.approx(0.02, abs=1e-3)
        world.attach("crate_a")  # the crate rides on the root link (the end effector)
        world.set_configuration((1.0, 0.5, 0.5))
        carried = world.object_pose("crate_a")
        assert carried.position[:2] == pytest.approx(
            (Pose.planar(1.0, 0.5, 0.5) @ Pose((0.47, 0, 0.15), (0, 0, 0, 1))).position[:2])


def test_fixed_yaw_base_plans_over_x_and_y_only() -> None:
    text = ROOMS.read_text().replace('y="-1.9 1.9" home', 'y="-1.9 1.9" yaw="0 0" home')
    scene = parse_scene(text, str(ROOMS), ROOMS.parent)
    with CollisionWorld(scene) as world:
        trajectory = MotionPlanner(world).plan(world.home, (1.2, -0.2, 0.0), group="base")
        assert {round(p[2], 12) for p in trajectory.positions} == {0.0}
        check_trajectory(world, trajectory, resolution=0.01)


def _rooms_with(old: str, new: str, tmp_path: Path) -> Path:
    text = ROOMS.read_text()
    assert old in text
    path = tmp_path / "scene.xml"
    path.write_text(text.replace(old, new))
    return path


GRIPPER = '<gripper type="attach" reach="0.05" lift="0.01"/>'


@pytest.mark.parametrize(("gripper", "needle"), [
    ('<gripper type="suction"/>', "gripper type must be fingers or attach, got 'suction'"),
    ('<gripper type="attach" reach="2"/>', "'reach' of <gripper> must be in (0, 1] m"),
    ('<gripper type="attach" lift="-0.1"/>', "'lift' of <gripper> must be in [0, 0.1] m"),
    ('<gripper type="attach" joints="j"/>', "unknown attribute 'joints'"),
])
def test_bad_attach_gripper_names_file_and_line(tmp_path: Path, gripper: str,
                                                needle: str) -> None:
    scene = _rooms_with(GRIPPER, gripper, tmp_path)
    result = run_cli("snapshot", str(scene), "-o", str(tmp_path / "x.png"))
    assert_one_line_error(result, f"{scene}:14", needle)
    assert not (tmp_path / "x.png").exists()


def test_attach_gripper_on_an_arm_is_refused(tmp_path: Path) -> None:
    text = (SCENARIOS / "panda_table.xml").read_text()
    start = text.index("<gripper")
    end = text.index("/>", start) + 2
    path = tmp_path / "scene.xml"
    path.write_text(text[:start] + '<gripper type="attach"/>' + text[end:])
    with pytest.raises(InputError, match="is for a base-only robot") as info:
        read_scene(path)
    assert info.value.file == str(path) and info.value.line is not None


def test_robot_without_urdf_needs_a_mobile_base(tmp_path: Path) -> None:
    path = tmp_path / "scene.xml"
    path.write_text('<scene>\n<robot name="r"/>\n</scene>\n')
    result = run_cli("snapshot", str(path), "-o", str(tmp_path / "x.png"))
    assert_one_line_error(result, f"{path}:2", "needs attribute 'urdf'", "mobile_base")


def test_pick_without_any_gripper_stays_an_error(tmp_path: Path) -> None:
    scene = _rooms_with(GRIPPER, "", tmp_path)
    for name in ("rooms_domain.pddl", "rooms_problem.pddl"):
        shutil.copy(TASKS / name, tmp_path / name)
    config = tmp_path / "tamp.xml"
    config.write_text((TASKS / "rooms_tamp.xml").read_text().replace('scene="rooms"',
                                                                      f'scene="{scene}"'))
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"))
    assert_one_line_error(result, f"{config}:", "needs a gripper", "cart")
    assert not (tmp_path / "out").exists()


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=-2.0, max_value=2.0, allow_nan=False))
def test_reach_is_accepted_exactly_in_its_range(reach: float) -> None:
    text = ROOMS.read_text().replace('reach="0.05"', f'reach="{reach!r}"')
    try:
        scene = parse_scene(text, str(ROOMS), ROOMS.parent)
    except InputError as error:
        assert not 0 < reach <= 1.0, error
        assert error.line == 14
    else:
        assert 0 < reach <= 1.0
        assert scene.robot.gripper is not None and scene.robot.gripper.reach == reach
