"""The node registry: which registration ID builds which node class, with which ports.

No global state: every :class:`Factory` starts with BT.CPP's built-in nodes and whatever
you register on it; trees it creates get fresh blackboards unless you pass one.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tampbt.bt import controls, decorators, leaves
from tampbt.bt.blackboard import Blackboard
from tampbt.bt.model import Document
from tampbt.bt.node import (
    RESERVED_ATTRIBUTES,
    NodeConfig,
    PortInfo,
    SimpleActionNode,
    SimpleConditionNode,
    TreeNode,
)
from tampbt.bt.status import NodeKind

if TYPE_CHECKING:
    from tampbt.bt.tree import Tree

NodeBuilder = Callable[[str, NodeConfig], TreeNode]

FORBIDDEN_CHARS = frozenset(" \t\n\r<>&\"'/\\:*?|.")


class RegistrationError(ValueError):
    """A node type cannot be registered (duplicate ID, bad name, bad port)."""


@dataclass
class NodeManifest:
    """What the factory knows about a registration ID."""

    registration_id: str
    kind: NodeKind
    ports: dict[str, PortInfo] = field(default_factory=dict)
    builder: NodeBuilder | None = None
    description: str = ""
    node_class: type[TreeNode] | None = None


def forbidden_char(name: str) -> str | None:
    """The first character BT.CPP forbids in model and port names, if any."""
    for c in name:
        if ord(c) >= 0x80:
            continue
        if ord(c) < 32 or ord(c) == 127 or c in FORBIDDEN_CHARS:
            return c
    return None


def model_name_error(name: str) -> str | None:
    """Why ``name`` is not a valid node type / tree ID, or ``None`` if it is."""
    if not name:
        return "Model/Node type name cannot be empty"
    if name in ("Root", "root"):
        return "'Root' is a reserved name and cannot be used as a node type"
    c = forbidden_char(name)
    if c is not None:
        return f"Model name '{name}' contains forbidden character {c!r}"
    return None


def port_name_error(name: str) -> str | None:
    """Why ``name`` is not a valid port name, or ``None`` if it is."""
    if not name:
        return "Port name cannot be empty"
    if name[0].isdigit():
        return f"Port name '{name}' cannot start with a digit"
    c = forbidden_char(name)
    if c is not None:
        return f"Port name '{name}' contains forbidden character {c!r}"
    if name in RESERVED_ATTRIBUTES:
        return f"Port name '{name}' is a reserved attribute name"
    return None


def is_allowed_port_name(name: str) -> bool:
    """BT.CPP ``IsAllowedPortName``: starts with a letter, no forbidden char, not reserved."""
    return bool(name) and name[0].isalpha() and forbidden_char(name) is None and \
        name not in RESERVED_ATTRIBUTES


_BUILTINS: tuple[tuple[str, type[TreeNode]], ...] = (
    ("Fallback", controls.Fallback),
    ("AsyncFallback", controls.AsyncFallback),
    ("Sequence", controls.Sequence),
    ("AsyncSequence", controls.AsyncSequence),
    ("SequenceWithMemory", controls.SequenceWithMemory),
    ("Parallel", controls.Parallel),
    ("ParallelAll", controls.ParallelAll),
    ("ReactiveSequence", controls.ReactiveSequence),
    ("ReactiveFallback", controls.ReactiveFallback),
    ("IfThenElse", controls.IfThenElse),
    ("WhileDoElse", controls.WhileDoElse),
    ("TryCatch", controls.TryCatch),
    ("Inverter", decorators.Inverter),
    ("RetryUntilSuccessful", decorators.RetryUntilSuccessful),
    ("KeepRunningUntilFailure", decorators.KeepRunningUntilFailure),
    ("Repeat", decorators.Repeat),
    ("Timeout", decorators.Timeout),
    ("Delay", decorators.Delay),
    ("RunOnce", decorators.RunOnce),
    ("ForceSuccess", decorators.ForceSuccess),
    ("ForceFailure", decorators.ForceFailure),
    ("Precondition", decorators.Precondition),
    ("AlwaysSuccess", leaves.AlwaysSuccess),
    ("AlwaysFailure", leaves.AlwaysFailure),
    ("Script", leaves.ScriptAction),
    ("ScriptCondition", leaves.ScriptCondition),
    ("SetBlackboard", leaves.SetBlackboard),
    ("UnsetBlackboard", leaves.UnsetBlackboard),
    ("Sleep", leaves.Sleep),
    ("SubTree", decorators.SubTreeNode),
    ("Switch2", controls.Switch2),
    ("Switch3", controls.Switch3),
    ("Switch4", controls.Switch4),
    ("Switch5", controls.Switch5),
    ("Switch6", controls.Switch6),
    ("LoopInt", decorators.LoopInt),
    ("LoopBool", decorators.LoopBool),
    ("LoopDouble", decorators.LoopDouble),
    ("LoopString", decorators.LoopString),
    ("WasEntryUpdated", leaves.WasEntryUpdated),
    ("SkipUnlessUpdated", decorators.SkipUnlessUpdated),
    ("WaitValueUpdate", decorators.WaitValueUpdate),
)

#: Registration IDs every factory starts with.
BUILTIN_IDS: frozenset[str] = frozenset(name for name, _ in _BUILTINS)


class Factory:
    """Registry of node types; creates trees from XML or a :class:`Document`."""

    def __init__(self) -> None:
        self._manifests: dict[str, NodeManifest] = {}
        self._enums: dict[str, int] = {}
        self._documents: list[Document] = []
        for registration_id, cls in _BUILTINS:
            self._add(NodeManifest(registration_id, cls.KIND, _ports_of(cls), cls,
                                   (cls.__doc__ or "").strip().split("\n")[0], cls))
        self._builtin_ids = frozenset(self._manifests)

    # -- registration --------------------------------------------------------------------
    def register(self, node_class: type[TreeNode], registration_id: str | None = None, *,
                 ports: Sequence[PortInfo] | None = None, **kwargs: Any) -> NodeManifest:
        """Register a node class under ``registration_id`` (default: the class name).

        ``ports`` overrides the class-level ``ports``; ``kwargs`` are passed to the
        constructor after ``(name, config)``, e.g. a robot backend.
        """
        if not (isinstance(node_class, type) and issubclass(node_class, TreeNode)):
            raise RegistrationError(f"{node_class!r} is not a TreeNode subclass")
        registration_id = registration_id or node_class.__name__
        port_map = _port_map(ports if ports is not None else node_class.provided_ports())

        def build(name: str, config: NodeConfig) -> TreeNode:
            return node_class(name, config, **kwargs)

        doc = (node_class.__doc__ or "").strip().split("\n")[0]
        return self.register_builder(NodeManifest(registration_id, node_class.KIND, port_map,
                                                  build, doc, node_class))

    def register_builder(self, manifest: NodeManifest) -> NodeManifest:
        """Register a manifest whose ``builder(name, config)`` creates the node."""
        error = model_name_error(manifest.registration_id)
        if error is not None:
            raise RegistrationError(error)
        if manifest.registration_id in self._manifests:
            raise RegistrationError(f"ID [{manifest.registration_id}] already registered")
        if manifest.builder is None:
            raise RegistrationError("a manifest needs a builder")
        for name in manifest.ports:
            error = port_name_error(name)
            if error is not None:
                raise RegistrationError(f"{manifest.registration_id}: {error}")
        self._add(manifest)
        return manifest

    def register_simple_condition(self, registration_id: str, fn: Callable[[TreeNode], Any],
                                  ports: Sequence[PortInfo] = ()) -> NodeManifest:
        """Register ``fn(node) -> NodeStatus | bool`` as a condition."""
        def build(name: str, config: NodeConfig) -> TreeNode:
            return SimpleConditionNode(name, config, fn)

        return self.register_builder(NodeManifest(registration_id, NodeKind.CONDITION,
                                                  _port_map(ports), build,
                                                  (fn.__doc__ or "").strip()))

    def register_simple_action(self, registration_id: str, fn: Callable[[TreeNode], Any],
                               ports: Sequence[PortInfo] = ()) -> NodeManifest:
        """Register ``fn(node) -> NodeStatus | bool`` as a synchronous action."""
        def build(name: str, config: NodeConfig) -> TreeNode:
            return SimpleActionNode(name, config, fn)

        return self.register_builder(NodeManifest(registration_id, NodeKind.ACTION,
                                                  _port_map(ports), build,
                                                  (fn.__doc__ or "").strip()))

    def unregister(self, registration_id: str) -> bool:
        """Remove a registration; built-ins cannot be removed."""
        if registration_id in self._builtin_ids:
            raise RegistrationError(f"You can not remove the builtin registration ID "
                                    f"[{registration_id}]")
        return self._manifests.pop(registration_id, None) is not None

    def register_scripting_enum(self, name: str, value: int) -> None:
        """Make ``name`` usable in scripts as the number ``value``."""
        self._enums[name] = int(value)

    def register_scripting_enums(self, enum_class: type[Enum]) -> None:
        """Register every member of an ``Enum`` (its name, its int value)."""
        for member in enum_class:
            self.register_scripting_enum(member.name, int(member.value))

    def _add(self, manifest: NodeManifest) -> None:
        self._manifests[manifest.registration_id] = manifest

    # -- queries ---------------------------------------------------------------------------
    @property
    def manifests(self) -> Mapping[str, NodeManifest]:
        """Registration ID -> manifest (read-only view)."""
        return self._manifests

    @property
    def builtin_ids(self) -> frozenset[str]:
        """The IDs registered by default."""
        return self._builtin_ids

    @property
    def scripting_enums(self) -> Mapping[str, int]:
        """Registered scripting enums."""
        return self._enums

    def tree_nodes_model_xml(self, include_builtin: bool = False) -> str:
        """A TreeNodesModel document of the registered types (for Groot2)."""
        from tampbt.bt.xml_writer import write_tree_nodes_model

        ids = [i for i in self._manifests if include_builtin or i not in self._builtin_ids]
        return write_tree_nodes_model(self._manifests, ids)

    def write_xml(self, document: Document, *, format: int = 4) -> str:
        """Serialise ``document`` with a TreeNodesModel for this factory's custom nodes."""
        from tampbt.bt.xml_writer import write_document

        return write_document(document, format=format, manifests=self._manifests,
                              builtin_ids=self._builtin_ids)

    # -- tree definitions --------------------------------------------------------------------
    def register_behavior_tree_from_text(self, xml: str) -> None:
        """Remember the trees of an XML text for :meth:`create_tree`."""
        from tampbt.bt.xml_reader import read_text

        self._documents.append(read_text(xml))

    def register_behavior_tree_from_file(self, path: str | Path) -> None:
        """Remember the trees of an XML file for :meth:`create_tree`."""
        from tampbt.bt.xml_reader import read_file

        self._documents.append(read_file(path))

    def registered_behavior_trees(self) -> list[str]:
        """IDs of the trees remembered by ``register_behavior_tree_from_*``."""
        return [tree_id for doc in self._documents for tree_id in doc.trees]

    def _with_registered(self, document: Document) -> Document:
        if not self._documents:
            return document
        merged = Document(format=document.format, file=document.file,
                          main_tree_id=document.main_tree_id)
        for doc in self._documents:
            merged.merge(doc)
        merged.merge(document)
        return merged

    # -- tree creation -------------------------------------------------------------------------
    def create_tree_from_document(self, document: Document, blackboard: Blackboard | None = None,
                                  main_tree_id: str | None = None) -> Tree:
        """Instantiate ``document`` into a runnable :class:`~tampbt.bt.tree.Tree`."""
        from tampbt.bt.builder import build_tree

        return build_tree(self, self._with_registered(document),
                          blackboard if blackboard is not None else Blackboard(), main_tree_id)

    def create_tree_from_text(self, xml: str, blackboard: Blackboard | None = None,
                              main_tree_id: str | None = None, *,
                              file: str | Path | None = None) -> Tree:
        """Parse XML text and instantiate its main tree (or ``main_tree_id``)."""
        from tampbt.bt.xml_reader import read_text

        return self.create_tree_from_document(read_text(xml, file=file), blackboard,
                                              main_tree_id)

    def create_tree_from_file(self, path: str | Path, blackboard: Blackboard | None = None,
                              main_tree_id: str | None = None) -> Tree:
        """Parse an XML file and instantiate its main tree (or ``main_tree_id``)."""
        from tampbt.bt.xml_reader import read_file

        return self.create_tree_from_document(read_file(path), blackboard, main_tree_id)

    def create_tree(self, tree_id: str, blackboard: Blackboard | None = None) -> Tree:
        """Instantiate a tree remembered by ``register_behavior_tree_from_*``."""
        return self.create_tree_from_document(Document(), blackboard, tree_id)


def _ports_of(cls: type[TreeNode]) -> dict[str, PortInfo]:
    return _port_map(cls.provided_ports())


def _port_map(ports: Iterable[PortInfo]) -> dict[str, PortInfo]:
    out: dict[str, PortInfo] = {}
    for port in ports:
        if not isinstance(port, PortInfo):
            raise RegistrationError(f"ports must be PortInfo (input_port(...)), got {port!r}")
        if port.name in out:
            raise RegistrationError(f"port [{port.name}] declared twice")
        out[port.name] = port
    return out
