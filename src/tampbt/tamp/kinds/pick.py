"""Kind ``pick``: grasp an object.

Roles: ``object`` (required), ``robot``, ``region``. Attributes: ``grasps`` (names of the
object's grasps in the scene, tried in order; default all), ``approach`` (m, pre-grasp
offset back along the gripper axis), ``lift`` (m). Motions: reach (-> pre-grasp),
approach (-> grasp), close gripper, lift, retreat (arm home). Template ``pick.xml``.
Geometric tests: ``holding`` (robot, object), ``hand-empty`` (robot); the run-time
condition ``ObjectAtPose`` uses :func:`object_at_pose`. A base-only robot (no arm) picks
by driving beside the object and attaching it (:mod:`tampbt.tamp.kinds.base_only`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.tamp.kinds import base_only
from tampbt.tamp.kinds.base import (
    ActionInfeasible,
    Kind,
    MotionState,
    MotionTools,
    PredicateTestSpec,
)
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.scene import Grasp
    from tampbt.tamp.config import ActionGeometry, ObjectBinding
    from tampbt.tamp.problem import GeometricState, TampProblem
    from tampbt.tamp.solution import ActionSolution
    from tampbt.xmlfile import ElementReader, XmlNode


# ---------------------------------------------------------------------- geometric tests
def holding(held: str | None, label: str) -> bool:
    """The gripper holds ``label``."""
    return held == label


def hand_empty(held: str | None) -> bool:
    """The gripper holds nothing."""
    return held is None


def object_at_pose(seen: Pose | None, nominal: Pose, tolerance: float, in_hand: bool) -> bool:
    """The object is within ``tolerance`` (m) of its nominal pose, or already in the hand."""
    if in_hand:
        return True
    return seen is not None and seen.translation_distance(nominal) <= tolerance


def _holding(problem: TampProblem, b: Mapping[str, ObjectBinding], roles: Mapping[str, str],
             g: GeometricState) -> bool:
    return holding(g.held, b["object"].scene)


def _hand_empty(problem: TampProblem, b: Mapping[str, ObjectBinding],
                roles: Mapping[str, str], g: GeometricState) -> bool:
    return hand_empty(g.held)


# ---------------------------------------------------------------------- attributes
@dataclass(frozen=True)
class PickSettings:
    """A pick's attributes in tamp.xml: ``grasps`` tried in order (empty: every grasp of
    the object in the scene), ``approach`` (m) back along the gripper axis before closing,
    ``lift`` (m) straight up after closing."""

    grasps: tuple[str, ...] = ()
    approach: float = 0.08
    lift: float = 0.08


def settings(geometry: ActionGeometry) -> PickSettings:
    """The pick attributes of ``geometry`` (the defaults where it has none)."""
    s = geometry.settings
    return s if isinstance(s, PickSettings) else PickSettings()


def target_and_grasps(tools: MotionTools, action: GroundAction, roles: Mapping[str, str],
                      geometry: ActionGeometry, g: MotionState
                      ) -> tuple[str, Pose, list[Grasp]]:
    """The object's scene label, its pose in ``g`` and the grasps to try in order (those
    the action names, else all of the object's); infeasible when it is not perceived."""
    label = tools.problem.scene_label(roles["object"])
    body = tools.problem.scene.object(label)
    object_pose = g.poses.get(label)
    if object_pose is None:
        raise ActionInfeasible(action, f"{label} is not perceived")
    named = settings(geometry).grasps
    return label, object_pose, [body.grasp(n) for n in named] if named else list(body.grasps)


def _parse(r: ElementReader, node: XmlNode) -> PickSettings:
    return PickSettings(
        grasps=tuple(r.names(node, "grasps")),
        approach=r.number(node, "approach", 0.08, lambda v: 0 <= v <= 0.5, "in [0, 0.5] m"),
        lift=r.number(node, "lift", 0.08, lambda v: 0 <= v <= 0.5, "in [0, 0.5] m"))


# ---------------------------------------------------------------------- motions
def pre_grasp(tools: MotionTools, action: GroundAction, target: Pose, q_grasp: np.ndarray,
              approach: float, grasp_name: str) -> np.ndarray:
    """The pre-grasp configuration ``approach`` back along the gripper axis; a shorter
    approach is tried when the full one is out of reach (an arm near its limits)."""
    distances = (approach, approach / 2)
    for i, distance in enumerate(distances):
        pre = target @ Pose((0.0, 0.0, -distance), (0.0, 0.0, 0.0, 1.0))
        try:
            return tools.ik(action, pre, q_grasp, f"pre-grasp of '{grasp_name}'", seeds=12)
        except ActionInfeasible:
            if i == len(distances) - 1:
                raise
    raise AssertionError  # pragma: no cover


def plan(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
         geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """Try the grasps in order until one gives collision-free motions."""
    from tampbt.tamp.solution import ActionSolution, Motion

    if tools.world.spec.base_only:  # no arm: drive beside the object and attach it
        return base_only.pick(tools, index, action, roles, geometry, g)
    world = tools.world
    own = settings(geometry)
    label, object_pose, grasps = target_and_grasps(tools, action, roles, geometry, g)
    search = tools.search()
    search.noun = "grasp"
    failures = []
    for grasp in grasps:
        if search.expired():
            break
        search.tried += 1
        target = object_pose @ grasp.pose
        try:
            q_grasp = tools.ik(action, target, g.q, f"grasp '{grasp.name}'", seeds=12)
            q_pre = pre_grasp(tools, action, target, q_grasp, own.approach, grasp.name)
            reach = tools.connect(action, "reach", g.q, q_pre)
            approach = tools.connect(action, "approach", q_pre, q_grasp)
            world.set_configuration(q_grasp)
            world.attach(label, grasp.pose)
            lifted = Pose((0, 0, own.lift), (0, 0, 0, 1)) @ target
            q_lift = tools.ik(action, lifted, q_grasp, "lift", seeds=12)
            lift = tools.connect(action, "lift", q_grasp, q_lift)
            home = tools.arm_home(q_lift)
            retreat = tools.connect(action, "retreat", q_lift, home)
        except ActionInfeasible as error:
            if label in world.attached:
                world.detach(label)
                world.set_object_pose(label, object_pose)
            failures.append(f"{grasp.name}: {error.reason}")
            search.fail(error, f"grasp {grasp.name}")
            continue
        g.q, g.held, g.grasp = home, label, grasp.pose
        world.set_configuration(home)
        return ActionSolution(
            index=index, action=action, kind="pick", object=label, region=None, grasps=label,
            grasp=grasp.name, grasp_pose=grasp.pose, nominal_pose=object_pose,
            motions=(reach, approach, Motion("close", "gripper", None), lift, retreat))
    untried = len(grasps) - search.tried
    change = (f"raise budget= (now {search.budget_s:g} s)" if untried else
              "list other grasps of the object (grasps=, or <grasp> in the scene), "
              "change approach= / lift=, or free the object's surroundings")
    details = f" ({'; '.join(failures)})" if failures else ""
    raise ActionInfeasible(
        action, f"no reachable grasp of {label}: {search.tried} of {len(grasps)} grasp(s) "
        f"tried in {search.elapsed():.1f} s ({search.counts()}"
        + (f"; {untried} not tried: budget spent" if untried else "") + f"){details}; "
        f"change: {change} on {tools.where(geometry)}")


KIND = Kind(
    name="pick", required=("object",), optional=("robot", "region"),
    attributes=("grasps", "approach", "lift"), parse=_parse, plan=plan, template="pick.xml",
    grasps=True,
    tests=(PredicateTestSpec("holding", ("robot", "object"), _holding,
                             "the gripper holds the object"),
           PredicateTestSpec("hand-empty", ("robot",), _hand_empty,
                             "the gripper holds nothing")),
    doc="reach, approach, close, lift, retreat")
