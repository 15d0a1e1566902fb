"""Kautham's URDF models made loadable by pybullet: :func:`convert_urdf`.

Kautham's demo URDFs name meshes pybullet cannot read: Open Inventor ``.iv`` and VRML
``.wrl`` (read by :mod:`tampbt.kautham.inventor` and :mod:`tampbt.kautham.vrml`: no
maintained Python library reads these two formats; trimesh, pycollada and meshio do not),
and COLLADA ``.dae`` (read through trimesh with pycollada; the vertices are taken as they
are, ``up_axis`` ignored, as Kautham and ROS do: the TIAGo meshes say ``Y_UP`` but are
z-up, and the IOC-lab table is y-up and stood up by its problem's ``Home`` rotation).
Everything becomes Wavefront ``.obj`` (``.stl`` and ``.obj`` are copied).

Each mesh's shapes are written as separate ``o`` groups of one ``.obj``, which pybullet
turns into a compound of one convex hull per group (a table is its top and legs, not the
hull around them). With ``static=True`` every mesh collision gets ``concave="yes"``, which
pybullet honours for a fixed base: the kitchen is its triangles, not its convex hull.
A visual whose mesh has several colours and no URDF material becomes one visual per
colour, each with a named material.

Other repairs: materials without a name get one (pybullet refuses them); materials inside
``<collision>`` (not URDF) are dropped; ``scale`` multiplies every length (origins, mesh
scales, primitive sizes, prismatic joint limits and velocities, inertias by its square).
A missing visual mesh is dropped with a warning, and so are a mesh's faces without area
(the reader's defects) and its line and point sets (no volume to collide with; COLLADA's
``<lines>`` are cut out before pycollada reads the file); a missing collision mesh, a model
that cannot be read, or a degenerate shape (a primitive without its positive sizes, or any
shape less than :data:`DEGENERATE_M` across, or as thin as a line) is an
:class:`~tampbt.errors.InputError` naming the file and line. Nothing is written unless the
whole model converts. A folder that already holds a different conversion under the model's
name (the same URDF at another scale) gets this one as ``<stem>_2`` (see
:func:`convert_urdf`).
"""

from __future__ import annotations

import io
import itertools
import math
import re
import xml.sax
import xml.sax.handler
import xml.sax.xmlreader
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import defusedxml.sax
import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.kautham.inventor import RGBA, Part, skipped_message
from tampbt.kautham.meshlib import trimesh
from tampbt.kautham.vrml import read_model
from tampbt.xmlfile import XmlNode, parse_xml

_COPIED = (".stl", ".obj")
_TRIMESH = (".dae", ".ply", ".off", ".glb", ".gltf")
# A shape (a URDF primitive, or all of a mesh), in metres after the model's scale, that is
# less than this across (a point), or whose faces have less area than a strip this wide
# along its length (a line, a needle), is degenerate: an error. pybullet loads such shapes
# without a word (a zero or negative box, a point-sized mesh: a margin-sized blob, or an
# inside-out box), and nothing real is this small; a flat shape (a floor of one quad, a
# 2 mm plate) is not degenerate.
DEGENERATE_M = 1e-6


@dataclass(frozen=True)
class ConvertedModel:
    """A converted URDF: its path, the warnings met and the mesh files written."""

    urdf: Path
    warnings: list[str]
    meshes: list[Path]


def _fmt(value: float) -> str:
    return f"{value:.9g}"


def obj_text(parts: Sequence[Part], name: str) -> str:
    """A Wavefront OBJ with one ``o`` group per part (pybullet: one convex hull each)."""
    chunks = [f"# {name}: converted by tampbt.kautham.models\n"]
    offset = 1
    for k, part in enumerate(parts):
        vertices = np.asarray(part.mesh.vertices, dtype=float)
        faces = np.asarray(part.mesh.faces, dtype=np.int64) + offset
        # One %-format over the flat array: the kitchen's 41k triangles in a blink.
        chunks.append(f"o part{k}\n")
        chunks.append(("v %.9g %.9g %.9g\n" * len(vertices)) % tuple(vertices.ravel()))
        chunks.append(("f %d %d %d\n" * len(faces)) % tuple(faces.ravel().tolist()))
        offset += len(vertices)
    return "".join(chunks)


# COLLADA's primitives (the elements of a <mesh> that index its vertices), and those of
# them that are lines: no faces, no volume to collide with.
_COLLADA_PRIMITIVES = ("triangles", "polylist", "polygons", "trifans", "tristrips", "lines",
                       "linestrips")
_COLLADA_LINES = ("lines", "linestrips")
_COLLADA_LINES_TAG = re.compile(rb"<(?:[A-Za-z_][\w.-]*:)?(?:lines|linestrips)[\s/>]")


class _ColladaScan(xml.sax.handler.ContentHandler):
    """Where a COLLADA file's line primitives start and end, and the inputs of its
    primitives that lack the ``offset`` COLLADA requires of them (line, column: expat's)."""

    def __init__(self) -> None:
        super().__init__()
        self.locator: xml.sax.xmlreader.Locator | None = None
        self.stack: list[tuple[str, int, int]] = []
        self.lines: list[tuple[str, tuple[int, int], tuple[int, int]]] = []
        self.no_offset: list[tuple[int, str, str]] = []  # line, primitive, semantic

    def setDocumentLocator(self, locator: xml.sax.xmlreader.Locator) -> None:
        self.locator = locator

    def here(self) -> tuple[int, int]:
        if self.locator is None:
            return (0, 0)
        return (self.locator.getLineNumber() or 0, self.locator.getColumnNumber() or 0)

    def startElement(self, name: str, attrs: xml.sax.xmlreader.AttributesImpl) -> None:
        tag = name.rpartition(":")[2]
        line, column = self.here()
        parent = self.stack[-1][0] if self.stack else ""
        if tag == "input" and parent in _COLLADA_PRIMITIVES and "offset" not in attrs:
            self.no_offset.append((line, parent, attrs.get("semantic", "?")))
        self.stack.append((tag, line, column))

    def endElement(self, name: str) -> None:
        tag, line, column = self.stack.pop()
        if tag in _COLLADA_LINES and not any(t in _COLLADA_LINES for t, _, _ in self.stack):
            self.lines.append((tag, (line, column), self.here()))


def _scan_collada(data: bytes) -> _ColladaScan | None:
    """:class:`_ColladaScan` of ``data``, or None if it is not well-formed XML (or uses
    what defusedxml refuses): then pycollada's own error is the one to report."""
    scan = _ColladaScan()
    try:
        defusedxml.sax.parseString(data, scan)
    except Exception:  # expat's and defusedxml's errors: reported by the real reader
        return None
    return scan


def _without_lines(data: bytes) -> tuple[bytes, dict[str, list[int]]]:
    """``data`` less its COLLADA ``<lines>`` and ``<linestrips>`` (line sets: no volume to
    collide with; the steel cupboard's ``<lines>`` also lack the ``offset`` of their
    inputs, which pycollada cannot read), each replaced by its newlines so that lines keep
    their numbers, and the lines where they were, by tag. ``data`` as it is when there are
    none or they cannot be located exactly."""
    scan = _scan_collada(data)
    if scan is None or not scan.lines:
        return data, {}
    starts = [0]
    starts += [m.end() for m in re.finditer(rb"\n", data)]

    def offset(where: tuple[int, int]) -> int:
        """The byte offset of expat's (line, column): the column counts characters."""
        line, column = where
        if not 0 < line <= len(starts):
            return -1
        text = data[starts[line - 1]:].split(b"\n", 1)[0].decode("utf-8", "replace")
        return starts[line - 1] + len(text[:column].encode("utf-8"))

    cuts: list[tuple[int, int]] = []
    for _tag, start, end in scan.lines:
        a, b = offset(start), offset(end)
        if a < 0 or b < a or data[a:a + 1] != b"<":
            return data, {}
        if data[b:b + 2] == b"</":  # the end tag starts there
            b = data.find(b">", b) + 1
        elif data[b - 2:b] != b"/>":  # an empty element ends there: anything else is odd
            return data, {}
        if b <= a:
            return data, {}
        cuts.append((a, b))
    out = bytearray()
    done = 0
    for a, b in sorted(cuts):
        out += data[done:a] + b"\n" * data.count(b"\n", a, b)
        done = b
    out += data[done:]
    by_tag: dict[str, list[int]] = {}
    for tag, (line, _), _end in sorted(scan.lines, key=lambda found: found[1]):
        by_tag.setdefault(tag, []).append(line)
    return bytes(out), by_tag


def _collada_defect(data: bytes, path: Path) -> InputError | None:
    """A precise error for what pycollada cannot read in a COLLADA file, where it is one
    of the defects known here: an ``<input>`` of a primitive without its ``offset``."""
    scan = _scan_collada(data)
    if scan is None or not scan.no_offset:
        return None
    line, primitive, semantic = scan.no_offset[0]
    more = len(scan.no_offset) - 1
    return InputError(
        f"COLLADA <input semantic=\"{semantic}\"> of <{primitive}> has no 'offset' "
        "attribute, which COLLADA requires on a primitive's inputs"
        + (f" ({more} more such input{'s' if more > 1 else ''})" if more else ""),
        file=path, line=line,
        hint="re-export the model, or add offset=\"N\" (the place of its index in each "
             "vertex of <p>, 0 when all inputs share one index)")


def read_trimesh(path: Path) -> list[Part]:
    """The geometries of a COLLADA (or other trimesh-read) file, each a part with its colour
    (scene transforms applied). COLLADA line sets (``<lines>``, ``<linestrips>``) are
    skipped with a warning, before pycollada reads the file."""
    skipped: dict[str, list[int]] = {}
    data: bytes | None = None
    cut = b""
    try:
        if path.suffix.lower() == ".dae":
            data = path.read_bytes()
            if _COLLADA_LINES_TAG.search(data):
                cut, skipped = _without_lines(data)
        if skipped:  # the file less its line sets, its textures still found beside it
            scene = trimesh.load(io.BytesIO(cut), file_type="dae", force="scene",
                                 resolver=trimesh.resolvers.FilePathResolver(str(path)))
        else:
            scene = trimesh.load(str(path), force="scene")
        meshes = scene.dump() if isinstance(scene, trimesh.Scene) else [scene]
    except Exception as error:  # pycollada and lxml raise many kinds on a bad file
        precise = _collada_defect(data, path) if data is not None else None
        if precise is not None:
            raise precise from None
        detail = str(error).split("\n", 1)[0][:200] or type(error).__name__
        where = re.search(r"line (\d+), column (\d+)", detail)
        raise InputError(f"cannot read the model: {detail}", file=path,
                         line=int(where.group(1)) if where else None,
                         hint="the file is truncated or not a valid mesh file") from None
    parts = []
    for mesh in meshes:
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        visual = mesh.visual
        material = getattr(visual, "material", None)
        colour = getattr(material, "main_color", None) if material is not None else None
        if colour is None and getattr(visual, "defined", True):
            # an undefined ColorVisuals (a .dae without effects, as 30 of the demos' 31)
            # reports trimesh's own 0.4 grey: the file names no colour, the default is kept
            colour = getattr(visual, "main_color", None)
        rgba: RGBA = (0.8, 0.8, 0.8, 1.0)  # Coin3D's default diffuse, what Kautham shows
        if colour is not None:
            c = [float(v) / 255.0 for v in np.asarray(colour).ravel()[:4]]
            rgba = (c[0], c[1], c[2], c[3] if len(c) > 3 else 1.0)
        parts.append(Part(mesh, rgba, False, 0))
    if not parts:
        if skipped:
            kinds = ", ".join(f"{len(lines)} <{tag}>" for tag, lines in skipped.items())
            raise InputError(f"the model has no solid shapes: only COLLADA line sets "
                             f"({kinds}), which have no volume to collide with", file=path,
                             line=min(min(lines) for lines in skipped.values()),
                             hint="export the model with its faces")
        raise InputError("the model has no triangles", file=path,
                         hint="the file is truncated or holds no geometry")
    parts[0].defects[:0] = [skipped_message(path, f"COLLADA <{tag}>", lines)
                            for tag, lines in skipped.items()]
    return parts


def degenerate(extents: Sequence[float], area: float) -> str | None:
    """Why a shape ``extents`` across (x, y, z) with faces of ``area`` is degenerate (see
    :data:`DEGENERATE_M`), or None if it is not."""
    size = max(extents)
    across = " x ".join(f"{e:.3g}" for e in extents)
    if size < DEGENERATE_M:
        return f"it is {across} m (a point)"
    if area < DEGENERATE_M * size:
        return f"it is {across} m with {area:.3g} m² of faces (a line)"
    return None


def _mesh_extent(meshes: Sequence[trimesh.Trimesh], factors: Sequence[float]
                 ) -> tuple[list[float], float]:
    """The extents (x, y, z) and the face area of ``meshes`` scaled by ``factors``."""
    scale = np.abs(np.asarray(factors, dtype=float))
    points = [np.asarray(m.vertices, dtype=float) * scale for m in meshes]
    every = np.vstack(points) if points else np.zeros((1, 3))
    area = 0.0
    for v, m in zip(points, meshes, strict=True):
        faces = np.asarray(m.faces, dtype=np.int64).reshape(-1, 3)
        if len(faces):
            t = v[faces]
            area += 0.5 * float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]),
                                               axis=1).sum())
    return [float(e) for e in np.ptp(every, axis=0)], area


def read_parts(path: Path) -> list[Part]:
    """The parts of a mesh file Kautham uses: ``.iv`` and ``.wrl`` by their header line
    (Inventor / VRML 1.0 or VRML 2.0), the others by their suffix."""
    suffix = path.suffix.lower()
    if suffix in (".iv", ".wrl"):
        return read_model(path)
    if suffix in _TRIMESH:
        return read_trimesh(path)
    raise InputError(f"unsupported mesh format {path.suffix!r}", file=path,
                     hint="supported: .iv, .wrl, .dae, .stl, .obj")


def _models_root(urdf: Path) -> Path | None:
    """The ``models`` folder the URDF lives in (where ``package://`` paths point)."""
    for parent in urdf.resolve().parents:
        if parent.name == "models":
            return parent
    return None


def resolve_mesh(filename: str, urdf: Path, search: Sequence[Path]) -> tuple[Path | None,
                                                                           list[Path]]:
    """The file a URDF mesh names, and the places looked at: relative to the URDF, then in
    the search folders; ``package://PKG/rest`` against the demo's ``models`` folder and the
    search folders (as ``rest`` and as ``PKG/rest``); ``file://`` as an absolute path."""
    candidates: list[Path] = []
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        package, _, inside = rest.partition("/")
        roots = [r for r in (_models_root(urdf),) if r is not None] + list(search)
        for root in roots:
            candidates += [root / inside, root / package / inside]
        candidates.append(urdf.parent / inside)
    elif filename.startswith("file://"):
        candidates.append(Path(filename[len("file://"):]))
    else:
        candidates.append(urdf.parent / filename)
        candidates += [Path(s) / filename for s in search]
    for c in candidates:
        if c.is_file():
            return c, candidates
    return None, candidates


@dataclass
class _Converter:
    src: Path
    out_dir: Path
    scale: float
    search: Sequence[Path]
    static: bool
    name: str
    warnings: list[str] = field(default_factory=list)
    files: dict[Path, bytes] = field(default_factory=dict)
    parts: dict[Path, list[Part]] = field(default_factory=dict)
    reported: set[Path] = field(default_factory=set)
    names: dict[Path, str] = field(default_factory=dict)
    copied: dict[Path, trimesh.Trimesh | None] = field(default_factory=dict)
    materials: int = 0

    @property
    def mesh_dir(self) -> Path:
        return self.out_dir / f"{self.name}_meshes"

    def error(self, node: XmlNode, message: str, hint: str | None = None) -> InputError:
        return InputError(message, file=self.src, line=node.line, hint=hint)

    # ----------------------------------------------------------------- numbers

    def numbers(self, node: XmlNode, attr: str, default: str | None = None) -> list[float]:
        raw = node.attrib.get(attr, default)
        if raw is None:
            raise self.error(node, f"<{node.tag}> needs attribute {attr!r}")
        try:
            values = [float(v) for v in raw.replace(",", " ").split()]
        except ValueError:
            raise self.error(node, f"attribute {attr!r} of <{node.tag}> must be numbers, "
                             f"got {raw!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise self.error(node, f"attribute {attr!r} of <{node.tag}> must be finite")
        return values

    def scaled(self, node: XmlNode, attr: str, factor: float) -> None:
        """Multiply the numbers of ``attr`` (where present) by ``factor``."""
        if attr in node.attrib and factor != 1.0:
            node.attrib[attr] = " ".join(_fmt(v * factor) for v in self.numbers(node, attr))

    def scale_origins(self, node: XmlNode) -> None:
        origins = [c for c in node.children if c.tag == "origin"]
        if len(origins) > 1:  # a data defect: reported, not repaired
            lines = ", ".join(str(o.line) for o in origins)
            self.warnings.append(
                f"{self.src}:{node.line}: <{node.tag}> has {len(origins)} <origin> elements "
                f"(lines {lines}); pybullet uses the first, and so does the conversion")
        for child in origins:
            self.scaled(child, "xyz", self.scale)

    # ----------------------------------------------------------------- meshes

    def unique_name(self, path: Path) -> str:
        if path not in self.names:
            base = re.sub(r"[^A-Za-z0-9_.-]", "_", path.stem) or "mesh"
            taken = set(self.names.values())
            name, k = base, 2
            while name in taken:
                name, k = f"{base}_{k}", k + 1
            self.names[path] = name
        return self.names[path]

    def write_obj(self, name: str, parts: Sequence[Part]) -> str:
        """Queue ``name``.obj and answer its path relative to the URDF."""
        self.files[self.mesh_dir / f"{name}.obj"] = obj_text(parts, name).encode()
        return f"{self.mesh_dir.name}/{name}.obj"

    def copy_mesh(self, path: Path) -> str:
        name = self.unique_name(path)
        target = self.mesh_dir / f"{name}{path.suffix.lower()}"
        if target not in self.files:
            data = path.read_bytes()
            self.files[target] = data
            if path.suffix.lower() == ".obj":  # its material libraries, beside it
                for m in re.finditer(rb"^mtllib\s+(\S+)", data, re.MULTILINE):
                    lib = path.parent / m.group(1).decode(errors="replace")
                    if lib.is_file():
                        self.files[self.mesh_dir / lib.name] = lib.read_bytes()
        return f"{self.mesh_dir.name}/{target.name}"

    def source_parts(self, path: Path) -> list[Part]:
        if path not in self.parts:
            self.parts[path] = read_parts(path)
        if path not in self.reported:  # the mesh's defects (faces dropped...), once
            self.reported.add(path)
            self.warnings += [d for part in self.parts[path] for d in part.defects]
        return self.parts[path]

    def new_material(self, rgba: RGBA) -> XmlNode:
        self.materials += 1
        colour = XmlNode("color", {"rgba": " ".join(_fmt(c) for c in rgba)}, 0)
        return XmlNode("material", {"name": f"{self.name}_material_{self.materials}"}, 0,
                       [colour])

    def mesh_element(self, element: XmlNode) -> tuple[XmlNode, XmlNode] | None:
        """The <geometry> and its <mesh> of a visual or collision, if it holds a mesh."""
        for g in element.children:
            if g.tag == "geometry":
                for m in g.children:
                    if m.tag == "mesh":
                        return g, m
        return None

    def scale_geometry(self, element: XmlNode) -> None:
        s = self.scale
        for g in element.children:
            if g.tag != "geometry":
                continue
            for shape in g.children:
                if shape.tag == "box":
                    self.check_primitive(shape)
                    self.scaled(shape, "size", s)
                elif shape.tag in ("cylinder", "capsule"):
                    self.check_primitive(shape)
                    self.scaled(shape, "radius", s)
                    self.scaled(shape, "length", s)
                elif shape.tag == "sphere":
                    self.check_primitive(shape)
                    self.scaled(shape, "radius", s)
                elif shape.tag == "mesh":
                    factors = self.numbers(shape, "scale", "1 1 1")
                    if len(factors) == 1:
                        factors *= 3
                    if len(factors) != 3:
                        raise self.error(shape, "attribute 'scale' of <mesh> needs 1 or 3 "
                                         f"numbers, got {len(factors)}")
                    if s != 1.0 or "scale" in shape.attrib:
                        shape.attrib["scale"] = " ".join(_fmt(f * s) for f in factors)

    def check_primitive(self, shape: XmlNode) -> None:
        """A URDF box, cylinder, capsule or sphere (as written: before the model's scale)
        has its sizes, each positive, and is not degenerate at the model's scale: pybullet
        takes a missing size as a reason to refuse the whole URDF, and a zero or negative
        one without a word."""
        needs = {"box": {"size": 3}, "sphere": {"radius": 1},
                 "cylinder": {"radius": 1, "length": 1}, "capsule": {"radius": 1, "length": 1}}
        v: dict[str, list[float]] = {}
        for attr, count in needs[shape.tag].items():
            v[attr] = self.numbers(shape, attr)
            if len(v[attr]) != count:
                raise self.error(shape, f"attribute {attr!r} of <{shape.tag}> needs {count} "
                                 f"number{'s' if count > 1 else ''}, got {len(v[attr])}")
            if min(v[attr]) <= 0:
                raise self.error(shape, f"<{shape.tag}> {attr} must be positive, got "
                                 f"{shape.attrib[attr]!r}",
                                 "pybullet would make a shape without volume of it")
        k = self.scale
        if shape.tag == "box":
            a, b, c = (k * e for e in v["size"])
            extents, area = [a, b, c], 2 * (a * b + b * c + c * a)
        else:
            r = k * v["radius"][0]
            length = k * v["length"][0] if "length" in v else 0.0
            cap = 2 * r if shape.tag in ("sphere", "capsule") else 0.0
            extents = [2 * r, 2 * r, length + cap]
            area = 2 * math.pi * r * length + (4 * math.pi * r * r if cap else
                                               2 * math.pi * r * r)
        self.check_degenerate(shape, f"<{shape.tag}>", extents, area)

    def check_degenerate(self, node: XmlNode, what: str, extents: Sequence[float],
                         area: float) -> None:
        why = degenerate(extents, area)
        if why is not None:
            scaled = f" at scale {self.scale:g}" if self.scale != 1.0 else ""
            raise self.error(node, f"{what} is degenerate{scaled}: {why}",
                             "a shape without extent has nothing to collide with: check the "
                             "model's sizes, units and scale")

    def check_mesh(self, mesh: XmlNode, path: Path, parts: Sequence[Part] | None) -> None:
        """The mesh ``path`` (its ``parts``, or read here if it is copied) at the scale of its
        <mesh> (the model's included) is not degenerate. A copied mesh that trimesh cannot
        read is left to pybullet."""
        factors = self.numbers(mesh, "scale", "1 1 1")
        if len(factors) == 1:
            factors *= 3
        if parts is not None:
            meshes = [p.mesh for p in parts]
        else:
            if path not in self.copied:
                try:
                    loaded = trimesh.load(str(path), force="mesh", process=False)
                except Exception:  # pybullet reads it, or says why
                    loaded = None
                self.copied[path] = loaded if isinstance(loaded, trimesh.Trimesh) else None
            copy = self.copied[path]
            if copy is None:
                return
            meshes = [copy]
        extents, area = _mesh_extent(meshes, factors)
        first = parts[0].line if parts else 0
        where = f"{path}:{first}" if first else str(path)
        self.check_degenerate(mesh, f"<mesh> {where}", extents, area)

    def visual(self, element: XmlNode) -> list[XmlNode]:
        """The converted visual(s): none if its mesh is missing (a warning)."""
        self.scale_origins(element)
        self.name_materials(element)
        found = self.mesh_element(element)
        if found is None:
            self.scale_geometry(element)
            return [element]
        _, mesh = found
        filename = mesh.attrib.get("filename", "")
        path, looked = resolve_mesh(filename, self.src, self.search)
        if path is None:
            self.warnings.append(
                f"{self.src}:{mesh.line}: visual mesh {filename} not found (looked at "
                f"{', '.join(str(p) for p in looked)}); the visual is dropped")
            return []
        self.scale_geometry(element)
        if path.suffix.lower() in _COPIED:
            self.check_mesh(mesh, path, None)
            mesh.attrib["filename"] = self.copy_mesh(path)
            return [element]
        parts = self.source_parts(path)
        self.check_mesh(mesh, path, parts)
        name = self.unique_name(path)
        has_material = any(c.tag == "material" for c in element.children)
        colours = list(dict.fromkeys(p.rgba for p in parts))
        if has_material or len(colours) == 1:
            mesh.attrib["filename"] = self.write_obj(name, parts)
            if not has_material:
                element.children.append(self.new_material(colours[0]))
            return [element]
        out = []
        for k, rgba in enumerate(colours):
            clone = _copy(element)
            if "name" in clone.attrib:
                clone.attrib["name"] = f"{clone.attrib['name']}_{k}"
            found_clone = self.mesh_element(clone)
            assert found_clone is not None
            found_clone[1].attrib["filename"] = self.write_obj(
                f"{name}_colour{k}", [p for p in parts if p.rgba == rgba])
            clone.children.append(self.new_material(rgba))
            out.append(clone)
        return out

    def collision(self, element: XmlNode) -> XmlNode:
        self.scale_origins(element)
        element.children = [c for c in element.children if c.tag != "material"]
        self.scale_geometry(element)
        found = self.mesh_element(element)
        if found is None:
            return element
        _, mesh = found
        filename = mesh.attrib.get("filename", "")
        path, looked = resolve_mesh(filename, self.src, self.search)
        if path is None:
            raise self.error(mesh, f"collision mesh not found: {filename} (looked at "
                             f"{', '.join(str(p) for p in looked)})",
                             "a collision mesh cannot be dropped: add the file or pass "
                             "its folder with --search")
        if path.suffix.lower() in _COPIED:
            self.check_mesh(mesh, path, None)
            mesh.attrib["filename"] = self.copy_mesh(path)
        else:
            parts = self.source_parts(path)
            self.check_mesh(mesh, path, parts)
            mesh.attrib["filename"] = self.write_obj(self.unique_name(path), parts)
        if self.static:
            element.attrib["concave"] = "yes"
        return element

    # ----------------------------------------------------------------- elements

    def name_materials(self, element: XmlNode) -> None:
        for c in element.children:
            if c.tag == "material" and not c.attrib.get("name"):
                self.materials += 1
                c.attrib["name"] = f"{self.name}_material_{self.materials}"

    def inertial(self, element: XmlNode) -> None:
        self.scale_origins(element)
        s2 = self.scale * self.scale
        for c in element.children:
            if c.tag == "inertia":
                for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    self.scaled(c, attr, s2)

    def link(self, node: XmlNode) -> None:
        children: list[XmlNode] = []
        for c in node.children:
            if c.tag == "visual":
                children += self.visual(c)
            elif c.tag == "collision":
                children.append(self.collision(c))
            else:
                if c.tag == "inertial":
                    self.inertial(c)
                children.append(c)
        node.children = children

    def joint(self, node: XmlNode) -> None:
        self.scale_origins(node)
        if node.attrib.get("type") != "prismatic" or self.scale == 1.0:
            return
        for c in node.children:
            if c.tag == "limit":
                for attr in ("lower", "upper", "velocity"):
                    self.scaled(c, attr, self.scale)
            elif c.tag == "safety_controller":
                for attr in ("soft_lower_limit", "soft_upper_limit"):
                    self.scaled(c, attr, self.scale)
            elif c.tag == "mimic":
                self.scaled(c, "offset", self.scale)

    def run(self, root: XmlNode) -> str:
        if root.tag != "robot":
            raise self.error(root, f"root element must be <robot>, got <{root.tag}>",
                             "pass a URDF file")
        self.name_materials(root)
        for node in root.children:
            if node.tag == "link":
                self.link(node)
            elif node.tag == "joint":
                self.joint(node)
        return '<?xml version="1.0"?>\n' + _serialise(root, 0)


def _copy(node: XmlNode) -> XmlNode:
    return XmlNode(node.tag, dict(node.attrib), node.line, [_copy(c) for c in node.children],
                   node.text)


def _serialise(node: XmlNode, depth: int) -> str:
    pad = "  " * depth
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in node.attrib.items())
    text = node.text.strip()
    if not node.children and not text:
        return f"{pad}<{node.tag}{attrs}/>\n"
    inner = escape(text) if text else ""
    if not node.children:
        return f"{pad}<{node.tag}{attrs}>{inner}</{node.tag}>\n"
    body = "".join(_serialise(c, depth + 1) for c in node.children)
    return f"{pad}<{node.tag}{attrs}>\n{body}{pad}</{node.tag}>\n"


def _clashes(files: dict[Path, bytes]) -> bool:
    """Whether one of ``files`` exists with other contents (another model, or the same one
    at another scale or as a static body, was converted there under that name)."""
    return any(path.exists() and (not path.is_file() or path.read_bytes() != data)
               for path, data in files.items())


def convert_urdf(src: Path, out_dir: Path, *, scale: float = 1.0, search: Sequence[Path] = (),
                 static: bool = False) -> ConvertedModel:
    """Convert Kautham URDF ``src`` into ``out_dir/<name>.urdf`` and its meshes into
    ``out_dir/<name>_meshes/``, loadable by pybullet.

    ``name`` is the file's stem, unless ``out_dir`` already holds a different conversion
    under it: then ``<stem>_2``, ``<stem>_3``, ... (the first that is free or holds this very
    conversion). One model converted at two scales (Kautham's per-body ``scale``), or both
    as a moving and a static body, or two models with one stem, thus land side by side,
    while converting the same model alike twice (the kitchen's two glasses) gives one file.
    ``scale`` multiplies every length (Kautham's ``scale`` attribute of a robot or
    obstacle); ``search`` lists folders where meshes are also looked for; ``static`` marks
    an environment whose mesh collisions must be concave triangle meshes.
    """
    src = Path(src)
    out_dir = Path(out_dir)
    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"model scale must be a positive number, got {scale}", file=src)
    root = parse_xml(read_text_file(src, "URDF"), str(src))
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", src.stem)
    parts: dict[Path, list[Part]] = {}  # meshes read once, whatever the name tried
    for k in itertools.count(1):
        converter = _Converter(src, out_dir, scale, [Path(s) for s in search], static,
                               stem if k == 1 else f"{stem}_{k}", parts=parts)
        text = converter.run(_copy(root))  # run() scales the tree it is given
        urdf = out_dir / f"{converter.name}.urdf"
        if urdf.resolve() == src.resolve():
            raise InputError("the converted URDF would overwrite its source", file=src,
                             hint="choose another output folder")
        files = {**converter.files, urdf: text.encode("utf-8")}
        if not _clashes(files):
            break
    # Everything converted: only now is anything written.
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path, data in converter.files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        written.append(path)
    urdf.write_text(text, encoding="utf-8")
    return ConvertedModel(urdf, list(converter.warnings), written)
