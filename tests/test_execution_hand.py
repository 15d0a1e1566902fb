"""A grasp that closed on nothing (the object nudged while the fingers closed) is replanned
from an open hand: planning assumes open fingers, so the step opens them first. While the
hand opens the arm stands still: a ReplanMotion then is progress only if the world moved."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tampbt.execution.context import ReplanAttempt
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.manager import hand_open_after, open_hand_first
from tampbt.tamp.solution import ActionSolution, Motion
from tampbt.task import GroundAction

BARTENDER = (Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
             / "bartender_tamp.xml")


def _pick(*gripper_first: str) -> ActionSolution:
    reach = Motion("reach", "arm", Trajectory(("j1",), ((0.0,), (1.0,)), (0.0, 1.0)))
    motions = (*(Motion(c, "gripper", None) for c in gripper_first), reach,
               Motion("close", "gripper", None), reach)
    return ActionSolution(2, GroundAction.parse("(pick rob cola shelf)"), "pick", "drink_cola", "shelf", None,
                          None, None, motions)


def test_a_grasp_from_a_closed_hand_opens_it_first() -> None:
    step = _pick()
    opened = open_hand_first(step, hand_open=False)
    assert [m.name for m in opened.motions] == ["open", "reach", "close", "reach"]
    assert opened.node_name == "PICK2" and opened.action == step.action
    assert open_hand_first(step, hand_open=True) is step
    # a step that opens first (a place) or has no gripper command is left as it is
    placed = _pick("open")
    assert open_hand_first(placed, hand_open=False) is placed
    assert hand_open_after(step, hand_open=True) is False
    assert hand_open_after(placed, hand_open=False) is False  # its last command is close
    drive = ActionSolution(1, GroundAction.parse("(move rob start shelf)"), "move", None, "shelf", None, None,
                           None, (step.motions[1],))
    assert hand_open_after(drive, hand_open=False) is False


def test_nudge_while_the_fingers_close_reopens_and_picks_again(tmp_path: Path) -> None:
    # bartender's first pick closes the fingers from t=5.2 to 7.3 s: at 5.5 s they have
    # not reached the can yet; it slides 3.5 cm and they close on nothing
    options = RunOptions(perturbations=[Perturbation.parse("nudge:drink_cola@5.5")],
                         snapshots=False, max_wall_s=120, record_dir=tmp_path)
    result = run_scenario(str(BARTENDER), options)
    assert result.outcome == "success", result.reason
    assert result.goal_verified and not result.unplanned_contacts
    assert result.replans["motion"] >= 1 and result.replans["task"] == 0
    # the replanned pick ran its open command before the reach, then closed on the can
    after = [json.loads(line) for line in (tmp_path / "trace-2.jsonl").read_text().splitlines()]
    ran = list(dict.fromkeys(e["path"].rsplit("/", 1)[1] for e in after
                             if "/PICK2/" in e["path"] and e["to"] == "RUNNING"))
    motions = [n for n in ran if n in ("open_gripper", "reach", "approach", "close_gripper")]
    assert motions == ["open_gripper", "reach", "approach", "close_gripper"], ran


def test_a_replan_repeats_only_from_the_same_configuration_and_object_poses() -> None:
    q = np.zeros(7)
    can = {"cola": Pose((0.5, 0.0, 0.8), (0.0, 0.0, 0.0, 1.0))}
    first = ReplanAttempt(2, q, can)
    assert not first.repeats(None)
    assert ReplanAttempt(2, q + 5e-4, dict(can)).repeats(first)
    assert not ReplanAttempt(3, q, can).repeats(first)  # another step
    assert not ReplanAttempt(2, q + 0.01, can).repeats(first)  # the robot moved
    settling = {"cola": Pose((0.5, 0.0, 0.79), (0.0, 0.0, 0.0, 1.0))}  # 1 cm lower
    assert not ReplanAttempt(2, q, settling).repeats(first)
    assert not ReplanAttempt(2, q, {}).repeats(first)  # the object is no longer seen
