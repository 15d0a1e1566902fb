"""The record writers (``tampbt.geometry.scene_writer``, ``tampbt.tamp.config_writer``):
a scene or TAMP configuration read, written into another folder and read back is equal
to what was read, but for where it was read (``path``, file paths, ``line`` fields).

Every built-in scene and example, the Kautham demos' imports (../shared/fixtures/kautham;
skipped when absent), perturbed scenes (hypothesis), the cases the regex rewriting got
wrong, and a written record that loads into the same TAMP problem and plans.
"""

from __future__ import annotations

import dataclasses
import math
import random
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tampbt.geometry.pose import Pose, normalize_quaternion
from tampbt.geometry.regions import region_at
from tampbt.geometry.scene import Body, Scene, Shape, parse_scene, read_scene
from tampbt.geometry.scene_writer import (
    model_path_text,
    quaternion_components,
    replace_objects,
    scene_xml,
)
from tampbt.scenarios import builtin_scene_names, builtin_scene_path
from tampbt.tamp.config import StartState, TampConfig, read_config
from tampbt.tamp.config_writer import config_xml, kind_steps
from tampbt.tamp.kinds.base import Kind
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import TampSolution

try:
    from tampbt.scenarios import EXAMPLES
except ImportError:  # the examples' older home
    from tampbt.cli.tamp import EXAMPLES

KAUTHAM = Path(__file__).resolve().parents[2] / "shared" / "fixtures" / "kautham"
IOC = KAUTHAM / "iocroblab-kautham"
KTMPB_DEMOS = (KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb"
               / "ktmpb_interfaces" / "demos" / "OMPL_geo_demos")
KAUTHAM_DEMOS = {
    "table_rooms": (KTMPB_DEMOS / "Table_Rooms_R2" / "tampconfig_ab.xml", [IOC]),
    "tiago_kitchen": (KTMPB_DEMOS / "Tiago-kitchen" / "tampconfig_no_pose_right.xml", []),
    "tiago_warehouse": (IOC / "demos" / "OMPL_geo_demos" / "Tiago_warehouse"
                        / "tampconfig_warehouse_can.xml", []),
}

LOCATION_FIELDS: dict[str, Any] = {"line": None, "path": None, "param_lines": (), "lines": {},
                   "domain": None, "problem": None}
"""Fields that say where a value was read, not what it is; ``TampConfig.scene`` too."""


# --------------------------------------------------------------------------- helpers


def comparable(value: Any) -> Any:
    """``value`` with every location field blanked (recursively through dataclasses,
    tuples and dicts) and user-defined kinds as their description (a kind holds
    closures, which compare by identity)."""
    if isinstance(value, Kind):
        return ("kind", value.name, value.required, value.optional, value.attributes,
                value.template, value.doc, comparable(kind_steps(value)))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        changes = {}
        for f in dataclasses.fields(value):
            if f.name in LOCATION_FIELDS or (isinstance(value, TampConfig) and f.name == "scene"):
                changes[f.name] = LOCATION_FIELDS.get(f.name)
            else:
                changes[f.name] = comparable(getattr(value, f.name))
        return dataclasses.replace(value, **changes)
    if isinstance(value, tuple):
        return tuple(comparable(v) for v in value)
    if isinstance(value, dict):
        return {k: comparable(v) for k, v in value.items()}
    return value


def assert_same(a: Any, b: Any) -> None:
    """Equal but for locations; on failure, the first differing field."""
    ca, cb = comparable(a), comparable(b)
    if ca != cb and dataclasses.is_dataclass(ca):
        for f in dataclasses.fields(ca):
            assert getattr(ca, f.name) == getattr(cb, f.name), f.name
    assert ca == cb


def scene_round_trip(scene: Scene, folder: Path) -> Scene:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scene.xml").write_text(scene_xml(scene, relative_to=folder))
    return read_scene(folder / "scene.xml")


def config_round_trip(config: TampConfig, folder: Path, scene: Path | None = None
                      ) -> TampConfig:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "tamp.xml").write_text(config_xml(config, domain=config.domain,
                                                problem=config.problem, scene=scene,
                                                relative_to=folder))
    return read_config(folder / "tamp.xml")


def builtin(name: str) -> Scene:
    path = builtin_scene_path(name)
    assert path is not None
    return read_scene(path)


# --------------------------------------------------------------------------- built-ins


@pytest.mark.parametrize("name", builtin_scene_names())
def test_builtin_scene_round_trip(name: str, tmp_path: Path) -> None:
    scene = builtin(name)
    back = scene_round_trip(scene, tmp_path / "record")
    assert_same(back, scene)
    assert back.robots[0].urdf == scene.robots[0].urdf  # the same model file
    # deterministic, and a fixed point: the record written again is the same text
    text = (tmp_path / "record" / "scene.xml").read_text()
    assert scene_xml(back, relative_to=tmp_path / "record") == text


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_example_config_round_trip(name: str, tmp_path: Path) -> None:
    config = read_config(EXAMPLES[name])
    back = config_round_trip(config, tmp_path / "record")
    assert_same(back, config)
    assert back.domain.resolve() == config.domain.resolve()
    assert back.problem.resolve() == config.problem.resolve()
    assert back.scene == config.scene  # the built-in scene's name, or the same file


def test_start_overrides_the_configs_own(tmp_path: Path) -> None:
    config = read_config(EXAMPLES["bartender"])
    start = StartState((0.9, 0.1 + 1e-12, math.pi / 3, 0.0, -1.2, 0.0, -2.6, 0.0, 1.5, 0.785),
                       "drink_cola", (0.0, 0.0, 0.035, 1.0, 0.0, 0.0, 1e-17))
    text = config_xml(config, domain=config.domain, problem=config.problem, scene=None,
                      relative_to=tmp_path, start=start)
    (tmp_path / "tamp.xml").write_text(text)
    back = read_config(tmp_path / "tamp.xml")
    assert back.start is not None
    assert dataclasses.replace(back.start, line=None) == start
    assert_same(dataclasses.replace(back, start=None), config)


# --------------------------------------------------------------------------- Kautham


@pytest.fixture(scope="module")
def kautham_imports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    if not KAUTHAM.is_dir():
        pytest.skip("../shared/fixtures/kautham absent")
    from tampbt.kautham.importer import import_kautham

    root = tmp_path_factory.mktemp("kautham")
    return {name: import_kautham(config, root / name, search=search).out_dir
            for name, (config, search) in KAUTHAM_DEMOS.items()}


@pytest.mark.parametrize("demo", list(KAUTHAM_DEMOS))
def test_kautham_import_round_trip(demo: str, kautham_imports: dict[str, Path],
                                   tmp_path: Path) -> None:
    imported = kautham_imports[demo]
    scene = read_scene(imported / "scene.xml")
    record = tmp_path / "record"
    back = scene_round_trip(scene, record)
    assert_same(back, scene)
    # the converted models stay next to the import: absolute paths from the record
    models = [b.urdf for b in (*scene.obstacles, *scene.objects) if b.urdf]
    assert models and all(Path(m).is_relative_to(imported.resolve()) for m in models)
    assert str(imported.resolve()) in (record / "scene.xml").read_text()
    config = read_config(imported / "tamp.xml")
    config_back = config_round_trip(config, record, scene=record / "scene.xml")
    assert_same(config_back, config)
    assert Path(config_back.scene) == record / "scene.xml"


# --------------------------------------------------------------------------- perturbed


_unit = st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(
    lambda q: math.fsum(c * c for c in q) > 1e-2).map(normalize_quaternion)
_position = st.tuples(*[st.floats(-3.0, 3.0)] * 3)
_poses = st.builds(Pose.of, _position, _unit)
_planar = st.builds(lambda x, y, yaw: Pose.planar(x, y, yaw, 0.7),
                    st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-math.pi, math.pi))
_boxes = st.lists(st.tuples(st.tuples(*[st.floats(1e-3, 2.0)] * 3), _poses), max_size=3)


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(["tower-table", "bartender", "rooms"]), data=st.data(),
       boxes=_boxes)
def test_perturbed_scene_round_trip(name: str, data: st.DataObject,
                                    boxes: list[tuple[tuple[float, float, float], Pose]],
                                    tmp_path: Path) -> None:
    # what a run perceives: objects moved (some tilted, some slid on the table), some
    # gone, boxes added on the way
    scene = builtin(name)
    objects = []
    for body in scene.objects:
        fate = data.draw(st.sampled_from(["keep", "move", "slide", "remove"]))
        if fate == "move":
            body = dataclasses.replace(body, pose=data.draw(_poses))
        elif fate == "slide":
            body = dataclasses.replace(body, pose=data.draw(_planar))
        if fate != "remove":
            objects.append(body)
    perceived = replace_objects(scene, objects)
    added = tuple(Body(f"box_{i}", pose, shapes=(Shape("box", size=size),))
                  for i, (size, pose) in enumerate(boxes))
    perceived = dataclasses.replace(perceived, obstacles=perceived.obstacles + added)
    back = scene_round_trip(perceived, tmp_path / f"record-{data.draw(st.integers(0, 10**9))}")
    # a region on a removed object stays where it was, as a fixed region
    labels = {o.label for o in objects}
    expected = dataclasses.replace(perceived, regions=tuple(
        r if r.on is None or r.on in labels else dataclasses.replace(r, on=None, offset=None)
        for r in perceived.regions))
    assert_same(back, expected)
    assert [o.label for o in back.objects] == [o.label for o in objects]
    if added:
        assert [b.label for b in back.obstacles[-len(added):]] == [b.label for b in added]
    for region in back.regions:  # regions on objects follow them
        if region.on is not None:
            poses = {o.label: o.pose for o in back.objects}
            assert region_at(region, poses) == region


def test_reader_quaternions_are_written_exactly() -> None:
    # every quaternion the reader produces (a normalised one) reads back bit for bit,
    # where the plain components would not: a third of them are not normalised to the
    # last bit, so normalising them again moves them
    moved = 0
    for k in range(300):
        raw = (math.sin(k), math.cos(3 * k), math.sin(7 * k + 1), 0.3 + math.cos(k) ** 2)
        q = normalize_quaternion(raw)
        moved += normalize_quaternion(q) != q
        assert normalize_quaternion(quaternion_components(q)) == q
    assert moved > 30


# --------------------------------------------------------------------------- regressions

SMALL_SCENE = """<?xml version="1.0"?>
<scene name="one-cube">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" xyz="0 0 0.625"
         end_effector="panda_grasptarget">
    <joints names="panda_joint1 panda_joint2 panda_joint3 panda_joint4 panda_joint5 panda_joint6 panda_joint7"/>
    <home values="0 -0.785 0 -2.356 0 1.571 0.785"/>
    <gripper joints="panda_finger_joint1 panda_finger_joint2" open="0.04" closed="0"
             touch_links="panda_hand"/>
  </robot>
  <obstacle xyz="0.45 0 0" name="table" urdf="{table}"/>
  <object mass="0.05" xyz="0.5 0 0.645" label="cube">
    <box size="0.04 0.04 0.04" rgba="0.9 0.1 0.1 1"/>
  </object>
  <object xyz="0.5 0.2 0.645" quat="0 0 0.3826834 0.9238795" label="second" mass="0.05">
    <cylinder radius="0.02" length="0.06"/>
    <grasp name="top" xyz="0 0 0.01" quat="1 0 0 0"/>
  </object>
  <region name="on_cube" on="cube" xyz="0 0 0.04" size="0.02 0.02 0.04"/>
</scene>
"""


def test_label_not_first_keeps_the_new_pose(tmp_path: Path) -> None:
    # the regex rewriting only moved <object label=".." ...> with label first
    scene = parse_scene(SMALL_SCENE.format(table="pybullet_data:table/table.urdf"))
    new = {"cube": Pose.planar(0.41, -0.13, 0.4, 0.645),
           "second": Pose((0.55, 0.21, 0.66), normalize_quaternion((0.1, 0.2, 0.3, 0.9)))}
    moved = replace_objects(scene, [dataclasses.replace(o, pose=new[o.label])
                                    for o in scene.objects])
    back = scene_round_trip(moved, tmp_path)
    assert {o.label: o.pose for o in back.objects} == new
    assert back.region("on_cube").pose == region_at(scene.region("on_cube"), new).pose
    assert back.region("on_cube").pose != scene.region("on_cube").pose
    assert_same(back, moved)
    # removed objects are gone, the region that was on one stays where it was
    gone = replace_objects(scene, [scene.object("second")])
    back = scene_round_trip(gone, tmp_path / "gone")
    assert [o.label for o in back.objects] == ["second"]
    assert back.region("on_cube").on is None
    assert back.region("on_cube").pose == scene.region("on_cube").pose


URDF = """<?xml version="1.0"?>
<robot name="crate"><link name="base"><collision><geometry><box size="0.1 0.1 0.1"/>
</geometry></collision></link></robot>
"""


def test_relative_model_paths_resolve_from_the_record(tmp_path: Path) -> None:
    source = tmp_path / "user"
    (source / "models").mkdir(parents=True)
    (source / "models" / "table.urdf").write_text(URDF)
    (source / "scene.xml").write_text(SMALL_SCENE.format(table="models/table.urdf"))
    scene = read_scene(source / "scene.xml")
    table = scene.obstacles[0].urdf
    assert table == str((source / "models" / "table.urdf").resolve())
    # another folder: the model by its absolute path; pybullet's as pybullet_data:
    record = tmp_path / "run" / "replan-1"
    back = scene_round_trip(scene, record)
    assert_same(back, scene)
    assert back.obstacles[0].urdf == table
    text = (record / "scene.xml").read_text()
    assert f'urdf="{table}"' in text
    assert 'urdf="pybullet_data:franka_panda/panda.urdf"' in text
    # a record in a folder above the model: relative to it
    assert model_path_text(table, tmp_path) == "user/models/table.urdf"
    back = scene_round_trip(scene, source / "again")
    assert back.obstacles[0].urdf == table
    assert model_path_text(table, source) == "models/table.urdf"


# --------------------------------------------------------------------------- planning


def test_written_record_loads_and_plans(tmp_path: Path) -> None:
    # tower: scene.xml and tamp.xml written from the loaded problem (domain and problem by
    # absolute path) load into an equal problem, which plans
    original = load_tamp_problem(str(EXAMPLES["tower"]))
    record = tmp_path / "record"
    record.mkdir()
    (record / "scene.xml").write_text(scene_xml(original.scene, relative_to=record))
    (record / "tamp.xml").write_text(config_xml(
        original.config, domain=original.task.domain_file.resolve(),
        problem=original.task.problem_file.resolve(), scene=record / "scene.xml",
        relative_to=record))
    problem = load_tamp_problem(str(record / "tamp.xml"))
    assert_same(problem.scene, original.scene)
    assert_same(problem.config, original.config)
    assert problem.task == original.task
    solution = solve_tamp(problem)
    reference = solve_tamp(original)
    assert solution.plan == reference.plan and len(solution.plan) > 0


TCP_SCENE = """<scene name="tcp">
  <robot name="iiwa" urdf="pybullet_data:kuka_iiwa/model.urdf" end_effector="lbr_iiwa_link_7"
         tcp="{tcp}">
    <joints names="lbr_iiwa_joint_1 lbr_iiwa_joint_2"/>
  </robot>
  <object label="cube" xyz="0.5 0 0.645"><box size="0.04 0.04 0.04"/>{grasps}</object>
  <object label="plain" xyz="0.5 0.2 0.645"><box size="0.04 0.05 0.06"/></object>
</scene>
"""


@pytest.mark.parametrize("tcp", ["0 0.022 0.27", "0.01 0.02 0.16 0.1 0.2 0.3 0.9"])
def test_grasps_of_a_tool_centre_point(tcp: str, tmp_path: Path) -> None:
    # the reader turns tool-centre grasps into end-effector ones (grasp @ tcp^-1): the
    # writer looks for the tool-centre grasp that gives the same value back. Default
    # grasps are left out (computed again); explicit ones come back exactly but for a
    # few per cent that no nearby float gives (then within a few units in the last place)
    rng = random.Random(7)
    grasps = "".join(
        f'<grasp name="g{i}" xyz="{rng.uniform(-0.1, 0.1)} 0.0 {rng.uniform(0, 0.1)}" '
        f'quat="{rng.uniform(-1, 1)} {rng.uniform(-1, 1)} {rng.uniform(-1, 1)} 0.5"/>'
        for i in range(40))
    scene = parse_scene(TCP_SCENE.format(tcp=tcp, grasps=grasps))
    back = scene_round_trip(scene, tmp_path)
    assert "<grasp" not in (tmp_path / "scene.xml").read_text().split('label="plain"')[1]
    assert back.object("plain").grasps == scene.object("plain").grasps
    exact = 0
    for a, b in zip(back.object("cube").grasps, scene.object("cube").grasps, strict=True):
        assert a.name == b.name
        assert a.pose.translation_distance(b.pose) < 1e-15
        assert a.pose.angle_distance(b.pose) < 1e-7  # acos near 1: ulps show as 1e-8
        exact += a == b
    assert exact >= 36


# ---------------------------------------------------------------- tampbt plan -o: OUT/record
@pytest.mark.parametrize("example", ["bar-configured", "tower"])
def test_plan_writes_a_record_that_reads_back_the_same(example: str, tmp_path: Path) -> None:
    from conftest import run_cli
    from tampbt.scenarios import resolve_config
    from tampbt.task import load_task

    out = tmp_path / "out"
    planned = run_cli("plan", example, "-o", str(out), "--no-pictures")
    assert planned.returncode == 0, planned.stderr
    record = out / "record"
    assert sorted(p.name for p in record.iterdir()) == sorted(
        ["domain.pddl", "problem.pddl", "scene.xml", "tamp.xml"])
    original = load_tamp_problem(resolve_config(example))
    again = load_tamp_problem(str(record / "tamp.xml"))
    # the same task (what the planners read), scene and configuration
    task = load_task(record / "domain.pddl", record / "problem.pddl")
    assert task.planner_domain_text == original.task.planner_domain_text
    # the problem as problem_text writes it (objects grouped by type): the same values
    assert task.objects == original.task.objects and task.init == original.task.init
    assert task.goal == original.task.goal
    assert again.task.init == original.task.init and again.task.goal == original.task.goal
    assert_same(again.scene, original.scene)
    assert_same(again.config, original.config)
    # and it plans on its own to the same solution
    replanned = run_cli("plan", str(record / "tamp.xml"), "-o", str(tmp_path / "again"),
                        "--no-pictures")
    assert replanned.returncode == 0, replanned.stderr
    first = TampSolution.from_json((out / "solution.json").read_text())
    second = TampSolution.from_json((tmp_path / "again" / "solution.json").read_text())
    assert second.plan == first.plan
    assert [s.motions for s in second.steps] == [s.motions for s in first.steps]
