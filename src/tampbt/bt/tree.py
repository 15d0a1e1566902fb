"""A runnable tree: tick functions with BT.CPP 4.10 semantics, halting, observers and
runtime replacement of SubTree definitions."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from tampbt.bt.blackboard import Blackboard
from tampbt.bt.model import Document, NodeModel, TreeModel
from tampbt.bt.node import LogicError, NodeExecutionError, TreeNode, iter_tree
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SUCCESS, NodeStatus

if TYPE_CHECKING:
    from tampbt.bt.decorators import SubTreeNode
    from tampbt.bt.factory import Factory, NodeManifest

StatusCallback = Callable[[float, TreeNode, NodeStatus, NodeStatus], None]


class WakeUpSignal:
    """One flag shared by the whole tree: nodes emit it to ask for an immediate re-tick;
    ``tick_once`` consumes it; sleeping between ticks wakes up on it."""

    __slots__ = ("_event",)

    def __init__(self) -> None:
        self._event = threading.Event()

    def emit(self) -> None:
        """Set the flag (thread-safe)."""
        self._event.set()

    def consume(self) -> bool:
        """Clear the flag; True if it was set (BT.CPP ``waitFor(0)``)."""
        if self._event.is_set():
            self._event.clear()
            return True
        return False

    def wait_for(self, timeout: float) -> bool:
        """Sleep up to ``timeout`` seconds or until emitted; consumes the flag."""
        if self._event.wait(timeout):
            self._event.clear()
            return True
        return False

    @property
    def pending(self) -> bool:
        """Whether a wake-up is pending."""
        return self._event.is_set()


@dataclass(eq=False)
class SubtreeInstance:
    """One instantiated tree: the main tree (``instance_name`` ``""``) or a SubTree."""

    instance_name: str
    tree_id: str
    blackboard: Blackboard
    subtree_node: SubTreeNode | None = None
    call: NodeModel | None = None
    root: TreeNode | None = None
    nodes: list[TreeNode] = field(default_factory=list)


class Tree:
    """An instantiated behavior tree (create it with :class:`~tampbt.bt.factory.Factory`)."""

    def __init__(self, document: Document, factory: Factory) -> None:
        self.document = document
        self.factory = factory
        self.subtrees: list[SubtreeInstance] = []
        self.wake_up = WakeUpSignal()
        self._uid = 0
        self._observers: list[StatusCallback] = []
        self._nodes: list[TreeNode] | None = None

    def _next_uid(self) -> int:
        self._uid += 1
        return self._uid

    def _finish(self) -> None:
        self._nodes = None

    # -- structure -------------------------------------------------------------------------
    @property
    def root(self) -> TreeNode:
        """The root node of the main tree."""
        root = self.subtrees[0].root if self.subtrees else None
        if root is None:
            raise LogicError("Empty Tree")
        return root

    @property
    def blackboard(self) -> Blackboard:
        """The root blackboard."""
        return self.subtrees[0].blackboard

    root_blackboard = blackboard

    @property
    def manifests(self) -> dict[str, NodeManifest]:
        """The factory's manifests (node types this tree may use)."""
        return dict(self.factory.manifests)

    @property
    def nodes(self) -> list[TreeNode]:
        """Every node, DFS pre-order, SubTree contents right after their SubTree node."""
        if self._nodes is None:
            self._nodes = list(iter_tree(self.root))
        return self._nodes

    def __iter__(self) -> Iterator[TreeNode]:
        return iter(self.nodes)

    def node_by_path(self, path: str) -> TreeNode:
        """The node with this full path (``KeyError`` if none)."""
        for node in self.nodes:
            if node.path == path:
                return node
        raise KeyError(path)

    def find_nodes(self, name: str) -> list[TreeNode]:
        """Nodes whose instance name is ``name``."""
        return [n for n in self.nodes if n.name == name]

    def subtree(self, instance_name: str) -> SubtreeInstance:
        """The SubTree instance with this path (``""`` is the main tree)."""
        for sub in self.subtrees:
            if sub.instance_name == instance_name:
                return sub
        raise KeyError(instance_name)

    # -- ticking ---------------------------------------------------------------------------
    def tick_once(self) -> NodeStatus:
        """Tick the root; re-tick at once while RUNNING and a wake-up was emitted
        (BT.CPP ``tickOnce``). A completed root is reset to IDLE."""
        subtrees = self.subtrees
        root = subtrees[0].root if subtrees else None  # self.root, inlined
        if root is None:
            raise LogicError("Empty Tree")
        if root._inl:  # status = root.execute_tick(), inlined (see TreeNode._inl)
            try:
                status = root.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise root._wrap(error) from error
            if status is SUCCESS or status is FAILURE:
                root.status = IDLE  # stored and reset at once: nobody observes the root
                return status
            status = root._after_tick(status)
        else:
            status = root.execute_tick()
        if status is RUNNING:
            consume = self.wake_up.consume
            while status is RUNNING and consume():
                status = root.execute_tick()
        if status is SUCCESS or status is FAILURE:
            root.reset_status()
        elif status is IDLE:
            raise LogicError("the root node returned IDLE", node_path=root.path)
        return status

    def tick_exactly_once(self) -> NodeStatus:
        """Tick the root exactly once, ignoring wake-ups (BT.CPP ``tickExactlyOnce``)."""
        root = self.root
        status = root.execute_tick()
        if status is SUCCESS or status is FAILURE:
            root.reset_status()
        elif status is IDLE:
            raise LogicError("the root node returned IDLE", node_path=root.path)
        return status

    def tick_while_running(self, rate: float | None = None,
                           max_ticks: int | None = None) -> NodeStatus:
        """Tick until the root is no longer RUNNING.

        ``rate`` (Hz) sleeps ``1/rate`` s between ticks, cut short by a wake-up; ``None``
        ticks back to back (no sleep, no busy wait beyond the ticks themselves).
        ``max_ticks`` bounds the number of ``tick_once`` calls.
        """
        period = 1.0 / rate if rate else 0.0
        count = 0
        while True:
            status = self.tick_once()
            count += 1
            if status is not RUNNING or (max_ticks is not None and count >= max_ticks):
                return status
            if period > 0.0:
                self.wake_up.wait_for(period)

    def sleep(self, seconds: float) -> bool:
        """Sleep up to ``seconds``, returning early (True) on a wake-up."""
        return self.wake_up.wait_for(seconds)

    def halt_tree(self) -> None:
        """Halt the root, then every node (DFS pre-order), then reset the root
        (BT.CPP ``haltTree``: ``_onHalted`` runs on every node)."""
        root = self.root
        root.halt_node()
        for node in iter_tree(root):
            node.halt_node()
        root.reset_status()

    # -- observers -------------------------------------------------------------------------
    def subscribe(self, callback: StatusCallback) -> Callable[[], None]:
        """Call ``callback(timestamp, node, prev, status)`` on every status change of every
        node (also nodes created later by :meth:`replace_subtree`). Returns an
        unsubscribe function."""
        self._observers.append(callback)
        for node in self.nodes:
            node._set_observers((*node._obs, callback))

        def unsubscribe() -> None:
            if callback in self._observers:
                self._observers.remove(callback)
            for node in self.nodes:
                node._set_observers(tuple(cb for cb in node._obs if cb is not callback))

        return unsubscribe

    # -- runtime editing ---------------------------------------------------------------------
    def replace_subtree(self, tree_id: str, definition: str | NodeModel | TreeModel | Document
                        ) -> int:
        """Replace the definition of tree ``tree_id`` while the tree runs.

        Every SubTree instance of it is rebuilt from the new definition with the same
        remapping (a fresh SubTree blackboard); a RUNNING old instance is halted first
        (``on_halted`` / ``_onHalted`` run). The new definition is checked completely
        before anything changes. Returns the number of instances replaced.
        """
        from tampbt.bt.builder import Builder, verify_document

        new_doc = _definition_document(tree_id, definition)
        if tree_id == self.subtrees[0].tree_id:
            raise LogicError("replace_subtree cannot replace the main tree; create a new tree")
        staged = Document(trees=dict(self.document.trees), main_tree_id=self.document.main_tree_id,
                          node_models=dict(self.document.node_models),
                          subtree_models=dict(self.document.subtree_models),
                          format=self.document.format, file=self.document.file)
        staged.merge(new_doc)
        verify_document(staged, self.factory)
        targets = [s for s in self.subtrees if s.tree_id == tree_id and s.subtree_node is not None]
        # Instances nested in another target are rebuilt with their enclosing instance.
        outermost = [s for s in targets if not any(
            s.instance_name.startswith(o.instance_name + "/") for o in targets if o is not s)]
        old_document, self.document = self.document, staged
        saved = list(self.subtrees)

        def replaced(s: SubtreeInstance) -> bool:
            return any(s is o or s.instance_name.startswith(o.instance_name + "/")
                       for o in outermost)

        # Old instances leave the list while building, so their paths are free again.
        self.subtrees = [s for s in saved if not replaced(s)]
        builder = Builder(self)
        built: dict[int, tuple[TreeNode, list[SubtreeInstance]]] = {}
        try:
            for inst in outermost:
                node = inst.subtree_node
                assert node is not None and inst.call is not None
                parent_inst = self._enclosing_instance(inst)
                start = len(builder.new_subtrees)
                new_bb = builder.subtree_blackboard(inst.call, parent_inst.blackboard)
                builder.create_subtree(tree_id, inst.instance_name, inst.instance_name + "/",
                                       new_bb, None, self._ancestor_tree_ids(node), inst.call)
                records = builder.new_subtrees[start:]
                root = records[0].root
                assert root is not None
                built[id(inst)] = (root, records)
        except Exception:
            self.document = old_document
            self.subtrees = saved
            raise
        result: list[SubtreeInstance] = []
        for s in saved:
            if id(s) in built:
                result.extend(built[id(s)][1])
            elif not replaced(s):
                result.append(s)
        self.subtrees = result
        for inst in outermost:
            node = inst.subtree_node
            assert node is not None
            new_root, records = built[id(inst)]
            node.reset_child()  # halts a RUNNING old instance: on_halted and _onHalted run
            node.child = None
            node.set_child(new_root)
            records[0].subtree_node = node
            node.instance = records[0]
        self._nodes = None
        return len(outermost)

    def _enclosing_instance(self, inst: SubtreeInstance) -> SubtreeInstance:
        name = inst.instance_name
        parent_name = name.rsplit("/", 1)[0] if "/" in name else ""
        return self.subtree(parent_name)

    def _ancestor_tree_ids(self, node: TreeNode) -> set[str]:
        ids = {self.subtrees[0].tree_id}
        parent = node.parent
        while parent is not None:
            subtree_id = getattr(parent, "subtree_id", None)
            if subtree_id:
                ids.add(subtree_id)
            parent = parent.parent
        return ids

    def __repr__(self) -> str:
        return f"<Tree {self.subtrees[0].tree_id!r}: {len(self.nodes)} nodes>"


def _definition_document(tree_id: str, definition: Any) -> Document:
    from tampbt.bt.xml_reader import read_text

    if isinstance(definition, Document):
        doc = definition
    elif isinstance(definition, TreeModel):
        doc = Document(trees={tree_id: TreeModel(tree_id, definition.root, definition.line,
                                                 definition.file)})
    elif isinstance(definition, NodeModel):
        doc = Document(trees={tree_id: TreeModel(tree_id, definition)})
    elif isinstance(definition, str):
        doc = read_text(definition)
        if tree_id not in doc.trees and len(doc.trees) == 1:
            only = next(iter(doc.trees.values()))
            doc.trees = {tree_id: TreeModel(tree_id, only.root, only.line, only.file)}
    else:
        raise TypeError(f"cannot use {type(definition).__name__} as a tree definition")
    if tree_id not in doc.trees:
        raise LogicError(f"the new definition has no BehaviorTree with ID '{tree_id}'")
    doc.main_tree_id = None
    return doc
