"""The degrees of freedom Kautham gives a URDF robot: one per link after the base.

Kautham makes each ``<link>`` of the URDF (in file order) one link of its robot; the first
is the base, every other one is a DOF (named after the link) moved by the joint whose child
it is. Its limits are the joint's ``<safety_controller soft_lower_limit/soft_upper_limit>``
where the joint has one, else ``<limit lower/upper>``; a continuous joint spans
[-2 pi, 2 pi]; a fixed joint, or one with equal limits, does not move (value 0).
Prismatic limits are multiplied by the robot's scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from tampbt.errors import InputError
from tampbt.kautham.resolve import attr_float, read_xml


@dataclass(frozen=True)
class JointDof:
    """One DOF: the link it moves, its joint and the joint's range."""

    link: str
    joint: str
    kind: str  # revolute, prismatic, fixed (continuous is read as revolute)
    lower: float
    upper: float
    line: int
    mimic: tuple[str, float, float] | None = None
    """The URDF's ``<mimic joint= multiplier= offset=>``: the joint this one follows,
    ``value = multiplier * leader + offset`` (offset in metres for a prismatic joint)."""

    @property
    def movable(self) -> bool:
        """Whether the DOF moves (Kautham: not fixed and the limits differ)."""
        return self.kind != "fixed" and self.lower != self.upper

    def value(self, parameter: float) -> float:
        """The joint value of a normalised parameter (clipped to [0, 1]); 0 when fixed."""
        if not self.movable:
            return 0.0
        p = min(1.0, max(0.0, parameter))
        return self.lower + p * (self.upper - self.lower)


@dataclass(frozen=True)
class RobotDofs:
    """A URDF robot as Kautham sees it: its name, base link and DOFs in order."""

    name: str
    file: Path
    base_link: str
    joints: tuple[JointDof, ...]

    def index(self, link: str) -> int | None:
        """Position of the DOF of ``link`` among :attr:`joints`, or None."""
        for i, joint in enumerate(self.joints):
            if joint.link == link:
                return i
        return None

    @property
    def dof_names(self) -> tuple[str, ...]:
        """The joint DOF names (link names), in Kautham's order."""
        return tuple(j.link for j in self.joints)


def read_robot_dofs(path: Path, scale: float = 1.0) -> RobotDofs:
    """The DOFs of the URDF at ``path`` (InputError with the line for a bad file)."""
    root = read_xml(path, "URDF model", "robot")
    name = root.attrib.get("name", "").strip()
    if not name:
        raise InputError("<robot> needs a name", file=path, line=root.line,
                         hint="Kautham names the robot (and its control DOFs) after it")
    joints = {}
    for node in root.children:
        if node.tag != "joint":
            continue
        child = next((c for c in node.children if c.tag == "child"), None)
        if child is None or "link" not in child.attrib:
            raise InputError(f"joint {node.attrib.get('name', '?')!r} has no <child link=>",
                             file=path, line=node.line)
        joints[child.attrib["link"]] = node
    links = [n for n in root.children if n.tag == "link"]
    if not links:
        raise InputError("the URDF has no <link>", file=path, line=root.line)
    base = next((n for n in links if n.attrib.get("name") not in joints), links[0])
    dofs = []
    for link in links:
        if link is base:
            continue
        link_name = link.attrib.get("name", "")
        joint = joints.get(link_name)
        if joint is None:
            raise InputError(f"link {link_name!r} is not the child of any joint", file=path,
                             line=link.line, hint="a URDF has one root link")
        kind = joint.attrib.get("type", "fixed")
        lower = upper = 0.0
        if kind == "continuous":
            kind, lower, upper = "revolute", -2 * math.pi, 2 * math.pi
        elif kind != "fixed":
            soft = next((c for c in joint.children if c.tag == "safety_controller"), None)
            limit = next((c for c in joint.children if c.tag == "limit"), None)
            if soft is not None:
                lower = attr_float(soft, "soft_lower_limit", path, 0.0)
                upper = attr_float(soft, "soft_upper_limit", path, 0.0)
            elif limit is not None:
                lower = attr_float(limit, "lower", path, 0.0)
                upper = attr_float(limit, "upper", path, 0.0)
            if kind == "prismatic":
                lower, upper = lower * scale, upper * scale
        mimic = None
        mimic_node = next((c for c in joint.children if c.tag == "mimic"), None)
        if mimic_node is not None and mimic_node.attrib.get("joint"):
            offset = attr_float(mimic_node, "offset", path, 0.0)
            mimic = (mimic_node.attrib["joint"],
                     attr_float(mimic_node, "multiplier", path, 1.0),
                     offset * scale if kind == "prismatic" else offset)
        dofs.append(JointDof(link_name, joint.attrib.get("name", ""), kind, lower, upper,
                             joint.line, mimic))
    return RobotDofs(name, path, str(base.attrib.get("name", "")), tuple(dofs))
