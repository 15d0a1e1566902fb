"""A tampconfig's Pick and Place entries given as IK targets (no ``<Graspcontrols>``):
ktmpb computes their configurations by IK, and so do tampbt's pick and place kinds. A
Pick's ``<Grasptransf>`` become the object's grasps, a Place's ``<Poseregion>`` (or
``<Pose>``) its place region."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from tampbt.geometry.pose import Pose
from tampbt.kautham.import_state import Importer, Placed, Regions
from tampbt.kautham.tampconfig import ActionEntry, Defect

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld


def ik_entry(imp: Importer, entry: ActionEntry, action: str, placed: list[Placed],
             regions: Regions) -> None:
    """A Pick or Place without <Graspcontrols>: ktmpb computes its configuration by IK, and
    so does tampbt's pick or place kind. A Pick's <Grasptransf> become the object's grasps
    (the hand in the object frame, tried in order); a Place's <Poseregion> is its region."""
    cfg, report, unit = imp.loaded.config, imp.report, imp.unit
    obj = cfg.object_named(entry.role("object"))
    body = next((p for p in placed if obj is not None and p.name == obj.kthname), None)
    where = f"{cfg.file.name}:{entry.line}"
    if obj is None or body is None:
        report.drop(f"{where}: {action}: its object is not in <Initial>: not mapped")
        return
    if entry.kind == "Pick":
        if not entry.grasp_transforms:
            report.drop(f"{where}: {action} has neither <Graspcontrols> nor <Grasptransf>")
            return
        for g in entry.grasp_transforms:
            v = g.values
            name = g.name or f"grasp{len(body.grasps) + 1}"
            if name not in [n for n, _ in body.grasps]:
                body.grasps.append((name, Pose.of([x * unit for x in v[:3]], v[3:7])))
                report.map(f"{cfg.file.name}:{g.line}: <Grasptransf grasp={name!r}> -> grasp "
                           f"{name!r} of {body.name!r} (planned by IK)")
        if entry.pose is not None:
            pose = Pose.of(entry.pose[:3], entry.pose[3:7])
            angle = pose.angle_distance(obj.start.pose())
            if angle > 1e-3:
                report.defect(Defect(cfg.file, entry.line, f"{action}: <Pose> orientation "
                                     f"{' '.join(f'{x:g}' for x in entry.pose[3:7])} (qx qy qz "
                                     f"qw, as ktmpb reads it) is {math.degrees(angle):.0f} deg "
                                     f"from the <Initial> one (line {obj.line}, axis-angle); "
                                     "the grasps are taken in the <Initial> object frame"))
        return
    if entry.pose_region is not None and len(entry.pose_region) >= 5:
        x0, x1, y0, y1 = (v * unit for v in entry.pose_region[:4])
        regions.pose_regions[entry.role("region")] = (min(x0, x1), max(x0, x1), min(y0, y1),
                                                      max(y0, y1), body.name)
        report.map(f"{where}: {action}: <Poseregion> -> the region {entry.role('region')!r} "
                   "(its spots planned by IK; its orientation is not used)")
    elif entry.pose is not None:
        x, y = entry.pose[0] * unit, entry.pose[1] * unit
        regions.pose_regions[entry.role("region")] = (x - 0.02, x + 0.02, y - 0.02, y + 0.02,
                                                      body.name)
        report.map(f"{where}: {action}: <Pose> -> a 4 cm region {entry.role('region')!r} "
                   "around it (planned by IK)")
    else:
        report.drop(f"{where}: {action} has neither <Graspcontrols> nor <Pose>/<Poseregion>")


def pose_region_boxes(world: CollisionWorld, regions: Regions) -> None:
    """Each <Poseregion> as a region box at the height the object's origin has when it
    stands on what is under the region's centre."""
    from tampbt.geometry.bullet import pybullet

    p = pybullet()
    ids = {name: body for body, name in world.body_names().items()}
    for location, (x0, x1, y0, y1, label) in regions.pose_regions.items():
        body = ids.get(label)
        if body is None:
            continue
        low, _high = p.getAABB(body, physicsClientId=world.client)
        above = world.object_pose(label).position[2] - low[2]
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        hits = [h for h in p.rayTestBatch([(cx, cy, 10.0)], [(cx, cy, -10.0)],
                                          physicsClientId=world.client)
                if h[0] >= 0 and h[0] not in (body, world.robot_id)]
        support = max((h[3][2] for h in hits), default=0.0)
        # tampbt's place puts a URDF object's origin on the region's bottom face
        regions.boxes[location] = ([cx, cy, support + above + 0.02],
                                   [max(x1 - x0, 0.04), max(y1 - y0, 0.04), 0.04])
