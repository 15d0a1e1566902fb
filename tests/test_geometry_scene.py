"""Scene file parsing: the built-ins parse, and each kind of mistake names its line."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampbt.errors import InputError
from tampbt.geometry.scene import parse_scene
from tampbt.scenarios import load_scene

MINIMAL = """<?xml version="1.0"?>
<scene name="mini">
  <robot name="panda" urdf="pybullet_data:franka_panda/panda.urdf" end_effector="panda_hand">
    <joints names="panda_joint1 panda_joint2"/>
    <home values="0 0"/>
  </robot>
  {extra}
</scene>
"""


def scene_text(extra: str = "") -> str:
    return MINIMAL.format(extra=extra)


def test_builtin_scenes_parse() -> None:
    s = load_scene("panda-table")
    assert s.robot.joints[0] == "panda_joint1"
    assert {o.label for o in s.objects} == {"cube_red", "cube_blue", "can_green"}
    assert s.object("cube_red").grasp("top").pose.quaternion == (1.0, 0.0, 0.0, 0.0)
    assert s.region("shelf_left_top").contains((0.35, 0.45, 0.86))
    assert not s.region("shelf_left_top").contains((0.35, 0.45, 0.95))
    b = load_scene("bartender")
    assert b.robot.mobile_base is not None
    assert b.robot.configuration_names[:3] == ("base_x", "base_y", "base_yaw")
    assert {"drink_cola", "drink_water", "drink_juice"} <= {o.label for o in b.objects}
    assert {"at_shelf", "at_counter", "serve_area"} <= {r.name for r in b.regions}


def test_minimal_defaults() -> None:
    s = parse_scene(scene_text())
    assert s.planner.name == "RRTConnect"
    assert s.robot.base.position == (0.0, 0.0, 0.0)
    assert s.collision.margin == 0.001


@pytest.mark.parametrize(
    ("extra", "line", "words"),
    [
        ('<obstacle name="x"><box size="1 1"/></obstacle>', 7, "needs 3 numbers"),
        ('<obstacle name="x" colour="red"><box size="1 1 1"/></obstacle>', 7, "unknown attribute"),
        ("<teapot/>", 7, "unknown element <teapot>"),
        ('<region name="r" size="1 1 1" xyz="0 0 zero"/>', 7, "must be numbers"),
        ('<obstacle name="x" urdf="nope/missing.urdf"/>', 7, "URDF not found"),
        ('<planner name="RRT" simplify="perhaps"/>', 7, "true or false"),
        ('<region name="panda" size="1 1 1"/>', 7, "used twice"),
        ('<obstacle name="x"><box size="1 1 1"/>\n<box size="1 1 1" quat="0 0 0 0"/></obstacle>',
         8, "zero length"),
    ],
)
def test_errors_name_the_line(extra: str, line: int, words: str) -> None:
    with pytest.raises(InputError) as info:
        parse_scene(scene_text(extra), "s.xml", Path("/tmp"))
    assert info.value.line == line, str(info.value)
    assert words in str(info.value)


def test_malformed_xml_line() -> None:
    with pytest.raises(InputError) as info:
        parse_scene(scene_text("<obstacle name='x'>\n<box size='1 1 1'/>"), "s.xml")
    assert info.value.line is not None
    assert "malformed XML" in str(info.value)


def test_entities_are_refused() -> None:
    text = '<?xml version="1.0"?><!DOCTYPE s [<!ENTITY a "aaaa">]><scene>&a;</scene>'
    with pytest.raises(InputError):
        parse_scene(text)


def test_home_length_checked() -> None:
    with pytest.raises(InputError, match="home has 1 values for 2 joints"):
        parse_scene(MINIMAL.replace('values="0 0"', 'values="0"').format(extra=""))
