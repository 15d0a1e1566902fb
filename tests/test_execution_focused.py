"""Focused tests of three central claims of execution, each in a few seconds with the real
simulation and the real planners:

* the outcome of a run is decided in the simulator's final state: a tree that succeeds
  while the world misses the goal is a failure (and the same tree in a world that holds
  the goal is a success);
* ReplanMotion: an object nudged off its planned pose gets new motions planned from the
  perceived state, the step's subtree in the running tree is replaced, and the bound on
  replanning (and the no-progress rule) end it with a reason;
* perception is seeded: the same seed gives the same noise, another seed other noise,
  zero noise the exact simulated poses.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tampbt.bt import NodeStatus, Tree
from tampbt.bt.btlog import read_btlog
from tampbt.execution.context import ExecutionContext, ReplanBudget
from tampbt.execution.nodes import execution_factory, replan_motion
from tampbt.execution.observe import RunObserver
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import Runner, RunOptions
from tampbt.generate import generate_trees
from tampbt.geometry.pose import Pose
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import TampProblem, load_tamp_problem
from tampbt.tamp.solution import TampSolution

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
REARRANGE = TASKS / "rearrange_tamp.xml"  # fixed arm: PICK1 cube_red is the first step
NUDGE = np.array([0.035, 0.0, 0.0])  # what the nudge perturbation does: 3.5 cm


@pytest.fixture(scope="module")
def planned() -> tuple[TampProblem, TampSolution]:
    problem = load_tamp_problem(REARRANGE)
    manager = TampManager(problem, progress=lambda message: None)
    try:
        return problem, manager.solve()
    finally:
        manager.close()


@pytest.fixture
def ctx(planned, tmp_path: Path):
    problem, solution = planned
    backend = SimBackend(problem.scene, seed=0)
    manager = TampManager(problem, progress=lambda message: None)
    context = ExecutionContext(problem, solution, backend, SimPerception(backend, seed=0),
                               manager, tmp_path, replans=ReplanBudget(max_motion=10))
    yield context
    backend.close()
    manager.close()


def _nudge(ctx: ExecutionContext, label: str) -> Pose:
    """Slide ``label`` by NUDGE in the simulation; the next tick perceives it."""
    pose = ctx.backend.object_pose(label)
    moved = Pose(tuple(np.add(pose.position, NUDGE).tolist()), pose.quaternion)
    ctx.backend.set_object_pose(label, moved)  # type: ignore[attr-defined]
    ctx.tick += 1
    return moved


# ------------------------------------------------------------------ goal check in the simulator
class _TreeOnlySays(Runner):
    """A run whose tree succeeds at once without doing anything: the run loop, the
    simulator and the goal check are the real ones."""

    def _build_tree(self, ctx: ExecutionContext, folder: Path) -> Tree:
        return execution_factory(ctx).create_tree_from_text(
            '<root BTCPP_format="4" main_tree_to_execute="Main">'
            '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>')


def _run_tree_only_says(tmp_path: Path, *perturbations: str):
    problem = load_tamp_problem(REARRANGE)
    options = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                         record_dir=tmp_path, snapshots=False, max_wall_s=120)
    return _TreeOnlySays(problem, options).run()


def test_a_tree_that_succeeds_while_the_world_misses_the_goal_is_a_failure(tmp_path: Path
                                                                           ) -> None:
    result = _run_tree_only_says(tmp_path)
    assert result.tree_status == "SUCCESS"
    assert result.goal_verified is False
    assert result.outcome != "success"
    assert "simulator" in result.reason and "goal" in result.reason


def test_the_same_tree_in_a_world_that_holds_the_goal_is_a_success(tmp_path: Path) -> None:
    # someone else puts both cubes where the goal wants them before the first tick
    result = _run_tree_only_says(tmp_path, "relocate:cube_red=shelf_left_top#1",
                                 "relocate:cube_blue=shelf_right_top#1")
    assert all(p["applied"] for p in result.perturbations), result.perturbations
    assert result.tree_status == "SUCCESS"
    assert result.goal_verified is True
    assert result.outcome == "success", result.reason


# ------------------------------------------------------------------ ReplanMotion
def test_replan_motion_plans_from_the_perceived_state(ctx: ExecutionContext) -> None:
    old = ctx.cursor.step(1)
    assert old.kind == "pick" and old.object == "cube_red" and old.nominal_pose is not None
    moved = _nudge(ctx, "cube_red")
    assert replan_motion(ctx, 1, "pre-condition failed") is NodeStatus.RUNNING
    assert ctx.failure is None and ctx.replans.escalation is None
    assert ctx.replans.motion == 1
    (edit,) = ctx.pending
    assert edit.kind == "replace_step" and edit.from_here
    new = edit.step
    assert new is not None and new.index == 1 and new.object == "cube_red"
    # planned for where the cube is now, not where it was
    assert new.nominal_pose is not None
    assert new.nominal_pose.translation_distance(moved) < 0.005
    assert old.nominal_pose.translation_distance(moved) > 0.03
    # from where the robot is
    start = np.asarray(new.trajectories()[0].start)
    assert np.allclose(start, ctx.observe().configuration[:len(start)], atol=1e-3)


def test_replan_motion_replaces_the_steps_subtree_in_the_running_tree(
        ctx: ExecutionContext, tmp_path: Path) -> None:
    written = generate_trees(ctx.cursor.solution, ctx.problem.task, tmp_path / "bt")
    tree = execution_factory(ctx).create_tree_from_file(written.main)
    runner = Runner(ctx.problem, RunOptions(record_dir=tmp_path / "run", snapshots=False))
    _nudge(ctx, "cube_red")
    status = NodeStatus.RUNNING
    for _ in range(5):  # the pick's pre-condition fails and its ReplanMotion runs
        ctx.tick += 1
        status = tree.tick_once()
        if ctx.pending:
            break
        ctx.backend.advance(0.05)
    assert status is NodeStatus.RUNNING and ctx.replans.motion == 1, ctx.events
    old_nodes = [n for n in tree.nodes if "/PICK1/" in n.path]  # the step's contents
    tree = runner._apply_edits(ctx, tree)  # what the run loop does between two ticks
    new_nodes = [n for n in tree.nodes if "/PICK1/" in n.path]
    assert old_nodes and new_nodes
    assert not {id(n) for n in old_nodes} & {id(n) for n in new_nodes}  # all new instances
    assert ctx.cursor.step(1).nominal_pose is not None
    assert ctx.cursor.step(1).nominal_pose.translation_distance(ctx.backend.object_pose("cube_red")
                                                         ) < 0.005
    # the replaced step goes on to grasp the cube without planning again
    for _ in range(600):
        ctx.tick += 1
        status = tree.tick_once()
        tree = runner._apply_edits(ctx, tree)
        if ctx.backend.held_object() == "cube_red" or status is not NodeStatus.RUNNING:
            break
        ctx.backend.advance(0.05)
    assert ctx.backend.held_object() == "cube_red", [e.message for e in ctx.events]
    assert ctx.replans.motion == 1 and ctx.failure is None
    tree.halt_tree()


def test_replan_motion_bound_is_enforced_with_the_reason(ctx: ExecutionContext) -> None:
    ctx.replans.max_motion = 1
    _nudge(ctx, "cube_red")
    assert replan_motion(ctx, 1, "pre-condition failed") is NodeStatus.RUNNING
    _nudge(ctx, "cube_red")  # the world changes again: a second replanning is due
    assert replan_motion(ctx, 1, "pre-condition failed") is NodeStatus.FAILURE
    assert ctx.replans.motion == 1
    assert ctx.failure is not None and "bound (1) exceeded at step 1" in ctx.failure


def test_replan_motion_without_progress_fails_at_once(ctx: ExecutionContext) -> None:
    _nudge(ctx, "cube_red")
    assert replan_motion(ctx, 1, "pre-condition failed") is NodeStatus.RUNNING
    ctx.tick += 1  # same world, robot where it was: the same motions would fail again
    assert replan_motion(ctx, 1, "pre-condition failed") is NodeStatus.FAILURE
    assert ctx.replans.motion == 1  # the bound is not burnt on identical attempts
    assert ctx.failure is not None and "no progress" in ctx.failure


# ------------------------------------------------------------------ perception seeding
def _positions(perception: SimPerception, n: int = 3) -> list[dict[str, tuple]]:
    return [{label: pose.position for label, pose in perception.observe().object_poses.items()}
            for _ in range(n)]


@pytest.fixture
def backend(planned):
    sim = SimBackend(planned[0].scene, seed=0)
    yield sim
    sim.close()


def test_same_seed_same_noise(backend: SimBackend) -> None:
    first = _positions(SimPerception(backend, position_noise=0.01, seed=4))
    again = _positions(SimPerception(backend, position_noise=0.01, seed=4))
    assert first == again
    assert first[0] != first[1]  # each observation draws new noise


def test_different_seeds_differ(backend: SimBackend) -> None:
    assert _positions(SimPerception(backend, position_noise=0.01, seed=4)) != \
        _positions(SimPerception(backend, position_noise=0.01, seed=5))


def test_zero_noise_is_exact(backend: SimBackend) -> None:
    observed = SimPerception(backend, position_noise=0.0, seed=4).observe()
    assert observed.object_poses
    for label, pose in observed.object_poses.items():
        truth = backend.object_pose(label)
        assert pose.position == truth.position and pose.quaternion == truth.quaternion


def test_noise_has_the_requested_size_on_positions_only(backend: SimBackend) -> None:
    perception = SimPerception(backend, position_noise=0.01, seed=9)
    truth = backend.object_pose("cube_red")
    samples = []
    for _ in range(400):
        pose = perception.observe().object_poses["cube_red"]
        assert pose.quaternion == truth.quaternion  # orientations are exact
        samples.append(np.subtract(pose.position, truth.position))
    std = np.std(samples, axis=0)
    assert np.all((std > 0.008) & (std < 0.012)), std
    assert np.all(np.abs(np.mean(samples, axis=0)) < 0.002)


def test_negative_noise_is_refused(backend: SimBackend) -> None:
    with pytest.raises(ValueError, match="non-negative"):
        SimPerception(backend, position_noise=-0.01)


class _Watcher(RunObserver):
    """Counts ticks and closes; raises on the ``fail_at`` tick (a broken live view)."""

    def __init__(self, fail_at: int | None = None) -> None:
        self.ticks, self.closed, self.fail_at = 0, 0, fail_at

    def ticked(self, tree: Tree, status: NodeStatus, ctx: ExecutionContext) -> None:
        self.ticks += 1
        if self.ticks == self.fail_at:
            raise RuntimeError("observer broke")

    def close(self) -> None:
        self.closed += 1


def test_a_run_that_raises_still_closes_its_observers_and_logs(tmp_path: Path) -> None:
    problem = load_tamp_problem(REARRANGE)
    quiet, broken = _Watcher(), _Watcher(fail_at=5)
    runner = Runner(problem, RunOptions(record_dir=tmp_path, snapshots=False),
                    observers=[quiet, broken])
    with pytest.raises(RuntimeError, match="observer broke"):
        runner.run()
    assert quiet.ticks == 5 and quiet.closed == 1 and broken.closed == 1
    log = read_btlog(tmp_path / "run-1.btlog")  # complete: every transition of 5 ticks
    assert log.transitions and len({uid for _, uid, _ in log.transitions}) > 3
