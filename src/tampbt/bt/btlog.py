"""Groot2-compatible ``.btlog`` files (BT.CPP ``FileLogger2``) and a reader for them.

Layout (little endian), as ``src/loggers/bt_file_logger_v2.cpp`` writes it (the same in
BT.CPP 4.8.2 and 4.10.0):

* the 18 bytes ``b"BTCPP4-FileLogger2"``, then one byte protocol version (1);
* int32 length N, then N bytes of tree XML (``WriteTreeToXML(tree, true, true)``: one
  ``BehaviorTree`` per SubTree instance with ``_fullpath``, every node with ``_uid``, and a
  TreeNodesModel of every registered node type, built-ins included). No NUL terminator;
* int64 first timestamp, microseconds since the epoch, taken after the XML is built;
* then 9 bytes per transition: the low 6 bytes of (timestamp - first timestamp) in
  microseconds, uint16 node uid, uint8 *new* status (0 IDLE, 1 RUNNING, 2 SUCCESS,
  3 FAILURE, 4 SKIPPED). The previous status is not stored; transitions to IDLE are.

BT.CPP queues transitions and a writer thread appends them, flushing the file, at most
every 10 ms; :class:`FileLogger2` does the same, so a live file lags by a few milliseconds
and a crashed run keeps what was logged until just before it. :meth:`FileLogger2.close`
writes every queued transition (as 4.10.0's destructor does; 4.8.2's could drop the last
batch). Unlike BT.CPP's thread, ours ends after a second with nothing to write (the next
transition starts one).
"""

from __future__ import annotations

import struct
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tampbt.bt.loggers import StatusChangeLogger
from tampbt.bt.node import TreeNode
from tampbt.bt.status import NodeStatus
from tampbt.bt.tree import Tree
from tampbt.bt.xml_writer import write_tree_instance
from tampbt.errors import InputError

MAGIC = b"BTCPP4-FileLogger2"
PROTOCOL = 1
#: Bytes of one transition record.
RECORD_SIZE = 9
#: The writer wakes at most this often (BT.CPP's writer thread: 10 ms).
WRITE_PERIOD_S = 0.010
#: A writer thread with nothing to write for this long ends (the next record restarts one).
IDLE_EXIT_S = 1.0
_DELTA_MASK = (1 << 48) - 1


def encode_header(xml: str, first_timestamp_us: int) -> bytes:
    """Everything before the first transition record."""
    data = xml.encode()
    return MAGIC + bytes([PROTOCOL]) + struct.pack("<i", len(data)) + data + struct.pack(
        "<q", first_timestamp_us)


def encode_transition(delta_us: int, uid: int, status: NodeStatus) -> bytes:
    """One 9-byte record; like BT.CPP, the delta keeps its low 48 bits, the uid its low 16."""
    return (delta_us & _DELTA_MASK).to_bytes(6, "little") + struct.pack(
        "<HB", uid & 0xFFFF, status.value)


class FileLogger2(StatusChangeLogger):
    """Write transitions to a ``.btlog`` file Groot2 can replay (transitions to IDLE
    included, as BT.CPP does). A background thread writes them within ~10 ms;
    :meth:`flush` writes at once, :meth:`close` writes the rest and closes the file."""

    def __init__(self, tree: Tree, path: str | Path) -> None:
        path = Path(path)
        if path.suffix != ".btlog":
            raise ValueError("FileLogger2: the file extension must be [.btlog]")
        self._file = open(path, "wb")  # noqa: SIM115 - closed in close()
        xml = write_tree_instance(tree, add_metadata=True, add_builtin_models=True)
        self._first_us = int(time.time() * 1e6)
        self._file.write(encode_header(xml, self._first_us))
        self._file.flush()
        self._pending = bytearray()
        self._lock = threading.Lock()  # guards _pending and the file
        self._wake = threading.Condition(self._lock)
        self._closing = False
        self._writer: threading.Thread | None = None
        super().__init__(tree, show_idle=True)

    @property
    def first_timestamp_us(self) -> int:
        """The header's first timestamp, microseconds since the epoch."""
        return self._first_us

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Queue one record (a status change before the header's timestamp counts as 0;
        BT.CPP would wrap it around)."""
        record = encode_transition(max(int(timestamp * 1e6) - self._first_us, 0), node.uid,
                                   status)
        with self._lock:
            if not self._pending:
                self._wake.notify()
            self._pending += record
            if self._writer is None and not self._closing:
                self._writer = threading.Thread(target=self._write_loop, name="FileLogger2",
                                                daemon=True)
                self._writer.start()

    def _write_pending(self) -> None:
        # caller holds the lock
        if self._pending and not self._file.closed:
            self._file.write(self._pending)
            self._pending.clear()
            self._file.flush()

    def _write_loop(self) -> None:
        while True:
            with self._lock:
                if not self._wake.wait_for(lambda: bool(self._pending) or self._closing,
                                           IDLE_EXIT_S):
                    # idle: end, the next transition starts a writer again (a logger
                    # never closed leaves no thread behind)
                    self._writer = None
                    return
                if self._closing:
                    return  # close() writes the rest
            # what arrives within one period goes out in one write, as in BT.CPP
            time.sleep(WRITE_PERIOD_S)
            with self._lock:
                self._write_pending()

    def flush(self) -> None:
        """Write the queued records now."""
        with self._lock:
            self._write_pending()

    def close(self) -> None:
        """Detach, write everything queued and close the file."""
        super().close()
        with self._lock:
            self._closing = True
            self._wake.notify()
            writer = self._writer
        if writer is not None:
            writer.join()
        with self._lock:
            self._write_pending()
            self._file.close()


@dataclass
class BtLog:
    """Contents of a ``.btlog`` file; unpacks as ``xml, first_timestamp_us, transitions``."""

    xml: str
    first_timestamp_us: int
    transitions: list[tuple[int, int, NodeStatus]] = field(default_factory=list)
    protocol: int = PROTOCOL

    def __iter__(self) -> Iterator[Any]:
        return iter((self.xml, self.first_timestamp_us, self.transitions))


def read_btlog(path: str | Path) -> BtLog:
    """Parse a ``.btlog`` file; transitions are ``(usec since start, uid, status)``.

    A partial record at the end (a file still being written) is left out; anything else
    that is not FileLogger2's layout is an :class:`InputError` naming the file.
    """
    data = Path(path).read_bytes()
    where = str(path)
    hint = "a .btlog written by BT.CPP's or tampbt's FileLogger2"
    if not data.startswith(MAGIC):
        raise InputError("not a BTCPP4-FileLogger2 file (no such header)", file=where,
                         hint=hint)
    offset = len(MAGIC)
    if len(data) < offset + 5:
        raise InputError("truncated .btlog header", file=where, hint=hint)
    protocol = data[offset]
    if protocol != PROTOCOL:
        raise InputError(f".btlog protocol {protocol} is not supported (only {PROTOCOL})",
                         file=where)
    (length,) = struct.unpack_from("<i", data, offset + 1)
    offset += 5
    if length < 0 or offset + length + 8 > len(data):
        raise InputError(f"truncated .btlog header: {length} bytes of tree XML and an 8-byte "
                         f"timestamp expected, {len(data) - offset} bytes follow the length",
                         file=where, hint=hint)
    try:
        xml = data[offset:offset + length].decode()
    except UnicodeDecodeError as error:
        raise InputError(f"the tree XML in the .btlog header is not UTF-8 ({error.reason} at "
                         f"byte {offset + error.start})", file=where) from None
    offset += length
    (first,) = struct.unpack_from("<q", data, offset)
    offset += 8
    log = BtLog(xml, first, protocol=protocol)
    statuses = {s.value: s for s in NodeStatus}
    while offset + RECORD_SIZE <= len(data):
        delta = int.from_bytes(data[offset:offset + 6], "little")
        uid, value = struct.unpack_from("<HB", data, offset + 6)
        if value not in statuses:
            raise InputError(f"transition record at byte {offset} has status {value} "
                             "(0-4 expected)", file=where, hint=hint)
        log.transitions.append((delta, uid, statuses[value]))
        offset += RECORD_SIZE
    return log
