"""Every BehaviorTree.CPP 4.10 golden trace in ../shared/btcpp-conformance and in
tests/data/btcpp-cases (the built-ins added for issue 24) must be reproduced exactly: root
statuses, the full event stream, blackboards, node listing.

The three scripted leaf types and the driver follow the data set's README; the driver also
takes tests/data/btcpp-cases/README.md's extensions (SharedQueue and std::vector entries in
the input blackboard, scripting enums, ticks that throw).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from tampbt.bt import (
    Blackboard,
    ConditionNode,
    Factory,
    NodeStatus,
    PortError,
    StatefulActionNode,
    SyncActionNode,
    input_port,
    output_port,
)
from tampbt.bt import types as T
from tampbt.bt.blackboard import EMPTY
from tampbt.bt.node import NodeExecutionError
from tampbt.errors import InputError

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
CASES = SHARED / "btcpp-conformance" / "cases"
CASE_NAMES = sorted(p.name[: -len(".xml")] for p in CASES.glob("*.xml")) if CASES.is_dir() else []
#: cases of the built-ins tampbt added for issue 24, recorded from BT.CPP 4.10.0 (README.md)
OWN_CASES = Path(__file__).resolve().parent / "data" / "btcpp-cases"
OWN_CASE_NAMES = sorted(p.name[: -len(".input.json")] for p in OWN_CASES.glob("*.input.json"))

_ITEM_TYPES = {"int": int, "bool": bool, "double": float, "string": str}

_PORTS = (input_port("id", str), input_port("in", str), output_port("out", str))


class _Scripts:
    """One cursor and call counter per script id, shared by all leaves (README)."""

    def __init__(self, scripts: dict[str, list[str]], events: list[dict[str, Any]]) -> None:
        self.scripts = scripts
        self.counts: dict[str, int] = {}
        self.events = events

    def call(self, node: Any, kind: str) -> NodeStatus:
        sid = node.get_input("id")
        event: dict[str, Any] = {"type": "call", "uid": node.uid, "path": node.path, "id": sid,
                                 "kind": kind}
        if node.has_port("in"):
            try:
                event["in"] = node.get_input("in")
            except PortError as error:
                event["in"] = None
                event["in_error"] = str(error)
        script = self.scripts[sid]
        n = self.counts.get(sid, 0)
        status = NodeStatus[script[min(n, len(script) - 1)]]
        n += 1
        self.counts[sid] = n
        event["n"] = n
        if node.has_port("out"):
            node.set_output("out", f"{sid}:{n}")
            event["out"] = f"{sid}:{n}"
        event["ret"] = status.name
        self.events.append(event)
        return status

    def halted(self, node: Any) -> None:
        sid = node.get_input("id")
        self.events.append({"type": "call", "uid": node.uid, "path": node.path, "id": sid,
                            "kind": "onHalted", "n": self.counts.get(sid, 0)})


def _make_factory(scripts: _Scripts) -> Factory:
    class ScriptedAction(StatefulActionNode):
        ports = _PORTS

        def on_start(self) -> NodeStatus:
            return scripts.call(self, "onStart")

        def on_running(self) -> NodeStatus:
            return scripts.call(self, "onRunning")

        def on_halted(self) -> None:
            scripts.halted(self)

    class ScriptedCondition(ConditionNode):
        ports = _PORTS

        def tick(self) -> NodeStatus:
            return scripts.call(self, "tick")

    class ScriptedSyncAction(SyncActionNode):
        ports = _PORTS

        def tick(self) -> NodeStatus:
            return scripts.call(self, "tick")

    factory = Factory()
    for cls in (ScriptedAction, ScriptedCondition, ScriptedSyncAction):
        factory.register(cls)
    return factory


def input_value(value: Any) -> tuple[Any, str | None]:
    """An input blackboard value and its type tag: JSON scalars as they are,
    ``{"queue": T, "values": [...]}`` a SharedQueue, ``{"vector": T, ...}`` a list holding
    a ``std::vector<T>``."""
    if not isinstance(value, dict):
        return value, None
    if "queue" in value:
        item_type = _ITEM_TYPES[value["queue"]]
        return T.SharedQueue(item_type, [item_type(v) for v in value["values"]]), None
    item_type = _ITEM_TYPES[value["vector"]]
    return [item_type(v) for v in value["values"]], T.vector_tag(item_type)


def input_blackboard(spec: dict[str, Any]) -> Blackboard:
    """The root blackboard with the input entries, set before the tree is created."""
    bb = Blackboard()
    for key, value in spec.get("blackboard", {}).items():
        bb.set(key, *input_value(value))
    return bb


def _json_value(entry: Any) -> Any:
    value = entry.value
    if value is EMPTY:
        return None
    if isinstance(value, T.SharedQueue | list):
        return list(value)  # a queue or vector: an array of its values
    if entry.tag == "double":
        return float(value)
    if entry.tag == "bool":
        return bool(value)
    return value


def _snapshot(tree: Any) -> dict[str, dict[str, Any]]:
    return {s.instance_name: {k: _json_value(e) for k, e in s.blackboard.local_entries()}
            for s in tree.subtrees}


def _types(tree: Any) -> dict[str, dict[str, str]]:
    return {s.instance_name: {k: (e.tag if e.value is not EMPTY else "empty")
                              for k, e in s.blackboard.local_entries()}
            for s in tree.subtrees}


def _same_json(actual: Any, expected: Any) -> bool:
    # JSON types matter: 1 and 1.0 and True are different values here.
    return json.dumps(actual, sort_keys=True) == json.dumps(expected, sort_keys=True)


def _node_listing(tree: Any) -> list[dict[str, Any]]:
    listing = []
    for node in tree.nodes:
        item: dict[str, Any] = {"uid": node.uid,
                                "parent": node.parent.uid if node.parent else None,
                                "path": node.path, "name": node.name,
                                "node": node.registration_id, "kind": node.kind.value}
        ports = dict(node.config.input_ports)
        ports.update(node.config.output_ports)
        if ports:
            item["ports"] = ports
        listing.append(item)
    return listing


@pytest.mark.skipif(not CASES.is_dir(), reason="../shared/btcpp-conformance absent")
@pytest.mark.parametrize("case", CASE_NAMES)
def test_case(case: str) -> None:
    replay(CASES, case)


@pytest.mark.parametrize("case", OWN_CASE_NAMES)
def test_builtin_case(case: str) -> None:
    replay(OWN_CASES, case)


def replay(folder: Path, case: str) -> None:
    """Run ``folder/case`` in tampbt and compare with its recorded trace."""
    spec = json.loads((folder / f"{case}.input.json").read_text())
    expected = json.loads((folder / f"{case}.trace.json").read_text())
    events: list[dict[str, Any]] = []
    scripts = _Scripts(spec["scripts"], events)
    factory = _make_factory(scripts)
    for name, value in spec.get("enums", {}).items():
        factory.register_scripting_enum(name, value)
    bb = input_blackboard(spec)
    if "creation_error" in expected:
        with pytest.raises(InputError):
            factory.create_tree_from_file(folder / f"{case}.xml", bb)
        return
    tree = factory.create_tree_from_file(folder / f"{case}.xml", bb)

    assert _node_listing(tree) == expected["nodes"]
    assert [{"instance_name": s.instance_name, "tree_id": s.tree_id}
            for s in tree.subtrees] == expected["subtrees"]
    assert _same_json(_snapshot(tree), expected["initial_blackboard"])

    def on_change(_ts: float, node: Any, prev: NodeStatus, status: NodeStatus) -> None:
        events.append({"type": "transition", "uid": node.uid, "path": node.path,
                       "node": node.registration_id, "from": prev.name, "to": status.name})

    tree.subscribe(on_change)
    executions = [0]

    def pre_tick(_node: Any) -> None:
        executions[0] += 1
        events.append({"type": "root_tick", "n": executions[0]})

    tree.root.set_pre_tick_function(pre_tick)
    tick = tree.tick_exactly_once if spec["tick_fn"] == "tickExactlyOnce" else tree.tick_once
    ticks = []
    reason = "max_ticks"
    for i in range(1, spec["ticks"] + 1):
        events.clear()
        executions[0] = 0
        try:
            status = tick()
        except NodeExecutionError as error:
            ticks.append({"tick": i, "exception": str(error), "root_executions": executions[0],
                          "events": list(events), "blackboard": _snapshot(tree)})
            reason = "exception"
            break
        record: dict[str, Any] = {"tick": i, "root_status": status.name,
                                  "root_executions": executions[0], "events": list(events),
                                  "blackboard": _snapshot(tree)}
        if spec.get("halt_after") == i:
            events.clear()
            tree.halt_tree()
            record["halt"] = {"events": list(events), "blackboard": _snapshot(tree)}
        ticks.append(record)
        if status in (NodeStatus.SUCCESS, NodeStatus.FAILURE) and not spec.get(
                "continue_after_done", False):
            reason = "done"
            break

    for got, want in zip(ticks, expected["ticks"], strict=False):
        # a tick that threw in BT.CPP must throw here (the messages differ)
        assert ("exception" in got) == ("exception" in want), f"tick {got['tick']}"
        assert got.get("root_status") == want.get("root_status"), f"tick {got['tick']}"
        assert got["root_executions"] == want["root_executions"], f"tick {got['tick']}"
        assert got["events"] == want["events"], f"tick {got['tick']}"
        assert _same_json(got["blackboard"], want["blackboard"]), f"tick {got['tick']}"
        if "halt" in want:
            assert got["halt"]["events"] == want["halt"]["events"]
            assert _same_json(got["halt"]["blackboard"], want["halt"]["blackboard"])
    assert len(ticks) == len(expected["ticks"])
    assert {"reason": reason, "ticks_run": len(ticks)} == expected["end"]
    assert _types(tree) == expected["final_blackboard_types"]
