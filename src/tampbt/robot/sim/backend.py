"""The simulation backend: the clock, the physics step and the motor commands, composing
the parts of the package (docs/robot.md, "Inside the simulation backend")."""

from __future__ import annotations

import contextlib
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from tampbt.geometry.pose import Pose, wrap_angle
from tampbt.geometry.scene import Camera, Scene
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import RobotContact
from tampbt.robot.sim.contacts import ContactMonitor
from tampbt.robot.sim.grasp import Hand
from tampbt.robot.sim.physics import Physics, PhysicsBodies
from tampbt.robot.sim.settings import LIMIT_SLACK, SimSettings
from tampbt.robot.sim.skills import ArmCommand, SimSkill, Skills
from tampbt.robot.sim.window import (
    FRAME_HZ,
    STALE_FRAME_S,
    SimFrame,
    SimWindow,
    require_display,
)
from tampbt.robot.sim.world_control import SimWorldControl


def _pacing_clock() -> tuple[Callable[[], float], Callable[[float], None]]:
    """The wall clock and the sleep of the pacing: the package's ``_wall_clock`` and
    ``_sleep``, looked up at each use so that a test can run the pacing on its clock."""
    package = sys.modules[__package__ or "tampbt.robot.sim"]
    return package._wall_clock, package._sleep


class SimBackend:
    """The scene's (first) robot in a pybullet simulation; see the package docstring.

    ``physics_hz`` is the physics rate; :meth:`advance` steps ``round(dt * physics_hz)``
    times. ``seed`` seeds :attr:`rng`, the generator for anything random done to this
    simulation (perturbations); the physics itself is deterministic. ``settings`` tunes
    tolerances, gains and forces.

    ``gui=True`` shows the simulation in pybullet's window, updated 30 times per simulated
    second (an X display is needed on Linux, else :class:`~tampbt.errors.UsageError`); the
    physics is the same as without. ``pace`` is how many simulated seconds pass per
    wall-clock second (:meth:`step` sleeps at each frame while the simulation runs ahead);
    0 is as fast as possible. It defaults to 1 (real time) with ``gui`` and to 0 without.

    Not thread safe: one call at a time (the executor's thread; the sim-server serialises
    its ROS callbacks with a lock).
    """

    def __init__(self, scene: Scene, *, seed: int = 0, physics_hz: float = 240,
                 gui: bool = False, pace: float | None = None,
                 settings: SimSettings | None = None) -> None:
        # What is built is closed in reverse order, by close(), whether __init__ got to
        # the end or not.
        self._resources = contextlib.ExitStack()
        self._window: SimWindow | None = None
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
        self._behind = False  # the last frame found the simulation behind the wall clock
        self.rng = np.random.default_rng(seed)
        if gui:
            require_display()  # before anything: without one pybullet ends the process
        try:
            self._world = CollisionWorld(scene, bodies=PhysicsBodies())
            self._resources.callback(self._world.close)
            self._steps = 0
            self._setup()
            if gui:
                self._window = SimWindow(scene, self.frame())
                self._resources.callback(self._close_window)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ set-up

    def _setup(self) -> None:
        w, rid = self._world, self._world.robot_id
        self._physics = physics = Physics(w)
        physics.configure(self.physics_hz)
        self._ground = physics.add_ground()
        self.robot_id = rid
        self._mobile = w.spec.mobile_base is not None
        nb = 3 if self._mobile else 0
        self._arm_joints = list(w.arm_joint_indices)
        self._arm_force = [f or 100.0 for f in w.robot_model.max_force]
        self._lower, self._upper = w.lower[nb:], w.upper[nb:]
        self._shown_joints = w.moving_joint_indices  # what a frame reports
        for j in w.link_indices(rid):
            # No default velocity motors fighting ours; no joint damping from the URDF.
            physics.change_dynamics(rid, j, linearDamping=0, angularDamping=0, jointDamping=0)
        self._hand = hand = Hand(w, physics, self.settings)
        hand.set_finger_friction()
        for label in w.object_labels:
            physics.change_dynamics(w.object_body(label), -1,
                                    lateralFriction=self.settings.object_friction,
                                    spinningFriction=0.001, rollingFriction=0.0001,
                                    restitution=0.0)
        home = w.home
        self._command_state = ArmCommand(arm_target=np.array(home[nb:], dtype=float),
                                         arm_velocity=np.zeros(len(self._arm_joints)),
                                         base=np.array(home[:nb], dtype=float))
        self._placed_base: tuple[float, float, float] | None = None
        self._contacts = ContactMonitor(w, hand, self.settings, self._now)
        self._skills = Skills(w, hand, self._contacts, self._command_state, self.settings,
                              self.physics_hz, self._now, self._measured_arm)
        self._control = SimWorldControl(self)
        # Let the objects settle on their supports before time starts.
        for _ in range(round(self.settings.initial_settle_time * self.physics_hz)):
            self._command()
            physics.step()
        self._contacts.mount()

    def _close_window(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    # ------------------------------------------------------------------ properties

    @property
    def time(self) -> float:
        """Simulated seconds since the start."""
        return self._steps / self.physics_hz

    def _now(self) -> float:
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
    def world_control(self) -> SimWorldControl:
        """The control of this simulation's world (perturbations, pictures, contacts)."""
        return self._control

    # The parts, for the world control (and tests): read them, do not keep them.

    @property
    def hand(self) -> Hand:
        """The fingers, the jaws' gear and the grasp."""
        return self._hand

    @property
    def skills(self) -> Skills:
        """The running skills."""
        return self._skills

    @property
    def contacts(self) -> ContactMonitor:
        """The contact monitor."""
        return self._contacts

    @property
    def window(self) -> SimWindow | None:
        """pybullet's window on the simulation (``gui=True``), else ``None``."""
        return self._window

    # ------------------------------------------------------------------ skills

    def follow_trajectory(self, trajectory: Trajectory) -> SimSkill:
        """Track ``trajectory`` (arm joints position controlled, base kinematic).

        Preempts a trajectory already running. Succeeds when the time is up and the
        measured joints are within ``settings.goal_tolerance`` of the end (within
        ``settings.settle_time``); fails when the tracking error exceeds
        ``settings.tracking_tolerance``, when the platform runs into an obstacle, when
        the base part starts away from the base, or for joints the robot does not have.
        """
        return self._skills.follow(trajectory)

    def close_gripper(self) -> SimSkill:
        """Close the fingers; succeed holding the object between them (a fixed
        constraint to the end effector), fail when they close on nothing. An attach
        gripper (no fingers) attaches the nearest object within its reach at once."""
        return self._skills.close_gripper()

    def open_gripper(self) -> SimSkill:
        """Release what is held and open the fingers (an attach gripper: detach)."""
        return self._skills.open_gripper()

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
        wall_clock, sleep = _pacing_clock()
        now = wall_clock()
        if self._pace_anchor is None:
            self._pace_anchor = (now, self.time)
            return False
        wall0, sim0 = self._pace_anchor
        ahead = (self.time - sim0) / self.pace - (now - wall0)
        if ahead > 0:
            sleep(ahead)
        elif ahead < -0.25:
            # Far behind (planning took a while): go on from here rather than race to catch up.
            self._pace_anchor = (now, self.time)
        return ahead < -1.0 / FRAME_HZ

    def step(self) -> None:
        """One physics step, with the skills updated around it."""
        skills, hand = self._skills, self._hand
        skills.track((self._steps + 1) / self.physics_hz)
        gripping = skills.gripping
        if gripping != hand.jaws_tied:
            hand.tie_jaws(gripping)
        self._command()
        self._physics.step()
        self._steps += 1
        hand.restore_contacts()
        self._contacts.record()
        skills.update()
        if self._steps % self._frame_steps == 0:
            window = self._window
            # A frame costs the window's thread tens of ms where GL is software (Xvfb): when
            # the run falls behind the wall clock, frames are dropped (not the physics), but
            # the window is never left more than STALE_FRAME_S behind.
            if window is not None and (not self._behind
                                       or self.time - window.shown_at >= STALE_FRAME_S):
                window.show(self.frame())
            if self.pace > 0:
                self._behind = self._wait_for_wall_clock()

    def _command(self) -> None:
        """The motor targets (and the kinematic base's pose) for the next physics step."""
        command = self._command_state
        if self._mobile:
            b = command.base
            base = (float(b[0]), float(b[1]), float(b[2]))
            if base != self._placed_base:  # kinematic: put it where it is commanded
                self._world.place_base(*base)
                self._placed_base = base
        n = len(self._arm_joints)
        self._physics.position_control(
            self.robot_id, self._arm_joints, command.arm_target.tolist(),
            forces=self._arm_force, position_gains=[self.settings.position_gain] * n,
            velocity_gains=[self.settings.velocity_gain] * n,
            velocities=command.arm_velocity.tolist())
        self._hand.command()

    # ------------------------------------------------------------------ measurements

    def _measured_arm(self) -> np.ndarray:
        if not self._arm_joints:  # a base-only robot (pybullet answers None for no joints)
            return np.zeros(0)
        q = np.array(self._world.joint_positions(self._arm_joints))
        # Bullet's joint limits are soft: a joint driven to its limit overshoots it by a
        # hair, and a plan would then start "outside the limits". A real joint stops at its
        # hard stop: report values within LIMIT_SLACK of a limit as at the limit.
        lo, hi = self._lower, self._upper
        near = (q >= lo - LIMIT_SLACK) & (q <= hi + LIMIT_SLACK)
        return np.where(near, np.clip(q, lo, hi), q)

    def configuration(self) -> np.ndarray:
        """Measured configuration: base pose (if mobile, as placed; yaw in (-pi, pi])
        then arm joints."""
        base = self._command_state.base.copy()
        if self._mobile:
            base[2] = wrap_angle(base[2])
        return np.concatenate([base, self._measured_arm()])

    def gripper_opening(self) -> np.ndarray:
        """Measured finger joint positions (m)."""
        return self._hand.measured()

    def held_object(self) -> str | None:
        """Label of the object held by the grasp constraint, or ``None``."""
        grasp = self._hand.grasp
        return grasp.label if grasp else None

    def object_pose(self, label: str) -> Pose:
        """Ground-truth pose of object ``label`` (KeyError if there is none, or removed)."""
        if self._control.was_removed(label):
            raise KeyError(f"object {label!r} was removed")
        return self._world.object_pose(label)

    def object_twist(self, label: str) -> tuple[np.ndarray, np.ndarray]:
        """Ground-truth linear (m/s) and angular (rad/s) velocity of object ``label`` (its
        centre of mass; KeyError as :meth:`object_pose`)."""
        if self._control.was_removed(label):
            raise KeyError(f"object {label!r} was removed")
        linear, angular = self._physics.velocity(self._world.object_body(label))
        return np.asarray(linear, dtype=float), np.asarray(angular, dtype=float)

    def base_pose(self) -> tuple[float, float, float] | None:
        """(x, y, yaw) of the base frame, or ``None`` for a fixed robot."""
        if not self._mobile:
            return None
        x, y, yaw = self.configuration()[:3]
        return (float(x), float(y), float(yaw))

    def end_effector_pose(self) -> Pose:
        """World pose of the end-effector link (measured)."""
        return self._world.link_frame(self._hand.ee_link)

    def frame(self) -> SimFrame:
        """The simulation as it stands, for a picture of it (pybullet's window)."""
        world = self._world
        return SimFrame(
            time=self.time, base=self._placed_base,
            joints=tuple(float(v) for v in world.joint_positions(self._shown_joints)),
            object_poses={label: world.object_pose(label) for label in world.object_labels})

    # ------------------------------------------------------------------ world control
    # The world control's methods, here too: callers that hold the simulation itself
    # (tampbt sim-server, tests) keep calling them on it.

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """:meth:`SimWorldControl.set_object_pose`."""
        self._control.set_object_pose(label, pose)

    def remove_object(self, label: str) -> None:
        """:meth:`SimWorldControl.remove_object`."""
        self._control.remove_object(label)

    def drop_held(self) -> str | None:
        """:meth:`SimWorldControl.drop_held`."""
        return self._control.drop_held()

    def add_obstacle(self, name: str, box_size: Sequence[float], pose: Pose,
                     rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> None:
        """:meth:`SimWorldControl.add_obstacle`."""
        self._control.add_obstacle(name, box_size, pose, rgba)

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480,
                 camera: Camera | None = None) -> Path:
        """:meth:`SimWorldControl.snapshot`."""
        return self._control.snapshot(path, width, height, camera)

    def take_contacts(self) -> list[RobotContact]:
        """:meth:`SimWorldControl.take_contacts`."""
        return self._control.take_contacts()

    # ------------------------------------------------------------------ end

    def close(self) -> None:
        """Close the window, if any, and disconnect the physics client. Safe to call
        twice, and after a failed ``__init__`` (it closes what was built)."""
        self._resources.close()

    def __enter__(self) -> SimBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


__all__ = ["SimBackend"]
