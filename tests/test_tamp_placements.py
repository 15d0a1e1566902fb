"""Placements that do not give up while there is room (issue #12 item 2).

Fixtures in tests/data/tray/: a 22 cm tray that holds two 4 cm cubes and takes a third
(third_*), and three cubes filling it (fill_*); the three-drink bartender is generated
from the built-in bartender. Every search here runs with the documented defaults unless
a test says otherwise.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import assert_one_line_error, run_cli
from tampbt.errors import InputError, PlanningError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Region
from tampbt.tamp.config import DEFAULT_ACTION_BUDGET_S
from tampbt.tamp.manager import FINGER_CLEARANCE, TampManager, free_spots, solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.report import plan_report
from tampbt.tamp.solution import TampSolution

REPO = Path(__file__).resolve().parents[1]
TRAY = REPO / "tests" / "data" / "tray"
TASKS = REPO / "src" / "tampbt" / "scenarios" / "tasks"
CUBE = (0.02, math.hypot(0.02, 0.02))  # a 4 cm cube's footprint: half extent, radius


def _tray_variant(tmp_path: Path, scene: dict[str, str] | None = None,
                  problem: dict[str, str] | None = None,
                  config: dict[str, str] | None = None) -> Path:
    """The third-cube fixture with text replacements, written to ``tmp_path``."""
    files = {"domain.pddl": {}, "third_scene.xml": scene or {},
             "third_problem.pddl": problem or {}, "third_tamp.xml": config or {}}
    for name, edits in files.items():
        text = (TRAY / name).read_text()
        for old, new in edits.items():
            assert old in text, (name, old)
            text = text.replace(old, new)
        (tmp_path / name).write_text(text)
    return tmp_path / "third_tamp.xml"


def _far_region(tmp_path: Path, config: dict[str, str]) -> Path:
    """The third cube must go to a region just beyond the arm's reach (about 1 m away:
    within the chain's length, so only IK can tell)."""
    return _tray_variant(
        tmp_path,
        scene={'<region name="tray_area"': '<region name="far_area" xyz="0.98 0 0.655" '
               'size="0.12 0.3 0.04"/>\n  <region name="tray_area"'},
        problem={"table tray - area": "table tray far - area",
                 "(in cube_c tray)": "(in cube_c far)"},
        config={'<region pddl="tray" scene="tray_area"/>':
                '<region pddl="tray" scene="tray_area"/>\n'
                '    <region pddl="far" scene="far_area"/>', **config})


def _place(solution: TampSolution, label: str):
    return next(s for s in solution.steps if s.kind == "place" and s.object == label)


# ----------------------------------------------------------------------- the tray
@pytest.fixture(scope="module")
def third_cube():
    problem = load_tamp_problem(str(TRAY / "third_tamp.xml"))
    return problem, solve_tamp(problem)


def test_third_cube_fits_on_the_tray_with_the_defaults(third_cube) -> None:
    problem, solution = third_cube
    assert problem.config.actions["place"].settings.placements == 12  # the documented default
    assert solution.plan.lines() == ["(pick panda cube_c table)", "(place panda cube_c tray)"]
    assert solution.backtracking == ()
    placed = _place(solution, "cube_c").nominal_pose.position
    assert problem.scene.region("tray_area").contains(placed, 0.01)
    # it stands wholly on the tray and leaves the fingers' room to both neighbours
    tray = problem.scene.region("tray_area")
    for c, centre, size in zip(placed[:2], tray.pose.position[:2], tray.size[:2], strict=True):
        assert abs(c - centre) <= size / 2 - 0.02 + 1e-4
    for other in ("cube_a", "cube_b"):
        there = problem.scene.object(other).pose.position
        assert math.dist(placed[:2], there[:2]) >= 2 * CUBE[1] + FINGER_CLEARANCE - 1e-4


def test_tries_are_kept_in_the_solution_and_the_report(third_cube) -> None:
    problem, solution = third_cube
    assert all(step.tries >= 1 for step in solution.steps)
    again = TampSolution.from_json(solution.to_json())
    assert [s.tries for s in again.steps] == [s.tries for s in solution.steps]
    report = plan_report(problem, solution)
    assert "| tries |" in report
    old = json.loads(solution.to_json())  # a solution written before tries existed
    for step in old["steps"]:
        del step["tries"]
    assert all(s.tries == 1 for s in TampSolution.from_json(json.dumps(old)).steps)


def test_third_cube_runs_in_simulation(tmp_path: Path) -> None:
    result = run_cli("run", str(TRAY / "third_tamp.xml"), "--record", str(tmp_path / "run"),
                     "--json")
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads(result.stdout)
    assert summary["outcome"] == "success"


def test_goal_reached_by_someone_else_on_the_tray_succeeds(tmp_path: Path) -> None:
    # at 5 s the robot carries the first cube; someone puts the other two on the tray,
    # where the grid slots the first plan used are now taken: the replanned place must
    # find the room left between them (this ended in FAILURE with the sampled spots)
    result = run_cli("run", str(TRAY / "fill_tamp.xml"), "--perturb", "goal@5",
                     "--record", str(tmp_path / "run"), "--json", timeout=240)
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads(result.stdout)
    assert summary["outcome"] == "success"


def test_a_full_region_fails_at_once_saying_why(tmp_path: Path) -> None:
    # a 12 cm tray with two cubes 10 cm apart: no spot keeps the fingers' room
    config = _tray_variant(tmp_path, scene={
        '<region name="tray_area" xyz="0.5 0.2 0.655" size="0.22 0.22 0.04"/>':
        '<region name="tray_area" xyz="0.5 0.2 0.655" size="0.14 0.12 0.04"/>'})
    lines: list[str] = []
    problem = load_tamp_problem(str(config))
    manager = TampManager(problem, progress=lines.append)
    try:
        with pytest.raises(PlanningError) as raised:
            manager.solve()
    finally:
        manager.close()
    message = str(raised.value)
    assert "(place panda cube_c tray) infeasible: no free spot for cube_c in tray_area" in message
    assert "overlap another object (cube_a, cube_b)" in message
    assert "no IK was tried" in message
    assert any("task plan 1 (of at most 6)" in line for line in lines)
    assert any("forbidding it and replanning" in line for line in lines)
    # the same through the CLI: one line, no output folder
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), "--no-pictures")
    assert_one_line_error(result, "no free spot for cube_c in tray_area")
    assert not (tmp_path / "out").exists()


def test_an_unreachable_region_says_what_was_tried_and_what_to_change(tmp_path: Path) -> None:
    config = _far_region(tmp_path, {'<place name="place" robot="?r" object="?i" region="?a"/>':
                                    '<place name="place" robot="?r" object="?i" region="?a" '
                                    'placements="1"/>'})
    with pytest.raises(PlanningError) as raised:
        solve_tamp(load_tamp_problem(str(config)))
    message = str(raised.value)
    assert "no feasible placement of cube_c in far_area: 1 of 1 chosen spots tried" in message
    assert "4 unreachable" in message  # one spot, four yaws, no IK solution
    assert "the arm reached none of the spots tried" in message
    assert "raise placements= (now 1)" in message
    assert '<place name="place">' in message and "third_tamp.xml line 22" in message


def test_the_budget_bounds_the_search_and_it_is_not_silent(tmp_path: Path) -> None:
    config = _far_region(tmp_path, {'<place name="place" robot="?r" object="?i" region="?a"/>':
                                    '<place name="place" robot="?r" object="?i" region="?a" '
                                    'placements="100" budget="1.5"/>'})
    lines: list[str] = []
    problem = load_tamp_problem(str(config))
    assert problem.config.actions["place"].budget == 1.5
    with pytest.raises(PlanningError) as raised:
        solve_tamp(problem, progress=lines.append)
    message = str(raised.value)
    # 100 spots x 4 yaws of failing IK take far more than 1.5 s: the budget ended it
    tried = int(message.split("no feasible placement of cube_c in far_area: ")[1].split()[0])
    assert 1 <= tried < 100
    assert "raise budget= (now 1.5 s) to try all 100 chosen spots" in message
    assert any("(place panda cube_c far): " in line and "still searching" in line
               for line in lines), lines


def test_the_manager_option_replaces_every_budget(tmp_path: Path) -> None:
    config = _far_region(tmp_path, {'<place name="place" robot="?r" object="?i" region="?a"/>':
                                    '<place name="place" robot="?r" object="?i" region="?a" '
                                    'placements="100" budget="600"/>'})
    problem = load_tamp_problem(str(config))
    manager = TampManager(problem, action_budget_s=1.0)
    try:
        with pytest.raises(PlanningError) as raised:
            manager.solve()
    finally:
        manager.close()
    assert "raise budget= (now 1 s)" in str(raised.value)


@pytest.mark.parametrize(("attribute", "needle"), [
    ('budget="0"', "attribute 'budget' of <place> must be in (0, 3600] s"),
    ('budget="soon"', "budget"),
    ('samples="3"', "unknown attribute 'samples'"),
])
def test_bad_budget_names_the_line(tmp_path: Path, attribute: str, needle: str) -> None:
    config = _tray_variant(tmp_path, config={
        '<place name="place" robot="?r" object="?i" region="?a"/>':
        f'<place name="place" robot="?r" object="?i" region="?a" {attribute}/>'})
    with pytest.raises(InputError) as raised:
        load_tamp_problem(str(config))
    assert needle in str(raised.value)
    assert raised.value.line == 21


def test_the_budget_default_is_documented() -> None:
    problem = load_tamp_problem(str(TRAY / "third_tamp.xml"))
    assert {a.budget for a in problem.config.actions.values()} == {DEFAULT_ACTION_BUDGET_S}
    docs = (REPO / "docs" / "tamp.md").read_text()
    assert f"`budget` (s, default {DEFAULT_ACTION_BUDGET_S:g}" in docs


# ------------------------------------------------------------- three-drink bartender
def _three_drinks(tmp_path: Path) -> Path:
    """The built-in bartender with all three drinks to serve and the documented
    defaults on pick and place (no placements, approach or lift attributes)."""
    (tmp_path / "bartender_domain.pddl").write_text(
        (TASKS / "bartender_domain.pddl").read_text())
    problem = (TASKS / "bartender_problem.pddl").read_text()
    old_goal = "(:goal (and (on cola counter) (on juice counter)))"
    assert old_goal in problem
    (tmp_path / "bartender_problem.pddl").write_text(problem.replace(
        old_goal, "(:goal (and (on cola counter) (on water counter) (on juice counter)))"))
    config = (TASKS / "bartender_tamp.xml").read_text()
    for attributes in (' approach="0.08" lift="0.06"', ' placements="16" lift="0.06"'):
        assert attributes in config
        config = config.replace(attributes, "")
    (tmp_path / "bartender_tamp.xml").write_text(config)
    return tmp_path / "bartender_tamp.xml"


@pytest.mark.timeout(300)
def test_three_drink_bartender_plans_with_the_defaults(tmp_path: Path) -> None:
    problem = load_tamp_problem(str(_three_drinks(tmp_path)))
    assert problem.config.actions["place"].settings.lift == 0.08  # the default, not the 0.06 of the demo
    solution = solve_tamp(problem)
    assert solution.backtracking == ()
    assert len(solution.plan) == 12
    counter = problem.scene.region("serve_area")
    served = [_place(solution, f"drink_{d}").nominal_pose.position
              for d in ("cola", "water", "juice")]
    assert all(counter.contains(p, 0.01) for p in served)
    for i, a in enumerate(served):
        for b in served[i + 1:]:
            assert math.dist(a[:2], b[:2]) >= 2 * 0.032 + FINGER_CLEARANCE - 1e-4
    # the search found them among the first spots, not by luck at the end of a long list
    assert all(s.tries <= 3 for s in solution.steps if s.kind == "place")


# --------------------------------------------------------------- free spots, unit
_REGION = Region("r", Pose((0.5, 0.2, 0.655), (0.0, 0.0, 0.0, 1.0)), (0.22, 0.22, 0.04))


def test_free_spots_find_the_room_between_two_cubes() -> None:
    others = [("cube_a", (0.45, 0.2, 0.655), CUBE[1]), ("cube_b", (0.55, 0.2, 0.655), CUBE[1])]
    spots = free_spots(_REGION, CUBE, others, 0.02, (0.0, 0.0, 0.625))
    assert spots.free and spots.total > len(spots.free) > 0
    assert spots.blockers == ("cube_a", "cube_b")
    first = spots.free[0]
    assert first[1] < 0.2  # the tray's near half: nearer the arm at the origin
    chosen = spots.chosen(12)
    assert len(chosen) == 12 and chosen[0] == first
    # an object on a shelf 30 cm above is not in the way
    above = [("high", (0.5, 0.2, 0.955), CUBE[1])]
    assert len(free_spots(_REGION, CUBE, above, 0.02, (0.0, 0.0, 0.625)).free) == \
        free_spots(_REGION, CUBE, [], 0.02, (0.0, 0.0, 0.625)).total


@settings(max_examples=60, deadline=None, derandomize=True)
@given(size=st.tuples(st.floats(0.05, 0.6), st.floats(0.05, 0.6)),
       yaw=st.floats(-math.pi, math.pi),
       others=st.lists(st.tuples(st.floats(-0.35, 0.35), st.floats(-0.35, 0.35)), max_size=6),
       probe=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)))
def test_free_spots_are_free_inside_and_found_when_there_is_room(size, yaw, others, probe) -> None:
    region = Region("r", Pose.planar(0.4, -0.1, yaw, 0.7), (size[0], size[1], 0.04))
    placed = [(f"o{i}", region.pose.transform_point((x, y, 0.0)), CUBE[1])
              for i, (x, y) in enumerate(others)]
    spots = free_spots(region, CUBE, placed, 0.02, (0.0, 0.0, 0.6))
    inverse = region.pose.inverse()
    need = 2 * CUBE[1] + FINGER_CLEARANCE
    sx, sy = max(0.0, size[0] / 2 - CUBE[0]), max(0.0, size[1] / 2 - CUBE[0])
    for spot in spots.free:
        local = inverse.transform_point(spot)
        assert abs(local[0]) <= sx + 1e-9 and abs(local[1]) <= sy + 1e-9
        assert abs(local[2]) < 1e-9  # resting height 0.02 above the bottom at -0.02
        for _, position, _ in placed:
            assert math.dist(spot[:2], position[:2]) >= need - 1e-9
    # completeness: a probe point inside the inset box with a margin of one grid cell's
    # half diagonal around it free means some grid spot is free
    px, py = max(-sx, min(sx, probe[0])), max(-sy, min(sy, probe[1]))
    point = region.pose.transform_point((px, py, 0.0))
    spacing = max(0.01, CUBE[1] / 2)
    margin = spacing * math.sqrt(2)
    if all(math.dist(point[:2], p[:2]) >= need + margin for _, p, _ in placed):
        assert spots.free


@settings(max_examples=60, deadline=None, derandomize=True)
@given(size=st.tuples(st.floats(0.06, 0.5), st.floats(0.06, 0.5)),
       yaw=st.floats(-math.pi, math.pi),
       probe=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
       ring=st.lists(st.tuples(st.floats(-math.pi, math.pi), st.floats(0.0, 0.05)),
                     min_size=1, max_size=8))
def test_a_pocket_of_room_among_crowding_objects_is_found(size, yaw, probe, ring) -> None:
    # objects crowd around a probe point, each just far enough from it to leave the
    # probe (and a grid cell around it) free: the grid must find some free spot
    region = Region("r", Pose.planar(0.4, -0.1, yaw, 0.7), (size[0], size[1], 0.04))
    sx, sy = max(0.0, size[0] / 2 - CUBE[0]), max(0.0, size[1] / 2 - CUBE[0])
    point = region.pose.transform_point((probe[0] * sx, probe[1] * sy, 0.0))
    margin = max(0.01, CUBE[1] / 2) * math.sqrt(2)
    distance = 2 * CUBE[1] + FINGER_CLEARANCE + margin
    placed = [(f"o{i}", (point[0] + (distance + extra) * math.cos(angle),
                         point[1] + (distance + extra) * math.sin(angle), point[2]), CUBE[1])
              for i, (angle, extra) in enumerate(ring)]
    spots = free_spots(region, CUBE, placed, 0.02, (0.0, 0.0, 0.6))
    assert spots.free


# ------------------------------------------------------- budgets of picks and moves
def _bartender_with(tmp_path: Path, old: str, new: str) -> Path:
    for name in ("bartender_domain.pddl", "bartender_problem.pddl"):
        (tmp_path / name).write_text((TASKS / name).read_text())
    config = (TASKS / "bartender_tamp.xml").read_text()
    assert old in config
    (tmp_path / "bartender_tamp.xml").write_text(config.replace(old, new))
    return tmp_path / "bartender_tamp.xml"


def test_a_spent_move_budget_names_the_move_and_the_parameter(tmp_path: Path) -> None:
    config = _bartender_with(tmp_path, '<move name="move" robot="?r" from="?from" to="?to"/>',
                             '<move name="move" robot="?r" from="?from" to="?to" '
                             'budget="0.001"/>')
    lines: list[str] = []
    with pytest.raises(PlanningError) as raised:
        solve_tamp(load_tamp_problem(str(config)), progress=lines.append)
    message = str(raised.value)
    assert "(move rob start shelf) infeasible: no time left for 'drive'" in message
    assert 'change: raise budget= (now 0.001 s) on <move name="move">' in message
    # every attempt of the replanning loop says so while it runs
    attempts = [line for line in lines if line.startswith("task plan ")]
    assert len(attempts) >= 2 and "1 action(s) forbidden" in attempts[1]


def test_a_spent_pick_budget_says_which_grasps_were_left_untried(tmp_path: Path) -> None:
    config = _bartender_with(tmp_path, '<pick name="pick" robot="?r" object="?d" region="?p"',
                             '<pick name="pick" robot="?r" object="?d" region="?p" '
                             'budget="0.001"')
    with pytest.raises(PlanningError) as raised:
        solve_tamp(load_tamp_problem(str(config)))
    message = str(raised.value)
    # the first grasp may start before the clock runs out, not the second
    assert re.search(r"no reachable grasp of drink_cola: [01] of 2 grasp\(s\) tried", message)
    assert re.search(r"[12] not tried: budget spent", message)
    assert 'raise budget= (now 0.001 s) on <pick name="pick">' in message
