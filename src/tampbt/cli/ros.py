"""``tampbt sim-server``: serve the pybullet simulation of a scenario over ROS 1."""

from __future__ import annotations

import argparse
import signal
import threading

from tampbt.scenarios import EXAMPLES, resolve_config

SERVER_HELP = f"""\
Loads SCENARIO's scene into the pybullet simulation and serves it on the ROS master of
the environment (ROS_MASTER_URI, ROS_IP/ROS_HOSTNAME) as a robot's drivers would:
control_msgs/FollowJointTrajectory on arm_controller/follow_joint_trajectory and (mobile
robot) base_controller/follow_joint_trajectory, control_msgs/GripperCommand on
gripper_controller/gripper_cmd, sensor_msgs/JointState on joint_states, the perception
services get_object_poses and held_object; and the simulation's own: tampbt_sim/advance
(lock step: simulated time passes only when the executor asks), tampbt_sim/perturb (world
commands that perturbations use), tampbt_sim/take_contacts, tampbt_sim/snapshot.
docs/ros.md has every name, type and frame.

Then `tampbt run SCENARIO --backend ros` executes the trees against it, with the same
outcome as the simulation in process for the same --seed. Runs until SIGTERM (a service
manager's stop: exit 0) or Ctrl-C (SIGINT: `interrupted`, exit 130).

SCENARIO is a TAMP configuration file (docs/tamp.md) or a built-in example:
  {", ".join(EXAMPLES)}

exit codes: 0 stopped by SIGTERM, 2 bad input, 4 the ROS master is unreachable, 130
interrupted (Ctrl-C).
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sim-server``."""
    parser = subparsers.add_parser("sim-server", help="serve the simulation over ROS 1",
                                   description=SERVER_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", metavar="SCENARIO")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the simulation (the executor's --seed)")
    parser.set_defaults(handler=serve)


def serve(args: argparse.Namespace) -> int:
    """Handler of ``tampbt sim-server``."""
    from tampbt.robot.ros import require_ros

    require_ros()
    from tampbt.robot.ros.server import SimServer
    from tampbt.tamp.problem import load_tamp_problem

    problem = load_tamp_problem(resolve_config(args.scenario))
    stop = threading.Event()
    stopped_by: list[int] = []

    def stop_serving(signum: int, _frame: object) -> None:
        stopped_by.append(signum)
        stop.set()

    server = SimServer(problem.scene, seed=args.seed)
    for sig in (signal.SIGINT, signal.SIGTERM):  # until here Ctrl-C raises where it lands
        signal.signal(sig, stop_serving)
    try:
        import rosgraph
        import rospy

        print(f"serving {args.scenario} on {rosgraph.get_master_uri()} as node "
              f"{rospy.get_name()}", flush=True)
        while not stop.wait(0.2):
            pass
    finally:
        server.close()
    if stopped_by and stopped_by[0] == signal.SIGINT:
        raise KeyboardInterrupt  # Ctrl-C: `interrupted`, exit 130, as every command
    return 0
