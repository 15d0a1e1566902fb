"""The TAMP solution: the plan, each action's motions, grasps and nominal poses.

It is what BT generation consumes and what ReplanMotion/ReplanTasks update; it
serialises to JSON and back losslessly (trajectories as their compact encoding). Ground
actions are kept as text (the JSON form) and parsed once, when a solution is made, into
:class:`~tampbt.task.GroundAction` values (``ActionSolution.ground_action``,
``TampSolution.ground_plan``) that later stages use instead of splitting the text again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from typing import Any

from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory
from tampbt.task.model import GroundAction, Plan


@dataclass(frozen=True)
class Motion:
    """One segment of an action: a trajectory of ``group`` (arm/base), or a gripper command
    (``group == "gripper"``, name ``open``/``close``, no trajectory)."""

    name: str
    group: str
    trajectory: Trajectory | None

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "group": self.group,
                "trajectory": self.trajectory.encode() if self.trajectory else None}

    @staticmethod
    def from_json(data: dict[str, Any]) -> Motion:
        traj = data.get("trajectory")
        return Motion(data["name"], data["group"], Trajectory.decode(traj) if traj else None)


def _pose_json(pose: Pose | None) -> list[list[float]] | None:
    return None if pose is None else [list(pose.position), list(pose.quaternion)]


def _pose_from(data: list[list[float]] | None) -> Pose | None:
    return None if data is None else Pose.of(data[0], data[1])


@dataclass(frozen=True)
class ActionSolution:
    """The geometric solution of plan step ``index`` (1-based)."""

    index: int
    action: str
    kind: str
    object: str | None
    region: str | None
    grasp: str | None
    grasp_pose: Pose | None
    nominal_pose: Pose | None  # pick: object pose planned for; place: where it is put
    motions: tuple[Motion, ...]
    plan_time_s: float = 0.0
    tries: int = 1  # grasps / placement spots tried until one worked
    template: str | None = None  # a user-defined kind's template when <kind>.xml is absent
    ground_action: GroundAction = field(init=False, repr=False, compare=False)
    """``action`` parsed (once, here): what every later stage reads."""
    node_name: str = field(init=False, repr=False, compare=False)
    """Indexed name of the action, as in the paper: ``PICK2``."""

    def __post_init__(self) -> None:
        action = GroundAction.parse(self.action)  # a ValueError for an empty action
        object.__setattr__(self, "ground_action", action)
        object.__setattr__(self, "node_name",
                           f"{action.name.upper().replace('-', '_')}{self.index}")

    def with_time(self, seconds: float) -> ActionSolution:
        return replace(self, plan_time_s=seconds)

    def with_tries(self, tries: int) -> ActionSolution:
        return replace(self, tries=tries)

    def trajectories(self) -> list[Trajectory]:
        return [m.trajectory for m in self.motions if m.trajectory is not None]

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "action": self.action, "kind": self.kind,
                "object": self.object, "region": self.region, "grasp": self.grasp,
                "grasp_pose": _pose_json(self.grasp_pose),
                "nominal_pose": _pose_json(self.nominal_pose),
                "motions": [m.to_json() for m in self.motions],
                "plan_time_s": self.plan_time_s, "tries": self.tries,
                **({"template": self.template} if self.template else {})}

    @staticmethod
    def from_json(data: dict[str, Any]) -> ActionSolution:
        return ActionSolution(
            index=data["index"], action=data["action"], kind=data["kind"],
            object=data["object"], region=data["region"], grasp=data["grasp"],
            grasp_pose=_pose_from(data["grasp_pose"]),
            nominal_pose=_pose_from(data["nominal_pose"]),
            motions=tuple(Motion.from_json(m) for m in data["motions"]),
            plan_time_s=data.get("plan_time_s", 0.0), tries=data.get("tries", 1),
            template=data.get("template"))


@dataclass(frozen=True)
class TampSolution:
    """Plan + per-action geometric solutions + how long each stage took."""

    config_path: str
    plan: tuple[str, ...]
    steps: tuple[ActionSolution, ...]
    initial_state: tuple[str, ...]
    timings: dict[str, float] = field(default_factory=dict)
    backtracking: tuple[str, ...] = ()
    planner: str = "ff"
    ground_plan: Plan = field(init=False, repr=False, compare=False)
    """``plan`` parsed (once, here) into ground actions."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "ground_plan",
                           Plan(tuple(GroundAction.parse(a) for a in self.plan)))

    def to_json(self) -> str:
        return json.dumps({
            "format": "tampbt-solution/1", "config": self.config_path, "planner": self.planner,
            "plan": list(self.plan), "initial_state": list(self.initial_state),
            "timings": self.timings, "backtracking": list(self.backtracking),
            "steps": [s.to_json() for s in self.steps]}, indent=1)

    @staticmethod
    def from_json(text: str) -> TampSolution:
        data = json.loads(text)
        return TampSolution(
            config_path=data["config"], plan=tuple(data["plan"]),
            steps=tuple(ActionSolution.from_json(s) for s in data["steps"]),
            initial_state=tuple(data["initial_state"]), timings=data["timings"],
            backtracking=tuple(data["backtracking"]), planner=data["planner"])
