"""Ground actions and literals are parsed once, into the task package's types: when a
solution is made and when a node is built from its XML ports, never on a tick.

The StateHolds tests build real nodes from XML with the execution factory, bound to a real
context (the rearrange task's scene in the simulation, perceived with no noise).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.bt import Blackboard, NodeStatus
from tampbt.errors import InputError
from tampbt.execution.context import ExecutionContext
from tampbt.execution.nodes import StateHolds, execution_factory
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import ActionSolution, TampSolution
from tampbt.task import Atom, GroundAction, Literal, Plan, State, parse_literals

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
REARRANGE = TASKS / "rearrange_tamp.xml"
PLAN = ("(pick panda cube_red table)", "(place panda cube_red shelf_left)")


# ---------------------------------------------------------------------- the parser
def test_parse_literals() -> None:
    assert parse_literals("(in cube_red table) (NOT (Hand-Empty panda))  (= a a)") == (
        Literal(Atom("in", ("cube_red", "table"))),
        Literal(Atom("hand-empty", ("panda",)), False),
        Literal(Atom("=", ("a", "a"))))
    assert parse_literals("") == () == parse_literals("  \n ")
    assert Literal.parse("(not (p))") == Literal(Atom("p"), False)


@pytest.mark.parametrize(("text", "message"), [
    ("(in cube_red table", "unclosed '(' at character 1"),
    ("in cube_red table", "'in' outside parentheses"),
    ("(p a) x", "'x' outside parentheses (a literal is '(p a b)' or '(not (p a b))') at "
                "character 7"),
    ("(p a))", "a ')' without its '(' at character 6"),
    ("()", "an empty '()'"),
    ("(p (q a))", "a nested term in an atom at character 4"),
    ("(not (p a) (q b))", "'(not' takes one atom and ')' at character 12"),
    ("(not p)", "'(not' takes one atom '(not (p a b))'"),
    ("(not (p a)", "'(not' takes one atom and ')' at the end"),
    ("(in ?i table)", "a variable '?i' (literals are ground)"),
])
def test_malformed_literals_say_what_and_where(text: str, message: str) -> None:
    with pytest.raises(ValueError, match="^" + message.replace("(", r"\(").replace(
            ")", r"\)").replace("?", r"\?")):
        parse_literals(text)


names = st.from_regex(r"[a-z][a-z0-9_-]{0,6}", fullmatch=True).filter(lambda s: s != "not")
literals = st.builds(lambda p, args, positive: Literal(Atom(p, tuple(args)), positive),
                     names, st.lists(names, max_size=3), st.booleans())


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(literals, max_size=5), st.sampled_from([" ", "  ", "\n", "\t "]))
def test_written_literals_parse_back(written: list[Literal], sep: str) -> None:
    text = sep.join(str(lit) for lit in written)
    assert parse_literals(text) == tuple(written)
    assert parse_literals(text.upper()) == tuple(written)  # PDDL is case-insensitive


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.text(alphabet="() not?abx-\n", max_size=30))
def test_any_text_parses_or_is_a_value_error(text: str) -> None:
    try:
        parsed = parse_literals(text)
    except ValueError as error:
        assert repr(text) in str(error)
    else:  # what parses writes back to the same literals
        assert parse_literals(" ".join(str(lit) for lit in parsed)) == parsed


# ---------------------------------------------------------------------- solutions
def _solution() -> TampSolution:
    plan = Plan.parse("\n".join(PLAN))
    steps = tuple(ActionSolution(index=i, action=a, kind=kind,
                                 object="cube_red", region=None, grasp=None, grasp_pose=None,
                                 nominal_pose=None, motions=())
                  for i, (a, kind) in enumerate(zip(plan, ("pick", "place"), strict=True),
                                                start=1))
    return TampSolution(config_path=str(REARRANGE), plan=plan, steps=steps,
                        initial_state=State.of(["(hand-empty panda)", "(in cube_red table)"]))


def test_a_solution_holds_typed_values_and_records_text() -> None:
    solution = _solution()
    assert solution.plan.actions == (
        GroundAction("pick", ("panda", "cube_red", "table")),
        GroundAction("place", ("panda", "cube_red", "shelf_left")))
    assert solution.steps[0].action == solution.plan[0]
    assert [s.node_name for s in solution.steps] == ["PICK1", "PLACE2"]
    record = json.loads(solution.to_json())  # the record is text
    assert record["plan"] == [str(a) for a in solution.plan]
    assert record["steps"][0]["action"] == "(pick panda cube_red table)"
    assert record["initial_state"] == ["(hand-empty panda)", "(in cube_red table)"]
    record["plan"][0] = record["plan"][0].upper()  # read back lower-cased, as PDDL is
    record["steps"][0]["action"] = record["steps"][0]["action"].upper()
    again = TampSolution.from_json(json.dumps(record))
    assert again == solution and again.plan == solution.plan
    assert again.initial_state == solution.initial_state
    with pytest.raises(TypeError, match="GroundAction"):
        ActionSolution(index=1, action="(pick panda cube_red table)",  # type: ignore[arg-type]
                       kind="pick", object=None, region=None, grasp=None, grasp_pose=None,
                       nominal_pose=None, motions=())


# ---------------------------------------------------------------------- StateHolds nodes
@pytest.fixture(scope="module")
def ctx(tmp_path_factory: pytest.TempPathFactory):
    problem = load_tamp_problem(REARRANGE)
    backend = SimBackend(problem.scene, seed=0)
    manager = TampManager(problem, progress=lambda message: None)
    context = ExecutionContext(problem, _solution(), backend,
                               SimPerception(backend, seed=0), manager,
                               tmp_path_factory.mktemp("run"))
    yield context
    backend.close()
    manager.close()


def _tree_xml(literals: str) -> str:
    return ('<root BTCPP_format="4" main_tree_to_execute="T">\n'
            '  <BehaviorTree ID="T">\n'
            '    <Sequence name="check">\n'
            f'      <StateHolds name="holds" literals="{literals}"/>\n'
            '    </Sequence>\n'
            '  </BehaviorTree>\n'
            '</root>\n')


def _state_holds(tree) -> StateHolds:
    node = next(n for n in tree.nodes if isinstance(n, StateHolds))
    assert isinstance(node, StateHolds)
    return node


def test_the_context_reads_the_parsed_plan(ctx: ExecutionContext) -> None:
    assert ctx.cursor.plan is ctx.cursor.solution.plan
    assert ctx.cursor.action(2) is ctx.cursor.solution.plan[1]


@pytest.mark.parametrize(("literals", "status"), [
    ("(in cube_red table) (hand-empty panda) (not (holding panda cube_red))",
     NodeStatus.SUCCESS),
    ("(in cube_red shelf_left)", NodeStatus.FAILURE),
    ("(not (in cube_blue table))", NodeStatus.FAILURE),
    ("(= table table) (not (= table shelf_left))", NodeStatus.SUCCESS),  # not in a state
    ("", NodeStatus.SUCCESS),
])
def test_state_holds_parses_at_load_and_ticks_on_the_perceived_state(
        ctx: ExecutionContext, literals: str, status: NodeStatus) -> None:
    tree = execution_factory(ctx).create_tree_from_text(_tree_xml(literals))
    node = _state_holds(tree)
    parsed = node._literals._value  # parsed by the constructor, before any tick
    assert parsed == parse_literals(literals)
    for _ in range(3):
        ctx.tick += 1
        assert tree.tick_once() is status
        assert node._literals._value is parsed  # the same tuple: not parsed again


@pytest.mark.parametrize(("literals", "message"), [
    ("(in cube_red table", "port literals: unclosed '(' at character 1"),
    ("(in cube_red)", "port literals: (in cube_red): 'in' takes 2 argument(s), got 1"),
    ("(on cube_red table)", "port literals: (on cube_red table): unknown predicate 'on' "
                            "(the domain has: in, holding, hand-empty)"),
    ("(in cube_rd table)", "port literals: (in cube_rd table): unknown object 'cube_rd'"),
])
def test_a_malformed_literal_in_a_hand_edited_tree_is_one_load_error(
        ctx: ExecutionContext, tmp_path: Path, literals: str, message: str) -> None:
    path = tmp_path / "edited.xml"
    path.write_text(_tree_xml(literals))
    with pytest.raises(InputError) as caught:
        execution_factory(ctx).create_tree_from_file(path)
    error = caught.value
    assert error.file == str(path) and error.line == 4  # the StateHolds element
    assert error.message.startswith(f"cannot create node 'holds': {message}")
    assert "\n" not in str(error)


def test_a_blackboard_literals_port_is_parsed_when_its_text_changes(
        ctx: ExecutionContext) -> None:
    blackboard = Blackboard.create()
    blackboard.set("wanted", "(in cube_red table)")
    tree = execution_factory(ctx).create_tree_from_text(_tree_xml("{wanted}"), blackboard)
    node = _state_holds(tree)
    assert node._literals._value is None  # nothing to parse before the first tick
    ctx.tick += 1
    assert tree.tick_once() is NodeStatus.SUCCESS
    first = node._literals._value
    ctx.tick += 1
    assert tree.tick_once() is NodeStatus.SUCCESS
    assert node._literals._value is first
    blackboard.set("wanted", "(in cube_red shelf_right)")
    ctx.tick += 1
    assert tree.tick_once() is NodeStatus.FAILURE
    assert node._literals._value == parse_literals("(in cube_red shelf_right)")
