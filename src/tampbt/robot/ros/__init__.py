"""tampbt.robot.ros: the robot over ROS 1 (docs/ros.md).

:class:`RosBackend` is a :class:`~tampbt.robot.backend.RobotBackend` whose skills are
actionlib clients of the interfaces robot drivers serve (control_msgs
FollowJointTrajectory for the arm and for the base's planar joints, control_msgs
GripperCommand), whose state comes from ``joint_states`` and whose perception is a
service; :class:`SimServer` (``tampbt sim-server``) serves the pybullet simulation as
those interfaces, in lock step with the executor. Both need ROS 1's Python packages
(``scripts/ros_setup.sh``); importing this package does not.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tampbt.errors import ExecutionError, UsageError

if TYPE_CHECKING:
    from tampbt.robot.ros.backend import RosBackend, RosTimeouts
    from tampbt.robot.ros.server import SimServer

__all__ = ["RosBackend", "RosTimeouts", "SimServer", "check_master", "require_ros"]


def require_ros() -> None:
    """A :class:`UsageError` unless rospy, actionlib and the generated messages import."""
    try:
        import actionlib  # noqa: F401
        import control_msgs.msg  # noqa: F401
        import rospy  # noqa: F401
        import tampbt_msgs.srv  # noqa: F401
    except ImportError as error:
        raise UsageError(f"ROS 1 is not set up for this Python ({error})",
                         hint="run scripts/ros_setup.sh (Debian's ROS packages, generated "
                              "control_msgs and tampbt_msgs)") from None


def check_master(timeout_s: float = 3.0) -> str:
    """The ROS master's URI once it answers; :class:`ExecutionError` (exit code 4) when it
    does not within ``timeout_s``."""
    import os
    import socket
    import xmlrpc.client

    uri = os.environ.get("ROS_MASTER_URI", "http://localhost:11311")
    previous = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout_s)
    try:
        answer: Any = xmlrpc.client.ServerProxy(uri).getPid("/tampbt")
        if answer[0] != 1:
            raise OSError("it answered getPid with an error")
    except (OSError, xmlrpc.client.Error, ValueError) as error:
        raise ExecutionError(f"the ROS master at {uri} is unreachable ({error})",
                             hint="start roscore, or set ROS_MASTER_URI (and ROS_IP) to "
                                  "the master's host") from None
    finally:
        socket.setdefaulttimeout(previous)
    return uri


def __getattr__(name: str) -> Any:
    if name in ("RosBackend", "RosTimeouts"):
        from tampbt.robot.ros import backend

        return getattr(backend, name)
    if name == "SimServer":
        from tampbt.robot.ros.server import SimServer

        return SimServer
    raise AttributeError(f"module 'tampbt.robot.ros' has no attribute {name!r}")
