"""The OMPL state spaces a motion query plans in, one class per kind of group.

- :class:`VectorSpace`: a bounded R^n (an arm, or ``all`` of a fixed robot);
- :class:`SE2Space`: a mobile base, x and y bounded, the yaw wrapping;
- :class:`PlanarSpace`: a base whose yaw limits are equal (a cart that never turns), planned
  over x and y only with the yaw held.

Each builds its OMPL space, gives the validity callback, reads and writes OMPL states as the
group's values, and puts the exact start and goal at the ends of a solution path.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from tampbt.geometry.pose import Floats, wrap_angle

__all__ = ["PlanarSpace", "SE2Space", "Space", "VectorSpace", "space_for"]


class Space(Protocol):
    """What :meth:`~tampbt.motion.planner.MotionPlanner.plan` needs of a state space."""

    wraps_yaw: bool
    """The last value is a yaw: path ends compare and lengths measure it wrapped."""

    def build(self, ob: Any) -> Any:
        """The bounded OMPL state space (``ob`` is ``ompl.base``)."""
        ...

    def validity(self, free: Callable[[Floats], bool]) -> Callable[[Any], bool]:
        """The OMPL validity callback of the group's collision check ``free``."""
        ...

    def reader(self) -> Callable[[Any], tuple[float, ...]]:
        """``OMPL state -> the group's values`` as a tuple (what ``free`` takes)."""
        ...

    def read(self, state: Any) -> list[float]:
        """The group's values of an OMPL state."""
        ...

    def write(self, state: Any, values: Floats) -> None:
        """Set an OMPL state to the group's ``values``."""
        ...

    def fix_ends(self, waypoints: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        """Put the exact ``start`` and ``goal`` at the ends of ``waypoints`` (in place)."""
        ...


def _bounds(ob: Any, lower: np.ndarray, upper: np.ndarray, n: int) -> Any:
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    return bounds


class VectorSpace:
    """A bounded R^n."""

    wraps_yaw = False

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        self.lower, self.upper, self.n = lower, upper, len(lower)

    def build(self, ob: Any) -> Any:
        space = ob.RealVectorStateSpace(self.n)
        space.setBounds(_bounds(ob, self.lower, self.upper, self.n))
        return space

    def validity(self, free: Callable[[Floats], bool]) -> Callable[[Any], bool]:
        return _fast_validity(free, self.n)

    def reader(self) -> Callable[[Any], tuple[float, ...]]:
        if self.n == 1:
            return lambda s: (s[0],)
        return operator.itemgetter(*range(self.n))  # no Python loop: the hot path

    def read(self, state: Any) -> list[float]:
        return [state[i] for i in range(self.n)]

    def write(self, state: Any, values: Floats) -> None:
        for i in range(self.n):
            state[i] = float(values[i])

    def fix_ends(self, waypoints: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        waypoints[0] = start
        waypoints[-1] = goal


class SE2Space:
    """A mobile base (x, y, yaw): x and y bounded, the yaw wrapping."""

    wraps_yaw = True

    def __init__(self, lower: np.ndarray, upper: np.ndarray) -> None:
        self.lower, self.upper = lower, upper

    def build(self, ob: Any) -> Any:
        space = ob.SE2StateSpace()
        space.setBounds(_bounds(ob, self.lower, self.upper, 2))
        return space

    def validity(self, free: Callable[[Floats], bool]) -> Callable[[Any], bool]:
        def valid_se2(s: Any) -> bool:
            return free([s.getX(), s.getY(), s.getYaw()])

        return valid_se2

    def reader(self) -> Callable[[Any], tuple[float, ...]]:
        def read_se2(s: Any) -> tuple[float, ...]:
            return (s.getX(), s.getY(), s.getYaw())

        return read_se2

    def read(self, state: Any) -> list[float]:
        return [state.getX(), state.getY(), state.getYaw()]

    def write(self, state: Any, values: Floats) -> None:
        state.setX(float(values[0]))
        state.setY(float(values[1]))
        state.setYaw(float(values[2]))

    def fix_ends(self, waypoints: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        # Exact ends (OMPL may copy through float enforcement) and a continuous yaw, so
        # that linear interpolation of the trajectory is the path OMPL checked.
        waypoints[:, 2] = np.unwrap(waypoints[:, 2])
        waypoints[0] = start
        waypoints[1:, 2] += waypoints[0, 2] - np.unwrap(np.r_[start[2], waypoints[1:, 2]])[0]
        last = waypoints[-2, 2] if len(waypoints) > 1 else waypoints[0, 2]
        waypoints[-1] = goal
        waypoints[-1, 2] = last + wrap_angle(goal[2] - last)


class PlanarSpace(SE2Space):
    """A base that never turns: planned over x, y in R^2, the yaw held at ``yaw``."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, yaw: float) -> None:
        super().__init__(lower, upper)
        self.yaw = yaw

    def build(self, ob: Any) -> Any:
        space = ob.RealVectorStateSpace(2)
        space.setBounds(_bounds(ob, self.lower, self.upper, 2))
        return space

    def validity(self, free: Callable[[Floats], bool]) -> Callable[[Any], bool]:
        yaw = self.yaw

        def valid_xy(s: Any) -> bool:
            return free([s[0], s[1], yaw])

        return valid_xy

    def reader(self) -> Callable[[Any], tuple[float, ...]]:
        yaw = self.yaw

        def read_xy(s: Any) -> tuple[float, ...]:
            return (s[0], s[1], yaw)

        return read_xy

    def read(self, state: Any) -> list[float]:
        return [state[0], state[1], self.yaw]

    def write(self, state: Any, values: Floats) -> None:
        state[0] = float(values[0])
        state[1] = float(values[1])


def space_for(group: str, lower: np.ndarray, upper: np.ndarray) -> Space:
    """The space of ``group`` (``base``: SE2, or planar when its yaw limits are equal;
    otherwise a vector space) within the group's joint limits."""
    if group != "base":
        return VectorSpace(lower, upper)
    if lower[2] == upper[2]:
        return PlanarSpace(lower, upper, float(lower[2]))
    return SE2Space(lower, upper)


def _fast_validity(free: Callable[[Floats], bool], n: int) -> Callable[[Any], bool]:
    """An OMPL validity callback reading ``n`` values with no loop (the hot path)."""
    items = ", ".join(f"s[{i}]" for i in range(n))
    namespace: dict[str, Any] = {"free": free}
    exec(f"def valid(s):\n    return free([{items}])\n", namespace)
    return namespace["valid"]
