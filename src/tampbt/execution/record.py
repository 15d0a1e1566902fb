"""``states.jsonl``: the world over a run, for replays (``tampbt view RUN_DIR``).

Every run records it (the runner attaches a :class:`StateRecorder` first). One JSON object
per line, each with a ``type``:

* ``header`` (first line): ``version``, ``scene`` (the scene file), ``names`` (the
  configuration's joint names), ``fingers`` (gripper joint names), ``objects``, ``steps``
  (the plan steps' node names, e.g. ``PICK2``), ``interval`` (s);
* ``state``, every ``interval`` simulated seconds and after the last tick: ``t``, ``q``
  (the configuration over ``names``), ``fingers``, ``base`` (x, y, yaw or null),
  ``objects`` (label -> [x, y, z, qx, qy, qz, qw] of those still in the world), ``held``,
  ``step`` (index of the plan step being executed, whose Action Level Behavior runs, or
  null), ``node`` (its node name), ``action``, ``plan_step`` (the task level's step),
  ``segment`` (the trace-N.jsonl / run-N.btlog the tree's statuses are in);
* ``tree`` at each new segment: ``segment``, ``t``, ``nodes`` (rows ``[uid, parent, label,
  shape, name]``, see :mod:`tampbt.bt.shape`), ``statuses`` (uid -> status of the
  nodes not IDLE then: the segment's trace logs changes only), ``steps``;
* ``path`` when the running step or its motions change: ``t``, ``step``, ``joints`` and
  ``samples`` (at most :data:`PATH_SAMPLES` rows per trajectory of the step);
* ``obstacle`` when one appears: ``t``, ``label``, ``size``, ``pose``;
* ``event``: ``t``, ``kind``, ``message`` (as in summary.json).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from tampbt.execution.observe import RunObserver

if TYPE_CHECKING:
    from tampbt.bt import NodeStatus, Tree
    from tampbt.execution.context import ExecutionContext, RunEvent
    from tampbt.execution.runner import RunResult
    from tampbt.robot.backend import RobotBackend

__all__ = ["FORMAT_VERSION", "PATH_SAMPLES", "STATES_FILE", "StateRecorder", "executing_step",
           "path_rows"]

STATES_FILE = "states.jsonl"
FORMAT_VERSION = 1
PATH_SAMPLES = 60
"""Rows kept per trajectory in a ``path`` line (evenly spread, both ends kept)."""


def _pose(pose: Any) -> list[float]:
    return [round(float(v), 5) for v in (*pose.position, *pose.quaternion)]


def executing_step(tree: Tree, ctx: ExecutionContext) -> int | None:
    """The plan step being executed: the one whose Action Level Behavior runs, else the
    task level's current step (None past the plan's end)."""
    from tampbt.bt.shape import running_step

    cursor = ctx.cursor
    steps = cursor.solution.steps
    step = running_step(tree, [s.node_name for s in steps])
    if step is None and cursor.current_step is not None and 1 <= cursor.current_step <= len(steps):
        step = cursor.current_step
    return step


def path_rows(ctx: ExecutionContext, step: int
              ) -> tuple[list[str], list[list[float | None]]]:
    """The joint names and samples of plan step ``step``'s trajectories, one after the
    other, over the configuration's names (joints a trajectory lacks stay ``None``)."""
    names = list(ctx.backend.names)
    rows: list[list[float | None]] = []
    for trajectory in ctx.cursor.step(step).trajectories():
        columns = [trajectory.joint_names.index(n) if n in trajectory.joint_names else None
                   for n in names]
        positions = trajectory.positions
        count = len(positions)
        keep = sorted({round(i * (count - 1) / (PATH_SAMPLES - 1))
                       for i in range(PATH_SAMPLES)}) if count > PATH_SAMPLES else range(count)
        for i in keep:
            rows.append([None if c is None else round(float(positions[i][c]), 5)
                         for c in columns])
    return names, rows


class StateRecorder(RunObserver):
    """Writes ``states.jsonl`` into the run folder (see module docstring)."""

    def __init__(self, interval_s: float = 0.1) -> None:
        self.interval_s = interval_s
        self._out: IO[str] | None = None
        self._backend: RobotBackend | None = None
        self._last_t = -1e9
        self._segment = 0
        self._path_key: tuple[int, int | None] | None = None
        self._obstacles: set[str] = set()

    def _write(self, record: dict[str, Any]) -> None:
        if self._out is not None:
            self._out.write(json.dumps(record, separators=(",", ":")) + "\n")

    def started(self, ctx: ExecutionContext, backend: RobotBackend) -> None:
        self._backend = backend
        # closed in finished(): the file stays open over the run
        self._out = Path(ctx.run_dir, STATES_FILE).open("w", encoding="utf-8")  # noqa: SIM115
        scene = ctx.problem.scene
        gripper = scene.robot.gripper
        self._obstacles = {b.label for b in scene.obstacles}
        self._write({"type": "header", "version": FORMAT_VERSION, "scene": scene.path,
                     "names": list(backend.names),
                     "fingers": list(gripper.joints) if gripper else [],
                     "objects": list(backend.object_labels),
                     "steps": [s.node_name for s in ctx.cursor.solution.steps],
                     "interval": self.interval_s})
        self._state(ctx)

    def tree_changed(self, tree: Tree, ctx: ExecutionContext) -> None:
        from tampbt.bt.shape import statuses_of, tree_shape

        self._segment += 1
        self._path_key = None  # a new tree may carry new motions for the running step
        self._write({"type": "tree", "segment": self._segment,
                     "t": round(ctx.backend.time, 4),
                     "nodes": [row.to_json() for row in tree_shape(tree)],
                     # a new trace segment logs changes only: what runs on at its start
                     "statuses": {str(uid): name for uid, name in statuses_of(tree).items()},
                     "steps": [s.node_name for s in ctx.cursor.solution.steps]})

    def ticked(self, tree: Tree, status: NodeStatus, ctx: ExecutionContext) -> None:
        from tampbt.bt import NodeStatus

        backend = self._backend
        if backend is None:
            return
        for body in ctx.problem.scene.obstacles:
            if body.label not in self._obstacles:
                self._obstacles.add(body.label)
                size = body.shapes[0].size if body.shapes else (0.1, 0.1, 0.1)
                self._write({"type": "obstacle", "t": round(backend.time, 4),
                             "label": body.label, "size": list(size),
                             "pose": _pose(body.pose)})
        step = executing_step(tree, ctx)
        key = (self._segment, step)
        if key != self._path_key and step is not None:
            self._path_key = key
            names, rows = path_rows(ctx, step)
            self._write({"type": "path", "t": round(backend.time, 4),
                         "step": step, "joints": names, "samples": rows})
        over = status in (NodeStatus.SUCCESS, NodeStatus.FAILURE) or bool(ctx.failure)
        if over or backend.time - self._last_t >= self.interval_s - 1e-9:
            self._state(ctx, step)

    def waited(self, ctx: ExecutionContext) -> None:
        # the world coming to rest after the tree ended, recorded at the same interval so
        # that a replay shows it settle (the backend is closed by finished(): no state then)
        backend = self._backend
        if backend is not None and backend.time - self._last_t >= self.interval_s - 1e-9:
            self._state(ctx)

    def finished(self, result: RunResult) -> None:
        self.close()

    def _state(self, ctx: ExecutionContext, step: int | None = None) -> None:
        backend = self._backend
        assert backend is not None
        self._last_t = backend.time
        running = ctx.cursor.step(step) if step is not None else None
        objects = {}
        for label in backend.object_labels:
            try:
                objects[label] = _pose(backend.object_pose(label))
            except KeyError:
                continue  # removed by a perturbation
        base = backend.base_pose()
        self._write({
            "type": "state", "t": round(backend.time, 4),
            "q": [round(float(v), 5) for v in backend.configuration()],
            "fingers": [round(float(v), 5) for v in backend.gripper_opening()],
            "base": None if base is None else [round(v, 5) for v in base],
            "objects": objects, "held": backend.held_object(),
            "step": step if running else None, "plan_step": ctx.cursor.current_step,
            "node": running.node_name if running else None,
            "action": str(running.action) if running else None,
            "segment": self._segment})

    def event(self, event: RunEvent) -> None:
        self._write({"type": "event", "t": round(event.time, 3), "kind": event.kind,
                     "message": event.message})

    def close(self) -> None:
        if self._out is not None:
            self._out.close()
            self._out = None
