"""One exception family for everything a user can get wrong.

Every error carries what a person needs to fix it: the file, the line and column where
known, what is wrong, and a hint. The CLI prints ``error: FILE:LINE:COL: message (hint)``
on one line and exits non-zero; library code never calls ``sys.exit``.
"""

from __future__ import annotations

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
