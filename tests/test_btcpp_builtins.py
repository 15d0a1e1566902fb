"""The BehaviorTree.CPP 4.10 built-ins added for issue 24, and the reader's parity with 4.10.

tests/test_btcpp_conformance.py replays every case of tests/data/btcpp-cases (traces
recorded from BT.CPP 4.10.0, README.md there) event by event; this file checks what a trace
does not show: that the cases cover every new node type, that each TreeNodesModel entry is
the one BT.CPP 4.10.0 writes (tree_nodes_model.xml, recorded with the harness's ``models``
mode), the line BT.CPP names when it refuses a file, the nesting limit, SequenceStar, and the
Python side of the queues.
"""

from __future__ import annotations

import copy
import json
import pickle
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from tampbt.bt import (
    FAILURE,
    RUNNING,
    SKIPPED,
    SUCCESS,
    Blackboard,
    Document,
    Factory,
    SharedQueue,
    node,
)
from tampbt.bt import types as T
from tampbt.bt.xml_reader import printed_element_lines, read_text
from tampbt.errors import InputError

CASES = Path(__file__).resolve().parent / "data" / "btcpp-cases"
NEW_BUILTINS = ("TryCatch", "Switch2", "Switch3", "Switch4", "Switch5", "Switch6", "LoopInt",
                "LoopBool", "LoopDouble", "LoopString", "WasEntryUpdated", "SkipUnlessUpdated",
                "WaitValueUpdate")
# Port attributes tampbt spells otherwise for built-ins older than issue 24: it has no
# unsigned type. (model ID, port, attribute) -> (BT.CPP 4.10.0's spelling, tampbt's).
SPELLINGS = {
    ("Delay", "delay_msec", "type"): ("unsigned int", "int"),
    ("Sleep", "msec", "type"): ("unsigned int", "int"),
    ("Timeout", "msec", "type"): ("unsigned int", "int"),
}


def _case_names() -> list[str]:
    return sorted(p.name[: -len(".input.json")] for p in CASES.glob("*.input.json"))


def _trace(name: str) -> dict[str, Any]:
    return json.loads((CASES / f"{name}.trace.json").read_text())


def _tags(xml: Path) -> set[str]:
    return {element.tag for element in ET.parse(xml).getroot().iter()}


# ---------------------------------------------------------------------------- coverage

def test_every_case_has_its_trace_recorded_from_4_10_0() -> None:
    names = _case_names()
    assert len(names) >= 13
    for name in names:
        assert (CASES / f"{name}.xml").is_file(), name
        trace = _trace(name)
        assert trace["btcpp_version"] == "4.10.0" and trace["case"] == name, name


@pytest.mark.parametrize("builtin", NEW_BUILTINS)
def test_each_new_builtin_has_cases(builtin: str) -> None:
    using = [n for n in _case_names() if builtin in _tags(CASES / f"{n}.xml")
             and "creation_error" not in _trace(n)]
    assert using, f"no case ticks {builtin}"


def test_the_user_tree_uses_every_new_builtin_and_ticks_as_in_btcpp() -> None:
    """every_new_builtin: a user tree with all 13 types; test_btcpp_conformance replays it
    event by event, here the root statuses are spelled out."""
    assert set(NEW_BUILTINS) <= _tags(CASES / "every_new_builtin.xml")
    trace = _trace("every_new_builtin")
    statuses = [t["root_status"] for t in trace["ticks"]]
    assert statuses == ["RUNNING"] * 4 + ["FAILURE"] + ["RUNNING"] * 6 + ["SUCCESS"] + \
        ["RUNNING"] * 4
    spec = json.loads((CASES / "every_new_builtin.input.json").read_text())
    from test_btcpp_conformance import replay

    replay(CASES, "every_new_builtin")  # raises on the first difference
    assert spec["ticks"] == len(statuses)


# ---------------------------------------------------------------------------- models

def _models(root: ET.Element) -> dict[str, tuple[Any, ...]]:
    [section] = root.findall("TreeNodesModel")
    out = {}
    for model in section:
        ports = sorted(((p.tag, tuple(sorted(p.attrib.items())), (p.text or "").strip())
                        for p in model), key=lambda p: dict(p[1])["name"])
        out[model.attrib["ID"]] = (model.tag, tuple(sorted(model.attrib.items())), tuple(ports))
    return out


def _respell(models: dict[str, tuple[Any, ...]]) -> dict[str, tuple[Any, ...]]:
    out = {}
    for model_id, (tag, attrs, ports) in models.items():
        fixed = []
        for port_tag, port_attrs, text in ports:
            attributes = dict(port_attrs)
            for (model, port, attribute), (theirs, ours) in SPELLINGS.items():
                if (model, port) == (model_id, attributes["name"]):
                    assert attributes.get(attribute) == ours, (model_id, attributes)
                    attributes[attribute] = theirs
            fixed.append((port_tag, tuple(sorted(attributes.items())), text))
        out[model_id] = (tag, attrs, tuple(fixed))
    return out


def test_tree_nodes_model_of_every_builtin_is_btcpp_4_10s() -> None:
    theirs = _models(ET.parse(CASES / "tree_nodes_model.xml").getroot())
    ours = _models(ET.fromstring(Factory().tree_nodes_model_xml(include_builtin=True)))
    assert set(ours) == set(theirs) and len(ours) == 42
    for builtin in NEW_BUILTINS:  # exactly, kinds, port types, defaults and descriptions
        assert ours[builtin] == theirs[builtin], builtin
    assert _respell(ours) == theirs


def test_new_builtins_are_builtin() -> None:
    factory = Factory()
    assert set(NEW_BUILTINS) <= factory.builtin_ids
    assert factory.tree_nodes_model_xml().count("ID=") == 0  # no custom node registered


# ---------------------------------------------------------------------------- reader parity

def _btcpp_line(error: InputError) -> int | None:
    """The line BT.CPP would name: the source line, unless the hint says otherwise."""
    found = re.search(r"BT\.CPP reports line (\d+)", error.hint or "")
    return int(found.group(1)) if found else error.line


def _creation_error_lines() -> list[str]:
    return [n for n in _case_names()
            if re.match(r"Error at line \d+", _trace(n).get("creation_error", ""))]


@pytest.mark.parametrize("name", _creation_error_lines())
def test_refused_file_names_btcpp_s_line(name: str) -> None:
    expected = int(re.match(r"Error at line (\d+)", _trace(name)["creation_error"])[1])
    with pytest.raises(InputError) as error:
        Factory().create_tree_from_file(CASES / f"{name}.xml")
    assert _btcpp_line(error.value) == expected
    message = _trace(name)["creation_error"].split("-> ", 1)[1]
    assert message.split(":")[0] in error.value.message


def test_depth_256_loads_and_257_is_refused_at_the_line_of_the_257th_node() -> None:
    def nested(levels: int) -> str:
        body = "\n".join(["<Inverter>"] * (levels - 1) + ["<AlwaysSuccess/>"] +
                         ["</Inverter>"] * (levels - 1))
        return f'<root BTCPP_format="4">\n<BehaviorTree ID="M">\n{body}\n</BehaviorTree>\n</root>'

    tree = Factory().create_tree_from_text(nested(256))
    assert len(tree.nodes) == 256 and tree.tick_once() is FAILURE
    with pytest.raises(InputError) as error:
        read_text(nested(257), file="deep.xml")
    assert error.value.line == 2 + 257 and error.value.hint is None
    assert "Maximum XML nesting depth exceeded (limit: 256)" in error.value.message


def test_depth_limit_applies_to_trees_built_without_xml() -> None:
    def chain(levels: int) -> Any:
        n = node("AlwaysSuccess")
        for _ in range(levels - 1):
            n = node("Inverter", n)
        return n

    for levels, loads in ((256, True), (257, False)):
        doc = Document()
        doc.add_tree("M", chain(levels), main=True)
        if loads:
            assert Factory().create_tree_from_document(doc).tick_once() is FAILURE
        else:
            with pytest.raises(InputError, match="nesting depth"):
                Factory().create_tree_from_document(doc)


@pytest.mark.parametrize("fmt", ["3", "4"])
def test_sequence_star_is_refused_in_every_format(fmt: str) -> None:
    xml = (f'<root BTCPP_format="{fmt}" main_tree_to_execute="M">\n<BehaviorTree ID="M">\n'
           "<SequenceStar><AlwaysSuccess/></SequenceStar>\n</BehaviorTree>\n</root>")
    with pytest.raises(InputError) as error:
        Factory().create_tree_from_text(xml)
    assert "Node not recognized: SequenceStar" in error.value.message
    assert error.value.line == 3
    assert error.value.hint is not None and "SequenceWithMemory" in error.value.hint


def test_printed_lines_follow_tinyxml2_layout() -> None:
    source = (b'<?xml version="1.0"?>\n\n<root a="1"\n b="2"><!-- x\ny --><T>text\nmore<E/>'
              b'</T><E c="&#10;"/><![CDATA[z]]><E/></root>')
    # as tinyxml2 4.10's XMLPrinter writes it (checked with tinyxml2 itself):
    # 1 <?xml version="1.0"?>     (the blank line is dropped)
    # 2 <root a="1" b="2">        (the attributes on one line)
    # 3     <!-- x
    # 4 y -->
    # 5     <T>text               (an element with text: no new lines inside it)
    # 6 more<E/></T>
    # 7     <E c="                (&#10; is written as a newline)
    # 8 "/><![CDATA[z]]><E/></root>   (after a text node the parent stays on one line)
    assert printed_element_lines(source) == [2, 5, 6, 7, 8]


# ---------------------------------------------------------------------------- Python side

_LOOP = ('<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence>'
         '<LoopInt queue="{q}" value="{v}"><Script code="total += v"/></LoopInt>'
         '</Sequence></BehaviorTree></root>')


def test_a_shared_queue_on_the_blackboard_is_consumed_in_place() -> None:
    queue = SharedQueue(int, [1, 2, 3])
    bb = Blackboard()
    bb.set("q", queue)
    bb.set("total", 0)
    assert bb.get_entry("q").tag == T.queue_tag(int)  # type: ignore[union-attr]
    tree = Factory().create_tree_from_text(_LOOP, bb)
    assert tree.tick_while_running() is SUCCESS
    assert bb.get("total") == 6 and len(queue) == 0 and bb.get("q") is queue


def test_a_list_or_a_string_is_copied_not_consumed() -> None:
    for value in ([4, 5], "4;5"):
        bb = Blackboard()
        bb.set("q", value)
        bb.set("total", 0)
        tree = Factory().create_tree_from_text(_LOOP, bb)
        assert tree.tick_while_running() is SUCCESS
        assert bb.get("total") == 9 and bb.get("q") == value


def test_shared_queue_types_and_literals() -> None:
    assert T.queue_tag(str) == (
        "std::shared_ptr<std::deque<std::__cxx11::basic_string<char, std::char_traits<char>, "
        "std::allocator<char> >, std::allocator<std::__cxx11::basic_string<char, "
        "std::char_traits<char>, std::allocator<char> > > > >")
    assert T.vector_tag(int) == "std::vector<int, std::allocator<int> >"
    assert list(T.parse_shared_queue("1;-2x;3", int)) == [1, -2, 3]
    assert list(T.parse_shared_queue("1.5;2e1;.5", float)) == [1.5, 20.0, 0.5]
    assert list(T.parse_shared_queue("a;;b;", str)) == ["a", "", "b"]
    assert list(T.parse_shared_queue("", int)) == []
    for text, item_type in (("1;x", int), ("3000000000", int), ("+1", int), ("yes", bool),
                            ("1e999", float), (" 1", float)):
        with pytest.raises(T.ConversionError):
            T.parse_shared_queue(text, item_type)
    with pytest.raises(TypeError):
        SharedQueue(list, [])
    queue = SharedQueue(float, [1.5])
    for twin in (copy.copy(queue), copy.deepcopy(queue), pickle.loads(pickle.dumps(queue))):
        assert twin is not queue and twin == queue and twin.item_type is float


def test_entry_update_nodes_see_writes_through_subtree_remapping() -> None:
    xml = ('<root BTCPP_format="4" main_tree_to_execute="M">'
           '<BehaviorTree ID="M"><Sequence><Script code="x := 1"/>'
           '<SubTree ID="S" name="s" y="{x}"/></Sequence></BehaviorTree>'
           '<BehaviorTree ID="S"><Sequence><WasEntryUpdated entry="{y}"/>'
           '<Inverter><WasEntryUpdated entry="y"/></Inverter>'
           '<SkipUnlessUpdated entry="@x"><AlwaysSuccess/></SkipUnlessUpdated>'
           "</Sequence></BehaviorTree></root>")
    tree = Factory().create_tree_from_text(xml)
    # the second WasEntryUpdated has its own memory: it sees the update too, so it fails
    # under the Inverter
    assert tree.tick_once() is FAILURE


@pytest.mark.parametrize(("decorator", "not_updated"), [("SkipUnlessUpdated", SKIPPED),
                                                        ("WaitValueUpdate", RUNNING)])
def test_entry_update_decorators_when_not_updated(decorator: str, not_updated: Any) -> None:
    xml = (f'<root BTCPP_format="4"><BehaviorTree ID="M"><{decorator} entry="{{x}}">'
           f"<AlwaysSuccess/></{decorator}></BehaviorTree></root>")
    bb = Blackboard()
    tree = Factory().create_tree_from_text(xml, bb)
    assert tree.tick_once() is not_updated  # created from the port, never written
    bb.set("x", 1)
    assert tree.tick_once() is SUCCESS
    assert tree.tick_once() is not_updated
