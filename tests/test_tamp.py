"""TAMP manager and interfacing layer: solutions, backtracking, bad configurations."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tampbt.errors import InputError, PlanningError
from tampbt.geometry.world import CollisionWorld
from tampbt.scenarios import scene_path
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import TampSolution

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"


@pytest.fixture(scope="module")
def rearrange():
    problem = load_tamp_problem(str(TASKS / "rearrange_tamp.xml"))
    return problem, solve_tamp(problem)


def test_rearrangement_solution(rearrange) -> None:
    problem, solution = rearrange
    assert solution.plan.lines() == ["(pick panda cube_red table)",
                                     "(place panda cube_red shelf_left)",
                                     "(pick panda cube_blue table)",
                                     "(place panda cube_blue shelf_right)"]
    assert [s.kind for s in solution.steps] == ["pick", "place", "pick", "place"]
    assert [s.node_name for s in solution.steps] == ["PICK1", "PLACE2", "PICK3", "PLACE4"]
    pick = solution.steps[0]
    assert [m.name for m in pick.motions] == ["reach", "approach", "close", "lift", "retreat"]
    assert pick.object == "cube_red" and pick.grasp in ("top", "side")
    placed = solution.steps[1].nominal_pose
    assert problem.scene.region("shelf_left_top").contains(placed.position, 0.01)


def test_every_trajectory_is_collision_free_and_continuous(rearrange) -> None:
    problem, solution = rearrange
    world = CollisionWorld(problem.scene)
    try:
        q = np.asarray(world.spec.home_configuration)
        poses = {o.label: o.pose for o in problem.scene.objects}
        for step in solution.steps:
            for motion in step.motions:
                if motion.trajectory is None:
                    if motion.name == "close":
                        world.attach(step.object, step.grasp_pose)
                    else:
                        world.detach(step.object)
                    continue
                traj = motion.trajectory
                assert np.allclose(traj.start, q, atol=1e-6), f"{step.node_name}/{motion.name}"
                for t in np.linspace(0, traj.duration, 60):
                    sample = traj.sample(t)
                    assert world.within_limits(sample)
                    assert not world.in_collision(sample), f"{step.node_name}/{motion.name} t={t}"
                q = np.asarray(traj.end)
        assert poses  # objects existed
    finally:
        world.close()


def test_solution_json_round_trip(rearrange) -> None:
    _, solution = rearrange
    again = TampSolution.from_json(solution.to_json())
    assert again == solution
    assert again.steps[0].motions[0].trajectory == solution.steps[0].motions[0].trajectory


def _variant(tmp_path: Path, goal: str, cube_red_x: float = 1.4) -> str:
    scene = scene_path("panda-table").read_text()
    scene = scene.replace('<object label="cube_red" xyz="0.55 -0.15 0.645"',
                          f'<object label="cube_red" xyz="{cube_red_x} -0.15 0.645"')
    scene = scene.replace('<region name="table_area" xyz="0.55 0 0.645" size="0.4 0.6 0.04"/>',
                          '<region name="table_area" xyz="0.95 0 0.645" size="1.2 0.6 0.04"/>')
    (tmp_path / "scene.xml").write_text(scene)
    (tmp_path / "domain.pddl").write_text(
        (TASKS / "rearrange_domain.pddl").read_text().replace(":typing)", ":typing :adl)"))
    problem = (TASKS / "rearrange_problem.pddl").read_text()
    problem = problem[: problem.index("(:goal")] + f"(:goal {goal}))\n"
    (tmp_path / "problem.pddl").write_text(problem)
    config = (TASKS / "rearrange_tamp.xml").read_text()
    config = config.replace('domain="rearrange_domain.pddl" problem="rearrange_problem.pddl" '
                            'scene="panda-table"',
                            'domain="domain.pddl" problem="problem.pddl" scene="scene.xml"')
    (tmp_path / "tamp.xml").write_text(config)
    return str(tmp_path / "tamp.xml")


def test_backtracking_finds_another_plan_when_a_grasp_is_unreachable(tmp_path: Path) -> None:
    config = _variant(tmp_path, "(or (in cube_red shelf_left) "
                      "(and (in cube_blue shelf_left) (in can_green shelf_right)))")
    solution = solve_tamp(load_tamp_problem(config))
    assert len(solution.backtracking) == 1
    assert "(pick panda cube_red table) infeasible: no reachable grasp" in solution.backtracking[0]
    assert "cube_red" not in " ".join(solution.plan.lines())
    assert len(solution.plan) == 4


def test_backtracking_reports_why_no_plan_exists(tmp_path: Path) -> None:
    config = _variant(tmp_path, "(in cube_red shelf_left)")
    with pytest.raises(PlanningError) as raised:
        solve_tamp(load_tamp_problem(config))
    message = str(raised.value)
    assert "(pick panda cube_red table) infeasible: no reachable grasp" in message
    assert "unsolvable" in message


def _config_with(tmp_path: Path, old: str, new: str) -> str:
    text = (TASKS / "rearrange_tamp.xml").read_text()
    assert old in text
    for name in ("rearrange_domain.pddl", "rearrange_problem.pddl"):
        (tmp_path / name).write_text((TASKS / name).read_text())
    (tmp_path / "tamp.xml").write_text(text.replace(old, new))
    return str(tmp_path / "tamp.xml")


@pytest.mark.parametrize(("old", "new", "needle"), [
    ('<object pddl="cube_red" scene="cube_red"/>', '<object pddl="cube_rad" scene="cube_red"/>',
     "unknown object 'cube_rad'"),
    ('<region pddl="shelf_left" scene="shelf_left_top"/>',
     '<region pddl="shelf_left" scene="shelf_middle"/>', "scene label 'shelf_middle' not found"),
    ('<object pddl="cube_blue" scene="cube_blue"/>', '<object pddl="cube_blue" scene="cube_x"/>',
     "scene label 'cube_x' not found"),
    ('<pick name="pick"', '<pick name="grab"', "unknown action 'grab'"),
    ('object="?i" region="?a" approach', 'object="?item" region="?a" approach',
     "object='?item': action 'pick' has no such parameter"),
    ('<predicate name="in" test="object-in-region"/>', '<predicate name="inside" '
     'test="object-in-region"/>', "unknown predicate 'inside'"),
    ('<object pddl="can_green" scene="can_green"/>', '', "'can_green' can be picked but has no"),
    ('<files domain=', '<files color="red" domain=', "unknown attribute 'color'"),
])
def test_bad_configuration(tmp_path: Path, old: str, new: str, needle: str) -> None:
    config = _config_with(tmp_path, old, new)
    with pytest.raises(InputError) as raised:
        load_tamp_problem(config)
    assert needle in str(raised.value)
    assert str(raised.value).startswith(config + ":")  # names the file and line


def test_pddl_and_scene_disagree(tmp_path: Path) -> None:
    config = _config_with(tmp_path, 'scene="panda-table"', 'scene="panda-table"')
    problem = tmp_path / "rearrange_problem.pddl"
    problem.write_text(problem.read_text().replace("(in cube_red table)",
                                                   "(in cube_red shelf_left)"))
    with pytest.raises(InputError, match=r"PDDL and scene disagree.*\(in cube_red shelf_left\)"):
        load_tamp_problem(config)


def test_plan_action_without_geometry_is_named(tmp_path: Path) -> None:
    config = _config_with(tmp_path, '<place name="place" robot="?r" object="?i" region="?a" '
                          'placements="16" lift="0.08"/>', "")
    with pytest.raises(InputError, match=r"plan action \(place panda cube_red shelf_left\) has "
                       "no geometric description"):
        solve_tamp(load_tamp_problem(config))
