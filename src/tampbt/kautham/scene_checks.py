"""The imported scene loaded in the collision world, to check and complete it: objects
Kautham leaves in the air lowered onto their support, the configured grasps checked
(collisions, a grasp that does not meet its object), where each object is held and so where
each place puts it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.geometry.pose import Pose
from tampbt.kautham.ik_entries import pose_region_boxes
from tampbt.kautham.import_state import Configured, GraspConf, Importer, Placed, Regions
from tampbt.kautham.tampconfig import ActionEntry, Defect

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld

# A pick whose hand (or base-only robot) is farther than this from the object at the
# grasp configuration does not meet it: a defect of the original configuration.
MEET_M = 0.3
# An object this far into what is under it is taken as standing on it (raised onto it).
SINK_M = 0.005


def measure(imp: Importer, out: Path, grasp_qs: Sequence[GraspConf], regions: Regions,
            base_only: bool, lowered: dict[str, float], fixed: bool = False) -> float:
    """Load the scene written so far and, at each configured grasp: report collisions (other
    than with the object taken) and a grasp that does not meet its object; find where each
    object is held (the hand in its frame) and so where each place puts it. A place of an
    object lowered onto its support (``lowered``: label -> metres) raises the hand by as
    much with a prismatic joint that lifts it straight up (TIAGo's torso), so that the
    object is released where ktmpb releases it. A ``fixed`` arm's configured pick of a
    lowered object was recorded for the object where Kautham has it: the pick says so
    (``planned_for``), and planning carries its configurations down to the object by IK
    (as after a nudge) instead of pressing the hand into the support; the grasp is
    measured there. Returns the attach gripper's reach: the largest gap at a grasp that
    meets its object, plus 2 cm."""
    from tampbt.geometry.scene import read_scene
    from tampbt.geometry.world import CollisionWorld

    cfg, report = imp.loaded.config, imp.report
    scene = read_scene(out / "scene.xml")
    gaps: list[float] = []
    held: dict[str, Pose] = {}
    with CollisionWorld(scene) as world:
        if fixed:
            _check_base(imp, world)
        for entry, configured, q in grasp_qs:
            obj = cfg.object_named(entry.role("object"))
            if obj is None or len(q) != world.dof:
                continue
            label = obj.kthname
            if entry.kind != "Pick":
                continue
            resting = world.object_pose(label)
            drop = lowered.get(label, 0.0)
            if fixed and drop > 0.0:
                recorded = Pose.of((resting.position[0], resting.position[1],
                                    resting.position[2] + drop), resting.quaternion)
                configured.planned_for = recorded
                world.set_object_pose(label, recorded)
                report.map(f"{configured.action}: configured for {label} {drop * 100:.1f} cm "
                           "higher than it rests (Kautham has no gravity): its "
                           "configurations are carried down to it by IK when planned")
            world.set_configuration(q)
            _report_collisions(imp, world, q, label, configured, entry)
            gap = world.object_distance(label, limit=2.0)
            if gap > MEET_M:
                report.defect(Defect(cfg.file, entry.grasps[0].line if entry.grasps else
                                     entry.line,
                                     f"{configured.action}: the grasp does not meet {label}: "
                                     f"the robot is {gap:.3f} m from it at the grasp "
                                     "configuration"))
                continue
            gaps.append(gap)
            held.setdefault(entry.role("object"),
                            world.object_pose(label).inverse() @ world.end_effector_pose())
            world.set_object_pose(label, resting)
        for entry, configured, q in grasp_qs:
            obj = cfg.object_named(entry.role("object"))
            grasp = held.get(entry.role("object"))
            if entry.kind != "Place" or grasp is None or obj is None or len(q) != world.dof:
                continue
            drop = lowered.get(obj.kthname, 0.0)
            if drop > 0.0 and not base_only:
                q = _raise_hand(imp, world, q, drop, configured)
            world.set_configuration(q)
            world.set_object_pose(obj.kthname, world.end_effector_pose(q) @ grasp.inverse())
            _report_collisions(imp, world, q, obj.kthname, configured, entry)
            put = world.end_effector_pose(q) @ grasp.inverse()
            regions.objects.setdefault(entry.role("region"), []).append(put.position)
        pose_region_boxes(world, regions)
    if base_only and gaps:
        reach = min(1.0, max(gaps) + 0.02)
        report.map(f"attach gripper reach {reach:.3f} m: the largest gap between the robot and "
                   f"an object at a configured grasp is {max(gaps):.3f} m")
        return reach
    return 0.05


# A fixed base this far inside another body is not standing on it.
INSIDE_M = 0.01


def _check_base(imp: Importer, world: CollisionWorld) -> None:
    """InputError, naming both, when a fixed robot's base (its root link and the links
    fixed to it) is more than :data:`INSIDE_M` inside another body at its Home: the
    scene lets a base touch what it stands on, so nothing else would say so."""
    from tampbt.errors import InputError

    p, cid, rid = world.bullet, world.client, world.robot_id
    for body, name in world.body_names().items():
        if body == rid:
            continue
        for link in world.robot_model.fixed_to_base():
            points = p.getClosestPoints(rid, body, 0.0, linkIndexA=link, physicsClientId=cid)
            depth = -min((c[8] for c in points), default=0.0)
            if depth > INSIDE_M:
                problem, robot = imp.loaded.problem, imp.loaded.robot_body
                link_name = world.link_name(rid, link) or imp.loaded.robot.base_link
                raise InputError(
                    f"the robot's base link {link_name!r} is {depth * 100:.1f} cm inside "
                    f"{name!r} at the robot's Home", file=problem.file, line=robot.line,
                    hint="move the robot's <Home> (or the obstacle) so that the base stands "
                    "on what is under it, not in it")


def _report_collisions(imp: Importer, world: CollisionWorld, q: Sequence[float], label: str,
                       configured: Configured, entry: ActionEntry) -> None:
    hits = [c for c in world.collisions(q) if label not in (c.body_a, c.body_b)]
    if hits:
        more = f" and {len(hits) - 1} more" if len(hits) > 1 else ""
        imp.report.warn(f"{configured.action} (tampconfig line {entry.line}): the configured "
                        f"configuration is in collision: {hits[0]}{more}")


def _raise_hand(imp: Importer, world: CollisionWorld, q: Sequence[float], drop: float,
                configured: Configured) -> tuple[float, ...]:
    """``q`` with the hand ``drop`` metres higher by a prismatic joint that moves it straight
    up, written into ``configured.configuration``; ``q`` unchanged (and said) without one."""
    nb = 3
    base = world.end_effector_pose(q).position
    for i in range(nb, world.dof):
        trial = list(q)
        trial[i] += drop
        moved = world.end_effector_pose(trial).position
        shift = [m - b for m, b in zip(moved, base, strict=True)]
        if abs(shift[2] - drop) < 1e-4 and abs(shift[0]) + abs(shift[1]) < 1e-4 \
                and world.within_limits(trial):
            assert configured.configuration is not None
            values = list(configured.configuration)
            values[i - nb] += drop
            configured.configuration = tuple(values)
            imp.report.map(f"{configured.action}: {world.names[i]} {drop * 100:.1f} cm higher "
                           "than configured: the object rests that much lower than in the "
                           "Kautham scene, and is released where ktmpb releases it")
            return tuple(trial)
    imp.report.warn(f"{configured.action}: the object rests {drop * 100:.1f} cm lower than in "
                    "the Kautham scene and no joint lifts the hand straight up: it is released "
                    "that much lower")
    return tuple(q)


def settle(imp: Importer, out: Path, placed: list[Placed]) -> dict[str, float]:
    """Lower each object that floats above what is under it onto it (Kautham has no
    gravity; the simulation has), and say so in the report. Returns label -> metres."""
    from tampbt.geometry.bullet import pybullet
    from tampbt.geometry.scene import read_scene
    from tampbt.geometry.world import CollisionWorld

    p = pybullet()
    lowered: dict[str, float] = {}
    with CollisionWorld(read_scene(out / "scene.xml")) as world:
        ids = {name: body for body, name in world.body_names().items()}
        skip = {world.robot_id, *([world.platform] if world.platform is not None else [])}
        for item in placed:
            body = ids.get(item.name)
            if not item.movable or body is None:
                continue
            low, high = p.getAABB(body, physicsClientId=world.client)
            # the rays start a little inside the object: one that sinks a millimetre into
            # its support (the TX90's can in the transparent table) still finds it
            start = low[2] + min(SINK_M, 0.25 * (high[2] - low[2]))
            starts, ends = [], []
            for fx, fy in ((0.5, 0.5), (0.25, 0.25), (0.25, 0.75), (0.75, 0.25), (0.75, 0.75)):
                x = low[0] + fx * (high[0] - low[0])
                y = low[1] + fy * (high[1] - low[1])
                starts.append((x, y, start))
                ends.append((x, y, low[2] - 5.0))
            hits = [h for h in p.rayTestBatch(starts, ends, physicsClientId=world.client)
                    if h[0] >= 0 and h[0] != body and h[0] not in skip]
            if not hits:
                imp.report.warn(f"object {item.name!r} has nothing under it")
                continue
            # the gap to the supports found: their closest distance to the object, which
            # (unlike the box, enlarged by Bullet's margin) is between the shapes themselves
            gap = min(min((c[8] for c in p.getClosestPoints(
                body, support, 5.0, physicsClientId=world.client)), default=5.0)
                for support in {h[0] for h in hits})
            if -SINK_M < gap < -1e-4:
                x, y, z = item.pose.position
                item.pose = Pose.of((x, y, z - gap), item.pose.quaternion)
                imp.report.map(f"object {item.name!r}: {-gap * 1000:.1f} mm into its support in "
                               "the Kautham scene; raised onto it")
            if gap > 0.002:
                x, y, z = item.pose.position
                item.pose = Pose.of((x, y, z - gap), item.pose.quaternion)
                imp.report.map(f"object {item.name!r}: {gap * 100:.1f} cm above its support in "
                               f"the Kautham scene (no gravity there); lowered onto it")
                lowered[item.name] = gap
    return lowered
