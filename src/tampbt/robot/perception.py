"""Perception through a robot backend: what it reports of the objects, the gripper and
the joints (ground truth in simulation, the robot's perception services on a real one),
optionally with seeded Gaussian noise on object positions."""

from __future__ import annotations

import numpy as np

from tampbt.geometry.pose import Pose
from tampbt.robot.backend import Observation, RobotBackend


class BackendPerception:
    """A :class:`~tampbt.robot.backend.Perception` reading a :class:`RobotBackend`.

    Object positions get independent Gaussian noise of standard deviation
    ``position_noise`` (m) per axis, drawn from a generator seeded with ``seed``: the same
    seed and the same sequence of calls give the same observations. Orientations, the
    held object, the base pose and the joints are reported exactly. Removed objects are
    absent.
    """

    def __init__(self, backend: RobotBackend, *, position_noise: float = 0.0,
                 seed: int = 0) -> None:
        if position_noise < 0:
            raise ValueError(f"position_noise must be non-negative, got {position_noise}")
        self.backend = backend
        self.position_noise = float(position_noise)
        self._rng = np.random.default_rng(seed)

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
        return Observation(object_poses=poses, held=b.held_object(), base=b.base_pose(),
                           configuration=b.configuration())


SimPerception = BackendPerception
"""The name it had when the simulation was the only backend."""

__all__ = ["BackendPerception", "SimPerception"]
