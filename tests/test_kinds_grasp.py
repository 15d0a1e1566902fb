"""A user-defined kind that closes the gripper is a grasp everywhere (issue 19, item 4):
the step records what it grasps, and contacts, the gripper check and the perturbations ask
the step (or its kind), never the kind's name. Before, this kind's own grasp counted as 4
unplanned contacts (the run failed as unsafe) and ``nudge`` found "nothing left to pick"."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.scenarios import builtin_scene_path
from tampbt.tamp.config import read_config
from tampbt.tamp.gripper_check import uses_gripper
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"

# the table rearrangement with its pick written as primitives: above the object, down,
# close the gripper, up
GRAB_KIND = """  <kinds>
    <kind name="grab" roles="object region">
      <pose name="above" frame="object" of="object" xyz="0 0 0.09" rpy="3.14159265 0 0"
            target="tool"/>
      <offset name="descend" xyz="0 0 -0.08" frame="world"/>
      <gripper name="grip" command="close"/>
      <offset name="lift" xyz="0 0 0.1" frame="world"/>
    </kind>
  </kinds>
"""


def _grab_config(tmp_path: Path, scene: str = "panda-table") -> Path:
    text = (TASKS / "rearrange_tamp.xml").read_text()
    for name in ("rearrange_domain.pddl", "rearrange_problem.pddl"):
        text = text.replace(f'"{name}"', f'"{TASKS / name}"')
    text = text.replace('scene="panda-table"', f'scene="{scene}"')
    text = text.replace("  <actions>", GRAB_KIND + "  <actions>")
    text = text.replace('<pick name="pick" robot="?r" object="?i" region="?a" approach="0.08" '
                        'lift="0.08"/>', '<grab name="pick" object="?i" region="?a"/>')
    assert "<grab" in text
    path = tmp_path / "grab_tamp.xml"
    path.write_text(text)
    return path


def test_the_kind_declares_it_grasps_and_its_steps_record_what(tmp_path: Path) -> None:
    config = read_config(str(_grab_config(tmp_path)))
    grab = config.kinds["grab"]
    assert (grab.grasps, grab.releases, grab.drives_base) == (True, False, False)
    assert uses_gripper(config, config.actions["pick"])
    solution = solve_tamp(load_tamp_problem(str(tmp_path / "grab_tamp.xml")))
    first = solution.steps[0]
    assert first.kind == "grab" and first.grasps == "cube_red" and first.releases is None
    assert first.handles == {"cube_red"}
    placed = solution.steps[1]
    assert (placed.releases, placed.releases_into) == ("cube_red", "shelf_left_top")


def test_its_grasp_is_a_planned_contact_and_perturbations_aim_at_it(tmp_path: Path) -> None:
    config = _grab_config(tmp_path)
    nominal = run_scenario(str(config), RunOptions(max_wall_s=120))
    assert nominal.outcome == "success", nominal.reason
    assert nominal.unplanned_contacts == []
    # nudge with no target aims at the next object the plan grasps: the grabbed cube
    nudged = run_scenario(str(config), RunOptions(
        perturbations=[Perturbation.parse("nudge@0.5")], max_wall_s=120))
    assert nudged.outcome == "success", nudged.reason
    applied = nudged.perturbations[0]
    assert applied["applied"] and "cube_red" in applied["effect"], applied
    assert nudged.replans["motion"] >= 1 and nudged.unplanned_contacts == []


def test_a_grasping_kind_needs_a_gripper(tmp_path: Path) -> None:
    scene = builtin_scene_path("panda-table")
    assert scene is not None
    text = scene.read_text()
    start = text.index("    <gripper ")
    end = text.index("/>", start) + 2
    gripperless = tmp_path / "no_gripper.xml"
    gripperless.write_text(text[:start] + text[end:])
    config = _grab_config(tmp_path, scene=str(gripperless))
    line = assert_one_line_error(run_cli("plan", str(config), "-o", str(tmp_path / "out")),
                                 "'pick' (grab) needs a gripper")
    assert "grab_tamp.xml" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("primitive", "grasps", "releases"), [
    ('<gripper command="close"/>', True, False), ('<gripper command="open"/>', False, True),
    ('<wait seconds="1"/>', False, False)])
def test_custom_kinds_derive_what_they_do_from_their_primitives(
        tmp_path: Path, primitive: str, grasps: bool, releases: bool) -> None:
    path = _grab_config(tmp_path)
    text = path.read_text().replace('<gripper name="grip" command="close"/>', primitive)
    path.write_text(text)
    kind = read_config(str(path)).kinds["grab"]
    assert (kind.grasps, kind.releases) == (grasps, releases)
