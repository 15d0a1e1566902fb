"""The TAMP manager: task plan -> per-action motions, with geometric feedback to the planner.

For each action of the task plan the manager has the action's kind
(:mod:`tampbt.tamp.kinds`: pick, place, move, arm, or a user-defined kind of the
configuration) plan its motions (OMPL) in the current geometric state, which it carries
along: a picked object is attached to the gripper and moves with it; a placed one is
released where it was put. When an action has no feasible motion (no reachable grasp, no
free placement, no path within the limits) the grounded action is forbidden in the symbolic
state in which it was tried (the state after the plan prefix that was realised
geometrically; :mod:`tampbt.task.forbid`) and the task is planned again, up to a bound
(``max_task_replans``); the chain of reasons is reported when no plan survives. The same
action stays allowed in other states (a move blocked by a box is feasible once the box has
gone). An action whose every try was out of reach (IK: kinematics alone, no other object
involved) is forbidden everywhere, and so is every infeasible action with backends that
cannot read the state form (pyperplan); the progress says which.

Every action's geometric search (grasps, placement spots, paths) runs under a wall-clock
budget (the action's ``budget`` in tamp.xml, or the manager's ``action_budget_s``), says
what it is doing when it takes long, and when it fails says what it tried, why each try
failed and which parameter to change.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from tampbt.errors import InputError, PlanningError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Region
from tampbt.geometry.world import COLLISION_ONLY, CollisionWorld
from tampbt.motion.planner import MotionPlanner
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.kinds import explicit
from tampbt.tamp.kinds.base import (
    FAILURE_KINDS,
    ActionInfeasible,
    MotionState,
    MotionTools,
    Progress,
    Search,
    reset_world,
)
from tampbt.tamp.kinds.explicit import unconfigured
from tampbt.tamp.kinds.place import (
    EDGE_MARGIN,
    FINGER_CLEARANCE,
    MAX_SPOTS,
    PLACE_CLEARANCE,
    SPOT_SPACING,
    Spots,
    arm_base,
    footprint,
    free_spots,
    neighbours,
)
from tampbt.tamp.problem import TampProblem
from tampbt.tamp.solution import ActionSolution, Motion, TampSolution
from tampbt.task import Atom, GroundAction, PlannerResult, PlanningTask, PlanStatus, solve
from tampbt.task.forbid import STATE_FORBID_PLANNERS, StateForbid, fluent_atoms, violated

__all__ = ["EDGE_MARGIN", "FAILURE_KINDS", "FINGER_CLEARANCE", "MAX_SPOTS", "PLACE_CLEARANCE",
           "SPOT_SPACING", "ActionInfeasible", "MotionState", "NoTampSolution", "Search", "Spots",
           "TampManager", "chain_of_reasons", "free_spots", "solve_tamp"]


class NoTampSolution(PlanningError):
    """No plan whose motions were all found. ``timed_out``: some motion of the chain was
    not found within its planner's time limit (no proof that none exists), so the goal
    may well be reachable with more time."""

    def __init__(self, message: str, *, timed_out: bool, file: str | None = None,
                 hint: str | None = None) -> None:
        super().__init__(message, file=file, hint=hint)
        self.timed_out = timed_out


def chain_of_reasons(reasons: Sequence[tuple[str, str]]) -> str:
    """The backtracking chain, ``(move a b) infeasible twice (in 2 states): no path ...;
    then ...``: each (action, reason) once, in the order first met, with how often it
    came (the same action failing for the same reason in each state it was tried in)."""
    counts: Counter[tuple[str, str]] = Counter(reasons)
    parts = []
    for (what, why), n in counts.items():  # a Counter keeps the order first met
        often = "" if n == 1 else f" twice (in {n} states)" if n == 2 else \
            f" {n} times (in {n} states)"
        parts.append(f"{what} infeasible{often}: {why}")
    return "; then ".join(parts)


@dataclass
class _Forbids:
    """The actions one :meth:`TampManager.solve` has forbidden so far."""

    everywhere: list[GroundAction]
    by_state: bool  # the planner reads per-state forbids (STATE_FORBID_PLANNERS)
    in_states: list[StateForbid] = field(default_factory=list)  # where each was tried
    fluents: frozenset[Atom] | None = None  # the task's fluent atoms, once a state is in

    def summary(self) -> str:
        """``", 3 action(s) forbidden (1 in one state only)"``, or nothing."""
        count = len(self.everywhere) + len(self.in_states)
        only = f" ({len(self.in_states)} in one state only)" if self.in_states else ""
        return f", {count} action(s) forbidden{only}" if count else ""


class TampManager:
    """Solves a :class:`TampProblem`: see the module docstring."""

    def __init__(self, problem: TampProblem, *, planner: str = "ff", task_timeout_s: float = 30,
                 motion_time_limit_s: float | None = None, progress: Progress | None = None,
                 action_budget_s: float | None = None,
                 world: CollisionWorld | None = None) -> None:
        """``action_budget_s``, when given, replaces every action's ``budget`` (tamp.xml):
        the wall-clock seconds one action's geometric search may take. ``world``: a
        planning world of ``problem``'s scene to plan in (:meth:`for_scene` hands its own
        on), else one is loaded; the manager closes it."""
        self.problem = problem
        self.planner = planner
        self.task_timeout_s = task_timeout_s
        self.motion_time_limit_s = motion_time_limit_s
        self.action_budget_s = action_budget_s
        self.progress = progress or (lambda message: None)
        # never drawn: no visual shapes to parse (most of a Panda's loading time)
        self.world = world or CollisionWorld(problem.scene, bodies=COLLISION_ONLY)
        self._owns_world = True
        self.motion = MotionPlanner(self.world)
        self.tools = MotionTools(problem, self.world, self.motion, self.progress,
                                 motion_time_limit_s)
        self.home = self.tools.home
        configurations = problem.config.configurations
        for configured in configurations.actions.values() if configurations else ():
            if configured.planned_for is not None:  # a run's record: as first planned
                self.tools.configured_for[str(configured.action)] = configured.planned_for
        self._realised = 0  # actions of the current plan whose motions were found
        self._failures: Counter[str] = Counter()  # the last infeasible action's, by kind

    def close(self) -> None:
        if self._owns_world:
            self.world.close()

    # ------------------------------------------------------------------ the loop
    def solve(self, task: PlanningTask | None = None, start_state: MotionState | None = None
              ) -> TampSolution:
        """Plan task and motions from ``start_state`` (default: the scene's initial state);
        raises PlanningError with the chain of reasons."""
        task = task or self.problem.task
        forbids = _Forbids(self._restricted(task), self.planner in STATE_FORBID_PLANNERS)
        reasons: list[tuple[str, str]] = []  # (action, why), in the order met
        timed_out = False  # some motion was not found within its planner's time limit
        timings = {"task_s": 0.0, "motion_s": 0.0}
        bound = self.problem.config.max_task_replans + 1
        for attempt in range(bound):
            start = time.perf_counter()
            result = self._task_plan(task, forbids)
            timings["task_s"] += time.perf_counter() - start
            if result.status is not PlanStatus.SOLVED or result.plan is None:
                chain = chain_of_reasons(reasons)
                what = f"task planning: {result.status} ({result.message})".rstrip(" ()")
                raise NoTampSolution(
                    f"no TAMP solution: {chain + '; then ' if chain else ''}{what}",
                    timed_out=timed_out, file=str(task.problem_file),
                    hint="the chain says which actions had no feasible motion")
            self.progress(f"task plan {attempt + 1} (of at most {bound}{forbids.summary()}): "
                          f"{len(result.plan)} actions ({result.time_s:.2f} s); planning motions")
            start = time.perf_counter()
            self._realised = 0
            try:
                steps = self._plan_motions(task, result.plan.actions, _copy(start_state))
            except ActionInfeasible as infeasible:
                timings["motion_s"] += time.perf_counter() - start
                reasons.append((str(infeasible.action), infeasible.reason))
                timed_out = timed_out or infeasible.timed_out
                self._forbid(task, result.plan.actions, infeasible, forbids)
                continue
            timings["motion_s"] += time.perf_counter() - start
            return TampSolution(
                config_path=self.problem.config.path,
                plan=result.plan,
                steps=tuple(steps),
                initial_state=task.init,
                timings=timings,
                backtracking=tuple(f"{what} infeasible: {why}" for what, why in reasons),
                planner=self.planner,
            )
        raise NoTampSolution("no TAMP solution within the replanning bound "
                             f"({self.problem.config.max_task_replans}): "
                             + chain_of_reasons(reasons), timed_out=timed_out,
                             file=self.problem.config.path,
                             hint="raise max_task_replans on <tamp>, or see why each action "
                                  "failed")

    def _task_plan(self, task: PlanningTask, forbids: _Forbids) -> PlannerResult:
        """``task`` planned with ``forbids``, the plan checked against the per-state ones."""
        if forbids.fluents is None and forbids.in_states:
            forbids.fluents = fluent_atoms(task)
        fluents, in_states = forbids.fluents, forbids.in_states
        # STRIPS-only backends get the positive form of the static forbids
        planned = task.with_forbidden(forbids.everywhere, in_states,
                                      positive=not forbids.by_state, fluents=fluents)
        result = solve(planned, planner=self.planner, timeout_s=self.task_timeout_s)
        if result.plan is not None and fluents is not None and violated(
                task, result.plan.actions, in_states, fluents) is not None:
            # the plan validator reads the static forbids only; shortening the plan
            # may put an action back where it is forbidden: the planner's own plan
            result = solve(planned, planner=self.planner, timeout_s=self.task_timeout_s,
                           shorten=False)
            if result.plan is not None:
                where = violated(task, result.plan.actions, in_states, fluents)
                if where is not None:
                    raise PlanningError(f"{self.planner} applied a forbidden action "
                                        f"({where}): a planner bug",
                                        file=str(task.problem_file))
        return result

    def _forbid(self, task: PlanningTask, plan: Sequence[GroundAction],
                infeasible: ActionInfeasible, forbids: _Forbids) -> None:
        """Forbid the infeasible action of ``plan`` for the next task plan: in the state
        it was tried in (after the realised prefix), or everywhere (and say which)."""
        # every try out of reach: kinematics alone, no other object involved, so
        # the same in every state
        reach = set(self._failures) == {"unreachable"}
        if forbids.by_state and not reach:
            state = task.init
            for action in plan[:self._realised]:
                state = task.apply(state, action)
            forbids.in_states.append(StateForbid(infeasible.action, state))
            self.progress(f"  {infeasible.action} has no feasible motion "
                          f"({infeasible.reason}); forbidden in this state (after "
                          f"{self._realised} realised action(s)): forbidding it and "
                          "replanning")
            return
        forbids.everywhere.append(infeasible.action)
        why = "every try was out of reach" if reach else \
            f"the {self.planner} backend cannot read per-state forbids"
        self.progress(f"  {infeasible.action} has no feasible motion "
                      f"({infeasible.reason}); forbidden in every state ({why}): "
                      "forbidding it and replanning")

    def _restricted(self, task: PlanningTask) -> list[GroundAction]:
        """With ``<configurations only="true">``: every ground action not configured,
        forbidden before the first plan (and said)."""
        configured = self.problem.config.configurations
        if configured is None:
            return []
        schemas = configured.restricted_schemas(tuple(task.action_names))
        if not schemas:
            return []
        unknown = [name for name in schemas if name not in task.action_names]
        if unknown:
            raise InputError(f"<configurations only=...> names {', '.join(unknown)}, not "
                             "an action of the domain", file=self.problem.config.path,
                             line=configured.line,
                             hint=f"the domain's actions: {', '.join(task.action_names)}")
        others = unconfigured(task, schemas, configured)
        which = "true" if configured.only else " ".join(schemas)
        self.progress(f"task planning restricted to the {len(configured.actions)} configured "
                      f"ground action(s): {len(others)} other(s) forbidden "
                      f"(<configurations only=\"{which}\"> line {configured.line})")
        return others

    def initial_state(self) -> MotionState:
        """Objects where the scene puts them; the robot at home with an empty hand, or as
        the configuration's ``<start>`` says (configuration, held object and grasp)."""
        start = self.problem.config.start
        absent = start.absent if start is not None else ()
        poses = {o.label: o.pose for o in self.problem.scene.objects if o.label not in absent}
        if start is None:
            return MotionState(self.home.copy(), None, None, poses)
        q = self.home.copy() if start.configuration is None else np.asarray(
            start.configuration, dtype=float)
        grasp = None if start.grasp is None else Pose.of(start.grasp[:3], start.grasp[3:])
        return MotionState(q, start.held, grasp, poses, hand_open=start.held is None)

    def _plan_motions(self, task: PlanningTask, plan: tuple[GroundAction, ...],
                      state: MotionState | None = None) -> list[ActionSolution]:
        g = state or self.initial_state()
        self._reset_world(g)
        steps = []
        for index, action in enumerate(plan, start=1):
            step = self._plan_action(index, action, g)
            self._realised = index  # the symbolic state the next action is tried in
            tries = f", {step.tries} tries" if step.tries > 1 else ""
            self.progress(f"  {index:2d} {action}: {len(step.motions)} motion(s), "
                          f"{step.plan_time_s * 1000:.0f} ms{tries}")
            steps.append(step)
        return steps

    def _plan_action(self, index: int, action: GroundAction, g: MotionState) -> ActionSolution:
        started = time.perf_counter()
        geometry = self.problem.action_geometry(action)
        roles = self.problem.role_values(action)
        kind = self.problem.kind(geometry)
        budget = geometry.budget if self.action_budget_s is None else self.action_budget_s
        tools = self.tools
        tools.search_state = Search(f"{index} {action}", budget, self.progress, started)
        configurations = self.problem.config.configurations
        configured = configurations.get(action) if configurations is not None else None
        hand_open = g.hand_open
        try:
            if configured is not None:  # given its configurations: no IK
                step = explicit.plan(tools, index, action, geometry.kind, roles, configured, g)
            else:
                step = kind.plan(tools, index, action, roles, geometry, g)
        except ActionInfeasible as error:
            self._failures = Counter(tools.search_state.failures if tools.search_state else ())
            if error.kind is not None:
                self._failures[error.kind] += 1
            if error.kind is None:
                raise  # a pick/place verdict: it says what was tried already
            if error.timed_out:  # the reason names the limit and where it is set
                raise ActionInfeasible(action, f"{error.reason}; change: raise that limit",
                                       error.kind, timed_out=True) from None
            # a move or arm motion: one path, no alternatives
            change = {"out of time": f"raise budget= (now {budget:g} s)",
                      "no path": "raise the scene planner's time_limit or budget=",
                      "in collision": "the start or goal is in collision: move the obstacle",
                      }.get(error.kind, "budget=")
            raise ActionInfeasible(action, f"{error.reason}; change: {change} on "
                                   f"{tools.where(geometry)}") from None
        finally:
            tried = tools.search_state.tried if tools.search_state else 0
            tools.search_state = None
        step = open_hand_first(step, hand_open)
        g.hand_open = hand_open_after(step, hand_open)
        return step.with_time(time.perf_counter() - started).with_tries(max(1, tried))

    def for_scene(self, problem: TampProblem) -> TampManager:
        """A manager of ``problem`` (this one's with a changed scene: an obstacle
        appeared) with this one's settings, that keeps what the configured actions were
        first planned for; this one is closed. When the change is only obstacles added,
        the new manager plans in this one's world with them added
        (:meth:`CollisionWorld.take_scene`) instead of loading the scene again."""
        world = self.world if self._owns_world and self.world.take_scene(problem.scene) \
            else None
        manager = TampManager(problem, planner=self.planner, task_timeout_s=self.task_timeout_s,
                              motion_time_limit_s=self.motion_time_limit_s,
                              progress=self.progress, action_budget_s=self.action_budget_s,
                              world=world)
        manager.tools.configured_for.update(self.tools.configured_for)
        if world is None:
            self.close()
        else:  # the world is the new manager's now
            self._owns_world = False
        return manager

    def configured_references(self) -> dict[str, Pose]:
        """What each configured action (by its text) was first planned for: the object's
        pose (pick) or the grasp (place); see :mod:`tampbt.tamp.kinds.explicit`."""
        return dict(self.tools.configured_for)

    def set_state(self, state: MotionState) -> None:
        """Put the planning world in ``state`` (for checks against the perceived world)."""
        self._reset_world(state.copy())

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
        g = state.copy()
        self._reset_world(g)
        return self._plan_action(index, action, g), g

    def spots(self, label: str, region: Region, poses: dict[str, Pose], height: float
              ) -> Spots:
        """Where ``label`` could rest in ``region``, ``height`` above its bottom, among the
        other objects at ``poses`` (the cheap footprint test only, no IK)."""
        return free_spots(region, footprint(self.problem, label),
                          neighbours(self.problem, label, poses), height,
                          arm_base(self.world, self.home))

    def solve_from(self, task: PlanningTask, state: MotionState) -> TampSolution:
        """Plan task and motions from a perceived state (ReplanTasks at run time)."""
        return self.solve(task, start_state=state)

    def _reset_world(self, g: MotionState) -> None:
        reset_world(self.world, g)

def open_hand_first(step: ActionSolution, hand_open: bool) -> ActionSolution:
    """``step`` with an ``open`` gripper command first when it grasps (its first gripper
    command is ``close``) from a closed hand: its motions were planned with open fingers."""
    gripper = [m.name for m in step.motions if m.group == "gripper"]
    if hand_open or not gripper or gripper[0] != "close":
        return step
    return replace(step, motions=(Motion("open", "gripper", None), *step.motions))


def hand_open_after(step: ActionSolution, hand_open: bool) -> bool:
    """Whether the hand is open once ``step`` is done (its last gripper command says)."""
    gripper = [m.name for m in step.motions if m.group == "gripper"]
    return hand_open if not gripper else gripper[-1] == "open"


def _copy(state: MotionState | None) -> MotionState | None:
    return None if state is None else state.copy()


def solve_tamp(problem: TampProblem, *, planner: str = "ff", task_timeout_s: float = 30,
               progress: Progress | None = None) -> TampSolution:
    """Plan ``problem`` (see :class:`TampManager`)."""
    manager = TampManager(problem, planner=planner, task_timeout_s=task_timeout_s,
                          progress=progress)
    try:
        return manager.solve()
    finally:
        manager.close()
