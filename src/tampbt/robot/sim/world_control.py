"""What perturbations, pictures and the safety monitor do to a simulated world: the
:class:`~tampbt.robot.backend.WorldControl` of a :class:`~tampbt.robot.sim.SimBackend`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Camera
from tampbt.robot.backend import RobotContact

if TYPE_CHECKING:
    from tampbt.robot.sim.backend import SimBackend


class SimWorldControl:
    """The world control of ``backend``'s simulation (``backend.world_control``).

    Every method runs on the simulation's thread, between physics steps (the executor
    calls them between ticks); what it changes takes effect from the next step on."""

    def __init__(self, backend: SimBackend) -> None:
        self._backend = backend
        self._removed: set[str] = set()
        self._extra_obstacles: dict[str, int] = {}

    def was_removed(self, label: str) -> bool:
        """Whether :meth:`remove_object` took ``label`` out."""
        return label in self._removed

    def set_object_pose(self, label: str, pose: Pose) -> None:
        """Teleport object ``label`` to ``pose`` at rest (released first if held)."""
        world = self._backend.world
        body = world.object_body(label)
        self._backend.hand.release_if_holding(label)
        world.set_body_pose(body, pose)
        world.stop_body(body)

    def remove_object(self, label: str) -> None:
        """Take object ``label`` out of the simulation (released first if held)."""
        backend = self._backend
        body = backend.world.object_body(label)
        backend.hand.release_if_holding(label)
        backend.hand.forget(body)
        backend.world.remove_object(label)
        self._removed.add(label)
        if backend.window is not None:
            backend.window.remove_object(label)

    def drop_held(self) -> str | None:
        """Let go of the held object (the constraint goes, the fingers open, it falls);
        returns its label, ``None`` when nothing was held."""
        return self._backend.skills.drop_held()

    def add_obstacle(self, name: str, box_size: Sequence[float], pose: Pose,
                     rgba: Sequence[float] = (0.8, 0.2, 0.2, 1.0)) -> None:
        """A static box obstacle (full extents ``box_size``) centred at ``pose``."""
        backend = self._backend
        if name in self._extra_obstacles or name in backend.world.body_names().values():
            raise ValueError(f"there is already a body called {name!r}")
        if len(box_size) != 3 or min(box_size) <= 0:
            raise ValueError(f"box_size needs three positive values, got {list(box_size)}")
        self._extra_obstacles[name] = backend.world.add_box(name, box_size, pose, rgba)
        if backend.window is not None:
            backend.window.add_static_box(name, box_size, pose, rgba)

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480,
                 camera: Camera | None = None) -> Path:
        """Write a PNG of the simulation as it stands (TinyRenderer, offscreen); the
        camera is the scene's unless given. Returns the path."""
        from PIL import Image

        from tampbt.geometry.render import render_image

        world = self._backend.world
        cam = camera or self._backend.scene.camera
        image = render_image(world, width, height, yaw=cam.yaw, pitch=cam.pitch,
                             distance=cam.distance, target=cam.target)
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image).save(out)
        return out

    def take_contacts(self) -> list[RobotContact]:
        """Every contact of the robot (links, platform) or of the object it holds with
        another body since the last call, one per pair with its deepest penetration.
        The held object touching the robot that holds it is not reported."""
        return self._backend.contacts.take()


__all__ = ["SimWorldControl"]
