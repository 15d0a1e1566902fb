"""The run loop: plan, generate the trees, tick them against the simulation, replan.

Each tick: apply the perturbations that are due, tick the tree once, apply the tree edits
the replanning nodes asked for (ReplanMotion: replace that step's Action Level Behavior;
ReplanTasks: regenerate and re-initialise the whole tree), then let ``tick_s`` of
simulated time pass. The run ends when the tree succeeds or fails, or at the time bounds.
Its outcome is checked against the simulator's own state: success means the tree
succeeded *and* the goal holds for the objects where they really are.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tampbt.bt import FileLogger2, JsonLinesLogger, NodeStatus, Tree
from tampbt.errors import UsageError
from tampbt.execution.context import ExecutionContext, ReplanCounts, RunEvent, TreeEdit
from tampbt.execution.nodes import execution_factory
from tampbt.execution.perturb import Injector, Perturbation
from tampbt.generate import action_document, generate_trees
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import GeometricState, TampProblem, load_tamp_problem


@dataclass
class RunOptions:
    """How to run: perturbations, seed, recording, bounds."""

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
    open_loop: bool = False  # baseline: play the planned motions, no checks, no replanning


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
    perturbations: list[str] = field(default_factory=list)
    recovery_s: float | None = None  # perturbation -> first replanning done (sim s)
    goal_after_s: float | None = None  # perturbation -> goal verified (sim s)

    def to_json(self) -> dict:
        """The ``--json`` form."""
        return asdict(self)


class Runner:
    """One execution of a TAMP problem in simulation (see module docstring)."""

    def __init__(self, problem: TampProblem, options: RunOptions,
                 progress: Callable[[str], None] | None = None) -> None:
        self.problem = problem
        self.options = options
        self.say = progress or (lambda message: None)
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

    # ------------------------------------------------------------------ setup
    def _build_tree(self, ctx: ExecutionContext, folder: Path) -> Tree:
        written = generate_trees(ctx.solution, ctx.problem.task, folder)
        for logger in self._loggers:
            logger.close()
        self._segment += 1
        tree = execution_factory(ctx).create_tree_from_file(written.main)

        self._loggers = [
            JsonLinesLogger(tree, self.run_dir / f"trace-{self._segment}.jsonl"),
            FileLogger2(tree, self.run_dir / f"run-{self._segment}.btlog"),
        ]
        return tree

    def _snapshot(self, backend: SimBackend, name: str) -> None:
        if not self.options.snapshots:
            return
        folder = self.run_dir / "snapshots"
        folder.mkdir(exist_ok=True)
        path = folder / f"{len(self.snapshots):02d}_{name}.png"
        backend.snapshot(path)
        self.snapshots.append(str(path))

    # ------------------------------------------------------------------ the loop
    def run(self) -> RunResult:
        started = time.perf_counter()
        opts = self.options
        manager = TampManager(self.problem, progress=lambda m: None)
        self.say("planning task and motions")
        solution = manager.solve()
        self.say(f"plan of {len(solution.plan)} actions: " + " ".join(solution.plan))
        backend = SimBackend(self.problem.scene, seed=opts.seed)
        perception = SimPerception(backend, position_noise=opts.position_noise, seed=opts.seed)
        replans = ReplanCounts(max_motion=opts.max_motion_replans,
                               max_task=opts.max_task_replans)
        ctx = ExecutionContext(self.problem, solution, backend, perception, manager,
                               self.run_dir, replans=replans)
        ctx.on_event = lambda e: self.say(f"t={e.time:6.2f}s {e.kind}: {e.message}")
        injector = Injector(list(opts.perturbations), seed=opts.seed)
        motion_ms: list[float] = []
        tasks_s: list[float] = []
        perturbed_at: float | None = None
        recovered_at: float | None = None
        try:
            self._snapshot(backend, "start")
            if opts.open_loop:
                status = self._open_loop(ctx, injector)
            else:
                tree = self._build_tree(ctx, self.run_dir / "bt")
                self.say(f"executing {self.run_dir / 'bt' / 'main.xml'}")
                status = NodeStatus.RUNNING
                while True:
                    ctx.tick += 1
                    for p, what in injector.due(backend.time, ctx):
                        ctx.note("perturbation", f"{p}: {what}")
                        perturbed_at = perturbed_at if perturbed_at is not None else backend.time
                        self._snapshot(backend, f"perturbation_{p.kind}")
                    before = (replans.motion, replans.task)
                    t0 = time.perf_counter()
                    status = tree.tick_once()
                    spent = time.perf_counter() - t0
                    if replans.task != before[1]:
                        tasks_s.append(spent)  # this tick ran ReplanTasks
                    elif replans.motion != before[0]:
                        motion_ms.append(spent * 1000)  # this tick ran ReplanMotion
                    tree = self._apply_edits(ctx, tree)
                    if status in (NodeStatus.SUCCESS, NodeStatus.FAILURE) or ctx.failure:
                        break
                    if perturbed_at is not None and recovered_at is None and before != (
                            replans.motion, replans.task):
                        recovered_at = backend.time
                    if backend.time >= opts.max_sim_s:
                        ctx.failure = f"timed out after {opts.max_sim_s:g} s of simulated time"
                        break
                    if time.perf_counter() - started >= opts.max_wall_s:
                        ctx.failure = f"timed out after {opts.max_wall_s:g} s of wall time"
                        break
                    if opts.gif and ctx.tick % 10 == 0:
                        self._frame(backend)
                    backend.advance(opts.tick_s)
                tree.halt_tree()
                for logger in self._loggers:
                    logger.close()
            verified = self._goal_in_simulator(ctx, backend)
            self._snapshot(backend, "end")
            if opts.gif:
                self._write_gif()
        finally:
            sim_time = backend.time
            backend.close()
            ctx.manager.close()
        ok = status is NodeStatus.SUCCESS and verified
        if ok:
            reason = "goal reached and verified in the simulator"
        elif ctx.failure:
            reason = ctx.failure
        elif status is NodeStatus.SUCCESS:
            reason = "the tree succeeded but the simulator's state does not satisfy the goal"
        else:
            reason = f"tree ended {status.name}" + (
                f" after: {ctx.events[-1].message}" if ctx.events else "")
        result = RunResult(
            outcome="success" if ok else "failure", reason=reason,
            replans={"motion": replans.motion, "task": replans.task},
            sim_time_s=round(sim_time, 3), wall_time_s=round(time.perf_counter() - started, 3),
            ticks=ctx.tick, goal_verified=verified, tree_status=status.name,
            plan=list(ctx.solution.plan), record_dir=str(self.run_dir),
            events=[_event(e) for e in ctx.events], replan_motion_ms=motion_ms,
            replan_tasks_s=tasks_s, perturbations=[str(p) for p in opts.perturbations],
            recovery_s=None if perturbed_at is None or recovered_at is None else round(
                recovered_at - perturbed_at, 3),
            goal_after_s=None if perturbed_at is None or not ok else round(
                sim_time - perturbed_at, 3))
        (self.run_dir / "summary.json").write_text(json.dumps(result.to_json(), indent=1))
        return result

    def _apply_edits(self, ctx: ExecutionContext, tree: Tree) -> Tree:
        edits, ctx.pending = ctx.pending, []
        for edit in edits:
            tree = self._apply(ctx, tree, edit)
        return tree

    def _apply(self, ctx: ExecutionContext, tree: Tree, edit: TreeEdit) -> Tree:
        if edit.kind == "replace_step" and edit.step is not None:
            ctx.replace_step(edit.step)
            document = action_document(edit.step, ctx.solution, ctx.problem.task)
            tree.replace_subtree(edit.step.node_name, document)
            return tree
        if edit.kind == "rebuild" and edit.solution is not None:
            tree.halt_tree()
            ctx.adopt(edit.solution)
            folder = self.run_dir / f"replan-{ctx.replans.task}" / "bt"
            self._snapshot(ctx.backend, f"replan_tasks_{ctx.replans.task}")  # type: ignore[arg-type]
            return self._build_tree(ctx, folder)
        raise AssertionError(edit.kind)  # pragma: no cover

    def _open_loop(self, ctx: ExecutionContext, injector: Injector) -> NodeStatus:
        """Baseline: play every planned motion and gripper command in order, no checks."""
        backend = ctx.backend
        for step in ctx.solution.steps:
            for motion in step.motions:
                if motion.trajectory is not None:
                    handle = backend.follow_trajectory(motion.trajectory)
                elif motion.name == "close":
                    handle = backend.close_gripper()
                else:
                    handle = backend.open_gripper()
                while handle.state().status.value == "running":
                    ctx.tick += 1
                    for p, what in injector.due(backend.time, ctx):
                        ctx.note("perturbation", f"{p}: {what}")
                    backend.advance(self.options.tick_s)
                    if backend.time >= self.options.max_sim_s:
                        handle.cancel()
                        ctx.failure = "timed out"
                        return NodeStatus.FAILURE
        return NodeStatus.SUCCESS

    def _goal_in_simulator(self, ctx: ExecutionContext, backend: SimBackend) -> bool:
        truth = GeometricState(
            {label: backend.object_pose(label) for label in backend.object_labels},
            backend.held_object(), backend.base_pose())
        state = ctx.problem.symbolic_state(truth, previous=ctx.problem.task.init)
        return ctx.problem.task.goal_holds(state)

    def _frame(self, backend: SimBackend) -> None:
        folder = self.run_dir / "frames"
        folder.mkdir(exist_ok=True)
        path = folder / f"{len(self.frames):04d}.png"
        backend.snapshot(path, width=320, height=240)
        self.frames.append(path)

    def _write_gif(self) -> None:
        if not self.frames:
            return
        from PIL import Image

        images = [Image.open(p) for p in self.frames]
        images[0].save(self.run_dir / "run.gif", save_all=True, append_images=images[1:],
                       duration=100, loop=0)


def _event(e: RunEvent) -> dict:
    return {"t": round(e.time, 3), "kind": e.kind, "message": e.message}


def _tempdir() -> str:
    import tempfile

    return tempfile.mkdtemp(prefix="tampbt-run-")


def run_scenario(config: str, options: RunOptions | None = None,
                 progress: Callable[[str], None] | None = None) -> RunResult:
    """Load a TAMP configuration and run it (see :class:`Runner`)."""
    problem = load_tamp_problem(config)
    return Runner(problem, options or RunOptions(), progress).run()
