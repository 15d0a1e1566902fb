"""What the behavior tree's nodes share at run time: robot, perception, plan, replanning.

One :class:`ExecutionContext` per run. The nodes read the perceived world through it
(observed once per tick, then cached), and ask it for edits of the running tree
(ReplanMotion replaces one Action Level Behavior, ReplanTasks the whole tree); the run
loop applies those edits between ticks, never in the middle of one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tampbt.errors import UsageError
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
class ReplanCounts:
    """How often each kind of replanning ran, and the bound on each."""

    motion: int = 0
    task: int = 0
    max_motion: int = 10
    max_task: int = 4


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
class ExecutionContext:
    """Shared run-time state of one execution (see module docstring)."""

    problem: TampProblem
    solution: TampSolution
    backend: RobotBackend
    perception: Perception
    manager: TampManager
    run_dir: Path
    replans: ReplanCounts = field(default_factory=ReplanCounts)
    events: list[RunEvent] = field(default_factory=list)
    pending: list[TreeEdit] = field(default_factory=list)
    escalation: str | None = None  # a motion problem handed to task planning
    failure: str | None = None  # an unrecoverable reason, once known
    on_event: Callable[[RunEvent], None] | None = None
    tick: int = 0
    current_step: int | None = None  # the plan step the task level found last tick
    world_version: int = 0  # +1 each time the perceived world changes (see observe)
    last_motion_replan: ReplanAttempt | None = None
    decoded: dict[str, Trajectory] = field(default_factory=dict)
    strategy: str = "trees"  # one of STRATEGIES (open-loop runs never build a context's tree)
    planned_world: int = 0  # the world version the plan being executed was made in
    still_ticks: int = 0  # ticks in a row in which no object that is not held moved
    changed_at_tick: int | None = None  # replan-always: first tick of an unplanned change
    model: State | None = None  # bookkeeping atoms as the executed steps left them (None: init)
    hand_closed: bool = False  # the tree's last gripper command was close (it may hold nothing)
    _observed_tick: int = -1
    _observation: Observation | None = None
    _symbolic: State | None = None
    _robot_at: frozenset[Atom] = frozenset()
    _reference_poses: dict[str, Pose] | None = None
    _previous_poses: dict[str, Pose] | None = None
    monitor: PlanMonitor = field(init=False)
    step_monitor: StepMonitor = field(init=False)

    def __post_init__(self) -> None:
        self._make_monitors()

    def _make_monitors(self) -> None:
        """``monitor``: the plan's kernels (where the plan is: perturbations aim with it,
        whatever the strategy, so every strategy meets the same perturbation);
        ``step_monitor``: what the Task Level pre-condition checks, by strategy."""
        self.monitor = PlanMonitor(self.problem.task, self.plan)
        if self.strategy == "literal":
            self.step_monitor = LiteralMonitor(self.problem.task, self.plan,
                                               self.solution.initial_state,
                                               frozenset(self.problem.config.predicates))
        else:
            self.step_monitor = self.monitor

    # ------------------------------------------------------------------ plan
    @property
    def plan(self) -> Plan:
        """The plan being executed."""
        return self.solution.plan

    def step(self, index: int) -> ActionSolution:
        return self.solution.steps[index - 1]

    def action(self, index: int) -> GroundAction:
        """Plan step ``index``'s ground action (1-based)."""
        return self.solution.plan[index - 1]

    def adopt(self, solution: TampSolution) -> None:
        """Make ``solution`` the plan being executed (after ReplanTasks)."""
        self.solution = solution
        self._make_monitors()
        self.escalation = None
        self.planned_world, self.changed_at_tick = self.world_version, None
        # the new plan starts at its first step (a stale index of the old plan would
        # judge this tick's contacts against the wrong step)
        self.current_step = 1 if solution.steps else None

    def replace_step(self, step: ActionSolution) -> None:
        """Record a replanned step in the solution (after ReplanMotion)."""
        steps = list(self.solution.steps)
        steps[step.index - 1] = step
        self.solution = replace(self.solution, steps=tuple(steps))

    def step_done(self, index: int) -> None:
        """Step ``index``'s motions all ran: its effects on the predicates no test perceives
        (bookkeeping) hold from now on."""
        self.model = self.problem.advance_model(self.model or self.problem.task.init,
                                                self.action(index))
        self._symbolic = None

    @property
    def robot_predicates(self) -> frozenset[str]:
        """Predicates that say where the robot itself is (robot-at-region tests)."""
        return frozenset(p for p, t in self.problem.config.predicates.items()
                         if t.test == "robot-at-region")

    # ------------------------------------------------------------------ perception
    def observe(self) -> Observation:
        """This tick's observation (perception runs once per tick)."""
        if self._observed_tick != self.tick or self._observation is None:
            self._observation = self.perception.observe()
            self._symbolic = None
            self._observed_tick = self.tick
            self._note_world_change(self._observation)
            self._note_stillness(self._observation)
        return self._observation

    def _note_stillness(self, obs: Observation) -> None:
        previous, current = self._previous_poses, dict(obs.object_poses)
        self._previous_poses = current
        moving = previous is None or set(previous) != set(current) or any(
            label != obs.held and pose.translation_distance(previous[label]) > SETTLE_M
            for label, pose in current.items())
        self.still_ticks = 0 if moving else self.still_ticks + 1

    def world_settled(self) -> bool:
        """replan-always, once a change is pending: whether the world has come to rest
        (no object that is not held moved for SETTLE_TICKS ticks, or SETTLE_MAX_TICKS
        since the change was first seen), so that one falling object is one replanning,
        not one per tick."""
        self.observe()
        if self.changed_at_tick is None:
            self.changed_at_tick = self.tick
        return (self.still_ticks >= SETTLE_TICKS
                or self.tick - self.changed_at_tick >= SETTLE_MAX_TICKS)

    def world_change(self) -> str | None:
        """Why the world is not the one the plan was made in (its version moved on since
        the plan was adopted), or None."""
        self.observe()
        if self.world_version == self.planned_world:
            return None
        return (f"the perceived world changed since the plan was made (world version "
                f"{self.planned_world} -> {self.world_version}); strategy replan-always "
                "replans the task")

    def _note_world_change(self, obs: Observation) -> None:
        """Count a change when an object that is not held appears, disappears or moves
        more than WORLD_CHANGE_M from where it was at the last change (held objects move
        with the robot: that is the plan, not a change)."""
        reference = self._reference_poses
        current = dict(obs.object_poses)
        if reference is None:
            self._reference_poses = current
            return
        changed = set(reference) != set(current) or any(
            label != obs.held and pose.translation_distance(reference[label]) > WORLD_CHANGE_M
            for label, pose in current.items())
        if changed:
            self.world_version += 1
            self._reference_poses = current
        elif obs.held is not None and obs.held in current:
            reference[obs.held] = current[obs.held]

    def geometric_state(self) -> GeometricState:
        obs = self.observe()
        return GeometricState(obs.object_poses, obs.held, obs.base)

    def symbolic_state(self) -> State:
        """The mapped predicates evaluated on what is perceived.

        ``robot-at`` is sticky: while the base drives between regions (in none of them)
        the robot is still where it last was, as the plan's model has it.
        """
        self.observe()
        if self._symbolic is None:
            state = self.problem.symbolic_state(self.geometric_state(),
                                                previous=self.model or self.problem.task.init)
            robot_preds = {p for p, t in self.problem.config.predicates.items()
                           if t.test == "robot-at-region"}
            at = frozenset(a for a in state.atoms if a.predicate in robot_preds)
            if robot_preds and not at:
                state = State(state.atoms | self._robot_at)
            elif at:
                self._robot_at = at
            self._symbolic = state
        return self._symbolic

    def motion_state(self) -> MotionState:
        """The perceived world as the motion planner needs it."""
        obs = self.observe()
        grasp = None
        if obs.held is not None:
            held_pose = obs.object_poses.get(obs.held)
            ee = self._end_effector_pose()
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
        for step in reversed(self.solution.steps):
            if step.grasps == label and step.grasp_pose is not None:
                planned = step.grasp_pose
                if (planned.translation_distance(measured) < 0.03
                        and planned.angle_distance(measured) < 0.2):
                    return planned
                break
        return measured

    def _end_effector_pose(self) -> Pose | None:
        return self.backend.end_effector_pose()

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
        self.world_version += 1

    # ------------------------------------------------------------------ events
    def note(self, kind: str, message: str) -> None:
        event = RunEvent(self.backend.time, kind, message)
        self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)
