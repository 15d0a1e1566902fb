"""The collision world: one pybullet DIRECT client holding a scene, answering
"is this configuration free?" fast enough for sampling-based planning.

Speed comes from doing the work inside Bullet: all planned joints are set with one
``resetJointStatesMultiDof`` call, one ``performCollisionDetection`` runs the broadphase
and narrowphase, and ``getContactPoints`` returns only contacts between pairs that can
matter. Which pairs can matter is decided once at load with collision groups:

* robot links, its mobile platform and grasped objects are group ROBOT, checked against
  everything;
* obstacles and free-standing movable objects only against the robot group, so the table
  touching the shelf, or a cup resting on the table, costs nothing;
* robot link pairs that are adjacent, touch at home, or never touched in random samples
  are switched off with ``setCollisionFilterPair``; a grasped object is switched off
  against the gripper links that hold it.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.geometry.bullet import connect, pybullet, quiet_fds
from tampbt.geometry.pose import Floats, Pose
from tampbt.geometry.scene import BASE_JOINTS, Body, Mimic, RobotSpec, Scene, Shape
from tampbt.xmlfile import parse_xml

ROBOT_GROUP = 1
OBSTACLE_GROUP = 2
OBJECT_GROUP = 4
_ALL = ROBOT_GROUP | OBSTACLE_GROUP | OBJECT_GROUP

Checker = Callable[[Floats], bool]


@dataclass(frozen=True)
class Contact:
    """A penetration between two bodies (link ``None`` = the body's base)."""

    body_a: str
    link_a: str | None
    body_b: str
    link_b: str | None
    depth: float

    def names(self) -> tuple[str, str]:
        """``("body/link", "body/link")`` (just ``body`` for a single-link body)."""
        a = f"{self.body_a}/{self.link_a}" if self.link_a else self.body_a
        b = f"{self.body_b}/{self.link_b}" if self.link_b else self.body_b
        return a, b

    def __str__(self) -> str:
        a, b = self.names()
        return f"{a} with {b} ({self.depth * 1000:.1f} mm deep)"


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


@dataclass
class _Attachment:
    body: int
    grasp_inverse: Pose  # object frame in the end-effector frame
    com_offset: Pose


class CollisionWorld:
    """A scene loaded into its own pybullet client, for one planned robot.

    Configurations are vectors over :attr:`names`: ``base_x base_y base_yaw`` for a
    mobile robot, then the planned joints, in the scene's order. Call :meth:`close` (or
    use ``with``) to free the client.
    """

    def __init__(self, scene: Scene, robot: str | None = None) -> None:
        self.scene = scene
        self.spec: RobotSpec = self._pick_robot(scene, robot)
        self._p = pybullet()
        self.client = self._connect()
        self.collision_checks = 0
        self.margin = scene.collision.margin
        self._body_names: dict[int, str] = {}
        self._link_names: dict[int, dict[int, str]] = {}
        self._com_offset: dict[int, Pose] = {}
        self._objects: dict[str, int] = {}
        self._attached: dict[str, _Attachment] = {}
        self.platform: int | None = None
        try:
            self._load()
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ loading

    def _connect(self) -> int:
        """The pybullet client this world loads into: a new DIRECT one (the simulation
        overrides this to open pybullet's window)."""
        return connect()

    @staticmethod
    def _pick_robot(scene: Scene, robot: str | None) -> RobotSpec:
        if robot is None:
            return scene.robot
        for r in scene.robots:
            if r.name == robot:
                return r
        raise InputError(f"no robot {robot!r} in the scene", file=scene.path)

    def _error(self, message: str, line: int | None, hint: str | None = None) -> InputError:
        return InputError(message, file=self.scene.path, line=line, hint=hint)

    def _load(self) -> None:
        p, cid = self._p, self.client
        for body in self.scene.obstacles:
            self._add_body(body, OBSTACLE_GROUP, ROBOT_GROUP)
        for body in self.scene.objects:
            self._objects[body.label] = self._add_body(body, OBJECT_GROUP, ROBOT_GROUP)
        for other in self.scene.robots:
            if other is not self.spec:  # other robots stand still at home: obstacles
                rid = self._load_urdf(other.urdf, other.base, other.line, other.name, 1.0)
                self._set_groups(rid, OBSTACLE_GROUP, ROBOT_GROUP)
                self._set_joints_by_name(rid, other.joints, other.home, other.line)
        spec = self.spec
        flags = p.URDF_USE_SELF_COLLISION
        self.robot_id = self._load_urdf(spec.urdf, spec.base, spec.line, spec.name, 1.0, flags)
        self._set_groups(self.robot_id, ROBOT_GROUP, _ALL)
        rid = self.robot_id
        if spec.mobile_base is None:
            # A fixed base never moves: its contact with what it stands on is by design,
            # for the base link and every link fixed to it (a URDF whose root is an empty
            # "world" link carries its real base on a fixed joint). (Pair filters, not a
            # group change: Bullet keeps pairs found before a change.)
            for base_link in self._fixed_to_base(rid):
                for body_id in self._body_names:
                    if body_id != rid:
                        for link in self._links(body_id):
                            p.setCollisionFilterPair(rid, body_id, base_link, link, 0,
                                                     physicsClientId=cid)
        joints: dict[str, int] = {}
        links: dict[str, int] = {p.getBodyInfo(rid, physicsClientId=cid)[0].decode(): -1}
        self._joint_info = []
        for j in range(p.getNumJoints(rid, physicsClientId=cid)):
            info = p.getJointInfo(rid, j, physicsClientId=cid)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
            self._joint_info.append(info)
        self.joint_index = joints
        self.link_index = links
        lower, upper, velocity = [], [], []
        self.arm_joint_indices: list[int] = []
        for name in spec.joints:
            if name not in joints:
                raise self._error(
                    f"robot {spec.name!r} has no joint {name!r}",
                    spec.line,
                    f"joints in the URDF: {', '.join(joints)}",
                )
            info = self._joint_info[joints[name]]
            if info[2] not in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                raise self._error(f"joint {name!r} is not revolute or prismatic", spec.line)
            lo, hi = float(info[8]), float(info[9])
            if lo >= hi:  # continuous joint: URDF gives no limits
                lo, hi = -math.pi, math.pi
            lower.append(lo)
            upper.append(hi)
            vmax = float(info[11]) if info[11] > 0 else 1.0
            velocity.append(vmax * spec.velocity_scale)
            self.arm_joint_indices.append(joints[name])
        accel = [spec.acceleration] * len(spec.joints)
        base = spec.mobile_base
        if base is not None:
            lower = [base.x_limits[0], base.y_limits[0], base.yaw_limits[0], *lower]
            upper = [base.x_limits[1], base.y_limits[1], base.yaw_limits[1], *upper]
            velocity = [base.linear_velocity, base.linear_velocity, base.angular_velocity,
                        *velocity]
            accel = [base.acceleration] * 3 + accel
            if base.shapes:
                self.platform = self._create_shapes(base.shapes, Pose(), f"{spec.name}_base")
                self._set_groups(self.platform, ROBOT_GROUP, _ALL)
                # The platform carries the arm: never a collision between the two bodies'
                # mounting links.
                for link in range(-1, p.getNumJoints(rid, physicsClientId=cid)):
                    p.setCollisionFilterPair(self.platform, rid, -1, link, 0, physicsClientId=cid)
        self.names: tuple[str, ...] = spec.configuration_names
        self.lower = np.array(lower)
        self.upper = np.array(upper)
        self.max_velocity = np.array(velocity)
        self.max_acceleration = np.array(accel)
        self.home = np.array(spec.home_configuration, dtype=float)
        for i, (lo, hi, v) in enumerate(zip(self.lower, self.upper, self.home, strict=True)):
            if not lo - 1e-9 <= v <= hi + 1e-9:
                raise self._error(
                    f"home value {v} of {self.names[i]} is outside its limits [{lo}, {hi}]",
                    spec.line,
                )
        if spec.end_effector not in links:
            raise self._error(
                f"robot {spec.name!r} has no link {spec.end_effector!r} (end_effector)",
                spec.line,
                f"links: {', '.join(links)}",
            )
        self.ee_link = links[spec.end_effector]
        if spec.tcp_link is not None:
            if spec.tcp_link not in links:
                raise self._error(f"robot {spec.name!r} has no link {spec.tcp_link!r} (tcp)",
                                  spec.line, f"links: {', '.join(links)}")
            self.ee_link = links[spec.tcp_link]
        self.gripper_joint_indices: list[int] = []
        self.touch_links: list[int] = []
        self.gripper_mimics: list[GripperMimic] = []
        if spec.gripper is not None:
            for name in spec.gripper.joints:
                if name not in joints:
                    raise self._error(f"robot {spec.name!r} has no gripper joint {name!r}",
                                      spec.line)
                self.gripper_joint_indices.append(joints[name])
                self.touch_links.append(joints[name])  # a joint's child link has its index
            for mimic in self._mimics(spec):
                self.gripper_mimics.append(GripperMimic(
                    joints[mimic.joint], spec.gripper.joints.index(mimic.driver),
                    mimic.multiplier, mimic.offset))
                self.touch_links.append(joints[mimic.joint])
            for name in spec.gripper.touch_links:
                if name not in links:
                    raise self._error(f"robot {spec.name!r} has no link {name!r} (touch_links)",
                                      spec.line)
                self.touch_links.append(links[name])
            self.set_gripper("open")
        self._base_is_moving = base is not None
        self._robot_com_offset = self._com_offset[rid]
        self.set_configuration(self.home)
        self._filter_self_collisions()

    def _fixed_to_base(self, body: int) -> list[int]:
        """The base link (-1) and the links joined to it through fixed joints only."""
        p, cid = self._p, self.client
        fixed = [-1]
        for j in range(p.getNumJoints(body, physicsClientId=cid)):
            info = p.getJointInfo(body, j, physicsClientId=cid)
            if info[2] == p.JOINT_FIXED and info[16] in fixed:
                fixed.append(j)
        return fixed

    def _mimics(self, spec: RobotSpec) -> list[Mimic]:
        """Declared mimic joints, then the URDF's mimics of the gripper joints (a mimic of
        a mimic follows the first driver); each must be a joint of the robot."""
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
            if m.joint not in self.joint_index:
                raise self._error(f"robot {spec.name!r} has no joint {m.joint!r} (<mimic>)",
                                  spec.line)
        return list(found.values())

    def _load_urdf(
        self, path: str, pose: Pose, line: int | None, name: str, scale: float, flags: int = 0
    ) -> int:
        p = self._p
        pos, orn = pose.as_lists()
        if path.lower().endswith(".sdf"):
            return self._load_sdf(path, pose, line, name, scale)
        try:
            with quiet_fds():
                body = p.loadURDF(path, pos, orn, useFixedBase=True, flags=flags,
                                  globalScaling=scale, physicsClientId=self.client)
        except p.error:
            raise self._error(f"cannot load URDF {path}", line) from None
        self._register(body, name)
        return int(body)

    def _load_sdf(self, path: str, pose: Pose, line: int | None, name: str,
                  scale: float) -> int:
        """An SDF holding one model (pybullet_data's kuka_with_gripper2.sdf): loaded, then
        put at ``pose``; a base with mass is fixed where it stands."""
        p, cid = self._p, self.client
        try:
            with quiet_fds():
                bodies = p.loadSDF(path, globalScaling=scale, physicsClientId=cid)
        except p.error:
            raise self._error(f"cannot load SDF {path}", line) from None
        if len(bodies) != 1:
            for b in bodies:
                p.removeBody(b, physicsClientId=cid)
            raise self._error(f"SDF {path} holds {len(bodies)} models; a robot or body needs "
                              "exactly one", line)
        body = int(bodies[0])
        self._register(body, name)
        # SDF models come posed by the file: the scene's pose replaces that.
        self._set_body_pose(body, pose)
        if p.getDynamicsInfo(body, -1, physicsClientId=cid)[0] > 0:
            com = pose @ self._com_offset[body]
            p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                               list(com.position), [0, 0, 0, 1], list(com.quaternion),
                               physicsClientId=cid)
        return body

    def _register(self, body: int, name: str) -> None:
        p, cid = self._p, self.client
        self._body_names[body] = name
        names = {-1: p.getBodyInfo(body, physicsClientId=cid)[0].decode()}
        for j in range(p.getNumJoints(body, physicsClientId=cid)):
            names[j] = p.getJointInfo(body, j, physicsClientId=cid)[12].decode()
        self._link_names[body] = names
        # resetBasePositionAndOrientation places the base's inertial frame, the scene
        # gives link frames: remember the offset between the two.
        dyn = p.getDynamicsInfo(body, -1, physicsClientId=cid)
        self._com_offset[body] = Pose(dyn[3], dyn[4])

    def _create_shapes(self, shapes: Sequence[Shape], pose: Pose, name: str) -> int:
        p, cid = self._p, self.client
        col, vis = [], []
        for s in shapes:
            kind = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE}[s.kind]
            kwargs: dict[str, object] = {}
            if s.kind == "box":
                kwargs["halfExtents"] = list(s.half_extents())
            else:
                kwargs["radius"] = s.radius
            vkwargs = dict(kwargs)
            if s.kind == "cylinder":
                kwargs["height"] = s.length
                vkwargs["length"] = s.length
            col.append(p.createCollisionShape(kind, physicsClientId=cid, **kwargs))
            vis.append(p.createVisualShape(kind, rgbaColor=list(s.rgba), physicsClientId=cid,
                                           **vkwargs))
        first = shapes[0].pose
        rest = shapes[1:]
        # One shape is the base; further shapes hang off it on fixed joints, placed
        # relative to the first shape's frame.
        rel = [first.inverse() @ s.pose for s in rest]
        world = pose @ first
        pos, orn = world.as_lists()
        body = p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=col[0],
            baseVisualShapeIndex=vis[0],
            basePosition=pos,
            baseOrientation=orn,
            linkMasses=[0] * len(rest),
            linkCollisionShapeIndices=col[1:],
            linkVisualShapeIndices=vis[1:],
            linkPositions=[list(r.position) for r in rel],
            linkOrientations=[list(r.quaternion) for r in rel],
            linkInertialFramePositions=[[0, 0, 0]] * len(rest),
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(rest),
            linkParentIndices=[0] * len(rest),
            linkJointTypes=[p.JOINT_FIXED] * len(rest),
            linkJointAxis=[[0, 0, 1]] * len(rest),
            physicsClientId=cid,
        )
        self._register(body, name)
        # The body frame is the scene's frame, the base sits at the first shape.
        self._com_offset[body] = first
        return int(body)

    def _add_body(self, body: Body, group: int, mask: int) -> int:
        if body.urdf is not None:
            bid = self._load_urdf(body.urdf, body.pose, body.line, body.label, body.scale)
        else:
            bid = self._create_shapes(body.shapes, body.pose, body.label)
        self._set_groups(bid, group, mask)
        return bid

    def _set_groups(self, body: int, group: int, mask: int) -> None:
        p, cid = self._p, self.client
        for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
            p.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=cid)

    def _set_joints_by_name(self, body: int, names: Sequence[str], values: Sequence[float],
                            line: int | None) -> None:
        p, cid = self._p, self.client
        index = {p.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
                 for j in range(p.getNumJoints(body, physicsClientId=cid))}
        for n, v in zip(names, values, strict=True):
            if n not in index:
                raise self._error(f"robot has no joint {n!r}", line)
            p.resetJointState(body, index[n], v, physicsClientId=cid)

    def _self_contacts(self) -> set[tuple[int, int]]:
        p, cid, rid = self._p, self.client, self.robot_id
        p.performCollisionDetection(physicsClientId=cid)
        pairs = set()
        for c in p.getContactPoints(rid, rid, physicsClientId=cid):
            if c[8] < 0:
                pairs.add((min(c[3], c[4]), max(c[3], c[4])))
        return pairs

    def _filter_self_collisions(self) -> None:
        """Switch off robot link pairs that are adjacent, touch at home, or never touch."""
        p, cid, rid = self._p, self.client, self.robot_id
        n = p.getNumJoints(rid, physicsClientId=cid)
        has_geometry = {
            link: bool(p.getCollisionShapeData(rid, link, physicsClientId=cid))
            for link in range(-1, n)
        }
        parent = {j: int(self._joint_info[j][16]) for j in range(n)}

        def geometric_parent(link: int) -> int | None:
            # Links without geometry (flanges, tool frames) pass adjacency on to the next.
            up = parent[link]
            while up != -1 and not has_geometry[up]:
                up = parent[up]
            return up

        off: set[tuple[int, int]] = set()
        for link in range(n):
            up = geometric_parent(link)
            if up is not None:
                off.add((min(up, link), max(up, link)))
        off |= self._self_contacts()  # touching at home: by design (MoveIt's "default")
        off |= self._srdf_pairs()
        samples = self.scene.collision.self_samples
        if samples and self.arm_joint_indices:  # a base-only robot has no joints to sample
            rng = np.random.default_rng(0)
            idx = self.arm_joint_indices
            lo, hi = self.lower[-len(idx):], self.upper[-len(idx):]
            seen: set[tuple[int, int]] = set()
            for q in rng.uniform(lo, hi, size=(samples, len(idx))):
                p.resetJointStatesMultiDof(rid, idx, [[float(v)] for v in q], physicsClientId=cid)
                seen |= self._self_contacts()
            links = [link for link in range(-1, n) if has_geometry[link]]
            for i, a in enumerate(links):
                for b in links[i + 1:]:
                    if (a, b) not in seen:
                        off.add((a, b))
            self.set_configuration(self.home)
        for a, b in off:
            p.setCollisionFilterPair(rid, rid, a, b, 0, physicsClientId=cid)
        self.disabled_self_pairs = frozenset(off)

    def _srdf_pairs(self) -> set[tuple[int, int]]:
        """The SRDF's ``disable_collisions`` pairs as link indices (unknown link: error at
        its SRDF line)."""
        spec = self.spec
        pairs = set()
        for a, b, line in spec.allowed_collisions:
            for name in (a, b):
                if name not in self.link_index:
                    raise InputError(f"robot {spec.name!r} has no link {name!r}",
                                     file=spec.srdf, line=line,
                                     hint=f"links: {', '.join(self.link_index)}")
            i, j = self.link_index[a], self.link_index[b]
            if i != j:
                pairs.add((min(i, j), max(i, j)))
        return pairs

    # ------------------------------------------------------------------ configuration

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if getattr(self, "client", None) is not None:
            with contextlib.suppress(self._p.error):
                self._p.disconnect(physicsClientId=self.client)
            self.client = None  # type: ignore[assignment]

    def __enter__(self) -> CollisionWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):  # at interpreter shutdown pybullet may be gone
            self.close()

    @property
    def dof(self) -> int:
        """Number of configuration values."""
        return len(self.names)

    def group_indices(self, group: str) -> list[int]:
        """Configuration indices of ``arm`` (joints), ``base`` (x, y, yaw) or ``all``."""
        nb = 3 if self.spec.mobile_base else 0
        if group == "all":
            return list(range(self.dof))
        if group == "arm":
            return list(range(nb, self.dof))
        if group == "base":
            if not nb:
                raise InputError(f"robot {self.spec.name!r} has no mobile base",
                                 file=self.scene.path)
            return [0, 1, 2]
        raise InputError(f"unknown group {group!r}", hint="arm, base or all")

    def _place_base(self, x: float, y: float, yaw: float) -> None:
        p, cid = self._p, self.client
        floor = Pose.planar(x, y, yaw)
        com = floor @ self.spec.base @ self._robot_com_offset
        p.resetBasePositionAndOrientation(self.robot_id, com.position, com.quaternion,
                                          physicsClientId=cid)
        if self.platform is not None:
            pc = floor @ self._com_offset[self.platform]
            p.resetBasePositionAndOrientation(self.platform, pc.position, pc.quaternion,
                                              physicsClientId=cid)

    def set_configuration(self, q: Floats) -> None:
        """Put the robot (base and planned joints) at configuration ``q``."""
        if len(q) != self.dof:
            raise ValueError(f"configuration needs {self.dof} values ({', '.join(self.names)}), "
                             f"got {len(q)}")
        values = [float(v) for v in q]
        if self.spec.mobile_base is not None:
            self._place_base(values[0], values[1], values[2])
            values = values[3:]
        self._p.resetJointStatesMultiDof(self.robot_id, self.arm_joint_indices,
                                         [[v] for v in values], physicsClientId=self.client)
        self._update_attached()
        self._q = np.array(q, dtype=float)

    def configuration(self) -> np.ndarray:
        """The configuration last set."""
        return self._q.copy()

    def set_gripper(self, value: str | Floats) -> None:
        """Set the gripper joints to ``"open"``, ``"closed"`` or explicit values."""
        g = self.spec.gripper
        if g is None:
            return
        values: Floats = (g.open if value == "open" else g.closed if value == "closed"
                          else value)  # type: ignore[assignment]
        for j, v in zip(self.gripper_joint_indices, values, strict=True):
            self._p.resetJointState(self.robot_id, j, float(v), physicsClientId=self.client)
        for m in self.gripper_mimics:
            self._p.resetJointState(self.robot_id, m.joint, m.value(values),
                                    physicsClientId=self.client)

    def within_limits(self, q: Floats, tolerance: float = 1e-9) -> bool:
        """Whether every value of ``q`` lies within its joint limits."""
        a = np.asarray(q, dtype=float)
        return bool(np.all(a >= self.lower - tolerance) and np.all(a <= self.upper + tolerance))

    # ------------------------------------------------------------------ collision queries

    def make_checker(self, indices: Sequence[int]) -> Checker:
        """A fast ``values -> free?`` function over the configuration indices ``indices``
        (the other values stay as last set). Counts calls in :attr:`collision_checks`."""
        p, cid, rid = self._p, self.client, self.robot_id
        reset = p.resetJointStatesMultiDof
        detect = p.performCollisionDetection
        contacts = p.getContactPoints
        limit = -self.margin
        nb = 3 if self.spec.mobile_base else 0
        idx = list(indices)
        joint_ids = [self.arm_joint_indices[i - nb] for i in idx if i >= nb]
        base_slots = [i for i in idx if i < nb]
        q = [float(v) for v in self._q]
        attached = self._attached
        update = self._update_attached
        place = self._place_base

        def free_arm(values: Floats) -> bool:
            self.collision_checks += 1
            reset(rid, joint_ids, [[v] for v in values], physicsClientId=cid)
            if attached:
                update()
            detect(physicsClientId=cid)
            return all(c[8] >= limit for c in contacts(physicsClientId=cid))

        def free_any(values: Floats) -> bool:
            self.collision_checks += 1
            for i, v in zip(idx, values, strict=True):
                q[i] = v
            if base_slots:
                place(q[0], q[1], q[2])
            if nb < len(q):
                reset(rid, self.arm_joint_indices, [[v] for v in q[nb:]], physicsClientId=cid)
            update()
            detect(physicsClientId=cid)
            return all(c[8] >= limit for c in contacts(physicsClientId=cid))

        # The arm-only case is the hot path: no copy into the full vector.
        if not base_slots and idx == list(range(nb, self.dof)):
            return free_arm
        return free_any

    def _contacts(self) -> list[Contact]:
        p, cid = self._p, self.client
        p.performCollisionDetection(physicsClientId=cid)
        out = []
        seen = set()
        for c in p.getContactPoints(physicsClientId=cid):
            if c[8] >= -self.margin:
                continue
            key = (c[1], c[3], c[2], c[4])
            if key in seen:
                continue
            seen.add(key)
            out.append(Contact(
                self._body_names.get(c[1], str(c[1])),
                self._link_label(c[1], c[3]),
                self._body_names.get(c[2], str(c[2])),
                self._link_label(c[2], c[4]),
                float(c[8]) * -1.0,
            ))
        out.sort(key=lambda k: -k.depth)
        return out

    def _link_label(self, body: int, link: int) -> str | None:
        names = self._link_names.get(body, {})
        if len(names) == 1 and body != self.robot_id:
            return None  # single-link body: its name is enough
        return names.get(link, str(link))

    def collisions(self, q: Floats | None = None) -> list[Contact]:
        """Contacts deeper than the margin at ``q`` (or as currently set), deepest first."""
        if q is not None:
            self.set_configuration(q)
        self.collision_checks += 1
        return self._contacts()

    def in_collision(self, q: Floats | None = None) -> bool:
        """Whether configuration ``q`` (or the current one) is in collision."""
        return bool(self.collisions(q))

    # ------------------------------------------------------------------ objects

    @property
    def object_labels(self) -> tuple[str, ...]:
        """Labels of the movable objects."""
        return tuple(self._objects)

    def _object(self, label: str) -> int:
        if label not in self._objects:
            known = ", ".join(self._objects) or "none"
            raise KeyError(f"no movable object {label!r} (known: {known})")
        return self._objects[label]

    def _body_pose(self, body: int) -> Pose:
        pos, orn = self._p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return Pose(pos, orn) @ self._com_offset[body].inverse()

    def _set_body_pose(self, body: int, pose: Pose) -> None:
        com = pose @ self._com_offset[body]
        self._p.resetBasePositionAndOrientation(body, com.position, com.quaternion,
                                                physicsClientId=self.client)

    def object_pose(self, label: str) -> Pose:
        """World pose of the movable object ``label`` (its scene frame)."""
        return self._body_pose(self._object(label))

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Move the object ``label`` to ``pose`` (detach it first if it is held)."""
        if label in self._attached:
            raise ValueError(f"object {label!r} is attached; detach it first")
        self._set_body_pose(self._object(label), pose)

    def end_effector_pose(self, q: Floats | None = None) -> Pose:
        """World pose of the end-effector link frame at ``q`` (or as currently set)."""
        if q is not None:
            self.set_configuration(q)
        return self.link_frame(self.ee_link)

    def link_frame(self, link: int) -> Pose:
        """World pose of a robot link's frame (``-1``: the URDF's root link, which
        ``getLinkState`` does not answer for: a base-only robot's end effector)."""
        if link == -1:
            return self._body_pose(self.robot_id)
        s = self._p.getLinkState(self.robot_id, link, computeForwardKinematics=True,
                                 physicsClientId=self.client)
        return Pose(s[4], s[5])

    def object_distance(self, label: str, limit: float = 1.0) -> float:
        """Closest distance (m) between the robot (its links and platform) and object
        ``label`` as currently placed; ``limit`` when farther than that."""
        body = self._object(label)
        p, cid = self._p, self.client
        gaps = [float(c[8]) for robot in (self.robot_id, self.platform) if robot is not None
                for c in p.getClosestPoints(robot, body, limit, physicsClientId=cid)]
        return min(gaps, default=limit)

    def attach(self, label: str, grasp: Pose | None = None) -> None:
        """Hold object ``label``: from now on it moves with the end effector and is checked
        as part of the robot (but not against the gripper links that touch it).

        ``grasp`` is the end-effector pose in the object frame (as in the scene's
        ``<grasp>``); ``None`` keeps the current relative pose.
        """
        body = self._object(label)
        if grasp is None:
            grasp = self._body_pose(body).inverse() @ self.end_effector_pose()
        self._set_held_pairs(body, held=True)
        self._attached[label] = _Attachment(body, grasp.inverse(), self._com_offset[body])
        self._update_attached()

    def detach(self, label: str) -> None:
        """Let go of ``label``: it stays where it is, as a free-standing object again."""
        att = self._attached.pop(label, None)
        if att is None:
            raise ValueError(f"object {label!r} is not attached")
        self._set_held_pairs(att.body, held=False)

    def _set_held_pairs(self, body: int, held: bool) -> None:
        # Collision groups are fixed at load (Bullet keeps pairs it found before a group
        # change); holding an object switches individual pairs instead: on against
        # obstacles and other objects, off against the gripper links that touch it.
        p, cid, on = self._p, self.client, int(held)
        for other in self._body_names:
            if other in (body, self.robot_id, self.platform):
                continue
            for link in self._links(other):
                p.setCollisionFilterPair(body, other, -1, link, on, physicsClientId=cid)
        for link in [*self.touch_links, self.ee_link]:
            p.setCollisionFilterPair(body, self.robot_id, -1, link, 1 - on, physicsClientId=cid)
        gripper = self.spec.gripper
        if self.platform is not None and gripper is not None and gripper.attaches:
            # what a base-only robot carries may rest on or against its platform
            for link in self._links(self.platform):
                p.setCollisionFilterPair(body, self.platform, -1, link, 1 - on,
                                         physicsClientId=cid)

    def _links(self, body: int) -> range:
        return range(-1, self._p.getNumJoints(body, physicsClientId=self.client))

    @property
    def attached(self) -> dict[str, Pose]:
        """Held objects and their grasps (end-effector pose in the object frame)."""
        return {k: a.grasp_inverse.inverse() for k, a in self._attached.items()}

    def _update_attached(self) -> None:
        if not self._attached:
            return
        p, cid = self._p, self.client
        ee = self.link_frame(self.ee_link)
        for a in self._attached.values():
            com = ee @ a.grasp_inverse @ a.com_offset
            p.resetBasePositionAndOrientation(a.body, com.position, com.quaternion,
                                              physicsClientId=cid)

    def body_names(self) -> dict[int, str]:
        """pybullet body id -> scene name (robot, obstacles, objects)."""
        return dict(self._body_names)


__all__ = ["BASE_JOINTS", "Checker", "CollisionWorld", "Contact", "GripperMimic", "urdf_mimics"]
