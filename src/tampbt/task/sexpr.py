"""S-expressions with source positions: the first layer of reading PDDL.

Fast Downward's own reader (which tampbt uses for the PDDL semantics) drops positions and
raises Python tracebacks on some malformed inputs. This layer keeps the line and column of
every token so that every later check can point at the offending token, and it is iterative
so no input can exhaust the recursion stack.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import InputError

MAX_DEPTH = 64
"""Deeper nesting than any real domain needs; refusing it keeps later recursive walks safe."""


@dataclass(frozen=True, slots=True)
class Symbol:
    """One token: ``text`` is lower-cased (PDDL is case-insensitive), ``raw`` as written."""

    text: str
    raw: str
    line: int
    column: int


@dataclass(slots=True)
class SList:
    """A parenthesised list; ``line``/``column`` are those of its opening parenthesis."""

    items: list[SList | Symbol] = field(default_factory=list)
    line: int = 0
    column: int = 0

    def head(self) -> str | None:
        """The lower-cased first symbol, or None when the list is empty or starts with a list."""
        if self.items and isinstance(self.items[0], Symbol):
            return self.items[0].text
        return None

    def __len__(self) -> int:
        return len(self.items)


SExpr = SList | Symbol


def position(expr: SExpr) -> tuple[int, int]:
    """(line, column) of a symbol or of a list's opening parenthesis."""
    return expr.line, expr.column


def to_nested(expr: SExpr) -> list | str:
    """Plain nested lists of lower-cased strings, the form Fast Downward's parser consumes."""
    if isinstance(expr, Symbol):
        return expr.text
    out: list = []
    stack: list[tuple[SList, list]] = [(expr, out)]
    while stack:
        node, target = stack.pop()
        for item in node.items:
            if isinstance(item, Symbol):
                target.append(item.text)
            else:
                child: list = []
                target.append(child)
                stack.append((item, child))
    return out


def to_text(expr: SExpr, indent: int = 0) -> str:
    """Readable PDDL text (lists that fit on a line stay on one line)."""
    if isinstance(expr, Symbol):
        return expr.raw
    flat = "(" + " ".join(to_text(item) for item in expr.items) + ")"
    if len(flat) + indent <= 90 or not expr.items:
        return flat
    head, *rest = expr.items
    pad = " " * (indent + 2)
    lines = ["(" + to_text(head, indent + 1)]
    lines.extend(pad + to_text(item, indent + 2) for item in rest)
    return "\n".join(lines) + ")"


def parse(text: str, file: str | Path) -> SList:
    """Read one top-level list from PDDL text; comments (``;``) are skipped.

    Raises :class:`InputError` naming the line, column and offending token for unbalanced
    parentheses, text outside the top-level list, non-ASCII characters and too-deep nesting.
    """
    reader = _Reader(file)
    line_no = 0
    for line_no, line in enumerate(text.splitlines(), start=1):
        line = line.split(";", 1)[0]
        col = 0
        length = len(line)
        while col < length:
            char = line[col]
            if char.isspace() and char.isascii():
                col += 1
                continue
            if char.isspace():
                raise InputError(
                    f"non-ASCII space {char!r}: the planner takes ASCII text only outside "
                    "comments", file=file, line=line_no, column=col + 1,
                    hint="replace it with a plain space",
                )
            if char == "(":
                reader.open(line_no, col + 1)
                col += 1
            elif char == ")":
                reader.close(line_no, col + 1)
                col += 1
            else:
                col = reader.symbol(line, line_no, col)
    return reader.finish(line_no)


class _Reader:
    """The state of :func:`parse`: the lists open, and the top-level list once closed."""

    def __init__(self, file: str | Path) -> None:
        self.file = file
        self.stack: list[SList] = []
        self.result: SList | None = None
        self.closed_at = (0, 0)

    def open(self, line_no: int, column: int) -> None:
        if self.result is not None:
            raise InputError(
                "text after the end of the definition, which closed at "
                f"line {self.closed_at[0]} column {self.closed_at[1]}",
                file=self.file,
                line=line_no,
                column=column,
                hint="one ')' too many before that point closes (define ...) early",
            )
        if len(self.stack) >= MAX_DEPTH:
            raise InputError(
                f"parentheses nested deeper than {MAX_DEPTH} levels",
                file=self.file,
                line=line_no,
                column=column,
                hint="a missing ')' earlier in the file causes this too",
            )
        self.stack.append(SList([], line_no, column))

    def close(self, line_no: int, column: int) -> None:
        stack = self.stack
        if not stack:
            raise InputError(
                "unexpected ')'",
                file=self.file,
                line=line_no,
                column=column,
                hint="there is one ')' too many before this point",
            )
        done = stack.pop()
        if stack:
            stack[-1].items.append(done)
        else:
            self.result = done
            self.closed_at = (line_no, column)

    def symbol(self, line: str, line_no: int, col: int) -> int:
        """Read the token starting at ``col``; the column after it."""
        start = col
        length = len(line)
        # '?' starts a variable even when glued to the previous token, as in FF.
        while col < length and not line[col].isspace() and line[col] not in "();":
            col += 1
            if col < length and line[col] == "?":
                break
        raw = line[start:col]
        if not raw.isascii():
            # Fast Downward's tokenizer refuses any non-ASCII character outside comments.
            bad = next(i for i, c in enumerate(raw) if not c.isascii())
            raise InputError(
                f"non-ASCII character {raw[bad]!r} in '{raw}': the planner takes ASCII "
                "names only",
                file=self.file,
                line=line_no,
                column=start + bad + 1,
                hint="rename it with ASCII letters, digits, '-' or '_'; other text may "
                "go after ';' (a comment)",
            )
        symbol = Symbol(raw.lower(), raw, line_no, start + 1)
        if not self.stack:
            where = (f", which closed at line {self.closed_at[0]} column {self.closed_at[1]}"
                     if self.result is not None else "")
            raise InputError(
                f"unexpected token '{raw}' outside the definition{where}",
                file=self.file,
                line=line_no,
                column=start + 1,
                hint="the file must start with '(define'",
            )
        self.stack[-1].items.append(symbol)
        return col

    def finish(self, line_no: int) -> SList:
        """The top-level list, at the end of the text (``line_no``: its last line)."""
        if self.stack:
            opened = self.stack[-1]
            raise InputError(
                f"missing ')': the '(' opened here is never closed (end of file at line "
                f"{line_no})",
                file=self.file,
                line=opened.line,
                column=opened.column,
                hint="add the closing parenthesis",
            )
        if self.result is None:
            raise InputError(
                "the file is empty (no PDDL definition)",
                file=self.file,
                line=1,
                hint="a PDDL file starts with '(define (domain NAME)' or '(define (problem "
                "NAME)'",
            )
        return self.result
