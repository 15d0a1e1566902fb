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
"""

from __future__ import annotations

import math
import time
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
from tampbt.tamp.forbid import forbid_actions
from tampbt.tamp.problem import TampProblem
from tampbt.tamp.solution import ActionSolution, Motion, TampSolution
from tampbt.task import GroundAction, PlanningTask, PlanStatus, solve

Progress = Callable[[str], None]

PLACE_CLEARANCE = 0.008
"""An object is released this far (m) above its support: a grasp that sits a few mm lower
than perceived must not press the object into the table (the arm would never settle)."""


class ActionInfeasible(PlanningError):
    """A plan action with no feasible motion; the manager feeds it back to task planning."""

    def __init__(self, action: GroundAction, reason: str) -> None:
        super().__init__(f"{action}: {reason}")
        self.action = action
        self.reason = reason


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
                 motion_time_limit_s: float | None = None, progress: Progress | None = None
                 ) -> None:
        self.problem = problem
        self.planner = planner
        self.task_timeout_s = task_timeout_s
        self.motion_time_limit_s = motion_time_limit_s
        self.progress = progress or (lambda message: None)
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
            self.progress(f"task plan {attempt + 1}: {len(result.plan)} actions "
                          f"({result.time_s:.2f} s)")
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
                            f"({self.problem.config.max_task_replans}): " + "; ".join(reasons))

    def initial_state(self) -> MotionState:
        """Home configuration, nothing held, objects where the scene puts them."""
        return MotionState(self.home.copy(), None, None,
                           {o.label: o.pose for o in self.problem.scene.objects})

    def _plan_motions(self, task: PlanningTask, plan: tuple[GroundAction, ...],
                      state: MotionState | None = None) -> list[ActionSolution]:
        g = state or self.initial_state()
        self._reset_world(g)
        steps = []
        for index, action in enumerate(plan, start=1):
            step = self._plan_action(index, action, g)
            self.progress(f"  {index:2d} {action}: {len(step.motions)} motion(s), "
                          f"{step.plan_time_s * 1000:.0f} ms")
            steps.append(step)
        return steps

    def _plan_action(self, index: int, action: GroundAction, g: MotionState) -> ActionSolution:
        started = time.perf_counter()
        geometry = self.problem.action_geometry(action)
        roles = self.problem.role_values(action)
        handler = {"pick": self._pick, "place": self._place, "move": self._move,
                   "arm": self._arm}[geometry.kind]
        step = handler(index, action, roles, g)
        return step.with_time(time.perf_counter() - started)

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
                                       f"contact ({contact}) and no free configuration is near")
        try:
            trajectory = self.motion.plan(start if escape is None else escape, goal,
                                          time_limit=self.motion_time_limit_s, group=group)
        except PlanningError as error:
            raise ActionInfeasible(action, f"no path for '{name}': {error.message}") from None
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
            raise ActionInfeasible(action, f"{what}: {error.message}") from None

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
        failures = []
        for grasp in grasps:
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
                continue
            g.q, g.held, g.grasp = home, label, grasp.pose
            self.world.set_configuration(home)
            return ActionSolution(
                index=index, action=str(action), kind="pick", object=label, region=None,
                grasp=grasp.name, grasp_pose=grasp.pose, nominal_pose=object_pose,
                motions=(reach, approach, Motion("close", "gripper", None), lift, retreat))
        raise ActionInfeasible(action, "no reachable grasp (" + "; ".join(failures) + ")")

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
        failures: list[str] = []
        start_q = g.q.copy()
        self.world.set_configuration(start_q)
        held_yaw = self.world.object_pose(label).yaw()
        candidates = self._placements(label, region, rest_height, held_yaw,
                                      geometry.placements, start_q, index)
        candidates = [c for c in candidates if self._footprint_free(label, c[0], g.poses)]
        for position, yaw in candidates:
            # upright as it rests in the scene (its in-hand pose may be tilted by an arm
            # stopped mid-motion), turned to the candidate yaw
            placement = Pose(position, _keep_upright(body.pose, yaw))
            target = placement @ g.grasp
            above = Pose((0, 0, geometry.lift), (0, 0, 0, 1)) @ target
            try:
                self.world.set_configuration(start_q)
                q_place = self._ik(action, target, start_q, "placement")
                q_above = self._ik(action, above, q_place, "above placement")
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
                failures.append(error.reason)
                continue
            placed = self.world.object_pose(label)
            g.poses[label], g.held, g.grasp, g.q = placed, None, None, home
            self.world.set_configuration(home)
            return ActionSolution(
                index=index, action=str(action), kind="place", object=label,
                region=region.name, grasp=None, grasp_pose=None, nominal_pose=placed,
                motions=(transport, lower, Motion("open", "gripper", None), lift, retreat))
        last = failures[-1] if failures else "every sample overlaps another object"
        raise ActionInfeasible(action, f"no feasible placement in {region.name} after "
                               f"{geometry.placements} samples (last: {last})")

    def _placements(self, label: str, region: Region, rest_height: float, held_yaw: float,
                    count: int, q: np.ndarray, index: int) -> list[tuple[tuple[float, float, float], float]]:
        """Placement candidates in ``region``, most promising first.

        First the region's centre and a grid of slots one footprint apart (they pack the
        region as it fills), then random positions keeping the object's current yaw (so
        the wrist need not turn: a mobile robot facing the other way still places it
        naturally), then random positions and yaws; nearer the arm's base first.
        """
        rng = np.random.default_rng(self.problem.config.seed + index)
        base = self._arm_base(q)
        out = []
        for attempt in range(count):
            u = rng.uniform(-0.4, 0.4, size=2)
            local = (u[0] * region.size[0], u[1] * region.size[1],
                     -region.size[2] / 2 + rest_height + PLACE_CLEARANCE)
            position = region.pose.transform_point(local)
            keep = attempt < max(1, count // 2)
            yaw = held_yaw if keep else float(rng.uniform(-math.pi, math.pi))
            distance = float(np.linalg.norm(np.subtract(position, base)))
            out.append((2 if not keep else 1, distance, tuple(position), yaw))
        # a grid over the region, so a filling region still offers its free spots
        step = 2 * self._footprint_radius(label) + self.FINGER_CLEARANCE + 0.005
        nx = max(1, int(region.size[0] / step))
        ny = max(1, int(region.size[1] / step))
        for i in range(nx):
            for j in range(ny):
                local = ((i + 0.5) * step - nx * step / 2, (j + 0.5) * step - ny * step / 2,
                         -region.size[2] / 2 + rest_height + PLACE_CLEARANCE)
                position = region.pose.transform_point(local)
                distance = float(np.linalg.norm(np.subtract(position, base)))
                out.append((0, distance, tuple(position), held_yaw))
        out.sort(key=lambda c: (c[0], c[1]))
        # each position also with the object turned a quarter/half turn: the wrist's
        # range decides which one is reachable there
        turns = (0.0, math.pi / 2, -math.pi / 2, math.pi)
        return [(c[2], math.remainder(c[3] + turn, 2 * math.pi)) for c in out for turn in turns]

    def _footprint_radius(self, label: str) -> float:
        """Radius of an object's footprint on a surface."""
        body = self.problem.scene.object(label)
        if not body.shapes:
            return 0.05
        hx, hy, _ = body.shapes[0].half_extents()
        return math.hypot(hx, hy)

    FINGER_CLEARANCE = 0.035
    """Gap kept between footprints for the open fingers (m); the collision check has the
    final word, this only keeps hopeless candidates from reaching IK."""

    def _footprint_free(self, label: str, position: tuple[float, float, float],
                        poses: dict[str, Pose]) -> bool:
        """No other object stands within the two footprints plus the finger clearance."""
        mine = self._footprint_radius(label)
        for other, pose in poses.items():
            if other == label:
                continue
            dx = pose.position[0] - position[0]
            dy = pose.position[1] - position[1]
            if abs(pose.position[2] - position[2]) < 0.1 and math.hypot(dx, dy) < (
                    mine + self._footprint_radius(other) + self.FINGER_CLEARANCE):
                return False
        return True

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
