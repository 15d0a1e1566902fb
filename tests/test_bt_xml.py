"""XML reading and writing: round trip (property test), formats 3/4, includes, models."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tampbt.bt import (
    Document,
    Factory,
    NodeStatus,
    StatefulActionNode,
    SyncActionNode,
    input_port,
    node,
    output_port,
    read_text,
    subtree,
    write_document,
)
from tampbt.bt.status import SUCCESS


class MoveTo(StatefulActionNode):
    """Move somewhere."""

    ports = (input_port("goal", str, description="where to"),
             input_port("speed", float, 0.5), output_port("reached", bool))

    def on_start(self) -> NodeStatus:
        return SUCCESS

    def on_running(self) -> NodeStatus:
        return SUCCESS


class Say(SyncActionNode):
    ports = (input_port("text", str),)

    def tick(self) -> NodeStatus:
        return SUCCESS


def make_factory() -> Factory:
    factory = Factory()
    factory.register(MoveTo)
    factory.register(Say, "SayText")
    return factory


# ----------------------------------------------------------------- round-trip property
NAMES = st.text(alphabet=st.sampled_from(list("abcXYZ019 _-&<>\"'éλ→\n\t")), min_size=1,
                max_size=8)
SCRIPTS = st.sampled_from(["x := 1", "y := 'a&b'", "x > 1 && !flag", "msg := 'q&\"<'", "n+=1"])


@st.composite
def leaves(draw: st.DrawFn) -> object:
    kind = draw(st.sampled_from(["AlwaysSuccess", "AlwaysFailure", "Script", "MoveTo",
                                 "SayText", "ScriptCondition", "SetBlackboard"]))
    attrs: dict[str, str] = {}
    if draw(st.booleans()):
        attrs["name"] = draw(NAMES)
    if kind in ("Script", "ScriptCondition"):
        attrs["code"] = draw(SCRIPTS)
    elif kind == "MoveTo":
        attrs["goal"] = draw(st.sampled_from(["{target}", "kitchen", "@home"]))
        if draw(st.booleans()):
            attrs["speed"] = draw(st.sampled_from(["1.5", "{speed}", "2"]))
        attrs["reached"] = "{reached}"
    elif kind == "SayText":
        attrs["text"] = draw(NAMES)
    elif kind == "SetBlackboard":
        attrs["value"] = draw(NAMES)
        attrs["output_key"] = "out_key"
    if draw(st.integers(0, 3)) == 0:
        attrs[draw(st.sampled_from(["_skipIf", "_successIf", "_onSuccess", "_post"]))] = \
            draw(SCRIPTS)
    n = node(kind, **attrs)
    if draw(st.integers(0, 4)) == 0:
        n.explicit = "Condition" if kind == "ScriptCondition" else "Action"
    return n


def trees() -> st.SearchStrategy[object]:
    def extend(children: st.SearchStrategy[object]) -> st.SearchStrategy[object]:
        control = st.tuples(st.sampled_from(["Sequence", "Fallback", "ReactiveSequence",
                                             "ReactiveFallback", "SequenceWithMemory",
                                             "Parallel", "ParallelAll"]),
                            st.lists(children, min_size=1, max_size=4), NAMES)
        decorator = st.tuples(st.sampled_from(["Inverter", "ForceSuccess", "Repeat",
                                               "RetryUntilSuccessful", "RunOnce",
                                               "KeepRunningUntilFailure"]),
                              st.lists(children, min_size=1, max_size=1), NAMES)
        ite = st.tuples(st.just("IfThenElse"), st.lists(children, min_size=2, max_size=3),
                        NAMES)

        def make(spec: tuple[str, list[object], str]) -> object:
            node_id, kids, name = spec
            attrs = {"name": name}
            if node_id == "Repeat":
                attrs["num_cycles"] = "2"
            if node_id == "RetryUntilSuccessful":
                attrs["num_attempts"] = "3"
            return node(node_id, *kids, **attrs)  # type: ignore[arg-type]

        return st.one_of(control, decorator, ite).map(make)

    return st.recursive(leaves(), extend, max_leaves=12)


@st.composite
def documents(draw: st.DrawFn) -> Document:
    doc = Document()
    sub_root = draw(trees())
    main_children = [draw(trees()), subtree("Helper", name="h1", target="{goal}", lit="7"),
                     subtree("Helper", name="h2", _autoremap="true")]
    doc.add_tree("Main", node("Sequence", *main_children, name="main"), main=True)  # type: ignore[arg-type]
    doc.add_tree("Helper", sub_root)  # type: ignore[arg-type]
    return doc


@settings(derandomize=True, max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(documents())
def test_round_trip_is_stable_and_loads(doc: Document) -> None:
    factory = make_factory()
    xml1 = factory.write_xml(doc)
    doc2 = read_text(xml1)
    xml2 = factory.write_xml(doc2)
    assert xml1 == xml2
    assert read_text(xml2).trees.keys() == doc.trees.keys()
    tree = factory.create_tree_from_text(xml1)
    expected = sum(1 for _ in doc.trees["Main"].root.walk()) + 2 * sum(
        1 for _ in doc.trees["Helper"].root.walk())
    assert len(tree.nodes) == expected
    for original, reread in zip(doc.trees["Helper"].root.walk(),
                                doc2.trees["Helper"].root.walk(), strict=True):
        assert original.attributes == reread.attributes
        assert original.id == reread.id


# --------------------------------------------------------------------------- specifics
def test_compact_and_explicit_syntax_are_equivalent() -> None:
    factory = make_factory()
    compact = read_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
                        '<MoveTo goal="a" reached="{r}"/></Sequence></BehaviorTree></root>')
    explicit = read_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Control ID="Sequence">'
                         '<Action ID="MoveTo" goal="a" reached="{r}"/></Control></BehaviorTree>'
                         "</root>")
    a = factory.create_tree_from_document(compact)
    b = factory.create_tree_from_document(explicit)
    assert [(n.registration_id, n.path) for n in a.nodes] == \
        [(n.registration_id, n.path) for n in b.nodes]
    assert 'ID="MoveTo"' in write_document(explicit)


def test_tree_nodes_model_lists_custom_nodes_and_subtrees() -> None:
    factory = make_factory()
    doc = Document()
    doc.add_tree("Main", node("Sequence", node("MoveTo", goal="{g}", reached="{r}"),
                              subtree("Pick", obj="{g}")), main=True)
    doc.add_tree("Pick", node("SayText", text="{obj}"))
    xml = factory.write_xml(doc)
    assert '<Action ID="MoveTo">' in xml
    assert '<input_port name="goal" type="std::string">where to</input_port>' in xml
    assert '<input_port name="speed" type="double" default="0.5"/>' in xml
    assert '<output_port name="reached" type="bool"/>' in xml
    assert '<SubTree ID="Pick">' in xml and '<inout_port name="obj"/>' in xml
    assert 'ID="Sequence"' not in xml.split("<TreeNodesModel>")[1]  # built-ins are omitted
    reread = read_text(xml)
    assert reread.subtree_models["Pick"].ports[0].name == "obj"
    speed = [p for p in reread.node_models["MoveTo"].ports if p.name == "speed"]
    assert speed[0].default == "0.5"
    # the model written for SubTrees is accepted again
    factory.create_tree_from_text(xml)
    models = factory.tree_nodes_model_xml()
    assert 'ID="SayText"' in models and 'ID="Sequence"' not in models


def test_include_relative_to_including_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "helper.xml").write_text(
        '<root BTCPP_format="4"><include path="leaf.xml"/>'
        '<BehaviorTree ID="Helper"><SubTree ID="Leaf"/></BehaviorTree></root>')
    (tmp_path / "sub" / "leaf.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Leaf"><AlwaysSuccess/></BehaviorTree></root>')
    main = tmp_path / "main.xml"
    main.write_text('<root BTCPP_format="4" main_tree_to_execute="Main">'
                    '<include path="sub/helper.xml"/>'
                    '<BehaviorTree ID="Main"><SubTree ID="Helper" name="h"/></BehaviorTree></root>')
    tree = Factory().create_tree_from_file(main)
    assert [s.instance_name for s in tree.subtrees] == ["", "h", "h/Leaf::2"]
    assert tree.tick_once() is NodeStatus.SUCCESS


def test_format_3_read_and_write() -> None:
    v3 = ('<root main_tree_to_execute="Main" BTCPP_format="3"><BehaviorTree ID="Main">'
          '<SequenceWithMemory><SubTree ID="Sub" port="parent_key"/>'
          '<SubTreePlus ID="Sub" port="{other}" lit="5" __autoremap="true"/>'
          '</SequenceWithMemory></BehaviorTree><BehaviorTree ID="Sub">'
          '<SetBlackboard value="x" output_key="port"/></BehaviorTree></root>')
    doc = read_text(v3)
    seq = doc.trees["Main"].root
    assert seq.id == "SequenceWithMemory"
    assert seq.children[0].attributes == {"port": "{parent_key}"}
    assert seq.children[1].attributes == {"port": "{other}", "lit": "5", "_autoremap": "true"}
    # format 3 is written for BehaviorTree.CPP 3, whose name is SequenceStar
    out3 = write_document(doc, format=3)
    assert 'BTCPP_format="3"' in out3 and "<SequenceStar>" in out3
    assert '<SubTree ID="Sub" port="parent_key"/>' in out3
    assert '<SubTreePlus ID="Sub" port="{other}" lit="5" __autoremap="true"/>' in out3
    back = read_text(out3.replace("SequenceStar", "SequenceWithMemory"))
    assert write_document(back) == write_document(doc)
    tree = Factory().create_tree_from_document(doc)
    assert tree.tick_once() is NodeStatus.SUCCESS
    assert tree.blackboard.get("parent_key") == "x"


def test_main_tree_selection() -> None:
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>'
           '<BehaviorTree ID="B"><AlwaysFailure/></BehaviorTree></root>')
    assert Factory().create_tree_from_text(xml, main_tree_id="B").tick_once() is \
        NodeStatus.FAILURE
    single = '<root BTCPP_format="4"><BehaviorTree ID="Only"><AlwaysFailure/></BehaviorTree></root>'
    assert Factory().create_tree_from_text(single).tick_once() is NodeStatus.FAILURE
