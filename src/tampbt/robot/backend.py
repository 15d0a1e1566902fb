"""What the executor needs from a robot: asynchronous skills, time, and perception.

A skill is started and returns a :class:`SkillHandle` at once; the executor polls it on
every tick and may cancel it (a behavior tree halting the node). Time passes only through
:meth:`RobotBackend.advance`: a simulation steps its physics there, a real robot waits.
This keeps ticking free of sleeps and busy-waits, and makes simulated runs deterministic.

:class:`Perception` reports what a perception system would: where the objects are (a
removed object is simply absent), what the gripper holds, and where the base stands.
The symbolic state is derived from this by the TAMP problem's predicate mapping
(:meth:`tampbt.tamp.problem.TampProblem.symbolic_state`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory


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
    reason (e.g. "tracking error 0.12 rad on panda_joint2", "nothing between the fingers")."""

    @property
    def time(self) -> float:
        """Seconds since the start (simulated or wall clock)."""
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

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass (simulation: step physics; real robot: wait)."""
        ...

    def close(self) -> None:
        """Release resources."""
        ...


@dataclass(frozen=True)
class RobotContact:
    """The robot, or the object it holds, touching another body, as a simulator saw it
    during one window of time (reported by :meth:`SimBackend.take_contacts`)."""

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
