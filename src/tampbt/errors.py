"""One exception family for everything a user can get wrong.

Every error carries what a person needs to fix it: the file, the line and column where
known, what is wrong, and a hint. The CLI prints ``error: FILE:LINE:COL: message (hint)``
on one line and exits non-zero; library code never calls ``sys.exit``.
"""

from __future__ import annotations

import re
from pathlib import Path


class TampbtError(Exception):
    """Base of all errors caused by user input or an unsolvable request."""

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = str(file) if file is not None else None
        self.line = line
        self.column = column
        self.hint = hint

    def location(self) -> str:
        """``FILE:LINE:COL`` as far as it is known, or an empty string."""
        if self.file is None:
            return ""
        parts = [self.file]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        where = self.location()
        text = f"{where}: {self.message}" if where else self.message
        if self.hint:
            text += f" (hint: {self.hint})"
        return text


class InputError(TampbtError):
    """A file the user wrote is malformed or inconsistent (PDDL, scene, TAMP config, BT XML)."""


class UsageError(TampbtError):
    """A bad command-line flag or argument combination."""


class PlanningError(TampbtError):
    """A planner could not produce a result (unsolvable, timeout, planner failure)."""

    exit_code = 3


class ExecutionError(TampbtError):
    """Execution could not go on (backend failure, replan bound exceeded)."""

    exit_code = 4


# Control bytes that never occur in text (tab, newlines, form feed excepted).
_BINARY = re.compile(rb"[\x00-\x08\x0e-\x1f\x7f]")


def decode_text(data: bytes, file: str | Path, what: str = "file") -> str:
    """``data`` as UTF-8 text (a byte-order mark is dropped), or an :class:`InputError` with
    the line: "not a text file" for binary data, "not UTF-8 text" for another encoding.

    The offending bytes are never echoed: they may be anything, including terminal escapes.
    """
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError("not UTF-8 text: the file is UTF-16", file=file, line=1,
                         hint="save the file as UTF-8")
    found = _BINARY.search(data)
    if found is not None:
        index = found.start()
        raise InputError(
            f"not a text file: binary data (byte 0x{data[index]:02x}) where a {what} has text",
            file=file, line=data.count(b"\n", 0, index) + 1,
            hint=f"pass the {what} itself, a UTF-8 text file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        start = error.start
        line = data.count(b"\n", 0, start) + 1
        column = start - (data.rfind(b"\n", 0, start) + 1) + 1
        raise InputError(
            f"not UTF-8 text: byte 0x{data[start]:02x} is not valid UTF-8", file=file,
            line=line, column=column,
            hint="save the file as UTF-8 (it looks like another encoding, e.g. Latin-1)",
        ) from None


def read_text_file(path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of a file the user named; every failure is one :class:`InputError`
    (not found, a directory, unreadable, binary, not UTF-8) naming the file."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{what} not found", file=p, hint="check the path") from None
    except IsADirectoryError:
        raise InputError(f"is a directory, not a {what}", file=p) from None
    except OSError as error:
        raise InputError(f"cannot read the {what}: {error.strerror}", file=p) from None
    return decode_text(data, p, what)
