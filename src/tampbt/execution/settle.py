"""The goal is verified in a world at rest: every object still, upright, where it was put.

When the tree has ended, the run loop lets simulated time pass (the robot stands still)
until every object that is not held has been at rest for :data:`REST_TIME_S`, or
:data:`SETTLE_TIMEOUT_S` has passed (then an object still moving is a failure with the
reason). At rest means a linear speed below :data:`REST_LINEAR_M_S` and an angular speed
below :data:`REST_ANGULAR_RAD_S`, as the backend measures them
(:meth:`~tampbt.robot.backend.RobotBackend.object_twist`); a backend that measures no
twists (ROS) is judged by the poses, differentiated over one tick. Then each object must
be upright: its tilt from the orientation it had when the run started (the angle between
where "up" was in its frame and where it is now; turning about the vertical is not a
tilt) at most its ``upright_tolerance`` (scene.xml, default
:data:`~tampbt.geometry.scene_model.UPRIGHT_TOLERANCE_DEG`; ``upright="false"``: any way),
and an object the plan released must not have slid more than :data:`DRIFT_M` (horizontal)
from where it was when the gripper let it go. Docs: docs/execution.md, "The world at rest".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Scene
from tampbt.robot.backend import RobotBackend

REST_LINEAR_M_S = 0.01
"""An object moving slower than this (m/s) is at rest (a can tipping over moves ~0.5 m/s;
resting contact jitters ~1e-4 m/s)."""
REST_ANGULAR_RAD_S = 0.1
"""... and turning slower than this (rad/s)."""
REST_TIME_S = 0.5
"""... for this long (simulated s) in a row, every object at once."""
SETTLE_TIMEOUT_S = 5.0
"""An object still moving this long (simulated s) after the tree ended is a failure."""
DRIFT_M = 0.02
"""A released object found farther than this (m, horizontally) from where the gripper let
it go has slid away: a failure (the same distance that counts as a change of the world)."""

_UP = np.array([0.0, 0.0, 1.0])


def tilt_deg(start: Pose, now: Pose) -> float:
    """How far (degrees) ``now`` is tilted from ``start``: the angle between the world's
    vertical seen in the object's frame at ``start`` and at ``now`` (yaw is free)."""
    up_then = start.matrix()[:3, :3].T @ _UP
    up_now = now.matrix()[:3, :3].T @ _UP
    return math.degrees(math.acos(float(np.clip(up_then @ up_now, -1.0, 1.0))))


@dataclass
class Uprights:
    """Each object's orientation at the start of the run, its upright tolerance and, once
    the plan released it, where (and when) it was let go."""

    start: dict[str, Pose]
    tolerance: dict[str, float | None]  # degrees; None: it may lie any way
    released: dict[str, tuple[Pose, float]] = field(default_factory=dict)

    @classmethod
    def of(cls, scene: Scene, poses: Mapping[str, Pose]) -> Uprights:
        """From the scene (tolerances) and the objects' poses now (the run's start)."""
        tolerance = {body.label: body.upright_tolerance for body in scene.objects}
        return cls(dict(poses), {label: tolerance.get(label) for label in poses})

    def release(self, label: str, pose: Pose, time: float) -> None:
        """The plan's gripper let ``label`` go at ``pose``, at ``time``."""
        self.released[label] = (pose, time)

    def grasped(self, label: str) -> None:
        """The plan's gripper took ``label`` again: it is no longer where it was put."""
        self.released.pop(label, None)

    def moved_by_others(self, poses: Mapping[str, Pose]) -> None:
        """A perturbation changed the world: each released object is measured from where
        it is now (being moved by someone else is no slide of its own)."""
        for label, (_, when) in list(self.released.items()):
            if label in poses:
                self.released[label] = (poses[label], when)

    def tipped(self, label: str, pose: Pose) -> str | None:
        """Why ``label`` at ``pose`` is not upright enough, or None."""
        limit = self.tolerance.get(label)
        start = self.start.get(label)
        if limit is None or start is None:
            return None
        tilt = tilt_deg(start, pose)
        if tilt <= limit:
            return None
        return f"{label} tipped over: tilted {tilt:.0f} degrees (tolerance {limit:g})"

    def drifted(self, label: str, pose: Pose) -> str | None:
        """Why ``label`` at ``pose`` has slid away from where it was released, or None."""
        if label not in self.released:
            return None
        at, when = self.released[label]
        drift = float(np.hypot(*(np.subtract(pose.position, at.position)[:2])))
        if drift <= DRIFT_M:
            return None
        return (f"{label} slid {drift * 100:.1f} cm after its release at t={when:.2f} s "
                f"(at most {DRIFT_M * 100:g} cm)")


@dataclass
class Settled:
    """The world after settling: at rest or not, when, and what is wrong with it."""

    at_rest: bool
    time: float  # simulated s when it came to rest (or the time-out)
    waited_s: float  # simulated s it took
    problems: list[str]  # why the world is not as the goal needs it (empty: fine)
    poses: dict[str, Pose]  # ground truth at the end

    @property
    def reason(self) -> str | None:
        """The problems in one sentence, or None."""
        return "; ".join(self.problems) or None


def settle(backend: RobotBackend, uprights: Uprights, advance: Callable[[float], None],
           tick_s: float, *, rest_time_s: float = REST_TIME_S,
           timeout_s: float = SETTLE_TIMEOUT_S) -> Settled:
    """Let time pass (``advance(tick_s)``) until every object that is not held is at rest
    for ``rest_time_s``, at most ``timeout_s``; then judge each object (see module
    docstring). The robot does nothing meanwhile."""
    began = backend.time
    still_since: float | None = None
    moving = ""
    previous = _poses(backend)
    ticks = 0
    while True:
        held = backend.held_object()
        poses = _poses(backend)
        moving = _moving(backend, previous, poses, held, tick_s)
        previous = poses
        # the ticks waited bound it too: a backend whose clock does not move still ends
        now = max(backend.time, began + ticks * tick_s)
        if moving:
            still_since = None
        elif still_since is None:
            still_since = now
        if still_since is not None and now - still_since >= rest_time_s - 1e-9:
            return _judged(uprights, poses, held, True, now, began, None)
        if now - began >= timeout_s - 1e-9:
            return _judged(uprights, poses, held, False, now, began,
                           f"{moving} {timeout_s:g} s after the execution ended (at "
                           f"t={now:.2f} s): the world did not come to rest")
        advance(tick_s)
        ticks += 1


def _poses(backend: RobotBackend) -> dict[str, Pose]:
    return {label: backend.object_pose(label) for label in backend.object_labels}


def _moving(backend: RobotBackend, previous: Mapping[str, Pose], poses: Mapping[str, Pose],
            held: str | None, tick_s: float) -> str:
    """Which object (not held) moves faster than rest allows, and how fast ("" none).
    Speeds from the backend's twists, else from the poses over the last tick."""
    for label, pose in poses.items():
        if label == held:
            continue
        twist = backend.object_twist(label)
        if twist is None:
            if label not in previous:
                continue
            linear = pose.translation_distance(previous[label]) / tick_s
            angular = pose.angle_distance(previous[label]) / tick_s
        else:
            linear = float(np.linalg.norm(twist[0]))
            angular = float(np.linalg.norm(twist[1]))
        if linear >= REST_LINEAR_M_S or angular >= REST_ANGULAR_RAD_S:
            return (f"{label} still moving ({linear:.3f} m/s, {angular:.2f} rad/s; at rest "
                    f"below {REST_LINEAR_M_S:g} m/s and {REST_ANGULAR_RAD_S:g} rad/s)")
    return ""


def _judged(uprights: Uprights, poses: Mapping[str, Pose], held: str | None, at_rest: bool,
            now: float, began: float, moving: str | None) -> Settled:
    problems = [moving] if moving else []
    for label, pose in poses.items():
        if label == held:
            continue
        for why in (uprights.tipped(label, pose), uprights.drifted(label, pose)):
            if why is not None:
                problems.append(f"{why} (t={now:.2f} s)")
    return Settled(at_rest, now, now - began, problems, dict(poses))
