"""Safe XML with line numbers, and strict element checking, for tampbt's own file formats.

defusedxml refuses entity expansion and external entities; the SAX handler keeps each
element's line (ElementTree's C parser drops them) so every error can name its line.
:class:`ElementReader` checks attributes and children against what a format allows.
"""

from __future__ import annotations

import math
import xml.sax
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import defusedxml
import defusedxml.sax

from tampbt.errors import InputError


@dataclass
class XmlNode:
    """An element: tag, attributes, its line, children and text."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[XmlNode] = field(default_factory=list)
    text: str = ""


class _TreeBuilder(xml.sax.handler.ContentHandler):
    """SAX handler building a small tree that keeps each element's line number (the
    ElementTree C parser drops them)."""

    def __init__(self) -> None:
        super().__init__()
        self.root: XmlNode | None = None
        self.stack: list[XmlNode] = []
        self.locator: xml.sax.xmlreader.Locator | None = None

    def setDocumentLocator(self, locator: xml.sax.xmlreader.Locator) -> None:
        self.locator = locator

    def startElement(self, name: str, attrs: xml.sax.xmlreader.AttributesImpl) -> None:
        line = (self.locator.getLineNumber() or 0) if self.locator else 0
        node = XmlNode(name, dict(attrs.items()), line)
        if self.stack:
            self.stack[-1].children.append(node)
        else:
            self.root = node
        self.stack.append(node)

    def endElement(self, name: str) -> None:
        self.stack.pop()

    def characters(self, content: str) -> None:
        if self.stack:
            self.stack[-1].text += content


def refused_construct(error: Exception, file: str | None, line: int | None) -> InputError:
    """The error for an XML construct that defusedxml refuses (entities, DTDs, external
    references), saying what was refused and where."""
    name = getattr(error, "name", None)
    system_id = getattr(error, "sysid", None) or getattr(error, "system_id", None)
    kind = type(error).__name__
    hint = ("tampbt's XML files take no DTD, entity declarations or external references "
            "(they can expand without bound or read other files); write the text out")
    if kind == "EntitiesForbidden":
        message = f"XML entities are refused: <!ENTITY {name} ...> is declared"
    elif kind == "DTDForbidden":
        message = f"XML document type declarations are refused: <!DOCTYPE {name} ...>"
    elif kind == "ExternalReferenceForbidden":
        message = f"external XML references are refused: SYSTEM {system_id!r}"
    else:
        message = f"refused XML construct: {kind}"
    return InputError(message, file=file, line=line, hint=hint)


def parse_xml(text: str, file: str) -> XmlNode:
    """Parse XML text safely into :class:`XmlNode` (InputError with the line on failure)."""
    builder = _TreeBuilder()
    try:
        defusedxml.sax.parseString(text.encode("utf-8"), builder)
    except xml.sax.SAXParseException as error:
        raise InputError(
            f"malformed XML: {error.getMessage()}",
            file=file,
            line=error.getLineNumber(),
            column=(error.getColumnNumber() or 0) + 1,
        ) from None
    except defusedxml.DefusedXmlException as error:
        line = builder.locator.getLineNumber() if builder.locator else None
        raise refused_construct(error, file, line) from None
    assert builder.root is not None
    return builder.root


class ElementReader:
    """Checks an element's attributes and children against what is allowed."""

    def __init__(self, file: str, base_dir: Path) -> None:
        self.file = file
        self.base_dir = base_dir

    def error(self, node: XmlNode, message: str, hint: str | None = None) -> InputError:
        return InputError(message, file=self.file, line=node.line, hint=hint)

    def check(
        self,
        node: XmlNode,
        attributes: Sequence[str],
        children: Sequence[str] = (),
        required: Sequence[str] = (),
    ) -> None:
        for name in node.attrib:
            if name not in attributes:
                allowed = ", ".join(attributes) or "none"
                raise self.error(
                    node, f"unknown attribute {name!r} on <{node.tag}>", f"allowed: {allowed}"
                )
        for name in required:
            if name not in node.attrib:
                raise self.error(node, f"<{node.tag}> needs attribute {name!r}")
        for child in node.children:
            if child.tag not in children:
                allowed = ", ".join(f"<{c}>" for c in children) or "none"
                raise self.error(
                    child,
                    f"unknown element <{child.tag}> inside <{node.tag}>",
                    f"allowed: {allowed}",
                )
        if node.text.strip():
            raise self.error(node, f"<{node.tag}> takes no text content")

    def floats(
        self, node: XmlNode, name: str, count: int | None = None,
        default: Sequence[float] | None = None, *, bound: float | None = None,
        unit: str = "",
    ) -> tuple[float, ...]:
        """The numbers of attribute ``name`` (spaces or commas between them), finite and,
        with ``bound``, each of magnitude at most ``bound`` (the documented limits)."""
        raw = node.attrib.get(name)
        if raw is None:
            if default is None:
                raise self.error(node, f"<{node.tag}> needs attribute {name!r}")
            return tuple(default)
        try:
            values = tuple(float(v) for v in raw.replace(",", " ").split())
        except ValueError:
            raise self.error(node, f"attribute {name!r} of <{node.tag}> must be numbers, got {raw!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise self.error(node, f"attribute {name!r} of <{node.tag}> must be finite")
        if count is not None and len(values) != count:
            raise self.error(
                node, f"attribute {name!r} of <{node.tag}> needs {count} numbers, got {len(values)}"
            )
        if bound is not None:
            for value in values:
                if abs(value) > bound:
                    suffix = f" {unit}" if unit else ""
                    raise self.error(
                        node, f"attribute {name!r} of <{node.tag}> has {value:g}, beyond the "
                        f"limit |value| <= {bound:g}{suffix}",
                        "numbers are bounded to a sane workspace (see the limits in the "
                        "format's documentation); check the units (metres, radians)")
        return values

    def number(
        self,
        node: XmlNode,
        name: str,
        default: float | None = None,
        check: Callable[[float], bool] = lambda v: True,
        what: str = "",
        bound: float | None = None,
    ) -> float:
        """One number; ``check`` (described by ``what``) and ``bound`` as in :meth:`floats`."""
        value = self.floats(node, name, 1, None if default is None else (default,),
                            bound=bound)[0]
        if not check(value):
            raise self.error(node, f"attribute {name!r} of <{node.tag}> must be {what}, got {value}")
        return value

    def boolean(self, node: XmlNode, name: str, default: bool) -> bool:
        raw = node.attrib.get(name)
        if raw is None:
            return default
        if raw.lower() in ("true", "1", "yes"):
            return True
        if raw.lower() in ("false", "0", "no"):
            return False
        raise self.error(node, f"attribute {name!r} of <{node.tag}> must be true or false, got {raw!r}")

    def names(self, node: XmlNode, name: str) -> tuple[str, ...]:
        return tuple(node.attrib.get(name, "").replace(",", " ").split())
