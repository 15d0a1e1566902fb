"""``tampbt sim-server``'s FollowJointTrajectory and GripperCommand servers behave as
ros_control's joint_trajectory_controller and gripper_action_controller do (docs/ros.md,
"Against ros_control"), driven by a plain rospy client: no tampbt executor, no
``RosBackend``.

The client runs in a process of its own (rospy allows one node per process, and the
tests of test_ros.py keep theirs pointed at their own master); it runs every case against
one sim-server, each from a fresh simulation (``tampbt_sim/reset``), and reports each
case's outcome, which the tests below assert. Time passes in lock step
(``tampbt_sim/advance``): every wait is for an event (a goal's acceptance, its result, the
joint_states or feedback stamped at the time just reached), bounded in wall-clock time.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from test_ros import needs_ros, sim_server
from test_ros import ros_env as ros_env  # the fixture: a roscore of this module's own

WAIT_S = 10.0  # wall-clock bound of every wait for an event
STEP = 0.05  # simulated seconds per lock step
ARM = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


# ---------------------------------------------------------------------- the client
class _Client:
    """A plain rospy client of the sim-server: SimpleActionClients, joint_states, the
    lock-step and world services."""

    def __init__(self) -> None:
        import actionlib
        import rospy
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
        from sensor_msgs.msg import JointState
        from std_srvs.srv import Trigger
        from tampbt_msgs.srv import Advance, WorldCommand

        rospy.init_node("ros_control_test_client", anonymous=True, disable_signals=True)
        self.cond = threading.Condition()
        self.joint_msg: Any = None
        self.feedback: list[Any] = []
        self.arm = actionlib.SimpleActionClient("arm_controller/follow_joint_trajectory",
                                                FollowJointTrajectoryAction)
        self.base = actionlib.SimpleActionClient("base_controller/follow_joint_trajectory",
                                                 FollowJointTrajectoryAction)
        self.gripper = actionlib.SimpleActionClient("gripper_controller/gripper_cmd",
                                                    GripperCommandAction)
        for client in (self.arm, self.base, self.gripper):
            assert client.wait_for_server(rospy.Duration.from_sec(WAIT_S))
        for name in ("tampbt_sim/advance", "tampbt_sim/reset", "tampbt_sim/perturb"):
            rospy.wait_for_service(name, WAIT_S)
        self._advance = rospy.ServiceProxy("tampbt_sim/advance", Advance, persistent=True)
        self._reset = rospy.ServiceProxy("tampbt_sim/reset", Trigger)
        self.perturb = rospy.ServiceProxy("tampbt_sim/perturb", WorldCommand)
        self._sub = rospy.Subscriber("joint_states", JointState, self._on_joints,
                                     queue_size=100)
        self.results = 0
        self.time = 0.0

    def _on_joints(self, msg: Any) -> None:
        with self.cond:
            self.joint_msg = msg
            self.cond.notify_all()

    def _on_feedback(self, fb: Any) -> None:
        with self.cond:
            self.feedback.append(fb)
            self.cond.notify_all()

    def _wait(self, done: Callable[[], bool], what: str) -> None:
        with self.cond:
            if not self.cond.wait_for(done, WAIT_S):
                raise AssertionError(f"no {what} within {WAIT_S} s")

    def reset(self) -> None:
        """A fresh simulation at t = 0; no goal of a former case runs on."""
        for client in (self.arm, self.base, self.gripper):
            client.stop_tracking_goal()
        self._reset()
        self.advance(0.0)

    def advance(self, dt: float) -> bool:
        """One lock step; whether a goal ended (or was refused) in it. Returns once the
        joint_states (and the feedback of running goals) of the new time arrived."""
        import rospy

        answer = self._advance(dt)
        stamp = rospy.Time.from_sec(answer.time)
        self._wait(lambda: self.joint_msg is not None and self.joint_msg.header.stamp == stamp,
                   f"joint_states stamped {answer.time}")
        ended = answer.results != self.results
        self.results, self.time = int(answer.results), float(answer.time)
        return ended

    def wait_feedback(self) -> Any:
        """The trajectory feedback stamped at the current time."""
        import rospy

        stamp = rospy.Time.from_sec(self.time)
        self._wait(lambda: bool(self.feedback) and self.feedback[-1].header.stamp == stamp,
                   f"feedback stamped {self.time}")
        return self.feedback[-1]

    def joints(self) -> dict[str, float]:
        with self.cond:
            return dict(zip(self.joint_msg.name, self.joint_msg.position, strict=True))

    def arm_now(self) -> list[float]:
        now = self.joints()
        return [now[n] for n in ARM]

    def gap(self) -> float:
        now = self.joints()
        return sum(now[n] for n in FINGERS)

    def send(self, client: Any, goal: Any) -> None:
        """Send ``goal`` and wait until the server accepted or refused it (then it starts
        at the simulated time it arrived in)."""
        from actionlib import SimpleGoalState

        self.feedback = []
        decided = threading.Event()
        feedback = self._on_feedback if client is not self.gripper else None
        client.send_goal(goal, done_cb=lambda *_: decided.set(),
                         active_cb=decided.set, feedback_cb=feedback)
        assert decided.wait(WAIT_S), "the goal was neither accepted nor refused"
        assert client.simple_state != SimpleGoalState.PENDING

    def outcome(self, client: Any) -> tuple[int, Any]:
        """The goal's final status and result (after the lock step that ended it)."""
        assert client.wait_for_result(__import__("rospy").Duration.from_sec(WAIT_S))
        return client.get_state(), client.get_result()

    def run(self, client: Any, limit: float, *, feedback: bool = False) -> tuple[int, Any]:
        """Lock steps until the running goal ends (``limit`` simulated s at most)."""
        start = self.time
        while self.time - start < limit:
            if self.advance(STEP):
                return self.outcome(client)
            if feedback:
                self.wait_feedback()
        raise AssertionError(f"the goal did not end within {limit} s")


def _trajectory(joints: tuple[str, ...], points: list[tuple[list[float], float]]) -> Any:
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    return JointTrajectory(joint_names=list(joints), points=[
        JointTrajectoryPoint(positions=q, time_from_start=rospy.Duration.from_sec(t))
        for q, t in points])


def _goal(points: list[tuple[list[float], float]], *, joints: tuple[str, ...] = ARM,
          path: dict[str, float] | None = None, goal: dict[str, float] | None = None,
          goal_time: float = 0.0) -> Any:
    import rospy
    from control_msgs.msg import FollowJointTrajectoryGoal, JointTolerance

    return FollowJointTrajectoryGoal(
        trajectory=_trajectory(joints, points),
        path_tolerance=[JointTolerance(name=n, position=v) for n, v in (path or {}).items()],
        goal_tolerance=[JointTolerance(name=n, position=v) for n, v in (goal or {}).items()],
        goal_time_tolerance=rospy.Duration.from_sec(goal_time))


def _moved(q: list[float], **delta: float) -> list[float]:
    """``q`` with ``jN=d`` added to panda_jointN."""
    out = list(q)
    for key, d in delta.items():
        out[int(key[1:]) - 1] += d
    return out


# ---------------------------------------------------------------------- the cases
def _case_invalid_goals_are_rejected(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    q = c.arm_now()
    codes = {}
    for name, goal, client in (
            ("unknown joint", _goal([([*q, 0.0], 1.0)], joints=(*ARM, "nope")), c.arm),
            ("base joint to the arm", _goal([([0.0], 1.0)], joints=("base_x",)), c.arm),
            ("arm joint to the base", _goal([(q, 1.0)]), c.base),
            ("joint named twice", _goal([([*q, q[0]], 1.0)], joints=(*ARM, ARM[0])), c.arm),
            ("positions short", _goal([(q[:3], 1.0)]), c.arm),
            ("time decreases", _goal([(q, 1.0), (q, 0.5)]), c.arm),
            ("no points", _goal([]), c.arm)):
        c.send(client, goal)
        state, result = c.outcome(client)
        assert state == GoalStatus.REJECTED, (name, state)
        codes[name] = (result.error_code, result.error_string)
    assert codes["unknown joint"][0] == -2 and "'nope'" in codes["unknown joint"][1]
    for name in ("base joint to the arm", "arm joint to the base", "joint named twice"):
        assert codes[name][0] == -2, (name, codes[name])
    for name in ("positions short", "time decreases", "no points"):
        assert codes[name][0] == -1, (name, codes[name])
    c.advance(0.0)  # the refusals counted
    assert not c.advance(STEP)  # and nothing was left running
    return codes


def _case_single_point_is_interpolated_with_feedback(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    q0 = c.arm_now()
    target = _moved(q0, j1=0.3, j2=0.5)  # a step far over the 0.15 rad path tolerance
    start = c.time
    c.send(c.arm, _goal([(target, 1.5)]))
    seen = []
    while True:
        if c.advance(STEP):
            break
        fb = c.wait_feedback()
        seen.append(fb)
        assert c.time - start < 3.0
    state, result = c.outcome(c.arm)
    assert state == GoalStatus.SUCCEEDED and result.error_code == 0, result
    assert 1.5 - 1e-9 <= c.time - start <= 2.5
    assert max(abs(a - b) for a, b in zip(c.arm_now(), target, strict=True)) < 0.01
    assert len(seen) >= 29
    for fb in seen:
        assert tuple(fb.joint_names) == ARM
        t = fb.desired.time_from_start.to_sec()
        f = min(t / 1.5, 1.0)
        for i in range(7):  # desired: linear from where the arm was to the point
            assert abs(fb.desired.positions[i] - (q0[i] + f * (target[i] - q0[i]))) < 1e-9
            assert abs(fb.error.positions[i] -
                       (fb.desired.positions[i] - fb.actual.positions[i])) < 1e-12
            assert abs(fb.error.positions[i]) < 0.15
    mid = seen[len(seen) // 2]
    assert 0.2 < (mid.desired.positions[1] - q0[1]) / 0.5 < 0.8
    assert abs(mid.desired.velocities[1] - 0.5 / 1.5) < 1e-9
    return {"feedback": len(seen), "ended_after": c.time - start}


def _case_a_point_at_time_zero_is_a_step(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    c.send(c.arm, _goal([(_moved(c.arm_now(), j2=0.5), 0.0)]))
    state, result = c.run(c.arm, 1.0)
    assert state == GoalStatus.ABORTED and result.error_code == -4, result
    return {"error_string": result.error_string}


def _case_path_tolerance(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    out = {}
    q0 = c.arm_now()
    fast = [(q0, 0.0), (_moved(q0, j1=1.0), 0.05)]  # the arm cannot keep up
    c.send(c.arm, _goal(fast))
    state, result = c.run(c.arm, 2.0)
    assert state == GoalStatus.ABORTED and result.error_code == -4, result
    out["fast, default"] = result.error_string
    c.reset()
    c.send(c.arm, _goal(fast, path={n: -1.0 for n in ARM}, goal_time=3.0))  # unchecked
    state, result = c.run(c.arm, 4.0)
    assert state == GoalStatus.SUCCEEDED and result.error_code == 0, result
    c.reset()
    q0 = c.arm_now()
    slow = [(q0, 0.0), (_moved(q0, j1=0.3), 2.0)]  # followed well within 0.15 rad ...
    c.send(c.arm, _goal(slow, path={"panda_joint1": 1e-4}))  # ... not within 0.1 mrad
    state, result = c.run(c.arm, 3.0)
    assert state == GoalStatus.ABORTED and result.error_code == -4, result
    assert "panda_joint1" in result.error_string and "tolerance 0.0001" in \
        result.error_string, result.error_string
    out["slow, 1e-4"] = result.error_string
    c.reset()
    c.send(c.arm, _goal(slow))
    state, result = c.run(c.arm, 4.0)
    assert state == GoalStatus.SUCCEEDED, result
    return out


def _case_goal_tolerance_and_goal_time(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    out = {}
    unchecked = {n: -1.0 for n in ARM}
    for goal_time, ends in ((0.5, (0.55, 0.6)), (-1.0, (0.05, 0.1))):
        c.reset()
        q0 = c.arm_now()
        fast = [(q0, 0.0), (_moved(q0, j1=1.0), 0.05)]
        start = c.time
        c.send(c.arm, _goal(fast, path=unchecked, goal={"panda_joint1": 1e-9},
                            goal_time=goal_time))
        state, result = c.run(c.arm, 2.0)
        assert state == GoalStatus.ABORTED and result.error_code == -5, result
        assert ends[0] - 1e-9 <= c.time - start <= ends[1] + 1e-9, c.time - start
        out[f"goal_time {goal_time}"] = (c.time - start, result.error_string)
    c.reset()
    q0 = c.arm_now()
    start = c.time
    c.send(c.arm, _goal([(q0, 0.0), (_moved(q0, j1=1.0), 0.05)], path=unchecked,
                        goal=unchecked))
    state, result = c.run(c.arm, 2.0)
    assert state == GoalStatus.SUCCEEDED, result  # at the end time, wherever the arm is
    assert c.time - start <= 0.05 + 1e-9
    assert abs(c.arm_now()[0] - (q0[0] + 1.0)) > 0.05
    return out


def _gripper_goal(position: float, max_effort: float = 0.0) -> Any:
    from control_msgs.msg import GripperCommand, GripperCommandGoal

    return GripperCommandGoal(command=GripperCommand(position=position, max_effort=max_effort))


def _case_gripper_moves_to_the_position(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    out = {"start": c.gap()}
    assert abs(c.gap() - 0.08) < 1e-3
    for gap in (0.03, 0.06):
        c.send(c.gripper, _gripper_goal(gap))
        state, result = c.run(c.gripper, 2.5)
        assert state == GoalStatus.SUCCEEDED, (gap, c.gripper.get_goal_status_text())
        assert result.reached_goal and not result.stalled, result
        # reached: each finger within 1 mm of its half of the gap
        assert abs(result.position - gap) < 2e-3 + 1e-9 and abs(c.gap() - gap) < 2e-3 + 1e-9
        out[str(gap)] = result.position
    return out


def _case_gripper_max_effort(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus

    moved = {}
    for effort in (0.0, 0.05):
        c.reset()
        c.send(c.gripper, _gripper_goal(0.02, effort))
        assert not c.advance(STEP)
        moved[effort] = 0.08 - c.gap()
        if effort:
            state, result = c.run(c.gripper, 2.5)
            assert state == GoalStatus.SUCCEEDED and result.reached_goal, result
            assert result.effort <= effort + 1e-9, result
    assert moved[0.05] < 0.2 * moved[0.0], moved  # a weak motor closes slower
    return {str(k): v for k, v in moved.items()}


def _case_gripper_stalls_on_a_block(c: _Client) -> dict[str, Any]:
    from actionlib_msgs.msg import GoalStatus
    from tampbt_msgs.srv import WorldCommandRequest

    from tampbt.geometry.pose import Pose
    from tampbt.geometry.world import CollisionWorld
    from tampbt.robot.ros.interfaces import pose_to_msg
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    model = CollisionWorld(load_tamp_problem(resolve_config("bartender")).scene)
    now = c.joints()
    tip = model.end_effector_pose([now[n] for n in model.names])
    model.close()
    block = Pose(tip.position, (0.0, 0.0, 0.0, 1.0))  # a fixed 3 cm cube between the fingers
    answer = c.perturb(WorldCommandRequest(command="add_obstacle", label="block",
                                           pose=pose_to_msg(block), size=[0.03] * 3, rgba=[]))
    assert answer.success, answer.message
    c.send(c.gripper, _gripper_goal(0.01))
    state, result = c.run(c.gripper, 2.5)
    # stopped short of the goal on something it cannot hold: aborted, stalled
    assert state == GoalStatus.ABORTED, state
    assert result.stalled and not result.reached_goal, result
    assert abs(result.position - 0.03) < 5e-3, result
    return {"position": result.position, "text": c.gripper.get_goal_status_text()}


CASES: dict[str, Callable[[_Client], dict[str, Any]]] = {
    name[len("_case_"):]: fn for name, fn in globals().items() if name.startswith("_case_")}


def _client_main() -> None:
    """The client process: every case, each from a fresh simulation; one JSON line."""
    client = _Client()
    report: dict[str, Any] = {}
    for name, case in CASES.items():
        try:
            client.reset()
            report[name] = {"ok": True, "data": case(client)}
        except BaseException:
            report[name] = {"ok": False, "error": traceback.format_exc()}
    print("REPORT " + json.dumps(report, default=str), flush=True)


# ---------------------------------------------------------------------- the tests
@pytest.fixture(scope="module")
def report(ros_env: dict[str, str]) -> Iterator[dict[str, Any]]:
    here = Path(__file__).resolve().parent
    code = (f"import sys; sys.path.insert(0, {str(here)!r}); "
            "import test_ros_control as t; t._client_main()")
    with sim_server(ros_env):
        done = subprocess.run([sys.executable, "-c", code], env=ros_env, capture_output=True,
                              text=True, timeout=600)
    lines = [line for line in done.stdout.splitlines() if line.startswith("REPORT ")]
    assert done.returncode == 0 and lines, (done.stdout[-3000:], done.stderr[-3000:])
    yield json.loads(lines[-1][len("REPORT "):])


def _check(report: dict[str, Any], case: str) -> None:
    outcome = report[case]
    assert outcome["ok"], outcome.get("error")


@needs_ros
@pytest.mark.parametrize("case", list(CASES))
def test_ros_control_behaviour(report: dict[str, Any], case: str) -> None:
    _check(report, case)
