"""What every action kind is made of, and the motion tools the kinds plan with.

A kind (:class:`Kind`) is one module of this package: its roles (which PDDL parameters
are the robot, the object, the region...), the attributes of its ``tamp.xml`` element,
its motion planning, the name of its Action Level Behavior template and the geometric
predicate tests it contributes (:class:`PredicateTestSpec`: one implementation, used at
planning time by :class:`tampbt.tamp.problem.TampProblem` and at run time by the BT
condition nodes). :class:`MotionTools` is what a kind's planner may call: IK, a
collision-free connection, the action's search budget.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.pose import Pose
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld
    from tampbt.motion.planner import MotionPlanner
    from tampbt.motion.trajectory import Trajectory
    from tampbt.tamp.config import ActionGeometry, ObjectBinding
    from tampbt.tamp.problem import GeometricState, TampProblem
    from tampbt.tamp.solution import ActionSolution, Motion
    from tampbt.xmlfile import ElementReader, XmlNode

Progress = Callable[[str], None]

FAILURE_KINDS = ("unreachable", "in collision", "no path", "out of time")
"""Why one try of a geometric search failed: IK out of reach, reachable only in collision
(or a start in contact), no collision-free path within the planner's limit, the action's
budget ran out during the try."""


class ActionInfeasible(PlanningError):
    """A plan action with no feasible motion; the manager feeds it back to task planning.

    ``kind`` is one of :data:`FAILURE_KINDS` for a single failed try, ``None`` for the
    verdict on the whole action."""

    def __init__(self, action: GroundAction, reason: str, kind: str | None = None,
                 timed_out: bool = False) -> None:
        super().__init__(f"{action}: {reason}")
        self.action = action
        self.reason = reason
        self.kind = kind
        # the motion planner ran out of time (no proof that no path exists)
        self.timed_out = timed_out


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
    its grasp (end-effector pose in the object frame), object poses by scene label, and
    whether the hand is open. Planning assumes open fingers, so a step that grasps from a
    closed hand (a grasp that failed or was halted) opens it first."""

    q: np.ndarray
    held: str | None = None
    grasp: Pose | None = None
    poses: dict[str, Pose] = field(default_factory=dict)
    hand_open: bool = True

    def copy(self) -> MotionState:
        return MotionState(np.asarray(self.q, dtype=float).copy(), self.held, self.grasp,
                           dict(self.poses), self.hand_open)


def reset_world(world: CollisionWorld, g: MotionState) -> None:
    """Put the planning ``world`` in state ``g``: objects at their poses (one no longer
    perceived parked far away, out of every motion's way), the robot at ``g.q``, the held
    object attached with its grasp."""
    for label in list(world.attached):
        world.detach(label)
    for label in world.object_labels:
        world.set_object_pose(label, g.poses.get(label, Pose((100.0, 100.0, -100.0),
                                                             (0.0, 0.0, 0.0, 1.0))))
    # fingers stay open in the planning world: the held object is attached and exempt
    # from finger contacts, and solve_ik misbehaves with the fingers at their limit
    world.set_gripper("open")
    world.set_configuration(g.q)
    if g.held is not None and g.grasp is not None:
        world.attach(g.held, g.grasp)


class MotionTools:
    """The planning services a kind uses: the collision world, IK, connections between
    configurations (OMPL), and the running action's search (budget, failure counts)."""

    def __init__(self, problem: TampProblem, world: CollisionWorld, motion: MotionPlanner,
                 progress: Progress, motion_time_limit_s: float | None = None) -> None:
        self.problem = problem
        self.world = world
        self.motion = motion
        self.progress = progress
        self.motion_time_limit_s = motion_time_limit_s
        self.home = np.asarray(world.spec.home_configuration, dtype=float)
        self.ik_seeds = 6  # alternatives (grasps, placements) are cheaper than deep IK search
        self.search_state: Search | None = None
        # a configured pick's object pose and a configured place's grasp, as first planned:
        # what the given configurations were made for (kinds/explicit.py)
        self.configured_for: dict[str, Pose] = {}

    def search(self) -> Search:
        """The running action's search (a fresh unlimited one outside an action)."""
        if self.search_state is None:
            self.search_state = Search("geometric search", math.inf, self.progress)
        return self.search_state

    def where(self, geometry: ActionGeometry) -> str:
        """``<place name="place"> (tamp.xml line 25)``: where to change a parameter."""
        line = f" line {geometry.line}" if geometry.line else ""
        return f'<{geometry.kind} name="{geometry.name}"> ({self.problem.config.path}{line})'

    def _limit_source(self, action: GroundAction, cut: bool) -> str:
        """Where the time limit of ``action``'s connection is set: the action's
        ``budget=`` when what was left of it cut the planner's limit short, the manager's
        override, else the scene's ``<planner time_limit>`` (its line) or its default."""
        geometry = self.problem.action_geometry(action)
        budget = f"budget= on {self.where(geometry)}"
        if cut:
            return f"what was left of {budget}"
        if self.motion_time_limit_s:
            return f"the manager's motion_time_limit_s; or {budget}"
        planner, scene = self.motion.config, self.problem.scene.path or "the scene"
        if planner.line is None:
            return (f"the default time_limit of {planner.time_limit:g} s: no <planner> in "
                    f"{scene}; or {budget}")
        return (f'<planner time_limit="{planner.time_limit:g}"> in {scene} line '
                f"{planner.line}; or {budget}")

    def arm_home(self, q: np.ndarray) -> np.ndarray:
        """``q`` with the arm at home (the base where it is)."""
        home = q.copy()
        arm = self.world.group_indices("arm")
        home[arm] = self.home[arm]
        return home

    def connect(self, action: GroundAction, name: str, start: np.ndarray, goal: np.ndarray,
                group: str = "arm") -> Motion:
        """A collision-free motion ``name`` of ``group`` from ``start`` to ``goal``."""
        from tampbt.motion.planner import NoPathInTime
        from tampbt.tamp.solution import Motion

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
        if self.search_state is not None:
            remaining = self.search_state.remaining()
            if remaining <= 0.01:
                raise ActionInfeasible(action, f"no time left for '{name}' (budget "
                                       f"{self.search_state.budget_s:g} s)", "out of time")
            cut = remaining < limit
            limit = min(limit, remaining)
        try:
            trajectory = self.motion.plan(start if escape is None else escape, goal,
                                          time_limit=limit, group=group)
        except NoPathInTime:
            # the planner ran out of time: say so, with the limit and where it is set
            raise ActionInfeasible(action, f"no path for '{name}' within {limit:g} s (the "
                                   f"limit: {self._limit_source(action, cut)})",
                                   "out of time" if cut else "no path",
                                   timed_out=True) from None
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
        from tampbt.motion.trajectory import Trajectory

        idx = self.world.group_indices(group)
        escape = time_parameterize(trajectory.joint_names,
                                   np.array([start[idx], trajectory.start]),
                                   self.world.max_velocity[idx] * 0.5,
                                   self.world.max_acceleration[idx])
        offset = escape.duration
        positions = escape.positions + trajectory.positions[1:]
        times = escape.times + tuple(t + offset for t in trajectory.times[1:])
        return Trajectory(trajectory.joint_names, positions, times)

    def hold(self, name: str, q: np.ndarray, seconds: float, group: str = "arm") -> Motion:
        """A motion that keeps ``group`` still at ``q`` for ``seconds`` (a wait)."""
        from tampbt.motion.trajectory import Trajectory
        from tampbt.tamp.solution import Motion

        idx = self.world.group_indices(group)
        names = tuple(self.world.names[i] for i in idx)
        point = tuple(float(v) for v in q[idx])
        return Motion(name, group, Trajectory(names, (point, point), (0.0, float(seconds))))

    def ik(self, action: GroundAction, target: Pose, q: np.ndarray, what: str,
           seeds: int | None = None) -> np.ndarray:
        """A collision-free configuration putting the end effector at ``target``
        (searched from ``q``); :class:`ActionInfeasible` when there is none."""
        from tampbt.geometry.ik import solve_ik

        self.world.set_configuration(q)
        try:
            return solve_ik(self.world, target, seeds=seeds or self.ik_seeds,
                            rng_seed=self.problem.config.seed)
        except PlanningError as error:
            kind = "in collision" if "in collision" in error.message else "unreachable"
            raise ActionInfeasible(action, f"{what}: {error.message}", kind) from None


Planner = Callable[[MotionTools, int, GroundAction, Mapping[str, str], "ActionGeometry",
                    MotionState], "ActionSolution"]
"""A kind's motion planning: (tools, step index, ground action, role -> PDDL object, its
geometry, the state it starts from, updated in place to the state after it)."""

AttributeParser = Callable[["ElementReader", "XmlNode"], Any]
"""Reads a kind's own attributes of its tamp.xml element into its settings object (a frozen
dataclass of the kind's module), stored as ``ActionGeometry.settings``."""

TestFunction = Callable[["TampProblem", Mapping[str, "ObjectBinding"], Mapping[str, str],
                         "GeometricState"], bool]
"""A predicate test: (problem, role -> binding, role -> PDDL object, geometric state)."""


@dataclass(frozen=True)
class PredicateTestSpec:
    """A geometric test a PDDL predicate can be mapped to (``<predicate test=...>``):
    the roles of its arguments, in order, and the test itself."""

    name: str
    roles: tuple[str, ...]
    holds: TestFunction
    doc: str = ""


@dataclass(frozen=True)
class Kind:
    """One action kind: see the module docstring."""

    name: str
    required: tuple[str, ...]
    optional: tuple[str, ...]
    attributes: tuple[str, ...]
    parse: AttributeParser
    plan: Planner
    template: str
    tests: tuple[PredicateTestSpec, ...] = ()
    doc: str = ""
    grasps: bool = False
    """Its steps close the gripper on their object (the robot holds it afterwards)."""
    releases: bool = False
    """Its steps open the gripper and let their object go."""
    drives_base: bool = False
    """Its steps may drive the mobile base."""
    steps: tuple[Any, ...] = ()
    """A user-defined kind's primitives (:class:`~tampbt.tamp.kinds.custom.Primitive`), in
    order; empty for a built-in kind."""

    @property
    def roles(self) -> tuple[str, ...]:
        return (*self.required, *self.optional)

    @property
    def uses_gripper(self) -> bool:
        """Whether its steps close or open the gripper (they need a robot that has one)."""
        return self.grasps or self.releases


def no_attributes(r: ElementReader, node: XmlNode) -> None:
    """An :data:`AttributeParser` for kinds without attributes of their own."""
    return None
