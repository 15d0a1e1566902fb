"""Ctrl-C that always takes effect: deferred across a block that must not be cut, and a
process group killed without caring whether it has already ended.

Python turns SIGINT into ``KeyboardInterrupt`` wherever the main thread happens to be.
Two places need more care: a library that catches ``BaseException`` around its own
imports (trimesh does, to turn a missing optional dependency into a placeholder) would
swallow it; a multi-step replacement of an output folder must not stop half-way; and a
``KeyboardInterrupt`` raised in a Python callback of a C++ library that runs threads
(OMPL's PRM checks for solutions in a second thread) unwinds past a joinable
``std::thread`` and aborts the process. :func:`deferred_interrupts` notes a Ctrl-C that
arrives inside its block, tells the library to stop (``on_interrupt``: e.g. OMPL's
termination condition) and raises it when the block ends.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from types import FrameType

__all__ = ["deferred_interrupts", "kill_group"]


@contextmanager
def deferred_interrupts(on_interrupt: Callable[[], object] | None = None) -> Iterator[None]:
    """Run the block with SIGINT noted, not raised; raise ``KeyboardInterrupt`` at its end
    if one came. ``on_interrupt`` is called (from the signal handler, so it must be quick
    and raise nothing) when the first one comes, to end the block's work early. Outside
    the main thread (where Python handles signals) it does nothing, as it does when SIGINT
    is not at Python's default handler (a caller's own handler, or SIGINT ignored, stays
    in charge)."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield
        return
    came: list[int] = []

    def note(signum: int, _frame: FrameType | None) -> None:
        if not came and on_interrupt is not None:
            on_interrupt()
        came.append(signum)

    signal.signal(signal.SIGINT, note)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if came:
        raise KeyboardInterrupt


def kill_group(pgid: int, sig: int = signal.SIGKILL) -> None:
    """Send ``sig`` to process group ``pgid``; a group that has already ended (its
    processes exited and were reaped) is no error."""
    with suppress(ProcessLookupError):
        os.killpg(pgid, sig)
