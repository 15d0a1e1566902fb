"""Status-change loggers: subscribe to every node of a tree (SubTree contents included).

A tree without loggers pays nothing: nodes only test an empty tuple when their status
changes. Loggers detach with :meth:`StatusChangeLogger.close` (or a ``with`` block).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from tampbt.bt.node import TreeNode
from tampbt.bt.status import IDLE, NodeStatus
from tampbt.bt.tree import Tree


class StatusChangeLogger:
    """Base class: override :meth:`callback`. ``show_idle`` includes X->IDLE transitions
    (on by default, as in BT.CPP 4.10); ``enabled`` pauses logging."""

    def __init__(self, tree: Tree, *, show_idle: bool = True) -> None:
        self.tree = tree
        self.show_idle = show_idle
        self.enabled = True
        self.first_timestamp = time.time()
        self._unsubscribe: Callable[[], None] | None = tree.subscribe(self._on_change)

    def _on_change(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                   status: NodeStatus) -> None:
        if self.enabled and (status is not IDLE or self.show_idle):
            self.callback(timestamp, node, prev, status)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Handle one transition (``timestamp`` in seconds since the epoch)."""
        raise NotImplementedError

    def flush(self) -> None:
        """Write out anything buffered."""

    def close(self) -> None:
        """Unsubscribe from the tree and flush."""
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        self.flush()

    def __enter__(self) -> StatusChangeLogger:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class CallbackLogger(StatusChangeLogger):
    """Forward every transition to ``fn(timestamp, node, prev, status)``."""

    def __init__(self, tree: Tree, fn: Callable[[float, TreeNode, NodeStatus, NodeStatus], Any],
                 *, show_idle: bool = True) -> None:
        self._fn = fn
        super().__init__(tree, show_idle=show_idle)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Call the function."""
        self._fn(timestamp, node, prev, status)


class TransitionRecorder(StatusChangeLogger):
    """Keep transitions in memory as ``(timestamp, uid, path, prev, status)`` tuples."""

    def __init__(self, tree: Tree, *, show_idle: bool = True) -> None:
        self.transitions: list[tuple[float, int, str, NodeStatus, NodeStatus]] = []
        super().__init__(tree, show_idle=show_idle)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Append."""
        self.transitions.append((timestamp, node.uid, node.path, prev, status))


class JsonLinesLogger(StatusChangeLogger):
    """One JSON object per transition: ``{"t", "uid", "path", "node", "from", "to"}``,
    ``t`` in seconds relative to the logger's creation."""

    def __init__(self, tree: Tree, target: str | Path | IO[str], *,
                 show_idle: bool = True) -> None:
        if isinstance(target, (str, Path)):
            self._stream: IO[str] = open(target, "w", encoding="utf-8")  # noqa: SIM115
            self._owned = True
        else:
            self._stream = target
            self._owned = False
        super().__init__(tree, show_idle=show_idle)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Write one line."""
        record = {"t": round(timestamp - self.first_timestamp, 6), "uid": node.uid,
                  "path": node.path, "node": node.registration_id, "from": prev.name,
                  "to": status.name}
        self._stream.write(json.dumps(record) + "\n")

    def flush(self) -> None:
        """Flush the stream."""
        self._stream.flush()

    def close(self) -> None:
        """Detach and close the file if this logger opened it."""
        super().close()
        if self._owned:
            self._stream.close()


def read_json_lines(path: str | Path) -> list[dict[str, Any]]:
    """Parse a file written by :class:`JsonLinesLogger`."""
    with open(path, encoding="utf-8") as stream:
        return [json.loads(line) for line in stream if line.strip()]
