"""A timed joint trajectory and its two serialisations.

``encode()`` gives a compact ASCII string (for BT ports, logs): ``tj1:`` then base64 of a
little-endian binary block, every number a float64, so ``decode(encode(t)) == t`` bit for
bit. ``to_json()`` is the readable form; Python writes floats with ``repr`` so it round
trips exactly too.
"""

from __future__ import annotations

import base64
import binascii
import itertools
import json
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tampbt.errors import InputError

PREFIX = "tj1:"
_HEADER = struct.Struct("<HI")  # joint count, point count
_NAME_LEN = struct.Struct("<H")


@dataclass(frozen=True)
class Trajectory:
    """Positions of ``joint_names`` at increasing ``times`` (s, starting at 0).

    ``positions[k][i]`` is joint ``i`` at ``times[k]``; between samples motion is linear
    in joint space (what a position-controlled robot interpolates).
    """

    joint_names: tuple[str, ...]
    positions: tuple[tuple[float, ...], ...]
    times: tuple[float, ...]

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.joint_names)
        positions = tuple(tuple(float(v) for v in row) for row in self.positions)
        times = tuple(float(t) for t in self.times)
        if len(positions) != len(times):
            raise ValueError(f"{len(positions)} positions but {len(times)} time stamps")
        if any(len(row) != len(names) for row in positions):
            raise ValueError(f"every position needs {len(names)} values")
        if any(b < a for a, b in itertools.pairwise(times)):
            raise ValueError("time stamps must not decrease")
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "times", times)

    @staticmethod
    def from_arrays(joint_names: Sequence[str], positions: np.ndarray, times: np.ndarray) -> Trajectory:
        """Build from a (points x joints) array and a times array."""
        return Trajectory(tuple(joint_names), tuple(map(tuple, np.asarray(positions).tolist())),
                          tuple(np.asarray(times).tolist()))

    @property
    def duration(self) -> float:
        """Time of the last sample (s)."""
        return self.times[-1] if self.times else 0.0

    @property
    def start(self) -> tuple[float, ...]:
        """First position."""
        return self.positions[0]

    @property
    def end(self) -> tuple[float, ...]:
        """Last position."""
        return self.positions[-1]

    def array(self) -> np.ndarray:
        """Positions as a (points x joints) float array."""
        return np.array(self.positions, dtype=float).reshape(len(self.times), len(self.joint_names))

    def sample(self, t: float) -> np.ndarray:
        """Position at time ``t`` (linear between samples, clamped to the ends)."""
        times = np.asarray(self.times)
        pos = self.array()
        return np.array([np.interp(t, times, pos[:, i]) for i in range(pos.shape[1])])

    def path_length(self) -> float:
        """Sum of Euclidean joint-space distances between consecutive samples."""
        a = self.array()
        return float(np.linalg.norm(np.diff(a, axis=0), axis=1).sum()) if len(a) > 1 else 0.0

    # ------------------------------------------------------------------ serialisation

    def encode(self) -> str:
        """Compact ASCII form (``tj1:`` + base64 of float64 little-endian data)."""
        parts = [_HEADER.pack(len(self.joint_names), len(self.times))]
        for name in self.joint_names:
            raw = name.encode("utf-8")
            parts.append(_NAME_LEN.pack(len(raw)) + raw)
        parts.append(np.asarray(self.times, dtype="<f8").tobytes())
        parts.append(self.array().astype("<f8").tobytes())
        return PREFIX + base64.b64encode(b"".join(parts)).decode("ascii")

    @staticmethod
    def decode(text: str) -> Trajectory:
        """Inverse of :meth:`encode`; InputError for a string that is not one."""
        if not text.startswith(PREFIX):
            raise InputError(f"not an encoded trajectory (expected it to start with {PREFIX!r})")
        try:
            data = base64.b64decode(text[len(PREFIX):], validate=True)
            n_joints, n_points = _HEADER.unpack_from(data, 0)
            offset = _HEADER.size
            names = []
            for _ in range(n_joints):
                (length,) = _NAME_LEN.unpack_from(data, offset)
                offset += _NAME_LEN.size
                names.append(data[offset:offset + length].decode("utf-8"))
                offset += length
            expected = offset + 8 * n_points * (1 + n_joints)
            if len(data) != expected:
                raise ValueError(f"{len(data)} bytes, expected {expected}")
            times = np.frombuffer(data, dtype="<f8", count=n_points, offset=offset)
            pos = np.frombuffer(data, dtype="<f8", count=n_points * n_joints,
                                offset=offset + 8 * n_points).reshape(n_points, n_joints)
        except (binascii.Error, struct.error, UnicodeDecodeError, ValueError) as error:
            raise InputError(f"corrupt encoded trajectory: {error}") from None
        try:
            return Trajectory.from_arrays(names, pos, times)
        except ValueError as error:  # well-formed bytes, impossible trajectory
            raise InputError(f"invalid encoded trajectory: {error}") from None

    def to_dict(self) -> dict[str, Any]:
        """Plain dict: ``joint_names``, ``times``, ``positions``."""
        return {
            "joint_names": list(self.joint_names),
            "times": list(self.times),
            "positions": [list(row) for row in self.positions],
        }

    def to_json(self) -> str:
        """JSON text of :meth:`to_dict` (exact: floats are written with ``repr``)."""
        return json.dumps(self.to_dict(), separators=(",", ":"))

    @staticmethod
    def from_json(text: str | dict[str, Any]) -> Trajectory:
        """Inverse of :meth:`to_json` (also takes the dict)."""
        try:
            d = json.loads(text) if isinstance(text, str) else text
            return Trajectory(tuple(d["joint_names"]), tuple(map(tuple, d["positions"])),
                              tuple(d["times"]))
        except (KeyError, TypeError, ValueError) as error:
            raise InputError(f"not a trajectory JSON: {error}") from None
