"""A small reader of Open Inventor 2.1 ascii (``.iv``) and VRML 1.0 (``.wrl``) geometry.

No maintained Python library reads these formats (trimesh, pycollada and meshio do not), so
this module reads the node types that Kautham's demo models use and nothing more:
``Separator``, ``Group``, ``Transform``, ``Translation``, ``Rotation``, ``RotationXYZ``,
``Scale``, ``MatrixTransform``, ``Material`` (``diffuseColor``, ``transparency``),
``MaterialBinding``, ``Cube``, ``Cylinder``, ``Sphere``, ``Cone``, ``Coordinate3``,
``IndexedFaceSet`` (``coordIndex``, ``materialIndex``) and ``IndexedTriangleStripSet``
(:func:`triangle_strips`), both with an optional ``vertexProperty`` (``VertexProperty``:
its ``vertex`` points, its ``orderedRGBA`` colours with their ``materialBinding``). Nodes
without geometry (``Info``, ``Callback``, ``ShapeHints``, ``Normal``, ``LightModel``,
``DrawStyle``, ``PickStyle``) are read and ignored; line and point sets
(``IndexedLineSet``, ``LineSet``, ``PointSet``) are skipped with a warning (no volume to
collide with). Coin's VRML97 node classes in an Inventor file (``VRMLGroup``,
``VRMLShape``, ...) are read by :mod:`tampbt.kautham.vrml`'s VRML 2.0 reader (see
:func:`read_inventor_text`). Any other node, or an unknown field of a known node, is an
:class:`~tampbt.errors.InputError` naming the file, the line and the node. The file's
header line says whether it is Inventor / VRML 1.0 or VRML 2.0, whatever its suffix.

Semantics kept from the Inventor Mentor: transforms accumulate in order within a group (each
one post-multiplies the current matrix, so it acts on what follows in local coordinates);
``Separator`` saves and restores the traversal state; ``Cube`` width/height/depth are full
extents along x/y/z; ``Cylinder`` and ``Cone`` stand on the y axis, centred at the origin.

A face set's polygons are triangulated by :func:`triangulate_polygon`: a convex polygon
is fanned from its first point (as this reader always did), any other ear-clipped in its
plane; faces without area are dropped and, like faces whose edges cross, reported in the
part's ``defects``.

The output is a list of :class:`Part`: one triangle mesh per shape, with its colour (RGBA)
and whether it is convex (primitives are; face sets are not assumed to be).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.kautham.meshlib import trimesh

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
    # defects of the source met while building it (``FILE:LINE: ...``): the model is
    # still usable, and convert_urdf lists them among its warnings
    defects: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- tokens

_NUMBER = re.compile(r"[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_TOKEN = re.compile(
    r"""(?P<space>[ \t\r,]+)|(?P<newline>\n)|(?P<comment>\#[^\n]*)"""
    r"""|(?P<string>"(?:[^"\\]|\\[\s\S])*")|(?P<symbol>[{}\[\]()|])"""
    r"""|(?P<word>[^\s,{}\[\]()|"#]+)"""
)


@dataclass(frozen=True)
class IvToken:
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


def tokenize_inventor(text: str, file: str | Path) -> list[IvToken]:
    """The tokens of ``text``; commas count as blanks (VRML), ``#`` starts a comment. A
    quoted string may run over several lines (Inventor's, VRML 1.0's and VRML97's SFString
    may hold any character but an unescaped '"': glass.wrl's Info)."""
    tokens: list[IvToken] = []
    line = 1
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:  # only an unterminated string gets here
            raise InputError("unterminated quoted string", file=file, line=line,
                             hint="close the string with \"")
        kind = m.lastgroup
        value = m.group()
        if kind in ("word", "symbol", "string"):
            tokens.append(IvToken(value, line, kind))
            if kind == "string":
                line += value.count("\n")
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

    def __init__(self, tokens: list[IvToken], file: str | Path, last_line: int) -> None:
        self.tokens = tokens
        self.pos = 0
        self.file = file
        self.last_line = last_line
        self.defs: dict[str, Node] = {}

    def error(self, message: str, line: int, hint: str | None = None) -> InputError:
        return InputError(message, file=self.file, line=line, hint=hint)

    def peek(self, ahead: int = 0) -> IvToken | None:
        i = self.pos + ahead
        return self.tokens[i] if i < len(self.tokens) else None

    def take(self, opened: Node | None = None) -> IvToken:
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

    def scalar(self, tok: IvToken) -> Value:
        """A list item: a number, a quoted string or a word."""
        if tok.kind == "string":
            return tok.text[1:-1]
        if tok.kind == "symbol":
            raise self.error(f"unexpected {tok.text!r} in a list", tok.line)
        number = parse_number(tok.text)
        return tok.text if number is None else number

    def value(self, node: Node) -> list[Value]:
        """A field's value: ``[ ... ]`` (a list), ``( a | b )`` (flag words), a node, a
        quoted string, a word, or one or more numbers (an SFVec3f, say)."""
        tok = self.peek()
        if tok is None:
            self.take(node)
        assert tok is not None
        if tok.text == "[":
            self.pos += 1
            return self.list_items(node)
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
        return self.numbers(tok)

    def list_items(self, node: Node) -> list[Value]:
        """The items of a ``[ ... ]`` value after its ``[``, through its ``]``."""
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

    def numbers(self, tok: IvToken) -> list[Value]:
        """The numbers from ``tok`` on; an error when ``tok`` is not one (a stray symbol)."""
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
    tokens = tokenize_inventor(text, file)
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
    return t @ c @ r @ sr @ s @ np.linalg.inv(sr) @ c_inv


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


# --------------------------------------------------------------------------- polygons

# A cross product (twice a triangle's area) below this fraction of the polygon's squared
# size counts as zero: three points on one line, a triangle without area. Doubles carry
# about 1e-16; the demos' thinnest triangle (cangoal.wrl) is at 3e-3.
_FLAT = 1e-10
# A polygon with a point farther than this fraction of its size from its plane is
# reported (and triangulated in its projection onto that plane); nearer is rounding.
_NON_PLANAR = 1e-2


@dataclass(frozen=True)
class Triangulation:
    """The triangles of one polygon (indices into the point list, wound as the polygon),
    and what was wrong with it: ``None``, or a short phrase for the import report."""

    triangles: list[tuple[int, int, int]]
    defect: str | None = None


def _cross2(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of (a - o) x (b - o) for 2D points (the arrays broadcast)."""
    return ((a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1])
            - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0]))


@dataclass(frozen=True)
class _Planes:
    """Polygons (G of k points each) in 2D coordinates of their planes."""

    xy: np.ndarray  # (G, k, 2), turning counterclockwise
    twice_area: np.ndarray  # (G,)
    off_plane: np.ndarray  # (G,) the farthest point's distance from the plane
    size: np.ndarray  # (G,) the largest extent along x, y or z
    flat: np.ndarray  # (G,) the cross products that count as zero


def _planes(p: np.ndarray) -> _Planes:
    """Newell's plane of each polygon of ``p`` (G, k, 3): normal along its vector area
    (the best-fit plane of a planar or nearly planar polygon), through its centroid;
    coordinates (u, v) with u x v = normal, so the polygon turns counterclockwise."""
    centred = p - p.mean(axis=1, keepdims=True)
    vector = np.cross(centred, np.roll(centred, -1, axis=1)).sum(axis=1)
    twice_area = np.linalg.norm(vector, axis=1)
    normal = np.where(twice_area[:, None] > 0, vector, [0.0, 0.0, 1.0])
    normal = normal / np.linalg.norm(normal, axis=1, keepdims=True)
    # u: normal x the axis least along it (never parallel), unit
    axis = np.eye(3)[np.argmin(np.abs(normal), axis=1)]
    u = np.cross(normal, axis)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(normal, u)
    xy = np.stack([np.einsum("gkc,gc->gk", centred, u),
                   np.einsum("gkc,gc->gk", centred, v)], axis=2)
    off = np.abs(np.einsum("gkc,gc->gk", centred, normal)).max(axis=1)
    size = np.ptp(p, axis=1).max(axis=1)
    return _Planes(xy, twice_area, off, size, _FLAT * size * size)


def _turns_once(xy: np.ndarray) -> np.ndarray:
    """Whether each polygon (G, k, 2) turns through 2 pi in all: with no right turn, it is
    convex (a pentagram turns left only, but twice)."""
    a = xy - np.roll(xy, 1, axis=1)
    b = np.roll(xy, -1, axis=1) - xy
    turns = np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], (a * b).sum(axis=2))
    return np.abs(turns.sum(axis=1) - 2 * math.pi) < 1e-6


def _plain_fans(p: np.ndarray) -> np.ndarray:
    """Which polygons of ``p`` (G, k, 3) are fanned from their first point as they are:
    no point repeated next to itself, planar, strictly convex (every corner and every
    triangle of the fan has area). The rest need :func:`triangulate_polygon`'s care."""
    planes = _planes(p)
    xy, flat = planes.xy, planes.flat[:, None]
    repeated = np.all(p == np.roll(p, -1, axis=1), axis=2).any(axis=1)
    corners = _cross2(np.roll(xy, 1, axis=1), xy, np.roll(xy, -1, axis=1))
    fan = _cross2(xy[:, :1], xy[:, 1:-1], xy[:, 2:])
    plain: np.ndarray = (~repeated & (planes.off_plane <= _NON_PLANAR * planes.size)
                         & (corners > flat).all(axis=1) & (fan > flat).all(axis=1)
                         & _turns_once(xy))
    return plain


def _distinct(points: np.ndarray, polygon: Sequence[int]) -> list[int]:
    """The polygon without consecutive repeats (same index or same point), cyclically: a
    closing repeat of the first point (``0 1 2 3 0``) is one of them."""
    out: list[int] = []
    for i in polygon:
        if out and (i == out[-1] or np.array_equal(points[i], points[out[-1]])):
            continue
        out.append(i)
    while len(out) > 1 and (out[-1] == out[0] or np.array_equal(points[out[-1]],
                                                                 points[out[0]])):
        out.pop()
    return out


def _edges_cross(xy: np.ndarray) -> bool:
    """Whether two edges that share no end cross each other at an inner point of both."""
    a, b = xy, np.roll(xy, -1, axis=0)
    n = len(xy)
    i, j = np.triu_indices(n, 2)
    keep = ~((i == 0) & (j == n - 1))  # the last edge meets the first
    i, j = i[keep], j[keep]
    d1, d2 = _cross2(a[i], b[i], a[j]), _cross2(a[i], b[i], b[j])
    d3, d4 = _cross2(a[j], b[j], a[i]), _cross2(a[j], b[j], b[i])
    return bool(np.any((d1 * d2 < 0) & (d3 * d4 < 0)))


def _fan(order: Sequence[int], xy: np.ndarray, flat: float) -> list[tuple[int, int, int]]:
    """The fan from the first point, less its triangles without area (straight corners)."""
    return [(order[0], order[k], order[k + 1]) for k in range(1, len(order) - 1)
            if _cross2(xy[0], xy[k], xy[k + 1]) > flat]


def _ear_clip(xy: np.ndarray, flat: float) -> tuple[list[tuple[int, int, int]], bool]:
    """Ear clipping of a counterclockwise polygon: triangles as positions in ``xy``, and
    False if it got stuck (no ear: the polygon is not simple) and fanned the rest.

    An ear is a left turn (prev, i, next) with no other remaining point in or on its
    triangle (points that coincide with one of its corners excepted: a polygon may touch
    itself at a point). A corner where the boundary goes straight on, or back on itself,
    is removed without a triangle: the region is the same without it.
    """
    remaining = list(range(len(xy)))
    tris: list[tuple[int, int, int]] = []
    start = 0
    while len(remaining) > 3:
        p = xy[remaining]
        prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
        cross = _cross2(prev, p, nxt)
        straight = np.flatnonzero(np.abs(cross) <= flat)
        if len(straight):
            del remaining[int(straight[0])]
            continue
        m = len(remaining)
        for step in range(m):
            k = (start + step) % m
            if cross[k] <= flat:
                continue
            a, b, c = prev[k], p[k], nxt[k]
            corner = (np.all(p == a, axis=1) | np.all(p == b, axis=1)
                      | np.all(p == c, axis=1))
            inside = ((_cross2(a, b, p) >= -flat) & (_cross2(b, c, p) >= -flat)
                      & (_cross2(c, a, p) >= -flat) & ~corner)
            if not inside.any():
                tris.append((remaining[(k - 1) % m], remaining[k], remaining[(k + 1) % m]))
                del remaining[k]
                start = k % (m - 1)  # go on from the ear's next corner
                break
        else:
            return tris + _fan(remaining, xy[remaining], flat), False
    if _cross2(*xy[remaining]) > flat:
        tris.append((remaining[0], remaining[1], remaining[2]))
    return tris, True


def triangulate_polygon(points: np.ndarray, polygon: Sequence[int]) -> Triangulation:
    """Triangles covering a planar polygon of 3D ``points`` (``polygon`` indexes them, in
    order), wound as the polygon is.

    A convex polygon is fanned from its first point, as the reader always did (triangles
    without area left out); any other is projected onto its plane (Newell's normal) and
    ear-clipped, which is right for every simple polygon. Repeated points are skipped.
    A polygon with fewer than three distinct points, or without area (all its points on
    one line), gives no triangles and a defect; one whose edges cross, or that is far from
    planar, is triangulated all the same and reported.
    """
    order = _distinct(points, polygon)
    if len(order) < 3:
        return Triangulation([], f"fewer than 3 distinct points ({len(order)})")
    p = np.asarray(points, dtype=float)[order][None]
    if _plain_fans(p)[0]:
        return Triangulation([(order[0], order[k], order[k + 1])
                              for k in range(1, len(order) - 1)])
    planes = _planes(p)
    xy, flat = planes.xy[0], float(planes.flat[0])
    if planes.twice_area[0] <= flat:
        return Triangulation([], "no area (its points are on one line)" if len(order) == 3
                             else "no area (its points are on one line, or its loops cancel)")
    defect = None
    if (_cross2(np.roll(xy, 1, axis=0), xy, np.roll(xy, -1, axis=0)) >= -flat).all() \
            and _turns_once(xy[None])[0]:
        tris = _fan(order, xy, flat)
    else:
        local, unstuck = _ear_clip(xy, flat)
        tris = [(order[a], order[b], order[c]) for a, b, c in local]
        if not unstuck or _edges_cross(xy):
            defect = "its edges cross (not a simple polygon): the triangles may not match it"
    off, size = float(planes.off_plane[0]), float(planes.size[0])
    if defect is None and off > _NON_PLANAR * size:
        defect = f"not planar (a point {off:.3g} off its plane): triangulated in its projection"
    return Triangulation(tris, defect)


def triangulate_polygons(points: np.ndarray, polygons: Sequence[Sequence[int]]
                         ) -> list[Triangulation]:
    """:func:`triangulate_polygon` of each polygon, the plain convex ones (most faces of a
    mesh) fanned in one batch per number of points."""
    out: list[Triangulation | None] = [None] * len(polygons)
    by_size: dict[int, list[int]] = {}
    for k, poly in enumerate(polygons):
        if len(poly) >= 3:
            by_size.setdefault(len(poly), []).append(k)
    pts = np.asarray(points, dtype=float)
    for n, faces in by_size.items():
        index = np.array([polygons[k] for k in faces], dtype=np.int64)
        fans = np.stack([index[:, [0, j, j + 1]] for j in range(1, n - 1)], axis=1)
        for k, plain, tris in zip(faces, _plain_fans(pts[index]), fans.tolist(), strict=True):
            if plain:
                out[k] = Triangulation([(a, b, c) for a, b, c in tris])
    return [t if t is not None else triangulate_polygon(pts, polygons[k])
            for k, t in enumerate(out)]


def index_runs(points: np.ndarray, index: list[float], f: Fields, name: str
               ) -> list[list[int]]:
    """The runs of a ``coordIndex`` list (the faces of a face set, the strips of a strip
    set), ended by negative indices; an empty run (``-1 -1``) is none. An index that is
    not an integer or is beyond ``points`` is an error at the field's line."""
    runs: list[list[int]] = []
    run: list[int] = []
    for raw in [*index, -1.0]:
        i = int(raw)
        if i != raw:
            raise f.error(name, f"index {raw:g} is not an integer")
        if i < 0:
            if run:
                runs.append(run)
            run = []
            continue
        if i >= len(points):
            raise f.error(name, f"index {i} is beyond the {len(points)} points")
        run.append(i)
    return runs


def _listed(items: Sequence[int], noun: str) -> str:
    """``noun 3`` or ``4 nouns (1, 2, 5, 7)``, naming at most five."""
    listed = ", ".join(str(k) for k in items[:5]) + (", ..." if len(items) > 5 else "")
    return f"{noun} {listed}" if len(items) == 1 else f"{len(items)} {noun}s ({listed})"


def face_set(points: np.ndarray, index: list[float], f: Fields, name: str
             ) -> tuple[np.ndarray, list[int], list[str]]:
    """Triangles of a ``coordIndex`` list (:func:`triangulate_polygons`), for each triangle
    the number of the polygon it comes from, and the defects found (``FILE:LINE: ...``,
    one per kind of defect, naming the faces)."""
    polygons = index_runs(points, index, f, name)
    tris: list[tuple[int, int, int]] = []
    owner: list[int] = []
    defects: dict[str, list[int]] = {}
    for face, result in enumerate(triangulate_polygons(points, polygons)):
        tris += result.triangles
        owner += [face] * len(result.triangles)
        if result.defect is not None:
            defects.setdefault(result.defect, []).append(face)
    line = f.node.field_lines.get(name, f.node.line)
    messages = []
    for defect, faces in defects.items():
        dropped = "; dropped" if defect.startswith(("fewer", "no area")) else ""
        messages.append(f"{f.file}:{line}: {f.node.type} {name}: {_listed(faces, 'face')} of "
                        f"{len(polygons)}, counting from 0: {defect}{dropped}")
    return np.array(tris, dtype=np.int64).reshape(-1, 3), owner, messages


@dataclass(frozen=True)
class Strips:
    """The triangles of a triangle strip set (indices into its points), and for each the
    strip it belongs to and its number among all the strips' triangles (as ``PER_PART``
    and ``PER_FACE`` materials count them), with the defects found."""

    triangles: np.ndarray  # (T, 3)
    strip: list[int]
    face: list[int]
    defects: list[str]


def triangle_strips(points: np.ndarray, index: list[float], f: Fields, name: str) -> Strips:
    """The triangles of an ``IndexedTriangleStripSet``'s ``coordIndex``: strips ended by
    ``-1``, a strip of n points giving n - 2 triangles, (v[i], v[i+1], v[i+2]) for even i
    and (v[i+1], v[i], v[i+2]) for odd i (OpenGL's and Inventor's rule: every triangle
    winds as the first).

    A triangle with a repeated point is dropped without a word (a strip repeats a point to
    turn or to go on elsewhere); one of three distinct points on a line (no area), and a
    strip of fewer than 3 points, are dropped and reported (``FILE:LINE: ...``), as a face
    set's faces are."""
    strips = index_runs(points, index, f, name)
    rows: list[tuple[int, int, int]] = []
    strip_of: list[int] = []
    short: list[int] = []
    for k, run in enumerate(strips):
        if len(run) < 3:
            short.append(k)
        for i in range(len(run) - 2):
            a, b, c = run[i], run[i + 1], run[i + 2]
            rows.append((b, a, c) if i % 2 else (a, b, c))
            strip_of.append(k)
    tris = np.array(rows, dtype=np.int64).reshape(-1, 3)
    p = np.asarray(points, dtype=float)[tris]  # (T, 3, 3)
    repeated = (np.all(p[:, 0] == p[:, 1], axis=1) | np.all(p[:, 1] == p[:, 2], axis=1)
                | np.all(p[:, 0] == p[:, 2], axis=1))
    twice_area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    size = np.ptp(p, axis=1).max(axis=1) if len(p) else np.zeros(0)
    flat = ~repeated & (twice_area <= _FLAT * size * size)
    keep = np.flatnonzero(~repeated & ~flat)
    line = f.node.field_lines.get(name, f.node.line)
    where = f"{f.file}:{line}: {f.node.type} {name}"
    defects = []
    if short:
        defects.append(f"{where}: {_listed(short, 'strip')} of {len(strips)}, counting from "
                       "0: fewer than 3 points; dropped")
    if flat.any():
        defects.append(f"{where}: {_listed(np.flatnonzero(flat).tolist(), 'triangle')} of "
                       f"{len(tris)}, counting from 0: no area (its points are on one line); "
                       "dropped")
    return Strips(tris[keep], [strip_of[k] for k in keep], keep.tolist(), defects)


def colour_parts(points: np.ndarray, tris: np.ndarray, colours: list[RGBA], line: int,
                 defects: Sequence[str] = ()) -> list[Part]:
    """One part per distinct colour of a face set (faces in order of first appearance);
    the face set's ``defects`` go with the first."""
    parts: list[Part] = []
    by_colour: dict[RGBA, list[int]] = {}
    for k, c in enumerate(colours):
        by_colour.setdefault(c, []).append(k)
    for rgba, faces in by_colour.items():
        mesh = trimesh.Trimesh(points, tris[faces], process=False)
        mesh.remove_unreferenced_vertices()
        parts.append(Part(mesh, rgba, False, line, [] if parts else list(defects)))
    return parts


# --------------------------------------------------------------------------- Inventor

@dataclass
class State:
    """Inventor's traversal state as far as geometry and colour go: the current matrix,
    the Material's colours and transparencies, the MaterialBinding and the Coordinate3
    points. :mod:`tampbt.kautham.vrml` carries it through VRML 2.0 groups too (Coin's VRML
    nodes in Inventor files mix with Inventor's, which change it)."""

    matrix: np.ndarray
    diffuse: list[tuple[float, float, float]]
    transparency: list[float]
    binding: str = "OVERALL"
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def copy(self) -> State:
        return State(self.matrix.copy(), list(self.diffuse), list(self.transparency),
                     self.binding, self.points)

    def rgba(self, k: int = 0) -> RGBA:
        r, g, b = self.diffuse[min(k, len(self.diffuse) - 1)]
        alpha = 1.0 - self.transparency[min(k, len(self.transparency) - 1)]
        return (r, g, b, alpha)


# Inventor 2.1 / VRML 1.0 nodes without geometry that the reader accepts and ignores, with
# their fields (the Inventor Mentor's and the VRML 1.0 specification's): Info is metadata;
# ShapeHints (vertex order, solid or not, face type, crease angle: backface culling,
# two-sided lighting and smooth normals), Normal (normals for lighting: the converted
# meshes carry none), LightModel (lit or base colour), DrawStyle (filled, lines, points or
# invisible: drawing only, the shapes stay solid for collision) and PickStyle (mouse
# picking) change how shapes are drawn, not where they are. Callback (Inventor's
# SoCallback, no fields) calls the application's function during traversal: nothing in
# the file (glass.wrl, written by OFF2VRML).
_IGNORED: dict[str, tuple[str, ...]] = {
    "Info": ("string",),
    "Callback": (),
    "ShapeHints": ("vertexOrdering", "shapeType", "faceType", "creaseAngle"),
    "Normal": ("vector",),
    "LightModel": ("model",),
    "DrawStyle": ("style", "pointSize", "lineWidth", "linePattern"),
    "PickStyle": ("style",),
}
# Line and point sets: no faces, no volume; skipped with a warning.
_SETS = ("IndexedLineSet", "LineSet", "PointSet")

_BINDINGS = {"DEFAULT", "OVERALL", "PER_PART", "PER_PART_INDEXED", "PER_FACE",
             "PER_FACE_INDEXED", "PER_VERTEX", "PER_VERTEX_INDEXED"}
# SoVertexProperty's fields (Inventor 2.1; texCoord3 is Coin's and TGS's): the shape's
# points, and packed colours with their binding; normals and texture coordinates are read
# and not used (the converted meshes carry neither).
_VERTEX_PROPERTY = dict.fromkeys(["vertex", "normal", "texCoord", "texCoord3", "orderedRGBA",
                                  "normalBinding", "materialBinding"], "")


class InventorReader:
    """Traverses an Inventor 2.1 / VRML 1.0 scene graph into :class:`Part`."""

    def __init__(self, file: str | Path) -> None:
        self.file = file
        self.parts: list[Part] = []
        self.defects: list[str] = []  # of face sets that gave no triangles at all
        self.handlers: dict[str, Callable[[Node, State], None]] = {
            "Separator": self._separator, "Group": self._group,
            "Transform": self._transform, "Translation": self._translation,
            "Rotation": self._rotation, "Scale": self._scale,
            "MatrixTransform": self._matrix, "Material": self._material,
            "MaterialBinding": self._binding, "Cube": self._cube,
            "Cylinder": self._cylinder, "Sphere": self._sphere, "Cone": self._cone,
            "Coordinate3": self._coordinates, "IndexedFaceSet": self._face_set,
            "IndexedTriangleStripSet": self._strip_set, "RotationXYZ": self._rotation_xyz,
        }
        # Nodes without geometry of their own, read (their fields checked) and ignored:
        # metadata, and state that changes how shapes are drawn, lit or picked, not where
        # they are (the collision model is the shapes' triangles, as Kautham takes them).
        for name, allowed in _IGNORED.items():
            self.handlers[name] = self._ignored(allowed)
        # Line and point sets: no volume to collide with; skipped and reported.
        for name in _SETS:
            self.handlers[name] = self._set
        self.skipped = SkippedSets()

    def read(self, nodes: list[Node]) -> list[Part]:
        state = State(np.eye(4), [DEFAULT_RGBA[:3]], [0.0])
        for node in nodes:
            self.visit(node, state)
        return finish_parts(self.parts, self.defects, self.file, self.skipped)

    def visit(self, node: Node, state: State) -> None:
        handler = self.handlers.get(node.type)
        if handler is None:
            hint = ("this reader knows " + ", ".join(self.handlers)
                    + "; convert the model to .obj or .stl")
            if node.type.startswith("VRML"):  # Coin's VRML97 nodes in an Inventor file
                coin = [name for name in self.handlers if name.startswith("VRML")]
                takes = (f"takes {', '.join(coin)} and the nodes of their fields"
                         if coin else "takes none")
                hint = (f"{node.type} is Coin's VRML 2.0 node in an Inventor / VRML 1.0 "
                        f"file, where this reader {takes}: export the model as VRML 2.0 "
                        "('#VRML V2.0 utf8'), .obj or .stl")
            raise InputError(f"unsupported node {node.type}", file=self.file,
                             line=node.line, hint=hint)
        handler(node, state)

    def fields(self, node: Node, allowed: dict[str, str]) -> Fields:
        return Fields(node, allowed, self.file)

    def _group_children(self, node: Node, state: State) -> None:
        self.fields(node, {"renderCaching": "", "boundingBoxCaching": "",
                           "renderCulling": "", "pickCulling": ""})
        for child in node.children:
            self.visit(child, state)

    def _separator(self, node: Node, state: State) -> None:
        self._group_children(node, state.copy())

    def _group(self, node: Node, state: State) -> None:
        self._group_children(node, state)

    def _leaf(self, node: Node, allowed: dict[str, str]) -> Fields:
        if node.children:
            raise InputError(f"{node.type} takes no child nodes", file=self.file,
                             line=node.children[0].line)
        return self.fields(node, allowed)

    def _transform(self, node: Node, state: State) -> None:
        f = self._leaf(node, dict.fromkeys(
            ["translation", "rotation", "scaleFactor", "scaleOrientation", "center"], ""))
        state.matrix = state.matrix @ transform_matrix(f, "scaleFactor")

    def _translation(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"translation": ""})
        state.matrix = state.matrix @ translation_matrix(f.floats("translation", [0, 0, 0], 3))

    def _rotation(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"rotation": ""})
        state.matrix = state.matrix @ rotation_matrix(f.floats("rotation", [0, 0, 1, 0], 4))

    def _rotation_xyz(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"axis": "", "angle": ""})
        axis = f.word("axis", "X")
        if axis not in ("X", "Y", "Z"):
            raise f.error("axis", f"must be X, Y or Z, got {axis}")
        vector = [1.0 if axis == a else 0.0 for a in "XYZ"]
        state.matrix = state.matrix @ rotation_matrix([*vector, f.number("angle", 0.0)])

    def _ignored(self, allowed: Sequence[str]) -> Callable[[Node, State], None]:
        def ignore(node: Node, state: State) -> None:
            self._leaf(node, dict.fromkeys(allowed, ""))
        return ignore

    def _set(self, node: Node, state: State) -> None:
        self.skipped.add(node)

    def _scale(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"scaleFactor": ""})
        state.matrix = state.matrix @ scale_matrix(f.floats("scaleFactor", [1, 1, 1], 3))

    def _matrix(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"matrix": ""})
        m = np.array(f.floats("matrix", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 16))
        # Inventor's matrices act on row vectors (p' = p M): the column form is M^T.
        state.matrix = state.matrix @ m.reshape(4, 4).T

    def _material(self, node: Node, state: State) -> None:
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

    def _binding(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"value": ""})
        value = f.word("value", "OVERALL")
        if value not in _BINDINGS:
            raise f.error("value", f"unknown binding {value}")
        state.binding = value

    def _add(self, node: Node, state: State, mesh: trimesh.Trimesh) -> None:
        mesh.apply_transform(state.matrix)
        self.parts.append(Part(mesh, state.rgba(), True, node.line))

    def _cube(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"width": "", "height": "", "depth": ""})
        extents = [f.number(k, 2.0, positive=True) for k in ("width", "height", "depth")]
        self._add(node, state, trimesh.creation.box(extents=extents))

    def _cylinder(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"radius": "", "height": "", "parts": ""})
        self._add(node, state, cylinder(f.number("radius", 1.0, True),
                                        f.number("height", 2.0, True)))

    def _cone(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"bottomRadius": "", "height": "", "parts": ""})
        self._add(node, state, cone(f.number("bottomRadius", 1.0, True),
                                    f.number("height", 2.0, True)))

    def _sphere(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"radius": ""})
        self._add(node, state, sphere(f.number("radius", 1.0, True)))

    def _coordinates(self, node: Node, state: State) -> None:
        f = self._leaf(node, {"point": ""})
        state.points = np.array(f.floats("point", [], multiple=3)).reshape(-1, 3)

    def _vertex_property(self, f: Fields, state: State) -> State:
        """The state a vertex shape draws in: ``state``, or with its ``vertexProperty``'s
        values where it has them (as Coin and Inventor take it: its ``vertex`` points
        replace Coordinate3's when there are any, its ``orderedRGBA`` colours, with its
        ``materialBinding``, replace Material's and MaterialBinding's when there are any).
        The shape's own state only: nothing of it goes on to the shapes after."""
        vp = f.node_value("vertexProperty")
        if vp is None:
            return state
        if vp.type != "VertexProperty":
            raise InputError(f"{f.node.type} vertexProperty: expected a VertexProperty "
                             f"node, got {vp.type}", file=self.file, line=vp.line)
        v = self._leaf(vp, _VERTEX_PROPERTY)
        for name in ("normalBinding", "materialBinding"):
            if v.word(name, "OVERALL") not in _BINDINGS:
                raise v.error(name, f"unknown binding {v.word(name, 'OVERALL')}")
        out = state.copy()
        vertex = v.floats("vertex", [], multiple=3)
        if vertex:
            out.points = np.array(vertex).reshape(-1, 3)
        packed = v.floats("orderedRGBA", [])
        if packed:
            bad = [c for c in packed if c != int(c) or not 0 <= c < 2**32]
            if bad:
                raise v.error("orderedRGBA", f"{bad[0]:g} is not a packed 0xRRGGBBAA colour")
            rgba = [[(int(c) >> shift & 0xFF) / 255.0 for shift in (24, 16, 8, 0)]
                    for c in packed]
            out.diffuse = [(r, g, b) for r, g, b, _ in rgba]
            out.transparency = [1.0 - a for *_, a in rgba]
            out.binding = v.word("materialBinding", "OVERALL")
        return out

    def _colours(self, state: State, f: Fields, faces: list[int], parts: list[int],
                 face_noun: str, part_noun: str) -> list[RGBA]:
        """The colour of each triangle by the material binding: ``faces`` and ``parts``
        number each triangle's face and part (a face set's parts are its faces, a strip
        set's its strips); ``*_INDEXED`` bindings look the colour up in materialIndex."""
        binding = state.binding
        if binding.startswith("PER_PART"):
            owner, noun = parts, part_noun
        elif binding.startswith("PER_FACE"):
            owner, noun = faces, face_noun
        else:  # OVERALL, DEFAULT; per-vertex colours are drawn with the first colour
            return [state.rgba()] * len(faces)
        if not binding.endswith("_INDEXED"):
            return [state.rgba(k) for k in owner]
        index = [int(i) for i in f.floats("materialIndex", [])]
        count = owner[-1] + 1
        if len(index) < count:
            raise f.error("materialIndex", f"has {len(index)} entries for {count} {noun}")
        bad = [i for i in index if not 0 <= i < len(state.diffuse)]
        if bad:
            raise f.error("materialIndex", f"index {bad[0]} is beyond the "
                          f"{len(state.diffuse)} colours of the Material")
        return [state.rgba(index[k]) for k in owner]

    def _face_set(self, node: Node, state: State) -> None:
        f = self._leaf(node, dict.fromkeys(
            ["coordIndex", "materialIndex", "normalIndex", "textureCoordIndex",
             "vertexProperty"], ""))
        state = self._vertex_property(f, state)
        tris, owner, defects = face_set(state.points, f.floats("coordIndex", []), f,
                                        "coordIndex")
        if len(tris) == 0:
            self.defects += defects
            return
        colours = self._colours(state, f, owner, owner, "faces", "faces")
        points = trimesh.transform_points(state.points, state.matrix)
        self.parts.extend(colour_parts(points, tris, colours, node.line, defects))

    def _strip_set(self, node: Node, state: State) -> None:
        """SoIndexedTriangleStripSet: :func:`triangle_strips` of the current points (a
        ``vertexProperty``'s or Coordinate3's); materials bound as a face set's, by strip
        for ``PER_PART`` and by triangle for ``PER_FACE``."""
        f = self._leaf(node, dict.fromkeys(
            ["coordIndex", "materialIndex", "normalIndex", "textureCoordIndex",
             "vertexProperty"], ""))
        state = self._vertex_property(f, state)
        strips = triangle_strips(state.points, f.floats("coordIndex", []), f, "coordIndex")
        if len(strips.triangles) == 0:
            self.defects += strips.defects
            return
        colours = self._colours(state, f, strips.face, strips.strip, "triangles", "strips")
        points = trimesh.transform_points(state.points, state.matrix)
        self.parts.extend(colour_parts(points, strips.triangles, colours, node.line,
                                       strips.defects))


class SkippedSets:
    """The line and point sets a reader skipped (they have no volume to collide with), by
    node type, with their lines: one warning per type for the import report."""

    def __init__(self) -> None:
        self.lines: dict[str, list[int]] = {}

    def add(self, node: Node) -> None:
        lines = self.lines.setdefault(node.type, [])
        if node.line not in lines:  # a USEd node is one set
            lines.append(node.line)

    def __bool__(self) -> bool:
        return bool(self.lines)

    def first_line(self) -> int:
        return min(line for lines in self.lines.values() for line in lines)

    def messages(self, file: str | Path) -> list[str]:
        return [skipped_message(file, kind, lines) for kind, lines in self.lines.items()]


def skipped_message(file: str | Path, kind: str, lines: Sequence[int]) -> str:
    """The warning for ``kind`` elements skipped at ``lines`` of ``file`` (line or point
    sets: nothing to collide with)."""
    if len(lines) == 1:
        what = f"{kind} skipped"
    else:
        listed = ", ".join(str(k) for k in lines[:5]) + (", ..." if len(lines) > 5 else "")
        what = f"{len(lines)} {kind} skipped (lines {listed})"
    return f"{file}:{lines[0]}: {what}: line and point sets have no volume to collide with"


def check_header(text: str, file: str | Path, headers: tuple[str, ...]) -> str:
    """The first line if it is one of ``headers`` (compared by prefix), else an error."""
    first = text.split("\n", 1)[0].strip()
    for h in headers:
        if first.startswith(h):
            return h
    raise InputError(f"not a supported model file: first line {first[:40]!r}", file=file,
                     line=1, hint="expected one of: " + ", ".join(repr(h) for h in headers))


def finish_parts(parts: list[Part], defects: list[str], file: str | Path,
                 skipped: SkippedSets | None = None) -> list[Part]:
    """``parts``, the ``defects`` of face sets left without triangles and the warnings of
    the ``skipped`` line and point sets given to the first; no parts at all is an error
    (naming the first such defect, or the sets when nothing else was there)."""
    skipped = skipped or SkippedSets()
    if not parts:
        if skipped and not defects:
            kinds = ", ".join(f"{len(lines)} {kind}" for kind, lines in skipped.lines.items())
            raise InputError(
                f"the model has no solid shapes: only line and point sets ({kinds}), which "
                "have no volume to collide with", file=file, line=skipped.first_line(),
                hint="a model needs faces or primitives (Cube, IndexedFaceSet, ...): "
                     "export it with its faces")
        raise InputError("the model has no shapes", file=file, line=1,
                         hint=f"its faces were dropped: {defects[0]}" if defects else None)
    parts[0].defects[:0] = defects + skipped.messages(file)
    return parts


# The header lines of the texts this reader takes (VRML 1.0 is Inventor's subset); VRML
# 2.0 goes to tampbt.kautham.vrml. The header decides, not the file's suffix: the demos
# have Inventor files named .wrl (the IOC lab's can.wrl, the TX90's base_mobile.wrl).
INVENTOR_HEADERS = ("#Inventor V2.1 ascii", "#Inventor V2.0 ascii", "#VRML V1.0 ascii")
VRML2_HEADERS = ("#VRML V2.0 utf8",)


def read_inventor_text(text: str, file: str | Path) -> list[Part]:
    """The parts of an Inventor 2.1 ascii or VRML 1.0 text, Coin's VRML97 nodes in it
    (``VRMLGroup``, ``VRMLShape``, ...) read with VRML 2.0's semantics by
    :func:`tampbt.kautham.vrml.with_coin_nodes`."""
    # imported here: tampbt.kautham.vrml builds on this module
    from tampbt.kautham.vrml import with_coin_nodes

    check_header(text, file, INVENTOR_HEADERS)
    return with_coin_nodes(InventorReader(file)).read(parse_nodes(text, file))


def read_inventor(path: Path) -> list[Part]:
    """The parts of an Open Inventor ``.iv`` file (or a VRML 1.0 file)."""
    return read_inventor_text(read_text_file(path, "model file"), path)

