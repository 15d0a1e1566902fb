"""The TAMP manager: task plan -> per-action motions, with geometric feedback to the planner.

For each action of the task plan the manager plans its motions (OMPL) in the current
geometric state, which it carries along: a picked object is attached to the gripper and
moves with it; a placed one is released where it was put. When an action has no feasible
motion (no reachable grasp, no free placement, no path within the limits) the grounded
action is forbidden in a rewritten task and the task is planned again, up to a bound;
the chain of reasons is reported when no plan survives.

Motions per action (the paper's Action Level sequence):
* pick:  reach (home -> pre-grasp), approach (-> grasp), close gripper, lift, retreat (-> home)
* place: transport (home -> above placement), lower (-> placement), open gripper, lift,
  retreat (-> home)
* move:  drive the base to the target region's base pose, arm at home
* arm:   move the arm to a named configuration (user-defined actions)

Every action's geometric search (grasps, placement spots, paths) runs under a wall-clock
budget (the action's ``budget`` in tamp.xml, or the manager's ``action_budget_s``), says
what it is doing when it takes long, and when it fails says what it tried, why each try
failed and which parameter to change.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Region
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.config import ActionGeometry
from tampbt.tamp.forbid import forbid_actions
from tampbt.tamp.problem import TampProblem
from tampbt.tamp.solution import ActionSolution, Motion, TampSolution
from tampbt.task import GroundAction, PlanningTask, PlanStatus, solve

Progress = Callable[[str], None]

PLACE_CLEARANCE = 0.008
"""An object is released this far (m) above its support: a grasp that sits a few mm lower
than perceived must not press the object into the table (the arm would never settle)."""


FAILURE_KINDS = ("unreachable", "in collision", "no path", "out of time")
"""Why one try of a geometric search failed: IK out of reach, reachable only in collision
(or a start in contact), no collision-free path within the planner's limit, the action's
budget ran out during the try."""


class ActionInfeasible(PlanningError):
    """A plan action with no feasible motion; the manager feeds it back to task planning.

    ``kind`` is one of :data:`FAILURE_KINDS` for a single failed try, ``None`` for the
    verdict on the whole action."""

    def __init__(self, action: GroundAction, reason: str, kind: str | None = None) -> None:
        super().__init__(f"{action}: {reason}")
        self.action = action
        self.reason = reason
        self.kind = kind


@dataclass
class Search:
    """One action's geometric search: its deadline, what it tried and why tries failed.

    ``progress`` gets a line when the search has run a second without one, so a long
    search is never silent."""

    what: str
    budget_s: float
    progress: Progress
    started: float = field(default_factory=time.perf_counter)
    tried: int = 0
    failures: Counter[str] = field(default_factory=Counter)
    last: str = ""
    said: float = 0.0
    noun: str = "candidate"

    def __post_init__(self) -> None:
        self.said = self.started

    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    def remaining(self) -> float:
        return self.budget_s - self.elapsed()

    def expired(self) -> bool:
        return self.remaining() <= 0.0

    def fail(self, error: ActionInfeasible, label: str) -> None:
        """Record a failed try (``label`` says which: a grasp, a spot)."""
        self.failures[error.kind or "no path"] += 1
        self.last = f"{label}: {error.reason}"
        now = time.perf_counter()
        if now - self.said >= 1.0:
            self.said = now
            self.progress(f"       {self.what}: {self.tried} {self.noun}(s) tried in "
                          f"{self.elapsed():.1f} s ({self.counts()}), still searching")

    def counts(self) -> str:
        """``3 unreachable, 1 no path`` (``no failure`` when none)."""
        parts = [f"{self.failures[k]} {k}" for k in FAILURE_KINDS if self.failures[k]]
        return ", ".join(parts) or "no failure"


@dataclass
class MotionState:
    """The geometric state motions are planned in: robot configuration, held object and
    its grasp (end-effector pose in the object frame), object poses by scene label."""

    q: np.ndarray
    held: str | None = None
    grasp: Pose | None = None
    poses: dict[str, Pose] = field(default_factory=dict)


class TampManager:
    """Solves a :class:`TampProblem`: see the module docstring."""

    def __init__(self, problem: TampProblem, *, planner: str = "ff", task_timeout_s: float = 30,
                 motion_time_limit_s: float | None = None, progress: Progress | None = None,
                 action_budget_s: float | None = None) -> None:
        """``action_budget_s``, when given, replaces every action's ``budget`` (tamp.xml):
        the wall-clock seconds one action's geometric search may take."""
        self.problem = problem
        self.planner = planner
        self.task_timeout_s = task_timeout_s
        self.motion_time_limit_s = motion_time_limit_s
        self.action_budget_s = action_budget_s
        self.progress = progress or (lambda message: None)
        self._search: Search | None = None
        self.world = CollisionWorld(problem.scene)
        self.motion = MotionPlanner(self.world)
        self.home = np.asarray(self.world.spec.home_configuration, dtype=float)
        self.ik_seeds = 6  # alternatives (grasps, placements) are cheaper than deep IK search

    def close(self) -> None:
        self.world.close()

    # ------------------------------------------------------------------ the loop
    def solve(self, task: PlanningTask | None = None, start_state: MotionState | None = None
              ) -> TampSolution:
        """Plan task and motions from ``start_state`` (default: the scene's initial state);
        raises PlanningError with the chain of reasons."""
        task = task or self.problem.task
        forbidden: list[GroundAction] = []
        reasons: list[str] = []
        timings = {"task_s": 0.0, "motion_s": 0.0}
        for attempt in range(self.problem.config.max_task_replans + 1):
            planned = forbid_actions(task, forbidden) if forbidden else task
            start = time.perf_counter()
            result = solve(planned, planner=self.planner, timeout_s=self.task_timeout_s)
            timings["task_s"] += time.perf_counter() - start
            if result.status is not PlanStatus.SOLVED or result.plan is None:
                chain = "; then ".join(reasons) if reasons else ""
                what = f"task planning: {result.status} ({result.message})".rstrip(" ()")
                raise PlanningError(
                    f"no TAMP solution: {chain + '; then ' if chain else ''}{what}",
                    file=str(task.problem_file),
                    hint="the chain says which actions had no feasible motion")
            bound = self.problem.config.max_task_replans + 1
            forbids = f", {len(forbidden)} action(s) forbidden" if forbidden else ""
            self.progress(f"task plan {attempt + 1} (of at most {bound}{forbids}): "
                          f"{len(result.plan)} actions ({result.time_s:.2f} s); planning motions")
            start = time.perf_counter()
            try:
                steps = self._plan_motions(task, result.plan.actions, _copy(start_state))
            except ActionInfeasible as infeasible:
                timings["motion_s"] += time.perf_counter() - start
                reasons.append(f"{infeasible.action} infeasible: {infeasible.reason}")
                self.progress(f"  {infeasible.action} has no feasible motion "
                              f"({infeasible.reason}); forbidding it and replanning")
                forbidden.append(infeasible.action)
                continue
            timings["motion_s"] += time.perf_counter() - start
            return TampSolution(
                config_path=self.problem.config.path,
                plan=tuple(str(a) for a in result.plan.actions),
                steps=tuple(steps),
                initial_state=tuple(str(a) for a in sorted(task.init.atoms)),
                timings=timings,
                backtracking=tuple(reasons),
                planner=self.planner,
            )
        raise PlanningError("no TAMP solution within the replanning bound "
                            f"({self.problem.config.max_task_replans}): " + "; ".join(reasons),
                            file=self.problem.config.path,
                            hint="raise max_task_replans on <tamp>, or see why each action "
                                 "failed")

    def initial_state(self) -> MotionState:
        """Objects where the scene puts them; the robot at home with an empty hand, or as
        the configuration's ``<start>`` says (configuration, held object and grasp)."""
        poses = {o.label: o.pose for o in self.problem.scene.objects}
        start = self.problem.config.start
        if start is None:
            return MotionState(self.home.copy(), None, None, poses)
        q = self.home.copy() if start.configuration is None else np.asarray(
            start.configuration, dtype=float)
        grasp = None if start.grasp is None else Pose.of(start.grasp[:3], start.grasp[3:])
        return MotionState(q, start.held, grasp, poses)

    def _plan_motions(self, task: PlanningTask, plan: tuple[GroundAction, ...],
                      state: MotionState | None = None) -> list[ActionSolution]:
        g = state or self.initial_state()
        self._reset_world(g)
        steps = []
        for index, action in enumerate(plan, start=1):
            step = self._plan_action(index, action, g)
            tries = f", {step.tries} tries" if step.tries > 1 else ""
            self.progress(f"  {index:2d} {action}: {len(step.motions)} motion(s), "
                          f"{step.plan_time_s * 1000:.0f} ms{tries}")
            steps.append(step)
        return steps

    def _plan_action(self, index: int, action: GroundAction, g: MotionState) -> ActionSolution:
        started = time.perf_counter()
        geometry = self.problem.action_geometry(action)
        roles = self.problem.role_values(action)
        handler = {"pick": self._pick, "place": self._place, "move": self._move,
                   "arm": self._arm}[geometry.kind]
        budget = geometry.budget if self.action_budget_s is None else self.action_budget_s
        self._search = Search(f"{index} {action}", budget, self.progress, started)
        try:
            step = handler(index, action, roles, g)
        except ActionInfeasible as error:
            if error.kind is None:
                raise  # a pick/place verdict: it says what was tried already
            # a move or arm motion: one path, no alternatives
            change = {"out of time": f"raise budget= (now {budget:g} s)",
                      "no path": "raise the scene planner's time_limit or budget=",
                      "in collision": "the start or goal is in collision: move the obstacle",
                      }.get(error.kind, "budget=")
            raise ActionInfeasible(action, f"{error.reason}; change: {change} on "
                                   f"{self._where(geometry)}") from None
        finally:
            tried = self._search.tried if self._search else 0
            self._search = None
        return step.with_time(time.perf_counter() - started).with_tries(max(1, tried))

    def set_state(self, state: MotionState) -> None:
        """Put the planning world in ``state`` (for checks against the perceived world)."""
        self._reset_world(MotionState(np.asarray(state.q, dtype=float).copy(), state.held,
                                      state.grasp, dict(state.poses)))

    def trajectory_collision(self, trajectory: Trajectory, state: MotionState,
                             step_s: float = 0.05) -> str | None:
        """None when ``trajectory`` is collision-free from ``state``, else the contact."""
        self.set_state(state)
        names = list(self.world.names)
        index = [names.index(n) for n in trajectory.joint_names]
        q = np.asarray(state.q, dtype=float).copy()
        t = 0.0
        while True:
            q[index] = trajectory.sample(min(t, trajectory.duration))
            if self.world.in_collision(q):  # cheap test first; the contact list once
                return f"at t={t:.2f} s: {self.world.collisions(q)[0]}"
            if t >= trajectory.duration:
                return None
            t += step_s

    def plan_action(self, index: int, action: GroundAction, state: MotionState
                    ) -> tuple[ActionSolution, MotionState]:
        """Plan one action's motions from ``state`` (ReplanMotion at run time).

        Returns the solution and the state after the action; raises
        :class:`ActionInfeasible` with the reason when there is no feasible motion.
        """
        g = MotionState(np.asarray(state.q, dtype=float).copy(), state.held, state.grasp,
                        dict(state.poses))
        self._reset_world(g)
        return self._plan_action(index, action, g), g

    def solve_from(self, task: PlanningTask, state: MotionState) -> TampSolution:
        """Plan task and motions from a perceived state (ReplanTasks at run time)."""
        return self.solve(task, start_state=state)

    def _reset_world(self, g: MotionState) -> None:
        for label in list(self.world.attached):
            self.world.detach(label)
        for label in self.world.object_labels:
            # an object no longer perceived is parked far away, out of every motion's way
            pose = g.poses.get(label, Pose((100.0, 100.0, -100.0), (0.0, 0.0, 0.0, 1.0)))
            self.world.set_object_pose(label, pose)
        # fingers stay open in the planning world: the held object is attached and exempt
        # from finger contacts, and solve_ik misbehaves with the fingers at their limit
        self.world.set_gripper("open")
        self.world.set_configuration(g.q)
        if g.held is not None and g.grasp is not None:
            self.world.attach(g.held, g.grasp)

    # ------------------------------------------------------------------ motions
    def _connect(self, action: GroundAction, name: str, start: np.ndarray, goal: np.ndarray,
                 group: str = "arm") -> Motion:
        escape = None
        if self.world.in_collision(start):
            # replanning from where a disturbed robot stopped (a finger touching a nudged
            # object): first a short straight move to a free configuration nearby
            escape = self._free_nearby(start, group)
            if escape is None:
                contact = self.world.collisions(start)[0]
                raise ActionInfeasible(action, f"no path for '{name}': the robot is in "
                                       f"contact ({contact}) and no free configuration is near",
                                       "in collision")
        limit = self.motion_time_limit_s or self.motion.config.time_limit
        cut = False
        if self._search is not None:
            remaining = self._search.remaining()
            if remaining <= 0.01:
                raise ActionInfeasible(action, f"no time left for '{name}' (budget "
                                       f"{self._search.budget_s:g} s)", "out of time")
            cut = remaining < limit
            limit = min(limit, remaining)
        try:
            trajectory = self.motion.plan(start if escape is None else escape, goal,
                                          time_limit=limit, group=group)
        except PlanningError as error:
            kind = "in collision" if "in collision" in error.message else (
                "out of time" if cut else "no path")
            raise ActionInfeasible(action, f"no path for '{name}': {error.message}",
                                   kind) from None
        if escape is not None:
            trajectory = self._prepend(start, trajectory, group)
        return Motion(name, group, trajectory)

    def _free_nearby(self, q: np.ndarray, group: str, tries: int = 60) -> np.ndarray | None:
        """A collision-free configuration within a few centiradians of ``q``."""
        rng = np.random.default_rng(self.problem.config.seed)
        idx = self.world.group_indices(group)
        for k in range(tries):
            candidate = q.copy()
            scale = 0.01 * (1 + k // 10)
            candidate[idx] = q[idx] + rng.normal(0.0, scale, size=len(idx))
            if self.world.within_limits(candidate) and not self.world.in_collision(candidate):
                return candidate
        return None

    def _prepend(self, start: np.ndarray, trajectory: Trajectory, group: str) -> Trajectory:
        """``trajectory`` preceded by the straight escape segment from ``start``."""
        from tampbt.motion.timing import time_parameterize

        idx = self.world.group_indices(group)
        escape = time_parameterize(trajectory.joint_names,
                                   np.array([start[idx], trajectory.start]),
                                   self.world.max_velocity[idx] * 0.5,
                                   self.world.max_acceleration[idx])
        offset = escape.duration
        positions = escape.positions + trajectory.positions[1:]
        times = escape.times + tuple(t + offset for t in trajectory.times[1:])
        return Trajectory(trajectory.joint_names, positions, times)

    def _ik(self, action: GroundAction, target: Pose, q: np.ndarray, what: str,
            seeds: int | None = None) -> np.ndarray:
        self.world.set_configuration(q)
        try:
            return solve_ik(self.world, target, seeds=seeds or self.ik_seeds,
                            rng_seed=self.problem.config.seed)
        except PlanningError as error:
            kind = "in collision" if "in collision" in error.message else "unreachable"
            raise ActionInfeasible(action, f"{what}: {error.message}", kind) from None

    def _pick(self, index: int, action: GroundAction, roles: dict[str, str],
              g: MotionState) -> ActionSolution:
        geometry = self.problem.action_geometry(action)
        label = self.problem.scene_label(roles["object"])
        body = self.problem.scene.object(label)
        object_pose = g.poses.get(label)
        if object_pose is None:
            raise ActionInfeasible(action, f"{label} is not perceived")
        grasps = [body.grasp(n) for n in geometry.grasps] if geometry.grasps else list(
            body.grasps)
        search = self._current_search()
        search.noun = "grasp"
        failures = []
        for grasp in grasps:
            if search.expired():
                break
            search.tried += 1
            target = object_pose @ grasp.pose
            try:
                q_grasp = self._ik(action, target, g.q, f"grasp '{grasp.name}'", seeds=12)
                q_pre = self._pre_grasp(action, target, q_grasp, geometry.approach, grasp.name)
                reach = self._connect(action, "reach", g.q, q_pre)
                approach = self._connect(action, "approach", q_pre, q_grasp)
                self.world.set_configuration(q_grasp)
                self.world.attach(label, grasp.pose)
                lifted = Pose((0, 0, geometry.lift), (0, 0, 0, 1)) @ target
                q_lift = self._ik(action, lifted, q_grasp, "lift", seeds=12)
                lift = self._connect(action, "lift", q_grasp, q_lift)
                home = q_lift.copy()
                home[self.world.group_indices("arm")] = self.home[self.world.group_indices("arm")]
                retreat = self._connect(action, "retreat", q_lift, home)
            except ActionInfeasible as error:
                if label in self.world.attached:
                    self.world.detach(label)
                    self.world.set_object_pose(label, object_pose)
                failures.append(f"{grasp.name}: {error.reason}")
                search.fail(error, f"grasp {grasp.name}")
                continue
            g.q, g.held, g.grasp = home, label, grasp.pose
            self.world.set_configuration(home)
            return ActionSolution(
                index=index, action=str(action), kind="pick", object=label, region=None,
                grasp=grasp.name, grasp_pose=grasp.pose, nominal_pose=object_pose,
                motions=(reach, approach, Motion("close", "gripper", None), lift, retreat))
        untried = len(grasps) - search.tried
        change = (f"raise budget= (now {search.budget_s:g} s)" if untried else
                  "list other grasps of the object (grasps=, or <grasp> in the scene), "
                  "change approach= / lift=, or free the object's surroundings")
        details = f" ({'; '.join(failures)})" if failures else ""
        raise ActionInfeasible(
            action, f"no reachable grasp of {label}: {search.tried} of {len(grasps)} grasp(s) "
            f"tried in {search.elapsed():.1f} s ({search.counts()}"
            + (f"; {untried} not tried: budget spent" if untried else "") + f"){details}; "
            f"change: {change} on {self._where(geometry)}")

    def _current_search(self) -> Search:
        """The running action's search (a fresh unlimited one outside ``_plan_action``)."""
        if self._search is None:
            self._search = Search("geometric search", math.inf, self.progress)
        return self._search

    def _where(self, geometry: ActionGeometry) -> str:
        """``<place name="place"> (tamp.xml line 25)``: where to change a parameter."""
        line = f" line {geometry.line}" if geometry.line else ""
        return f'<{geometry.kind} name="{geometry.name}"> ({self.problem.config.path}{line})'

    def _pre_grasp(self, action: GroundAction, target: Pose, q_grasp: np.ndarray,
                   approach: float, grasp_name: str) -> np.ndarray:
        """The pre-grasp configuration ``approach`` back along the gripper axis; a shorter
        approach is tried when the full one is out of reach (an arm near its limits)."""
        distances = (approach, approach / 2)
        for i, distance in enumerate(distances):
            pre = target @ Pose((0.0, 0.0, -distance), (0.0, 0.0, 0.0, 1.0))
            try:
                return self._ik(action, pre, q_grasp, f"pre-grasp of '{grasp_name}'", seeds=12)
            except ActionInfeasible:
                if i == len(distances) - 1:
                    raise
        raise AssertionError  # pragma: no cover

    def _place(self, index: int, action: GroundAction, roles: dict[str, str],
               g: MotionState) -> ActionSolution:
        geometry = self.problem.action_geometry(action)
        label = self.problem.scene_label(roles["object"])
        if g.held != label or g.grasp is None:
            raise ActionInfeasible(action, f"the gripper does not hold {label}")
        region = self.problem.scene.region(self.problem.scene_label(roles["region"]))
        body = self.problem.scene.object(label)
        rest_height = min(s.half_extents()[2] - s.pose.position[2] for s in body.shapes) \
            if body.shapes else 0.0
        search = self._current_search()
        search.noun = "spot"
        start_q = g.q.copy()
        self.world.set_configuration(start_q)
        held_yaw = self.world.object_pose(label).yaw()
        spots = free_spots(region, self._footprint(label), self._neighbours(label, g.poses),
                           rest_height + PLACE_CLEARANCE, self._arm_base(start_q))
        chosen = spots.chosen(geometry.placements)
        if not chosen:
            blockers = ", ".join(spots.blockers) or "nothing"
            raise ActionInfeasible(
                action, f"no free spot for {label} in {region.name}: all {spots.total} spots "
                f"of the region overlap another object ({blockers}) with the fingers' "
                f"{FINGER_CLEARANCE * 100:.1f} cm clearance; no IK was tried (the region is "
                "full: free it, or place in a larger region)")
        # each spot first with the yaw it has in the hand (the wrist need not turn: a
        # mobile robot facing the other way still places it naturally), then a quarter
        # or half turn: the wrist's range decides which one is reachable there
        turns = (0.0, math.pi / 2, -math.pi / 2, math.pi)
        stages: Counter[str] = Counter()  # where the tries failed
        for number, position in enumerate(chosen, start=1):
            if search.expired():
                break
            search.tried += 1
            for turn in turns:
                if search.expired():
                    break
                yaw = math.remainder(held_yaw + turn, 2 * math.pi)
                # upright as it rests in the scene (its in-hand pose may be tilted by an arm
                # stopped mid-motion), turned to the candidate yaw
                placement = Pose(position, _keep_upright(body.pose, yaw))
                target = placement @ g.grasp
                above = Pose((0, 0, geometry.lift), (0, 0, 0, 1)) @ target
                q_place = start_q
                stage = "placement"
                try:
                    self.world.set_configuration(start_q)
                    q_place = self._ik(action, target, start_q, "placement")
                    stage = "above"
                    q_above = self._ik(action, above, q_place, "above placement")
                    stage = "motion"
                    transport = self._connect(action, "transport", start_q, q_above)
                    lower = self._connect(action, "lower", q_above, q_place)
                    self.world.set_configuration(q_place)
                    self.world.detach(label)
                    lift = self._connect(action, "lift", q_place, q_above)
                    home = q_above.copy()
                    arm = self.world.group_indices("arm")
                    home[arm] = self.home[arm]
                    retreat = self._connect(action, "retreat", q_above, home)
                except ActionInfeasible as error:
                    if label not in self.world.attached:
                        self.world.set_configuration(q_place)
                        self.world.attach(label, g.grasp)
                    search.fail(error, f"spot {number} ({position[0]:.3f}, {position[1]:.3f}) "
                                       f"yaw {math.degrees(yaw):.0f} deg")
                    stages[stage] += 1
                    continue
                placed = self.world.object_pose(label)
                g.poses[label], g.held, g.grasp, g.q = placed, None, None, home
                self.world.set_configuration(home)
                return ActionSolution(
                    index=index, action=str(action), kind="place", object=label,
                    region=region.name, grasp=None, grasp_pose=None, nominal_pose=placed,
                    motions=(transport, lower, Motion("open", "gripper", None), lift, retreat))
        hints = []
        if stages and stages["above"] == sum(stages.values()):
            hints.append(f"lower lift= (now {geometry.lift:g} m): the pose above each spot "
                         "was out of reach")
        elif stages and search.failures["unreachable"] == stages["placement"] == sum(
                stages.values()):
            hints.append("the arm reached none of the spots tried: place where it reaches "
                         "(a nearer region, or a base region nearer for a mobile robot)")
        if search.tried < len(chosen):
            hints.append(f"raise budget= (now {search.budget_s:g} s) to try all "
                         f"{len(chosen)} chosen spots")
        elif len(chosen) < len(spots.free):
            hints.append(f"raise placements= (now {geometry.placements}) to try more of the "
                         f"{len(spots.free)} free spots")
        if not hints:
            hints.append("every free spot was tried: place where the arm reaches, or free "
                         "the region")
        change = "; or ".join(hints)
        raise ActionInfeasible(
            action, f"no feasible placement of {label} in {region.name}: {search.tried} of "
            f"{len(chosen)} chosen spots tried in {search.elapsed():.1f} s "
            f"({len(spots.free)} of the region's {spots.total} spots are free; "
            f"{search.counts()}); last: {search.last}; change: {change} on "
            f"{self._where(geometry)}")

    def spots(self, label: str, region: Region, poses: dict[str, Pose], height: float
              ) -> Spots:
        """Where ``label`` could rest in ``region``, ``height`` above its bottom, among the
        other objects at ``poses`` (the cheap footprint test only, no IK)."""
        return free_spots(region, self._footprint(label), self._neighbours(label, poses),
                          height, self._arm_base(self.home))

    def _footprint(self, label: str) -> tuple[float, float]:
        """(half extent, radius) of an object's footprint on a surface."""
        body = self.problem.scene.object(label)
        if not body.shapes:
            return 0.05, 0.05
        hx, hy, _ = body.shapes[0].half_extents()
        return max(hx, hy), math.hypot(hx, hy)

    def _neighbours(self, label: str, poses: dict[str, Pose]
                    ) -> list[tuple[str, tuple[float, float, float], float]]:
        """The other objects: label, position and footprint radius."""
        return [(other, pose.position, self._footprint(other)[1])
                for other, pose in sorted(poses.items()) if other != label]

    def _arm_base(self, q: np.ndarray) -> tuple[float, float, float]:
        spec = self.world.spec
        mount = spec.base if spec.mobile_base is None else (
            Pose.planar(float(q[0]), float(q[1]), float(q[2])) @ spec.base)
        return mount.position

    def _move(self, index: int, action: GroundAction, roles: dict[str, str],
              g: MotionState) -> ActionSolution:
        region_name = self.problem.base_region(roles["to"])
        if self.world.spec.mobile_base is None:
            return ActionSolution(index=index, action=str(action), kind="move", object=None,
                                  region=region_name, grasp=None, grasp_pose=None,
                                  nominal_pose=None, motions=())
        if region_name is None:
            raise ActionInfeasible(action, f"region {roles['to']} has no base region")
        region = self.problem.scene.region(region_name)
        motions = []
        arm = self.world.group_indices("arm")
        if np.max(np.abs(g.q[arm] - self.home[arm])) > 1e-3:
            # the base drives with the arm at home (e.g. replanned after the arm stopped
            # mid-motion): stow it first
            stowed = g.q.copy()
            stowed[arm] = self.home[arm]
            motions.append(self._connect(action, "stow", g.q, stowed))
            g.q = stowed
        goal = g.q.copy()
        # yaw exactly +-pi sits on the SE2 bound, which OMPL rejects as an invalid goal
        yaw = max(-math.pi + 1e-6, min(math.pi - 1e-6, math.remainder(region.pose.yaw(),
                                                                       2 * math.pi)))
        goal[0:3] = (region.pose.position[0], region.pose.position[1], yaw)
        motions.append(self._connect(action, "drive", g.q, goal, group="base"))
        g.q = goal
        self.world.set_configuration(goal)
        return ActionSolution(index=index, action=str(action), kind="move", object=None,
                              region=region_name, grasp=None, grasp_pose=None,
                              nominal_pose=None, motions=tuple(motions))

    def _arm(self, index: int, action: GroundAction, roles: dict[str, str],
             g: MotionState) -> ActionSolution:
        geometry = self.problem.action_geometry(action)
        goal = g.q.copy()
        arm = self.world.group_indices("arm")
        if geometry.configuration == "home":
            goal[arm] = self.home[arm]
        else:
            values = [float(v) for v in geometry.configuration.replace(",", " ").split()]
            if len(values) != len(arm):
                raise ActionInfeasible(action, f"configuration needs {len(arm)} values")
            goal[arm] = values
        motion = self._connect(action, "arm", g.q, goal)
        g.q = goal
        return ActionSolution(index=index, action=str(action), kind="arm", object=None,
                              region=None, grasp=None, grasp_pose=None, nominal_pose=None,
                              motions=(motion,))


FINGER_CLEARANCE = 0.035
"""Gap kept between footprints for the open fingers (m); the collision check has the
final word, this only keeps hopeless spots from reaching IK."""

EDGE_MARGIN = FINGER_CLEARANCE / 2
"""Gap (m) preferred between an object's footprint and its region's border."""

SPOT_SPACING = 0.01
"""Finest spacing (m) of the grid of spots over a region; coarser for large regions."""

MAX_SPOTS = 4000
"""At most this many grid spots over one region (the grid coarsens to fit)."""


@dataclass(frozen=True)
class Spots:
    """The free spots of a region for one object, best first (see :func:`free_spots`)."""

    free: tuple[tuple[float, float, float], ...]
    spread: float
    total: int
    blockers: tuple[str, ...]

    def chosen(self, count: int) -> list[tuple[float, float, float]]:
        """Up to ``count`` spots, best first, at least ``spread`` apart where possible: the
        spots that get IK and motion tries (neighbours 1 cm apart tend to fail alike)."""
        picked: list[tuple[float, float, float]] = []
        rest = []
        for spot in self.free:
            if len(picked) == count:
                break
            if all(math.dist(spot[:2], other[:2]) >= self.spread for other in picked):
                picked.append(spot)
            else:
                rest.append(spot)
        return picked + rest[:count - len(picked)]


def free_spots(region: Region, footprint: tuple[float, float],
               others: list[tuple[str, tuple[float, float, float], float]],
               height: float, arm_base: tuple[float, float, float]) -> Spots:
    """Where an object of ``footprint`` (half extent, radius) can rest in ``region``.

    A grid over the region's box, inset by the object's half extent (square to the
    region it stands wholly inside), at ``height`` above the region's bottom; a spot is
    free when no other object (label, position, footprint radius) stands within the two
    footprints plus :data:`FINGER_CLEARANCE` at about the same height (the cheap test,
    before any IK).
    Free spots are ordered nearest the arm's base first (reach; a spot hugging the
    region's border, often a wall or an edge, counts as farther), the roomier first among
    equals (clearance). Deterministic: no sampling.
    """
    half, radius = footprint
    sx = max(0.0, region.size[0] / 2 - half)
    sy = max(0.0, region.size[1] / 2 - half)
    spacing = max(SPOT_SPACING, radius / 2)
    cells = (2 * sx / spacing + 1) * (2 * sy / spacing + 1)
    if cells > MAX_SPOTS:
        spacing *= math.sqrt(cells / MAX_SPOTS)
    # ceil: the grid is never coarser than the spacing
    xs = np.linspace(-sx, sx, math.ceil(2 * sx / spacing - 1e-9) + 1)
    ys = np.linspace(-sy, sy, math.ceil(2 * sy / spacing - 1e-9) + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    local = np.stack([gx.ravel(), gy.ravel(),
                      np.full(gx.size, -region.size[2] / 2 + height)], axis=1)
    rotation = region.pose.matrix()[:3, :3]
    world = local @ rotation.T + np.asarray(region.pose.position)
    clearance = np.full(len(world), np.inf)
    blockers = []
    for label, position, other_radius in others:
        if abs(position[2] - float(world[0, 2])) >= 0.1:
            continue  # on another level (a shelf above): not in the way
        gap = np.hypot(world[:, 0] - position[0], world[:, 1] - position[1]) - (
            radius + other_radius + FINGER_CLEARANCE)
        if np.any(gap < 0):
            blockers.append(label)
        clearance = np.minimum(clearance, gap)
    free = clearance >= 0
    reach = np.linalg.norm(world - np.asarray(arm_base), axis=1)
    # a region's border is often a wall or an edge (a shelf's post, a counter's edge): a
    # spot within EDGE_MARGIN of it counts as twice that much farther away
    border = np.minimum(sx - np.abs(local[:, 0]), sy - np.abs(local[:, 1]))
    reach = reach + 2.0 * np.maximum(0.0, EDGE_MARGIN - border)
    # reach in mm decides, clearance (capped: beyond 3 cm all spots are roomy) breaks ties
    order = np.lexsort((-np.minimum(clearance, 0.03), np.round(reach * 1000)))
    spots = tuple((float(world[i, 0]), float(world[i, 1]), float(world[i, 2]))
                  for i in order if free[i])
    return Spots(spots, radius, len(world), tuple(blockers))


def _copy(state: MotionState | None) -> MotionState | None:
    if state is None:
        return None
    return MotionState(np.asarray(state.q, dtype=float).copy(), state.held, state.grasp,
                       dict(state.poses))


def _keep_upright(current: Pose, yaw: float) -> tuple[float, float, float, float]:
    """The object's orientation rotated to ``yaw`` about the vertical, tilt kept."""
    delta = yaw - current.yaw()
    turn = Pose.planar(0.0, 0.0, delta)
    return (turn @ Pose((0, 0, 0), current.quaternion)).quaternion


def solve_tamp(problem: TampProblem, *, planner: str = "ff", task_timeout_s: float = 30,
               progress: Progress | None = None) -> TampSolution:
    """Plan ``problem`` (see :class:`TampManager`)."""
    manager = TampManager(problem, planner=planner, task_timeout_s=task_timeout_s,
                          progress=progress)
    try:
        return manager.solve()
    finally:
        manager.close()
