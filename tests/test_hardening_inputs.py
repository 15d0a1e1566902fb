"""Bad inputs that used to get through (issue 12, item 4): each is refused with one clear line
naming the file and line, or handled as the user expects, through the public CLI and API."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.errors import InputError, PlanningError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import parse_scene

SCENARIOS = REPO / "src" / "tampbt" / "scenarios"
PANDA_TABLE = (SCENARIOS / "panda_table.xml").read_text()


def _rearrange(folder: Path, scene_text: str = PANDA_TABLE) -> Path:
    """The built-in rearrangement, copied into ``folder`` with its own scene file."""
    for name in ("rearrange_domain.pddl", "rearrange_problem.pddl"):
        (folder / name).write_text((SCENARIOS / "tasks" / name).read_text())
    (folder / "scene.xml").write_text(scene_text)
    config = (SCENARIOS / "tasks" / "rearrange_tamp.xml").read_text()
    config = config.replace('scene="panda-table"', 'scene="scene.xml"')
    (folder / "tamp.xml").write_text(config)
    return folder / "tamp.xml"


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


# --------------------------------------------------------------- absurd but finite numbers


def test_object_far_away_is_an_error_not_a_picture_without_it(tmp_path: Path) -> None:
    text = PANDA_TABLE.replace('<object label="cube_red" xyz="0.55 -0.15 0.645"',
                               '<object label="cube_red" xyz="1e308 -0.15 0.645"')
    scene = tmp_path / "scene.xml"
    scene.write_text(text)
    png = tmp_path / "shot.png"
    line = _line_of(text, "1e308")
    assert_one_line_error(run_cli("snapshot", str(scene), "-o", str(png)),
                          f"{scene}:{line}:", "'xyz'", "1e+308", "1000")
    assert not png.exists()


def test_robot_far_up_fails_at_once_naming_the_scene_line(tmp_path: Path) -> None:
    text = PANDA_TABLE.replace('xyz="0 0 0.625"', 'xyz="0 0 1e308"', 1)
    config = _rearrange(tmp_path, text)
    result = run_cli("plan", str(config), "-o", str(tmp_path / "out"), timeout=60)
    assert_one_line_error(result, f"{tmp_path / 'scene.xml'}:{_line_of(text, '1e308')}:")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("old", "new", "needle"), [
    ('<box size="0.04 0.04 0.04" rgba="0.85', '<box size="0.04 1e5 0.04" rgba="0.85', "'size'"),
    ('<cylinder radius="0.025"', '<cylinder radius="500"', "'radius'"),
    ('<cylinder radius="0.025" length="0.08"', '<cylinder radius="0.025" length="0"', "'length'"),
    ('<region name="table_area" xyz="0.55 0 0.645" size="0.4 0.6 0.04"/>',
     '<region name="table_area" xyz="0.55 0 0.645" size="0.4 600 0.04"/>', "'size'"),
    ('<home values="0 -0.785 0', '<home values="1e9 -0.785 0', "'values'"),
    ('mass="0.05"', 'mass="1e12"', "'mass'"),
    ('time_limit="5"', 'time_limit="1e20"', "'time_limit'"),
    ('resolution="0.02"', 'resolution="1e6"', "'resolution'"),
    ('<param name="range" value="1.0"/>', '<param name="range" value="1e300"/>', "'value'"),
    ('<box size="0.30 0.20 0.02" xyz="0 0 0.20"', '<box size="0.30 0.20 0.02" xyz="0 0 -2e3"',
     "'xyz'"),
])
def test_scene_numbers_are_bounded(old: str, new: str, needle: str) -> None:
    assert old in PANDA_TABLE
    text = PANDA_TABLE.replace(old, new, 1)
    with pytest.raises(InputError) as info:
        parse_scene(text, "scene.xml", SCENARIOS)
    assert info.value.file == "scene.xml"
    changed = next(i for i, (a, b) in enumerate(zip(PANDA_TABLE.splitlines(),
                                                    text.splitlines(), strict=True), 1) if a != b)
    assert info.value.line == changed
    assert needle in info.value.message


def test_mobile_base_numbers_are_bounded() -> None:
    text = (SCENARIOS / "bartender.xml").read_text()
    start = text.index("<mobile_base")
    end = text.index(">", start)
    tag = text[start:end]
    assert ' home="' in tag
    bad = tag.split(' home="')[0] + ' home="5000 0 0"'
    rest = tag.split(' home="')[1].split('"', 1)[1]
    text = text[:start] + bad + rest + text[end:]
    with pytest.raises(InputError) as info:
        parse_scene(text, "bar.xml", SCENARIOS)
    assert "'home'" in info.value.message and info.value.line == _line_of(text, "<mobile_base")


def test_limits_are_documented() -> None:
    doc = (REPO / "docs" / "scene.md").read_text()
    assert "## Limits" in doc and "1000 m" in doc and "100 m" in doc


def test_ik_refuses_absurd_and_unreachable_targets_at_once() -> None:
    from tampbt.geometry.ik import solve_ik
    from tampbt.geometry.world import CollisionWorld
    from tampbt.scenarios import load_scene

    with CollisionWorld(load_scene("panda-table")) as world:
        home = world.configuration()
        for position in ((0.0, 0.0, 1e308), (float("nan"), 0.0, 0.0)):
            with pytest.raises(PlanningError, match="unreachable"):
                solve_ik(world, Pose(position))
        with pytest.raises(PlanningError, match="reaches at most 1"):
            solve_ik(world, Pose((0.0, 0.0, 50.0), (1.0, 0.0, 0.0, 0.0)))
        assert np.allclose(world.configuration(), home)
        # a target within reach still solves (the fast refusal does not over-reach)
        cube = world.object_pose("cube_red") @ load_scene("panda-table").object(
            "cube_red").grasp("top").pose
        q = solve_ik(world, cube)
        assert world.end_effector_pose(q).translation_distance(cube) < 2e-3


# --------------------------------------------------------------------------- Ctrl-C


def _children(pid: int) -> list[int]:
    listing = subprocess.run(["ps", "-eo", "pid=,ppid="], capture_output=True, text=True).stdout
    pairs = [line.split() for line in listing.splitlines() if line.strip()]
    return [int(child) for child, parent in pairs if int(parent) == pid]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"  # a zombie has ended; nobody may have reaped it yet


def _interrupt(args: list[str], wait_for: str, cwd: Path,
               children: list[int] | None = None) -> tuple[int, str, float]:
    """Start ``tampbt ARGS``, send SIGINT once ``wait_for`` is on stderr (plus 1 s); return
    the exit code, stderr and the seconds from the signal to the exit."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen([sys.executable, "-m", "tampbt", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    seen = ""
    while wait_for not in seen:
        line = proc.stderr.readline()
        assert line, f"ended before {wait_for!r}: {seen}"
        seen += line
    for _ in range(300):  # wait (at most 30 s) until the planner process has started
        if children is None:
            break
        children += _children(proc.pid)
        if children:
            break
        time.sleep(0.1)
    time.sleep(1.0)
    assert proc.poll() is None, "the command must still be working when interrupted"
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, rest = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError("still running 30 s after SIGINT") from None
    return proc.returncode, seen + rest, time.monotonic() - sent


def _assert_interrupted(code: int, stderr: str, seconds: float) -> None:
    assert code == 130, stderr
    assert "Traceback" not in stderr, stderr
    assert stderr.rstrip().splitlines()[-1] == "interrupted"
    # The work left would take a minute; "promptly" is generous to a loaded machine.
    assert seconds < 15, seconds


def test_ctrl_c_during_motion_planning_of_tamp_plan(tmp_path: Path) -> None:
    # An optimizing planner that uses its whole (long) time limit on every motion.
    scene = PANDA_TABLE.replace('<planner name="RRTConnect" time_limit="5"',
                                '<planner name="RRTstar" optimize="true" time_limit="120"')
    config = _rearrange(tmp_path, scene)
    code, stderr, seconds = _interrupt(["plan", str(config), "-o", str(tmp_path / "out")],
                                       "planning motions", tmp_path)
    _assert_interrupted(code, stderr, seconds)
    assert not (tmp_path / "out" / "main.xml").exists()


def test_ctrl_c_during_task_planning_stops_the_planner_too(tmp_path: Path) -> None:
    from tampbt.task.examples import blocksworld, write_example

    domain, problem = write_example(blocksworld(60), tmp_path, "bw")
    code, stderr, seconds = _interrupt(
        ["plan-task", str(domain), str(problem), "--planner", "pyperplan", "--timeout", "300"],
        "", tmp_path, children=(planner := []))
    _assert_interrupted(code, stderr, seconds)
    assert planner, "the planner process had started"
    # the planner's own process (its own session) was killed, not left running orphaned
    time.sleep(0.5)
    assert not any(_alive(pid) for pid in planner)


# --------------------------------------------------------------------------- encodings


def _pddl(tmp_path: Path, problem: str | bytes) -> tuple[str, str]:
    from tampbt.task.examples import pick_and_place

    domain_text, _ = pick_and_place(2)
    domain, path = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    domain.write_text(domain_text)
    if isinstance(problem, str):
        path.write_text(problem, encoding="utf-8")
    else:
        path.write_bytes(problem)
    return str(domain), str(path)


def _problem(name: str = "o1", comment: str = "") -> str:
    from tampbt.task.examples import pick_and_place

    return comment + pick_and_place(2)[1].replace("o1", name)


def test_utf8_name_is_refused_with_line_and_column(tmp_path: Path) -> None:
    domain, problem = _pddl(tmp_path, _problem("cöla"))
    line = assert_one_line_error(run_cli("plan-task", domain, problem),
                                 f"{problem}:3:26:", "'cöla'", "ASCII")
    assert "Ã" not in line  # read as UTF-8, not Latin-1 (no mojibake)


def test_utf8_in_comments_is_fine(tmp_path: Path) -> None:
    domain, problem = _pddl(tmp_path, _problem(comment="; Bebidas: café, cöla — ☕\n"))
    result = run_cli("plan-task", domain, problem)
    assert result.returncode == 0, result.stderr


def test_non_ascii_space_is_refused(tmp_path: Path) -> None:
    domain, problem = _pddl(tmp_path, _problem().replace("(:domain", "\u00a0(:domain"))
    assert_one_line_error(run_cli("plan-task", domain, problem), f"{problem}:2:", "space")


def test_latin1_file_is_not_utf8(tmp_path: Path) -> None:
    domain, problem = _pddl(tmp_path, _problem("cöla").encode("latin-1"))
    assert_one_line_error(run_cli("plan-task", domain, problem), f"{problem}:3:26:",
                          "not UTF-8 text", "0xf6")


@pytest.mark.parametrize("data", [
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
    bytes(range(256)),
    b"(define (problem x)\n\x1b[31m(:domain d))",  # a terminal escape is not echoed
    "(define)".encode("utf-16"),
])
def test_binary_pddl_is_not_a_text_file(tmp_path: Path, data: bytes) -> None:
    domain, problem = _pddl(tmp_path, data)
    result = run_cli("plan-task", domain, problem)
    assert_one_line_error(result, f"{problem}:", "not")
    assert result.stderr.isascii() and "\x1b" not in result.stderr
    assert all(c.isprintable() or c == "\n" for c in result.stderr)


@pytest.mark.parametrize("kind", ["scene", "config", "tree"])
def test_binary_xml_files_are_not_text_files(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "file.xml"
    path.write_bytes(b"<?xml version='1.0'?>\n<root>\x00\x01\x02</root>")
    args = {"scene": ("snapshot", str(path), "-o", str(tmp_path / "a.png")),
            "config": ("plan", str(path), "-o", str(tmp_path / "out")),
            "tree": ("render", str(path), "-o", str(tmp_path / "a.png"))}[kind]
    assert_one_line_error(run_cli(*args), f"{path}:2:", "not a text file")
    assert not (tmp_path / "a.png").exists()


def test_latin1_scene_is_not_utf8(tmp_path: Path) -> None:
    text = PANDA_TABLE.replace("<!-- Franka Panda", "<!-- Franka Panda, café")
    path = tmp_path / "scene.xml"
    path.write_bytes(text.encode("latin-1"))
    assert_one_line_error(run_cli("snapshot", str(path), "-o", str(tmp_path / "a.png")),
                          f"{path}:2:", "not UTF-8")


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=60))
def test_pddl_reader_lets_no_non_ascii_reach_the_planner(text: str) -> None:
    """Any text: parsed with ASCII-only tokens, or refused with a line (never a crash)."""
    from tampbt.task.sexpr import Symbol, parse

    try:
        expr = parse("(define " + text + ")", "f.pddl")
    except InputError as error:
        assert error.file == "f.pddl" and error.line is not None
        return
    stack = [expr]
    while stack:
        node = stack.pop()
        for item in node.items:
            if isinstance(item, Symbol):
                assert item.raw.isascii()
            else:
                stack.append(item)


# ------------------------------------------------------------------- (either ...) types

EITHER_DOMAIN = """\
(define (domain deliver)
  (:requirements :strips :typing)
  (:types truck van - vehicle vehicle parcel place - object bike)
  (:constants depot - place courier - bike)
  (:predicates (at ?x - (either vehicle parcel bike) ?p - place)
               (in ?o - parcel ?v - (either truck bike))
               (free ?v - (either truck bike)))
  (:action drive
    :parameters (?v - (either truck bike) ?from ?to - place)
    :precondition (at ?v ?from)
    :effect (and (not (at ?v ?from)) (at ?v ?to)))
  (:action load
    :parameters (?o - parcel ?v - (either truck bike) ?p - place)
    :precondition (and (at ?o ?p) (at ?v ?p) (free ?v))
    :effect (and (not (at ?o ?p)) (in ?o ?v) (not (free ?v))))
  (:action unload
    :parameters (?o - parcel ?v - (either bike truck) ?p - place)
    :precondition (and (in ?o ?v) (at ?v ?p))
    :effect (and (not (in ?o ?v)) (at ?o ?p) (free ?v))))
"""
EITHER_PROBLEM = """\
(define (problem two)
  (:domain deliver)
  (:objects t1 - truck v1 - van pa pb - parcel home shop - place)
  (:init (at t1 depot) (at v1 shop) (at courier home) (free t1) (free courier) (free v1)
         (at pa depot) (at pb home))
  (:goal (and (at pa shop) (at pb shop))))
"""


def _either_files(tmp_path: Path, domain: str = EITHER_DOMAIN,
                  problem: str = EITHER_PROBLEM) -> tuple[str, str]:
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(domain)
    p.write_text(problem)
    return str(d), str(p)


@pytest.mark.parametrize("planner", ["ff", "lama-first", "pyperplan"])
def test_either_types_solved_by_every_planner(tmp_path: Path, planner: str) -> None:
    import json

    d, p = _either_files(tmp_path)
    result = run_cli("plan-task", d, p, "--planner", planner, "--json")
    assert result.returncode == 0, result.stderr
    plan = json.loads(result.stdout)["plan"]
    assert len(plan) == 6
    # the constant courier (a bike) carries pb; the van v1 is no (either truck bike)
    assert "(drive courier home shop)" in plan
    assert not any(" v1 " in step for step in plan)


def test_either_types_semantics_in_tampbt(tmp_path: Path) -> None:
    from tampbt.task import GroundAction, Plan, load_task
    from tampbt.task.validate import validate_plan

    task = load_task(*_either_files(tmp_path))
    assert dict(task.action_parameters("drive"))["?v"] == "(either truck bike)"
    assert task.objects_of_type("(either truck bike)") == ("courier", "t1")
    # the guard predicate is a type, not a fact of the state
    assert all(not a.predicate.startswith("either") for a in task.init.atoms)
    assert "either" not in task.planner_domain_text.split("(:predicates")[1].split(
        "(:action")[0].replace("either-", "")
    drive = GroundAction("drive", ("courier", "home", "shop"))
    assert task.is_applicable(task.init, drive)
    assert [str(lit) for lit in task.conjunctive_precondition(drive)] == [
        "(at courier home)"]
    with pytest.raises(InputError, match="v1' is a van"):
        task.check_ground_action(GroundAction("drive", ("v1", "shop", "home")))
    bad = Plan((GroundAction("drive", ("v1", "shop", "home")),))
    with pytest.raises(InputError, match="van"):
        validate_plan(task, bad)


def test_either_types_unsolvable_when_only_the_other_type_could(tmp_path: Path) -> None:
    problem = EITHER_PROBLEM.replace("(:goal (and (at pa shop) (at pb shop)))",
                                     "(:goal (at v1 home))")
    d, p = _either_files(tmp_path, problem=problem)
    for planner in ("ff", "pyperplan"):
        result = run_cli("plan-task", d, p, "--planner", planner)
        assert result.returncode == 1, result.stderr


def test_either_in_quantifiers(tmp_path: Path) -> None:
    domain = EITHER_DOMAIN.replace(":requirements :strips :typing", ":requirements :adl")
    domain = domain.replace(
        "(:action drive", "(:action park-all\n    :parameters (?p - place)\n"
        "    :precondition (forall (?v - (either truck bike)) (at ?v ?p))\n"
        "    :effect (and (parked ?p) (forall (?v - (either bike truck)) (not (free ?v)))))"
        "\n  (:action drive")
    domain = domain.replace("(free ?v - (either truck bike))",
                            "(free ?v - (either truck bike)) (parked ?p - place)")
    # park-all needs every truck and bike (not the van v1, which cannot drive) at the place
    problem = EITHER_PROBLEM.replace(
        "(:goal (and (at pa shop) (at pb shop)))",
        "(:goal (and (parked depot) (exists (?v - (either truck bike)) (at ?v depot))\n"
        "            (forall (?v - (either truck bike)) (not (free ?v)))))")
    d, p = _either_files(tmp_path, domain, problem)
    result = run_cli("plan-task", d, p, "--planner", "ff")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[:2] == ["(drive courier home depot)", "(park-all depot)"]


def test_either_type_on_an_object_is_refused_with_its_line(tmp_path: Path) -> None:
    problem = EITHER_PROBLEM.replace("v1 - van", "v1 - (either van truck)")
    d, p = _either_files(tmp_path, problem=problem)
    assert_one_line_error(run_cli("plan-task", d, p), f"{p}:3:", "'v1'", "one type")


# ------------------------------------------------------------- scene next to the config


def test_scene_is_found_next_to_the_config_not_in_the_current_directory(tmp_path: Path
                                                                         ) -> None:
    from tampbt.tamp.config import read_config

    folder = tmp_path / "task"
    folder.mkdir()
    config = _rearrange(folder)
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "scene.xml").write_text("<scene/>")  # a decoy in the current directory
    cwd = os.getcwd()
    try:
        os.chdir(other)
        assert read_config(config).scene == str(folder / "scene.xml")
        (folder / "scene.xml").unlink()
        with pytest.raises(InputError) as info:
            read_config(config)
    finally:
        os.chdir(cwd)
    text = config.read_text()
    assert info.value.file == str(config)
    assert info.value.line == _line_of(text, "<files")
    assert "scene file not found: scene.xml" in info.value.message
    assert str(folder / "scene.xml") in info.value.message


def test_missing_scene_through_the_cli_names_the_config_line(tmp_path: Path) -> None:
    config = _rearrange(tmp_path)
    (tmp_path / "scene.xml").unlink()
    line = _line_of(config.read_text(), "<files")
    assert_one_line_error(run_cli("plan", str(config), "-o", str(tmp_path / "out")),
                          f"{config}:{line}:", "scene file not found", "relative to the "
                          "configuration")


def test_builtin_scene_name_still_works(tmp_path: Path) -> None:
    from tampbt.tamp.config import read_config

    config = _rearrange(tmp_path)
    config.write_text(config.read_text().replace('scene="scene.xml"', 'scene="panda-table"'))
    assert read_config(config).scene == "panda-table"


# --------------------------------------------------------------------- XML entities

_ENTITY_DOCTYPE = '<!DOCTYPE {root} [\n  <!ENTITY big "0.5 0 0.645">\n]>\n'


@pytest.mark.parametrize("kind", ["scene", "config", "tree"])
def test_xml_entities_are_refused_with_the_line(tmp_path: Path, kind: str) -> None:
    folder = tmp_path / "task"
    folder.mkdir()
    config = _rearrange(folder)
    tree = folder / "tree.xml"
    tree.write_text('<?xml version="1.0"?>\n<root BTCPP_format="4">\n<BehaviorTree ID="M">'
                    '<AlwaysSuccess/></BehaviorTree></root>\n')
    target = {"scene": folder / "scene.xml", "config": config, "tree": tree}[kind]
    root = {"scene": "scene", "config": "tamp", "tree": "root"}[kind]
    lines = target.read_text().splitlines(keepends=True)
    lines.insert(1, _ENTITY_DOCTYPE.format(root=root))  # the ENTITY is on line 3
    target.write_text("".join(lines))
    args = {"scene": ("snapshot", str(target), "-o", str(tmp_path / "a.png")),
            "config": ("plan", str(config), "-o", str(tmp_path / "out")),
            "tree": ("render", str(tree), "-o", str(tmp_path / "a.png"))}[kind]
    result = run_cli(*args)
    if kind == "tree":  # behavior tree files take no DOCTYPE at all (as before)
        assert_one_line_error(result, f"{target}:2:", "document type declarations are refused")
    else:
        assert_one_line_error(result, f"{target}:3:", "XML entities are refused", "big")
    assert "Forbidden(" not in result.stderr


# ------------------------------------------------------- render refuses unloadable trees

_TREE = ('<?xml version="1.0"?>\n<root BTCPP_format="4" main_tree_to_execute="Main">\n'
         '<BehaviorTree ID="Main">\n<Sequence>\n{body}\n</Sequence>\n</BehaviorTree>\n'
         '<TreeNodesModel><Action ID="Grab"><input_port name="force"/></Action>'
         '</TreeNodesModel>\n</root>\n')


@pytest.mark.parametrize(("body", "needle"), [
    ("<Teleport/>", "Node not recognized: Teleport"),
    ("<SequenceStar><Grab/></SequenceStar>", "Node not recognized: SequenceStar"),
    ('<Grab force="1" colour="red"/>', "[colour]"),
    ("<Inverter/>", "must have exactly 1 child"),
    ('<SubTree ID="Nowhere"/>', "Can't find a tree with name: Nowhere"),
    ('<Script code="x := := 1"/>', "script"),
])
def test_render_refuses_trees_that_cannot_be_loaded(tmp_path: Path, body: str,
                                                    needle: str) -> None:
    tree = tmp_path / "tree.xml"
    tree.write_text(_TREE.format(body=body))
    png = tmp_path / "tree.png"
    line = assert_one_line_error(run_cli("render", str(tree), "-o", str(png)), f"{tree}:5:")
    assert needle.lower() in line.lower()
    assert not png.exists()


def test_render_draws_loadable_trees(tmp_path: Path) -> None:
    tree = tmp_path / "tree.xml"
    tree.write_text(_TREE.format(body='<Grab force="1"/>\n<AlwaysSuccess/>'))
    png = tmp_path / "tree.png"
    result = run_cli("render", str(tree), "-o", str(png))
    assert result.returncode == 0, result.stderr
    assert png.read_bytes()[:4] == b"\x89PNG"
    example = REPO / "src" / "tampbt" / "generate" / "examples" / "rearrange.xml"
    result = run_cli("render", str(example), "-o", str(tmp_path / "ex.svg"))
    assert result.returncode == 0, result.stderr


# ------------------------------------------------------------------ --json on bad input


def _json_error(result: subprocess.CompletedProcess[str]) -> dict:
    import json

    assert_one_line_error(result)
    payload = json.loads(result.stdout)
    assert payload["status"] == "error"
    assert set(payload) >= {"status", "message", "file", "line", "hint"}
    assert payload["message"] in result.stderr
    return payload


def test_json_error_object_for_every_command_with_json(tmp_path: Path) -> None:
    domain, problem = _pddl(tmp_path, _problem("cöla"))
    payload = _json_error(run_cli("plan-task", domain, problem, "--json"))
    assert (payload["file"], payload["line"], payload["column"]) == (problem, 3, 26)

    text = PANDA_TABLE.replace('mass="0.05"', 'mass="-1"', 1)
    scene = tmp_path / "scene.xml"
    scene.write_text(text)
    payload = _json_error(run_cli("plan-motion", str(scene), "--json"))
    assert payload["file"] == str(scene) and payload["line"] == _line_of(text, 'mass="-1"')

    config = _rearrange(tmp_path, text)
    for command in (("plan", str(config), "-o", str(tmp_path / "out")),
                    ("run", str(config), "--record", str(tmp_path / "rec"))):
        payload = _json_error(run_cli(*command, "--json"))
        assert payload["file"] == str(scene) and payload["line"] == _line_of(text, 'mass="-1"')
        assert "mass" in payload["message"]


def test_json_error_object_for_a_bad_flag() -> None:
    payload = _json_error(run_cli("plan-task", "d.pddl", "p.pddl", "--timeout", "-3",
                                  "--json"))
    assert "--timeout" in payload["message"] and payload["file"] is None
    assert run_cli("plan-task", "d.pddl", "p.pddl", "--timeout", "-3").stdout == ""


def test_configuration_flags_are_bounded_too(tmp_path: Path) -> None:
    png = tmp_path / "x.png"
    assert_one_line_error(run_cli("snapshot", "panda-table", "--at", "1e308,0,0,0,0,0,0",
                                  "-o", str(png)), "--at", "finite")
    assert not png.exists()
    assert_one_line_error(run_cli("plan-motion", "panda-table", "--to", "nan,0,0,0,0,0,0"),
                          "--to", "finite")
