"""The ROS backend end to end: a real roscore on a free port, ``tampbt sim-server`` and
``tampbt run --backend ros`` as processes, compared with the simulation in process.

The ROS tests skip when ROS 1 is not set up (scripts/ros_setup.sh), unless
TAMPBT_REQUIRE_ROS=1; the last two need no ROS (a backend without world control).
Every process is started here in its own session and stopped by its id.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netns import require_netns, two_namespaces
from tampbt.geometry.pose import Pose
from tampbt.robot.sim import SimBackend


def _ros_missing() -> str | None:
    try:
        from tampbt.robot.ros import require_ros

        require_ros()
    except Exception as error:  # UsageError naming the set-up step
        return str(error)
    if shutil.which("roscore") is None:
        return "roscore is not installed (python3-roslaunch)"
    return None


_MISSING = _ros_missing()
needs_ros = pytest.mark.skipif(
    _MISSING is not None and os.environ.get("TAMPBT_REQUIRE_ROS") != "1",
    reason=f"ROS 1 unavailable: {_MISSING}")

TAMPBT = [sys.executable, "-m", "tampbt"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[str], timeout: float = 10.0) -> None:
    """SIGTERM to the process group this test started, then SIGKILL."""
    if proc.poll() is not None:
        return
    os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(5)


def _wait_for_line(proc: subprocess.Popen[str], needle: str, timeout: float) -> str:
    import selectors

    assert proc.stdout is not None
    seen = ""
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not sel.select(0.2):
            if proc.poll() is not None:
                break
            continue
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            break
        seen += line
        if needle in line:
            return seen
    raise AssertionError(f"no {needle!r} within {timeout} s; output:\n{seen}")


@pytest.fixture(scope="module")
def ros_env(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """The master of TAMPBT_ROS_MASTER_URI (CI starts one), else a roscore of our own on
    127.0.0.1:PORT; the environment that points at it."""
    home = tmp_path_factory.mktemp("roshome")
    given = os.environ.get("TAMPBT_ROS_MASTER_URI")
    uri = given or f"http://127.0.0.1:{_free_port()}"
    env = {**os.environ, "ROS_MASTER_URI": uri, "ROS_IP": "127.0.0.1",
           "ROS_HOME": str(home), "PYTHONHASHSEED": "0"}
    env.pop("ROS_HOSTNAME", None)
    core = None if given else subprocess.Popen(
        ["roscore", "-p", uri.rsplit(":", 1)[1]], env=env, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    saved = {k: os.environ.get(k) for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")}
    try:
        # this process talks to the master too (service calls, the preemption test)
        os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"], ROS_IP="127.0.0.1",
                          ROS_HOME=str(home))
        from tampbt.errors import ExecutionError
        from tampbt.robot.ros import check_master

        deadline = time.monotonic() + 30
        while True:
            try:
                check_master(1.0)
                break
            except ExecutionError:
                if time.monotonic() > deadline or (core and core.poll() is not None):
                    raise
                time.sleep(0.3)
        yield env
    finally:
        if core is not None:
            _stop(core)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextmanager
def sim_server(env: dict[str, str], seed: int = 0) -> Iterator[subprocess.Popen[str]]:
    proc = subprocess.Popen([*TAMPBT, "sim-server", "bartender", "--seed", str(seed)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        _wait_for_line(proc, "serving bartender", 60)
        yield proc
    finally:
        _stop(proc)


def _served_poses() -> dict[str, Pose]:
    import rospy
    from tampbt_msgs.srv import GetObjectPoses

    from tampbt.robot.ros.interfaces import pose_from_msg

    rospy.wait_for_service("get_object_poses", 10)
    answer = rospy.ServiceProxy("get_object_poses", GetObjectPoses)()
    return {label: pose_from_msg(p.pose) for label, p in zip(answer.labels, answer.poses,
                                                            strict=True)}


class _Recorded(SimBackend):
    """The in-process simulation, remembering its objects' poses when the run closes it."""

    final: ClassVar[dict[str, Pose]] = {}

    def close(self) -> None:
        if hasattr(self, "_world"):
            _Recorded.final = {label: self.object_pose(label) for label in self.object_labels}
        super().close()


def _in_process(perturb: list[str], seed: int, record: Path) -> tuple[dict, dict[str, Pose]]:
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.runner import Runner, RunOptions
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    problem = load_tamp_problem(resolve_config("bartender"))
    options = RunOptions(perturbations=[Perturbation.parse(p) for p in perturb], seed=seed,
                         record_dir=record, snapshots=False)
    result = Runner(problem, options, backend_factory=lambda pr, o: _Recorded(
        pr.scene, seed=o.seed)).run()
    return result.to_json(), dict(_Recorded.final)


def _over_ros(env: dict[str, str], perturb: list[str], seed: int,
              record: Path) -> tuple[dict, dict[str, Pose], subprocess.CompletedProcess[str]]:
    args = [*TAMPBT, "run", "bartender", "--backend", "ros", "--seed", str(seed),
            "--record", str(record), "--json"]
    for p in perturb:
        args += ["--perturb", p]
    with sim_server(env, seed):
        done = subprocess.run(args, env=env, capture_output=True, text=True, timeout=600)
        poses = _served_poses() if done.returncode in (0, 1) else {}
    assert done.returncode in (0, 1), done.stderr[-3000:]
    return json.loads(done.stdout), poses, done


def _assert_close(a: object, b: object, where: str) -> None:
    """Equal structure and non-numbers; numbers within 1e-4."""
    if isinstance(a, dict) and isinstance(b, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            _assert_close(a[key], b[key], f"{where}: {key}")
    elif isinstance(a, list) and isinstance(b, list):
        assert len(a) == len(b), where
        for x, y in zip(a, b, strict=True):
            _assert_close(x, y, where)
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(a, int | float) and isinstance(b, int | float), where
        assert abs(a - b) <= 1e-4, f"{where}: {a} vs {b}"
    else:
        assert a == b, where


def _states(record: Path) -> list[dict]:
    rows = [json.loads(line) for line in (record / "states.jsonl").read_text().splitlines()]
    return [r for r in rows if r.get("type") == "state"]


@needs_ros
@pytest.mark.parametrize("perturb", [[], ["nudge@1"], ["relocate:drink_juice@8"]],
                         ids=["nominal", "nudge", "relocate"])
def test_bartender_over_ros_equals_in_process(ros_env: dict[str, str], tmp_path: Path,
                                              perturb: list[str]) -> None:
    local, local_poses = _in_process(perturb, 0, tmp_path / "sim")
    remote, remote_poses, _ = _over_ros(ros_env, perturb, 0, tmp_path / "ros")
    assert local["outcome"] == "success"
    for key in ("outcome", "reason", "replans", "ticks", "sim_time_s", "plan", "tree_status",
                "goal_verified", "unplanned_contacts"):
        assert remote[key] == local[key], key
    assert [(p["kind"], p["t"], p["applied"], p["effect"]) for p in remote["perturbations"]] == \
        [(p["kind"], p["t"], p["applied"], p["effect"]) for p in local["perturbations"]]
    if perturb:
        assert sum(remote["replans"].values()) >= 1  # the perturbation bit
    # the final poses of the objects in the served simulation are the in-process ones
    # Unloaded, the poses and states are bit-identical (measured: 0.0). Under heavy load
    # (load average 5 on 2 cores) one nudge run ended with the cola's orientation 1.1e-5
    # off, every discrete field still equal; the cause is not found yet, so the numbers
    # are compared to 1e-4 (a hundredth of a millimetre) and everything else exactly.
    assert set(remote_poses) == set(local_poses)
    for label, pose in local_poses.items():
        assert np.allclose(remote_poses[label].position, pose.position, atol=1e-4), label
        assert np.allclose(remote_poses[label].quaternion, pose.quaternion, atol=1e-4), label
    # and so was every recorded state on the way (joints, fingers, objects, held)
    remote_states, local_states = _states(tmp_path / "ros"), _states(tmp_path / "sim")
    assert len(remote_states) == len(local_states)
    for theirs, ours in zip(remote_states, local_states, strict=True):
        _assert_close(theirs, ours, where=f"state at t={ours.get('t')}")


@needs_ros
def test_a_box_ahead_halts_the_drive_over_ros_as_in_process(ros_env: dict[str, str],
                                                            tmp_path: Path) -> None:
    """obstacle:ahead stops the running drive: the node halts, its goal is cancelled and
    the base stops where it is, at the same simulated time and progress as in process.
    (Only this much is compared: the lookahead then replans later drives, and the motion
    planner's path shortcutting has a wall-clock budget, which a loaded machine can cut
    short in one run and not in the other.)"""
    local, _ = _in_process(["obstacle:ahead@8"], 0, tmp_path / "sim")
    remote, _, _ = _over_ros(ros_env, ["obstacle:ahead@8"], 0, tmp_path / "ros")
    assert remote["outcome"] == local["outcome"] == "success"
    assert remote["replans"] == local["replans"]

    def halt(summary: dict) -> list[tuple[float, str, str]]:
        return [(e["t"], e["kind"], e["message"]) for e in summary["events"]
                if e["kind"] in ("perturbation", "skill_failed")]

    stopped = halt(remote)
    assert stopped == halt(local)
    assert any("stopped at 14% of the trajectory" in m for _, _, m in stopped), stopped


@needs_ros
def test_runs_in_a_row_against_one_server_start_afresh(ros_env: dict[str, str],
                                                       tmp_path: Path) -> None:
    """Each run resets the served simulation (tampbt_sim/reset): a perturbed run, then a
    nominal one on the same server, gives the nominal run of a fresh server (so a
    campaign can run its jobs one after another over ROS)."""
    fresh, fresh_poses, _ = _over_ros(ros_env, [], 0, tmp_path / "fresh")

    def run(perturb: list[str], record: Path) -> dict:
        args = [*TAMPBT, "run", "bartender", "--backend", "ros", "--record", str(record),
                "--json"]
        for p in perturb:
            args += ["--perturb", p]
        done = subprocess.run(args, env=ros_env, capture_output=True, text=True, timeout=600)
        assert done.returncode in (0, 1), done.stderr[-2000:]
        return dict(json.loads(done.stdout))

    with sim_server(ros_env):
        first = run(["nudge@1"], tmp_path / "first")
        second = run([], tmp_path / "second")
        poses = _served_poses()
    assert first["replans"]["motion"] >= 1
    for key in ("outcome", "replans", "ticks", "sim_time_s"):
        assert second[key] == fresh[key], key
    assert poses == fresh_poses
    assert _states(tmp_path / "second") == _states(tmp_path / "fresh")


@needs_ros
def test_halting_a_trajectory_preempts_the_goal(ros_env: dict[str, str]) -> None:
    """Cancelling a running FollowJointTrajectory goal: the server reports it preempted
    and the arm stands still within 0.2 s of simulated time."""
    from tampbt.motion.trajectory import Trajectory
    from tampbt.robot.backend import SkillStatus
    from tampbt.robot.ros import RosBackend
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    scene = load_tamp_problem(resolve_config("bartender")).scene
    with sim_server(ros_env):
        robot = RosBackend(scene)
        try:
            assert robot.lockstep and robot.world_control is not None
            arm = [n for n in robot.names if not n.startswith("base_")]
            q0 = robot.configuration()[len(robot.names) - len(arm):]
            q1 = q0 + np.where(np.arange(len(arm)) < 2, 0.6, 0.0)
            skill = robot.follow_trajectory(Trajectory(tuple(arm), (tuple(q0), tuple(q1)),
                                                       (0.0, 2.0)))
            for _ in range(10):
                robot.advance(0.05)
            running = skill.state()
            assert running.status is SkillStatus.RUNNING and 0.2 < running.progress < 0.3
            moving = robot.configuration()
            robot.advance(0.05)
            assert np.max(np.abs(robot.configuration() - moving)) > 1e-3  # it was moving
            skill.cancel()
            stopped = skill.state()
            assert stopped.status is SkillStatus.CANCELLED
            assert stopped.message.startswith("preempted at t=0.550 s"), stopped.message
            for _ in range(4):
                robot.advance(0.05)  # 0.2 s of simulated time
            before = robot.configuration()
            robot.advance(0.05)
            assert np.max(np.abs(robot.configuration() - before)) < 1e-3
            assert np.max(np.abs(before - moving)) < 0.05  # it stopped near where it was
        finally:
            robot.close()


@needs_ros
def test_lost_lock_step_names_a_dead_server(ros_env: dict[str, str]) -> None:
    """An advance answered but not followed by joint_states is a lost lock step while the
    server lives, and a failed service once it has died (the race a kill can hit)."""
    from tampbt.robot.backend import RobotLost
    from tampbt.robot.ros import RosBackend
    from tampbt.robot.ros.backend import RosTimeouts
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    scene = load_tamp_problem(resolve_config("bartender")).scene
    with sim_server(ros_env) as server:
        robot = RosBackend(scene, timeouts=RosTimeouts(sync=1.5, call=5.0))
        try:
            robot.advance(0.05)
            robot._sub.unregister()  # joint_states stop arriving; the server answers on
            with pytest.raises(RobotLost, match=r"^lock step lost: after advancing"):
                robot.advance(0.05)
            # the server dies while the backend waits for what its answer promised
            kill = threading.Timer(0.5, os.killpg, (server.pid, signal.SIGKILL))
            kill.start()
            with pytest.raises(RobotLost, match=r"^service .* failed"):
                robot.advance(0.05)
            kill.join()
        finally:
            robot._sub = None
            robot.close()


@needs_ros
def test_server_killed_mid_action_fails_the_run_with_the_reason(
        ros_env: dict[str, str], tmp_path: Path) -> None:
    args = [*TAMPBT, "run", "bartender", "--backend", "ros", "--record", str(tmp_path),
            "--json"]
    with sim_server(ros_env) as server:
        run = subprocess.Popen(args, env=ros_env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            # the robot is moving once the first drive has taken a few simulated seconds
            deadline = time.monotonic() + 300
            trace = tmp_path / "trace-1.jsonl"
            while time.monotonic() < deadline and run.poll() is None:
                if trace.exists() and '"sim_t": 3' in trace.read_text():
                    break
                time.sleep(0.2)
            assert run.poll() is None, run.communicate()[1][-2000:]
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(10)
            killed = time.monotonic()
            out, err = run.communicate(timeout=120)
            took = time.monotonic() - killed
        finally:
            _stop(run)  # type: ignore[arg-type]
    assert run.returncode == 1, err[-2000:]
    summary = json.loads(out)
    assert summary["outcome"] == "failure"
    assert summary["reason"].startswith("robot lost: service"), summary["reason"]
    assert took < 60


@needs_ros
def test_sim_server_stops_on_sigterm_with_0_and_on_ctrl_c_with_130(
        ros_env: dict[str, str]) -> None:
    """SIGTERM is a service manager's stop (exit 0); Ctrl-C is an interrupt like any
    other command's: ``interrupted``, 130. Both stop serving (the master forgets the
    node's services) and exit at once: rospy's shutdown joins threads that poll every
    0.5 s, which the server no longer waits for."""
    import rosgraph

    def services() -> list[str]:
        return [name for name, _ in rosgraph.Master("/test").getSystemState()[2]]

    for sig, code in ((signal.SIGTERM, 0), (signal.SIGINT, 130)):
        with sim_server(ros_env) as server:
            os.killpg(server.pid, sig)
            out, _ = server.communicate(timeout=60)
            assert server.returncode == code, out[-3000:]
            assert "Traceback" not in out, out[-3000:]
            if sig == signal.SIGINT:
                assert out.rstrip().splitlines()[-1] == "interrupted", out[-3000:]
        assert not [name for name in services() if name.startswith("/tampbt_sim/")]


@needs_ros
def test_master_absent_is_one_line_exit_4(tmp_path: Path) -> None:
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{_free_port()}",
           "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp_path)}
    for args in (["run", "bartender", "--backend", "ros", "--record", str(tmp_path / "r")],
                 ["sim-server", "bartender"]):
        done = subprocess.run([*TAMPBT, *args], env=env, capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == 4, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: the ROS master at "), lines
        assert "unreachable" in lines[0] and "roscore" in lines[0]
    assert not (tmp_path / "r" / "summary.json").exists()


@needs_ros
def test_generated_control_msgs_match_upstream() -> None:
    """The genpy-generated control_msgs carry upstream's MD5 sums (real drivers talk to
    these clients), and each action has its seven messages."""
    import control_msgs.msg as msg

    from tampbt.robot.ros.msgs import UPSTREAM_MD5

    for full, md5 in UPSTREAM_MD5.items():
        assert getattr(msg, full.split("/")[1])._md5sum == md5, full
    for action in ("FollowJointTrajectory", "GripperCommand"):
        for part in ("Goal", "Result", "Feedback", "ActionGoal", "ActionResult",
                     "ActionFeedback", "Action"):
            assert getattr(msg, action + part)._type == f"control_msgs/{action}{part}"


# ---------------------------------------------------------------------- two hosts
ROBOT_IP, EXECUTOR_IP, MASTER_PORT = "10.214.0.1", "10.214.0.2", 11311


@pytest.fixture()
def two_hosts() -> Iterator[tuple[str, str]]:
    """Namespaces "robot" (10.214.0.1) and "executor" (10.214.0.2) joined by a veth pair;
    nothing else: no route from the default namespace to either."""
    require_netns()
    with two_namespaces(f"tbr{os.getpid() % 100000}", ROBOT_IP, EXECUTOR_IP) as hosts:
        yield hosts


@needs_ros
def test_two_hosts_executor_and_robot_in_separate_namespaces(
        two_hosts: tuple[str, str], tmp_path: Path) -> None:
    """roscore and tampbt sim-server on the "robot" host, tampbt run --backend ros on the
    "executor" host: the run succeeds over the veth, as in process."""
    robot, executor = two_hosts
    master = f"http://{ROBOT_IP}:{MASTER_PORT}"

    def env(ip: str) -> dict[str, str]:
        out = {**os.environ, "ROS_MASTER_URI": master, "ROS_IP": ip,
               "ROS_HOME": str(tmp_path / ip), "PYTHONHASHSEED": "0"}
        out.pop("ROS_HOSTNAME", None)
        return out

    logs = {name: (tmp_path / f"{name}.log").open("w") for name in ("core", "server")}
    try:
        subprocess.Popen(["ip", "netns", "exec", robot, "roscore", "-p", str(MASTER_PORT)],
                         env=env(ROBOT_IP), stdout=logs["core"], stderr=subprocess.STDOUT)
        wait = [sys.executable, "-c", "import sys, time\nfrom tampbt.robot.ros import "
                "check_master\nfor _ in range(100):\n    try:\n        check_master(1.0)\n"
                "        sys.exit(0)\n    except Exception:\n        time.sleep(0.3)\n"
                "sys.exit(1)"]
        assert subprocess.run(["ip", "netns", "exec", executor, *wait], env=env(EXECUTOR_IP),
                              timeout=120).returncode == 0, "the master never answered"
        server = subprocess.Popen(["ip", "netns", "exec", robot, *TAMPBT, "sim-server",
                                   "bartender"], env=env(ROBOT_IP), stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True)
        _wait_for_line(server, "serving bartender", 90)
        done = subprocess.run(["ip", "netns", "exec", executor, *TAMPBT, "run", "bartender",
                               "--backend", "ros", "--record", str(tmp_path / "run"),
                               "--json"], env=env(EXECUTOR_IP), capture_output=True,
                              text=True, timeout=600)
    finally:
        for log in logs.values():
            log.close()
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads(done.stdout)
    assert summary["outcome"] == "success" and summary["replans"] == {"motion": 0, "task": 0}


@needs_ros
@given(st.floats(min_value=0.0, max_value=1e5, allow_nan=False, allow_infinity=False))
@settings(max_examples=300, deadline=None)
def test_trajectory_times_cross_ros_unchanged(t: float) -> None:
    """A time on the nanosecond grid the simulation uses survives a JointTrajectoryPoint's
    serialisation exactly; the grid moves a time by at most half a nanosecond."""
    from io import BytesIO

    import rospy
    from trajectory_msgs.msg import JointTrajectoryPoint

    from tampbt.robot.backend import nanosecond_time, nanoseconds

    grid = nanosecond_time(t)
    assert abs(grid - t) <= 5e-10 + 1e-15 * t
    assert nanosecond_time(grid) == grid
    buffer = BytesIO()
    JointTrajectoryPoint(time_from_start=rospy.Duration(*nanoseconds(t))).serialize(buffer)
    back = JointTrajectoryPoint().deserialize(buffer.getvalue())
    assert back.time_from_start.to_sec() == grid


class _RealRobotLike(SimBackend):
    """The simulation seen as a real robot: no world control (no perturbations, pictures
    or contacts)."""

    @property
    def world_control(self) -> None:  # type: ignore[override]
        return None


def _real_robot_runner(perturb: list[str], record: Path):  # type: ignore[no-untyped-def]
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.runner import Runner, RunOptions
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    problem = load_tamp_problem(resolve_config("bartender"))
    options = RunOptions(perturbations=[Perturbation.parse(p) for p in perturb],
                         record_dir=record)
    return Runner(problem, options,
                  backend_factory=lambda pr, o: _RealRobotLike(pr.scene, seed=o.seed))


def test_perturbations_need_world_control(tmp_path: Path) -> None:
    from tampbt.errors import UsageError

    with pytest.raises(UsageError, match="perturbations need a simulated world"):
        _real_robot_runner(["nudge@1"], tmp_path / "p").run()
    assert not (tmp_path / "p" / "summary.json").exists()


def test_a_backend_without_world_control_runs_without_pictures(tmp_path: Path) -> None:
    result = _real_robot_runner([], tmp_path / "r").run()
    assert result.outcome == "success", result.reason
    assert not (tmp_path / "r" / "snapshots").exists()
