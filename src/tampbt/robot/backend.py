"""What the executor needs from a robot: asynchronous skills, time, and perception.

A skill is started and returns a :class:`SkillHandle` at once; the executor polls it on
every tick and may cancel it (a behavior tree halting the node). Time passes only through
:meth:`RobotBackend.advance`: a simulation steps its physics there, a real robot waits.
This keeps ticking free of sleeps and busy-waits, and makes simulated runs deterministic.
What only a simulated world allows (perturbations, pictures, contacts) is the separate
:class:`WorldControl` (``backend.world_control``, ``None`` on a real robot).

:class:`Perception` reports what a perception system would: where the objects are (a
removed object is simply absent), what the gripper holds, and where the base stands.
The symbolic state is derived from this by the TAMP problem's predicate mapping
(:meth:`tampbt.tamp.problem.TampProblem.symbolic_state`).
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from tampbt.errors import ExecutionError
from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory


def nanoseconds(t: float) -> tuple[int, int]:
    """``t`` seconds as ROS carries a time: whole seconds and nanoseconds (rounded)."""
    secs, nsecs = divmod(round(t * 1e9), 1_000_000_000)
    return int(secs), int(nsecs)


def nanosecond_time(t: float) -> float:
    """``t`` rounded to whole nanoseconds, as ROS's ``to_sec()`` gives it back. Every
    backend takes trajectory times this way, so that a trajectory runs the same in the
    simulation in process and through ``tampbt sim-server``."""
    secs, nsecs = nanoseconds(t)
    return float(secs) + float(nsecs) / 1e9


class RobotLost(ExecutionError):
    """The robot (or the server of its skills, state or perception) stopped answering:
    the run cannot go on, and ends as a failure with this reason."""


class SkillStatus(enum.Enum):
    """Where a skill stands."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


@dataclass(frozen=True)
class SkillState:
    """A skill's status, its progress in [0, 1], and why it failed (when it did)."""

    status: SkillStatus
    progress: float = 0.0
    message: str = ""


class SkillHandle(Protocol):
    """A running skill."""

    def state(self) -> SkillState:
        """The skill's current state (cheap; called every tick)."""
        ...

    def cancel(self) -> None:
        """Stop the skill (the robot stops where it is). Idempotent."""
        ...


class RobotBackend(Protocol):
    """Skills of one robot: follow a joint trajectory (arm and/or base), open/close the
    gripper. Each is asynchronous, reports progress, can be cancelled, and fails with a
    reason (e.g. "tracking error 0.12 rad on panda_joint2", "nothing between the fingers").

    Besides the skills: the robot's measured state (joints, base, end effector, what it
    holds) and the objects its perception reports (``object_labels``/``object_pose``).
    This is everything the executor, the nodes and perception use; what a *simulated*
    world can do besides (perturbations, pictures, contacts) is :class:`WorldControl`.
    """

    @property
    def time(self) -> float:
        """Seconds since the start (simulated or wall clock)."""
        ...

    @property
    def names(self) -> tuple[str, ...]:
        """Configuration names: ``base_x base_y base_yaw`` if mobile, then the arm joints
        (the order of :meth:`configuration`)."""
        ...

    @property
    def object_labels(self) -> tuple[str, ...]:
        """Labels of the movable objects perceived now (a removed one is absent)."""
        ...

    @property
    def world_control(self) -> WorldControl | None:
        """Control of the simulated world this backend drives, ``None`` for a real robot."""
        ...

    def follow_trajectory(self, trajectory: Trajectory) -> SkillHandle:
        """Track ``trajectory`` (its joint names select the arm joints and/or base_x,
        base_y, base_yaw). Fails when the robot deviates beyond the tracking tolerance."""
        ...

    def close_gripper(self) -> SkillHandle:
        """Close the gripper; succeeds holding whatever is between the fingers, fails when
        it closed on nothing."""
        ...

    def open_gripper(self) -> SkillHandle:
        """Open the gripper, releasing what it holds."""
        ...

    def configuration(self) -> np.ndarray:
        """The measured configuration (base_x, base_y, base_yaw if mobile, then joints)."""
        ...

    def gripper_opening(self) -> np.ndarray:
        """Measured finger joint positions (m)."""
        ...

    def base_pose(self) -> tuple[float, float, float] | None:
        """(x, y, yaw) of the base, or ``None`` for a fixed robot."""
        ...

    def end_effector_pose(self) -> Pose:
        """World pose of the end-effector link (measured)."""
        ...

    def held_object(self) -> str | None:
        """Label of the object in the gripper, or ``None``."""
        ...

    def object_pose(self, label: str) -> Pose:
        """Pose of object ``label`` (KeyError when it is not perceived)."""
        ...

    def object_twist(self, label: str) -> tuple[np.ndarray, np.ndarray] | None:
        """Linear (m/s) and angular (rad/s) velocity of object ``label`` in the world
        frame, or ``None`` when the backend does not measure it (then rest is judged by
        the poses over time). KeyError when it is not perceived."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass (simulation: step physics; real robot: wait)."""
        ...

    def close(self) -> None:
        """Release resources."""
        ...


class WorldControl(Protocol):
    """What perturbations, pictures and the safety monitor do to a *simulated* world.

    :class:`~tampbt.robot.sim.SimBackend` implements it, and so does the ROS backend
    when the simulation server it talks to offers its world services; a backend of a
    real robot does not (perturbations then are a usage error, pictures are skipped and
    no contacts are reported). :attr:`RobotBackend.world_control` says which.
    """

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Teleport object ``label`` to ``pose`` at rest (released first if held)."""
        ...

    def remove_object(self, label: str) -> None:
        """Take object ``label`` out of the world (released first if held)."""
        ...

    def drop_held(self) -> str | None:
        """Let go of the held object; its label, or ``None`` when nothing was held."""
        ...

    def add_obstacle(self, name: str, box_size: Sequence[float], pose: Pose,
                     rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> None:
        """A static box obstacle (full extents ``box_size``) centred at ``pose``."""
        ...

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480) -> Path:
        """Write a PNG picture of the world as it stands; returns the path."""
        ...

    def take_contacts(self) -> list[RobotContact]:
        """The robot's (and its held object's) contacts since the last call."""
        ...


@dataclass(frozen=True)
class RobotContact:
    """The robot, or the object it holds, touching another body, as a simulator saw it
    during one window of time (reported by :meth:`WorldControl.take_contacts`)."""

    time: float  # first physics step of the window with this contact (simulated s)
    robot_part: str  # robot link name, "platform" for a mobile base, or the held object
    held: bool  # robot_part is the held object
    other: str  # the other body's name (an object's label), with ":link" for a robot link
    other_body: str  # the other body's name only
    depth: float  # deepest penetration seen (m)
    resting: bool  # the held object rests on ``other`` (contact normal pointing up)

    def to_json(self) -> dict[str, object]:
        return {"t": round(self.time, 3), "robot": self.robot_part, "held": self.held,
                "other": self.other, "depth_mm": round(self.depth * 1000, 2)}


@dataclass(frozen=True)
class Observation:
    """One perception snapshot."""

    object_poses: dict[str, Pose]  # scene label -> pose; absent = not seen
    held: str | None
    base: tuple[float, float, float] | None
    configuration: np.ndarray


class Perception(Protocol):
    """What the robot perceives of the world."""

    def observe(self) -> Observation:
        """A snapshot of object poses, the held object, the base pose and the joints."""
        ...
