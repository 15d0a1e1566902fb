"""``tampbt run --groot [PORT]``: publish the running tree to Groot2 while the run goes on.

The ports are checked when the observer is made (before any planning), so a taken port
is one clear error at once; the publisher starts with the first tree, follows every tree
edit (each one a new tree unique id, so Groot2 fetches the new tree) and stops when the
run ends. See ``docs/groot2.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from tampbt.bt.groot2 import DEFAULT_PORT, Groot2Publisher, PortInUseError, check_ports_free
from tampbt.errors import UsageError
from tampbt.execution.observe import RunObserver

if TYPE_CHECKING:
    from tampbt.bt import Tree
    from tampbt.execution.context import ExecutionContext
    from tampbt.execution.runner import RunResult

__all__ = ["GrootObserver"]


def _port_error(port: int, error: OSError) -> UsageError:
    what = (f"port {error.port} is already in use" if isinstance(error, PortInUseError)
            else str(error.strerror or error))
    return UsageError(f"--groot {port}: {what} (Groot2 needs ports {port} and {port + 1})",
                      hint=f"pick free ports with --groot OTHER_PORT, e.g. --groot {port + 2}")


class GrootObserver(RunObserver):
    """Serve the tree being run with BehaviorTree.CPP's Groot2 protocol on ``port`` and
    ``port + 1``; ``say`` gets one line telling where to connect."""

    def __init__(self, port: int = DEFAULT_PORT,
                 say: Callable[[str], None] | None = None) -> None:
        self.port = port
        self.say = say or (lambda message: None)
        self.publisher: Groot2Publisher | None = None
        try:
            check_ports_free(port)
        except OSError as error:
            raise _port_error(port, error) from None

    def tree_changed(self, tree: Tree, ctx: ExecutionContext) -> None:
        """Start publishing with the first tree; later trees replace it."""
        if self.publisher is not None:
            self.publisher.set_tree(tree)
            return
        try:
            self.publisher = Groot2Publisher(tree, self.port)
        except OSError as error:  # taken since __init__
            raise _port_error(self.port, error) from None
        self.say(f"Groot2: connect to localhost:{self.port}")

    def finished(self, result: RunResult) -> None:
        """Stop the server and free the ports."""
        self.close()

    def close(self) -> None:
        """Stop publishing (also safe when nothing was started)."""
        if self.publisher is not None:
            self.publisher.close()
            self.publisher = None
