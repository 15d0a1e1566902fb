"""Explicit-configuration actions (the ktmpb style): ground actions given their
configurations in tamp.xml instead of being found by IK.

```xml
<configurations only="true">
  <configured action="(move rob start shelf)" base="1.0 0 0"/>
  <configured action="(pick rob cola shelf)" pre="..." configuration="..." after="home"/>
  <configured action="(place rob cola counter)" configuration="..."/>
</configurations>
```

``configuration`` is the arm's joint values at the grasp (pick), at the release (place)
or at the end (any other kind); ``pre`` an optional configuration passed through on the
way there (pre-grasp, above the placement); ``after`` one passed through afterwards (the
lift; pick and place then end with the arm at home, as the built-in kinds do); ``base`` (x y yaw) where a mobile base drives first
(the only configuration of a move). Only the paths between them are planned (OMPL); the
grasp is the hand's pose in the object's frame at ``configuration``. With
``only="true"`` task planning may use the configured ground actions alone: every other
grounding of the domain's actions is forbidden before the first plan (and reported).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.tamp.kinds import move
from tampbt.tamp.kinds.base import ActionInfeasible, MotionState, MotionTools, reset_world
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld
    from tampbt.tamp.solution import ActionSolution, Motion
    from tampbt.task import PlanningTask
    from tampbt.xmlfile import ElementReader, XmlNode


@dataclass(frozen=True)
class ConfiguredAction:
    """The configurations of one ground action (see the module docstring)."""

    action: GroundAction
    configuration: tuple[float, ...] | None = None
    pre: tuple[float, ...] | None = None
    after: tuple[float, ...] | str | None = None  # "home" or joint values
    base: tuple[float, float, float] | None = None
    line: int | None = None
    planned_for: Pose | None = None
    """What the configurations were made for, when it is not the scene's start: the
    object's pose (pick) or the grasp (place) the action was first planned with (a run's
    record writes it, so that planning the record carries them along as the run did)."""


@dataclass(frozen=True)
class Configurations:
    """The ``<configurations>`` section: configured ground actions by their text."""

    actions: dict[str, ConfiguredAction]
    only: bool = False
    line: int | None = None
    only_actions: tuple[str, ...] = ()
    """``only="SCHEMA ..."``: task planning may use only the configured groundings of
    these action schemas (the others as usual); ``only="true"`` is every schema."""

    def restricted_schemas(self, all_schemas: tuple[str, ...]) -> list[str]:
        """The schemas whose unconfigured groundings are forbidden."""
        return list(all_schemas) if self.only else list(self.only_actions)

    def get(self, action: GroundAction) -> ConfiguredAction | None:
        return self.actions.get(str(action))


def parse_configurations(r: ElementReader, node: XmlNode) -> Configurations:
    """Read ``<configurations only=...>`` and its ``<configured>`` elements."""
    r.check(node, ["only"], ["configured"])
    found: dict[str, ConfiguredAction] = {}
    for child in node.children:
        r.check(child, ["action", "configuration", "pre", "after", "base", "planned_for"],
                required=["action"])
        try:
            action = GroundAction.parse(child.attrib["action"].lower())
        except ValueError:
            raise r.error(child, f"action={child.attrib['action']!r} is not a ground action",
                          'write it as in a plan: action="(pick rob cola shelf)"') from None
        if str(action) in found:
            raise r.error(child, f"{action} configured twice",
                          f"first at line {found[str(action)].line}")

        def values(name: str, node: XmlNode = child) -> tuple[float, ...] | None:
            return r.floats(node, name, bound=100.0) if name in node.attrib else None

        after: tuple[float, ...] | str | None = None
        if child.attrib.get("after", "").strip() == "home":
            after = "home"
        elif "after" in child.attrib:
            after = values("after")
        base = r.floats(child, "base", 3, bound=1000.0) if "base" in child.attrib else None
        planned = (r.floats(child, "planned_for", 7, bound=1000.0)
                   if "planned_for" in child.attrib else None)
        configured = ConfiguredAction(
            action, values("configuration"), values("pre"), after,
            None if base is None else (base[0], base[1], base[2]), child.line,
            None if planned is None else Pose.of(planned[:3], planned[3:]))
        if configured.configuration is None and configured.base is None:
            raise r.error(child, f"{action}: give configuration= (arm joints) or base= "
                          "(x y yaw)")
        found[str(action)] = configured
    only = node.attrib.get("only", "false").strip()
    if only.lower() in ("true", "false", "1", "0", "yes", "no"):
        return Configurations(found, r.boolean(node, "only", False), node.line)
    # a list of action schemas (ktmpb's own actions: their groundings need configurations)
    return Configurations(found, False, node.line, tuple(only.lower().split()))


def unconfigured(task: PlanningTask, names: list[str], configured: Configurations
                 ) -> list[GroundAction]:
    """Every grounding of the action schemas ``names`` that is not configured (what
    ``only="true"`` forbids)."""
    out = []
    for name in names:
        domains = [sorted(task.objects_of_type(t)) for _, t in task.action_parameters(name)]
        for args in itertools.product(*domains):
            action = GroundAction(name, tuple(args))
            if configured.get(action) is None:
                out.append(action)
    return out


def plan(tools: MotionTools, index: int, action: GroundAction, kind: str,
         roles: dict[str, str], configured: ConfiguredAction, g: MotionState
         ) -> ActionSolution:
    """Motions through the given configurations (no IK): base first, then the arm. When
    the object (pick) or the grasp (place) differs from what they were first planned
    for, through the configurations carried along with it (IK), else, if those fail,
    through the configurations as given (the object may still be within their reach)."""
    label = tools.problem.scene_label(roles["object"]) if "object" in roles else None
    if kind == "pick" and label is not None and label not in g.poses:
        raise ActionInfeasible(action, f"{label} is not perceived")
    start = g.copy()
    try:
        carried = _adapted(tools, action, kind, label, configured, g)
    except ActionInfeasible as error:  # no IK solution for a carried configuration
        carried_failed = error
    else:
        if carried is configured:
            return _plan_through(tools, index, action, kind, roles, configured, g)
        try:
            return _plan_through(tools, index, action, kind, roles, carried, g)
        except ActionInfeasible as error:
            carried_failed = error
    # the configurations as given, from the state the action started in
    tools.progress(f"  {action}: {carried_failed.reason}; trying the configurations as given")
    restored = start.copy()
    g.q, g.held, g.grasp, g.poses = restored.q, restored.held, restored.grasp, restored.poses
    reset_world(tools.world, g)
    try:
        return _plan_through(tools, index, action, kind, roles, configured, g)
    except ActionInfeasible:
        raise carried_failed from None


def _plan_through(tools: MotionTools, index: int, action: GroundAction, kind: str,
                  roles: dict[str, str], configured: ConfiguredAction, g: MotionState
                  ) -> ActionSolution:
    """The motions through ``configured``'s configurations."""
    from tampbt.tamp.solution import ActionSolution, Motion, gripper_handling

    problem, world = tools.problem, tools.world
    arm = world.group_indices("arm")
    motions: list[Motion] = []

    def arm_to(values: tuple[float, ...] | str, name: str) -> None:
        if values == "home" and not arm:
            return  # a base-only robot: no arm to bring home
        goal = g.q.copy()
        if values == "home":
            goal[arm] = tools.home[arm]
        else:
            if len(values) != len(arm):
                raise ActionInfeasible(action, f"configured {name} has {len(values)} values; "
                                       f"the arm has {len(arm)} (tamp.xml line "
                                       f"{configured.line})")
            goal[arm] = np.asarray(values, dtype=float)
        motions.append(tools.connect(action, name, g.q, goal))
        g.q = goal
        world.set_configuration(g.q)

    world.set_configuration(g.q)
    if configured.base is not None and world.spec.mobile_base is not None:
        stow = move.stow_arm(tools, action, g)
        if stow is not None:
            motions.append(stow)
        goal = g.q.copy()
        goal[0:3] = move.base_goal(*configured.base)
        motions.append(tools.connect(action, "drive", g.q, goal, group="base"))
        g.q = goal
        world.set_configuration(g.q)
    label = problem.scene_label(roles["object"]) if "object" in roles else None
    region = problem.scene_label(roles["region"]) if "region" in roles else None
    first = {"pick": ("reach", "approach"), "place": ("transport", "lower")}.get(
        kind, ("arm", "arm"))
    nominal = g.poses.get(label) if kind == "pick" and label is not None else None
    if configured.pre is not None:
        arm_to(configured.pre, first[0])
    if configured.configuration is not None:
        arm_to(configured.configuration, first[1] if configured.pre is not None else first[0])
    grasp_pose = None
    if kind == "pick" and label is not None and nominal is not None:
        if world.spec.base_only:
            _check_reach(action, world, label, configured)
        grasp_pose = nominal.inverse() @ world.end_effector_pose(g.q)
        motions.append(Motion("close", "gripper", None))
        world.attach(label, grasp_pose)
        g.held, g.grasp = label, grasp_pose
        _leave(arm_to, configured.after, "lift")
    elif kind == "place" and label is not None:
        if g.held != label:
            raise ActionInfeasible(action, f"the gripper does not hold {label}")
        nominal = world.object_pose(label)
        world.detach(label)
        motions.append(Motion("open", "gripper", None))
        g.poses[label], g.held, g.grasp = nominal, None, None
        _leave(arm_to, configured.after, "lift")
    elif configured.after is not None:
        arm_to(configured.after, "after")
    if kind == "move":
        region = problem.base_region(roles["to"]) if "to" in roles else None
    grasps, releases, releases_into = gripper_handling(motions, label, region)
    return ActionSolution(index=index, action=action, kind=kind, object=label,
                          region=region, grasp="configured" if grasp_pose else None,
                          grasp_pose=grasp_pose, nominal_pose=nominal,
                          motions=tuple(motions),
                          template=problem.kind_template(kind),
                          grasps=grasps, releases=releases, releases_into=releases_into,
                          base_goal=region if kind == "move" else None)


MOVED_M, MOVED_RAD = 1e-3, 1e-2
"""An object (pick) or a grasp (place) this far from what its configurations were first
planned for: the configurations are carried along (IK), not used as given."""


def _adapted(tools: MotionTools, action: GroundAction, kind: str, label: str | None,
             configured: ConfiguredAction, g: MotionState) -> ConfiguredAction:
    """``configured`` as given, or, when the world differs from the one it was first
    planned in, its arm configurations carried along by IK (seeded at the given values):
    a pick's with the object's displacement (a nudge), a place's with the change of grasp
    (the object re-grasped elsewhere), so the object still ends where it was meant to.
    A robot without an arm, or a base-only configuration, is used as given."""
    world = tools.world
    if label is None or not world.group_indices("arm") or configured.configuration is None:
        return configured
    key = str(action)
    if kind == "pick":
        now = g.poses[label]
    elif kind == "place" and g.held == label and g.grasp is not None:
        now = g.grasp
    else:
        return configured
    first = tools.configured_for.setdefault(key, now)
    if first.translation_distance(now) <= MOVED_M and first.angle_distance(now) <= MOVED_RAD:
        return configured
    # the end effector's target: left @ (pose at the given values) @ right
    left, right = (now @ first.inverse(), Pose.identity()) if kind == "pick" else (
        Pose.identity(), first.inverse() @ now)
    why = (f"{label} moved {first.translation_distance(now) * 100:.1f} cm from where it was "
           "planned" if kind == "pick" else f"{label} is held "
           f"{first.translation_distance(now) * 100:.1f} cm from the planned grasp")
    arm = world.group_indices("arm")

    def carried(values: tuple[float, ...], name: str) -> tuple[float, ...]:
        if len(values) != len(arm):
            return values  # arm_to reports the arity error
        seed = g.q.copy()
        seed[arm] = values
        target = left @ world.end_effector_pose(seed) @ right
        solved = tools.ik(action, target, seed, f"configured {name} carried along ({why}; "
                          f"tamp.xml line {configured.line})")
        return tuple(float(v) for v in solved[arm])

    after = configured.after
    return replace(configured, configuration=carried(configured.configuration, "configuration"),
                   pre=None if configured.pre is None else carried(configured.pre, "pre"),
                   after=after if after is None or isinstance(after, str)
                   else carried(after, "after"))


def _check_reach(action: GroundAction, world: CollisionWorld, label: str,
                 configured: ConfiguredAction) -> None:
    """A base-only robot's configured pick: the object within the attach gripper's reach
    at the configured base pose."""
    gripper = world.spec.gripper
    reach = gripper.reach if gripper is not None else 0.0
    gap = world.object_distance(label)
    if gap > reach:
        raise ActionInfeasible(action, f"at the configured base= the robot is {gap:.3f} m "
                               f"from {label}, beyond the gripper's reach {reach:g} m "
                               f"(tamp.xml line {configured.line})", "unreachable")


def _leave(arm_to: Callable[[tuple[float, ...] | str, str], None],
           after: tuple[float, ...] | str | None, name: str) -> None:
    """Pick and place end with the arm at home (as the built-in kinds do), through
    ``after`` when it is given."""
    if after is not None and after != "home":
        arm_to(after, name)
    arm_to("home", "retreat")
