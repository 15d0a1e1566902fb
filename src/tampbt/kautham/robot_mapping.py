"""How a tampconfig's Kautham robot becomes the scene's robot: a planar mobile base whose
limits are the problem's, the arm joints, the gripper joints (those a control drives
together) and the end effector ``<Link>`` names."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import BASE_DOFS, KauthamConf
from tampbt.kautham.dofs import JointDof
from tampbt.kautham.import_state import Importer


@dataclass(frozen=True)
class RobotMapping:
    """The scene robot made from the Kautham robot (lengths in metres)."""

    confs: tuple[KauthamConf, ...]  # the initial configuration, then every entry's
    mount: Pose | None  # a fixed base: where it stands (metres); None: a mobile base
    z: float  # the base's fixed height
    x: tuple[float, float]  # the base's limits
    y: tuple[float, float]
    yaw: tuple[float, float]
    home: tuple[float, float, float]  # the base at the initial configuration
    joints: tuple[JointDof, ...]  # every Kautham DOF after the base, in order
    arm: tuple[JointDof, ...]
    grip: tuple[JointDof, ...]
    end_effector: str  # the link <Link> names
    unit: float

    @property
    def fixed(self) -> bool:
        """Whether the base is fixed (no control file names a base DOF)."""
        return self.mount is not None

    @property
    def base_only(self) -> bool:
        """Whether the robot has no arm (the Table_Rooms boxes)."""
        return not self.arm

    def arm_values(self, conf: KauthamConf) -> tuple[float, ...]:
        """The arm joints of ``conf`` (prismatic ones scaled to metres)."""
        return tuple(conf.joints[i] * (self.unit if self.joints[i].kind == "prismatic"
                                       else 1.0)
                     for i in (self.joints.index(j) for j in self.arm))


def map_robot(imp: Importer, confs: Sequence[KauthamConf]) -> RobotMapping:
    """The scene robot for ``confs`` (the initial configuration first): InputError when the
    base leaves the plane; a report line when the entries name different ``<Link>``."""
    loaded, cfg, unit = imp.loaded, imp.loaded.config, imp.unit

    # A base no control file moves (Kautham's se3Enabled off: an arm bolted to a table)
    # stands at the problem's Home, tilted or not.
    name = loaded.robot_name
    if not any(cs.moves_base(name) for cs in loaded.control_sets.values()):
        at_home = loaded.robot_body.base_frame().home
        mount = Pose.of([v * unit for v in at_home.position], at_home.quaternion)
        planar = (mount.position[0], mount.position[1], mount.yaw())
        return _joints(imp, confs, mount, mount.position[2], (planar[0],) * 2,
                       (planar[1],) * 2, (planar[2],) * 2, planar)

    # A mobile base: planar (x, y, yaw) at a fixed height, else not importable.
    heights = {round(c.base.position[2], 9) for c in confs}
    tilted = [c for c in confs if abs(c.base.quaternion[0]) > 1e-6
              or abs(c.base.quaternion[1]) > 1e-6]
    if len(heights) != 1 or tilted:
        moving = next(cs for cs in loaded.control_sets.values() if cs.moves_base(name))
        dof = next(d for d in (*moving.offsets, *(d for c in moving.controls for d in c.dofs))
                   if d.robot == name and d.dof in BASE_DOFS)
        raise InputError(f"the robot's base leaves the plane (its Z or X1, X2 vary across the "
                         f"configurations of {cfg.file.name}): tampbt's mobile base is planar "
                         "(x, y, yaw)", file=moving.file, line=dof.line,
                         hint="give the base fixed Z limits and X1, X2 offsets, or leave the "
                         "base DOFs out of the control files for a fixed base")
    z = next(iter(heights)) * unit
    frame = loaded.robot_body.base_frame()
    corners = [frame.pose([a, b, 0.5, 0.0, 0.0, 0.0]).position for a in (0.0, 1.0)
               for b in (0.0, 1.0)]
    xs = sorted(p[0] * unit for p in corners)
    ys = sorted(p[1] * unit for p in corners)
    yaws = {round(c.base.yaw(), 9) for c in confs}
    yaw_limits = (next(iter(yaws)),) * 2 if len(yaws) == 1 else (-math.pi, math.pi)
    home = imp.base_of(confs[0])
    return _joints(imp, confs, None, z, (xs[0], xs[-1]), (ys[0], ys[-1]),
                   (yaw_limits[0], yaw_limits[1]), home)


def _joints(imp: Importer, confs: Sequence[KauthamConf], mount: Pose | None, z: float,
            x: tuple[float, float], y: tuple[float, float], yaw: tuple[float, float],
            home: tuple[float, float, float]) -> RobotMapping:
    """The mapping with the base given: the arm and gripper joints, the end effector."""
    loaded, cfg, report, unit = imp.loaded, imp.loaded.config, imp.report, imp.unit
    robot = loaded.robot

    # Joints: every movable DOF; a control driving several DOFs together is the gripper.
    gripper_links: list[str] = []
    for cs in loaded.control_sets.values():
        for control in cs.controls:
            links = [d.dof for d in control.dofs if d.dof not in BASE_DOFS]
            if len(links) > 1:
                gripper_links += [x for x in links if x not in gripper_links]
    arm = tuple(j for j in robot.joints if j.movable and j.link not in gripper_links)
    # A linkage's joints that mimic another (Robotiq-style) follow their leader: the scene
    # moves them from the URDF's <mimic>, so only the leaders are gripper joints.
    grip = tuple(j for j in robot.joints if j.movable and j.link in gripper_links
                 and j.mimic is None)

    link_indices = {e.link for e in cfg.actions if e.link is not None}
    link_index = min(link_indices) if link_indices else 0
    end_effector = robot.base_link if link_index == 0 else robot.joints[link_index - 1].link
    if len(link_indices) > 1:
        report.drop(f"<Link> differs between entries ({sorted(link_indices)}): link {link_index} "
                    f"({end_effector}) is the end effector")
    return RobotMapping(tuple(confs), mount, z, x, y, yaw, home, robot.joints, arm, grip,
                        end_effector, unit)
