""".btlog files: tampbt's FileLogger2 against BehaviorTree.CPP 4.8.2's own FileLogger2.

The same tree is created and ticked the same number of times in both engines, with the
same scripted leaves; each engine's FileLogger2 writes a .btlog; both are parsed with
``read_btlog`` and must agree on the header (magic, protocol, the embedded tree with its
``_uid`` / ``_fullpath`` attributes, the TreeNodesModel) and on the (uid, status)
transitions, IDLE ones included. BT.CPP is driven through the ``behaviortreepy`` wheel
(bindings of BT.CPP 4.8.2; its ``FileLogger`` is FileLogger2); without it these tests
skip, and with ``TAMPBT_REQUIRE_BTCPP=1`` they fail instead.

Scripted leaves: ``Check`` (a condition) and ``Work`` (a stateful action) return the
statuses of the script named after the node's ``name``, one per call (onStart/onRunning
for ``Work``), the last one repeating; one cursor per name.
"""

from __future__ import annotations

import gc
import os
import struct
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element

import pytest
from defusedxml.ElementTree import fromstring
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import btcpp_harness, run_cli
from tampbt.bt import (
    ConditionNode,
    Factory,
    FileLogger2,
    NodeStatus,
    StatefulActionNode,
    TransitionRecorder,
    read_btlog,
)
from tampbt.bt.btlog import MAGIC, RECORD_SIZE, BtLog, encode_header, encode_transition
from tampbt.errors import InputError
from tampbt.generate.nodes import NODES, register_nodes

REQUIRED = os.environ.get("TAMPBT_REQUIRE_BTCPP", "") == "1"

try:
    import behaviortreepy as bp
except ImportError:  # pragma: no cover - depends on the environment
    bp = None

needs_btcpp = pytest.mark.skipif(
    bp is None and not REQUIRED,
    reason="behaviortreepy (BT.CPP 4.8.2 bindings, a dev dependency) is not installed")

# Built-in nodes of BT.CPP 4.8.2 tampbt does not implement: none since it has all 42 of
# 4.10; TryCatch came in BT.CPP 4.9.0, so 4.8.2's TreeNodesModel lacks it.
UNSUPPORTED_BUILTINS: set[str] = set()
NEWER_THAN_4_8_2 = {"TryCatch"}
# Port attributes tampbt writes differently: it has no unsigned type, names its enum type
# without the namespace and writes a double default as Python does, where BT.CPP uses
# std::to_string. (model ID, port, attribute) -> (BT.CPP's spelling, tampbt's).
def _cpp(name: str, *arguments: str) -> str:
    """A C++ template type as the demangler spells it (``> >``, never ``>>``)."""
    joined = ", ".join(arguments)
    return f"{name}<{joined}{' ' if joined.endswith('>') else ''}>"


_CXX11_STRING = _cpp("std::__cxx11::basic_string", "char", _cpp("std::char_traits", "char"),
                     _cpp("std::allocator", "char"))
SPELLINGS: dict[tuple[str, str, str], tuple[str | tuple[str, ...], str]] = {
    ("Delay", "delay_msec", "type"): ("unsigned int", "int"),
    ("Sleep", "msec", "type"): ("unsigned int", "int"),
    ("Timeout", "msec", "type"): ("unsigned int", "int"),
    ("Precondition", "else", "type"): ("BT::NodeStatus", "NodeStatus"),
    ("ObjectAtPose", "tolerance", "default"): ("0.020000", "0.02"),
    # 4.8.2 types a Loop's queue as its SharedQueue<T>; 4.10 (and tampbt) as any type,
    # since 4.10 also takes a vector, a string or another queue there
    # (the string's spelling depends on the compiler that built the wheel: both are seen)
    **{(f"Loop{name}", "queue", "type"): (
        tuple(_cpp("std::shared_ptr", _cpp("std::deque", item, _cpp("std::allocator", item)))
              for item in items), "BT::AnyTypeAllowed")
       for name, items in (("Int", ("int",)), ("Bool", ("bool",)), ("Double", ("double",)),
                           ("String", ("std::string", _CXX11_STRING)))},
}

S, F, R = "SUCCESS", "FAILURE", "RUNNING"


def _doc(*trees: str) -> str:
    return ('<root BTCPP_format="4" main_tree_to_execute="MainTree">'
            + "".join(trees) + "</root>")


CASES: dict[str, dict[str, Any]] = {
    "sequence_fallback": {
        "xml": _doc('<BehaviorTree ID="MainTree"><Sequence name="root">'
                    '<Check name="ready"/>'
                    '<Fallback name="get"><Check name="have"/><Work name="fetch"/></Fallback>'
                    '<SequenceWithMemory name="mem"><Work name="w1"/><Work name="w2"/>'
                    "</SequenceWithMemory></Sequence></BehaviorTree>"),
        "scripts": {"ready": [S], "have": [F, F, S], "fetch": [R, S], "w1": [R, S],
                    "w2": [F, R, S]},
        "ticks": 10,
    },
    "reactive_with_halt": {
        "xml": _doc('<BehaviorTree ID="MainTree"><ReactiveFallback name="top">'
                    '<ReactiveSequence name="guarded"><Check name="guard"/>'
                    '<Work name="long"/></ReactiveSequence>'
                    '<Work name="recover"/></ReactiveFallback></BehaviorTree>'),
        "scripts": {"guard": [S, S, S, F, F, S], "long": [R], "recover": [R, R, S]},
        "ticks": 9, "halt_after": 2, "continue_after_done": True,
    },
    "decorators": {
        "xml": _doc('<BehaviorTree ID="MainTree"><Sequence>'
                    '<Inverter><Check name="inv"/></Inverter>'
                    '<ForceSuccess><Check name="fs"/></ForceSuccess>'
                    '<Fallback><ForceFailure><Work name="ff"/></ForceFailure>'
                    '<AlwaysSuccess/></Fallback>'
                    '<RetryUntilSuccessful num_attempts="3"><Check name="retry"/>'
                    "</RetryUntilSuccessful>"
                    '<Repeat num_cycles="2"><Work name="rep"/></Repeat>'
                    '<RunOnce><Check name="once"/></RunOnce>'
                    '<Script code="x:=1"/>'
                    '<Precondition if="x == 1" else="FAILURE"><Work name="pre"/></Precondition>'
                    '<ForceSuccess><KeepRunningUntilFailure><Check name="krf"/>'
                    "</KeepRunningUntilFailure></ForceSuccess>"
                    "</Sequence></BehaviorTree>"),
        "scripts": {"inv": [F], "fs": [F], "ff": [R, S], "retry": [F, F, S], "rep": [R, S],
                    "once": [S], "pre": [R, S], "krf": [S, S, F]},
        "ticks": 12,
    },
    "pre_post_conditions": {
        "xml": _doc('<BehaviorTree ID="MainTree"><Sequence name="steps">'
                    '<Script code="step:=0"/>'
                    '<Work name="a" _skipIf="step &gt; 0" _onSuccess="step:=1"/>'
                    '<Work name="b" _while="step == 1" _post="step:=2"/>'
                    '<Check name="c" _successIf="step == 2"/>'
                    '<Check name="d" _failureIf="step != 2"/>'
                    '<Check name="e" _skipIf="step == 2"/>'
                    "</Sequence></BehaviorTree>"),
        "scripts": {"a": [R, S], "b": [R, R, S], "c": [F], "d": [S], "e": [F]},
        "ticks": 8,
    },
    "subtrees": {
        "xml": _doc('<BehaviorTree ID="MainTree"><Sequence name="main">'
                    "<Script code=\"target:='kitchen'\"/>"
                    '<SubTree ID="Go" name="go1" place="{target}"/>'
                    '<SubTree ID="Go" name="go2" place="hall"/>'
                    '<SubTree ID="Leaf" name="direct" _autoremap="true"/>'
                    "</Sequence></BehaviorTree>",
                    '<BehaviorTree ID="Go"><Fallback name="go">'
                    "<ScriptCondition code=\"place == 'kitchen'\"/>"
                    '<SubTree ID="Leaf" name="inner"/></Fallback></BehaviorTree>',
                    '<BehaviorTree ID="Leaf"><Work name="walk"/></BehaviorTree>'),
        "scripts": {"walk": [R, S]},
        "ticks": 8,
    },
    "parallel_and_branches": {
        "xml": _doc('<BehaviorTree ID="MainTree"><Sequence>'
                    '<Parallel success_count="2" failure_count="1">'
                    '<Work name="p1"/><Work name="p2"/><Work name="p3"/></Parallel>'
                    '<IfThenElse><Check name="if"/><Work name="then"/><Work name="else"/>'
                    "</IfThenElse>"
                    '<WhileDoElse><Check name="while"/><Work name="do"/>'
                    '<Work name="otherwise"/></WhileDoElse>'
                    "</Sequence></BehaviorTree>"),
        "scripts": {"p1": [R, R, S], "p2": [R, S], "p3": [R], "if": [F], "then": [S],
                    "else": [R, S], "while": [S, S, F], "do": [R], "otherwise": [S]},
        "ticks": 12,
    },
}


class _Scripts:
    """One cursor per node name; a call returns the next status name (the last repeats)."""

    def __init__(self, scripts: dict[str, list[str]]) -> None:
        self.scripts = scripts
        self.calls: dict[str, int] = {}

    def next(self, name: str) -> str:
        script = self.scripts[name]
        n = self.calls.get(name, 0)
        self.calls[name] = n + 1
        return script[min(n, len(script) - 1)]


def _drive(tick: Callable[[], Any], halt: Callable[[], None], case: dict[str, Any]) -> list[str]:
    """Tick as the case says; the root status names of every tick."""
    statuses = []
    for i in range(1, case["ticks"] + 1):
        status = tick().name
        statuses.append(status)
        if case.get("halt_after") == i:
            halt()
        if status in (S, F) and not case.get("continue_after_done", False):
            break
    return statuses


def _run_tampbt(case: dict[str, Any], path: Path) -> list[str]:
    scripts = _Scripts(case["scripts"])

    class Work(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return NodeStatus[scripts.next(self.name)]

        def on_running(self) -> NodeStatus:
            return NodeStatus[scripts.next(self.name)]

        def on_halted(self) -> None:
            pass

    class Check(ConditionNode):
        def tick(self) -> NodeStatus:
            return NodeStatus[scripts.next(self.name)]

    factory = Factory()
    factory.register(Work)
    factory.register(Check)
    tree = factory.create_tree_from_text(case["xml"])
    logger = FileLogger2(tree, path)
    try:
        return _drive(tree.tick_exactly_once, tree.halt_tree, case)
    finally:
        logger.close()


def _wait_for_records(path: Path, records: int) -> None:
    """Wait until BT.CPP's writer thread (it appends every 10 ms; its destructor may drop
    the last batch) has put the header and ``records`` records in ``path``, then a few
    periods more, so that any extra record shows up too."""
    deadline = time.monotonic() + 20  # a bound for a stuck writer, not a speed check

    def expected_size() -> int:
        data = path.read_bytes()
        if len(data) < len(MAGIC) + 5:
            return len(MAGIC) + 5
        (length,) = struct.unpack_from("<i", data, len(MAGIC) + 1)
        return len(MAGIC) + 5 + length + 8 + RECORD_SIZE * records

    while path.stat().st_size < expected_size() and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.05)


def _run_btcpp(case: dict[str, Any], path: Path, records: int) -> list[str]:
    """The same in BT.CPP, whose file has at least ``records`` records on return."""
    assert bp is not None
    scripts = _Scripts(case["scripts"])

    def step(node: Any) -> Any:
        return getattr(bp.NodeStatus, scripts.next(node.name()))

    factory = bp.BehaviorTreeFactory()
    factory.register_simple_condition("Check", step)
    factory.register_simple_stateful_action("Work", step, step, lambda node: None)
    tree = factory.create_tree_from_text(case["xml"])
    logger = bp.FileLogger(tree, str(path))
    statuses = _drive(tree.tick_exactly_once, tree.halt_tree, case)
    _wait_for_records(path, records)
    del logger
    gc.collect()
    return statuses


def _norm(element: Element) -> tuple[Any, ...]:
    """An element as a comparable value: whitespace and attribute order do not matter."""
    return (element.tag, tuple(sorted(element.attrib.items())), (element.text or "").strip(),
            tuple(_norm(child) for child in element))


def _models(root: Element) -> dict[str, tuple[Any, ...]]:
    """TreeNodesModel by ID; ports sorted by name (BT.CPP's order is a hash map's)."""
    [section] = root.findall("TreeNodesModel")
    models = {}
    for model in section:
        ports = sorted((_norm(p) for p in model), key=lambda p: dict(p[1])["name"])
        models[model.attrib["ID"]] = (model.tag, tuple(sorted(model.attrib.items())),
                                      tuple(ports))
    return models


def _respell(models: dict[str, tuple[Any, ...]], which: int,
             no_text: frozenset[str]) -> dict[str, tuple[Any, ...]]:
    """Known spellings replaced by BT.CPP's (``which``: 0 BT.CPP's file, 1 ours); port
    descriptions dropped for the models in ``no_text``."""
    out = {}
    for model_id, (tag, attrs, ports) in models.items():
        fixed = []
        for port_tag, port_attrs, text, children in ports:
            attributes = dict(port_attrs)
            for (model, port, attribute), (theirs, ours) in SPELLINGS.items():
                if (model, port) == (model_id, attributes["name"]):
                    accepted = theirs if isinstance(theirs, tuple) else (theirs,)
                    allowed = accepted if which == 0 else (*accepted, ours)
                    assert attributes.get(attribute) in allowed, (model_id, attributes)
                    attributes[attribute] = accepted[0]
            fixed.append((port_tag, tuple(sorted(attributes.items())),
                          "" if model_id in no_text else text, children))
        out[model_id] = (tag, attrs, tuple(fixed))
    return out


def _assert_same_header(ours: BtLog, theirs: BtLog, custom: set[str],
                        no_text: frozenset[str] = frozenset()) -> None:
    """The embedded XML: the same trees (uids, paths, ports, pre/post conditions), the
    same TreeNodesModel but for the built-ins tampbt lacks and the listed spellings."""
    for log in (ours, theirs):
        assert log.xml.startswith('<root BTCPP_format="4">') and log.xml.endswith("</root>\n")
    ours_root, theirs_root = fromstring(ours.xml), fromstring(theirs.xml)
    assert ours_root.attrib == theirs_root.attrib
    assert [_norm(t) for t in ours_root.findall("BehaviorTree")] == \
        [_norm(t) for t in theirs_root.findall("BehaviorTree")]
    assert [c.tag for c in ours_root] == [c.tag for c in theirs_root]
    assert ours_root[-1].tag == "TreeNodesModel"
    ours_models, theirs_models = _models(ours_root), _models(theirs_root)
    assert set(theirs_models) - set(ours_models) == UNSUPPORTED_BUILTINS
    assert set(ours_models) - set(theirs_models) == NEWER_THAN_4_8_2
    assert custom <= set(ours_models)
    assert {k: v for k, v in _respell(ours_models, 1, no_text).items()
            if k not in NEWER_THAN_4_8_2} == {
        k: v for k, v in _respell(theirs_models, 0, no_text).items()
        if k not in UNSUPPORTED_BUILTINS}


def _check_timestamps(log: BtLog, before_us: int, after_us: int) -> None:
    assert before_us <= log.first_timestamp_us <= after_us  # microseconds since the epoch
    deltas = [delta for delta, _, _ in log.transitions]
    assert deltas == sorted(deltas)
    assert all(0 <= d <= after_us - log.first_timestamp_us for d in deltas)


@needs_btcpp
@pytest.mark.parametrize("name", sorted(CASES))
def test_btlog_agrees_with_btcpp(name: str, tmp_path: Path) -> None:
    if bp is None:
        pytest.fail("TAMPBT_REQUIRE_BTCPP=1 but behaviortreepy is not installed")
    case = CASES[name]
    before = int(time.time() * 1e6)
    ours_statuses = _run_tampbt(case, tmp_path / "tampbt.btlog")
    ours = read_btlog(tmp_path / "tampbt.btlog")
    theirs_statuses = _run_btcpp(case, tmp_path / "btcpp.btlog", len(ours.transitions))
    after = int(time.time() * 1e6)
    theirs = read_btlog(tmp_path / "btcpp.btlog")
    assert ours_statuses == theirs_statuses

    # the same first bytes: magic and protocol
    head = len(MAGIC) + 1
    assert (tmp_path / "tampbt.btlog").read_bytes()[:head] == \
        (tmp_path / "btcpp.btlog").read_bytes()[:head] == MAGIC + b"\x01"
    _assert_same_header(ours, theirs, {"Check", "Work"})

    # the same transitions, IDLE ones included, in the same order
    assert [(uid, status) for _, uid, status in ours.transitions] == \
        [(uid, status) for _, uid, status in theirs.transitions]
    assert any(status is NodeStatus.IDLE for _, _, status in ours.transitions)
    # a skipped node keeps IDLE in both engines: SKIPPED is never logged ("e" is skipped:
    # its script would fail the sequence)
    assert all(status is not NodeStatus.SKIPPED for _, _, status in theirs.transitions)
    if name == "pre_post_conditions":
        assert ours_statuses[-1] == S
    for log in (ours, theirs):
        _check_timestamps(log, before, after)


@pytest.fixture(scope="module")
def harness() -> Path:
    """The C++ harness (conftest.btcpp_harness: skips when BT.CPP is not built)."""
    return btcpp_harness()


def test_generated_tree_btlog_agrees_with_btcpp(harness: Path, tmp_path: Path) -> None:
    """The bartender's generated main.xml (pre-conditions, SubTrees, trajectories in
    ports, the node catalogue's models), ticked once with every custom node SUCCESS and
    halted: the harness's FileLogger2 and tampbt's write the same header and transitions.
    (The wheel cannot load these trees: it registers nodes without ports.)"""
    result = run_cli("plan", "bartender", "-o", str(tmp_path / "plan"), timeout=300)
    assert result.returncode == 0, result.stderr
    main = tmp_path / "plan" / "main.xml"
    before = int(time.time() * 1e6)
    run = subprocess.run([str(harness), "btlog", str(main), str(tmp_path / "btcpp.btlog")],
                         capture_output=True, text=True, timeout=120, check=False)
    assert run.returncode == 0 and "-> SUCCESS" in run.stdout, run.stdout + run.stderr

    factory = Factory()
    register_nodes(factory, {node_id: (lambda node: NodeStatus.SUCCESS) for node_id in NODES})
    tree = factory.create_tree_from_file(main)
    logger = FileLogger2(tree, tmp_path / "tampbt.btlog")
    assert tree.tick_exactly_once() is NodeStatus.SUCCESS
    tree.halt_tree()
    logger.close()
    after = int(time.time() * 1e6)

    ours, theirs = read_btlog(tmp_path / "tampbt.btlog"), read_btlog(tmp_path / "btcpp.btlog")
    # the harness words some port descriptions its own way; ports themselves must agree
    _assert_same_header(ours, theirs, set(NODES), no_text=frozenset(NODES))
    assert "_successIf" in ours.xml and "_while" in ours.xml and "tj1:" in ours.xml
    assert [(uid, status) for _, uid, status in ours.transitions] == \
        [(uid, status) for _, uid, status in theirs.transitions]
    assert len(ours.transitions) > 10
    for log in (ours, theirs):
        _check_timestamps(log, before, after)


@needs_btcpp
def test_simple_action_transitions_agree_with_btcpp(tmp_path: Path) -> None:
    if bp is None:
        pytest.fail("TAMPBT_REQUIRE_BTCPP=1 but behaviortreepy is not installed")
    xml = _doc('<BehaviorTree ID="MainTree"><Sequence><Act name="a"/><Act name="b"/>'
               "</Sequence></BehaviorTree>")
    factory = Factory()
    factory.register_simple_action("Act", lambda node: NodeStatus.SUCCESS)
    tree = factory.create_tree_from_text(xml)
    recorder = TransitionRecorder(tree)
    tree.tick_exactly_once()
    ours = [(uid, status.name) for _, uid, _, _, status in recorder.transitions]
    recorder.close()
    assert bp is not None
    cpp_factory = bp.BehaviorTreeFactory()
    cpp_factory.register_simple_action("Act", lambda node: bp.NodeStatus.SUCCESS)
    cpp_tree = cpp_factory.create_tree_from_text(xml)
    logger = bp.FileLogger(cpp_tree, str(tmp_path / "btcpp.btlog"))
    cpp_tree.tick_exactly_once()
    _wait_for_records(tmp_path / "btcpp.btlog", len(ours))
    del logger
    gc.collect()
    theirs = [(uid, status.name) for _, uid, status in
              read_btlog(tmp_path / "btcpp.btlog").transitions]
    assert ours == theirs


def test_close_writes_everything_and_flush_is_live(tmp_path: Path) -> None:
    """flush() puts queued records in the file while the logger is open; the writer
    thread does so by itself within a few ms; close() writes the last ones."""
    factory = Factory()
    tree = factory.create_tree_from_text(_doc(
        '<BehaviorTree ID="MainTree"><Sequence><AlwaysSuccess/><AlwaysSuccess/></Sequence>'
        "</BehaviorTree>"))
    path = tmp_path / "live.btlog"
    logger = FileLogger2(tree, path)
    assert read_btlog(path).transitions == []  # the header is written at once
    tree.tick_exactly_once()
    logger.flush()
    first = read_btlog(path).transitions
    assert [status for _, _, status in first][:2] == [NodeStatus.RUNNING, NodeStatus.SUCCESS]
    tree.tick_exactly_once()
    deadline = time.monotonic() + 20  # a bound for a stuck writer, not a speed check
    while len(read_btlog(path).transitions) == len(first) and time.monotonic() < deadline:
        time.sleep(0.005)
    assert len(read_btlog(path).transitions) > len(first)
    tree.tick_exactly_once()
    writer = logger._writer
    assert writer is not None and writer.is_alive()
    logger.close()
    assert len(read_btlog(path).transitions) == 3 * len(first)
    assert not writer.is_alive()  # close() ends the writer thread


# ------------------------------------------------------------------ reader
def _file(xml: str, first: int, records: list[tuple[int, int, NodeStatus]]) -> bytes:
    return encode_header(xml, first) + b"".join(encode_transition(*r) for r in records)


_records = st.lists(st.tuples(st.integers(0, (1 << 48) - 1), st.integers(0, 0xFFFF),
                              st.sampled_from(list(NodeStatus))), max_size=40)


@settings(max_examples=200, deadline=None)
@given(xml=st.text(max_size=300), first=st.integers(-(1 << 63), (1 << 63) - 1),
       records=_records)
def test_read_btlog_round_trip(tmp_path_factory: pytest.TempPathFactory, xml: str,
                               first: int, records: list[tuple[int, int, NodeStatus]]) -> None:
    path = tmp_path_factory.mktemp("rt") / "x.btlog"
    path.write_bytes(_file(xml, first, records))
    log = read_btlog(path)
    assert tuple(log) == (xml, first, records)


@settings(max_examples=200, deadline=None)
@given(records=_records, cut=st.integers(0, 10_000))
def test_read_btlog_truncated_files(tmp_path_factory: pytest.TempPathFactory,
                                    records: list[tuple[int, int, NodeStatus]],
                                    cut: int) -> None:
    """A file cut anywhere: inside the header an InputError, after it a prefix of the
    records (a partial last record is one still being written)."""
    xml = '<root BTCPP_format="4"/>\n'
    data = _file(xml, 1_700_000_000_000_000, records)
    cut = min(cut, len(data))
    path = tmp_path_factory.mktemp("cut") / "x.btlog"
    path.write_bytes(data[:cut])
    header = len(encode_header(xml, 0))
    if cut < header:
        with pytest.raises(InputError):
            read_btlog(path)
    else:
        assert read_btlog(path).transitions == records[:(cut - header) // RECORD_SIZE]


@settings(max_examples=300, deadline=None)
@given(data=st.binary(max_size=200) | st.builds(lambda tail: MAGIC + tail,
                                                   st.binary(max_size=200)))
def test_read_btlog_garbage_is_an_input_error(tmp_path_factory: pytest.TempPathFactory,
                                              data: bytes) -> None:
    path = tmp_path_factory.mktemp("junk") / "x.btlog"
    path.write_bytes(data)
    try:
        read_btlog(path)
    except InputError as error:
        assert str(path) in str(error)


def test_read_btlog_messages(tmp_path: Path) -> None:
    path = tmp_path / "x.btlog"
    path.write_bytes(b"<root/>")
    with pytest.raises(InputError, match="not a BTCPP4-FileLogger2 file"):
        read_btlog(path)
    path.write_bytes(MAGIC + b"\x02" + struct.pack("<i", 0) + struct.pack("<q", 0))
    with pytest.raises(InputError, match="protocol 2 is not supported"):
        read_btlog(path)
    path.write_bytes(_file("<root/>", 0, []) + b"\0" * 8 + b"\x07")
    with pytest.raises(InputError, match="status 7"):
        read_btlog(path)
