"""Read BehaviorTree.CPP XML (format 4, and format 3) into a :class:`Document`.

Parsing goes through defusedxml: DTDs, entity declarations and external entities are refused
before anything is expanded or fetched, so XXE and billion-laughs payloads fail fast.
Every element remembers its line, and every error names file and line.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

import defusedxml
from defusedxml.ElementTree import DefusedXMLParser

from tampbt.bt.factory import model_name_error, port_name_error
from tampbt.bt.model import Document, NodeModel, NodeTypeModel, PortModel, TreeModel
from tampbt.bt.status import NodeKind
from tampbt.errors import InputError, decode_text, read_text_file
from tampbt.xmlfile import refused_construct

_KIND_TAGS = {k.value: k for k in NodeKind}
_PORT_TAGS = {"input_port": "input", "output_port": "output", "inout_port": "inout"}
#: BT.CPP 4.10's nesting limit: the child of <BehaviorTree> is depth 1, depth 256 loads.
MAX_DEPTH = 256
DEPTH_ERROR = f"Maximum XML nesting depth exceeded (limit: {MAX_DEPTH}). The XML is too " \
    "deeply nested."

# Format 3 spellings that format 4 renamed. BT.CPP 4 refuses them with "Node not
# recognized" in every file, BTCPP_format="3" included (it registers SequenceStar only when
# built with USE_V3_COMPATIBLE_NAMES, off by default); so does tampbt, with a hint.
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


_QUOTED = re.compile(rb"""=\s*("[^"]*"|'[^']*')""")
_NEWLINE_REF = re.compile(rb"&#(?:0*10|[xX]0*[aA]);")


class _Reprint:
    """Follows tinyxml2's ``XMLPrinter`` (not compact) over a document to know the line
    each element starts on in the printed text (see :func:`printed_element_lines`)."""

    def __init__(self, source: bytes) -> None:
        self.source = source
        self.lines: list[int] = []
        self.line = 1
        self.first = True
        self.just_opened = False
        self.depth = 0
        self.text_depth = -1
        self.pending: list[str] = []
        parser = self.parser = expat.ParserCreate()
        parser.buffer_text = True
        parser.StartElementHandler = self.start
        parser.EndElementHandler = self.end
        parser.CharacterDataHandler = self.pending.append
        parser.CommentHandler = self.node
        parser.ProcessingInstructionHandler = lambda target, data: self.node(f"{target} {data}")
        parser.XmlDeclHandler = lambda *_: self.node("")
        parser.StartCdataSectionHandler = self.flush
        parser.EndCdataSectionHandler = self.cdata_end

    def prepare(self) -> None:
        """``PrepareForNewNode``: a new line unless first or inside an element with text."""
        self.just_opened = False
        if self.first:
            self.first = False
        elif self.text_depth < 0:
            self.line += 1

    def push_text(self, text: str) -> None:
        """``PushText``: written where it is, with its own newlines."""
        self.text_depth = self.depth - 1
        self.just_opened = False
        self.line += text.count("\n")

    def flush(self) -> None:
        """A run of text is a node unless it is only whitespace (then it is dropped)."""
        if self.pending:
            text = "".join(self.pending)
            self.pending.clear()
            if text.strip(" \t\n\r\v\f"):
                self.push_text(text)

    def cdata_end(self) -> None:
        """A CDATA section is a text node, whitespace or not."""
        text = "".join(self.pending)
        self.pending.clear()
        self.push_text(text)

    def start(self, _name: str, _attributes: object) -> None:
        """``OpenElement``; attributes go on the tag's line, their newlines kept."""
        self.flush()
        self.prepare()
        self.lines.append(self.line)
        found = _START_TAG.match(self.source, self.parser.CurrentByteIndex)
        if found is not None:
            for value in _QUOTED.findall(found.group(1)):
                self.line += value.count(b"\n") + len(_NEWLINE_REF.findall(value))
        self.depth += 1
        self.just_opened = True

    def end(self, _name: str) -> None:
        """``CloseElement``: ``/>``, or ``</tag>`` on a line of its own."""
        self.flush()
        self.depth -= 1
        if not self.just_opened and self.text_depth < 0:
            self.line += 1
        if self.text_depth == self.depth:
            self.text_depth = -1
        if self.depth == 0:
            self.line += 1
        self.just_opened = False

    def node(self, text: str) -> None:
        """A comment, declaration or processing instruction."""
        self.flush()
        self.prepare()
        self.line += text.count("\n")


def printed_element_lines(source: bytes) -> list[int]:
    """The line of every element, in document order, in the document as tinyxml2's
    ``XMLPrinter`` writes it again. BT.CPP checks a file (``VerifyXML``) by parsing that
    reprint, so its "Error at line N" counts one line per element, comment and declaration
    and one per closing tag of an element with children, keeps the newlines inside
    attribute values, comments and text, and drops blank lines and the layout of the tags.
    """
    reprint = _Reprint(source)
    reprint.parser.Parse(source, True)
    return reprint.lines


class _TooDeep(Exception):
    """An element nested deeper than :data:`MAX_DEPTH` (turned into an InputError)."""

    def __init__(self, element: ET.Element) -> None:
        super().__init__()
        self.element = element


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
        try:
            return self._read(root, file, base_dir)
        except _TooDeep as too_deep:
            line = _line(too_deep.element)
            source = text.encode("utf-8") if isinstance(text, str) else text
            index = next(i for i, e in enumerate(root.iter()) if e is too_deep.element)
            btcpp_line = printed_element_lines(source)[index]
            hint = None if btcpp_line == line else (
                f"BT.CPP reports line {btcpp_line}: it numbers the lines of the document as "
                "tinyxml2 prints it again, one element per line")
            raise InputError(DEPTH_ERROR, file=file, line=line, hint=hint) from None

    def _read(self, root: ET.Element, file: str | None, base_dir: Path) -> Document:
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
                tree_root = self._node(elements[0], file, doc.format, 1)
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
            raise _TooDeep(element)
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
