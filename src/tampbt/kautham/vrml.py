"""A small reader of VRML (``.wrl``) geometry: VRML 1.0 and VRML 2.0 (VRML97) ascii.

No maintained Python library reads VRML (trimesh, pycollada and meshio do not), so this
module reads what Kautham's demo models use. VRML 1.0 is Open Inventor's subset and goes
through :mod:`tampbt.kautham.inventor` (the demos' ``cangoal.wrl`` is VRML 1.0:
``Separator``, ``MaterialBinding``, ``Material``, ``Coordinate3``, ``IndexedFaceSet``).
VRML 2.0 files are read for ``Transform``, ``Group``, ``Switch``, ``Shape``,
``Appearance``, ``Material``, ``Box``, ``Cylinder``, ``Sphere``, ``Cone``,
``IndexedFaceSet`` with a ``Coordinate`` node, and ``DEF``/``USE``; a Shape whose geometry
is an ``IndexedLineSet`` or a ``PointSet`` is skipped with a warning (no volume to collide
with); any other node is an :class:`~tampbt.errors.InputError` naming the file, line and
node.

Coin's VRML97 node classes, which Coin (FreeCAD's export) writes into Inventor and VRML 1.0
files (the AllegroHand's models: ``VRMLGroup``, ``VRMLTransform``, ``VRMLSwitch``,
``VRMLShape``, ``VRMLAppearance``, ``VRMLMaterial``, ``VRMLIndexedFaceSet``,
``VRMLCoordinate``, ...), are VRML97's nodes and fields under names prefixed ``VRML``: the
same :class:`Vrml2Reader` reads them (:func:`with_coin_nodes`), mixed with the Inventor
nodes around and among them as Coin traverses them.

:func:`read_model_text` picks the reader by the header line, not the suffix: the demos
have Inventor 2.1 files named ``.wrl``.

VRML 2.0 semantics: a ``Transform``'s children are in its frame (T * C * R * SR * S * SR^-1
* C^-1); ``Box`` size is the full extents; ``Cylinder`` and ``Cone`` stand on y, centred;
``Switch`` reads the choice ``whichChoice`` numbers, none when it is negative or beyond.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.kautham.inventor import (
    DEFAULT_RGBA,
    INVENTOR_HEADERS,
    RGBA,
    VRML2_HEADERS,
    Fields,
    InventorReader,
    Node,
    Part,
    SkippedSets,
    State,
    check_header,
    colour_parts,
    cone,
    cylinder,
    face_set,
    finish_parts,
    parse_nodes,
    read_inventor_text,
    sphere,
    transform_matrix,
)
from tampbt.kautham.meshlib import trimesh

# VRML 2.0 geometry without faces: skipped with a warning (no volume to collide with).
_SETS = ("IndexedLineSet", "PointSet")
_PRIMITIVES = ("Box", "Cylinder", "Cone", "Sphere")
_GROUP_FIELDS = ("children", "bboxCenter", "bboxSize")
_TRANSFORM_FIELDS = (*_GROUP_FIELDS, "translation", "rotation", "scale", "scaleOrientation",
                     "center")
# Coin's VRML97 classes add fields of Inventor's for caching and culling, which change how
# the scene is drawn, not what it holds: SoVRMLGroup (and SoVRMLTransform, its subclass)
# has SoSeparator's four, SoVRMLShape two.
_COIN_GROUP_FIELDS = ("renderCaching", "boundingBoxCaching", "renderCulling", "pickCulling")
_COIN_SHAPE_FIELDS = ("renderCaching", "boundingBoxCaching")
# Coin's SoVRMLSwitch whichChoice values beyond VRML97's (where a negative one chooses
# nothing): SO_SWITCH_ALL traverses every choice, SO_SWITCH_INHERIT an enclosing switch's.
_SWITCH_ALL, _SWITCH_INHERIT = -3, -2
# The prefix of Coin's VRML97 node classes' names in Inventor files (VRMLGroup, ...).
COIN_PREFIX = "VRML"


class Vrml2Reader:
    """Traverses a VRML 2.0 scene graph into :class:`Part`.

    With ``prefix="VRML"`` and an ``inventor`` reader it reads Coin's VRML97 node classes
    in an Inventor / VRML 1.0 file instead (the AllegroHand's models: ``VRMLGroup``,
    ``VRMLTransform``, ``VRMLShape``, ...: VRML97's nodes and fields under names prefixed
    ``VRML``) with the same semantics. There, as Coin traverses them, the Inventor nodes
    among a group's children (``RotationXYZ``, ``Scale``) go to ``inventor`` and change the
    state for the siblings after them, what changes inside a group stays inside it (Coin's
    SoVRMLGroup pushes and pops the state, as SoSeparator), and the parts go to
    ``inventor``'s.
    """

    def __init__(self, file: str | Path, prefix: str = "",
                 inventor: InventorReader | None = None) -> None:
        self.file = file
        self.prefix = prefix
        self.inventor = inventor
        self.parts: list[Part] = [] if inventor is None else inventor.parts
        # of face sets that gave no triangles at all
        self.defects: list[str] = [] if inventor is None else inventor.defects
        self.skipped = SkippedSets() if inventor is None else inventor.skipped
        coin_group = _COIN_GROUP_FIELDS if inventor is not None else ()
        coin_shape = _COIN_SHAPE_FIELDS if inventor is not None else ()
        self.group_fields = dict.fromkeys((*_GROUP_FIELDS, *coin_group), "")
        self.transform_fields = dict.fromkeys((*_TRANSFORM_FIELDS, *coin_group), "")
        self.shape_fields = dict.fromkeys(("appearance", "geometry", *coin_shape), "")
        self.handlers: dict[str, Callable[[Node, State], None]] = {
            prefix + "Transform": self._transform, prefix + "Group": self._group,
            prefix + "Shape": self._shape, prefix + "Switch": self._switch,
        }
        if inventor is not None:
            # Coin also takes a VRML97 material or geometry node by itself among Inventor
            # nodes (SAHand's Cover.wrl: VRMLMaterial, then VRMLCylinder): the material
            # sets the state's colour (SoVRMLMaterial: one diffuse colour and
            # transparency), the geometry is drawn in the state's colour.
            self.handlers[prefix + "Material"] = self._state_material
            for kind in (*_PRIMITIVES, "IndexedFaceSet", *_SETS):
                self.handlers[prefix + kind] = self._state_geometry

    def kind(self, node: Node) -> str:
        """The VRML 2.0 type of ``node``: its name less the prefix ("" if it lacks it)."""
        return node.type[len(self.prefix):] if node.type.startswith(self.prefix) else ""

    def unsupported(self, node: Node, known: list[str]) -> InputError:
        names = ", ".join(self.prefix + k for k in known)
        also = " (and Inventor's nodes among a group's children)" if self.inventor else ""
        return InputError(f"unsupported node {node.type}", file=self.file, line=node.line,
                          hint=f"this reader knows {names} here{also}; convert the model "
                               "to .obj or .stl")

    def fields(self, node: Node, allowed: dict[str, str]) -> Fields:
        if node.children:  # VRML 2.0 puts nodes in fields only
            raise InputError(f"{node.children[0].type} is not in a field of {node.type}",
                             file=self.file, line=node.children[0].line)
        return Fields(node, allowed, self.file)

    def read(self, nodes: list[Node]) -> list[Part]:
        state = State(np.eye(4), [DEFAULT_RGBA[:3]], [0.0])
        for node in nodes:
            self.visit(node, state)
        return finish_parts(self.parts, self.defects, self.file, self.skipped)

    def visit(self, node: Node, state: State) -> None:
        handler = self.handlers.get(node.type)
        if handler is not None:
            handler(node, state)
        elif self.inventor is not None and not node.type.startswith(self.prefix):
            self.inventor.visit(node, state)  # an Inventor node among Coin's VRML nodes
        else:
            raise self.unsupported(node, [name[len(self.prefix):] for name in self.handlers])

    def _group(self, node: Node, state: State) -> None:
        inner = state.copy()
        for child in self.fields(node, self.group_fields).nodes("children"):
            self.visit(child, inner)

    def _transform(self, node: Node, state: State) -> None:
        f = self.fields(node, self.transform_fields)
        inner = state.copy()
        inner.matrix = state.matrix @ transform_matrix(f, "scale")
        for child in f.nodes("children"):
            self.visit(child, inner)

    def _switch(self, node: Node, state: State) -> None:
        """VRML97's Switch: the choice ``whichChoice`` numbers (from 0), none if it is
        negative or beyond them; Coin's -3 (SO_SWITCH_ALL) chooses them all. Only what is
        chosen is read, in the switch's state (Switch is no separator)."""
        f = self.fields(node, {"choice": "", "whichChoice": ""})
        choice = f.nodes("choice")
        which = f.number("whichChoice", -1.0)
        if which != int(which):
            raise f.error("whichChoice", f"must be an integer, got {which:g}")
        if self.inventor is not None and which == _SWITCH_INHERIT:
            raise f.error("whichChoice", "-2 (Coin's SO_SWITCH_INHERIT) is not supported: "
                          "set the choice's number")
        if self.inventor is not None and which == _SWITCH_ALL:
            chosen = choice
        else:
            chosen = choice[int(which):int(which) + 1] if which >= 0 else []
        for child in chosen:
            self.visit(child, state)

    def _colour(self, appearance: Node | None) -> RGBA:
        if appearance is None:
            return (1.0, 1.0, 1.0, 1.0)  # VRML 2.0: no material is unlit white
        if self.kind(appearance) != "Appearance":
            raise self.unsupported(appearance, ["Appearance"])
        f = self.fields(appearance, dict.fromkeys(["material", "texture",
                                                   "textureTransform"], ""))
        material = f.node_value("material")
        if material is None:
            return (1.0, 1.0, 1.0, 1.0)
        return self._material(material)

    def _material(self, material: Node) -> RGBA:
        if self.kind(material) != "Material":
            raise self.unsupported(material, ["Material"])
        m = self.fields(material, dict.fromkeys(
            ["diffuseColor", "ambientIntensity", "emissiveColor", "shininess",
             "specularColor", "transparency"], ""))
        r, g, b = m.floats("diffuseColor", list(DEFAULT_RGBA[:3]), 3)
        return (r, g, b, 1.0 - m.number("transparency", 0.0))

    def _state_material(self, node: Node, state: State) -> None:
        r, g, b, alpha = self._material(node)
        state.diffuse, state.transparency = [(r, g, b)], [1.0 - alpha]

    def _state_geometry(self, node: Node, state: State) -> None:
        self._geometry(node, state.matrix, state.rgba())

    def _shape(self, node: Node, state: State) -> None:
        f = self.fields(node, self.shape_fields)
        rgba = self._colour(f.node_value("appearance"))
        geometry = f.node_value("geometry")
        if geometry is not None:
            self._geometry(geometry, state.matrix, rgba)

    def _geometry(self, geometry: Node, matrix: np.ndarray, rgba: RGBA) -> None:
        kind = self.kind(geometry)
        if kind == "IndexedFaceSet":
            self._face_set(geometry, matrix, rgba)
        elif kind in _SETS:
            self.skipped.add(geometry)
        elif kind in _PRIMITIVES:
            mesh = self._primitive(geometry, kind)
            mesh.apply_transform(matrix)
            self.parts.append(Part(mesh, rgba, True, geometry.line))
        else:
            raise self.unsupported(geometry, [*_PRIMITIVES, "IndexedFaceSet", *_SETS])

    def _primitive(self, geometry: Node, kind: str) -> trimesh.Trimesh:
        """The mesh of a Box, Cylinder, Cone or Sphere, in its own frame."""
        if kind == "Box":
            g = self.fields(geometry, {"size": ""})
            size = g.floats("size", [2.0, 2.0, 2.0], 3)
            if min(size) <= 0:
                raise g.error("size", "must be positive")
            return trimesh.creation.box(extents=size)
        if kind == "Cylinder":
            g = self.fields(geometry, dict.fromkeys(["radius", "height", "side", "top",
                                                     "bottom"], ""))
            return cylinder(g.number("radius", 1.0, True), g.number("height", 2.0, True))
        if kind == "Cone":
            g = self.fields(geometry, dict.fromkeys(["bottomRadius", "height", "side",
                                                     "bottom"], ""))
            return cone(g.number("bottomRadius", 1.0, True), g.number("height", 2.0, True))
        g = self.fields(geometry, {"radius": ""})
        return sphere(g.number("radius", 1.0, True))

    def _face_set(self, node: Node, matrix: np.ndarray, rgba: RGBA) -> None:
        f = self.fields(node, dict.fromkeys(
            ["coord", "coordIndex", "ccw", "convex", "solid", "creaseAngle", "normal",
             "normalIndex", "normalPerVertex", "texCoord", "texCoordIndex", "color",
             "colorIndex", "colorPerVertex"], ""))
        coord = f.node_value("coord")
        if coord is None:
            return
        if self.kind(coord) != "Coordinate":
            raise self.unsupported(coord, ["Coordinate"])
        c = self.fields(coord, {"point": ""})
        points = np.array(c.floats("point", [], multiple=3)).reshape(-1, 3)
        tris, owner, defects = face_set(points, f.floats("coordIndex", []), f, "coordIndex")
        if len(tris) == 0:
            self.defects += defects
            return
        if f.word("ccw", "TRUE") == "FALSE":
            tris = tris[:, ::-1]
        world = trimesh.transform_points(points, matrix)
        self.parts.extend(colour_parts(world, tris, [rgba] * len(owner), node.line,
                                       defects))


def with_coin_nodes(reader: InventorReader) -> InventorReader:
    """``reader`` taking Coin's VRML97 node classes too (``VRMLGroup``, ``VRMLTransform``,
    ``VRMLSwitch``, ``VRMLShape`` and the nodes of their fields), read by a
    :class:`Vrml2Reader` with the prefix ``VRML``: what Coin (FreeCAD's export) writes into
    Inventor and VRML 1.0 files, the AllegroHand's models."""
    coin = Vrml2Reader(reader.file, prefix=COIN_PREFIX, inventor=reader)
    for name in coin.handlers:
        reader.handlers[name] = coin.visit
    return reader


def read_model_text(text: str, file: str | Path) -> list[Part]:
    """The parts of an Open Inventor 2.x, VRML 1.0 or VRML 2.0 text, read by the reader its
    header line names (whatever the file's suffix)."""
    header = check_header(text, file, INVENTOR_HEADERS + VRML2_HEADERS)
    if header in INVENTOR_HEADERS:
        return read_inventor_text(text, file)
    return Vrml2Reader(file).read(parse_nodes(text, file))


def read_vrml_text(text: str, file: str | Path) -> list[Part]:
    """The parts of a VRML 1.0 or 2.0 text (or an Inventor one: by its header line)."""
    return read_model_text(text, file)


def read_model(path: Path) -> list[Part]:
    """The parts of a ``.iv`` or ``.wrl`` file, by its header line."""
    return read_model_text(read_text_file(path, "model file"), path)


def read_vrml(path: Path) -> list[Part]:
    """The parts of a ``.wrl`` file (:func:`read_model`)."""
    return read_model(path)
