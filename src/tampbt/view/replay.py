"""``tampbt view RUN_DIR``: a recorded run replayed in the page of the live view.

:class:`Recording` reads a run folder: ``states.jsonl`` (the world every 0.1 s, the tree
shapes, the planned paths, obstacles that appeared, events; see
:mod:`tampbt.execution.record`) and ``trace-N.jsonl`` (every node's status changes). At
any time ``t`` it gives the :class:`~tampbt.view.page.Frame`, the tree statuses, the
running step's path and the events so far. :class:`ReplayView` shows it on a
:class:`~tampbt.view.page.RunPage` with a timeline slider, a play button and a speed.
"""

from __future__ import annotations

import bisect
import json
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from tampbt.errors import InputError, UsageError
from tampbt.execution.record import FORMAT_VERSION, STATES_FILE
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body, Scene, Shape, read_scene
from tampbt.view.diagram import NodeRow, diagram_dot
from tampbt.view.page import Frame, RunPage

if TYPE_CHECKING:
    import viser

    from tampbt.view.kinematics import BulletModel, UrdfKinematics

__all__ = ["Recording", "ReplayView", "load_recording"]

SLIDER_STEP_S = 0.1


@dataclass
class _Tree:
    segment: int
    t: float
    rows: list[NodeRow]
    steps: list[str]
    statuses: dict[int, str]  # at the segment's start


def _xyz(values: list[float]) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def _pose(values: list[float]) -> Pose:
    return Pose.of(values[:3], values[3:])


class Recording:
    """A recorded run, read from its folder (see module docstring)."""

    def __init__(self, run_dir: Path, header: dict, states: list[dict], trees: list[_Tree],
                 paths: list[dict], obstacles: list[dict], events: list[dict],
                 scene: Scene) -> None:
        self.run_dir = run_dir
        self.header = header
        self.states = states
        self.times = [float(s["t"]) for s in states]
        self.trees = {tree.segment: tree for tree in trees}
        self.paths = paths
        self.obstacles = obstacles
        self.events = events
        self.scene = scene
        self.names: list[str] = list(header["names"])
        self.fingers: list[str] = list(header.get("fingers", []))
        self._traces: dict[int, tuple[list[float], list[tuple[int, str]]]] = {}
        self._model: UrdfKinematics | BulletModel | None = None
        self._unreadable = False  # a robot file the view cannot read: no paths
        self._points: dict[int, np.ndarray] = {}

    @property
    def end(self) -> float:
        """Simulated time of the last recorded state."""
        return self.times[-1]

    def state_at(self, t: float) -> dict:
        """The last recorded state at or before ``t`` (the first one before it starts)."""
        i = max(bisect.bisect_right(self.times, t + 1e-9) - 1, 0)
        return self.states[i]

    def frame_at(self, t: float) -> Frame:
        """The world at ``t``."""
        state = self.state_at(t)
        fingers = dict(zip(self.fingers, state.get("fingers", []), strict=False))
        joints = {n: float(v) for n, v in zip(self.names, state["q"], strict=True)
                  if n not in ("base_x", "base_y", "base_yaw")}
        joints.update({n: float(v) for n, v in fingers.items()})
        base = _xyz(state["base"]) if state.get("base") is not None else None
        step = f"{state['node']} {state['action']}" if state.get("node") else ""
        extra = [Body(label=o["label"], pose=_pose(o["pose"]),
                      shapes=(Shape("box", size=_xyz(o["size"])),))
                 for o in self.obstacles if float(o["t"]) <= state["t"] + 1e-9]
        return Frame(float(state["t"]), joints, base,
                     {label: _pose(p) for label, p in state["objects"].items()},
                     state.get("held"), step, extra)

    def _trace(self, segment: int) -> tuple[list[float], list[tuple[int, str]]]:
        if segment not in self._traces:
            path = self.run_dir / f"trace-{segment}.jsonl"
            times: list[float] = []
            changes: list[tuple[int, str]] = []
            if path.is_file():
                for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                    try:
                        record = json.loads(line)
                        times.append(float(record["sim_t"]))
                        changes.append((int(record["uid"]), str(record["to"])))
                    except (ValueError, KeyError, TypeError):
                        raise InputError("not a trace record", file=path, line=n,
                                         hint="the file is damaged; record the run "
                                         "again") from None
            self._traces[segment] = (times, changes)
        return self._traces[segment]

    def statuses_at(self, t: float) -> tuple[_Tree | None, dict[int, str], str | None]:
        """The tree being run at ``t``, its node statuses then (uid -> name, IDLE
        left out), and the running step's node name."""
        state = self.state_at(t)
        tree = self.trees.get(int(state.get("segment", 0)))
        if tree is None:
            return None, {}, None
        times, changes = self._trace(tree.segment)
        statuses = dict(tree.statuses)
        for uid, status in changes[:bisect.bisect_right(times, state["t"] + 1e-9)]:
            if status == "IDLE":
                statuses.pop(uid, None)
            else:
                statuses[uid] = status
        return tree, statuses, state.get("node")

    def diagram_at(self, t: float) -> str | None:
        """Graphviz source of the tree at ``t`` (None before the first tree)."""
        tree, statuses, focus = self.statuses_at(t)
        if tree is None:
            return None
        return diagram_dot(tree.rows, statuses, collapsed=tree.steps, focus=focus)

    def path_at(self, t: float) -> np.ndarray | None:
        """End-effector path of the step running at ``t`` (None if no step runs)."""
        from tampbt.view.kinematics import robot_model, rows_to_points

        state = self.state_at(t)
        if state.get("step") is None or self._unreadable:
            return None  # no step runs, or a robot the view cannot compute
        index = None
        for i, path in enumerate(self.paths):
            if float(path["t"]) > state["t"] + 1e-9:
                break
            if path["step"] == state["step"]:
                index = i
        if index is None:
            return None
        if index not in self._points:
            path = self.paths[index]
            at = self.state_at(float(path["t"]))
            if self._model is None:
                try:
                    self._model = robot_model(self.scene.robot)
                except InputError:  # the page says the robot is not drawn
                    self._unreadable = True
                    return None
            fingers = dict(zip(self.fingers, at.get("fingers", []), strict=False))
            self._points[index] = rows_to_points(self._model, path["joints"], path["samples"],
                                                 at["q"], at.get("base"), fingers)
        return self._points[index]

    def events_until(self, t: float) -> list[dict]:
        """The events at or before ``t``."""
        return [e for e in self.events if float(e["t"]) <= t + 1e-9]

    def outcome(self) -> str | None:
        """``summary.json``'s outcome and reason, if the run finished."""
        path = self.run_dir / "summary.json"
        try:
            summary = json.loads(path.read_text(encoding="utf-8"))
            return f"**{summary['outcome'].upper()}**: {summary['reason']}"
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None


def _numbers(values: Any, count: int | None, what: str) -> list[float]:
    """``values`` as floats, ``count`` of them (any number for None); ValueError if not."""
    if not isinstance(values, list) or (count is not None and len(values) != count):
        raise ValueError(f"{what} must be a list of {count or 'some'} numbers")
    out = [float(v) for v in values]
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"{what} holds a number that is not finite")
    return out


def _checked_header(record: dict) -> dict:
    names = record["names"]
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError("names must be a list of joint names")
    fingers = record.get("fingers", [])
    if not isinstance(fingers, list) or not all(isinstance(n, str) for n in fingers):
        raise ValueError("fingers must be a list of joint names")
    if not isinstance(record.get("scene"), str):
        raise ValueError("scene must be the scene file's path")
    return record


def _checked_state(record: dict, header: dict) -> dict:
    """A state line, its numbers checked, so that replaying it cannot fail later."""
    record["t"] = float(record["t"])
    if not math.isfinite(record["t"]):
        raise ValueError("t must be finite")
    record["q"] = _numbers(record["q"], len(header["names"]), "q")
    record["fingers"] = _numbers(record.get("fingers", []), None, "fingers")
    if record.get("base") is not None:
        record["base"] = _numbers(record["base"], 3, "base")
    objects = record["objects"]
    if not isinstance(objects, dict):
        raise ValueError("objects must map labels to poses")
    for label, pose in objects.items():
        _numbers(pose, 7, f"the pose of {label}")
        if not any(pose[3:]):
            raise ValueError(f"the pose of {label} has a zero quaternion")
    record["segment"] = int(record.get("segment", 0))
    if record.get("step") is not None:
        record["step"] = int(record["step"])
    for key in ("node", "action", "held"):
        record[key] = None if record.get(key) is None else str(record[key])
    return record


def _checked_path(record: dict, header: dict) -> dict:
    record["t"], record["step"] = float(record["t"]), int(record["step"])
    joints = record["joints"]
    if joints != header["names"]:
        raise ValueError("a path's joints must be the header's names")
    for row in record["samples"]:
        if not isinstance(row, list) or len(row) != len(joints):
            raise ValueError("each sample needs a value (or null) per joint")
        for v in row:
            if v is not None and not math.isfinite(float(v)):
                raise ValueError("a sample holds a number that is not finite")
    return record


def load_recording(run_dir: str | Path) -> Recording:
    """Read a run folder (a :class:`UsageError` or :class:`InputError` naming the file,
    line and fix when it is not one)."""
    folder = Path(run_dir)
    if not folder.is_dir():
        raise UsageError(f"no run folder {folder}",
                         hint="pass the --record folder of a tampbt run (default out/run)")
    path = folder / STATES_FILE
    if not path.is_file():
        raise InputError(f"no {STATES_FILE} in {folder}",
                         hint="record the run with `tampbt run SCENARIO --record "
                         f"{folder}`; runs recorded before replays existed have none")
    header: dict | None = None
    records = _Records()
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        try:
            record: dict[str, Any] = json.loads(line)
            kind = record["type"]
            if n == 1 or header is None:
                header = _header(record, kind, path, n)
                continue
            # other types (a second header, a non-string one) are skipped
            reader = _Records.READERS.get(kind) if isinstance(kind, str) else None
            if reader is not None:
                reader(records, record, header)
        except (ValueError, KeyError, TypeError, AttributeError) as error:
            raise InputError(f"not a states.jsonl record: {error}", file=path, line=n,
                             hint="the file is damaged; record the run again") from None
    if header is None or not records.states:
        raise InputError("the recording holds no state", file=path,
                         hint="the run ended before its first tick; record it again")
    scene_path = header.get("scene")
    if not scene_path or not Path(scene_path).is_file():
        raise InputError(f"the run's scene file {scene_path} is gone", file=path, line=1,
                         hint="replay on the machine that recorded the run, or restore it")
    return Recording(folder, header, records.states, records.trees, records.paths,
                     records.obstacles, records.events, read_scene(scene_path))


def _header(record: dict[str, Any], kind: str, path: Path, n: int) -> dict:
    """The first record, checked: the header of this format version (a ValueError, or an
    InputError naming the version)."""
    if kind != "header":
        raise ValueError("the first line must be the header")
    if record.get("version") != FORMAT_VERSION:
        raise InputError(f"unknown states.jsonl version {record.get('version')}",
                         file=path, line=n,
                         hint=f"this tampbt reads version {FORMAT_VERSION}")
    return _checked_header(record)


class _Records:
    """The records after the header, by type: one reader per type (:attr:`READERS`),
    each checking its record (ValueError, KeyError, TypeError on a bad one) and keeping
    it."""

    def __init__(self) -> None:
        self.states: list[dict] = []
        self.trees: list[_Tree] = []
        self.paths: list[dict] = []
        self.obstacles: list[dict] = []
        self.events: list[dict] = []

    def state(self, record: dict[str, Any], header: dict) -> None:
        """The world at one time."""
        self.states.append(_checked_state(record, header))

    def tree(self, record: dict[str, Any], header: dict) -> None:
        """A segment's tree: its nodes, steps and statuses at the segment's start."""
        self.trees.append(_Tree(int(record["segment"]), float(record["t"]),
                                [NodeRow.from_json(r) for r in record["nodes"]],
                                list(record.get("steps", [])),
                                {int(k): str(v) for k, v in
                                 record.get("statuses", {}).items()}))

    def path(self, record: dict[str, Any], header: dict) -> None:
        """A planned path."""
        self.paths.append(_checked_path(record, header))

    def obstacle(self, record: dict[str, Any], header: dict) -> None:
        """An obstacle put into the world."""
        _numbers(record["size"], 3, "size")
        _numbers(record["pose"], 7, "pose")
        float(record["t"])
        str(record["label"])
        self.obstacles.append(record)

    def event(self, record: dict[str, Any], header: dict) -> None:
        """An event of the run (its time, kind and message)."""
        record.update(t=float(record["t"]), kind=str(record["kind"]),
                      message=str(record["message"]))
        self.events.append(record)

    READERS: ClassVar[dict[str, Callable[[_Records, dict[str, Any], dict], None]]] = {
        "state": state, "tree": tree, "path": path, "obstacle": obstacle, "event": event,
    }
    """Record type -> its reader."""


class ReplayView:
    """A recording on a page, with a timeline slider (see module docstring)."""

    def __init__(self, server: viser.ViserServer, recording: Recording,
                 at: float = 0.0) -> None:
        from tampbt.view.diagram import render_svg

        self._render_svg = render_svg
        self.server = server
        self.recording = recording
        self.page = RunPage(server, recording.scene,
                            f"tampbt view: {recording.run_dir.name}")
        gui = server.gui
        end = max(recording.end, SLIDER_STEP_S)
        self._lock = threading.Lock()
        self._diagram: str | None = None
        with self.page.controls:
            self.slider = gui.add_slider("time (s)", min=0.0, max=round(end, 2),
                                         step=SLIDER_STEP_S, initial_value=round(at, 2))
            self.play = gui.add_checkbox("play", initial_value=False)
            self.speed = gui.add_dropdown("speed", ("0.5x", "1x", "2x", "4x"),
                                          initial_value="1x")
            self.page.add_visibility_toggles()

        @self.slider.on_update
        def _(_event: object) -> None:
            self.show(float(self.slider.value))

        self.show(at)
        self._stop = threading.Event()
        self._player = threading.Thread(target=self._play, name="tampbt-replay",
                                         daemon=True)
        self._player.start()

    def show(self, t: float) -> None:
        """Show the run at simulated time ``t``."""
        rec = self.recording
        with self._lock:
            frame = rec.frame_at(t)
            self.page.show(frame)
            self.page.show_path(rec.path_at(t))
            self.page.show_events(rec.events_until(t))
            dot = rec.diagram_at(t)
            if dot is not None and dot != self._diagram:
                self._diagram = dot
                self.page.show_tree(self._render_svg(dot))
            status = f"`t = {frame.t:6.2f} s` of {rec.end:.2f} s; step **{frame.step or '-'}**"
            status += f"  \nholding {frame.held or 'nothing'}"
            if t >= rec.end - 1e-9:
                status += "  \n" + (rec.outcome() or "the run did not finish")
            self.page.show_status(status)

    def _play(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(0.1):
            now = time.monotonic()
            if self.play.value:
                speed = float(str(self.speed.value).rstrip("x"))
                t = float(self.slider.value) + (now - last) * speed
                if t >= self.recording.end:
                    t = self.recording.end
                    self.play.value = False  # type: ignore[misc]
                self.slider.value = round(t, 2)  # type: ignore[misc]  # shows the frame
            last = now

    def close(self) -> None:
        """Stop the player thread (the server is the caller's)."""
        self._stop.set()
        self._player.join(timeout=2)
