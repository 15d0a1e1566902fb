"""pybullet's window on a simulation (docs/robot.md, "Desktop window"): a second,
visual-only copy of the scene in a GUI client, never stepped, posed from the
:class:`SimFrame` the simulation gives it 30 times per simulated second."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import math
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tampbt.errors import UsageError
from tampbt.geometry.bullet import pybullet, quiet_fds
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Scene
from tampbt.geometry.world import CollisionWorld
from tampbt.robot.sim.physics import PhysicsBodies

GUI_SIZE = (1280, 800)  # pybullet's window, in pixels
FRAME_HZ = 30  # window updates (and wall-clock pacing) per simulated second
STALE_FRAME_S = 0.25  # simulated seconds between window updates, at most, when behind


@dataclass(frozen=True)
class SimFrame:
    """What a simulation looks like at one moment, as a picture of it needs it."""

    time: float
    """Simulated seconds since the start."""
    base: tuple[float, float, float] | None
    """(x, y, yaw) where the kinematic base was put; ``None`` for a fixed base."""
    joints: tuple[float, ...]
    """Positions of the robot's revolute and prismatic joints (arm, fingers, mimics), in
    :attr:`~tampbt.geometry.world.CollisionWorld.moving_joint_indices` order."""
    object_poses: Mapping[str, Pose]
    """Label -> pose of every movable object still in the simulation (read only)."""


def require_display() -> None:
    """A :class:`UsageError` unless an X display can be opened: without one pybullet's GUI
    ends the whole process (``cannot connect to X server``, exit status 1)."""
    with _display_held():
        pass


@contextlib.contextmanager
def _display_held() -> Iterator[None]:
    """Checks the display as :func:`require_display` does and keeps the test connection
    open meanwhile: an X server with no client left may reset (Xvfb does by default),
    refusing connections for a moment, and pybullet exits when its own one is refused."""
    if not sys.platform.startswith("linux"):
        yield  # macOS and Windows windows need no X server
        return
    display = os.environ.get("DISPLAY", "")
    if not display:
        raise UsageError("no display: run under xvfb-run or set DISPLAY",
                         hint='e.g. xvfb-run -a -s "-screen 0 1280x800x24" tampbt run ... --gui')
    name = ctypes.util.find_library("X11") or "libX11.so.6"
    try:
        xlib = ctypes.CDLL(name)
    except OSError:
        raise UsageError("pybullet's window needs the X11 client library, which is missing",
                         hint="apt-get install libx11-6") from None
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        raise UsageError(f"no display: cannot open DISPLAY={display}",
                         hint="run under xvfb-run or set DISPLAY to a running X server")
    try:
        yield
    finally:
        xlib.XCloseDisplay(handle)


def _open_window(width: int, height: int) -> int:
    """A pybullet GUI client (its window), drawing nothing until the scene is loaded."""
    p = pybullet()
    with _display_held():
        try:
            with quiet_fds():  # the GUI prints its OpenGL set-up to stdout
                cid = int(p.connect(p.GUI, options=f"--width={width} --height={height}"))
        except p.error:
            cid = -1
        if cid < 0:
            raise UsageError("pybullet's window is already open in this process "
                             "(pybullet allows one GUI client per process)",
                             hint="close the other SimBackend(gui=True) first")
        # A round trip to the window's thread: its X connection is made by now.
        p.getDebugVisualizerCamera(physicsClientId=cid)
    for flag, value in (
        # The side panels hold debug sliders and camera-buffer previews this simulation
        # does not use; hidden, the window is the scene alone.
        (p.COV_ENABLE_GUI, 0),
        # Dragging a body with the mouse would change the run behind the executor's back;
        # the camera still turns (ctrl/alt + drag) and zooms (wheel).
        (p.COV_ENABLE_MOUSE_PICKING, 0),
    ):
        p.configureDebugVisualizer(flag, value, physicsClientId=cid)
    # One frame drawn without the panels (else the window shows them while it loads) ...
    p.getCameraImage(8, 8, renderer=p.ER_BULLET_HARDWARE_OPENGL, physicsClientId=cid)
    # ... then no drawing: loading body by body is slow when each one is drawn.
    p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 0, physicsClientId=cid)
    p.setRealTimeSimulation(0, physicsClientId=cid)  # time passes only in stepSimulation
    return cid


class _WindowBodies(PhysicsBodies):
    """The scene loaded into pybullet's window, to be looked at: it is never stepped, its
    bodies are put where the simulation's are (:class:`SimWindow`)."""

    # Nothing collides in a world that never steps; each query would cost a round trip to
    # the window's thread.
    filter_self_collisions = False

    def connect(self) -> int:
        return _open_window(*GUI_SIZE)


class SimWindow:
    """pybullet's window on a simulation of ``scene``, first showing ``frame``. Why a copy
    and not the simulation itself in a GUI client: every pybullet call to a GUI client
    waits for the window's thread (about 1 ms, against microseconds in DIRECT), and a
    simulation makes several per physics step; the copy costs a few calls per frame, and
    the physics is the DIRECT one, unchanged.

    Its methods run on the simulation's thread (each call is a round trip to the window's
    own thread); the stdout noise of the window's thread is silenced where it prints."""

    def __init__(self, scene: Scene, frame: SimFrame) -> None:
        # The window's thread prints its OpenGL set-up to stdout (which --json owns)
        # while it opens and first draws.
        with quiet_fds():
            self.world = CollisionWorld(scene, bodies=_WindowBodies())
            try:
                self._open(frame)
            except BaseException:
                self.world.close()
                raise

    def _open(self, frame: SimFrame) -> None:
        p, cid = pybullet(), self.world.client
        self._joints = self.world.moving_joint_indices
        self._shown: dict[str, tuple[float, ...]] = {}
        self.shown_at = frame.time
        """Simulated time of the frame on screen."""
        self._floor_and_camera()
        self.show(frame)
        p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 1, physicsClientId=cid)
        # One frame drawn by the window's thread now, while stdout is still quiet: its first
        # frames set up the shadow buffers, printing as they go.
        p.getCameraImage(8, 8, renderer=p.ER_BULLET_HARDWARE_OPENGL, physicsClientId=cid)

    def _floor_and_camera(self) -> None:
        from tampbt.geometry.render import _add_floor, _scene_bounds

        w = self.world
        p, cid = pybullet(), w.client
        lo, hi = _scene_bounds(w)
        centre = (lo + hi) / 2
        _add_floor(w, float(lo[2]), centre, float(np.max(hi - lo)))  # snapshot()'s floor
        # snapshot()'s camera: the scene's <camera>, else everything in view.
        cam = w.scene.camera
        target = centre if cam.target is None else np.asarray(cam.target, dtype=float)
        distance = cam.distance
        if distance is None:
            distance = float(np.linalg.norm(hi - lo)) / 2 / math.tan(math.radians(22)) * 0.95
        # snapshot() renders with a 45 degree vertical field of view, the window with its own,
        # 90 degrees in pybullet 3.2 (its projection's focal term is 1; pybullet answers
        # zeros for it when a DIRECT client was connected first, as the simulation's is):
        # closer by the ratio the scene would fill the same height, but the camera must stay
        # outside the scene's box, or it looks from inside a wall or table.
        focal = float(p.getDebugVisualizerCamera(physicsClientId=cid)[3][5]) or 1.0
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        outside = float(np.max(np.linalg.norm(corners - target, axis=1)))
        distance = max(distance * focal * math.tan(math.radians(22.5)), min(distance, outside))
        p.resetDebugVisualizerCamera(
            cameraDistance=float(distance), cameraYaw=float(cam.yaw),
            cameraPitch=float(cam.pitch), cameraTargetPosition=[float(v) for v in target],
            physicsClientId=cid)

    def _changed(self, key: str, value: tuple[float, ...]) -> bool:
        # To a millimetre (or milliradian), a fraction of a pixel of a room-sized view:
        # settled bodies jitter below that.
        value = tuple(round(v, 3) for v in value)
        if self._shown.get(key) == value:
            return False
        self._shown[key] = value
        return True

    def show(self, frame: SimFrame) -> None:
        """Pose the window's copy like ``frame``: robot base and joints, objects; only what
        moved since the last frame (each call is a round trip)."""
        w = self.world
        self.shown_at = frame.time
        base = frame.base
        if base and self._changed("base", base):
            w.place_base(*base)
        if self._changed("joints", frame.joints):
            w.set_joint_positions(self._joints, frame.joints)
        for label, pose in frame.object_poses.items():
            if self._changed(label, (*pose.position, *pose.quaternion)):
                w.set_object_pose(label, pose)

    def add_static_box(self, name: str, size: Sequence[float], pose: Pose,
                       rgba: Sequence[float]) -> None:
        """The simulation's new obstacle, in the window too."""
        self.world.add_box(name, size, pose, rgba)

    def remove_object(self, label: str) -> None:
        """An object taken out of the simulation goes from the window too."""
        self.world.remove_object(label)
        self._shown.pop(label, None)

    def close(self) -> None:
        """Close the window."""
        with quiet_fds():  # the window's thread prints its bookkeeping as it ends
            self.world.close()


__all__ = ["FRAME_HZ", "GUI_SIZE", "STALE_FRAME_S", "SimFrame", "SimWindow", "require_display"]
