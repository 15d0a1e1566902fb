"""Groot2 live monitoring (tampbt.bt.groot2, tampbt run --groot).

Three sides: (a) BehaviorTree.CPP 4.8.2's own Groot2Publisher (the behaviortreepy wheel)
and tampbt's publisher serve the same tree ticked the same way, and the same requests
get equivalent answers; (b) btview, a Groot2 client written elsewhere, reads our
publisher; (c) ``tampbt run --groot PORT`` serves the running tree to a client.

BehaviorTree.CPP's side runs in a child process: behaviortreepy holds the GIL while it
ticks, so a breakpoint would otherwise freeze this process's client too.
"""

from __future__ import annotations

import json
import os
import socket
import struct
import subprocess
import sys
import textwrap
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import msgpack
import pytest
import zmq
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.bt import Factory, NodeStatus, StatefulActionNode, Tree
from tampbt.bt.groot2 import (
    Groot2Publisher,
    PortInUseError,
    RequestType,
    check_ports_free,
    msgpack_encode,
)
from tampbt.errors import UsageError
from tampbt.execution.groot import GrootObserver

# Built-in nodes and two registered actions without ports (behaviortreepy's Python
# registration declares none): a Script writing the root blackboard, a Fallback whose
# first child fails, a stateful action running for two ticks, a remapped SubTree.
TREE_XML = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="top">
      <Script code="a:=1; b:='hi'; c:=2.5; big:=70000; neg:=-3"/>
      <Fallback>
        <AlwaysFailure/>
        <Step name="stepper"/>
      </Fallback>
      <SubTree ID="Sub" x="{a}"/>
      <Inverter><AlwaysFailure/></Inverter>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Sequence><Script code="y:=x+1; s:='sub'"/><Ping/></Sequence>
  </BehaviorTree>
</root>
"""
# uids as both engines number them (creation order; SubTree contents after the SubTree)
FALLBACK, FIRST_FAILURE, STEPPER, INVERTER, PING = 3, 4, 5, 10, 9

BTCPP_SIDE = textwrap.dedent("""
    import sys
    import behaviortreepy as bt
    port, xml_path = int(sys.argv[1]), sys.argv[2]
    factory = bt.BehaviorTreeFactory()
    count = {"n": 0}
    def on_start(node):
        count["n"] = 0
        return bt.NodeStatus.RUNNING
    def on_running(node):
        count["n"] += 1
        return bt.NodeStatus.SUCCESS if count["n"] >= 2 else bt.NodeStatus.RUNNING
    factory.register_simple_stateful_action("Step", on_start, on_running)
    factory.register_simple_action("Ping", lambda node: bt.NodeStatus.SUCCESS)
    factory.register_behavior_tree_from_text(open(xml_path).read())
    tree = factory.create_tree("Main")
    publisher = bt.Groot2Publisher(tree, port)
    print("ready", flush=True)
    for line in sys.stdin:
        if line.strip() == "tick":
            print(tree.tick_once().name, flush=True)
        else:
            break
    del publisher
""")


class Step(StatefulActionNode):
    """RUNNING on start, then RUNNING once more, then SUCCESS (as the BT.CPP side)."""

    def on_start(self) -> NodeStatus:
        self.count = 0
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        self.count += 1
        return NodeStatus.SUCCESS if self.count >= 2 else NodeStatus.RUNNING


def make_tree(xml: str = TREE_XML) -> Tree:
    factory = Factory()
    factory.register(Step)
    factory.register_simple_action("Ping", lambda node: NodeStatus.SUCCESS)
    factory.register_behavior_tree_from_text(xml)
    return factory.create_tree("Main")


def free_port_pair(before: int = 0) -> int:
    """A port P with P and P+1 free now, and the ``before`` ports below P too (the OS
    picks P: tests never collide on it)."""
    for _ in range(100):
        with socket.socket() as first:
            first.bind(("", 0))
            port = first.getsockname()[1]
            if port >= 65534 or port - before < 1024:
                continue
            others = [port + 1] + [port - k for k in range(1, before + 1)]
            taken = False
            for other in others:
                with socket.socket() as probe:
                    try:
                        probe.bind(("", other))
                    except OSError:
                        taken = True
                        break
            if taken:
                continue
        return port
    raise RuntimeError("no two consecutive free ports")


class Client:
    """A Groot2 REQ client written for these tests (lazy-pirate: a fresh socket after a
    timeout)."""

    def __init__(self, port: int, timeout_ms: int = 3000) -> None:
        self.port, self.timeout_ms = port, timeout_ms
        self.ctx = zmq.Context()
        self.sock = self._socket()

    def _socket(self) -> zmq.Socket:
        sock = self.ctx.socket(zmq.REQ)
        sock.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RECONNECT_IVL, 10)
        sock.connect(f"tcp://127.0.0.1:{self.port}")
        return sock

    def raw(self, frames: list[bytes]) -> list[bytes] | None:
        self.sock.send_multipart(frames)
        try:
            return self.sock.recv_multipart()
        except zmq.Again:
            self.sock.close(linger=0)
            self.sock = self._socket()
            return None

    def __call__(self, kind: int, *payload: bytes, request_id: int = 0x01020304,
                 protocol: int = 2) -> list[bytes]:
        reply = self.raw([struct.pack("<BBI", protocol, kind, request_id), *payload])
        assert reply is not None, f"no reply to {chr(kind)!r} on port {self.port}"
        return reply

    def close(self) -> None:
        self.ctx.destroy(linger=0)


class BtcppSide:
    """BehaviorTree.CPP's Groot2Publisher serving TREE_XML in a child process."""

    def __init__(self, tmp: Path) -> None:
        bt = pytest.importorskip("behaviortreepy")
        del bt
        self.port = free_port_pair()
        xml_path = tmp / "tree.xml"
        xml_path.write_text(TREE_XML)
        self.proc = subprocess.Popen([sys.executable, "-c", BTCPP_SIDE, str(self.port),
                                      str(xml_path)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)
        assert self.readline() == "ready"
        self.client = Client(self.port)

    def readline(self) -> str:
        assert self.proc.stdout is not None
        return self.proc.stdout.readline().strip()

    def start_tick(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write("tick\n")
        self.proc.stdin.flush()

    def tick(self) -> str:
        self.start_tick()
        return self.readline()

    def close(self) -> None:
        self.client.close()
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


class OurSide:
    """tampbt's Groot2Publisher serving TREE_XML in this process."""

    def __init__(self, **options: float) -> None:
        self.tree = make_tree()
        self.port = free_port_pair()
        self.publisher = Groot2Publisher(self.tree, self.port, **options)
        self.client = Client(self.port)
        self._thread: threading.Thread | None = None
        self._result: list[str] = []

    def tick(self) -> str:
        return self.tree.tick_once().name

    def start_tick(self) -> None:
        self._thread = threading.Thread(target=lambda: self._result.append(self.tick()))
        self._thread.start()

    def readline(self) -> str:
        assert self._thread is not None
        self._thread.join(timeout=20)
        assert not self._thread.is_alive(), "the tick never ended"
        return self._result.pop()

    def close(self) -> None:
        self.client.close()
        self.publisher.close()


@pytest.fixture
def sides(tmp_path: Path) -> Iterator[tuple[OurSide, BtcppSide]]:
    theirs = BtcppSide(tmp_path)
    ours = OurSide()
    try:
        yield ours, theirs
    finally:
        ours.close()
        theirs.close()


def both(sides: tuple[OurSide, BtcppSide], kind: int, *payload: bytes) -> list[list[bytes]]:
    return [side.client(kind, *payload) for side in sides]


def tick_both(sides: tuple[OurSide, BtcppSide]) -> str:
    ours, theirs = (side.tick() for side in sides)
    assert ours == theirs
    return ours


def statuses(payload: bytes) -> list[tuple[int, int]]:
    assert len(payload) % 3 == 0
    return [struct.unpack_from("<HB", payload, i) for i in range(0, len(payload), 3)]


# -- (a) conformance with BehaviorTree.CPP's Groot2Publisher ----------------------------

def _element(e: ET.Element) -> tuple:
    """A node element with its attributes (order-free) and children; no whitespace."""
    return (e.tag, tuple(sorted(e.attrib.items())), tuple(_element(c) for c in e))


def _models(root: ET.Element, ids: set[str]) -> dict[str, tuple]:
    """The TreeNodesModel entries of ``ids``: kind and ports (direction, name)."""
    model = root.find("TreeNodesModel")
    assert model is not None
    return {m.get("ID", ""): (m.tag, sorted((p.tag, p.get("name", "")) for p in m))
            for m in model if m.get("ID") in ids}


def test_full_tree_has_the_same_nodes_names_uids_and_models(sides) -> None:
    ours, theirs = (ET.fromstring(reply[1]) for reply in both(sides, RequestType.FULLTREE))
    trees = [[_element(t) for t in root.findall("BehaviorTree")] for root in (ours, theirs)]
    assert trees[0] == trees[1]
    assert [t.get("_fullpath") for t in ours.findall("BehaviorTree")] == ["", "Sub::6"]
    used = {e.tag for t in ours.findall("BehaviorTree") for e in t.iter()} - {
        "BehaviorTree", "SubTree"}
    assert used == {"Sequence", "Script", "Fallback", "AlwaysFailure", "Step", "Inverter",
                    "Ping"}
    # BT.CPP lists more built-ins (LoopBool, ...) and spells some port types its own
    # way; the models of the nodes in this tree must agree.
    assert _models(ours, used) == _models(theirs, used)


def test_reply_header_echoes_the_request_and_carries_a_tree_uuid(sides) -> None:
    replies = [side.client(RequestType.STATUS, request_id=0xDEADBEEF, protocol=9)
               for side in sides]
    for reply in replies:
        assert reply[0][:6] == struct.pack("<BBI", 2, ord("S"), 0xDEADBEEF)
        tree_id = reply[0][6:]
        assert len(reply[0]) == 22 and len(tree_id) == 16
        assert tree_id[6] >> 4 == 4 and tree_id[8] >> 6 == 0b10  # a version-4 UUID
    # BT.CPP draws its id from a default-seeded mt19937, the same for every tree; ours is
    # random per tree served, so only its form and its constancy can be compared.
    for side, reply in zip(sides, replies, strict=True):
        assert side.client(RequestType.FULLTREE)[0][6:] == reply[0][6:]


def test_statuses_agree_after_every_tick(sides) -> None:
    ours, theirs = both(sides, RequestType.STATUS)
    assert ours[1] == theirs[1]
    assert {status for _, status in statuses(ours[1])} == {0}
    seen = []
    for _ in range(4):  # RUNNING, RUNNING, SUCCESS (root reset: "idle from"), RUNNING
        seen.append(tick_both(sides))
        ours, theirs = both(sides, RequestType.STATUS)
        assert statuses(ours[1]) == statuses(theirs[1])
    assert seen == ["RUNNING", "RUNNING", "SUCCESS", "RUNNING"]
    # order: the main tree's nodes, then the SubTree's, as BT.CPP lists them
    assert [uid for uid, _ in statuses(ours[1])] == [1, 2, 3, 4, 5, 6, 10, 11, 7, 8, 9]
    codes = dict(statuses(ours[1]))
    assert codes[STEPPER] == 1 and codes[FIRST_FAILURE] == 3 and codes[INVERTER] == 12


def test_idle_after_success_and_failure_is_reported_as_bt_cpp_does(sides) -> None:
    for _ in range(3):
        tick_both(sides)
    ours, theirs = both(sides, RequestType.STATUS)
    assert ours[1] == theirs[1]
    codes = dict(statuses(ours[1]))
    assert codes[1] == 12 and codes[FIRST_FAILURE] == 13  # 10 + SUCCESS, 10 + FAILURE


def test_blackboards_agree(sides) -> None:
    for _ in range(3):
        tick_both(sides)
    ours, theirs = both(sides, RequestType.BLACKBOARD, b"Main;Sub::6;absent")
    assert msgpack.unpackb(ours[1]) == msgpack.unpackb(theirs[1]) == {
        "Main": {"a": 1, "b": "hi", "c": 2.5, "big": 70000, "neg": -3},
        "Sub::6": {"y": 2.0, "s": "sub"}}
    assert ours[1] == theirs[1]  # byte for byte: key order, float32 2.5, int widths
    ours, theirs = both(sides, RequestType.BLACKBOARD, b"")
    assert ours[1] == theirs[1] == b"\xc0"  # no name matched: JSON null


@pytest.mark.parametrize("frames", [
    [b"short"],
    [struct.pack("<BBI", 2, ord("Z"), 1)],
    [struct.pack("<BBI", 2, ord("B"), 1)],
    [struct.pack("<BBI", 2, ord("B"), 1), b"a", b"b"],
    [struct.pack("<BBI", 2, ord("R"), 1), b'{"uid": 999, "position": 0}'],
    [struct.pack("<BBI", 2, ord("U"), 1),
     b'{"uid": 4, "desired_status": "SUCCESS", "position": 0, "remove_when_done": true}'],
    [struct.pack("<BBI", 2, ord("r"), 1)],
], ids=["header", "unknown", "no-names", "three-parts", "remove-unknown", "unlock-no-hook",
        "recording-no-command"])
def test_error_replies_agree(sides, frames: list[bytes]) -> None:
    ours, theirs = (side.client.raw(frames) for side in sides)
    assert ours == theirs
    assert ours is not None and ours[0] == b"error"


def test_recorded_transitions_agree(sides) -> None:
    before = time.time()
    for side in sides:
        reply = side.client(RequestType.TOGGLE_RECORDING, b"start")
        assert abs(int(reply[1]) / 1e6 - before) < 60  # microseconds since the epoch
    for _ in range(3):
        tick_both(sides)
    records = []
    for side in sides:
        payload = side.client(RequestType.GET_TRANSITIONS)[1]
        assert len(payload) % 9 == 0
        rows = [(int.from_bytes(payload[i:i + 6], "little"),
                 *struct.unpack_from("<HB", payload, i + 6)) for i in range(0, len(payload), 9)]
        stamps = [row[0] for row in rows]
        assert stamps == sorted(stamps)
        records.append([row[1:] for row in rows])
        assert side.client(RequestType.GET_TRANSITIONS)[1] == b""  # drained
        assert len(side.client(RequestType.TOGGLE_RECORDING, b"stop")) == 1
    # BT.CPP's SimpleActionNode (behaviortreepy's register_simple_action) reports RUNNING
    # before it calls its function; tampbt's simple action goes straight to its result.
    # That is the engine's transition, not the protocol's: left out on both sides.
    ours, theirs = ([row for row in rows if row != (PING, 1)] for rows in records)
    assert ours == theirs and len(ours) > 20


def test_replace_hooks_agree(sides) -> None:
    hook = {"enabled": True, "uid": STEPPER, "mode": 1, "once": False,
            "desired_status": "FAILURE", "position": 0}
    for reply in both(sides, RequestType.HOOK_INSERT, json.dumps([hook]).encode()):
        assert len(reply) == 1
    ours, theirs = both(sides, RequestType.HOOKS_DUMP)
    assert json.loads(ours[1]) == json.loads(theirs[1]) == [hook]
    assert tick_both(sides) == "FAILURE"  # the stepper answered FAILURE without running
    ours, theirs = both(sides, RequestType.STATUS)
    assert ours[1] == theirs[1]
    # BT.CPP files a POST hook nowhere it looks it up: removing one is "Node ID not found"
    removal = [b'{"uid": %d, "position": 1}' % STEPPER, b'{"uid": %d, "position": 0}' % STEPPER]
    for payload in removal:
        ours, theirs = both(sides, RequestType.HOOK_REMOVE, payload)
        assert ours[0][:6] == theirs[0][:6] and ours[1:] == theirs[1:]
    assert [json.loads(r[1]) for r in both(sides, RequestType.HOOKS_DUMP)] == [[], []]
    assert tick_both(sides) == "RUNNING"  # the stepper runs again


def _subscribed(ctx: zmq.Context, port: int) -> zmq.Socket:
    """A SUB socket on ``port`` whose connection is up (handshake done, so its
    subscription is on the way): an event, not a sleep, so a loaded machine still gets
    the first message published after it."""
    from zmq.utils.monitor import recv_monitor_message

    sub = ctx.socket(zmq.SUB)
    sub.setsockopt(zmq.SUBSCRIBE, b"")
    sub.setsockopt(zmq.RCVTIMEO, 60000)  # only a bound on a hang
    monitor = sub.get_monitor_socket(zmq.EVENT_HANDSHAKE_SUCCEEDED)
    monitor.setsockopt(zmq.RCVTIMEO, 60000)
    sub.connect(f"tcp://127.0.0.1:{port}")
    try:
        while recv_monitor_message(monitor)["event"] != zmq.EVENT_HANDSHAKE_SUCCEEDED:
            pass
    finally:
        sub.disable_monitor()
        monitor.close()
    return sub


def test_breakpoints_agree(sides) -> None:
    ctx = zmq.Context()
    try:
        subs = [_subscribed(ctx, side.port + 1) for side in sides]
        hook = {"enabled": True, "uid": FIRST_FAILURE, "mode": 0, "once": False,
                "desired_status": "SKIPPED", "position": 0}
        both(sides, RequestType.HOOK_INSERT, json.dumps(hook).encode())
        # a subscription is the first message on a connection whose handshake is done;
        # a request round trip to both sides (read-only) gives it that long to land
        both(sides, RequestType.STATUS)
        for side in sides:
            side.start_tick()
        for sub in subs:
            header, uid = sub.recv_multipart()
            assert header[:2] == bytes((2, RequestType.BREAKPOINT_REACHED))
            assert uid == str(FIRST_FAILURE).encode()
        ours, theirs = both(sides, RequestType.STATUS)  # the tick waits at the breakpoint
        assert ours[1] == theirs[1]
        codes = dict(statuses(ours[1]))
        assert codes[FALLBACK] == 1 and codes[FIRST_FAILURE] == 0
        unlock = {"uid": FIRST_FAILURE, "desired_status": "SUCCESS", "position": 0,
                  "remove_when_done": True}
        for reply in both(sides, RequestType.BREAKPOINT_UNLOCK, json.dumps(unlock).encode()):
            assert len(reply) == 1
        results = [side.readline() for side in sides]
        # AlwaysFailure answered SUCCESS: the Fallback succeeds without the stepper
        assert results == ["SUCCESS", "SUCCESS"]
        ours, theirs = both(sides, RequestType.STATUS)
        assert ours[1] == theirs[1]
        assert [json.loads(r[1]) for r in both(sides, RequestType.HOOKS_DUMP)] == [[], []]
    finally:
        ctx.destroy(linger=0)


# -- tampbt's publisher on its own -------------------------------------------------------

def test_a_lost_client_lets_a_breakpoint_go() -> None:
    side = OurSide(max_heartbeat_delay=0.3)
    try:
        hook = {"enabled": True, "uid": FIRST_FAILURE, "mode": 0, "once": False,
                "desired_status": "SUCCESS", "position": 0}
        side.client(RequestType.HOOK_INSERT, json.dumps(hook).encode())
        side.start_tick()
        # no request comes: the hook is disabled and AlwaysFailure ticks as itself
        assert side.readline() == "RUNNING"
        assert side.tree.node_by_path("top").status is NodeStatus.RUNNING
        dumped = json.loads(side.client(RequestType.HOOKS_DUMP)[1])
        assert dumped[0]["enabled"] is True  # requests again: hooks back on
    finally:
        side.close()


def test_set_tree_serves_the_edited_tree_under_a_new_id() -> None:
    side = OurSide()
    try:
        first = side.client(RequestType.FULLTREE)
        side.tick()
        side.tree.replace_subtree("Sub", '<root BTCPP_format="4"><BehaviorTree ID="Sub"><Sequence>'
                                  '<Ping name="p1"/><Ping name="p2"/></Sequence>'
                                  '</BehaviorTree></root>')
        side.publisher.set_tree(side.tree)
        second = side.client(RequestType.FULLTREE)
        assert second[0][6:] != first[0][6:]
        names = {e.get("name") for e in ET.fromstring(second[1]).iter()}
        assert {"p1", "p2"} <= names and "p1" not in {
            e.get("name") for e in ET.fromstring(first[1]).iter()}
        uids = [uid for uid, _ in statuses(side.client(RequestType.STATUS)[1])]
        assert sorted(uids) == sorted(node.uid for node in side.tree.nodes)
        # the running branch shows at once, the new nodes too once they run
        assert dict(statuses(side.client(RequestType.STATUS)[1]))[STEPPER] == 1
        while side.tick() == "RUNNING":
            pass
        new = [n.uid for n in side.tree.nodes if n.name in ("p1", "p2")]
        codes = dict(statuses(side.client(RequestType.STATUS)[1]))
        assert [codes[uid] for uid in new] == [12, 12]
    finally:
        side.close()


def test_close_frees_both_ports_and_a_taken_port_is_refused() -> None:
    tree = make_tree()
    port = free_port_pair(before=1)  # port - 1 must be free too: the second publisher's
    publisher = Groot2Publisher(tree, port)
    with pytest.raises(PortInUseError) as caught:
        Groot2Publisher(make_tree(), port - 1)  # its PUB port is our REP port
    assert caught.value.port == port
    with pytest.raises(PortInUseError):
        check_ports_free(port)
    publisher.close()
    publisher.close()  # idempotent
    check_ports_free(port)
    with Groot2Publisher(tree, port) as again:
        assert again.publisher_port == port + 1


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1)
    | st.floats(allow_nan=False) | st.text(max_size=300),
    lambda inner: st.lists(inner, max_size=20)
    | st.dictionaries(st.text(max_size=8), inner, max_size=20),
    max_leaves=60)


@given(JSON_VALUES)
@settings(max_examples=300, deadline=None)
def test_msgpack_encoding_decodes_to_the_same_value(value: object) -> None:
    assert msgpack.unpackb(msgpack_encode(value), strict_map_key=False,
                           raw=False) == value


@given(st.integers(-(2**63), 2**64 - 1) | st.text(max_size=70000) | st.none())
@settings(max_examples=200, deadline=None)
def test_msgpack_uses_the_smallest_forms(value: object) -> None:
    # msgpack-python picks the smallest integer/string forms, as nlohmann does
    assert msgpack_encode(value) == msgpack.packb(value, use_bin_type=True)


@pytest.fixture(scope="module")
def served() -> Iterator[tuple[Groot2Publisher, Client]]:
    publisher = Groot2Publisher(make_tree(), free_port_pair())
    client = Client(publisher.server_port)
    yield publisher, client
    client.close()
    publisher.close()


@given(st.lists(st.binary(max_size=40), min_size=1, max_size=4))
@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_any_request_gets_a_reply_and_the_server_goes_on(served, frames: list[bytes]) -> None:
    publisher, client = served
    reply = client.raw(frames)
    assert reply is not None
    assert reply[0] == b"error" or reply[0][6:] == publisher.tree_id
    assert client(RequestType.FULLTREE)[1].startswith(b'<root BTCPP_format="4">')


# -- (b) btview, a Groot2 client written elsewhere ----------------------------------------

def test_btview_shows_the_tree_and_its_live_statuses() -> None:
    btview_client = pytest.importorskip("btview.client")
    from btview.model import NodeStatus as ViewStatus
    from btview.render import render_tree
    from btview.session import MonitorSession

    side = OurSide()
    source = btview_client.Groot2Client("127.0.0.1", side.port, timeout_ms=3000)
    session = MonitorSession(source)
    try:
        assert session.refresh_tree(), session.last_error
        view = session.tree
        assert view is not None
        assert {uid: node.name for uid, node in view.by_uid.items() if node.kind.name != "SUBTREE"
                } == {n.uid: n.name for n in side.tree.nodes if n.kind.name != "SUBTREE"}
        assert view.by_uid[STEPPER].registration == "Step"
        for _ in range(3):
            side.tick()
            assert session.poll(), session.last_error
            for node in side.tree.nodes:
                assert session.statuses[node.uid].status.value == node.status.value
            text = render_tree(view, session.statuses, show_uid=True).plain
            running = [line for line in text.splitlines() if "stepper" in line]
            if side.tree.root.status is NodeStatus.RUNNING:
                assert len(running) == 1 and "RUNNING" in running[0]
        # after SUCCESS the root is back to IDLE, remembered as "was SUCCESS"
        root = session.statuses[side.tree.root.uid]
        assert root.status is ViewStatus.IDLE and root.previous is ViewStatus.SUCCESS
        assert source.fetch_blackboard(["Main"]) == {
            "Main": {"a": 1, "b": "hi", "c": 2.5, "big": 70000, "neg": -3}}
        # an edited tree: btview sees a new tree id and the new nodes on refresh
        old_uuid = source.tree_uuid
        side.tree.replace_subtree("Sub", '<root BTCPP_format="4"><BehaviorTree ID="Sub">'
                                  '<Ping name="pong"/></BehaviorTree></root>')
        side.publisher.set_tree(side.tree)
        assert session.poll() and source.tree_uuid != old_uuid
        assert session.refresh_tree()
        assert "pong" in {node.name for node in session.tree.by_uid.values()}
    finally:
        session.close()
        side.close()


# -- GrootObserver and (c) tampbt run --groot --------------------------------------------

def test_groot_observer_follows_the_runs_trees() -> None:
    port = free_port_pair()
    said: list[str] = []
    observer = GrootObserver(port=port, say=said.append)
    client = Client(port)
    try:
        tree = make_tree()
        observer.tree_changed(tree, None)  # type: ignore[arg-type]  # unused by the observer
        assert said == [f"Groot2: connect to localhost:{port}"]
        first = client(RequestType.FULLTREE)[0][6:]
        edited = make_tree(TREE_XML.replace('name="stepper"', 'name="walker"'))
        observer.tree_changed(edited, None)  # type: ignore[arg-type]
        reply = client(RequestType.FULLTREE)
        assert reply[0][6:] != first and b'name="walker"' in reply[1]
        assert len(said) == 1
        observer.finished(None)  # type: ignore[arg-type]
        check_ports_free(port)
    finally:
        client.close()
        observer.close()


def test_groot_observer_refuses_a_taken_port_at_once() -> None:
    port = free_port_pair()
    with Groot2Publisher(make_tree(), port), pytest.raises(UsageError) as caught:
        GrootObserver(port=port + 1)
    assert f"port {port + 1} is already in use" in str(caught.value)
    assert "--groot OTHER_PORT" in str(caught.value)


def test_run_with_a_taken_groot_port_is_one_line_error(tmp_path: Path) -> None:
    port = free_port_pair()
    record = tmp_path / "run"
    with Groot2Publisher(make_tree(), port):
        done = run_cli("run", "rearrange", "--groot", str(port), "--record", str(record))
    assert done.returncode == 2
    assert_one_line_error(done, f"--groot {port}", "already in use", "--groot OTHER_PORT")
    assert not record.exists()  # refused before anything was planned or written


def test_run_with_groot_serves_the_running_tree(tmp_path: Path) -> None:
    port = free_port_pair()
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    run = subprocess.Popen(
        [sys.executable, "-m", "tampbt", "run", "rearrange", "--groot", str(port),
         "--perturb", "nudge@1", "--record", str(tmp_path / "run")],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client = Client(port, timeout_ms=200)
    trees: dict[bytes, bytes] = {}
    buffers: set[bytes] = set()
    try:
        while run.poll() is None:
            reply = client.raw([struct.pack("<BBI", 2, RequestType.STATUS, 1)])
            if reply is None:
                continue
            buffers.add(reply[1])
            tree_id = reply[0][6:]
            if tree_id not in trees:
                full = client.raw([struct.pack("<BBI", 2, RequestType.FULLTREE, 2)])
                if full is not None:
                    trees[full[0][6:]] = full[1]
        out, err = run.communicate(timeout=120)
    finally:
        client.close()
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err
    assert f"Groot2: connect to localhost:{port}" in err
    assert "outcome: success" in out and "replans: motion 1" in out
    # the generated tree, then the tree ReplanMotion edited: two ids, two XML documents
    assert len(trees) == 2, err
    for xml in trees.values():
        root = ET.fromstring(xml)
        assert root.find("BehaviorTree[@ID='MainTree']") is not None
        assert root.find("TreeNodesModel") is not None
    # statuses changed while it ran: RUNNING nodes, then nodes back to idle
    codes = [set(code for _, code in statuses(b)) for b in buffers]
    assert len(buffers) > 5
    assert any(1 in c for c in codes) and any(c & {12, 13} for c in codes)
    check_ports_free(port)  # the run freed its ports


def test_a_port_outside_the_range_is_refused() -> None:
    with pytest.raises(ValueError, match=r"outside 1\.\.65534"):
        Groot2Publisher(make_tree(), 65535)
    with pytest.raises(ValueError, match=r"outside 1\.\.65534"):
        check_ports_free(0)
