"""Kind ``obstacle``: a box appears on the path of a later base motion (those drives are
replanned at once); variant ``obstacle:ahead``: one appears on the running drive's path,
ahead of the robot (the robot stops before it and ReplanMotion plans the rest)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tampbt.execution.perturbations.base import Effect, PerturbationKind, Strike
from tampbt.geometry.pose import Pose

if TYPE_CHECKING:
    from tampbt.execution.context import ExecutionContext

AHEAD_M = 0.8
"""``obstacle:ahead`` puts its box this far (m) ahead of the driving robot: out of reach of
the platform (0.15 m box half-width plus the base's radius), close enough to need a stop."""
BOX_SIZE = (0.3, 0.3, 1.0)
"""The box's extents (m)."""
NEVER = "no base motion with room for a box came after its time"


def later(ctx: ExecutionContext, strike: Strike) -> Effect:
    """A box on a later base motion's path, away from where the robot is now and from
    that motion's own start and end (it must block the way, not sit on a goal)."""
    check = ctx.cursor.monitor.current_step(ctx.symbolic_state())
    first = check.step or 1
    base = ctx.observe().base
    for step in ctx.cursor.solution.steps[first:]:  # a later step: not under the robot now
        for motion in step.motions:
            traj = motion.trajectory
            if traj is None or motion.group != "base" or traj.duration < 1.0:
                continue
            avoid = [np.asarray(traj.start[:2]), np.asarray(traj.end[:2])]
            if base is not None:
                avoid.append(np.asarray(base[:2]))
            best, clearance = None, 0.0
            for t in np.linspace(0.2, 0.8, 25) * traj.duration:
                xy = np.asarray(traj.sample(float(t))[:2], dtype=float)
                gap = min(float(np.linalg.norm(xy - a)) for a in avoid) if avoid else 1.0
                if gap > clearance:
                    best, clearance = xy, gap
            if best is None or clearance < 0.7:
                continue
            return Effect(True, place_box(ctx, strike, best, f"{step.node_name}'s path"))
    return Effect(False, "obstacle: no base motion left with room for a box, no effect")


def ahead(ctx: ExecutionContext, strike: Strike) -> Effect | None:
    """A box on the path ahead of the drive the robot is on now: the first point of
    the rest of its route at least :data:`AHEAD_M` from the robot and from the route's
    end; waits (None) until a drive with such room is under way."""
    # executing(): None also when the task level has gone past the plan's last step
    base, running = ctx.observe().base, ctx.cursor.executing()
    if base is None or running is None:
        return None
    here = np.asarray(base[:2])
    for motion in running.motions:
        traj = motion.trajectory
        if traj is None or motion.group != "base":
            continue
        times = np.linspace(0.0, traj.duration, 200)
        route = np.array([traj.sample(float(t))[:2] for t in times])
        if float(np.linalg.norm(route[-1] - here)) < 2 * AHEAD_M:
            continue  # (almost) there: no room ahead
        now = int(np.argmin(np.linalg.norm(route - here, axis=1)))
        for xy in route[now:]:
            if (float(np.linalg.norm(xy - here)) >= AHEAD_M
                    and float(np.linalg.norm(xy - route[-1])) >= AHEAD_M):
                return Effect(True, place_box(ctx, strike, xy,
                                              f"the running {running.node_name}'s path, ahead"))
    return None


def place_box(ctx: ExecutionContext, strike: Strike, xy: np.ndarray, where: str) -> str:
    """A box standing on the floor at ``xy``, seen by the simulation and the planner."""
    pose = Pose((float(xy[0]), float(xy[1]), 0.5), (0.0, 0.0, 0.0, 1.0))
    name = f"obstacle_{strike.applied_before + 1}"
    ctx.add_obstacle(name, BOX_SIZE, pose)
    return f"a box appeared at ({xy[0]:.2f}, {xy[1]:.2f}) on {where}"


KIND = PerturbationKind(
    name="obstacle", doc="a box appears on a later base motion's path",
    recovery="those drives replanned", window=(0.5, 5.0), apply=later, never=NEVER)
AHEAD = PerturbationKind(
    name="obstacle:ahead", doc="a box on the running drive, ahead of the robot",
    recovery="stop, ReplanMotion", window=(6.0, 20.0), apply=ahead, never=NEVER)
