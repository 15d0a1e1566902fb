"""Read BehaviorTree.CPP XML (format 4, and format 3) into a :class:`Document`.

Parsing goes through defusedxml: DTDs, entity declarations and external entities are refused
before anything is expanded or fetched, so XXE and billion-laughs payloads fail fast.
Every element remembers its line, and every error names file and line.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import defusedxml
from defusedxml.ElementTree import DefusedXMLParser

from tampbt.bt.factory import model_name_error, port_name_error
from tampbt.bt.model import Document, NodeModel, NodeTypeModel, PortModel, TreeModel
from tampbt.bt.status import NodeKind
from tampbt.errors import InputError, decode_text, read_text_file
from tampbt.xmlfile import refused_construct

_KIND_TAGS = {k.value: k for k in NodeKind}
_PORT_TAGS = {"input_port": "input", "output_port": "output", "inout_port": "inout"}
MAX_DEPTH = 256

# Format 3 spellings that format 4 renamed (accepted only in BTCPP_format="3" files:
# BT.CPP 4 refuses them with "Node not recognized").
V3_RENAMES = {"SequenceStar": "SequenceWithMemory"}


_START_TAG = re.compile(rb"""<[^\s/>]+((?:\s+[^\s=/>]+\s*=\s*(?:"[^"]*"|'[^']*'))*)""")
_ATTRIBUTE = re.compile(rb"""([^\s=/>]+)\s*=\s*(?:"[^"]*"|'[^']*')""")


class _LineParser(DefusedXMLParser):
    """defusedxml's parser, recording the source line of every element and, for a start tag
    spread over several lines, of each attribute (expat reports element start lines only)."""

    def __init__(self, source: bytes) -> None:
        super().__init__(forbid_dtd=True, forbid_entities=True, forbid_external=True)
        self.source = source  # what expat reads (a str is fed to it as UTF-8)

    def _start(self, tag, attr_list):
        element = super()._start(tag, attr_list)
        line = self.parser.CurrentLineNumber
        element.sourceline = line
        found = _START_TAG.match(self.source, self.parser.CurrentByteIndex)
        if found is not None and b"\n" in found.group(1):
            attributes = found.group(1)
            element.attribute_lines = {
                m.group(1).decode("utf-8", "replace"): line + attributes.count(b"\n", 0, m.start())
                for m in _ATTRIBUTE.finditer(attributes)}
        return element


def _line(element: ET.Element) -> int | None:
    return getattr(element, "sourceline", None)


def parse_bt_xml(text: str | bytes, file: str | None = None) -> ET.Element:
    """Safely parse behavior-tree XML text into an ``xml.etree`` element with line numbers
    (``sourceline``), the form BT documents and templates are read from; the scene and
    configuration readers' :func:`tampbt.xmlfile.parse_xml` gives an ``XmlNode`` instead."""
    parser = _LineParser(text.encode("utf-8") if isinstance(text, str) else text)
    try:
        parser.feed(text)
        return parser.close()
    except defusedxml.DefusedXmlException as error:
        raise refused_construct(error, file, parser.parser.CurrentLineNumber) from None
    except ET.ParseError as error:
        line, column = error.position
        raise InputError(f"malformed XML: {error.msg if hasattr(error, 'msg') else error}",
                         file=file, line=line, column=column) from None


def read_text(text: str | bytes, *, file: str | Path | None = None,
              base_dir: str | Path | None = None) -> Document:
    """Parse a document from text; ``<include path>`` is resolved against ``base_dir``
    (default: the directory of ``file``, else the current directory)."""
    file_str = str(file) if file is not None else None
    if base_dir is None:
        base_dir = Path(file).resolve().parent if file is not None else Path.cwd()
    return _Reader(set()).read(text, file_str, Path(base_dir))


def read_file(path: str | Path) -> Document:
    """Parse a document from a file (includes resolved relative to it)."""
    path = Path(path)
    text = read_text_file(path, "behavior tree file")
    return _Reader({path.resolve()}).read(text, str(path), path.resolve().parent)


class _Reader:
    def __init__(self, opened: set[Path]) -> None:
        self.opened = opened

    def read(self, text: str | bytes, file: str | None, base_dir: Path) -> Document:
        root = parse_bt_xml(text, file)
        if root.tag != "root":
            raise InputError("The XML must have a root node called <root>", file=file,
                             line=_line(root))
        doc = Document(file=file)
        fmt = root.get("BTCPP_format", "4").strip()
        if fmt not in ("3", "4"):
            raise InputError(f"unsupported BTCPP_format {fmt!r}", file=file, line=_line(root),
                             hint='use BTCPP_format="4"')
        doc.format = int(fmt)
        doc.main_tree_id = root.get("main_tree_to_execute") or None
        models_seen = 0
        unnamed = 0
        behavior_trees = [c for c in root if c.tag == "BehaviorTree"]
        for child in root:
            if child.tag == "include":
                self._include(doc, child, file, base_dir)
            elif child.tag == "BehaviorTree":
                tree_id = child.get("ID")
                if not tree_id:
                    if len(behavior_trees) > 1:
                        raise InputError("The tag <BehaviorTree> must have the attribute [ID]",
                                         file=file, line=_line(child))
                    tree_id = f"BehaviorTree_{unnamed}"
                    unnamed += 1
                if tree_id in doc.trees:
                    raise InputError(f"duplicate BehaviorTree ID '{tree_id}'", file=file,
                                     line=_line(child))
                elements = list(child)
                if len(elements) != 1:
                    raise InputError(f"The tag <BehaviorTree> with ID '{tree_id}' must have "
                                     "exactly 1 child", file=file, line=_line(child))
                tree_root = self._node(elements[0], file, doc.format, 0)
                doc.trees[tree_id] = TreeModel(tree_id, tree_root, _line(child), file)
            elif child.tag == "TreeNodesModel":
                models_seen += 1
                if models_seen > 1:
                    raise InputError("Only a single node <TreeNodesModel> is supported",
                                     file=file, line=_line(child))
                self._models(doc, child, file)
            else:
                raise InputError(f"unexpected element <{child.tag}> under <root>", file=file,
                                 line=_line(child),
                                 hint="expected <BehaviorTree>, <include> or <TreeNodesModel>")
        return doc

    def _include(self, doc: Document, element: ET.Element, file: str | None,
                 base_dir: Path) -> None:
        rel = element.get("path")
        if rel is None:
            raise InputError("Invalid <include> tag: missing 'path' attribute", file=file,
                             line=_line(element))
        if element.get("ros_pkg") is not None:
            raise InputError("<include ros_pkg=...> needs ROS, which is not available",
                             file=file, line=_line(element))
        target = (base_dir / rel).resolve()
        if target in self.opened:
            raise InputError(f"recursive <include> of '{rel}'", file=file, line=_line(element))
        try:
            data = target.read_bytes()
        except OSError as error:
            raise InputError(f"cannot read included file '{rel}': {error.strerror}",
                             file=file, line=_line(element)) from None
        text = decode_text(data, target, "behavior tree file")
        sub = _Reader(self.opened | {target}).read(text, str(target), target.parent)
        for tree_id in sub.trees:
            if tree_id in doc.trees:
                raise InputError(f"duplicate BehaviorTree ID '{tree_id}' from include '{rel}'",
                                 file=file, line=_line(element))
        doc.merge(sub)

    def _node(self, element: ET.Element, file: str | None, fmt: int, depth: int) -> NodeModel:
        line = _line(element)
        if depth > MAX_DEPTH:
            raise InputError(f"Maximum XML nesting depth exceeded (limit: {MAX_DEPTH})",
                             file=file, line=line)
        tag = element.tag
        attributes = dict(element.attrib)
        explicit: str | None = None
        if fmt == 3 and tag == "SubTreePlus":
            tag = "SubTree"
            if "__autoremap" in attributes:
                attributes["_autoremap"] = attributes.pop("__autoremap")
        elif fmt == 3 and tag == "SubTree":
            # v3 SubTree remapping values are parent keys without braces.
            for key, value in list(attributes.items()):
                if key not in ("ID", "name", "__shared_blackboard") and not (
                        value.startswith("{") and value.endswith("}")):
                    attributes[key] = "{" + value + "}"
            if attributes.pop("__shared_blackboard", "false").lower() == "true":
                attributes["_autoremap"] = "true"
        if tag == "SubTree":
            tree_id = attributes.pop("ID", None)
            if not tree_id:
                raise InputError("The tag <SubTree> must have the attribute [ID]", file=file,
                                 line=line)
            if len(element):
                raise InputError(f"<SubTree> with ID '{tree_id}' should not have any child",
                                 file=file, line=line)
            return NodeModel("SubTree", attributes, [], subtree_id=tree_id, line=line,
                             file=file)
        if tag in _KIND_TAGS:
            node_id = attributes.pop("ID", None)
            if not node_id:
                raise InputError(f"The tag <{tag}> must have the attribute [ID]", file=file,
                                 line=line)
            explicit = tag
        else:
            node_id = tag
            if "ID" in attributes:
                raise InputError(f"Attribute [ID] is not allowed in <{tag}>", file=file,
                                 line=line)
        if fmt == 3:
            node_id = V3_RENAMES.get(node_id, node_id)
        children = [self._node(child, file, fmt, depth + 1) for child in element]
        return NodeModel(node_id, attributes, children, None, explicit, line, file,
                         dict(getattr(element, "attribute_lines", {})))

    def _models(self, doc: Document, element: ET.Element, file: str | None) -> None:
        for entry in element:
            kind = _KIND_TAGS.get(entry.tag)
            if kind is None:
                raise InputError(f"unexpected element <{entry.tag}> in <TreeNodesModel>",
                                 file=file, line=_line(entry))
            model_id = entry.get("ID")
            if not model_id:
                raise InputError(f"The attribute [ID] is mandatory in <{entry.tag}>",
                                 file=file, line=_line(entry))
            # BT.CPP refuses these names when the model is registered; say so at read time
            error = model_name_error(model_id)
            if error is not None:
                raise InputError(error, file=file, line=_line(entry),
                                 hint="node type IDs take no spaces or any of "
                                 "<>&\"'/\\:*?|. and are not 'Root'")
            ports = []
            for port in entry:
                direction = _PORT_TAGS.get(port.tag)
                if direction is None:
                    continue  # <description>, <MetadataFields>: informative only
                name = port.get("name")
                if not name:
                    raise InputError("Missing attribute [name] in port", file=file,
                                     line=_line(port))
                error = None if kind is NodeKind.SUBTREE else port_name_error(name)
                if error is not None:
                    raise InputError(f"<{entry.tag} ID=\"{model_id}\">: {error}", file=file,
                                     line=_line(port))
                ports.append(PortModel(name, direction, port.get("type"), port.get("default"),
                                       (port.text or "").strip()))
            model = NodeTypeModel(kind, model_id, ports, _line(entry))
            if kind is NodeKind.SUBTREE:
                doc.subtree_models[model_id] = model
            else:
                doc.node_models[model_id] = model
