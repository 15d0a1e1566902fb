"""User-defined kinds: ``<kind>`` elements of tamp.xml composed from primitives.

```xml
<kinds>
  <kind name="pour" roles="robot object region">
    <pose frame="region" of="region" xyz="0 0 0.25" rpy="1.2 0 0" target="held"/>
    <wait seconds="1"/>
  </kind>
</kinds>
<actions>
  <pour name="pour" robot="?r" object="?d" region="?g"/>
</actions>
```

Primitives, planned in order from where the previous one ended (each may carry a
``name``, the motion's name in the generated tree):

* ``<joints values="home | v1 v2 ..."/>``: the arm to a joint configuration;
* ``<pose frame="object|region|robot" of="ROLE" xyz= rpy= target="tool|held"/>``: the tool
  (or the held object) to a pose in the frame of the role's object or region, or of the
  arm's mount (``robot``), by IK;
* ``<offset xyz= frame="tool|world"/>``: a Cartesian approach or retreat from where the
  tool is;
* ``<gripper command="open|close"/>``: open or close; closing takes the ``object`` role's
  object (it moves with the hand from then on), opening releases it;
* ``<attach/>`` / ``<detach/>``: the same for planning only (no gripper command);
* ``<drive to="ROLE"/>``: the mobile base to the role's base region (arm stowed first);
* ``<wait seconds="S"/>``: stand still.

Pre- and post-conditions are the PDDL action's precondition and effects (the
``generic.xml`` template, or ``template=``), so the predicates they use must be mapped to
geometric tests for the run to see them change.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import scene_region
from tampbt.tamp.kinds import move
from tampbt.tamp.kinds.base import (
    ActionInfeasible,
    Kind,
    MotionState,
    MotionTools,
    PredicateTestSpec,
)
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.scene import Region
    from tampbt.tamp.config import ActionGeometry, ObjectBinding
    from tampbt.tamp.problem import GeometricState, TampProblem
    from tampbt.tamp.solution import ActionSolution, Motion
    from tampbt.xmlfile import ElementReader, XmlNode

ABOVE_RANGE = 0.5
"""How far (m) above its region's top a held object counts as above the region."""


def object_above_region(region: Region, pose: Pose | None, in_hand: bool) -> bool:
    """The object is in the hand, its origin over the region's footprint (1 cm
    tolerance) and above the region's top by at most :data:`ABOVE_RANGE`."""
    if pose is None or not in_hand:
        return False
    local = region.pose.inverse().transform_point(pose.position)
    hx, hy, hz = (s / 2 for s in region.size)
    return (abs(local[0]) <= hx + 0.01 and abs(local[1]) <= hy + 0.01
            and hz < local[2] <= hz + ABOVE_RANGE)


def _above(problem: TampProblem, b: Mapping[str, ObjectBinding], roles: Mapping[str, str],
           g: GeometricState) -> bool:
    label = b["object"].scene
    return object_above_region(scene_region(problem.scene, b["region"].scene, g.object_poses),
                               g.object_poses.get(label), g.held == label)


TESTS = (PredicateTestSpec("object-above-region", ("object", "region"), _above,
                           "the object is held over the region's footprint, above its "
                           "top (at most 0.5 m)"),)
"""Geometric tests for what user-defined kinds do (a held object brought over a region)."""

PRIMITIVES = ("joints", "pose", "offset", "gripper", "attach", "detach", "drive", "wait")
"""The elements a ``<kind>`` is composed of."""

_ROLE_RE_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789_-")


@dataclass(frozen=True)
class Primitive:
    """One step of a user-defined kind (see the module docstring); ``values`` holds the
    parsed attributes."""

    op: str
    name: str
    values: Mapping[str, Any]
    line: int | None = None


def parse_kind(r: ElementReader, node: XmlNode, taken: set[str]) -> Kind:
    """A ``<kind name= roles= [template=]>`` element with its primitives."""
    r.check(node, ["name", "roles", "template"], list(PRIMITIVES), required=["name"])
    name = node.attrib["name"]
    if not name or not name[0].isalpha() or not set(name.lower()) <= _ROLE_RE_CHARS:
        raise r.error(node, f"kind name {name!r} must start with a letter and hold letters, "
                      "digits, '_' or '-'")
    if name in taken:
        raise r.error(node, f"kind {name!r} already exists",
                      "built-in kinds: pick, place, move, arm; give it another name")
    roles = tuple(node.attrib.get("roles", "").lower().split())
    if "name" in roles or "budget" in roles:
        raise r.error(node, "'name' and 'budget' cannot be roles")
    if not node.children:
        raise r.error(node, f"<kind name={name!r}> has no primitive",
                      "primitives: " + ", ".join(f"<{p}>" for p in PRIMITIVES))
    steps = tuple(_primitive(r, child, roles, i) for i, child in enumerate(node.children, 1))
    template = node.attrib.get("template", "generic.xml")
    if not template.endswith(".xml") or "/" in template:
        raise r.error(node, f"template={template!r} must be a template file name like "
                      "'generic.xml'")

    def planner(tools: MotionTools, index: int, action: GroundAction,
                values: Mapping[str, str], geometry: ActionGeometry,
                g: MotionState) -> ActionSolution:
        return plan_primitives(tools, index, action, values, geometry, g, name, steps,
                               template)

    commands = {p.values.get("command") for p in steps if p.op == "gripper"}
    return Kind(name=name, required=roles, optional=(), attributes=(),
                parse=lambda _r, _n: {}, plan=planner, template=template,
                doc=" ".join(p.op for p in steps), grasps="close" in commands,
                releases="open" in commands, drives_base=any(p.op == "drive" for p in steps),
                steps=steps)


def _primitive(r: ElementReader, node: XmlNode, roles: tuple[str, ...], index: int
               ) -> Primitive:
    """The ``index``-th primitive element of a ``<kind>`` (its motion's default name is
    the element and that number, ``pose2``)."""
    op = node.tag
    name = node.attrib.get("name", f"{op}{index}")
    read = _PrimitiveReader.READERS.get(op)  # parse_kind allowed PRIMITIVES only
    values = read(_PrimitiveReader(r, node, roles)) if read is not None else {}
    return Primitive(op, name, values, node.line)


class _PrimitiveReader:
    """The attributes of one primitive element: one reader per primitive
    (:attr:`READERS`), each checking them and returning the primitive's values."""

    def __init__(self, r: ElementReader, node: XmlNode, roles: tuple[str, ...]) -> None:
        self.r = r
        self.node = node
        self.roles = roles

    def role(self, attribute: str, default: str | None = None) -> str:
        """The attribute's value, which must be one of the kind's roles."""
        node = self.node
        value = node.attrib.get(attribute, default or "").lower()
        if value not in self.roles:
            raise self.r.error(node, f"<{node.tag} {attribute}={value!r}>: not a role of the "
                               "kind", "roles: " + (" ".join(self.roles)
                                                    or "none (add roles= to <kind>)"))
        return value

    def choice(self, attribute: str, default: str | None, allowed: tuple[str, str]) -> str:
        """The attribute's value, one of the two ``allowed``: ``default`` when absent, or
        None for a required attribute (``r.check`` made sure it is there)."""
        value = self.node.attrib[attribute] if default is None else \
            self.node.attrib.get(attribute, default)
        if value not in allowed:
            raise self.r.error(self.node, f"{attribute}={value!r} must be {allowed[0]} or "
                               f"{allowed[1]}")
        return value

    def joints(self) -> dict[str, Any]:
        """``<joints values="home | v1 v2 ...">``."""
        r, node = self.r, self.node
        r.check(node, ["name", "values"], required=["values"])
        raw = node.attrib["values"].strip()
        return {"values": "home" if raw == "home" else r.floats(node, "values", bound=100.0)}

    def pose(self) -> dict[str, Any]:
        """``<pose frame= of= xyz= rpy= target=>``."""
        r, node = self.r, self.node
        r.check(node, ["name", "frame", "of", "xyz", "rpy", "target"], required=["frame"])
        frame = node.attrib["frame"]
        if frame not in ("object", "region", "robot"):
            raise r.error(node, f"frame={frame!r} must be object, region or robot")
        values: dict[str, Any] = {"frame": frame}
        if frame != "robot":
            values["of"] = self.role("of", frame)
        values["pose"] = Pose.from_xyz_rpy(r.floats(node, "xyz", 3, (0, 0, 0), bound=10.0),
                                           r.floats(node, "rpy", 3, (0, 0, 0), bound=10.0))
        values["target"] = self.choice("target", "tool", ("tool", "held"))
        return values

    def offset(self) -> dict[str, Any]:
        """``<offset xyz= frame="tool|world">``."""
        r, node = self.r, self.node
        r.check(node, ["name", "xyz", "frame"], required=["xyz"])
        xyz = r.floats(node, "xyz", 3, bound=2.0)
        return {"xyz": xyz, "frame": self.choice("frame", "tool", ("tool", "world"))}

    def gripper(self) -> dict[str, Any]:
        """``<gripper command="open|close">``: on the ``object`` role's object, if any."""
        self.r.check(self.node, ["name", "command"], required=["command"])
        command = self.choice("command", None, ("open", "close"))
        return {"command": command, "object": "object" if "object" in self.roles else None}

    def attach(self) -> dict[str, Any]:
        """``<attach/>`` and ``<detach/>``: the kind needs an ``object`` role."""
        self.r.check(self.node, ["name"])
        if "object" not in self.roles:
            raise self.r.error(self.node, f"<{self.node.tag}/> needs the kind to have an "
                               "'object' role")
        return {}

    def drive(self) -> dict[str, Any]:
        """``<drive to="ROLE">``."""
        self.r.check(self.node, ["name", "to"], required=["to"])
        return {"to": self.role("to")}

    def wait(self) -> dict[str, Any]:
        """``<wait seconds="S">``."""
        r, node = self.r, self.node
        r.check(node, ["name", "seconds"], required=["seconds"])
        return {"seconds": r.number(node, "seconds", None, lambda v: 0 < v <= 600,
                                    "in (0, 600] s")}

    READERS: ClassVar[dict[str, Callable[[_PrimitiveReader], dict[str, Any]]]] = {
        "joints": joints, "pose": pose, "offset": offset, "gripper": gripper,
        "attach": attach, "detach": attach, "drive": drive, "wait": wait,
    }
    """Primitive element -> its reader."""


def plan_primitives(tools: MotionTools, index: int, action: GroundAction,
                    roles: Mapping[str, str], geometry: ActionGeometry, g: MotionState,
                    kind: str, steps: tuple[Primitive, ...], template: str
                    ) -> ActionSolution:
    """The motions of a user-defined kind's primitives, planned in order from ``g``."""
    from tampbt.tamp.solution import ActionSolution, Motion, gripper_handling

    problem, world = tools.problem, tools.world
    label = problem.scene_label(roles["object"]) if "object" in roles else None
    region = problem.scene_label(roles["region"]) if "region" in roles else None
    motions: list[Motion] = []
    world.set_configuration(g.q)
    for step in steps:
        v = step.values
        if step.op == "joints":
            goal = g.q.copy()
            arm = world.group_indices("arm")
            if v["values"] == "home":
                goal[arm] = tools.home[arm]
            elif len(v["values"]) != len(arm):
                raise ActionInfeasible(action, f"<joints> of kind {kind!r} (line {step.line}) "
                                       f"gives {len(v['values'])} values; the arm has "
                                       f"{len(arm)}")
            else:
                goal[arm] = v["values"]
            motions.append(tools.connect(action, step.name, g.q, goal))
            g.q = goal
        elif step.op in ("pose", "offset"):
            target = _target(tools, action, roles, g, step)
            goal = tools.ik(action, target, g.q, f"{step.op} '{step.name}'", seeds=12)
            motions.append(tools.connect(action, step.name, g.q, goal))
            g.q = goal
        elif step.op == "gripper":
            motions.append(Motion(v["command"], "gripper", None))
            if label is not None:
                _hold(tools, g, label, v["command"] == "close")
        elif step.op in ("attach", "detach"):
            assert label is not None  # checked when parsed
            _hold(tools, g, label, step.op == "attach")
        elif step.op == "drive":
            if world.spec.mobile_base is None:
                continue
            name = problem.base_region(roles[v["to"]])
            if name is None:
                raise ActionInfeasible(action, f"{roles[v['to']]} has no base region")
            pose = scene_region(problem.scene, name, g.poses).pose
            stow = move.stow_arm(tools, action, g)
            if stow is not None:
                motions.append(stow)
            goal = g.q.copy()
            goal[0:3] = move.base_goal(pose.position[0], pose.position[1], pose.yaw())
            motions.append(tools.connect(action, step.name, g.q, goal, group="base"))
            g.q = goal
        elif step.op == "wait":
            motions.append(tools.hold(step.name, g.q, v["seconds"]))
        world.set_configuration(g.q)
    drives = [roles[s.values["to"]] for s in steps if s.op == "drive"]
    grasps, releases, releases_into = gripper_handling(motions, label, region)
    return ActionSolution(index=index, action=action, kind=kind, object=label,
                          region=region, grasp=None, grasp_pose=None, nominal_pose=None,
                          motions=tuple(motions), template=template,
                          grasps=grasps, releases=releases, releases_into=releases_into,
                          base_goal=problem.base_region(drives[-1]) if drives else None)


def _frame(tools: MotionTools, action: GroundAction, roles: Mapping[str, str],
           g: MotionState, step: Primitive) -> Pose:
    problem = tools.problem
    frame = step.values["frame"]
    if frame == "robot":
        spec = tools.world.spec
        if spec.mobile_base is None:
            return spec.base
        return Pose.planar(float(g.q[0]), float(g.q[1]), float(g.q[2])) @ spec.base
    label = problem.scene_label(roles[step.values["of"]])
    if frame == "region":
        return scene_region(problem.scene, label, g.poses).pose
    pose = g.poses.get(label)
    if pose is None:
        raise ActionInfeasible(action, f"{label} is not perceived")
    return pose


def _target(tools: MotionTools, action: GroundAction, roles: Mapping[str, str],
            g: MotionState, step: Primitive) -> Pose:
    """Where the end effector must go for a pose or offset primitive."""
    v = step.values
    if step.op == "offset":
        ee = tools.world.end_effector_pose(g.q)
        dx = tuple(float(x) for x in v["xyz"])
        if v["frame"] == "tool":
            return ee @ Pose.of(dx)
        return Pose.of([a + b for a, b in zip(ee.position, dx, strict=True)], ee.quaternion)
    pose = _frame(tools, action, roles, g, step) @ v["pose"]
    if v["target"] == "held":
        if g.held is None or g.grasp is None:
            raise ActionInfeasible(action, f"<pose target=\"held\"> '{step.name}': the hand "
                                   "holds nothing")
        return pose @ g.grasp
    return pose


def _hold(tools: MotionTools, g: MotionState, label: str, take: bool) -> None:
    """Attach ``label`` to the hand where it is now (take), or release it where it is."""
    world = tools.world
    if take:
        if g.held == label:
            return
        pose = g.poses.get(label)
        if pose is None:
            return
        grasp = pose.inverse() @ world.end_effector_pose(g.q)
        world.attach(label, grasp)
        g.held, g.grasp = label, grasp
    elif g.held == label:
        world.set_configuration(g.q)
        placed = world.object_pose(label)
        world.detach(label)
        g.poses[label], g.held, g.grasp = placed, None, None
