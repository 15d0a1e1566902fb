"""Perception through a robot backend: what it reports of the objects, the gripper and
the joints (ground truth in simulation, the robot's perception services on a real one),
optionally with seeded Gaussian noise on object positions, and then the resting filter
that takes noise out of objects standing on a support."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.geometry.regions import SNAP_SIGMAS, snap_resting
from tampbt.robot.backend import Observation, RobotBackend

if TYPE_CHECKING:
    from tampbt.geometry.scene import Scene


class BackendPerception:
    """A :class:`~tampbt.robot.backend.Perception` reading a :class:`RobotBackend`.

    Object positions get independent Gaussian noise of standard deviation
    ``position_noise`` (m) per axis, drawn from a generator seeded with ``seed``: the same
    seed and the same sequence of calls give the same observations. Orientations, the
    held object, the base pose and the joints are reported exactly. Removed objects are
    absent.

    With noise and a ``scene``, the *resting filter* runs on every observation
    (:func:`~tampbt.geometry.regions.snap_resting`): an object not in the hand, nearly
    upright, whose bottom is seen within :data:`~tampbt.geometry.regions.SNAP_SIGMAS`
    standard deviations of a region's bottom (a tray, a table area, the top of a block)
    is put exactly on it, roll and pitch zeroed. A cube seen 2.4 mm inside the table is
    then on the table, and neither the symbolic state nor the planning world takes it as
    in collision. Without noise nothing is filtered: ground truth is reported as is.
    """

    def __init__(self, backend: RobotBackend, *, position_noise: float = 0.0,
                 seed: int = 0, scene: Scene | None = None) -> None:
        if position_noise < 0:
            raise ValueError(f"position_noise must be non-negative, got {position_noise}")
        self.backend = backend
        self.position_noise = float(position_noise)
        self.scene = scene
        self._rng = np.random.default_rng(seed)

    @property
    def snap_tolerance(self) -> float:
        """How far off a support surface (m) an object's bottom may be seen and still be
        snapped onto it; 0 without noise (no filtering)."""
        return SNAP_SIGMAS * self.position_noise

    def observe(self) -> Observation:
        """A snapshot of object poses, the held object, the base pose and the joints."""
        b = self.backend
        poses: dict[str, Pose] = {}
        for label in b.object_labels:
            pose = b.object_pose(label)
            if self.position_noise > 0:
                noise = self._rng.normal(0.0, self.position_noise, 3)
                pose = Pose(tuple(np.add(pose.position, noise).tolist()), pose.quaternion)
            poses[label] = pose
        held = b.held_object()
        if self.scene is not None and self.position_noise > 0:
            poses = snap_resting(self.scene, poses, self.snap_tolerance, held=held)
        return Observation(object_poses=poses, held=held, base=b.base_pose(),
                           configuration=b.configuration())


SimPerception = BackendPerception
"""The name it had when the simulation was the only backend."""

__all__ = ["BackendPerception", "SimPerception"]
