"""Time parameterisation: a geometric path (waypoints) to a timed :class:`Trajectory`.

Each segment between waypoints is a straight line in joint space, traversed rest to rest
with a trapezoidal speed profile. The profile is computed on the path parameter
s in [0, 1] with limits ``min_i v_i / |d_i|`` and ``min_i a_i / |d_i|``, so every joint
stays within its own velocity and acceleration limits. Stopping at waypoints is
conservative but simple and exact; simplified paths have few waypoints.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from tampbt.geometry.pose import Floats
from tampbt.motion.trajectory import Trajectory

DEFAULT_ACCELERATION = 2.0  # rad/s^2 (or m/s^2) when none is given
DEFAULT_SAMPLE_PERIOD = 0.05  # s between trajectory samples


def segment_profile(distance: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> tuple[float, float, float]:
    """(duration, normalised peak speed, normalised acceleration) of one segment."""
    moving = np.abs(distance) > 0
    if not moving.any():
        return 0.0, 0.0, 0.0
    d = np.abs(distance[moving])
    v = float(np.min(vmax[moving] / d))
    a = float(np.min(amax[moving] / d))
    if v * v / a >= 1.0:  # triangle: never reaches the peak speed
        t_acc = math.sqrt(1.0 / a)
        return 2.0 * t_acc, a * t_acc, a
    return 1.0 / v + v / a, v, a


def _s_at(t: float, duration: float, v: float, a: float) -> float:
    t_acc = v / a
    if t <= t_acc:
        return 0.5 * a * t * t
    if t >= duration - t_acc:
        r = duration - t
        return 1.0 - 0.5 * a * r * r
    return 0.5 * a * t_acc * t_acc + v * (t - t_acc)


def time_parameterize(
    joint_names: Sequence[str],
    waypoints: np.ndarray,
    max_velocity: Floats,
    max_acceleration: Floats | None = None,
    sample_period: float = DEFAULT_SAMPLE_PERIOD,
) -> Trajectory:
    """Timed trajectory through ``waypoints`` (points x joints), stopping at each one,
    sampled every ``sample_period`` seconds (plus every waypoint)."""
    w = np.asarray(waypoints, dtype=float)
    vmax = np.asarray(max_velocity, dtype=float)
    amax = (np.full(len(vmax), DEFAULT_ACCELERATION) if max_acceleration is None
            else np.asarray(max_acceleration, dtype=float))
    times = [0.0]
    points = [w[0]]
    t0 = 0.0
    for a, b in itertools.pairwise(w):
        d = b - a
        duration, v, acc = segment_profile(d, vmax, amax)
        if duration == 0.0:
            continue
        n = max(1, math.ceil(duration / sample_period - 1e-9))
        for k in range(1, n + 1):
            t = duration * k / n
            s = 1.0 if k == n else _s_at(t, duration, v, acc)
            times.append(t0 + t)
            points.append(b if k == n else a + s * d)
        t0 += duration
    return Trajectory.from_arrays(joint_names, np.array(points), np.array(times))
