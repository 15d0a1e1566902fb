"""Progress lines at a bounded rate: the planner's own progress during a run.

The TAMP manager says what it does (each task plan, each action's motions, a search that
goes on) many times a second when planning is fast, and a long task replanning would
otherwise be silent for tens of seconds. :class:`Throttled` passes its messages on at
most once per ``interval_s`` (the first at once), so a run's progress shows what planning
is doing without flooding it.
"""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["PLANNING_PROGRESS_S", "Throttled"]

PLANNING_PROGRESS_S = 2.0
"""At most one planning progress line per this many seconds of wall time."""


class Throttled:
    """``say`` at most once per ``interval_s`` seconds; messages in between are dropped
    (the next one after the interval says where planning is then). ``prefix`` goes
    before each line; the manager's indentation is dropped."""

    def __init__(self, say: Callable[[str], None], interval_s: float = PLANNING_PROGRESS_S,
                 prefix: str = "", clock: Callable[[], float] = time.monotonic) -> None:
        self.say = say
        self.interval_s = interval_s
        self.prefix = prefix
        self.clock = clock
        self._last: float | None = None  # when the last line was passed on

    def __call__(self, message: str) -> None:
        now = self.clock()
        if self._last is not None and now - self._last < self.interval_s:
            return
        self._last = now
        self.say(self.prefix + message.strip())
