"""The behavior tree as the browser view draws it.

A tree is kept as its *shape* (one row per node: uid, parent uid, label, graphviz shape,
name), so a live run and a replay draw from the same data: the live view takes the shape
of the running :class:`~tampbt.bt.Tree`, a replay reads it from ``states.jsonl`` and the
statuses from ``trace-N.jsonl``. The diagram shows the Task Level Behavior with every plan
step as one box and only the running step's Action Level Behavior opened, coloured by
status (the colours of ``tampbt render``), so it stays readable in a side panel.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from tampbt.bt import NodeStatus, Tree, TreeNode
from tampbt.bt.render import STATUS_COLORS, SYMBOLS
from tampbt.bt.status import NodeKind

__all__ = ["NodeRow", "diagram_dot", "render_svg", "running_step", "statuses_of",
           "tree_shape"]

_SHAPES = {NodeKind.CONDITION: "ellipse", NodeKind.ACTION: "box",
           NodeKind.DECORATOR: "hexagon", NodeKind.SUBTREE: "box3d",
           NodeKind.CONTROL: "box"}
_COLORS = {status.name: color for status, color in STATUS_COLORS.items()}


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


def diagram_dot(rows: Iterable[NodeRow], statuses: Mapping[int, str], *,
                collapsed: Iterable[str] = (), focus: str | None = None) -> str:
    """Graphviz source of the tree: nodes named in ``collapsed`` (the plan steps) are
    drawn closed except ``focus`` (the running step)."""
    rows = list(rows)
    closed = set(collapsed) - {focus}
    children: dict[int | None, list[NodeRow]] = {}
    for row in rows:
        children.setdefault(row.parent, []).append(row)
    lines = ['digraph bt {', 'rankdir=TB; nodesep=0.15; ranksep=0.3;',
             'node [fontname="Helvetica", fontsize=10, style=filled, margin="0.06,0.03"];']

    def quoted(text: str) -> str:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'

    def add(row: NodeRow) -> None:
        color = _COLORS.get(statuses.get(row.uid, "IDLE"), "white")
        pen = ', penwidth=2.5' if row.name == focus else ""
        lines.append(f'n{row.uid} [label={quoted(row.label)}, shape={row.shape}, '
                     f'fillcolor="{color}"{pen}];')
        if row.name in closed:
            return
        for child in children.get(row.uid, []):
            lines.append(f"n{row.uid} -> n{child.uid};")
            add(child)

    for root in children.get(None, []):
        add(root)
    lines.append("}")
    return "\n".join(lines)


def render_svg(dot: str) -> str:
    """The SVG of graphviz source ``dot``, scaled to the width of its panel."""
    import graphviz

    svg = graphviz.Source(dot).pipe(format="svg").decode("utf-8")
    svg = svg[svg.find("<svg"):]  # no XML prolog or DOCTYPE inside HTML
    # the panel sets the width; the viewBox keeps the proportions
    return re.sub(r'<svg width="[^"]*" height="[^"]*"', '<svg width="100%"', svg, count=1)
