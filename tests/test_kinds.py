"""Action kinds: the registry, user-defined kinds (tamp.xml <kinds>), explicit configurations.

End to end through the public CLI (``tampbt plan|run bar`` and ``bar-configured``), plus
focused tests of the registry, the parsers (hypothesis) and the run-time bookkeeping model.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, assert_trees_load_in_btcpp, btcpp_harness, run_cli
from tampbt.errors import InputError
from tampbt.generate.templates_io import KIND_TEMPLATES, TemplateSet
from tampbt.geometry.pose import Pose
from tampbt.tamp.config import ACTION_ROLES, PREDICATE_TESTS, read_config
from tampbt.tamp.kinds import KINDS, move, place
from tampbt.tamp.kinds import PREDICATE_TESTS as TEST_SPECS
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import GeometricState, load_tamp_problem
from tampbt.tamp.solution import TampSolution
from tampbt.task import GroundAction, State

TASKS = REPO / "src" / "tampbt" / "scenarios" / "tasks"
BAR = TASKS / "bar_tamp.xml"
CONFIGURED = TASKS / "bar_configured_tamp.xml"


# ------------------------------------------------------------------ the registry


def test_registry_holds_the_built_in_kinds_and_their_templates() -> None:
    assert list(KINDS) == ["pick", "place", "move", "arm"]
    templates = TemplateSet()
    for name, kind in KINDS.items():
        assert templates.has(kind.template), name
        assert KIND_TEMPLATES[name] == kind.template
        assert ACTION_ROLES[name] == (kind.required, kind.optional)
    assert KINDS["pick"].required == ("object",)
    assert set(PREDICATE_TESTS) == {"object-in-region", "holding", "hand-empty",
                                    "robot-at-region", "object-above-region", "object-clear"}
    assert PREDICATE_TESTS["object-in-region"] == ("object", "region")


def test_planning_and_run_time_share_one_geometric_test() -> None:
    """problem.symbolic_state (planning) and the ObjectInRegion / RobotAtRegion nodes (run
    time) call the same functions: the results agree on states made to sit at the edge."""
    problem = load_tamp_problem(str(TASKS / "bartender_tamp.xml"))
    counter = problem.scene.region("serve_area")
    x, y, z = counter.pose.position
    half = counter.size[0] / 2
    for dx, expected in ((0.0, True), (half + 0.009, True), (half + 0.011, False)):
        pose = Pose((x - dx, y, z), (0, 0, 0, 1))
        state = problem.symbolic_state(GeometricState({"drink_cola": pose}, None, (0, -1.3, 0)))
        holds = any(str(a) == "(on cola counter)" for a in state.atoms)
        assert holds is expected is place.object_in_region(counter, pose, False), dx
    held = problem.symbolic_state(GeometricState({"drink_cola": Pose((x, y, z))}, "drink_cola",
                                                 (0, -1.3, 0)))
    assert "(on cola counter)" not in {str(a) for a in held.atoms}
    at_counter = problem.scene.region("at_counter")
    assert move.robot_at_region(at_counter, (-1.05, 0.0, 3.1))
    assert not move.robot_at_region(at_counter, (0.0, 0.0, 0.0))
    assert move.robot_at_region(at_counter, None)  # a fixed base
    assert TEST_SPECS["robot-at-region"].holds is not None


# ------------------------------------------------------------------ user-defined kinds


@pytest.fixture(scope="module")
def bar_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bar") / "bt"
    result = run_cli("plan", "bar", "-o", str(out), "--no-pictures", timeout=300)
    assert result.returncode == 0, result.stderr
    return out


def test_bar_plans_with_user_kinds_and_generic_trees(bar_plan: Path) -> None:
    solution = TampSolution.from_json((bar_plan / "solution.json").read_text())
    assert [a.name for a in solution.plan] == [
        "move", "pick", "move", "approach", "pour", "retract", "place"]
    kinds = {s.kind: s for s in solution.steps}
    assert kinds["pour"].template == "generic.xml"
    assert [m.name for m in kinds["pour"].motions] == ["tilt", "pouring", "upright"]
    assert [m.name for m in kinds["retract"].motions] == ["back_off", "retract"]
    # the wait stands still for its 1.5 s
    wait = kinds["pour"].motions[1].trajectory
    assert wait is not None and wait.duration == pytest.approx(1.5)
    assert wait.positions[0] == wait.positions[-1]
    # pre- and post-conditions from the PDDL action, as for the built-in kinds
    pour = (bar_plan / "actions" / "POUR5.xml").read_text()
    assert 'literals="(holding rob cola) (over cola counter)"' in pour
    assert 'literals="(pouring cola counter)"' in pour
    approach = (bar_plan / "actions" / "APPROACH4.xml").read_text()
    assert 'literals="(over cola counter)"' in approach


def test_bar_runs_nominally_and_recovers_from_a_nudge(tmp_path: Path) -> None:
    for perturb in ([], ["--perturb", "nudge@1"]):
        record = tmp_path / ("nudge" if perturb else "nominal")
        result = run_cli("run", "bar", *perturb, "--record", str(record), timeout=600)
        assert result.returncode == 0, result.stdout + result.stderr
        summary = json.loads((record / "summary.json").read_text())
        assert summary["outcome"] == "success", summary
        assert "verified in the simulator" in summary["reason"]
        if perturb:
            assert summary["replans"]["motion"] >= 1, summary


def _copy_bar(folder: Path) -> Path:
    for name in ("bar_domain.pddl", "bar_problem.pddl", "bar_tamp.xml"):
        shutil.copy(TASKS / name, folder / name)
    return folder / "bar_tamp.xml"


@pytest.mark.parametrize(("old", "new", "needles"), [
    ('<wait name="pouring" seconds="1.5"/>', '<sleep seconds="1"/>',
     ["unknown element <sleep>", "bar_tamp.xml:34:"]),
    ('frame="region" of="region" xyz="0.14 0 0.1" target="held"/>\n    </kind>\n    <!-- tilt',
     'frame="region" of="glass" xyz="0.14 0 0.1" target="held"/>\n    </kind>\n    <!-- tilt',
     ["not a role of the kind", "'glass'"]),
    ('<kind name="retract"', '<kind name="pick"', ["kind 'pick' already exists"]),
    ('<wait name="pouring" seconds="1.5"/>', '<wait name="pouring" seconds="-1"/>',
     ["seconds", "in (0, 600] s"]),
    ('<pour name="pour" object="?d" region="?p"/>', '<pour name="pour" object="?d"/>',
     ["<pour> needs attribute 'region'"]),
])
def test_bad_user_kind_is_one_line_error(tmp_path: Path, old: str, new: str,
                                         needles: list[str]) -> None:
    config = _copy_bar(tmp_path)
    text = config.read_text()
    assert old in text
    config.write_text(text.replace(old, new, 1))
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), timeout=120)
    line = assert_one_line_error(result, "bar_tamp.xml", *needles)
    assert re.search(r"bar_tamp\.xml:\d+", line), line
    assert not (tmp_path / "out").exists()


_PRIMITIVE = st.sampled_from(["joints", "pose", "offset", "gripper", "attach", "detach",
                              "drive", "wait", "teleport"])
_ATTRIBUTE = st.sampled_from(["values", "frame", "of", "xyz", "rpy", "target", "command",
                              "to", "seconds", "name", "colour"])
_VALUE = st.sampled_from(["home", "region", "object", "robot", "tool", "held", "open",
                          "close", "1", "-2", "0 0 0.1", "1 2", "nan", "x", "", "1e9"])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(_PRIMITIVE, st.dictionaries(_ATTRIBUTE, _VALUE, max_size=3)),
                max_size=4))
def test_kind_parser_accepts_or_names_the_line(tmp_path: Path, primitives: list) -> None:
    """Any <kind> body either parses or is an InputError naming the file and a line."""
    config = _copy_bar(tmp_path)
    body = "".join(
        f"<{op} " + " ".join(f'{k}="{v}"' for k, v in attrs.items()) + "/>\n"
        for op, attrs in primitives)
    text = config.read_text()
    start = text.index('<kind name="retract"')
    end = text.index("</kind>", start)
    config.write_text(text[:start] + '<kind name="retract" roles="object region">\n' + body
                      + text[end:])
    try:
        parsed = read_config(config)
    except InputError as error:
        assert error.file and error.file.endswith("bar_tamp.xml")
        assert error.line is not None and error.line > 0
    else:
        assert "retract" in parsed.kinds


# ------------------------------------------------------------------ bookkeeping at run time


def test_bookkeeping_follows_the_executed_steps() -> None:
    problem = load_tamp_problem(str(BAR))
    model = problem.task.init
    pour = GroundAction.parse("(pour rob cola counter)")
    after = problem.advance_model(model, pour)
    assert "(pouring cola counter)" in {str(a) for a in after.atoms}
    retract = GroundAction.parse("(retract rob cola counter)")
    done = problem.advance_model(after, retract)
    atoms = {str(a) for a in done.atoms}
    assert "(poured cola counter)" in atoms and "(pouring cola counter)" not in atoms
    # mapped predicates are perceived, never taken from the model
    assert problem.advance_model(State(frozenset()), GroundAction.parse(
        "(approach rob cola counter)")).atoms == frozenset()


# ------------------------------------------------------------------ explicit configurations


def test_explicit_configurations_plan_without_ik_and_restrict_the_task(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import tampbt.geometry.ik as ik

    problem = load_tamp_problem(str(CONFIGURED))
    lines: list[str] = []
    calls: list[int] = []
    real = ik.solve_ik

    def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(1)  # the real IK, counted
        return real(*args, **kwargs)

    monkeypatch.setattr(ik, "solve_ik", counted)
    manager = TampManager(problem, planner="lama-first", progress=lines.append)
    try:
        solution = manager.solve()
        # what the configurations were made for: the can where it stands, the grasp the
        # pick made; a manager rebuilt for a changed scene (an obstacle) keeps both
        first = dict(manager.tools.configured_for)
        cola = next(o.pose for o in problem.scene.objects if o.label == "drink_cola")
        assert first["(pick rob cola shelf)"] == cola
        assert first["(place rob cola counter)"] == solution.steps[1].grasp_pose
        manager = manager.for_scene(problem)
        assert manager.tools.configured_for == first and manager.planner == "lama-first"
    finally:
        manager.close()
    assert not calls, "a configured action asked IK"
    assert solution.plan.lines() == ["(move rob start shelf)", "(pick rob cola shelf)",
                                     "(move rob shelf counter)", "(place rob cola counter)"]
    assert any("restricted to the 4 configured ground action(s): 36 other(s) forbidden"
               in line for line in lines), lines
    configured = problem.config.configurations
    assert configured is not None
    pick = solution.steps[1]
    given_q = configured.actions["(pick rob cola shelf)"].configuration
    approach = next(m for m in pick.motions if m.name == "approach").trajectory
    assert approach is not None
    assert approach.positions[-1] == pytest.approx(given_q, abs=1e-9)
    assert pick.grasp == "configured" and pick.grasp_pose is not None


def _final_objects(record: Path) -> dict[str, list[float]]:
    return json.loads((record / "states.jsonl").read_text().splitlines()[-1])["objects"]


def test_explicit_configuration_task_runs_end_to_end(tmp_path: Path) -> None:
    result = run_cli("run", "bar-configured", "--record", str(tmp_path / "run"), timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "success", summary
    # nudged before the configured pick: its configurations are carried along with the
    # can by IK, and the configured place still puts it where the nominal run did
    result = run_cli("run", "bar-configured", "--perturb", "nudge@1", "--record",
                     str(tmp_path / "nudge"), timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    nudged = json.loads((tmp_path / "nudge" / "summary.json").read_text())
    assert nudged["outcome"] == "success" and not nudged["unplanned_contacts"], nudged
    assert nudged["perturbations"][0]["applied"] and nudged["replans"]["motion"] >= 1
    placed = _final_objects(tmp_path / "nudge")["drink_cola"][:3]
    assert placed == pytest.approx(_final_objects(tmp_path / "run")["drink_cola"][:3], abs=0.01)


def test_restriction_forbids_what_is_not_configured(tmp_path: Path) -> None:
    """Without the place's configuration only="true" leaves no plan: the error says so."""
    for name in ("bartender_domain.pddl", "bar_configured_problem.pddl",
                 "bar_configured_tamp.xml"):
        shutil.copy(TASKS / name, tmp_path / name)
    config = tmp_path / "bar_configured_tamp.xml"
    text = config.read_text()
    start = text.index('    <configured action="(place rob cola counter)"')
    end = text.index("</configurations>")
    config.write_text(text[:start] + "  " + text[end:])
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), timeout=120)
    assert result.returncode != 0
    assert "restricted to the 3 configured ground action(s)" in result.stderr
    assert_one_line_error(result, "no TAMP solution")


def test_configured_action_unknown_to_the_domain_is_an_error(tmp_path: Path) -> None:
    for name in ("bartender_domain.pddl", "bar_configured_problem.pddl",
                 "bar_configured_tamp.xml"):
        shutil.copy(TASKS / name, tmp_path / name)
    config = tmp_path / "bar_configured_tamp.xml"
    config.write_text(config.read_text().replace("(move rob start shelf)",
                                                 "(fly rob start shelf)"))
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), timeout=120)
    assert_one_line_error(result, "bar_configured_tamp.xml:", "(fly rob start shelf)")


# ------------------------------------------------------------------ real BehaviorTree.CPP


def test_user_kind_and_configured_trees_load_in_btcpp(bar_plan: Path, tmp_path: Path) -> None:
    harness = btcpp_harness()
    configured = tmp_path / "configured"
    result = run_cli("plan", "bar-configured", "-o", str(configured), "--no-pictures",
                     timeout=300)
    assert result.returncode == 0, result.stderr
    for folder in (bar_plan, configured):
        assert_trees_load_in_btcpp(harness, folder)
