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
"""

from __future__ import annotations

import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tampbt.geometry.scene import Scene
from tampbt.robot.backend import SkillStatus
from tampbt.robot.ros import check_master, require_ros
from tampbt.robot.ros import interfaces as names
from tampbt.robot.sim import SimBackend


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

    def _finish_done(self) -> None:
        """Publish the result of every goal whose skill has ended."""
        from control_msgs.msg import FollowJointTrajectoryResult, GripperCommandResult

        for served in list(self.goals):
            state = served.skill.state()
            if state.status is SkillStatus.RUNNING:
                continue
            self.goals.remove(served)
            if served.kind == "trajectory":
                code = {SkillStatus.SUCCEEDED: 0, SkillStatus.CANCELLED: 0}.get(
                    state.status, -4 if "tracking" in state.message or "collides" in
                    state.message else -1)
                result: Any = FollowJointTrajectoryResult(error_code=code,
                                                          error_string=state.message)
            else:
                opening = float(sum(self.sim.gripper_opening()))
                result = GripperCommandResult(
                    position=opening, effort=0.0,
                    stalled=self.sim.held_object() is not None,
                    reached_goal=state.status is SkillStatus.SUCCEEDED)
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
            msg = handle.get_goal().trajectory
            moves_base = any(n in names.BASE_JOINTS for n in msg.joint_names)
            if moves_base != base or not msg.points:
                why = ("no points" if not msg.points else
                       "base joints go to " + names.BASE_ACTION if moves_base else
                       "a base trajectory needs base_x, base_y or base_yaw")
                handle.set_rejected(FollowJointTrajectoryResult(
                    error_code=-1 if not msg.points else -2, error_string=why), why)
                self.results += 1
                return
            handle.set_accepted()
            skill = self.sim.follow_trajectory(names.trajectory_from_msg(msg))
            self.goals.append(_Served(handle, skill, "trajectory"))
            self._finish_done()  # an invalid trajectory, or the one it preempted

    def _on_gripper_goal(self, handle: Any) -> None:
        with self.lock:
            spec = self.sim.world.spec.gripper
            assert spec is not None
            gap = handle.get_goal().command.position
            closing = gap < (sum(spec.open) + sum(spec.closed)) / 2
            handle.set_accepted()
            skill = self.sim.close_gripper() if closing else self.sim.open_gripper()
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
