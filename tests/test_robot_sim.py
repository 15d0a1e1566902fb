"""The pybullet simulation backend and its perception: physics at rest, trajectory
tracking, cancelling, real grasps with the TAMP solution's motions, perturbations, the
mobile base, seeded perception noise."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import pytest

from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import SkillHandle, SkillState, SkillStatus
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.scenarios import load_scene
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import Motion, TampSolution

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"


# --------------------------------------------------------------------------- helpers


def run(sim: SimBackend, handle: SkillHandle, limit: float = 20.0,
        dt: float = 0.02) -> list[SkillState]:
    """Advance until the skill is over; the states seen on the way."""
    states = [handle.state()]
    end = sim.time + limit
    while handle.state().status is SkillStatus.RUNNING:
        assert sim.time < end, f"skill still running after {limit} s: {handle.state()}"
        sim.advance(dt)
        states.append(handle.state())
    return states


def execute(sim: SimBackend, motions: Sequence[Motion]) -> None:
    """Run motions in order (trajectories, gripper commands); each must succeed."""
    for motion in motions:
        if motion.trajectory is not None:
            handle = sim.follow_trajectory(motion.trajectory)
        elif motion.name == "close":
            handle = sim.close_gripper()
        else:
            handle = sim.open_gripper()
        final = run(sim, handle)[-1]
        assert final.status is SkillStatus.SUCCEEDED, (motion.name, final)


@pytest.fixture(scope="module")
def rearrange() -> TampSolution:
    return solve_tamp(load_tamp_problem(str(TASKS / "rearrange_tamp.xml")))


@pytest.fixture(scope="module")
def bartender() -> TampSolution:
    return solve_tamp(load_tamp_problem(str(TASKS / "bartender_tamp.xml")))


@pytest.fixture
def table_sim() -> Iterator[SimBackend]:
    sim = SimBackend(load_scene("panda-table"))
    yield sim
    sim.close()


@pytest.fixture(scope="module")
def reach_trajectory() -> Trajectory:
    """A planned arm trajectory on panda-table, home to the scene's query goal."""
    scene = load_scene("panda-table")
    with CollisionWorld(scene) as world:
        goal = scene.queries[0].goal
        return MotionPlanner(world).plan(world.home, goal)


# --------------------------------------------------------------------------- physics


@pytest.mark.parametrize("scene", ["panda-table", "bartender"])
def test_objects_rest_stably(scene: str) -> None:
    with SimBackend(load_scene(scene)) as sim:
        before = {label: sim.object_pose(label) for label in sim.object_labels}
        assert before
        sim.advance(2.0)
        assert sim.time == pytest.approx(2.0)
        for label, pose in before.items():
            moved = sim.object_pose(label).translation_distance(pose)
            assert moved < 0.005, (label, moved)
        # The robot holds its home configuration.
        assert np.allclose(sim.configuration(), sim.world.home, atol=0.01)


def test_trajectory_is_tracked(table_sim: SimBackend, reach_trajectory: Trajectory) -> None:
    sim, traj = table_sim, reach_trajectory
    handle = sim.follow_trajectory(traj)
    states = run(sim, handle)
    progress = [s.progress for s in states]
    assert progress[0] == 0.0 and progress[-1] == 1.0
    assert all(b >= a for a, b in itertools.pairwise(progress))
    assert any(0.3 < p < 0.7 for p in progress)
    assert states[-1].status is SkillStatus.SUCCEEDED, states[-1]
    assert np.abs(sim.configuration() - np.array(traj.end)).max() < 0.02
    assert sim.time >= traj.duration


def test_cancel_stops_the_arm(table_sim: SimBackend, reach_trajectory: Trajectory) -> None:
    sim = table_sim
    handle = sim.follow_trajectory(reach_trajectory)
    sim.advance(reach_trajectory.duration / 2)
    moving = sim.configuration()
    handle.cancel()
    handle.cancel()  # idempotent
    assert handle.state().status is SkillStatus.CANCELLED
    sim.advance(0.3)
    held = sim.configuration()
    sim.advance(0.5)
    assert np.abs(sim.configuration() - held).max() < 1e-3
    assert np.abs(held - moving).max() < 0.05  # stopped near where it was cancelled
    assert np.abs(held - np.array(reach_trajectory.end)).max() > 0.1


def test_unknown_joint_fails_at_once(table_sim: SimBackend) -> None:
    traj = Trajectory(("base_x",), ((0.0,), (1.0,)), (0.0, 1.0))
    state = table_sim.follow_trajectory(traj).state()
    assert state.status is SkillStatus.FAILED
    assert "base_x" in state.message


def test_runs_are_deterministic(reach_trajectory: Trajectory) -> None:
    results = []
    for _ in range(2):
        with SimBackend(load_scene("panda-table")) as sim:
            sim.follow_trajectory(reach_trajectory)
            sim.advance(reach_trajectory.duration / 2)
            results.append((sim.configuration(), sim.object_pose("cube_red").position))
    assert np.array_equal(results[0][0], results[1][0])
    assert results[0][1] == results[1][1]


# --------------------------------------------------------------------------- grasping


def test_pick_and_place_with_the_tamp_motions(rearrange: TampSolution,
                                              table_sim: SimBackend) -> None:
    sim = table_sim
    pick, place = rearrange.steps[0], rearrange.steps[1]
    assert pick.kind == "pick" and pick.object == "cube_red"
    assert [m.name for m in pick.motions] == ["reach", "approach", "close", "lift", "retreat"]
    z0 = sim.object_pose("cube_red").position[2]
    execute(sim, pick.motions[:3])
    assert sim.held_object() == "cube_red"
    execute(sim, pick.motions[3:])
    assert sim.held_object() == "cube_red"
    assert sim.object_pose("cube_red").position[2] > z0 + 0.05  # lifted with the gripper
    assert place.kind == "place" and place.region == "shelf_left_top"
    execute(sim, place.motions)
    assert sim.held_object() is None
    sim.advance(0.5)
    position = sim.object_pose("cube_red").position
    assert sim.scene.region("shelf_left_top").contains(position, 0.02), position


def test_closing_on_nothing_fails(table_sim: SimBackend) -> None:
    state = run(table_sim, table_sim.close_gripper())[-1]
    assert state.status is SkillStatus.FAILED
    assert "nothing" in state.message
    assert table_sim.held_object() is None
    assert run(table_sim, table_sim.open_gripper())[-1].status is SkillStatus.SUCCEEDED


def test_drop_held_lets_the_object_fall(rearrange: TampSolution,
                                        table_sim: SimBackend) -> None:
    sim = table_sim
    execute(sim, rearrange.steps[0].motions[:4])
    assert sim.held_object() == "cube_red"
    lifted = sim.object_pose("cube_red").position[2]
    assert sim.drop_held() == "cube_red"
    assert sim.held_object() is None
    assert sim.drop_held() is None
    sim.advance(1.0)
    assert sim.object_pose("cube_red").position[2] < lifted - 0.05


# --------------------------------------------------------------------------- perturbations


def test_remove_object_hides_it(table_sim: SimBackend) -> None:
    perception = SimPerception(table_sim)
    assert "cube_blue" in perception.observe().object_poses
    table_sim.remove_object("cube_blue")
    table_sim.advance(0.1)
    assert "cube_blue" not in perception.observe().object_poses
    assert "cube_blue" not in table_sim.object_labels
    with pytest.raises(KeyError):
        table_sim.object_pose("cube_blue")


def test_set_object_pose_teleports(table_sim: SimBackend) -> None:
    target = Pose((0.6, 0.2, 0.645))
    table_sim.set_object_pose("cube_blue", target)
    table_sim.advance(0.5)
    assert table_sim.object_pose("cube_blue").translation_distance(target) < 0.005


def test_obstacle_in_the_way_fails_the_trajectory(table_sim: SimBackend,
                                                  reach_trajectory: Trajectory) -> None:
    sim, traj = table_sim, reach_trajectory
    with CollisionWorld(load_scene("panda-table")) as world:
        middle = world.end_effector_pose(traj.sample(traj.duration * 0.6))
    sim.add_obstacle("wall", (0.12, 0.12, 0.12), Pose(middle.position))
    with pytest.raises(ValueError):
        sim.add_obstacle("wall", (0.1, 0.1, 0.1), Pose())
    state = run(sim, sim.follow_trajectory(traj))[-1]
    assert state.status is SkillStatus.FAILED
    assert "tracking error" in state.message
    assert state.progress < 1.0


# --------------------------------------------------------------------------- mobile base


def test_bartender_drives_to_the_shelf(bartender: TampSolution) -> None:
    step = bartender.steps[0]
    assert step.kind == "move"
    (motion,) = step.motions
    assert motion.trajectory is not None and motion.group == "base"
    with SimBackend(load_scene("bartender")) as sim:
        arm = sim.configuration()[3:]
        state = run(sim, sim.follow_trajectory(motion.trajectory))[-1]
        assert state.status is SkillStatus.SUCCEEDED, state
        q = sim.configuration()
        assert sim.scene.region("at_shelf").contains((q[0], q[1], 0.0), 0.01)
        assert np.allclose(q[:3], motion.trajectory.end, atol=1e-6)
        assert np.abs(q[3:] - arm).max() < 0.01  # the arm rode along at home
        observation = SimPerception(sim).observe()
        assert observation.base == pytest.approx(tuple(q[:3]))
        # The arm went along: its hand is now past the base frame at x = 1 m.
        assert sim.end_effector_pose().position[0] > 1.0


def test_base_and_arm_together_turn_the_short_way() -> None:
    """One trajectory over base and arm columns; the yaw crosses +-pi without spinning."""
    names = ("base_x", "base_y", "base_yaw", "panda_joint1")
    with SimBackend(load_scene("bartender")) as sim:
        x, y, yaw = sim.configuration()[:3]
        turn = Trajectory(names[2:3], ((yaw,), (3.0,)), (0.0, 1.0))
        assert run(sim, sim.follow_trajectory(turn))[-1].status is SkillStatus.SUCCEEDED
        traj = Trajectory(names, ((x, y, 3.0, 0.0), (x + 0.3, y - 0.2, -3.0, 0.4)), (0.0, 1.5))
        handle = sim.follow_trajectory(traj)
        sim.advance(0.75)
        assert abs(abs(sim.configuration()[2]) - math.pi) < 0.01  # half way: through pi
        assert run(sim, handle)[-1].status is SkillStatus.SUCCEEDED
        q = sim.configuration()
        assert np.allclose(q[:3], (x + 0.3, y - 0.2, -3.0), atol=1e-9)
        assert abs(q[3] - 0.4) < 0.02
        far = Trajectory(names[:2], ((x + 2.0, y), (x + 2.1, y)), (0.0, 1.0))
        state = sim.follow_trajectory(far).state()
        assert state.status is SkillStatus.FAILED and "base_x" in state.message


def test_base_blocked_by_an_obstacle_fails(bartender: TampSolution) -> None:
    (motion,) = bartender.steps[0].motions
    assert motion.trajectory is not None
    with SimBackend(load_scene("bartender")) as sim:
        traj = motion.trajectory
        cx, cy = traj.sample(traj.duration * 0.6)[:2]  # on the way
        sim.add_obstacle("crate", (0.3, 0.3, 0.3), Pose((cx, cy, 0.15)))
        state = run(sim, sim.follow_trajectory(traj))[-1]
        assert state.status is SkillStatus.FAILED
        assert "base collides with crate" in state.message
        assert state.progress < 0.6
        stopped = sim.configuration()
        sim.advance(0.5)
        assert np.array_equal(sim.configuration()[:3], stopped[:3])
        # Stopped at the crate, not inside it: platform half width 0.25 + crate half 0.15.
        assert math.hypot(stopped[0] - cx, stopped[1] - cy) > 0.35


# --------------------------------------------------------------------------- perception


def test_perception_noise_is_seeded(table_sim: SimBackend) -> None:
    truth = SimPerception(table_sim).observe()
    a = SimPerception(table_sim, position_noise=0.01, seed=3)
    b = SimPerception(table_sim, position_noise=0.01, seed=3)
    c = SimPerception(table_sim, position_noise=0.01, seed=4)
    oa, ob, oc = a.observe(), b.observe(), c.observe()
    assert oa.object_poses == ob.object_poses
    assert oa.object_poses != oc.object_poses
    for label, pose in truth.object_poses.items():
        assert pose.position == table_sim.object_pose(label).position
        assert 0 < oa.object_poses[label].translation_distance(pose) < 0.06
    assert truth.held is None and truth.base is None
    assert np.array_equal(truth.configuration, table_sim.configuration())
    with pytest.raises(ValueError):
        SimPerception(table_sim, position_noise=-1.0)


def test_snapshot_writes_a_picture(table_sim: SimBackend, tmp_path: Path) -> None:
    from PIL import Image

    path = table_sim.snapshot(tmp_path / "sim.png", width=160, height=120)
    with Image.open(path) as image:
        assert image.size == (160, 120)
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
        assert len(np.unique(pixels, axis=0)) > 10  # not a blank frame


@pytest.mark.parametrize("task", ["rearrange", "bartender"])
def test_whole_plan_executes(task: str, request: pytest.FixtureRequest) -> None:
    """Every motion of every step, in order: each place leaves its object in its region."""
    solution: TampSolution = request.getfixturevalue(task)
    problem = load_tamp_problem(solution.config_path)
    with SimBackend(problem.scene) as sim:
        for step in solution.steps:
            execute(sim, step.motions)
            if step.kind == "place":
                assert step.object is not None and step.region is not None
                assert sim.held_object() is None
                position = sim.object_pose(step.object).position
                assert sim.scene.region(step.region).contains(position, 0.02), (
                    step.node_name, position)
