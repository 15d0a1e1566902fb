"""Bad behavior tree files are refused with the file and line, unsafe XML fast."""

from __future__ import annotations

import resource
import time
from pathlib import Path

import pytest

from tampbt.bt import Factory, RegistrationError, SyncActionNode, input_port, read_text
from tampbt.bt.status import SUCCESS, NodeStatus
from tampbt.errors import InputError


class Grip(SyncActionNode):
    ports = (input_port("force", float), input_port("side", str, "left"))

    def tick(self) -> NodeStatus:
        return SUCCESS


def factory() -> Factory:
    f = Factory()
    f.register(Grip)
    return f


def fails(xml: str, tmp_path: Path, line: int | None = None) -> InputError:
    path = tmp_path / "tree.xml"
    path.write_text(xml)
    with pytest.raises(InputError) as info:
        factory().create_tree_from_file(path)
    error = info.value
    assert error.file is not None and error.file.endswith("tree.xml")
    if line is not None:
        assert error.line == line, str(error)
    return error


def wrap(body: str, extra: str = "") -> str:
    return ('<?xml version="1.0"?>\n<root BTCPP_format="4" main_tree_to_execute="Main">\n'
            f'<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n{extra}</root>\n')


def test_unknown_node(tmp_path: Path) -> None:
    error = fails(wrap("<Sequence>\n  <Teleport/>\n</Sequence>"), tmp_path, line=5)
    assert "Teleport" in str(error) and "tree.xml:5" in str(error)


def test_undeclared_port(tmp_path: Path) -> None:
    error = fails(wrap('<Grip force="1" colour="red"/>'), tmp_path, line=4)
    assert "colour" in error.message


def test_port_value_not_convertible(tmp_path: Path) -> None:
    error = fails(wrap('<Grip force="strong"/>'), tmp_path, line=4)
    assert "force" in error.message


@pytest.mark.parametrize(("body", "line"), [
    ("<Inverter>\n<AlwaysSuccess/>\n<AlwaysSuccess/>\n</Inverter>", 4),
    ("<Inverter/>", 4),
    ("<Sequence/>", 4),
    ("<AlwaysSuccess>\n<AlwaysFailure/>\n</AlwaysSuccess>", 4),
    ('<SubTree ID="Main">\n<AlwaysFailure/>\n</SubTree>', 4),
])
def test_wrong_child_count(body: str, line: int, tmp_path: Path) -> None:
    fails(wrap(body), tmp_path, line=line)


def test_behavior_tree_needs_one_child(tmp_path: Path) -> None:
    fails(wrap("<AlwaysSuccess/>\n<AlwaysSuccess/>"), tmp_path, line=3)


def test_missing_subtree(tmp_path: Path) -> None:
    error = fails(wrap('<Sequence>\n<SubTree ID="Nowhere"/>\n</Sequence>'), tmp_path, line=5)
    assert "Nowhere" in error.message


def test_recursive_subtree(tmp_path: Path) -> None:
    extra = '<BehaviorTree ID="Loop">\n<SubTree ID="Main"/>\n</BehaviorTree>\n'
    error = fails(wrap('<SubTree ID="Loop"/>', extra), tmp_path, line=7)
    assert "Recursive" in error.message


def test_unknown_main_tree(tmp_path: Path) -> None:
    xml = ('<root BTCPP_format="4" main_tree_to_execute="Missing">'
           '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>')
    error = fails(xml, tmp_path)
    assert "Missing" in error.message


def test_ambiguous_main_tree(tmp_path: Path) -> None:
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>'
           '<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree></root>')
    fails(xml, tmp_path)


@pytest.mark.parametrize(("body", "line"), [
    ('<Action name="x"/>', 4),                       # explicit syntax without ID
    ('<Grip ID="Grip" force="1"/>', 4),              # ID not allowed in compact syntax
    ('<SubTree ID="Sequence"/>', 4),                 # SubTree ID is a registered node
    ('<AlwaysSuccess name="bad\x01name"/>', None),   # control character (XML refuses it)
])
def test_naming_rules(body: str, line: int | None, tmp_path: Path) -> None:
    fails(wrap(body), tmp_path, line=line)


def test_tree_id_naming_rules(tmp_path: Path) -> None:
    xml = ('<root BTCPP_format="4" main_tree_to_execute="my tree">'
           '<BehaviorTree ID="my tree"><AlwaysSuccess/></BehaviorTree></root>')
    assert "forbidden" in fails(xml, tmp_path).message
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="Grip"><AlwaysSuccess/></BehaviorTree>'
           "</root>")
    assert "registered" in fails(xml, tmp_path).message


def test_bad_scripts(tmp_path: Path) -> None:
    fails(wrap('<Script code="a := := 1"/>'), tmp_path, line=4)
    fails(wrap('<AlwaysSuccess _skipIf="x ==="/>'), tmp_path, line=4)
    fails(wrap('<Script code=""/>'), tmp_path, line=4)


def test_subtree_model_mandatory_port(tmp_path: Path) -> None:
    extra = ('<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>\n'
             '<TreeNodesModel><SubTree ID="Sub"><input_port name="goal"/></SubTree>'
             "</TreeNodesModel>\n")
    fails(wrap('<SubTree ID="Sub"/>', extra), tmp_path, line=4)


def test_malformed_xml_has_line(tmp_path: Path) -> None:
    error = fails(wrap("<Sequence>\n<AlwaysSuccess>\n</Sequence>"), tmp_path, line=6)
    assert "malformed" in error.message


def test_not_a_root_element(tmp_path: Path) -> None:
    fails("<tree/>", tmp_path, line=1)


def test_duplicate_subtree_path(tmp_path: Path) -> None:
    extra = '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>\n'
    fails(wrap('<Sequence><SubTree ID="Sub" name="s"/><SubTree ID="Sub" name="s"/></Sequence>',
               extra), tmp_path, line=4)


def test_type_mismatch_between_ports(tmp_path: Path) -> None:
    # the same entry used as double (force) and as string (side)
    fails(wrap('<Sequence><Grip force="{k}"/><Grip force="1" side="{k}"/></Sequence>'),
          tmp_path, line=4)


def test_registration_errors() -> None:
    f = factory()
    with pytest.raises(RegistrationError):
        f.register(Grip)  # duplicate
    with pytest.raises(RegistrationError):
        f.register(Grip, "Bad Name")
    with pytest.raises(RegistrationError):
        f.register(Grip, "Root")
    with pytest.raises(RegistrationError):
        f.unregister("Sequence")
    f.register(Grip, "Grip2")  # same class, another name: fine


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def test_xxe_payload_is_refused_without_reading(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET")
    payload = (f'<?xml version="1.0"?>\n<!DOCTYPE root [<!ENTITY xxe SYSTEM "file://{secret}">]>\n'
               '<root BTCPP_format="4"><BehaviorTree ID="Main">'
               '<Script code="x := \'&xxe;\'"/></BehaviorTree></root>')
    start = time.perf_counter()
    with pytest.raises(InputError) as info:
        read_text(payload)
    assert time.perf_counter() - start < 1.0
    assert "TOP-SECRET" not in str(info.value)
    assert "refused" in info.value.message


def test_billion_laughs_is_refused_fast() -> None:
    lines = ['<!ENTITY lol0 "lol">']
    lines += [f'<!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10}">' for i in range(1, 10)]
    payload = ('<?xml version="1.0"?>\n<!DOCTYPE root [' + "\n".join(lines) + "]>\n"
               '<root BTCPP_format="4"><BehaviorTree ID="Main">'
               '<Script code="x := \'&lol9;\'"/></BehaviorTree></root>')
    before = _peak_rss_mb()
    start = time.perf_counter()
    with pytest.raises(InputError) as info:
        Factory().create_tree_from_text(payload)
    assert time.perf_counter() - start < 1.0
    assert _peak_rss_mb() - before < 50
    assert "refused" in info.value.message


def test_external_dtd_is_refused() -> None:
    payload = ('<?xml version="1.0"?>\n<!DOCTYPE root SYSTEM "http://example.invalid/x.dtd">\n'
               '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>'
               "</root>")
    with pytest.raises(InputError):
        read_text(payload)


# ------------------------------------------------ BehaviorTree.CPP 4.10 conformance


def test_v3_name_in_format_4_is_not_recognized(tmp_path: Path) -> None:
    error = fails(wrap("<SequenceStar>\n  <Grip force=\"1\"/>\n</SequenceStar>"), tmp_path,
                  line=4)
    assert "Node not recognized: SequenceStar" in error.message
    assert error.hint is not None and "SequenceWithMemory" in error.hint


def test_v3_name_in_format_3_is_refused_as_btcpp_4_refuses_it(tmp_path: Path) -> None:
    # BT.CPP 4 reads BTCPP_format only to warn when it is missing; SequenceStar is
    # registered only in a USE_V3_COMPATIBLE_NAMES build (off by default): "not recognized"
    xml = wrap("<SequenceStar>\n  <Grip force=\"1\"/>\n</SequenceStar>").replace(
        'BTCPP_format="4"', 'BTCPP_format="3"')
    path = tmp_path / "tree.xml"
    path.write_text(xml)
    with pytest.raises(InputError) as caught:
        factory().create_tree_from_file(path)
    assert "SequenceStar" in caught.value.message
    assert "SequenceWithMemory" in str(caught.value.hint)


def test_undeclared_port_on_a_multi_line_element_names_the_attribute_line(tmp_path: Path
                                                                         ) -> None:
    # expat reports where an element starts; the attribute's own line is found in its tag
    error = fails(wrap('<Sequence>\n  <Grip force="1"\n        side="a > b"\n'
                       "        colour='red'/>\n</Sequence>"), tmp_path, line=7)
    assert "[colour]" in error.message and "<Grip> at line 5" in error.message


def test_bad_port_value_on_a_later_line_names_that_line(tmp_path: Path) -> None:
    error = fails(wrap('<Grip name="g"\n      side="x"\n      force="strong"/>'), tmp_path,
                  line=6)
    assert "force" in error.message


def test_single_line_elements_keep_their_line(tmp_path: Path) -> None:
    error = fails(wrap('<Sequence>\n  <Grip force="1" colour="red"/>\n</Sequence>'), tmp_path,
                  line=5)
    assert "at line" not in error.message


@pytest.mark.parametrize(("model", "needle"), [
    ('<Action ID="Move Base"/>', "forbidden character ' '"),
    ('<Condition ID="Is.Ready"/>', "forbidden character '.'"),
    ('<Action ID="Root"/>', "reserved"),
    ('<Action ID="Grab">\n  <input_port name="my port"/>\n</Action>', "my port"),
])
def test_bad_model_names_are_refused_at_read_time(tmp_path: Path, model: str,
                                                  needle: str) -> None:
    text = wrap('<AlwaysSuccess/>', f"<TreeNodesModel>\n{model}\n</TreeNodesModel>\n")
    path = tmp_path / "tree.xml"
    path.write_text(text)
    from tampbt.bt import read_file

    with pytest.raises(InputError) as info:
        read_file(path)  # reading alone, before any factory sees it
    bad_line = 8 if "input_port" in model else 7
    assert info.value.file == str(path) and info.value.line == bad_line, str(info.value)
    assert needle in info.value.message
