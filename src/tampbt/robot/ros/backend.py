"""The robot over ROS 1: skills are actionlib goals, state and perception come from topics
and services (names in :mod:`tampbt.robot.ros.interfaces`, docs/ros.md).

* A trajectory with base joints goes to the base's FollowJointTrajectory server, one with
  arm joints only to the arm's; the gripper is a GripperCommand (position: the open gap,
  or 0 to close).
* Every wait is bounded (:class:`RosTimeouts`): a goal that is not accepted, a result that
  never comes, a cancel that is not confirmed make the skill FAILED with the reason; a
  server that stops answering a service raises :class:`~tampbt.robot.backend.RobotLost`
  (the run ends as a failure with that reason).
* Lock step: when the server offers ``tampbt_sim/advance`` (``tampbt sim-server``),
  :meth:`RosBackend.advance` asks it to step the simulation and then waits until every
  action result and the ``joint_states`` it published by then have arrived, so the run
  is the same as with the simulation in process. Without it (a real robot) ``advance``
  waits wall-clock time.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tampbt.errors import ExecutionError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Scene
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import RobotContact, RobotLost, SkillState, SkillStatus
from tampbt.robot.ros import check_master, require_ros
from tampbt.robot.ros import interfaces as names


@dataclass(frozen=True)
class RosTimeouts:
    """Bounds of every wait, in wall-clock seconds."""

    connect: float = 10.0  # action servers and services present at start
    accept: float = 5.0  # a goal acknowledged by its server
    cancel: float = 5.0  # a cancel confirmed (result PREEMPTED)
    call: float = 10.0  # one service call answered
    sync: float = 5.0  # lock step: an advance's results and joint_states arrived
    result_margin: float = 5.0  # real robot: a result expected by duration*1.5 + this


class _Skill:
    """A goal sent to an action server, seen as a :class:`SkillHandle`."""

    def __init__(self, backend: RosBackend, name: str, duration: float) -> None:
        self._backend = backend
        self.name = name
        self.duration = duration
        self.started = backend.time
        self._wall_started = time.monotonic()
        self._handle: Any = None
        self._final: SkillState | None = None
        self._progress = 0.0

    def _send(self, client: Any, goal: Any) -> None:
        self._handle = client.send_goal(goal, transition_cb=self._backend._transition)
        deadline = time.monotonic() + self._backend.timeouts.accept
        from actionlib import CommState

        while self._handle.get_comm_state() in (CommState.WAITING_FOR_GOAL_ACK,
                                                CommState.PENDING):
            if time.monotonic() > deadline:
                self._handle.cancel()
                self._fail(f"{self.name}: goal not accepted within "
                           f"{self._backend.timeouts.accept:g} s (is the server running?)")
                return
            time.sleep(0.0005)

    def _fail(self, message: str) -> SkillState:
        self._final = SkillState(SkillStatus.FAILED, self._progress, message)
        return self._final

    def state(self) -> SkillState:
        """The goal's state: from its result once that came, else running (with progress
        from the time since it started, the way the simulation counts it)."""
        if self._final is not None:
            return self._final
        from actionlib import CommState
        from actionlib_msgs.msg import GoalStatus

        if self._handle.get_comm_state() == CommState.DONE:
            status = self._handle.get_goal_status()
            text = self._handle.get_goal_status_text() or ""
            result = self._handle.get_result()
            detail = getattr(result, "error_string", "") if result is not None else ""
            if status == GoalStatus.SUCCEEDED:
                final = SkillState(SkillStatus.SUCCEEDED, 1.0, text)
            elif status in (GoalStatus.PREEMPTED, GoalStatus.RECALLED):
                final = SkillState(SkillStatus.CANCELLED, self._progress, text or "cancelled")
            elif status == GoalStatus.LOST:
                final = self._fail(f"{self.name}: the server lost the goal")
            else:
                final = self._fail(detail or text or f"{self.name}: goal ended with status "
                                   f"{GoalStatus.to_string(status)}")
            self._final = final
            return final
        elapsed = self._backend.time - self.started
        if not self._backend.lockstep:
            limit = self.duration * 1.5 + self._backend.timeouts.result_margin
            if time.monotonic() - self._wall_started > limit:
                self._handle.cancel()
                return self._fail(f"{self.name}: no result within {limit:.1f} s")
        if self.duration > 0:
            self._progress = min(max(elapsed / self.duration, 0.0), 1.0)
        return SkillState(SkillStatus.RUNNING, self._progress)

    def cancel(self) -> None:
        """Cancel the goal and wait (bounded) until the server confirms it."""
        if self._final is not None or self._handle is None:
            return
        if self.state().status is not SkillStatus.RUNNING:
            return
        from actionlib import CommState

        self._handle.cancel()
        deadline = time.monotonic() + self._backend.timeouts.cancel
        while self._handle.get_comm_state() != CommState.DONE:
            if time.monotonic() > deadline:
                self._final = SkillState(SkillStatus.CANCELLED, self._progress,
                                         "cancelled (the server did not confirm within "
                                         f"{self._backend.timeouts.cancel:g} s)")
                return
            time.sleep(0.0005)
        text = self._handle.get_goal_status_text() or "cancelled"
        self._final = SkillState(SkillStatus.CANCELLED, self._progress, text)


class _Failed:
    """A skill that failed before anything was sent."""

    def __init__(self, message: str) -> None:
        self._state = SkillState(SkillStatus.FAILED, 0.0, message)

    def state(self) -> SkillState:
        return self._state

    def cancel(self) -> None:
        return None


class RosBackend:
    """A :class:`~tampbt.robot.backend.RobotBackend` over ROS 1 (module docstring).

    ``scene`` gives the robot model: its configuration names, the gripper's open and
    closed values, and the end-effector pose computed from ``joint_states`` (as a real
    robot's TF would). Raises :class:`ExecutionError` (exit code 4) when the master is
    unreachable or a required server is missing.
    """

    def __init__(self, scene: Scene, *, timeouts: RosTimeouts | None = None,
                 node_name: str = "tampbt_executor") -> None:
        require_ros()
        check_master()
        import actionlib
        import rospy
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
        from sensor_msgs.msg import JointState
        from std_srvs.srv import Trigger
        from tampbt_msgs.srv import Advance, GetObjectPoses

        from tampbt.geometry.world import CollisionWorld

        self.timeouts = timeouts or RosTimeouts()
        if not rospy.core.is_initialized():
            rospy.init_node(node_name, anonymous=True, disable_signals=True)
        self._model = CollisionWorld(scene)
        self._names = tuple(self._model.names)
        spec = self._model.spec
        self._mobile = spec.mobile_base is not None
        self._fingers = tuple(spec.gripper.joints) if spec.gripper else ()
        self._open_gap = float(sum(spec.gripper.open)) if spec.gripper else 0.0
        self._closed_gap = float(sum(spec.gripper.closed)) if spec.gripper else 0.0
        self._pool = ThreadPoolExecutor(max_workers=4, thread_name_prefix="tampbt-ros")
        self._lock = threading.Condition()
        self._joint_msg: Any = None
        self._results = 0  # action results received for our goals
        self._baseline = 0  # the server's result count when we came (it counts all runs)
        self._time = 0.0
        self._wall0 = time.monotonic()
        self._cache: dict[str, Any] = {}
        self._sub = rospy.Subscriber(names.JOINT_STATES, JointState, self._on_joints,
                                     queue_size=10)
        connect = rospy.Duration.from_sec(self.timeouts.connect)
        self._arm = actionlib.ActionClient(names.ARM_ACTION, FollowJointTrajectoryAction)
        self._base = (actionlib.ActionClient(names.BASE_ACTION, FollowJointTrajectoryAction)
                      if self._mobile else None)
        self._gripper = (actionlib.ActionClient(names.GRIPPER_ACTION, GripperCommandAction)
                         if self._fingers else None)
        for client, name in ((self._arm, names.ARM_ACTION), (self._base, names.BASE_ACTION),
                             (self._gripper, names.GRIPPER_ACTION)):
            if client is not None and not client.wait_for_server(connect):
                self.close()
                raise ExecutionError(f"no action server {rospy.resolve_name(name)} within "
                                     f"{self.timeouts.connect:g} s",
                                     hint="start the robot's drivers or tampbt sim-server; "
                                          "see docs/ros.md for the names")
        self._poses_srv = self._proxy(names.OBJECT_POSES, GetObjectPoses, required=True)
        self._held_srv = self._proxy(names.HELD_OBJECT, Trigger, required=True)
        self._advance_srv = self._proxy(names.ADVANCE, Advance, required=False)
        self.lockstep = self._advance_srv is not None
        self._world = _RosWorld.connect(self)
        deadline = time.monotonic() + self.timeouts.connect
        with self._lock:
            while self._joint_msg is None:
                if time.monotonic() > deadline:
                    self.close()
                    raise ExecutionError(f"no {rospy.resolve_name(names.JOINT_STATES)} "
                                         f"message within {self.timeouts.connect:g} s")
                self._lock.wait(0.05)
        if self.lockstep:
            reset = self._proxy(names.RESET, Trigger, required=False)
            if reset is not None:
                self._call(reset)  # this run starts from the scene as loaded
            answer = self._call(self._advance_srv, 0.0)
            self._time, self._baseline = float(answer.time), int(answer.results)
            # joint_states arrive in order: once one is stamped at this time, the ones
            # published before a reset (stamped later) are behind us
            stamp = rospy.Time.from_sec(answer.time)
            with self._lock:
                while self._joint_msg.header.stamp != stamp:
                    if time.monotonic() > deadline:
                        self.close()
                        raise ExecutionError("no joint_states of the reset simulation within "
                                             f"{self.timeouts.connect:g} s")
                    self._lock.wait(0.05)

    # ------------------------------------------------------------------ plumbing
    def _proxy(self, name: str, kind: Any, *, required: bool) -> Any:
        import rospy

        try:
            rospy.wait_for_service(name, timeout=self.timeouts.connect if required else 1.0)
        except rospy.ROSException:
            if not required:
                return None
            self.close()
            raise ExecutionError(f"no service {rospy.resolve_name(name)} within "
                                 f"{self.timeouts.connect:g} s",
                                 hint="start the robot's perception services or tampbt "
                                      "sim-server; see docs/ros.md") from None
        return rospy.ServiceProxy(name, kind, persistent=True)

    def _call(self, proxy: Any, *args: Any) -> Any:
        """A service call bounded by ``timeouts.call``; RobotLost when it fails."""
        future = self._pool.submit(proxy, *args)
        try:
            return future.result(timeout=self.timeouts.call)
        except FutureTimeout:
            raise RobotLost(f"service {proxy.resolved_name} gave no answer within "
                            f"{self.timeouts.call:g} s") from None
        except Exception as error:  # rospy raises ServiceException, OSError, ...
            raise RobotLost(f"service {proxy.resolved_name} failed: "
                            f"{str(error) or type(error).__name__}") from None

    def _on_joints(self, msg: Any) -> None:
        with self._lock:
            self._joint_msg = msg
            self._lock.notify_all()

    def _transition(self, handle: Any) -> None:
        from actionlib import CommState

        if handle.get_comm_state() == CommState.DONE and handle.get_result() is not None:
            with self._lock:
                self._results += 1
                self._lock.notify_all()

    def _changed(self) -> None:
        self._cache.clear()

    # ------------------------------------------------------------------ properties
    @property
    def time(self) -> float:
        """Simulated seconds (lock step), else wall-clock seconds since the start."""
        return self._time

    @property
    def names(self) -> tuple[str, ...]:
        """Configuration names of the scene's robot."""
        return self._names

    @property
    def object_labels(self) -> tuple[str, ...]:
        """The objects the perception service reports now."""
        return tuple(self._poses())

    @property
    def world_control(self) -> _RosWorld | None:
        """The sim-server's world services, ``None`` when they are not served."""
        return self._world

    # ------------------------------------------------------------------ skills
    def follow_trajectory(self, trajectory: Trajectory) -> _Skill | _Failed:
        """A FollowJointTrajectory goal: to the base's server when the trajectory moves a
        base joint, else to the arm's."""
        from control_msgs.msg import FollowJointTrajectoryGoal

        if not trajectory.times:
            return _Failed("empty trajectory")
        base = any(n in names.BASE_JOINTS for n in trajectory.joint_names)
        client = self._base if base else self._arm
        if client is None:
            return _Failed("the robot has no mobile base (trajectory of base joints)")
        skill = _Skill(self, "follow_trajectory", names.sent_duration(trajectory))
        self._changed()
        skill._send(client, FollowJointTrajectoryGoal(
            trajectory=names.trajectory_to_msg(trajectory)))
        return skill

    def _gripper_goal(self, closing: bool) -> _Skill | _Failed:
        from control_msgs.msg import GripperCommand, GripperCommandGoal

        name = "close_gripper" if closing else "open_gripper"
        if self._gripper is None:
            return _Failed("robot has no gripper")
        skill = _Skill(self, name, 0.0)
        self._changed()
        gap = self._closed_gap if closing else self._open_gap
        skill._send(self._gripper, GripperCommandGoal(
            command=GripperCommand(position=gap, max_effort=0.0)))
        return skill

    def close_gripper(self) -> _Skill | _Failed:
        """A GripperCommand goal to the closed gap (0 for parallel fingers)."""
        return self._gripper_goal(True)

    def open_gripper(self) -> _Skill | _Failed:
        """A GripperCommand goal to the open gap."""
        return self._gripper_goal(False)

    # ------------------------------------------------------------------ state
    def _joints(self) -> dict[str, float]:
        with self._lock:
            msg = self._joint_msg
        return dict(zip(msg.name, msg.position, strict=False))

    def configuration(self) -> np.ndarray:
        """The configuration from the latest ``joint_states`` (base joints included)."""
        joints = self._joints()
        missing = [n for n in self._names if n not in joints]
        if missing:
            raise RobotLost(f"joint_states lacks {', '.join(missing)}")
        return np.array([joints[n] for n in self._names], dtype=float)

    def gripper_opening(self) -> np.ndarray:
        """Finger joint positions from ``joint_states``."""
        joints = self._joints()
        return np.array([joints.get(n, 0.0) for n in self._fingers], dtype=float)

    def base_pose(self) -> tuple[float, float, float] | None:
        """(base_x, base_y, base_yaw) from ``joint_states``, ``None`` for a fixed robot."""
        if not self._mobile:
            return None
        x, y, yaw = self.configuration()[:3]
        return (float(x), float(y), float(yaw))

    def end_effector_pose(self) -> Pose:
        """Forward kinematics of the robot model at the measured configuration."""
        return self._model.end_effector_pose(self.configuration())

    def _poses(self) -> dict[str, Pose]:
        poses = self._cache.get("poses")
        if poses is None:
            answer = self._call(self._poses_srv)
            poses = {label: names.pose_from_msg(p.pose)
                     for label, p in zip(answer.labels, answer.poses, strict=True)}
            self._cache["poses"] = poses
        return dict(poses)

    def object_pose(self, label: str) -> Pose:
        """The pose the perception service reports (KeyError when not perceived)."""
        poses = self._poses()
        if label not in poses:
            raise KeyError(f"object {label!r} is not perceived")
        return poses[label]

    def object_twist(self, label: str) -> None:
        """None: the perception services report poses only, so rest is judged by the
        poses over time (KeyError when ``label`` is not perceived)."""
        self.object_pose(label)
        return None

    def held_object(self) -> str | None:
        """The label the held-object service reports, or ``None``."""
        if "held" not in self._cache:
            answer = self._call(self._held_srv)
            self._cache["held"] = answer.message if answer.success else None
        held = self._cache["held"]
        return str(held) if held is not None else None

    # ------------------------------------------------------------------ time
    def advance(self, dt: float) -> None:
        """Lock step: the server steps ``dt``; then wait for what it published. Else
        wait ``dt`` of wall-clock time."""
        if dt < 0:
            raise ValueError(f"cannot advance by a negative time ({dt} s)")
        self._changed()
        if not self.lockstep:
            target = self._time + dt
            pause = target - (time.monotonic() - self._wall0)
            if pause > 0:
                time.sleep(pause)
            self._time = max(target, time.monotonic() - self._wall0 - 1.0)
            return
        import rospy

        answer = self._call(self._advance_srv, dt)
        stamp = rospy.Time.from_sec(answer.time)
        deadline = time.monotonic() + self.timeouts.sync
        with self._lock:
            while (self._results < answer.results - self._baseline
                   or self._joint_msg.header.stamp < stamp):
                if time.monotonic() > deadline:
                    break
                self._lock.wait(0.05)
            else:
                self._time = float(answer.time)
                return
        # A server that died between its answer and its messages fails this probe, and
        # the reason names the service instead of the lost lock step.
        self._call(self._held_srv)
        raise RobotLost(f"lock step lost: after advancing to t={answer.time:.3f} s the "
                        f"server's results or joint_states did not arrive within "
                        f"{self.timeouts.sync:g} s")

    def close(self) -> None:
        """Stop the clients (the node stays up: rospy allows one per process)."""
        for client in (getattr(self, "_arm", None), getattr(self, "_base", None),
                       getattr(self, "_gripper", None)):
            if client is not None:
                client.stop()
        sub = getattr(self, "_sub", None)
        if sub is not None:
            sub.unregister()
        model = getattr(self, "_model", None)
        if model is not None:
            model.close()
        pool = getattr(self, "_pool", None)
        if pool is not None:
            pool.shutdown(wait=False)


class _RosWorld:
    """:class:`~tampbt.robot.backend.WorldControl` through the sim-server's services."""

    def __init__(self, backend: RosBackend, perturb: Any, contacts: Any, snapshot: Any) -> None:
        self._backend = backend
        self._perturb, self._contacts, self._snapshot = perturb, contacts, snapshot

    @staticmethod
    def connect(backend: RosBackend) -> _RosWorld | None:
        from tampbt_msgs.srv import Snapshot, TakeContacts, WorldCommand

        perturb = backend._proxy(names.PERTURB, WorldCommand, required=False)
        if perturb is None:
            return None
        return _RosWorld(backend, perturb,
                         backend._proxy(names.TAKE_CONTACTS, TakeContacts, required=True),
                         backend._proxy(names.SNAPSHOT, Snapshot, required=True))

    def _command(self, command: str, label: str = "", pose: Pose | None = None,
                 size: Sequence[float] = (), rgba: Sequence[float] = ()) -> str:
        from tampbt_msgs.srv import WorldCommandRequest

        self._backend._changed()
        request = WorldCommandRequest(command=command, label=label,
                                      pose=names.pose_to_msg(pose or Pose()),
                                      size=list(size), rgba=list(rgba))
        answer = self._backend._call(self._perturb, request)
        if not answer.success:
            raise ValueError(answer.message)
        return str(answer.message)

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Teleport an object (the sim-server's ``set_object_pose``)."""
        self._command("set_object_pose", label, pose)

    def remove_object(self, label: str) -> None:
        """Take an object out of the simulation."""
        self._command("remove_object", label)

    def drop_held(self) -> str | None:
        """Let go of the held object; its label or ``None``."""
        return self._command("drop_held") or None

    def add_obstacle(self, name: str, box_size: Sequence[float], pose: Pose,
                     rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> None:
        """A static box in the simulation."""
        self._command("add_obstacle", name, pose, box_size, rgba)

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480) -> Path:
        """A PNG the server renders, written here."""
        answer = self._backend._call(self._snapshot, width, height)
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(bytes(answer.png))
        return out

    def take_contacts(self) -> list[RobotContact]:
        """The contacts the simulation saw since the last call."""
        answer = self._backend._call(self._contacts)
        return [RobotContact(c.time, c.robot_part, c.held, c.other, c.other_body, c.depth,
                             c.resting) for c in answer.contacts]
