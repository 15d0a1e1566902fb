"""``tampbt run --view [PORT]``: the run in a browser as it happens (docs/live.md).

:class:`LiveView` is a run observer. When the simulation is up it serves the page
(:class:`~tampbt.view.page.RunPage`) on PORT, says where, and waits (at most
``wait_for_browser_s``) until a browser shows it, so nobody misses the start. Each tick it
moves the robot and objects, redraws the running step's end-effector path when the step
or its motions change, redraws the tree diagram at most :data:`TREE_HZ` times a second
(graphviz runs on a worker thread) and paces the run so that simulated time follows the
wall clock (times the page's speed). The perturbation buttons queue a perturbation that
the runner applies at its next tick. When the run ends the page shows the outcome and
stays up while a browser is connected, at most ``linger_s`` (Ctrl-C ends it sooner).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tampbt.execution.observe import RunObserver
from tampbt.execution.perturbations import PERTURBATIONS, Perturbation

if TYPE_CHECKING:
    import viser

    from tampbt.bt import NodeStatus, Tree
    from tampbt.execution.context import ExecutionContext, RunEvent
    from tampbt.execution.runner import RunResult
    from tampbt.robot.backend import RobotBackend
    from tampbt.view.diagram import NodeRow
    from tampbt.view.kinematics import BulletModel, UrdfKinematics
    from tampbt.view.page import RunPage

__all__ = ["BUTTONS", "BUTTON_ROWS", "FRAME_HZ", "TREE_HZ", "LiveView"]

TREE_HZ = 3.0
"""The tree diagram is redrawn at most this often (graphviz takes tens of ms)."""
FRAME_HZ = 12.0
"""The 3D scene and status line are updated at most this often (wall clock): smooth to
look at, and a browser drawing WebGL in software keeps up."""
BUTTONS = tuple((name, k.kind, k.variant) for name, k in PERTURBATIONS.items())
"""(button label, perturbation kind, variant) of each perturbation button: one per
registry entry, labelled with its name."""
_PER_ROW = 4
BUTTON_ROWS = tuple(("perturb" if i == 0 else "", tuple(label for label, _, _ in
                                                          BUTTONS[i:i + _PER_ROW]))
                    for i in range(0, len(BUTTONS), _PER_ROW))
"""The buttons as the page lays them out, in rows of four."""
SPEEDS = ("0.25x", "0.5x", "1x", "2x", "4x")
_CATCH_UP_S = 0.5  # behind the wall clock by more than this (a replanning): start afresh


class _TreePainter:
    """Renders tree diagrams on a worker thread; only the latest request counts."""

    def __init__(self, show: Callable[[str], None]) -> None:
        self._show = show
        self._latest: str | None = None
        self._drawn: str | None = None
        self._wake = threading.Condition()
        self._stop = False
        self._thread = threading.Thread(target=self._loop, name="tampbt-tree", daemon=True)
        self._thread.start()

    def request(self, dot: str) -> None:
        """Draw ``dot`` soon, unless it is the diagram drawn last (nothing changed)."""
        with self._wake:
            if dot == self._drawn:
                return
            self._drawn = dot
            self._latest = dot
            self._wake.notify()

    def _loop(self) -> None:
        from tampbt.view.diagram import render_svg

        while True:
            with self._wake:
                while self._latest is None and not self._stop:
                    self._wake.wait()
                if self._latest is None:
                    return
                dot, self._latest = self._latest, None
            try:
                self._show(render_svg(dot))
            except Exception as error:  # a diagram that fails must not stop the run
                self._show(f"<p>tree diagram failed: {error}</p>")

    def close(self) -> None:
        """Draw what is pending, then end the thread."""
        with self._wake:
            self._stop = True
            self._wake.notify()
        self._thread.join(timeout=10)


class LiveView(RunObserver):
    """The live browser view of a run (see module docstring)."""

    def __init__(self, port: int = 8080, say: Callable[[str], None] | None = None, *,
                 wait_for_browser_s: float = 60.0, linger_s: float = 30.0) -> None:
        from tampbt.view.page import check_port

        check_port(port)  # a port in use is the user's error, before any planning
        self.port = port
        self.say = say or (lambda message: None)
        self.wait_for_browser_s = wait_for_browser_s
        self.linger_s = linger_s
        self.server: viser.ViserServer | None = None
        self.page: RunPage | None = None
        self._requests: queue.Queue[Perturbation] = queue.Queue()
        self._events: list[dict] = []
        self._backend: RobotBackend | None = None
        self._model: UrdfKinematics | BulletModel | None = None
        self._painter: _TreePainter | None = None
        self._rows: list[NodeRow] = []
        self._steps: list[str] = []
        self._segment = 0
        self._path_key: tuple[int, int | None] | None = None
        self._tree_at = 0.0
        self._frame_at = 0.0
        self._anchor: tuple[float, float] | None = None  # (wall, simulated) of the pacing
        self._speed = 1.0
        self._paused = False
        self.pause: viser.GuiCheckboxHandle | None = None

    @property
    def url(self) -> str:
        """Where the page is served."""
        return f"http://localhost:{self.port}"

    # ------------------------------------------------------------------ hooks
    def started(self, ctx: ExecutionContext, backend: RobotBackend) -> None:
        from tampbt.view.kinematics import robot_model
        from tampbt.view.page import RunPage, start_server

        self._backend = backend
        self.server = start_server(self.port)
        scene = ctx.problem.scene
        self.page = RunPage(self.server, scene, f"tampbt run: {Path(ctx.problem.config.path).stem}")
        drawn = self.page.urdf is not None or self.page.bullet is not None
        self._model = robot_model(scene.robot) if drawn else None
        self._painter = _TreePainter(self.page.show_tree)
        self._controls()
        self._show(ctx, None, "waiting for a browser")
        self.say(f"view: {self.url}")
        if self.wait_for_browser_s > 0:
            self._wait_for_browser()

    def _wait_for_browser(self) -> None:
        """Block until a browser shows the page (its 3D view sends its first camera
        pose, which comes after the scene is drawn), at most ``wait_for_browser_s``."""
        assert self.server is not None
        drawn = threading.Event()

        def watch(client: viser.ClientHandle) -> None:
            client.camera.on_update(lambda _camera: drawn.set())

        self.server.on_client_connect(watch)
        for client in self.server.get_clients().values():
            watch(client)
        self.say(f"view: the run starts when a browser shows the page "
                 f"(at most {self.wait_for_browser_s:g} s)")
        drawn.wait(self.wait_for_browser_s)

    def _controls(self) -> None:
        assert self.page is not None and self.server is not None
        gui = self.server.gui
        with self.page.controls:
            for group, labels in BUTTON_ROWS:
                buttons = gui.add_button_group(group, labels)
                buttons.on_click(self._asker(buttons))
            speed = gui.add_dropdown("speed", SPEEDS, initial_value="1x")
            pause = gui.add_checkbox("pause", initial_value=False)
            self.page.add_visibility_toggles()
        self.pause = pause  # setting its value pauses or resumes the run

        @speed.on_update
        def _(_event: object) -> None:
            self._speed = float(speed.value.rstrip("x"))
            self._anchor = None

        @pause.on_update
        def _(_event: object) -> None:
            self._paused = bool(pause.value)
            self._anchor = None

    def _asker(self, buttons: viser.GuiButtonGroupHandle) -> Callable[[object], None]:
        """A button row's callback: queue the clicked perturbation for the runner's next
        tick."""
        kinds = {label: (kind, variant) for label, kind, variant in BUTTONS}

        def ask(_event: object) -> None:
            kind, variant = kinds[str(buttons.value)]
            self._requests.put(Perturbation(kind, at=0.0, variant=variant))
        return ask

    def tree_changed(self, tree: Tree, ctx: ExecutionContext) -> None:
        from tampbt.view.diagram import tree_shape

        self._rows = tree_shape(tree)
        self._steps = [s.node_name for s in ctx.cursor.solution.steps]
        self._segment += 1
        self._path_key = None
        self._tree_at = 0.0  # draw the new tree at once

    def ticked(self, tree: Tree, status: NodeStatus, ctx: ExecutionContext) -> None:
        from tampbt.execution.record import executing_step
        from tampbt.view.diagram import diagram_dot, statuses_of

        if self.page is None or self._painter is None:
            return
        step = executing_step(tree, ctx)
        now = time.monotonic()
        over = status.name in ("SUCCESS", "FAILURE") or bool(ctx.failure)
        if over or now - self._frame_at >= 1.0 / FRAME_HZ:
            self._frame_at = now
            self._show(ctx, step, None)
        key = (self._segment, step)
        if key != self._path_key:
            self._path_key = key
            drawable = step is not None and self._model is not None
            self.page.show_path(self._path(ctx, step) if drawable else None)  # type: ignore[arg-type]
        if over or now - self._tree_at >= 1.0 / TREE_HZ:
            self._tree_at = now
            focus = ctx.cursor.step(step).node_name if step is not None else None
            self._painter.request(diagram_dot(self._rows, statuses_of(tree),
                                              collapsed=self._steps, focus=focus))
        self._pace(ctx)

    def event(self, event: RunEvent) -> None:
        self._events.append({"t": event.time, "kind": event.kind, "message": event.message})
        if self.page is not None:
            self.page.show_events(self._events)

    def requested(self) -> list[Perturbation]:
        asked = []
        while True:
            try:
                asked.append(self._requests.get_nowait())
            except queue.Empty:
                return asked

    def finished(self, result: RunResult) -> None:
        if self.page is None or self.server is None:
            return
        if self._painter is not None:
            self._painter.close()
        self.page.show_status(
            f"**{result.outcome.upper()}**: {result.reason}  \n"
            f"replans: motion {result.replans['motion']}, task {result.replans['task']}; "
            f"simulated {result.sim_time_s:.1f} s")
        try:
            if self.linger_s > 0 and self.server.get_clients():
                self.say(f"view: run over; the page stays up while a browser shows it "
                         f"(at most {self.linger_s:g} s, Ctrl-C to end)")
                deadline = time.monotonic() + self.linger_s
                while self.server.get_clients() and time.monotonic() < deadline:
                    time.sleep(0.2)
        except KeyboardInterrupt:
            pass  # the run is recorded already; ending the view early is no failure
        finally:
            from tampbt.view.page import stop_server

            stop_server(self.server)

    # ------------------------------------------------------------------ helpers
    def _show(self, ctx: ExecutionContext, step: int | None, note: str | None) -> None:
        from tampbt.view.page import Frame, frame_joints

        backend, page = self._backend, self.page
        assert backend is not None and page is not None
        objects = {}
        for label in backend.object_labels:
            try:
                objects[label] = backend.object_pose(label)
            except KeyError:
                continue
        gripper = ctx.problem.scene.robot.gripper
        fingers = dict(zip(gripper.joints, backend.gripper_opening(), strict=True)) \
            if gripper else {}
        label = ""
        if step is not None:
            s = ctx.cursor.step(step)
            label = f"{s.node_name} {s.action} ({step}/{len(ctx.cursor.solution.steps)})"
        page.show(Frame(backend.time, frame_joints(backend.names, backend.configuration(),
                                                   fingers),
                        backend.base_pose(), objects, backend.held_object(), label,
                        list(ctx.problem.scene.obstacles)))
        held = backend.held_object()
        page.show_status(
            f"`t = {backend.time:6.2f} s` step **{label or '-'}**  \n"
            f"holding {held or 'nothing'}; replans: motion {ctx.replans.motion}, "
            f"task {ctx.replans.task}" + (f"  \n_{note}_" if note else ""))

    def _path(self, ctx: ExecutionContext, step: int) -> np.ndarray:
        from tampbt.execution.record import path_rows
        from tampbt.view.kinematics import rows_to_points

        assert self._model is not None and self._backend is not None
        names, rows = path_rows(ctx, step)
        return rows_to_points(self._model, names, rows, list(self._backend.configuration()),
                              self._backend.base_pose())

    def _pace(self, ctx: ExecutionContext) -> None:
        """Sleep so that simulated time follows the wall clock (times the speed)."""
        # paused until unpaused, or until the last browser goes (nobody could unpause)
        while self._paused and self.server is not None and self.server.get_clients():
            time.sleep(0.1)
        sim = ctx.backend.time
        now = time.monotonic()
        if self._anchor is None:
            self._anchor = (now, sim)
            return
        wall0, sim0 = self._anchor
        due = wall0 + (sim - sim0) / self._speed
        if due > now:
            time.sleep(due - now)
        elif now - due > _CATCH_UP_S:
            self._anchor = (now, sim)  # planning took a while: no rush to catch up
