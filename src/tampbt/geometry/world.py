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

What the world knows about the planned robot (joint indices, limits, speeds, links) is
its :class:`~tampbt.geometry.robot_model.RobotModel`. How it gets its client and builds
bodies is a :class:`BodyFactory`: planning's by default; the simulation passes one that
gives objects their mass and lets every pair collide.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from types import CodeType, ModuleType

import numpy as np

from tampbt.errors import InputError
from tampbt.geometry.bullet import (
    CONTACT_DISTANCE,
    ContactPoint,
    JointState,
    base_inertial_frame,
    base_link_name,
    base_mass,
    closest_points,
    connect,
    contact_points,
    joint_infos,
    joint_positions,
    joint_states,
    link_state,
    pybullet,
    quiet_fds,
)
from tampbt.geometry.pose import Floats, Pose, Quat, Vec3
from tampbt.geometry.robot_model import GripperMimic, RobotModel, urdf_mimics
from tampbt.geometry.scene import BASE_JOINTS, Body, RobotSpec, Scene, Shape

ROBOT_GROUP = 1
OBSTACLE_GROUP = 2
OBJECT_GROUP = 4
_ALL = ROBOT_GROUP | OBSTACLE_GROUP | OBJECT_GROUP

Checker = Callable[[Floats], bool]


def _compose(a_pos: Sequence[float], a_quat: Sequence[float], b_pos: Sequence[float],
             b_quat: Sequence[float]) -> tuple[Vec3, Quat]:
    """``Pose(a) @ Pose(b)`` as (position, quaternion) tuples, without building poses: the
    collision checker's hot path places the base, its platform and held objects with it.
    The same arithmetic as :meth:`Pose.__matmul__` (its ``_rotate``, ``_quat_mul`` and
    ``normalize_quaternion`` written out), so the same values bit for bit."""
    x, y, z, w = a_quat
    vx, vy, vz = b_pos
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    position = (a_pos[0] + (vx + w * tx + (y * tz - z * ty)),
                a_pos[1] + (vy + w * ty + (z * tx - x * tz)),
                a_pos[2] + (vz + w * tz + (x * ty - y * tx)))
    bx, by, bz, bw = b_quat
    qx = w * bx + x * bw + y * bz - z * by
    qy = w * by - x * bz + y * bw + z * bx
    qz = w * bz + x * by - y * bx + z * bw
    qw = w * bw - x * bx - y * by - z * bz
    n = math.sqrt(sum((qx * qx, qy * qy, qz * qz, qw * qw)))  # sum(): as normalize does
    if n < 1e-9:
        raise ValueError("quaternion has zero length")
    return position, (qx / n, qy / n, qz / n, qw / n)


class BodyFactory:
    """How a :class:`CollisionWorld` gets its pybullet client and builds the scene's
    bodies. This default is planning's: a new DIRECT client, every body static, the
    collision groups of the module docstring, the robot's self-collision filter.

    A subclass changes any of the hooks; the world calls them while it loads, in scene
    order, so that body ids (and hence a simulation's results) do not depend on them.
    """

    filter_self_collisions: bool = True
    """Whether to switch off robot link pairs that cannot matter (it costs queries at load:
    a world that never checks collisions, like a display copy, skips it)."""

    visual_shapes: bool = True
    """Whether URDF models bring their visual shapes (meshes to draw, parsed at load: most
    of the time a Panda takes to load). A world that is never drawn (:data:`COLLISION_ONLY`)
    goes without; collision shapes, and so every answer of the world, are the same."""

    def connect(self) -> int:
        """The pybullet client to load into."""
        return connect()

    def collision_mask(self, group: int, mask: int) -> int:
        """The collision mask a body of ``group`` gets (planning's: ``mask``)."""
        return mask

    def movable_body(self, world: CollisionWorld, body: Body) -> int | None:
        """A body built for the movable object ``body`` in ``world``'s client, or ``None``
        to build it as a static one like an obstacle. The world registers it."""
        return None


PLANNING = BodyFactory()
"""The planning world's factory."""


class _CollisionOnly(BodyFactory):
    visual_shapes = False


COLLISION_ONLY = _CollisionOnly()
"""Planning's factory without visual shapes, for a world that is never drawn (the TAMP
manager's): the same collisions, loaded in a fraction of the time."""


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


@dataclass
class _Attachment:
    body: int
    grasp_inverse: Pose  # object frame in the end-effector frame
    com_offset: Pose

    def __post_init__(self) -> None:
        # the two as tuples, for _compose on the hot path
        self.grasp_tuples = (self.grasp_inverse.position, self.grasp_inverse.quaternion)
        self.com_tuples = (self.com_offset.position, self.com_offset.quaternion)


class CollisionWorld:
    """A scene loaded into its own pybullet client, for one planned robot.

    Configurations are vectors over :attr:`names`: ``base_x base_y base_yaw`` for a
    mobile robot, then the planned joints, in the scene's order. Call :meth:`close` (or
    use ``with``) to free the client. ``bodies`` decides how the client is opened and
    bodies are built (:class:`BodyFactory`; planning's by default).

    Other code may query the client directly through :attr:`bullet` and :attr:`client`
    (contacts, link states, images) and add bodies of its own there; bodies the world
    loaded are moved through its methods (:meth:`set_configuration`,
    :meth:`set_body_pose`, :meth:`place_base`), which keep held objects and the platform
    in step.
    """

    def __init__(self, scene: Scene, robot: str | None = None, *,
                 bodies: BodyFactory = PLANNING) -> None:
        self.scene = scene
        self.spec: RobotSpec = self._pick_robot(scene, robot)
        self._p = pybullet()
        self._factory = bodies
        self.client: int = bodies.connect()
        self.collision_checks = 0
        self.margin = scene.collision.margin
        self._body_names: dict[int, str] = {}
        self._link_names: dict[int, dict[int, str]] = {}
        self._com_offset: dict[int, Pose] = {}
        self._objects: dict[str, int] = {}
        self._attached: dict[str, _Attachment] = {}
        self.platform: int | None = None
        self.disabled_self_pairs: frozenset[tuple[int, int]] = frozenset()
        self._checker_code: dict[str, CodeType] = {}  # make_checker's, by source
        try:
            self._load()
        except BaseException:
            self.close()
            raise

    @property
    def bullet(self) -> ModuleType:
        """The pybullet module; pass ``physicsClientId=world.client`` to every call."""
        return self._p

    # ------------------------------------------------------------------ loading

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
        self.robot_model = model = RobotModel.build(p, cid, rid, spec, self._error)
        self._arm = list(model.arm_joints)  # the hot path's argument, made once
        if spec.mobile_base is None:
            # A fixed base never moves: its contact with what it stands on is by design,
            # for the base link and every link fixed to it (a URDF whose root is an empty
            # "world" link carries its real base on a fixed joint). (Pair filters, not a
            # group change: Bullet keeps pairs found before a change.)
            for base_link in model.fixed_to_base():
                for body_id in self._body_names:
                    if body_id != rid:
                        for link in self._links(body_id):
                            p.setCollisionFilterPair(rid, body_id, base_link, link, 0,
                                                     physicsClientId=cid)
        base = spec.mobile_base
        if base is not None and base.shapes:
            self.platform = self._create_shapes(base.shapes, Pose(), f"{spec.name}_base")
            self._set_groups(self.platform, ROBOT_GROUP, _ALL)
            # The platform carries the arm: never a collision between the two bodies'
            # mounting links.
            for link in self._links(rid):
                p.setCollisionFilterPair(self.platform, rid, -1, link, 0, physicsClientId=cid)
        if spec.gripper is not None:
            self.set_gripper("open")
        self._robot_com_offset = self._com_offset[rid]
        # place_base's constant transforms as tuples (the mobile base's hot path)
        self._base_tuples = (spec.base.position, spec.base.quaternion)
        self._com_tuples = (self._robot_com_offset.position, self._robot_com_offset.quaternion)
        self._platform_tuples = None if self.platform is None else (
            self._com_offset[self.platform].position, self._com_offset[self.platform].quaternion)
        self.set_configuration(self.home)
        if self._factory.filter_self_collisions:
            self._filter_self_collisions()

    # The robot model's fields, under the names planning code has always used.

    @property
    def names(self) -> tuple[str, ...]:
        """Configuration names: ``base_x base_y base_yaw`` if mobile, then the joints."""
        return self.robot_model.names

    @property
    def lower(self) -> np.ndarray:
        """Lower limits over :attr:`names`."""
        return self.robot_model.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper limits over :attr:`names`."""
        return self.robot_model.upper

    @property
    def max_velocity(self) -> np.ndarray:
        """Velocity limits over :attr:`names`."""
        return self.robot_model.max_velocity

    @property
    def max_acceleration(self) -> np.ndarray:
        """Acceleration limits over :attr:`names`."""
        return self.robot_model.max_acceleration

    @property
    def home(self) -> np.ndarray:
        """The scene's home configuration."""
        return self.robot_model.home

    @property
    def arm_joint_indices(self) -> list[int]:
        """pybullet indices of the planned joints."""
        return list(self.robot_model.arm_joints)

    @property
    def gripper_joint_indices(self) -> list[int]:
        """pybullet indices of the gripper joints."""
        return list(self.robot_model.gripper_joints)

    @property
    def gripper_mimics(self) -> list[GripperMimic]:
        """Joints that follow the gripper joints."""
        return list(self.robot_model.gripper_mimics)

    @property
    def touch_links(self) -> list[int]:
        """Links that may touch a grasped object."""
        return list(self.robot_model.touch_links)

    @property
    def ee_link(self) -> int:
        """Link index of the planned end effector (the TCP link if there is one)."""
        return self.robot_model.ee_link

    @property
    def joint_index(self) -> dict[str, int]:
        """Joint name -> pybullet index, for every joint of the robot."""
        return dict(self.robot_model.joint_index)

    @property
    def link_index(self) -> dict[str, int]:
        """Link name -> pybullet index (base link -1), for every link of the robot."""
        return dict(self.robot_model.link_index)

    def _load_urdf(
        self, path: str, pose: Pose, line: int | None, name: str, scale: float, flags: int = 0
    ) -> int:
        p = self._p
        pos, orn = pose.as_lists()
        if path.lower().endswith(".sdf"):
            return self._load_sdf(path, pose, line, name, scale)
        if not self._factory.visual_shapes:
            flags |= p.URDF_IGNORE_VISUAL_SHAPES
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
        self.set_body_pose(body, pose)
        if base_mass(p, cid, body) > 0:
            com = pose @ self._com_offset[body]
            p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                               list(com.position), [0, 0, 0, 1], list(com.quaternion),
                               physicsClientId=cid)
        return body

    def _register(self, body: int, name: str) -> None:
        p, cid = self._p, self.client
        self._body_names[body] = name
        names = {-1: base_link_name(p, cid, body)}
        names.update({j.joint_index: j.link_name for j in joint_infos(p, cid, body)})
        self._link_names[body] = names
        # resetBasePositionAndOrientation places the base's inertial frame, the scene
        # gives link frames: remember the offset between the two.
        self._com_offset[body] = Pose(*base_inertial_frame(p, cid, body))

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
        if body.movable:
            built = self._factory.movable_body(self, body)
            if built is not None:
                self._register(built, body.label)
                self._set_groups(built, group, mask)
                return built
        if body.urdf is not None:
            bid = self._load_urdf(body.urdf, body.pose, body.line, body.label, body.scale)
        else:
            bid = self._create_shapes(body.shapes, body.pose, body.label)
        self._set_groups(bid, group, mask)
        return bid

    def _set_groups(self, body: int, group: int, mask: int) -> None:
        p, cid = self._p, self.client
        mask = self._factory.collision_mask(group, mask)
        for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
            p.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=cid)

    def _set_joints_by_name(self, body: int, names: Sequence[str], values: Sequence[float],
                            line: int | None) -> None:
        p, cid = self._p, self.client
        index = {j.name: j.joint_index for j in joint_infos(p, cid, body)}
        for n, v in zip(names, values, strict=True):
            if n not in index:
                raise self._error(f"robot has no joint {n!r}", line)
            p.resetJointState(body, index[n], v, physicsClientId=cid)

    def _self_contacts(self) -> set[tuple[int, int]]:
        p, cid, rid = self._p, self.client, self.robot_id
        p.performCollisionDetection(physicsClientId=cid)
        pairs = set()
        for c in contact_points(p, cid, bodyA=rid, bodyB=rid):
            if c.distance < 0:
                pairs.add((min(c.link_a, c.link_b), max(c.link_a, c.link_b)))
        return pairs

    def _filter_self_collisions(self) -> None:
        """Switch off robot link pairs that are adjacent, touch at home, or never touch."""
        p, cid, rid = self._p, self.client, self.robot_id
        n = p.getNumJoints(rid, physicsClientId=cid)
        has_geometry = {
            link: bool(p.getCollisionShapeData(rid, link, physicsClientId=cid))
            for link in range(-1, n)
        }
        parent = {j.joint_index: int(j.parent_index) for j in self.robot_model.joints}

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
            idx = self._arm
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

    def take_scene(self, scene: Scene) -> bool:
        """Become ``scene``'s world when ``scene`` is this world's scene with obstacles
        added and nothing else changed (an obstacle that was perceived): the new ones are
        loaded as loading ``scene`` would load them, so the world answers as a new one
        would, without loading the rest again. True if so; False (nothing changed) for any
        other change."""
        old = self.scene
        added = scene.obstacles[len(old.obstacles):]
        if scene.obstacles[:len(old.obstacles)] != old.obstacles or \
                replace(scene, obstacles=old.obstacles) != old:
            return False
        names = set(self._body_names.values())
        if any(body.label in names for body in added):
            return False
        p, cid, rid = self._p, self.client, self.robot_id
        for body in added:
            bid = self._add_body(body, OBSTACLE_GROUP, ROBOT_GROUP)
            if self.spec.mobile_base is None:  # as _load: what the base stands on
                for base_link in self.robot_model.fixed_to_base():
                    for link in self._links(bid):
                        p.setCollisionFilterPair(rid, bid, base_link, link, 0,
                                                 physicsClientId=cid)
            for held in self._attached.values():  # as _set_held_pairs: held, it collides
                for link in self._links(bid):
                    p.setCollisionFilterPair(held.body, bid, -1, link, 1, physicsClientId=cid)
        self.scene = scene
        return True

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
        return self.robot_model.group_indices(group, self.scene.path)

    def place_base(self, x: float, y: float, yaw: float) -> None:
        """Put the robot's base frame (and its platform) at (x, y, yaw) on the floor;
        the joints stay as they are."""
        p, cid = self._p, self.client
        # floor @ spec.base @ com offset (Pose.planar, composed left to right), as tuples
        floor_pos = (float(x), float(y), 0.0)
        floor_quat = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
        base_pos, base_quat = _compose(floor_pos, floor_quat, *self._base_tuples)
        com_pos, com_quat = _compose(base_pos, base_quat, *self._com_tuples)
        p.resetBasePositionAndOrientation(self.robot_id, com_pos, com_quat, physicsClientId=cid)
        if self._platform_tuples is not None:
            pc_pos, pc_quat = _compose(floor_pos, floor_quat, *self._platform_tuples)
            p.resetBasePositionAndOrientation(self.platform, pc_pos, pc_quat,
                                              physicsClientId=cid)

    def set_configuration(self, q: Floats) -> None:
        """Put the robot (base and planned joints) at configuration ``q``."""
        if len(q) != self.dof:
            raise ValueError(f"configuration needs {self.dof} values ({', '.join(self.names)}), "
                             f"got {len(q)}")
        values = [float(v) for v in q]
        if self.spec.mobile_base is not None:
            self.place_base(values[0], values[1], values[2])
            values = values[3:]
        self._p.resetJointStatesMultiDof(self.robot_id, self._arm,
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
        for j, v in zip(self.robot_model.gripper_joints, values, strict=True):
            self._p.resetJointState(self.robot_id, j, float(v), physicsClientId=self.client)
        for m in self.robot_model.gripper_mimics:
            self._p.resetJointState(self.robot_id, m.joint, m.value(values),
                                    physicsClientId=self.client)

    def within_limits(self, q: Floats, tolerance: float = 1e-9) -> bool:
        """Whether every value of ``q`` lies within its joint limits."""
        return self.robot_model.within_limits(q, tolerance)

    # ------------------------------------------------------------------ collision queries

    def make_checker(self, indices: Sequence[int]) -> Checker:
        """A fast ``values -> free?`` function over the configuration indices ``indices``
        (the other values stay as last set when it is made). Counts calls in
        :attr:`collision_checks`."""
        p, cid, rid = self._p, self.client, self.robot_id
        reset = p.resetJointStatesMultiDof
        nb = self.robot_model.base_dof
        idx = list(indices)
        arm = self._arm
        joint_ids = [arm[i - nb] for i in idx if i >= nb]
        base_slots = [i for i in idx if i < nb]
        namespace = {"world": self, "reset": reset, "detect": p.performCollisionDetection,
                     "contacts": p.getContactPoints, "limit": -self.margin, "cid": cid,
                     "rid": rid, "joint_ids": joint_ids, "attached": self._attached,
                     "update": self._update_attached, "place": self.place_base,
                     "distance": CONTACT_DISTANCE}
        # the end of every check: contacts deeper than the margin? (none at all: free)
        tail = ("    detect(physicsClientId=cid)\n"
                "    found = contacts(physicsClientId=cid)\n"
                "    return not found or all(c[distance] >= limit for c in found)\n")
        if not base_slots and idx == list(range(nb, self.dof)):
            # The arm alone, the hot path: its values straight into pybullet's nested list
            # (written out, no loop), nothing else moves.
            joints = "".join(f"[v[{i}]], " for i in range(len(idx)))
            code = ("def free(v):\n"
                    "    world.collision_checks += 1\n"
                    f"    reset(rid, joint_ids, [{joints}], physicsClientId=cid)\n"
                    "    if attached:\n"
                    "        update()\n" + tail)
        else:
            # Base values (and joints, for ``all``) of the group; joints outside it are put
            # where the configuration last set has them, once, not at every check.
            q = [float(v) for v in self._q]
            if nb < len(q):
                reset(rid, arm, [[v] for v in q[nb:]], physicsClientId=cid)
            namespace["q"] = q
            lines = ["def free(v):", "    world.collision_checks += 1"]
            lines += [f"    q[{i}] = v[{k}]" for k, i in enumerate(idx)]
            if base_slots:
                lines.append("    place(q[0], q[1], q[2])")
            if joint_ids:
                values = "".join(f"[q[{i}]], " for i in idx if i >= nb)
                lines.append(f"    reset(rid, joint_ids, [{values}], physicsClientId=cid)")
            lines.append("    update()")
            code = "\n".join(lines) + "\n" + tail
        compiled = self._checker_code.get(code)
        if compiled is None:  # compiling costs more than a plan's set-up: once per world
            compiled = self._checker_code[code] = compile(code, "<collision checker>", "exec")
        exec(compiled, namespace)
        return namespace["free"]

    def _contacts(self) -> list[Contact]:
        p, cid = self._p, self.client
        p.performCollisionDetection(physicsClientId=cid)
        out = []
        seen = set()
        for c in contact_points(p, cid):
            if c.distance >= -self.margin:
                continue
            key = (c.body_a, c.link_a, c.body_b, c.link_b)
            if key in seen:
                continue
            seen.add(key)
            out.append(Contact(
                self._body_names.get(c.body_a, str(c.body_a)),
                self.link_name(c.body_a, c.link_a),
                self._body_names.get(c.body_b, str(c.body_b)),
                self.link_name(c.body_b, c.link_b),
                float(c.distance) * -1.0,
            ))
        out.sort(key=lambda k: -k.depth)
        return out

    def link_name(self, body: int, link: int) -> str | None:
        """The name of ``link`` of ``body`` (None for a single-link body other than the
        robot; the index as text for a link the world does not know)."""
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

    def object_body(self, label: str) -> int:
        """pybullet body id of the movable object ``label`` (KeyError naming the known
        ones)."""
        if label not in self._objects:
            known = ", ".join(self._objects) or "none"
            raise KeyError(f"no movable object {label!r} (known: {known})")
        return self._objects[label]

    def body_pose(self, body: int) -> Pose:
        """World pose of a loaded body's scene frame (not its inertial frame)."""
        pos, orn = self._p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return Pose(pos, orn) @ self._com_offset[body].inverse()

    def set_body_pose(self, body: int, pose: Pose) -> None:
        """Teleport a loaded body's scene frame to ``pose``."""
        com = pose @ self._com_offset[body]
        self._p.resetBasePositionAndOrientation(body, com.position, com.quaternion,
                                                physicsClientId=self.client)

    def object_pose(self, label: str) -> Pose:
        """World pose of the movable object ``label`` (its scene frame)."""
        return self.body_pose(self.object_body(label))

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Move the object ``label`` to ``pose`` (detach it first if it is held)."""
        if label in self._attached:
            raise ValueError(f"object {label!r} is attached; detach it first")
        self.set_body_pose(self.object_body(label), pose)

    def end_effector_pose(self, q: Floats | None = None) -> Pose:
        """World pose of the end-effector link frame at ``q`` (or as currently set)."""
        if q is not None:
            self.set_configuration(q)
        return self.link_frame(self.robot_model.ee_link)

    def link_frame(self, link: int) -> Pose:
        """World pose of a robot link's frame (``-1``: the URDF's root link, which
        ``getLinkState`` does not answer for: a base-only robot's end effector)."""
        if link == -1:
            return self.body_pose(self.robot_id)
        s = link_state(self._p, self.client, self.robot_id, link)
        return Pose(s.frame_position, s.frame_orientation)

    def object_distance(self, label: str, limit: float = 1.0) -> float:
        """Closest distance (m) between the robot (its links and platform) and object
        ``label`` as currently placed; ``limit`` when farther than that."""
        body = self.object_body(label)
        p, cid = self._p, self.client
        gaps = [float(c.distance) for robot in (self.robot_id, self.platform)
                if robot is not None for c in closest_points(p, cid, robot, body, limit)]
        return min(gaps, default=limit)

    def attach(self, label: str, grasp: Pose | None = None) -> None:
        """Hold object ``label``: from now on it moves with the end effector and is checked
        as part of the robot (but not against the gripper links that touch it).

        ``grasp`` is the end-effector pose in the object frame (as in the scene's
        ``<grasp>``); ``None`` keeps the current relative pose.
        """
        body = self.object_body(label)
        if grasp is None:
            grasp = self.body_pose(body).inverse() @ self.end_effector_pose()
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
        for link in [*self.robot_model.touch_links, self.robot_model.ee_link]:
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
        link = self.robot_model.ee_link
        if link == -1:
            ee = self.link_frame(link)
            ee_pos, ee_quat = ee.position, ee.quaternion
        else:  # link_frame's answer without building a pose (the hot path)
            state = p.getLinkState(self.robot_id, link, computeForwardKinematics=True,
                                   physicsClientId=cid)
            ee_pos, ee_quat = state[4], state[5]
        for a in self._attached.values():
            # ee @ grasp_inverse @ com_offset, composed left to right
            held_pos, held_quat = _compose(ee_pos, ee_quat, *a.grasp_tuples)
            com_pos, com_quat = _compose(held_pos, held_quat, *a.com_tuples)
            p.resetBasePositionAndOrientation(a.body, com_pos, com_quat, physicsClientId=cid)

    # ------------------------------------------------------------------ bodies

    def body_names(self) -> dict[int, str]:
        """pybullet body id -> scene name (robot, obstacles, objects)."""
        return dict(self._body_names)

    def body_id(self, name: str) -> int:
        """pybullet body id of the body the scene calls ``name`` (the robot, an obstacle,
        an object, the platform ``<robot>_base``); KeyError if there is none."""
        for body, known in self._body_names.items():
            if known == name:
                return body
        raise KeyError(f"no body {name!r} (known: {', '.join(self._body_names.values())})")

    def add_box(self, name: str, size: Sequence[float], pose: Pose,
                rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> int:
        """A static box obstacle called ``name`` (full extents ``size``, centred at
        ``pose``), checked like the scene's obstacles; returns its body id."""
        if name in self._body_names.values():
            raise ValueError(f"there is already a body called {name!r}")
        shape = Shape("box", size=(float(size[0]), float(size[1]), float(size[2])),
                      rgba=(float(rgba[0]), float(rgba[1]), float(rgba[2]), float(rgba[3])))
        body = self._create_shapes((shape,), pose, name)
        self._set_groups(body, OBSTACLE_GROUP, ROBOT_GROUP)
        return body

    def remove_object(self, label: str) -> None:
        """Take the movable object ``label`` out of the world (detached first if held)."""
        body = self.object_body(label)
        if label in self._attached:
            self.detach(label)
        del self._objects[label]
        self._body_names.pop(body, None)
        self._link_names.pop(body, None)
        self._com_offset.pop(body, None)
        self._p.removeBody(body, physicsClientId=self.client)

    # ------------------------------------------------------------------ measuring bodies
    # What a simulation stepping this client (tampbt.robot.sim) asks of its bodies; a
    # planning world never steps, so there these answer for the state last set.

    @property
    def moving_joint_indices(self) -> list[int]:
        """The robot's revolute and prismatic joints (arm, fingers, mimics), in index
        order: what must be copied to pose another client's copy of the robot like it."""
        p = self._p
        return [j.joint_index for j in self.robot_model.joints
                if j.type in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)]

    def joint_positions(self, joints: Sequence[int]) -> list[float]:
        """Positions of the robot's ``joints`` (joint indices) as they stand."""
        return joint_positions(self._p, self.client, self.robot_id, joints)

    def joint_states(self, joints: Sequence[int]) -> list[JointState]:
        """States (position, velocity, ...) of the robot's ``joints`` as they stand."""
        return joint_states(self._p, self.client, self.robot_id, joints)

    def set_joint_positions(self, joints: Sequence[int], values: Sequence[float]) -> None:
        """Put the robot's ``joints`` (any of them, fingers too) at ``values``, at rest; the
        base, held objects and the configuration last set are not touched."""
        self._p.resetJointStatesMultiDof(self.robot_id, list(joints), [[q] for q in values],
                                         physicsClientId=self.client)

    def link_indices(self, body: int) -> range:
        """Link indices of ``body``: -1 (its base) and one per joint."""
        return self._links(body)

    def inertial_pose(self, body: int, link: int = -1) -> Pose:
        """World pose of the inertial frame (centre of mass) of a body's base (``link``
        -1) or of one of the robot's links (``body`` the robot)."""
        if link == -1:
            return Pose(*self._p.getBasePositionAndOrientation(body,
                                                               physicsClientId=self.client))
        s = link_state(self._p, self.client, body, link)
        return Pose(s.com_position, s.com_orientation)

    def contact_points(self, body: int) -> list[ContactPoint]:
        """The contacts ``body`` (as body A) has, from the last collision detection (a
        physics step)."""
        return contact_points(self._p, self.client, bodyA=body)

    def closest_points(self, body_a: int, body_b: int, distance: float,
                       link_a: int | None = None) -> list[ContactPoint]:
        """Points of ``body_a`` (only its link ``link_a`` if given) within ``distance`` of
        ``body_b``, as placed now (negative distances: penetrations)."""
        if link_a is None:
            return closest_points(self._p, self.client, body_a, body_b, distance)
        return closest_points(self._p, self.client, body_a, body_b, distance,
                              linkIndexA=link_a)

    def set_collision_pair(self, body_a: int, body_b: int, link_a: int, link_b: int,
                           enabled: bool) -> None:
        """Let a link of ``body_a`` and one of ``body_b`` collide (``enabled``) or not."""
        self._p.setCollisionFilterPair(body_a, body_b, link_a, link_b, int(enabled),
                                       physicsClientId=self.client)

    def stop_body(self, body: int) -> None:
        """Set ``body``'s base velocity (linear and angular) to zero."""
        self._p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)


__all__ = ["BASE_JOINTS", "COLLISION_ONLY", "PLANNING", "BodyFactory", "Checker",
           "CollisionWorld", "Contact", "GripperMimic", "urdf_mimics"]
