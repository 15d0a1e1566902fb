"""The validity checks of one motion query, each state's answered once.

OMPL asks the same questions more than once within a query. RRTConnect's goal tree checks
a tree node again as the far end of every motion out of it, and the shortcutting
simplifier (``ropeShortcutPath``) sweeps the whole path again after each improvement,
checking again every motion whose ends did not move: on random pick queries of the Panda
about a quarter of all states asked for were asked before (two thirds in the slowest
queries). :class:`QueryChecks` remembers every answer of the query by the state's exact
values, so a repeat costs a dictionary look-up instead of a pybullet query. The world does
not change during a query, so a remembered answer is the answer.

The planner checks its motions with OMPL's ``DiscreteMotionValidator`` (in C++, with
:class:`QueryChecks` in front of it). The simplification of a path in a vector space (an
arm) gets :class:`QueryMotionValidator`, the same test in Python: the same states (OMPL's
own segment count and interpolation, so bit for bit the same values) in the same order
(the end first, then the midpoints of a bisection), so that answers, and with them the
plans, are the same. Being in Python it sees each motion whole: its states are
interpolated in one numpy operation, and a motion that lies on one it found free (the
simplifier subdivides a shortened path, then tries shortcuts between the new points) is
free without new queries: every point of it lies on that motion, within
:data:`ON_SEGMENT`, whose states were checked at the same resolution. (While planning,
OMPL's validator is faster per motion, and some planners ask it for the last valid state
of a motion, which the Python bindings cannot hand back.)

Import lazily (it imports OMPL).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob

from tampbt.geometry.pose import Floats

__all__ = ["MEMO_LIMIT", "ON_SEGMENT", "BisectionOrders", "QueryChecks",
           "QueryMotionValidator"]

MEMO_LIMIT = 100_000
"""At most this many answers are remembered per query (about 30 MB); later states are
checked each time. A pick query asks a few hundred to a few thousand."""

ON_SEGMENT = 1e-9
"""How far (rad, or m, per coordinate) a state may lie from a motion found free to count as
on it: rounding of OMPL's interpolation, far below any checking resolution."""


Reader = Callable[[Any], tuple[float, ...]]
"""``OMPL state -> the group's values`` (:meth:`~tampbt.motion.spaces.Space.reader`)."""


class QueryChecks:
    """The answers of one query: ``free`` (``values -> free?``, a pybullet query) asked at
    most once per state (up to ``limit`` states remembered). ``hits``: the states answered
    from memory."""

    def __init__(self, free: Callable[[Floats], bool], limit: int = MEMO_LIMIT) -> None:
        self.free = free
        self.answers: dict[tuple[float, ...], bool] = {}
        self.limit = limit
        self.hits = 0

    def __call__(self, key: tuple[float, ...]) -> bool:
        answer = self.answers.get(key)
        if answer is not None:
            self.hits += 1
            return answer
        answer = self.free(key)
        if len(self.answers) < self.limit:
            self.answers[key] = answer
        return answer

    def validity(self, read: Reader) -> Callable[[Any], bool]:
        """The OMPL state validity callback: ``read`` gives a state's values."""
        answers, free, limit = self.answers, self.free, self.limit

        def valid(state: Any) -> bool:  # __call__ written out: OMPL calls it per state
            key = read(state)
            answer = answers.get(key)
            if answer is not None:
                self.hits += 1
                return answer
            answer = free(key)
            if len(answers) < limit:
                answers[key] = answer
            return answer

        return valid


class BisectionOrders:
    """``DiscreteMotionValidator``'s checking order for a motion of ``nd`` segments, as
    interpolation parameters: a queue of intervals, each split at its middle. The orders
    do not depend on the query: a planner keeps one of these for all its queries."""

    def __init__(self) -> None:
        self._orders: dict[int, np.ndarray] = {}

    def __call__(self, nd: int) -> np.ndarray:
        order = self._orders.get(nd)
        if order is None:
            mids = []
            queue = deque([(1, nd - 1)])
            while queue:
                lo, hi = queue.popleft()
                mid = (lo + hi) // 2
                mids.append(mid)
                if lo < mid:
                    queue.append((lo, mid - 1))
                if hi > mid:
                    queue.append((mid + 1, hi))
            # OMPL's t = (double)mid / (double)nd
            order = self._orders[nd] = (np.array(mids, dtype=float) / float(nd))[:, None]
        return order


class _FreeSegments:
    """Motions found free, for the on-a-free-motion test: their ends, directions and
    bounding boxes (grown by :data:`ON_SEGMENT`) in rows, the arrays grown by doubling."""

    def __init__(self, n: int) -> None:
        self.size = 0
        self.starts = np.empty((8, n))
        self.steps = np.empty((8, n))
        self.norms = np.empty(8)
        self.lo = np.empty((8, n))
        self.hi = np.empty((8, n))

    def add(self, a: np.ndarray, b: np.ndarray) -> None:
        if self.size == len(self.norms):
            for name in ("starts", "steps", "norms", "lo", "hi"):
                old = getattr(self, name)
                grown = np.empty((2 * len(old), *old.shape[1:]))
                grown[:len(old)] = old
                setattr(self, name, grown)
        i = self.size
        step = b - a
        self.starts[i] = a
        self.steps[i] = step
        self.norms[i] = float(step @ step)
        self.lo[i] = np.minimum(a, b) - ON_SEGMENT
        self.hi[i] = np.maximum(a, b) + ON_SEGMENT
        self.size += 1

    def covers(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether both ``a`` and ``b`` lie on one of the motions (so all between does)."""
        k = self.size
        if not k:
            return False
        lo, hi = self.lo[:k], self.hi[:k]
        boxed = np.flatnonzero(((lo <= a) & (a <= hi) & (lo <= b) & (b <= hi)).all(axis=1))
        for i in boxed.tolist():  # within the box: on the line?
            p, d, dd = self.starts[i], self.steps[i], self.norms[i]
            if dd <= 0.0:
                continue
            for x in (a, b):
                t = float((x - p) @ d) / dd
                if not -ON_SEGMENT <= t <= 1.0 + ON_SEGMENT or \
                        float(np.max(np.abs(p + t * d - x))) > ON_SEGMENT:
                    break
            else:
                return True
        return False


class QueryMotionValidator(ob.MotionValidator):
    """OMPL's discrete motion check over a vector space, for the simplifier (see the
    module docstring), its states answered by ``checks``. ``space`` is the query's OMPL
    state space (its segment count: the resolution), ``read`` gives a state's values,
    ``orders`` the checking order."""

    def __init__(self, si: Any, space: Any, read: Reader, checks: QueryChecks,
                 orders: BisectionOrders) -> None:
        super().__init__(si)
        self._count = space.validSegmentCount
        self._read = read
        self._checks = checks
        self._order = orders
        self._segments = _FreeSegments(int(space.getDimension()))  # found free

    def checkMotion(self, s1: Any, s2: Any) -> bool:  # OMPL's name
        checks = self._checks
        b = self._read(s2)
        if not checks(b):  # the start is valid (OMPL's contract): the end first
            return False
        nd = self._count(s1, s2)
        if nd < 2:
            return True
        a = self._read(s1)
        start, end = np.array(a), np.array(b)
        segments = self._segments
        if nd > 3 and segments.covers(start, end):
            return True
        # RealVectorStateSpace::interpolate: from + (to - from) * t, t = mid / nd
        states = (start + (end - start) * self._order(nd)).tolist()
        # checks' __call__ written out: the hot loop
        answers, free, room = checks.answers, checks.free, checks.limit - len(checks.answers)
        hits = 0
        valid = True
        for values in states:
            key = tuple(values)
            answer = answers.get(key)
            if answer is None:
                answer = free(key)
                if room > 0:
                    answers[key] = answer
                    room -= 1
            else:
                hits += 1
            if not answer:
                valid = False
                break
        checks.hits += hits
        if valid:
            segments.add(start, end)
        return valid
