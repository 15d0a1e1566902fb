"""Kautham models: the .iv/.wrl readers, and URDF conversion into files pybullet loads.

The demo models are read from ../shared/fixtures/kautham (skipped when absent); the error
cases and reader semantics use small models written here.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.errors import InputError
from tampbt.geometry.scene import parse_scene
from tampbt.geometry.world import CollisionWorld
from tampbt.kautham.inventor import (
    Part,
    parse_nodes,
    parse_number,
    read_inventor_text,
    tokenize_inventor,
)
from tampbt.kautham.models import ConvertedModel, convert_urdf
from tampbt.kautham.vrml import read_vrml_text

KAUTHAM = Path(__file__).resolve().parents[2] / "shared" / "fixtures" / "kautham"
IOC = KAUTHAM / "iocroblab-kautham" / "demos" / "models"
KTMPB = (KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
         / "demos" / "models")
needs_fixtures = pytest.mark.skipif(not KAUTHAM.is_dir(), reason="../shared/fixtures absent")

# Bullet pads convex hulls and primitives with its collision margin (up to 4 mm seen here).
MARGIN = 0.006


def aabb(body: int, client: int) -> np.ndarray:
    """The body's axis-aligned box over all links: [[min xyz], [max xyz]]."""
    boxes = [p.getAABB(body, link, physicsClientId=client)
             for link in range(-1, p.getNumJoints(body, physicsClientId=client))]
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    return np.array([lo, hi])


def load(model: ConvertedModel, client: int) -> int:
    return int(p.loadURDF(str(model.urdf), useFixedBase=True, physicsClientId=client))


# ------------------------------------------------------------------ the demos' models

# (URDF, scale, static, AABB from the source numbers). Table_Rooms is in centimetres:
# table.iv is a 70 x 50 x 2 top and four r 5, h 20 legs turned onto z, ending at z -22.05;
# rooms2.iv a 300 x 300 x 2 floor and 2-thick, 100-high walls at +-150; the boxes 24 x 30 x
# 14 and 13 x 14 x 8. Kitchen: the can's collision is a cylinder r 0.03 l 0.11 at z 0.059;
# cangoal.wrl is a can along y (r 0.0317, y +-0.0603) turned onto z and raised 0.065;
# Glass.dae and kitchen_simple.dae in inches (x 0.0254, Glass raised 0.127); the floor a
# 6 x 6 x 0.001 cube lowered 0.0005. IOC table: 1.195 x 0.765 (high, along y: the problem
# stands it up) x 0.995.
DEMO_MODELS = [
    ("table", IOC / "robots/freeflying/table.urdf", 0.01, False,
     [[-0.35, -0.25, -0.2205], [0.35, 0.25, 0.01]]),
    ("rooms2", IOC / "obstacles/2D-environments/rooms2.urdf", 0.01, True,
     [[-1.51, -1.51, -0.01], [1.51, 1.51, 1.0]]),
    ("bigbox", IOC / "obstacles/2D-environments/bigbox.urdf", 0.01, False,
     [[-0.12, -0.15, -0.07], [0.12, 0.15, 0.07]]),
    ("smallbox", IOC / "obstacles/2D-environments/smallbox.urdf", 0.01, False,
     [[-0.065, -0.07, -0.04], [0.065, 0.07, 0.04]]),
    ("can", KTMPB / "obstacles/kitchen/can.urdf", 1.0, False,
     [[-0.03, -0.03, 0.004], [0.03, 0.03, 0.114]]),
    ("cangoal", KTMPB / "obstacles/kitchen/cangoal.urdf", 1.0, False,
     [[-0.0317, -0.0318, 0.0047], [0.0317, 0.0318, 0.1253]]),
    ("glass", KTMPB / "obstacles/kitchen/glass.urdf", 1.0, False,
     [[-1.833 * 0.0254, -1.408 * 0.0254, 0.127 - 4.902 * 0.0254],
      [1.817 * 0.0254, 2.242 * 0.0254, 0.127 + 5.074 * 0.0254]]),
    ("kitchenfloor", KTMPB / "obstacles/kitchen/kitchenfloor.urdf", 1.0, True,
     [[-3.0, -3.0, -0.001], [3.0, 3.0, 0.0]]),
    ("ioclab_table", IOC / "obstacles/ioclab/ioclab_table_995_1195_765.urdf", 1.0, True,
     [[-0.005, 0.0, -0.994], [1.19, 0.765, 0.001]]),
]


@needs_fixtures
@pytest.mark.parametrize(("name", "urdf", "scale", "static", "box"), DEMO_MODELS,
                         ids=[m[0] for m in DEMO_MODELS])
def test_demo_model_converts_and_loads(name: str, urdf: Path, scale: float, static: bool,
                                       box: list[list[float]], tmp_path: Path,
                                       bullet: int) -> None:
    model = convert_urdf(urdf, tmp_path, scale=scale, static=static)
    assert model.urdf == tmp_path / f"{urdf.stem}.urdf"
    assert model.warnings == []
    assert all(m.is_file() and m.suffix == ".obj" for m in model.meshes)
    found = aabb(load(model, bullet), bullet)
    np.testing.assert_allclose(found, box, atol=MARGIN, err_msg=name)


@needs_fixtures
def test_table_rooms_meshes_exact_and_coloured(tmp_path: Path, bullet: int) -> None:
    """The converted table keeps its numbers exactly (the margin aside) and its two colours
    as two visuals with named materials; the collision is five convex parts, so the space
    under the top, between the legs, is free."""
    model = convert_urdf(IOC / "robots/freeflying/table.urdf", tmp_path, scale=0.01)
    collision = trimesh.load(tmp_path / "table_meshes" / "table.obj", force="mesh")
    np.testing.assert_allclose(collision.bounds * 0.01,
                               [[-0.35, -0.25, -0.2205], [0.35, 0.25, 0.01]], atol=1e-6)
    body = load(model, bullet)
    colours = sorted(tuple(round(c, 3) for c in v[7])
                     for v in p.getVisualShapeData(body, physicsClientId=bullet))
    assert colours == [(0.0, 1.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0)]
    probe = p.createMultiBody(1.0, p.createCollisionShape(p.GEOM_SPHERE, radius=0.02,
                                                          physicsClientId=bullet),
                              basePosition=[0.0, 0.0, -0.12], physicsClientId=bullet)
    assert p.getClosestPoints(body, probe, 0.0, physicsClientId=bullet) == ()
    p.resetBasePositionAndOrientation(probe, [0.3, 0.2, -0.12], [0, 0, 0, 1],
                                      physicsClientId=bullet)  # inside a leg
    assert p.getClosestPoints(body, probe, 0.0, physicsClientId=bullet) != ()


@needs_fixtures
@pytest.mark.parametrize("models", [IOC, KTMPB], ids=["iocroblab", "ktmpb"])
def test_tiago_matches_pybullets_own_collada(models: Path, tmp_path: Path,
                                             bullet: int) -> None:
    """TIAGo (all .dae) converted: the same 17 joints, the prismatic torso 0..0.35, every
    link's box within the margin of pybullet loading the original .dae files itself, and
    the base as its mesh says (r 0.269, z -0.095..0.2)."""
    src = models / "robots/tiago/tiago_right_try.urdf"
    model = convert_urdf(src, tmp_path)
    # torso_fixed_link's visual keeps a stray <origin> next to the commented-out mesh.
    assert model.warnings == [f"{src}:130: <visual> has 2 <origin> elements (lines 131, "
                              "135); pybullet uses the first, and so does the conversion"]
    ours = load(model, bullet)
    theirs = int(p.loadURDF(str(src), useFixedBase=True, physicsClientId=bullet))
    n = p.getNumJoints(ours, physicsClientId=bullet)
    assert n == p.getNumJoints(theirs, physicsClientId=bullet) == 17
    for link in range(-1, n):
        np.testing.assert_allclose(p.getAABB(ours, link, physicsClientId=bullet),
                                   p.getAABB(theirs, link, physicsClientId=bullet),
                                   atol=0.003)
    torso = next(j for j in range(n)
                 if p.getJointInfo(ours, j, physicsClientId=bullet)[1] == b"torso_lift_joint")
    info = p.getJointInfo(ours, torso, physicsClientId=bullet)
    assert info[2] == p.JOINT_PRISMATIC and (info[8], info[9]) == (0.0, 0.35)
    np.testing.assert_allclose(p.getAABB(ours, -1, physicsClientId=bullet),
                               [[-0.269, -0.269, -0.095], [0.269, 0.269, 0.2]], atol=MARGIN)


@pytest.fixture(scope="module")
def kitchen(tmp_path_factory: pytest.TempPathFactory) -> dict[bool, ConvertedModel]:
    if not KAUTHAM.is_dir():
        pytest.skip("../shared/fixtures absent")
    src = KTMPB / "obstacles/kitchen/kitchen.urdf"
    return {static: convert_urdf(src, tmp_path_factory.mktemp(f"kitchen{static}"),
                                 static=static) for static in (True, False)}


@pytest.mark.parametrize("static", [True, False])
def test_kitchen_static_mesh_is_concave(kitchen: dict[bool, ConvertedModel], static: bool,
                                        bullet: int) -> None:
    """(0, 0, 0.5) is inside the kitchen's convex hull but 0.67 m from its mesh (where
    TIAGo stands): free with static=True, inside the hull pybullet would otherwise make."""
    body = load(kitchen[static], bullet)
    np.testing.assert_allclose(aabb(body, bullet),
                               np.array([[-53.427, -61.146, 0.0], [83.168, 63.81, 77.255]])
                               * 0.0254, atol=MARGIN)
    sphere = p.createCollisionShape(p.GEOM_SPHERE, radius=0.1, physicsClientId=bullet)
    probe = p.createMultiBody(1.0, sphere, basePosition=[0.0, 0.0, 0.5],
                              physicsClientId=bullet)
    touching = p.getClosestPoints(body, probe, 0.0, physicsClientId=bullet) != ()
    assert touching is not static


PROBE_URDF = """<robot name="probe">
  <link name="base"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <link name="ball">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0"
      izz="1e-4"/></inertial>
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="ball"/>
    <axis xyz="0 0 1"/><limit lower="-0.3" upper="0.3" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize("static", [True, False])
def test_kitchen_concave_in_the_scene_loader(kitchen: dict[bool, ConvertedModel],
                                             static: bool, tmp_path: Path) -> None:
    """The same through tampbt's own scene loader (CollisionWorld, URDF obstacles): a
    10 cm ball robot standing at (0, 0, 0.5) and sliding 0.3 m up and down is free in the
    static kitchen, and collides with the hull a non-static conversion gives."""
    (tmp_path / "probe.urdf").write_text(PROBE_URDF)
    scene = parse_scene(f"""<scene name="kitchen">
  <robot name="probe" urdf="probe.urdf" xyz="0 0 0.5" end_effector="ball">
    <joints names="slide"/>
  </robot>
  <obstacle name="kitchen" urdf="{kitchen[static].urdf}"/>
</scene>""", str(tmp_path / "kitchen.xml"), tmp_path)
    with CollisionWorld(scene) as world:
        assert [world.in_collision([z]) for z in (-0.3, 0.0, 0.3)] == [not static] * 3


# ------------------------------------------------------------------ errors and warnings

TABLE_URDF = """<?xml version="1.0"?>
<robot name="t">
  <link name="base">
    <visual>
      <geometry><mesh filename="{visual}"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="{collision}"/></geometry>
    </collision>
  </link>
</robot>
"""

CUBES_IV = """#Inventor V2.1 ascii
Separator {
  Material { diffuseColor 1 0 0 }
  Cube { width 4 height 2 depth 1 }
  Separator {
    Translation { translation 0 0 3 }
    Cube { }
  }
}
"""


def write_model(folder: Path, iv: str | None = CUBES_IV, visual: str = "m.iv",
                collision: str = "m.iv") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    if iv is not None:
        (folder / "m.iv").write_text(iv)
    urdf = folder / "t.urdf"
    urdf.write_text(TABLE_URDF.format(visual=visual, collision=collision))
    return urdf


def one_line_error(urdf: Path, out: Path, *needles: str) -> str:
    with pytest.raises(InputError) as caught:
        convert_urdf(urdf, out)
    text = str(caught.value)
    assert "\n" not in text
    for needle in needles:
        assert needle in text, text
    assert not out.exists()  # nothing half-written
    return text


def test_truncated_inventor_file_is_one_error(tmp_path: Path) -> None:
    urdf = write_model(tmp_path, CUBES_IV[: CUBES_IV.index("Separator {\n    Trans")])
    one_line_error(urdf, tmp_path / "out", f"{tmp_path / 'm.iv'}:5:",
                   "ends inside Separator opened at line 2", "truncated")


def test_unsupported_node_is_one_error(tmp_path: Path) -> None:
    urdf = write_model(tmp_path, CUBES_IV.replace("Cube { }", "Texture2 { filename \"a\" }"))
    one_line_error(urdf, tmp_path / "out", f"{tmp_path / 'm.iv'}:7:",
                   "unsupported node Texture2")


def test_unsupported_field_and_bad_number_are_errors(tmp_path: Path) -> None:
    one_line_error(write_model(tmp_path / "a", CUBES_IV.replace("depth 1", "depth 1 bevel 2")),
                   tmp_path / "a" / "out", "m.iv:4:", "unsupported field 'bevel' of Cube")
    one_line_error(write_model(tmp_path / "b", CUBES_IV.replace("depth 1", "depth 1.0.0")),
                   tmp_path / "b" / "out", "m.iv:4:", "Cube depth", "'1.0.0'")


def test_missing_collision_mesh_is_one_error(tmp_path: Path) -> None:
    urdf = write_model(tmp_path, collision="meshes/gone.iv")
    one_line_error(urdf, tmp_path / "out", f"{urdf}:8:", "collision mesh not found",
                   "meshes/gone.iv")


def test_truncated_collada_is_one_error(tmp_path: Path) -> None:
    data = trimesh.creation.box(extents=(1, 2, 3)).export(file_type="dae")
    assert isinstance(data, bytes)
    (tmp_path / "m.dae").write_bytes(data[: len(data) // 2])
    urdf = write_model(tmp_path, collision="m.dae")
    one_line_error(urdf, tmp_path / "out", "m.dae", "cannot read the model")


def test_missing_visual_mesh_is_a_warning_and_the_model_loads(tmp_path: Path,
                                                              bullet: int) -> None:
    urdf = write_model(tmp_path, visual="gone.dae")
    model = convert_urdf(urdf, tmp_path / "out")
    assert len(model.warnings) == 1
    assert f"{urdf}:5: visual mesh gone.dae not found" in model.warnings[0]
    assert "<visual" not in model.urdf.read_text()
    body = load(model, bullet)
    np.testing.assert_allclose(aabb(body, bullet), [[-2.0, -1.0, -0.5], [2.0, 1.0, 4.0]], atol=MARGIN)


def test_scale_and_unnamed_materials(tmp_path: Path, bullet: int) -> None:
    """scale multiplies origins, sizes, mesh scales and prismatic limits; a material
    without a name gets one (pybullet refuses the file otherwise)."""
    write_model(tmp_path)
    urdf = tmp_path / "slide.urdf"
    urdf.write_text("""<robot name="slide">
  <link name="base">
    <visual><geometry><box size="10 10 10"/></geometry>
      <material><color rgba="0 0 1 1"/></material></visual>
    <collision><geometry><box size="10 10 10"/></geometry></collision>
  </link>
  <link name="slider">
    <inertial><origin xyz="0 0 100"/><mass value="1"/>
      <inertia ixx="100" ixy="0" ixz="0" iyy="100" iyz="0" izz="100"/></inertial>
    <collision><origin xyz="0 0 5"/><geometry><mesh filename="m.iv" scale="2 2 2"/></geometry>
    </collision>
  </link>
  <joint name="lift" type="prismatic">
    <origin xyz="0 0 20"/><parent link="base"/><child link="slider"/><axis xyz="0 0 1"/>
    <limit lower="-10" upper="50" effort="1" velocity="7"/>
  </joint>
</robot>
""")
    model = convert_urdf(urdf, tmp_path / "out", scale=0.01)
    body = load(model, bullet)
    info = p.getJointInfo(body, 0, physicsClientId=bullet)
    assert (info[8], info[9], info[11]) == pytest.approx((-0.1, 0.5, 0.07))
    # The slider's cubes (z -0.5..4, mesh scale 2) at 5 cm up the link, 20 cm up the base.
    np.testing.assert_allclose(aabb(body, bullet), [[-0.05, -0.05, -0.05], [0.05, 0.05, 0.33]],
                               atol=MARGIN)
    assert 'name="slide_material_1"' in model.urdf.read_text()


def test_source_is_never_overwritten(tmp_path: Path) -> None:
    urdf = write_model(tmp_path)
    before = urdf.read_text()
    with pytest.raises(InputError, match="would overwrite its source"):
        convert_urdf(urdf, tmp_path)
    assert urdf.read_text() == before and not (tmp_path / "t_meshes").exists()


def test_one_model_at_two_scales_in_one_folder(tmp_path: Path, bullet: int) -> None:
    """Converting one URDF again into the same folder keeps its name when the conversion is
    the same (the kitchen's two glasses); a second scale, the static variant or another
    model with the same stem get a name of their own instead of overwriting the first."""
    urdf = write_model(tmp_path / "a")
    other = write_model(tmp_path / "b", CUBES_IV.replace("width 4", "width 6"))
    out = tmp_path / "out"
    converted = [convert_urdf(urdf, out), convert_urdf(urdf, out, scale=0.01),
                 convert_urdf(urdf, out), convert_urdf(urdf, out, static=True),
                 convert_urdf(other, out), convert_urdf(urdf, out, scale=0.01)]
    assert [m.urdf.name for m in converted] == ["t.urdf", "t_2.urdf", "t.urdf", "t_3.urdf",
                                                "t_4.urdf", "t_2.urdf"]
    assert converted[1].meshes[0].parent.name == "t_2_meshes"
    assert 'concave="yes"' in converted[3].urdf.read_text()
    assert 'concave="yes"' not in converted[0].urdf.read_text()
    boxes = {0: [[-2.0, -1.0, -0.5], [2.0, 1.0, 4.0]],
             1: [[-0.02, -0.01, -0.005], [0.02, 0.01, 0.04]],
             4: [[-3.0, -1.0, -0.5], [3.0, 1.0, 4.0]]}
    for k, box in boxes.items():
        np.testing.assert_allclose(aabb(load(converted[k], bullet), bullet), box, atol=MARGIN)


def test_converter_reads_the_urdf_safely(tmp_path: Path) -> None:
    urdf = tmp_path / "bomb.urdf"
    urdf.write_text('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa">]>\n'
                    "<robot name='r'>&a;</robot>\n")
    one_line_error(urdf, tmp_path / "out", "refused")


# ------------------------------------------------------------------ reader semantics

def bounds(parts: list[Part]) -> np.ndarray:
    v = np.vstack([part.mesh.vertices for part in parts])
    return np.array([v.min(axis=0), v.max(axis=0)])


def test_inventor_transforms_accumulate_and_separators_restore() -> None:
    parts = read_inventor_text("""#Inventor V2.1 ascii
Separator {
  Translation { translation 10 0 0 }
  Separator {
    Rotation { rotation 0 0 1 1.5707963267948966 }
    Translation { translation 5 0 0 }   # along y after the turn
    Cube { width 2 height 2 depth 2 }
  }
  Scale { scaleFactor 1 1 3 }
  Cylinder { radius 1 height 2 }        # axis y; the scale stretches z
  Transform { translation 0 0 10 center 0 1 0 rotation 1 0 0 3.141592653589793 }
  Cone { bottomRadius 1 height 2 }      # apex at +y, turned about (0, 1, 0) by pi
  MatrixTransform { matrix 1 0 0 0  0 1 0 0  0 0 1 0  0 0 7 1 }
  Sphere { radius 0.5 }
}
""", "t.iv")
    assert [part.convex for part in parts] == [True] * 4
    np.testing.assert_allclose(bounds(parts[:1]), [[9, 4, -1], [11, 6, 1]], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[1:2]), [[9, -1, -3], [11, 1, 3]], atol=1e-9)
    cone = np.asarray(parts[2].mesh.vertices)
    apex = cone[np.argmin(cone[:, 1])]  # turned over: the apex is at the bottom
    np.testing.assert_allclose(apex, [10, 1, 30], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[3:]).mean(axis=0), [10, 2, 9], atol=1e-6)


def test_vrml1_face_set_colours_by_material_index() -> None:
    parts = read_vrml_text("""#VRML V1.0 ascii
Separator {
  MaterialBinding { value PER_FACE_INDEXED }
  Material { diffuseColor [ 1 0 0, 0 0 1 ] transparency [ 0, 0.5 ] }
  Coordinate3 { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0, 0 0 1 ] }
  IndexedFaceSet { coordIndex [ 0, 1, 2, 3, -1, 0, 1, 4, -1 ] materialIndex [ 1, 0 ] }
}
""", "t.wrl")
    by_colour = {part.rgba: len(part.mesh.faces) for part in parts}
    assert by_colour == {(0.0, 0.0, 1.0, 0.5): 2, (1.0, 0.0, 0.0, 1.0): 1}
    assert not any(part.convex for part in parts)


def test_vrml2_transforms_def_use_and_shapes() -> None:
    parts = read_vrml_text("""#VRML V2.0 utf8
Transform {
  translation 0 0 1
  rotation 1 0 0 1.5707963267948966
  children [
    DEF leg Shape {
      appearance Appearance { material Material { diffuseColor 0 1 0 } }
      geometry Cylinder { radius 0.5 height 4 }
    }
    Transform { translation 3 0 0 children [ USE leg ] }
    Shape { geometry Box { size 1 2 3 } }
    Shape { geometry IndexedFaceSet {
      coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } }
  ]
}
""", "t.wrl")
    assert len(parts) == 4
    assert parts[0].rgba == parts[1].rgba == (0.0, 1.0, 0.0, 1.0)
    np.testing.assert_allclose(bounds(parts[:1]), [[-0.5, -0.5, -1], [0.5, 0.5, 3]], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[1:2]), [[2.5, -0.5, -1], [3.5, 0.5, 3]], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[2:3]), [[-0.5, -1.5, 0], [0.5, 1.5, 2]], atol=1e-9)
    np.testing.assert_allclose(bounds(parts[3:]), [[0, 0, 1], [1, 0, 2]], atol=1e-9)


def test_vrml_errors_name_file_line_and_node() -> None:
    with pytest.raises(InputError, match=r"t\.wrl:3: unsupported node ElevationGrid"):
        read_vrml_text("#VRML V2.0 utf8\nShape {\n geometry ElevationGrid { } }\n", "t.wrl")
    with pytest.raises(InputError, match=r"t\.wrl:2: USE b: no node was DEFined"):
        read_vrml_text("#VRML V2.0 utf8\nGroup { children [ USE b ] }\n", "t.wrl")
    with pytest.raises(InputError, match=r"t\.wrl:1: not a supported model file"):
        read_vrml_text("#X3D V3.0 utf8\n", "t.wrl")


# ------------------------------------------------------------------ tokenizer and numbers

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
blank = st.sampled_from([" ", ",", "\t", " , ", "\n", "  # note { ] \n", ",\n"])


@settings(max_examples=300, deadline=None, derandomize=True)
@given(finite)
def test_numbers_read_back_exactly(value: float) -> None:
    for text in (repr(value), f"{value:e}", f"{value:.17g}"):
        assert parse_number(text) == float(text)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.integers(min_value=-(2**31), max_value=2**31))
def test_integers_and_hex(value: int) -> None:
    assert parse_number(str(value)) == value
    assert parse_number(("-" if value < 0 else "") + hex(abs(value))) == value


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.sampled_from(["", "1..2", "--1", "e5", "1e", "0x", "abc", "1.2.3", "nan", "inf"]))
def test_non_numbers_are_refused(text: str) -> None:
    assert parse_number(text) is None


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(finite, finite, finite), min_size=1, max_size=20),
       st.lists(blank, min_size=60, max_size=60))
def test_point_lists_whatever_the_separators(points: list[tuple[float, float, float]],
                                             gaps: list[str]) -> None:
    """A Coordinate3 list reads back the same numbers whatever blanks, commas, newlines and
    comments stand between them, and each token keeps its line."""
    numbers = [v for point in points for v in point]
    body = "".join(repr(v) + gaps[i % len(gaps)] for i, v in enumerate(numbers))
    text = f"Coordinate3 {{ point [ {body} ] }}\n"
    node = parse_nodes(text, "t.iv")[0]
    assert node.fields["point"] == numbers
    lines = [token.line for token in tokenize_inventor(text, "t.iv")]
    assert lines == sorted(lines) and lines[0] == 1 and lines[-1] == text.count("\n")


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.floats(0.01, 100), st.floats(0.01, 100), st.floats(0.01, 100)),
                min_size=1, max_size=5))
def test_cube_extents_are_full_sizes(sizes: list[tuple[float, float, float]]) -> None:
    text = "#Inventor V2.1 ascii\nSeparator {\n" + "".join(
        f"Separator {{ Cube {{ width {w!r} height {h!r} depth {d!r} }} }}\n"
        for w, h, d in sizes) + "}\n"
    parts = read_inventor_text(text, "t.iv")
    for part, size in zip(parts, sizes, strict=True):
        np.testing.assert_allclose(part.mesh.extents, size, rtol=1e-12)
        assert math.isclose(part.mesh.volume, size[0] * size[1] * size[2], rel_tol=1e-9)
