"""The symbolic data model: ground atoms, states, ground actions and plans.

All values are immutable and hashable. Names are lower-case, as PDDL is case-insensitive
(the planners print lower-case too).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import NamedTuple

_TOKEN = re.compile(r"\s*(?:(\()|(\))|([^\s()]+))")


class Atom(NamedTuple):
    """A ground atom such as ``(in obja room2)``."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"

    @staticmethod
    def parse(text: str) -> Atom:
        """``"(in obja room2)"`` -> ``Atom("in", ("obja", "room2"))``."""
        parts = text.strip().strip("()").lower().split()
        if not parts:
            raise ValueError(f"not an atom: {text!r}")
        return Atom(parts[0], tuple(parts[1:]))


@dataclass(frozen=True, slots=True)
class Literal:
    """An atom or its negation, as it appears in a precondition or effect."""

    atom: Atom
    positive: bool = True

    def __str__(self) -> str:
        return str(self.atom) if self.positive else f"(not {self.atom})"

    def holds_in(self, state: State) -> bool:
        """Whether this literal is true in ``state`` (closed-world assumption)."""
        return (self.atom in state.atoms) == self.positive

    @staticmethod
    def parse(text: str) -> Literal:
        """``"(not (on cola shelf))"`` -> ``Literal(Atom("on", ("cola", "shelf")), False)``;
        a ValueError says what is wrong."""
        literals = parse_literals(text)
        if len(literals) != 1:
            raise ValueError(f"expected one literal, got {len(literals)}: {text!r}")
        return literals[0]


@dataclass(frozen=True, slots=True)
class StateDiff:
    """What changed between two states."""

    added: frozenset[Atom]
    removed: frozenset[Atom]

    def __bool__(self) -> bool:
        return bool(self.added or self.removed)

    def __str__(self) -> str:
        lines = [f"+ {atom}" for atom in sorted(self.added)]
        lines += [f"- {atom}" for atom in sorted(self.removed)]
        return "\n".join(lines) if lines else "(no change)"


@dataclass(frozen=True, slots=True)
class State:
    """A symbolic state: the set of true ground atoms (everything else is false).

    Equality atoms ``(= a a)`` are implicit and never stored.
    """

    atoms: frozenset[Atom]

    @staticmethod
    def of(atoms: Iterable[Atom | str]) -> State:
        """Build a state from atoms or their text form."""
        return State(frozenset(a if isinstance(a, Atom) else Atom.parse(a) for a in atoms))

    def __contains__(self, atom: object) -> bool:
        return atom in self.atoms

    def __iter__(self) -> Iterator[Atom]:
        return iter(sorted(self.atoms))

    def __len__(self) -> int:
        return len(self.atoms)

    def diff(self, other: State) -> StateDiff:
        """Atoms added and removed going from ``self`` to ``other``."""
        return StateDiff(other.atoms - self.atoms, self.atoms - other.atoms)

    def with_changes(self, add: Iterable[Atom] = (), delete: Iterable[Atom] = ()) -> State:
        """A new state: ``delete`` removed first, then ``add`` (PDDL's add-after-delete)."""
        return State((self.atoms - frozenset(delete)) | frozenset(add))

    def __str__(self) -> str:
        return " ".join(str(atom) for atom in self)


@dataclass(frozen=True, slots=True)
class GroundAction:
    """An action schema applied to objects, e.g. ``(pick rob obja room2)``."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"

    @staticmethod
    def parse(text: str) -> GroundAction:
        """``"(PICK ROB OBJA ROOM2)"`` -> ``GroundAction("pick", ("rob", "obja", "room2"))``."""
        parts = text.strip().strip("()").lower().split()
        if not parts:
            raise ValueError(f"not an action: {text!r}")
        return GroundAction(parts[0], tuple(parts[1:]))


@dataclass(frozen=True, slots=True)
class Plan:
    """A sequence of ground actions."""

    actions: tuple[GroundAction, ...]

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[GroundAction]:
        return iter(self.actions)

    def __getitem__(self, index: int) -> GroundAction:
        return self.actions[index]

    def lines(self) -> list[str]:
        """One ``(ACTION ARG ...)`` string per step."""
        return [str(action) for action in self.actions]

    @staticmethod
    def parse(text: str) -> Plan:
        """Read a plan in the usual ``(action arg ...)`` per line form; ``;`` starts a comment."""
        actions = []
        for line in text.splitlines():
            line = line.split(";", 1)[0].strip()
            if line:
                actions.append(GroundAction.parse(line))
        return Plan(tuple(actions))


CONDITION_KINDS = ("and", "or", "forall", "exists", "literal", "true", "false")


@dataclass(frozen=True, slots=True)
class Condition:
    """A typed PDDL condition (the goal), as the planner reads it: implications and
    negations are normalised away, so a negated atom is a ``literal`` with
    ``positive=False``.

    ``kind`` is one of :data:`CONDITION_KINDS`; ``parts`` holds the sub-conditions of
    ``and``/``or`` (and the one body of a quantifier), ``literal`` the literal of a
    ``literal``, ``parameters`` the ``(variable, type)`` pairs of a quantifier.
    """

    kind: str
    parts: tuple[Condition, ...] = ()
    literal: Literal | None = None
    parameters: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in CONDITION_KINDS:
            raise ValueError(f"unknown condition kind {self.kind!r}")
        if (self.kind == "literal") != (self.literal is not None):
            raise ValueError("a literal condition holds exactly its literal")

    def required_atoms(self) -> frozenset[Atom]:
        """The ground atoms that must be true for the condition to hold: positive literals
        reached through conjunctions only (not under ``or``, a quantifier or a negation)."""
        if self.kind == "literal":
            assert self.literal is not None
            return frozenset({self.literal.atom}) if self.literal.positive else frozenset()
        if self.kind == "and":
            return frozenset().union(*(part.required_atoms() for part in self.parts))
        return frozenset()

    def literals(self) -> tuple[Literal, ...]:
        """Every literal the condition mentions, in order (variables of quantifiers kept)."""
        if self.literal is not None:
            return (self.literal,)
        return tuple(lit for part in self.parts for lit in part.literals())

    def __str__(self) -> str:
        if self.kind in ("true", "false"):
            return "(and)" if self.kind == "true" else "(or)"
        if self.literal is not None:
            return str(self.literal)
        inner = " ".join(str(part) for part in self.parts)
        if self.parameters:
            variables = " ".join(f"{v} - {t}" for v, t in self.parameters)
            return f"({self.kind} ({variables}) {inner})"
        return f"({self.kind} {inner})"


def parse_literals(text: str) -> tuple[Literal, ...]:
    """Ground literals in the text form they are written in (``StateHolds literals``):
    ``"(p a b) (not (q c))"`` -> two literals, lower-cased as PDDL is case-insensitive.

    Raises ValueError naming the first malformed part and its character position: text
    outside parentheses, an unclosed or stray parenthesis, an empty ``()``, a nested term
    that is not ``(not (atom))``, a variable (``?x``: literals are ground).
    """
    out: list[Literal] = []
    tokens = [(m.start(1) if m.group(1) else m.start(2) if m.group(2) else m.start(3),
               m.group(1) or m.group(2) or m.group(3))
              for m in _TOKEN.finditer(text)]
    i, n = 0, len(tokens)

    def fail(message: str, at: int | None) -> ValueError:
        where = f" at character {at + 1}" if at is not None else " at the end"
        return ValueError(f"{message}{where} of {text!r}")

    def atom(start: int) -> tuple[Atom, int]:
        """The atom whose ``(`` is token ``start``; returns it and the next token index."""
        k = start + 1
        names: list[str] = []
        while k < n and tokens[k][1] not in "()":
            names.append(tokens[k][1].lower())
            k += 1
        if k >= n:
            raise fail("unclosed '('", tokens[start][0])
        if tokens[k][1] == "(":
            raise fail("a nested term in an atom", tokens[k][0])
        if not names:
            raise fail("an empty '()'", tokens[start][0])
        for name in names:
            if name.startswith("?"):
                raise fail(f"a variable {name!r} (literals are ground)", tokens[start][0])
        return Atom(names[0], tuple(names[1:])), k + 1

    while i < n:
        at, token = tokens[i]
        if token == ")":
            raise fail("a ')' without its '('", at)
        if token != "(":
            raise fail(f"{token!r} outside parentheses (a literal is '(p a b)' or "
                       "'(not (p a b))')", at)
        if i + 2 < n and tokens[i + 1][1].lower() == "not" and tokens[i + 2][1] == "(":
            inner, k = atom(i + 2)
            if k >= n or tokens[k][1] != ")":
                raise fail("'(not' takes one atom and ')'",
                           tokens[k][0] if k < n else None)
            out.append(Literal(inner, False))
            i = k + 1
        else:
            positive, i = atom(i)
            if positive.predicate == "not":
                raise fail("'(not' takes one atom '(not (p a b))'", at)
            out.append(Literal(positive, True))
    return tuple(out)
