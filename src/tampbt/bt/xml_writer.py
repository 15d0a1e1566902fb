"""Write a :class:`Document` (or a running tree) as BehaviorTree.CPP XML.

Output is deterministic (attribute order as in the model, two-space indent), so writing,
reading and writing again gives the same text. A ``<TreeNodesModel>`` lists every custom
node type and SubTree with its ports, which is what Groot2 needs to show them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any, Protocol

from tampbt.bt.model import Document, NodeModel, NodeTypeModel, PortModel
from tampbt.bt.status import NodeKind

if TYPE_CHECKING:
    from tampbt.bt.tree import Tree

_DIRECTION_TAG = {"input": "input_port", "output": "output_port", "inout": "inout_port"}
_V3_RENAMES = {"SequenceWithMemory": "SequenceStar"}


class _Manifest(Protocol):
    @property
    def kind(self) -> NodeKind: ...

    @property
    def ports(self) -> Mapping[str, Any]: ...


def escape(text: str) -> str:
    """Escape an attribute value or text for double-quoted XML."""
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;").replace("\n", "&#10;").replace("\r", "&#13;")
            .replace("\t", "&#9;"))


def _attrs(pairs: Iterable[tuple[str, str]]) -> str:
    return "".join(f' {k}="{escape(v)}"' for k, v in pairs)


def _port_model_from_info(info: Any) -> PortModel:
    default = info.default_string if info.has_default else None
    return PortModel(info.name, info.direction, info.type_name, default, info.description)


def _write_model_entry(out: list[str], model: NodeTypeModel, indent: str) -> None:
    head = f"{indent}<{model.kind.value}{_attrs([('ID', model.id)])}"
    if not model.ports:
        out.append(head + "/>")
        return
    out.append(head + ">")
    for port in model.ports:
        pairs = [("name", port.name)]
        if port.type:
            pairs.append(("type", port.type))
        if port.default is not None:
            pairs.append(("default", port.default))
        tag = _DIRECTION_TAG[port.direction]
        if port.description:
            out.append(f"{indent}  <{tag}{_attrs(pairs)}>{escape(port.description)}</{tag}>")
        else:
            out.append(f"{indent}  <{tag}{_attrs(pairs)}/>")
    out.append(f"{indent}</{model.kind.value}>")


def models_for_document(doc: Document, manifests: Mapping[str, _Manifest] | None = None,
                        builtin_ids: Iterable[str] = ()) -> list[NodeTypeModel]:
    """TreeNodesModel entries for every custom node type used in ``doc`` and every SubTree
    (sorted by ID). Ports come from the factory's manifests when given, else from the
    document's own TreeNodesModel."""
    builtin = set(builtin_ids)
    used: set[str] = set()
    for tree in doc.trees.values():
        for n in tree.root.walk():
            if n.subtree_id is None and n.id not in builtin:
                used.add(n.id)
    out: list[NodeTypeModel] = []
    for node_id in sorted(used):
        manifest = manifests.get(node_id) if manifests is not None else None
        if manifest is not None:
            ports = [_port_model_from_info(p) for _, p in sorted(manifest.ports.items())]
            out.append(NodeTypeModel(manifest.kind, node_id, ports))
        elif node_id in doc.node_models:
            out.append(doc.node_models[node_id])
    for tree_id in sorted(doc.trees):
        if tree_id == doc.main_tree_id and tree_id not in doc.subtree_models:
            continue
        out.append(doc.subtree_models.get(tree_id) or _infer_subtree_model(doc, tree_id))
    return out


def _infer_subtree_model(doc: Document, tree_id: str) -> NodeTypeModel:
    # A port is declared only if every call site remaps it: a port in the model without a
    # default is mandatory, and BT.CPP rejects call sites that omit it.
    sites = [n for t in doc.trees.values() for n in t.root.walk() if n.subtree_id == tree_id]
    names: set[str] | None = None
    for site in sites:
        if site.attributes.get("_autoremap", "false").lower() in ("true", "1"):
            continue
        keys = {k for k in site.attributes if k[:1].isalpha() and k != "name"}
        names = keys if names is None else names & keys
    ports = [PortModel(name, "inout") for name in sorted(names or ())]
    return NodeTypeModel(NodeKind.SUBTREE, tree_id, ports)


def _write_node(out: list[str], n: NodeModel, indent: str, fmt: int) -> None:
    if n.subtree_id is not None:
        attributes = dict(n.attributes)
        tag = "SubTree"
        if fmt == 3:
            autoremap = attributes.pop("_autoremap", None)
            literals = any(not (v.startswith("{") and v.endswith("}"))
                           for k, v in attributes.items() if k != "name")
            if literals:
                tag = "SubTreePlus"
                if autoremap is not None:
                    attributes["__autoremap"] = autoremap
            else:
                attributes = {k: (v if k == "name" else v[1:-1]) for k, v in attributes.items()}
                if autoremap is not None and autoremap.lower() in ("true", "1"):
                    attributes["__shared_blackboard"] = "true"
        pairs = [("ID", n.subtree_id), *attributes.items()]
        out.append(f"{indent}<{tag}{_attrs(pairs)}/>")
        return
    node_id = _V3_RENAMES.get(n.id, n.id) if fmt == 3 else n.id
    if n.explicit:
        tag = n.explicit
        pairs = [("ID", node_id), *n.attributes.items()]
    else:
        tag = node_id
        pairs = list(n.attributes.items())
    if not n.children:
        out.append(f"{indent}<{tag}{_attrs(pairs)}/>")
        return
    out.append(f"{indent}<{tag}{_attrs(pairs)}>")
    for child in n.children:
        _write_node(out, child, indent + "  ", fmt)
    out.append(f"{indent}</{tag}>")


def write_document(doc: Document, *, format: int = 4,
                   manifests: Mapping[str, _Manifest] | None = None,
                   builtin_ids: Iterable[str] | None = None,
                   include_models: bool = True) -> str:
    """Serialise ``doc`` as BT.CPP XML (``format`` 4 or 3).

    With ``include_models`` a TreeNodesModel lists the custom nodes (from ``manifests``
    when given) and SubTrees. ``builtin_ids`` defaults to BT.CPP's built-in node IDs.
    """
    if format not in (3, 4):
        raise ValueError("format must be 3 or 4")
    if builtin_ids is None:
        from tampbt.bt.factory import BUILTIN_IDS

        builtin_ids = BUILTIN_IDS
    root_attrs = [("BTCPP_format", str(format))]
    if doc.main_tree_id:
        root_attrs.append(("main_tree_to_execute", doc.main_tree_id))
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<root{_attrs(root_attrs)}>"]
    for tree in doc.trees.values():
        out.append(f'  <BehaviorTree{_attrs([("ID", tree.id)])}>')
        _write_node(out, tree.root, "    ", format)
        out.append("  </BehaviorTree>")
    if include_models:
        models = models_for_document(doc, manifests, builtin_ids)
        if models:
            out.append("  <TreeNodesModel>")
            for model in models:
                _write_model_entry(out, model, "    ")
            out.append("  </TreeNodesModel>")
    out.append("</root>")
    return "\n".join(out) + "\n"


def write_tree_nodes_model(manifests: Mapping[str, _Manifest], ids: Iterable[str]) -> str:
    """A ``<root><TreeNodesModel>`` document for the given registration IDs (BT.CPP
    ``writeTreeNodesModelXML``)."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>', '<root BTCPP_format="4">',
           "  <TreeNodesModel>"]
    for node_id in sorted(ids):
        manifest = manifests[node_id]
        ports = [_port_model_from_info(p) for _, p in sorted(manifest.ports.items())]
        _write_model_entry(out, NodeTypeModel(manifest.kind, node_id, ports), "    ")
    out += ["  </TreeNodesModel>", "</root>"]
    return "\n".join(out) + "\n"


def write_tree_instance(tree: Tree, *, add_metadata: bool = True,
                        add_builtin_models: bool = True) -> str:
    """The instantiated tree as BT.CPP ``WriteTreeToXML`` writes it: one ``BehaviorTree``
    per SubTree instance with ``_fullpath``, nodes with ``name`` and ``_uid`` (this is the
    XML embedded in ``.btlog`` files and understood by Groot2)."""
    out = ['<root BTCPP_format="4">']

    def add(node: Any, indent: str) -> None:
        pairs: list[tuple[str, str]] = []
        if node.kind is NodeKind.SUBTREE:
            tag = "SubTree"
            pairs.append(("ID", node.subtree_id))
            if add_metadata:
                pairs.append(("_fullpath", node.path))
        else:
            tag = node.registration_id
            pairs.append(("name", node.name))
        if add_metadata:
            pairs.append(("_uid", str(node.uid)))
        cfg = node.config
        pairs += list(cfg.input_ports.items())
        pairs += [(k, v) for k, v in cfg.output_ports.items() if k not in cfg.input_ports]
        pairs += list(cfg.pre_conditions.items()) + list(cfg.post_conditions.items())
        children = [] if node.kind is NodeKind.SUBTREE else list(node.children_nodes())
        if not children:
            out.append(f"{indent}<{tag}{_attrs(pairs)}/>")
            return
        out.append(f"{indent}<{tag}{_attrs(pairs)}>")
        for child in children:
            add(child, indent + "  ")
        out.append(f"{indent}</{tag}>")

    for sub in tree.subtrees:
        out.append(f'  <BehaviorTree{_attrs([("ID", sub.tree_id), ("_fullpath", sub.instance_name)])}>')
        add(sub.root, "    ")
        out.append("  </BehaviorTree>")
    from tampbt.bt.factory import BUILTIN_IDS

    ids = [i for i in tree.manifests if add_builtin_models or i not in BUILTIN_IDS]
    model_xml = write_tree_nodes_model(tree.manifests, ids).splitlines()
    out += model_xml[2:-1]
    out.append("</root>")
    return "\n".join(out) + "\n"
