"""ReplanTasks: rewrite the problem from perception, plan again, write it all down.

Each task replanning writes ``RUN/replan-N/``: ``problem.pddl`` (the perceived initial
state, readable and diffable against the original), ``scene.xml`` (object poses as
perceived, removed objects commented out), ``tamp.xml`` (pointing at both) and the new
behavior trees under ``bt/``.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

from tampbt.errors import PlanningError, TampbtError
from tampbt.execution.context import ExecutionContext
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at
from tampbt.tamp.solution import TampSolution
from tampbt.task import load_task, write_problem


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
    if ctx.replans.task >= ctx.replans.max_task:
        ctx.failure = f"task replanning bound ({ctx.replans.max_task}) exceeded ({reason})"
        ctx.note("failure", ctx.failure)
        return None
    ctx.replans.task += 1
    ctx.note("replan_tasks", f"replanning the task: {reason}")
    folder = ctx.run_dir / f"replan-{ctx.replans.task}"
    folder.mkdir(parents=True, exist_ok=True)
    task = ctx.problem.task
    state = ctx.symbolic_state()
    problem_file = write_problem(task, state, folder / "problem.pddl",
                                 comment=f"perceived at t={ctx.backend.time:.2f} s: {reason}")
    _write_scene(ctx, folder / "scene.xml")
    _write_config(ctx, folder / "tamp.xml", problem_file)
    if task.goal_holds(state):
        # someone else finished the task (the literal pre-condition replans on any state
        # but the expected one): the empty plan, no planner needed
        ctx.note("replan_tasks", "the goal already holds in the perceived state: "
                 "nothing left to plan")
        return replace(ctx.solution, plan=(), steps=(),
                       initial_state=tuple(str(a) for a in sorted(state.atoms)))
    lost = lost_goal_objects(ctx)
    try:
        new_task = load_task(task.domain_file, problem_file)
        solution = ctx.manager.solve_from(new_task, ctx.motion_state())
    except (PlanningError, TampbtError) as error:
        if lost:
            ctx.failure = "goal unreachable: " + "; ".join(lost)
        else:
            ctx.failure = f"goal unreachable from the perceived state: {error.message}"
        ctx.note("failure", ctx.failure)
        return None
    ctx.note("replan_tasks", f"new plan of {len(solution.plan)} actions "
             f"(task {solution.timings['task_s']:.2f} s, motion {solution.timings['motion_s']:.2f} s)")
    return solution


_OBJECT = re.compile(r'(<object\s+label="(?P<label>[^"]+)"[^>]*?)\sxyz="[^"]*"(?P<rest>[^>]*>)')


_QUAT = re.compile(r'\squat="[^"]*"')


def _write_scene(ctx: ExecutionContext, path: Path) -> None:
    """The scene file with objects where perception sees them (a readable diff)."""
    source = ctx.problem.scene.path
    if source is None:
        return
    text = Path(source).read_text()
    seen = ctx.observe().object_poses

    def moved(match: re.Match[str]) -> str:
        pose: Pose | None = seen.get(match.group("label"))
        if pose is None:
            return match.group(0)
        xyz = " ".join(f"{v:.4f}" for v in pose.position)
        head = _QUAT.sub("", match.group(1))
        rest = _QUAT.sub("", match.group("rest"))
        quat = " ".join(f"{v:.4f}" for v in pose.quaternion)
        return f'{head} xyz="{xyz}" quat="{quat}"{rest}'

    text = _OBJECT.sub(moved, text)
    removed = [b.label for b in ctx.problem.scene.objects if b.label not in seen]
    header = f"<!-- perceived at t={ctx.backend.time:.2f} s"
    header += f"; not seen: {', '.join(removed)} -->\n" if removed else " -->\n"
    path.write_text(header + text if not text.startswith("<?xml") else
                    text.replace("?>", "?>\n" + header.rstrip("\n"), 1))


_START = re.compile(r"\s*<start\b[^>]*/>")


def _write_config(ctx: ExecutionContext, path: Path, problem_file: Path) -> None:
    """The configuration pointing at the rewritten files, with the robot's perceived
    ``<start>`` (configuration, held object and grasp): planning this folder again on its
    own starts where the robot was."""
    source = Path(ctx.problem.config.path)
    text = _START.sub("", source.read_text())
    state = ctx.motion_state()
    start = '  <start configuration="' + " ".join(f"{v:.6f}" for v in state.q) + '"'
    if state.held is not None and state.grasp is not None:
        grasp = (*state.grasp.position, *state.grasp.quaternion)
        start += f' held="{state.held}" grasp="' + " ".join(f"{v:.6f}" for v in grasp) + '"'
    text = text.replace("</tamp>", start + "/>\n</tamp>", 1)
    text = re.sub(r'domain="[^"]*"', f'domain="{ctx.problem.task.domain_file.resolve()}"',
                  text, count=1)
    text = re.sub(r'problem="[^"]*"', f'problem="{problem_file.name}"', text, count=1)
    if ctx.problem.scene.path:
        text = re.sub(r'scene="[^"]*"', 'scene="scene.xml"', text, count=1)
    path.write_text(text)
