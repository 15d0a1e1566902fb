"""Node API, scripting, ticking, halting, loggers, .btlog, runtime SubTree replacement,
rendering and the CLI."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import ClassVar

import pytest

from tampbt.bt import (
    Blackboard,
    CallbackLogger,
    ConditionNode,
    Factory,
    FileLogger2,
    JsonLinesLogger,
    NodeStatus,
    PortError,
    StatefulActionNode,
    SyncActionNode,
    TransitionRecorder,
    bidirectional_port,
    input_port,
    node,
    output_port,
    read_btlog,
    read_json_lines,
    read_text,
    render,
    run_script,
    subtree,
    tree_to_text,
)
from tampbt.bt.script import ScriptError
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS
from tampbt.cli import main as cli_main


class Counter(StatefulActionNode):
    """RUNNING for ``steps`` ticks, then SUCCESS; records callbacks."""

    ports = (input_port("steps", int, 2), output_port("done", int),
             bidirectional_port("log", list))
    calls: ClassVar[list[str]] = []

    def on_start(self) -> NodeStatus:
        self.count = 0
        Counter.calls.append(f"start:{self.name}")
        return RUNNING

    def on_running(self) -> NodeStatus:
        self.count += 1
        if self.count >= self.get_input("steps"):
            self.set_output("done", self.count)
            return SUCCESS
        return RUNNING

    def on_halted(self) -> None:
        Counter.calls.append(f"halted:{self.name}")


class IsReady(ConditionNode):
    ports = (input_port("flag", bool),)

    def tick(self) -> NodeStatus:
        return SUCCESS if self.get_input("flag") else FAILURE


class Echo(SyncActionNode):
    ports = (input_port("text", str), output_port("out", str))

    def tick(self) -> NodeStatus:
        self.set_output("out", self.get_input("text").upper())
        return SUCCESS


@pytest.fixture
def factory() -> Factory:
    Counter.calls = []
    f = Factory()
    f.register(Counter)
    f.register(IsReady, "Ready")
    f.register(Echo)
    return f


def xml(body: str, extra: str = "") -> str:
    return (f'<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">'
            f"{body}</BehaviorTree>{extra}</root>")


# ------------------------------------------------------------------------------ ports
def test_typed_ports_defaults_and_outputs(factory: Factory) -> None:
    bb = Blackboard()
    bb.set("flag", True)
    tree = factory.create_tree_from_text(xml(
        '<Sequence><Ready flag="{flag}"/><Counter name="c" done="{d}"/>'
        '<Echo text="hi" out="{o}"/></Sequence>'), bb)
    assert tree.tick_once() is RUNNING
    assert tree.tick_once() is RUNNING
    assert tree.tick_once() is SUCCESS
    assert bb.get("d") == 2 and bb.get("o") == "HI"
    assert bb.get_entry("d").tag == "int"


def test_literal_port_conversion_and_errors(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml('<Ready flag="{missing}"/>'))
    ready = tree.root
    with pytest.raises(PortError):
        ready.get_input("flag")
    assert ready.get_input("flag", default=False) is False
    with pytest.raises(PortError):
        ready.get_input("nope")
    tree = factory.create_tree_from_text(xml('<Ready flag="true"/>'))
    assert tree.tick_once() is SUCCESS


def test_simple_callables(factory: Factory) -> None:
    seen = []
    factory.register_simple_condition("Always", lambda n: True)
    factory.register_simple_action("Note", lambda n: seen.append(n.get_input("msg")) or SUCCESS,
                                   ports=[input_port("msg", str)])
    tree = factory.create_tree_from_text(xml('<Sequence><Always/><Note msg="x"/></Sequence>'))
    assert tree.tick_once() is SUCCESS and seen == ["x"]


def test_factories_are_independent(factory: Factory) -> None:
    other = Factory()
    assert "Counter" in factory.manifests and "Counter" not in other.manifests


def test_blackboards_are_per_tree(factory: Factory) -> None:
    a = factory.create_tree_from_text(xml('<Script code="x := 1"/>'))
    b = factory.create_tree_from_text(xml('<Script code="x := 2"/>'))
    a.tick_once()
    b.tick_once()
    assert a.blackboard.get("x") == 1 and b.blackboard.get("x") == 2


def test_root_blackboard_at_syntax(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml(
        '<SubTree ID="S"/>', '<BehaviorTree ID="S"><Echo text="a" out="{@shared}"/>'
        "</BehaviorTree>"))
    assert tree.tick_once() is SUCCESS
    assert tree.blackboard.get("shared") == "A"


# ----------------------------------------------------------------------------- scripts
@pytest.mark.parametrize(("code", "value", "tag"), [
    ("a := 1", 1, "long"),
    ("a := 1; a += 2", 3, "long"),
    ("a := 2; b := a * 2", 4.0, "double"),
    ("b := true", 1.0, "double"),
    ("b := 'x' + 'y'", "xy", "std::string"),
    ("b := 'v=' .. 3", "v=3", "std::string"),
    ("b := 3 > 2 ? 'yes' : 'no'", "yes", "std::string"),
    ("b := (1 + 2) * 3 - 4 / 2", 7.0, "double"),
    ("b := !(1 == 1) || 2 >= 2 && 1 != 0", 1.0, "double"),
    ("b := 0x10 | 1", 17.0, "double"),
    ("b := -3", -3.0, "double"),
    ("b := 1 < 2 < 3", 1.0, "double"),
])
def test_script_values(code: str, value: object, tag: str) -> None:
    bb = Blackboard()
    run_script(code, bb)
    key = "b" if "b :=" in code else "a"
    entry = bb.get_entry(key)
    assert entry.value == value and type(entry.value) is type(value)
    assert entry.tag == tag


def test_script_errors_and_enums() -> None:
    bb = Blackboard()
    with pytest.raises(ScriptError):
        run_script("x = 1", bb)  # = needs an existing entry
    with pytest.raises(ScriptError):
        run_script("y + 1", bb)
    run_script("i := 1", bb)
    with pytest.raises(ScriptError):
        run_script("i += 0.5", bb)  # int64 entry would be truncated
    assert run_script("c := RED", bb, {"RED": 2}) == 2.0
    bb.set("n", 5)
    run_script("n += 1", bb)
    assert bb.get_entry("n").tag == "int" and bb.get("n") == 6


def test_scripting_enum_in_tree(factory: Factory) -> None:
    factory.register_scripting_enum("GREEN", 3)
    tree = factory.create_tree_from_text(xml('<ScriptCondition code="GREEN == 3"/>'))
    assert tree.tick_once() is SUCCESS


# -------------------------------------------------------------------------- execution
def test_tick_while_running_and_rate(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml('<Counter steps="3"/>'))
    assert tree.tick_while_running() is SUCCESS
    tree = factory.create_tree_from_text(xml('<Counter steps="3"/>'))
    assert tree.tick_while_running(rate=1000.0) is SUCCESS
    tree = factory.create_tree_from_text(xml('<Counter steps="100"/>'))
    assert tree.tick_while_running(max_ticks=5) is RUNNING


def test_sleep_and_delay_wake_the_tree(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml(
        '<Sequence><Sleep msec="20"/><Delay delay_msec="10"><AlwaysSuccess/></Delay></Sequence>'))
    assert tree.tick_while_running(rate=2.0) is SUCCESS  # wake-ups cut the 0.5 s sleeps


def test_timeout_fires(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml('<Timeout msec="20"><Counter steps="1000000"/>'
                                             "</Timeout>"))
    assert tree.tick_while_running(rate=5.0) is FAILURE
    assert "halted:Counter" in Counter.calls


def test_halt_tree_calls_on_halted(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml('<Sequence><Counter name="a" steps="5"/></Sequence>'))
    assert tree.tick_once() is RUNNING
    tree.halt_tree()
    assert Counter.calls == ["start:a", "halted:a"]
    assert all(n.status is IDLE for n in tree.nodes)


def test_skipped_and_preconditions(factory: Factory) -> None:
    bb = Blackboard()
    bb.set("go", False)
    tree = factory.create_tree_from_text(xml('<Echo text="x" out="{o}" _skipIf="!go"/>'), bb)
    assert tree.tick_once() is SKIPPED
    assert bb.get("o", None) is None  # the skipped node never ran
    bb.set("go", True)
    assert tree.tick_once() is SUCCESS and bb.get("o") == "X"


def test_exceptions_name_the_node(factory: Factory) -> None:
    factory.register_simple_action("Boom", lambda n: 1 / 0)
    tree = factory.create_tree_from_text(xml('<Sequence><Boom name="b"/></Sequence>'))
    from tampbt.bt import NodeExecutionError

    with pytest.raises(NodeExecutionError) as info:
        tree.tick_once()
    assert info.value.node_path == "b"


# --------------------------------------------------- execution protocol, fast and slow path
# A node without pre/post conditions or pre-tick function takes execute_tick's fast path;
# leaves and decorators repeat the base body. Each rule is checked on both paths.
PLAIN = ""
WITH_POST = ' _onSuccess="post := 1"'
WITH_PRE = ' _failureIf="false"'


@pytest.mark.parametrize("attrs", [PLAIN, WITH_POST, WITH_PRE])
@pytest.mark.parametrize(("wrap", "returned"), [
    ("{}", None), ("{}", NodeStatus.IDLE), ("<Inverter>{}</Inverter>", None),
    ("<Inverter>{}</Inverter>", "SUCCESS"),
])
def test_a_tick_must_return_a_status(factory: Factory, attrs: str, wrap: str,
                                     returned: object) -> None:
    from tampbt.bt.node import LogicError

    factory.register_simple_action("Odd", lambda n: returned)
    factory.register_simple_condition("OddCond", lambda n: returned)
    for leaf in (f"<Odd{attrs}/>", f"<OddCond{attrs}/>"):
        tree = factory.create_tree_from_text(xml(wrap.format(leaf)))
        with pytest.raises(LogicError, match="returned"):
            tree.tick_once()


@pytest.mark.parametrize("attrs", [PLAIN, WITH_POST, WITH_PRE])
def test_sync_action_must_not_return_running(factory: Factory, attrs: str) -> None:
    from tampbt.bt.node import LogicError

    factory.register_simple_action("Spin", lambda n: RUNNING)
    tree = factory.create_tree_from_text(xml(f"<Sequence><Spin{attrs}/></Sequence>"))
    with pytest.raises(LogicError, match="never return RUNNING"):
        tree.tick_once()


def test_post_condition_alone_runs_on_success_and_failure(factory: Factory) -> None:
    bb = Blackboard()
    tree = factory.create_tree_from_text(xml(
        '<Sequence><AlwaysSuccess _onSuccess="ok := 1" _onFailure="bad := 1"/>'
        '<Inverter _post="inv := 2"><AlwaysSuccess/></Inverter></Sequence>'), bb)
    assert tree.tick_once() is FAILURE
    assert bb.get("ok") == 1 and bb.get("inv") == 2 and bb.get("bad", None) is None


@pytest.mark.parametrize("body", ["<Echo text='x' out='{o}'/>", "<Inverter><AlwaysFailure/>"
                                  "</Inverter>", "<Sequence><AlwaysSuccess/></Sequence>"])
def test_pre_tick_function_overrides_then_can_be_removed(factory: Factory, body: str) -> None:
    tree = factory.create_tree_from_text(xml(body))
    root = tree.root
    root.set_pre_tick_function(lambda n: FAILURE)
    assert tree.tick_once() is FAILURE
    root.set_pre_tick_function(lambda n: None)  # not SUCCESS/FAILURE: the node ticks
    assert tree.tick_once() is SUCCESS
    root.set_pre_tick_function(None)
    assert tree.tick_once() is SUCCESS


def test_transitions_of_controls_and_leaves_are_logged(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml(
        '<Fallback name="fb"><AlwaysFailure name="f"/>'
        '<Sequence name="s"><AlwaysSuccess name="a"/></Sequence></Fallback>'))
    recorder = TransitionRecorder(tree)
    assert tree.tick_once() is SUCCESS
    assert [(p, str(a), str(b)) for _, _, p, a, b in recorder.transitions] == [
        ("fb", "IDLE", "RUNNING"), ("f", "IDLE", "FAILURE"), ("s", "IDLE", "RUNNING"),
        ("a", "IDLE", "SUCCESS"), ("a", "SUCCESS", "IDLE"), ("s", "RUNNING", "SUCCESS"),
        ("f", "FAILURE", "IDLE"), ("s", "SUCCESS", "IDLE"), ("fb", "RUNNING", "SUCCESS"),
        ("fb", "SUCCESS", "IDLE")]


@pytest.mark.parametrize(("control", "first_tick"), [
    ("Sequence", SUCCESS), ("AsyncSequence", RUNNING), ("Fallback", FAILURE),
    ("AsyncFallback", RUNNING)])
def test_async_controls_yield_after_each_child(factory: Factory, control: str,
                                               first_tick: NodeStatus) -> None:
    leaf = "AlwaysSuccess" if "Sequence" in control else "AlwaysFailure"
    tree = factory.create_tree_from_text(xml(f"<{control}><{leaf}/><{leaf}/></{control}>"))
    assert tree.tick_exactly_once() is first_tick
    if first_tick is RUNNING:
        assert tree.wake_up.pending
        assert tree.tick_exactly_once() is (SUCCESS if "Sequence" in control else FAILURE)
    tree = factory.create_tree_from_text(xml(f"<{control}><{leaf}/><{leaf}/></{control}>"))
    assert tree.tick_once() is (SUCCESS if "Sequence" in control else FAILURE)


# ---------------------------------------------------------------------------- loggers
def test_no_logger_no_callbacks_then_logger_sees_subtrees(factory: Factory, tmp_path: Path
                                                         ) -> None:
    tree = factory.create_tree_from_text(xml(
        '<Sequence name="s"><SubTree ID="Sub" name="sub"/></Sequence>',
        '<BehaviorTree ID="Sub"><Counter name="inner" steps="1"/></BehaviorTree>'))
    assert all(n._obs == () for n in tree.nodes)
    recorder = TransitionRecorder(tree)
    seen = []
    cb = CallbackLogger(tree, lambda t, n, p, s: seen.append((n.path, s)), show_idle=False)
    stream = io.StringIO()
    jl = JsonLinesLogger(tree, stream)
    path = tmp_path / "trace.jsonl"
    jl_file = JsonLinesLogger(tree, path)
    tree.tick_while_running()
    assert ("sub/inner", RUNNING) in seen and all(s is not IDLE for _, s in seen)
    assert any(path_ == "sub/inner" for _, _, path_, _, _ in recorder.transitions)
    lines = [json.loads(line) for line in stream.getvalue().splitlines()]
    assert lines[0]["path"] == "s" and lines[0]["from"] == "IDLE" and lines[0]["to"] == "RUNNING"
    jl_file.close()
    strip = [{k: v for k, v in d.items() if k != "t"} for d in lines]
    assert [{k: v for k, v in d.items() if k != "t"} for d in read_json_lines(path)] == strip
    for logger in (recorder, cb, jl):
        logger.close()
    assert all(n._obs == () for n in tree.nodes)


def test_btlog_round_trip(factory: Factory, tmp_path: Path) -> None:
    tree = factory.create_tree_from_text(xml(
        '<Sequence name="s"><Counter name="c" steps="1"/><SubTree ID="Sub" name="sub"/>'
        "</Sequence>", '<BehaviorTree ID="Sub"><AlwaysSuccess name="ok"/></BehaviorTree>'))
    path = tmp_path / "run.btlog"
    logger = FileLogger2(tree, path)
    recorder = TransitionRecorder(tree)
    tree.tick_while_running()
    logger.close()
    log = read_btlog(path)
    assert path.read_bytes().startswith(b"BTCPP4-FileLogger2\x01")
    assert [(uid, status) for _, uid, status in log.transitions] == \
        [(uid, status) for _, uid, _, _, status in recorder.transitions]
    assert all(t >= 0 for t, _, _ in log.transitions)
    embedded = read_text(log.xml)
    assert set(embedded.trees) == {"Main", "Sub"}
    assert '_uid="2"' in log.xml and 'name="c"' in log.xml and '_fullpath="sub"' in log.xml
    assert "<TreeNodesModel>" in log.xml and 'ID="Counter"' in log.xml
    with pytest.raises(ValueError):
        FileLogger2(tree, tmp_path / "run.log")


# ------------------------------------------------------------------ runtime replacement
def test_replace_subtree_while_running(factory: Factory) -> None:
    bb = Blackboard()
    bb.set("target", "kitchen")
    tree = factory.create_tree_from_text(xml(
        '<Sequence name="root"><SubTree ID="Plan" name="plan" goal="{target}"/></Sequence>',
        '<BehaviorTree ID="Plan"><Sequence name="steps"><Counter name="old" steps="5"/>'
        "</Sequence></BehaviorTree>"), bb)
    recorder = TransitionRecorder(tree)
    assert tree.tick_once() is RUNNING
    new = ('<root BTCPP_format="4"><BehaviorTree ID="Plan"><Sequence name="steps2">'
           '<Echo name="new" text="{goal}" out="{goal}"/></Sequence></BehaviorTree></root>')
    assert tree.replace_subtree("Plan", new) == 1
    assert Counter.calls == ["start:old", "halted:old"]
    assert tree.node_by_path("plan/new").uid > 4
    assert tree.tick_once() is SUCCESS
    assert bb.get("target") == "KITCHEN"  # same remapping: goal -> target
    assert any(p == "plan/new" for _, _, p, _, _ in recorder.transitions)  # logger follows
    assert [s.instance_name for s in tree.subtrees] == ["", "plan"]
    # an invalid definition changes nothing
    with pytest.raises(Exception):  # noqa: B017 - any InputError
        tree.replace_subtree("Plan", node("Unknown"))
    assert tree.node_by_path("plan/new")


def test_replace_nested_subtrees_with_model(factory: Factory) -> None:
    tree = factory.create_tree_from_text(xml(
        '<SubTree ID="Outer" name="o"/>',
        '<BehaviorTree ID="Outer"><SubTree ID="Inner" name="i"/></BehaviorTree>'
        '<BehaviorTree ID="Inner"><AlwaysFailure/></BehaviorTree>'))
    assert tree.tick_once() is FAILURE
    replaced = tree.replace_subtree("Outer", node("Sequence", subtree("Inner", name="i2"),
                                                  node("AlwaysSuccess")))
    assert replaced == 1
    assert [s.instance_name for s in tree.subtrees] == ["", "o", "o/i2"]
    tree.replace_subtree("Inner", node("AlwaysSuccess"))
    assert tree.tick_once() is SUCCESS


# --------------------------------------------------------------------------- rendering
def test_text_and_graphviz_rendering(factory: Factory, tmp_path: Path) -> None:
    tree = factory.create_tree_from_text(xml(
        '<Fallback name="fb"><Ready name="r" flag="false"/><Counter name="c"/></Fallback>'))
    tree.tick_once()
    text = tree_to_text(tree)
    assert "? fb" in text and "└── ▶ c (Counter)  RUNNING" in text
    assert "├── " in text
    svg = render(tree, tmp_path / "t.svg").read_text()
    assert "<svg" in svg and "#ffd966" in svg  # RUNNING colour
    doc = read_text(xml('<Sequence name="s"><IsDoorOpen/><Open/></Sequence>'))
    out = render(doc, tmp_path / "t.dot").read_text()
    assert "→ s" in out and "ellipse" in out and "box" in out


def test_cli_render(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "tree.xml"
    src.write_text(xml('<Sequence><SubTree ID="S"/></Sequence>',
                       '<BehaviorTree ID="S"><Fallback><A/><B/></Fallback></BehaviorTree>'
                       '<TreeNodesModel><Action ID="A"/><Action ID="B"/></TreeNodesModel>'))
    assert cli_main(["render", str(src), "-o", str(tmp_path / "tree.png")]) == 0
    assert (tmp_path / "tree.png").read_bytes()[:4] == b"\x89PNG"
    assert cli_main(["render", str(src), "-o", str(tmp_path / "tree.svg")]) == 0
    bad = tmp_path / "bad.xml"
    bad.write_text("<root><BehaviorTree ID='M'><A></BehaviorTree></root>")
    assert cli_main(["render", str(bad), "-o", str(tmp_path / "x.png")]) == 2
    assert "bad.xml:1" in capsys.readouterr().err
