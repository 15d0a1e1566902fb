"""Groot2-compatible ``.btlog`` files (BT.CPP ``FileLogger2``) and a reader for them.

Layout (little endian), as written by BT.CPP 4.10 ``src/loggers/bt_file_logger_v2.cpp``:

* ``b"BTCPP4-FileLogger2"``, then one byte protocol version (1);
* int32 length + the tree XML (``WriteTreeToXML`` with ``_uid`` / ``_fullpath`` and the
  TreeNodesModel);
* int64 first timestamp, microseconds since the epoch;
* 9 bytes per transition: 6 bytes timestamp in microseconds since the first timestamp,
  uint16 node uid, uint8 new status (0 IDLE, 1 RUNNING, 2 SUCCESS, 3 FAILURE, 4 SKIPPED).
"""

from __future__ import annotations

import struct
import time
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.bt.loggers import StatusChangeLogger
from tampbt.bt.node import TreeNode
from tampbt.bt.status import NodeStatus
from tampbt.bt.tree import Tree
from tampbt.bt.xml_writer import write_tree_instance
from tampbt.errors import InputError

MAGIC = b"BTCPP4-FileLogger2"
PROTOCOL = 1


class FileLogger2(StatusChangeLogger):
    """Write transitions to a ``.btlog`` file Groot2 can replay (transitions to IDLE
    included, as BT.CPP does). Buffers in memory; :meth:`flush` writes."""

    def __init__(self, tree: Tree, path: str | Path) -> None:
        path = Path(path)
        if path.suffix != ".btlog":
            raise ValueError("FileLogger2: the file extension must be [.btlog]")
        self._file = open(path, "wb")  # noqa: SIM115 - closed in close()
        xml = write_tree_instance(tree, add_metadata=True, add_builtin_models=True).encode()
        self._first_us = int(time.time() * 1e6)
        self._file.write(MAGIC + bytes([PROTOCOL]) + struct.pack("<i", len(xml)) + xml
                         + struct.pack("<q", self._first_us))
        self._buffer = bytearray()
        super().__init__(tree, show_idle=True)

    def callback(self, timestamp: float, node: TreeNode, prev: NodeStatus,
                 status: NodeStatus) -> None:
        """Buffer one 9-byte record."""
        delta = max(int(timestamp * 1e6) - self._first_us, 0)
        self._buffer += delta.to_bytes(6, "little") + struct.pack("<HB", node.uid & 0xFFFF,
                                                                  status.value)

    def flush(self) -> None:
        """Write the buffered records."""
        if self._buffer and not self._file.closed:
            self._file.write(self._buffer)
            self._buffer.clear()
            self._file.flush()

    def close(self) -> None:
        """Detach, flush and close the file."""
        super().close()
        self._file.close()


@dataclass
class BtLog:
    """Contents of a ``.btlog`` file."""

    xml: str
    first_timestamp_us: int
    transitions: list[tuple[int, int, NodeStatus]] = field(default_factory=list)
    protocol: int = PROTOCOL


def read_btlog(path: str | Path) -> BtLog:
    """Parse a ``.btlog`` file; transitions are ``(usec since start, uid, status)``."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise InputError("not a BTCPP4-FileLogger2 file", file=str(path))
    offset = len(MAGIC)
    try:
        protocol = data[offset]
        (length,) = struct.unpack_from("<i", data, offset + 1)
        offset += 5
        xml = data[offset:offset + length].decode()
        offset += length
        (first,) = struct.unpack_from("<q", data, offset)
        offset += 8
    except (IndexError, struct.error, UnicodeDecodeError) as error:
        raise InputError(f"truncated .btlog header: {error}", file=str(path)) from None
    log = BtLog(xml, first, protocol=protocol)
    while offset + 9 <= len(data):
        delta = int.from_bytes(data[offset:offset + 6], "little")
        uid, status = struct.unpack_from("<HB", data, offset + 6)
        log.transitions.append((delta, uid, NodeStatus(status)))
        offset += 9
    return log
