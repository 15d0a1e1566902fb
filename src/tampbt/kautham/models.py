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
(the reader's defects); a missing collision mesh, or a model that cannot be read, is an
:class:`~tampbt.errors.InputError` naming the file. Nothing is written unless the whole
model converts. A folder that already holds a different conversion under the model's name
(the same URDF at another scale) gets this one as ``<stem>_2`` (see :func:`convert_urdf`).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from tampbt.errors import InputError, read_text_file
from tampbt.kautham.inventor import RGBA, Part, read_inventor
from tampbt.kautham.meshlib import trimesh
from tampbt.kautham.vrml import read_vrml
from tampbt.xmlfile import XmlNode, parse_xml

_COPIED = (".stl", ".obj")
_TRIMESH = (".dae", ".ply", ".off", ".glb", ".gltf")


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


def read_trimesh(path: Path) -> list[Part]:
    """The geometries of a COLLADA (or other trimesh-read) file, each a part with its colour
    (scene transforms applied)."""
    try:
        scene = trimesh.load(str(path), force="scene")
        meshes = scene.dump() if isinstance(scene, trimesh.Scene) else [scene]
    except Exception as error:  # pycollada and lxml raise many kinds on a bad file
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
        raise InputError("the model has no triangles", file=path,
                         hint="the file is truncated or holds no geometry")
    return parts


def read_parts(path: Path) -> list[Part]:
    """The parts of a mesh file Kautham uses, by its suffix."""
    suffix = path.suffix.lower()
    if suffix == ".iv":
        return read_inventor(path)
    if suffix == ".wrl":
        return read_vrml(path)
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
                    self.scaled(shape, "size", s)
                elif shape.tag in ("cylinder", "capsule"):
                    self.scaled(shape, "radius", s)
                    self.scaled(shape, "length", s)
                elif shape.tag == "sphere":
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
            mesh.attrib["filename"] = self.copy_mesh(path)
            return [element]
        parts = self.source_parts(path)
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
            mesh.attrib["filename"] = self.copy_mesh(path)
        else:
            mesh.attrib["filename"] = self.write_obj(self.unique_name(path),
                                                     self.source_parts(path))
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
