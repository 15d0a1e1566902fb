"""The simulation's skills: following a trajectory (tracking, its outcome) and closing or
opening the gripper (docs/robot.md, "Trajectory outcome", "Gripper").

A skill handle's state changes only as the simulation steps (:meth:`Skills.update`); the
handles' own methods run on the caller's thread, which must be the simulation's."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tampbt.geometry.pose import wrap_angle
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import SkillState, SkillStatus, nanosecond_time
from tampbt.robot.sim.contacts import ContactMonitor
from tampbt.robot.sim.grasp import Hand
from tampbt.robot.sim.settings import SimSettings


@dataclass
class ArmCommand:
    """What the arm and the base are commanded to: written by the skills, sent to the
    motors (the base placed) by the backend before each physics step."""

    arm_target: np.ndarray
    arm_velocity: np.ndarray
    base: np.ndarray  # x, y, yaw (yaw unwrapped) of a mobile base; empty for a fixed one


def _on_nanosecond_grid(trajectory: Trajectory) -> Trajectory:
    """``trajectory`` with its times in whole nanoseconds, as a ROS controller gets them
    (``tampbt sim-server`` then runs it exactly as this simulation in process does)."""
    times = tuple(nanosecond_time(t) for t in trajectory.times)
    if times == tuple(trajectory.times) or len(set(times)) != len(times):
        return trajectory
    return Trajectory(trajectory.joint_names, trajectory.positions, times)


class SimSkill:
    """A skill handle (:class:`~tampbt.robot.backend.SkillHandle`): its state, changed by
    the simulation as time passes."""

    def __init__(self, owner: Skills, name: str) -> None:
        self._owner = owner
        self.name = name
        self.started = owner.time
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
            self._owner.stopped(self)

    def finish(self, status: SkillStatus, message: str = "",
               progress: float | None = None) -> None:
        """End the skill (by the simulation): ``status``, with ``message`` saying why."""
        p = self._state.progress if progress is None else progress
        self._state = SkillState(status, p, message)

    def progress(self, value: float) -> None:
        """Running, ``value`` (clipped to [0, 1]) of the way."""
        self._state = SkillState(SkillStatus.RUNNING, min(max(float(value), 0.0), 1.0))

    def __repr__(self) -> str:
        s = self._state
        return f"<{self.name} {s.status.value} {s.progress:.2f} {s.message}>".replace(" >", ">")


class FollowSkill(SimSkill):
    """Tracking one trajectory: arm columns position controlled, base columns kinematic."""

    def __init__(self, owner: Skills, trajectory: Trajectory, arm_columns: list[int],
                 arm_slots: list[int], base_columns: list[int], base_slots: list[int]) -> None:
        super().__init__(owner, "follow_trajectory")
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


class GripperSkill(SimSkill):
    """Closing or opening the fingers."""

    def __init__(self, owner: Skills, closing: bool) -> None:
        super().__init__(owner, "close_gripper" if closing else "open_gripper")
        self.closing = closing
        self.still_steps = 0


class DoneSkill(SimSkill):
    """A skill that is over as soon as it starts (bad input, nothing to do)."""

    def __init__(self, owner: Skills, name: str, status: SkillStatus,
                 message: str = "") -> None:
        super().__init__(owner, name)
        self.finish(status, message, 1.0 if status is SkillStatus.SUCCEEDED else 0.0)


class Skills:
    """The running follow-trajectory and gripper skills of one simulated robot.

    The backend calls :meth:`track` before each physics step (the reference of the
    running trajectory into ``command``) and :meth:`update` after it (outcomes); the
    skill starters (:meth:`follow`, :meth:`close_gripper`, :meth:`open_gripper`) and
    :meth:`drop_held` run between steps. All on the simulation's thread.

    ``clock`` is the simulated time, ``measure_arm`` the measured arm joints.
    """

    def __init__(self, world: CollisionWorld, hand: Hand, contacts: ContactMonitor,
                 command: ArmCommand, settings: SimSettings, physics_hz: float,
                 clock: Callable[[], float], measure_arm: Callable[[], np.ndarray]) -> None:
        self._world = world
        self._hand = hand
        self._contacts = contacts
        self._command = command
        self._settings = settings
        self._physics_hz = physics_hz
        self._clock = clock
        self._measure_arm = measure_arm
        self._names = world.names
        self._nb = len(command.base)
        self._name_slot = {n: i for i, n in enumerate(world.names)}
        self._motion: FollowSkill | None = None
        self._gripper: GripperSkill | None = None

    @property
    def time(self) -> float:
        """Simulated seconds since the start."""
        return self._clock()

    @property
    def gripping(self) -> bool:
        """Whether a gripper skill runs (the fingers close or open)."""
        return self._gripper is not None and self._gripper.running

    # ------------------------------------------------------------------ starting

    def follow(self, trajectory: Trajectory) -> SimSkill:
        """Start tracking ``trajectory`` (see :meth:`SimBackend.follow_trajectory`)."""
        name = "follow_trajectory"
        if not trajectory.times:
            return DoneSkill(self, name, SkillStatus.FAILED, "empty trajectory")
        trajectory = _on_nanosecond_grid(trajectory)
        arm_columns, arm_slots, base_columns, base_slots = [], [], [], []
        for c, joint in enumerate(trajectory.joint_names):
            slot = self._name_slot.get(joint)
            if slot is None:
                known = ", ".join(self._names)
                return DoneSkill(self, name, SkillStatus.FAILED,
                                 f"robot has no joint {joint!r} (known: {known})")
            if slot < self._nb:
                base_columns.append(c)
                base_slots.append(slot)
            else:
                arm_columns.append(c)
                arm_slots.append(slot - self._nb)
        for c, slot in zip(base_columns, base_slots, strict=True):
            gap = trajectory.start[c] - self._command.base[slot]
            if slot == 2:
                gap = wrap_angle(gap)
            tolerance = self._settings.base_start_tolerance
            if abs(gap) > tolerance:
                return DoneSkill(self, name, SkillStatus.FAILED,
                                 f"trajectory starts {abs(gap):.3f} away from the base's "
                                 f"{self._names[slot]} (tolerance {tolerance})")
        if self._motion is not None and self._motion.running:
            self._motion.finish(SkillStatus.CANCELLED, "preempted by a new trajectory")
        skill = FollowSkill(self, trajectory, arm_columns, arm_slots, base_columns, base_slots)
        self._motion = skill
        return skill

    def close_gripper(self) -> SimSkill:
        """Start closing the fingers (see :meth:`SimBackend.close_gripper`)."""
        hand = self._hand
        if hand.attaches:
            return self._attach_nearest()
        if not hand.fingers:
            return DoneSkill(self, "close_gripper", SkillStatus.FAILED, "robot has no gripper")
        if hand.grasp is not None:
            return DoneSkill(self, "close_gripper", SkillStatus.SUCCEEDED,
                             f"already holding {hand.grasp.label}")
        return self._start_gripper(closing=True)

    def open_gripper(self) -> SimSkill:
        """Start opening the fingers (see :meth:`SimBackend.open_gripper`)."""
        hand = self._hand
        if hand.attaches:
            label = hand.grasp.label if hand.grasp else None
            hand.release()
            return DoneSkill(self, "open_gripper", SkillStatus.SUCCEEDED,
                             f"released {label}" if label else "nothing attached")
        if not hand.fingers:
            return DoneSkill(self, "open_gripper", SkillStatus.FAILED, "robot has no gripper")
        hand.release()
        return self._start_gripper(closing=False)

    def _start_gripper(self, closing: bool) -> GripperSkill:
        if self._gripper is not None and self._gripper.running:
            self._gripper.finish(SkillStatus.CANCELLED, "preempted by a new gripper command")
        self._hand.drive(closing)
        skill = GripperSkill(self, closing)
        self._gripper = skill
        return skill

    def _attach_nearest(self) -> SimSkill:
        """Attach gripper: fix the object nearest the robot, if within reach, to the end
        effector, raised by the gripper's ``lift`` so that it is carried, not dragged."""
        name = "close_gripper"
        hand = self._hand
        if hand.grasp is not None:
            return DoneSkill(self, name, SkillStatus.SUCCEEDED,
                             f"already holding {hand.grasp.label}")
        gripper = self._world.spec.gripper
        assert gripper is not None
        gaps = sorted((self._world.object_distance(label, limit=1.0), label)
                      for label in self._world.object_labels)
        if not gaps or gaps[0][0] > gripper.reach:
            nearest = (f"; nearest {gaps[0][1]} at {gaps[0][0]:.3f} m" if gaps else "")
            return DoneSkill(self, name, SkillStatus.FAILED,
                             f"no object within the attach gripper's reach "
                             f"{gripper.reach:g} m{nearest}")
        label = gaps[0][1]
        hand.attach(label, lift=gripper.lift)
        return DoneSkill(self, name, SkillStatus.SUCCEEDED, f"holding {label}")

    def stopped(self, skill: SimSkill) -> None:
        """``skill`` was cancelled: hold the joints it moved where they are."""
        if skill is self._motion:
            self._command.arm_target = self._measure_arm()
            self._command.arm_velocity[:] = 0.0
            self._motion = None
        elif skill is self._gripper:
            self._hand.hold_fingers()
            self._gripper = None

    def drop_held(self) -> str | None:
        """Let go of the held object (the constraint goes, the fingers open, a running
        gripper skill is cancelled); its label, ``None`` when nothing was held."""
        grasp = self._hand.grasp
        if grasp is None:
            return None
        self._hand.release()
        if self._gripper is not None and self._gripper.running:
            self._gripper.finish(SkillStatus.CANCELLED, "object dropped")
            self._gripper = None
        self._hand.drive(closing=False)
        return grasp.label

    # ------------------------------------------------------------------ stepping

    def track(self, t_next: float) -> None:
        """Before the physics step that ends at ``t_next``: the running trajectory's
        reference there into the command."""
        motion = self._motion
        if motion is None:
            return
        command = self._command
        q, v = motion.sample(t_next - motion.started)
        for c, slot in zip(motion.arm_columns, motion.arm_slots, strict=True):
            command.arm_target[slot] = q[c]
            command.arm_velocity[slot] = v[c]
        for c, slot in zip(motion.base_columns, motion.base_slots, strict=True):
            command.base[slot] = q[c]

    def update(self) -> None:
        """After a physics step: the running skills' progress and outcomes."""
        if self._motion is not None:
            self._update_motion(self._motion)
        if self._gripper is not None:
            self._update_gripper(self._gripper)

    def _update_motion(self, motion: FollowSkill) -> None:
        settings = self._settings
        t = self.time - motion.started
        if motion.base_columns:
            hit = self._contacts.platform_hit()
            if hit is not None:
                self._contacts.add("platform", False, hit, hit, settings.base_penetration)
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"base collides with {hit} at t={t:.2f} s")
                return
        measured = self._measure_arm()
        arm = motion.arm_slots
        if arm:
            q, _ = motion.sample(t)
            error = np.abs(measured[arm] - q[motion.arm_columns])
            worst = int(np.argmax(error))
            if error[worst] > settings.tracking_tolerance:
                joint = self._names[self._nb + arm[worst]]
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"tracking error {error[worst]:.3f} rad on {joint} at "
                                 f"t={t:.2f} s (tolerance {settings.tracking_tolerance} rad): "
                                 "blocked?")
                return
        duration = motion.duration
        if t < duration:
            motion.progress(t / duration if duration > 0 else 1.0)
            return
        if arm:
            error = np.abs(measured[arm] - motion.end[motion.arm_columns])
            worst = int(np.argmax(error))
            if error[worst] > settings.goal_tolerance:
                if t - duration < settings.settle_time:
                    motion.progress(1.0)
                    return
                joint = self._names[self._nb + arm[worst]]
                self._end_motion(motion, SkillStatus.FAILED,
                                 f"did not settle at the goal: error {error[worst]:.3f} rad on "
                                 f"{joint} after {settings.settle_time} s")
                return
        self._end_motion(motion, SkillStatus.SUCCEEDED, "", progress=1.0)

    def _end_motion(self, motion: FollowSkill, status: SkillStatus, message: str,
                    progress: float | None = None) -> None:
        motion.finish(status, message, progress)
        if status is SkillStatus.FAILED:
            self._command.arm_target = self._measure_arm()  # stop where it is
        self._command.arm_velocity[:] = 0.0
        self._motion = None

    def _update_gripper(self, skill: GripperSkill) -> None:
        hand = self._hand
        pos, vel = hand.finger_states()
        elapsed = self.time - skill.started
        target = hand.closed_position if skill.closing else hand.open_position
        span = np.abs(hand.open_position - hand.closed_position).max() or 1.0
        skill.progress(1.0 - float(np.abs(pos - target).max()) / span)
        reached = bool(np.all(np.abs(pos - target) < 1e-3))
        skill.still_steps = skill.still_steps + 1 if np.all(np.abs(vel) < 2e-3) else 0
        stopped = elapsed > 0.05 and skill.still_steps >= round(0.03 * self._physics_hz)
        timeout = elapsed >= self._settings.gripper_timeout
        if not skill.closing:
            if reached:
                skill.finish(SkillStatus.SUCCEEDED, "", 1.0)
                self._gripper = None
            elif timeout or stopped:
                skill.finish(SkillStatus.FAILED,
                             f"fingers did not open (stuck at {hand.describe(pos)})")
                self._gripper = None
            return
        if not (reached or stopped or timeout):
            return
        self._gripper = None
        if reached:  # fully closed: whatever touches the fingers is not between them
            skill.finish(SkillStatus.FAILED, "closed on nothing")
            return
        label = hand.object_between_fingers()
        if label is None:
            skill.finish(SkillStatus.FAILED, f"fingers stopped at {hand.describe(pos)} "
                                             "with no object between them")
            return
        hand.attach(label)
        skill.finish(SkillStatus.SUCCEEDED, f"holding {label}", 1.0)


__all__ = ["ArmCommand", "DoneSkill", "FollowSkill", "GripperSkill", "SimSkill", "Skills"]
