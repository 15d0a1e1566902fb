"""A position plus an axis-angle rotation, as Kautham and ktmpb write poses: a problem's
``<Home X Y Z WX WY WZ TH>`` and a tampconfig's ``<Object> x y z ax ay az angle</Object>``."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import axis_angle_pose


@dataclass(frozen=True)
class AxisAnglePose:
    """``position`` rotated ``angle`` radians about ``axis`` (in the file's units)."""

    position: tuple[float, float, float]
    axis: tuple[float, float, float]
    angle: float

    @classmethod
    def of(cls, values: Sequence[float]) -> AxisAnglePose:
        """From the seven numbers x y z ax ay az angle, in that order."""
        if len(values) != 7:
            raise ValueError(f"an axis-angle pose takes 7 numbers, got {len(values)}")
        return cls((values[0], values[1], values[2]), (values[3], values[4], values[5]),
                   values[6])

    def pose(self) -> Pose:
        """The pose (a zero axis or a zero angle: no rotation)."""
        return axis_angle_pose(self.position, self.axis, self.angle)
