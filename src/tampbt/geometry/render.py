"""Offscreen pictures of a collision world (pybullet's TinyRenderer, no GPU or display)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from tampbt.geometry.world import CollisionWorld


def _scene_bounds(world: CollisionWorld) -> tuple[np.ndarray, np.ndarray]:
    p, cid = world.bullet, world.client
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for body in world.body_names():
        for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
            a, b = p.getAABB(body, link, physicsClientId=cid)
            lo = np.minimum(lo, a)
            hi = np.maximum(hi, b)
    return lo, hi


def render_image(
    world: CollisionWorld,
    width: int = 1024,
    height: int = 768,
    yaw: float | None = None,
    pitch: float | None = None,
    distance: float | None = None,
    target: tuple[float, float, float] | None = None,
) -> np.ndarray:
    """An RGB image (height x width x 3, uint8) of the world as it stands.

    Camera settings not given come from the scene's ``<camera>``; without those the
    camera looks at the centre of everything at a distance that fits it all.
    """
    p, cid = world.bullet, world.client
    cam = world.scene.camera
    yaw = cam.yaw if yaw is None else yaw
    pitch = cam.pitch if pitch is None else pitch
    distance = cam.distance if distance is None else distance
    target = cam.target if target is None else target
    lo, hi = _scene_bounds(world)
    centre = (lo + hi) / 2 if target is None else np.asarray(target, dtype=float)
    if distance is None:
        radius = float(np.linalg.norm(hi - lo)) / 2
        distance = radius / math.tan(math.radians(22)) * 0.95
    _add_floor(world, float(lo[2]), centre, float(np.max(hi - lo)))
    view = p.computeViewMatrixFromYawPitchRoll(
        list(centre), distance, yaw, pitch, 0, 2, physicsClientId=cid)
    proj = p.computeProjectionMatrixFOV(45, width / height, 0.05, 50.0, physicsClientId=cid)
    light = [math.cos(math.radians(yaw - 40)) * 2, math.sin(math.radians(yaw - 40)) * 2, 3.0]
    _, _, rgba, _, _ = p.getCameraImage(
        width, height, view, proj, renderer=p.ER_TINY_RENDERER, shadow=1,
        lightDirection=light, lightAmbientCoeff=0.55, lightDiffuseCoeff=0.6,
        lightSpecularCoeff=0.15, physicsClientId=cid)
    image = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
    return image


def _add_floor(world: CollisionWorld, z: float, centre: np.ndarray, size: float) -> None:
    # Visual only (no collision shape), so planning in this world is unaffected.
    if getattr(world, "_floor_visual", None) is not None:
        return
    p, cid = world.bullet, world.client
    half = max(1.5, size * 0.9)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[half, half, 0.005],
                              rgbaColor=[0.82, 0.80, 0.76, 1], physicsClientId=cid)
    world._floor_visual = p.createMultiBody(  # type: ignore[attr-defined]
        0, -1, vis, [float(centre[0]), float(centre[1]), min(z, 0.0) - 0.006],
        physicsClientId=cid)


def save_snapshot(world: CollisionWorld, path: str | Path, width: int = 1024,
                  height: int = 768, **camera: Any) -> Path:
    """Render the world and write a PNG to ``path``; returns the path."""
    from PIL import Image

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(render_image(world, width, height, **camera)).save(out)
    return out
