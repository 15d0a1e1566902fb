"""What the behavior tree's nodes share at run time: robot, perception, plan, replanning.

One :class:`ExecutionContext` per run, composed of parts that each own one kind of
run-time state and are changed only through their own methods:

* :class:`PlanCursor`: the plan being executed and where execution stands in it;
* :class:`PerceptionCache`: this tick's observation and the symbolic state read from it;
* :class:`WorldWatch`: how the perceived world changed over the run (version, stillness);
* :class:`ReplanBudget`: how often each kind of replanning ran, its bounds, escalation.

The nodes read the perceived world through the context (observed once per tick, then
cached), and ask it for edits of the running tree (ReplanMotion replaces one Action Level
Behavior, ReplanTasks the whole tree); the run loop applies those edits between ticks,
never in the middle of one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import InitVar, dataclass, field, replace
from pathlib import Path

import numpy as np

from tampbt.errors import UsageError
from tampbt.execution.settle import Uprights
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body, Shape
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import Observation, Perception, RobotBackend, WorldControl
from tampbt.tamp.manager import MotionState, TampManager
from tampbt.tamp.problem import GeometricState, TampProblem
from tampbt.tamp.solution import ActionSolution, TampSolution
from tampbt.task import Atom, GroundAction, Plan, State
from tampbt.task.monitor import LiteralMonitor, PlanMonitor, StepMonitor

WORLD_CHANGE_M = 0.02
"""An object perceived this far (m) from where it was counts as a change of the world:
far above perception noise, below what makes a planned grasp or path wrong."""

STRATEGIES = ("trees", "literal", "replan-always", "open-loop")
"""Execution strategies (docs/execution.md, "Strategies"): the generated trees with the
plan-suffix monitor; the same trees with the literal Task Level pre-condition; the same
trees replanning the whole task on every change of the world; open-loop playback."""

SETTLE_M = 0.005
"""replan-always: the world has settled once no object that is not held moves more than
this (m) from one tick to the next (a falling object moves ~1 cm in its first 50 ms)."""
SETTLE_TICKS = 2
"""... for this many ticks in a row."""
SETTLE_MAX_TICKS = 40
"""... or, for a world that keeps moving, this many ticks after the first change."""


@dataclass
class TreeEdit:
    """An edit of the running tree the loop applies after the current tick."""

    kind: str  # "replace_step" or "rebuild"
    step: ActionSolution | None = None
    solution: TampSolution | None = None
    from_here: bool = False  # the step was replanned from where the robot stands now


@dataclass
class RunEvent:
    """Something worth telling the person watching (and the trace)."""

    time: float
    kind: str
    message: str


@dataclass(frozen=True)
class ReplanAttempt:
    """Where a ReplanMotion started from: its step, the robot's configuration and the
    perceived object poses."""

    step: int
    configuration: np.ndarray
    poses: dict[str, Pose]

    def repeats(self, earlier: ReplanAttempt | None) -> bool:
        """Whether this attempt starts where ``earlier`` did: the same step, the robot
        within 1 mm/mrad and every object within SETTLE_M. Replanning again from there
        would give the same motions and fail the same way; an object still settling (a
        drop) or a robot that moved is progress."""
        if earlier is None or earlier.step != self.step or set(earlier.poses) != set(self.poses):
            return False
        if np.max(np.abs(self.configuration - earlier.configuration), initial=0.0) > 1e-3:
            return False
        return all(pose.translation_distance(earlier.poses[label]) <= SETTLE_M
                   for label, pose in self.poses.items())


@dataclass
class ReplanBudget:
    """How often each kind of replanning ran, the bound on each, where the last
    ReplanMotion started from, and a motion problem handed to task planning.

    Written by the replanning code only: ``replan_motion`` and the lookahead
    (``motion``, ``last_motion``), ``replan_tasks`` (``task``), the Task Level
    pre-condition and ``replan_motion`` (``escalation``, through
    :meth:`ExecutionContext.escalate`); :meth:`ExecutionContext.adopt` clears the
    escalation. The bounds are set once, by whoever makes the context.
    """

    motion: int = 0
    task: int = 0
    max_motion: int = 10
    max_task: int = 4
    last_motion: ReplanAttempt | None = None
    escalation: str | None = None  # a motion problem handed to task planning

    @property
    def motion_spent(self) -> bool:
        """Whether the motion replanning bound is reached."""
        return self.motion >= self.max_motion

    @property
    def task_spent(self) -> bool:
        """Whether the task replanning bound is reached."""
        return self.task >= self.max_task


class PlanCursor:
    """The plan being executed and where execution stands in it.

    Owns the solution, the monitors over its plan (``monitor``: the plan's kernels, where
    the plan is, which perturbations aim with whatever the strategy, so every strategy
    meets the same perturbation; ``step_monitor``: what the Task Level pre-condition
    checks, by strategy), ``current_step`` (the plan step the task level found last) and
    ``model`` (the bookkeeping atoms as the executed steps left them; None: the initial
    state). Written by the run loop (:meth:`adopt` after ReplanTasks, through
    :meth:`ExecutionContext.adopt`; :meth:`replace_step` after ReplanMotion), the Task
    Level pre-condition (``current_step``) and the motion nodes (``model``, through
    :meth:`ExecutionContext.step_done`). It reads only the problem's task and
    configuration, which a run never changes (an added obstacle changes the scene).
    """

    def __init__(self, problem: TampProblem, solution: TampSolution, literal: bool) -> None:
        self._problem = problem
        self._literal = literal
        self.solution = solution
        self.current_step: int | None = None
        self.model: State | None = None
        self.monitor: PlanMonitor
        self.step_monitor: StepMonitor
        self._make_monitors()

    def _make_monitors(self) -> None:
        task = self._problem.task
        self.monitor = PlanMonitor(task, self.plan)
        if self._literal:
            self.step_monitor = LiteralMonitor(task, self.plan, self.solution.initial_state,
                                               frozenset(self._problem.config.predicates))
        else:
            self.step_monitor = self.monitor

    @property
    def plan(self) -> Plan:
        """The plan being executed."""
        return self.solution.plan

    def step(self, index: int) -> ActionSolution:
        """Plan step ``index``'s solution (1-based)."""
        return self.solution.steps[index - 1]

    def action(self, index: int) -> GroundAction:
        """Plan step ``index``'s ground action (1-based)."""
        return self.solution.plan[index - 1]

    def executing(self) -> ActionSolution | None:
        """The plan step being executed (as the task level last found it), or None."""
        if self.current_step is None or not 1 <= self.current_step <= len(self.solution.steps):
            return None
        return self.step(self.current_step)

    def adopt(self, solution: TampSolution) -> None:
        """Make ``solution`` the plan being executed (after ReplanTasks)."""
        self.solution = solution
        self._make_monitors()
        # the new plan starts at its first step (a stale index of the old plan would
        # judge this tick's contacts against the wrong step)
        self.current_step = 1 if solution.steps else None

    def replace_step(self, step: ActionSolution) -> None:
        """Record a replanned step in the solution (after ReplanMotion)."""
        steps = list(self.solution.steps)
        steps[step.index - 1] = step
        self.solution = replace(self.solution, steps=tuple(steps))

    def step_done(self, index: int) -> None:
        """Step ``index``'s motions all ran: its effects on the predicates no test
        perceives (bookkeeping) hold from now on."""
        self.model = self._problem.advance_model(self.model or self._problem.task.init,
                                                 self.action(index))


class PerceptionCache:
    """This tick's perception: the observation (perception runs once per tick) and the
    symbolic state read from it, with ``robot-at`` sticky (while the base drives between
    regions, in none of them, the robot is still where it last was).

    Written only through :class:`ExecutionContext`: :meth:`take` when a tick's first
    observation is asked for, :meth:`forget_symbolic` when the plan's model changes.
    """

    def __init__(self, perception: Perception, robot_predicates: frozenset[str]) -> None:
        self.perception = perception
        self.robot_predicates = robot_predicates
        self._tick = -1
        self._observation: Observation | None = None
        self._symbolic: State | None = None
        self._robot_at: frozenset[Atom] = frozenset()

    def cached(self, tick: int) -> Observation | None:
        """Tick ``tick``'s observation if it was taken, else None."""
        return self._observation if self._tick == tick else None

    def take(self, tick: int) -> Observation:
        """Observe now, as tick ``tick``'s observation."""
        self._observation = self.perception.observe()
        self._symbolic = None
        self._tick = tick
        return self._observation

    def forget_symbolic(self) -> None:
        """The symbolic state is read again when next asked for (the model changed)."""
        self._symbolic = None

    def symbolic_state(self, problem: TampProblem, model: State | None) -> State:
        """The mapped predicates evaluated on the cached observation, the others from
        ``model`` (None: the initial state); ``robot-at`` sticky (see the class)."""
        if self._symbolic is None:
            obs = self._observation
            assert obs is not None, "take() an observation first"
            state = problem.symbolic_state(GeometricState(obs.object_poses, obs.held, obs.base),
                                           previous=model or problem.task.init)
            at = frozenset(a for a in state.atoms if a.predicate in self.robot_predicates)
            if self.robot_predicates and not at:
                state = State(state.atoms | self._robot_at)
            elif at:
                self._robot_at = at
            self._symbolic = state
        return self._symbolic


class WorldWatch:
    """How the perceived world changed over the run.

    Owns ``version`` (+1 each time the perceived world changes: an object that is not
    held appears, disappears or moves more than WORLD_CHANGE_M from where it was at the
    last change, or an obstacle is added), ``planned_version`` (the version the plan
    being executed was made in), and the stillness the replan-always strategy waits for
    (``still_ticks``, ``changed_at_tick``). Written only through
    :class:`ExecutionContext`: :meth:`saw` with each tick's new observation,
    :meth:`count_change` when an obstacle is added, :meth:`plan_adopted` after
    ReplanTasks, :meth:`settled` when a node waits for rest.
    """

    def __init__(self) -> None:
        self.version = 0
        self.planned_version = 0
        self.still_ticks = 0  # ticks in a row in which no object that is not held moved
        self.changed_at_tick: int | None = None  # first tick of an unplanned change
        self._reference_poses: dict[str, Pose] | None = None  # as at the last change
        self._previous_poses: dict[str, Pose] | None = None  # as at the last tick

    def saw(self, obs: Observation) -> None:
        """Take a new observation into account: changes, then stillness."""
        self._note_change(obs)
        self._note_stillness(obs)

    def _note_change(self, obs: Observation) -> None:
        # held objects move with the robot: that is the plan, not a change
        reference = self._reference_poses
        current = dict(obs.object_poses)
        if reference is None:
            self._reference_poses = current
            return
        changed = set(reference) != set(current) or any(
            label != obs.held and pose.translation_distance(reference[label]) > WORLD_CHANGE_M
            for label, pose in current.items())
        if changed:
            self.count_change()
            self._reference_poses = current
        elif obs.held is not None and obs.held in current:
            reference[obs.held] = current[obs.held]

    def _note_stillness(self, obs: Observation) -> None:
        previous, current = self._previous_poses, dict(obs.object_poses)
        self._previous_poses = current
        moving = previous is None or set(previous) != set(current) or any(
            label != obs.held and pose.translation_distance(previous[label]) > SETTLE_M
            for label, pose in current.items())
        self.still_ticks = 0 if moving else self.still_ticks + 1

    def count_change(self) -> None:
        """The world changed in a way perception may not show (an obstacle added)."""
        self.version += 1

    def plan_adopted(self) -> None:
        """A new plan, made in the world as it is now, is being executed."""
        self.planned_version, self.changed_at_tick = self.version, None

    def settled(self, tick: int) -> bool:
        """Whether the world has come to rest at ``tick`` (no object that is not held
        moved for SETTLE_TICKS ticks, or SETTLE_MAX_TICKS since the change was first seen
        here)."""
        if self.changed_at_tick is None:
            self.changed_at_tick = tick
        return (self.still_ticks >= SETTLE_TICKS
                or tick - self.changed_at_tick >= SETTLE_MAX_TICKS)

    def change(self) -> str | None:
        """Why the world is not the one the plan was made in, or None."""
        if self.version == self.planned_version:
            return None
        return (f"the perceived world changed since the plan was made (world version "
                f"{self.planned_version} -> {self.version}); strategy replan-always "
                "replans the task")


@dataclass
class ExecutionContext:
    """Shared run-time state of one execution (see module docstring): the composition
    root of its parts (``cursor``, ``perceived``, ``watch``, ``replans``) and what no
    part owns.

    The run loop writes ``tick``, ``pending`` (it drains the edits) and ``on_event``;
    the replanning nodes append to ``pending``; any code sets ``failure`` (through
    :meth:`fail`) and adds events (:meth:`note`); the gripper nodes set ``hand_closed``;
    perturbations change ``problem`` and ``manager`` through :meth:`add_obstacle`.
    """

    problem: TampProblem
    solution: InitVar[TampSolution]
    backend: RobotBackend
    perception: InitVar[Perception]
    manager: TampManager
    run_dir: Path
    replans: ReplanBudget = field(default_factory=ReplanBudget)
    events: list[RunEvent] = field(default_factory=list)
    pending: list[TreeEdit] = field(default_factory=list)
    failure: str | None = None  # an unrecoverable reason, once known
    on_event: Callable[[RunEvent], None] | None = None
    tick: int = 0
    decoded: dict[str, Trajectory] = field(default_factory=dict)
    strategy: str = "trees"  # one of STRATEGIES (open-loop runs never build a context's tree)
    hand_closed: bool = False  # the tree's last gripper command was close (it may hold nothing)
    # id of each RUNNING motion node -> its plan step (None: a hand-written tree's motion)
    motions_running: dict[int, int | None] = field(default_factory=dict)
    uprights: Uprights | None = None  # start orientations and releases (the run loop's)
    cursor: PlanCursor = field(init=False)
    perceived: PerceptionCache = field(init=False)
    watch: WorldWatch = field(init=False)

    def __post_init__(self, solution: TampSolution, perception: Perception) -> None:
        self.cursor = PlanCursor(self.problem, solution, literal=self.strategy == "literal")
        self.perceived = PerceptionCache(perception, self.problem.config.robot_predicates)
        self.watch = WorldWatch()

    # ------------------------------------------------------------------ plan
    def adopt(self, solution: TampSolution) -> None:
        """Make ``solution`` the plan being executed (after ReplanTasks): every part
        starts over on it."""
        self.cursor.adopt(solution)
        self.replans.escalation = None
        self.watch.plan_adopted()

    def step_done(self, index: int) -> None:
        """Step ``index``'s motions all ran: its bookkeeping effects hold from now on, in
        the symbolic state too."""
        self.cursor.step_done(index)
        self.perceived.forget_symbolic()
        self._check_placed(index)

    def released(self, label: str) -> None:
        """The tree's gripper let ``label`` go: where it is now is where it was placed."""
        if self.uprights is not None and label in self.backend.object_labels:
            self.uprights.release(label, self.backend.object_pose(label), self.backend.time)

    def grasped(self) -> None:
        """The tree's gripper closed on an object: it no longer stays where it was put."""
        held = self.backend.held_object()
        if self.uprights is not None and held is not None:
            self.uprights.grasped(held)

    def _check_placed(self, index: int) -> None:
        """Step ``index`` has finished (its retreat included): an object it put down
        that has tipped over or slid away since fails the run, with the reason (the goal
        check after the world has settled judges it again)."""
        label = self.cursor.step(index).releases
        pose = self.observe().object_poses.get(label) if label is not None else None
        if self.uprights is None or label is None or pose is None:
            return
        why = self.uprights.tipped(label, pose) or self.uprights.drifted(label, pose)
        if why is not None:
            self.fail(f"the place of step {index} failed: {why} (t={self.backend.time:.2f} s)")

    @property
    def robot_predicates(self) -> frozenset[str]:
        """Predicates that say where the robot itself is (robot-at-region tests)."""
        return self.perceived.robot_predicates

    # ------------------------------------------------------------------ perception
    def observe(self) -> Observation:
        """This tick's observation (perception runs once per tick; the world watch sees
        each new one)."""
        obs = self.perceived.cached(self.tick)
        if obs is None:
            obs = self.perceived.take(self.tick)
            self.watch.saw(obs)
        return obs

    def world_settled(self) -> bool:
        """replan-always, once a change is pending: whether the world has come to rest
        (:meth:`WorldWatch.settled`), so that one falling object is one replanning, not
        one per tick."""
        self.observe()
        return self.watch.settled(self.tick)

    def world_change(self) -> str | None:
        """Why the world is not the one the plan was made in (its version moved on since
        the plan was adopted), or None."""
        self.observe()
        return self.watch.change()

    def geometric_state(self) -> GeometricState:
        """The perceived object poses, held object and base."""
        obs = self.observe()
        return GeometricState(obs.object_poses, obs.held, obs.base)

    def symbolic_state(self) -> State:
        """The mapped predicates evaluated on what is perceived, bookkeeping as the
        executed steps left it (:meth:`PerceptionCache.symbolic_state`)."""
        self.observe()
        return self.perceived.symbolic_state(self.problem, self.cursor.model)

    def motion_state(self) -> MotionState:
        """The perceived world as the motion planner needs it."""
        obs = self.observe()
        grasp = None
        if obs.held is not None:
            held_pose = obs.object_poses.get(obs.held)
            ee = self.backend.end_effector_pose()
            if held_pose is not None and ee is not None:
                grasp = self._planned_grasp(obs.held, held_pose.inverse() @ ee)
        return MotionState(np.asarray(obs.configuration, dtype=float), obs.held, grasp,
                           dict(obs.object_poses),
                           hand_open=obs.held is None and not self.hand_closed)

    def _planned_grasp(self, label: str, measured: Pose) -> Pose:
        """The grasp the plan used for ``label`` when the measured one is close to it.

        A real grasp sits a few millimetres off (the object slides as the fingers close);
        planning with that offset puts an open finger inside the object once it is
        released. Within 3 cm and 0.2 rad the planned grasp is the better model.
        """
        for step in reversed(self.cursor.solution.steps):
            if step.grasps == label and step.grasp_pose is not None:
                planned = step.grasp_pose
                if (planned.translation_distance(measured) < 0.03
                        and planned.angle_distance(measured) < 0.2):
                    return planned
                break
        return measured

    # ------------------------------------------------------------------ the world changes
    def world_control(self) -> WorldControl:
        """The simulated world's control (perturbations); a :class:`UsageError` on a
        backend without one (a real robot)."""
        world = self.backend.world_control
        if world is None:
            raise UsageError("this backend controls no simulated world: perturbations "
                             "need the simulation (in process, or a tampbt sim-server)",
                             hint="drop --perturb, or run against tampbt sim-server")
        return world

    def add_obstacle(self, name: str, size: tuple[float, float, float], pose: Pose) -> None:
        """A new obstacle appears: in the simulation, and (perceived) in the planning
        world, so trajectories through it are found and replanned."""
        self.world_control().add_obstacle(name, size, pose)
        body = Body(label=name, pose=pose, shapes=(Shape("box", size=size),))
        scene = replace(self.problem.scene, obstacles=(*self.problem.scene.obstacles, body))
        self.problem = replace(self.problem, scene=scene)
        self.manager = self.manager.for_scene(self.problem)
        self.watch.count_change()

    # ------------------------------------------------------------------ events, outcome
    def note(self, kind: str, message: str) -> None:
        """Record a run event (and tell ``on_event``)."""
        event = RunEvent(self.backend.time, kind, message)
        self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)

    def fail(self, reason: str) -> None:
        """The run cannot go on: ``failure`` says why, and a ``failure`` event."""
        self.failure = reason
        self.note("failure", reason)

    def escalate(self, reason: str) -> None:
        """Hand a motion problem to task planning: the Task Level pre-condition fails
        with ``reason`` from the next tick on, until a new plan is adopted."""
        self.replans.escalation = reason
        self.note("escalate", reason)
