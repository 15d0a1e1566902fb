"""Message, action and service definitions Debian does not ship, generated with genpy.

``control_msgs`` (the FollowJointTrajectory and GripperCommand actions real drivers
serve: same package, type and field names as the upstream package, so the MD5 sums,
checked here, match and real drivers interoperate) and ``tampbt_msgs`` (the lock-step,
perception and world services of ``tampbt sim-server``, docs/ros.md).

Each ``.action`` is split into its seven messages as actionlib's genaction does (Goal,
Result, Feedback, and the ActionGoal/ActionResult/ActionFeedback/Action wrappers), then
Debian's ``genmsg_py.py``/``gensrv_py.py`` write the Python modules. Run by
``scripts/ros_setup.sh``::

    python -m tampbt.robot.ros.msgs OUT_DIR     # OUT_DIR/control_msgs, OUT_DIR/tampbt_msgs
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

GENPY = Path("/usr/lib/genpy")
SHARE = Path("/usr/share")
DEBIAN_PYTHON = "/usr/bin/python3"  # the interpreter Debian's genpy is installed for

# control_msgs 1.5 (ROS 1 noetic), fields as published; comments are ours.
CONTROL_ACTIONS = {
    "FollowJointTrajectory": (
        "trajectory_msgs/JointTrajectory trajectory\n"
        "JointTolerance[] path_tolerance\n"
        "JointTolerance[] goal_tolerance\n"
        "duration goal_time_tolerance\n",
        "int32 error_code\n"
        "int32 SUCCESSFUL = 0\n"
        "int32 INVALID_GOAL = -1\n"
        "int32 INVALID_JOINTS = -2\n"
        "int32 OLD_HEADER_TIMESTAMP = -3\n"
        "int32 PATH_TOLERANCE_VIOLATED = -4\n"
        "int32 GOAL_TOLERANCE_VIOLATED = -5\n"
        "string error_string\n",
        "Header header\n"
        "string[] joint_names\n"
        "trajectory_msgs/JointTrajectoryPoint desired\n"
        "trajectory_msgs/JointTrajectoryPoint actual\n"
        "trajectory_msgs/JointTrajectoryPoint error\n",
    ),
    "GripperCommand": (
        "GripperCommand command\n",
        "float64 position\nfloat64 effort\nbool stalled\nbool reached_goal\n",
        "float64 position\nfloat64 effort\nbool stalled\nbool reached_goal\n",
    ),
}
CONTROL_MESSAGES = {
    "JointTolerance": "string name\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n",
    "GripperCommand": "float64 position\nfloat64 max_effort\n",
}
# The upstream packages' sums (rosserial's generated headers of control_msgs 1.5).
UPSTREAM_MD5 = {
    "control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
    "control_msgs/FollowJointTrajectoryGoal": "69636787b6ecbde4d61d711979bc7ecb",
    "control_msgs/FollowJointTrajectoryResult": "493383b18409bfb604b4e26c676401d2",
    "control_msgs/GripperCommandAction": "950b2a6ebe831f5d4f4ceaba3d8be01e",
    "control_msgs/GripperCommandGoal": "86fd82f4ddc48a4cb6856cfa69217e43",
    "control_msgs/GripperCommandResult": "e4cbff56d3562bcf113da5a5adeef91f",
}

TAMPBT_MESSAGES = {
    # one contact of the robot (or its held object) seen during a window of time
    "Contact": ("float64 time\nstring robot_part\nbool held\nstring other\n"
                "string other_body\nfloat64 depth\nbool resting\n"),
}
TAMPBT_SERVICES = {
    # lock step: let dt of simulated time pass; the time after, and how many action
    # results the server has published since it started (the client waits for them)
    "Advance": "float64 dt\n---\nfloat64 time\nuint32 results\n",
    # perception: every object seen now (a removed one is absent), in frame "world"
    "GetObjectPoses": "---\nstring[] labels\ngeometry_msgs/PoseStamped[] poses\n",
    # world control (simulation only): set_object_pose, remove_object, drop_held,
    # add_obstacle (label = its name, size = full extents, rgba)
    "WorldCommand": ("string command\nstring label\ngeometry_msgs/Pose pose\n"
                     "float64[] size\nfloat64[] rgba\n---\nbool success\nstring message\n"),
    "TakeContacts": "---\nContact[] contacts\n",
    # a PNG picture of the simulation (the scene's camera)
    "Snapshot": "uint32 width\nuint32 height\n---\nuint8[] png\n",
}


def split_action(name: str, goal: str, result: str, feedback: str) -> dict[str, str]:
    """The seven messages of action ``name``, as actionlib's genaction makes them."""
    return {
        f"{name}Goal": goal,
        f"{name}Result": result,
        f"{name}Feedback": feedback,
        f"{name}ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{name}Goal goal\n",
        f"{name}ActionResult": (f"Header header\nactionlib_msgs/GoalStatus status\n"
                                f"{name}Result result\n"),
        f"{name}ActionFeedback": (f"Header header\nactionlib_msgs/GoalStatus status\n"
                                  f"{name}Feedback feedback\n"),
        f"{name}Action": (f"{name}ActionGoal action_goal\n{name}ActionResult action_result\n"
                          f"{name}ActionFeedback action_feedback\n"),
    }


def _run(args: list[str]) -> None:
    done = subprocess.run(args, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"error: {' '.join(args[:3])} ...: {done.stderr.strip()[-800:]}")


def generate(out: Path) -> None:
    """Write the Python modules of control_msgs and tampbt_msgs into ``out``."""
    if not (GENPY / "genmsg_py.py").exists():
        raise SystemExit(f"error: {GENPY}/genmsg_py.py is missing (hint: apt-get install "
                         "python3-genpy)")
    with tempfile.TemporaryDirectory(prefix="tampbt-msgs-") as tmp:
        src = Path(tmp)
        packages: dict[str, tuple[dict[str, str], dict[str, str]]] = {
            "control_msgs": ({**CONTROL_MESSAGES, **{
                k: v for name, parts in CONTROL_ACTIONS.items()
                for k, v in split_action(name, *parts).items()}}, {}),
            "tampbt_msgs": (TAMPBT_MESSAGES, TAMPBT_SERVICES),
        }
        includes = [f"-I{pkg}:{SHARE / pkg / 'msg'}" for pkg in (
            "std_msgs", "actionlib_msgs", "trajectory_msgs", "geometry_msgs")]
        for package, (messages, services) in packages.items():
            for kind, defs in (("msg", messages), ("srv", services)):
                folder = src / package / kind
                folder.mkdir(parents=True)
                for name, text in defs.items():
                    (folder / f"{name}.{kind}").write_text(text)
            includes.append(f"-I{package}:{src / package / 'msg'}")
        for package, (messages, services) in packages.items():
            target = out / package
            shutil.rmtree(target, ignore_errors=True)
            for kind, defs, tool in (("msg", messages, "genmsg_py.py"),
                                     ("srv", services, "gensrv_py.py")):
                if not defs:
                    continue
                files = sorted(str(p) for p in (src / package / kind).iterdir())
                dest = target / kind
                _run([DEBIAN_PYTHON, str(GENPY / tool), "-p", package, "-o", str(dest),
                      *includes, *files])
                _run([DEBIAN_PYTHON, str(GENPY / tool), "--initpy", "-p", package,
                      "-o", str(dest)])
            (target / "__init__.py").write_text("")


def check_md5(out: Path) -> list[str]:
    """The generated control_msgs types whose MD5 sum differs from upstream's."""
    sys.path.insert(0, str(out))
    try:
        importlib.invalidate_caches()
        msg = importlib.import_module("control_msgs.msg")
        wrong = []
        for full, md5 in UPSTREAM_MD5.items():
            got = getattr(msg, full.split("/")[1])._md5sum
            if got != md5:
                wrong.append(f"{full}: {got} (upstream {md5})")
        return wrong
    finally:
        sys.path.remove(str(out))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path, help="folder for control_msgs/ and tampbt_msgs/")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    generate(args.out)
    wrong = check_md5(args.out)
    if wrong:
        print("error: generated MD5 sums differ from upstream control_msgs: "
              + "; ".join(wrong), file=sys.stderr)
        return 1
    print(f"control_msgs and tampbt_msgs generated in {args.out} "
          f"({len(UPSTREAM_MD5)} MD5 sums equal upstream's)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
