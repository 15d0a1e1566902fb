"""The TAMP solution: the plan, each action's motions, grasps and nominal poses.

It is what BT generation consumes and what ReplanMotion/ReplanTasks update; it
serialises to JSON and back losslessly (trajectories as their compact encoding). The plan,
its ground actions and the initial state are typed values (:class:`~tampbt.task.Plan`,
:class:`~tampbt.task.GroundAction`, :class:`~tampbt.task.State`); text exists only in the
JSON record.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from typing import Any

from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory
from tampbt.task.model import GroundAction, Plan, State

SOLUTION_FORMAT = "tampbt-solution/2"
"""``solution.json``'s format; 2 added what each step grasps, releases and drives to."""


def gripper_handling(motions: tuple[Motion, ...] | list[Motion], label: str | None,
                     region: str | None) -> tuple[str | None, str | None, str | None]:
    """``(grasps, releases, releases_into)`` of a step composed of ``motions`` with the
    object ``label``: its last gripper command closes on it, or opens and lets it go into
    ``region``; for kinds that record no more than their primitives (user-defined kinds,
    configured actions)."""
    commands = [m.name for m in motions if m.group == "gripper"]
    if label is None or not commands:
        return None, None, None
    if commands[-1] == "close":
        return label, None, None
    return None, label, region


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
    action: GroundAction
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
    grasps: str | None = None
    """Scene label of the object the step closes the gripper on (held afterwards)."""
    releases: str | None = None
    """Scene label of the object the step opens the gripper on and lets go."""
    releases_into: str | None = None
    """The region the released object is put into."""
    base_goal: str | None = None
    """The base region the step brings the robot to (a mobile base drives there)."""
    node_name: str = field(init=False, repr=False, compare=False)
    """Indexed name of the action, as in the paper: ``PICK2``."""

    def __post_init__(self) -> None:
        if not isinstance(self.action, GroundAction):
            raise TypeError(f"ActionSolution.action is a GroundAction, not {self.action!r}")
        object.__setattr__(self, "node_name",
                           f"{self.action.name.upper().replace('-', '_')}{self.index}")

    def with_time(self, seconds: float) -> ActionSolution:
        return replace(self, plan_time_s=seconds)

    def with_tries(self, tries: int) -> ActionSolution:
        return replace(self, tries=tries)

    @property
    def handles(self) -> frozenset[str]:
        """The objects the step is meant to touch: what it grasps or releases."""
        return frozenset(label for label in (self.grasps, self.releases) if label is not None)

    def trajectories(self) -> list[Trajectory]:
        return [m.trajectory for m in self.motions if m.trajectory is not None]

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "action": str(self.action), "kind": self.kind,
                "object": self.object, "region": self.region, "grasp": self.grasp,
                "grasp_pose": _pose_json(self.grasp_pose),
                "nominal_pose": _pose_json(self.nominal_pose),
                "motions": [m.to_json() for m in self.motions],
                "plan_time_s": self.plan_time_s, "tries": self.tries,
                **({"template": self.template} if self.template else {}),
                "grasps": self.grasps, "releases": self.releases,
                "releases_into": self.releases_into, "base_goal": self.base_goal}

    @staticmethod
    def from_json(data: dict[str, Any]) -> ActionSolution:
        if "grasps" not in data:  # tampbt-solution/1: what the built-in kinds did
            kind, obj, region = data["kind"], data["object"], data["region"]
            data = {**data, "grasps": obj if kind == "pick" else None,
                    "releases": obj if kind == "place" else None,
                    "releases_into": region if kind == "place" else None,
                    "base_goal": region if kind == "move" else None}
        return ActionSolution(
            index=data["index"], action=GroundAction.parse(data["action"]), kind=data["kind"],
            object=data["object"], region=data["region"], grasp=data["grasp"],
            grasp_pose=_pose_from(data["grasp_pose"]),
            nominal_pose=_pose_from(data["nominal_pose"]),
            motions=tuple(Motion.from_json(m) for m in data["motions"]),
            plan_time_s=data.get("plan_time_s", 0.0), tries=data.get("tries", 1),
            template=data.get("template"), grasps=data["grasps"], releases=data["releases"],
            releases_into=data["releases_into"], base_goal=data["base_goal"])


@dataclass(frozen=True)
class TampSolution:
    """Plan + per-action geometric solutions + how long each stage took."""

    config_path: str
    plan: Plan
    steps: tuple[ActionSolution, ...]
    initial_state: State
    """The symbolic state the plan starts from."""
    timings: dict[str, float] = field(default_factory=dict)
    backtracking: tuple[str, ...] = ()
    planner: str = "ff"

    def to_json(self) -> str:
        return json.dumps({
            "format": SOLUTION_FORMAT, "config": self.config_path, "planner": self.planner,
            "plan": self.plan.lines(),
            "initial_state": [str(atom) for atom in sorted(self.initial_state.atoms)],
            "timings": self.timings, "backtracking": list(self.backtracking),
            "steps": [s.to_json() for s in self.steps]}, indent=1)

    @staticmethod
    def from_json(text: str) -> TampSolution:
        """A solution record (this format or ``tampbt-solution/1``, whose steps did not
        say what they grasp, release or drive to: derived from their built-in kinds)."""
        data = json.loads(text)
        if data.get("format") not in (SOLUTION_FORMAT, "tampbt-solution/1"):
            raise ValueError(f"not a tampbt solution record: format {data.get('format')!r} "
                             f"(expected {SOLUTION_FORMAT})")
        return TampSolution(
            config_path=data["config"],
            plan=Plan(tuple(GroundAction.parse(a) for a in data["plan"])),
            steps=tuple(ActionSolution.from_json(s) for s in data["steps"]),
            initial_state=State.of(data["initial_state"]), timings=data["timings"],
            backtracking=tuple(data["backtracking"]), planner=data["planner"])
