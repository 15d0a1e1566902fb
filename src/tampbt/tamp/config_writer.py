"""Writing a :class:`~tampbt.tamp.config.TampConfig` back to the ``tamp.xml`` format.

The inverse of :func:`tampbt.tamp.config.parse_config` (reference: docs/tamp.md,
"Writing records"): files, object bindings, predicate tests, user-defined kinds with their
primitives, actions with their roles, budgets and kind settings, explicit configurations
and the start state are written from the typed values, numbers with ``repr``, so that
reading the text back gives equal values (``path``, ``domain``, ``problem``, ``scene``
and the ``line`` fields say where things are, not what they are). Paths follow the scene
writer's rule (:func:`tampbt.geometry.scene_writer.model_path_text`): relative to
``relative_to`` when below it, else absolute.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tampbt.geometry.pose import Pose
from tampbt.geometry.scene_writer import (
    nearby_values,
    number_text,
    numbers_text,
    quaternion_components,
    xml_text,
)
from tampbt.tamp import kinds as registry
from tampbt.tamp.config import ActionGeometry, ObjectBinding, StartState, TampConfig
from tampbt.tamp.kinds.base import Kind
from tampbt.tamp.kinds.custom import Primitive
from tampbt.tamp.kinds.explicit import Configurations


def path_text(path: str | Path, relative_to: Path | None = None) -> str:
    """``path`` relative to ``relative_to`` when it lies below it, else absolute."""
    p = Path(path).resolve()
    if relative_to is not None:
        folder = Path(relative_to).resolve()
        if p.is_relative_to(folder):
            return p.relative_to(folder).as_posix()
    return str(p)


def _scene_text(config: TampConfig, scene: Path | None, relative_to: Path | None) -> str:
    if scene is not None:
        return path_text(scene, relative_to)
    from tampbt.scenarios import builtin_scene_names

    if config.scene in builtin_scene_names() and not Path(config.scene).is_file():
        return config.scene  # a built-in scene by its name
    return path_text(config.scene, relative_to)


def _value_text(value: Any) -> str:
    """A kind setting's attribute text, as the kind's parser reads it back."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return number_text(value)
    if isinstance(value, str):
        return value
    if isinstance(value, tuple) and all(isinstance(v, str) for v in value):
        return " ".join(value)
    if isinstance(value, tuple):
        return numbers_text(value)
    raise ValueError(f"cannot write the setting value {value!r}")


def _settings(element: ET.Element, kind: Kind, settings: Any) -> None:
    """The kind's own attributes from its settings dataclass (field name = attribute)."""
    if settings is None or not dataclasses.is_dataclass(settings):
        return
    for f in dataclasses.fields(settings):
        if f.name not in kind.attributes:
            raise ValueError(f"kind {kind.name!r}: setting {f.name!r} is no attribute of "
                             f"its element ({', '.join(kind.attributes) or 'none'})")
        value = getattr(settings, f.name)
        if value == ():
            continue  # an empty list is the attribute left out
        element.set(f.name, _value_text(value))


def kind_steps(kind: Kind) -> tuple[Primitive, ...]:
    """The primitives of a user-defined kind (:attr:`Kind.steps`)."""
    if not kind.steps or not all(isinstance(s, Primitive) for s in kind.steps):
        raise ValueError(f"kind {kind.name!r}: its primitives are not known")
    return tuple(kind.steps)


def rpy_components(pose: Pose) -> tuple[float, float, float]:
    """Roll, pitch, yaw whose :meth:`Pose.from_xyz_rpy` is exactly ``pose``'s rotation
    where a search near the converted angles finds them (else the converted angles)."""
    x, y, z, w = pose.quaternion
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    for rpy in nearby_values((roll, pitch, yaw), 2):
        if Pose.from_xyz_rpy(pose.position, rpy).quaternion == pose.quaternion:
            return (rpy[0], rpy[1], rpy[2])
    return (roll, pitch, yaw)


def _primitive(parent: ET.Element, step: Primitive) -> None:
    e = ET.SubElement(parent, step.op, {"name": step.name})
    v = step.values
    if step.op == "joints":
        e.set("values", "home" if v["values"] == "home" else numbers_text(v["values"]))
    elif step.op == "pose":
        e.set("frame", v["frame"])
        if v["frame"] != "robot":
            e.set("of", v["of"])
        pose: Pose = v["pose"]
        e.set("xyz", numbers_text(pose.position))
        e.set("rpy", numbers_text(rpy_components(pose)))
        e.set("target", v["target"])
    elif step.op == "offset":
        e.set("xyz", numbers_text(v["xyz"]))
        e.set("frame", v["frame"])
    elif step.op == "gripper":
        e.set("command", v["command"])
    elif step.op == "drive":
        e.set("to", v["to"])
    elif step.op == "wait":
        e.set("seconds", number_text(v["seconds"]))


def _kinds(root: ET.Element, kinds: dict[str, Kind]) -> None:
    if not kinds:
        return
    section = ET.SubElement(root, "kinds")
    for kind in kinds.values():
        e = ET.SubElement(section, "kind", {"name": kind.name,
                                            "roles": " ".join(kind.required),
                                            "template": kind.template})
        for step in kind_steps(kind):
            _primitive(e, step)


def _objects(root: ET.Element, objects: dict[str, ObjectBinding]) -> None:
    section = ET.SubElement(root, "objects")
    for b in objects.values():
        e = ET.SubElement(section, b.kind, {"pddl": b.pddl, "scene": b.scene})
        if b.base_region is not None:
            e.set("base", b.base_region)


def _action(section: ET.Element, action: ActionGeometry, kinds: dict[str, Kind]) -> None:
    kind = registry.KINDS.get(action.kind) or kinds[action.kind]
    e = ET.SubElement(section, action.kind, {"name": action.name})
    for role in kind.roles:
        if role in action.roles:
            e.set(role, action.roles[role])
    _settings(e, kind, action.settings)
    e.set("budget", number_text(action.budget))


def _configurations(root: ET.Element, configurations: Configurations) -> None:
    section = ET.SubElement(root, "configurations",
                            {"only": "true" if configurations.only
                             else " ".join(configurations.only_actions) or "false"})
    for text, c in configurations.actions.items():
        e = ET.SubElement(section, "configured", {"action": text})
        if c.base is not None:
            e.set("base", numbers_text(c.base))
        if c.pre is not None:
            e.set("pre", numbers_text(c.pre))
        if c.configuration is not None:
            e.set("configuration", numbers_text(c.configuration))
        if c.after is not None:
            e.set("after", c.after if isinstance(c.after, str) else numbers_text(c.after))
        if c.planned_for is not None:
            e.set("planned_for", numbers_text((*c.planned_for.position,
                                               *quaternion_components(c.planned_for.quaternion))))


def _start(root: ET.Element, start: StartState) -> None:
    e = ET.SubElement(root, "start")
    if start.configuration is not None:
        e.set("configuration", numbers_text(start.configuration))
    if start.held is not None:
        e.set("held", start.held)
        e.set("grasp", numbers_text(_seven(start.grasp)))
    if start.absent:
        e.set("absent", " ".join(start.absent))


def _seven(grasp: Sequence[float] | None) -> Sequence[float]:
    if grasp is None or len(grasp) != 7:
        raise ValueError("a <start> with a held object needs its grasp: x y z qx qy qz qw")
    return grasp


def config_xml(config: TampConfig, *, domain: Path, problem: Path, scene: Path | None,
               relative_to: Path | None = None, start: StartState | None = None) -> str:
    """The ``tamp.xml`` text of ``config`` naming the files ``domain``, ``problem`` and
    ``scene`` (None: the configuration's own scene, a built-in one by its name), written
    relative to ``relative_to`` (the folder the file goes to) when they lie below it, else
    absolute. ``start`` replaces the configuration's own ``<start>`` (where a replanning
    robot was). Reading the text back gives a configuration equal to ``config`` but for
    the fields that say where things are (``path``, the file paths, ``line`` fields) and
    the ``<tamp name>`` (not in the model). Raises ValueError for a value the format
    cannot hold."""
    root = ET.Element("tamp", {"seed": str(int(config.seed)),
                               "max_task_replans": str(int(config.max_task_replans))})
    ET.SubElement(root, "files", {"domain": path_text(domain, relative_to),
                                  "problem": path_text(problem, relative_to),
                                  "scene": _scene_text(config, scene, relative_to)})
    _objects(root, config.objects)
    predicates = ET.SubElement(root, "predicates")
    for p in config.predicates.values():
        ET.SubElement(predicates, "predicate", {"name": p.predicate, "test": p.test})
    _kinds(root, config.kinds)
    actions = ET.SubElement(root, "actions")
    for action in config.actions.values():
        _action(actions, action, config.kinds)
    if config.configurations is not None:
        _configurations(root, config.configurations)
    chosen = start if start is not None else config.start
    if chosen is not None:
        _start(root, chosen)
    return xml_text(root)
