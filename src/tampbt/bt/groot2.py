"""Live monitoring with Groot2: BehaviorTree.CPP 4.x's ``Groot2Publisher`` protocol.

Two ZeroMQ sockets, as BT.CPP 4.8.2 binds them (``tcp://*:PORT`` and ``PORT+1``):

* a REP server on ``server_port``. Every request is a multipart message whose first frame
  is a 6-byte header: protocol id (uint8, 2), request type (one ASCII byte), a request id
  (uint32, little endian). The reply's first frame echoes that header (protocol set to 2)
  followed by the 16-byte unique id of the tree being served, then the payload:

  ==================  ====  =============================================================
  FULLTREE            T     the tree XML (``write_tree_instance``: ``_uid``, ``_fullpath``,
                            TreeNodesModel), as in the ``.btlog`` header
  STATUS              S     3 bytes per node: uid (uint16 LE) + status; a node back to IDLE
                            reports 10 + the status it left (BT.CPP's "idle from ...")
  BLACKBOARD          B     2nd frame ``name;name;...`` (SubTree paths, the main tree by
                            its ID): a MessagePack map {name: {key: value}}, as
                            ``nlohmann::json::to_msgpack`` of ``ExportBlackboardToJSON``
  HOOK_INSERT         I     2nd frame: a hook (or a list of them) as JSON
  HOOK_REMOVE         R     2nd frame ``{"uid", "position"}``
  BREAKPOINT_UNLOCK   U     2nd frame ``{"uid", "desired_status", "position",
                            "remove_when_done"}``
  HOOKS_DUMP          D     the hooks as a JSON array
  REMOVE_ALL_HOOKS    A     -
  DISABLE_ALL_HOOKS   X     -
  TOGGLE_RECORDING    r     2nd frame ``start`` (reply: now, microseconds since the
                            epoch) or ``stop``
  GET_TRANSITIONS     t     9 bytes per recorded transition (the last 1000): 6-byte
                            microseconds since the recording began, uid, new status
  ==================  ====  =============================================================

  An error reply is the two frames ``error``, message (BT.CPP's messages: "wrong request
  header", "must be 2 parts message", "Node ID not found", "Request not recognized").
* a PUB socket on ``server_port + 1``: a hook that is reached publishes
  ``[header BREAKPOINT_REACHED (N), str(uid)]``.

A hook replaces a node's tick from the ticking thread (``set_pre_tick_function``): a
*breakpoint* blocks the tick until Groot2 unlocks it, a *replace* hook returns its desired
status at once. As in BT.CPP, hooks are disabled (and blocked breakpoints let go) when no
request has come for ``max_heartbeat_delay`` seconds, so a client that vanishes cannot
freeze the tree.

Threading: the tree is ticked on the caller's thread; the server thread never ticks nor
touches nodes (only a hook's tick function is swapped from it, a reference store, as
BT.CPP does). The tree's status callbacks store into a byte buffer (atomic item stores;
the server copies it at once); the XML and the buffer are made by
:meth:`Groot2Publisher.set_tree` on the caller's thread; blackboards are read with atomic
reads (a copy of the key list, then each entry's value).
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import random
import struct
import threading
import time
import uuid
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, ClassVar

import zmq

from tampbt.bt.blackboard import EMPTY, Blackboard
from tampbt.bt.node import TreeNode
from tampbt.bt.status import FAILURE, IDLE, SUCCESS, NodeStatus
from tampbt.bt.tree import Tree
from tampbt.bt.xml_writer import write_tree_instance

__all__ = [
    "DEFAULT_PORT",
    "PROTOCOL_ID",
    "Groot2Publisher",
    "PortInUseError",
    "RequestType",
    "check_ports_free",
    "msgpack_encode",
]

PROTOCOL_ID = 2
DEFAULT_PORT = 1667
_HEADER = struct.Struct("<BBI")  # protocol, request type, request id
HEADER_SIZE = _HEADER.size  # 6
_IDLE_FROM = 10  # a node back to IDLE reports 10 + its previous status
_MAX_TRANSITIONS = 1000  # BT.CPP keeps the last 1000 recorded transitions
_FLT_MAX = 3.4028234663852886e38
_POLL_MS = 20  # server loop period: close() latency and heartbeat resolution


class RequestType:
    """Request type bytes (``BT::Monitor::RequestType``)."""

    FULLTREE = ord("T")
    STATUS = ord("S")
    BLACKBOARD = ord("B")
    HOOK_INSERT = ord("I")
    HOOK_REMOVE = ord("R")
    BREAKPOINT_REACHED = ord("N")
    BREAKPOINT_UNLOCK = ord("U")
    HOOKS_DUMP = ord("D")
    REMOVE_ALL_HOOKS = ord("A")
    DISABLE_ALL_HOOKS = ord("X")
    TOGGLE_RECORDING = ord("r")
    GET_TRANSITIONS = ord("t")


class PortInUseError(OSError):
    """The server port or the one after it is taken by another process."""

    def __init__(self, port: int) -> None:
        super().__init__(errno.EADDRINUSE, f"port {port} is already in use")
        self.port = port


class _RequestError(Exception):
    """A request the server answers with an error reply."""


def _bind(sock: zmq.Socket, port: int) -> None:
    """Bind ``tcp://*:port`` as BT.CPP does; a failure is an ``OSError`` naming the port
    (:class:`PortInUseError` when it is taken)."""
    try:
        sock.bind(f"tcp://*:{port}")
    except zmq.ZMQError as error:
        if error.errno == errno.EADDRINUSE:
            raise PortInUseError(port) from None
        raise OSError(error.errno, f"cannot listen on port {port}: {error.strerror}") from None


def check_ports_free(server_port: int) -> None:
    """Raise :class:`PortInUseError` (or another ``OSError``) unless ``server_port`` and
    ``server_port + 1`` can be bound now (binds and releases them, as the publisher
    would bind them)."""
    if not 1 <= server_port <= 65534:
        raise ValueError(f"Groot2 server port {server_port} is outside 1..65534")
    ctx = zmq.Context()
    sockets = []
    try:
        for port in (server_port, server_port + 1):
            sock = ctx.socket(zmq.PUB)
            sock.setsockopt(zmq.LINGER, 0)
            sockets.append(sock)
            _bind(sock, port)
    finally:
        for sock in sockets:
            sock.close(linger=0)
        ctx.term()


# -- MessagePack, as nlohmann::json::to_msgpack writes it --------------------------------

def msgpack_encode(value: Any) -> bytes:
    """``value`` (None, bool, int, float, str, list, dict with str keys) in MessagePack with
    nlohmann's choices: the smallest integer form, a float as float32 when that is exact,
    map keys sorted (a JSON object is a sorted map there)."""
    out = bytearray()
    _pack(value, out)
    return bytes(out)


def _pack(value: Any, out: bytearray) -> None:
    if value is None:
        out.append(0xC0)
    elif value is True or value is False:
        out.append(0xC3 if value else 0xC2)
    elif isinstance(value, int):
        _pack_int(value, out)
    elif isinstance(value, float):
        # float32 when exact (finite and in range), as nlohmann's write_compact_float
        exact = (math.isfinite(value) and abs(value) <= _FLT_MAX
                 and struct.unpack(">f", struct.pack(">f", value))[0] == value)
        out += b"\xca" + struct.pack(">f", value) if exact else b"\xcb" + struct.pack(">d", value)
    elif isinstance(value, str):
        data = value.encode("utf-8")
        n = len(data)
        if n <= 31:
            out.append(0xA0 | n)
        elif n <= 0xFF:
            out += bytes((0xD9, n))
        elif n <= 0xFFFF:
            out += b"\xda" + struct.pack(">H", n)
        else:
            out += b"\xdb" + struct.pack(">I", n)
        out += data
    elif isinstance(value, (list, tuple)):
        _container_header(len(value), 0x90, b"\xdc", b"\xdd", out)
        for item in value:
            _pack(item, out)
    elif isinstance(value, dict):
        _container_header(len(value), 0x80, b"\xde", b"\xdf", out)
        for key in sorted(value):
            _pack(str(key), out)
            _pack(value[key], out)
    else:
        raise TypeError(f"cannot encode {type(value).__name__} in MessagePack")


def _container_header(n: int, fix: int, code16: bytes, code32: bytes, out: bytearray) -> None:
    """An array's or a map's length: fixarray/fixmap up to 15 entries, then 16 or 32 bit."""
    if n <= 15:
        out.append(fix | n)
    elif n <= 0xFFFF:
        out += code16 + struct.pack(">H", n)
    else:
        out += code32 + struct.pack(">I", n)


def _pack_int(value: int, out: bytearray) -> None:
    if value >= 0:
        if value < 0x80:
            out.append(value)
        elif value <= 0xFF:
            out += bytes((0xCC, value))
        elif value <= 0xFFFF:
            out += b"\xcd" + struct.pack(">H", value)
        elif value <= 0xFFFFFFFF:
            out += b"\xce" + struct.pack(">I", value)
        else:
            out += b"\xcf" + struct.pack(">Q", value)
    elif value >= -32:
        out += struct.pack(">b", value)
    elif value >= -0x80:
        out += b"\xd0" + struct.pack(">b", value)
    elif value >= -0x8000:
        out += b"\xd1" + struct.pack(">h", value)
    elif value >= -0x80000000:
        out += b"\xd2" + struct.pack(">i", value)
    else:
        out += b"\xd3" + struct.pack(">q", value)


def _json_value(value: Any) -> Any:
    """A blackboard value as BT.CPP's ``JsonExporter`` gives it: strings, numbers (an
    integral value, bool included, is an int64 in a ``BT::Any``) and vectors of those;
    anything else (no JSON converter registered) is null."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int):
        return value if -(2**63) <= value < 2**64 else None
    if isinstance(value, float):
        return value
    scalar = _numpy_scalar(value)
    if scalar is not None:
        return _json_value(scalar)
    if isinstance(value, (list, tuple)) or _is_vector(value):
        items = [_plain(i) for i in value]
        kinds = {type(i) for i in items}
        if kinds == {int, float}:
            return [float(i) for i in items]  # a std::vector<double>
        # std::vector<double|int|std::string|bool>: one element type; bools stay booleans
        if len(kinds) <= 1 and kinds <= {float, int, str, bool}:
            return items
    return None


def _plain(value: Any) -> Any:
    scalar = _numpy_scalar(value)
    return value if scalar is None else scalar


def _numpy_scalar(value: Any) -> Any:
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == ():
        with contextlib.suppress(Exception):
            result = item()
            if isinstance(result, (bool, int, float)):
                return result
    return None


def _is_vector(value: Any) -> bool:
    shape = getattr(value, "shape", None)
    return isinstance(shape, tuple) and len(shape) == 1 and hasattr(value, "tolist")


def blackboard_json(blackboard: Blackboard) -> dict[str, Any]:
    """The local entries of ``blackboard`` as ``ExportBlackboardToJSON`` gives them
    (safe from another thread: a copy of the key list, then one read per entry)."""
    out: dict[str, Any] = {}
    keys = blackboard.keys()  # a list copy: the ticking thread may add keys meanwhile
    for key in keys:
        entry = blackboard.get_entry(key)
        if entry is None:
            continue  # removed meanwhile
        value = entry.value
        out[key] = None if value is EMPTY else _json_value(value)
    return out


# -- hooks ---------------------------------------------------------------------------------

_PRE, _POST = 0, 1
_BREAKPOINT, _REPLACE = 0, 1


@dataclass(eq=False)
class _Hook:
    uid: int
    enabled: bool = True
    position: int = _PRE
    mode: int = _BREAKPOINT
    once: bool = False
    desired_status: NodeStatus = NodeStatus.SKIPPED
    ready: bool = False
    cond: threading.Condition = field(default_factory=threading.Condition)

    def update(self, data: dict[str, Any]) -> None:
        """Fields from Groot2's JSON (every key required, as BT.CPP's ``from_json``)."""
        try:
            enabled, uid, once = data["enabled"], data["uid"], data["once"]
            mode, position, desired = data["mode"], data["position"], data["desired_status"]
        except KeyError as missing:
            raise _RequestError(f"hook: missing key {missing}") from None
        except TypeError:
            raise _RequestError("hook: a JSON object expected") from None
        try:
            status = NodeStatus[desired]
        except (KeyError, TypeError):
            raise _RequestError(f"hook: invalid desired_status {desired!r}") from None
        self.enabled, self.uid, self.once = bool(enabled), _uid16(uid), bool(once)
        self.mode, self.position, self.desired_status = int(mode), int(position), status

    def to_json(self) -> dict[str, Any]:
        return {"enabled": self.enabled, "uid": self.uid, "mode": self.mode, "once": self.once,
                "desired_status": self.desired_status.name, "position": self.position}


def _uid16(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 0xFFFF:
        raise _RequestError(f"invalid node uid {value!r}")
    return value


@dataclass(frozen=True)
class _Request:
    """A request's frames: the header, then (for some types) one payload part."""

    frames: list[bytes]

    def second(self) -> bytes:
        if len(self.frames) != 2:
            raise _RequestError("must be 2 parts message")
        return self.frames[1]

    def second_json(self) -> Any:
        try:
            return json.loads(self.second())
        except ValueError as error:
            raise _RequestError(f"invalid JSON: {error}") from None


@dataclass
class _Served:
    """Everything derived from one tree; replaced as a whole by ``set_tree``."""

    tree: Tree
    tree_id: bytes
    xml: bytes
    status: bytearray
    offsets: dict[int, int]  # uid -> index of its status byte
    nodes: dict[int, TreeNode]
    blackboards: dict[str, Blackboard]


def _subtree_nodes(tree: Tree) -> Iterator[TreeNode]:
    """Nodes in BT.CPP's status-buffer order: subtree by subtree, each one's own nodes."""
    seen: set[int] = set()
    for sub in tree.subtrees:
        for node in sub.nodes:
            if id(node) not in seen:
                seen.add(id(node))
                yield node
    for node in tree.nodes:  # defensive: a node no instance lists still gets a status
        if id(node) not in seen:
            seen.add(id(node))
            yield node


class Groot2Publisher:
    """Serve ``tree`` to Groot2 (and any Groot2-protocol client) on ``server_port`` (REP)
    and ``server_port + 1`` (PUB) until :meth:`close`.

    Raises :class:`PortInUseError` when a port is taken (another ``OSError`` when it
    cannot be bound for another reason). :meth:`set_tree` switches to
    another tree (or the same one after it was edited): new XML, statuses and a new
    unique id, which tells Groot2 to fetch the tree again.
    """

    def __init__(self, tree: Tree, server_port: int = DEFAULT_PORT, *,
                 max_heartbeat_delay: float = 5.0) -> None:
        if not 1 <= server_port <= 65534:
            raise ValueError(f"Groot2 server port {server_port} is outside 1..65534")
        self.server_port = server_port
        self.publisher_port = server_port + 1
        self.max_heartbeat_delay = max_heartbeat_delay
        self._lock = threading.Lock()  # guards swapping _served and the recording state
        self._hooks_lock = threading.Lock()
        self._hooks: dict[int, _Hook] = {}
        self._recording = False
        self._recording_start = 0.0
        self._transitions: deque[tuple[float, int, int]] = deque(maxlen=_MAX_TRANSITIONS)
        self._unsubscribe: Callable[[], None] | None = None
        self._served: _Served | None = None
        self._closed = False
        self._stop = threading.Event()
        self._last_request = time.monotonic()
        self._ctx = zmq.Context()
        self._server = self._ctx.socket(zmq.REP)
        self._publisher = self._ctx.socket(zmq.PUB)
        self._pub_lock = threading.Lock()
        for sock in (self._server, self._publisher):
            sock.setsockopt(zmq.LINGER, 0)
            sock.setsockopt(zmq.SNDTIMEO, 1000)
        try:
            _bind(self._server, server_port)
            _bind(self._publisher, server_port + 1)
            self.set_tree(tree)
        except BaseException:
            self._release_sockets()
            raise
        self._thread = threading.Thread(target=self._serve, name=f"groot2-{server_port}",
                                        daemon=True)
        self._thread.start()

    # -- tree ------------------------------------------------------------------------
    @property
    def tree(self) -> Tree:
        """The tree being served."""
        assert self._served is not None
        return self._served.tree

    @property
    def tree_id(self) -> bytes:
        """The 16-byte unique id in every reply header (a random UUID per tree served)."""
        assert self._served is not None
        return self._served.tree_id

    def set_tree(self, tree: Tree) -> None:
        """Serve ``tree`` from now on (call it on the ticking thread, between ticks).

        Hooks are removed (their nodes may be gone); statuses start from the nodes' current
        ones, so a tree swapped in mid-run shows its RUNNING branch at once.
        """
        nodes = list(_subtree_nodes(tree))
        status = bytearray(3 * len(nodes))
        offsets: dict[int, int] = {}
        by_uid: dict[int, TreeNode] = {}
        for index, node in enumerate(nodes):
            uid = node.uid & 0xFFFF
            struct.pack_into("<H", status, 3 * index, uid)
            status[3 * index + 2] = node.status.value
            offsets[uid] = 3 * index + 2
            by_uid[uid] = node
        blackboards = {(sub.instance_name or sub.tree_id): sub.blackboard
                       for sub in tree.subtrees}
        xml = write_tree_instance(tree, add_metadata=True, add_builtin_models=True).encode()
        served = _Served(tree, uuid.uuid4().bytes, xml, status, offsets, by_uid, blackboards)
        self.remove_all_hooks()
        if self._unsubscribe is not None:
            self._unsubscribe()
        with self._lock:
            self._served = served
        self._unsubscribe = tree.subscribe(self._on_status)

    def _on_status(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                   status: NodeStatus) -> None:
        # On the ticking thread, once per transition: no lock. A bytearray item store and
        # a deque append are atomic; a buffer swapped out by set_tree meanwhile is dropped.
        served = self._served
        uid = node.uid & 0xFFFF
        offset = served.offsets.get(uid) if served is not None else None
        if offset is None or served is None or served.nodes[uid] is not node:
            return  # a node created by an edit: served after the next set_tree
        served.status[offset] = _IDLE_FROM + prev.value if status is IDLE else status.value
        if self._recording:
            self._transitions.append((timestamp, uid, status.value))

    # -- lifecycle -----------------------------------------------------------------------
    def close(self) -> None:
        """Stop the server, let go of blocked breakpoints, remove hooks, free the ports."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        self._thread.join()
        self.remove_all_hooks()
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        self._release_sockets()

    def _release_sockets(self) -> None:
        for sock in (self._server, self._publisher):
            sock.close(linger=0)
        self._ctx.term()

    def __enter__(self) -> Groot2Publisher:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- server thread -------------------------------------------------------------------
    def _serve(self) -> None:
        heartbeat = True
        while not self._stop.is_set():
            if self._server.poll(_POLL_MS):
                frames = self._server.recv_multipart()
                self._last_request = time.monotonic()
                if not heartbeat:  # the client is back: hooks on before it is answered
                    heartbeat = True
                    self._enable_all_hooks(True)
                try:
                    reply = self._answer(frames)
                except _RequestError as error:
                    reply = [b"error", str(error).encode()]
                except Exception as error:  # never leave the REP socket without a reply
                    reply = [b"error", f"{type(error).__name__}: {error}".encode()]
                with contextlib.suppress(zmq.ZMQError):
                    self._server.send_multipart(reply)
            # Without requests for a while Groot2 is gone: hooks off, as BT.CPP does.
            alive = time.monotonic() - self._last_request < self.max_heartbeat_delay
            if alive != heartbeat:
                heartbeat = alive
                self._enable_all_hooks(alive)

    def _answer(self, frames: list[bytes]) -> list[bytes]:
        head = frames[0]
        if len(head) != HEADER_SIZE:
            raise _RequestError("wrong request header")
        _protocol, kind, request_id = _HEADER.unpack(head)
        with self._lock:
            served = self._served
        assert served is not None
        reply = [_HEADER.pack(PROTOCOL_ID, kind, request_id) + served.tree_id]
        handler = self._HANDLERS.get(kind)
        if handler is None:
            raise _RequestError("Request not recognized")
        part = handler(self, served, _Request(frames))
        if part is not None:
            reply.append(part)
        return reply

    # -- request handlers: each answers one RequestType, with the reply's second part or
    # None (a reply of the header alone); _RequestError for a malformed request ---------
    def _fulltree(self, served: _Served, request: _Request) -> bytes | None:
        return served.xml

    def _status(self, served: _Served, request: _Request) -> bytes | None:
        return bytes(served.status)  # one atomic copy

    def _blackboard(self, served: _Served, request: _Request) -> bytes | None:
        names = request.second().decode("utf-8", "replace").split(";")
        dump: dict[str, Any] = {name: blackboard_json(served.blackboards[name])
                                for name in names if name in served.blackboards}
        # nlohmann::json() stays null when no name matched
        return msgpack_encode(dump if dump else None)

    def _hook_insert(self, served: _Served, request: _Request) -> bytes | None:
        data = request.second_json()
        for item in data if isinstance(data, list) else [data]:
            self._insert_hook(served, item)
        return None

    def _breakpoint_unlock(self, served: _Served, request: _Request) -> bytes | None:
        data = request.second_json()
        try:
            uid, desired = data["uid"], data["desired_status"]
            position, remove = data["position"], data["remove_when_done"]
        except (KeyError, TypeError) as error:
            raise _RequestError(f"breakpoint_unlock: missing {error}") from None
        # BT.CPP: SUCCESS or FAILURE, anything else SKIPPED (tick the node itself)
        status = {"SUCCESS": SUCCESS, "FAILURE": FAILURE}.get(desired, NodeStatus.SKIPPED)
        if not self._unlock(served, _uid16(uid), int(position), status, bool(remove)):
            raise _RequestError("Node ID not found")
        return None

    def _remove_all_hooks(self, served: _Served, request: _Request) -> bytes | None:
        self.remove_all_hooks()
        return None

    def _disable_all_hooks(self, served: _Served, request: _Request) -> bytes | None:
        self._enable_all_hooks(False)
        return None

    def _hook_remove(self, served: _Served, request: _Request) -> bytes | None:
        data = request.second_json()
        try:
            uid, position = data["uid"], data["position"]
        except (KeyError, TypeError) as error:
            raise _RequestError(f"hook_remove: missing {error}") from None
        if not self._remove_hook(served, _uid16(uid), int(position)):
            raise _RequestError("Node ID not found")
        return None

    def _hooks_dump(self, served: _Served, request: _Request) -> bytes | None:
        with self._hooks_lock:
            hooks = [h.to_json() for h in self._hooks.values()]
        return json.dumps(hooks, sort_keys=True, separators=(",", ":")).encode()

    def _toggle_recording(self, served: _Served, request: _Request) -> bytes | None:
        command = request.second()
        if command == b"start":
            now = time.time()
            with self._lock:
                self._recording_start = now
                self._transitions.clear()
                self._recording = True
            return str(int(now * 1e6)).encode()
        if command == b"stop":
            with self._lock:
                self._recording = False
        return None

    def _get_transitions(self, served: _Served, request: _Request) -> bytes | None:
        with self._lock:
            records, start = list(self._transitions), self._recording_start
            self._transitions.clear()
        buffer = bytearray()
        for timestamp, uid, status_value in records:
            delta = max(int((timestamp - start) * 1e6), 0)
            buffer += delta.to_bytes(8, "little")[:6] + struct.pack("<HB", uid, status_value)
        return bytes(buffer)

    _HANDLERS: ClassVar[dict[int, Callable[[Groot2Publisher, _Served, _Request],
                                           bytes | None]]] = {
        RequestType.FULLTREE: _fulltree,
        RequestType.STATUS: _status,
        RequestType.BLACKBOARD: _blackboard,
        RequestType.HOOK_INSERT: _hook_insert,
        RequestType.BREAKPOINT_UNLOCK: _breakpoint_unlock,
        RequestType.REMOVE_ALL_HOOKS: _remove_all_hooks,
        RequestType.DISABLE_ALL_HOOKS: _disable_all_hooks,
        RequestType.HOOK_REMOVE: _hook_remove,
        RequestType.HOOKS_DUMP: _hooks_dump,
        RequestType.TOGGLE_RECORDING: _toggle_recording,
        RequestType.GET_TRANSITIONS: _get_transitions,
    }

    # -- hooks ---------------------------------------------------------------------------
    # BT.CPP 4.8.2 files every hook, whatever its position, among the pre-tick hooks and
    # looks a POST one up among post hooks, which stay empty: removing or unlocking a POST
    # hook answers "Node ID not found" there, and here too, so clients see the same replies.
    def _get_hook(self, position: int, uid: int) -> _Hook | None:
        if position != _PRE:
            return None
        with self._hooks_lock:
            return self._hooks.get(uid)

    def _insert_hook(self, served: _Served, data: Any) -> None:
        if not isinstance(data, dict):
            raise _RequestError("hook: a JSON object expected")
        uid = _uid16(data.get("uid"))
        hook = self._get_hook(int(data.get("position", _PRE)), uid)
        if hook is not None:
            with hook.cond:
                was_breakpoint = hook.mode == _BREAKPOINT
                hook.update(data)
                if was_breakpoint and hook.mode == _REPLACE:
                    hook.ready = True  # no longer interactive: let a blocked tick go on
                    hook.cond.notify_all()
            return
        hook = _Hook(uid)
        hook.update(data)
        node = served.nodes.get(hook.uid)
        if node is None:
            return  # BT.CPP ignores a hook on an unknown node (and still replies)
        with self._hooks_lock:
            self._hooks[hook.uid] = hook
        node.set_pre_tick_function(self._hook_function(hook))

    def _hook_function(self, hook: _Hook) -> Callable[[TreeNode], NodeStatus | None]:
        def reached(node: TreeNode) -> NodeStatus | None:
            with hook.cond:
                if not hook.enabled:
                    return None
                self._publish_breakpoint(hook.uid)
                if hook.mode == _BREAKPOINT:
                    # short waits: Ctrl-C still ends the run, close() still lets go
                    while not (hook.ready or not hook.enabled or self._closed):
                        hook.cond.wait(0.1)
                    hook.ready = False
                    if not hook.enabled or self._closed:
                        return None
                if hook.once:
                    with self._hooks_lock:
                        if self._hooks.get(hook.uid) is hook:
                            del self._hooks[hook.uid]
                    node.set_pre_tick_function(None)
                status = hook.desired_status
                return status if status is SUCCESS or status is FAILURE else None

        return reached

    def _publish_breakpoint(self, uid: int) -> None:
        header = _HEADER.pack(PROTOCOL_ID, RequestType.BREAKPOINT_REACHED,
                              random.getrandbits(32))
        with self._pub_lock, contextlib.suppress(zmq.ZMQError):
            if not self._closed:
                self._publisher.send_multipart([header, str(uid).encode()])

    def _unlock(self, served: _Served, uid: int, position: int, status: NodeStatus,
                remove: bool) -> bool:
        if uid not in served.nodes:
            return False
        hook = self._get_hook(position, uid)
        if hook is None:
            return False
        with hook.cond:
            hook.desired_status = status
            hook.once = hook.once or remove
            if hook.mode == _BREAKPOINT:
                hook.ready = True
                hook.cond.notify_all()
        return True

    def _remove_hook(self, served: _Served, uid: int, position: int) -> bool:
        node = served.nodes.get(uid)
        hook = self._get_hook(position, uid)
        if node is None or hook is None:
            return False
        with self._hooks_lock:
            self._hooks.pop(uid, None)
        # The node's tick function is swapped from this thread, as BT.CPP does: a reference
        # assignment, read once per tick by the ticking thread.
        node.set_pre_tick_function(None)
        with hook.cond:
            if hook.mode == _BREAKPOINT:
                hook.enabled = False
                hook.cond.notify_all()
        return True

    def remove_all_hooks(self) -> None:
        """Remove every hook (a blocked breakpoint lets its tick go on)."""
        with self._hooks_lock:
            hooks, self._hooks = list(self._hooks.values()), {}
        served = self._served
        for hook in hooks:
            node = served.nodes.get(hook.uid) if served is not None else None
            if node is not None:
                node.set_pre_tick_function(None)
            with hook.cond:
                hook.enabled = False
                hook.cond.notify_all()

    def _enable_all_hooks(self, enable: bool) -> None:
        with self._hooks_lock:
            hooks = list(self._hooks.values())
        for hook in hooks:
            with hook.cond:
                hook.enabled = enable
                if not enable:
                    hook.cond.notify_all()
