"""Kautham and ktmpb file formats: control sets (.cntr), problem files, ktmpb tampconfigs,
and the control -> configuration mapping checked against the configurations ktmpb recorded
in its taskfiles (../shared/fixtures/kautham; those tests skip when it is absent)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import (
    BASE_DOFS,
    BaseFrame,
    Control,
    ControlSet,
    DofValue,
    configuration,
    format_control_set,
    kuffner_quaternion,
    read_control_set,
)
from tampbt.kautham.dofs import JointDof, RobotDofs, read_robot_dofs
from tampbt.kautham.load import Loaded, load
from tampbt.kautham.problem import read_problem
from tampbt.kautham.resolve import Resolver
from tampbt.kautham.tampconfig import pose_defects, read_tampconfig

KAUTHAM = Path(__file__).resolve().parents[1].parent / "shared" / "fixtures" / "kautham"
IOC = KAUTHAM / "iocroblab-kautham"
IOC_OLD = KAUTHAM / "iocroblab-kautham@481cf1c5"
KTMPB = KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
ROOMS = KTMPB / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2"
ROOMS_PROBLEM = IOC / "demos/OMPL_geo_demos/Table_Rooms_R2/OMPL_RRTconnect_table_rooms_R2_ab.xml"
KITCHEN = KTMPB / "demos" / "OMPL_geo_demos" / "Tiago-kitchen"
WAREHOUSE = IOC / "demos" / "OMPL_geo_demos" / "Tiago_warehouse"

fixtures = pytest.mark.skipif(not KAUTHAM.is_dir(), reason="../shared/fixtures/kautham absent")


# ------------------------------------------------------------------ the mapping, no files

def test_kuffner_quaternion_is_kauthams() -> None:
    # X3 turns about z by pi * X3 (Kautham's SE3Conf), X1 = 0 keeps the axis on z.
    q = kuffner_quaternion(0.0, 0.0, 0.25)
    assert q == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    assert kuffner_quaternion(0.0, 0.5, 1.0) == pytest.approx((0.0, 0.0, 0.0, -1.0))
    assert kuffner_quaternion(1.0, 0.25, 0.0) == pytest.approx((1.0, 0.0, 0.0, 0.0))


def _two_dof_robot() -> RobotDofs:
    return RobotDofs("r", Path("r.urdf"), "base", (
        JointDof("a", "ja", "revolute", -1.0, 1.0, 1),
        JointDof("b", "jb", "prismatic", 0.0, 0.04, 2),
        JointDof("c", "jc", "fixed", 0.0, 0.0, 3),
    ))


def test_coupled_control_offsets_and_clipping() -> None:
    # One control driving two DOFs (a gripper), an eigValue, DOFs without an offset at 0.5.
    cs = ControlSet(Path("c.cntr"), (DofValue("r", "X", 0.25, 1),), (
        Control("both", 2.0, (DofValue("r", "a", 1.0, 2), DofValue("r", "b", 0.5, 3)), 2),
    ))
    base = BaseFrame(((0.0, 10.0), None, None))
    conf = configuration(cs, [0.6], _two_dof_robot(), base)
    assert conf.joints == pytest.approx((-1.0 + 0.7 * 2.0, 0.6 * 0.04, 0.0))
    assert conf.base.position == pytest.approx((2.5, 0.0, 0.0))
    # Clipped to the limits: a control of 1 pushes a to 0.5 + 2 * 0.5 = 1.5 -> 1.
    assert configuration(cs, [1.0], _two_dof_robot(), base).joints[0] == pytest.approx(1.0)
    # X1, X2, X3 unlisted default to 0.5 too (Kautham): not the identity rotation.
    half = math.sqrt(0.5)
    assert conf.base.quaternion == pytest.approx((0.0, -half, half, 0.0), abs=1e-12)


def test_home_frame_limits_and_fixed_axis() -> None:
    # Kautham takes the world limits into the Home frame; equal ends -> the axis stays at
    # Home (the Table_Rooms boxes: Z limits 50..50 and Home z 40 -> z 40).
    home = Pose.of((1.0, 2.0, 40.0), (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))
    frame = BaseFrame(((-10.0, 10.0), (-5.0, 5.0), (50.0, 50.0)), home)
    pose = frame.pose([0.5, 0.5, 0.9, 0.0, 0.0, 0.0])
    centre = home.transform_point(home.inverse().transform_point((0.0, 0.0, 50.0)))
    assert pose.position[2] == pytest.approx(40.0)
    assert pose.position[:2] == pytest.approx((centre[0], centre[1]))
    assert Pose.of((0, 0, 0), pose.quaternion).angle_distance(home) == pytest.approx(0, abs=1e-9)


names = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_0123456789", min_size=1, max_size=12)
finite = st.floats(min_value=-5, max_value=5, allow_nan=False, allow_infinity=False)


@st.composite
def control_sets(draw: st.DrawFn) -> ControlSet:
    robot = draw(names)
    dofs = st.sampled_from([*BASE_DOFS, "a", "b", "c"])
    offsets = tuple(DofValue(robot, d, draw(finite), 0) for d in draw(st.lists(dofs, max_size=6)))
    controls = tuple(
        Control(draw(names), draw(finite), tuple(
            DofValue(robot, d, draw(finite), 0) for d in draw(st.lists(dofs, min_size=1,
                                                                       max_size=3))), 0)
        for _ in range(draw(st.integers(0, 4))))
    return ControlSet(Path("x.cntr"), offsets, controls)


def _strip_lines(cs: ControlSet) -> ControlSet:
    return ControlSet(Path("x.cntr"),
                      tuple(DofValue(d.robot, d.dof, d.value, 0) for d in cs.offsets),
                      tuple(Control(c.name, c.eig_value,
                                    tuple(DofValue(d.robot, d.dof, d.value, 0) for d in c.dofs),
                                    0) for c in cs.controls))


@settings(max_examples=60, deadline=None)
@given(control_sets())
def test_cntr_round_trip(tmp_path_factory: pytest.TempPathFactory, cs: ControlSet) -> None:
    path = tmp_path_factory.mktemp("cntr") / "x.cntr"
    path.write_text(format_control_set(cs))
    back = read_control_set(path)
    assert _strip_lines(back) == _strip_lines(cs)


@settings(max_examples=80, deadline=None)
@given(control_sets(), st.lists(st.floats(-2, 3), min_size=4, max_size=4),
       st.tuples(st.floats(-100, 100), st.floats(0.1, 50)))
def test_mapping_stays_in_bounds(cs: ControlSet, values: list[float],
                                 limits: tuple[float, float]) -> None:
    robot = RobotDofs(cs.robots()[0] if cs.robots() else "r", Path("r.urdf"), "base", (
        JointDof("a", "ja", "revolute", -1.0, 1.0, 1),
        JointDof("b", "jb", "prismatic", 0.0, 0.04, 2),
        JointDof("c", "jc", "fixed", 0.0, 0.0, 3)))
    low, width = limits
    frame = BaseFrame(((low, low + width), (low, low + width), (1.0, 1.0)))
    conf = configuration(cs, values[:len(cs.controls)], robot, frame)
    assert -1.0 <= conf.joints[0] <= 1.0 and 0.0 <= conf.joints[1] <= 0.04
    assert conf.joints[2] == 0.0
    if not cs.moves_base(robot.name):
        # no base DOF named: Kautham's se3Enabled is off, the base stays at Home
        assert conf.base.position == (0.0, 0.0, 0.0)
    for axis in range(2 if cs.moves_base(robot.name) else 0):
        assert low - 1e-9 <= conf.base.position[axis] <= low + width + 1e-9
    assert conf.base.position[2] == 0.0  # no Home: a fixed axis stays at Home's 0
    assert sum(q * q for q in conf.base.quaternion) == pytest.approx(1.0)


# ------------------------------------------------------------------ reference taskfiles

def _recorded(value: float) -> float:
    """How ktmpb wrote a value into a taskfile: 6 significant digits, as a float32."""
    return float(np.float32(float(f"{value:.6g}")))


def _blocks(taskfile: Path) -> list[tuple[str, list[list[float]]]]:
    root = ET.parse(taskfile).getroot()
    return [(b.tag, [[float(v) for v in c.text.split()] for c in b.findall("Conf")])
            for b in root if b.tag in ("Transit", "Transfer")]


def _entry_conf(loaded: Loaded, kind: str, args: str, which: str) -> list[float]:
    found = loaded.config.entry(kind, tuple(args.split()))
    assert found is not None, (kind, args)
    entry, _ = found
    assert entry.cont is not None
    values = {"region": entry.region_controls, "init": entry.init_controls,
              "goal": entry.goal_controls}.get(which)
    if which == "grasp":
        values = entry.grasps[0].values
    assert values is not None
    return list(loaded.conf(entry.cont, values, entry.line, which).row())


def _assert_recorded(conf: list[float], recorded: list[float]) -> None:
    assert len(conf) == len(recorded)
    worst = max(abs(_recorded(a) - b) for a, b in zip(conf, recorded, strict=True))
    assert worst <= 1e-6, (worst, conf, recorded)


# Which Conf of which block is which entry's configuration (from the reference .ff plans:
# a Transit/Transfer holds one or more planned queries end to end).
ROOMS_CASES = {
    "a": [(0, 0, "move", "rob room1 room2", "init"), (0, -1, "move", "rob room1 room2", "goal"),
          (1, 0, "pick", "rob obja room2", "region"), (1, -1, "pick", "rob obja room2", "grasp"),
          (2, 0, "pick", "rob obja room2", "grasp"), (2, -1, "place", "rob obja room1", "grasp")],
    "a2": [(0, 0, "move", "rob room1 room2", "init"), (1, -1, "pick", "rob obja room2", "grasp"),
           (2, -1, "place", "rob obja room1", "grasp"),
           (3, -1, "place", "rob obja room1", "region")],
    "b": [(0, -1, "move", "rob room1 room2", "goal"), (1, 0, "pick", "rob objb room2", "region"),
          (1, -1, "pick", "rob objb room2", "grasp"), (2, -1, "place", "rob objb room1", "grasp"),
          (3, 0, "place", "rob objb room1", "grasp"),
          (3, -1, "place", "rob objb room1", "region")],
    "ba": [(1, -1, "pick", "rob objb room2", "grasp"), (2, 0, "pick", "rob objb room2", "grasp"),
           (2, -1, "place", "rob objb room1", "grasp"),
           (3, 0, "place", "rob objb room1", "grasp"), (4, -1, "move", "rob room1 room2", "goal"),
           (5, -1, "pick", "rob obja room2", "grasp"), (6, -1, "place", "rob obja room1", "grasp"),
           (7, -1, "place", "rob obja room1", "region")],
}


@fixtures
@pytest.mark.parametrize("name", sorted(ROOMS_CASES))
def test_table_rooms_taskfiles_reproduced(name: str) -> None:
    # The _a/_a2/_b/_ba problem files are not public: the _ab one has the same robot.
    loaded = load(ROOMS / f"tampconfig_{name}.xml", ROOMS_PROBLEM,
                  search=[IOC / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2"])
    blocks = _blocks(ROOMS / f"taskfile_tampconfig_{name}.xml")
    for block, index, kind, args, which in ROOMS_CASES[name]:
        _assert_recorded(_entry_conf(loaded, kind, args, which), blocks[block][1][index])
    # Every block starts where an entry's controls put the table (no free-floating start).
    for _tag, confs in blocks:
        assert confs[0][2] == 50.0 and confs[0][5:7] == pytest.approx([0.707107] * 2, abs=1e-6)


@fixtures
def test_tiago_kitchen_taskfile_reproduced() -> None:
    loaded = load(KITCHEN / "tampconfig_no_pose_right.xml")
    blocks = _blocks(KITCHEN / "taskfile_tampconfig_no_pose_right.xml")
    assert [len(c) for _, c in blocks] == [30, 152, 76]
    assert len(blocks[0][1][0]) == 7 + len(loaded.robot.joints) == 24
    pick, move, place = ("pick", "tiago redcan countera"), ("move", "tiago countera counterb"), \
        ("place", "tiago redcan counterb")
    cases = [(0, 0, *pick, "region"), (0, -1, *pick, "grasp"),
             (1, 0, *pick, "grasp"), (1, 29, *pick, "region"),
             # The Move's control file moves every DOF it does not control to its offsets:
             # the recorded path jumps there (head up, arm folded) at Conf 30.
             (1, 30, *move, "init"), (1, 77, *move, "goal"),
             (1, 78, *place, "region"), (2, 0, *place, "grasp"), (2, -1, *place, "region")]
    for block, index, kind, args, which in cases:
        _assert_recorded(_entry_conf(loaded, kind, args, which), blocks[block][1][index])
    # Conf 151 (the Transfer's end) is 0.08 off the place grasp: the planner stopped near
    # the goal; the next Transit starts at the exact grasp configuration again.
    end = _entry_conf(loaded, *place, "grasp")
    assert max(abs(a - b) for a, b in zip(end, blocks[1][1][-1], strict=True)) > 0.01


@fixtures
def test_tiago_warehouse_taskfile_starts_reproduced() -> None:
    loaded = load(WAREHOUSE / "tampconfig_warehouse_can.xml")
    blocks = _blocks(WAREHOUSE / "taskfile_tampconfig_warehouse_can.xml")
    cases = [(0, "move", "tiago countera counterb", "init"),
             (1, "pick", "tiago redcan counterb", "region"),
             (2, "move", "tiago counterb counterc", "init")]
    for block, kind, args, which in cases:
        _assert_recorded(_entry_conf(loaded, kind, args, which), blocks[block][1][0])


# ------------------------------------------------------------------ the formats, real files

@fixtures
def test_both_query_formats_read_the_same() -> None:
    new = read_problem(ROOMS_PROBLEM)
    old = read_problem(IOC_OLD / "demos/OMPL_geo_demos/Table_Rooms_R2/"
                       "OMPL_RRTconnect_table_rooms_R2_ab.xml")
    robot_cs = read_control_set(ROOMS_PROBLEM.parent / "controls" / "table_R2.cntr")
    boxes = read_control_set(ROOMS_PROBLEM.parent / "controls" / "boxes.cntr")
    for problem in (new, old):
        query = problem.queries[0]
        assert query.robot_values(robot_cs.names, "init", problem.file) == (0.6, 0.1)
        assert query.robot_values(robot_cs.names, "goal", problem.file) == (0.85, 0.85)
        assert query.obstacle_values(boxes.names, problem.file) == (0.5, 0.7, 0.8, 0.8) \
            if problem is new else (0.6, 0.6, 0.8, 0.8)
        assert problem.planner is not None and problem.planner.name == "omplRRTConnect"
        assert problem.planner.parameter("Range") is not None
        assert problem.obstacles[0].model == "obstacles/2D-environments/rooms2.urdf"
        assert problem.robots[0].limits[2].min == problem.robots[0].limits[2].max == 50.0


@fixtures
def test_tampconfig_roles_by_attribute_name_and_reverse_move() -> None:
    cfg = read_tampconfig(WAREHOUSE / "tampconfig_tiago_warehouse_counterABC.xml")
    # <Pick object= region= robot=>: attribute order differs, roles do not.
    pick = cfg.entry("pick", ("tiago", "pawnw1", "countera"))
    assert pick is not None and pick[0].obj == "pawnW1" and len(pick[0].grasp_transforms) == 3
    ab = read_tampconfig(ROOMS / "tampconfig_ab.xml")
    forward = ab.entry("move", ("rob", "room1", "room2"))
    backward = ab.entry("move", ("ROB", "ROOM2", "ROOM1"))
    assert forward is not None and backward is not None
    assert forward[0] is backward[0] and not forward[1] and backward[1]
    assert ab.entry("pick", ("rob", "obja", "room1")) is None
    assert [o.kthname for o in ab.objects] == ["bigbox", "smallbox"]
    assert ab.robots[0].controls == (0.9, 0.1)
    assert ab.files.kautham.name == "OMPL_RRTconnect_table_rooms_R2_ab.xml"


def test_defects_reported_with_lines(tmp_path: Path) -> None:
    path = tmp_path / "tampconfig.xml"
    path.write_text("""<Config>
  <Problemfiles><pddldomain name="d"/><pddlproblem name="p"/><kautham name="k"/></Problemfiles>
  <States><Initial>
    <Object name="CAN" kthname="can">1 0 0.9 1 0 0 0</Object>
    <Object name="CAN2" kthname="can">2 0 0.9 1 0 0 0</Object>
    <Robot name="R" controlfile="c.cntr">0.5</Robot>
  </Initial></States>
  <Actions>
    <Pick region="A" robot="R" object="CAN"><Pose>1.5 0 0.9 0 0 0 1</Pose></Pick>
    <Pick robot="R" object="CAN" region="A"><Cont>c.cntr</Cont></Pick>
  </Actions>
</Config>
""")
    cfg = read_tampconfig(path)
    messages = [(d.line, d.message) for d in cfg.defects]
    assert messages[0][0] == 5 and "kthname='can' is listed twice (first at line 4)" in \
        messages[0][1]
    assert messages[1][0] == 10 and "configured twice (first at line 9)" in messages[1][1]
    (copied,) = pose_defects(cfg, {"can": "a"})
    assert copied.line == 9 and "0.5 from where <Initial> (line 4) puts CAN" in copied.message
    assert pose_defects(cfg, {"can": "b"}) == []


@fixtures
def test_tiago_dofs_from_the_urdf() -> None:
    robot = read_robot_dofs(KTMPB / "demos/models/robots/tiago/tiago_right_try.urdf")
    assert robot.name == "tiago" and robot.base_link == "base_link"
    assert robot.dof_names[:4] == ("wheel_right_link", "wheel_left_link", "torso_fixed_link",
                                   "torso_lift_link")
    arm1 = robot.joints[robot.index("arm_1_link") or 0]
    # The soft limits of <safety_controller> win over <limit>, as in Kautham.
    assert (arm1.lower, arm1.upper) == pytest.approx((0.07, 2.678893571891069))
    assert not robot.joints[0].movable


# ------------------------------------------------------------------ errors

@fixtures
def test_truncated_control_file(tmp_path: Path) -> None:
    text = (ROOMS_PROBLEM.parent / "controls" / "table_R2.cntr").read_text()
    bad = tmp_path / "table_R2.cntr"
    bad.write_text(text[: len(text) // 2])
    with pytest.raises(InputError) as info:
        read_control_set(bad)
    assert info.value.file == str(bad) and info.value.line is not None
    assert "malformed XML" in info.value.message


def test_empty_control_file(tmp_path: Path) -> None:
    bad = tmp_path / "empty.cntr"
    bad.write_text("")
    with pytest.raises(InputError, match="empty Kautham control file"):
        read_control_set(bad)


@fixtures
def test_missing_control_file_names_file_and_referrer(tmp_path: Path) -> None:
    config = tmp_path / "tampconfig.xml"
    config.write_text((ROOMS / "tampconfig_ab.xml").read_text().replace(
        "controls/table_R2.cntr</Cont>", "controls/nowhere.cntr</Cont>", 1))
    loaded = load(config, ROOMS_PROBLEM)
    entry = loaded.config.actions[0]
    assert entry.cont is not None
    with pytest.raises(InputError) as info:
        loaded.conf(entry.cont, entry.region_controls or (), entry.line, "region")
    error = info.value
    assert "'controls/nowhere.cntr' not found" in error.message
    assert error.file == str(config) and error.line == entry.cont.line
    assert "--search" in (error.hint or "")


@fixtures
def test_missing_problem_file_found_through_search(tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        load(ROOMS / "tampconfig_ab.xml")
    assert "Kautham problem file 'OMPL_RRTconnect_table_rooms_R2_ab.xml' not found" in \
        info.value.message
    assert info.value.line == 6  # <kautham name=...>
    # With the Kautham root as a search folder, <directory> leads to the problem.
    loaded = load(ROOMS / "tampconfig_ab.xml", search=[IOC])
    assert loaded.problem.file == ROOMS_PROBLEM and loaded.robot.name == "table"


def test_unknown_dof_name(tmp_path: Path) -> None:
    path = tmp_path / "c.cntr"
    path.write_text('<?xml version="1"?>\n<ControlSet>\n<Offset>\n'
                    '  <DOF name="r/a" value="0.5"/>\n</Offset>\n<Control name="k">\n'
                    '  <DOF name="r/elbow" value="1"/>\n</Control>\n</ControlSet>\n')
    cs = read_control_set(path)
    with pytest.raises(InputError) as info:
        cs.check({"r": _two_dof_robot()})
    assert info.value.line == 7 and "unknown DOF name 'r/elbow'" in info.value.message
    assert "a, b, c" in (info.value.hint or "")
    with pytest.raises(InputError, match="no robot or obstacle named 'r'"):
        cs.check({"q2": _two_dof_robot()})


def test_bad_dof_name_and_value(tmp_path: Path) -> None:
    path = tmp_path / "c.cntr"
    path.write_text('<ControlSet><Offset>\n<DOF name="noslash" value="1"/></Offset></ControlSet>')
    with pytest.raises(InputError, match="must be ROBOT/DOF") as info:
        read_control_set(path)
    assert info.value.line == 2
    path.write_text('<ControlSet><Offset>\n<DOF name="r/X" value="half"/></Offset></ControlSet>')
    with pytest.raises(InputError, match="must be a number"):
        read_control_set(path)


def test_resolver_lists_where_it_looked(tmp_path: Path) -> None:
    referrer = tmp_path / "a" / "problem.xml"
    resolver = Resolver((tmp_path / "s",), "/demos/x/")
    candidates = resolver.candidates("m.urdf", referrer, models=True)
    assert candidates[0] == tmp_path / "a" / "m.urdf"
    assert tmp_path / "models" / "m.urdf" in candidates
    assert tmp_path / "s" / "demos" / "x" / "m.urdf" in candidates
    assert tmp_path / "s" / "demos" / "models" / "m.urdf" in candidates
