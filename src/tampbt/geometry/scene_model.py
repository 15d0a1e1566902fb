"""The scene's values: robots, obstacles, movable objects, regions, planner settings,
queries, and the limits every value is checked against. Plain frozen dataclasses; nothing
here touches pybullet or OMPL. :mod:`tampbt.geometry.scene_reader` reads them from a scene
file; :mod:`tampbt.geometry.scene` exports both.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from tampbt.geometry.pose import Pose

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


UPRIGHT_TOLERANCE_DEG = 10.0
"""How far (degrees) an object may be tilted from its start orientation when the goal is
verified, unless its ``<object upright_tolerance=...>`` says otherwise (docs/scene.md)."""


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
    # degrees an object may tilt at the goal check; None: it may lie any way
    upright_tolerance: float | None = UPRIGHT_TOLERANCE_DEG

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
