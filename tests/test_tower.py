"""The built-in ``tower`` example: three blocks stacked on regions that sit on top of them.

End to end through the CLI (``tampbt plan tower``) and the run API (the simulator's own
poses, read once the last block has settled), plus the region-on-object resolution
(:mod:`tampbt.geometry.regions`) and its errors.
"""

from __future__ import annotations

import html
import itertools
import json
import math
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import assert_one_line_error, assert_trees_load_in_btcpp, btcpp_harness, run_cli
from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at, scene_region, supports, upright_frame
from tampbt.geometry.scene import parse_scene
from tampbt.geometry.world import CollisionWorld
from tampbt.robot.sim import SimBackend
from tampbt.scenarios import load_scene
from tampbt.tamp.solution import TampSolution

PLAN = ["(pick panda block_a table)", "(place panda block_a tower_base)",
        "(pick panda block_b table)", "(stack panda block_b on_block_a block_a)",
        "(pick panda block_c table)", "(stack panda block_c on_block_b block_b)"]
BLOCK = 0.05  # the blocks' edge (m), tower_table.xml
TABLE_TOP = 0.625


# ------------------------------------------------------------------ planned
@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tower") / "bt"
    result = run_cli("plan", "tower", "-o", str(out), "--no-pictures", timeout=300)
    assert result.returncode == 0, result.stderr
    return out


def test_tower_plans_six_collision_free_actions(planned: Path) -> None:
    solution = TampSolution.from_json((planned / "solution.json").read_text())
    assert solution.plan.lines() == PLAN
    assert [s.kind for s in solution.steps] == ["pick", "place"] * 3
    scene = load_scene("tower-table")
    # each stack lands on the block below where that block was put, not where it started
    placed = {s.object: s.nominal_pose for s in solution.steps if s.kind == "place"}
    for lower, upper in (("block_a", "block_b"), ("block_b", "block_c")):
        assert math.dist(placed[lower].position[:2], placed[upper].position[:2]) < 1e-3
    assert scene.region("tower_base").contains(placed["block_a"].position, 0.01)
    world = CollisionWorld(scene)
    try:
        q = np.asarray(world.spec.home_configuration)
        for step in solution.steps:
            for motion in step.motions:
                if motion.trajectory is None:
                    world.set_configuration(q)
                    if motion.name == "close":
                        assert step.object is not None and step.grasp_pose is not None
                        world.attach(step.object, step.grasp_pose)
                    else:
                        world.detach(step.object)
                    continue
                traj = motion.trajectory
                assert np.allclose(traj.start, q, atol=1e-6), f"{step.node_name}/{motion.name}"
                for t in np.linspace(0, traj.duration, 40):
                    sample = traj.sample(t)
                    assert not world.in_collision(sample), f"{step.node_name}/{motion.name} t={t}"
                q = np.asarray(traj.end)
    finally:
        world.close()


def test_tower_trees_load_in_behaviortree_cpp(planned: Path) -> None:
    assert_trees_load_in_btcpp(btcpp_harness(), planned)


# ------------------------------------------------------------------ run in the simulator
class _Settled(SimBackend):
    """The in-process simulation; when the run closes it, the world is left to settle for
    a second (the last block was just let go) and the objects' poses are kept."""

    final: ClassVar[dict[str, Pose]] = {}

    def close(self) -> None:
        if hasattr(self, "_world"):
            self.advance(1.0)
            _Settled.final = {label: self.object_pose(label) for label in self.object_labels}
        super().close()


def _run(record: Path, *perturb: str) -> tuple[dict, dict[str, Pose]]:
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.runner import Runner, RunOptions
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    problem = load_tamp_problem(resolve_config("tower"))
    options = RunOptions(perturbations=[Perturbation.parse(p) for p in perturb],
                         record_dir=record, snapshots=False)
    _Settled.final = {}
    result = Runner(problem, options,
                    backend_factory=lambda pr, o: _Settled(pr.scene, seed=o.seed)).run()
    return result.to_json(), dict(_Settled.final)


def _assert_tower_stands(poses: dict[str, Pose]) -> None:
    order = ("block_a", "block_b", "block_c")
    for level, label in enumerate(order):
        pose = poses[label]
        z_axis = pose.matrix()[:3, 2]
        assert z_axis[2] > math.cos(0.05), f"{label} tilted: {pose}"  # upright
        expected_z = TABLE_TOP + BLOCK / 2 + level * BLOCK
        assert pose.position[2] == pytest.approx(expected_z, abs=0.004), label
    for lower, upper in itertools.pairwise(order):
        gap = math.dist(poses[lower].position[:2], poses[upper].position[:2])
        assert gap < 0.02, f"{upper} is {gap:.3f} m off {lower}"


def test_tower_runs_nominally(tmp_path: Path) -> None:
    summary, poses = _run(tmp_path / "nominal")
    assert summary["outcome"] == "success", summary["reason"]
    assert "verified in the simulator" in summary["reason"]
    assert summary["plan"] == PLAN
    assert summary["replans"] == {"motion": 0, "task": 0}
    assert summary["unplanned_contacts"] == []
    _assert_tower_stands(poses)


@pytest.mark.parametrize("at", [
    9.0,  # block_b being grasped: lookahead replans both stacks at once
    10.5,  # the pick's retreat: the stack's transport sees it when it starts
    12.0,  # during the stack's transport: it stops and is replanned from there
])
def test_tower_follows_a_nudged_base_block(tmp_path: Path, at: float) -> None:
    # block_a stands on the base, block_b is not placed yet: the stack of block_b (and
    # then block_c) must go to where block_a is now
    summary, poses = _run(tmp_path / "nudge", f"nudge:block_a@{at}")
    assert summary["outcome"] == "success", summary["reason"]
    assert summary["perturbations"][0]["applied"], summary["perturbations"]
    assert summary["replans"]["motion"] >= 1 and summary["replans"]["task"] == 0
    replans = [e["message"] for e in summary["events"] if e["kind"] == "replan_motion"]
    assert any("STACK4" in m and "on_block_a" in m for m in replans), replans
    assert summary["unplanned_contacts"] == []
    _assert_tower_stands(poses)
    # block_a really was moved away from where the plan put it (3.5 cm), and the tower
    # was built on it there
    states = [json.loads(line) for line in
              (tmp_path / "nudge" / "states.jsonl").read_text().splitlines()]
    before = next(s["objects"]["block_a"] for s in states
                  if s.get("type") == "state" and s.get("node") == "PICK3")
    assert math.dist(before[:2], poses["block_a"].position[:2]) > 0.025


def test_tower_redoes_a_dropped_block(tmp_path: Path) -> None:
    # block_b slips out of the gripper while lifted: the pick is redone, and the stacks
    # are predicted from the plan (block_b on block_a), not from where block_b lies now
    summary, poses = _run(tmp_path / "drop", "drop@8")
    assert summary["outcome"] == "success", summary["reason"]
    assert summary["perturbations"][0]["effect"] == "dropped block_b"
    assert summary["replans"]["task"] == 0
    assert summary["unplanned_contacts"] == []
    _assert_tower_stands(poses)


@pytest.mark.parametrize(("at", "served"), [
    (0.1, "block_a, block_b, block_c"),  # before the first pick: the whole tower
    (8.0, "block_b, block_c"),  # block_a placed by the robot: the rest built on it
])
def test_someone_else_builds_the_tower_from_the_bottom_up(tmp_path: Path, at: float,
                                                           served: str) -> None:
    summary, poses = _run(tmp_path / "goal", f"goal@{at}")
    (p,) = summary["perturbations"]
    assert p["applied"] and p["effect"] == f"someone served {served}", p
    assert summary["outcome"] == "success", summary["reason"]
    assert summary["replans"] == {"motion": 0, "task": 0}
    assert summary["sim_time_s"] < at + 2.0  # the goal holds: no more motion
    assert summary["unplanned_contacts"] == []
    _assert_tower_stands(poses)


@pytest.mark.parametrize(("at", "why"), [
    (3.0, "block_b goes on block_a, which is in the hand"),
    (13.0, "block_c goes on block_b, which is in the hand"),
])
def test_a_tower_level_on_a_block_in_the_hand_is_not_served(tmp_path: Path, at: float,
                                                            why: str) -> None:
    summary, poses = _run(tmp_path / "goal", f"goal@{at}")
    (p,) = summary["perturbations"]
    assert not p["applied"] and why in p["effect"], p
    assert summary["outcome"] == "success", summary["reason"]  # the robot builds it
    _assert_tower_stands(poses)


# ------------------------------------------------------------------ region on an object
_SCENE = """<scene name="s">
  <robot name="r" urdf="pybullet_data:kuka_iiwa/model.urdf" end_effector="lbr_iiwa_link_7">
    <joints names="lbr_iiwa_joint_1"/>
  </robot>
  <object label="box" xyz="{xyz}" quat="{quat}"><box size="0.05 0.05 0.05"/></object>
  <region name="top" on="{on}" xyz="0.01 0 0.05" size="0.02 0.02 0.05"/>
  <region name="floor" xyz="0 0 0" size="1 1 0"/>
</scene>
"""


def _scene(xyz: str = "0.5 0 0.1", quat: str = "0 0 0 1", on: str = "box"):  # type: ignore[no-untyped-def]
    return parse_scene(_SCENE.format(xyz=xyz, quat=quat, on=on), "s.xml")


def test_region_on_an_object_is_given_in_its_upright_frame() -> None:
    # the box turned a quarter turn about z and tipped 0.3 rad about its x: the region
    # follows the position and the yaw, and stays level
    tipped = Pose.from_xyz_rpy((0.5, 0.0, 0.1), (0.3, 0.0, math.pi / 2))
    scene = _scene(quat=" ".join(str(v) for v in tipped.quaternion))
    top = scene.region("top")
    assert top.on == "box" and top.offset is not None
    assert top.pose.position == pytest.approx((0.5, 0.01, 0.15), abs=1e-9)
    assert top.pose.yaw() == pytest.approx(math.pi / 2)
    assert top.pose.matrix()[2, 2] == pytest.approx(1.0)  # level
    moved = region_at(top, {"box": Pose.planar(1.0, 2.0, 0.0, 0.3)})
    assert moved.pose.position == pytest.approx((1.01, 2.0, 0.35))
    assert moved.size == top.size and moved.name == "top"
    assert moved.contains((1.01, 2.0, 0.35)) and not top.contains((1.01, 2.0, 0.35))
    # not perceived: where it was declared; a fixed region never moves
    assert region_at(top, {}) == top
    floor = scene.region("floor")
    assert region_at(floor, {"box": Pose.planar(9, 9, 0)}) is floor
    assert scene_region(scene, "top", {"box": Pose.planar(1.0, 2.0, 0.0)}).pose == (
        region_at(top, {"box": Pose.planar(1.0, 2.0, 0.0)}).pose)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(x=st.floats(-2, 2), y=st.floats(-2, 2), z=st.floats(0, 2),
       roll=st.floats(-0.5, 0.5), pitch=st.floats(-0.5, 0.5), yaw=st.floats(-3.1, 3.1))
def test_a_region_on_an_object_keeps_its_offset_above_it(x: float, y: float, z: float,
                                                       roll: float, pitch: float,
                                                       yaw: float) -> None:
    support = Pose.from_xyz_rpy((x, y, z), (roll, pitch, yaw))
    region = region_at(_scene().region("top"), {"box": support})
    # the offset is in the object's upright frame: the same height above it, whatever
    # the tilt, and the same horizontal distance
    assert region.pose.position[2] - z == pytest.approx(0.05, abs=1e-9)
    assert math.dist(region.pose.position[:2], (x, y)) == pytest.approx(0.01, abs=1e-9)
    assert upright_frame(support).matrix()[2, 2] == pytest.approx(1.0)


def test_the_objects_under_a_tower_level_are_its_supports() -> None:
    scene = load_scene("tower-table")
    stacked = {"block_a": Pose((0.5, -0.1, 0.65)), "block_b": Pose((0.505, -0.1, 0.70)),
               "block_c": Pose((0.4, 0.28, 0.65))}
    assert supports(scene, scene.region("on_block_b"), stacked) == ("block_b", "block_a")
    assert supports(scene, scene.region("on_block_c"), stacked) == ("block_c",)
    assert supports(scene, scene.region("tower_base"), stacked) == ()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(on=st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x2FF), max_size=10))
def test_any_on_attribute_is_an_object_or_an_error_at_its_line(on: str) -> None:
    try:
        region = _scene(on=html.escape(on, quote=True)).region("top")
    except InputError as error:
        assert error.line == 6 and on.strip() not in ("", "box"), error
        return
    assert on.strip() in ("", "box")
    assert region.on == (on.strip() or None)


def test_clear_is_perceived_from_the_regions_on_a_block() -> None:
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.kinds.place import object_clear
    from tampbt.tamp.problem import GeometricState, load_tamp_problem

    problem = load_tamp_problem(resolve_config("tower"))
    scene = problem.scene
    # block_c put on block_a where block_a stands on the table (a perturbation did it)
    poses = {label: scene.object(label).pose for label in ("block_a", "block_b", "block_c")}
    a = poses["block_a"].position
    poses["block_c"] = Pose((a[0] + 0.004, a[1], a[2] + BLOCK))
    assert not object_clear(scene, "block_a", poses, None)
    assert object_clear(scene, "block_c", poses, None)
    assert object_clear(scene, "block_a", poses, "block_c")  # the one on top is in the hand
    assert not object_clear(scene, "block_c", poses, "block_c")  # held: not clear
    state = {str(atom) for atom in problem.symbolic_state(GeometricState(poses)).atoms}
    assert {"(clear block_b)", "(clear block_c)", "(on block_c on_block_a)"} <= state
    assert "(clear block_a)" not in state
    # block_a nudged from under it: clear again, block_c in no region on it
    poses["block_a"] = Pose((a[0] + 0.035, a[1], a[2]))
    assert object_clear(scene, "block_a", poses, None)


def test_on_an_unknown_object_is_an_error_naming_file_and_line(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"s\.xml:6: region 'top': on='crate' is no object"):
        _scene(on="crate")
    path = tmp_path / "bad.xml"
    path.write_text(_SCENE.format(xyz="0.5 0 0.1", quat="0 0 0 1", on="crate"))
    picture = tmp_path / "bad.png"
    result = run_cli("snapshot", str(path), "-o", str(picture))
    line = assert_one_line_error(result, "bad.xml:6", "on='crate'")
    assert "objects: box" in result.stderr, line
    assert not picture.exists()
