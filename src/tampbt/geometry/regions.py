"""Regions where they are now: a region declared ``on`` an object follows that object.

A ``<region on="block_a" xyz="0 0 0.05" quat=".." size=".."/>`` is given in the object's
*upright frame*: the object's origin, turned by the object's yaw about the world's vertical
(its roll and pitch are ignored, so the region stays level even when the object tilts).
The region's pose is that frame composed with the region's own ``xyz``/``quat``. Every
stage asks :func:`region_at` (or :func:`scene_region`) with the object poses it knows:
the planner with its motion or geometric state, the run-time conditions, lookahead and
perturbations with what perception sees, so a nudged block carries its region along.
Regions without ``on`` are fixed and come back as they are.

Regions are also the supports objects rest on (a region's bottom is a surface):
:func:`support_z` finds the surface under a position, and :func:`snap_resting` is the
perception filter that puts objects seen (with noise) resting on a surface exactly on it
(docs/execution.md, "Perception noise and the resting filter").
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from tampbt.geometry.pose import Pose

if TYPE_CHECKING:
    from tampbt.geometry.scene import Body, Region, Scene


def upright_frame(support: Pose) -> Pose:
    """The frame a region on an object at ``support`` is given in: the object's origin,
    its yaw about the vertical, no roll or pitch."""
    x, y, z = support.position
    return Pose.planar(x, y, support.yaw(), z)


def region_at(region: Region, poses: Mapping[str, Pose]) -> Region:
    """``region`` where it is with the objects at ``poses`` (scene labels): a region on an
    object placed over the object's pose there; the pose it was declared at (the object's
    scene pose) when ``poses`` lacks the object (not perceived); a fixed region as is."""
    if region.on is None or region.offset is None:
        return region
    support = poses.get(region.on)
    if support is None:
        return region
    return replace(region, pose=upright_frame(support) @ region.offset)


def scene_region(scene: Scene, name: str, poses: Mapping[str, Pose]) -> Region:
    """The scene's region ``name`` where it is with the objects at ``poses``
    (KeyError listing the known regions when there is none)."""
    return region_at(scene.region(name), poses)


def supports(scene: Scene, region: Region, poses: Mapping[str, Pose],
             tolerance: float = 0.01) -> tuple[str, ...]:
    """The objects a region on an object stands on, top down: its object, then the object
    that one rests on through another such region, and so on (a tower's lower blocks).
    Empty for a fixed region. These are under whatever is placed in the region, not beside
    it, so a free-space test must not count them."""
    chain: list[str] = []
    current: Region | None = region
    while current is not None and current.on is not None and current.on not in chain:
        chain.append(current.on)
        below = poses.get(current.on)
        current = None
        if below is None:
            break
        for other in scene.regions:
            if other.on is not None and other.on not in chain and region_at(
                    other, poses).contains(below.position, tolerance):
                current = other
                break
    return tuple(chain)


def support_z(scene: Scene, position: Sequence[float], poses: Mapping[str, Pose],
              tolerance: float = 0.01) -> float:
    """The height an object at ``position`` rests on: the bottom of the first scene region
    (with a height, where it is with the objects at ``poses``) that holds the position;
    the position's own height when none does."""
    for region in (region_at(r, poses) for r in scene.regions):
        if region.size[2] > 0 and region.contains(position, tolerance):
            return region.pose.position[2] - region.size[2] / 2
    return float(position[2])


def resting_pose_in(region: Region, pose: Pose, support: float) -> Pose:
    """``pose`` carried to the centre of ``region``: as high above the region's bottom as
    it is above ``support`` now (see :func:`support_z`), orientation kept."""
    z = pose.position[2] - support + (region.pose.position[2] - region.size[2] / 2)
    return Pose((region.pose.position[0], region.pose.position[1], z), pose.quaternion)


# ---------------------------------------------------------------- resting on a support
SNAP_SIGMAS = 3.0
"""How far (in noise standard deviations) an object's bottom may be seen off a support
surface, above or below it, and still count as resting on it (:func:`snap_resting`)."""

SNAP_MAX_TILT = 0.1
"""The largest tilt (rad, about 6 degrees) of an object still taken as upright: its roll
and pitch are zeroed when it is snapped (perception reports orientations exactly, so a
larger tilt is real: a toppled object is left as seen)."""


def resting_height(scene: Scene, body: Body) -> float | None:
    """How high an upright object's origin stands above the surface it rests on: minus the
    lowest corner of its shapes' boxes in its own frame; for an object without shapes (a
    URDF), its scene pose's height above the region holding it; ``None`` if not known."""
    if not body.shapes:
        for region in scene.regions:
            if region.on is None and region.size[2] > 0 and region.contains(
                    body.pose.position, 0.01):
                return body.pose.position[2] - (region.pose.position[2] - region.size[2] / 2)
        return None
    lowest = math.inf
    for shape in body.shapes:
        hx, hy, hz = shape.half_extents()
        for corner in itertools.product((-hx, hx), (-hy, hy), (-hz, hz)):
            lowest = min(lowest, shape.pose.transform_point(corner)[2])
    return -lowest


def tilt(pose: Pose) -> float:
    """The angle (rad) between the object's z axis and the world's vertical."""
    z_axis = pose.matrix()[2, 2]
    return math.acos(max(-1.0, min(1.0, float(z_axis))))


def snap_resting(scene: Scene, poses: Mapping[str, Pose], tolerance: float, *,
                 held: str | None = None, heights: Mapping[str, float] | None = None,
                 max_tilt: float = SNAP_MAX_TILT) -> dict[str, Pose]:
    """``poses`` (perceived, noisy) with the objects that rest on a support put exactly on
    it: a region bottom (a tray, a table area, a region on another object) under which the
    object's bottom is seen within ``tolerance`` (m) above or below, the object nearly
    upright (tilt under ``max_tilt``). A snapped object gets the surface's height plus its
    :func:`resting_height` (or ``heights[label]``) and zero roll and pitch (yaw and x, y
    kept). Objects are taken bottom up, so that a block on a snapped block lands on the
    snapped top. Others (``held``, falling, toppled, outside every region) are left as
    seen."""
    out = dict(poses)
    bodies = {b.label: b for b in scene.objects}
    for label in sorted(out, key=lambda k: (out[k].position[2], k)):
        body = bodies.get(label)
        if body is None or label == held or tilt(out[label]) > max_tilt:
            continue  # the held object moves with the hand, a tilted one is really so
        rest = (heights or {}).get(label) or resting_height(scene, body)
        if rest is None:
            continue
        pose = out[label]
        surface = _surface_under(scene, label, pose, rest, tolerance, out)
        if surface is None:
            continue
        x, y, _ = pose.position
        out[label] = Pose.planar(x, y, pose.yaw(), surface + rest)
    return out


def _surface_under(scene: Scene, label: str, pose: Pose, rest: float, tolerance: float,
                   poses: Mapping[str, Pose]) -> float | None:
    """The bottom of the region (with a height, not on ``label`` itself) holding ``pose``
    whose bottom the object's bottom is nearest, if within ``tolerance``."""
    bottom = pose.position[2] - rest
    best: float | None = None
    for region in scene.regions:
        if region.size[2] <= 0 or region.on == label:
            continue  # a flat marker holds nothing; a region on the object moves with it
        placed = region_at(region, poses)
        surface = placed.pose.position[2] - placed.size[2] / 2
        if abs(bottom - surface) > tolerance or not placed.contains(pose.position, tolerance):
            continue
        if best is None or abs(bottom - surface) < abs(bottom - best):
            best = surface
    return best
