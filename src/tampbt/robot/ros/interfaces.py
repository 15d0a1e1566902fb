"""The ROS names and types tampbt uses (docs/ros.md has the table), and conversions
between tampbt's types and ROS messages. Every name is relative: a namespace
(``ROS_NAMESPACE``, ``__ns:=``) or a remapping (``old:=new`` on the command line) moves it.
"""

from __future__ import annotations

from typing import Any

from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory
from tampbt.robot.backend import nanosecond_time, nanoseconds

ARM_ACTION = "arm_controller/follow_joint_trajectory"  # control_msgs/FollowJointTrajectory
BASE_ACTION = "base_controller/follow_joint_trajectory"  # ... on base_x, base_y, base_yaw
GRIPPER_ACTION = "gripper_controller/gripper_cmd"  # control_msgs/GripperCommand
JOINT_STATES = "joint_states"  # sensor_msgs/JointState
OBJECT_POSES = "get_object_poses"  # tampbt_msgs/GetObjectPoses
HELD_OBJECT = "held_object"  # std_srvs/Trigger: success = holding, message = label
# simulation only (tampbt sim-server)
ADVANCE = "tampbt_sim/advance"  # tampbt_msgs/Advance: lock step
RESET = "tampbt_sim/reset"  # std_srvs/Trigger: back to the scene as loaded, t = 0
PERTURB = "tampbt_sim/perturb"  # tampbt_msgs/WorldCommand
TAKE_CONTACTS = "tampbt_sim/take_contacts"  # tampbt_msgs/TakeContacts
SNAPSHOT = "tampbt_sim/snapshot"  # tampbt_msgs/Snapshot
BASE_JOINTS = ("base_x", "base_y", "base_yaw")
WORLD_FRAME = "world"


def trajectory_to_msg(trajectory: Trajectory) -> Any:
    """A ``trajectory_msgs/JointTrajectory`` (times as ``time_from_start``, ns resolution)."""
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.joint_names = list(trajectory.joint_names)
    # rounded to whole ns (rospy's from_sec truncates): the simulation in process
    # rounds the same way (tampbt.robot.backend.nanosecond_time)
    msg.points = [JointTrajectoryPoint(positions=list(row),
                                       time_from_start=rospy.Duration(*nanoseconds(t)))
                  for row, t in zip(trajectory.positions, trajectory.times, strict=True)]
    return msg


def trajectory_from_msg(msg: Any) -> Trajectory:
    """The :class:`Trajectory` of a ``trajectory_msgs/JointTrajectory``."""
    return Trajectory(tuple(msg.joint_names), tuple(tuple(p.positions) for p in msg.points),
                      tuple(p.time_from_start.to_sec() for p in msg.points))


def sent_duration(trajectory: Trajectory) -> float:
    """The duration the server sees (``time_from_start`` keeps whole nanoseconds)."""
    return nanosecond_time(trajectory.times[-1]) if trajectory.times else 0.0


def pose_to_msg(pose: Pose) -> Any:
    """A ``geometry_msgs/Pose``."""
    from geometry_msgs.msg import Point, Quaternion
    from geometry_msgs.msg import Pose as PoseMsg

    x, y, z = pose.position
    qx, qy, qz, qw = pose.quaternion
    return PoseMsg(position=Point(x, y, z), orientation=Quaternion(qx, qy, qz, qw))


def pose_from_msg(msg: Any) -> Pose:
    """The :class:`Pose` of a ``geometry_msgs/Pose``."""
    p, q = msg.position, msg.orientation
    return Pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
