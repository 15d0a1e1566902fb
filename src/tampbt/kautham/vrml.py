"""A small reader of VRML (``.wrl``) geometry: VRML 1.0 and VRML 2.0 (VRML97) ascii.

No maintained Python library reads VRML (trimesh, pycollada and meshio do not), so this
module reads what Kautham's demo models use. VRML 1.0 is Open Inventor's subset and goes
through :mod:`tampbt.kautham.inventor` (the demos' ``cangoal.wrl`` is VRML 1.0:
``Separator``, ``MaterialBinding``, ``Material``, ``Coordinate3``, ``IndexedFaceSet``).
VRML 2.0 files are read for ``Transform``, ``Group``, ``Shape``, ``Appearance``,
``Material``, ``Box``, ``Cylinder``, ``Sphere``, ``Cone``, ``IndexedFaceSet`` with a
``Coordinate`` node, and ``DEF``/``USE``; any other node is an
:class:`~tampbt.errors.InputError` naming the file, line and node.

VRML 2.0 semantics: a ``Transform``'s children are in its frame (T * C * R * SR * S * SR^-1
* C^-1); ``Box`` size is the full extents; ``Cylinder`` and ``Cone`` stand on y, centred.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.kautham.inventor import (
    DEFAULT_RGBA,
    RGBA,
    Fields,
    Node,
    Part,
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

_GROUP_FIELDS = dict.fromkeys(["children", "bboxCenter", "bboxSize"], "")
_TRANSFORM_FIELDS = dict.fromkeys(
    ["children", "translation", "rotation", "scale", "scaleOrientation", "center",
     "bboxCenter", "bboxSize"], "")


class Vrml2Reader:
    """Traverses a VRML 2.0 scene graph into :class:`Part`."""

    def __init__(self, file: str | Path) -> None:
        self.file = file
        self.parts: list[Part] = []
        self.defects: list[str] = []  # of face sets that gave no triangles at all
        self.handlers: dict[str, Callable[[Node, np.ndarray], None]] = {
            "Transform": self._transform, "Group": self._group, "Shape": self._shape,
        }

    def unsupported(self, node: Node, known: list[str]) -> InputError:
        return InputError(f"unsupported node {node.type}", file=self.file, line=node.line,
                          hint="this reader knows " + ", ".join(known)
                          + " here; convert the model to .obj or .stl")

    def fields(self, node: Node, allowed: dict[str, str]) -> Fields:
        if node.children:  # VRML 2.0 puts nodes in fields only
            raise InputError(f"{node.children[0].type} is not in a field of {node.type}",
                             file=self.file, line=node.children[0].line)
        return Fields(node, allowed, self.file)

    def read(self, nodes: list[Node]) -> list[Part]:
        for node in nodes:
            self.visit(node, np.eye(4))
        return finish_parts(self.parts, self.defects, self.file)

    def visit(self, node: Node, matrix: np.ndarray) -> None:
        handler = self.handlers.get(node.type)
        if handler is None:
            raise self.unsupported(node, list(self.handlers))
        handler(node, matrix)

    def _group(self, node: Node, matrix: np.ndarray) -> None:
        for child in self.fields(node, _GROUP_FIELDS).nodes("children"):
            self.visit(child, matrix)

    def _transform(self, node: Node, matrix: np.ndarray) -> None:
        f = self.fields(node, _TRANSFORM_FIELDS)
        inner = matrix @ transform_matrix(f, "scale")
        for child in f.nodes("children"):
            self.visit(child, inner)

    def _colour(self, appearance: Node | None) -> RGBA:
        if appearance is None:
            return (1.0, 1.0, 1.0, 1.0)  # VRML 2.0: no material is unlit white
        if appearance.type != "Appearance":
            raise self.unsupported(appearance, ["Appearance"])
        f = self.fields(appearance, dict.fromkeys(["material", "texture",
                                                   "textureTransform"], ""))
        material = f.node_value("material")
        if material is None:
            return (1.0, 1.0, 1.0, 1.0)
        if material.type != "Material":
            raise self.unsupported(material, ["Material"])
        m = self.fields(material, dict.fromkeys(
            ["diffuseColor", "ambientIntensity", "emissiveColor", "shininess",
             "specularColor", "transparency"], ""))
        r, g, b = m.floats("diffuseColor", list(DEFAULT_RGBA[:3]), 3)
        return (r, g, b, 1.0 - m.number("transparency", 0.0))

    def _shape(self, node: Node, matrix: np.ndarray) -> None:
        f = self.fields(node, {"appearance": "", "geometry": ""})
        rgba = self._colour(f.node_value("appearance"))
        geometry = f.node_value("geometry")
        if geometry is None:
            return
        g_type = geometry.type
        if g_type == "IndexedFaceSet":
            self._face_set(geometry, matrix, rgba)
            return
        mesh: trimesh.Trimesh
        if g_type == "Box":
            g = self.fields(geometry, {"size": ""})
            size = g.floats("size", [2.0, 2.0, 2.0], 3)
            if min(size) <= 0:
                raise g.error("size", "must be positive")
            mesh = trimesh.creation.box(extents=size)
        elif g_type == "Cylinder":
            g = self.fields(geometry, dict.fromkeys(["radius", "height", "side", "top",
                                                     "bottom"], ""))
            mesh = cylinder(g.number("radius", 1.0, True), g.number("height", 2.0, True))
        elif g_type == "Cone":
            g = self.fields(geometry, dict.fromkeys(["bottomRadius", "height", "side",
                                                     "bottom"], ""))
            mesh = cone(g.number("bottomRadius", 1.0, True), g.number("height", 2.0, True))
        elif g_type == "Sphere":
            g = self.fields(geometry, {"radius": ""})
            mesh = sphere(g.number("radius", 1.0, True))
        else:
            raise self.unsupported(geometry, ["Box", "Cylinder", "Cone", "Sphere",
                                              "IndexedFaceSet"])
        mesh.apply_transform(matrix)
        self.parts.append(Part(mesh, rgba, True, geometry.line))

    def _face_set(self, node: Node, matrix: np.ndarray, rgba: RGBA) -> None:
        f = self.fields(node, dict.fromkeys(
            ["coord", "coordIndex", "ccw", "convex", "solid", "creaseAngle", "normal",
             "normalIndex", "normalPerVertex", "texCoord", "texCoordIndex", "color",
             "colorIndex", "colorPerVertex"], ""))
        coord = f.node_value("coord")
        if coord is None:
            return
        if coord.type != "Coordinate":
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


def read_vrml_text(text: str, file: str | Path) -> list[Part]:
    """The parts of a VRML 1.0 or 2.0 text (by its header line)."""
    header = check_header(text, file, ("#VRML V1.0 ascii", "#VRML V2.0 utf8"))
    if header.startswith("#VRML V1.0"):
        return read_inventor_text(text, file)
    return Vrml2Reader(file).read(parse_nodes(text, file))


def read_vrml(path: Path) -> list[Part]:
    """The parts of a ``.wrl`` file."""
    return read_vrml_text(read_text_file(path, "model file"), path)
