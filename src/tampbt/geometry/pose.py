"""Rigid transforms: a position in metres and a unit quaternion in (x, y, z, w) order.

The same convention as pybullet, so poses pass to and from it without reordering.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Floats = Sequence[float] | np.ndarray
"""Numbers as the code passes them around: a list, tuple or numpy array (a configuration,
a position)."""


TAU = 2.0 * math.pi
"""A full turn (rad), the float ``2 * math.pi``."""


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped into ``(-pi, pi]``: ``-pi`` and ``pi`` both give ``pi``.

    Exact: the result differs from ``angle`` by a whole number of ``TAU`` with no rounding
    (``math.fmod`` is exact and the correcting subtraction is, by Sterbenz's lemma), so
    an angle already in range comes back unchanged, bit for bit. Not finite: ``nan``.
    """
    if not math.isfinite(angle):
        return math.nan
    r = math.fmod(angle, TAU)  # exact, in (-TAU, TAU), the sign of angle
    if r > math.pi:
        r -= TAU
    elif r <= -math.pi:
        r += TAU
    return r


def angle_difference(a: float, b: float) -> float:
    """The signed shortest rotation from ``b`` to ``a`` (rad, in ``(-pi, pi]``)."""
    return wrap_angle(a - b)


def wrap_angles(angles: Floats) -> np.ndarray:
    """:func:`wrap_angle` of every element (float array, same shape, same values)."""
    a = np.asarray(angles, dtype=float)
    with np.errstate(invalid="ignore"):  # inf -> nan, as wrap_angle
        r = np.fmod(a, TAU)
    r = np.where(r > math.pi, r - TAU, r)
    return np.where(r <= -math.pi, r + TAU, r)


def _quat_mul(a: Sequence[float], b: Sequence[float]) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def _rotate(q: Sequence[float], v: Sequence[float]) -> Vec3:
    # v' = v + 2w(u x v) + 2 u x (u x v), u the vector part: no matrix needed.
    x, y, z, w = q
    vx, vy, vz = v
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def normalize_quaternion(q: Sequence[float]) -> Quat:
    """``q`` scaled to unit length; raises ValueError for a (near) zero quaternion."""
    n = math.sqrt(sum(c * c for c in q))
    if n < 1e-9:
        raise ValueError("quaternion has zero length")
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``position`` (m) and unit ``quaternion`` (x, y, z, w).

    ``a @ b`` composes (apply ``b`` first, then ``a``); ``a.inverse()`` undoes ``a``.
    """

    position: Vec3 = (0.0, 0.0, 0.0)
    quaternion: Quat = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        # Accept lists/arrays but store plain float tuples, so poses hash and compare.
        object.__setattr__(self, "position", _vec3(self.position))
        object.__setattr__(self, "quaternion", _quat4(self.quaternion))

    @staticmethod
    def of(position: Floats, quaternion: Floats = (0.0, 0.0, 0.0, 1.0)) -> Pose:
        """Pose from any sequences (lists, arrays) of 3 and 4 numbers (checked)."""
        return Pose(_vec3(position), _quat4(quaternion))

    @staticmethod
    def identity() -> Pose:
        """The identity transform."""
        return Pose()

    @staticmethod
    def from_xyz_rpy(xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> Pose:
        """Pose from a position and roll, pitch, yaw (rad; fixed axes x, then y, then z)."""
        r, p, y = (0.5 * a for a in rpy)
        cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                                  math.cos(y), math.sin(y))
        quat = (
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        )
        return Pose(_vec3(xyz), quat)

    @staticmethod
    def planar(x: float, y: float, yaw: float, z: float = 0.0) -> Pose:
        """Pose on the floor: position (x, y, z) and a rotation ``yaw`` about z."""
        return Pose((float(x), float(y), float(z)),
                    (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)))

    @staticmethod
    def from_matrix(matrix: np.ndarray) -> Pose:
        """Pose from a 4x4 homogeneous matrix."""
        m = np.asarray(matrix, dtype=float)
        r = m[:3, :3]
        tr = float(np.trace(r))
        if tr > 0:
            s = math.sqrt(tr + 1.0) * 2
            q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
            q = (s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
        elif r[1, 1] > r[2, 2]:
            s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
            q = ((r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
        else:
            s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
            q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s)
        return Pose(_vec3(m[:3, 3]), normalize_quaternion([float(c) for c in q]))

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix of this pose."""
        x, y, z, w = self.quaternion
        m = np.eye(4)
        m[:3, :3] = [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
        m[:3, 3] = self.position
        return m

    def __matmul__(self, other: Pose) -> Pose:
        rotated = _rotate(self.quaternion, other.position)
        position = (
            self.position[0] + rotated[0],
            self.position[1] + rotated[1],
            self.position[2] + rotated[2],
        )
        return Pose(position, normalize_quaternion(_quat_mul(self.quaternion, other.quaternion)))

    def compose(self, other: Pose) -> Pose:
        """``self @ other``: ``other`` expressed in the frame ``self``."""
        return self @ other

    def inverse(self) -> Pose:
        """The transform that undoes this one."""
        x, y, z, w = self.quaternion
        conj = (-x, -y, -z, w)
        p = _rotate(conj, self.position)
        return Pose((-p[0], -p[1], -p[2]), conj)

    def transform_point(self, point: Sequence[float]) -> Vec3:
        """``point`` (in this pose's frame) expressed in the parent frame."""
        r = _rotate(self.quaternion, point)
        return (self.position[0] + r[0], self.position[1] + r[1], self.position[2] + r[2])

    def yaw(self) -> float:
        """Rotation about the world z axis (rad), for planar poses."""
        x, y, z, w = self.quaternion
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def translation_distance(self, other: Pose) -> float:
        """Distance between the two positions (m)."""
        return math.dist(self.position, other.position)

    def angle_distance(self, other: Pose) -> float:
        """Angle of the rotation taking one orientation to the other (rad, in [0, pi])."""
        dot = abs(sum(a * b for a, b in zip(self.quaternion, other.quaternion, strict=True)))
        return 2.0 * math.acos(min(1.0, dot))

    def as_lists(self) -> tuple[list[float], list[float]]:
        """(position, quaternion) as lists, as pybullet takes them."""
        return list(self.position), list(self.quaternion)


def _vec3(v: Floats) -> Vec3:
    if len(v) != 3:
        raise ValueError(f"expected 3 values, got {len(v)}")
    return (float(v[0]), float(v[1]), float(v[2]))


def _quat4(q: Floats) -> Quat:
    if len(q) != 4:
        raise ValueError(f"expected 4 quaternion values, got {len(q)}")
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
