"""The tree model: what a BehaviorTree.CPP XML document says, independent of execution.

The reader produces it, the writer serialises it, the builder instantiates it into a
runnable :class:`~tampbt.bt.tree.Tree`. Programs (e.g. a planner) build it directly with
:func:`node` / :func:`subtree` and :meth:`Document.add_tree`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from tampbt.bt.status import NodeKind


@dataclass
class NodeModel:
    """One node element.

    ``id`` is the registration ID (``"SubTree"`` for SubTree calls, whose tree is
    ``subtree_id``); ``attributes`` holds every XML attribute except ``ID``, in order
    (``name``, ports, ``_skipIf`` & co, ``_autoremap``). ``explicit`` records the explicit
    syntax (``<Action ID="X"/>``) so that a round trip keeps it.
    """

    id: str
    attributes: dict[str, str] = field(default_factory=dict)
    children: list[NodeModel] = field(default_factory=list)
    subtree_id: str | None = None
    explicit: str | None = None
    line: int | None = None
    file: str | None = None
    attribute_lines: dict[str, int] = field(default_factory=dict, compare=False, repr=False)
    """Line of each attribute of a start tag spread over several lines (else empty)."""

    @property
    def name(self) -> str | None:
        """The ``name`` attribute, if any."""
        return self.attributes.get("name")

    @property
    def instance_name(self) -> str:
        """``name`` or, as BT.CPP, the registration ID (the tree ID for a SubTree)."""
        name = self.attributes.get("name")
        if name is not None:
            return name
        return self.id

    def walk(self) -> Iterator[NodeModel]:
        """This node and its descendants, pre-order."""
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass
class TreeModel:
    """A ``<BehaviorTree ID=...>`` element and its single root node."""

    id: str
    root: NodeModel
    line: int | None = None
    file: str | None = None


@dataclass
class PortModel:
    """A port declared in a TreeNodesModel (``<input_port name= type= default=>``)."""

    name: str
    direction: str = "input"
    type: str | None = None
    default: str | None = None
    description: str = ""


@dataclass
class NodeTypeModel:
    """A TreeNodesModel entry: a custom node type or a SubTree and its ports."""

    kind: NodeKind
    id: str
    ports: list[PortModel] = field(default_factory=list)
    line: int | None = None


@dataclass
class Document:
    """A whole BehaviorTree.CPP document (includes resolved into ``trees``)."""

    trees: dict[str, TreeModel] = field(default_factory=dict)
    main_tree_id: str | None = None
    node_models: dict[str, NodeTypeModel] = field(default_factory=dict)
    subtree_models: dict[str, NodeTypeModel] = field(default_factory=dict)
    format: int = 4
    file: str | None = None

    def add_tree(self, tree_id: str, root: NodeModel, *, main: bool = False) -> TreeModel:
        """Add (or replace) a tree definition; ``main=True`` makes it the main tree."""
        tree = TreeModel(tree_id, root)
        self.trees[tree_id] = tree
        if main or self.main_tree_id is None:
            self.main_tree_id = tree_id
        return tree

    def resolve_main_tree_id(self, requested: str | None = None) -> str | None:
        """The tree to execute: ``requested``, else ``main_tree_to_execute``, else the
        only tree; ``None`` when ambiguous."""
        if requested:
            return requested
        if self.main_tree_id:
            return self.main_tree_id
        if len(self.trees) == 1:
            return next(iter(self.trees))
        return None

    def merge(self, other: Document) -> None:
        """Add the trees and models of ``other`` (an included document)."""
        self.trees.update(other.trees)
        self.node_models.update(other.node_models)
        self.subtree_models.update(other.subtree_models)


def node(node_id: str, *children: NodeModel, **attributes: str) -> NodeModel:
    """Build a node model: ``node("Sequence", node("MyAction", goal="{g}"), name="s")``.

    Attributes that are not Python identifiers (``_skipIf`` is fine) can be passed with
    ``**{"...": ...}``.
    """
    return NodeModel(node_id, dict(attributes), list(children))


def subtree(tree_id: str, **attributes: str) -> NodeModel:
    """Build a SubTree call: ``subtree("Pick", name="pick", obj="{target}")``."""
    return NodeModel("SubTree", dict(attributes), [], subtree_id=tree_id)
