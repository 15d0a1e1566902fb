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

from tampbt.bt.render import STATUS_COLORS
from tampbt.bt.shape import NodeRow, running_step, statuses_of, tree_shape

__all__ = ["NodeRow", "diagram_dot", "render_svg", "running_step", "statuses_of",
           "tree_shape"]

_COLORS = {status.name: color for status, color in STATUS_COLORS.items()}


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
