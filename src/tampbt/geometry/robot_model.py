"""The planned robot as loaded: its joints' pybullet indices, limits and speeds, the
end-effector and gripper links, the mobile base. Built once from the scene's
:class:`~tampbt.geometry.scene.RobotSpec` and the loaded URDF body; the collision world,
the motion planner, IK and the simulation read it instead of each asking pybullet.

Configurations are vectors over :attr:`RobotModel.names`: ``base_x base_y base_yaw`` for
a mobile robot, then the planned joints in the scene's order.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType, ModuleType

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.geometry.bullet import JointInfo, base_link_name, joint_infos
from tampbt.geometry.pose import Floats
from tampbt.geometry.scene import Mimic, MobileBase, RobotSpec
from tampbt.xmlfile import parse_xml

ErrorFactory = Callable[[str, int | None, str | None], InputError]
"""``(message, line, hint) -> InputError`` naming the scene file."""


@dataclass(frozen=True)
class GripperMimic:
    """A joint moved with a gripper joint: ``multiplier * values[driver] + offset``."""

    joint: int
    driver: int  # slot in the gripper's joints
    multiplier: float = 1.0
    offset: float = 0.0

    def value(self, gripper_values: Floats) -> float:
        """This joint's value for the gripper joints at ``gripper_values``."""
        return self.multiplier * float(gripper_values[self.driver]) + self.offset


def urdf_mimics(path: str) -> dict[str, tuple[str, float, float]]:
    """The URDF's mimic joints: joint -> (joint it mimics, multiplier, offset)."""
    root = parse_xml(read_text_file(path, "URDF file"), path)
    found = {}
    for joint in root.children:
        if joint.tag != "joint":
            continue
        for child in joint.children:
            if child.tag == "mimic" and "joint" in child.attrib and "name" in joint.attrib:
                try:
                    mult = float(child.attrib.get("multiplier", 1.0))
                    off = float(child.attrib.get("offset", 0.0))
                except ValueError:
                    raise InputError("mimic multiplier/offset must be numbers", file=path,
                                     line=child.line) from None
                found[joint.attrib["name"]] = (child.attrib["joint"], mult, off)
    return found


@dataclass(frozen=True, eq=False)
class RobotModel:
    """One loaded robot body and what planning and control need to know about it.

    The arrays run over :attr:`names` (the configuration); joint and link numbers are
    pybullet's (a joint's child link has the joint's index, the base link is -1).
    """

    name: str
    body: int
    """pybullet body id of the robot's URDF."""
    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    max_velocity: np.ndarray
    """Joint velocity limits (URDF, times the scene's ``velocity_scale``); base: the
    platform's linear and angular speeds."""
    max_acceleration: np.ndarray
    home: np.ndarray
    arm_joints: tuple[int, ...]
    """pybullet indices of the planned joints, in configuration order."""
    max_force: tuple[float, ...]
    """URDF effort limit of each planned joint (0 where the URDF gives none)."""
    ee_link: int
    """The planned end effector: the TCP link if the scene names one."""
    gripper_joints: tuple[int, ...]
    gripper_mimics: tuple[GripperMimic, ...]
    touch_links: tuple[int, ...]
    """Links that may touch a grasped object (gripper joints' and mimics' child links and
    the scene's ``touch_links``)."""
    mobile_base: MobileBase | None
    joints: tuple[JointInfo, ...]
    """Every joint of the body, by index."""
    joint_index: Mapping[str, int]
    link_index: Mapping[str, int]
    """Link name -> index (the base link: -1)."""

    @property
    def dof(self) -> int:
        """Number of configuration values."""
        return len(self.names)

    @property
    def base_dof(self) -> int:
        """3 for a mobile base (x, y, yaw at the front of the configuration), else 0."""
        return 3 if self.mobile_base is not None else 0

    @property
    def movable_joints(self) -> list[int]:
        """Every non-fixed joint, in index order (pybullet's IK and Jacobian order)."""
        return [j.joint_index for j in self.joints if j.type != _FIXED]

    def group_indices(self, group: str, scene_path: str | None = None) -> list[int]:
        """Configuration indices of ``arm`` (joints), ``base`` (x, y, yaw) or ``all``."""
        nb = self.base_dof
        if group == "all":
            return list(range(self.dof))
        if group == "arm":
            return list(range(nb, self.dof))
        if group == "base":
            if not nb:
                raise InputError(f"robot {self.name!r} has no mobile base", file=scene_path)
            return [0, 1, 2]
        raise InputError(f"unknown group {group!r}", hint="arm, base or all")

    def fixed_to_base(self) -> list[int]:
        """The base link (-1) and the links joined to it through fixed joints only."""
        fixed = [-1]
        for j in self.joints:
            if j.type == _FIXED and j.parent_index in fixed:
                fixed.append(j.joint_index)
        return fixed

    def within_limits(self, q: Floats, tolerance: float = 1e-9) -> bool:
        """Whether every value of ``q`` lies within its limits."""
        a = np.asarray(q, dtype=float)
        return bool(np.all(a >= self.lower - tolerance) and np.all(a <= self.upper + tolerance))

    @classmethod
    def build(cls, p: ModuleType, client: int, body: int, spec: RobotSpec,
              error: ErrorFactory) -> RobotModel:
        """The model of ``spec`` loaded as ``body`` in ``client``. Names the scene does
        not match in the URDF are :class:`InputError` (made by ``error``)."""
        infos = joint_infos(p, client, body)
        joints = {j.name: j.joint_index for j in infos}
        links = {base_link_name(p, client, body): -1}
        links.update({j.link_name: j.joint_index for j in infos})
        lower, upper, velocity, arm, force = _planned_joints(p, infos, joints, spec, error)
        accel = [spec.acceleration] * len(spec.joints)
        base = spec.mobile_base
        if base is not None:
            lower = [base.x_limits[0], base.y_limits[0], base.yaw_limits[0], *lower]
            upper = [base.x_limits[1], base.y_limits[1], base.yaw_limits[1], *upper]
            velocity = [base.linear_velocity, base.linear_velocity, base.angular_velocity,
                        *velocity]
            accel = [base.acceleration] * 3 + accel
        names = spec.configuration_names
        home = np.array(spec.home_configuration, dtype=float)
        for i, (lo, hi, v) in enumerate(zip(lower, upper, home, strict=True)):
            if not lo - 1e-9 <= v <= hi + 1e-9:
                raise error(f"home value {v} of {names[i]} is outside its limits [{lo}, {hi}]",
                            spec.line, None)
        ee_link = _end_effector(spec, links, error)
        gripper, mimics, touch = _gripper(spec, joints, links, error)
        return cls(
            name=spec.name, body=body, names=names, lower=np.array(lower),
            upper=np.array(upper), max_velocity=np.array(velocity),
            max_acceleration=np.array(accel), home=home, arm_joints=tuple(arm),
            max_force=tuple(force), ee_link=ee_link, gripper_joints=tuple(gripper),
            gripper_mimics=tuple(mimics), touch_links=tuple(touch), mobile_base=base,
            joints=infos, joint_index=MappingProxyType(joints),
            link_index=MappingProxyType(links))


_FIXED = 4  # pybullet.JOINT_FIXED (a constant of its C API)


def _planned_joints(p: ModuleType, infos: tuple[JointInfo, ...], joints: Mapping[str, int],
                    spec: RobotSpec, error: ErrorFactory
                    ) -> tuple[list[float], list[float], list[float], list[int], list[float]]:
    """Per planned joint of ``spec``, in its order: lower and upper limit (a continuous
    joint: -pi..pi), velocity limit (scaled), pybullet index and effort limit."""
    lower: list[float] = []
    upper: list[float] = []
    velocity: list[float] = []
    arm: list[int] = []
    force: list[float] = []
    for name in spec.joints:
        if name not in joints:
            raise error(f"robot {spec.name!r} has no joint {name!r}", spec.line,
                        f"joints in the URDF: {', '.join(joints)}")
        info = infos[joints[name]]
        if info.type not in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
            raise error(f"joint {name!r} is not revolute or prismatic", spec.line, None)
        lo, hi = float(info.lower_limit), float(info.upper_limit)
        if lo >= hi:  # continuous joint: URDF gives no limits
            lo, hi = -math.pi, math.pi
        lower.append(lo)
        upper.append(hi)
        vmax = float(info.max_velocity) if info.max_velocity > 0 else 1.0
        velocity.append(vmax * spec.velocity_scale)
        arm.append(info.joint_index)
        force.append(float(info.max_force))
    return lower, upper, velocity, arm, force


def _end_effector(spec: RobotSpec, links: Mapping[str, int], error: ErrorFactory) -> int:
    """The planned end effector's link: the TCP link when the scene names one."""
    if spec.end_effector not in links:
        raise error(f"robot {spec.name!r} has no link {spec.end_effector!r} (end_effector)",
                    spec.line, f"links: {', '.join(links)}")
    if spec.tcp_link is None:
        return links[spec.end_effector]
    if spec.tcp_link not in links:
        raise error(f"robot {spec.name!r} has no link {spec.tcp_link!r} (tcp)",
                    spec.line, f"links: {', '.join(links)}")
    return links[spec.tcp_link]


def _gripper(spec: RobotSpec, joints: Mapping[str, int], links: Mapping[str, int],
             error: ErrorFactory) -> tuple[list[int], list[GripperMimic], list[int]]:
    """The gripper's joints, their mimics and the links that may touch a grasped object
    (none without a gripper)."""
    gripper: list[int] = []
    touch: list[int] = []
    mimics: list[GripperMimic] = []
    if spec.gripper is None:
        return gripper, mimics, touch
    for name in spec.gripper.joints:
        if name not in joints:
            raise error(f"robot {spec.name!r} has no gripper joint {name!r}",
                        spec.line, None)
        gripper.append(joints[name])
        touch.append(joints[name])  # a joint's child link has its index
    for mimic in _mimics(spec, joints, error):
        mimics.append(GripperMimic(joints[mimic.joint],
                                   spec.gripper.joints.index(mimic.driver),
                                   mimic.multiplier, mimic.offset))
        touch.append(joints[mimic.joint])
    for name in spec.gripper.touch_links:
        if name not in links:
            raise error(f"robot {spec.name!r} has no link {name!r} (touch_links)",
                        spec.line, None)
        touch.append(links[name])
    return gripper, mimics, touch


def _mimics(spec: RobotSpec, joints: Mapping[str, int], error: ErrorFactory) -> list[Mimic]:
    """Declared mimic joints, then the URDF's mimics of the gripper joints (a mimic of a
    mimic follows the first driver); each must be a joint of the robot."""
    g = spec.gripper
    assert g is not None
    found = {m.joint: m for m in g.mimics}
    if g.detect_mimics:
        urdf = urdf_mimics(spec.urdf)
        changed = True
        while changed:  # chains: a mimic of a mimic
            changed = False
            for joint, (of, mult, off) in urdf.items():
                if joint in found or joint in g.joints:
                    continue
                if of in g.joints:
                    found[joint] = Mimic(joint, of, mult, off)
                    changed = True
                elif of in found:
                    up = found[of]
                    found[joint] = Mimic(joint, up.driver, mult * up.multiplier,
                                         mult * up.offset + off)
                    changed = True
    for m in found.values():
        if m.joint not in joints:
            raise error(f"robot {spec.name!r} has no joint {m.joint!r} (<mimic>)", spec.line,
                        None)
    return list(found.values())


__all__ = ["GripperMimic", "RobotModel", "urdf_mimics"]
