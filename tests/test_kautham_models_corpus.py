"""Kautham model readers on what the public demos' models hold beyond the three demos:
the reader chosen by the header line (Inventor files named .wrl), nodes without geometry,
line and point sets (skipped with a warning), a COLLADA file whose line sets pycollada
cannot read, and degenerate shapes (an error with file and line).

Every model here is a small file written into tmp_path; nothing needs the demos.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from tampbt.errors import InputError
from tampbt.kautham.inventor import Part, read_inventor_text
from tampbt.kautham.models import ConvertedModel, _without_lines, convert_urdf, read_parts
from tampbt.kautham.vrml import read_model_text, read_vrml_text

MARGIN = 0.006  # Bullet's collision margin on hulls and primitives (as test_kautham_models)

URDF = """<?xml version="1.0"?>
<robot name="t">
  <link name="base">
    <visual>
      <geometry>{visual}</geometry>
    </visual>
    <collision>
      <geometry>{collision}</geometry>
    </collision>
  </link>
</robot>
"""


def mesh_urdf(folder: Path, mesh: str, text: str | bytes | None, scale: str = "") -> Path:
    """``folder/t.urdf`` whose visual and collision are the mesh ``mesh`` (written with
    ``text`` when given); ``scale`` an optional <mesh> scale attribute."""
    folder.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        (folder / mesh).write_bytes(text)
    elif text is not None:
        (folder / mesh).write_text(text)
    attr = f' scale="{scale}"' if scale else ""
    element = f'<mesh filename="{mesh}"{attr}/>'
    urdf = folder / "t.urdf"
    urdf.write_text(URDF.format(visual=element, collision=element))
    return urdf


def primitive_urdf(folder: Path, shape: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    urdf = folder / "t.urdf"
    urdf.write_text(URDF.format(visual=shape, collision=shape))
    return urdf


def one_line_error(urdf: Path, out: Path, *needles: str, scale: float = 1.0) -> str:
    with pytest.raises(InputError) as caught:
        convert_urdf(urdf, out, scale=scale)
    text = str(caught.value)
    assert "\n" not in text
    for needle in needles:
        assert needle in text, text
    assert not out.exists()  # nothing half-written
    return text


def loaded_box(model: ConvertedModel, client: int) -> np.ndarray:
    body = p.loadURDF(str(model.urdf), useFixedBase=True, physicsClientId=client)
    low, high = p.getAABB(body, -1, physicsClientId=client)
    return np.array([low, high])


def bounds(parts: list[Part]) -> np.ndarray:
    v = np.vstack([part.mesh.vertices for part in parts])
    return np.array([v.min(axis=0), v.max(axis=0)])


CUBE_IV = "#Inventor V2.1 ascii\nSeparator {\n  Cube { width 4 height 2 depth 1 }\n}\n"
BOX_WRL2 = "#VRML V2.0 utf8\nShape {\n  geometry Box { size 4 2 1 }\n}\n"


# ------------------------------------------------------------------ 1: the header decides

def test_inventor_file_named_wrl_converts_and_loads(tmp_path: Path, bullet: int) -> None:
    """The IOC lab's can.wrl and the TX90's base_mobile.wrl are Inventor 2.1 files: the
    header line picks the Inventor reader, whatever the suffix."""
    model = convert_urdf(mesh_urdf(tmp_path, "m.wrl", CUBE_IV), tmp_path / "out")
    assert model.warnings == []
    np.testing.assert_allclose(loaded_box(model, bullet), [[-2, -1, -0.5], [2, 1, 0.5]],
                               atol=MARGIN)


def test_vrml2_file_named_iv_is_read_as_vrml2(tmp_path: Path) -> None:
    parts = read_parts(mesh_urdf(tmp_path, "m.iv", BOX_WRL2).parent / "m.iv")
    np.testing.assert_allclose(bounds(parts), [[-2, -1, -0.5], [2, 1, 0.5]], atol=1e-9)
    assert parts[0].rgba == (1.0, 1.0, 1.0, 1.0)  # VRML 2.0: no material is unlit white


@pytest.mark.parametrize("header", ["#Inventor V2.1 ascii", "#Inventor V2.0 ascii",
                                    "#VRML V1.0 ascii", "#Inventor V2.1 ascii\r"])
def test_every_inventor_header_reads_inventor(header: str) -> None:
    text = CUBE_IV.replace("#Inventor V2.1 ascii", header)
    for read in (read_model_text, read_vrml_text, read_inventor_text):
        np.testing.assert_allclose(bounds(read(text, "m.wrl")), [[-2, -1, -0.5], [2, 1, 0.5]],
                                   atol=1e-9)


def test_unknown_header_names_all_four() -> None:
    with pytest.raises(InputError) as caught:
        read_model_text("#X3D V3.0 utf8\nShape { }\n", "m.wrl")
    text = str(caught.value)
    assert text.startswith("m.wrl:1: not a supported model file: first line '#X3D V3.0 utf8'")
    for header in ("#Inventor V2.1 ascii", "#Inventor V2.0 ascii", "#VRML V1.0 ascii",
                   "#VRML V2.0 utf8"):
        assert repr(header) in text


# ------------------------------------------------------------------ 2: nodes without geometry

def test_nodes_without_geometry_are_read_and_ignored() -> None:
    """Info (f16-a.wrl line 4), ShapeHints, Normal, LightModel, DrawStyle and PickStyle
    (SAHand's models) change nothing of the geometry or the colour."""
    text = """#VRML V1.0 ascii
Separator {
  Info { string "Translated from TriMesh 3DS model" }
  ShapeHints { vertexOrdering COUNTERCLOCKWISE shapeType SOLID faceType CONVEX
               creaseAngle 0.5 }
  LightModel { model BASE_COLOR }
  DEF _+0 DrawStyle { style LINES lineWidth 2 pointSize 1 linePattern 0xffff }
  PickStyle { style UNPICKABLE }
  Normal { vector [ 0 0 1, 0 1 0 ] }
  Material { diffuseColor 1 0 0 }
  Cube { width 4 height 2 depth 1 }
  USE _+0
}
"""
    parts = read_inventor_text(text, "m.wrl")
    assert len(parts) == 1 and parts[0].defects == []
    assert parts[0].rgba == (1.0, 0.0, 0.0, 1.0)
    np.testing.assert_allclose(bounds(parts), [[-2, -1, -0.5], [2, 1, 0.5]], atol=1e-9)


def test_ignored_nodes_still_check_their_fields() -> None:
    with pytest.raises(InputError, match=r"m\.iv:3: unsupported field 'colour' of Info"):
        read_inventor_text('#Inventor V2.1 ascii\nSeparator {\n  Info { colour "x" }\n'
                           '  Cube { }\n}\n', "m.iv")


def test_rotation_xyz_turns_about_its_axis() -> None:
    """RotationXYZ (the AllegroHand's models): a quarter turn about z takes the 4-wide
    cube's x extent onto y; the axis defaults to X."""
    parts = read_inventor_text(f"""#Inventor V2.1 ascii
Separator {{
  Separator {{
    RotationXYZ {{ axis Z angle {math.pi / 2} }}
    Cube {{ width 4 height 2 depth 1 }}
  }}
  RotationXYZ {{ angle {math.pi / 2} }}
  Cube {{ width 4 height 2 depth 1 }}
}}
""", "m.iv")
    np.testing.assert_allclose(bounds(parts[:1]), [[-1, -2, -0.5], [1, 2, 0.5]], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[1:]), [[-2, -0.5, -1], [2, 0.5, 1]], atol=1e-9)
    with pytest.raises(InputError, match=r"m\.iv:2: RotationXYZ axis: must be X, Y or Z"):
        read_inventor_text("#Inventor V2.1 ascii\nRotationXYZ { axis W angle 1 }\n", "m.iv")


@pytest.mark.parametrize(("node", "needle"), [
    ("TriangleStripSet { numVertices [ 3 ] }", "unsupported node "
     "TriangleStripSet (hint: this reader knows Separator"),
    ("File { name \"other.iv\" }", "unsupported node File"),
    ("VRMLBillboard { }", "VRMLBillboard is Coin's VRML 2.0 node in an Inventor / VRML 1.0 "
     "file, where this reader takes VRMLTransform, VRMLGroup, VRMLShape, VRMLSwitch"),
])
def test_geometry_nodes_not_read_stay_clear_errors(node: str, needle: str) -> None:
    with pytest.raises(InputError) as caught:
        read_inventor_text(f"#Inventor V2.1 ascii\nSeparator {{\n  Cube {{ }}\n  {node}\n}}\n",
                           "m.iv")
    assert str(caught.value).startswith("m.iv:4: "), caught.value
    assert needle in str(caught.value)


# ------------------------------------------------------------------ 3: line and point sets

SETS_IV = """#Inventor V2.1 ascii
Separator {
  Coordinate3 { point [ 0 0 0, 1 0 0, 0 1 0 ] }
  DEF edges IndexedLineSet { coordIndex [ 0 1 -1 1 2 -1 ] }
  Cube { width 4 height 2 depth 1 }
  PointSet { }
  USE edges
  IndexedLineSet { coordIndex [ 2 0 -1 ] }
}
"""


def test_inventor_line_and_point_sets_skipped_with_warnings(tmp_path: Path,
                                                            bullet: int) -> None:
    model = convert_urdf(mesh_urdf(tmp_path, "m.iv", SETS_IV), tmp_path / "out")
    m = tmp_path / "m.iv"
    assert model.warnings == [
        f"{m}:4: 2 IndexedLineSet skipped (lines 4, 8): line and point sets have no volume "
        "to collide with",
        f"{m}:6: PointSet skipped: line and point sets have no volume to collide with",
    ]
    np.testing.assert_allclose(loaded_box(model, bullet), [[-2, -1, -0.5], [2, 1, 0.5]],
                               atol=MARGIN)


def test_vrml2_line_and_point_set_shapes_skipped() -> None:
    parts = read_vrml_text("""#VRML V2.0 utf8
Group { children [
  Shape { geometry Box { size 4 2 1 } }
  Shape {
    geometry IndexedLineSet { coord Coordinate { point [ 0 0 0, 1 0 0 ] } coordIndex [ 0 1 -1 ] }
  }
  Shape { geometry PointSet { coord Coordinate { point [ 0 0 0 ] } } }
] }
""", "m.wrl")
    assert len(parts) == 1
    assert parts[0].defects == [
        "m.wrl:5: IndexedLineSet skipped: line and point sets have no volume to collide with",
        "m.wrl:7: PointSet skipped: line and point sets have no volume to collide with",
    ]
    np.testing.assert_allclose(bounds(parts), [[-2, -1, -0.5], [2, 1, 0.5]], atol=1e-9)


def test_many_sets_are_one_warning_per_kind() -> None:
    text = "#VRML V1.0 ascii\nSeparator {\n  Cube { }\n" + "".join(
        "  IndexedLineSet { coordIndex [ 0 1 ] }\n" for _ in range(7)) + "}\n"
    (warning,) = read_inventor_text(text, "m.wrl")[0].defects
    assert warning.startswith("m.wrl:4: 7 IndexedLineSet skipped (lines 4, 5, 6, 7, 8, ...): ")


@pytest.mark.parametrize(("name", "text", "needle"), [
    ("m.iv", "#Inventor V2.1 ascii\nSeparator {\n  Coordinate3 { point [ 0 0 0, 1 0 0 ] }\n"
     "  IndexedLineSet { coordIndex [ 0 1 ] }\n  PointSet { }\n}\n",
     ":4: the model has no solid shapes: only line and point sets (1 IndexedLineSet, "
     "1 PointSet)"),
    ("m.wrl", "#VRML V2.0 utf8\nShape {\n  geometry IndexedLineSet {\n"
     "    coord Coordinate { point [ 0 0 0, 1 0 0 ] } coordIndex [ 0 1 ] } }\n",
     ":3: the model has no solid shapes: only line and point sets (1 IndexedLineSet)"),
])
def test_model_of_sets_only_is_an_error(tmp_path: Path, name: str, text: str,
                                        needle: str) -> None:
    urdf = mesh_urdf(tmp_path, name, text)
    one_line_error(urdf, tmp_path / "out", f"{tmp_path / name}{needle}", "no volume",
                   "export it with its faces")


# ------------------------------------------------------------------ 4: COLLADA line sets

BOX_CORNERS = [(x, y, z) for x in (-2, 2) for y in (-1, 1) for z in (-0.5, 0.5)]


def collada(primitives: str, triangle_inputs: str = '<input offset="0" semantic="VERTEX" '
            'source="#v"/>', points: list[tuple[float, float, float]] | None = None,
            triangles: bool = True) -> str:
    """A COLLADA 1.4.1 file of one mesh: 8 ``points`` (a 4 x 2 x 1 box's corners), the
    box's 12 triangles (with ``triangle_inputs``; none if not ``triangles``), and
    ``primitives`` after them."""
    corners = " ".join(f"{x:g} {y:g} {z:g}" for x, y, z in points or BOX_CORNERS)
    faces = ("0 1 3 0 3 2 4 6 7 4 7 5 0 4 5 0 5 1 2 3 7 2 7 6 0 2 6 0 6 4 1 5 7 1 7 3")
    tris = f"""<triangles count="12">
          {triangle_inputs}
          <p>{faces}</p>
        </triangles>""" if triangles else ""
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g" name="g">
      <mesh>
        <source id="p">
          <float_array id="pa" count="24">{corners}</float_array>
          <technique_common>
            <accessor count="8" source="#pa" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/>
              <param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
        {tris}
{primitives}
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


# As the IOC lab's steel_cupboard.dae (Assimp's exporter): <lines> whose second input has
# no offset, which COLLADA requires and pycollada reads with int(None).
BROKEN_LINES = """        <lines count="1">
          <input offset="0" semantic="VERTEX" source="#v"/>
          <input semantic="NORMAL" source="#p"/>
          <p>0 1</p>
        </lines>"""


def test_collada_lines_without_offset_skipped_and_the_faces_read(tmp_path: Path,
                                                                 bullet: int) -> None:
    text = collada(BROKEN_LINES + '\n        <linestrips count="1"><input offset="0" '
                   'semantic="VERTEX" source="#v"/><p>0 1 2</p></linestrips>'
                   '\n        <lines count="1"/>')
    model = convert_urdf(mesh_urdf(tmp_path, "m.dae", text), tmp_path / "out")
    m = tmp_path / "m.dae"
    assert model.warnings == [
        f"{m}:21: 2 COLLADA <lines> skipped (lines 21, 27): line and point sets have no "
        "volume to collide with",
        f"{m}:26: COLLADA <linestrips> skipped: line and point sets have no volume to "
        "collide with",
    ]
    np.testing.assert_allclose(loaded_box(model, bullet), [[-2, -1, -0.5], [2, 1, 0.5]],
                               atol=MARGIN)
    assert sum(len(part.mesh.faces) for part in read_parts(m)) == 12


def test_collada_without_lines_reads_as_before(tmp_path: Path) -> None:
    urdf = mesh_urdf(tmp_path, "m.dae", collada(""))
    model = convert_urdf(urdf, tmp_path / "out")
    assert model.warnings == []
    (obj,) = model.meshes
    assert obj.read_text().count("\nf ") == 12


def test_collada_face_input_without_offset_is_a_precise_error(tmp_path: Path) -> None:
    inputs = ('<input offset="0" semantic="VERTEX" source="#v"/>\n'
              '          <input semantic="NORMAL" source="#p"/>')
    urdf = mesh_urdf(tmp_path, "m.dae", collada("", inputs))
    one_line_error(urdf, tmp_path / "out",
                   f"{tmp_path / 'm.dae'}:19: COLLADA <input semantic=\"NORMAL\"> of "
                   "<triangles> has no 'offset' attribute", "add offset=")


def test_collada_of_lines_only_is_an_error(tmp_path: Path) -> None:
    urdf = mesh_urdf(tmp_path, "m.dae", collada(BROKEN_LINES, triangles=False))
    one_line_error(urdf, tmp_path / "out", f"{tmp_path / 'm.dae'}:",
                   "the model has no solid shapes: only COLLADA line sets (1 <lines>)")


def test_lines_cut_keeps_line_numbers_and_columns() -> None:
    """Each cut leaves its newlines (later lines keep their numbers); expat's columns count
    characters, not bytes (a non-ASCII name before <lines> on its line); an empty
    <lines/> is cut alone."""
    data = ('<a><b name="é">ééé<lines x="1">\n<p>1 2</p>\n</lines><lines/> <c/></b>\n'
            '<lines>x</lines></a>').encode()
    cut, lines = _without_lines(data)
    assert lines == {"lines": [1, 3, 4]}
    assert cut == '<a><b name="é">ééé\n\n <c/></b>\n</a>'.encode()
    assert _without_lines(b"<a><b/></a>") == (b"<a><b/></a>", {})
    assert _without_lines(b"<a><lines>") == (b"<a><lines>", {})  # not XML: left to pycollada


# ------------------------------------------------------------------ 5: degenerate shapes

@pytest.mark.parametrize(("shape", "needle"), [
    ('<box size="0 1 1"/>', "<box> size must be positive, got '0 1 1'"),
    ('<box size="-1 1 1"/>', "<box> size must be positive"),
    ('<box size="1 1"/>', "attribute 'size' of <box> needs 3 numbers, got 2"),
    ("<box/>", "<box> needs attribute 'size'"),
    ('<cylinder radius="0.1"/>', "<cylinder> needs attribute 'length'"),
    ('<sphere radius="0"/>', "<sphere> radius must be positive"),
    ('<box size="1e-9 1e-9 1"/>', "<box> is degenerate: it is 1e-09 x 1e-09 x 1 m with "),
    ('<sphere radius="1e-7"/>', "<sphere> is degenerate: it is 2e-07 x 2e-07 x 2e-07 m "
     "(a point)"),
])
def test_degenerate_primitive_is_one_error(tmp_path: Path, shape: str, needle: str) -> None:
    urdf = primitive_urdf(tmp_path, shape)
    one_line_error(urdf, tmp_path / "out", f"{urdf}:5: ", needle)


def test_degenerate_at_the_models_scale(tmp_path: Path) -> None:
    """A Kautham body's scale applies first: 0.5 at scale 1e-6 is half a micrometre."""
    urdf = primitive_urdf(tmp_path, '<box size="0.5 0.5 0.5"/>')
    convert_urdf(urdf, tmp_path / "fine", scale=0.01)
    one_line_error(urdf, tmp_path / "out", f"{urdf}:5: <box> is degenerate at scale 1e-06: "
                   "it is 5e-07 x 5e-07 x 5e-07 m (a point)", "check the model's sizes, "
                   "units and scale", scale=1e-6)


@pytest.mark.parametrize(("mesh", "text", "scale", "needle"), [
    # every shape squashed onto the z axis: a line
    ("m.iv", "#Inventor V2.1 ascii\nSeparator {\n  Scale { scaleFactor 0 0 1 }\n"
     "  Cube { }\n}\n", "", "m.iv:4 is degenerate: it is 0 x 0 x 2 m with 0 m² of faces "
     "(a line)"),
    ("m.iv", CUBE_IV, "1e-9 1e-9 1e-9", "m.iv:3 is degenerate: it is 4e-09 x 2e-09 x "
     "1e-09 m (a point)"),
    # a copied mesh whose triangles all lie on one line
    ("m.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "", "m.obj is degenerate: it is "
     "2 x 0 x 0 m with 0 m² of faces (a line)"),
    # a COLLADA of triangles without area (trimesh keeps them)
    ("m.dae", collada("", points=[(x, 0, 0) for x, _, _ in BOX_CORNERS]), "",
     "m.dae is degenerate: it is 4 x 0 x 0 m with 0 m² of faces (a line)"),
])
def test_degenerate_mesh_is_one_error(tmp_path: Path, mesh: str, text: str, scale: str,
                                      needle: str) -> None:
    urdf = mesh_urdf(tmp_path, mesh, text, scale)
    one_line_error(urdf, tmp_path / "out", f"{urdf}:5: <mesh> {tmp_path / mesh}", needle)


def test_thin_and_flat_shapes_are_not_degenerate(tmp_path: Path, bullet: int) -> None:
    """A 2 mm box (TIAGo's base has 13 x 2 x 12 mm ones), a floor of one quad and a flat
    Cube load as they are."""
    thin = convert_urdf(primitive_urdf(tmp_path / "a", '<box size="0.002 0.5 0.5"/>'),
                        tmp_path / "a" / "out")
    np.testing.assert_allclose(loaded_box(thin, bullet),
                               [[-0.001, -0.25, -0.25], [0.001, 0.25, 0.25]], atol=MARGIN)
    quad = mesh_urdf(tmp_path / "b", "floor.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                     "f 1 2 3\nf 1 3 4\n")
    np.testing.assert_allclose(loaded_box(convert_urdf(quad, tmp_path / "b" / "out"), bullet),
                               [[0, 0, 0], [1, 1, 0]], atol=MARGIN)
    flat = mesh_urdf(tmp_path / "c", "m.iv", CUBE_IV, "1 1 0")
    np.testing.assert_allclose(loaded_box(convert_urdf(flat, tmp_path / "c" / "out"),
                                          bullet), [[-2, -1, 0], [2, 1, 0]], atol=MARGIN)


# ------------------------------------------------------------------ 6: triangle strips

# Two strips, ended by -1: 6 points (4 triangles) and 3 (1 triangle), all in z = 0 and
# wound counterclockwise seen from +z; the points are the vertexProperty's, not the
# Coordinate3's before it.
STRIPS_IV = """#Inventor V2.1 ascii
Separator {
  Coordinate3 { point [ 9 9 9, 9 9 8, 9 8 9, 8 9 9, 8 8 8, 8 8 9, 8 9 8, 9 8 8, 7 7 7 ] }
  IndexedTriangleStripSet {
    vertexProperty VertexProperty {
      vertex [ 0 0 0, 1 0 0, 0 1 0, 1 1 0, 0 2 0, 1 2 0,
               5 0 0, 6 0 0, 5 1 0 ]
      normal [ 0 0 1 ]
      normalBinding OVERALL
      materialBinding OVERALL
    }
    coordIndex [ 0, 1, 2, 3, 4, 5, -1, 6, 7, 8, -1 ]
    normalIndex [ 0, 0, 0, 0, 0, 0, -1, 0, 0, 0, -1 ]
  }
}
"""
STRIP_POINTS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0], [1, 2, 0],
                         [5, 0, 0], [6, 0, 0], [5, 1, 0]], dtype=float)


def triangles_of(part: Part) -> np.ndarray:
    """The part's triangles as their corners' coordinates, (T, 3, 3)."""
    return np.asarray(part.mesh.vertices)[np.asarray(part.mesh.faces)]


def test_triangle_strips_wind_alternately_and_end_at_minus_one(tmp_path: Path) -> None:
    """SoIndexedTriangleStripSet: a strip of n points gives n - 2 triangles, (v0 v1 v2),
    (v2 v1 v3), (v2 v3 v4), ...: every one wound as the first; -1 ends a strip (no
    triangle joins the two)."""
    (part,) = read_inventor_text(STRIPS_IV, "m.iv")
    expected = STRIP_POINTS[[[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 5], [6, 7, 8]]]
    np.testing.assert_array_equal(triangles_of(part), expected)
    np.testing.assert_allclose(part.mesh.face_normals, [[0, 0, 1]] * 5, atol=1e-12)
    assert part.defects == []
    assert part.rgba == (0.8, 0.8, 0.8, 1.0)  # Inventor's default material
    model = convert_urdf(mesh_urdf(tmp_path, "m.iv", STRIPS_IV), tmp_path / "out")
    assert model.warnings == []
    (obj,) = model.meshes
    assert obj.read_text().count("\nf ") == 5


def test_strip_points_from_coordinate3_and_stitches_dropped() -> None:
    """A vertexProperty without points leaves Coordinate3's; one with points is its shape's
    only (the next strip set draws Coordinate3's again). A repeated point (a strip's way
    to turn) gives a triangle without area, dropped without a word, that still counts
    for the winding; a strip of fewer than 3 points is dropped and reported."""
    text = """#Inventor V2.1 ascii
Separator {
  Coordinate3 { point [ 0 0 0, 1 0 0, 0 1 0, 1 1 0 ] }
  IndexedTriangleStripSet {
    vertexProperty VertexProperty { vertex [ 5 5 5, 6 5 5, 5 6 5 ] }
    coordIndex [ 0 1 2 ]
  }
  IndexedTriangleStripSet {
    vertexProperty VertexProperty { normal [ 0 0 1 ] }
    coordIndex [ 0 0 1 2 3 -1 2 3 -1 ]
  }
}
"""
    first, second = read_inventor_text(text, "m.iv")
    np.testing.assert_array_equal(triangles_of(first), [[[5, 5, 5], [6, 5, 5], [5, 6, 5]]])
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    # (0 0 1) dropped; (1 0 2) and (1 2 3): turned by the repeat, both wound towards -z
    np.testing.assert_array_equal(triangles_of(second), pts[[[1, 0, 2], [1, 2, 3]]])
    np.testing.assert_allclose(second.mesh.face_normals, [[0, 0, -1]] * 2, atol=1e-12)
    assert first.defects == []
    assert second.defects == ["m.iv:10: IndexedTriangleStripSet coordIndex: strip 1 of 2, "
                              "counting from 0: fewer than 3 points; dropped"]


def test_strip_colours_by_binding() -> None:
    """Material and MaterialBinding colour strips as face sets: PER_FACE by triangle; a
    vertexProperty's orderedRGBA (0xRRGGBBAA) with its materialBinding replaces them for
    its shape (PER_PART: by strip)."""
    text = """#Inventor V2.1 ascii
Separator {
  Material { diffuseColor [ 1 0 0, 0 1 0, 0 0 1 ] }
  MaterialBinding { value PER_FACE }
  IndexedTriangleStripSet {
    vertexProperty VertexProperty { vertex [ 0 0 0, 1 0 0, 0 1 0, 1 1 0 ] }
    coordIndex [ 0 1 2 3 ]
  }
  IndexedTriangleStripSet {
    vertexProperty VertexProperty {
      vertex [ 0 0 1, 1 0 1, 0 1 1, 1 1 1 ]
      orderedRGBA [ 0xFF0000FF, 0x00FF0080 ]
      materialBinding PER_PART
    }
    coordIndex [ 0 1 2 3 -1 0 1 2 -1 ]
  }
}
"""
    parts = read_inventor_text(text, "m.iv")
    assert [(part.rgba, len(part.mesh.faces)) for part in parts] == [
        ((1.0, 0.0, 0.0, 1.0), 1), ((0.0, 1.0, 0.0, 1.0), 1),  # PER_FACE
        ((1.0, 0.0, 0.0, 1.0), 2), ((0.0, 1.0, 0.0, 128 / 255), 1),  # PER_PART, packed
    ]


# ------------------------------------------------------------------ 7: Coin's VRML97 nodes

# The same scene as VRML 2.0 and as Coin writes VRML97 nodes into an Inventor file
# (FreeCAD's export, the AllegroHand's models): names prefixed VRML, Inventor nodes among a
# group's children acting on the siblings after them (the RotationXYZ here: the outer
# Transform's rotation), a VRMLGroup keeping its state from the nodes after it (the
# cylinder is not turned), Coin's caching fields, a switch choosing its second choice.
COIN_SCENE = """{header}
{open}
  {V}Group {{ {caching}children [
    {rotate}
      {V}Transform {{
        translation 1 2 3
        scale 2 2 2
        children {V}Switch {{
          whichChoice 1
          choice [
            {V}Shape {{ geometry {V}Box {{ size 1 1 1 }} }}
            {V}Shape {{
              appearance {V}Appearance {{
                material {V}Material {{ diffuseColor 1 0 0 transparency 0.25 }}
              }}
              geometry {V}IndexedFaceSet {{
                coord {V}Coordinate {{ point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1 ] }}
                coordIndex [ 0 1 2 3 -1 0 1 4 -1 ]
              }}
            }}
          ]
        }}
      }}
    {close_rotate}
  ] }}
  {V}Shape {{ geometry {V}Cylinder {{ radius 0.5 height 2 }} }}
{close}
"""
VRML2_SCENE = COIN_SCENE.format(
    header="#VRML V2.0 utf8", open="Group { children [", close="] }", V="", caching="",
    rotate="Transform { rotation 1 0 0 1.5707963 children [", close_rotate="] }")
COIN_IV = COIN_SCENE.format(
    header="#Inventor V2.1 ascii", open="Separator {", close="}", V="VRML",
    caching="renderCaching OFF ", rotate="RotationXYZ { axis X angle 1.5707963 }",
    close_rotate="")


def test_coin_vrml_nodes_convert_as_the_vrml2_file(tmp_path: Path) -> None:
    vrml2 = convert_urdf(mesh_urdf(tmp_path / "a", "m.wrl", VRML2_SCENE), tmp_path / "a" / "o")
    coin = convert_urdf(mesh_urdf(tmp_path / "b", "m.wrl", COIN_IV), tmp_path / "b" / "o")
    assert vrml2.warnings == coin.warnings == []
    assert [m.name for m in coin.meshes] == [m.name for m in vrml2.meshes]
    for a, b in zip(vrml2.meshes, coin.meshes, strict=True):
        assert a.read_bytes() == b.read_bytes()
    assert vrml2.urdf.read_bytes() == coin.urdf.read_bytes()
    faces, cylinder = read_model_text(COIN_IV, "m.iv")
    assert faces.rgba == (1.0, 0.0, 0.0, 0.75)
    assert cylinder.rgba == (1.0, 1.0, 1.0, 1.0)  # VRML 2.0: no appearance is unlit white
    # the face set (0..1 cubed) scaled by 2 and moved by (1 2 3) in the Transform's
    # frame, which the RotationXYZ turns 90 degrees about x (y to z, z to -y)
    np.testing.assert_allclose(bounds([faces]), [[1, -5, 2], [3, -3, 4]], atol=1e-6)
    np.testing.assert_allclose(bounds([cylinder]), [[-0.5, -1, -0.5], [0.5, 1, 0.5]],
                               atol=1e-9)


@pytest.mark.parametrize(("which", "count"), [("0", 1), ("1", 1), ("-1", 0), ("5", 0),
                                              ("-3", 2)])
def test_coin_switch_chooses(which: str, count: int) -> None:
    """VRML97's Switch: the numbered choice, none when negative or beyond them; Coin's -3
    (SO_SWITCH_ALL) all of them."""
    text = ("#Inventor V2.1 ascii\nSeparator {\n  VRMLSwitch {\n    whichChoice " + which
            + "\n    choice [ VRMLShape { geometry VRMLBox { } } VRMLShape { geometry "
            "VRMLSphere { } } ]\n  }\n  Cube { }\n}\n")
    assert len(read_inventor_text(text, "m.iv")) == count + 1


def test_coin_material_and_geometry_among_inventor_nodes() -> None:
    """SAHand's Cover.wrl: Coin takes a VRMLMaterial by itself as setting the colour, and a
    VRML geometry node by itself as drawn in it; a VRMLTransform without children moves
    nothing after it."""
    text = """#Inventor V2.1 ascii
Separator {
  VRMLTransform { translation 5 0 0 }
  VRMLMaterial { diffuseColor 1 0.5 0.25 transparency 0.5 }
  VRMLCylinder { radius 2 height 1 side TRUE top TRUE bottom FALSE }
  Cube { }
}
"""
    cylinder, cube = read_inventor_text(text, "m.iv")
    assert cylinder.rgba == cube.rgba == (1.0, 0.5, 0.25, 0.5)
    np.testing.assert_allclose(bounds([cylinder]), [[-2, -0.5, -2], [2, 0.5, 2]], atol=1e-9)


@pytest.mark.parametrize(("body", "needle"), [
    # an unknown VRML node among a VRMLGroup's children
    ("  VRMLGroup { children [\n    VRMLBillboard { }\n  ] }\n",
     "m.iv:4: unsupported node VRMLBillboard (hint: this reader knows VRMLTransform, "
     "VRMLGroup, VRMLShape, VRMLSwitch, VRMLMaterial, VRMLBox"),
    # an unknown Inventor node there
    ("  VRMLGroup { children [\n    Texture2 { }\n  ] }\n",
     "m.iv:4: unsupported node Texture2 (hint: this reader knows Separator"),
    # an unknown geometry in a VRMLShape
    ("  VRMLShape {\n    geometry VRMLExtrusion { }\n  }\n",
     "m.iv:4: unsupported node VRMLExtrusion (hint: this reader knows VRMLBox, VRMLCylinder"),
    # a VRML node only ever in another's field, met by itself
    ("  VRMLCoordinate { point [ 0 0 0 ] }\n",
     "m.iv:3: unsupported node VRMLCoordinate (hint: VRMLCoordinate is Coin's VRML 2.0 "
     "node in an Inventor / VRML 1.0 file, where this reader takes VRMLTransform"),
    ("  IndexedTriangleStripSet {\n    vertexProperty Coordinate3 { point [ 0 0 0 ] }\n  }\n",
     "m.iv:4: IndexedTriangleStripSet vertexProperty: expected a VertexProperty node, got "
     "Coordinate3"),
    ("  IndexedTriangleStripSet {\n    vertexProperty VertexProperty {\n"
     "      colour [ 1 0 0 ]\n    }\n  }\n",
     "m.iv:5: unsupported field 'colour' of VertexProperty (hint: this reader knows: "
     "materialBinding, normal, normalBinding, orderedRGBA, texCoord, texCoord3, vertex)"),
    ("  Coordinate3 { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
     "  IndexedTriangleStripSet { coordIndex [ 0 1 2 -1\n 2 1 7 ] }\n",
     "m.iv:4: IndexedTriangleStripSet coordIndex: index 7 is beyond the 3 points"),
    ("  IndexedTriangleStripSet {\n    vertexProperty VertexProperty {\n"
     "      orderedRGBA [ 1.5 ]\n    }\n  }\n",
     "m.iv:5: VertexProperty orderedRGBA: 1.5 is not a packed 0xRRGGBBAA colour"),
])
def test_unknown_nodes_and_bad_strips_stay_errors_at_their_line(tmp_path: Path, body: str,
                                                                needle: str) -> None:
    text = f"#Inventor V2.1 ascii\nSeparator {{\n{body}  Cube {{ }}\n}}\n"
    urdf = mesh_urdf(tmp_path, "m.iv", text)
    one_line_error(urdf, tmp_path / "out", f"{tmp_path}/{needle}")


def test_coin_names_are_not_vrml2_nodes() -> None:
    """In a VRML 2.0 file the nodes have VRML97's names: Coin's prefixed ones are errors."""
    with pytest.raises(InputError, match=r"^m\.wrl:2: unsupported node VRMLShape \(hint: "
                       r"this reader knows Transform, Group, Shape, Switch here"):
        read_model_text("#VRML V2.0 utf8\nVRMLShape { geometry VRMLBox { } }\n", "m.wrl")


# ------------------------------------------------------------------ 8: glass.wrl's text

def test_string_over_lines_and_callback() -> None:
    """OFF2VRML's glass.wrl (the Dual-Arm water problems): an Info string over several
    lines (SFString may hold newlines) and a Callback node (an application's function: no
    geometry); the lines after the string keep their numbers."""
    text = """#VRML V1.0 ascii
Separator {
  renderCaching OFF
  Callback { }
  Info { string "Created by OFF2VRML
contact: somebody
date: 1995
" }
  Cube { }
  Texture2 { }
}
"""
    with pytest.raises(InputError, match=r"^m\.wrl:10: unsupported node Texture2"):
        read_inventor_text(text, "m.wrl")
    (cube,) = read_inventor_text(text.replace("  Texture2 { }\n", ""), "m.wrl")
    np.testing.assert_allclose(bounds([cube]), [[-1, -1, -1], [1, 1, 1]], atol=1e-9)
    with pytest.raises(InputError, match=r"^m\.wrl:3: unterminated quoted string"):
        read_inventor_text('#VRML V1.0 ascii\nSeparator {\n  Info { string "abc }\n}\n',
                           "m.wrl")
