"""Kind ``place``: put the held object down in a region.

Roles: ``object``, ``region`` (required), ``robot``. Attributes: ``placements`` (free spots
of the region that get IK and motion tries), ``lift`` (m). Motions: transport (-> above
the spot), lower, open gripper, lift, retreat (arm home). Template ``place.xml``.
Geometric tests: ``object-in-region`` (object, region), also the run-time condition
``ObjectInRegion`` (:func:`object_in_region`); ``object-clear`` (object: nothing rests in
a region on top of it, :func:`object_clear`). docs/tamp.md, "Placements", says how spots
are found and ordered. A base-only robot (no arm) drives the held object to a spot and
detaches it (:mod:`tampbt.tamp.kinds.base_only`).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import Pose, wrap_angle
from tampbt.geometry.regions import region_at, scene_region, supports
from tampbt.tamp.kinds import base_only
from tampbt.tamp.kinds.base import (
    ActionInfeasible,
    Kind,
    MotionState,
    MotionTools,
    PredicateTestSpec,
    Search,
)
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.scene import Region, Scene
    from tampbt.geometry.world import CollisionWorld
    from tampbt.tamp.config import ActionGeometry, ObjectBinding
    from tampbt.tamp.problem import GeometricState, TampProblem
    from tampbt.tamp.solution import ActionSolution
    from tampbt.xmlfile import ElementReader, XmlNode

PLACE_CLEARANCE = 0.008
"""An object is released this far (m) above its support: a grasp that sits a few mm lower
than perceived must not press the object into the table (the arm would never settle)."""

REGION_TOLERANCE = 0.01
"""How far (m) outside its region's box an object still counts as in it."""


# ---------------------------------------------------------------------- geometric tests
def object_in_region(region: Region, pose: Pose | None, in_hand: bool) -> bool:
    """The object rests in ``region``: its origin inside the box (1 cm tolerance), and
    it is not in the hand."""
    return pose is not None and not in_hand and region.contains(pose.position,
                                                                 REGION_TOLERANCE)


def _in_region(problem: TampProblem, b: Mapping[str, ObjectBinding], roles: Mapping[str, str],
               g: GeometricState) -> bool:
    label = b["object"].scene
    return object_in_region(scene_region(problem.scene, b["region"].scene, g.object_poses),
                            g.object_poses.get(label), g.held == label)


def object_clear(scene: Scene, label: str, poses: Mapping[str, Pose],
                 held: str | None) -> bool:
    """Nothing rests on the object: no other object that is not in the hand has its origin
    in a region ``on`` it (1 cm tolerance, the regions placed where the object is), and it
    is not in the hand itself. An object without such regions is clear unless held."""
    if held == label:
        return False
    tops = [region_at(r, poses) for r in scene.regions if r.on == label]
    return not any(top.contains(pose.position, REGION_TOLERANCE) for top in tops
                   for other, pose in poses.items() if other not in (label, held))


def _clear(problem: TampProblem, b: Mapping[str, ObjectBinding], roles: Mapping[str, str],
           g: GeometricState) -> bool:
    return object_clear(problem.scene, b["object"].scene, g.object_poses, g.held)


@dataclass(frozen=True)
class PlaceSettings:
    """A place's attributes in tamp.xml: ``placements`` (free spots of the region tried)
    and ``lift`` (m: the pose above each spot the object is lowered from)."""

    placements: int = 12
    lift: float = 0.08


def settings(geometry: ActionGeometry) -> PlaceSettings:
    """The place attributes of ``geometry`` (the defaults where it has none)."""
    s = geometry.settings
    return s if isinstance(s, PlaceSettings) else PlaceSettings()


def _parse(r: ElementReader, node: XmlNode) -> PlaceSettings:
    return PlaceSettings(
        placements=int(r.number(node, "placements", 12, lambda v: 1 <= v <= 1000,
                                "between 1 and 1000")),
        lift=r.number(node, "lift", 0.08, lambda v: 0 <= v <= 0.5, "in [0, 0.5] m"))


# ---------------------------------------------------------------------- footprints
def footprint(problem: TampProblem, label: str) -> tuple[float, float]:
    """(half extent, radius) of an object's footprint on a surface."""
    body = problem.scene.object(label)
    if not body.shapes:
        return 0.05, 0.05
    hx, hy, _ = body.shapes[0].half_extents()
    return max(hx, hy), math.hypot(hx, hy)


def neighbours(problem: TampProblem, label: str, poses: Mapping[str, Pose]
               ) -> list[tuple[str, tuple[float, float, float], float]]:
    """The other objects: label, position and footprint radius."""
    return [(other, pose.position, footprint(problem, other)[1])
            for other, pose in sorted(poses.items()) if other != label]


def arm_base(world: CollisionWorld, q: np.ndarray) -> tuple[float, float, float]:
    """Where the arm is mounted with the robot at ``q``."""
    spec = world.spec
    mount = spec.base if spec.mobile_base is None else (
        Pose.planar(float(q[0]), float(q[1]), float(q[2])) @ spec.base)
    return mount.position


def keep_upright(current: Pose, yaw: float) -> tuple[float, float, float, float]:
    """The object's orientation rotated to ``yaw`` about the vertical, tilt kept."""
    delta = yaw - current.yaw()
    turn = Pose.planar(0.0, 0.0, delta)
    return (turn @ Pose((0, 0, 0), current.quaternion)).quaternion


# ---------------------------------------------------------------------- motions
def plan(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
         geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """Free spots of the region first (cheap), then IK and motions for the chosen ones."""
    if tools.world.spec.base_only:  # no arm: drive the held object there and detach it
        return base_only.place(tools, index, action, roles, geometry, g)
    label = tools.problem.scene_label(roles["object"])
    if g.held != label or g.grasp is None:
        raise ActionInfeasible(action, f"the gripper does not hold {label}")
    # a region on an object (a tower's next level) is where that object is now
    region = scene_region(tools.problem.scene, tools.problem.scene_label(roles["region"]),
                          g.poses)
    search = tools.search()
    search.noun = "spot"
    placing = _Placing(tools, index, action, geometry, g, label, region, search, g.q.copy())
    tools.world.set_configuration(placing.start_q)
    held_yaw = tools.world.object_pose(label).yaw()
    spots = placing.spots()
    chosen = spots.chosen(settings(geometry).placements)
    if not chosen:
        blockers = ", ".join(spots.blockers) or "nothing"
        raise ActionInfeasible(
            action, f"no free spot for {label} in {region.name}: all {spots.total} spots "
            f"of the region overlap another object ({blockers}) with the fingers' "
            f"{FINGER_CLEARANCE * 100:.1f} cm clearance; no IK was tried (the region is "
            "full: free it, or place in a larger region)")
    for number, position in enumerate(chosen, start=1):
        if search.expired():
            break
        search.tried += 1
        for turn in _TURNS:
            if search.expired():
                break
            solution = placing.at(number, position, wrap_angle(held_yaw + turn))
            if solution is not None:
                return solution
    raise placing.infeasible(chosen, spots)


_TURNS = (0.0, math.pi / 2, -math.pi / 2, math.pi)
"""The yaws tried at each spot, turns from the held object's own yaw: that one first (the
wrist need not turn: a mobile robot facing the other way still places it naturally), then
a quarter or half turn: the wrist's range decides which one is reachable there."""


@dataclass
class _Placing:
    """One place action's tries (:func:`plan`): what every spot and yaw is tried with,
    and where the tries failed."""

    tools: MotionTools
    index: int
    action: GroundAction
    geometry: ActionGeometry
    g: MotionState
    label: str
    region: Region
    search: Search
    start_q: np.ndarray
    stages: Counter[str] = field(default_factory=Counter)  # failed tries by stage

    def spots(self) -> Spots:
        """The region's free spots for the held object, with the robot at the start."""
        tools, label, poses = self.tools, self.label, self.g.poses
        body = tools.problem.scene.object(label)
        rest_height = min(s.half_extents()[2] - s.pose.position[2] for s in body.shapes) \
            if body.shapes else 0.0
        below = supports(tools.problem.scene, self.region, poses)  # under it, not beside it
        others = [n for n in neighbours(tools.problem, label, poses) if n[0] not in below]
        return free_spots(self.region, footprint(tools.problem, label), others,
                          rest_height + PLACE_CLEARANCE, arm_base(tools.world, self.start_q))

    def at(self, number: int, position: tuple[float, float, float],
           yaw: float) -> ActionSolution | None:
        """The place at spot ``number`` (``position``) with the object turned to ``yaw``:
        transport, lower, release, lift, retreat; None (the failure counted, the object
        back in the hand) when an IK or a motion fails."""
        from tampbt.tamp.solution import ActionSolution, Motion

        tools, action, label, g, start_q = (self.tools, self.action, self.label, self.g,
                                            self.start_q)
        assert g.grasp is not None  # plan() checked the hand holds the object
        # upright as it rests in the scene (its in-hand pose may be tilted by an arm
        # stopped mid-motion), turned to the candidate yaw
        placement = Pose(position, keep_upright(tools.problem.scene.object(label).pose, yaw))
        target = placement @ g.grasp
        above = Pose((0, 0, settings(self.geometry).lift), (0, 0, 0, 1)) @ target
        q_place = start_q
        stage = "placement"
        try:
            tools.world.set_configuration(start_q)
            q_place = tools.ik(action, target, start_q, "placement")
            stage = "above"
            q_above = tools.ik(action, above, q_place, "above placement")
            stage = "motion"
            transport = tools.connect(action, "transport", start_q, q_above)
            lower = tools.connect(action, "lower", q_above, q_place)
            tools.world.set_configuration(q_place)
            tools.world.detach(label)
            lift = tools.connect(action, "lift", q_place, q_above)
            home = q_above.copy()
            arm = tools.world.group_indices("arm")
            home[arm] = tools.home[arm]
            retreat = tools.connect(action, "retreat", q_above, home)
        except ActionInfeasible as error:
            if label not in tools.world.attached:
                tools.world.set_configuration(q_place)
                tools.world.attach(label, g.grasp)
            self.search.fail(error, f"spot {number} ({position[0]:.3f}, {position[1]:.3f}) "
                                    f"yaw {math.degrees(yaw):.0f} deg")
            self.stages[stage] += 1
            return None
        placed = tools.world.object_pose(label)
        g.poses[label], g.held, g.grasp, g.q = placed, None, None, home
        tools.world.set_configuration(home)
        return ActionSolution(
            index=self.index, action=action, kind="place", object=label,
            releases=label, releases_into=self.region.name, region=self.region.name,
            grasp=None, grasp_pose=None, nominal_pose=placed,
            motions=(transport, lower, Motion("open", "gripper", None), lift, retreat))

    def infeasible(self, chosen: list[tuple[float, float, float]],
                   spots: Spots) -> ActionInfeasible:
        """Why no spot worked, with what to change (from where the tries failed)."""
        search, stages, place = self.search, self.stages, settings(self.geometry)
        hints = []
        if stages and stages["above"] == sum(stages.values()):
            hints.append(f"lower lift= (now {place.lift:g} m): the pose above each spot "
                         "was out of reach")
        elif stages and search.failures["unreachable"] == stages["placement"] == sum(
                stages.values()):
            hints.append("the arm reached none of the spots tried: place where it reaches "
                         "(a nearer region, or a base region nearer for a mobile robot)")
        if search.tried < len(chosen):
            hints.append(f"raise budget= (now {search.budget_s:g} s) to try all "
                         f"{len(chosen)} chosen spots")
        elif len(chosen) < len(spots.free):
            hints.append(f"raise placements= (now {place.placements}) to try more of the "
                         f"{len(spots.free)} free spots")
        if not hints:
            hints.append("every free spot was tried: place where the arm reaches, or free "
                         "the region")
        change = "; or ".join(hints)
        return ActionInfeasible(
            self.action, f"no feasible placement of {self.label} in {self.region.name}: "
            f"{search.tried} of {len(chosen)} chosen spots tried in {search.elapsed():.1f} s "
            f"({len(spots.free)} of the region's {spots.total} spots are free; "
            f"{search.counts()}); last: {search.last}; change: {change} on "
            f"{self.tools.where(self.geometry)}")


FINGER_CLEARANCE = 0.035
"""Gap kept between footprints for the open fingers (m); the collision check has the
final word, this only keeps hopeless spots from reaching IK."""

EDGE_MARGIN = FINGER_CLEARANCE / 2
"""Gap (m) preferred between an object's footprint and its region's border."""

SPOT_SPACING = 0.01
"""Finest spacing (m) of the grid of spots over a region; coarser for large regions."""

MAX_SPOTS = 4000
"""At most this many grid spots over one region (the grid coarsens to fit)."""


@dataclass(frozen=True)
class Spots:
    """The free spots of a region for one object, best first (see :func:`free_spots`)."""

    free: tuple[tuple[float, float, float], ...]
    spread: float
    total: int
    blockers: tuple[str, ...]

    def chosen(self, count: int) -> list[tuple[float, float, float]]:
        """Up to ``count`` spots, best first, at least ``spread`` apart where possible: the
        spots that get IK and motion tries (neighbours 1 cm apart tend to fail alike)."""
        picked: list[tuple[float, float, float]] = []
        rest = []
        for spot in self.free:
            if len(picked) == count:
                break
            if all(math.dist(spot[:2], other[:2]) >= self.spread for other in picked):
                picked.append(spot)
            else:
                rest.append(spot)
        return picked + rest[:count - len(picked)]


def free_spots(region: Region, footprint: tuple[float, float],
               others: list[tuple[str, tuple[float, float, float], float]],
               height: float, arm_base: tuple[float, float, float]) -> Spots:
    """Where an object of ``footprint`` (half extent, radius) can rest in ``region``.

    A grid over the region's box, inset by the object's half extent (square to the
    region it stands wholly inside), at ``height`` above the region's bottom; a spot is
    free when no other object (label, position, footprint radius) stands within the two
    footprints plus :data:`FINGER_CLEARANCE` at about the same height (the cheap test,
    before any IK).
    Free spots are ordered nearest the arm's base first (reach; a spot hugging the
    region's border, often a wall or an edge, counts as farther), the roomier first among
    equals (clearance). Deterministic: no sampling.
    """
    half, radius = footprint
    sx = max(0.0, region.size[0] / 2 - half)
    sy = max(0.0, region.size[1] / 2 - half)
    spacing = max(SPOT_SPACING, radius / 2)
    cells = (2 * sx / spacing + 1) * (2 * sy / spacing + 1)
    if cells > MAX_SPOTS:
        spacing *= math.sqrt(cells / MAX_SPOTS)
    # ceil: the grid is never coarser than the spacing
    xs = np.linspace(-sx, sx, math.ceil(2 * sx / spacing - 1e-9) + 1)
    ys = np.linspace(-sy, sy, math.ceil(2 * sy / spacing - 1e-9) + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    local = np.stack([gx.ravel(), gy.ravel(),
                      np.full(gx.size, -region.size[2] / 2 + height)], axis=1)
    rotation = region.pose.matrix()[:3, :3]
    world = local @ rotation.T + np.asarray(region.pose.position)
    clearance = np.full(len(world), np.inf)
    blockers = []
    for label, position, other_radius in others:
        if abs(position[2] - float(world[0, 2])) >= 0.1:
            continue  # on another level (a shelf above): not in the way
        gap = np.hypot(world[:, 0] - position[0], world[:, 1] - position[1]) - (
            radius + other_radius + FINGER_CLEARANCE)
        if np.any(gap < 0):
            blockers.append(label)
        clearance = np.minimum(clearance, gap)
    free = clearance >= 0
    reach = np.linalg.norm(world - np.asarray(arm_base), axis=1)
    # a region's border is often a wall or an edge (a shelf's post, a counter's edge): a
    # spot within EDGE_MARGIN of it counts as twice that much farther away
    border = np.minimum(sx - np.abs(local[:, 0]), sy - np.abs(local[:, 1]))
    reach = reach + 2.0 * np.maximum(0.0, EDGE_MARGIN - border)
    # reach in mm decides, clearance (capped: beyond 3 cm all spots are roomy) breaks ties
    order = np.lexsort((-np.minimum(clearance, 0.03), np.round(reach * 1000)))
    spots = tuple((float(world[i, 0]), float(world[i, 1]), float(world[i, 2]))
                  for i in order if free[i])
    return Spots(spots, radius, len(world), tuple(blockers))


KIND = Kind(
    name="place", required=("object", "region"), optional=("robot",),
    attributes=("placements", "lift"), parse=_parse, plan=plan, template="place.xml",
    releases=True,
    tests=(PredicateTestSpec("object-in-region", ("object", "region"), _in_region,
                             "the object's origin is inside the region box (1 cm "
                             "tolerance) and it is not held"),
           PredicateTestSpec("object-clear", ("object",), _clear,
                             "no other object rests in a region on top of it (its "
                             "origin inside, 1 cm tolerance), and it is not held")),
    doc="transport, lower, open, lift, retreat")
