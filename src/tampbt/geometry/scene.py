"""The scene file: robots, obstacles, movable objects, regions, planner settings, queries.

A scene is XML (reference: docs/scene.md); SI units, quaternions (x y z w). Parsing is
strict: an unknown element or attribute, a missing file or a malformed number is an
:class:`~tampbt.errors.InputError` naming the file and line. The result is plain frozen
dataclasses; nothing here touches pybullet or OMPL.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from tampbt.errors import InputError, read_text_file
from tampbt.geometry.pose import Pose, normalize_quaternion
from tampbt.geometry.regions import region_at
from tampbt.xmlfile import ElementReader, XmlNode, parse_xml

PYBULLET_DATA_PREFIX = "pybullet_data:"
ShapeKind = Literal["box", "cylinder", "sphere"]

DEFAULT_RGBA = (0.6, 0.6, 0.6, 1.0)

# Limits on scene numbers (docs/scene.md, "Limits"). Absurd but finite values (1e308) make
# pybullet's C loops (IK, broadphase) run for minutes without returning to Python, and
# bodies far away silently vanish from pictures; these bounds keep every number sane.
WORKSPACE_M = 1e3
"""Largest magnitude of any position coordinate (body, shape, region, base, camera), m."""
MAX_SIZE_M = 1e2
"""Largest size, radius or length of a shape or region, m."""
MAX_JOINT_VALUE = 1e3
"""Largest magnitude of a joint value in ``home``, ``query`` and gripper values."""
MAX_SCALE = 1e2
MAX_MASS_KG = 1e4
MAX_SPEED = 1e2
"""Largest velocity (m/s, rad/s) and, times 10, acceleration."""
MAX_TIME_S = 3600.0
"""Largest planner time limit or simplification time, s."""


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True)
class Shape:
    """A primitive: ``box`` (``size`` = full extents x y z), ``cylinder`` (``radius``,
    ``length`` along local z) or ``sphere`` (``radius``); ``pose`` is in the body frame."""

    kind: ShapeKind
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    length: float = 0.0
    rgba: tuple[float, float, float, float] = DEFAULT_RGBA
    pose: Pose = field(default_factory=Pose)

    def half_extents(self) -> tuple[float, float, float]:
        """Half extents of the shape's axis-aligned box in its own frame."""
        if self.kind == "box":
            return (self.size[0] / 2, self.size[1] / 2, self.size[2] / 2)
        if self.kind == "cylinder":
            return (self.radius, self.radius, self.length / 2)
        return (self.radius, self.radius, self.radius)


@dataclass(frozen=True)
class Grasp:
    """A named grasp: the end-effector frame expressed in the object frame.

    The end-effector target for grasping is ``object_pose @ grasp.pose``.
    """

    name: str
    pose: Pose


@dataclass(frozen=True)
class Body:
    """An obstacle (``label`` is its name) or a movable object (``label`` as in the PDDL).

    Geometry comes from ``urdf`` (resolved absolute path) or from ``shapes``.
    """

    label: str
    pose: Pose
    urdf: str | None = None
    shapes: tuple[Shape, ...] = ()
    scale: float = 1.0
    mass: float = 0.0
    grasps: tuple[Grasp, ...] = ()
    movable: bool = False
    line: int | None = None

    def grasp(self, name: str) -> Grasp:
        """The grasp called ``name``; KeyError listing the known ones otherwise."""
        for g in self.grasps:
            if g.name == name:
                return g
        known = ", ".join(g.name for g in self.grasps) or "none"
        raise KeyError(f"object {self.label!r} has no grasp {name!r} (known: {known})")


@dataclass(frozen=True)
class Region:
    """A named box: ``pose`` is its centre, ``size`` its full extents (m).

    A region ``on`` an object follows it: ``offset`` is its pose in the object's upright
    frame and ``pose`` where that puts it with the object at its scene pose;
    :func:`tampbt.geometry.regions.region_at` places it for other object poses."""

    name: str
    pose: Pose
    size: tuple[float, float, float]
    line: int | None = None
    on: str | None = None
    offset: Pose | None = None

    def contains(self, point: Sequence[float], tolerance: float = 1e-9) -> bool:
        """Whether ``point`` (world frame) lies in the box."""
        local = self.pose.inverse().transform_point(point)
        return all(abs(c) <= s / 2 + tolerance for c, s in zip(local, self.size, strict=True))


@dataclass(frozen=True)
class Mimic:
    """A joint that follows a gripper joint: ``value = multiplier * driver + offset``."""

    joint: str
    driver: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Gripper:
    """Gripper joints with their open and closed values (one per joint), and the links that
    may touch a grasped object (the child links of the gripper joints and of the joints
    that mimic them are always included).

    ``mimics`` are declared followers; with ``detect_mimics`` the URDF's ``<mimic>``
    joints of the gripper joints are added at load (a declared one wins)."""

    joints: tuple[str, ...]
    open: tuple[float, ...]
    closed: tuple[float, ...]
    touch_links: tuple[str, ...] = ()
    mimics: tuple[Mimic, ...] = ()
    detect_mimics: bool = True
    force: float | None = None
    """Force (N) or torque (N m) per gripper joint in simulation; None: the backend's."""
    type: Literal["fingers", "attach"] = "fingers"
    """``fingers``: the joints close on the object; ``attach``: no fingers, the object
    within :attr:`reach` of the robot is fixed to the end-effector frame (a base-only
    robot carrying a crate)."""
    reach: float = 0.05
    """Attach gripper: how far (m) from the robot (its links and platform) the object may
    be and still be attached."""
    lift: float = 0.01
    """Attach gripper: how high (m) the attached object is raised in simulation, so that it
    is carried instead of dragged along its support."""

    @property
    def attaches(self) -> bool:
        """An attach gripper (no fingers)."""
        return self.type == "attach"


@dataclass(frozen=True)
class MobileBase:
    """A planar base: configuration (x, y, yaw) of the base frame on the floor.

    The robot's URDF base sits at ``robot.base`` relative to the base frame; ``shapes`` (in
    the base frame) are the platform's geometry, moving with it.
    """

    x_limits: tuple[float, float]
    y_limits: tuple[float, float]
    yaw_limits: tuple[float, float] = (-math.pi, math.pi)
    home: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shapes: tuple[Shape, ...] = ()
    linear_velocity: float = 0.5
    angular_velocity: float = 1.0
    acceleration: float = 0.5


BASE_JOINTS = ("base_x", "base_y", "base_yaw")

BASE_ONLY_URDF = Path(__file__).with_name("base_only.urdf")
"""The URDF of a robot given by its platform's shapes alone: one link, no geometry."""
BASE_ONLY_LINK = "base_frame"
"""That URDF's link, the default end effector of a base-only robot: the base frame."""


@dataclass(frozen=True)
class RobotSpec:
    """One robot: URDF, mounting, the planned joints and where they rest, gripper, base."""

    name: str
    urdf: str
    base: Pose
    joints: tuple[str, ...]
    home: tuple[float, ...]
    end_effector: str
    gripper: Gripper | None = None
    mobile_base: MobileBase | None = None
    acceleration: float = 2.0
    velocity_scale: float = 1.0
    line: int | None = None
    tcp: Pose | None = None
    """Tool-centre point in the end-effector link frame (grasps are given for it)."""
    tcp_link: str | None = None
    """A link whose frame is the tool-centre point (then the planned end effector)."""
    srdf: str | None = None
    allowed_collisions: tuple[tuple[str, str, int | None], ...] = ()
    """Link pairs never checked against each other (SRDF ``disable_collisions``), each
    with its SRDF line."""

    @property
    def base_only(self) -> bool:
        """A mobile base without planned arm joints: it picks by driving and attaching."""
        return self.mobile_base is not None and not self.joints

    @property
    def configuration_names(self) -> tuple[str, ...]:
        """All planned degrees of freedom: ``base_x base_y base_yaw`` (mobile) then joints."""
        return (BASE_JOINTS if self.mobile_base else ()) + self.joints

    @property
    def home_configuration(self) -> tuple[float, ...]:
        """Home values of :attr:`configuration_names`."""
        return (self.mobile_base.home if self.mobile_base else ()) + self.home


@dataclass(frozen=True)
class PlannerConfig:
    """OMPL planner by name, its parameters (``range`` -> ``setRange``), and run settings.

    ``resolution`` is the edge-checking step in configuration space (rad, m for a base);
    ``optimize`` false stops optimizing planners at their first solution.
    """

    name: str = "RRTConnect"
    time_limit: float = 5.0
    simplify: bool = True
    simplify_time: float = 0.05
    resolution: float = 0.02
    optimize: bool = False
    seed: int = 0
    params: tuple[tuple[str, float], ...] = ()
    line: int | None = None
    param_lines: tuple[int | None, ...] = ()


@dataclass(frozen=True)
class Query:
    """A plain motion problem: ``start`` (``None`` = home) and ``goal`` configurations of
    ``group`` (``arm``, ``base`` or ``all``)."""

    name: str
    start: tuple[float, ...] | None
    goal: tuple[float, ...]
    group: str = "arm"
    line: int | None = None


@dataclass(frozen=True)
class CollisionConfig:
    """``margin``: penetration (m) tolerated before a contact counts as a collision;
    ``self_samples``: random configurations sampled at load to find link pairs that never
    collide (0 keeps every non-adjacent pair)."""

    margin: float = 0.001
    self_samples: int = 1000


@dataclass(frozen=True)
class Camera:
    """Snapshot camera: looks at ``target`` from ``yaw``/``pitch`` (degrees) at
    ``distance`` (m); ``None`` fields are chosen to fit the whole scene."""

    yaw: float = 135.0
    pitch: float = -30.0
    distance: float | None = None
    target: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Scene:
    """A parsed scene file."""

    name: str
    path: str | None
    robots: tuple[RobotSpec, ...]
    obstacles: tuple[Body, ...] = ()
    objects: tuple[Body, ...] = ()
    regions: tuple[Region, ...] = ()
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    queries: tuple[Query, ...] = ()
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    camera: Camera = field(default_factory=Camera)

    @property
    def robot(self) -> RobotSpec:
        """The first (planned) robot."""
        return self.robots[0]

    def object(self, label: str) -> Body:
        """The movable object with this label."""
        for o in self.objects:
            if o.label == label:
                return o
        known = ", ".join(o.label for o in self.objects) or "none"
        raise KeyError(f"no object {label!r} in scene {self.name!r} (known: {known})")

    def region(self, name: str) -> Region:
        """The region with this name."""
        for r in self.regions:
            if r.name == name:
                return r
        known = ", ".join(r.name for r in self.regions) or "none"
        raise KeyError(f"no region {name!r} in scene {self.name!r} (known: {known})")


# --------------------------------------------------------------------------- XML reading


_Node = XmlNode
_parse_xml = parse_xml


class _Reader(ElementReader):
    """The shared element checks plus the scene's own value kinds (poses, URDF paths)."""

    def pose(self, node: _Node) -> Pose:
        xyz = self.floats(node, "xyz", 3, (0.0, 0.0, 0.0), bound=WORKSPACE_M, unit="m")
        quat = self.floats(node, "quat", 4, (0.0, 0.0, 0.0, 1.0), bound=MAX_SIZE_M)
        try:
            q = normalize_quaternion(quat)
        except ValueError:
            raise self.error(node, f"quaternion of <{node.tag}> has zero length") from None
        return Pose.of(xyz, q)

    def urdf(self, node: _Node, attribute: str = "urdf") -> str:
        kind = attribute.upper()
        raw = node.attrib[attribute]
        if raw.startswith(PYBULLET_DATA_PREFIX):
            import pybullet_data  # only a path lookup; no pybullet import

            path = Path(pybullet_data.getDataPath()) / raw[len(PYBULLET_DATA_PREFIX):]
        else:
            path = Path(raw) if Path(raw).is_absolute() else self.base_dir / raw
        if not path.is_file():
            raise self.error(
                node,
                f"{kind} not found: {raw} (looked at {path})",
                f"paths are relative to the scene file, or pybullet_data:DIR/FILE.{attribute}",
            )
        return str(path.resolve())


_POSE = ("xyz", "quat")
_SHAPES = ("box", "cylinder", "sphere")


_SIZE = (lambda v: 0 < v <= MAX_SIZE_M, f"in (0, {MAX_SIZE_M:g}] m")


def _shape(r: _Reader, node: _Node) -> Shape:
    positive = _SIZE
    rgba = r.floats(node, "rgba", 4, DEFAULT_RGBA)
    if not all(0.0 <= c <= 1.0 for c in rgba):
        raise r.error(node, "rgba values must lie in [0, 1]")
    pose = r.pose(node)
    if node.tag == "box":
        r.check(node, (*_POSE, "size", "rgba"), required=("size",))
        size = r.floats(node, "size", 3, bound=MAX_SIZE_M, unit="m")
        if min(size) <= 0:
            raise r.error(node, "box size must be positive")
        return Shape("box", size=(size[0], size[1], size[2]), rgba=rgba, pose=pose)  # type: ignore[arg-type]
    if node.tag == "cylinder":
        r.check(node, (*_POSE, "radius", "length", "rgba"), required=("radius", "length"))
        return Shape(
            "cylinder",
            radius=r.number(node, "radius", check=positive[0], what=positive[1]),
            length=r.number(node, "length", check=positive[0], what=positive[1]),
            rgba=rgba,  # type: ignore[arg-type]
            pose=pose,
        )
    r.check(node, (*_POSE, "radius", "rgba"), required=("radius",))
    return Shape(
        "sphere",
        radius=r.number(node, "radius", check=positive[0], what=positive[1]),
        rgba=rgba,  # type: ignore[arg-type]
        pose=pose,
    )


def default_grasps(shapes: Sequence[Shape]) -> tuple[Grasp, ...]:
    """Grasps for an object without any: ``top`` (approach from above, fingers closing
    along the object's y axis) and ``side`` (approach along +x, horizontal), computed from
    the first shape's extents. The end-effector z axis is the approach direction."""
    if not shapes:
        return ()
    shape = shapes[0]
    hx, _hy, hz = shape.half_extents()
    centre = shape.pose.position
    # Hold the top part, at most 2.5 cm deep, so the fingers clear the support surface.
    top_depth = min(0.025, hz)
    top = Pose((centre[0], centre[1], centre[2] + hz - top_depth), (1.0, 0.0, 0.0, 0.0))
    # Side: z_ee = +x_obj, y_ee = +y_obj... rotate +90 deg about y: z -> x, and keep
    # the fingers horizontal; grasp at the centre, 1 cm inside the near face.
    s = math.sqrt(0.5)
    side = Pose((centre[0] - hx + min(0.01, hx), centre[1], centre[2]), (0.0, s, 0.0, s))
    return (Grasp("top", top), Grasp("side", side))


def _body(r: _Reader, node: _Node, movable: bool) -> Body:
    attributes = (*_POSE, "label" if movable else "name", "urdf", "scale", "mass")
    children = (*_SHAPES, "grasp") if movable else _SHAPES
    key = "label" if movable else "name"
    r.check(node, attributes, children, required=(key,))
    urdf = r.urdf(node) if "urdf" in node.attrib else None
    shapes = tuple(_shape(r, c) for c in node.children if c.tag in _SHAPES)
    if urdf is None and not shapes:
        raise r.error(node, f"<{node.tag}> {node.attrib[key]!r} needs a urdf or a shape")
    if urdf is not None and shapes:
        raise r.error(node, f"<{node.tag}> {node.attrib[key]!r} has both a urdf and shapes")
    grasps = []
    for g in node.children:
        if g.tag == "grasp":
            r.check(g, (*_POSE, "name"), required=("name",))
            grasps.append(Grasp(g.attrib["name"], r.pose(g)))
    if movable and not grasps:
        grasps = list(default_grasps(shapes))
    return Body(
        label=node.attrib[key],
        pose=r.pose(node),
        urdf=urdf,
        shapes=shapes,
        scale=r.number(node, "scale", 1.0, lambda v: 0 < v <= MAX_SCALE,
                       f"in (0, {MAX_SCALE:g}]"),
        mass=r.number(node, "mass", 0.1 if movable else 0.0, lambda v: 0 <= v <= MAX_MASS_KG,
                      f"in [0, {MAX_MASS_KG:g}] kg"),
        grasps=tuple(grasps),
        movable=movable,
        line=node.line,
    )


def _robot(r: _Reader, node: _Node) -> RobotSpec:
    r.check(
        node,
        (*_POSE, "name", "urdf", "end_effector", "acceleration", "velocity_scale", "tcp",
         "srdf"),
        ("joints", "home", "gripper", "mobile_base"),
        required=("name",),
    )
    has_base = any(c.tag == "mobile_base" for c in node.children)
    for needed in ("urdf", "end_effector"):
        # a base-only robot may be its platform's shapes alone (the built-in empty URDF)
        if needed not in node.attrib and not (has_base and not _has_joints(node)):
            raise r.error(node, f"<robot> needs attribute {needed!r}",
                          "only a <mobile_base> robot without <joints> may leave out urdf "
                          "and end_effector (docs/robots.md, 'A robot without an arm')")
    urdf = r.urdf(node) if "urdf" in node.attrib else str(BASE_ONLY_URDF)
    joints: tuple[str, ...] = ()
    home: tuple[float, ...] | None = None
    gripper = None
    mobile = None
    for child in node.children:
        if child.tag == "joints":
            r.check(child, ("names",), required=("names",))
            joints = r.names(child, "names")
        elif child.tag == "home":
            r.check(child, ("values",), required=("values",))
            home = r.floats(child, "values", bound=MAX_JOINT_VALUE)
            home_node = child
        elif child.tag == "gripper" and child.attrib.get("type") == "attach":
            gripper = _attach_gripper(r, child)
        elif child.tag == "gripper":
            if child.attrib.get("type", "fingers") != "fingers":
                raise r.error(child, f"gripper type must be fingers or attach, got "
                              f"{child.attrib['type']!r}")
            r.check(child, ("type", "joints", "open", "closed", "touch_links", "detect_mimics",
                            "force"), ("mimic",), required=("joints",))
            gjoints = r.names(child, "joints")
            n = len(gjoints)

            def per_joint(attr: str, default: float, child: _Node = child, n: int = n) -> tuple[float, ...]:
                values = r.floats(child, attr, None, (default,), bound=MAX_JOINT_VALUE)
                if len(values) == 1:
                    values = values * n
                if len(values) != n:
                    raise r.error(child, f"{attr!r} needs 1 or {n} values, got {len(values)}")
                return values

            mimics = []
            for m in child.children:
                r.check(m, ("joint", "of", "multiplier", "offset"), required=("joint", "of"))
                if m.attrib["of"] not in gjoints:
                    raise r.error(m, f"<mimic of={m.attrib['of']!r}> is not a gripper joint",
                                  "gripper joints: " + " ".join(gjoints))
                mimics.append(Mimic(m.attrib["joint"], m.attrib["of"],
                                    r.number(m, "multiplier", 1.0, bound=MAX_JOINT_VALUE),
                                    r.number(m, "offset", 0.0, bound=MAX_JOINT_VALUE)))
            gripper = Gripper(gjoints, per_joint("open", 0.04), per_joint("closed", 0.0),
                              r.names(child, "touch_links"), tuple(mimics),
                              r.boolean(child, "detect_mimics", True),
                              (r.number(child, "force", None, lambda v: 0 < v <= MAX_MASS_KG,
                                        f"in (0, {MAX_MASS_KG:g}]")
                               if "force" in child.attrib else None))
        elif child.tag == "mobile_base":
            r.check(
                child,
                ("x", "y", "yaw", "home", "linear_velocity", "angular_velocity", "acceleration"),
                _SHAPES,
                required=("x", "y"),
            )
            x = r.floats(child, "x", 2, bound=WORKSPACE_M, unit="m")
            y = r.floats(child, "y", 2, bound=WORKSPACE_M, unit="m")
            yaw = r.floats(child, "yaw", 2, (-math.pi, math.pi), bound=MAX_JOINT_VALUE)
            for lim, what in ((x, "x"), (y, "y"), (yaw, "yaw")):
                # equal yaw limits fix the heading (a base that never turns)
                if lim[0] > lim[1] or (lim[0] == lim[1] and what != "yaw"):
                    raise r.error(child, f"{what} limits must be 'min max' with min < max"
                                  + (" (or min = max for a fixed yaw)" if what == "yaw" else ""))
            bh = r.floats(child, "home", 3, (0.0, 0.0, 0.0), bound=WORKSPACE_M)
            positive = (lambda v: 0 < v <= MAX_SPEED, f"in (0, {MAX_SPEED:g}]")
            mobile = MobileBase(
                (x[0], x[1]), (y[0], y[1]), (yaw[0], yaw[1]), (bh[0], bh[1], bh[2]),
                tuple(_shape(r, s) for s in child.children),
                r.number(child, "linear_velocity", 0.5, *positive),
                r.number(child, "angular_velocity", 1.0, *positive),
                r.number(child, "acceleration", 0.5, *positive),
            )
    if not joints and mobile is None:
        raise r.error(node, f"robot {node.attrib['name']!r} needs <joints names='...'/>",
                      "only a robot with a <mobile_base> may have no planned joints")
    if gripper is not None and gripper.attaches and joints:
        raise r.error(node, f"robot {node.attrib['name']!r}: <gripper type=\"attach\"> is for "
                      "a base-only robot (a <mobile_base> and no <joints>)",
                      "give an arm a finger gripper: <gripper joints=...>")
    if len(set(joints)) != len(joints):
        raise r.error(node, "planned joints are listed twice")
    if home is None:
        home = (0.0,) * len(joints)
    elif len(home) != len(joints):
        raise r.error(home_node, f"home has {len(home)} values for {len(joints)} joints")
    tcp, tcp_link = _tcp(r, node)
    srdf = r.urdf(node, "srdf") if "srdf" in node.attrib else None
    return RobotSpec(
        name=node.attrib["name"],
        urdf=urdf,
        base=r.pose(node),
        joints=joints,
        home=home,
        end_effector=node.attrib.get("end_effector", BASE_ONLY_LINK),
        gripper=gripper,
        mobile_base=mobile,
        acceleration=r.number(node, "acceleration", 2.0, lambda v: 0 < v <= 10 * MAX_SPEED,
                              f"in (0, {10 * MAX_SPEED:g}]"),
        velocity_scale=r.number(node, "velocity_scale", 1.0, lambda v: 0 < v <= 1, "in (0, 1]"),
        line=node.line,
        tcp=tcp,
        tcp_link=tcp_link,
        srdf=srdf,
        allowed_collisions=read_srdf_disabled(srdf) if srdf else (),
    )


def _has_joints(node: _Node) -> bool:
    return any(c.tag == "joints" and c.attrib.get("names", "").strip() for c in node.children)


def _attach_gripper(r: _Reader, node: _Node) -> Gripper:
    """``<gripper type="attach" reach=".." lift=".."/>``: no fingers (docs/scene.md)."""
    r.check(node, ("type", "reach", "lift"))
    return Gripper((), (), (), type="attach",
                   reach=r.number(node, "reach", 0.05, lambda v: 0 < v <= 1.0, "in (0, 1] m"),
                   lift=r.number(node, "lift", 0.01, lambda v: 0 <= v <= 0.1, "in [0, 0.1] m"))


def base_grasps(shapes: Sequence[Shape], platform: Sequence[Shape],
                gap: float = 0.02) -> tuple[Grasp, ...]:
    """Grasps of a base-only robot for an object without ``<grasp>``: the base frame on
    the floor beside the object, facing it, its platform ``gap`` (m) from the object's
    first shape: ``minus_x`` (the base on the object's -x side), ``plus_x``, ``minus_y``,
    ``plus_y``. A grasp's pose is the base frame in the object frame (x, y, yaw used)."""
    if not shapes:
        return ()
    hx, hy, _ = shapes[0].half_extents()
    cx, cy, _ = shapes[0].pose.position
    front = max((s.pose.position[0] + s.half_extents()[0] for s in platform), default=0.0)
    out = []
    for name, dx, dy, yaw in (("minus_x", -1, 0, 0.0), ("plus_x", 1, 0, math.pi),
                              ("minus_y", 0, -1, math.pi / 2), ("plus_y", 0, 1, -math.pi / 2)):
        d = (hx if dx else hy) + front + gap
        out.append(Grasp(name, Pose.planar(cx + dx * d, cy + dy * d, yaw)))
    return tuple(out)


def _tcp(r: _Reader, node: _Node) -> tuple[Pose | None, str | None]:
    """``tcp``: a link name, or ``x y z`` / ``x y z qx qy qz qw`` in the end-effector frame."""
    raw = node.attrib.get("tcp")
    if raw is None or not raw.strip():
        return None, None
    parts = raw.replace(",", " ").split()
    try:
        values = [float(v) for v in parts]
    except ValueError:
        if len(parts) != 1:
            raise r.error(node, f"tcp must be a link name or 3 or 7 numbers, got {raw!r}") from None
        return None, parts[0]
    if len(values) not in (3, 7) or not all(math.isfinite(v) and abs(v) <= MAX_SIZE_M
                                            for v in values):
        raise r.error(node, f"tcp must be a link name or 3 or 7 numbers, got {raw!r}",
                      "x y z (m) or x y z qx qy qz qw, in the end_effector link's frame")
    quat = tuple(values[3:]) if len(values) == 7 else (0.0, 0.0, 0.0, 1.0)
    try:
        q = normalize_quaternion(quat)
    except ValueError:
        raise r.error(node, "the tcp quaternion has zero length") from None
    return Pose.of(values[:3], q), None


def read_srdf_disabled(path: str) -> tuple[tuple[str, str, int | None], ...]:
    """The ``<disable_collisions link1= link2=/>`` pairs of an SRDF file, with their lines.

    Other SRDF elements (groups, states, end effectors, virtual joints) are ignored."""
    root = parse_xml(read_text_file(Path(path), "SRDF file"), path)
    r = ElementReader(path, Path(path).parent)
    if root.tag != "robot":
        raise r.error(root, f"the root element of an SRDF must be <robot>, not <{root.tag}>")
    pairs = []
    for node in root.children:
        if node.tag == "disable_collisions":
            for attr in ("link1", "link2"):
                if not node.attrib.get(attr, "").strip():
                    raise r.error(node, f"<disable_collisions> needs attribute {attr!r}")
            pairs.append((node.attrib["link1"], node.attrib["link2"], node.line))
    return tuple(pairs)


def _with_tcp(objects: Sequence[Body], tcp: Pose) -> tuple[Body, ...]:
    """Objects whose grasps (given for the tool-centre point) are re-expressed for the
    end-effector link: ``grasp @ tcp^-1``."""
    inverse = tcp.inverse()
    return tuple(
        dataclasses.replace(o, grasps=tuple(Grasp(g.name, g.pose @ inverse) for g in o.grasps))
        for o in objects)


def _planner(r: _Reader, node: _Node) -> PlannerConfig:
    r.check(
        node,
        ("name", "time_limit", "simplify", "simplify_time", "resolution", "optimize", "seed"),
        ("param",),
    )
    params = []
    lines = []
    for p in node.children:
        r.check(p, ("name", "value"), required=("name", "value"))
        params.append((p.attrib["name"], r.number(p, "value", bound=1e9)))
        lines.append(p.line)
    return PlannerConfig(
        name=node.attrib.get("name", "RRTConnect"),
        time_limit=r.number(node, "time_limit", 5.0, lambda v: 0 < v <= MAX_TIME_S,
                            f"in (0, {MAX_TIME_S:g}] s"),
        simplify=r.boolean(node, "simplify", True),
        simplify_time=r.number(node, "simplify_time", 0.05, lambda v: 0 <= v <= MAX_TIME_S,
                               f"in [0, {MAX_TIME_S:g}] s"),
        resolution=r.number(node, "resolution", 0.02, lambda v: 0 < v <= 1.0, "in (0, 1]"),
        optimize=r.boolean(node, "optimize", False),
        seed=int(r.number(node, "seed", 0, lambda v: 0 <= v < 2**31 and v == int(v),
                          "a natural number below 2^31")),
        params=tuple(params),
        line=node.line,
        param_lines=tuple(lines),
    )


def _regions_on_objects(r: _Reader, regions: list[Region], nodes: list[_Node],
                        objects: list[Body]) -> list[Region]:
    """Regions ``on`` an object placed over it (their pose then is relative to it); an
    unknown object is an error at the region's line."""
    poses = {b.label: b.pose for b in objects}
    placed = []
    for region, node in zip(regions, nodes, strict=True):
        if region.on is not None:
            if region.on not in poses:
                known = ", ".join(sorted(poses)) or "none"
                raise r.error(node, f"region {region.name!r}: on={region.on!r} is no object "
                                    "of the scene", hint=f"objects: {known}")
            region = region_at(dataclasses.replace(region, offset=region.pose), poses)
        placed.append(region)
    return placed


# What to do with the original framework's files where a scene is required.
_KAUTHAM_HINTS = {
    "Config": "a ktmpb tampconfig: run tampbt import-kautham FILE -o DIR, or pass it to "
              "plan/run/snapshot directly",
    "Problem": "a Kautham problem file: run tampbt import-kautham on the ktmpb tampconfig "
               "that names it, or pass it to snapshot directly"}


def parse_scene(text: str, file: str = "<scene>", base_dir: Path | None = None) -> Scene:
    """Parse scene XML ``text``; relative URDF paths resolve against ``base_dir``."""
    root = _parse_xml(text, file)
    r = _Reader(file, base_dir or Path.cwd())
    if root.tag != "scene":
        raise r.error(root, f"the root element must be <scene>, not <{root.tag}>",
                      hint=_KAUTHAM_HINTS.get(root.tag))
    r.check(root, ("name",), ("robot", "obstacle", "object", "region", "planner", "query", "collision",
                          "camera"))
    robots: list[RobotSpec] = []
    obstacles: list[Body] = []
    objects: list[Body] = []
    regions: list[Region] = []
    region_nodes: list[_Node] = []
    queries: list[Query] = []
    planner = PlannerConfig()
    collision = CollisionConfig()
    camera = Camera()
    seen: dict[str, int] = {}

    def unique(node: _Node, name: str) -> None:
        if name in seen:
            raise r.error(node, f"name {name!r} is used twice (first on line {seen[name]})")
        seen[name] = node.line

    explicit_grasps: set[str] = set()
    for child in root.children:
        if child.tag == "object" and any(c.tag == "grasp" for c in child.children):
            explicit_grasps.add(child.attrib.get("label", ""))
        if child.tag == "robot":
            robots.append(_robot(r, child))
            unique(child, robots[-1].name)
        elif child.tag in ("obstacle", "object"):
            body = _body(r, child, movable=child.tag == "object")
            unique(child, body.label)
            (objects if body.movable else obstacles).append(body)
        elif child.tag == "region":
            r.check(child, (*_POSE, "name", "size", "on"), required=("name", "size"))
            size = r.floats(child, "size", 3, bound=MAX_SIZE_M, unit="m")
            if min(size) < 0:
                raise r.error(child, "region size must be non-negative")
            regions.append(Region(child.attrib["name"], r.pose(child), (size[0], size[1], size[2]),
                                  child.line, child.attrib.get("on", "").strip() or None))
            region_nodes.append(child)
            unique(child, child.attrib["name"])
        elif child.tag == "planner":
            planner = _planner(r, child)
        elif child.tag == "collision":
            r.check(child, ("margin", "self_samples"))
            collision = CollisionConfig(
                r.number(child, "margin", 0.001, lambda v: 0 <= v <= 0.1, "in [0, 0.1] m"),
                int(r.number(child, "self_samples", 1000, lambda v: 0 <= v <= 1e6,
                             "in [0, 1e6]")),
            )
        elif child.tag == "camera":
            r.check(child, ("yaw", "pitch", "distance", "target"))
            target = (r.floats(child, "target", 3, bound=WORKSPACE_M, unit="m")
                      if "target" in child.attrib else None)
            camera = Camera(
                r.number(child, "yaw", 135.0, bound=360.0),
                r.number(child, "pitch", -30.0, bound=360.0),
                (r.number(child, "distance", None, lambda v: 0 < v <= 10 * WORKSPACE_M,
                          f"in (0, {10 * WORKSPACE_M:g}] m")
                 if "distance" in child.attrib else None),
                (target[0], target[1], target[2]) if target else None,
            )
        elif child.tag == "query":
            r.check(child, ("name", "start", "goal", "group"), required=("goal",))
            start_raw = child.attrib.get("start", "home").strip()
            start = (None if start_raw == "home"
                     else r.floats(child, "start", bound=MAX_JOINT_VALUE))
            group = child.attrib.get("group", "arm")
            if group not in ("arm", "base", "all"):
                raise r.error(child, f"query group must be arm, base or all, got {group!r}")
            queries.append(Query(child.attrib.get("name", f"query{len(queries) + 1}"), start,
                                 r.floats(child, "goal", bound=MAX_JOINT_VALUE), group,
                                 child.line))
    if not robots:
        raise r.error(root, "a scene needs at least one <robot>")
    regions = _regions_on_objects(r, regions, region_nodes, objects)
    first = robots[0]
    if first.base_only and first.mobile_base is not None:
        # a base-only robot grasps by standing beside the object, not from above
        objects = [o if o.label in explicit_grasps else dataclasses.replace(
            o, grasps=base_grasps(o.shapes, first.mobile_base.shapes)) for o in objects]
    if robots[0].tcp is not None:  # grasps are for the planned robot's tool-centre point
        objects = list(_with_tcp(objects, robots[0].tcp))
    return Scene(
        name=root.attrib.get("name", Path(file).stem),
        path=file,
        robots=tuple(robots),
        obstacles=tuple(obstacles),
        objects=tuple(objects),
        regions=tuple(regions),
        planner=planner,
        queries=tuple(queries),
        collision=collision,
        camera=camera,
    )


def read_scene(path: str | Path) -> Scene:
    """Parse the scene file at ``path``."""
    p = Path(path)
    return parse_scene(read_text_file(p, "scene file"), str(p), p.parent)


def load_scene(name_or_path: str | Path) -> Scene:
    """A scene by file path, or by the name of a built-in scene (``panda-table``, ...)."""
    from tampbt.scenarios import builtin_scene_names, builtin_scene_path

    text = str(name_or_path)
    path = builtin_scene_path(text)
    if path is not None:
        return read_scene(path)
    p = Path(text)
    if not p.exists() and p.suffix == "":
        names = ", ".join(builtin_scene_names())
        raise InputError(f"no scene file or built-in scene called {text!r}", hint=f"built-in: {names}")
    return read_scene(p)
