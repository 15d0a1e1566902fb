"""Watching a run from outside: the hooks a live view, a Groot2 publisher or a state
recorder attach to (``Runner(..., observers=[...])``).

The runner calls every observer on its own thread, in this order: :meth:`started` once
the simulation is up, :meth:`tree_changed` whenever the tree being ticked is built or
edited (first tree, ReplanMotion, ReplanTasks), :meth:`ticked` after every tick,
:meth:`event` for each run event (perturbation, replan, contact), :meth:`finished` with
the result, and :meth:`close` in the end, however the run ended. :meth:`requested` is how an observer asks for perturbations now (a button in
a browser view): the runner drains it at the start of each tick, so an observer that
serves other threads only has to hand its requests over through a thread-safe queue.
An observer may block in :meth:`ticked` (pacing a live view to wall-clock time).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tampbt.bt import NodeStatus, Tree
    from tampbt.execution.context import ExecutionContext, RunEvent
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.runner import RunResult
    from tampbt.robot.backend import RobotBackend

__all__ = ["RunObserver"]


class RunObserver:
    """Base class: every hook does nothing; override the ones you need."""

    def started(self, ctx: ExecutionContext, backend: RobotBackend) -> None:
        """The robot backend is up and the plan is known (``ctx.cursor.solution``)."""

    def tree_changed(self, tree: Tree, ctx: ExecutionContext) -> None:
        """``tree`` is now the tree being ticked (built, or edited in place)."""

    def ticked(self, tree: Tree, status: NodeStatus, ctx: ExecutionContext) -> None:
        """One tick of ``tree`` ended with ``status`` (before simulated time advances)."""

    def waited(self, ctx: ExecutionContext) -> None:
        """Simulated time passed without a tick: the tree has ended and the world is let
        come to rest before the goal is verified (the robot stands still). Called after
        each such step, on the run's thread."""

    def event(self, event: RunEvent) -> None:
        """A run event: perturbation, replan, contact, ..."""

    def requested(self) -> list[Perturbation]:
        """Perturbations to apply at once (drained each tick); none by default."""
        return []

    def finished(self, result: RunResult) -> None:
        """The run is over; ``result`` is what ``Runner.run`` returns."""

    def close(self) -> None:
        """Called once after every run, also one that raised (after :meth:`finished` when
        that came): free ports, threads and files. Must be safe to call twice."""
