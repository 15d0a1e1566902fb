"""A small reader of Open Inventor 2.1 ascii (``.iv``) and VRML 1.0 (``.wrl``) geometry.

No maintained Python library reads these formats (trimesh, pycollada and meshio do not), so
this module reads the node types that Kautham's demo models use and nothing more:
``Separator``, ``Group``, ``Transform``, ``Translation``, ``Rotation``, ``Scale``,
``MatrixTransform``, ``Material`` (``diffuseColor``, ``transparency``), ``MaterialBinding``,
``Cube``, ``Cylinder``, ``Sphere``, ``Cone``, ``Coordinate3`` and ``IndexedFaceSet``
(``coordIndex``, ``materialIndex``). Any other node, or an unknown field of a known node, is
an :class:`~tampbt.errors.InputError` naming the file, the line and the node.

Semantics kept from the Inventor Mentor: transforms accumulate in order within a group (each
one post-multiplies the current matrix, so it acts on what follows in local coordinates);
``Separator`` saves and restores the traversal state; ``Cube`` width/height/depth are full
extents along x/y/z; ``Cylinder`` and ``Cone`` stand on the y axis, centred at the origin.

The output is a list of :class:`Part`: one triangle mesh per shape, with its colour (RGBA)
and whether it is convex (primitives are; face sets are not assumed to be).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from tampbt.errors import InputError, read_text_file

RGBA = tuple[float, float, float, float]
DEFAULT_RGBA: RGBA = (0.8, 0.8, 0.8, 1.0)  # Inventor's default diffuse colour
CIRCLE_SECTIONS = 32  # facets of a cylinder or cone (Kautham draws with Coin's default)


@dataclass
class Part:
    """One shape of a model, in the model's frame."""

    mesh: trimesh.Trimesh
    rgba: RGBA
    convex: bool
    line: int


# --------------------------------------------------------------------------- tokens

_NUMBER = re.compile(r"[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_TOKEN = re.compile(
    r"""(?P<space>[ \t\r,]+)|(?P<newline>\n)|(?P<comment>\#[^\n]*)"""
    r"""|(?P<string>"(?:[^"\\\n]|\\.)*")|(?P<symbol>[{}\[\]()|])"""
    r"""|(?P<word>[^\s,{}\[\]()|"#]+)"""
)


@dataclass(frozen=True)
class Token:
    """A word, number, symbol or quoted string, and the line it starts on."""

    text: str
    line: int
    kind: str  # "word", "symbol" or "string"


def parse_number(text: str) -> float | None:
    """The value of an Inventor/VRML number (``1``, ``-.5``, ``2.``, ``1e-3``, ``0x1F``), or
    None if ``text`` is not one."""
    if not _NUMBER.fullmatch(text):
        return None
    body = text.lstrip("+-")
    if body[:2].lower() == "0x":
        value = float(int(body[2:], 16))
        return -value if text.startswith("-") else value
    return float(text)


def tokenize(text: str, file: str | Path) -> list[Token]:
    """The tokens of ``text``; commas count as blanks (VRML), ``#`` starts a comment."""
    tokens: list[Token] = []
    line = 1
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:  # only an unterminated string gets here
            raise InputError("unterminated quoted string", file=file, line=line,
                             hint="close the string with \" on the same line")
        kind = m.lastgroup
        value = m.group()
        if kind in ("word", "symbol", "string"):
            tokens.append(Token(value, line, kind))
        elif kind == "newline":
            line += 1
        pos = m.end()
    return tokens


# --------------------------------------------------------------------------- nodes

@dataclass
class Node:
    """A parsed node: its type, fields (name -> values) and child nodes, with lines."""

    type: str
    line: int
    fields: dict[str, list[Value]] = field(default_factory=dict)
    field_lines: dict[str, int] = field(default_factory=dict)
    children: list[Node] = field(default_factory=list)
    name: str | None = None  # the DEF name


Value = float | str | Node


class NodeParser:
    """Turns tokens into :class:`Node` trees. Field values are read without a schema: a
    run of numbers, one word (an enum or boolean), a quoted string, a ``[ ... ]`` list, a
    ``( A | B )`` bit mask, or a node (``Type { ... }``, ``DEF name Type { ... }``,
    ``USE name``); checking against each node's fields happens when the tree is used."""

    def __init__(self, tokens: list[Token], file: str | Path, last_line: int) -> None:
        self.tokens = tokens
        self.pos = 0
        self.file = file
        self.last_line = last_line
        self.defs: dict[str, Node] = {}

    def error(self, message: str, line: int, hint: str | None = None) -> InputError:
        return InputError(message, file=self.file, line=line, hint=hint)

    def peek(self, ahead: int = 0) -> Token | None:
        i = self.pos + ahead
        return self.tokens[i] if i < len(self.tokens) else None

    def take(self, opened: Node | None = None) -> Token:
        tok = self.peek()
        if tok is None:
            where = f" inside {opened.type} opened at line {opened.line}" if opened else ""
            raise self.error(f"the file ends{where}: it is truncated or a '}}' is missing",
                             self.last_line, "check that the file was copied whole")
        self.pos += 1
        return tok

    def at_node(self) -> bool:
        tok, nxt = self.peek(), self.peek(1)
        if tok is None or tok.kind != "word":
            return False
        if tok.text in ("DEF", "USE"):
            return True
        return nxt is not None and nxt.text == "{"

    def node(self, opened: Node | None = None) -> Node:
        tok = self.take(opened)
        if tok.kind != "word":
            raise self.error(f"expected a node, got {tok.text!r}", tok.line)
        if tok.text == "USE":
            ref = self.take(opened)
            if ref.text not in self.defs:
                raise self.error(f"USE {ref.text}: no node was DEFined with that name",
                                 ref.line, "DEF the node before it is USEd")
            return self.defs[ref.text]
        name = None
        if tok.text == "DEF":
            name = self.take(opened).text
            tok = self.take(opened)
        node = Node(tok.text, tok.line, name=name)
        brace = self.take(opened)
        if brace.text != "{":
            raise self.error(f"expected '{{' after {tok.text}, got {brace.text!r}", brace.line)
        while True:
            nxt = self.peek()
            if nxt is None:
                self.take(node)
            assert nxt is not None
            if nxt.text == "}":
                self.pos += 1
                break
            if self.at_node():
                node.children.append(self.node(node))
                continue
            fname = self.take(node)
            if fname.kind != "word" or parse_number(fname.text) is not None:
                raise self.error(f"unexpected {fname.text!r} in {node.type}", fname.line)
            node.fields[fname.text] = self.value(node)
            node.field_lines[fname.text] = fname.line
        if name is not None:
            self.defs[name] = node
        return node

    def scalar(self, tok: Token) -> Value:
        """A list item: a number, a quoted string or a word."""
        if tok.kind == "string":
            return tok.text[1:-1]
        if tok.kind == "symbol":
            raise self.error(f"unexpected {tok.text!r} in a list", tok.line)
        number = parse_number(tok.text)
        return tok.text if number is None else number

    def value(self, node: Node) -> list[Value]:
        tok = self.peek()
        if tok is None:
            self.take(node)
        assert tok is not None
        if tok.text == "[":
            self.pos += 1
            items: list[Value] = []
            while True:
                nxt = self.peek()
                if nxt is None:
                    self.take(node)
                assert nxt is not None
                if nxt.text == "]":
                    self.pos += 1
                    return items
                if self.at_node():
                    items.append(self.node(node))
                else:
                    items.append(self.scalar(self.take(node)))
        if tok.text == "(":
            self.pos += 1
            words: list[Value] = []
            while (t := self.take(node)).text != ")":
                if t.text != "|":
                    words.append(t.text)
            return words
        if self.at_node():
            return [self.node(node)]
        if tok.kind == "string":
            self.pos += 1
            return [tok.text[1:-1]]
        if tok.kind == "word" and parse_number(tok.text) is None:
            self.pos += 1
            return [tok.text]
        numbers: list[Value] = []
        while (item := self.peek()) is not None and item.kind == "word":
            number = parse_number(item.text)
            if number is None:
                break
            numbers.append(number)
            self.pos += 1
        if not numbers:
            raise self.error(f"expected a value, got {tok.text!r}", tok.line)
        return numbers


def parse_nodes(text: str, file: str | Path) -> list[Node]:
    """All top-level nodes of an Inventor or VRML text."""
    tokens = tokenize(text, file)
    parser = NodeParser(tokens, file, text.count("\n") + 1)
    nodes: list[Node] = []
    while parser.peek() is not None:
        tok = parser.peek()
        assert tok is not None
        if tok.text in ("}", "]"):
            raise parser.error(f"unmatched {tok.text!r}", tok.line)
        nodes.append(parser.node())
    return nodes


# --------------------------------------------------------------------------- fields

class Fields:
    """Typed access to one node's fields, refusing fields the reader does not know."""

    def __init__(self, node: Node, allowed: dict[str, str], file: str | Path) -> None:
        self.node = node
        self.file = file
        for name in node.fields:
            if name not in allowed:
                known = ", ".join(sorted(allowed)) or "none"
                raise InputError(
                    f"unsupported field {name!r} of {node.type}", file=file,
                    line=node.field_lines[name], hint=f"this reader knows: {known}")

    def error(self, name: str, message: str) -> InputError:
        line = self.node.field_lines.get(name, self.node.line)
        return InputError(f"{self.node.type} {name}: {message}", file=self.file, line=line)

    def floats(self, name: str, default: list[float] | None = None,
               count: int | None = None, multiple: int | None = None) -> list[float]:
        """The numbers of field ``name``; ``count`` exactly, or a multiple of ``multiple``."""
        values = self.node.fields.get(name)
        if values is None:
            if default is None:
                raise InputError(f"{self.node.type} needs field {name!r}", file=self.file,
                                 line=self.node.line)
            return default
        out: list[float] = []
        for v in values:
            if not isinstance(v, float):
                raise self.error(name, f"expected numbers, got {v!r}")
            if not math.isfinite(v):
                raise self.error(name, "numbers must be finite")
            out.append(v)
        if count is not None and len(out) != count:
            raise self.error(name, f"needs {count} numbers, got {len(out)}")
        if multiple is not None and len(out) % multiple:
            raise self.error(name, f"needs a multiple of {multiple} numbers, got {len(out)}")
        return out

    def number(self, name: str, default: float, positive: bool = False) -> float:
        value = self.floats(name, [default], count=1)[0]
        if positive and value <= 0:
            raise self.error(name, f"must be positive, got {value:g}")
        return value

    def word(self, name: str, default: str) -> str:
        values = self.node.fields.get(name)
        if values is None:
            return default
        if len(values) != 1 or not isinstance(values[0], str):
            raise self.error(name, "expected one word")
        return values[0]

    def node_value(self, name: str) -> Node | None:
        values = self.node.fields.get(name)
        if values is None:
            return None
        if len(values) != 1 or not isinstance(values[0], Node):
            if values and isinstance(values[0], str) and values[0] == "NULL":
                return None
            raise self.error(name, "expected a node")
        return values[0]

    def nodes(self, name: str) -> list[Node]:
        out = []
        for v in self.node.fields.get(name, []):
            if not isinstance(v, Node):
                raise self.error(name, f"expected nodes, got {v!r}")
            out.append(v)
        return out


# --------------------------------------------------------------------------- geometry

def rotation_matrix(axis_angle: list[float]) -> np.ndarray:
    """4x4 rotation about ``(x, y, z)`` by ``angle`` radians (a zero axis is no rotation)."""
    x, y, z, angle = axis_angle
    norm = math.sqrt(x * x + y * y + z * z)
    out = np.eye(4)
    if norm == 0.0 or angle == 0.0:
        return out
    out[:3, :3] = trimesh.transformations.rotation_matrix(angle, [x / norm, y / norm, z / norm])[
        :3, :3]
    return out


def translation_matrix(v: list[float]) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = v
    return out


def scale_matrix(v: list[float]) -> np.ndarray:
    return np.diag([v[0], v[1], v[2], 1.0])


def transform_matrix(f: Fields, scale_field: str) -> np.ndarray:
    """Inventor's and VRML's Transform: T * C * R * SR * S * SR^-1 * C^-1."""
    t = translation_matrix(f.floats("translation", [0.0, 0.0, 0.0], 3))
    r = rotation_matrix(f.floats("rotation", [0.0, 0.0, 1.0, 0.0], 4))
    s = scale_matrix(f.floats(scale_field, [1.0, 1.0, 1.0], 3))
    sr = rotation_matrix(f.floats("scaleOrientation", [0.0, 0.0, 1.0, 0.0], 4))
    c = translation_matrix(f.floats("center", [0.0, 0.0, 0.0], 3))
    c_inv = translation_matrix([-v for v in f.floats("center", [0.0, 0.0, 0.0], 3)])
    return t @ c @ r @ sr @ s @ np.linalg.inv(sr) @ c_inv  # type: ignore[no-any-return]


def y_axis(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """A trimesh primitive built along z, turned to stand on y (Inventor's and VRML's axis):
    z goes to y, y goes to -z."""
    mesh.apply_transform(rotation_matrix([1.0, 0.0, 0.0, -math.pi / 2]))
    return mesh


def cylinder(radius: float, height: float) -> trimesh.Trimesh:
    return y_axis(trimesh.creation.cylinder(radius=radius, height=height,
                                            sections=CIRCLE_SECTIONS))


def cone(radius: float, height: float) -> trimesh.Trimesh:
    mesh = trimesh.creation.cone(radius=radius, height=height, sections=CIRCLE_SECTIONS)
    mesh.apply_translation([0.0, 0.0, -height / 2])  # trimesh's base sits at z = 0
    return y_axis(mesh)


def sphere(radius: float) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions=2, radius=radius)


def face_set(points: np.ndarray, index: list[float], f: Fields, name: str
             ) -> tuple[np.ndarray, list[int]]:
    """Triangles (fans over each polygon) of a ``coordIndex`` list, and for each triangle
    the number of the polygon it comes from."""
    tris: list[tuple[int, int, int]] = []
    owner: list[int] = []
    poly: list[int] = []
    face = 0
    for raw in [*index, -1.0]:
        i = int(raw)
        if i != raw:
            raise f.error(name, f"index {raw:g} is not an integer")
        if i < 0:
            if poly:
                for k in range(1, len(poly) - 1):
                    tris.append((poly[0], poly[k], poly[k + 1]))
                    owner.append(face)
                face += 1
            poly = []
            continue
        if i >= len(points):
            raise f.error(name, f"index {i} is beyond the {len(points)} points")
        poly.append(i)
    return np.array(tris, dtype=np.int64).reshape(-1, 3), owner


def colour_parts(points: np.ndarray, tris: np.ndarray, colours: list[RGBA], line: int
                 ) -> list[Part]:
    """One part per distinct colour of a face set (faces in order of first appearance)."""
    parts: list[Part] = []
    by_colour: dict[RGBA, list[int]] = {}
    for k, c in enumerate(colours):
        by_colour.setdefault(c, []).append(k)
    for rgba, faces in by_colour.items():
        mesh = trimesh.Trimesh(points, tris[faces], process=False)
        mesh.remove_unreferenced_vertices()
        parts.append(Part(mesh, rgba, False, line))
    return parts


# --------------------------------------------------------------------------- Inventor

@dataclass
class _State:
    matrix: np.ndarray
    diffuse: list[tuple[float, float, float]]
    transparency: list[float]
    binding: str = "OVERALL"
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def copy(self) -> _State:
        return _State(self.matrix.copy(), list(self.diffuse), list(self.transparency),
                      self.binding, self.points)

    def rgba(self, k: int = 0) -> RGBA:
        r, g, b = self.diffuse[min(k, len(self.diffuse) - 1)]
        alpha = 1.0 - self.transparency[min(k, len(self.transparency) - 1)]
        return (r, g, b, alpha)


_BINDINGS = {"DEFAULT", "OVERALL", "PER_PART", "PER_PART_INDEXED", "PER_FACE",
             "PER_FACE_INDEXED", "PER_VERTEX", "PER_VERTEX_INDEXED"}


class InventorReader:
    """Traverses an Inventor 2.1 / VRML 1.0 scene graph into :class:`Part`."""

    def __init__(self, file: str | Path) -> None:
        self.file = file
        self.parts: list[Part] = []
        self.handlers: dict[str, Callable[[Node, _State], None]] = {
            "Separator": self._separator, "Group": self._group,
            "Transform": self._transform, "Translation": self._translation,
            "Rotation": self._rotation, "Scale": self._scale,
            "MatrixTransform": self._matrix, "Material": self._material,
            "MaterialBinding": self._binding, "Cube": self._cube,
            "Cylinder": self._cylinder, "Sphere": self._sphere, "Cone": self._cone,
            "Coordinate3": self._coordinates, "IndexedFaceSet": self._face_set,
        }

    def read(self, nodes: list[Node]) -> list[Part]:
        state = _State(np.eye(4), [DEFAULT_RGBA[:3]], [0.0])  # type: ignore[list-item]
        for node in nodes:
            self.visit(node, state)
        return self.parts

    def visit(self, node: Node, state: _State) -> None:
        handler = self.handlers.get(node.type)
        if handler is None:
            raise InputError(
                f"unsupported node {node.type}", file=self.file, line=node.line,
                hint="this reader knows " + ", ".join(self.handlers)
                + "; convert the model to .obj or .stl")
        handler(node, state)

    def fields(self, node: Node, allowed: dict[str, str]) -> Fields:
        return Fields(node, allowed, self.file)

    def _group_children(self, node: Node, state: _State) -> None:
        self.fields(node, {"renderCaching": "", "boundingBoxCaching": "",
                           "renderCulling": "", "pickCulling": ""})
        for child in node.children:
            self.visit(child, state)

    def _separator(self, node: Node, state: _State) -> None:
        self._group_children(node, state.copy())

    def _group(self, node: Node, state: _State) -> None:
        self._group_children(node, state)

    def _leaf(self, node: Node, allowed: dict[str, str]) -> Fields:
        if node.children:
            raise InputError(f"{node.type} takes no child nodes", file=self.file,
                             line=node.children[0].line)
        return self.fields(node, allowed)

    def _transform(self, node: Node, state: _State) -> None:
        f = self._leaf(node, dict.fromkeys(
            ["translation", "rotation", "scaleFactor", "scaleOrientation", "center"], ""))
        state.matrix = state.matrix @ transform_matrix(f, "scaleFactor")

    def _translation(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"translation": ""})
        state.matrix = state.matrix @ translation_matrix(f.floats("translation", [0, 0, 0], 3))

    def _rotation(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"rotation": ""})
        state.matrix = state.matrix @ rotation_matrix(f.floats("rotation", [0, 0, 1, 0], 4))

    def _scale(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"scaleFactor": ""})
        state.matrix = state.matrix @ scale_matrix(f.floats("scaleFactor", [1, 1, 1], 3))

    def _matrix(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"matrix": ""})
        m = np.array(f.floats("matrix", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 16))
        # Inventor's matrices act on row vectors (p' = p M): the column form is M^T.
        state.matrix = state.matrix @ m.reshape(4, 4).T

    def _material(self, node: Node, state: _State) -> None:
        f = self._leaf(node, dict.fromkeys(
            ["ambientColor", "diffuseColor", "specularColor", "emissiveColor", "shininess",
             "transparency"], ""))
        if "diffuseColor" in node.fields:
            c = f.floats("diffuseColor", multiple=3)
            if not c:
                raise f.error("diffuseColor", "needs at least one colour")
            state.diffuse = [(c[i], c[i + 1], c[i + 2]) for i in range(0, len(c), 3)]
        if "transparency" in node.fields:
            t = f.floats("transparency")
            state.transparency = t or [0.0]

    def _binding(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"value": ""})
        value = f.word("value", "OVERALL")
        if value not in _BINDINGS:
            raise f.error("value", f"unknown binding {value}")
        state.binding = value

    def _add(self, node: Node, state: _State, mesh: trimesh.Trimesh) -> None:
        mesh.apply_transform(state.matrix)
        self.parts.append(Part(mesh, state.rgba(), True, node.line))

    def _cube(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"width": "", "height": "", "depth": ""})
        extents = [f.number(k, 2.0, positive=True) for k in ("width", "height", "depth")]
        self._add(node, state, trimesh.creation.box(extents=extents))

    def _cylinder(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"radius": "", "height": "", "parts": ""})
        self._add(node, state, cylinder(f.number("radius", 1.0, True),
                                        f.number("height", 2.0, True)))

    def _cone(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"bottomRadius": "", "height": "", "parts": ""})
        self._add(node, state, cone(f.number("bottomRadius", 1.0, True),
                                    f.number("height", 2.0, True)))

    def _sphere(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"radius": ""})
        self._add(node, state, sphere(f.number("radius", 1.0, True)))

    def _coordinates(self, node: Node, state: _State) -> None:
        f = self._leaf(node, {"point": ""})
        state.points = np.array(f.floats("point", [], multiple=3)).reshape(-1, 3)

    def _face_set(self, node: Node, state: _State) -> None:
        f = self._leaf(node, dict.fromkeys(
            ["coordIndex", "materialIndex", "normalIndex", "textureCoordIndex"], ""))
        tris, owner = face_set(state.points, f.floats("coordIndex", []), f, "coordIndex")
        if len(tris) == 0:
            return
        binding = state.binding
        if binding in ("PER_FACE_INDEXED", "PER_PART_INDEXED"):
            index = [int(i) for i in f.floats("materialIndex", [])]
            n_faces = owner[-1] + 1
            if len(index) < n_faces:
                raise f.error("materialIndex", f"has {len(index)} entries for {n_faces} faces")
            bad = [i for i in index if not 0 <= i < len(state.diffuse)]
            if bad:
                raise f.error("materialIndex", f"index {bad[0]} is beyond the "
                              f"{len(state.diffuse)} colours of the Material")
            colours = [state.rgba(index[face]) for face in owner]
        elif binding in ("PER_FACE", "PER_PART"):
            colours = [state.rgba(face) for face in owner]
        else:  # OVERALL, DEFAULT; per-vertex colours are drawn with the first colour
            colours = [state.rgba()] * len(owner)
        points = trimesh.transform_points(state.points, state.matrix)
        self.parts.extend(colour_parts(points, tris, colours, node.line))


def check_header(text: str, file: str | Path, headers: tuple[str, ...]) -> str:
    """The first line if it is one of ``headers`` (compared by prefix), else an error."""
    first = text.split("\n", 1)[0].strip()
    for h in headers:
        if first.startswith(h):
            return h
    raise InputError(f"not a supported model file: first line {first[:40]!r}", file=file,
                     line=1, hint="expected one of: " + ", ".join(repr(h) for h in headers))


def read_inventor_text(text: str, file: str | Path) -> list[Part]:
    """The parts of an Inventor 2.1 ascii or VRML 1.0 text."""
    check_header(text, file, ("#Inventor V2.1 ascii", "#Inventor V2.0 ascii",
                              "#VRML V1.0 ascii"))
    parts = InventorReader(file).read(parse_nodes(text, file))
    if not parts:
        raise InputError("the model has no shapes", file=file, line=1)
    return parts


def read_inventor(path: Path) -> list[Part]:
    """The parts of an Open Inventor ``.iv`` file (or a VRML 1.0 file)."""
    return read_inventor_text(read_text_file(path, "model file"), path)

