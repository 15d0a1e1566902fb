"""Reading the scene file (reference: docs/scene.md): SI units, quaternions (x y z w).

Parsing is strict: an unknown element or attribute, a missing file or a malformed number is
an :class:`~tampbt.errors.InputError` naming the file and line. Each element has its reader
function, found by tag (``_SCENE_CHILDREN``, ``_ROBOT_CHILDREN``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import read_text_file
from tampbt.geometry.pose import Pose, normalize_quaternion
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene_model import (
    BASE_ONLY_LINK,
    BASE_ONLY_URDF,
    DEFAULT_RGBA,
    MAX_JOINT_VALUE,
    MAX_MASS_KG,
    MAX_SCALE,
    MAX_SIZE_M,
    MAX_SPEED,
    MAX_TIME_S,
    PYBULLET_DATA_PREFIX,
    UPRIGHT_TOLERANCE_DEG,
    WORKSPACE_M,
    Body,
    Camera,
    CollisionConfig,
    Grasp,
    Gripper,
    Mimic,
    MobileBase,
    PlannerConfig,
    Query,
    Region,
    RobotSpec,
    Scene,
    Shape,
)
from tampbt.xmlfile import ElementReader, XmlNode, parse_xml

__all__ = ["base_grasps", "default_grasps", "parse_scene", "read_scene", "read_srdf_disabled"]


# --------------------------------------------------------------------------- XML reading


class _Reader(ElementReader):
    """The shared element checks plus the scene's own value kinds (poses, URDF paths)."""

    def pose(self, node: XmlNode) -> Pose:
        xyz = self.floats(node, "xyz", 3, (0.0, 0.0, 0.0), bound=WORKSPACE_M, unit="m")
        quat = self.floats(node, "quat", 4, (0.0, 0.0, 0.0, 1.0), bound=MAX_SIZE_M)
        try:
            q = normalize_quaternion(quat)
        except ValueError:
            raise self.error(node, f"quaternion of <{node.tag}> has zero length") from None
        return Pose.of(xyz, q)

    def urdf(self, node: XmlNode, attribute: str = "urdf") -> str:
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


def _shape(r: _Reader, node: XmlNode) -> Shape:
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


def _body(r: _Reader, node: XmlNode, movable: bool) -> Body:
    attributes = (*_POSE, "label" if movable else "name", "urdf", "scale", "mass",
                  *(("upright", "upright_tolerance") if movable else ()))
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
        upright_tolerance=_upright_tolerance(r, node) if movable else UPRIGHT_TOLERANCE_DEG,
    )


def _upright_tolerance(r: _Reader, node: XmlNode) -> float | None:
    """An object's ``upright_tolerance`` (degrees, default UPRIGHT_TOLERANCE_DEG), or None
    for ``upright="false"`` (it may lie any way when the goal is verified)."""
    if not r.boolean(node, "upright", True):
        if "upright_tolerance" in node.attrib:
            raise r.error(node, f"<object> {node.attrib['label']!r}: upright=\"false\" "
                          "takes no upright_tolerance")
        return None
    return r.number(node, "upright_tolerance", UPRIGHT_TOLERANCE_DEG,
                    lambda v: 0 < v <= 180, "in (0, 180] degrees")


@dataclass
class _RobotParts:
    """What a ``<robot>``'s children give, as they are read."""

    joints: tuple[str, ...] = ()
    home: tuple[float, ...] | None = None
    home_node: XmlNode | None = None
    gripper: Gripper | None = None
    mobile: MobileBase | None = None


def _robot_joints(r: _Reader, child: XmlNode, parts: _RobotParts) -> None:
    r.check(child, ("names",), required=("names",))
    parts.joints = r.names(child, "names")


def _robot_home(r: _Reader, child: XmlNode, parts: _RobotParts) -> None:
    r.check(child, ("values",), required=("values",))
    parts.home = r.floats(child, "values", bound=MAX_JOINT_VALUE)
    parts.home_node = child


def _robot_gripper(r: _Reader, child: XmlNode, parts: _RobotParts) -> None:
    if child.attrib.get("type") == "attach":
        parts.gripper = _attach_gripper(r, child)
    else:
        parts.gripper = _finger_gripper(r, child)


def _robot_mobile_base(r: _Reader, child: XmlNode, parts: _RobotParts) -> None:
    parts.mobile = _mobile_base(r, child)


# <robot>'s children, by tag (r.check has refused any other)
_ROBOT_CHILDREN = {"joints": _robot_joints, "home": _robot_home, "gripper": _robot_gripper,
                   "mobile_base": _robot_mobile_base}


def _robot(r: _Reader, node: XmlNode) -> RobotSpec:
    r.check(
        node,
        (*_POSE, "name", "urdf", "end_effector", "acceleration", "velocity_scale", "tcp",
         "srdf"),
        tuple(_ROBOT_CHILDREN),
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
    parts = _RobotParts()
    for child in node.children:
        _ROBOT_CHILDREN[child.tag](r, child, parts)
    home = _check_robot(r, node, parts)
    tcp, tcp_link = _tcp(r, node)
    srdf = r.urdf(node, "srdf") if "srdf" in node.attrib else None
    return RobotSpec(
        name=node.attrib["name"],
        urdf=urdf,
        base=r.pose(node),
        joints=parts.joints,
        home=home,
        end_effector=node.attrib.get("end_effector", BASE_ONLY_LINK),
        gripper=parts.gripper,
        mobile_base=parts.mobile,
        acceleration=r.number(node, "acceleration", 2.0, lambda v: 0 < v <= 10 * MAX_SPEED,
                              f"in (0, {10 * MAX_SPEED:g}]"),
        velocity_scale=r.number(node, "velocity_scale", 1.0, lambda v: 0 < v <= 1, "in (0, 1]"),
        line=node.line,
        tcp=tcp,
        tcp_link=tcp_link,
        srdf=srdf,
        allowed_collisions=read_srdf_disabled(srdf) if srdf else (),
    )


def _check_robot(r: _Reader, node: XmlNode, parts: _RobotParts) -> tuple[float, ...]:
    """The checks across a robot's children; its home configuration (zeros by default)."""
    joints, gripper = parts.joints, parts.gripper
    if not joints and parts.mobile is None:
        raise r.error(node, f"robot {node.attrib['name']!r} needs <joints names='...'/>",
                      "only a robot with a <mobile_base> may have no planned joints")
    if gripper is not None and gripper.attaches and joints:
        raise r.error(node, f"robot {node.attrib['name']!r}: <gripper type=\"attach\"> is for "
                      "a base-only robot (a <mobile_base> and no <joints>)",
                      "give an arm a finger gripper: <gripper joints=...>")
    if len(set(joints)) != len(joints):
        raise r.error(node, "planned joints are listed twice")
    if parts.home is None:
        return (0.0,) * len(joints)
    if len(parts.home) != len(joints):
        assert parts.home_node is not None
        raise r.error(parts.home_node,
                      f"home has {len(parts.home)} values for {len(joints)} joints")
    return parts.home


def _finger_gripper(r: _Reader, child: XmlNode) -> Gripper:
    """``<gripper joints=".." open=".." closed=".."><mimic .../></gripper>``."""
    if child.attrib.get("type", "fingers") != "fingers":
        raise r.error(child, f"gripper type must be fingers or attach, got "
                      f"{child.attrib['type']!r}")
    r.check(child, ("type", "joints", "open", "closed", "touch_links", "detect_mimics",
                    "force"), ("mimic",), required=("joints",))
    gjoints = r.names(child, "joints")
    n = len(gjoints)

    def per_joint(attr: str, default: float) -> tuple[float, ...]:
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
    return Gripper(gjoints, per_joint("open", 0.04), per_joint("closed", 0.0),
                   r.names(child, "touch_links"), tuple(mimics),
                   r.boolean(child, "detect_mimics", True),
                   (r.number(child, "force", None, lambda v: 0 < v <= MAX_MASS_KG,
                             f"in (0, {MAX_MASS_KG:g}]")
                    if "force" in child.attrib else None))


def _mobile_base(r: _Reader, child: XmlNode) -> MobileBase:
    """``<mobile_base x=".." y=".." yaw="..">`` with its platform's shapes."""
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
    return MobileBase(
        (x[0], x[1]), (y[0], y[1]), (yaw[0], yaw[1]), (bh[0], bh[1], bh[2]),
        tuple(_shape(r, s) for s in child.children),
        r.number(child, "linear_velocity", 0.5, *positive),
        r.number(child, "angular_velocity", 1.0, *positive),
        r.number(child, "acceleration", 0.5, *positive),
    )


def _has_joints(node: XmlNode) -> bool:
    return any(c.tag == "joints" and c.attrib.get("names", "").strip() for c in node.children)


def _attach_gripper(r: _Reader, node: XmlNode) -> Gripper:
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


def _tcp(r: _Reader, node: XmlNode) -> tuple[Pose | None, str | None]:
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


def _planner(r: _Reader, node: XmlNode) -> PlannerConfig:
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


def _regions_on_objects(r: _Reader, regions: list[Region], nodes: list[XmlNode],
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


@dataclass
class _SceneParts:
    """What a ``<scene>``'s children give, as they are read (names checked unique)."""

    r: _Reader
    robots: list[RobotSpec] = field(default_factory=list)
    obstacles: list[Body] = field(default_factory=list)
    objects: list[Body] = field(default_factory=list)
    regions: list[Region] = field(default_factory=list)
    region_nodes: list[XmlNode] = field(default_factory=list)
    queries: list[Query] = field(default_factory=list)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    camera: Camera = field(default_factory=Camera)
    seen: dict[str, int] = field(default_factory=dict)

    def unique(self, node: XmlNode, name: str) -> None:
        if name in self.seen:
            raise self.r.error(node, f"name {name!r} is used twice (first on line "
                                     f"{self.seen[name]})")
        self.seen[name] = node.line


def _scene_robot(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    parts.robots.append(_robot(r, child))
    parts.unique(child, parts.robots[-1].name)


def _scene_body(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    body = _body(r, child, movable=child.tag == "object")
    parts.unique(child, body.label)
    (parts.objects if body.movable else parts.obstacles).append(body)


def _scene_region(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    r.check(child, (*_POSE, "name", "size", "on"), required=("name", "size"))
    size = r.floats(child, "size", 3, bound=MAX_SIZE_M, unit="m")
    if min(size) < 0:
        raise r.error(child, "region size must be non-negative")
    parts.regions.append(Region(child.attrib["name"], r.pose(child),
                                (size[0], size[1], size[2]), child.line,
                                child.attrib.get("on", "").strip() or None))
    parts.region_nodes.append(child)
    parts.unique(child, child.attrib["name"])


def _scene_planner(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    parts.planner = _planner(r, child)


def _scene_collision(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    r.check(child, ("margin", "self_samples"))
    parts.collision = CollisionConfig(
        r.number(child, "margin", 0.001, lambda v: 0 <= v <= 0.1, "in [0, 0.1] m"),
        int(r.number(child, "self_samples", 1000, lambda v: 0 <= v <= 1e6, "in [0, 1e6]")),
    )


def _scene_camera(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    r.check(child, ("yaw", "pitch", "distance", "target"))
    target = (r.floats(child, "target", 3, bound=WORKSPACE_M, unit="m")
              if "target" in child.attrib else None)
    parts.camera = Camera(
        r.number(child, "yaw", 135.0, bound=360.0),
        r.number(child, "pitch", -30.0, bound=360.0),
        (r.number(child, "distance", None, lambda v: 0 < v <= 10 * WORKSPACE_M,
                  f"in (0, {10 * WORKSPACE_M:g}] m")
         if "distance" in child.attrib else None),
        (target[0], target[1], target[2]) if target else None,
    )


def _scene_query(r: _Reader, child: XmlNode, parts: _SceneParts) -> None:
    r.check(child, ("name", "start", "goal", "group"), required=("goal",))
    start_raw = child.attrib.get("start", "home").strip()
    start = None if start_raw == "home" else r.floats(child, "start", bound=MAX_JOINT_VALUE)
    group = child.attrib.get("group", "arm")
    if group not in ("arm", "base", "all"):
        raise r.error(child, f"query group must be arm, base or all, got {group!r}")
    parts.queries.append(Query(child.attrib.get("name", f"query{len(parts.queries) + 1}"),
                               start, r.floats(child, "goal", bound=MAX_JOINT_VALUE), group,
                               child.line))


# <scene>'s children, by tag: each reader adds what its element gives to the parts
# (in the order the "allowed:" hint lists them)
_SCENE_CHILDREN = {"robot": _scene_robot, "obstacle": _scene_body, "object": _scene_body,
                   "region": _scene_region, "planner": _scene_planner, "query": _scene_query,
                   "collision": _scene_collision, "camera": _scene_camera}


def parse_scene(text: str, file: str = "<scene>", base_dir: Path | None = None) -> Scene:
    """Parse scene XML ``text``; relative URDF paths resolve against ``base_dir``."""
    root = parse_xml(text, file)
    r = _Reader(file, base_dir or Path.cwd())
    if root.tag != "scene":
        raise r.error(root, f"the root element must be <scene>, not <{root.tag}>",
                      hint=_KAUTHAM_HINTS.get(root.tag))
    r.check(root, ("name",), tuple(_SCENE_CHILDREN))
    parts = _SceneParts(r)
    explicit_grasps: set[str] = set()
    for child in root.children:
        if child.tag == "object" and any(c.tag == "grasp" for c in child.children):
            explicit_grasps.add(child.attrib.get("label", ""))
        _SCENE_CHILDREN[child.tag](r, child, parts)
    if not parts.robots:
        raise r.error(root, "a scene needs at least one <robot>")
    regions = _regions_on_objects(r, parts.regions, parts.region_nodes, parts.objects)
    objects = _planned_grasps(parts.robots[0], parts.objects, explicit_grasps)
    return Scene(
        name=root.attrib.get("name", Path(file).stem),
        path=file,
        robots=tuple(parts.robots),
        obstacles=tuple(parts.obstacles),
        objects=tuple(objects),
        regions=tuple(regions),
        planner=parts.planner,
        queries=tuple(parts.queries),
        collision=parts.collision,
        camera=parts.camera,
    )


def _planned_grasps(first: RobotSpec, objects: list[Body],
                    explicit_grasps: set[str]) -> list[Body]:
    """The objects' grasps for the planned (first) robot: beside the object for a
    base-only robot (unless the object lists its own), at the robot's tool-centre point."""
    if first.base_only and first.mobile_base is not None:
        # a base-only robot grasps by standing beside the object, not from above
        objects = [o if o.label in explicit_grasps else dataclasses.replace(
            o, grasps=base_grasps(o.shapes, first.mobile_base.shapes)) for o in objects]
    if first.tcp is not None:  # grasps are for the planned robot's tool-centre point
        objects = list(_with_tcp(objects, first.tcp))
    return objects


def read_scene(path: str | Path) -> Scene:
    """Parse the scene file at ``path``."""
    p = Path(path)
    return parse_scene(read_text_file(p, "scene file"), str(p), p.parent)

