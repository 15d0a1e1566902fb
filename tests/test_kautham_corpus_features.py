"""The parts of the Kautham and ktmpb formats that the three fixtures do not use, on small
files of our own: fixed-base arms, the robot as the PDDL object the entries name, grippers
with mimic joints, problems with several robots (docs/kautham.md)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene_reader import read_scene
from tampbt.kautham.controls import BaseFrame, configuration, read_control_set
from tampbt.kautham.dofs import read_robot_dofs
from tampbt.kautham.importer import import_kautham, import_kautham_problem

HALF_TURN_Z = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))  # a quarter turn about z


def _arm_urdf(name: str) -> str:
    """A two-joint arm with a hand whose two fingers are a linkage: the left finger's joint
    drives, the right one mimics it. Both swing inwards as their joint grows, so the
    hand is open at the lower limit (0) and closed at the upper one (as a Robotiq's)."""
    def box(size: str, xyz: str = "0 0 0") -> str:
        return (f'<visual><origin xyz="{xyz}"/><geometry><box size="{size}"/></geometry>'
                f'</visual><collision><origin xyz="{xyz}"/><geometry><box size="{size}"/>'
                '</geometry></collision>')
    inertial = ('<inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" '
                'iyy="0.001" iyz="0" izz="0.001"/></inertial>')
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base_link">{inertial}{box("0.1 0.1 0.05", "0 0 0.025")}</link>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="link1">{inertial}{box("0.04 0.04 0.3", "0 0 0.15")}</link>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <link name="link2">{inertial}{box("0.04 0.04 0.3", "0 0 0.15")}</link>
  <joint name="hand_joint" type="fixed"><parent link="link2"/><child link="hand"/>
    <origin xyz="0 0 0.3"/></joint>
  <link name="hand">{inertial}{box("0.02 0.1 0.02")}</link>
  <joint name="finger_left_joint" type="revolute"><parent link="hand"/><child link="finger_left"/>
    <origin xyz="0 0.03 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="5" velocity="1"/></joint>
  <link name="finger_left">{inertial}{box("0.01 0.01 0.05", "0 0 0.025")}</link>
  <joint name="finger_right_joint" type="revolute"><parent link="hand"/><child link="finger_right"/>
    <origin xyz="0 -0.03 0"/><axis xyz="-1 0 0"/><limit lower="0" upper="0.8" effort="5" velocity="1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/></joint>
  <link name="finger_right">{inertial}{box("0.01 0.01 0.05", "0 0 0.025")}</link>
</robot>
"""


BOX_URDF = """<?xml version="1.0"?>
<robot name="{name}"><link name="base">
  <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  <visual><geometry><box size="{size}"/></geometry></visual>
  <collision><geometry><box size="{size}"/></geometry></collision></link></robot>
"""

ARM_CONTROLS = """<?xml version="1.0"?>
<ControlSet>
  <Offset/>
  <Control name="j1" eigValue="1"><DOF name="{robot}/link1" value="1"/></Control>
  <Control name="j2" eigValue="1"><DOF name="{robot}/link2" value="1"/></Control>
  <Control name="grip" eigValue="1">
    <DOF name="{robot}/finger_left" value="1"/><DOF name="{robot}/finger_right" value="1"/>
  </Control>
</ControlSet>
"""


def _world(tmp: Path, *, two_robots: bool = False) -> Path:
    """A Kautham problem: the arm fixed at a Home turned a quarter about z (its control
    file names no base DOF), a table and a box; with ``two_robots`` a second arm on a
    mobile base (X, Y controlled) across the table. Returns the problem file."""
    (tmp / "arm.urdf").write_text(_arm_urdf("arm"))
    (tmp / "table.urdf").write_text(BOX_URDF.format(name="table", size="0.6 0.6 0.04"))
    (tmp / "box.urdf").write_text(BOX_URDF.format(name="box", size="0.04 0.04 0.04"))
    controls = ARM_CONTROLS.format(robot="arm")
    second = ""
    if two_robots:
        (tmp / "arm2.urdf").write_text(_arm_urdf("arm2"))
        controls = controls.replace("</ControlSet>", """
  <Control name="base_x" eigValue="1"><DOF name="arm2/X" value="1"/></Control>
  <Control name="base_y" eigValue="1"><DOF name="arm2/Y" value="1"/></Control>
  <Control name="arm2_j1" eigValue="1"><DOF name="arm2/link1" value="1"/></Control>
</ControlSet>""")
        second = """
  <Robot robot="arm2.urdf" scale="1">
    <Limits name="X" min="-1" max="1"/><Limits name="Y" min="-1" max="1"/>
    <Limits name="Z" min="0" max="0"/>
    <Home X="0" Y="0" Z="0" WX="0" WY="0" WZ="1" TH="0"/>
  </Robot>"""
    (tmp / "arm.cntr").write_text(controls)
    query = "0.5 0.5 0" + (" 0.9 0.5 0.5" if two_robots else "")
    problem = tmp / "problem.xml"
    problem.write_text(f"""<?xml version="1.0"?>
<Problem name="small">
  <Robot robot="arm.urdf" scale="1">
    <Home X="-0.35" Y="0" Z="0" WX="0" WY="0" WZ="1" TH="1.5707963268"/>
  </Robot>{second}
  <Obstacle obstacle="table.urdf" scale="1"><Home X="0.1" Y="0" Z="0.02" WX="0" WY="0" WZ="1" TH="0"/></Obstacle>
  <Obstacle obstacle="box.urdf" scale="1"><Home X="0.1" Y="0" Z="0.06" WX="0" WY="0" WZ="1" TH="0"/></Obstacle>
  <Controls robot="arm.cntr"/>
  <Planner><Parameters><Name>omplRRTConnect</Name>
    <Parameter name="_Max Planning Time">5</Parameter></Parameters>
    <Queries><Query><Init>{query}</Init><Goal>{query}</Goal></Query></Queries>
  </Planner>
</Problem>
""")
    return problem


PDDL_DOMAIN = """(define (domain arm)
  (:requirements :typing)
  (:types robot obstacle location)
  (:predicates (handEmpty) (holding ?r - robot ?o - obstacle) (in ?o - obstacle ?l - location))
  (:action pick :parameters (?r - robot ?o - obstacle ?l - location)
    :precondition (and (handEmpty) (in ?o ?l))
    :effect (and (holding ?r ?o) (not (handEmpty)) (not (in ?o ?l))))
  (:action place :parameters (?r - robot ?o - obstacle ?l - location)
    :precondition (holding ?r ?o)
    :effect (and (handEmpty) (in ?o ?l) (not (holding ?r ?o)))))
"""


def _tampconfig(tmp: Path, *, entry_robot: str = "ARM", rob: int = 0,
                pddl_robot: str = "arm", extra: str = "", domain: str = PDDL_DOMAIN,
                goal: str = "(in box b)") -> Path:
    """A ktmpb configuration over :func:`_world`: pick the box by IK (a top grasp) and
    place it in a pose region. ``<Initial><Robot name=>`` is ``KAUTHAM_ARM``, not the PDDL
    object: the entries' ``robot=`` says which PDDL object the robot is."""
    _world(tmp)
    (tmp / "domain.pddl").write_text(domain)
    (tmp / "problem.pddl").write_text(
        f"(define (problem p) (:domain arm) (:objects {pddl_robot} - robot box - obstacle "
        f"a b - location) (:init (handEmpty) (in box a) {'(armat arm work)' if 'armat' in domain else ''})"
        f" (:goal {goal}))")
    config = tmp / "tampconfig.xml"
    config.write_text(f"""<?xml version="1.0"?>
<Config>
  <Problemfiles>
    <pddldomain name="domain.pddl"/><pddlproblem name="problem.pddl"/>
    <kautham name="problem.xml"/>
  </Problemfiles>
  <States><Initial>
    <Object name="BOX" kthname="box">0.1 0 0.06 0 0 1 0</Object>
    <Robot name="KAUTHAM_ARM" controlfile="arm.cntr">0.5 0.5 0</Robot>
  </Initial></States>
  <Actions>
    <Pick robot="{entry_robot}" object="BOX" region="A">
      <Rob>{rob}</Rob><Obj>box</Obj><Link>3</Link><Cont>arm.cntr</Cont>
      <Grasptransf grasp="top">0 0 0.04 1 0 0 0</Grasptransf>
    </Pick>
    <Place robot="{entry_robot}" object="BOX" region="B">
      <Rob>{rob}</Rob><Obj>box</Obj><Cont>arm.cntr</Cont>
      <Poseregion>0.15 0.2 0.1 0.15 0.06 0 0 1 0</Poseregion>
    </Place>{extra}
  </Actions>
</Config>
""")
    return config


def _line_of(path: Path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def test_a_control_file_without_base_dofs_leaves_the_base_at_home(tmp_path: Path) -> None:
    problem = _world(tmp_path)
    cs = read_control_set(tmp_path / "arm.cntr")
    robot = read_robot_dofs(tmp_path / "arm.urdf")
    assert not cs.moves_base("arm")
    home = BaseFrame(home=Pose.of((-0.35, 0.0, 0.0), HALF_TURN_Z))
    conf = configuration(cs, [0.5, 0.5, 0.0], robot, home, "arm")
    # Kautham's defaults (offset 0.5) would turn it; without se3Enabled it stays at Home
    assert conf.base.position == pytest.approx((-0.35, 0.0, 0.0))
    assert conf.base.quaternion == pytest.approx(HALF_TURN_Z)
    assert problem.is_file()


def test_fixed_arm_problem_scene(tmp_path: Path) -> None:
    scene_file = import_kautham_problem(_world(tmp_path), tmp_path / "out")
    scene = read_scene(scene_file)
    arm = scene.robot
    assert arm.mobile_base is None  # bolted where its Home says
    assert arm.base.position == pytest.approx((-0.35, 0.0, 0.0), abs=1e-6)
    assert arm.base.quaternion == pytest.approx(HALF_TURN_Z, abs=1e-6)
    assert arm.joints == ("j1", "j2", "finger_left_joint", "finger_right_joint")


def test_every_robot_of_a_problem_is_in_its_scene(tmp_path: Path) -> None:
    scene = read_scene(import_kautham_problem(_world(tmp_path, two_robots=True),
                                              tmp_path / "out"))
    assert [r.name for r in scene.robots] == ["arm", "arm2"]
    first, second = scene.robots
    assert first.mobile_base is None
    assert second.mobile_base is not None  # its control file moves X and Y
    # X at 0.9 of [-1, 1], Y at the middle; its first joint at 0.5 of [-3, 3]
    assert second.mobile_base.home[:2] == pytest.approx((0.8, 0.0), abs=1e-6)
    assert second.home[0] == pytest.approx(0.0, abs=1e-6)


def test_fixed_arm_tampconfig_imports(tmp_path: Path) -> None:
    result = import_kautham(_tampconfig(tmp_path), tmp_path / "out")
    scene = read_scene(result.scene)
    arm = scene.robot
    assert arm.mobile_base is None
    assert arm.base.position == pytest.approx((-0.35, 0.0, 0.0), abs=1e-6)
    assert arm.joints == ("j1", "j2")
    # the right finger mimics the left: only the leader is a gripper joint, open where
    # the fingers are spread wider (its lower limit), closed at the upper one
    assert arm.gripper is not None
    assert arm.gripper.joints == ("finger_left_joint",)
    assert arm.gripper.open == pytest.approx((0.0,))
    assert arm.gripper.closed == pytest.approx((0.8,))
    tamp = result.tamp.read_text()
    # the robot is the PDDL object the entries name, not <Initial><Robot name=>
    assert '<robot pddl="arm" scene="arm"/>' in tamp


def test_an_entry_robot_the_pddl_lacks(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path, entry_robot="UR3")
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "out")
    text = str(err.value)
    assert "robot 'ur3' is not a robot of the PDDL problem (its robots: arm)" in text
    assert err.value.file == str(config) and err.value.line == _line_of(config, "<Pick")
    assert not (tmp_path / "out").exists()


def test_a_rob_index_the_problem_lacks(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path, rob=1)
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "new" / "deeper" / "out")
    # a failed import leaves nothing, not even the folders above the output it made
    assert not (tmp_path / "new").exists()
    assert "<Rob> 1: the Kautham problem problem.xml has 1 robot(s): 0 = arm" in str(err.value)
    assert err.value.line == _line_of(config, "<Pick")


RETRACT_DOMAIN = PDDL_DOMAIN.replace("(:types robot obstacle location)", """(:types robot obstacle location armpose)
  (:constants work rest - armpose)""").replace(
    "(in ?o - obstacle ?l - location))", "(in ?o - obstacle ?l - location) (armat ?r - robot ?p - armpose))"
).rstrip()[:-1] + """
  (:action retractarm :parameters (?r - robot ?from - armpose ?to - armpose)
    :precondition (and (handEmpty) (armat ?r ?from))
    :effect (and (armat ?r ?to) (not (armat ?r ?from)))))
"""

RETRACT = """
    <Retractarm robot="ARM" pose_from="WORK" pose_to="REST">
      <Rob>0</Rob><Cont>arm.cntr</Cont>
      <InitControls>0.5 0.5 0</InitControls><GoalControls>0.75 0.25 0</GoalControls>
      <Note>ktmpb's module may read more</Note>
    </Retractarm>"""


def test_an_action_of_ktmpbs_own_becomes_a_configured_kind(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path, extra=RETRACT, domain=RETRACT_DOMAIN,
                         goal="(and (in box b) (armat arm rest))")
    result = import_kautham(config, tmp_path / "out")
    tamp = result.tamp.read_text()
    assert '<kind name="retractarm" roles="robot pose_from pose_to">' in tamp
    assert '<retractarm name="retractarm" robot="?r" pose_from="?from" pose_to="?to"/>' in tamp
    # only its configured groundings may be planned: from work to rest (GoalControls: j1
    # at 0.75 of [-3, 3], j2 at 0.25 of [-2, 2]) and back (InitControls)
    assert '<configurations only="retractarm">' in tamp
    assert '<configured action="(retractarm arm work rest)" configuration="1.5 -1"/>' in tamp
    assert '<configured action="(retractarm arm rest work)" configuration="0 0"/>' in tamp
    report = (tmp_path / "out" / "import-report.md").read_text()
    assert "<Note> of <Retractarm" in report and "not used" in report


def test_an_action_whose_meaning_cannot_be_derived(tmp_path: Path) -> None:
    dummy = """
    <Retractarm robot="ARM" pose_from="WORK" pose_to="REST"><Rob>0</Rob><DummyTag>1</DummyTag>
    </Retractarm>"""
    config = _tampconfig(tmp_path, extra=dummy, domain=RETRACT_DOMAIN)
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "out")
    assert "tampbt cannot tell what this action does: it has no <Cont> and <GoalControls>" \
        in str(err.value)
    assert err.value.line == _line_of(config, "<Retractarm")
    assert "joints, pose, offset, gripper, drive and wait (docs/kinds.md)" in (err.value.hint
                                                                              or "")
    assert not (tmp_path / "out").exists()


def test_an_action_the_domain_lacks(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path, extra=RETRACT)
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "out")
    assert "the PDDL domain has no action 'retractarm'" in str(err.value)
    assert "the domain's actions: pick, place" in (err.value.hint or "")


def test_only_named_schemas_round_trip(tmp_path: Path) -> None:
    """``<configurations only="retractarm">`` reads as a schema list (only=true/false
    stay booleans) and is written back as read."""
    from tampbt.tamp.config import parse_config, read_config
    from tampbt.tamp.config_writer import config_xml

    config = _tampconfig(tmp_path, extra=RETRACT, domain=RETRACT_DOMAIN,
                         goal="(and (in box b) (armat arm rest))")
    result = import_kautham(config, tmp_path / "out")
    read = read_config(result.tamp)
    assert read.configurations is not None
    assert read.configurations.only is False
    assert read.configurations.only_actions == ("retractarm",)
    assert read.configurations.restricted_schemas(("pick", "place", "retractarm")) == [
        "retractarm"]
    out = tmp_path / "out"
    text = config_xml(read, domain=out / "domain.pddl", problem=out / "problem.pddl",
                      scene=out / "scene.xml", relative_to=out)
    again = parse_config(text, str(out / "again.xml"), out)
    assert again.configurations is not None
    assert again.configurations.only_actions == ("retractarm",)
    assert set(again.configurations.actions) == set(read.configurations.actions)


def test_a_fixed_arms_configured_pick_of_a_lowered_object_is_carried(tmp_path: Path) -> None:
    """Kautham has no gravity: the box 1 cm above the table is lowered onto it, and the
    fixed arm's configured grasp, recorded for the box up there, says so (planned_for):
    planning carries its configurations down by IK instead of closing 1 cm too high."""
    config = _tampconfig(tmp_path)
    text = config.read_text().replace(
        '<Object name="BOX" kthname="box">0.1 0 0.06 0 0 1 0</Object>',
        '<Object name="BOX" kthname="box">0.228 0 0.07 0 0 1 0</Object>').replace(
        '<Grasptransf grasp="top">0 0 0.04 1 0 0 0</Grasptransf>',
        # j1 a quarter turn (the arm over the table), j2 at 1.3 rad: the hand over the box
        '<Graspcontrols grasp="g">0.2382 0.825 0</Graspcontrols>')
    config.write_text(text)
    result = import_kautham(config, tmp_path / "out")
    tamp = result.tamp.read_text()
    line = next(x for x in tamp.splitlines() if 'action="(pick arm box a)"' in x)
    assert 'planned_for="0.228 0 0.07 0 0 0 1"' in line
    assert "base=" not in line  # a fixed base has no base configuration
    report = (tmp_path / "out" / "import-report.md").read_text()
    assert "lowered onto it" in report
    assert "configured for box 1.0 cm higher than it rests" in report


def test_mass_properties_for_the_simulation(tmp_path: Path) -> None:
    """Kautham is kinematic: links without <inertial> get one from their shapes (not a
    robot's root), and an object's centre of mass outside its shapes is moved in."""
    import defusedxml.ElementTree as SafeET

    from tampbt.kautham.inertia import fill_inertials

    arm = tmp_path / "arm.urdf"
    arm.write_text(_arm_urdf("arm").replace(
        '<link name="finger_left"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" '
        'ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>', '<link name="finger_left">'
    ).replace('<link name="base_link"><inertial><mass value="0.5"/><inertia ixx="0.001" '
              'ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>',
              '<link name="base_link">'))
    notes = fill_inertials(arm, movable=False)
    assert len(notes) == 1 and "'finger_left' has no <inertial>" in notes[0]
    links = {link.get("name"): link for link in SafeET.parse(arm).getroot().findall("link")}
    assert links["base_link"].find("inertial") is None  # a robot's root never moves
    finger = links["finger_left"].find("inertial")
    assert finger is not None
    x, y, z = (float(v) for v in finger.find("origin").get("xyz").split())
    assert (x, y) == pytest.approx((0.0, 0.0), abs=2e-3) and z == pytest.approx(0.025, abs=5e-3)
    assert 0.01 <= float(finger.find("mass").get("value")) <= 5.0

    can = tmp_path / "can.urdf"  # the IOC lab's can: its shapes 6.5 cm from its frame
    can.write_text("""<?xml version="1.0"?>
<robot name="can"><link name="base">
  <inertial><origin xyz="0 0 0"/><mass value="0.05"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  <collision><origin xyz="0 0 0.065"/><geometry><cylinder radius="0.03" length="0.12"/>
  </geometry></collision></link></robot>
""")
    notes = fill_inertials(can, movable=True)
    assert len(notes) == 1 and "outside its shapes" in notes[0]
    origin = SafeET.parse(can).getroot().find("link/inertial/origin")
    assert [float(v) for v in origin.get("xyz").split()] == pytest.approx([0, 0, 0.065],
                                                                         abs=2e-3)
    assert fill_inertials(can, movable=True) == []  # nothing more to do


def test_an_object_sunk_into_its_support_is_raised_onto_it(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path)
    # the table's top is at 0.04, the box 0.04 high: centred at 0.059 it is 1 mm into it
    config.write_text(config.read_text().replace(
        '<Object name="BOX" kthname="box">0.1 0 0.06 0 0 1 0</Object>',
        '<Object name="BOX" kthname="box">0.1 0 0.059 0 0 1 0</Object>'))
    result = import_kautham(config, tmp_path / "out")
    box = read_scene(result.scene).object("box")
    assert box.pose.position[2] == pytest.approx(0.06, abs=5e-4)
    report = (tmp_path / "out" / "import-report.md").read_text()
    assert "mm into its support in the Kautham scene; raised onto it" in report


def test_a_base_inside_another_body_names_both(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path)
    problem = tmp_path / "problem.xml"
    # the arm's Home in the middle of the table: its base 4 cm inside the table top
    problem.write_text(problem.read_text().replace('<Home X="-0.35" Y="0" Z="0"',
                                                   '<Home X="0.0" Y="0" Z="0"'))
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "out")
    assert "the robot's base link 'base_link' is 4.0 cm inside 'table'" in str(err.value)
    assert err.value.file == str(problem) and err.value.line == _line_of(problem, "<Robot")
    assert not (tmp_path / "out").exists()


def test_an_error_in_a_file_the_import_writes_names_the_source(tmp_path: Path) -> None:
    from tampbt.kautham.importer import staged_error

    work, source = tmp_path / ".out.x1y2", tmp_path / "tampconfig.xml"
    error = InputError("x limits must be 'min max' with min < max",
                       file=work / "scene.xml", line=7)
    mapped = staged_error(error, work, source)
    assert mapped.file == str(source)
    assert "the import would write an invalid scene.xml:7 (x limits must be" in str(mapped)
    assert "nothing was written" in str(mapped)
    # an error in the user's own files is kept as it is
    own = InputError("bad", file=tmp_path / "problem.xml", line=3)
    assert staged_error(own, work, source) is own


def test_a_linkage_gripper_closes_and_says_radians(tmp_path: Path) -> None:
    """The imported linkage (one leader, one mimic) closes and opens in the simulator, and
    its messages give the revolute leader in radians."""
    from tampbt.robot.sim.backend import SimBackend

    result = import_kautham(_tampconfig(tmp_path), tmp_path / "out")
    with SimBackend(read_scene(result.scene)) as backend:
        for closing in (True, False):
            skill = backend.close_gripper() if closing else backend.open_gripper()
            for _ in range(2400):
                if not skill.running:
                    break
                backend.advance(1 / 240)
            state = skill.state()
            if closing:  # nothing between the fingers: they close until they meet
                assert state.status.name == "FAILED"
                assert "rad with no object between them" in state.message
                assert backend.gripper_opening()[0] > 0.5
            else:
                assert state.status.name == "SUCCEEDED"
                assert backend.gripper_opening()[0] == pytest.approx(0.0, abs=1e-2)


def test_a_tampconfig_on_a_two_robot_problem_keeps_the_other_robot(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path)
    _world(tmp_path, two_robots=True)  # the same problem with a second, mobile arm
    # its control file drives both: six controls
    config.write_text(config.read_text().replace('controlfile="arm.cntr">0.5 0.5 0<',
                                                 'controlfile="arm.cntr">0.5 0.5 0 0.9 0.5 0.5<'))
    result = import_kautham(config, tmp_path / "out")
    scene = read_scene(result.scene)
    assert [r.name for r in scene.robots] == ["arm", "arm2"]
    assert scene.robots[1].mobile_base is not None  # standing where its query puts it
    report = (tmp_path / "out" / "import-report.md").read_text()
    assert "1 further robot(s) of the problem stand in the scene as obstacles" in report


def test_a_base_that_leaves_the_plane_names_the_control_file(tmp_path: Path) -> None:
    config = _tampconfig(tmp_path)
    controls = tmp_path / "arm.cntr"
    controls.write_text(controls.read_text().replace("</ControlSet>", """
  <Control name="tilt" eigValue="1"><DOF name="arm/X1" value="1"/></Control>
</ControlSet>"""))
    config.write_text(config.read_text().replace('controlfile="arm.cntr">0.5 0.5 0<',
                                                 'controlfile="arm.cntr">0.5 0.5 0 0.9<'))
    with pytest.raises(InputError) as err:
        import_kautham(config, tmp_path / "out")
    assert "the robot's base leaves the plane" in str(err.value)
    assert err.value.file == str(controls) and err.value.line == _line_of(controls, "arm/X1")
    assert "/." not in str(err.value)  # no staging folder named
