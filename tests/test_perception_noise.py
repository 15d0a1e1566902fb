"""Perception noise is not taken literally: the resting filter (objects seen on a support
are put exactly on it), and runs with noise that plan from what is perceived."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import resting_height, snap_resting, tilt
from tampbt.geometry.scene import parse_scene
from tampbt.robot.backend import Observation
from tampbt.robot.perception import BackendPerception

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"

# a table top at 0.625 with a tray on it, two 6 cm cubes, a 2 cm square region on cube_a
_SCENE = """<scene name="s">
  <robot name="r" urdf="pybullet_data:kuka_iiwa/model.urdf" end_effector="lbr_iiwa_link_7">
    <joints names="lbr_iiwa_joint_1"/>
  </robot>
  <object label="cube_a" xyz="0.3 0.3 0.655"><box size="0.04 0.04 0.06"/></object>
  <object label="cube_b" xyz="0.5 0 0.655"><box size="0.04 0.04 0.06"/></object>
  <region name="table_area" xyz="0.5 0 0.655" size="0.3 0.3 0.06"/>
  <region name="tray" xyz="0.3 0.3 0.655" size="0.14 0.14 0.06"/>
  <region name="on_a" on="cube_a" xyz="0 0 0.06" size="0.02 0.02 0.06"/>
</scene>
"""
SCENE = parse_scene(_SCENE)
TOP = 0.625  # the table top: the regions' bottom


def test_resting_height_is_the_origin_above_the_lowest_corner() -> None:
    assert resting_height(SCENE, SCENE.object("cube_a")) == pytest.approx(0.03)


def test_a_cube_seen_inside_its_tray_is_put_on_it() -> None:
    # the case: 3 mm noise, the cube seen 2.4 mm inside the tray's bottom
    seen = {"cube_a": Pose((0.302, 0.299, 0.655 - 0.0024)),
            "cube_b": Pose((0.5, 0.001, 0.655 + 0.004))}
    out = snap_resting(SCENE, seen, tolerance=0.009)
    assert out["cube_a"].position == pytest.approx((0.302, 0.299, TOP + 0.03))
    assert out["cube_b"].position == pytest.approx((0.5, 0.001, TOP + 0.03))


def test_roll_and_pitch_are_zeroed_yaw_kept_when_nearly_upright() -> None:
    seen = Pose.from_xyz_rpy((0.5, 0.0, 0.657), (0.02, -0.03, 0.7))
    out = snap_resting(SCENE, {"cube_b": seen}, tolerance=0.009)["cube_b"]
    assert tilt(out) == pytest.approx(0.0, abs=1e-9)
    assert out.yaw() == pytest.approx(seen.yaw(), abs=1e-9)


@pytest.mark.parametrize(("label", "pose", "held"), [
    ("cube_b", Pose((0.5, 0.0, 0.655 + 0.02)), None),  # 2 cm up: lifted or falling
    ("cube_b", Pose((0.5, 0.0, 0.655 - 0.02)), None),  # 2 cm in: not noise
    ("cube_b", Pose.from_xyz_rpy((0.5, 0.0, 0.655), (0.5, 0.0, 0.0)), None),  # toppling
    ("cube_b", Pose((0.5, 0.0, 0.657)), "cube_b"),  # in the hand
    ("cube_b", Pose((0.9, 0.9, 0.657)), None),  # outside every region
])
def test_what_does_not_rest_on_a_support_is_left_as_seen(label: str, pose: Pose,
                                                         held: str | None) -> None:
    assert snap_resting(SCENE, {label: pose}, tolerance=0.009, held=held)[label] == pose


def test_a_stack_is_snapped_from_the_bottom_up() -> None:
    # cube_b on cube_a (in the region on it): it lands on cube_a's snapped top
    seen = {"cube_a": Pose((0.3, 0.3, 0.655 - 0.003)),
            "cube_b": Pose((0.301, 0.3, 0.655 + 0.06 + 0.005))}
    out = snap_resting(SCENE, seen, tolerance=0.009)
    assert out["cube_a"].position[2] == pytest.approx(TOP + 0.03)
    assert out["cube_b"].position[2] == pytest.approx(TOP + 0.06 + 0.03)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-0.0089, 0.0089), min_size=3, max_size=3))
def test_any_error_within_the_tolerance_is_taken_out_of_the_height(
        error: list[float]) -> None:
    seen = Pose(tuple(np.add((0.3, 0.3, 0.655), error).tolist()))
    out = snap_resting(SCENE, {"cube_a": seen}, tolerance=0.009)["cube_a"]
    assert out.position[2] == pytest.approx(TOP + 0.03)
    assert out.position[:2] == pytest.approx(seen.position[:2])


class _Still:
    """A backend whose two cubes stand still where the scene has them."""

    object_labels = ("cube_a", "cube_b")

    def object_pose(self, label: str) -> Pose:
        return SCENE.object(label).pose

    def held_object(self) -> str | None:
        return None

    def base_pose(self) -> None:
        return None

    def configuration(self) -> np.ndarray:
        return np.zeros(1)


def _observe(noise: float, scene: bool) -> Observation:
    perception = BackendPerception(_Still(), position_noise=noise, seed=3,  # type: ignore[arg-type]
                                   scene=SCENE if scene else None)
    return perception.observe()


def test_perception_with_noise_reports_resting_objects_on_their_support() -> None:
    for _ in range(20):
        obs = _observe(0.003, scene=True)
        for label in ("cube_a", "cube_b"):
            pose, truth = obs.object_poses[label], SCENE.object(label).pose
            assert pose.position[2] == pytest.approx(TOP + 0.03)  # exact on the table
            assert math.dist(pose.position[:2], truth.position[:2]) > 0  # x, y still noisy


def test_perception_without_noise_is_ground_truth_untouched() -> None:
    obs = _observe(0.0, scene=True)
    assert obs.object_poses == {label: SCENE.object(label).pose for label in _Still.object_labels}
    # and without a scene noise stays as drawn (nothing to snap onto)
    assert _observe(0.003, scene=False).object_poses["cube_a"].position[2] != TOP + 0.03


# ---------------------------------------------------------------- runs with noise
@pytest.mark.parametrize("config", ["xarm_tamp.xml", "kuka_tamp.xml"])
def test_trays_task_with_noise_nudge_and_drop_succeeds(config: str) -> None:
    # the case: replanning from noisy perception must not take a cube resting in
    # its tray as in collision with the table
    opts = RunOptions(perturbations=[Perturbation.parse("nudge@1"), Perturbation.parse("drop@8")],
                      position_noise=0.003, seed=0, max_wall_s=120, snapshots=False)
    result = run_scenario(str(TASKS / config), opts)
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []


def test_the_state_replanned_from_has_resting_objects_on_their_support(
        tmp_path: Path) -> None:
    # replanning the task from noisy perception: the perceived scene it plans in (its
    # record, replan-1/scene.xml) has both boxes exactly on the table (before the filter
    # one was seen 2.3 mm inside it), noisy only in x and y
    from tampbt.geometry.scene import read_scene

    opts = RunOptions(perturbations=[Perturbation.parse("nudge@1")], position_noise=0.003,
                      seed=0, strategy="replan-always", record_dir=tmp_path,
                      snapshots=False, max_wall_s=120)
    result = run_scenario(str(TASKS / "xarm_tamp.xml"), opts)
    assert result.replans["task"] >= 1
    assert result.outcome == "success", result.reason
    perceived = read_scene(tmp_path / "replan-1" / "scene.xml")
    for body in perceived.objects:
        assert body.pose.position[2] == pytest.approx(0.655, abs=1e-9), body.label
        assert tilt(body.pose) == pytest.approx(0.0, abs=1e-6), body.label
