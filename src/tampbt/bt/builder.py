"""Instantiate a :class:`Document` into a runnable tree, with BT.CPP's checks.

Mirrors BT.CPP's ``VerifyXML`` (known node types, child counts, naming rules) and
``createNodeFromXML`` / ``recursivelyCreateSubtree`` (port checks, blackboard entries
created with their port types, SubTree remapping and typed literals, uid and path
assignment). Every error is an :class:`~tampbt.errors.InputError` naming file and line.
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING, Any

from tampbt.bt import types as T
from tampbt.bt.blackboard import Blackboard, BlackboardError
from tampbt.bt.decorators import SubTreeNode
from tampbt.bt.factory import (
    NodeManifest,
    is_allowed_port_name,
    model_name_error,
    port_name_error,
)
from tampbt.bt.model import Document, NodeModel
from tampbt.bt.node import (
    INPUT,
    OUTPUT,
    POST_CONDITIONS,
    PRE_CONDITIONS,
    RESERVED_ATTRIBUTES,
    ControlNode,
    DecoratorNode,
    NodeConfig,
    NodeExecutionError,
    TreeNode,
    is_blackboard_pointer,
    remapped_key,
    strip_blackboard_pointer,
)
from tampbt.bt.script import Script, ScriptError
from tampbt.bt.status import NodeKind
from tampbt.bt.tree import SubtreeInstance, Tree
from tampbt.bt.xml_reader import V3_RENAMES
from tampbt.errors import InputError

if TYPE_CHECKING:
    from tampbt.bt.factory import Factory

MAX_DEPTH = 256
# defaults BT.CPP writes into a node's input ports when the XML leaves the port out
_SIMPLE_DEFAULTS = (str, int, float, bool, Enum)


def _error(message: str, n: NodeModel | None, hint: str | None = None,
           attribute: str | None = None) -> InputError:
    """An error at ``n``'s line, or at the line of its ``attribute`` when the start tag
    spreads over several lines."""
    line = n.line if n else None
    if n is not None and attribute is not None:
        line = n.attribute_lines.get(attribute, line)
    return InputError(message, file=n.file if n else None, line=line, hint=hint)


def verify_document(doc: Document, factory: Factory) -> None:
    """Structural checks of every tree (BT.CPP ``VerifyXML``)."""
    manifests = factory.manifests
    for tree in doc.trees.values():
        error = model_name_error(tree.id)
        where = NodeModel("BehaviorTree", line=tree.line, file=tree.file)
        if error is not None:
            raise _error(error, where)
        if tree.id in manifests:
            raise _error(f"The attribute [ID] of tag <BehaviorTree> must not use the name of a "
                         f"registered Node ('{tree.id}')", where)
        _verify_node(tree.root, factory, 1)  # BT.CPP: the BehaviorTree element is depth 0
    for model in doc.subtree_models.values():
        for port in model.ports:
            error = port_name_error(port.name)
            if error is not None:
                raise InputError(error, file=doc.file, line=model.line)


def _verify_node(n: NodeModel, factory: Factory, depth: int) -> None:
    if depth > MAX_DEPTH:
        raise _error(f"Maximum XML nesting depth exceeded (limit: {MAX_DEPTH}). The XML is "
                     "too deeply nested.", n)
    manifests = factory.manifests
    count = len(n.children)
    if n.subtree_id is not None:
        if count:
            raise _error(f"<SubTree> with ID '{n.subtree_id}' should not have any child", n)
        error = model_name_error(n.subtree_id)
        if error is not None:
            raise _error(error, n)
        if n.subtree_id in manifests:
            raise _error("The attribute [ID] of tag <SubTree> must not use the name of a "
                         f"registered Node ('{n.subtree_id}')", n)
        return
    if not n.explicit:
        error = model_name_error(n.id)
        if error is not None:
            raise _error(error, n)
    manifest = manifests.get(n.id)
    if manifest is None:
        renamed = V3_RENAMES.get(n.id)
        hint = (f"'{n.id}' is the format-3 name of {renamed}: BT.CPP 4 refuses it in every "
                "file, BTCPP_format=\"3\" included (it registers it only when built with "
                "USE_V3_COMPATIBLE_NAMES)" if renamed else
                "register it on the Factory, or check the spelling")
        raise _error(f"Node not recognized: {n.id}", n, hint=hint)
    kind = manifest.kind
    if kind is NodeKind.DECORATOR and count != 1:
        raise _error(f"The node '{n.id}' must have exactly 1 child (it has {count})", n)
    if kind is NodeKind.CONTROL and count == 0:
        raise _error(f"The node '{n.id}' must have 1 or more children", n)
    if n.id == "TryCatch" and count < 2:
        raise _error("The node 'TryCatch' must have at least 2 children", n)
    if kind in (NodeKind.ACTION, NodeKind.CONDITION) and count:
        raise _error(f"The node '{n.id}' must not have any child (it has {count})", n)
    for child in n.children:
        _verify_node(child, factory, depth + 1)


def build_tree(factory: Factory, doc: Document, blackboard: Blackboard,
               main_tree_id: str | None = None) -> Tree:
    """Verify ``doc`` and instantiate its main tree on ``blackboard``."""
    verify_document(doc, factory)
    tree_id = doc.resolve_main_tree_id(main_tree_id)
    if tree_id is None:
        raise InputError("[main_tree_to_execute] was not specified correctly", file=doc.file,
                         hint="add main_tree_to_execute=\"ID\" to <root>")
    if tree_id not in doc.trees:
        known = ", ".join(sorted(doc.trees)) or "none"
        raise InputError(f"unknown main tree '{tree_id}'", file=doc.file,
                         hint=f"trees in this document: {known}")
    tree = Tree(doc, factory)
    builder = Builder(tree)
    builder.create_subtree(tree_id, "", "", blackboard, None, set())
    tree._finish()
    return tree


class Builder:
    """Creates nodes into a :class:`Tree` (also used by ``Tree.replace_subtree``)."""

    def __init__(self, tree: Tree) -> None:
        self.tree = tree
        self.factory = tree.factory
        self.doc = tree.document
        self.new_subtrees: list[SubtreeInstance] = []

    def create_subtree(self, tree_id: str, instance_name: str, prefix: str, bb: Blackboard,
                       subtree_node: SubTreeNode | None, ancestors: set[str],
                       call: NodeModel | None = None) -> TreeNode:
        """Instantiate tree ``tree_id`` on ``bb``; attach it under ``subtree_node``."""
        if tree_id in ancestors:
            raise _error(f"Recursive behavior tree cycle detected: tree '{tree_id}' references "
                         "itself (directly or indirectly)", call)
        definition = self.doc.trees.get(tree_id)
        if definition is None:
            raise _error(f"Can't find a tree with name: {tree_id}", call,
                         hint="define a <BehaviorTree ID=...> with that ID or include its file")
        record = SubtreeInstance(instance_name, tree_id, bb, subtree_node, call)
        self.tree.subtrees.append(record)
        self.new_subtrees.append(record)
        if subtree_node is not None:
            subtree_node.instance = record
        ancestors = ancestors | {tree_id}
        root = self._recurse(definition.root, subtree_node, record, prefix, bb, ancestors, 0)
        record.root = root
        return root

    def _recurse(self, element: NodeModel, parent: TreeNode | None, record: SubtreeInstance,
                 prefix: str, bb: Blackboard, ancestors: set[str], depth: int) -> TreeNode:
        if depth > MAX_DEPTH:
            raise _error("Maximum XML nesting depth exceeded during tree instantiation "
                         f"(limit: {MAX_DEPTH}). The XML is too deeply nested.", element)
        node = self.create_node(element, bb, parent, prefix)
        record.nodes.append(node)
        if isinstance(node, SubTreeNode):
            self._instantiate_subtree_call(node, element, record, bb, ancestors)
        else:
            for child in element.children:
                self._recurse(child, node, record, prefix, bb, ancestors, depth + 1)
        return node

    def _instantiate_subtree_call(self, node: SubTreeNode, element: NodeModel,
                                  record: SubtreeInstance, bb: Blackboard,
                                  ancestors: set[str]) -> None:
        subtree_id = element.subtree_id
        assert subtree_id is not None
        new_bb = self.subtree_blackboard(element, bb)
        path = record.instance_name
        if path:
            path += "/"
        path += element.name if element.name is not None else f"{subtree_id}::{node.uid}"
        for sub in self.tree.subtrees:
            if sub.instance_name == path:
                raise _error(f"Duplicate SubTree path detected: '{path}'", element,
                             hint="give SubTree nodes under the same parent unique names")
        self.create_subtree(subtree_id, path, path + "/", new_bb, node, ancestors, element)

    def subtree_blackboard(self, element: NodeModel, bb: Blackboard) -> Blackboard:
        """A SubTree instance's blackboard: remapped keys, typed literals, autoremap."""
        new_bb = Blackboard(bb)
        remapping: dict[str, str] = {}
        autoremap = False
        for name, value in element.attributes.items():
            if value == "{=}":
                value = "{" + name + "}"
            if name == "_autoremap":
                try:
                    autoremap = T.parse_bool(value)
                except T.ConversionError:
                    raise _error(f"_autoremap must be true or false, not {value!r}",
                                 element) from None
                new_bb.autoremap = autoremap
                continue
            if not is_allowed_port_name(name):
                continue
            remapping[name] = value
        model = self.doc.subtree_models.get(element.subtree_id or "")
        if model is not None:
            for port in model.ports:
                if port.name not in remapping and not autoremap:
                    if port.default is None or port.default == "":
                        raise _error(f"In the <TreeNodesModel> the <Subtree ID=\""
                                     f"{element.subtree_id}\"> is defining a mandatory port "
                                     f"called [{port.name}], but you are not remapping it",
                                     element)
                    remapping[port.name] = port.default
        for name, value in remapping.items():
            if is_blackboard_pointer(value):
                new_bb.add_subtree_remapping(name, strip_blackboard_pointer(value))
            else:
                # A literal lives in the subtree's own blackboard, never autoremapped.
                new_bb.autoremap = False
                literal, tag = T.literal_to_typed(value)
                new_bb.set(name, literal, tag)
                new_bb.autoremap = autoremap
        return new_bb

    def create_node(self, element: NodeModel, bb: Blackboard, parent: TreeNode | None,
                    prefix: str) -> TreeNode:
        """One node (BT.CPP ``createNodeFromXML``)."""
        factory = self.factory
        is_subtree = element.subtree_id is not None
        type_id = element.subtree_id if is_subtree else element.id
        assert type_id is not None
        instance_name = element.instance_name if not is_subtree else (
            element.name if element.name is not None else type_id)
        _check_instance_name(instance_name, element)
        manifest = None if is_subtree else factory.manifests.get(type_id)
        port_remap, other = _split_attributes(element, manifest, type_id)
        tree = self.tree
        uid = tree._next_uid()
        path = prefix + instance_name
        if type_id == instance_name:
            path += f"::{uid}"
        config = NodeConfig(bb, uid=uid, path=path, manifest=manifest,
                            enums=dict(factory.scripting_enums), other_attributes=other)
        for name in PRE_CONDITIONS:
            if name in element.attributes:
                config.pre_conditions[name] = element.attributes[name]
        for name in POST_CONDITIONS:
            if name in element.attributes:
                config.post_conditions[name] = element.attributes[name]
        if is_subtree:
            node = self._subtree_node(type_id, instance_name, config, port_remap, element)
        else:
            assert manifest is not None
            node = self._leaf_node(manifest, instance_name, config, port_remap, bb, element)
        node.registration_id = "SubTree" if is_subtree else type_id
        node._wake = tree.wake_up
        node._pre = self._scripts(config.pre_conditions, PRE_CONDITIONS, element)
        node._post = self._scripts(config.post_conditions, POST_CONDITIONS, element)
        if tree._observers:
            node._set_observers(tuple(tree._observers))
        if parent is not None:
            if isinstance(parent, ControlNode):
                parent.add_child(node)
            elif isinstance(parent, DecoratorNode):
                parent.set_child(node)
        return node

    def _subtree_node(self, type_id: str, instance_name: str, config: NodeConfig,
                      port_remap: dict[str, str], element: NodeModel) -> TreeNode:
        """A ``<SubTree>`` node: its remappings are its input ports."""
        config.input_ports = port_remap
        config.manifest = self.factory.manifests["SubTree"]
        sub_manifest = self.factory.manifests["SubTree"]
        assert sub_manifest.builder is not None
        node = self._instantiate(sub_manifest.builder, instance_name, config, element)
        assert isinstance(node, SubTreeNode)
        node.subtree_id = type_id
        return node

    def _leaf_node(self, manifest: NodeManifest, instance_name: str, config: NodeConfig,
                   port_remap: dict[str, str], bb: Blackboard, element: NodeModel) -> TreeNode:
        """A registered node: blackboard entries of its ports, the remapped ports by
        direction, then the simple defaults of the ports left out."""
        try:
            self._create_port_entries(manifest, port_remap, bb)
        except BlackboardError as error:
            raise _error(str(error), element) from None
        for name, value in port_remap.items():
            direction = manifest.ports[name].direction
            if direction != OUTPUT:
                config.input_ports[name] = value
            if direction != INPUT:
                config.output_ports[name] = value
        for name, port in manifest.ports.items():
            if not port.has_default or not isinstance(port.default, _SIMPLE_DEFAULTS):
                continue
            default = port.default_string
            if not default:
                continue
            if port.direction != OUTPUT and name not in config.input_ports:
                config.input_ports[name] = default
            if port.direction != INPUT and name not in config.output_ports and \
                    is_blackboard_pointer(default):
                config.output_ports[name] = default
        assert manifest.builder is not None
        return self._instantiate(manifest.builder, instance_name, config, element)

    def _instantiate(self, builder: Any, name: str, config: NodeConfig,
                     element: NodeModel) -> TreeNode:
        try:
            node = builder(name, config)
        except (NodeExecutionError, ScriptError, BlackboardError) as error:
            raise _error(f"cannot create node '{config.path}': {error}", element) from None
        if not isinstance(node, TreeNode):
            raise _error(f"the builder of '{element.id}' did not return a TreeNode", element)
        return node

    def _create_port_entries(self, manifest: Any, port_remap: dict[str, str],
                             bb: Blackboard) -> None:
        # BT.CPP creates the entry of every {key} port at creation, typed by the port, and
        # refuses to connect two strongly typed ports of different types to one entry.
        for name, port in manifest.ports.items():
            raw = port_remap.get(name)
            if raw is None:
                continue
            key = remapped_key(name, raw)
            if key is None:
                continue
            entry = bb.get_entry(key)
            if entry is not None:
                port_tag = port.tag
                if entry.info is not None and port_tag is not None and \
                        entry.info != port_tag and entry.info != T.STRING:
                    raise BlackboardError(
                        f"The creation of the tree failed because the port [{key}] was "
                        f"initially created with type [{entry.info}] and, later type "
                        f"[{port_tag}] was used somewhere else.")
            else:
                bb.create_entry(key, port.tag)

    def _scripts(self, sources: dict[str, str], names: tuple[str, ...],
                 element: NodeModel) -> tuple[Script | None, ...] | None:
        if not sources:
            return None
        scripts: list[Script | None] = []
        for name in names:
            source = sources.get(name)
            if source is None:
                scripts.append(None)
                continue
            try:
                scripts.append(Script(source))
            except ScriptError as error:
                raise _error(f'Error in the script "{source}" of {name}: {error}',
                             element) from None
        return tuple(scripts)


def _check_instance_name(instance_name: str, element: NodeModel) -> None:
    for c in instance_name:
        if (ord(c) < 32 and c not in "\t\n\r") or ord(c) == 127:
            raise _error(f"Instance name '{instance_name}' contains invalid control "
                         f"character (ASCII {ord(c)})", element)


def _split_attributes(element: NodeModel, manifest: NodeManifest | None,
                      type_id: str) -> tuple[dict[str, str], dict[str, str]]:
    """The element's port remappings (each checked against the manifest's ports and
    their types) and its other, non-reserved attributes."""
    port_remap: dict[str, str] = {}
    other: dict[str, str] = {}
    for name, value in element.attributes.items():
        if is_allowed_port_name(name):
            if manifest is not None:
                _check_port(element, manifest, type_id, name, value)
            port_remap[name] = value
        elif name not in RESERVED_ATTRIBUTES:
            other[name] = value
    return port_remap, other


def _check_port(element: NodeModel, manifest: NodeManifest, type_id: str, name: str,
                value: str) -> None:
    port = manifest.ports.get(name)
    if port is None:
        declared = ", ".join(sorted(manifest.ports)) or "none"
        at = f" at line {element.line}" if element.attribute_lines else ""
        raise _error(f"a port with name [{name}] is found in the XML "
                     f"(<{element.id}>{at}) but not in the ports of its "
                     f"registered node type '{type_id}'", element,
                     hint=f"declared ports: {declared}", attribute=name)
    if not is_blackboard_pointer(value) and value not in ("=", "{=}") and \
            port.type is not None and T.can_convert_from_string(port.type):
        try:
            T.convert_from_string(value, port.type)
        except T.ConversionError:
            raise _error(f'The port with name "{name}" and value "{value}" can '
                         f"not be converted to {port.type_name}",
                         element, attribute=name) from None
