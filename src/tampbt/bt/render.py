"""Pictures of trees: a Unicode text tree with statuses, and PNG/SVG through graphviz.

Sequences are drawn as ``→``, fallbacks as ``?``, parallels as ``⇉``; conditions are
ellipses, actions boxes, decorators hexagons, SubTrees 3-D boxes. With a running tree,
nodes are coloured by status.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from tampbt.bt.factory import RegistrationError
from tampbt.bt.model import Document, NodeModel
from tampbt.bt.node import (
    NO_DEFAULT,
    ConditionNode,
    ControlNode,
    DecoratorNode,
    PortInfo,
    SyncActionNode,
    TreeNode,
)
from tampbt.bt.status import NodeKind, NodeStatus
from tampbt.bt.tree import Tree
from tampbt.errors import InputError, UsageError

if TYPE_CHECKING:
    from tampbt.bt.factory import Factory

SYMBOLS = {"Sequence": "→", "AsyncSequence": "→", "SequenceWithMemory": "→*",
           "SequenceStar": "→*", "ReactiveSequence": "⟳→", "Fallback": "?",
           "AsyncFallback": "?", "ReactiveFallback": "⟳?", "Parallel": "⇉", "ParallelAll": "⇉"}
STATUS_COLORS = {NodeStatus.IDLE: "white", NodeStatus.RUNNING: "#ffd966",
                 NodeStatus.SUCCESS: "#93c47d", NodeStatus.FAILURE: "#e06666",
                 NodeStatus.SKIPPED: "#cccccc"}
_STATUS_MARK = {NodeStatus.IDLE: "·", NodeStatus.RUNNING: "▶", NodeStatus.SUCCESS: "✔",
                NodeStatus.FAILURE: "✘", NodeStatus.SKIPPED: "⤼"}


def _label(registration_id: str, name: str | None) -> str:
    symbol = SYMBOLS.get(registration_id)
    if symbol is not None:
        return f"{symbol} {name}" if name and name != registration_id else symbol
    if name and name != registration_id:
        return f"{name} ({registration_id})"
    return registration_id


def tree_to_text(tree: Tree, *, statuses: bool = True) -> str:
    """The running tree as an indented Unicode drawing, one node per line."""
    lines: list[str] = []

    def walk(node: TreeNode, prefix: str, last: bool, top: bool) -> None:
        mark = f"{_STATUS_MARK[node.status]} " if statuses else ""
        text = _label(node.registration_id, node.name)
        if node.kind is NodeKind.SUBTREE:
            text = f"⊞ {node.name} [SubTree {getattr(node, 'subtree_id', '')}]"
        status = f"  {node.status.name}" if statuses else ""
        branch = "" if top else ("└── " if last else "├── ")
        lines.append(f"{prefix}{branch}{mark}{text}{status}")
        children = list(node.children_nodes())
        child_prefix = prefix if top else prefix + ("    " if last else "│   ")
        for i, child in enumerate(children):
            walk(child, child_prefix, i == len(children) - 1, False)

    walk(tree.root, "", True, True)
    return "\n".join(lines) + "\n"


def _kind_for(n: NodeModel, doc: Document, kinds: dict[str, NodeKind]) -> NodeKind:
    if n.subtree_id is not None:
        return NodeKind.SUBTREE
    if n.explicit:
        return NodeKind(n.explicit)
    if n.id in kinds:
        return kinds[n.id]
    if n.id in doc.node_models:
        return doc.node_models[n.id].kind
    if not n.children:
        # Without a registration, guess from the name (IsX / HasX / XCondition).
        if n.id.startswith(("Is", "Has")) or "Condition" in n.id:
            return NodeKind.CONDITION
        return NodeKind.ACTION
    return NodeKind.DECORATOR if len(n.children) == 1 else NodeKind.CONTROL


def _shape(kind: NodeKind) -> str:
    return {NodeKind.CONDITION: "ellipse", NodeKind.ACTION: "box",
            NodeKind.DECORATOR: "hexagon", NodeKind.SUBTREE: "box3d",
            NodeKind.CONTROL: "box"}[kind]


def to_graphviz(source: Document | Tree, *, main_tree_id: str | None = None,
                expand_subtrees: bool = True) -> Any:
    """A ``graphviz.Digraph`` of a document's main tree (SubTrees expanded inline) or of a
    running tree (coloured by status)."""
    import graphviz

    from tampbt.bt.factory import Factory

    kinds = {i: m.kind for i, m in Factory().manifests.items()}
    graph = graphviz.Digraph("bt", graph_attr={"rankdir": "TB", "nodesep": "0.25"},
                             node_attr={"fontname": "Helvetica", "fontsize": "11",
                                        "style": "filled", "fillcolor": "white"})
    counter = [0]

    def new_id() -> str:
        counter[0] += 1
        return f"n{counter[0]}"

    if isinstance(source, Tree):
        def add_runtime(node: TreeNode) -> str:
            gid = new_id()
            label = _label(node.registration_id, node.name)
            if node.kind is NodeKind.SUBTREE:
                label = f"{node.name}\n[{getattr(node, 'subtree_id', '')}]"
            graph.node(gid, label, shape=_shape(node.kind),
                       fillcolor=STATUS_COLORS[node.status])
            for child in node.children_nodes():
                graph.edge(gid, add_runtime(child))
            return gid

        add_runtime(source.root)
        return graph

    doc = source
    tree_id = doc.resolve_main_tree_id(main_tree_id)
    if tree_id is None or tree_id not in doc.trees:
        raise InputError(f"unknown main tree '{tree_id}'", file=doc.file)

    def add_model(n: NodeModel, stack: tuple[str, ...]) -> str:
        gid = new_id()
        kind = _kind_for(n, doc, kinds)
        if n.subtree_id is not None:
            label = f"{n.name or n.subtree_id}\n[{n.subtree_id}]"
        else:
            label = _label(n.id, n.name)
        graph.node(gid, label, shape=_shape(kind))
        if n.subtree_id is not None and expand_subtrees and n.subtree_id in doc.trees and \
                n.subtree_id not in stack:
            graph.edge(gid, add_model(doc.trees[n.subtree_id].root, (*stack, n.subtree_id)),
                       style="dashed")
        for child in n.children:
            graph.edge(gid, add_model(child, stack))
        return gid

    add_model(doc.trees[tree_id].root, (tree_id,))
    return graph


class _StubAction(SyncActionNode):
    """Stand-in for a node type known only from a TreeNodesModel (loads, never ticks)."""

    def tick(self) -> NodeStatus:  # pragma: no cover - never ticked
        raise RuntimeError("a load-check stand-in cannot be ticked")


class _StubCondition(ConditionNode):
    tick = _StubAction.tick


class _StubDecorator(DecoratorNode):
    tick = _StubAction.tick


class _StubControl(ControlNode):
    tick = _StubAction.tick


_STUBS: dict[NodeKind, type[TreeNode]] = {
    NodeKind.ACTION: _StubAction, NodeKind.CONDITION: _StubCondition,
    NodeKind.DECORATOR: _StubDecorator, NodeKind.CONTROL: _StubControl,
}


def check_loadable(doc: Document, factory: Factory | None = None, *,
                   main_tree_id: str | None = None) -> None:
    """Raise :class:`InputError` (file and line) unless ``doc``'s main tree can be created
    as BehaviorTree.CPP would: every node type known (registered on ``factory``, or declared
    in the document's TreeNodesModel), child counts, ports declared, SubTrees found,
    scripts valid. Nothing is ticked."""
    from tampbt.bt.blackboard import Blackboard
    from tampbt.bt.builder import build_tree
    from tampbt.bt.factory import Factory

    factory = factory if factory is not None else Factory()
    for model in doc.node_models.values():
        if model.id in factory.manifests or model.kind not in _STUBS:
            continue
        ports = [PortInfo(p.name, p.direction,
                          default=p.default if p.default is not None else NO_DEFAULT)
                 for p in model.ports]
        try:
            factory.register(_STUBS[model.kind], model.id, ports=ports)
        except RegistrationError as error:
            raise InputError(str(error), file=doc.file, line=model.line) from None
    build_tree(factory, doc, Blackboard(), main_tree_id)


def render(source: Document | Tree, output: str | Path, *, main_tree_id: str | None = None
           ) -> Path:
    """Write a PNG or SVG (by ``output``'s suffix) of a document or running tree."""
    output = Path(output)
    fmt = output.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg", "pdf", "dot"):
        raise UsageError(f"cannot render to '{output.suffix}'", hint="use .png or .svg")
    graph = to_graphviz(source, main_tree_id=main_tree_id)
    if fmt == "dot":
        output.write_text(graph.source, encoding="utf-8")
        return output
    output.write_bytes(graph.pipe(format=fmt))
    return output
