"""Regions where they are now: a region declared ``on`` an object follows that object.

A ``<region on="block_a" xyz="0 0 0.05" quat=".." size=".."/>`` is given in the object's
*upright frame*: the object's origin, turned by the object's yaw about the world's vertical
(its roll and pitch are ignored, so the region stays level even when the object tilts).
The region's pose is that frame composed with the region's own ``xyz``/``quat``. Every
stage asks :func:`region_at` (or :func:`scene_region`) with the object poses it knows:
the planner with its motion or geometric state, the run-time conditions, lookahead and
perturbations with what perception sees, so a nudged block carries its region along.
Regions without ``on`` are fixed and come back as they are.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from tampbt.geometry.pose import Pose

if TYPE_CHECKING:
    from tampbt.geometry.scene import Region, Scene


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
