"""The tick machinery's shortcuts keep BT.CPP's behaviour: per-class method copies, the
blackboard's lookup cache, the typed set_output shortcut, the shared timer thread, the
Switch's parse memo, the one-comparison script path and the inlined status resets."""

from __future__ import annotations

import time
from typing import ClassVar

import pytest

from tampbt.bt import Blackboard, Factory
from tampbt.bt.blackboard import BlackboardError
from tampbt.bt.controls import switch_cases_match
from tampbt.bt.node import (
    ConditionNode,
    PortError,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
    input_port,
    output_port,
)
from tampbt.bt.script import Environment, Script, ScriptError
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, NodeStatus


class Ok(SyncActionNode):
    def tick(self) -> NodeStatus:
        return SUCCESS


class Yes(ConditionNode):
    def tick(self) -> NodeStatus:
        return SUCCESS


class Twice(StatefulActionNode):
    def on_start(self) -> NodeStatus:
        return RUNNING

    def on_running(self) -> NodeStatus:
        return SUCCESS


class Write(SyncActionNode):
    ports = (output_port("out"),)
    value: object = 7

    def tick(self) -> NodeStatus:
        self.set_output("out", type(self).value)
        return SUCCESS


class Read(SyncActionNode):
    ports = (input_port("value", int),)
    seen: ClassVar[list[object]] = []

    def tick(self) -> NodeStatus:
        Read.seen.append(self.get_input("value"))
        return SUCCESS


def factory() -> Factory:
    f = Factory()
    for cls in (Ok, Yes, Twice, Write, Read):
        f.register(cls)
    return f


def tree_xml(body: str, *subtrees: str) -> str:
    extra = "".join(subtrees)
    return (f'<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">'
            f"{body}</BehaviorTree>{extra}</root>")


def transitions(tree) -> list[tuple[str, str, str]]:
    events: list[tuple[str, str, str]] = []
    tree.subscribe(lambda _t, node, prev, st: events.append((node.name, prev.name, st.name)))
    return events


# -- per-class copies of execute_tick / tick ----------------------------------------------
def test_each_class_gets_its_own_copy_of_the_inherited_tick_methods() -> None:
    assert Ok.execute_tick is not SyncActionNode.execute_tick
    assert Yes.execute_tick is not TreeNode.execute_tick
    assert Twice.tick is not StatefulActionNode.tick
    assert Ok.execute_tick.__code__ is not SyncActionNode.execute_tick.__code__
    assert Ok.execute_tick.__qualname__ == SyncActionNode.execute_tick.__qualname__
    # a class's own definition is kept as written
    assert "tick" in Ok.__dict__ and Ok.tick.__qualname__ == "Ok.tick"


def test_copied_methods_behave_as_the_originals() -> None:
    class Bad(SyncActionNode):
        def tick(self) -> NodeStatus:
            return RUNNING

    f = factory()
    f.register(Bad)
    tree = f.create_tree_from_text(tree_xml('<Sequence><Ok/><Yes/><Twice/></Sequence>'))
    events = transitions(tree)
    assert tree.tick_once() is RUNNING
    assert tree.tick_once() is SUCCESS
    assert ("Twice", "RUNNING", "SUCCESS") in events
    bad = f.create_tree_from_text(tree_xml("<Bad/>"))
    with pytest.raises(Exception, match="SyncActionNode MUST never return RUNNING"):
        bad.tick_once()


# -- blackboard lookup cache ----------------------------------------------------------------
def test_cached_lookups_follow_structural_changes() -> None:
    root = Blackboard()
    child = Blackboard(root)
    root.set("x", 1)
    assert child.get_entry("x") is None  # not remapped, no autoremap
    child.autoremap = True  # changes how keys resolve: the cache is dropped
    assert child.get_entry("x") is root.get_entry("x")
    child.set("x", 2)  # local write through autoremap lands in the parent
    assert root.get("x") == 2
    child._create_entry_impl("_private", None)
    assert child.get_entry("_private") is not None and root.get_entry("_private") is None
    root.unset("x")
    assert child.get_entry("x") is None
    child.add_subtree_remapping("y", "z")
    root.set("z", 5)
    assert child.get("y") == 5
    assert child.get_entry("@z") is root.get_entry("z")


def test_subtree_ports_see_a_remapped_entry_created_later() -> None:
    xml = tree_xml('<Sequence><SubTree ID="S" v="{goal}"/><Script code="goal:=3"/>'
                   '<SubTree ID="S" v="{goal}"/></Sequence>',
                   '<BehaviorTree ID="S"><Read value="{v}"/></BehaviorTree>')
    Read.seen = []
    tree = factory().create_tree_from_text(xml)
    with pytest.raises(Exception, match=r"goal|v"):
        tree.tick_once()
    tree.blackboard.set("goal", 1)
    Read.seen = []
    tree.halt_tree()
    assert tree.tick_once() is SUCCESS
    assert Read.seen == [1, 3]


# -- set_output shortcut ----------------------------------------------------------------------
def test_set_output_keeps_blackboard_typing() -> None:
    xml = tree_xml('<Sequence><Write out="{k}"/><Read value="{k}"/></Sequence>')
    f = factory()
    Read.seen = []
    Write.value = 7
    tree = f.create_tree_from_text(xml)
    tree.tick_once()
    tree.tick_once()
    entry = tree.blackboard.get_entry("k")
    assert entry is not None and entry.value == 7 and entry.sequence_id == 2
    assert Read.seen == [7, 7]
    # a value of another type is still checked (and converted or refused) by set()
    Write.value = 2.5
    with pytest.raises(Exception, match="type"):
        tree.tick_once()
    Write.value = "9"
    tree.halt_tree()
    tree.tick_once()
    assert tree.blackboard.get("k") == 9
    Write.value = 7


def test_set_output_into_a_typed_entry_of_another_type_is_refused() -> None:
    bb = Blackboard()
    bb.set("k", 1.5)
    with pytest.raises(BlackboardError):
        bb.set("k", "text")


# -- the shared timer thread ----------------------------------------------------------------
def test_timeout_fails_a_running_child_after_its_time_and_wakes_the_tree() -> None:
    f = factory()
    f.register_simple_action("Busy", lambda n: RUNNING)
    tree = f.create_tree_from_text(tree_xml('<Timeout msec="30"><Sleep msec="2000"/>'
                                            "</Timeout>"))
    start = time.monotonic()
    assert tree.tick_once() is RUNNING
    assert tree.sleep(2.0)  # woken by the timer, well before 2 s
    assert tree.tick_once() is FAILURE
    assert time.monotonic() - start < 1.5
    assert all(n.status is IDLE for n in tree.nodes)


def test_timeouts_over_quick_children_arm_and_cancel_without_firing() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence>' + '<Timeout msec="20"><Ok/></Timeout>' * 50 + '</Sequence>'))
    for _ in range(200):
        assert tree.tick_once() is SUCCESS
    time.sleep(0.06)
    assert not tree.wake_up.pending  # every timer was cancelled before it fired


def test_delay_still_waits() -> None:
    tree = factory().create_tree_from_text(tree_xml('<Delay delay_msec="20"><Ok/></Delay>'))
    assert tree.tick_once() is RUNNING
    assert tree.tick_while_running(rate=1000, max_ticks=10_000) is SUCCESS


# -- Switch -----------------------------------------------------------------------------------
@pytest.mark.parametrize(("a", "b", "same"), [
    ("1", "1.0", True), ("1", "01", True), ("x", "x", True), ("x", "y", False),
    ("2", "2.0000000001", True), ("E", "3", True), ("E", "4", False), ("1e0", "1", True)])
def test_switch_comparison_with_and_without_memo(a: str, b: str, same: bool) -> None:
    memo: dict = {}
    assert switch_cases_match(a, b, {"E": 3}) is same
    assert switch_cases_match(a, b, {"E": 3}, memo) is same
    assert switch_cases_match(a, b, {"E": 3}, memo) is same  # from the memo


def test_switch_follows_a_changing_variable() -> None:
    xml = tree_xml('<Switch2 variable="{v}" case_1="1" case_2="two">'
                   '<Script code="r:=1"/><Script code="r:=2"/><Script code="r:=0"/></Switch2>')
    tree = factory().create_tree_from_text(xml)
    for value, expected in [("1.0", 1), ("two", 2), ("3", 0), ("1", 1)]:
        tree.blackboard.set("v", value)
        tree.tick_once()
        assert tree.blackboard.get("r") == expected


# -- scripts: one comparison ------------------------------------------------------------------
@pytest.mark.parametrize(("source", "expected"), [
    ("a > 1", True), ("a == 3", True), ("a != 3", False), ("a <= 2.5", False),
    ("f == 0.1", True), ("t == 1", True), ("s > 2", True), ("s == 'abc'", False),
    ("1 < a < 5", True), ("1 < a < 2", False)])
def test_single_comparisons_match_the_chain_semantics(source: str, expected: bool) -> None:
    bb = Blackboard()
    bb.set("a", 3)
    bb.set("f", 0.1)
    bb.set("t", True)
    bb.set("s", "3")
    assert Script(source).evaluate_bool(Environment(bb, {})) is expected


def test_single_comparison_errors_are_unchanged() -> None:
    bb = Blackboard()
    bb.create_entry("empty")
    bb.set("s", "abc")
    env = Environment(bb, {})
    with pytest.raises(ScriptError, match="left operand of the operator"):
        Script("empty > 1").evaluate_bool(env)
    with pytest.raises(ScriptError, match="string to number"):
        Script("s > 1").evaluate_bool(env)


# -- inlined resets: transitions in BT.CPP's order ----------------------------------------------
def test_decorators_reset_their_child_before_reporting() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Inverter name="inv"><Inverter name="inner"><Ok name="ok"/></Inverter>'
        '</Inverter><ForceSuccess name="fs"><AlwaysFailure name="no"/></ForceSuccess>'
        '<RetryUntilSuccessful name="retry" num_attempts="2"><Ok name="ok2"/>'
        '</RetryUntilSuccessful></Sequence>'))
    events = transitions(tree)
    assert tree.tick_once() is SUCCESS
    order = [e for e in events if e[0] != "Sequence"]
    assert order[:6] == [("inv", "IDLE", "RUNNING"), ("inner", "IDLE", "RUNNING"),
                         ("ok", "IDLE", "SUCCESS"), ("ok", "SUCCESS", "IDLE"),
                         ("inner", "RUNNING", "FAILURE"), ("inner", "FAILURE", "IDLE")]
    assert ("inv", "RUNNING", "SUCCESS") in order
    assert order.index(("no", "FAILURE", "IDLE")) < order.index(("fs", "RUNNING", "SUCCESS"))
    assert all(n.status is IDLE for n in tree.nodes)


def test_reactive_sequence_halts_only_the_children_that_ran() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<ReactiveSequence><Yes name="c"/><Twice name="t"/><Ok name="after"/>'
        '</ReactiveSequence>'))
    events = transitions(tree)
    assert tree.tick_once() is RUNNING
    assert ("c", "SUCCESS", "IDLE") in events  # halted while t runs
    assert not [e for e in events if e[0] == "after"]
    assert tree.tick_once() is SUCCESS
    assert all(n.status is IDLE for n in tree.nodes)


def test_get_input_reports_a_missing_entry() -> None:
    tree = factory().create_tree_from_text(tree_xml('<Read value="{nothing}"/>'))
    with pytest.raises(Exception, match="nothing"):
        tree.tick_once()
    node = tree.nodes[0]
    with pytest.raises(PortError):
        node.get_input("value")
    assert node.get_input("value", 4) == 4


# -- parents running a child's execute_tick inline (TreeNode._inl, ControlNode._plan) --------
def test_inline_flag_follows_hooks_observers_and_overrides() -> None:
    class OwnExecute(SyncActionNode):
        def execute_tick(self) -> NodeStatus:
            return super().execute_tick()

        def tick(self) -> NodeStatus:
            return SUCCESS

    f = factory()
    f.register(OwnExecute)
    tree = f.create_tree_from_text(tree_xml(
        '<Sequence><Ok name="a"/><Ok name="b" _skipIf="false"/><OwnExecute name="c"/>'
        '<Inverter name="d"><Ok/></Inverter></Sequence>'))
    a, b, c, d = (tree.find_nodes(name)[0] for name in "abcd")
    assert a._inl and d._inl and not b._inl and not c._inl
    assert b._inline_tick() is not None  # pre-conditions only: ticked through _checked_tick
    assert c._inline_tick() is None  # its own execute_tick is called
    a.set_pre_tick_function(lambda n: None)
    assert not a._inl and a._inline_tick() is None
    a.set_pre_tick_function(None)
    assert a._inl
    unsubscribe = a.subscribe(lambda *args: None)
    assert not a._inl
    unsubscribe()
    assert a._inl


def test_observers_and_hooks_added_after_a_tick_are_honoured() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Ok name="a"/><Yes name="b"/><Twice name="t"/></Sequence>'))
    assert tree.tick_once() is RUNNING  # the plan of the Sequence is built
    seen: list[tuple[str, str, str]] = []
    b = tree.find_nodes("b")[0]
    b.subscribe(lambda _t, node, prev, st: seen.append((node.name, prev.name, st.name)))
    assert tree.tick_once() is SUCCESS  # resumes at t: b is not ticked, only reset
    assert seen == [("b", "SUCCESS", "IDLE")]
    tree.find_nodes("a")[0].set_pre_tick_function(lambda n: FAILURE)
    assert tree.tick_once() is FAILURE  # the hook replaced a's tick: b not reached
    assert seen == [("b", "SUCCESS", "IDLE")]
    assert all(n.status is IDLE for n in tree.nodes)


def test_a_child_added_after_a_tick_is_ticked() -> None:
    from tampbt.bt.node import NodeConfig

    tree = factory().create_tree_from_text(tree_xml('<Sequence><Ok/></Sequence>'))
    assert tree.tick_once() is SUCCESS
    root = tree.root
    extra = Write("extra", NodeConfig(tree.blackboard, output_ports={"out": "{late}"}))
    root.add_child(extra)
    assert tree.tick_once() is SUCCESS
    assert tree.blackboard.get("late") == 7


def test_inline_ticks_wrap_exceptions_as_execute_tick_does() -> None:
    from tampbt.bt.node import NodeExecutionError

    class Boom(SyncActionNode):
        def tick(self) -> NodeStatus:
            raise ValueError("boom")

    class Named(SyncActionNode):
        def tick(self) -> NodeStatus:
            raise NodeExecutionError("mine", node_path="elsewhere")

    f = factory()
    f.register(Boom)
    f.register(Named)
    for body in ('<Sequence><Ok/><Boom name="b"/></Sequence>', '<Inverter><Boom name="b"/>'
                 '</Inverter>', '<ReactiveFallback><AlwaysFailure/><Boom name="b"/>'
                 '</ReactiveFallback>', '<Boom name="b"/>'):
        tree = f.create_tree_from_text(tree_xml(body))
        with pytest.raises(NodeExecutionError, match="ValueError: boom") as info:
            tree.tick_once()
        assert info.value.node_path == "b" and isinstance(info.value.__cause__, ValueError)
    tree = f.create_tree_from_text(tree_xml('<Fallback><Named/></Fallback>'))
    with pytest.raises(NodeExecutionError, match="mine") as info:
        tree.tick_once()
    assert info.value.node_path == "elsewhere"


def test_a_user_decorator_that_leaves_its_child_completed_still_gets_it_reset() -> None:
    from tampbt.bt.decorators import Inverter

    class KeepsChild(Inverter):
        def tick(self) -> NodeStatus:
            assert self.child is not None
            return self.child.execute_tick()  # no reset: DecoratorNode.execute_tick's job

    f = factory()
    f.register(KeepsChild)
    assert not KeepsChild._RESETS_CHILD and not KeepsChild._INLINE
    tree = f.create_tree_from_text(tree_xml('<Sequence><KeepsChild><Ok name="ok"/>'
                                            '</KeepsChild><Yes/></Sequence>'))
    events = transitions(tree)
    assert tree.tick_once() is SUCCESS
    assert events.index(("ok", "SUCCESS", "IDLE")) < events.index(("Yes", "IDLE", "SUCCESS"))


# -- pre-conditions of a node that has nothing else (TreeNode._checked_tick) --------------------
@pytest.mark.parametrize(("attrs", "status", "ticked"), [
    ('_successIf="k &gt; 1"', SUCCESS, False), ('_failureIf="k == 2"', FAILURE, False),
    ('_skipIf="k &gt;= 2"', SUCCESS, False), ('_while="k &lt; 2"', SUCCESS, False),
    ('_successIf="k &gt; 5" _while="k &lt;= 2"', SUCCESS, True),
    ('_failureIf="k == 1"', SUCCESS, True)])
def test_pre_conditions_decide_or_let_the_node_tick(attrs: str, status: NodeStatus,
                                                     ticked: bool) -> None:
    Read.seen = []
    tree = factory().create_tree_from_text(tree_xml(
        f'<Sequence><Script code="k:=2"/><Read value="3" {attrs}/></Sequence>'))
    assert tree.tick_once() is status
    assert Read.seen == ([3] if ticked else [])
    assert all(n.status is IDLE for n in tree.nodes)


def test_while_false_halts_a_running_node_with_pre_conditions_only() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Twice name="t" _while="go == 1"/><Ok/></Sequence>'))
    tree.blackboard.set("go", 1)
    assert tree.tick_once() is RUNNING
    tree.blackboard.set("go", 0)
    assert tree.tick_once() is SUCCESS  # t SKIPPED (halted), Ok runs
    assert tree.find_nodes("t")[0].status is IDLE


def test_pre_condition_errors_name_the_node() -> None:
    from tampbt.bt.node import NodeExecutionError

    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Ok name="n" _successIf="missing &gt; 1"/></Sequence>'))
    with pytest.raises(NodeExecutionError, match="missing") as info:
        tree.tick_once()
    assert info.value.node_path == "n"


# -- scripts: entries cached per variable ----------------------------------------------------
def test_cached_script_variables_see_replaced_and_remapped_entries() -> None:
    root = Blackboard()
    child = Blackboard(root)
    child.add_subtree_remapping("v", "outer")
    test = Script("v > 1").bool_function()
    value = Script("v + 0")
    env = Environment(child, {})
    with pytest.raises(ScriptError, match="Variable not found"):
        test(env)
    root.set("outer", 5)  # created after the first look-up
    assert test(env) is True and value(env)[0] == 5.0
    root.unset("outer")
    root.set("outer", 0)  # another entry under the same key
    assert test(env) is False and value(env)[0] == 0.0
    other = Blackboard()
    other.set("v", 9)  # the same script on another blackboard
    assert test(Environment(other, {})) is True and test(env) is False
    assert test(Environment(child, {"v": 7})) is True  # an enum wins over the entry
    root.unset("outer")
    root.set("outer", "text")  # not a number: the full evaluation, its conversion
    with pytest.raises(ScriptError, match="string to number"):
        test(env)


# -- Switch: the match of each value memoised when no case reads the blackboard ---------------
def test_switch_with_a_blackboard_case_is_not_memoised() -> None:
    xml = tree_xml('<Switch2 variable="{v}" case_1="{c}" case_2="b">'
                   '<Script code="r:=1"/><Script code="r:=2"/><Script code="r:=0"/></Switch2>')
    tree = factory().create_tree_from_text(xml)
    switch = tree.root
    assert switch._matches is None
    tree.blackboard.set("v", "a")
    for case, expected in [("a", 1), ("z", 0), ("a", 1)]:
        tree.blackboard.set("c", case)
        tree.tick_once()
        assert tree.blackboard.get("r") == expected
    literal = factory().create_tree_from_text(tree_xml(
        '<Switch2 variable="{v}" case_1="a" case_2="b"><Ok/><Ok/><Ok/></Switch2>'))
    literal.blackboard.set("v", "b")
    literal.tick_once()
    assert literal.root._matches == {"b": 1}


# -- Timeout: the timer is armed only for a child still running ------------------------------
def test_timeout_arms_its_timer_only_when_the_child_keeps_running() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Timeout name="q" msec="50"><Ok/></Timeout>'
        '<Timeout name="s" msec="500"><Twice/></Timeout></Sequence>'))
    assert tree.tick_once() is RUNNING
    assert tree.find_nodes("q")[0]._timer is None
    assert tree.find_nodes("s")[0]._timer is not None
    assert tree.tick_once() is SUCCESS
    assert tree.find_nodes("s")[0]._timer is None


def test_timeout_expired_during_the_first_tick_fails_at_the_next() -> None:
    class Slow(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            time.sleep(0.03)
            return RUNNING

        def on_running(self) -> NodeStatus:
            return RUNNING

    f = factory()
    f.register(Slow)
    tree = f.create_tree_from_text(tree_xml('<Timeout msec="5"><Slow/></Timeout>'))
    assert tree.tick_exactly_once() is RUNNING
    assert tree.wake_up.pending  # as if the timer had fired during the tick
    assert tree.tick_exactly_once() is FAILURE
    assert all(n.status is IDLE for n in tree.nodes)


def test_a_variable_test_follows_every_new_value() -> None:
    bb = Blackboard()
    bb.set("x", 1)
    env = Environment(bb, {})
    above = Script("x > 1").bool_function()
    within = Script("x <= 2").bool_function()
    same = Script("x == 2").bool_function()
    seen = []
    for value in (1, 2, 2, 1, 3, 10**20):
        bb.set("x", value)
        seen.append((above(env), within(env), same(env)))
    assert seen == [(False, True, False), (True, True, True), (True, True, True),
                    (False, True, False), (True, False, False), (True, False, False)]
    bb.get_entry("x").value = 0  # written behind the blackboard's back: still seen
    assert above(env) is False
    entry = bb.get_entry("x")
    entry.value, entry.tag = True, "bool"  # not a number for scripts: the full evaluation
    assert above(env) is Script("x > 1").evaluate_bool(env)


def test_pre_conditions_on_one_variable_decide_from_its_current_value() -> None:
    from tampbt.bt.node import NodeExecutionError

    Read.seen = []
    xml = tree_xml('<Sequence><Read name="r" value="1" _successIf="k &gt; 2" '
                   '_failureIf="k == 0" _while="k &gt;= -5"/></Sequence>')
    tree = factory().create_tree_from_text(xml)
    node = tree.find_nodes("r")[0]
    assert node._pre_d != node._pre_status  # decided from k's value
    bb = tree.blackboard
    expected = {1: (SUCCESS, True), 3: (SUCCESS, False), 0: (FAILURE, False),
                -9: (SKIPPED, False), 2.5: (SUCCESS, False), 2.0: (SUCCESS, True)}
    for values in ((1, 1, 3, 0, -9, 1, 3, 3), (2.5, 2.0, 2.0, 0.0 + 2.5)):
        bb.unset("k")
        for value in values:
            bb.set("k", value)
            Read.seen = []
            status, ticked = expected[value]
            assert tree.tick_once() is status, value
            assert Read.seen == ([1] if ticked else []), value
    bb.unset("k")
    bb.set("k", "1")  # a string: compared as a number by the full evaluation
    assert tree.tick_once() is SUCCESS
    bb.unset("k")
    with pytest.raises(NodeExecutionError, match="Variable not found: k"):
        tree.tick_once()
    tree.root.halt_node()
    enum_factory = factory()
    enum_factory.register_scripting_enum("k", 4)  # an enum of that name wins
    enum_tree = enum_factory.create_tree_from_text(xml)
    enum_tree.blackboard.set("k", 1)
    Read.seen = []
    assert enum_tree.tick_once() is SUCCESS and Read.seen == []  # 4 > 2


def test_pre_conditions_on_several_variables_are_evaluated_one_by_one() -> None:
    tree = factory().create_tree_from_text(tree_xml(
        '<Sequence><Ok name="o" _successIf="a &gt; 1" _failureIf="b &gt; 1"/></Sequence>'))
    node = tree.find_nodes("o")[0]
    assert node._pre_d == node._pre_status
    tree.blackboard.set("a", 0)
    tree.blackboard.set("b", 2)
    assert tree.tick_once() is FAILURE
    tree.blackboard.set("b", 0)
    assert tree.tick_once() is SUCCESS
