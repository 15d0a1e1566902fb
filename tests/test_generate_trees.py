"""Behavior tree generation: structure, loading, encoded trajectories, templates, bad input."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import pytest

from tampbt.bt import Document, NodeKind, NodeModel, read_file, read_text
from tampbt.errors import InputError
from tampbt.generate import (
    CATALOGUE,
    NODES,
    OutputError,
    build_document,
    declaration_factory,
    generate_text,
    generate_trees,
    ground_conditions,
    pose_string,
)
from tampbt.generate import generator as generator_module
from tampbt.geometry.pose import Pose
from tampbt.motion.trajectory import Trajectory
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import ActionSolution, Motion, TampSolution
from tampbt.task.model import Plan
from tampbt.task.problem import PlanningTask, load_task

TASKS = Path(__file__).resolve().parents[1] / "src/tampbt/scenarios/tasks"
EXAMPLE = Path(__file__).resolve().parents[1] / "src/tampbt/generate/examples/rearrange.xml"


@pytest.fixture(scope="module")
def solved() -> tuple[TampSolution, PlanningTask]:
    problem = load_tamp_problem(TASKS / "rearrange_tamp.xml")
    return solve_tamp(problem), problem.task


@pytest.fixture(scope="module")
def out(solved, tmp_path_factory) -> Path:
    solution, task = solved
    path = tmp_path_factory.mktemp("gen") / "bt"
    generate_trees(solution, task, path)
    return path


def _custom_ids(doc: Document) -> set[str]:
    return {n.id for t in doc.trees.values() for n in t.root.walk()
            if n.subtree_id is None and n.id in NODES}


# ------------------------------------------------------------------ loading


def test_output_files_and_main_includes_the_others(solved, out) -> None:
    solution, _ = solved
    names = sorted(str(p.relative_to(out)) for p in out.rglob("*.xml"))
    assert names == sorted(["main.xml", "execute_plan.xml",
                            *[f"actions/{s.node_name}.xml" for s in solution.steps]])
    main = (out / "main.xml").read_text()
    for name in names:
        if name != "main.xml":
            assert f'<include path="{name}"/>' in main
    assert 'main_tree_to_execute="MainTree"' in main
    assert not list(out.parent.glob(".bt.*"))  # no temporary folder left behind


@pytest.mark.parametrize(("single_file", "fmt"), [(False, 4), (True, 4), (False, 3), (True, 3)])
def test_generated_trees_load_with_every_node_declared(solved, tmp_path, single_file,
                                                       fmt) -> None:
    solution, task = solved
    result = generate_trees(solution, task, tmp_path / "bt", single_file=single_file,
                            format=fmt)
    assert result.main == tmp_path / "bt" / "main.xml"
    assert len(result.files) == (1 if single_file else 2 + len(solution.steps))
    tree = declaration_factory().create_tree_from_file(result.main)
    assert tree.root is not None
    doc = read_file(result.main)
    assert doc.format == fmt and doc.main_tree_id == "MainTree"
    assert set(doc.trees) == {"MainTree", "TaskLevelBehavior", "ExecuteActionPlan",
                              *(s.node_name for s in solution.steps)}
    # Every custom node used is in the catalogue and declared (with its ports) in the
    # TreeNodesModel of the file that uses it; every SubTree is declared too.
    for path in result.files:
        text = path.read_text()
        part = read_text(text, file=path, base_dir=path.parent)
        own = read_text(text.replace("<include", "<!-- include").replace('.xml"/>',
                                                                        '.xml"/> -->'))
        for node_id in _custom_ids(own):
            model = part.node_models[node_id]
            assert [p.name for p in model.ports] == sorted(p.name for p in NODES[node_id].ports)
        for tree_id in own.trees:
            if tree_id != "MainTree":
                assert tree_id in part.subtree_models
        assert "<Action ID=" not in text.split("<TreeNodesModel>")[0]
        assert "<Condition ID=" not in text.split("<TreeNodesModel>")[0]


def test_generate_text_matches_written_files(solved, out) -> None:
    solution, task = solved
    files = generate_text(solution, task)
    assert next(iter(files)) == "main.xml"
    for rel, text in files.items():
        assert (out / rel).read_text(encoding="utf-8") == text


STEP_PORTS = [("step", "input", int), ("last", "input", bool)]


def test_catalogue_is_exactly_the_specified_nodes() -> None:
    spec = {
        "PlanConsistent": [("plan_step", "output", int), ("reason", "output", str)],
        "ReplanTasks": [("reason", "input", str)],
        "GoalReached": [],
        "ObjectAtPose": [("object", "input", str), ("pose", "input", str),
                         ("tolerance", "input", float)],
        "IsHolding": [("object", "input", str)],
        "HandEmpty": [],
        "ObjectInRegion": [("object", "input", str), ("region", "input", str)],
        "RobotAtRegion": [("region", "input", str)],
        "StateHolds": [("literals", "input", str)],
        "ReplanMotion": [("step", "input", int)],
        "FollowTrajectory": [("trajectory", "input", str), *STEP_PORTS],
        "CloseGripper": [("object", "input", str), *STEP_PORTS],
        "OpenGripper": [("object", "input", str), *STEP_PORTS],
    }
    assert {n.id: [(p.name, p.direction, p.type) for p in n.ports] for n in CATALOGUE} == spec
    conditions = {"PlanConsistent", "GoalReached", "ObjectAtPose", "IsHolding", "HandEmpty",
                  "ObjectInRegion", "RobotAtRegion", "StateHolds"}
    assert {n.id for n in CATALOGUE if n.kind is NodeKind.CONDITION} == conditions
    assert NODES["ObjectAtPose"].port("tolerance").default == 0.02
    factory = declaration_factory()
    for node in CATALOGUE:
        manifest = factory.manifests[node.id]
        assert manifest.kind is node.kind
        assert list(manifest.ports) == [p.name for p in node.ports]


# ------------------------------------------------------------------ content


def test_every_encoded_trajectory_decodes_to_the_planned_one(solved, out) -> None:
    solution, _ = solved
    for step in solution.steps:
        doc = read_file(out / "actions" / f"{step.node_name}.xml")
        encoded = [n.attributes["trajectory"] for n in doc.trees[step.node_name].root.walk()
                   if n.id == "FollowTrajectory"]
        planned = step.trajectories()
        assert len(encoded) == len(planned) > 0
        for text, trajectory in zip(encoded, planned, strict=True):
            decoded = Trajectory.decode(text)
            assert decoded == trajectory  # bit-exact: tuples of float64 compared with ==
            assert decoded.array().tobytes() == trajectory.array().tobytes()


def test_execute_action_plan_order_equals_the_plan(solved, out) -> None:
    solution, _ = solved
    doc = read_file(out / "main.xml")
    root = doc.trees["ExecuteActionPlan"].root
    assert (root.id, root.name) == ("ReactiveSequence", "execute_action_plan")
    by_name = {s.node_name: s for s in solution.steps}
    called = []
    for index, child in enumerate(root.children, start=1):
        assert child.subtree_id == child.name
        assert child.attributes["_autoremap"] == "true"
        assert child.attributes["_successIf"] == f"plan_step > {index}"
        assert child.attributes["_while"] == f"plan_step <= {index + 1}"
        called.append(by_name[child.subtree_id].action)
        assert by_name[child.subtree_id].index == index
    assert tuple(called) == solution.plan.actions
    assert "plan_step &gt; 1" in (out / "execute_plan.xml").read_text()


def test_task_level_behavior_structure(out) -> None:
    doc = read_file(out / "main.xml")
    main = doc.trees["MainTree"].root
    assert (main.subtree_id, main.attributes.get("_autoremap")) == ("TaskLevelBehavior", "true")
    root = doc.trees["TaskLevelBehavior"].root
    assert (root.id, root.name) == ("ReactiveSequence", "task_level_behavior")
    pre, post = root.children
    assert (pre.id, pre.name) == ("Fallback", "task_precondition")
    assert [(c.id, c.attributes) for c in pre.children] == [
        ("PlanConsistent", {"name": "plan_consistent", "plan_step": "{plan_step}",
                            "reason": "{replan_reason}"}),
        ("ReplanTasks", {"name": "replan_tasks", "reason": "{replan_reason}"})]
    assert (post.id, post.name) == ("ReactiveFallback", "task_postcondition")
    assert post.children[0].id == "GoalReached"
    assert post.children[1].subtree_id == "ExecuteActionPlan"
    assert post.children[1].attributes["_autoremap"] == "true"


def _check(n: NodeModel, node_id: str, attributes: dict[str, str], n_children: int) -> None:
    assert n.id == node_id
    assert n.attributes == attributes
    assert len(n.children) == n_children


def test_pick_action_level_behavior_node_by_node(solved, out) -> None:
    solution, _ = solved
    step = next(s for s in solution.steps if s.kind == "pick")
    assert step.object is not None and step.nominal_pose is not None
    doc = read_file(out / "actions" / f"{step.node_name}.xml")
    assert list(doc.trees) == [step.node_name]
    root = doc.trees[step.node_name].root
    _check(root, "ReactiveSequence", {"name": step.node_name}, 2)
    pre, post = root.children
    _check(pre, "Fallback", {"name": "precondition"}, 2)
    pose = pose_string(step.nominal_pose)
    _check(pre.children[0], "ObjectAtPose", {"name": "object_at_nominal_pose",
                                             "object": step.object, "pose": pose,
                                             "tolerance": "0.02"}, 0)
    values = [float(v) for v in pose.split()]
    assert values == [*step.nominal_pose.position, *step.nominal_pose.quaternion]
    _check(pre.children[1], "ReplanMotion", {"name": "replan_motion",
                                             "step": str(step.index)}, 0)
    _check(post, "Fallback", {"name": "postcondition"}, 2)
    _check(post.children[0], "IsHolding", {"name": "is_holding", "object": step.object}, 0)
    action = post.children[1]
    _check(action, "Sequence", {"name": "pick"}, len(step.motions))
    assert [m.name for m in step.motions] == ["reach", "approach", "close", "lift", "retreat"]
    # each motion names its step (by port: no node path is parsed), the last one says so
    last = {"last": "true"}
    for i, (node, motion) in enumerate(zip(action.children, step.motions, strict=True)):
        ports = {"step": str(step.index), **(last if i == len(step.motions) - 1 else {})}
        if motion.group == "gripper":
            _check(node, "CloseGripper", {"name": "close_gripper", "object": step.object,
                                          **ports}, 0)
        else:
            assert motion.trajectory is not None
            _check(node, "FollowTrajectory", {"name": motion.name,
                                              "trajectory": motion.trajectory.encode(),
                                              **ports}, 0)


def test_place_action_level_behavior(solved, out) -> None:
    solution, _ = solved
    step = next(s for s in solution.steps if s.kind == "place")
    root = read_file(out / "actions" / f"{step.node_name}.xml").trees[step.node_name].root
    pre, post = root.children
    assert [(c.id, c.attributes.get("object")) for c in pre.children] == [
        ("IsHolding", step.object), ("ReplanMotion", None)]
    assert post.children[0].attributes == {"name": "object_in_region", "object": step.object,
                                           "region": step.region}
    assert [c.id for c in post.children[1].children] == [
        "FollowTrajectory", "FollowTrajectory", "OpenGripper", "FollowTrajectory",
        "FollowTrajectory"]


# ------------------------------------------------------------------ move & generic


def _traj(n: int) -> Trajectory:
    return Trajectory(("x", "y", "theta"), tuple((0.1 * k, 0.0, 0.0) for k in range(n)),
                      tuple(0.5 * k for k in range(n)))


@pytest.fixture(scope="module")
def bartender() -> tuple[TampSolution, PlanningTask]:
    """A hand-made solution of the bartender domain: move (with a drive and without a base),
    pick, place, and a user-defined action kind."""
    task = load_task(TASKS / "bartender_domain.pddl", TASKS / "bartender_problem.pddl")
    drink = task.objects_of_type("drink")[0]
    robot = task.objects_of_type("robot")[0]
    places = task.objects_of_type("place")
    plan = Plan.parse(f"(move {robot} {places[0]} {places[1]})\n"
                      f"(pick {robot} {drink} {places[1]})\n"
                      f"(move {robot} {places[1]} {places[0]})")
    pose = Pose((1.0, 2.0, 0.8), (0.0, 0.0, 0.0, 1.0))
    steps = (
        ActionSolution(1, plan[0], "move", None, "at_shelf", None, None, None,
                       (Motion("drive", "base", _traj(4)),), base_goal="at_shelf"),
        ActionSolution(2, plan[1], "pick", drink, None, "side", None, pose,
                       (Motion("reach", "arm", _traj(3)), Motion("close", "gripper", None),
                        Motion("retreat", "arm", _traj(2))), grasps=drink),
        ActionSolution(3, plan[2], "move", None, "at_counter", None, None, None, (),
                       base_goal="at_counter"),
    )
    return TampSolution("bartender_tamp.xml", plan, steps, task.init), task


def test_move_behavior_uses_base_regions_and_always_success_without_base(bartender) -> None:
    solution, task = bartender
    doc = build_document(solution, task)
    first = doc.trees["MOVE1"].root
    assert [c.attributes for c in first.children[0].children] == [
        {"name": "robot_at_start", "region": ""}, {"name": "replan_motion", "step": "1"}]
    assert first.children[1].children[0].attributes == {"name": "robot_at_target",
                                                        "region": "at_shelf"}
    drive = first.children[1].children[1]
    assert (drive.id, drive.name) == ("Sequence", "move")
    assert [(c.id, c.name) for c in drive.children] == [("FollowTrajectory", "drive")]
    last = doc.trees["MOVE3"].root
    assert last.children[0].children[0].attributes["region"] == "at_shelf"
    assert [c.id for c in last.children[1].children[1].children] == ["AlwaysSuccess"]
    declaration_factory().create_tree_from_document(doc)


def test_generic_template_for_arm_and_user_kinds_from_the_pddl(bartender, tmp_path) -> None:
    solution, task = bartender
    step = replace(solution.steps[1], kind="arm")
    doc = build_document(replace(solution, steps=(solution.steps[0], step,
                                                  solution.steps[2])), task)
    root = doc.trees[step.node_name].root
    pre = root.children[0].children[0]
    post = root.children[1].children[0]
    robot, drink, place = step.action.args
    assert (pre.id, pre.attributes["literals"]) == (
        "StateHolds", f"(robot-at {robot} {place}) (on {drink} {place}) (hand-empty {robot})")
    assert (post.id, post.attributes["literals"]) == (
        "StateHolds", f"(holding {robot} {drink}) (not (on {drink} {place})) "
                      f"(not (hand-empty {robot}))")
    assert root.children[1].children[1].name == "arm"
    assert ground_conditions(task, step.action) == (
        pre.attributes["literals"], post.attributes["literals"])
    # A user-defined kind with its own template (here: the generic one, copied).
    generic = (Path(generator_module.__file__).parent / "templates" / "generic.xml").read_text()
    (tmp_path / "serve.xml").write_text(generic.replace('name="${kind}"', 'name="serve ${arg_d}"'))
    serve = replace(solution.steps[1], kind="serve")
    doc = build_document(replace(solution, steps=(solution.steps[0], serve,
                                                  solution.steps[2])), task,
                         templates_dir=tmp_path)
    assert doc.trees[serve.node_name].root.children[1].children[1].name == f"serve {drink}"


# ------------------------------------------------------------------ templates


def test_user_template_folder_overrides_a_template(solved, tmp_path) -> None:
    solution, task = solved
    builtin = (Path(generator_module.__file__).parent / "templates" / "pick.xml").read_text()
    custom = builtin.replace('tolerance="0.02"', 'tolerance="0.005"').replace(
        '<Sequence name="pick">', '<Sequence name="careful pick of ${object}">')
    (tmp_path / "templates").mkdir()
    (tmp_path / "templates" / "pick.xml").write_text(custom)
    result = generate_trees(solution, task, tmp_path / "bt", templates_dir=tmp_path / "templates")
    step = next(s for s in solution.steps if s.kind == "pick")
    root = read_file(result.main).trees[step.node_name].root
    assert root.children[0].children[0].attributes["tolerance"] == "0.005"
    assert root.children[1].children[1].name == f"careful pick of {step.object}"
    place = next(s for s in solution.steps if s.kind == "place")  # not overridden
    assert read_file(result.main).trees[place.node_name].root.children[1].children[1].name == \
        "place"
    declaration_factory().create_tree_from_file(result.main)


def test_template_errors_name_the_template_and_placeholder(solved, tmp_path) -> None:
    solution, task = solved
    (tmp_path / "pick.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="${tree_id}">\n'
        '<Sequence><IsHolding object="${objekt}"/><Motions/></Sequence>'
        "</BehaviorTree></root>")
    with pytest.raises(InputError, match=r"unknown placeholder \$\{objekt\}") as info:
        generate_text(solution, task, templates_dir=tmp_path)
    assert info.value.file is not None and info.value.file.endswith("pick.xml")
    assert info.value.line == 2
    (tmp_path / "pick.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="${tree_id}">'
        '<Sequence><IsHolding object="${object}"/><Robot/><Motions/></Sequence>'
        "</BehaviorTree></root>")
    with pytest.raises(InputError, match="'Robot' is neither a built-in nor in the node"):
        generate_text(solution, task, templates_dir=tmp_path)
    (tmp_path / "pick.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="${tree_id}">'
        '<IsHolding object="${object}"/></BehaviorTree></root>')
    with pytest.raises(InputError, match="no <Motions/> element"):
        generate_text(solution, task, templates_dir=tmp_path)
    # A node of the user's own, declared in the template's TreeNodesModel, is fine.
    (tmp_path / "pick.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="${tree_id}">'
        '<Sequence><Beep name="beep" tone="440"/><Motions/></Sequence></BehaviorTree>'
        '<TreeNodesModel><Action ID="Beep"><input_port name="tone"/></Action>'
        "</TreeNodesModel></root>")
    text = generate_text(solution, task, templates_dir=tmp_path)
    pick = next(s for s in solution.steps if s.kind == "pick")
    assert '<Action ID="Beep">' in text[f"actions/{pick.node_name}.xml"]
    with pytest.raises(InputError, match="templates folder"):
        generate_text(solution, task, templates_dir=tmp_path / "missing")


def test_example_is_current_and_renders(solved, tmp_path) -> None:
    solution, task = solved
    assert EXAMPLE.is_file()
    doc = read_file(EXAMPLE)
    declaration_factory().create_tree_from_document(doc)
    assert set(doc.trees) == set(build_document(solution, task).trees)
    from tampbt.bt import to_graphviz

    assert "ExecuteActionPlan" in to_graphviz(doc).source


# ------------------------------------------------------------------ bad input


def test_kind_without_template_is_one_clear_error(solved, tmp_path) -> None:
    solution, task = solved
    steps = list(solution.steps)
    steps[1] = replace(steps[1], kind="teleport")
    steps[3] = replace(steps[3], kind="teleport")
    bad = replace(solution, steps=tuple(steps))
    with pytest.raises(InputError) as info:
        generate_trees(bad, task, tmp_path / "bt")
    message = str(info.value)
    assert "no Action Level Behavior template for action kind 'teleport'" in message
    assert steps[1].node_name in message and steps[3].node_name in message
    assert "teleport.xml" not in message or "<kind>.xml" in message
    assert not (tmp_path / "bt").exists()


def test_solution_not_matching_its_plan_is_rejected(solved) -> None:
    solution, task = solved
    with pytest.raises(InputError, match="plan's step 1"):
        generate_text(replace(solution, plan=Plan(tuple(reversed(solution.plan)))), task)
    with pytest.raises(InputError, match="step"):
        generate_text(replace(solution, steps=solution.steps[:-1]), task)
    with pytest.raises(InputError, match="format"):
        generate_text(solution, task, format=5)


def test_missing_value_names_the_step(solved) -> None:
    solution, task = solved
    steps = list(solution.steps)
    steps[0] = replace(steps[0], nominal_pose=None)
    with pytest.raises(InputError, match=r"PICK1 .* has no value for \$\{pose\}"):
        generate_text(replace(solution, steps=tuple(steps)), task)


def test_unwritable_output_folder_is_a_clear_error(solved, tmp_path) -> None:
    solution, task = solved
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    with pytest.raises(OutputError, match="cannot write to output folder"):
        generate_trees(solution, task, blocker / "bt")
    with pytest.raises(OutputError, match="is not a folder"):
        generate_trees(solution, task, blocker)
    if os.geteuid() != 0:  # root can write anywhere
        locked = tmp_path / "locked"
        locked.mkdir()
        locked.chmod(0o500)
        try:
            with pytest.raises(OutputError):
                generate_trees(solution, task, locked / "bt")
        finally:
            locked.chmod(0o700)
        assert list(locked.iterdir()) == []


def test_failure_while_writing_leaves_nothing_half_written(solved, tmp_path, monkeypatch) -> None:
    solution, task = solved
    calls = []
    fail_at = [3]
    real = generator_module._write_file

    def flaky(path: Path, text: str) -> None:
        calls.append(path)
        if len(calls) == fail_at[0]:
            raise OSError(28, "No space left on device")
        real(path, text)

    monkeypatch.setattr(generator_module, "_write_file", flaky)
    with pytest.raises(OutputError, match="No space left"):
        generate_trees(solution, task, tmp_path / "bt")
    assert list(tmp_path.iterdir()) == []  # neither the folder nor a temporary one
    # An existing output folder (with other outputs in it) is left exactly as it was.
    monkeypatch.setattr(generator_module, "_write_file", real)
    first = generate_trees(solution, task, tmp_path / "bt")
    (tmp_path / "bt" / "solution.json").write_text("{}")
    before = {p: p.read_bytes() for p in (tmp_path / "bt").rglob("*") if p.is_file()}
    calls.clear()
    fail_at[0] = 1
    monkeypatch.setattr(generator_module, "_write_file", flaky)
    with pytest.raises(OutputError):
        generate_trees(solution, task, tmp_path / "bt", single_file=True)
    after = {p: p.read_bytes() for p in (tmp_path / "bt").rglob("*") if p.is_file()}
    assert after == before and first.main in after
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bt"]
    # A successful single-file run replaces the generated files, keeps the others.
    monkeypatch.setattr(generator_module, "_write_file", real)
    generate_trees(solution, task, tmp_path / "bt", single_file=True)
    assert sorted(str(p.relative_to(tmp_path / "bt")) for p in (tmp_path / "bt").rglob("*")) \
        == ["main.xml", "solution.json"]
