"""Blackboards: typed key/value stores, one per SubTree instance, with BT.CPP remapping.

A SubTree's blackboard has a parent; a key is found locally, else through an explicit
remapping (``port="{parent_key}"``), else in the parent when ``_autoremap`` is on (keys
starting with ``_`` are private and never autoremapped). ``@key`` always means the root
blackboard. Entries remember their declared type (``info``) and the type of the value they
hold (``tag``), which is how BT.CPP decides type errors at tree creation and on writes.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from tampbt.bt import types as T


class _Empty:
    """Marks an entry that exists but was never written."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "EMPTY"

    def __bool__(self) -> bool:
        return False


EMPTY: Any = _Empty()


class BlackboardError(RuntimeError):
    """A blackboard operation violates BT.CPP's typing rules."""


class Entry:
    """One blackboard slot.

    ``info`` is the declared type tag (``None``: any type allowed, i.e. not strongly typed);
    ``tag`` is the type of the current value (``None`` while empty); ``sequence_id`` counts
    writes.
    """

    __slots__ = ("info", "sequence_id", "tag", "value")

    def __init__(self, info: str | None) -> None:
        self.info = info
        self.value: Any = EMPTY
        self.tag: str | None = None
        self.sequence_id = 0

    @property
    def is_empty(self) -> bool:
        """True until the first write."""
        return self.value is EMPTY

    def __repr__(self) -> str:
        return f"Entry({self.value!r}, tag={self.tag}, info={self.info})"


class Blackboard:
    """Key/value store of one tree scope (see module docstring for lookup rules)."""

    __slots__ = ("_autoremap", "_found", "_found_version", "_parent", "_remap", "_storage",
                 "version")

    def __init__(self, parent: Blackboard | None = None) -> None:
        self._storage: dict[str, Entry] = {}
        self._parent = parent
        self._remap: dict[str, str] = {}
        self._autoremap = False
        # One structural-change counter shared by a whole blackboard family: port bindings
        # cache the Entry they resolved and re-resolve only when an entry was added/removed.
        self.version: list[int] = parent.version if parent is not None else [0]
        # get_entry's results, valid while the family's version is _found_version: a key
        # remapped through N SubTree levels (scripts' variables, SetBlackboard) costs one
        # dict lookup instead of N
        self._found: dict[str, Entry] = {}
        self._found_version = -1

    @property
    def autoremap(self) -> bool:
        """Whether keys missing here are looked up in the parent (``_autoremap``)."""
        return self._autoremap

    @autoremap.setter
    def autoremap(self, value: bool) -> None:
        self._autoremap = value
        self.version[0] += 1  # lookups resolved before are stale

    @classmethod
    def create(cls, parent: Blackboard | None = None) -> Blackboard:
        """A new blackboard, child of ``parent`` if given (BT.CPP ``Blackboard::create``)."""
        return cls(parent)

    # -- structure -------------------------------------------------------------------
    @property
    def parent(self) -> Blackboard | None:
        """The enclosing scope, ``None`` for the root blackboard."""
        return self._parent

    def root(self) -> Blackboard:
        """The outermost blackboard of this family."""
        bb = self
        while bb._parent is not None:
            bb = bb._parent
        return bb

    def add_subtree_remapping(self, internal: str, external: str) -> None:
        """Make ``internal`` an alias of the parent's ``external`` key."""
        self._remap[internal] = external
        self.version[0] += 1

    @property
    def remappings(self) -> dict[str, str]:
        """Internal key -> parent key (a copy)."""
        return dict(self._remap)

    # -- lookup ----------------------------------------------------------------------
    def get_entry(self, key: str) -> Entry | None:
        """The entry ``key`` refers to, following remapping; ``None`` if there is none."""
        version = self.version[0]
        if self._found_version == version:
            entry = self._found.get(key)
            if entry is not None:
                return entry
        else:
            self._found.clear()
            self._found_version = version
        entry = self._resolve(key)
        if entry is not None:
            self._found[key] = entry
        return entry

    def _resolve(self, key: str) -> Entry | None:
        if key[:1] == "@":
            return self.root().get_entry(key[1:])
        entry = self._storage.get(key)
        if entry is not None:
            return entry
        parent = self._parent
        if parent is not None:
            external = self._remap.get(key)
            if external is not None:
                return parent.get_entry(external)
            if self._autoremap and key[:1] != "_":
                return parent.get_entry(key)
        return None

    def entry_info(self, key: str) -> str | None:
        """Declared type tag of the entry (raises ``KeyError`` when missing)."""
        entry = self.get_entry(key)
        if entry is None:
            raise KeyError(key)
        return entry.info

    def create_entry(self, key: str, info: str | None = None) -> Entry:
        """Find or create the entry for ``key`` with declared type ``info``.

        Follows remapping to the scope that owns the key. An existing strongly typed entry
        with another strongly typed declaration is an error, as in BT.CPP.
        """
        if key[:1] == "@":
            if "@" in key[1:]:
                raise BlackboardError("Character '@' used multiple times in the key")
            return self.root()._create_entry_impl(key[1:], info)
        return self._create_entry_impl(key, info)

    def _create_entry_impl(self, key: str, info: str | None) -> Entry:
        entry = self._storage.get(key)
        if entry is not None:
            if entry.info is not None and info is not None and entry.info != info:
                raise BlackboardError(
                    f"Blackboard entry [{key}]: once declared, the type of a port shall not "
                    f"change. Previously declared type [{entry.info}], current type [{info}]")
            return entry
        parent = self._parent
        external = self._remap.get(key)
        if external is not None:
            if parent is None:
                raise BlackboardError("Missing parent blackboard")
            return parent._create_entry_impl(external, info)
        if self._autoremap and key[:1] != "_" and parent is not None:
            return parent._create_entry_impl(key, info)
        entry = Entry(info)
        self._storage[key] = entry
        self.version[0] += 1
        return entry

    # -- values ----------------------------------------------------------------------
    def set(self, key: str, value: Any, tag: str | None = None, *, any_typed: bool = False) -> None:
        """Write ``value`` (BT.CPP ``Blackboard::set``).

        ``tag`` is the C++ type of the value (inferred from the Python type when omitted).
        A new entry is strongly typed unless the value is a string (BT.CPP creates string
        entries as "any type allowed"). ``any_typed`` keeps the entry loosely typed, as a
        ``set<Any>`` does.
        """
        if key[:1] == "@":
            self.root().set(key[1:], value, tag, any_typed=any_typed)
            return
        if tag is None:
            tag = T.tag_of_value(value)
        entry = self._storage.get(key)
        if entry is None:
            # BT.CPP: set<std::string> creates a loosely typed entry, any other type
            # (set<Any> included, which takes the held value's type) a strongly typed one.
            info = None if (tag == T.STRING and not any_typed) else tag
            entry = self._create_entry_impl(key, info)
            entry.value = value
            entry.tag = tag
            entry.sequence_id += 1
            return
        if entry.info is None:
            # Not strongly typed yet: the first typed write fixes the type.
            if not any_typed:
                entry.info = tag
            entry.value = value
            entry.tag = tag
            entry.sequence_id += 1
            return
        if entry.info != tag:
            converted = _coerce_for_entry(entry, value, tag)
            if converted is _MISMATCH:
                raise BlackboardError(
                    f"Blackboard::set({key}): once declared, the type of a port shall not "
                    f"change. Previously declared type [{entry.info}], current type [{tag}]")
            value, tag = converted
        _copy_into(entry, value, tag)
        entry.sequence_id += 1

    def get(self, key: str, default: Any = EMPTY) -> Any:
        """The value of ``key``; ``default`` (or ``KeyError``) when missing or empty."""
        entry = self.get_entry(key)
        if entry is None or entry.value is EMPTY:
            if default is EMPTY:
                raise KeyError(key)
            return default
        return entry.value

    def __getitem__(self, key: str) -> Any:
        return self.get(key)

    def __setitem__(self, key: str, value: Any) -> None:
        self.set(key, value)

    def __contains__(self, key: object) -> bool:
        return isinstance(key, str) and self.get_entry(key) is not None

    def unset(self, key: str) -> None:
        """Remove a local entry (no error when absent)."""
        if key[:1] == "@":
            self.root().unset(key[1:])
            return
        if self._storage.pop(key, None) is not None:
            self.version[0] += 1

    def keys(self) -> list[str]:
        """Keys stored locally (remapped keys live in the parent)."""
        return list(self._storage)

    def local_entries(self) -> Iterator[tuple[str, Entry]]:
        """``(key, entry)`` for the local entries, sorted by key."""
        for key in sorted(self._storage):
            yield key, self._storage[key]

    def clear(self) -> None:
        """Drop every local entry."""
        self._storage.clear()
        self.version[0] += 1

    def to_dict(self) -> dict[str, Any]:
        """Local entries as ``{key: value}`` (``None`` for never-written entries)."""
        return {k: (None if e.value is EMPTY else e.value) for k, e in self.local_entries()}

    def __repr__(self) -> str:
        return f"Blackboard({self.to_dict()!r})"


_MISMATCH: Any = object()


def _coerce_for_entry(entry: Entry, value: Any, tag: str) -> Any:
    """BT.CPP's escape hatches for a type mismatch on ``set``: parse a string with the
    entry's converter, or accept a number that casts safely."""
    target = entry.info
    assert target is not None
    if isinstance(value, str):
        py_type = T.python_type_of_tag(target)
        if py_type is not None and py_type is not str:
            try:
                return T.convert_from_string(value, py_type), target
            except T.ConversionError:
                return _MISMATCH
        return _MISMATCH
    if T.is_number(value) and target in T.NUMBER_TAGS:
        try:
            return T.cast_number(value, target), target
        except T.ConversionError:
            return _MISMATCH
    return _MISMATCH


def _copy_into(entry: Entry, value: Any, tag: str) -> None:
    """``Any::copyInto``: an empty entry takes the new value and type; otherwise the entry
    keeps its value type and numbers are converted into it."""
    if entry.value is EMPTY or entry.tag is None or entry.tag == tag:
        entry.value = value
        entry.tag = tag
        return
    old = entry.value
    if isinstance(old, str) and isinstance(value, str):
        entry.value = value
        return
    if T.is_number(old) and T.is_number(value):
        try:
            entry.value = T.cast_number(value, entry.tag)
        except T.ConversionError as error:
            raise BlackboardError(f"Any::copyInto fails: {error}") from None
        return
    if type(old) is type(value):
        entry.value = value
        return
    raise BlackboardError(f"Any::copyInto fails: can't store [{tag}] into [{entry.tag}]")
