"""Writing a :class:`~tampbt.geometry.scene.Scene` back to the scene XML format.

The inverse of :func:`tampbt.geometry.scene.parse_scene` (reference: docs/scene.md,
"Writing records"): every element and attribute the model holds is written from the
typed values, so that reading the text back gives equal values (the ``line`` fields and
``Scene.path`` say where a value was read and are not part of it). Numbers are written
with ``repr`` (the shortest text that reads back as the same float). Model files are
written so that they resolve from the folder the record is written to: as
``pybullet_data:...`` when they lie in pybullet's data folder, relative to
``relative_to`` when they lie below it, else absolute.

Two values go through arithmetic on reading and are searched for here: quaternions (the
reader normalises them; the writer looks for components whose normalisation is the
value, :func:`quaternion_text`) and grasps of a robot with a ``tcp`` (the reader turns
them into end-effector grasps, ``grasp @ tcp^-1``).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from tampbt.geometry.pose import Pose, normalize_quaternion
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene import (
    BASE_ONLY_LINK,
    BASE_ONLY_URDF,
    PYBULLET_DATA_PREFIX,
    UPRIGHT_TOLERANCE_DEG,
    Body,
    Camera,
    CollisionConfig,
    Grasp,
    Gripper,
    MobileBase,
    PlannerConfig,
    Query,
    Region,
    RobotSpec,
    Scene,
    Shape,
    base_grasps,
    default_grasps,
)

IDENTITY_QUATERNION = (0.0, 0.0, 0.0, 1.0)

# Scales tried when looking for quaternion components that normalise to a given value:
# each scale gives other roundings; a few thousand find all but about 1 in 20000 of the
# reader's own outputs within milliseconds (measured on random unit quaternions).
_NEAR_ONE = tuple(1.0 + j * 2.0**-52 for j in range(1, 40)) + tuple(
    1.0 - j * 2.0**-53 for j in range(1, 40))
_SCALES = (1.0, *_NEAR_ONE, *(s for k in range(1, 2000)
                               for s in (1.0 - k / 3989, 1.0 + k / 3989)))


# --------------------------------------------------------------------------- numbers


def number_text(value: float) -> str:
    """``value`` as the shortest text that reads back as the same float (``repr``)."""
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"cannot write the non-finite number {v!r}")
    return repr(v)


def numbers_text(values: Iterable[float]) -> str:
    """Numbers separated by spaces, each as :func:`number_text`."""
    return " ".join(number_text(v) for v in values)


def _preimages(component: float, scale: float) -> list[float]:
    """The floats ``w`` near ``component * scale`` with ``w / scale == component``."""
    w = component * scale
    for _ in range(2):
        w = math.nextafter(w, -math.inf)
    found = []
    for _ in range(5):
        if w / scale == component:
            found.append(w)
        w = math.nextafter(w, math.inf)
    return found


def quaternion_components(q: Sequence[float]) -> tuple[float, float, float, float]:
    """Components whose normalisation (as the reader does it,
    :func:`~tampbt.geometry.pose.normalize_quaternion`) is exactly ``q``, found by a
    bounded search; ``q`` itself when none is found (it then reads back normalised,
    within a few units in the last place): not every float quaternion is the
    normalisation of another."""
    target = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
    for scale in _SCALES:
        for w in itertools.product(*(_preimages(c, scale) for c in target)):
            if normalize_quaternion(w) == target:
                return (w[0], w[1], w[2], w[3])
    return target


def quaternion_text(q: Sequence[float]) -> str:
    """The ``quat`` attribute text that reads back as exactly ``q`` where that can be
    found (:func:`quaternion_components`)."""
    return numbers_text(quaternion_components(q))


# --------------------------------------------------------------------------- paths


def _pybullet_data() -> Path | None:
    try:
        import pybullet_data  # only a path lookup; no pybullet import
    except ImportError:  # pragma: no cover - pybullet is a dependency
        return None
    return Path(pybullet_data.getDataPath()).resolve()


def model_path_text(path: str | Path, relative_to: Path | None = None) -> str:
    """How a model file (URDF, SDF, SRDF) is written so that it resolves from a record in
    the folder ``relative_to``: ``pybullet_data:DIR/FILE`` for a file of pybullet's data
    folder, relative to ``relative_to`` for a file below it, else the absolute path."""
    p = Path(path).resolve()
    data = _pybullet_data()
    if data is not None and p.is_relative_to(data):
        return PYBULLET_DATA_PREFIX + p.relative_to(data).as_posix()
    if relative_to is not None:
        folder = Path(relative_to).resolve()
        if p.is_relative_to(folder):
            return p.relative_to(folder).as_posix()
    return str(p)


# --------------------------------------------------------------------------- elements


def _set_pose(element: ET.Element, pose: Pose, *, always_xyz: bool = True) -> None:
    if always_xyz or any(pose.position):
        element.set("xyz", numbers_text(pose.position))
    if pose.quaternion != IDENTITY_QUATERNION:
        element.set("quat", quaternion_text(pose.quaternion))


def _shape(parent: ET.Element, shape: Shape) -> None:
    e = ET.SubElement(parent, shape.kind)
    _set_pose(e, shape.pose, always_xyz=False)
    if shape.kind == "box":
        e.set("size", numbers_text(shape.size))
    elif shape.kind == "cylinder":
        e.set("radius", number_text(shape.radius))
        e.set("length", number_text(shape.length))
    else:
        e.set("radius", number_text(shape.radius))
    e.set("rgba", numbers_text(shape.rgba))


def _gripper(parent: ET.Element, gripper: Gripper) -> None:
    e = ET.SubElement(parent, "gripper")
    if gripper.attaches:
        e.set("type", "attach")
        e.set("reach", number_text(gripper.reach))
        e.set("lift", number_text(gripper.lift))
        return
    e.set("joints", " ".join(gripper.joints))
    e.set("open", numbers_text(gripper.open))
    e.set("closed", numbers_text(gripper.closed))
    if gripper.touch_links:
        e.set("touch_links", " ".join(gripper.touch_links))
    if not gripper.detect_mimics:
        e.set("detect_mimics", "false")
    if gripper.force is not None:
        e.set("force", number_text(gripper.force))
    for m in gripper.mimics:
        ET.SubElement(e, "mimic", {"joint": m.joint, "of": m.driver,
                                   "multiplier": number_text(m.multiplier),
                                   "offset": number_text(m.offset)})


def _mobile_base(parent: ET.Element, base: MobileBase) -> None:
    e = ET.SubElement(parent, "mobile_base", {
        "x": numbers_text(base.x_limits), "y": numbers_text(base.y_limits),
        "yaw": numbers_text(base.yaw_limits), "home": numbers_text(base.home),
        "linear_velocity": number_text(base.linear_velocity),
        "angular_velocity": number_text(base.angular_velocity),
        "acceleration": number_text(base.acceleration)})
    for shape in base.shapes:
        _shape(e, shape)


def _robot(parent: ET.Element, robot: RobotSpec, relative_to: Path | None) -> None:
    e = ET.SubElement(parent, "robot", {"name": robot.name})
    # a base-only robot without a URDF reads back with the built-in empty one
    builtin = (robot.mobile_base is not None and not robot.joints
               and robot.urdf == str(BASE_ONLY_URDF))
    if not builtin:
        e.set("urdf", model_path_text(robot.urdf, relative_to))
    _set_pose(e, robot.base)
    if not (builtin and robot.end_effector == BASE_ONLY_LINK):
        e.set("end_effector", robot.end_effector)
    if robot.tcp_link is not None:
        e.set("tcp", robot.tcp_link)
    elif robot.tcp is not None:
        e.set("tcp", numbers_text(robot.tcp.position) + " "
              + quaternion_text(robot.tcp.quaternion))
    if robot.srdf is not None:
        e.set("srdf", model_path_text(robot.srdf, relative_to))
    e.set("acceleration", number_text(robot.acceleration))
    e.set("velocity_scale", number_text(robot.velocity_scale))
    if robot.joints:
        ET.SubElement(e, "joints", {"names": " ".join(robot.joints)})
        ET.SubElement(e, "home", {"values": numbers_text(robot.home)})
    if robot.gripper is not None:
        _gripper(e, robot.gripper)
    if robot.mobile_base is not None:
        _mobile_base(e, robot.mobile_base)


def _implicit_grasps(body: Body, planned: RobotSpec) -> tuple[Grasp, ...]:
    """The grasps the reader gives an object written without ``<grasp>`` children."""
    if planned.base_only and planned.mobile_base is not None:
        grasps = base_grasps(body.shapes, planned.mobile_base.shapes)
    else:
        grasps = default_grasps(body.shapes)
    if planned.tcp is not None:
        inverse = planned.tcp.inverse()
        grasps = tuple(Grasp(g.name, g.pose @ inverse) for g in grasps)
    return grasps


def _nudged(value: float, steps: int) -> float:
    for _ in range(abs(steps)):
        value = math.nextafter(value, math.inf if steps > 0 else -math.inf)
    return value


def nearby_values(values: Sequence[float], reach: int = 1) -> Iterator[tuple[float, ...]]:
    """``values``, then with each component moved by up to ``reach`` units in the last
    place (the exact value first)."""
    steps = sorted(range(-reach, reach + 1), key=abs)
    for delta in itertools.product(steps, repeat=len(values)):
        yield tuple(_nudged(v, d) for v, d in zip(values, delta, strict=True))


def _tcp_grasp(stored: Pose, tcp: Pose) -> Pose:
    """The tool-centre grasp ``g`` that the reader turns into ``stored``
    (``read(g) @ tcp^-1``), searched near ``stored @ tcp``; that value when none is found
    (it then reads back within a few units in the last place)."""
    inverse = tcp.inverse()
    guess = stored @ tcp
    for q in nearby_values(guess.quaternion, 3):
        rotation = Pose.of((0.0, 0.0, 0.0), q)
        # the cheap test first: the composed rotation; then whether q can be written
        if (rotation @ inverse).quaternion != stored.quaternion:
            continue
        if normalize_quaternion(quaternion_components(q)) != rotation.quaternion:
            continue
        # the position of g @ inverse is g.position + rotate(g.quaternion, inverse.position)
        offset = (rotation @ Pose(inverse.position)).position
        position = [next((c[0] for c in nearby_values((s - o,), 2) if c[0] + o == s), None)
                    for s, o in zip(stored.position, offset, strict=True)]
        if any(c is None for c in position):
            continue
        grasp = Pose.of([c for c in position if c is not None], q)
        if grasp @ inverse == stored:
            return grasp
    return guess


def _body(parent: ET.Element, body: Body, movable: bool, planned: RobotSpec,
          relative_to: Path | None) -> None:
    tag, key = ("object", "label") if movable else ("obstacle", "name")
    e = ET.SubElement(parent, tag, {key: body.label})
    _set_pose(e, body.pose)
    if body.urdf is not None:
        e.set("urdf", model_path_text(body.urdf, relative_to))
    if body.scale != 1.0:
        e.set("scale", number_text(body.scale))
    e.set("mass", number_text(body.mass))
    tolerance = body.upright_tolerance
    if movable and tolerance is None:
        e.set("upright", "false")
    elif movable and tolerance is not None and tolerance != UPRIGHT_TOLERANCE_DEG:
        e.set("upright_tolerance", number_text(tolerance))
    for shape in body.shapes:
        _shape(e, shape)
    if not movable or body.grasps == _implicit_grasps(body, planned):
        return  # the reader computes them again, bit for bit
    for g in body.grasps:
        pose = g.pose if planned.tcp is None else _tcp_grasp(g.pose, planned.tcp)
        grasp = ET.SubElement(e, "grasp", {"name": g.name})
        _set_pose(grasp, pose)


def _region(parent: ET.Element, region: Region, labels: set[str]) -> None:
    e = ET.SubElement(parent, "region", {"name": region.name})
    if region.on is not None and region.on in labels:
        e.set("on", region.on)
        # its pose in the object's upright frame; the reader places it over the object
        _set_pose(e, region.offset if region.offset is not None else region.pose)
    else:
        _set_pose(e, region.pose)
    e.set("size", numbers_text(region.size))


def _planner(parent: ET.Element, planner: PlannerConfig) -> None:
    e = ET.SubElement(parent, "planner", {
        "name": planner.name, "time_limit": number_text(planner.time_limit),
        "simplify": "true" if planner.simplify else "false",
        "simplify_time": number_text(planner.simplify_time),
        "resolution": number_text(planner.resolution),
        "optimize": "true" if planner.optimize else "false", "seed": str(int(planner.seed))})
    for name, value in planner.params:
        ET.SubElement(e, "param", {"name": name, "value": number_text(value)})


def _query(parent: ET.Element, query: Query) -> None:
    ET.SubElement(parent, "query", {
        "name": query.name, "group": query.group,
        "start": "home" if query.start is None else numbers_text(query.start),
        "goal": numbers_text(query.goal)})


def _collision(parent: ET.Element, collision: CollisionConfig) -> None:
    ET.SubElement(parent, "collision", {"margin": number_text(collision.margin),
                                        "self_samples": str(int(collision.self_samples))})


def _camera(parent: ET.Element, camera: Camera) -> None:
    e = ET.SubElement(parent, "camera", {"yaw": number_text(camera.yaw),
                                         "pitch": number_text(camera.pitch)})
    if camera.distance is not None:
        e.set("distance", number_text(camera.distance))
    if camera.target is not None:
        e.set("target", numbers_text(camera.target))


def xml_text(root: ET.Element) -> str:
    """``root`` as an indented UTF-8 document with an XML declaration."""
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def scene_xml(scene: Scene, *, relative_to: Path | None = None) -> str:
    """The scene file text of ``scene``: reading it back (from a file in the folder
    ``relative_to`` when given, else from anywhere) gives a scene equal to ``scene``
    but for ``path`` and the ``line`` fields.

    Model paths are written as :func:`model_path_text` does; elements in the order
    robots, obstacles, objects, regions, planner, queries, collision, camera (the model
    keeps the order within each kind only). Regions ``on`` an object are written with
    their offset, so that the reader places them over the object where the scene has it
    now; one on an object no longer in the scene (removed) is written as a fixed region
    where it is (the reader refuses ``on`` an unknown object). An object's grasps are left out when they are the ones the reader computes (the
    default grasps), so a record shows what the user wrote.

    Raises ValueError for a scene the format cannot hold (no robot, a non-finite
    number).
    """
    root = ET.Element("scene", {"name": scene.name})
    planned = scene.robots[0] if scene.robots else None
    for robot in scene.robots:
        _robot(root, robot, relative_to)
    if planned is None:
        raise ValueError(f"scene {scene.name!r} has no robot (a scene needs one)")
    for body in scene.obstacles:
        _body(root, body, False, planned, relative_to)
    for body in scene.objects:
        _body(root, body, True, planned, relative_to)
    labels = {o.label for o in scene.objects}
    for region in scene.regions:
        _region(root, region, labels)
    _planner(root, scene.planner)
    for query in scene.queries:
        _query(root, query)
    _collision(root, scene.collision)
    _camera(root, scene.camera)
    return xml_text(root)


def replace_objects(scene: Scene, objects: Sequence[Body]) -> Scene:
    """``scene`` with these movable objects, its regions ``on`` an object placed over the
    object as it now is (one no longer in the scene keeps its place): the scene a run
    perceived, ready for :func:`scene_xml`."""
    poses = {o.label: o.pose for o in objects}
    regions = tuple(region_at(r, poses) if r.on is not None and r.on in poses else r
                    for r in scene.regions)
    return dataclasses.replace(scene, objects=tuple(objects), regions=regions)
