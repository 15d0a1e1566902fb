"""Collision-free motion with OMPL: planner by name, simplification, timing, checking.

A query plans one group of the robot's configuration (``arm``, ``base`` or ``all``);
the rest stays where the world has it. The arm plans in a bounded R^n, a mobile base in
SE2 (yaw wraps). The solution is simplified (shortcutting, a budget of passes), then
time-parameterised within the URDF velocity limits and the robot's acceleration limit.

By default each state of a query is checked once (:mod:`tampbt.motion.validity`): the
planner and the simplifier ask again about many states, and the world does not change.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from tampbt.errors import InputError, PlanningError
from tampbt.geometry.pose import Floats, wrap_angle, wrap_angles
from tampbt.geometry.scene import PlannerConfig
from tampbt.geometry.world import CollisionWorld
from tampbt.interrupts import deferred_interrupts
from tampbt.motion.spaces import Space, VectorSpace, space_for
from tampbt.motion.timing import time_parameterize
from tampbt.motion.trajectory import Trajectory

if TYPE_CHECKING:  # it imports OMPL: loaded when a plan needs it
    from tampbt.motion.validity import BisectionOrders

# Geometric planners of the OMPL wheel that solve our problems (checked by the tests).
PLANNER_NAMES = (
    # AORRTC is left out: this wheel's binding hands back a path with garbage states.
    "RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "SORRTstar", "BITstar",
    "PRM", "PRMstar", "KPIECE1", "BKPIECE1", "LBKPIECE1", "FMT", "BFMT",
)
# Defaults that differ from OMPL's: FMT's 1000 samples cost seconds per query here.
_DEFAULT_PARAMS: dict[str, dict[str, float]] = {
    "FMT": {"num_samples": 300},
    "BFMT": {"num_samples": 300},
}
# The integer parameters (snake_case) of each planner, as this OMPL's setters declare them
# (tests/test_motion_spaces.py checks the table against the bindings): a whole value given
# for one is passed as an int, every other value as a float.
_INT_PARAMS: dict[str, frozenset[str]] = {
    "RRTstar": frozenset({"batch_size", "num_sampling_attempts"}),
    "InformedRRTstar": frozenset({"batch_size", "num_sampling_attempts"}),
    "SORRTstar": frozenset({"batch_size", "num_sampling_attempts"}),
    "BITstar": frozenset({"samples_per_batch"}),
    "PRM": frozenset({"max_nearest_neighbors"}),
    "PRMstar": frozenset({"max_nearest_neighbors"}),
    "FMT": frozenset({"num_samples"}),
    "BFMT": frozenset({"num_samples"}),
}


class NoPathInTime(PlanningError):
    """No collision-free path within ``time_limit`` seconds: the planner ran out of time
    (OMPL's ``Approximate solution`` or ``Timeout``), which is not a proof that no path
    exists. ``planner`` and ``status`` are OMPL's names."""

    def __init__(self, time_limit: float, planner: str, status: str) -> None:
        super().__init__(f"no collision-free path within {time_limit:g} s ({planner} ran out "
                         f"of time: {status})", hint="raise time_limit or try another planner")
        self.time_limit = time_limit
        self.planner = planner
        self.status = status


def _ompl() -> tuple[Any, Any, Any]:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)  # OMPL logs to stderr; errors reach the user as exceptions
    return ob, og, ou


def available_planners() -> tuple[str, ...]:
    """Planner names :class:`MotionPlanner` accepts (those this OMPL build has)."""
    _, og, _ = _ompl()
    return tuple(n for n in PLANNER_NAMES if hasattr(og, n))


def _snake(name: str) -> str:
    # maxNearestNeighbors -> max_nearest_neighbors; snake_case names stay as they are
    return re.sub(r"(?<!^)([A-Z])", r"_\1", name).lower()


def _setter(name: str) -> str:
    # range -> setRange, goal_bias -> setGoalBias, maxNearestNeighbors -> setMaxNearestNeighbors
    parts = re.split(r"[_\s]+", name)
    return "set" + "".join(p[:1].upper() + p[1:] for p in parts if p)


def planner_parameters(name: str) -> tuple[str, ...]:
    """Parameter names (snake_case) the planner ``name`` takes."""
    _, og, _ = _ompl()
    cls = getattr(og, name)
    skip = {"setup", "setName", "setProblemDefinition", "setProjectionEvaluator",
            "setIntermediateStates"}
    out = []
    for attr in dir(cls):
        if attr.startswith("set") and attr not in skip:
            out.append(re.sub(r"(?<!^)([A-Z])", r"_\1", attr[3:]).lower())
    return tuple(out)


def validate_planner_config(config: PlannerConfig, file: str | None = None) -> None:
    """InputError (with the scene line) for an unknown planner or parameter."""
    names = available_planners()
    if config.name not in names:
        raise InputError(f"unknown planner {config.name!r}", file=file, line=config.line,
                         hint=f"available: {', '.join(names)}")
    allowed = planner_parameters(config.name)
    lines = config.param_lines or (None,) * len(config.params)
    for (param, value), line in zip(config.params, lines, strict=True):
        key = re.sub(r"(?<!^)([A-Z])", r"_\1", param).lower()
        if key not in allowed:
            raise InputError(f"planner {config.name} has no parameter {param!r}", file=file,
                             line=line, hint=f"{config.name} takes: {', '.join(allowed) or 'none'}")
        if not math.isfinite(value) or (key in ("range", "goal_bias") and value <= 0):
            raise InputError(f"bad value {value} for parameter {param!r}", file=file, line=line)
        if key == "goal_bias" and value > 1:
            raise InputError(f"goal_bias must be in (0, 1], got {value}", file=file, line=line)


@dataclass(frozen=True)
class PlanStats:
    """What one :meth:`MotionPlanner.plan` call did (for benchmarks and logs)."""

    planner: str
    planning_time: float
    simplify_time: float
    timing_time: float
    collision_checks: int
    length_before: float
    length_after: float
    waypoints_before: int
    waypoints_after: int
    states_asked: int = 0
    """States whose validity the planner and simplifier asked for (repeats included);
    ``collision_checks`` of them went to pybullet."""


class MotionPlanner:
    """Plans collision-free trajectories in ``world`` with the OMPL planner ``config``.

    Determinism: OMPL's global RNG is seeded (``ou.RNG.setSeed``) before each plan and
    every OMPL object is built afresh per plan, so the same query in the same process
    state gives the same trajectory. (OMPL only honours the *first* seed set in a
    process; later seeds replay that sequence.)

    ``check_once`` (the default) answers each state of a query once and checks the
    simplifier's motions of an arm with
    :class:`~tampbt.motion.validity.QueryMotionValidator`; ``False`` keeps OMPL's own
    motion validator with every state asked of pybullet each time (the behaviour before,
    for benchmarks). Both give the same plans.
    """

    def __init__(self, world: CollisionWorld, config: PlannerConfig | None = None, *,
                 check_once: bool = True) -> None:
        self.world = world
        self.config = config or world.scene.planner
        self.check_once = check_once
        self._orders: BisectionOrders | None = None  # motion checking orders, made once
        validate_planner_config(self.config, world.scene.path)
        self.last_stats: PlanStats | None = None

    def with_planner(self, name: str, **params: float) -> MotionPlanner:
        """A planner on the same world with another OMPL planner (and parameters)."""
        known = planner_parameters(name) if name in available_planners() else ()
        keep = tuple((k, v) for k, v in self.config.params if k in known and k not in params)
        cfg = replace(self.config, name=name, params=keep + tuple(params.items()), param_lines=())
        return MotionPlanner(self.world, cfg, check_once=self.check_once)

    # ------------------------------------------------------------------ checks

    def _check_configuration(self, what: str, q: np.ndarray) -> None:
        world = self.world
        if not world.within_limits(q):
            bad = [f"{n}={v:.4f} not in [{lo:.4f}, {hi:.4f}]"
                   for n, v, lo, hi in zip(world.names, q, world.lower, world.upper, strict=True)
                   if not lo - 1e-9 <= v <= hi + 1e-9]
            raise PlanningError(f"{what} configuration is outside the joint limits: "
                                + "; ".join(bad))
        contacts = world.collisions(q)
        if contacts:
            listed = "; ".join(str(c) for c in contacts[:4])
            raise PlanningError(f"{what} configuration is in collision: {listed}")

    # ------------------------------------------------------------------ planning

    def plan(
        self,
        start: Floats,
        goal: Floats,
        time_limit: float | None = None,
        group: str = "arm",
        seed: int | None = None,
    ) -> Trajectory:
        """A timed, collision-free trajectory of ``group`` from ``start`` to ``goal``.

        ``start`` and ``goal`` are full configurations (``world.names``); values outside
        ``group`` must agree (they are held fixed) — the goal's are ignored. Raises
        :class:`PlanningError` (start/goal in collision or out of limits, no path in
        time) with the reason.
        """
        world, cfg = self.world, self.config
        ob, og, ou = _ompl()
        start_q, goal_full, idx = self._query(start, goal, group)
        limit = cfg.time_limit if time_limit is None else time_limit
        ou.RNG.setSeed(int(cfg.seed if seed is None else seed) + 1)  # OMPL: 0 = random
        space = space_for(group, world.lower[idx], world.upper[idx])
        ss, keep = self._setup(ob, og, space, idx, start_q[idx], goal_full[idx])
        asked, motions = keep[-2], keep[-1]

        checks0 = world.collision_checks
        t0 = time.perf_counter()
        # OMPL's own timed condition (what solve(seconds) makes), ended early by Ctrl-C:
        # raised in a callback, the interrupt would abort a planner that runs threads
        termination = ob.timedPlannerTerminationCondition(float(limit))
        with deferred_interrupts(on_interrupt=termination.terminate):
            status = ss.solve(termination)
        planning_time = time.perf_counter() - t0
        if not ss.haveExactSolutionPath():
            world.set_configuration(start_q)
            # OMPL stops at the limit without an exact path (an approximate one, or none):
            # time ran out, nothing proved that no path exists
            raise NoPathInTime(limit, cfg.name, str(status))
        path = ss.getSolutionPath()
        before = _waypoints(path, space)
        t1 = time.perf_counter()
        if cfg.simplify and cfg.simplify_time > 0:
            if motions is not None:  # the simplifier's motions: checked in Python
                ss.getSpaceInformation().setMotionValidator(motions)
            _simplify(ss.getPathSimplifier(), path, cfg.simplify_time)
        simplify_time = time.perf_counter() - t1
        waypoints = _waypoints(path, space)
        self._check_ends(space, waypoints, start_q, goal_full[idx], idx)
        checks = world.collision_checks - checks0
        t2 = time.perf_counter()
        space.fix_ends(waypoints, start_q[idx], goal_full[idx])
        trajectory = time_parameterize(
            [world.names[i] for i in idx], waypoints,
            world.max_velocity[idx], world.max_acceleration[idx],
        )
        timing_time = time.perf_counter() - t2
        se2 = space.wraps_yaw
        length_before, length_after = _length(before, se2), _length(waypoints, se2)
        self.last_stats = PlanStats(cfg.name, planning_time, simplify_time, timing_time, checks,
                                    length_before, length_after, len(before), len(waypoints),
                                    checks + (asked.hits if asked is not None else 0))
        world.set_configuration(start_q)
        return trajectory

    def _query(self, start: Floats, goal: Floats,
               group: str) -> tuple[np.ndarray, np.ndarray, list[int]]:
        """The start, the goal (the start outside ``group``) and the group's indices, both
        ends checked; the world is left at the start."""
        world = self.world
        start_q = np.asarray(start, dtype=float)
        goal_q = np.asarray(goal, dtype=float)
        for what, q in (("start", start_q), ("goal", goal_q)):
            if q.shape != (world.dof,):
                raise PlanningError(f"{what} needs {world.dof} values ({', '.join(world.names)}),"
                                    f" got {q.size}")
        idx = world.group_indices(group)
        goal_full = start_q.copy()
        goal_full[idx] = goal_q[idx]
        self._check_configuration("goal", goal_full)
        self._check_configuration("start", start_q)  # leaves the world at the start
        return start_q, goal_full, idx

    def _setup(self, ob: Any, og: Any, space: Space, idx: list[int], start: np.ndarray,
               goal: np.ndarray) -> tuple[Any, tuple[Any, ...]]:
        """OMPL's SimpleSetup of the query: space, validity, ends, planner, objective; and
        the Python objects it uses, to be kept alive while it runs (the last two: the
        query's :class:`QueryChecks` and motion validator, ``None`` without
        ``check_once`` or where OMPL's validator stays)."""
        cfg = self.config
        ompl_space = space.build(ob)
        free = self.world.make_checker(idx)
        checks = motions = None
        if self.check_once:
            from tampbt.motion.validity import QueryChecks

            checks = QueryChecks(free)
            read = space.reader()
            valid = checks.validity(read)
        else:
            valid = space.validity(free)
        ss = og.SimpleSetup(ompl_space)
        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(cfg.resolution / ompl_space.getMaximumExtent())
        if checks is not None and isinstance(space, VectorSpace):
            from tampbt.motion.validity import BisectionOrders, QueryMotionValidator

            if self._orders is None:
                self._orders = BisectionOrders()
            # for the simplifier (plan sets it then); the planner keeps OMPL's
            motions = QueryMotionValidator(si, ompl_space, read, checks, self._orders)
        s_state, g_state = ompl_space.allocState(), ompl_space.allocState()
        space.write(s_state, start)
        space.write(g_state, goal)
        ss.setStartAndGoalStates(s_state, g_state)
        ss.setPlanner(self._planner(og, si))
        objective = ob.PathLengthOptimizationObjective(si)
        if not cfg.optimize:
            objective.setCostThreshold(ob.Cost(math.inf))  # first solution is enough
        ss.setOptimizationObjective(objective)
        return ss, (ompl_space, valid, s_state, g_state, checks, motions)

    def _planner(self, og: Any, si: Any) -> Any:
        """The configured OMPL planner with its parameters (our defaults, then the scene's)."""
        cfg = self.config
        planner = getattr(og, cfg.name)(si)
        given = {_snake(k) for k, _ in cfg.params}
        defaults = [(k, v) for k, v in _DEFAULT_PARAMS.get(cfg.name, {}).items() if k not in given]
        ints = _INT_PARAMS.get(cfg.name, frozenset())
        for param, value in [*defaults, *cfg.params]:
            method = getattr(planner, _setter(param))
            method(int(value) if value == int(value) and _snake(param) in ints else value)
        return planner

    def _check_ends(self, space: Space, waypoints: np.ndarray, start_q: np.ndarray,
                    goal: np.ndarray, idx: list[int]) -> None:
        """PlanningError (the world back at the start) for a path that misses an end."""
        for what, got, want in (("start", waypoints[0], start_q[idx]),
                                ("goal", waypoints[-1], goal)):
            gap = got - want
            if space.wraps_yaw:
                gap[2] = wrap_angle(float(gap[2]))
            if float(np.max(np.abs(gap))) > 1e-6:
                self.world.set_configuration(start_q)
                raise PlanningError(f"{self.config.name} returned a path that does not end at "
                                    f"the {what}")


def _waypoints(path: Any, space: Space) -> np.ndarray:
    """The states of an OMPL path as rows of the group's values."""
    return np.array([space.read(path.getState(i)) for i in range(path.getStateCount())])


SIMPLIFY_PASS_S = 0.01
"""The simplification budget's unit of work: ``simplify_time`` / this many shortcut passes."""


def simplify_passes(budget: float) -> int:
    """Shortcut passes a ``simplify_time`` budget buys (at least one). The budget is counted
    in passes, not measured on the clock, so that a run repeats on a loaded machine (a
    clock cut different paths at different places)."""
    return max(1, round(budget / SIMPLIFY_PASS_S))


def _simplify(simplifier: Any, path: Any, budget: float) -> None:
    """Shortcut until nothing improves, at most :func:`simplify_passes` passes."""
    simplifier.reduceVertices(path, 0, 0, 0.33)
    for _ in range(simplify_passes(budget)):
        if path.getStateCount() <= 2:
            break
        changed = simplifier.ropeShortcutPath(path, 1.0, 0.1)
        changed = simplifier.reduceVertices(path, 0, 0, 0.33) or changed
        if not changed:
            break


def _length(points: np.ndarray, se2: bool) -> float:
    d = np.diff(points, axis=0)
    if se2 and len(d):  # SE2 distance: planar distance plus the wrapped yaw change
        return float(np.sum(np.hypot(d[:, 0], d[:, 1]) + np.abs(wrap_angles(d[:, 2]))))
    return float(np.linalg.norm(d, axis=1).sum()) if len(d) else 0.0


def check_trajectory(
    world: CollisionWorld,
    trajectory: Trajectory,
    resolution: float = 0.01,
    velocity_tolerance: float = 1e-6,
) -> None:
    """Dense validation: every state interpolated at ``resolution`` (max joint step) is
    within limits and collision-free, and no segment is faster than the velocity limits.
    Raises PlanningError naming the first violation."""
    index = {n: i for i, n in enumerate(world.names)}
    try:
        idx = [index[n] for n in trajectory.joint_names]
    except KeyError as error:
        raise PlanningError(f"trajectory joint {error} is not in the world") from None
    pos = trajectory.array()
    times = np.asarray(trajectory.times)
    q = world.configuration()
    vmax = world.max_velocity[idx]
    lower, upper = world.lower[idx], world.upper[idx]
    yaw_slot = idx.index(2) if world.robot_model.base_dof and 2 in idx else None
    for k in range(len(pos)):
        p = pos[k].copy()
        if yaw_slot is not None:
            p[yaw_slot] = wrap_angle(p[yaw_slot])
        if np.any(p < lower - 1e-9) or np.any(p > upper + 1e-9):
            raise PlanningError(f"trajectory sample {k} is outside the joint limits")
        if k == 0:
            continue
        step = pos[k] - pos[k - 1]
        dt = times[k] - times[k - 1]
        if np.any(np.abs(step) > (vmax * dt) * (1 + velocity_tolerance) + 1e-12):
            raise PlanningError(f"trajectory segment {k} exceeds the velocity limits")
        n = max(1, math.ceil(float(np.max(np.abs(step))) / resolution))
        for j in range(n + 1 if k == 1 else n):
            s = (j + (0 if k == 1 else 1)) / n
            c = q.copy()
            c[idx] = pos[k - 1] + s * step
            if world.collisions(c):
                contacts = world.collisions(c)
                raise PlanningError(f"trajectory is in collision at t={times[k - 1] + s * dt:.3f} s:"
                                    f" {contacts[0]}")
    world.set_configuration(q)
