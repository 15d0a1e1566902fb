"""The BT node library: the catalogue's nodes (``tampbt.generate.nodes``) bound to a robot.

Conditions read the perceived world through the :class:`ExecutionContext`; actions drive
the robot's asynchronous skills (started in ``on_start``, polled in ``on_running``,
cancelled in ``on_halted``). Replanning nodes compute the new plan synchronously and ask
the run loop for the tree edit, returning RUNNING until the edit replaces them.

Motion nodes heal themselves: a FollowTrajectory whose trajectory no longer starts where
the robot is, or that the robot fails to track (an obstacle in the way), and a gripper
that closes on nothing, request a ReplanMotion of their step instead of failing the tree.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Generic, TypeVar

import numpy as np

from tampbt.bt import ConditionNode, Factory, NodeStatus, StatefulActionNode, TreeNode
from tampbt.bt.node import NodeExecutionError, remapped_key
from tampbt.errors import PlanningError
from tampbt.execution.context import ExecutionContext, ReplanAttempt, TreeEdit
from tampbt.execution.lookahead import (
    place_target_moved,
    remaining_path_blocked,
    start_blocked,
)
from tampbt.generate import register_nodes
from tampbt.geometry.pose import Floats, Pose, wrap_angles
from tampbt.geometry.regions import scene_region
from tampbt.geometry.scene import BASE_JOINTS
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import SkillHandle, SkillStatus
from tampbt.tamp.kinds import move, pick, place  # the geometric tests planning uses too
from tampbt.tamp.manager import ActionInfeasible
from tampbt.task import Literal, State, parse_literals

T = TypeVar("T")
SUCCESS, FAILURE, RUNNING = NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.RUNNING
START_TOLERANCE = 0.05  # rad / m: how far the robot may be from a trajectory's start
BASE_YAW = BASE_JOINTS[2]  # the one configuration coordinate that is a heading


def _status(ok: bool) -> NodeStatus:
    return SUCCESS if ok else FAILURE


class _ContextNode:
    """Mixin: the constructor takes the run's context."""

    context: ExecutionContext

    def _bind(self, context: ExecutionContext) -> None:
        self.context = context


# ---------------------------------------------------------------------- conditions
class PlanConsistent(ConditionNode, _ContextNode):
    """The perceived state fits the plan; writes the current step.

    What "fits" means is the run's strategy (docs/execution.md, "Strategies"): some suffix
    of the plan can run (``trees``, the kernels), the state equals the one the plan expects
    now (``literal``), or additionally nothing changed in the world since the plan was
    made (``replan-always``: a change fails this condition, so the task is replanned,
    once the world has settled).
    """

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)
        self._last_step: int | None = None

    def tick(self) -> NodeStatus:
        ctx = self.context
        if ctx.strategy == "replan-always":
            return self._replan_always(ctx)
        if ctx.replans.escalation is not None:
            self.set_output("reason", ctx.replans.escalation)
            return FAILURE
        check = ctx.cursor.step_monitor.current_step(ctx.symbolic_state(),
                                                     executing=self._last_step,
                                                     free_predicates=ctx.robot_predicates)
        if check.step is None:
            self.set_output("reason", check.reason)
            return FAILURE

        if self._last_step is not None and check.step != self._last_step:
            if check.step > self._last_step + 1:
                ctx.note("skip", f"plan step {self._last_step} -> {check.step}: "
                         "steps already done in the world are skipped")
            elif check.step < self._last_step:
                ctx.note("back", f"plan step {self._last_step} -> {check.step}: an earlier "
                         "step was undone and is redone")
        self._last_step = ctx.cursor.current_step = check.step
        self.set_output("plan_step", check.step)
        return SUCCESS

    def _replan_always(self, ctx: ExecutionContext) -> NodeStatus:
        """replan-always: the plan advances one step at a time as the world moves as
        planned; any other change (an object moved, appeared or vanished; a step undone or
        done by someone else; a motion node asking for ReplanMotion) fails at once, so
        ReplanTasks stops the robot (and waits for the world to come to rest)."""
        last = self._last_step
        changed = ctx.world_change()
        if ctx.replans.escalation is None and changed is None:
            check = ctx.cursor.step_monitor.current_step(ctx.symbolic_state(), executing=last,
                                                         free_predicates=ctx.robot_predicates)
            if check.step is not None and (last is None or 0 <= check.step - last <= 1):
                self._last_step = ctx.cursor.current_step = check.step
                self.set_output("plan_step", check.step)
                return SUCCESS
            if check.step is not None:
                # the step the world is at (a drop: the pick)
                ctx.cursor.current_step = check.step
            ctx.escalate((f"plan step {last} -> {check.step}" if check.step is not None
                          else check.reason) + "; strategy replan-always replans the task")
        self.set_output("reason", changed or ctx.replans.escalation)
        return FAILURE


class GoalReached(ConditionNode, _ContextNode):
    """The goal holds in the perceived state and the plan's last step is not in the
    middle of its motions.

    The last place makes the goal hold as it opens the gripper; it still has its retreat
    to run, so while a motion node of the last step is RUNNING this condition fails and
    the task post-condition's Fallback goes on ticking Execute ActionPlan, which ends once
    that step has finished. A goal reached by someone else during an earlier step still
    ends execution at once (that step is halted, as before).
    """

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def tick(self) -> NodeStatus:
        ctx = self.context
        last = len(ctx.cursor.solution.steps)
        finishing = last > 0 and last in ctx.motions_running.values()
        return _status(not finishing and ctx.problem.task.goal_holds(ctx.symbolic_state()))


class ObjectAtPose(ConditionNode, _ContextNode):
    """The object is perceived within ``tolerance`` (m) of the pose it was planned at, or
    it is already in the gripper (the pick got it: it is where the plan wants it)."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)
        self._pose = _ParsedPort(self, "pose", _parse_pose)

    def tick(self) -> NodeStatus:
        label = self.get_input("object")
        nominal = self._pose.value()
        tolerance = float(self.get_input("tolerance", 0.02))
        obs = self.context.observe()
        return _status(pick.object_at_pose(obs.object_poses.get(label), nominal, tolerance,
                                           obs.held == label))


class IsHolding(ConditionNode, _ContextNode):
    """The gripper holds the object."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def tick(self) -> NodeStatus:
        return _status(pick.holding(self.context.observe().held, self.get_input("object")))


class HandEmpty(ConditionNode, _ContextNode):
    """The gripper holds nothing."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def tick(self) -> NodeStatus:
        return _status(pick.hand_empty(self.context.observe().held))


class ObjectInRegion(ConditionNode, _ContextNode):
    """The object rests in the region (and is not held)."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def tick(self) -> NodeStatus:
        obs = self.context.observe()
        label = self.get_input("object")
        region = scene_region(self.context.problem.scene, self.get_input("region"),
                              obs.object_poses)
        return _status(place.object_in_region(region, obs.object_poses.get(label),
                                              obs.held == label))


class RobotAtRegion(ConditionNode, _ContextNode):
    """The mobile base stands in the region (empty region or fixed base: true)."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def tick(self) -> NodeStatus:
        region_name = self.get_input("region", "")
        obs = self.context.observe()
        if not region_name or obs.base is None:
            return SUCCESS
        return _status(move.robot_at_region(
            scene_region(self.context.problem.scene, region_name, obs.object_poses), obs.base))


class StateHolds(ConditionNode, _ContextNode):
    """Every literal of ``literals`` holds in the perceived symbolic state.

    The literals are parsed and checked against the task (predicates, arity, objects)
    once, when the node is created; a ``{key}`` port is parsed again only when the
    blackboard's text changes.
    """

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)
        self._literals = _ParsedPort(self, "literals", self._parse, "")

    def _parse(self, text: str) -> tuple[Literal, ...]:
        literals = parse_literals(text)
        task = self.context.problem.task
        for literal in literals:
            atom = literal.atom
            if atom.predicate == "=":
                if len(atom.args) != 2:
                    raise ValueError(f"{literal}: '=' takes 2 arguments")
            elif atom.predicate in task.predicates:
                arity = len(task.predicates[atom.predicate])
                if arity != len(atom.args):
                    raise ValueError(f"{literal}: '{atom.predicate}' takes {arity} "
                                     f"argument(s), got {len(atom.args)}")
            elif atom.predicate not in task.action_names:  # an action: see ground_conditions
                raise ValueError(f"{literal}: unknown predicate '{atom.predicate}' (the "
                                 f"domain has: {', '.join(task.predicates)})")
            for arg in atom.args:
                if arg not in task.objects and arg not in task.constants:
                    raise ValueError(f"{literal}: unknown object '{arg}'")
        return literals

    def tick(self) -> NodeStatus:
        state = self.context.symbolic_state()
        return _status(all(_holds(lit, state) for lit in self._literals.value()))


def _holds(literal: Literal, state: State) -> bool:
    """``literal`` in ``state``; equality is not part of a state (``(= a a)`` is true)."""
    atom = literal.atom
    if atom.predicate == "=":
        return (atom.args[0] == atom.args[1]) == literal.positive
    return literal.holds_in(state)


# ---------------------------------------------------------------------- replanning
class ReplanMotion(StatefulActionNode, _ContextNode):
    """Replan this step's motions from the perceived world, then replace its subtree.

    An infeasible motion is handed to task planning (the task-level pre-condition fails
    and ReplanTasks runs); exceeding the bound ends the run with the reason.
    """

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)

    def on_start(self) -> NodeStatus:
        return replan_motion(self.context, int(self.get_input("step")), "pre-condition failed")

    def on_running(self) -> NodeStatus:
        return RUNNING  # until the loop replaces this subtree

    def on_halted(self) -> None:
        pass


def replan_motion(ctx: ExecutionContext, index: int, why: str) -> NodeStatus:
    """Plan step ``index`` again and request its subtree's replacement (RUNNING), or
    escalate/fail (FAILURE). Under the replan-always strategy every such request is handed
    to the task level instead (RUNNING: the next tick replans the task)."""
    replans = ctx.replans
    if ctx.strategy == "replan-always":
        if replans.escalation is None:
            ctx.escalate(f"step {index}: {why}; strategy replan-always replans the task")
        return RUNNING
    if replans.motion_spent:
        ctx.fail(f"motion replanning bound ({replans.max_motion}) exceeded at step "
                 f"{index} ({why})")
        return FAILURE
    obs = ctx.observe()
    attempt = ReplanAttempt(index, np.asarray(obs.configuration, dtype=float).copy(),
                            dict(obs.object_poses))
    if attempt.repeats(replans.last_motion):
        ctx.fail(f"ReplanMotion of step {index} made no progress: {why}, again, right "
                 "after replanning it from the same configuration in the same world")
        return FAILURE
    replans.last_motion = attempt
    replans.motion += 1
    action = ctx.cursor.action(index)
    try:
        step, _ = ctx.manager.plan_action(index, action, ctx.motion_state())
    except (ActionInfeasible, PlanningError) as error:
        # RUNNING, not FAILURE: the task level sees the escalation on the next tick and
        # replans the task, halting this step on the way
        why = error.reason if isinstance(error, ActionInfeasible) else error.message
        ctx.escalate(f"{action} has no feasible motion now: {why}")  # the action said once
        return RUNNING
    ctx.note("replan_motion", f"{step.node_name}: {why}; new motions planned in "
             f"{step.plan_time_s * 1000:.0f} ms")
    ctx.pending.append(TreeEdit("replace_step", step=step, from_here=True))
    return RUNNING


class ReplanTasks(StatefulActionNode, _ContextNode):
    """Rewrite the problem from perception, plan task and motions, rebuild the tree.

    Under replan-always it first waits (RUNNING: the rest of the tree is halted, the robot
    stands still) until the world has come to rest, then plans once from there. When the
    goal already holds (someone else finished) there is nothing to plan: SUCCESS.
    """

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)
        self._waiting = False

    def on_start(self) -> NodeStatus:
        if self.context.strategy == "replan-always" and not self.context.world_settled():
            self._waiting = True
            return RUNNING
        return self._replan()

    def _replan(self) -> NodeStatus:
        from tampbt.execution.replan import replan_tasks

        self._waiting = False
        ctx = self.context
        reason = self.get_input("reason", "") or "the world no longer fits the plan"
        if ctx.strategy == "replan-always":
            reason = ctx.world_change() or ctx.replans.escalation or reason  # as it is now, at rest
        solution = replan_tasks(ctx, reason)
        if solution is None:
            return FAILURE
        if not solution.plan:
            # the goal holds: nothing to rebuild. The plan is over: a motion of its last
            # step that failed after the goal came to hold (a gripper that did not open
            # all the way off the placed object) must not keep GoalReached waiting, nor
            # its escalation keep the task level replanning
            ctx.motions_running.clear()
            ctx.adopt(solution)
            return SUCCESS
        ctx.pending.append(TreeEdit("rebuild", solution=solution))
        return RUNNING

    def on_running(self) -> NodeStatus:
        if self._waiting and self.context.world_settled():
            return self._replan()
        return RUNNING

    def on_halted(self) -> None:
        self._waiting = False


# ---------------------------------------------------------------------- motions
class _SkillNode(StatefulActionNode, _ContextNode):
    """Runs one robot skill; on failure asks for a ReplanMotion of its step."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config)
        self._bind(context)
        self._handle: SkillHandle | None = None

    def tick(self) -> NodeStatus:
        status = super().tick()
        # GoalReached waits for the last step's running motions (the last place's retreat)
        if status is RUNNING:
            self.context.motions_running[id(self)] = self._step_index()
        else:
            self.context.motions_running.pop(id(self), None)
        return status

    def _step_index(self) -> int | None:
        """The plan step this motion belongs to (its ``step`` port; 0 or absent: none, a
        hand-written tree's motion)."""
        index = int(self.get_input("step", 0) or 0)
        return index if 0 < index <= len(self.context.cursor.solution.steps) else None

    def _recover(self, why: str) -> NodeStatus:
        index = self._step_index()
        self.context.note("skill_failed", f"{self.path}: {why}")
        if index is None:
            return FAILURE
        return replan_motion(self.context, index, why)

    def on_running(self) -> NodeStatus:
        if self._handle is None:
            return RUNNING  # a replan was requested: the loop replaces this subtree
        state = self._handle.state()
        if state.status is SkillStatus.RUNNING:
            return RUNNING
        self._handle = None
        if state.status is SkillStatus.SUCCEEDED:
            self._note_step_done()
            return SUCCESS
        return self._recover(state.message or "skill failed")

    def _note_step_done(self) -> None:
        """The step's last motion (its ``last`` port) finished: its bookkeeping effects
        hold now."""
        index = self._step_index()
        if index is not None and self.get_input("last", False) is True:
            self.context.step_done(index)

    def on_halted(self) -> None:
        self.context.motions_running.pop(id(self), None)
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None


class FollowTrajectory(_SkillNode):
    """Track the encoded trajectory; replans when it no longer starts at the robot, and
    when the perceived world changes so that the rest of its path is blocked (the robot
    stops first, before it reaches what blocks it)."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config, context)
        self._trajectory: Trajectory | None = None
        self._checked_world = 0

    def on_running(self) -> NodeStatus:
        ctx = self.context
        if (self._handle is not None and self._trajectory is not None
                and self._checked_world != ctx.watch.version):
            self._checked_world = ctx.watch.version
            state = self._handle.state()
            if state.status is SkillStatus.RUNNING:
                blocked = remaining_path_blocked(ctx, self._trajectory, state.progress)
                if blocked is not None:
                    self._handle.cancel()
                    self._handle = None
                    return self._recover(f"the path ahead is blocked {blocked}: stopped "
                                         f"at {state.progress:.0%} of the trajectory")
                moved = self._place_target_moved()
                if moved is not None:
                    self._handle.cancel()
                    self._handle = None
                    return self._recover(f"{moved}: stopped at {state.progress:.0%} of "
                                         "the trajectory")
        return super().on_running()

    def _place_target_moved(self) -> str | None:
        """While this step still carries its object to a region on another object: why
        that object has moved the region away from the planned spot, or None."""
        index = self._step_index()
        if index is None:
            return None
        step, obs = self.context.cursor.step(index), self.context.observe()
        if step.releases is None or obs.held != step.releases:
            return None
        return place_target_moved(self.context, step, obs.object_poses)

    def on_start(self) -> NodeStatus:
        text = self.get_input("trajectory")
        cache = self.context.decoded  # decode each encoded trajectory once per run
        trajectory = cache.get(text)
        if trajectory is None:
            trajectory = cache[text] = Trajectory.decode(text)
        q = np.asarray(self.context.observe().configuration, dtype=float)
        index = {n: i for i, n in enumerate(self.context.backend.names)}
        pairs = [(index[n], v) for n, v in zip(trajectory.joint_names, trajectory.start,
                                               strict=True) if n in index]
        if pairs:
            measured = q[[i for i, _ in pairs]]
            planned = np.asarray([v for _, v in pairs])
            names = [self.context.backend.names[i] for i, _ in pairs]
            gap = float(np.max(np.abs(configuration_gap(names, measured, planned))))
            if gap > START_TOLERANCE:
                return self._recover(f"the robot is {gap:.3f} from the trajectory's start")
        blocked = start_blocked(self.context, trajectory)
        if blocked is not None:
            return self._recover(f"trajectory blocked {blocked}")
        moved = self._place_target_moved()  # lookahead may not have seen this step
        if moved is not None:
            return self._recover(moved)
        self._handle = self.context.backend.follow_trajectory(trajectory)
        self._trajectory, self._checked_world = trajectory, self.context.watch.version
        return RUNNING


class CloseGripper(_SkillNode):
    """Close the gripper on the object."""

    def on_start(self) -> NodeStatus:
        self.context.hand_closed = True
        self._handle = self.context.backend.close_gripper()
        return RUNNING

    def on_running(self) -> NodeStatus:
        status = super().on_running()
        if status is SUCCESS:
            self.context.grasped()
        return status


class OpenGripper(_SkillNode):
    """Open the gripper, releasing the object (where it was let go is remembered: an
    object that slides away from there afterwards fails the goal check)."""

    def __init__(self, name: str, config: Any, context: ExecutionContext) -> None:
        super().__init__(name, config, context)
        self._releasing: str | None = None

    def on_start(self) -> NodeStatus:
        ctx = self.context
        ctx.hand_closed = False
        self._releasing = ctx.backend.held_object()
        self._handle = ctx.backend.open_gripper()
        return RUNNING

    def on_running(self) -> NodeStatus:
        status = super().on_running()
        if status is SUCCESS and self._releasing is not None:
            self.context.released(self._releasing)
        return status


IMPLEMENTATIONS = {
    "PlanConsistent": PlanConsistent, "ReplanTasks": ReplanTasks, "GoalReached": GoalReached,
    "ObjectAtPose": ObjectAtPose, "IsHolding": IsHolding, "HandEmpty": HandEmpty,
    "ObjectInRegion": ObjectInRegion, "RobotAtRegion": RobotAtRegion,
    "StateHolds": StateHolds, "ReplanMotion": ReplanMotion,
    "FollowTrajectory": FollowTrajectory, "CloseGripper": CloseGripper,
    "OpenGripper": OpenGripper,
}


def execution_factory(context: ExecutionContext) -> Factory:
    """A factory with every catalogue node bound to ``context`` (none left declared-only)."""
    factory = Factory()
    register_nodes(factory, IMPLEMENTATIONS, declare_missing=False, context=context)
    return factory


# ---------------------------------------------------------------------- parsing
def _parse_pose(text: str) -> Pose:
    values = [float(v) for v in str(text).replace(",", " ").split()]
    if len(values) != 7:
        raise ValueError(f"a pose needs 7 numbers (x y z qx qy qz qw), got {text!r}")
    return Pose.of(values[:3], values[3:])


class _ParsedPort(Generic[T]):
    """A string input port converted once into a typed value (BT.CPP converts a port's
    literal text once, when the node is built): a literal in the XML is parsed in the
    node's constructor, so that a malformed value is a load error naming the node, the
    port and the line; a ``{key}`` port is parsed again only when its text changes."""

    def __init__(self, node: TreeNode, port: str, parse: Callable[[str], T],
                 default: str | None = None) -> None:
        self._node, self._port, self._parse, self._default = node, port, parse, default
        self._text: str | None = None
        self._value: T | None = None
        raw = node.config.input_ports.get(port)
        if raw is not None and remapped_key(port, raw) is None:
            self._convert(raw)

    def _convert(self, text: str) -> T:
        try:
            value = self._parse(text)
        except ValueError as error:
            raise NodeExecutionError(f"port {self._port}: {error}", node_path=self._node.path,
                                     registration_id=self._node.registration_id) from None
        self._text, self._value = text, value
        return value

    def value(self) -> T:
        """The port's typed value now (parsed at most once per distinct text)."""
        node = self._node
        text = node.get_input(self._port) if self._default is None else \
            node.get_input(self._port, self._default)
        if text is self._text or text == self._text:
            return self._value  # type: ignore[return-value]
        return self._convert(str(text))


def configuration_gap(names: Sequence[str], measured: Floats, planned: Floats) -> np.ndarray:
    """``measured - planned`` per joint of ``names``; the base's yaw is a heading, so its
    difference is wrapped into (-pi, pi]; metres (base x, y, prismatic joints) and arm
    joints (limited: 3 rad and -3 rad are different arm poses) are not."""
    d = np.asarray(measured, dtype=float) - np.asarray(planned, dtype=float)
    heading = np.fromiter((n == BASE_YAW for n in names), dtype=bool, count=len(d))
    return np.where(heading, wrap_angles(d), d)
