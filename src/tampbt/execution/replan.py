"""ReplanTasks: plan again from the perceived world, in memory, and write it all down.

The new task is the old one from the perceived symbolic state
(:meth:`~tampbt.task.PlanningTask.with_init`), planned with the current scene (added
obstacles included) from the robot's perceived configuration, held object and grasp; no
file is read. Each task replanning then leaves a record, ``RUN/replan-N/``, written from
the same typed values: ``domain.pddl`` (the domain as read), ``problem.pddl`` (the
perceived initial state, readable and diffable against the original), ``scene.xml`` (the scene as perceived: objects where they
were seen, added obstacles), ``tamp.xml`` (pointing at both, with the robot's ``<start>``
and the objects no longer seen as ``absent``) and the new behavior trees under ``bt/``.
Planning that folder again on its own gives the plan the run switched to.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from tampbt.atomic import write_text_atomic
from tampbt.errors import PlanningError, TampbtError
from tampbt.execution.context import ExecutionContext
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene import Scene
from tampbt.tamp.config import StartState, TampConfig
from tampbt.tamp.manager import NoTampSolution
from tampbt.tamp.record import RECORD_FILES, record_texts
from tampbt.tamp.solution import TampSolution
from tampbt.task import Plan, State


def lost_goal_objects(ctx: ExecutionContext) -> list[str]:
    """Goal objects perception no longer sees, or sees outside every region."""
    obs = ctx.observe()
    regions = [region_at(r, obs.object_poses) for r in ctx.problem.scene.regions
               if r.size[2] > 0]
    lost = []
    for obj in sorted(ctx.problem.task.objects):
        binding = ctx.problem.config.binding(obj)
        if binding is None or binding.kind != "object" or obj not in ctx.problem.task.goal_objects:
            continue
        pose = obs.object_poses.get(binding.scene)
        if pose is None:
            lost.append(f"{binding.scene} removed")
        elif obs.held != binding.scene and not any(r.contains(pose.position, 0.01)
                                                   for r in regions):
            where = ", ".join(f"{v:.2f}" for v in pose.position)
            lost.append(f"{binding.scene} lies outside every known region (at {where})")
    return lost


def replan_tasks(ctx: ExecutionContext, reason: str) -> TampSolution | None:
    """A new TAMP solution from the perceived world, or None (``ctx.failure`` says why).
    The solution has an empty plan when the goal already holds."""
    replans = ctx.replans
    if replans.task_spent:
        ctx.fail(f"task replanning bound ({replans.max_task}) exceeded ({reason})")
        return None
    replans.task += 1
    ctx.note("replan_tasks", f"replanning the task: {reason}")
    folder = ctx.run_dir / f"replan-{replans.task}"
    state = ctx.symbolic_state()
    problem_file = write_record(ctx, folder, state, reason)
    task = ctx.problem.task.with_init(state, problem_file=problem_file)
    if task.goal_holds(state):
        # someone else finished the task (the literal pre-condition replans on any state
        # but the expected one): the empty plan, no planner needed
        ctx.note("replan_tasks", "the goal already holds in the perceived state: "
                 "nothing left to plan")
        return replace(ctx.cursor.solution, plan=Plan(()), steps=(), initial_state=state)
    lost = lost_goal_objects(ctx)
    try:
        solution = ctx.manager.solve_from(task, ctx.motion_state())
    except (PlanningError, TampbtError) as error:
        if isinstance(error, NoTampSolution) and error.timed_out and not lost:
            ctx.note(PLANNER_TIMEOUT, "a motion was not found within its planner's time "
                     "limit: the run ends without proof that the goal is unreachable")
        ctx.fail(no_plan_reason(error, lost))
        return None
    ctx.note("replan_tasks", f"new plan of {len(solution.plan)} actions "
             f"(task {solution.timings['task_s']:.2f} s, motion {solution.timings['motion_s']:.2f} s)")
    return solution


PLANNER_TIMEOUT = "planner_timeout"
"""The event kind noted when task replanning found no plan because a motion was not found
within its planner's time limit (campaigns count such runs apart: ``planner_timeout``)."""


def no_plan_reason(error: TampbtError, lost: list[str]) -> str:
    """Why replanning from the perceived state found no plan, truthfully: a goal object
    lost; else, when a motion of the chain ran out of planning time, that (the goal may
    be reachable with more time); else the goal is unreachable, with the chain."""
    if lost:
        return "goal unreachable: " + "; ".join(lost)
    if isinstance(error, NoTampSolution) and error.timed_out:
        return f"no plan found from the perceived state within the time limits: {error.message}"
    return f"goal unreachable from the perceived state: {error.message}"


def perceived_scene(ctx: ExecutionContext) -> tuple[Scene, tuple[str, ...]]:
    """The scene as the robot perceives it now: objects where they are seen, the
    obstacles that appeared included; and the labels of the objects no longer seen (they
    keep their scene pose, and the record's ``<start absent=...>`` says they are gone)."""
    seen = ctx.observe().object_poses
    scene = ctx.problem.scene
    objects = tuple(replace(body, pose=seen[body.label]) if body.label in seen else body
                    for body in scene.objects)
    absent = tuple(body.label for body in scene.objects if body.label not in seen)
    return replace(scene, objects=objects), absent


def write_record(ctx: ExecutionContext, folder: Path, state: State, reason: str) -> Path:
    """``folder``'s record (:mod:`tampbt.tamp.record`): the task from ``state``, the
    perceived scene and the robot where it is (see the module docstring). Returns the
    problem file."""
    scene, absent = perceived_scene(ctx)
    motion = ctx.motion_state()
    grasp = None if motion.held is None or motion.grasp is None else \
        (*motion.grasp.position, *motion.grasp.quaternion)
    start = StartState(configuration=tuple(float(v) for v in motion.q),
                       held=motion.held if grasp is not None else None, grasp=grasp,
                       absent=absent)
    texts = record_texts(ctx.problem.task, state, scene, recorded_config(ctx), folder,
                         start=start,
                         comment=f"perceived at t={ctx.backend.time:.2f} s: {reason}")
    folder.mkdir(parents=True, exist_ok=True)
    for name in RECORD_FILES:  # each file whole or not at all
        write_text_atomic(folder / name, texts[name])
    return folder / "problem.pddl"


def recorded_config(ctx: ExecutionContext) -> TampConfig:
    """The configuration as the run uses it now: each configured action with what it was
    first planned for (``planned_for``), so that its record carries them along alike."""
    config = ctx.problem.config
    if config.configurations is None:
        return config
    references = ctx.manager.configured_references()
    actions = {text: replace(c, planned_for=references.get(text, c.planned_for))
               for text, c in config.configurations.actions.items()}
    return replace(config, configurations=replace(config.configurations, actions=actions))

