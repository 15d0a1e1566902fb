"""Checking the rest of the plan against a world that changed while the robot works.

The motions of a plan were collision-free in the world they were planned in. When the
perceived world changes (an obstacle appears, an object is moved), two things are checked
at once, so that the robot never drives into what it has already seen:

* the running trajectory, from where the robot is now to its end
  (:func:`remaining_path_blocked`, called by the running FollowTrajectory node, which stops
  the robot and replans its step when the rest of its path is blocked);
* every later step, in the state the plan predicts for its start
  (:func:`replan_blocked_later_steps`, called by the run loop): all steps whose motions
  the change blocks are replanned in one go, instead of one ReplanMotion per step as
  each of them starts.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping

import numpy as np

from tampbt.errors import PlanningError
from tampbt.execution.context import ExecutionContext, TreeEdit
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.kinds.place import REGION_TOLERANCE
from tampbt.tamp.manager import ActionInfeasible, MotionState
from tampbt.tamp.solution import ActionSolution

DEEPER_M = 0.005
"""A contact the path starts in counts as blocking only once it gets this much deeper."""


def path_blocked(ctx: ExecutionContext, trajectory: Trajectory, state: MotionState,
                 step_s: float = 0.05) -> str | None:
    """The first contact ``trajectory`` runs into from ``state`` in the perceived world,
    or None. A contact the path already starts in (the robot is there now: a held object
    perceived a few mm inside its support) blocks only if it gets deeper, as the planner
    too escapes from such a start instead of refusing it."""
    manager = ctx.manager
    manager.set_state(state)
    world = manager.world
    names = list(world.names)
    index = [names.index(n) for n in trajectory.joint_names]
    q = np.asarray(state.q, dtype=float).copy()
    at_start: dict[tuple[str, str], float] | None = None
    t = 0.0
    while True:
        q[index] = trajectory.sample(min(t, trajectory.duration))
        if world.in_collision(q):  # the cheap test first; the contact list when needed
            contacts = world.collisions(q)
            if at_start is None:
                at_start = {c.names(): c.depth for c in contacts}
            else:
                for c in contacts:
                    if c.depth > at_start.get(c.names(), -DEEPER_M) + DEEPER_M:
                        return f"at t={t:.2f} s: {c}"
        elif at_start is None:
            at_start = {}
        if t >= trajectory.duration:
            return None
        t += step_s


def start_blocked(ctx: ExecutionContext, trajectory: Trajectory) -> str | None:
    """The first collision of ``trajectory``, about to start, in the perceived world;
    checked only once the world changed (the plan was collision-free in the world it was
    made in)."""
    if not ctx.watch.version:
        return None
    return path_blocked(ctx, trajectory, ctx.motion_state())


def remaining_path_blocked(ctx: ExecutionContext, trajectory: Trajectory,
                           progress: float) -> str | None:
    """The first collision on the part of ``trajectory`` still ahead of the robot
    (``progress`` in [0, 1] of its duration), in the perceived world; None when free."""
    ahead = trajectory_from(trajectory, progress * trajectory.duration)
    return path_blocked(ctx, ahead, ctx.motion_state())


def trajectory_from(trajectory: Trajectory, t0: float) -> Trajectory:
    """The part of ``trajectory`` from time ``t0`` on, re-timed to start at 0."""
    if t0 <= 0.0:
        return trajectory
    times = np.asarray(trajectory.times)
    later = np.nonzero(times > t0)[0]
    if len(later) == 0:
        return Trajectory(trajectory.joint_names, (trajectory.end,), (0.0,))
    first = tuple(float(v) for v in trajectory.sample(t0))
    positions = (first, *(trajectory.positions[i] for i in later))
    shifted = (0.0, *(float(times[i] - t0) for i in later))
    return Trajectory(trajectory.joint_names, positions, shifted)


def place_target_moved(ctx: ExecutionContext, step: ActionSolution,
                       poses: Mapping[str, Pose]) -> str | None:
    """Why ``step``, a place into a region on an object, no longer puts its object into
    that region with the objects at ``poses`` (the object under it moved since the place
    was planned), or None. Its motions may well be collision-free: the spot is just no
    longer on top of the object."""
    if step.releases_into is None or step.nominal_pose is None:
        return None
    declared = ctx.problem.scene.region(step.releases_into)
    if declared.on is None:
        return None
    region = region_at(declared, poses)
    if region.contains(step.nominal_pose.position, REGION_TOLERANCE):
        return None
    gap = math.dist(region.pose.position[:2], step.nominal_pose.position[:2])
    return (f"its target is no longer in {region.name}: the region moved with "
            f"{declared.on}, its centre is {gap * 100:.1f} cm from the planned spot")


def _after_motions(ctx: ExecutionContext, step: ActionSolution, state: MotionState,
                   check: bool) -> tuple[MotionState, str | None]:
    """The state after ``step``'s motions from ``state`` and, with ``check``, the first
    collision of one of its trajectories in the perceived world."""
    names = list(ctx.manager.world.names)
    q = np.asarray(state.q, dtype=float).copy()
    held, grasp, poses = state.held, state.grasp, dict(state.poses)
    blocked = None
    for motion in step.motions:
        if motion.trajectory is not None:
            if check and blocked is None:
                contact = path_blocked(ctx, motion.trajectory,
                                       MotionState(q.copy(), held, grasp, poses))
                if contact is not None:
                    blocked = f"'{motion.name}' {contact}"
            index = [names.index(n) for n in motion.trajectory.joint_names]
            q[index] = motion.trajectory.end
            q = _inside_limits(ctx, q)
        elif motion.name == "close" and step.object is not None:
            held, grasp = step.object, step.grasp_pose
        elif motion.name == "open":
            if check and blocked is None and held is not None:
                blocked = place_target_moved(ctx, step, poses)
            # the plan's model: a place leaves its object at the nominal pose, also when
            # the prediction starts with the object out of the hand (a drop being redone);
            # a region on that object is then resolved where the plan puts it
            placed = step.object if step.object is not None else held
            if placed is not None and step.nominal_pose is not None:
                poses[placed] = step.nominal_pose
            held, grasp = None, None
    return MotionState(q, held, grasp, poses), blocked


def _inside_limits(ctx: ExecutionContext, q: np.ndarray) -> np.ndarray:
    """``q`` moved just inside its limits: a drive may end on the yaw bound (+-pi), where
    the planner refuses to start."""
    world = ctx.manager.world
    margin = np.where(world.upper - world.lower > 1e-5, 1e-6, 0.0)
    return np.clip(q, world.lower + margin, world.upper - margin)


def replan_blocked_later_steps(ctx: ExecutionContext, current: int) -> list[str]:
    """Replan, in one go, every step after ``current`` whose motions the perceived world
    now blocks; returns the replanned steps' names (``replace_step`` edits for the run
    loop). Counts as one motion replanning; a step with no feasible motion now is left as
    it is (its own pre-condition or motion check replans it, or hands it to task planning,
    when it starts)."""
    cursor = ctx.cursor
    if current < 1 or current >= len(cursor.solution.steps):
        return []
    started = time.perf_counter()
    replanned: list[str] = []
    reasons: list[str] = []
    state, _ = _after_motions(ctx, cursor.step(current), ctx.motion_state(), check=False)
    for index in range(current + 1, len(cursor.solution.steps) + 1):
        step = cursor.step(index)
        after, blocked = _after_motions(ctx, step, state, check=True)
        if blocked is None:
            state = after
            continue
        if ctx.replans.motion_spent:
            break  # the step's own checks will meet the bound and say so
        try:
            new_step, after = ctx.manager.plan_action(index, cursor.action(index), state)
        except (ActionInfeasible, PlanningError) as error:
            why = error.reason if isinstance(error, ActionInfeasible) else error.message
            ctx.note("lookahead", f"{step.node_name} is blocked ({blocked}) and has no "
                     f"feasible motion from its planned start ({why}); it is "
                     "replanned when it starts")
            state = after
            continue
        if not replanned:
            ctx.replans.motion += 1
        ctx.pending.append(TreeEdit("replace_step", step=new_step))
        replanned.append(step.node_name)
        reasons.append(f"{step.node_name}: {blocked}")
        state = after
    if replanned:
        ctx.note("replan_motion", "later steps blocked by the change, replanned at once "
                 f"in {(time.perf_counter() - started) * 1000:.0f} ms: " + "; ".join(reasons))
    return replanned
