"""Kautham control sets (``.cntr``) and the mapping from controls to configurations.

A control set is::

    <ControlSet>
      <Offset><DOF name="tiago/X" value="0.603"/> ...</Offset>
      <Control name="gripper_fingers" eigValue="1">
        <DOF name="tiago/gripper_left_finger_link" value="1"/>
        <DOF name="tiago/gripper_right_finger_link" value="1"/>
      </Control>
    </ControlSet>

DOF names are ``ROBOT/DOF``: ``X``, ``Y``, ``Z`` (base position), ``X1``, ``X2``, ``X3``
(base rotation) or a link name of the robot's URDF. Each DOF's normalised parameter is::

    parameter = offset + sum_k eigValue_k * value_k * (control_k - 0.5)

with offset 0.5 for a DOF the ``<Offset>`` does not list, clipped to [0, 1]. A joint's
parameter scales to its limits (:mod:`tampbt.kautham.dofs`); a file that names no base DOF
of a robot leaves its base at Home (Kautham's ``se3Enabled``); else X, Y, Z scale to the
problem's ``<Limits>`` taken into the Home frame (equal min and max: that axis stays at
Home), (X1, X2, X3) give a quaternion by Kuffner's uniform parametrisation
(:func:`kuffner_quaternion`), and the base pose is Home composed with that pose. As every
DOF has an offset, switching to another control set moves the DOFs it does not control to
its offsets (the recorded ktmpb paths jump there).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.kautham.dofs import RobotDofs
from tampbt.kautham.resolve import attr_float, read_xml
from tampbt.xmlfile import XmlNode

BASE_DOFS = ("X", "Y", "Z", "X1", "X2", "X3")


@dataclass(frozen=True)
class DofValue:
    """``<DOF name="ROBOT/DOF" value=>``: an offset or a control's coefficient."""

    robot: str
    dof: str
    value: float
    line: int

    @property
    def name(self) -> str:
        """The DOF's full name, ``ROBOT/DOF``."""
        return f"{self.robot}/{self.dof}"


@dataclass(frozen=True)
class Control:
    """``<Control name= eigValue=>``: one control and the DOFs it drives."""

    name: str
    eig_value: float
    dofs: tuple[DofValue, ...]
    line: int


@dataclass(frozen=True)
class ControlSet:
    """A parsed ``.cntr`` file."""

    file: Path
    offsets: tuple[DofValue, ...]
    controls: tuple[Control, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The controls' names, in order (a query gives one value per control)."""
        return tuple(c.name for c in self.controls)

    def robots(self) -> tuple[str, ...]:
        """The robot names the DOFs belong to, in order of appearance."""
        out: list[str] = []
        for d in (*self.offsets, *(d for c in self.controls for d in c.dofs)):
            if d.robot not in out:
                out.append(d.robot)
        return tuple(out)

    def offset(self, robot: str, dof: str) -> float:
        """The DOF's offset (0.5 when the file does not list it, as in Kautham)."""
        for d in self.offsets:
            if d.robot == robot and d.dof == dof:
                return d.value
        return 0.5

    def controlled(self, robot: str) -> frozenset[str]:
        """The DOFs of ``robot`` some control drives (a nonzero coefficient)."""
        return frozenset(d.dof for c in self.controls for d in c.dofs
                         if d.robot == robot and c.eig_value * d.value != 0.0)

    def moves_base(self, robot: str) -> bool:
        """Whether the file names a base DOF (X, Y, Z, X1, X2, X3) of ``robot``, as an
        offset or in a control: Kautham's ``se3Enabled``. Without one the base is fixed
        at its Home (an arm bolted to a table), whatever the offsets' defaults."""
        return any(d.robot == robot and d.dof in BASE_DOFS
                   for d in (*self.offsets, *(d for c in self.controls for d in c.dofs)))

    def parameter(self, robot: str, dof: str, controls: Sequence[float]) -> float:
        """The DOF's normalised parameter for ``controls`` (one per control), in [0, 1]."""
        if len(controls) != len(self.controls):
            raise ValueError(f"{len(controls)} control values for {len(self.controls)} "
                             f"controls of {self.file}")
        value = self.offset(robot, dof)
        for control, c in zip(self.controls, controls, strict=True):
            for d in control.dofs:
                if d.robot == robot and d.dof == dof:
                    value += control.eig_value * d.value * (c - 0.5)
        return min(1.0, max(0.0, value))

    def check(self, robots: Mapping[str, RobotDofs | None]) -> None:
        """Every DOF names a robot of ``robots`` and one of its DOFs (InputError at the
        DOF's line otherwise). A robot mapped to None has base DOFs only (an obstacle)."""
        for d in (*self.offsets, *(d for c in self.controls for d in c.dofs)):
            if d.robot not in robots:
                known = ", ".join(sorted(robots)) or "none"
                raise InputError(
                    f"DOF {d.name!r}: no robot or obstacle named {d.robot!r} in the problem",
                    file=self.file, line=d.line,
                    hint=f"the name before '/' is the URDF's robot name: {known}")
            model = robots[d.robot]
            if d.dof in BASE_DOFS:
                continue
            if model is None or model.index(d.dof) is None:
                names = model.dof_names if model is not None else ()
                listed = ", ".join((*BASE_DOFS, *names))
                raise InputError(f"unknown DOF name {d.name!r}", file=self.file,
                                 line=d.line, hint=f"DOFs of {d.robot!r}: {listed}")


def _dof(node: XmlNode, file: Path) -> DofValue:
    if node.tag != "DOF":
        raise InputError(f"unknown element <{node.tag}> in a control set", file=file,
                         line=node.line, hint="allowed: <DOF name= value=>")
    name = node.attrib.get("name", "").strip()
    robot, slash, dof = name.rpartition("/")
    if not slash or not robot or not dof:
        raise InputError(f"DOF name {name!r} must be ROBOT/DOF", file=file, line=node.line,
                         hint="e.g. tiago/arm_1_link or table/X")
    return DofValue(robot, dof, attr_float(node, "value", file), node.line)


def read_control_set(path: Path) -> ControlSet:
    """Parse the ``.cntr`` file ``path`` (InputError with the line for a bad file)."""
    root = read_xml(path, "Kautham control file", "ControlSet")
    offsets: list[DofValue] = []
    controls: list[Control] = []
    for node in root.children:
        if node.tag == "Offset":
            offsets += [_dof(child, path) for child in node.children]
        elif node.tag == "Control":
            name = node.attrib.get("name", "").strip()
            if not name:
                raise InputError("<Control> needs a name", file=path, line=node.line)
            controls.append(Control(name, attr_float(node, "eigValue", path, 1.0),
                                    tuple(_dof(c, path) for c in node.children), node.line))
        else:
            raise InputError(f"unknown element <{node.tag}> in <ControlSet>", file=path,
                             line=node.line, hint="allowed: <Offset>, <Control>")
    return ControlSet(path, tuple(offsets), tuple(controls))


def format_control_set(cs: ControlSet) -> str:
    """The ``.cntr`` text of ``cs`` (:func:`read_control_set` reads it back equal,
    lines aside)."""
    lines = ['<?xml version="1.0"?>', "<ControlSet>", "  <Offset>"]
    lines += [f'    <DOF name="{d.name}" value="{d.value!r}"/>' for d in cs.offsets]
    lines.append("  </Offset>")
    for c in cs.controls:
        lines.append(f'  <Control name="{c.name}" eigValue="{c.eig_value!r}">')
        lines += [f'    <DOF name="{d.name}" value="{d.value!r}"/>' for d in c.dofs]
        lines.append("  </Control>")
    lines.append("</ControlSet>")
    return "\n".join(lines) + "\n"


def kuffner_quaternion(x1: float, x2: float, x3: float) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of normalised rotation parameters, as Kautham's
    SE3Conf: ``x = sqrt(X1) sin(2 pi X2)``, ``y = sqrt(X1) cos(2 pi X2)``,
    ``z = sqrt(1 - X1) sin(pi X3)``, ``w = sqrt(1 - X1) cos(pi X3)`` (Kuffner 2004; note
    pi, not 2 pi, for X3: X3 = 0.5 is a half turn about z)."""
    r1 = math.sqrt(x1)
    r2 = math.sqrt(1.0 - x1)
    t1 = 2.0 * math.pi * x2
    t2 = math.pi * x3
    return (math.sin(t1) * r1, math.cos(t1) * r1, math.sin(t2) * r2, math.cos(t2) * r2)


def axis_angle_pose(position: Sequence[float], axis: Sequence[float], angle: float) -> Pose:
    """The pose at ``position`` rotated ``angle`` (rad) about ``axis`` (Kautham's Home and
    ktmpb's object poses; a zero axis with a zero angle is the identity)."""
    n = math.sqrt(sum(a * a for a in axis))
    if n == 0.0 or angle == 0.0:
        return Pose.of(position)
    s = math.sin(0.5 * angle) / n
    return Pose.of(position, (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle)))


@dataclass(frozen=True)
class BaseFrame:
    """Where a robot's base may be: the problem's ``<Limits>`` for X, Y, Z (world frame;
    None = not given, the axis stays at Home) and its ``<Home>``."""

    limits: tuple[tuple[float, float] | None, tuple[float, float] | None,
                  tuple[float, float] | None] = (None, None, None)
    home: Pose = field(default_factory=Pose)

    def home_limits(self) -> tuple[tuple[float, float], ...]:
        """The limits in the Home frame, as Kautham takes them: both corners taken into
        the Home frame, an axis whose two ends coincide there spans (0, 0)."""
        lows = [lim[0] if lim else 0.0 for lim in self.limits]
        highs = [lim[1] if lim else 0.0 for lim in self.limits]
        inverse = self.home.inverse()
        low_h = inverse.transform_point(lows)
        high_h = inverse.transform_point(highs)
        out = []
        for i in range(3):
            if self.limits[i] is None or abs(low_h[i] - high_h[i]) <= 1e-12:
                out.append((0.0, 0.0))
            else:
                out.append((low_h[i], high_h[i]))
        return tuple(out)

    def pose(self, parameters: Sequence[float]) -> Pose:
        """The base's world pose for the six normalised parameters X Y Z X1 X2 X3."""
        p = [min(1.0, max(0.0, v)) for v in parameters]
        limits = self.home_limits()
        position = [p[i] * (hi - lo) + lo for i, (lo, hi) in enumerate(limits)]
        local = Pose.of(position, kuffner_quaternion(p[3], p[4], p[5]))
        return self.home @ local


@dataclass(frozen=True)
class KauthamConf:
    """A configuration as Kautham records it (``<Conf>`` in a taskfile): the base pose,
    then one value per joint DOF in the robot's order."""

    base: Pose
    joints: tuple[float, ...]

    def row(self) -> tuple[float, ...]:
        """x y z qx qy qz qw, then the joints (a taskfile's ``<Conf>``)."""
        return (*self.base.position, *self.base.quaternion, *self.joints)


def configuration(cs: ControlSet, controls: Sequence[float], robot: RobotDofs,
                  base: BaseFrame, robot_name: str | None = None) -> KauthamConf:
    """The configuration of ``robot`` that the control values ``controls`` of ``cs``
    give. ``robot_name`` is the name the control file uses (default: the URDF's)."""
    name = robot_name or robot.name
    joints = tuple(j.value(cs.parameter(name, j.link, controls)) for j in robot.joints)
    if not cs.moves_base(name):
        return KauthamConf(base.home, joints)
    base_params = [cs.parameter(name, d, controls) for d in BASE_DOFS]
    return KauthamConf(base.pose(base_params), joints)


def obstacle_pose(cs: ControlSet, controls: Sequence[float], name: str,
                  base: BaseFrame) -> Pose:
    """The pose of the obstacle ``name`` for obstacle control values ``controls``."""
    return base.pose([cs.parameter(name, d, controls) for d in BASE_DOFS])
