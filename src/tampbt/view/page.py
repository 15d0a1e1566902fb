"""The browser page of a run, shared by the live view and the replay (docs/live.md).

:class:`RunPage` builds, on a viser server, the 3D scene (obstacles, movable objects,
regions, the robot from its URDF, or from what pybullet reads of an SDF robot, a mobile
base's platform), the planned path of the
running step as a polyline, and the side panel: status line, the behavior tree diagram,
the event log. The live view adds perturbation buttons, the replay a timeline slider;
both feed the page :class:`Frame` states. A region given on an object (``<region on>``)
is drawn where :func:`tampbt.geometry.regions.region_at` puts it with the frame's object
poses, so it rides on its object as the object is moved, stacked or nudged.
"""

from __future__ import annotations

import contextlib
import io
import math
import socket
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tampbt.errors import InputError, UsageError
from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene import Body, Scene, Shape
from tampbt.view.kinematics import BulletBody, BulletModel, load_urdf

if TYPE_CHECKING:
    import viser
    from viser.extras import ViserUrdf

__all__ = ["Frame", "RunPage", "check_port", "moving_region_poses", "start_server",
           "stop_server"]

EVENT_LINES = 8
"""Events shown in the log panel (the latest ones, newest first)."""
EVENT_CHARS = 150
"""Longer event messages are cut to this many characters in the panel."""
PANEL_PX = 440
"""Width of the column of panels on the right of the 3D view."""
_PATH_COLOR = (20, 120, 255)
_APPEARED = (0.8, 0.2, 0.2, 1.0)
_EVENT_MARK = {"perturbation": "⚡", "replan_motion": "↻", "replan_tasks": "⟲",
               "contact": "✋", "skip": "⤼", "back": "↶"}


@dataclass
class Frame:
    """The state of the world at one moment, as the page shows it."""

    t: float
    joints: dict[str, float]  # arm and finger joints by name
    base: tuple[float, float, float] | None  # base frame (x, y, yaw) of a mobile robot
    objects: dict[str, Pose]  # movable objects still in the world
    held: str | None = None
    step: str = ""  # the running plan step, e.g. "PICK2 (pick rob cola shelf)"
    extra: list[Body] = field(default_factory=list)  # obstacles that appeared during the run


def moving_region_poses(scene: Scene, objects: Mapping[str, Pose]) -> dict[str, Pose]:
    """Where the scene's regions given on an object (``<region on>``) are with the objects
    at ``objects`` (label -> pose), by region name; fixed regions are left out (they never
    move). An object missing from ``objects`` (removed) leaves its region where it was
    declared, as planning and the run-time conditions take it."""
    return {region.name: region_at(region, objects).pose
            for region in scene.regions if region.on is not None}


def check_port(port: int) -> None:
    """UsageError unless ``port`` can be listened on here."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("0.0.0.0", port))
        except OSError as error:
            raise UsageError(f"cannot serve the view on port {port}: "
                             f"{error.strerror or error}",
                             hint="pass another port, e.g. --view 8081") from None


def start_server(port: int) -> viser.ViserServer:
    """A quiet viser server on ``port`` (checked free first)."""
    from tampbt.view.viserlib import viser

    check_port(port)
    with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner regardless
        server = viser.ViserServer(host="0.0.0.0", port=port, verbose=False)
    server.gui.configure_theme(control_width="large", show_share_button=False,
                               show_logo=False)
    return server


def stop_server(server: viser.ViserServer) -> None:
    """Stop ``server`` without its line on stdout (``--json`` output stays clean)."""
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


def _rgb(rgba: Sequence[float]) -> tuple[int, int, int]:
    return (int(rgba[0] * 255), int(rgba[1] * 255), int(rgba[2] * 255))


def _wxyz(pose: Pose) -> tuple[float, float, float, float]:
    x, y, z, w = pose.quaternion
    return (float(w), float(x), float(y), float(z))


def _xyz(pose: Pose) -> tuple[float, float, float]:
    return (float(pose.position[0]), float(pose.position[1]), float(pose.position[2]))


def camera_eye(yaw: float, pitch: float, distance: float,
               target: Sequence[float]) -> np.ndarray:
    """Where pybullet's yaw/pitch camera (degrees, z up) stands: the scene's snapshot
    camera, so the page opens on the view of ``snapshots/*.png``."""
    y, p = math.radians(yaw), math.radians(pitch)
    offset = np.array([math.cos(p) * math.sin(y), -math.cos(p) * math.cos(y), -math.sin(p)])
    return np.asarray(target, dtype=float) + distance * offset


class RunPage:
    """The scene and panels of one run on ``server`` (see module docstring);
    ``shadows`` turns on the lights' shadows (costly without a GPU)."""

    def __init__(self, server: viser.ViserServer, scene: Scene, title: str, *,
                 shadows: bool = False) -> None:
        from tampbt.view.viserlib import ViserUrdf

        self.server = server
        self.scene = scene
        self.note = ""  # what the page cannot show, said in the status line
        self._lock = threading.Lock()
        self._static = {b.label for b in scene.obstacles}
        self._extra: dict[str, viser.FrameHandle] = {}  # obstacles that appeared
        self._objects: dict[str, viser.FrameHandle] = {}
        self.regions: dict[str, viser.BoxHandle] = {}  # by name: regions on objects move
        server.scene.set_up_direction("+z")
        # no shadows by default: with software WebGL (headless Chromium, a machine without
        # a GPU) drawing shadow maps took Chromium past its 10 s limit per frame on a
        # busy machine; without them the same page took 36-44 s to a settled picture
        server.scene.configure_default_lights(cast_shadow=shadows)
        self._camera()
        server.scene.add_grid("/grid", width=8, height=8, cell_size=0.5,
                              position=(0.0, 0.0, -0.002))
        for body in scene.obstacles:
            self._body("/obstacles", body)
        for region in scene.regions:
            size = (region.size[0], region.size[1], max(region.size[2], 0.004))
            self.regions[region.name] = server.scene.add_box(
                f"/regions/{region.name}", color=(90, 170, 90), dimensions=size,
                opacity=0.18, position=_xyz(region.pose), wxyz=_wxyz(region.pose),
                cast_shadow=False)
        for body in scene.objects:
            self._objects[body.label] = self._body("/objects", body)
        robot = scene.robot
        self._base = server.scene.add_frame("/robot", show_axes=False)
        if robot.mobile_base is not None:
            for i, shape in enumerate(robot.mobile_base.shapes):
                self._shape(f"/robot/platform_{i}", shape)
        server.scene.add_frame("/robot/arm", show_axes=False, position=_xyz(robot.base),
                               wxyz=_wxyz(robot.base))
        self.urdf: ViserUrdf | None = None
        self.bullet: BulletModel | None = None  # the robot as pybullet reads it (an SDF)
        self._links: dict[int, viser.FrameHandle] = {}
        try:
            if Path(robot.urdf).suffix.lower() == ".urdf":
                self.urdf = ViserUrdf(server, load_urdf(robot.urdf),
                                      root_node_name="/robot/arm")
            else:
                self.bullet = BulletModel(robot)
                self._links = self._bullet_links("/robot/arm", self.bullet.body)
        except InputError as error:  # a file neither reads: the run goes on, undrawn
            self.note = f"robot not drawn: {error.message}"
        self._joint_names = tuple(self.urdf.get_actuated_joint_names()) if self.urdf else ()
        self._path: viser.SceneNodeHandle | None = None
        self._path_visible = True

        gui = server.gui
        self.title = gui.add_markdown(f"**{title}**")
        self.status = gui.add_markdown("starting")
        self.controls = gui.add_folder("Controls")
        with gui.add_folder("Events"):
            self.events = gui.add_markdown("no events yet")
        # one column on the right, the 3D view keeps the rest: the controls on top, the
        # tree in a panel of its own below them (the diagram needs the height)
        main = gui.main_panel
        main.dock_right()
        main.set_width(PANEL_PX)
        self.tree_panel = gui.add_panel()
        with self.tree_panel.add_tab("Behavior tree"):
            self.tree = gui.add_html("<p>no tree yet</p>")
        self.tree_panel.dock_below(gui.main_panel)

    # ------------------------------------------------------------------ scene
    def _camera(self) -> None:
        cam = self.scene.camera
        target = cam.target
        if target is None:
            points = [b.pose.position for b in (*self.scene.obstacles, *self.scene.objects)]
            target = tuple(np.mean(points, axis=0)) if points else (0.0, 0.0, 0.0)
        distance = cam.distance if cam.distance is not None else 2.5
        initial = self.server.initial_camera
        initial.look_at = np.asarray(target, dtype=float)
        initial.position = camera_eye(cam.yaw, cam.pitch, distance, target)
        initial.fov = math.radians(45)  # pybullet's snapshot camera

    def _shape(self, name: str, shape: Shape, opacity: float | None = None) -> None:
        scene, color = self.server.scene, _rgb(shape.rgba)
        opacity = opacity if opacity is not None else (
            shape.rgba[3] if shape.rgba[3] < 1 else None)
        position, wxyz = _xyz(shape.pose), _wxyz(shape.pose)
        if shape.kind == "box":
            scene.add_box(name, color=color, dimensions=shape.size, opacity=opacity,
                          position=position, wxyz=wxyz)
        elif shape.kind == "cylinder":
            scene.add_cylinder(name, radius=shape.radius, height=shape.length, color=color,
                               opacity=opacity, position=position, wxyz=wxyz)
        else:
            scene.add_icosphere(name, radius=shape.radius, color=color, opacity=opacity,
                                position=position, wxyz=wxyz)

    def _body(self, folder: str, body: Body) -> viser.FrameHandle:
        from tampbt.view.viserlib import ViserUrdf

        name = f"{folder}/{body.label}"
        frame = self.server.scene.add_frame(name, show_axes=False, position=_xyz(body.pose),
                                            wxyz=_wxyz(body.pose))
        if body.urdf is not None and Path(body.urdf).suffix.lower() == ".urdf":
            ViserUrdf(self.server, load_urdf(body.urdf), scale=body.scale,
                      root_node_name=name)
        elif body.urdf is not None:  # an SDF model: as pybullet reads it
            model = BulletBody(body.urdf, body.scale)
            try:
                self._bullet_links(name, model)
            finally:
                model.close()
        for i, shape in enumerate(body.shapes):
            self._shape(f"{name}/shape_{i}", shape)
        return frame

    def _bullet_links(self, root: str, model: BulletBody) -> dict[int, viser.FrameHandle]:
        """A frame per link of ``model`` under ``root`` holding its visual shapes, posed at
        the joints' zero (the robot's are posed by :meth:`show`); meshes are read with
        trimesh (one that fails is left out, said in :attr:`note`)."""
        from tampbt.kautham.meshlib import trimesh

        frames = {}
        for i, matrix in model.link_matrices({}).items():
            link = Pose.from_matrix(matrix)
            frames[i] = self.server.scene.add_frame(f"{root}/link_{i + 1}", show_axes=False,
                                                    position=_xyz(link), wxyz=_wxyz(link))
        missing = []
        for n, visual in enumerate(model.visuals()):
            name = f"{root}/link_{visual.link + 1}/visual_{n}"
            if visual.kind == "mesh" and visual.mesh is not None:
                try:
                    mesh = trimesh.load_mesh(visual.mesh)
                    vertices = np.asarray(mesh.vertices) * np.asarray(visual.scale)
                    faces = np.asarray(mesh.faces)
                except Exception:  # trimesh raises whatever its readers meet
                    missing.append(Path(visual.mesh).name)
                    continue
                self.server.scene.add_mesh_simple(
                    name, vertices, faces, color=_rgb(visual.rgba),
                    position=_xyz(visual.local), wxyz=_wxyz(visual.local))
                continue
            kind = "cylinder" if visual.kind == "capsule" else visual.kind
            self._shape(name, Shape(kind, size=visual.size, radius=visual.radius,  # type: ignore[arg-type]
                                    length=visual.length, rgba=visual.rgba,
                                    pose=visual.local))
        if missing:
            self.note = " ".join((self.note, f"meshes not drawn: {', '.join(missing)}")).strip()
        return frames

    def add_visibility_toggles(self) -> None:
        """Checkboxes that show or hide the robot and the planned path (in the current
        GUI container)."""
        robot = self.server.gui.add_checkbox("show robot", initial_value=True)
        path = self.server.gui.add_checkbox("show path", initial_value=True)

        @robot.on_update
        def _(_event: object) -> None:
            self._base.visible = bool(robot.value)

        @path.on_update
        def _(_event: object) -> None:
            self._path_visible = bool(path.value)
            if self._path is not None:
                self._path.visible = self._path_visible

    # ------------------------------------------------------------------ updates
    def show(self, frame: Frame) -> None:
        """Move robot, objects and the regions on objects to ``frame``; add obstacles that
        appeared."""
        with self._lock, self.server.atomic():
            shown = set()
            for body in frame.extra:
                if body.label in self._static:
                    continue
                shown.add(body.label)
                if body.label not in self._extra:
                    # drawn red, as the simulation draws obstacles that appear
                    shapes = tuple(replace(s, rgba=_APPEARED) for s in body.shapes)
                    self._extra[body.label] = self._body("/appeared",
                                                         replace(body, shapes=shapes))
            for label, handle in self._extra.items():
                handle.visible = label in shown  # a replay may go back in time
            if frame.base is not None:
                x, y, yaw = frame.base
                self._base.position = (x, y, 0.0)
                self._base.wxyz = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
            if self.urdf is not None:
                self.urdf.update_cfg(np.array([frame.joints.get(n, 0.0)
                                               for n in self._joint_names]))
            if self.bullet is not None:
                for index, matrix in self.bullet.body.link_matrices(frame.joints).items():
                    link = Pose.from_matrix(matrix)
                    self._links[index].position = _xyz(link)
                    self._links[index].wxyz = _wxyz(link)
            for label, handle in self._objects.items():
                pose = frame.objects.get(label)
                handle.visible = pose is not None
                if pose is not None:
                    handle.position = _xyz(pose)
                    handle.wxyz = _wxyz(pose)
            for name, pose in moving_region_poses(self.scene, frame.objects).items():
                self.regions[name].position = _xyz(pose)
                self.regions[name].wxyz = _wxyz(pose)

    def show_path(self, points: np.ndarray | None) -> None:
        """Draw the running step's end-effector path (None or empty: none)."""
        with self._lock:
            if points is None or len(points) < 2:
                if self._path is not None:
                    self._path.visible = False
                return
            segments = np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)
            self._path = self.server.scene.add_line_segments(
                "/path", segments, colors=_PATH_COLOR, thickness=3.0,
                thickness_units="screen", visible=self._path_visible)

    def show_status(self, text: str) -> None:
        """The status line (markdown), with :attr:`note` if there is one."""
        self.status.content = text + (f"  \n_{self.note}_" if self.note else "")

    def show_tree(self, svg: str) -> None:
        """The tree diagram (an SVG from :func:`tampbt.view.diagram.render_svg`)."""
        self.tree.content = f'<div style="width:100%;overflow:auto">{svg}</div>'

    def show_events(self, events: Sequence[Mapping]) -> None:
        """The event log: ``{"t", "kind", "message"}`` records, the latest shown, newest
        first."""
        if not events:
            self.events.content = "no events yet"
            return
        lines = []
        for e in reversed(list(events)[-EVENT_LINES:]):  # newest first: always in sight
            mark = _EVENT_MARK.get(str(e["kind"]), "•")
            message = str(e["message"])
            if len(message) > EVENT_CHARS:  # the whole text is in summary.json
                message = message[:EVENT_CHARS - 1] + "…"
            lines.append(f"{mark} `t={float(e['t']):6.2f}` **{e['kind']}**: {message}")
        more = len(events) - EVENT_LINES
        tail = [f"... {more} earlier"] if more > 0 else []
        self.events.content = "\n\n".join(lines + tail)


def frame_joints(names: Sequence[str], values: Sequence[float] | np.ndarray,
                 fingers: Mapping[str, float]) -> dict[str, float]:
    """Joint values by name: the configuration's arm joints (base ones dropped) and the
    finger joints."""
    joints = {n: float(v) for n, v in zip(names, values, strict=True)
              if n not in ("base_x", "base_y", "base_yaw")}
    joints.update({n: float(v) for n, v in fingers.items()})
    return joints
