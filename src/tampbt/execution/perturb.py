"""Perturbations: the world changing under the robot while it executes.

Written ``KIND[:TARGET][@TIME_S]`` or ``KIND[:TARGET]#TICK`` on the command line (``nudge@4``,
``relocate:drink_juice@2``, ``relocate:cube_red=shelf_left_top@1`` (into that scene
region), ``remove:drink_cola``) or as entries of a campaign file. When
no target is given the injector chooses what makes the perturbation bite: the next
object the plan will pick, the object in the gripper, the path of the next base motion.

| kind | what happens | recovery expected |
|---|---|---|
| ``nudge`` | the next object to pick slides 3-4 cm | ReplanMotion (new grasp motion) |
| ``relocate`` | the next object to pick is moved to another region | ReplanTasks |
| ``remove`` | the next object to pick disappears (drink unavailable) | clean FAILURE when the goal needs it |
| ``drop`` | the gripper lets go of its object 0.2 s after grasping it (while lifting) | the pick is redone (step goes back) |
| ``obstacle`` | a box appears on the path of a later base motion | later drives replanned at once |
| ``obstacle:ahead`` | a box appears on the running drive's path, ahead of the robot | stop, ReplanMotion |
| ``goal`` | someone else achieves the goal | SUCCESS without more motion |
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tampbt.errors import UsageError
from tampbt.execution.context import ExecutionContext
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at, scene_region

KINDS = ("nudge", "relocate", "remove", "drop", "obstacle", "goal")
AHEAD_M = 0.8
"""``obstacle:ahead`` puts its box this far (m) ahead of the driving robot: out of reach of
the platform (0.15 m box half-width plus the base's radius), close enough to need a stop."""
RECOVERABLE = ("nudge", "relocate", "drop", "obstacle", "goal")


@dataclass(frozen=True)
class Perturbation:
    """One perturbation: ``kind``, optional ``target`` label, and when: at simulated time
    ``at`` (s), or at tick ``tick`` when that is given."""

    kind: str
    target: str | None = None
    at: float = 2.0
    tick: int | None = None

    def __str__(self) -> str:
        text = self.kind + (f":{self.target}" if self.target else "")
        return f"{text}#{self.tick}" if self.tick is not None else f"{text}@{self.at:g}"

    def is_due(self, now: float, tick: int) -> bool:
        return tick >= self.tick if self.tick is not None else now >= self.at

    @staticmethod
    def parse(text: str) -> Perturbation:
        """``KIND[:TARGET][@TIME_S|#TICK]``; UsageError naming the fix on bad input."""
        if "#" in text:
            spec, _, tick_text = text.partition("#")
            base = Perturbation.parse(spec)
            try:
                tick = int(tick_text)
            except ValueError:
                raise UsageError(f"bad tick {tick_text!r} in {text!r}",
                                 hint="a whole number of ticks, e.g. nudge#20") from None
            if tick < 0:
                raise UsageError(f"the tick of {text!r} must be >= 0")
            return Perturbation(base.kind, base.target, 0.0, tick)
        spec, _, when = text.partition("@")
        kind, _, target = spec.partition(":")
        kind = kind.strip().lower()
        if kind not in KINDS:
            raise UsageError(f"unknown perturbation {kind!r} in {text!r}",
                             hint="kinds: " + ", ".join(KINDS) + "; syntax KIND[:TARGET][@TIME_S]")
        at = 2.0
        if when:
            try:
                at = float(when)
            except ValueError:
                raise UsageError(f"bad time {when!r} in {text!r}",
                                 hint="seconds of simulated time, e.g. nudge@3.5") from None
            if not (at >= 0 and math.isfinite(at)):
                raise UsageError(f"the time of {text!r} must be >= 0")
        return Perturbation(kind, target.strip() or None, at)


@dataclass(frozen=True)
class Applied:
    """A perturbation whose time came: when (simulated s), what it did, and whether it
    changed the world at all (``changed=False``: it had nothing to act on, e.g. a relocate
    with no other region; reported apart, never counted as a recovery)."""

    perturbation: Perturbation
    time: float
    effect: str
    changed: bool


class Injector:
    """Applies perturbations to a simulation when their time comes (see module doc)."""

    def __init__(self, perturbations: list[Perturbation], seed: int = 0) -> None:
        self.waiting = list(perturbations)
        self.applied: list[Applied] = []
        self.rng = np.random.default_rng(seed)
        self._held_label: str | None = None
        self._first_due: dict[int, float] = {}
        self._grasp_started = 0.0

    def add(self, perturbations: list[Perturbation], now: float) -> None:
        """Queue ``perturbations`` to apply from ``now`` on (asked for during the run)."""
        for p in perturbations:
            self.waiting.append(Perturbation(p.kind, p.target, max(p.at, now)))

    def due(self, now: float, ctx: ExecutionContext) -> list[Applied]:
        """Apply every perturbation whose time has come."""
        held = ctx.backend.held_object()
        if held != self._held_label:  # a new grasp (or a release) starts now
            self._held_label, self._grasp_started = held, now
        done = []
        for p in list(self.waiting):
            if not p.is_due(now, ctx.tick):
                continue
            effect = self._apply(p, ctx)
            if effect is None:
                continue  # not applicable yet (e.g. drop while nothing is held): retry
            self.waiting.remove(p)
            applied = Applied(p, now, effect[1], changed=effect[0])
            self.applied.append(applied)
            done.append(applied)
        return done

    def never_applied(self, now: float) -> list[Applied]:
        """The perturbations still waiting when the run ended, as not applied."""
        why = {"drop": "nothing was grasped after its time", "obstacle": "no base motion "
               "with room for a box came after its time"}
        return [Applied(p, now, f"never applicable: {why.get(p.kind, 'its time never came')}",
                        changed=False) for p in self.waiting]

    def _due_since(self, p: Perturbation, now: float) -> float:
        """When ``p`` became due (for a tick-timed one: the first time it was checked)."""
        if p.tick is None:
            return p.at
        return self._first_due.setdefault(id(p), now)

    # ------------------------------------------------------------------ choosing targets
    def _next_pick(self, ctx: ExecutionContext) -> str | None:
        check = ctx.monitor.current_step(ctx.symbolic_state())
        first = check.step or 1
        held = ctx.backend.held_object()
        for step in ctx.solution.steps[first - 1:]:
            if step.kind == "pick" and step.object != held:
                return step.object
        return None

    def _apply(self, p: Perturbation, ctx: ExecutionContext) -> tuple[bool, str] | None:
        """(changed the world?, what happened), or None to try again at the next tick."""
        sim = ctx.backend
        if p.kind == "drop":
            # 0.2 s into a grasp made at or after the perturbation's time, while lifting:
            # the object falls back onto its support
            held = self._held_label
            now = sim.time
            if (held is None or (p.target and held != p.target)
                    or self._grasp_started < self._due_since(p, now)
                    or now - self._grasp_started < 0.2):
                return None
            ctx.world_control().drop_held()
            return True, f"dropped {held}"
        if p.kind == "goal":
            return self._achieve_goal(ctx)
        if p.kind == "obstacle":
            return self._obstacle_ahead(ctx) if p.target == "ahead" else self._obstacle(ctx)
        target_region = None
        label: str | None
        if p.target and "=" in p.target:
            label, target_region = p.target.split("=", 1)
        else:
            label = p.target or self._next_pick(ctx)
        if label is None:
            return False, f"{p.kind}: nothing left to pick, no effect"
        if label not in sim.object_labels:
            raise UsageError(f"perturbation {p}: no object {label!r} in the scene",
                             hint="objects: " + ", ".join(sim.object_labels))
        pose = sim.object_pose(label)
        if p.kind == "remove":
            ctx.world_control().remove_object(label)
            return True, f"removed {label}"
        if p.kind == "nudge":
            angle = float(self.rng.uniform(0, 2 * math.pi))
            offset = 0.035 * np.array([math.cos(angle), math.sin(angle), 0.0])
            moved = Pose(tuple(np.add(pose.position, offset)), pose.quaternion)
            ctx.world_control().set_object_pose(label, moved)
            return True, f"nudged {label} by 3.5 cm"
        if p.kind == "relocate":
            target = (self._into(ctx, target_region, pose) if target_region
                      else self._other_region(ctx, label, pose))
            if target is None:
                return False, f"relocate: no other region for {label}, no effect"
            ctx.world_control().set_object_pose(label, target[1])
            return True, f"relocated {label} to {target[0]}"
        raise AssertionError(p.kind)  # pragma: no cover

    def _other_region(self, ctx: ExecutionContext, label: str, pose: Pose) -> tuple[str, Pose] | None:
        """A free spot in a region the object is not in, and that is no goal region."""
        goal = ctx.problem.task.goal_objects
        seen = ctx.observe().object_poses
        for binding in ctx.problem.config.objects.values():
            if binding.kind != "region" or binding.pddl in goal:
                continue
            region = scene_region(ctx.problem.scene, binding.scene, seen)
            if region.on == label:
                continue  # a region on the object itself moves with it
            if region.contains(pose.position, 0.01) or region.size[2] == 0:
                continue
            z = pose.position[2] - self._support_height(ctx, pose) + (
                region.pose.position[2] - region.size[2] / 2)
            return binding.scene, Pose((region.pose.position[0], region.pose.position[1], z),
                                       pose.quaternion)
        return None

    def _into(self, ctx: ExecutionContext, region_name: str, pose: Pose) -> tuple[str, Pose]:
        try:
            region = scene_region(ctx.problem.scene, region_name, ctx.observe().object_poses)
        except KeyError as error:
            raise UsageError(f"relocate: {error.args[0]}") from None
        z = pose.position[2] - self._support_height(ctx, pose) + (
            region.pose.position[2] - region.size[2] / 2)
        return region.name, Pose((region.pose.position[0], region.pose.position[1], z),
                                 pose.quaternion)

    @staticmethod
    def _support_height(ctx: ExecutionContext, pose: Pose) -> float:
        seen = ctx.observe().object_poses
        for region in (region_at(r, seen) for r in ctx.problem.scene.regions):
            if region.size[2] > 0 and region.contains(pose.position, 0.01):
                return region.pose.position[2] - region.size[2] / 2
        return pose.position[2]

    def _achieve_goal(self, ctx: ExecutionContext) -> tuple[bool, str]:
        """Someone else puts every goal object that is not in the hand into its goal
        region, each on a free spot (the footprint test the planner uses)."""
        sim = ctx.backend
        moved, full = [], []
        task = ctx.problem.task
        poses = {label: sim.object_pose(label) for label in sim.object_labels}
        for pred, test in ctx.problem.config.predicates.items():
            if test.test != "object-in-region":
                continue
            for obj in sorted(task.objects):
                for reg in sorted(task.objects):
                    if f"({pred} {obj} {reg})" not in task.goal_text:
                        continue
                    label, region_name = ctx.problem.scene_label(obj), ctx.problem.scene_label(reg)
                    if label not in poses or sim.held_object() == label:
                        continue
                    region = scene_region(ctx.problem.scene, region_name, poses)
                    pose = poses[label]
                    if region.contains(pose.position, 0.01):
                        continue  # already there
                    height = pose.position[2] - self._support_height(ctx, pose)
                    spots = ctx.manager.spots(label, region, poses, height).free
                    if not spots:
                        full.append(label)
                        continue
                    poses[label] = Pose(spots[0], pose.quaternion)
                    ctx.world_control().set_object_pose(label, poses[label])
                    moved.append(label)
        if not moved:
            why = f"no free spot for {', '.join(full)}" if full else "nothing left to serve"
            return False, f"goal: {why}, no effect"
        return True, "someone served " + ", ".join(moved)

    def _obstacle(self, ctx: ExecutionContext) -> tuple[bool, str]:
        """A box on a later base motion's path, away from where the robot is now and from
        that motion's own start and end (it must block the way, not sit on a goal)."""
        check = ctx.monitor.current_step(ctx.symbolic_state())
        first = check.step or 1
        base = ctx.observe().base
        for step in ctx.solution.steps[first:]:  # a later step: not under the robot now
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
                return True, self._place_box(ctx, best, f"{step.node_name}'s path")
        return False, "obstacle: no base motion left with room for a box, no effect"

    def _obstacle_ahead(self, ctx: ExecutionContext) -> tuple[bool, str] | None:
        """A box on the path ahead of the drive the robot is on now: the first point of
        the rest of its route at least ``AHEAD_M`` from the robot and from the route's end;
        waits (None) until a drive with such room is under way."""
        base = ctx.observe().base
        if base is None or ctx.current_step is None:
            return None
        here = np.asarray(base[:2])
        for motion in ctx.step(ctx.current_step).motions:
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
                    name = ctx.step(ctx.current_step).node_name
                    return True, self._place_box(ctx, xy, f"the running {name}'s path, ahead")
        return None

    def _place_box(self, ctx: ExecutionContext, xy: np.ndarray, where: str) -> str:
        pose = Pose((float(xy[0]), float(xy[1]), 0.5), (0.0, 0.0, 0.0, 1.0))
        name = f"obstacle_{len(self.applied) + 1}"
        ctx.add_obstacle(name, (0.3, 0.3, 1.0), pose)
        return f"a box appeared at ({xy[0]:.2f}, {xy[1]:.2f}) on {where}"
