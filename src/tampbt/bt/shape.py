"""The shape of a running tree: one row per node (uid, parent uid, label, graphviz shape,
name), the statuses of its nodes, and the plan step whose Action Level Behavior runs.

A run records these (``execution/record.py``: ``states.jsonl``) and the browser view draws
from them (``view/diagram.py``), so the shape is a ``bt`` concept that both import.
"""

from __future__ import annotations

from dataclasses import dataclass

from tampbt.bt.node import TreeNode
from tampbt.bt.render import SYMBOLS
from tampbt.bt.status import NodeKind, NodeStatus
from tampbt.bt.tree import Tree

__all__ = ["NodeRow", "running_step", "statuses_of", "tree_shape"]

_SHAPES = {NodeKind.CONDITION: "ellipse", NodeKind.ACTION: "box",
           NodeKind.DECORATOR: "hexagon", NodeKind.SUBTREE: "box3d",
           NodeKind.CONTROL: "box"}


@dataclass(frozen=True)
class NodeRow:
    """One node of a tree's shape."""

    uid: int
    parent: int | None
    label: str
    shape: str
    name: str

    def to_json(self) -> list:
        """The compact form written in ``states.jsonl``."""
        return [self.uid, self.parent, self.label, self.shape, self.name]

    @staticmethod
    def from_json(row: list) -> NodeRow:
        """Inverse of :meth:`to_json`."""
        uid, parent, label, shape, name = row
        return NodeRow(int(uid), None if parent is None else int(parent), str(label),
                       str(shape), str(name))


def _label(node: TreeNode) -> str:
    if node.kind is NodeKind.SUBTREE:
        return node.name or str(getattr(node, "subtree_id", ""))
    symbol = SYMBOLS.get(node.registration_id)
    name = node.name
    if symbol is not None:
        return f"{symbol} {name}" if name and name != node.registration_id else symbol
    if name and name != node.registration_id:
        return f"{name}\n({node.registration_id})"
    return node.registration_id


def tree_shape(tree: Tree) -> list[NodeRow]:
    """The rows of ``tree``, depth first from the root."""
    rows: list[NodeRow] = []

    def walk(node: TreeNode, parent: int | None) -> None:
        rows.append(NodeRow(node.uid, parent, _label(node), _SHAPES[node.kind],
                            node.name or ""))
        for child in node.children_nodes():
            walk(child, node.uid)

    walk(tree.root, None)
    return rows


def statuses_of(tree: Tree) -> dict[int, str]:
    """uid -> status name of every node that is not IDLE."""
    return {n.uid: n.status.name for n in tree.nodes if n.status is not NodeStatus.IDLE}


def running_step(tree: Tree, step_names: list[str]) -> int | None:
    """1-based index of the plan step whose Action Level Behavior is RUNNING (the first
    one), or None. This is the step being executed: the task level may already count the
    next one (a pick's lift still runs once the object is held)."""
    running = {n.name for n in tree.nodes
               if n.kind is NodeKind.SUBTREE and n.status is NodeStatus.RUNNING}
    for i, name in enumerate(step_names, 1):
        if name in running:
            return i
    return None
