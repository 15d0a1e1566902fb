"""The ROS backend's cost against the simulation in process, measured in the same run.

* Per skill: a FollowJointTrajectory goal (a 0.2 s arm move) and a GripperCommand goal
  (open), each ``--goals`` times, through ``RosBackend`` against ``tampbt sim-server``
  (wall time of goal sent -> accepted, of each lock-step ``advance(0.05)`` until the
  result, and of the whole goal), and the same skills on ``SimBackend`` in process.
* actionlib's servers: goal sent -> result for a goal that succeeds at once, served by
  rospy's ``SimpleActionServer`` (its executor thread waits on a condition with a 0.1 s
  timeout) and by the plain ``ActionServer`` tampbt's sim-server uses.
* The whole bartender run (``tampbt run bartender --json``, planning included) with
  ``--backend sim`` and ``--backend ros``, ``--runs`` times each, alternately.

Starts its own roscore on a free port; stops everything it started by its id. Prints a
table and writes bench/results/ros.json.

Usage: python bench/ros.py [--goals N] [--runs R]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent / "results" / "ros.json"
TAMPBT = [sys.executable, "-m", "tampbt"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)


def _server(env: dict[str, str]) -> subprocess.Popen[bytes]:
    proc = subprocess.Popen([*TAMPBT, "sim-server", "bartender"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    assert proc.stdout is not None
    line = proc.stdout.readline().decode()
    if "serving" not in line:
        _stop(proc)
        raise SystemExit(f"sim-server did not start: {line}")
    return proc


def _ms(values: list[float]) -> dict[str, float]:
    return {"median_ms": round(statistics.median(values) * 1000, 3),
            "p90_ms": round(float(np.percentile(values, 90)) * 1000, 3),
            "n": len(values)}


def _skills(robot: object, goals: int) -> dict[str, dict[str, float]]:
    """Goal round trips on ``robot`` (a RosBackend or a SimBackend)."""
    from tampbt.motion.trajectory import Trajectory
    from tampbt.robot.backend import SkillStatus

    names = list(robot.names)  # type: ignore[attr-defined]
    arm = [n for n in names if not n.startswith("base_")]
    offset = len(names) - len(arm)
    start, advance, whole = [], [], []
    for kind in ("trajectory", "gripper"):
        for i in range(goals):
            q0 = robot.configuration()[offset:]  # type: ignore[attr-defined]
            q1 = q0 + (0.05 if i % 2 == 0 else -0.05)
            t0 = time.perf_counter()
            if kind == "trajectory":
                handle = robot.follow_trajectory(  # type: ignore[attr-defined]
                    Trajectory(tuple(arm), (tuple(q0), tuple(q1)), (0.0, 0.2)))
            else:
                handle = robot.open_gripper()  # type: ignore[attr-defined]
            t1 = time.perf_counter()
            start.append(t1 - t0)
            while handle.state().status is SkillStatus.RUNNING:
                a0 = time.perf_counter()
                robot.advance(0.05)  # type: ignore[attr-defined]
                advance.append(time.perf_counter() - a0)
            whole.append(time.perf_counter() - t0)
            assert handle.state().status is SkillStatus.SUCCEEDED, handle.state()
    return {"goal_sent_to_accepted": _ms(start), "advance_0.05s": _ms(advance),
            "goal_sent_to_result": _ms(whole)}


def _actionlib_servers(goals: int) -> dict[str, dict[str, float]]:
    """A goal that succeeds at once: SimpleActionServer against ActionServer."""
    import actionlib
    import rospy
    from control_msgs.msg import GripperCommandAction, GripperCommandGoal

    def simple_cb(_: object) -> None:
        simple.set_succeeded()

    def plain_cb(handle: object) -> None:
        handle.set_accepted()  # type: ignore[attr-defined]
        handle.set_succeeded()  # type: ignore[attr-defined]

    simple = actionlib.SimpleActionServer("bench/simple", GripperCommandAction, simple_cb,
                                          auto_start=False)
    simple.start()
    plain = actionlib.ActionServer("bench/plain", GripperCommandAction, plain_cb,
                                   auto_start=False)
    plain.start()
    out = {}
    for name in ("simple", "plain"):
        client = actionlib.SimpleActionClient(f"bench/{name}", GripperCommandAction)
        client.wait_for_server(rospy.Duration(10))
        took = []
        for _ in range(goals):
            t0 = time.perf_counter()
            client.send_goal(GripperCommandGoal())
            client.wait_for_result(rospy.Duration(5))
            took.append(time.perf_counter() - t0)
        out[f"{name}_action_server"] = _ms(took)
    return out


def _run(env: dict[str, str], backend: str) -> dict[str, float]:
    server = _server(env) if backend == "ros" else None
    try:
        t0 = time.perf_counter()
        done = subprocess.run([*TAMPBT, "run", "bartender", "--backend", backend, "--json",
                               "--record", f"/tmp/tampbt-bench-ros-{backend}"], env=env,
                              capture_output=True, text=True, timeout=900)
        wall = time.perf_counter() - t0
    finally:
        if server is not None:
            _stop(server)
    if done.returncode != 0:
        raise SystemExit(f"run --backend {backend} failed: {done.stderr[-1500:]}")
    summary = json.loads(done.stdout)
    return {"process_wall_s": round(wall, 3), "run_wall_s": summary["wall_time_s"],
            "ticks": summary["ticks"], "sim_time_s": summary["sim_time_s"],
            "outcome": summary["outcome"]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--goals", type=int, default=20)
    parser.add_argument("--runs", type=int, default=2)
    args = parser.parse_args()

    from tampbt.robot.ros import check_master
    from tampbt.robot.ros.backend import RosBackend
    from tampbt.robot.sim import SimBackend
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    port = _free_port()
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_HOME": f"/tmp/tampbt-bench-ros-{port}", "PYTHONHASHSEED": "0"}
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        for _ in range(100):
            try:
                check_master(1.0)
                break
            except Exception:
                time.sleep(0.3)
        scene = load_tamp_problem(resolve_config("bartender")).scene
        results: dict[str, object] = {"machine": platform.processor() or platform.machine(),
                                      "python": platform.python_version()}
        with SimBackend(scene) as sim:
            results["in_process"] = _skills(sim, args.goals)
        server = _server(env)
        try:
            robot = RosBackend(scene)
            results["ros"] = _skills(robot, args.goals)
            robot.close()
        finally:
            _stop(server)
        results["actionlib"] = _actionlib_servers(args.goals)
        runs: dict[str, list[dict[str, float]]] = {"sim": [], "ros": []}
        for _ in range(args.runs):
            for backend in ("sim", "ros"):
                runs[backend].append(_run(env, backend))
        results["bartender"] = runs
        best = {b: min(r["run_wall_s"] for r in rs) for b, rs in runs.items()}
        results["bartender_ros_over_sim"] = round(best["ros"] / best["sim"], 3)
    finally:
        _stop(core)  # type: ignore[arg-type]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(results, indent=1) + "\n")
    print(f"{'':28} {'in process':>14} {'ROS':>14}   (median ms)")
    for key in ("goal_sent_to_accepted", "advance_0.05s", "goal_sent_to_result"):
        print(f"{key:28} {results['in_process'][key]['median_ms']:14.3f} "  # type: ignore[index]
              f"{results['ros'][key]['median_ms']:14.3f}")  # type: ignore[index]
    for key, value in results["actionlib"].items():  # type: ignore[attr-defined]
        print(f"{key:28} goal -> result {value['median_ms']:.1f} ms (p90 {value['p90_ms']:.1f})")
    for backend, rs in runs.items():
        print(f"bartender --backend {backend:4} run wall " + ", ".join(
            f"{r['run_wall_s']:.1f} s" for r in rs) + f" ({rs[0]['ticks']} ticks)")
    print(f"ROS / in process (best run wall): {results['bartender_ros_over_sim']}")
    print(f"written to {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
