"""The run loop: plan, generate the trees, tick them against the simulation, replan.

Each tick: apply the perturbations that are due, tick the tree once, apply the tree edits
the replanning nodes asked for (ReplanMotion: replace that step's Action Level Behavior;
ReplanTasks: regenerate and re-initialise the whole tree), then let ``tick_s`` of
simulated time pass. The run ends when the tree succeeds or fails, or at the time bounds.
Its outcome is checked against the simulator's own state: success means the tree
succeeded *and* the goal holds for the objects where they really are.

``RunOptions.strategy`` (one of :data:`STRATEGIES`) picks how execution reacts to the
world; the trees and nodes are the same for all but ``open-loop`` (docs/execution.md,
"Strategies").
"""

from __future__ import annotations

import contextlib
import json
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tampbt.atomic import write_text_atomic
from tampbt.bt import (
    FileLogger2,
    JsonLinesLogger,
    NodeExecutionError,
    NodeStatus,
    Tree,
    TreeNode,
)
from tampbt.errors import UsageError
from tampbt.execution.contacts import ContactLog, UnplannedContact
from tampbt.execution.context import (
    STRATEGIES,
    ExecutionContext,
    ReplanBudget,
    RunEvent,
    TreeEdit,
)
from tampbt.execution.lookahead import replan_blocked_later_steps
from tampbt.execution.nodes import execution_factory
from tampbt.execution.observe import RunObserver
from tampbt.execution.perturb import Applied, Injector, Perturbation
from tampbt.execution.record import StateRecorder
from tampbt.execution.settle import REST_TIME_S, SETTLE_TIMEOUT_S, Settled, Uprights, settle
from tampbt.execution.throttle import Throttled
from tampbt.generate import action_document, generate_trees
from tampbt.robot.backend import RobotBackend, RobotContact, RobotLost
from tampbt.robot.perception import BackendPerception
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import GeometricState, TampProblem, load_tamp_problem
from tampbt.tamp.solution import ActionSolution

__all__ = ["BACKENDS", "STRATEGIES", "BackendFactory", "RunObserver", "RunOptions", "RunResult",
           "Runner", "run_scenario"]

BACKENDS = ("sim", "ros")
"""Backends by name (``RunOptions.backend``, ``tampbt run --backend``): the pybullet
simulation in process, or whatever serves tampbt's ROS interfaces (docs/ros.md)."""


@dataclass
class RunOptions:
    """How to run: strategy, perturbations, seed, recording, bounds.

    ``strategy``: ``trees`` (default: the generated trees, plan-suffix monitor),
    ``literal`` (the perceived state must equal the one the plan expects),
    ``replan-always`` (ReplanTasks on every settled change of the world), ``open-loop``
    (the planned motions played without checks). ``open_loop=True`` is an alias of
    ``strategy="open-loop"``.
    """

    perturbations: list[Perturbation] = field(default_factory=list)
    seed: int = 0
    record_dir: Path | None = None
    tick_s: float = 0.05
    max_sim_s: float = 300.0
    max_wall_s: float = 600.0
    position_noise: float = 0.0
    max_motion_replans: int = 10
    max_task_replans: int = 4
    snapshots: bool = True
    gif: bool = False
    strategy: str = "trees"
    open_loop: bool = False  # alias of strategy="open-loop" (kept equal to it)
    gui: bool = False  # open pybullet's own window on the simulation (needs a display)
    backend: str = "sim"  # one of BACKENDS (a Runner's backend_factory overrides it)
    rest_time_s: float = REST_TIME_S  # the goal is verified once the world rested this long
    settle_timeout_s: float = SETTLE_TIMEOUT_S  # ... or, still moving after this, fails

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise UsageError(f"unknown backend {self.backend!r}",
                             hint="one of " + ", ".join(BACKENDS))
        if self.strategy not in STRATEGIES:
            raise UsageError(f"unknown strategy {self.strategy!r}",
                             hint="one of " + ", ".join(STRATEGIES))
        if self.open_loop and self.strategy not in ("trees", "open-loop"):
            raise UsageError(f"open_loop=True contradicts strategy {self.strategy!r}",
                             hint='open_loop=True is strategy="open-loop"; pass one of them')
        if self.open_loop:
            self.strategy = "open-loop"
        self.open_loop = self.strategy == "open-loop"


@dataclass
class RunResult:
    """What happened. ``outcome`` is verified in the simulator's final state."""

    outcome: str
    reason: str
    replans: dict[str, int]
    sim_time_s: float
    wall_time_s: float
    ticks: int
    goal_verified: bool
    tree_status: str
    plan: list[str]
    record_dir: str | None
    events: list[dict] = field(default_factory=list)
    replan_motion_ms: list[float] = field(default_factory=list)
    replan_tasks_s: list[float] = field(default_factory=list)
    perturbations: list[dict] = field(default_factory=list)  # one record each, see docs
    recovery_s: float | None = None  # first applied perturbation -> first replanning (sim s)
    goal_after_s: float | None = None  # first applied perturbation -> goal verified (sim s)
    unplanned_contacts: list[dict] = field(default_factory=list)
    strategy: str = "trees"  # the execution strategy of the run (RunOptions.strategy)
    # how the world settled before the goal was verified: at_rest, waited_s, problems
    settled: dict = field(default_factory=dict)

    @property
    def perturbed(self) -> bool:
        """Whether some perturbation changed the world (False: none was applied)."""
        return any(p["applied"] for p in self.perturbations)

    def to_json(self) -> dict:
        """The ``--json`` form."""
        return asdict(self)


BackendFactory = Callable[[TampProblem, RunOptions], RobotBackend]
"""Makes the robot backend of a run (``Runner(..., backend_factory=...)``)."""


def make_backend(problem: TampProblem, options: RunOptions) -> RobotBackend:
    """The backend ``options.backend`` names: ``sim`` (pybullet in process, seeded) or
    ``ros`` (a :class:`~tampbt.robot.ros.RosBackend` on the ROS master of the
    environment; ExecutionError, exit code 4, when it is unreachable)."""
    if options.backend == "ros":
        from tampbt.robot.ros import RosBackend

        return RosBackend(problem.scene)
    from tampbt.robot.sim import SimBackend

    return SimBackend(problem.scene, seed=options.seed, gui=options.gui)


class Runner:
    """One execution of a TAMP problem against a robot backend (see module docstring).

    Without ``options.record_dir`` the run's files go to a ``tampbt-run-*`` temporary
    folder that :meth:`run` deletes when it ends.

    ``backend_factory`` makes the backend (default :func:`make_backend`, by
    ``options.backend``). Perturbations need a backend with world control (the
    simulation, in process or served over ROS): on another a :class:`UsageError`.
    """

    def __init__(self, problem: TampProblem, options: RunOptions,
                 progress: Callable[[str], None] | None = None,
                 observers: Sequence[RunObserver] = (),
                 backend_factory: BackendFactory | None = None) -> None:
        self.problem = problem
        self.options = options
        self.backend_factory = backend_factory or make_backend
        # states.jsonl for replays (tampbt view) is recorded for every run
        self.observers = [StateRecorder(), *observers]
        self.say = progress or (lambda message: None)
        # without a record folder the run works in a temporary one, deleted at its end
        self._temporary = options.record_dir is None
        self.run_dir = options.record_dir or Path(_tempdir())
        try:
            self.run_dir.mkdir(parents=True, exist_ok=True)
            probe = self.run_dir / ".tampbt-write-test"
            probe.write_text("")
            probe.unlink()
        except OSError as error:
            raise UsageError(f"cannot write the record folder {self.run_dir}: "
                             f"{error.strerror or error}",
                             hint="pass a writable folder with --record") from None
        self.snapshots: list[str] = []
        self.frames: list[Path] = []
        self._loggers: list = []
        self._segment = 0
        self._sim_time: float | None = None  # simulated time when execution ended

    # ------------------------------------------------------------------ setup
    def _build_tree(self, ctx: ExecutionContext, folder: Path) -> Tree:
        written = generate_trees(ctx.cursor.solution, ctx.problem.task, folder)
        tree = execution_factory(ctx).create_tree_from_file(written.main)
        self._new_segment(ctx, tree)
        return tree

    def _new_segment(self, ctx: ExecutionContext, tree: Tree) -> None:
        """Log ``tree`` into the next trace-N.jsonl / run-N.btlog: each file's header
        describes the tree it logs (a .btlog embeds the tree XML once, at its start)."""
        self._close_loggers()
        self._segment += 1
        self._loggers = [
            RunTraceLogger(tree, self.run_dir / f"trace-{self._segment}.jsonl", ctx),
            FileLogger2(tree, self.run_dir / f"run-{self._segment}.btlog"),
        ]
        for observer in self.observers:
            observer.tree_changed(tree, ctx)

    def _snapshot(self, backend: RobotBackend, name: str) -> None:
        world = backend.world_control
        if not self.options.snapshots or world is None:
            return  # a real robot takes no pictures of its world
        folder = self.run_dir / "snapshots"
        folder.mkdir(exist_ok=True)
        path = folder / f"{len(self.snapshots):02d}_{name}.png"
        try:
            world.snapshot(path)
        except RobotLost:
            return  # the run notes why; a missing picture is no second failure
        self.snapshots.append(str(path))

    # ------------------------------------------------------------------ the loop
    def run(self) -> RunResult:
        """Plan, execute, verify; see the class docstring. The run's logs are complete and
        every observer is closed (ports, threads) however the run ends, an error included.
        A run without ``record_dir`` leaves nothing behind: its temporary folder is
        deleted however it ends (Ctrl-C included), and its result has no ``record_dir``."""
        started = time.perf_counter()
        try:
            return self._run()
        except KeyboardInterrupt:
            if not self._temporary:
                self._write_interrupted(time.perf_counter() - started)
            raise
        finally:
            try:
                self._close_loggers()
                for observer in self.observers:
                    observer.close()
            finally:
                if self._temporary:
                    shutil.rmtree(self.run_dir, ignore_errors=True)

    def _write_interrupted(self, wall_s: float) -> None:
        """summary.json of a run cut by Ctrl-C: the record folder then says how it ended
        (its logs and pictures are whole, and go up to the interrupt)."""
        summary = {"outcome": "interrupted",
                   "reason": "interrupted (Ctrl-C) before the run ended: the logs here go "
                             "up to that moment",
                   "sim_time_s": None if self._sim_time is None else round(self._sim_time, 3),
                   "wall_time_s": round(wall_s, 3), "strategy": self.options.strategy,
                   "record_dir": str(self.run_dir)}
        with contextlib.suppress(OSError):
            write_text_atomic(self.run_dir / "summary.json", json.dumps(summary, indent=1))

    def _close_loggers(self) -> None:
        loggers, self._loggers = self._loggers, []
        for logger in loggers:
            logger.close()

    def _run(self) -> RunResult:
        """Set up, execute, close the backend (however execution ended), then write the
        result (summary.json) and hand it to the observers."""
        started = time.perf_counter()
        ctx = self._set_up()
        run = _Execution(ctx, ctx.backend,
                         Injector(list(self.options.perturbations), seed=self.options.seed),
                         started)
        try:
            status, verified = self._execute(run)
        finally:
            sim_time = self._sim_time = run.backend.time
            run.backend.close()
            ctx.manager.close()
        run.records += [_PerturbationRecord(a) for a in run.injector.never_applied(sim_time)]
        result = self._result(run, status, verified, sim_time)
        write_text_atomic(self.run_dir / "summary.json", json.dumps(result.to_json(), indent=1))
        for observer in self.observers:
            observer.finished(result)
        return result

    def _set_up(self) -> ExecutionContext:
        """Plan the task and its motions, start the backend: the run's context."""
        opts = self.options
        if self.backend_factory is make_backend and opts.backend == "ros":
            from tampbt.robot.ros import check_master, require_ros

            require_ros()
            check_master()  # fail at once, not after planning
        # the planner's progress, throttled: a long task replanning is never silent
        manager = TampManager(self.problem, progress=Throttled(self.say, prefix="planning: "))
        self.say("planning task and motions")
        solution = manager.solve()
        self.say(f"plan of {len(solution.plan)} actions: " + " ".join(solution.plan.lines()))
        backend = self.backend_factory(self.problem, opts)
        if opts.perturbations and backend.world_control is None:
            backend.close()
            raise UsageError("perturbations need a simulated world, and this backend has "
                             "none (a real robot, or a server without the world services)",
                             hint="drop --perturb, or run against tampbt sim-server")
        perception = BackendPerception(backend, position_noise=opts.position_noise,
                                       seed=opts.seed, scene=self.problem.scene)
        replans = ReplanBudget(max_motion=opts.max_motion_replans,
                               max_task=opts.max_task_replans)
        ctx = ExecutionContext(self.problem, solution, backend, perception, manager,
                               self.run_dir, replans=replans, strategy=opts.strategy)
        ctx.on_event = self._on_event
        return ctx

    def _execute(self, run: _Execution) -> tuple[NodeStatus, bool]:
        """Execute by the run's strategy, then check the goal in the simulator: the final
        status and whether the goal holds there. A robot that stops answering ends the
        execution as a failure, with the reason."""
        ctx, backend = run.ctx, run.backend
        ctx.uprights = Uprights.of(ctx.problem.scene, {
            label: backend.object_pose(label) for label in backend.object_labels})
        for observer in self.observers:
            observer.started(ctx, backend)
        self._snapshot(backend, "start")
        try:
            if self.options.strategy == "open-loop":
                status = self._open_loop(run)
            else:
                status = self._closed_loop(run)
        except (RobotLost, NodeExecutionError) as error:
            lost = _robot_lost(error)
            if lost is None:
                raise
            # the robot or its server stopped answering (inside a node: the engine wraps
            # what a node raises, the cause is kept)
            ctx.failure = f"robot lost: {lost.message}"
            status = NodeStatus.FAILURE
            self._close_loggers()
        try:
            verified = self._verify(run, status)
        except RobotLost:
            verified = False
        self._snapshot(backend, "end")
        if self.options.gif:
            self._write_gif()
        return status, verified

    def _closed_loop(self, run: _Execution) -> NodeStatus:
        """The generated trees, ticked until they end or a time bound is met: each tick
        the perturbations that are due, one tick of the tree and its edits, the lookahead
        over later steps when the world changed, then ``tick_s`` of simulated time."""
        ctx, opts, replans = run.ctx, self.options, run.ctx.replans
        tree = self._build_tree(ctx, self.run_dir / "bt")
        self.say(f"executing {self.run_dir / 'bt' / 'main.xml'}")
        status = NodeStatus.RUNNING
        looked_ahead = 0  # the world version the later steps were checked in
        while True:
            ctx.tick += 1
            self._apply_due_perturbations(run)
            before = (replans.motion, replans.task)
            tree, status = self._tick(run, tree)
            if status in (NodeStatus.SUCCESS, NodeStatus.FAILURE) or ctx.failure:
                break
            # replan-always: a change replans the whole task, motions included
            current = ctx.cursor.current_step
            if (ctx.watch.version != looked_ahead and current is not None
                    and opts.strategy != "replan-always"):
                looked_ahead = ctx.watch.version
                tree = self._look_ahead(run, tree, current)
            if before != (replans.motion, replans.task):
                self._replanned(run, motion=replans.motion != before[0])
            if self._out_of_time(run):
                break
            if opts.gif and ctx.tick % 10 == 0:
                self._frame(run.backend)
            for episode in self._advance(run, ctx.cursor.executing()):
                ctx.note("contact", f"unplanned contact: {episode.robot_part} with "
                         f"{episode.other} ({episode.depth * 1000:.1f} mm deep)")
        tree.halt_tree()
        self._close_loggers()
        return status

    def _tick(self, run: _Execution, tree: Tree) -> tuple[Tree, NodeStatus]:
        """Tick ``tree`` once (timing the replanning it ran), apply the edits it asked
        for and tell the observers: the tree as it is now, and the tick's status."""
        replans = run.ctx.replans
        before = (replans.motion, replans.task)
        t0 = time.perf_counter()
        status = tree.tick_once()
        spent = time.perf_counter() - t0
        if replans.task != before[1]:
            run.tasks_s.append(spent)  # this tick ran ReplanTasks
        elif replans.motion != before[0]:
            run.motion_ms.append(spent * 1000)  # this tick ran ReplanMotion
        tree = self._apply_edits(run.ctx, tree)
        for observer in self.observers:
            observer.ticked(tree, status, run.ctx)
        return tree, status

    def _look_ahead(self, run: _Execution, tree: Tree, current: int) -> Tree:
        """The world changed: replan at once the steps after ``current`` that it blocks
        (timed as one motion replanning); the tree with their edits applied."""
        t0 = time.perf_counter()
        if replan_blocked_later_steps(run.ctx, current):
            run.motion_ms.append((time.perf_counter() - t0) * 1000)
            tree = self._apply_edits(run.ctx, tree)
        return tree

    def _replanned(self, run: _Execution, motion: bool) -> None:
        """This tick replanned: the perturbations that changed the world count as
        recovered from now; a motion replanning is photographed (a task replanning was,
        as its tree was rebuilt)."""
        for record in run.records:
            if record.applied.changed and record.recovered_at is None:
                record.recovered_at = run.backend.time
        if motion:
            self._snapshot(run.backend, f"replan_motion_{run.ctx.replans.motion}")

    def _out_of_time(self, run: _Execution) -> bool:
        """Whether a time bound is met (``ctx.failure`` then says which)."""
        opts = self.options
        if run.backend.time >= opts.max_sim_s:
            run.ctx.failure = f"timed out after {opts.max_sim_s:g} s of simulated time"
            return True
        if time.perf_counter() - run.started >= opts.max_wall_s:
            run.ctx.failure = f"timed out after {opts.max_wall_s:g} s of wall time"
            return True
        return False

    def _advance(self, run: _Execution, executing: ActionSolution | None
                 ) -> list[UnplannedContact]:
        """Let ``tick_s`` of simulated time pass; the unplanned contact episodes that
        began in it (judged against the step ``executing``)."""
        run.backend.advance(self.options.tick_s)
        return run.contacts.add(_contacts(run.backend), executing, self.options.tick_s)

    def _result(self, run: _Execution, status: NodeStatus, verified: bool,
                sim_time: float) -> RunResult:
        """The run's result; its outcome is success only for a tree that succeeded, a goal
        verified in the simulator and no unplanned contact."""
        ctx, episodes = run.ctx, run.contacts.episodes
        ok = status is NodeStatus.SUCCESS and verified and not episodes
        result = RunResult(
            outcome="success" if ok else "failure", reason=self._reason(run, status, verified),
            replans={"motion": ctx.replans.motion, "task": ctx.replans.task},
            sim_time_s=round(sim_time, 3),
            wall_time_s=round(time.perf_counter() - run.started, 3),
            ticks=ctx.tick, goal_verified=verified, tree_status=status.name,
            plan=ctx.cursor.solution.plan.lines(),
            record_dir=None if self._temporary else str(self.run_dir),
            events=[_event(e) for e in ctx.events], replan_motion_ms=run.motion_ms,
            replan_tasks_s=run.tasks_s,
            perturbations=[r.to_json(sim_time if ok else None) for r in run.records],
            unplanned_contacts=[e.to_json() for e in episodes],
            strategy=self.options.strategy, settled=_settled_json(run.settled))
        bit = next((p for p in result.perturbations if p["applied"]), None)
        if bit is not None:
            result.recovery_s, result.goal_after_s = bit["recovery_s"], bit["goal_after_s"]
        return result

    def _reason(self, run: _Execution, status: NodeStatus, verified: bool) -> str:
        """Why the run ended as it did, in one sentence."""
        ctx, episodes = run.ctx, run.contacts.episodes
        succeeded = status is NodeStatus.SUCCESS
        if succeeded and verified and not episodes:
            return "goal reached and verified in the simulator"
        if succeeded and verified:
            first = episodes[0]
            return (f"goal reached, but unsafe: {len(episodes)} unplanned contact(s), first "
                    f"{first.robot_part} with {first.other} at t={first.start:.2f} s")
        if ctx.failure:
            return ctx.failure
        if succeeded and run.settled is not None and run.settled.reason is not None:
            return f"the tree succeeded, but the goal check failed: {run.settled.reason}"
        if succeeded:
            return ("the playback ended" if self.options.strategy == "open-loop" else
                    "the tree succeeded") + " but the simulator's state does not satisfy the goal"
        return f"tree ended {status.name}" + (
            f" after: {ctx.events[-1].message}" if ctx.events else "")

    def _on_event(self, event: RunEvent) -> None:
        self.say(f"t={event.time:6.2f}s {event.kind}: {event.message}")
        for observer in self.observers:
            observer.event(event)

    def _apply_edits(self, ctx: ExecutionContext, tree: Tree) -> Tree:
        edits, ctx.pending = ctx.pending, []
        for edit in edits:
            tree = self._apply(ctx, tree, edit)
        if any(edit.kind == "replace_step" for edit in edits) and not any(
                edit.kind == "rebuild" for edit in edits):
            # the replaced steps carry new trajectories and new node uids: a new log
            # segment whose header is the tree as it runs now
            self._new_segment(ctx, tree)
        return tree

    def _apply(self, ctx: ExecutionContext, tree: Tree, edit: TreeEdit) -> Tree:
        if edit.kind == "replace_step" and edit.step is not None:
            ctx.cursor.replace_step(edit.step)
            # planned from where the robot stopped (a drive cut short between regions):
            # its pre-condition is the trajectory's own start check, not the start region
            overrides = {"from_region": ""} if edit.from_here else None
            document = action_document(edit.step, ctx.cursor.solution, ctx.problem.task,
                                       overrides=overrides)
            tree.replace_subtree(edit.step.node_name, document)
            return tree
        if edit.kind == "rebuild" and edit.solution is not None:
            tree.halt_tree()
            ctx.adopt(edit.solution)
            folder = self.run_dir / f"replan-{ctx.replans.task}" / "bt"
            self._snapshot(ctx.backend, f"replan_tasks_{ctx.replans.task}")
            return self._build_tree(ctx, folder)
        raise AssertionError(edit.kind)  # pragma: no cover

    def _apply_due_perturbations(self, run: _Execution) -> None:
        """Queue what the observers ask for, then apply every perturbation that is due:
        each recorded, noted as an event and photographed (every strategy alike)."""
        backend = run.backend
        for observer in self.observers:
            run.injector.add(observer.requested(), backend.time)
        for applied in run.injector.due(backend.time, run.ctx):
            run.records.append(_PerturbationRecord(applied))
            run.ctx.note("perturbation", f"{applied.perturbation}: {applied.effect}"
                         + ("" if applied.changed else " (not applied)"))
            if applied.changed and run.ctx.uprights is not None:
                run.ctx.uprights.moved_by_others({
                    label: backend.object_pose(label) for label in backend.object_labels})
            self._snapshot(backend, f"perturbation_{applied.perturbation.kind}")

    def _open_loop(self, run: _Execution) -> NodeStatus:
        """Baseline: play every planned motion and gripper command in order, no checks."""
        ctx, backend = run.ctx, run.backend
        for step in ctx.cursor.solution.steps:
            for motion in step.motions:
                if motion.trajectory is not None:
                    handle = backend.follow_trajectory(motion.trajectory)
                elif motion.name == "close":
                    handle = backend.close_gripper()
                else:
                    handle = backend.open_gripper()
                while handle.state().status.value == "running":
                    ctx.tick += 1
                    self._apply_due_perturbations(run)
                    self._advance(run, step)
                    if backend.time >= self.options.max_sim_s:
                        handle.cancel()
                        ctx.failure = "timed out"
                        return NodeStatus.FAILURE
        return NodeStatus.SUCCESS

    def _verify(self, run: _Execution, status: NodeStatus) -> bool:
        """Let the world come to rest (:func:`~tampbt.execution.settle.settle`, the robot
        standing still, contacts still watched), then whether the goal holds in the
        simulator with every object at rest, upright and where it was put (the problems
        go to ``run.settled``). A run that already failed is not waited for."""
        ctx, backend = run.ctx, run.backend
        if status is NodeStatus.SUCCESS and ctx.failure:
            return False  # the tree finished, but a place's own check failed it
        if status is NodeStatus.SUCCESS and ctx.uprights is not None:
            settled = settle(backend, ctx.uprights, lambda dt: self._settle_step(run, dt),
                             self.options.tick_s, rest_time_s=self.options.rest_time_s,
                             timeout_s=self.options.settle_timeout_s)
            run.settled = settled
            if settled.reason is not None:
                ctx.note("failure", f"goal check: {settled.reason}")
                return False
        return self._goal_in_simulator(ctx, backend)

    def _settle_step(self, run: _Execution, dt: float) -> None:
        """One tick of settling: time passes, contacts are still unplanned ones."""
        for episode in self._advance(run, None):
            run.ctx.note("contact", f"unplanned contact: {episode.robot_part} with "
                         f"{episode.other} ({episode.depth * 1000:.1f} mm deep)")
        for observer in self.observers:
            observer.waited(run.ctx)

    def _goal_in_simulator(self, ctx: ExecutionContext, backend: RobotBackend) -> bool:
        truth = GeometricState(
            {label: backend.object_pose(label) for label in backend.object_labels},
            backend.held_object(), backend.base_pose())
        state = ctx.problem.symbolic_state(truth,
                                           previous=ctx.cursor.model or ctx.problem.task.init)
        return ctx.problem.task.goal_holds(state)

    def _frame(self, backend: RobotBackend) -> None:
        world = backend.world_control
        if world is None:
            return
        folder = self.run_dir / "frames"
        folder.mkdir(exist_ok=True)
        path = folder / f"{len(self.frames):04d}.png"
        world.snapshot(path, width=320, height=240)
        self.frames.append(path)

    def _write_gif(self) -> None:
        if not self.frames:
            return
        from PIL import Image

        images = [Image.open(p) for p in self.frames]
        images[0].save(self.run_dir / "run.gif", save_all=True, append_images=images[1:],
                       duration=100, loop=0)


class RunTraceLogger(JsonLinesLogger):
    """The run's trace: one JSON object per node transition, ``{"t", "sim_t", "tick",
    "uid", "path", "node", "from", "to"}``: ``t`` wall-clock seconds since the trace
    began, ``sim_t`` the simulated time, ``tick`` the run's tick number."""

    def __init__(self, tree: Tree, target: Path, ctx: ExecutionContext) -> None:
        self._ctx = ctx
        super().__init__(tree, target)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        record = {"t": round(timestamp - self.first_timestamp, 6),
                  "sim_t": round(self._ctx.backend.time, 4), "tick": self._ctx.tick,
                  "uid": node.uid, "path": node.path, "node": node.registration_id,
                  "from": prev.name, "to": status.name}
        self._stream.write(json.dumps(record) + "\n")


@dataclass
class _Execution:
    """One run's moving parts and tallies, which the pieces of the loop share."""

    ctx: ExecutionContext
    backend: RobotBackend
    injector: Injector
    started: float  # time.perf_counter() when the run began (the wall-time bound)
    records: list[_PerturbationRecord] = field(default_factory=list)
    contacts: ContactLog = field(default_factory=ContactLog)
    motion_ms: list[float] = field(default_factory=list)  # each ReplanMotion's wall time
    tasks_s: list[float] = field(default_factory=list)  # each ReplanTasks' wall time
    settled: Settled | None = None  # how the world came to rest before the goal check


@dataclass
class _PerturbationRecord:
    """A perturbation as the run saw it, and when the first replanning after it came."""

    applied: Applied
    recovered_at: float | None = None

    def to_json(self, goal_at: float | None) -> dict:
        a = self.applied
        return {"spec": str(a.perturbation), "kind": a.perturbation.kind,
                "t": round(a.time, 3), "effect": a.effect, "applied": a.changed,
                "recovery_s": None if self.recovered_at is None or not a.changed else round(
                    self.recovered_at - a.time, 3),
                "goal_after_s": None if goal_at is None or not a.changed else round(
                    goal_at - a.time, 3)}


def _robot_lost(error: BaseException | None) -> RobotLost | None:
    """The RobotLost ``error`` is, or was raised from, if any."""
    while error is not None:
        if isinstance(error, RobotLost):
            return error
        error = error.__cause__
    return None


def _contacts(backend: RobotBackend) -> list[RobotContact]:
    """What the world saw the robot touch since the last call (none on a real robot)."""
    world = backend.world_control
    return world.take_contacts() if world is not None else []


def _settled_json(settled: Settled | None) -> dict:
    """``summary.json``'s ``settled``: whether the world came to rest before the goal
    check, after how long (simulated s), and what was wrong then ({} when not waited)."""
    if settled is None:
        return {}
    return {"at_rest": settled.at_rest, "waited_s": round(settled.waited_s, 3),
            "problems": list(settled.problems)}


def _event(e: RunEvent) -> dict:
    return {"t": round(e.time, 3), "kind": e.kind, "message": e.message}


def _tempdir() -> str:
    import tempfile

    return tempfile.mkdtemp(prefix="tampbt-run-")


def run_scenario(config: str, options: RunOptions | None = None,
                 progress: Callable[[str], None] | None = None,
                 observers: Sequence[RunObserver] = (),
                 backend_factory: BackendFactory | None = None) -> RunResult:
    """Load a TAMP configuration and run it (see :class:`Runner`; ``observers`` watch
    it, :mod:`tampbt.execution.observe`)."""
    problem = load_tamp_problem(config)
    return Runner(problem, options or RunOptions(), progress, observers,
                  backend_factory).run()
