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
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SUCCESS, NodeStatus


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
