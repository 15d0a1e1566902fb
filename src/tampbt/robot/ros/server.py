"""``tampbt sim-server``: the pybullet simulation served as the ROS interfaces a robot's
drivers offer (names in :mod:`tampbt.robot.ros.interfaces`, docs/ros.md), plus the
simulation's own services: lock step (``tampbt_sim/advance``), world commands for
perturbations, contacts and pictures.

Simulated time passes only in ``advance``: goals start, cancels stop and world commands
apply at the simulated time they arrive in, and results are published when the step
that ends them has run, before ``advance`` answers (its answer counts them, so the
client waits until it has them all). One lock serialises every callback: the action
servers share it (actionlib calls goal and cancel callbacks under its server's lock, and
a goal of one server can end another's, a new trajectory preempting the running one).

The action servers follow ros_control's joint_trajectory_controller and
gripper_action_controller (docs/ros.md, "Against ros_control"): invalid goals are
rejected with their error code, a trajectory whose first point lies ahead starts from the
current state, the goal's tolerances replace the simulation's, feedback is published after
every lock step, and a gripper command moves to its gap with its max_effort.
"""

from __future__ import annotations

import math
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tampbt.geometry.pose import wrap_angle
from tampbt.geometry.scene import Scene
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import SkillStatus
from tampbt.robot.ros import check_master, require_ros
from tampbt.robot.ros import interfaces as names
from tampbt.robot.sim import SimBackend
from tampbt.robot.sim.skills import FollowSkill, GripperSkill, Tolerances

# control_msgs/FollowJointTrajectoryResult error codes
SUCCESSFUL, INVALID_GOAL, INVALID_JOINTS = 0, -1, -2
PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED = -4, -5


def _release_freed_memory() -> None:
    """Hand the memory the closed simulation freed back to the system (glibc's
    ``malloc_trim``; elsewhere nothing). rospy runs each client connection's calls on a
    thread of its own, so a run's allocations land in one of glibc's per-thread arenas,
    and freed memory stays in them: without this, a server's resident memory grew by
    about 15 MiB a run for dozens of runs (bench/soak.py sim-server)."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if name is None:
        return
    trim = getattr(ctypes.CDLL(name), "malloc_trim", None)
    if trim is not None:
        trim(0)


SHUTDOWN_HOOKS_S = 2.0
"""The most :meth:`SimServer.close` waits for rospy's shutdown hooks (unregistering)."""


@dataclass
class _Served:
    """A goal being executed: its actionlib handle, the simulation's skill, its kind."""

    handle: Any
    skill: Any
    kind: str  # "trajectory" or "gripper"


class SimServer:
    """Serves ``SimBackend(scene, seed=seed)`` on the ROS master of the environment."""

    def __init__(self, scene: Scene, *, seed: int = 0,
                 node_name: str = "tampbt_sim_server") -> None:
        require_ros()
        check_master()
        import actionlib
        import rospy
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
        from sensor_msgs.msg import JointState
        from std_srvs.srv import Trigger
        from tampbt_msgs.srv import (
            Advance,
            GetObjectPoses,
            Snapshot,
            TakeContacts,
            WorldCommand,
        )

        rospy.init_node(node_name, disable_signals=True)
        self.scene, self.seed = scene, seed
        self.sim = SimBackend(scene, seed=seed)
        spec = self.sim.world.spec
        self._fingers = tuple(spec.gripper.joints) if spec.gripper else ()
        self._mobile = spec.mobile_base is not None
        self.lock = threading.RLock()
        self.results = 0  # results published since the start (lock step)
        self.goals: list[_Served] = []
        self.preempted: list[str] = []  # text of each goal the server saw cancelled
        self._joint_pub = rospy.Publisher(names.JOINT_STATES, JointState, queue_size=100)
        self._servers = []
        actions: list[tuple[str, Any, Any]] = [(names.ARM_ACTION, FollowJointTrajectoryAction,
                                                self._on_arm_goal)]
        if self._mobile:
            actions.append((names.BASE_ACTION, FollowJointTrajectoryAction, self._on_base_goal))
        if self._fingers:
            actions.append((names.GRIPPER_ACTION, GripperCommandAction, self._on_gripper_goal))
        for name, kind, callback in actions:
            server = actionlib.ActionServer(name, kind, callback, self._on_cancel,
                                            auto_start=False)
            server.lock = self.lock  # one lock for all (module docstring)
            self._servers.append(server)
        self._services = [
            rospy.Service(names.OBJECT_POSES, GetObjectPoses, self._object_poses),
            rospy.Service(names.HELD_OBJECT, Trigger, self._held),
            rospy.Service(names.ADVANCE, Advance, self._advance),
            rospy.Service(names.RESET, Trigger, self._reset),
            rospy.Service(names.PERTURB, WorldCommand, self._world_command),
            rospy.Service(names.TAKE_CONTACTS, TakeContacts, self._take_contacts),
            rospy.Service(names.SNAPSHOT, Snapshot, self._snapshot),
        ]
        for server in self._servers:
            server.start()
        self._publish_joints()
        self._timer = rospy.Timer(rospy.Duration.from_sec(0.1), lambda _: self._publish_joints())

    # ------------------------------------------------------------------ state out
    def _publish_joints(self) -> None:
        import rospy
        from sensor_msgs.msg import JointState

        with self.lock:
            msg = JointState()
            msg.header.stamp = rospy.Time.from_sec(self.sim.time)
            msg.header.frame_id = names.WORLD_FRAME
            msg.name = [*self.sim.names, *self._fingers]
            msg.position = [*self.sim.configuration().tolist(),
                            *self.sim.gripper_opening().tolist()]
            self._joint_pub.publish(msg)

    def _publish_feedback(self) -> None:
        """Feedback of every running goal: a trajectory's desired, actual and error
        (position; desired velocity), a gripper's gap and effort."""
        import rospy
        from control_msgs.msg import FollowJointTrajectoryFeedback, GripperCommandFeedback
        from trajectory_msgs.msg import JointTrajectoryPoint

        stamp = rospy.Time.from_sec(self.sim.time)
        for served in self.goals:
            skill = served.skill
            if isinstance(skill, FollowSkill):
                elapsed = self.sim.time - skill.started
                q, v = skill.sample(elapsed)
                joints = skill.trajectory.joint_names
                now = dict(zip(self.sim.names, self.sim.configuration().tolist(), strict=True))
                actual = [now[n] for n in joints]
                desired = [wrap_angle(float(x)) if n == "base_yaw" else float(x)
                           for n, x in zip(joints, q.tolist(), strict=True)]
                error = [wrap_angle(d - a) if n == "base_yaw" else d - a
                         for n, d, a in zip(joints, desired, actual, strict=True)]
                at = rospy.Duration.from_sec(max(elapsed, 0.0))
                fb: Any = FollowJointTrajectoryFeedback(
                    joint_names=list(joints),
                    desired=JointTrajectoryPoint(positions=desired, velocities=v.tolist(),
                                                 time_from_start=at),
                    actual=JointTrajectoryPoint(positions=actual, time_from_start=at),
                    error=JointTrajectoryPoint(positions=error, time_from_start=at))
                fb.header.stamp = stamp
                served.handle.publish_feedback(fb)
            elif isinstance(skill, GripperSkill):
                served.handle.publish_feedback(GripperCommandFeedback(
                    position=float(sum(self.sim.gripper_opening())),
                    effort=self.sim.hand.motor_effort(), stalled=False, reached_goal=False))

    def _finish_done(self) -> None:
        """Publish the result of every goal whose skill has ended."""
        from control_msgs.msg import FollowJointTrajectoryResult, GripperCommandResult

        for served in list(self.goals):
            state = served.skill.state()
            if state.status is SkillStatus.RUNNING:
                continue
            self.goals.remove(served)
            if served.kind == "trajectory":
                result: Any = FollowJointTrajectoryResult(
                    error_code=_error_code(served.skill), error_string=state.message)
            else:
                skill = served.skill
                gripping = isinstance(skill, GripperSkill)
                result = GripperCommandResult(
                    position=float(sum(self.sim.gripper_opening())),
                    effort=self.sim.hand.motor_effort(),
                    stalled=skill.stalled if gripping else self.sim.held_object() is not None,
                    reached_goal=skill.reached if gripping else
                    state.status is SkillStatus.SUCCEEDED)
            if state.status is SkillStatus.SUCCEEDED:
                served.handle.set_succeeded(result, state.message)
            elif state.status is SkillStatus.CANCELLED:
                self.preempted.append(state.message)
                served.handle.set_canceled(result, state.message)
            else:
                served.handle.set_aborted(result, state.message)
            self.results += 1

    # ------------------------------------------------------------------ goals
    def _on_arm_goal(self, handle: Any) -> None:
        self._trajectory_goal(handle, base=False)

    def _on_base_goal(self, handle: Any) -> None:
        self._trajectory_goal(handle, base=True)

    def _trajectory_goal(self, handle: Any, *, base: bool) -> None:
        from control_msgs.msg import FollowJointTrajectoryResult

        with self.lock:
            goal = handle.get_goal()
            msg = goal.trajectory
            problem = self._check_trajectory(msg, base=base)
            if problem is not None:
                code, why = problem
                handle.set_rejected(FollowJointTrajectoryResult(error_code=code,
                                                                error_string=why), why)
                self.results += 1
                return
            handle.set_accepted()
            trajectory = self._from_current(names.trajectory_from_msg(msg))
            skill = self.sim.follow_trajectory(trajectory, _tolerances(goal))
            self.goals.append(_Served(handle, skill, "trajectory"))
            self._finish_done()  # an invalid trajectory, or the one it preempted

    def _check_trajectory(self, msg: Any, *, base: bool) -> tuple[int, str] | None:
        """Why a trajectory is rejected (error code, text), ``None`` when it is valid."""
        joints = list(msg.joint_names)
        if not msg.points:
            return INVALID_GOAL, "no points"
        unknown = [n for n in joints if n not in self.sim.names]
        if unknown:
            return INVALID_JOINTS, (f"unknown joints {', '.join(map(repr, unknown))} (known: "
                                    f"{', '.join(self.sim.names)})")
        if len(set(joints)) != len(joints):
            return INVALID_JOINTS, "a joint is named twice"
        moves_base = any(n in names.BASE_JOINTS for n in joints)
        if moves_base != base:
            return INVALID_JOINTS, ("base joints go to " + names.BASE_ACTION if moves_base else
                                    "a base trajectory needs base_x, base_y or base_yaw")
        last = -math.inf
        for k, point in enumerate(msg.points):
            if len(point.positions) != len(joints):
                return INVALID_GOAL, (f"point {k} has {len(point.positions)} positions for "
                                      f"{len(joints)} joints")
            if not all(math.isfinite(v) for v in point.positions):
                return INVALID_GOAL, f"point {k} has a position that is not finite"
            t = point.time_from_start.to_sec()
            if t < 0 or t < last:
                return INVALID_GOAL, f"point {k}: time_from_start {t} s is negative or decreases"
            last = t
        return None

    def _from_current(self, trajectory: Trajectory) -> Trajectory:
        """A trajectory whose first point lies ahead in time starts from the joints as they
        are now (measured; the base as placed), as a joint_trajectory_controller splices it
        onto the current state."""
        if trajectory.times[0] <= 0:
            return trajectory
        now = dict(zip(self.sim.names, self.sim.configuration().tolist(), strict=True))
        start = tuple(now[n] for n in trajectory.joint_names)
        return Trajectory(trajectory.joint_names, (start, *trajectory.positions),
                          (0.0, *trajectory.times))

    def _on_gripper_goal(self, handle: Any) -> None:
        from control_msgs.msg import GripperCommandResult

        with self.lock:
            command = handle.get_goal().command
            if not (math.isfinite(command.position) and math.isfinite(command.max_effort)):
                why = "position and max_effort must be finite"
                handle.set_rejected(GripperCommandResult(), why)
                self.results += 1
                return
            handle.set_accepted()
            skill = self.sim.gripper_command(command.position, command.max_effort)
            self.goals.append(_Served(handle, skill, "gripper"))
            self._finish_done()

    def _on_cancel(self, handle: Any) -> None:
        with self.lock:
            for served in list(self.goals):
                if served.handle == handle:
                    served.skill.cancel()  # the simulation holds the joints where they are
                    self.goals.remove(served)
                    text = f"preempted at t={self.sim.time:.3f} s: stopped where it was"
                    self.preempted.append(text)
                    served.handle.set_canceled(None, text)
                    self.results += 1
            self._finish_done()

    # ------------------------------------------------------------------ services
    def _advance(self, request: Any) -> Any:
        from tampbt_msgs.srv import AdvanceResponse

        with self.lock:
            if request.dt < 0:
                raise ValueError(f"cannot advance by a negative time ({request.dt} s)")
            self.sim.advance(request.dt)
            self._finish_done()
            self._publish_feedback()
            self._publish_joints()
            return AdvanceResponse(time=self.sim.time, results=self.results)

    def _reset(self, _: Any) -> Any:
        """A new simulation of the scene as loaded (each run starts from it)."""
        from std_srvs.srv import TriggerResponse

        with self.lock:
            for served in self.goals:
                served.handle.set_aborted(None, "the simulation was reset")
                self.results += 1
            self.goals.clear()
            self.sim.close()
            self.sim = SimBackend(self.scene, seed=self.seed)
            _release_freed_memory()
            self._publish_joints()
            return TriggerResponse(success=True, message="simulation reset to t=0")

    def _object_poses(self, _: Any) -> Any:
        import rospy
        from geometry_msgs.msg import PoseStamped
        from tampbt_msgs.srv import GetObjectPosesResponse

        with self.lock:
            labels = list(self.sim.object_labels)
            stamp = rospy.Time.from_sec(self.sim.time)
            poses = []
            for label in labels:
                p = PoseStamped(pose=names.pose_to_msg(self.sim.object_pose(label)))
                p.header.stamp, p.header.frame_id = stamp, names.WORLD_FRAME
                poses.append(p)
            return GetObjectPosesResponse(labels=labels, poses=poses)

    def _held(self, _: Any) -> Any:
        from std_srvs.srv import TriggerResponse

        with self.lock:
            held = self.sim.held_object()
            return TriggerResponse(success=held is not None, message=held or "")

    def _world_command(self, request: Any) -> Any:
        from tampbt_msgs.srv import WorldCommandResponse

        with self.lock:
            try:
                message = ""
                if request.command == "set_object_pose":
                    self.sim.set_object_pose(request.label, names.pose_from_msg(request.pose))
                elif request.command == "remove_object":
                    self.sim.remove_object(request.label)
                elif request.command == "drop_held":
                    message = self.sim.drop_held() or ""
                elif request.command == "add_obstacle":
                    rgba = tuple(request.rgba) if len(request.rgba) == 4 else (0.8, 0.2, 0.2, 1)
                    self.sim.add_obstacle(request.label, tuple(request.size),
                                          names.pose_from_msg(request.pose), rgba)
                else:
                    return WorldCommandResponse(
                        success=False, message=f"unknown command {request.command!r} "
                        "(set_object_pose, remove_object, drop_held, add_obstacle)")
            except (KeyError, ValueError) as error:
                return WorldCommandResponse(success=False, message=str(error))
            self._finish_done()  # a drop ends a closing gripper's goal
            return WorldCommandResponse(success=True, message=message)

    def _take_contacts(self, _: Any) -> Any:
        from tampbt_msgs.msg import Contact
        from tampbt_msgs.srv import TakeContactsResponse

        with self.lock:
            return TakeContactsResponse(contacts=[
                Contact(time=c.time, robot_part=c.robot_part, held=c.held, other=c.other,
                        other_body=c.other_body, depth=c.depth, resting=c.resting)
                for c in self.sim.take_contacts()])

    def _snapshot(self, request: Any) -> Any:
        from tampbt_msgs.srv import SnapshotResponse

        with self.lock, tempfile.TemporaryDirectory(prefix="tampbt-snap-") as tmp:
            path = self.sim.snapshot(Path(tmp) / "s.png", width=request.width or 640,
                                     height=request.height or 480)
            return SnapshotResponse(png=path.read_bytes())

    # ------------------------------------------------------------------ end
    def close(self) -> None:
        """Stop serving and close the simulation."""
        import rospy

        self._timer.shutdown()
        for service in self._services:
            service.shutdown()
        # rospy's shutdown runs its hooks (unregistering from the master: milliseconds),
        # then joins its XML-RPC thread, which polls every 0.5 s, and sleeps 0.1 s: run it
        # beside, and go on once the hooks have run (the threads are daemons)
        hooks_ran = threading.Event()
        rospy.core.add_shutdown_hook(lambda _reason: hooks_ran.set())
        threading.Thread(target=rospy.signal_shutdown, args=("tampbt sim-server closed",),
                         name="rospy-shutdown", daemon=True).start()
        hooks_ran.wait(SHUTDOWN_HOOKS_S)
        with self.lock:
            self.sim.close()


def _error_code(skill: Any) -> int:
    """The FollowJointTrajectoryResult error code of an ended trajectory skill."""
    state = skill.state()
    if state.status in (SkillStatus.SUCCEEDED, SkillStatus.CANCELLED):
        return SUCCESSFUL
    violation = getattr(skill, "violation", "")
    if violation == "goal":
        return GOAL_TOLERANCE_VIOLATED
    if violation == "path" or "collides" in state.message:
        return PATH_TOLERANCE_VIOLATED
    return INVALID_GOAL


def _tolerances(goal: Any) -> Tolerances | None:
    """A FollowJointTrajectory goal's tolerances, resolved as a joint_trajectory_controller
    does: a positive position tolerance replaces the default, a negative one checks
    nothing, 0 keeps the default; ``goal_time_tolerance`` likewise (negative: none)."""
    def resolve(items: Any) -> dict[str, float]:
        out: dict[str, float] = {}
        for tol in items:
            if tol.position > 0:
                out[tol.name] = float(tol.position)
            elif tol.position < 0:
                out[tol.name] = math.inf
        return out

    path, goal_tol = resolve(goal.path_tolerance), resolve(goal.goal_tolerance)
    seconds = goal.goal_time_tolerance.to_sec()
    goal_time = None if seconds == 0 else max(seconds, 0.0)
    if not path and not goal_tol and goal_time is None:
        return None
    return Tolerances(path, goal_tol, goal_time)
