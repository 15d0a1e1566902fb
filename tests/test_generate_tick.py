"""Tick generated trees in our engine with scripted stand-ins of the catalogue nodes.

The "world" is a dict (what the gripper holds, where each object is); conditions read it,
gripper actions change it, and PlanConsistent runs the real plan monitor on the symbolic
state derived from it. This shows the nominal progression (steps in order, SUCCESS) and the
``_successIf`` gating (a step already done according to the monitor is skipped).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tampbt.bt import FAILURE, RUNNING, SUCCESS, Factory, StatefulActionNode, TreeNode
from tampbt.generate import build_document, generate_trees, register_nodes
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import TampSolution
from tampbt.task.model import Atom, State
from tampbt.task.monitor import PlanMonitor
from tampbt.task.problem import PlanningTask

REARRANGE = Path(__file__).resolve().parents[1] / "src/tampbt/scenarios/tasks/rearrange_tamp.xml"


@pytest.fixture(scope="module")
def solved() -> tuple[TampSolution, PlanningTask]:
    problem = load_tamp_problem(REARRANGE)
    return solve_tamp(problem), problem.task


class World:
    """A scripted world and the stand-in implementations that read and change it."""

    def __init__(self, solution: TampSolution, task: PlanningTask) -> None:
        self.task = task
        self.monitor = PlanMonitor(task, solution.plan)
        self.robot = solution.plan[0].args[0]
        # Scene region -> PDDL object, and where each place step puts its object.
        self.symbol: dict[str, str] = {}
        self.targets: dict[str, list[str]] = {}
        self.where: dict[str, str] = {}
        for step in solution.steps:
            args = step.action.args
            if step.kind == "pick" and step.object is not None:
                self.where.setdefault(step.object, args[2])
                self.symbol[args[2]] = args[2]
            if step.kind == "place" and step.object is not None and step.region is not None:
                self.symbol[step.region] = args[2]
                self.targets.setdefault(step.object, []).append(step.region)
        self.start = dict(self.where)
        self.held: str | None = None
        self.motions: list[tuple[str, Trajectory]] = []
        self.replans: list[str] = []
        self.steps_seen: list[int] = []

    def state(self) -> State:
        atoms = [Atom("in", (o, self.symbol[r])) for o, r in self.where.items()]
        atoms.append(Atom("holding", (self.robot, self.held)) if self.held
                     else Atom("hand-empty", (self.robot,)))
        return State.of(atoms)

    def implementations(self) -> dict[str, Any]:
        world = self

        def plan_consistent(node: TreeNode) -> Any:
            check = world.monitor.current_step(world.state())
            if check.step is None:
                node.set_output("reason", check.reason)
                return FAILURE
            world.steps_seen.append(check.step)
            node.set_output("plan_step", check.step)
            return SUCCESS

        def close(node: TreeNode) -> Any:
            obj = node.get_input("object")
            world.held = obj
            world.where.pop(obj)
            return SUCCESS

        def open_(node: TreeNode) -> Any:
            obj = node.get_input("object")
            world.held = None
            world.where[obj] = world.targets[obj].pop(0)
            return SUCCESS

        def replan(node: TreeNode) -> Any:
            world.replans.append(node.path)
            return FAILURE

        class FollowTrajectory(StatefulActionNode):
            """Takes one extra tick, so the tree is re-ticked (and re-monitored) mid-step."""

            def on_start(self) -> Any:
                world.motions.append((self.path, Trajectory.decode(self.get_input("trajectory"))))
                return RUNNING

            def on_running(self) -> Any:
                return SUCCESS

        return {
            "PlanConsistent": plan_consistent,
            "ReplanTasks": replan,
            "ReplanMotion": replan,
            "GoalReached": lambda node: world.task.goal_holds(world.state()),
            # as the real node: at its planned place, or already in the gripper
            "ObjectAtPose": lambda node: world.held == node.get_input("object") or
            world.where.get(node.get_input("object")) == world.start.get(node.get_input("object")),
            "IsHolding": lambda node: world.held == node.get_input("object"),
            "ObjectInRegion": lambda node: world.where.get(node.get_input("object")) ==
            node.get_input("region"),
            "FollowTrajectory": FollowTrajectory,
            "CloseGripper": close,
            "OpenGripper": open_,
        }


def _run(tree: Any, limit: int = 200) -> Any:
    for _ in range(limit):
        status = tree.tick_once()
        if status is not RUNNING:
            return status
    raise AssertionError("the tree did not finish")


def _factory(world: World) -> Factory:
    factory = Factory()
    register_nodes(factory, world.implementations())
    return factory


def test_nominal_progression_runs_every_step_in_order(solved, tmp_path) -> None:
    solution, task = solved
    world = World(solution, task)
    out = generate_trees(solution, task, tmp_path / "bt")
    tree = _factory(world).create_tree_from_file(out.main)
    assert _run(tree) is SUCCESS
    assert world.replans == []
    assert task.goal_holds(world.state())
    # Every trajectory motion ran once, in plan order, with the planned trajectory, up to
    # the moment the goal holds: the last place's gripper opening. The task-level
    # post-condition is reactive, so the motions after that (the final retreat) are halted.
    expected = [(s.node_name, m.name, m.trajectory) for s in solution.steps
                for m in s.motions if m.trajectory is not None]
    last = solution.steps[-1]
    after_open = [m.name for m in last.motions][[m.name for m in last.motions].index("open") + 1:]
    got = [(path.split("/")[-2], path.split("/")[-1].split("::")[0], traj)
           for path, traj in world.motions]
    assert len(expected) - len(after_open) <= len(got) <= len(expected)
    expected = expected[: len(got)]
    assert [(a, b) for a, b, _ in got] == [(a, b) for a, b, _ in expected]
    assert all(g == e for (_, _, g), (_, _, e) in zip(got, expected, strict=True))
    # The monitor advanced one step at a time, never backwards, up to n + 1.
    assert world.steps_seen[0] == 1 and world.steps_seen[-1] == len(solution.steps) + 1
    assert all(b - a in (0, 1) for a, b in zip(world.steps_seen, world.steps_seen[1:],
                                              strict=False))


def test_success_if_gating_skips_steps_already_done(solved) -> None:
    solution, task = solved
    world = World(solution, task)
    # Someone already moved the first object to its target: steps 1 and 2 are done.
    first = solution.steps[0].object
    assert first is not None
    world.where[first] = world.targets[first].pop(0)
    assert world.monitor.current_step(world.state()).step == 3
    tree = _factory(world).create_tree_from_document(build_document(solution, task))
    assert _run(tree) is SUCCESS
    ran = {path.split("/")[-2] for path, _ in world.motions}
    assert ran == {s.node_name for s in solution.steps[2:]}
    assert world.replans == []  # PICK1's pre-condition (object at nominal pose) never ticked


def test_declaration_only_nodes_refuse_to_tick(solved) -> None:
    from tampbt.bt import NodeExecutionError
    from tampbt.generate import declaration_factory

    solution, task = solved
    tree = declaration_factory().create_tree_from_document(build_document(solution, task))
    with pytest.raises(NodeExecutionError, match="declaration-only"):
        tree.tick_once()
