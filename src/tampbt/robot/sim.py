"""A pybullet simulation of a scene's robot: the :class:`~tampbt.robot.backend.RobotBackend`
the executor runs against when there is no real robot.

The scene is loaded by the geometry layer's own code (a
:class:`~tampbt.geometry.world.CollisionWorld` whose body factory, :class:`_PhysicsBodies`,
builds movable objects as dynamic bodies and lets every body collide with every other), in
its own DIRECT client. Then:

* obstacles are static, movable objects dynamic with their scene mass; a ground plane at
  z = 0 catches whatever falls;
* the arm is position controlled (``POSITION_CONTROL`` with the URDF's efforts as force
  limits and a feed-forward velocity), the fingers too, with a moderate force, the two
  jaws tied by a gear constraint while they close or open, so that they move symmetrically
  (:meth:`SimBackend._couple_fingers`);
* a mobile base is kinematic: each physics step puts the base frame (and the platform)
  where the commanded base pose says, no wheel dynamics;
* a grasp is a fixed constraint between the end-effector link and the object, made when
  the closing fingers stop with the object between them, so it holds in fast motions.

Time passes only in :meth:`SimBackend.advance`; everything is deterministic.

``gui=True`` shows the simulation in pybullet's own window (docs/robot.md, "Desktop
window"): the physics stays in its DIRECT client, untouched, and a second, visual-only copy
of the scene in a GUI client is posed like it 30 times per simulated second, while
:meth:`SimBackend.advance` keeps to the wall clock so that a run can be watched.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import math
import os
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from tampbt.errors import InputError, UsageError
from tampbt.geometry.bullet import (
    closest_points,
    contact_points,
    joint_positions,
    joint_states,
    link_state,
    pybullet,
    quiet_fds,
)
from tampbt.geometry.pose import Pose, wrap_angle
from tampbt.geometry.scene import Body, Camera, Scene, Shape
from tampbt.geometry.world import BodyFactory, CollisionWorld
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import RobotContact, SkillState, SkillStatus, nanosecond_time

_EVERYTHING = 0xFFFF

GUI_SIZE = (1280, 800)  # pybullet's window, in pixels
FRAME_HZ = 30  # window updates (and wall-clock pacing) per simulated second
STALE_FRAME_S = 0.25  # simulated seconds between window updates, at most, when behind
_wall_clock = time.perf_counter  # module names, so that a test can run the pacing on its clock
_sleep = time.sleep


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


class _PhysicsBodies(BodyFactory):
    """The collision world's loading, for physics: movable objects get their mass, and
    collision groups do not filter anything (the robot's own filtered link pairs, and the
    fixed base against what it stands on, stay off)."""

    def collision_mask(self, group: int, mask: int) -> int:
        return _EVERYTHING

    def movable_body(self, world: CollisionWorld, body: Body) -> int | None:
        if body.mass <= 0:
            return None  # static, as planned
        p, cid = world.bullet, world.client
        if body.urdf is None:
            return _dynamic_shapes(p, cid, body)
        pos, orn = body.pose.as_lists()
        try:
            with quiet_fds():
                bid = int(p.loadURDF(body.urdf, pos, orn, useFixedBase=False,
                                     globalScaling=body.scale, physicsClientId=cid))
        except p.error:
            raise InputError(f"cannot load URDF {body.urdf}", file=world.scene.path,
                             line=body.line) from None
        p.changeDynamics(bid, -1, mass=body.mass, physicsClientId=cid)
        return bid


def _dynamic_shapes(p: ModuleType, cid: int, body: Body) -> int:
    """One rigid body of the object's shapes; its centre of mass is at the first shape's
    centre, its link frame the object frame."""
    kinds = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE}

    def geometry(s: Shape, visual: bool) -> dict[str, Any]:
        if s.kind == "box":
            return {"halfExtents": list(s.half_extents())}
        out: dict[str, Any] = {"radius": s.radius}
        if s.kind == "cylinder":
            out["length" if visual else "height"] = s.length
        return out

    shapes = body.shapes
    if len(shapes) == 1:
        s = shapes[0]
        pos, orn = s.pose.as_lists()
        col = p.createCollisionShape(kinds[s.kind], collisionFramePosition=pos,
                                     collisionFrameOrientation=orn, physicsClientId=cid,
                                     **geometry(s, False))
        vis = p.createVisualShape(kinds[s.kind], rgbaColor=list(s.rgba),
                                  visualFramePosition=pos, visualFrameOrientation=orn,
                                  physicsClientId=cid, **geometry(s, True))
    else:
        # the same shapes for both arrays; only the frame keywords are named differently
        common = {"shapeTypes": [kinds[s.kind] for s in shapes],
                  "radii": [s.radius for s in shapes],
                  "halfExtents": [list(s.half_extents()) for s in shapes],
                  "lengths": [s.length for s in shapes], "physicsClientId": cid}
        positions = [list(s.pose.position) for s in shapes]
        orientations = [list(s.pose.quaternion) for s in shapes]
        col = p.createCollisionShapeArray(collisionFramePositions=positions,
                                          collisionFrameOrientations=orientations, **common)
        vis = p.createVisualShapeArray(visualFramePositions=positions,
                                       visualFrameOrientations=orientations, **common)
    first = shapes[0].pose
    pos, orn = body.pose.as_lists()
    bid = int(p.createMultiBody(
        baseMass=body.mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=pos, baseOrientation=orn,
        baseInertialFramePosition=list(first.position),
        baseInertialFrameOrientation=list(first.quaternion), physicsClientId=cid))
    if len(shapes) > 1:
        for i, s in enumerate(shapes):
            with contextlib.suppress(p.error):
                p.changeVisualShape(bid, -1, shapeIndex=i, rgbaColor=list(s.rgba),
                                    physicsClientId=cid)
    return bid


class _WindowBodies(_PhysicsBodies):
    """The scene loaded into pybullet's window, to be looked at: it is never stepped, its
    bodies are put where the simulation's are (:class:`_Window`)."""

    # Nothing collides in a world that never steps; each query would cost a round trip to
    # the window's thread.
    filter_self_collisions = False

    def connect(self) -> int:
        return _open_window(*GUI_SIZE)


class _Window:
    """pybullet's window on a simulation. Why a copy and not the simulation itself in a GUI
    client: every pybullet call to a GUI client waits for the window's thread (about 1 ms,
    against microseconds in DIRECT), and a simulation makes several per physics step; the
    copy costs a few calls per frame, and the physics is the DIRECT one, unchanged."""

    def __init__(self, sim: SimBackend) -> None:
        self.world = CollisionWorld(sim.scene, bodies=_WindowBodies())
        p, cid = self.world.bullet, self.world.client
        self._joints = [j.joint_index for j in self.world.robot_model.joints
                        if j.type in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)]
        self._shown: dict[str, tuple[float, ...]] = {}
        self.shown_at = sim.time  # simulated time of the frame on screen
        self._floor_and_camera()
        self.show(sim)
        p.configureDebugVisualizer(p.COV_ENABLE_RENDERING, 1, physicsClientId=cid)
        # One frame drawn by the window's thread now, while stdout is still quiet: its first
        # frames set up the shadow buffers, printing as they go.
        p.getCameraImage(8, 8, renderer=p.ER_BULLET_HARDWARE_OPENGL, physicsClientId=cid)

    def _floor_and_camera(self) -> None:
        from tampbt.geometry.render import _add_floor, _scene_bounds

        w = self.world
        p, cid = w.bullet, w.client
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

    def show(self, sim: SimBackend) -> None:
        """Pose the window's copy like the simulation: robot base and joints, objects;
        only what moved since the last frame (each call is a round trip)."""
        w = self.world
        p, cid = w.bullet, w.client
        self.shown_at = sim.time
        base = sim._placed_base  # where the simulation's kinematic base was put
        if base and self._changed("base", base):
            w.place_base(*base)
        joints = tuple(float(v) for v in joint_positions(sim._p, sim._cid, sim.robot_id,
                                                         self._joints))
        if self._changed("joints", joints):
            p.resetJointStatesMultiDof(w.robot_id, self._joints, [[q] for q in joints],
                                       physicsClientId=cid)
        for label in sim.object_labels:
            pose = sim._world.object_pose(label)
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


def _on_nanosecond_grid(trajectory: Trajectory) -> Trajectory:
    """``trajectory`` with its times in whole nanoseconds, as a ROS controller gets them
    (``tampbt sim-server`` then runs it exactly as this simulation in process does)."""
    times = tuple(nanosecond_time(t) for t in trajectory.times)
    if times == tuple(trajectory.times) or len(set(times)) != len(times):
        return trajectory
    return Trajectory(trajectory.joint_names, trajectory.positions, times)


# --------------------------------------------------------------------------- skills


class _Skill:
    """A skill handle: its state, changed by the backend as time passes."""

    def __init__(self, backend: SimBackend, name: str) -> None:
        self._backend = backend
        self.name = name
        self.started = backend.time
        self._state = SkillState(SkillStatus.RUNNING, 0.0)

    def state(self) -> SkillState:
        """The skill's current state."""
        return self._state

    @property
    def running(self) -> bool:
        """Whether the skill still runs."""
        return self._state.status is SkillStatus.RUNNING

    def cancel(self) -> None:
        """Stop the skill; the robot holds where it is. Idempotent."""
        if self.running:
            self._state = SkillState(SkillStatus.CANCELLED, self._state.progress, "cancelled")
            self._backend._stopped(self)

    def _finish(self, status: SkillStatus, message: str = "",
                progress: float | None = None) -> None:
        p = self._state.progress if progress is None else progress
        self._state = SkillState(status, p, message)

    def _progress(self, value: float) -> None:
        self._state = SkillState(SkillStatus.RUNNING, min(max(float(value), 0.0), 1.0))

    def __repr__(self) -> str:
        s = self._state
        return f"<{self.name} {s.status.value} {s.progress:.2f} {s.message}>".replace(" >", ">")


class _FollowSkill(_Skill):
    """Tracking one trajectory: arm columns position controlled, base columns kinematic."""

    def __init__(self, backend: SimBackend, trajectory: Trajectory, arm_columns: list[int],
                 arm_slots: list[int], base_columns: list[int], base_slots: list[int]) -> None:
        super().__init__(backend, "follow_trajectory")
        self.trajectory = trajectory
        self.times = np.asarray(trajectory.times, dtype=float)
        pos = trajectory.array()
        for c, slot in zip(base_columns, base_slots, strict=True):
            if slot == 2:  # yaw: interpolate the short way round
                pos[:, c] = np.unwrap(pos[:, c])
        self.positions = pos
        self.duration = trajectory.duration
        self.arm_columns = arm_columns
        self.arm_slots = arm_slots
        self.base_columns = base_columns
        self.base_slots = base_slots
        self.end = pos[-1]

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity (slope of the current segment) at time ``t``."""
        times, pos = self.times, self.positions
        if len(times) == 1 or t >= times[-1]:
            return pos[-1].copy(), np.zeros(pos.shape[1])
        if t <= times[0]:
            return pos[0].copy(), np.zeros(pos.shape[1])
        k = int(np.searchsorted(times, t, side="right")) - 1
        dt = times[k + 1] - times[k]
        if dt <= 0:
            return pos[k + 1].copy(), np.zeros(pos.shape[1])
        velocity = (pos[k + 1] - pos[k]) / dt
        return pos[k] + velocity * (t - times[k]), velocity


class _GripperSkill(_Skill):
    """Closing or opening the fingers."""

    def __init__(self, backend: SimBackend, closing: bool) -> None:
        super().__init__(backend, "close_gripper" if closing else "open_gripper")
        self.closing = closing
        self.still_steps = 0


class _DoneSkill(_Skill):
    """A skill that is over as soon as it starts (bad input, nothing to do)."""

    def __init__(self, backend: SimBackend, name: str, status: SkillStatus,
                 message: str = "") -> None:
        super().__init__(backend, name)
        self._finish(status, message, 1.0 if status is SkillStatus.SUCCEEDED else 0.0)


@dataclass
class _Grasp:
    label: str
    body: int
    constraint: int


# --------------------------------------------------------------------------- backend


LIMIT_SLACK = 0.01
"""rad or m: a measured joint this far beyond a limit is reported at the limit."""


@dataclass(frozen=True)
class SimSettings:
    """Tuning of :class:`SimBackend` (SI units; rad for joints)."""

    tracking_tolerance: float = 0.15  # a tracked joint this far from the reference: FAILED
    goal_tolerance: float = 0.01  # every tracked joint this close to the end: SUCCEEDED
    settle_time: float = 1.0  # after the duration, to get within goal_tolerance
    base_start_tolerance: float = 0.05  # m, rad: the kinematic base does not jump
    base_penetration: float = 0.01  # the platform this deep in an obstacle: FAILED
    contact_depth: float = 0.0005  # a penetration this deep (m) counts as a contact
    position_gain: float = 0.3  # arm POSITION_CONTROL gains
    velocity_gain: float = 1.0
    gripper_force: float = 20.0  # N per finger
    grasp_gap: float = 0.004  # an object this close to both stopped fingers is grasped
    gripper_timeout: float = 2.0
    grasp_max_force: float = 500.0  # N, of the grasp constraint
    finger_coupling_force: float = 1000.0  # of the gear that ties the two jaws together
    object_friction: float = 0.9  # lateral friction of movable objects
    initial_settle_time: float = 0.5  # s of physics before time starts at 0


class SimBackend:
    """The scene's (first) robot in a pybullet simulation; see the module docstring.

    ``physics_hz`` is the physics rate; :meth:`advance` steps ``round(dt * physics_hz)``
    times. ``seed`` seeds :attr:`rng`, the generator for anything random done to this
    simulation (perturbations); the physics itself is deterministic. ``settings`` tunes
    tolerances, gains and forces.

    ``gui=True`` shows the simulation in pybullet's window, updated 30 times per simulated
    second (an X display is needed on Linux, else :class:`~tampbt.errors.UsageError`); the
    physics is the same as without. ``pace`` is how many simulated seconds pass per
    wall-clock second (:meth:`step` sleeps at each frame while the simulation runs ahead);
    0 is as fast as possible. It defaults to 1 (real time) with ``gui`` and to 0 without.
    """

    def __init__(self, scene: Scene, *, seed: int = 0, physics_hz: float = 240,
                 gui: bool = False, pace: float | None = None,
                 settings: SimSettings | None = None) -> None:
        if physics_hz <= 0:
            raise ValueError(f"physics_hz must be positive, got {physics_hz}")
        if pace is not None and (pace < 0 or not math.isfinite(pace)):
            raise ValueError(f"pace must be a non-negative number, got {pace}")
        self.scene = scene
        self.settings = settings or SimSettings()
        self.physics_hz = float(physics_hz)
        self.gui = gui
        self.pace = float(pace if pace is not None else (1.0 if gui else 0.0))
        self._pace_anchor: tuple[float, float] | None = None  # (wall clock, sim time)
        self._frame_steps = max(1, round(self.physics_hz / FRAME_HZ))
        self._window: _Window | None = None
        self._behind = False  # the last frame found the simulation behind the wall clock
        self.rng = np.random.default_rng(seed)
        if gui:
            require_display()  # before anything: without one pybullet ends the process
        self._world = CollisionWorld(scene, bodies=_PhysicsBodies())
        self._p = self._world.bullet
        self._cid = self._world.client
        self._steps = 0
        self._motion: _FollowSkill | None = None
        self._gripper: _GripperSkill | None = None
        self._grasp: _Grasp | None = None
        self._letting_go: set[int] = set()  # released bodies the fingers may still overlap
        self._removed: set[str] = set()
        self._extra_obstacles: dict[str, int] = {}
        try:
            self._setup()
            if gui:
                # The window's thread prints its OpenGL set-up to stdout (which --json owns)
                # while it opens and first draws.
                with quiet_fds():
                    self._window = _Window(self)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ set-up

    def _setup(self) -> None:
        p, cid, w = self._p, self._cid, self._world
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(1.0 / self.physics_hz, physicsClientId=cid)
        p.setPhysicsEngineParameter(numSolverIterations=100, physicsClientId=cid)
        ground = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        hidden = p.createVisualShape(p.GEOM_SPHERE, radius=1e-3, rgbaColor=[0, 0, 0, 0],
                                     physicsClientId=cid)  # no checkerboard in pictures
        self._ground = int(p.createMultiBody(0, ground, hidden, [0, 0, 0],
                                             physicsClientId=cid))
        rid = w.robot_id
        self.robot_id = rid
        self._mobile = w.spec.mobile_base is not None
        self._nb = 3 if self._mobile else 0
        self._arm = list(w.arm_joint_indices)
        self._fingers = list(w.gripper_joint_indices)
        # Joints that follow the gripper joints (URDF <mimic>: linkage fingers); pybullet
        # does not couple them, so each is driven to follow its driver as measured.
        self._mimics = list(w.gripper_mimics)
        self._finger_links = [*self._fingers, *(m.joint for m in self._mimics)]
        self._arm_force = [f or 100.0 for f in w.robot_model.max_force]
        for j in range(-1, p.getNumJoints(rid, physicsClientId=cid)):
            # No default velocity motors fighting ours; no joint damping from the URDF.
            p.changeDynamics(rid, j, linearDamping=0, angularDamping=0, jointDamping=0,
                             physicsClientId=cid)
        for j in self._finger_links:
            p.changeDynamics(rid, j, lateralFriction=1.0, spinningFriction=0.01,
                             physicsClientId=cid)
        for label in w.object_labels:
            p.changeDynamics(w.object_body(label), -1,
                             lateralFriction=self.settings.object_friction,
                             spinningFriction=0.001, rollingFriction=0.0001, restitution=0.0,
                             physicsClientId=cid)
        home = w.home
        self._base = np.array(home[:self._nb], dtype=float)
        self._arm_target = np.array(home[self._nb:], dtype=float)
        self._arm_velocity = np.zeros(len(self._arm))
        g = w.spec.gripper
        self._finger_open = np.array(g.open if g else (), dtype=float)
        self._finger_closed = np.array(g.closed if g else (), dtype=float)
        self._finger_target = self._finger_open.copy()
        self._finger_force = (g.force if g and g.force is not None
                              else self.settings.gripper_force)
        self._jaw_pair = self._couple_fingers()
        self._jaw_gear: int | None = None  # the gear constraint, while a gripper skill runs
        self._ee_link = w.ee_link
        self._attaches = g is not None and g.attaches  # no fingers: attach, detach
        self._placed_base: tuple[float, ...] = ()
        self._gripper_links = sorted({*w.touch_links, w.ee_link})
        self._name_slot = {n: i for i, n in enumerate(w.names)}
        # Let the objects settle on their supports before time starts.
        for _ in range(round(self.settings.initial_settle_time * self.physics_hz)):
            self._command()
            p.stepSimulation(physicsClientId=cid)
        # What the robot touches at rest before anything moves is how it is mounted
        # (a fixed base on its table, an arm on its platform): not a contact to report.
        self._contacts: dict[tuple[str, str], RobotContact] = {}
        self._mounted: set[tuple[str, str]] = set()
        self._record_contacts()
        self._mounted = set(self._contacts)
        self._contacts.clear()

    def _couple_fingers(self) -> tuple[int, int, float, float] | None:
        """The two jaws move as one mechanism, as on the real hand: two fingers that travel
        alike (a parallel gripper, one motor on a Panda or a WSG-50) as mirror images; a
        linkage with one driver and URDF ``<mimic>`` joints (the xArm) with the mimic that
        moves the opposite jaw rigidly tied to the driver.

        Jaws driven each by its own motor, pressing an object with the same saturated
        force, are in neutral balance: nothing centres the pair, so it drifts sideways with
        the object between, pushing it off its pose and tilting it, and never comes to rest
        (the KUKA's revolute fingers took the whole gripper timeout and left the box tilted
        11 degrees; on the xArm the driver's jaw, arriving first, pushed the box 1 cm). A
        gear constraint between the two joints keeps the closing symmetric: the object is
        centred between the jaws and they stop on it. One gear only: Bullet locks a body
        with two of them, and holds ratios of +-1 only against the motors; a hand that fits
        none of these stays as it is.

        Returns the gear's (joint a, joint b, ratio, target), ``None`` for none. The gear is
        in place only while the fingers close or open (:meth:`_tie_jaws`): a constraint
        costs every physics step (29% of an idle bartender step), and open or holding
        fingers stand still."""
        moving = [i for i in range(len(self._fingers))
                  if abs(self._finger_open[i] - self._finger_closed[i]) > 1e-9]
        pair: tuple[int, int, float, float] | None = None  # joint a, joint b, ratio, target
        if len(moving) == 2:
            a, b = moving
            travel_a = self._finger_open[a] - self._finger_closed[a]
            travel_b = self._finger_open[b] - self._finger_closed[b]
            if abs(abs(travel_a) - abs(travel_b)) <= 1e-6 * max(abs(travel_a), abs(travel_b)):
                ratio = -float(np.sign(travel_a * travel_b))
                pair = (self._fingers[a], self._fingers[b], ratio,
                        ratio * float(self._finger_open[a]) + float(self._finger_open[b]))
        elif len(moving) == 1 and self._mimics:
            driver = self._fingers[moving[0]]
            joints = self._world.robot_model.joints
            info = joints[driver]
            parent, origin = info.parent_index, np.asarray(info.parent_frame_position,
                                                           dtype=float)
            # The opposite jaw's driven joint: a mimic hanging on the same link as the
            # driver, the farthest from it (the inner knuckles sit beside their outer one).
            siblings = []
            for m in self._mimics:
                mi = joints[m.joint]
                if (m.driver == moving[0] and mi.parent_index == parent
                        and abs(abs(m.multiplier) - 1.0) < 1e-9):
                    offset = np.asarray(mi.parent_frame_position) - origin
                    siblings.append((float(np.linalg.norm(offset)), m))
            if siblings:
                far = max(siblings, key=lambda sm: sm[0])[1]
                pair = (driver, far.joint, -far.multiplier, far.offset)
        return pair

    def _tie_jaws(self, on: bool) -> None:
        """Put the jaws' gear in place (``on``) or take it away."""
        p, cid, rid = self._p, self._cid, self.robot_id
        if on and self._jaw_gear is None and self._jaw_pair is not None:
            joint_a, joint_b, ratio, target = self._jaw_pair
            gear = p.createConstraint(rid, joint_a, rid, joint_b, p.JOINT_GEAR, [0, 0, 1],
                                      [0, 0, 0], [0, 0, 0], physicsClientId=cid)
            # Bullet's gear keeps ratio * q_a + q_b at the target.
            p.changeConstraint(gear, gearRatio=ratio,
                               maxForce=self.settings.finger_coupling_force, erp=0.2,
                               relativePositionTarget=target, physicsClientId=cid)
            self._jaw_gear = int(gear)
        elif not on and self._jaw_gear is not None:
            p.removeConstraint(self._jaw_gear, physicsClientId=cid)
            self._jaw_gear = None

    # ------------------------------------------------------------------ properties

    @property
    def time(self) -> float:
        """Simulated seconds since the start."""
        return self._steps / self.physics_hz

    @property
    def names(self) -> tuple[str, ...]:
        """Configuration names (``base_x base_y base_yaw`` if mobile, then the arm joints)."""
        return self._world.names

    @property
    def world(self) -> CollisionWorld:
        """The loaded scene (for rendering and inspection; do not plan in it)."""
        return self._world

    @property
    def object_labels(self) -> tuple[str, ...]:
        """Labels of the movable objects still in the simulation."""
        return self._world.object_labels

    @property
    def world_control(self) -> SimBackend:
        """This simulation: it controls its own world (perturbations, pictures, contacts)."""
        return self

    # ------------------------------------------------------------------ skills

    def follow_trajectory(self, trajectory: Trajectory) -> _Skill:
        """Track ``trajectory`` (arm joints position controlled, base kinematic).

        Preempts a trajectory already running. Succeeds when the time is up and the
        measured joints are within ``settings.goal_tolerance`` of the end (within
        ``settings.settle_time``); fails when the tracking error exceeds
        ``settings.tracking_tolerance``, when the platform runs into an obstacle, when
        the base part starts away from the base, or for joints the robot does not have.
        """
        name = "follow_trajectory"
        if not trajectory.times:
            return _DoneSkill(self, name, SkillStatus.FAILED, "empty trajectory")
        trajectory = _on_nanosecond_grid(trajectory)
        arm_columns, arm_slots, base_columns, base_slots = [], [], [], []
        for c, joint in enumerate(trajectory.joint_names):
            slot = self._name_slot.get(joint)
            if slot is None:
                known = ", ".join(self.names)
                return _DoneSkill(self, name, SkillStatus.FAILED,
                                  f"robot has no joint {joint!r} (known: {known})")
            if slot < self._nb:
                base_columns.append(c)
                base_slots.append(slot)
            else:
                arm_columns.append(c)
                arm_slots.append(slot - self._nb)
        for c, slot in zip(base_columns, base_slots, strict=True):
            gap = trajectory.start[c] - self._base[slot]
            if slot == 2:
                gap = wrap_angle(gap)
            tolerance = self.settings.base_start_tolerance
            if abs(gap) > tolerance:
                return _DoneSkill(self, name, SkillStatus.FAILED,
                                  f"trajectory starts {abs(gap):.3f} away from the base's "
                                  f"{self.names[slot]} (tolerance {tolerance})")
        if self._motion is not None and self._motion.running:
            self._motion._finish(SkillStatus.CANCELLED, "preempted by a new trajectory")
        skill = _FollowSkill(self, trajectory, arm_columns, arm_slots, base_columns, base_slots)
        self._motion = skill
        return skill

    def close_gripper(self) -> _Skill:
        """Close the fingers; succeed holding the object between them (a fixed
        constraint to the end effector), fail when they close on nothing. An attach
        gripper (no fingers) attaches the nearest object within its reach at once."""
        if self._attaches:
            return self._attach_nearest()
        if not self._fingers:
            return _DoneSkill(self, "close_gripper", SkillStatus.FAILED, "robot has no gripper")
        if self._grasp is not None:
            return _DoneSkill(self, "close_gripper", SkillStatus.SUCCEEDED,
                              f"already holding {self._grasp.label}")
        return self._start_gripper(closing=True)

    def open_gripper(self) -> _Skill:
        """Release what is held and open the fingers (an attach gripper: detach)."""
        if self._attaches:
            label = self._grasp.label if self._grasp else None
            self._release()
            return _DoneSkill(self, "open_gripper", SkillStatus.SUCCEEDED,
                              f"released {label}" if label else "nothing attached")
        if not self._fingers:
            return _DoneSkill(self, "open_gripper", SkillStatus.FAILED, "robot has no gripper")
        self._release()
        return self._start_gripper(closing=False)

    def _start_gripper(self, closing: bool) -> _GripperSkill:
        if self._gripper is not None and self._gripper.running:
            self._gripper._finish(SkillStatus.CANCELLED, "preempted by a new gripper command")
        self._finger_target = (self._finger_closed if closing else self._finger_open).copy()
        skill = _GripperSkill(self, closing)
        self._gripper = skill
        return skill

    def _stopped(self, skill: _Skill) -> None:
        """A skill was cancelled: hold the joints it moved where they are."""
        if skill is self._motion:
            self._arm_target = self._measured_arm()
            self._arm_velocity[:] = 0.0
            self._motion = None
        elif skill is self._gripper:
            self._finger_target = self._measured_fingers()
            self._gripper = None

    # ------------------------------------------------------------------ time

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds of simulated time pass (``round(dt * physics_hz)`` steps)."""
        if dt < 0:
            raise ValueError(f"cannot advance by a negative time ({dt} s)")
        for _ in range(round(dt * self.physics_hz)):
            self.step()

    def _wait_for_wall_clock(self) -> bool:
        """Sleep while the simulation is ahead of the wall clock (times ``pace``); whether
        it is behind instead (by more than a frame)."""
        now = _wall_clock()
        if self._pace_anchor is None:
            self._pace_anchor = (now, self.time)
            return False
        wall0, sim0 = self._pace_anchor
        ahead = (self.time - sim0) / self.pace - (now - wall0)
        if ahead > 0:
            _sleep(ahead)
        elif ahead < -0.25:
            # Far behind (planning took a while): go on from here rather than race to catch up.
            self._pace_anchor = (now, self.time)
        return ahead < -1.0 / FRAME_HZ

    def step(self) -> None:
        """One physics step, with the skills updated around it."""
        t_next = (self._steps + 1) / self.physics_hz
        motion = self._motion
        if motion is not None:
            q, v = motion.sample(t_next - motion.started)
            for c, slot in zip(motion.arm_columns, motion.arm_slots, strict=True):
                self._arm_target[slot] = q[c]
                self._arm_velocity[slot] = v[c]
            for c, slot in zip(motion.base_columns, motion.base_slots, strict=True):
                self._base[slot] = q[c]
        gripping = self._gripper is not None and self._gripper.running
        if gripping != (self._jaw_gear is not None):
            self._tie_jaws(gripping)
        self._command()
        self._p.stepSimulation(physicsClientId=self._cid)
        self._steps += 1
        if self._letting_go:
            self._restore_gripper_contacts()
        self._record_contacts()
        if motion is not None:
            self._update_motion(motion)
        if self._gripper is not None:
            self._update_gripper(self._gripper)
        if self._steps % self._frame_steps == 0:
            window = self._window
            # A frame costs the window's thread tens of ms where GL is software (Xvfb): when
            # the run falls behind the wall clock, frames are dropped (not the physics), but
            # the window is never left more than STALE_FRAME_S behind.
            if window is not None and (not self._behind
                                       or self.time - window.shown_at >= STALE_FRAME_S):
                window.show(self)
            if self.pace > 0:
                self._behind = self._wait_for_wall_clock()

    def _command(self) -> None:
        p, cid, rid = self._p, self._cid, self.robot_id
        if self._mobile:
            base = (float(self._base[0]), float(self._base[1]), float(self._base[2]))
            if base != self._placed_base:  # kinematic: put it where it is commanded
                self._world.place_base(*base)
                self._placed_base = base
        n = len(self._arm)
        p.setJointMotorControlArray(
            rid, self._arm, p.POSITION_CONTROL, targetPositions=self._arm_target.tolist(),
            targetVelocities=self._arm_velocity.tolist(), forces=self._arm_force,
            positionGains=[self.settings.position_gain] * n,
            velocityGains=[self.settings.velocity_gain] * n,
            physicsClientId=cid)
        if self._fingers:
            m = len(self._fingers)
            p.setJointMotorControlArray(
                rid, self._fingers, p.POSITION_CONTROL,
                targetPositions=self._finger_target.tolist(),
                forces=[self._finger_force] * m, positionGains=[0.2] * m,
                velocityGains=[1.0] * m, physicsClientId=cid)
        if self._mimics:
            states = joint_states(p, cid, rid, self._fingers)
            drivers = [s.position for s in states]
            k = len(self._mimics)
            # Followed in position and velocity: a velocity target of 0 would brake the
            # driver through the jaws' gear (the xArm then opened at 0.1 rad/s).
            p.setJointMotorControlArray(
                rid, [mm.joint for mm in self._mimics], p.POSITION_CONTROL,
                targetPositions=[mm.value(drivers) for mm in self._mimics],
                targetVelocities=[mm.multiplier * states[mm.driver].velocity
                                  for mm in self._mimics],
                forces=[self._finger_force] * k, positionGains=[0.5] * k,
                velocityGains=[1.0] * k, physicsClientId=cid)

    def _update_motion(self, motion: _FollowSkill) -> None:
        t = self.time - motion.started
        if motion.base_columns:
            hit = self._base_collision()
            if hit is not None:
                self._add_contact("platform", False, hit, hit, self.settings.base_penetration)
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"base collides with {hit} at t={t:.2f} s")
                return
        measured = self._measured_arm()
        arm = motion.arm_slots
        if arm:
            q, _ = motion.sample(t)
            error = np.abs(measured[arm] - q[motion.arm_columns])
            worst = int(np.argmax(error))
            if error[worst] > self.settings.tracking_tolerance:
                joint = self.names[self._nb + arm[worst]]
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"tracking error {error[worst]:.3f} rad on {joint} at "
                                 f"t={t:.2f} s (tolerance {self.settings.tracking_tolerance} rad): "
                                 "blocked?")
                return
        duration = motion.duration
        if t < duration:
            motion._progress(t / duration if duration > 0 else 1.0)
            return
        if arm:
            error = np.abs(measured[arm] - motion.end[motion.arm_columns])
            worst = int(np.argmax(error))
            if error[worst] > self.settings.goal_tolerance:
                if t - duration < self.settings.settle_time:
                    motion._progress(1.0)
                    return
                joint = self.names[self._nb + arm[worst]]
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"did not settle at the goal: error {error[worst]:.3f} rad on "
                                 f"{joint} after {self.settings.settle_time} s")
                return
        self._end_motion(motion, SkillStatus.SUCCEEDED, "", progress=1.0)

    def _base_collision(self) -> str | None:
        """The obstacle the (kinematic, static) platform penetrates, if any: Bullet does
        not collide two static bodies, so this asks for closest points."""
        platform = self._world.platform
        if platform is None:
            return None
        p, cid = self._p, self._cid
        skip = {self.robot_id, platform, *(self._world.object_body(o)
                                           for o in self._world.object_labels)}
        depth = -self.settings.base_penetration
        for body, name in self._world.body_names().items():
            if body in skip:
                continue
            if any(c.distance < depth for c in closest_points(p, cid, platform, body, 0.0)):
                return name
        return None

    # ------------------------------------------------------------------ contacts

    def take_contacts(self) -> list[RobotContact]:
        """Every contact of the robot (links, platform) or of the object it holds with
        another body since the last call, one per pair with its deepest penetration.
        The held object touching the robot that holds it is not reported."""
        out = list(self._contacts.values())
        self._contacts.clear()
        return out

    def _record_contacts(self) -> None:
        p, cid, rid = self._p, self._cid, self.robot_id
        held = self._grasp.body if self._grasp is not None else None
        points = contact_points(p, cid, bodyA=rid)
        if held is not None:
            points += contact_points(p, cid, bodyA=held)
        if not points:
            return
        names = self._world.body_names()
        threshold = -self.settings.contact_depth
        for c in points:
            if c.distance > threshold or (c.body_b in (rid, held) and c.body_a in (rid, held)):
                continue
            a_held = c.body_a == held
            part = self._grasp.label if a_held and self._grasp else self._world.link_name(
                rid, c.link_a) or "base"
            other_body = names.get(c.body_b, str(c.body_b))
            link = self._world.link_name(c.body_b, c.link_b) if c.body_b == rid else None
            other = f"{other_body}:{link}" if link else other_body
            self._add_contact(part, a_held, other, other_body, -float(c.distance),
                              resting=a_held and float(c.normal_on_b[2]) > 0.7)

    def _add_contact(self, part: str, held: bool, other: str, other_body: str, depth: float,
                     resting: bool = False) -> None:
        key = (part, other)
        if key in self._mounted:
            return
        seen = self._contacts.get(key)
        if seen is None:
            self._contacts[key] = RobotContact(self.time, part, held, other, other_body,
                                               depth, resting)
        elif depth > seen.depth:
            self._contacts[key] = RobotContact(seen.time, part, held, other, other_body,
                                               depth, seen.resting and resting)

    def _end_motion(self, motion: _FollowSkill, status: SkillStatus, message: str,
                    progress: float | None = None) -> None:
        motion._finish(status, message, progress)
        if status is SkillStatus.FAILED:
            self._arm_target = self._measured_arm()  # stop where it is
        self._arm_velocity[:] = 0.0
        self._motion = None

    def _update_gripper(self, skill: _GripperSkill) -> None:
        p, cid, rid = self._p, self._cid, self.robot_id
        states = joint_states(p, cid, rid, self._fingers)
        pos = np.array([s.position for s in states])
        vel = np.array([s.velocity for s in states])
        elapsed = self.time - skill.started
        target = self._finger_closed if skill.closing else self._finger_open
        span = np.abs(self._finger_open - self._finger_closed).max() or 1.0
        skill._progress(1.0 - float(np.abs(pos - target).max()) / span)
        reached = bool(np.all(np.abs(pos - target) < 1e-3))
        skill.still_steps = skill.still_steps + 1 if np.all(np.abs(vel) < 2e-3) else 0
        stopped = elapsed > 0.05 and skill.still_steps >= round(0.03 * self.physics_hz)
        timeout = elapsed >= self.settings.gripper_timeout
        if not skill.closing:
            if reached:
                skill._finish(SkillStatus.SUCCEEDED, "", 1.0)
                self._gripper = None
            elif timeout or stopped:
                skill._finish(SkillStatus.FAILED,
                              f"fingers did not open (stuck at {pos.round(4).tolist()} m)")
                self._gripper = None
            return
        if not (reached or stopped or timeout):
            return
        self._gripper = None
        if reached:  # fully closed: whatever touches the fingers is not between them
            skill._finish(SkillStatus.FAILED, "closed on nothing")
            return
        label = self._object_between_fingers()
        if label is None:
            skill._finish(SkillStatus.FAILED, f"fingers stopped at {pos.round(4).tolist()} m "
                                              "with no object between them")
            return
        self._attach(label)
        skill._finish(SkillStatus.SUCCEEDED, f"holding {label}", 1.0)

    def _object_between_fingers(self) -> str | None:
        """The object that finger links press from opposite sides: within ``grasp_gap``
        of two finger links (the links the gripper joints and their mimics move, any
        number per side) whose contact normals point against each other."""
        p, cid, rid, w = self._p, self._cid, self.robot_id, self._world
        for label in w.object_labels:
            body = w.object_body(label)
            normals: list[tuple[int, np.ndarray]] = []
            for f in self._finger_links:
                for c in closest_points(p, cid, rid, body, self.settings.grasp_gap,
                                        linkIndexA=f):
                    normals.append((f, np.asarray(c.normal_on_b, dtype=float)))
            if any(fa != fb and float(na @ nb) < -0.5
                   for i, (fa, na) in enumerate(normals) for fb, nb in normals[i + 1:]):
                return label
        return None

    def _attach_nearest(self) -> _Skill:
        """Attach gripper: fix the object nearest the robot, if within reach, to the end
        effector, raised by the gripper's ``lift`` so that it is carried, not dragged."""
        name = "close_gripper"
        if self._grasp is not None:
            return _DoneSkill(self, name, SkillStatus.SUCCEEDED,
                              f"already holding {self._grasp.label}")
        gripper = self._world.spec.gripper
        assert gripper is not None
        gaps = sorted((self._world.object_distance(label, limit=1.0), label)
                      for label in self._world.object_labels)
        if not gaps or gaps[0][0] > gripper.reach:
            nearest = (f"; nearest {gaps[0][1]} at {gaps[0][0]:.3f} m" if gaps else "")
            return _DoneSkill(self, name, SkillStatus.FAILED,
                              f"no object within the attach gripper's reach "
                              f"{gripper.reach:g} m{nearest}")
        label = gaps[0][1]
        self._attach(label, lift=gripper.lift)
        return _DoneSkill(self, name, SkillStatus.SUCCEEDED, f"holding {label}")

    def _attach(self, label: str, lift: float = 0.0) -> None:
        p, cid, rid = self._p, self._cid, self.robot_id
        body = self._world.object_body(label)
        if self._ee_link == -1:  # the root link (a base-only robot): its inertial frame
            link_com = Pose(*p.getBasePositionAndOrientation(rid, physicsClientId=cid))
        else:
            s = link_state(p, cid, rid, self._ee_link)
            link_com = Pose(s.com_position, s.com_orientation)
        obj_com = Pose(*p.getBasePositionAndOrientation(body, physicsClientId=cid))
        obj_com = Pose((0.0, 0.0, lift), (0.0, 0.0, 0.0, 1.0)) @ obj_com
        rel = link_com.inverse() @ obj_com
        constraint = p.createConstraint(
            rid, self._ee_link, body, -1, p.JOINT_FIXED, [0, 0, 0], list(rel.position),
            [0, 0, 0], list(rel.quaternion), [0, 0, 0, 1], physicsClientId=cid)
        p.changeConstraint(constraint, maxForce=self.settings.grasp_max_force, physicsClientId=cid)
        # The constraint carries the object; finger contacts would only fight it. The
        # fingers stay where they stopped, around the object.
        self._set_gripper_contacts(body, enabled=False)
        self._letting_go.discard(body)
        self._finger_target = self._measured_fingers()
        self._grasp = _Grasp(label, body, int(constraint))

    def _set_gripper_contacts(self, body: int, enabled: bool) -> None:
        p, cid = self._p, self._cid
        platform = self._world.platform
        if self._attaches and platform is not None:
            # what a base-only robot carries may rest against its platform (as planned)
            for link in range(-1, p.getNumJoints(platform, physicsClientId=cid)):
                p.setCollisionFilterPair(platform, body, link, -1, int(enabled),
                                         physicsClientId=cid)
        for link in self._gripper_links:
            p.setCollisionFilterPair(self.robot_id, body, link, -1, int(enabled),
                                     physicsClientId=cid)

    def _release(self) -> None:
        """Let go of the held object. Its contacts with the gripper come back only once no
        gripper link overlaps it any more (:meth:`_restore_gripper_contacts`): the fingers
        that held it sit a little inside it (their contacts were off while it was held), and
        switching those contacts on at once kicked it out from between them (the xArm's box
        jumped 2 cm and stood tilted 18 degrees against the fingers)."""
        if self._grasp is not None:
            self._p.removeConstraint(self._grasp.constraint, physicsClientId=self._cid)
            self._letting_go.add(self._grasp.body)
            self._grasp = None

    def _restore_gripper_contacts(self) -> None:
        p, cid, rid = self._p, self._cid, self.robot_id
        for body in sorted(self._letting_go):
            platform = self._world.platform
            if not any(closest_points(p, cid, rid, body, 0.0, linkIndexA=link)
                       for link in self._gripper_links) and not (
                    self._attaches and platform is not None
                    and closest_points(p, cid, platform, body, 0.0)):
                self._set_gripper_contacts(body, enabled=True)
                self._letting_go.discard(body)

    # ------------------------------------------------------------------ measurements

    def _measured_arm(self) -> np.ndarray:
        if not self._arm:  # a base-only robot (pybullet answers None for no joints)
            return np.zeros(0)
        q = np.array(joint_positions(self._p, self._cid, self.robot_id, self._arm))
        # Bullet's joint limits are soft: a joint driven to its limit overshoots it by a
        # hair, and a plan would then start "outside the limits". A real joint stops at its
        # hard stop: report values within LIMIT_SLACK of a limit as at the limit.
        lo, hi = self._world.lower[self._nb:], self._world.upper[self._nb:]
        near = (q >= lo - LIMIT_SLACK) & (q <= hi + LIMIT_SLACK)
        return np.where(near, np.clip(q, lo, hi), q)

    def _measured_fingers(self) -> np.ndarray:
        if not self._fingers:  # no finger joints (an attach gripper, or none)
            return np.zeros(0)
        return np.array(joint_positions(self._p, self._cid, self.robot_id, self._fingers))

    def configuration(self) -> np.ndarray:
        """Measured configuration: base pose (if mobile, as placed; yaw in (-pi, pi])
        then arm joints."""
        base = self._base.copy()
        if self._mobile:
            base[2] = wrap_angle(base[2])
        return np.concatenate([base, self._measured_arm()])

    def gripper_opening(self) -> np.ndarray:
        """Measured finger joint positions (m)."""
        return self._measured_fingers()

    def held_object(self) -> str | None:
        """Label of the object held by the grasp constraint, or ``None``."""
        return self._grasp.label if self._grasp else None

    def object_pose(self, label: str) -> Pose:
        """Ground-truth pose of object ``label`` (KeyError if there is none, or removed)."""
        if label in self._removed:
            raise KeyError(f"object {label!r} was removed")
        return self._world.object_pose(label)

    def base_pose(self) -> tuple[float, float, float] | None:
        """(x, y, yaw) of the base frame, or ``None`` for a fixed robot."""
        if not self._mobile:
            return None
        x, y, yaw = self.configuration()[:3]
        return (float(x), float(y), float(yaw))

    def end_effector_pose(self) -> Pose:
        """World pose of the end-effector link (measured)."""
        return self._world.link_frame(self._ee_link)

    # ------------------------------------------------------------------ perturbations

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Teleport object ``label`` to ``pose`` at rest (released first if held)."""
        body = self._world.object_body(label)
        if self._grasp is not None and self._grasp.label == label:
            self._release()
        self._world.set_body_pose(body, pose)
        self._p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self._cid)

    def remove_object(self, label: str) -> None:
        """Take object ``label`` out of the simulation (released first if held)."""
        body = self._world.object_body(label)
        if self._grasp is not None and self._grasp.label == label:
            self._release()
        self._letting_go.discard(body)
        self._world.remove_object(label)
        self._removed.add(label)
        if self._window is not None:
            self._window.remove_object(label)

    def drop_held(self) -> str | None:
        """Let go of the held object (the constraint goes, the fingers open, it falls);
        returns its label, ``None`` when nothing was held."""
        if self._grasp is None:
            return None
        label = self._grasp.label
        self._release()
        if self._gripper is not None and self._gripper.running:
            self._gripper._finish(SkillStatus.CANCELLED, "object dropped")
            self._gripper = None
        self._finger_target = self._finger_open.copy()
        return label

    def add_obstacle(self, name: str, box_size: Sequence[float], pose: Pose,
                     rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> None:
        """A static box obstacle (full extents ``box_size``) centred at ``pose``."""
        if name in self._extra_obstacles or name in self._world.body_names().values():
            raise ValueError(f"there is already a body called {name!r}")
        if len(box_size) != 3 or min(box_size) <= 0:
            raise ValueError(f"box_size needs three positive values, got {list(box_size)}")
        self._extra_obstacles[name] = self._world.add_box(name, box_size, pose, rgba)
        if self._window is not None:
            self._window.add_static_box(name, box_size, pose, rgba)

    # ------------------------------------------------------------------ pictures, end

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480,
                 camera: Camera | None = None) -> Path:
        """Write a PNG of the simulation as it stands (TinyRenderer, offscreen); the
        camera is the scene's unless given. Returns the path."""
        from PIL import Image

        from tampbt.geometry.render import render_image

        cam = camera or self.scene.camera
        image = render_image(self._world, width, height, yaw=cam.yaw, pitch=cam.pitch,
                             distance=cam.distance, target=cam.target)
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image).save(out)
        return out

    def close(self) -> None:
        """Disconnect the physics client."""
        window = getattr(self, "_window", None)
        if window is not None:
            window.close()
            self._window = None
        world = getattr(self, "_world", None)
        if world is not None:
            world.close()

    def __enter__(self) -> SimBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


__all__ = ["GUI_SIZE", "SimBackend", "SimSettings", "require_display"]
