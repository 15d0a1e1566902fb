"""Every BehaviorTree.CPP 4.10 golden trace in ../shared/btcpp-conformance must be
reproduced exactly: root statuses, the full event stream, blackboards, node listing.

The three scripted leaf types and the driver follow the data set's README.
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
from tampbt.bt.blackboard import EMPTY
from tampbt.errors import InputError

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
CASES = SHARED / "btcpp-conformance" / "cases"
CASE_NAMES = sorted(p.name[: -len(".xml")] for p in CASES.glob("*.xml")) if CASES.is_dir() else []

pytestmark = pytest.mark.skipif(not CASES.is_dir(), reason="../shared/btcpp-conformance absent")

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


def _json_value(entry: Any) -> Any:
    if entry.value is EMPTY:
        return None
    if entry.tag == "double":
        return float(entry.value)
    if entry.tag == "bool":
        return bool(entry.value)
    return entry.value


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


@pytest.mark.parametrize("case", CASE_NAMES)
def test_case(case: str) -> None:
    spec = json.loads((CASES / f"{case}.input.json").read_text())
    expected = json.loads((CASES / f"{case}.trace.json").read_text())
    events: list[dict[str, Any]] = []
    scripts = _Scripts(spec["scripts"], events)
    factory = _make_factory(scripts)
    bb = Blackboard()
    for key, value in spec.get("blackboard", {}).items():
        bb.set(key, value)
    if "creation_error" in expected:
        with pytest.raises(InputError):
            factory.create_tree_from_file(CASES / f"{case}.xml", bb)
        return
    tree = factory.create_tree_from_file(CASES / f"{case}.xml", bb)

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
        status = tick()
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
        assert got["root_status"] == want["root_status"], f"tick {got['tick']}"
        assert got["root_executions"] == want["root_executions"], f"tick {got['tick']}"
        assert got["events"] == want["events"], f"tick {got['tick']}"
        assert _same_json(got["blackboard"], want["blackboard"]), f"tick {got['tick']}"
        if "halt" in want:
            assert got["halt"]["events"] == want["halt"]["events"]
            assert _same_json(got["halt"]["blackboard"], want["halt"]["blackboard"])
    assert len(ticks) == len(expected["ticks"])
    assert {"reason": reason, "ticks_run": len(ticks)} == expected["end"]
    assert _types(tree) == expected["final_blackboard_types"]
