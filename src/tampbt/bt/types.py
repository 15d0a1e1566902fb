"""Value types of ports and blackboard entries, and BT.CPP's conversions between them.

BT.CPP stores every value in an ``Any`` that remembers its C++ type; a Python value alone
cannot tell ``int`` from ``int64_t``. So each blackboard entry carries a *type tag*: the
demangled C++ name (``"int"``, ``"long"``, ``"double"``, ``"bool"``, ``"std::string"``) for
the types BT.CPP knows, otherwise the Python class name. Conversions follow BT.CPP's
``convertFromString`` and ``Any::copyInto`` rules.
"""

from __future__ import annotations

import math
import re
from collections import deque
from collections.abc import Iterable
from enum import Enum
from typing import Any

from tampbt.bt.status import NodeStatus, parse_status

STRING = "std::string"
INT = "int"
LONG = "long"
DOUBLE = "double"
BOOL = "bool"
UNSIGNED = "unsigned int"

#: Tags whose value BT.CPP stores as int64 inside ``Any`` (integral, bool included).
INTEGRAL_TAGS = frozenset({INT, LONG, BOOL, UNSIGNED, "unsigned long", "short", "char"})
NUMBER_TAGS = INTEGRAL_TAGS | {DOUBLE, "float"}

_PY_TO_TAG: dict[type, str] = {bool: BOOL, int: INT, float: DOUBLE, str: STRING}
_TAG_TO_PY: dict[str, type] = {BOOL: bool, INT: int, LONG: int, UNSIGNED: int, DOUBLE: float,
                               STRING: str}


class ConversionError(ValueError):
    """A value cannot be converted to the type a port or entry requires."""


class BtAny:
    """Port type ``BT::Any``: a port that takes a value of any type and does not make its
    blackboard entry strongly typed (as ``None``, but written ``BT::Any`` in a
    TreeNodesModel). The entry-update nodes declare their ``entry`` port with it."""

    __slots__ = ()


#: C++ spelling of each element type a SharedQueue / std::vector can hold, as demangled
#: inside a template (``std::string`` is not abbreviated there).
_ITEM_CPP: dict[type, str] = {
    int: "int", bool: "bool", float: "double",
    str: "std::__cxx11::basic_string<char, std::char_traits<char>, std::allocator<char> >"}


def _template(name: str, *args: str) -> str:
    # the demangler's spelling: "a<b, c>", with a space between two closing brackets
    inner = ", ".join(args)
    return f"{name}<{inner}{' ' if inner.endswith('>') else ''}>"


def _sequence_args(item_type: type) -> tuple[str, str]:
    cpp = _ITEM_CPP[item_type]
    return cpp, _template("std::allocator", cpp)


def queue_tag(item_type: type) -> str:
    """The demangled C++ type of ``BT::SharedQueue<T>`` (``std::shared_ptr<std::deque<T>>``)."""
    return _template("std::shared_ptr", _template("std::deque", *_sequence_args(item_type)))


def vector_tag(item_type: type) -> str:
    """The demangled C++ type of ``std::vector<T>``."""
    return _template("std::vector", *_sequence_args(item_type))


class SharedQueue(deque[Any]):
    """BT.CPP's ``SharedQueue<T>`` (a ``std::shared_ptr<std::deque<T>>``): the queue the
    Loop nodes consume. On a blackboard it is shared, not copied: a Loop pops the values
    from this very object. ``item_type`` is ``int``, ``bool``, ``float`` or ``str``
    (``LoopInt``, ``LoopBool``, ``LoopDouble``, ``LoopString``)."""

    def __init__(self, item_type: type, items: Iterable[Any] = ()) -> None:
        if item_type not in _ITEM_CPP:
            raise TypeError(f"a SharedQueue holds int, bool, float or str, not {item_type!r}")
        super().__init__(items)
        self.item_type = item_type

    @property
    def bt_tag(self) -> str:
        """The type tag of a blackboard entry holding this queue."""
        return queue_tag(self.item_type)

    def __copy__(self) -> SharedQueue:
        return SharedQueue(self.item_type, self)

    def __reduce__(self) -> tuple[Any, ...]:
        return SharedQueue, (self.item_type, list(self))

    def __repr__(self) -> str:
        return f"SharedQueue({self.item_type.__name__}, {list(self)!r})"


def split_string(text: str, delimiter: str = ";") -> list[str]:
    """BT.CPP ``splitString``: the parts between delimiters; no part after a trailing
    delimiter, none at all for an empty string."""
    parts = []
    pos, n = 0, len(text)
    while pos < n:
        end = text.find(delimiter, pos)
        if end < 0:
            end = n
        parts.append(text[pos:end])
        pos = end + 1
    return parts


_CHARS_INT = re.compile(r"-?[0-9]+")
#: What ``std::from_chars`` reads as a double (general format): no '+', no space, no hex.
DOUBLE_CHARS = re.compile(r"-?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
                          r"|infinity|inf|nan(?:\([0-9A-Za-z_]*\))?)", re.IGNORECASE)


def _item_from_string(text: str, item_type: type) -> Any:
    # BT.CPP 4.10 convertFromString<T> of one queue item: std::from_chars on a prefix for
    # numbers (a trailing non-number is ignored), int bound-checked, exact bool spellings.
    if item_type is str:
        return text
    if item_type is bool:
        if text in ("1", "true", "TRUE", "True"):
            return True
        if text in ("0", "false", "FALSE", "False"):
            return False
        raise ConversionError("convertFromString(): invalid bool conversion")
    if item_type is int:
        found = _CHARS_INT.match(text)
        if found is None or not -(2**63) <= int(found.group()) < 2**63:
            raise ConversionError(f"Can't convert string [{text}] to integer")
        value = int(found.group())
        if not -(2**31) <= value < 2**31:
            raise ConversionError(f"Value out of bound when converting [{text}] to integer")
        return value
    found = DOUBLE_CHARS.match(text)
    if found is None:
        raise ConversionError(f"Can't convert string [{text}] to double")
    number = found.group()
    real = float(number.split("(")[0])
    if math.isinf(real) and "inf" not in number.lower():
        raise ConversionError(f"Can't convert string [{text}] to double")  # out of range
    return real


def parse_shared_queue(text: str, item_type: type) -> SharedQueue:
    """``convertFromString<SharedQueue<T>>``: ``"1;2;3"`` -> a queue of 1, 2, 3."""
    return SharedQueue(item_type, [_item_from_string(part, item_type)
                                   for part in split_string(text)])


def tag_of_type(py_type: type | None) -> str | None:
    """The tag of a declared port type; ``None`` (any type allowed) and :class:`BtAny`
    give ``None``: entries created from such a port are not strongly typed."""
    if py_type is None or py_type is BtAny:
        return None
    tag = _PY_TO_TAG.get(py_type)
    if tag is not None:
        return tag
    return py_type.__name__


def tag_of_value(value: Any) -> str:
    """The tag BT.CPP would give a value of this Python type (``int`` -> ``"int"``); a value
    with a ``bt_tag`` (a :class:`SharedQueue`) names its own."""
    tag = _PY_TO_TAG.get(type(value))
    if tag is not None:
        return tag
    bt_tag = getattr(value, "bt_tag", None)
    return bt_tag if isinstance(bt_tag, str) else type(value).__name__


def python_type_of_tag(tag: str) -> type | None:
    """The Python type that holds values of a C++ tag, if it is a known one."""
    return _TAG_TO_PY.get(tag)


def is_number(value: Any) -> bool:
    """True for int, float and bool values (BT.CPP ``Any::isNumber``)."""
    return isinstance(value, (int, float)) and not isinstance(value, Enum)


_INT_RE = re.compile(r"-?[0-9]+\Z")
_FLOAT_RE = re.compile(
    r"-?(?:[0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?"
    r"|inf|infinity|nan)\Z",
    re.IGNORECASE,
)
_TRUE = frozenset({"true", "True", "TRUE", "1"})
_FALSE = frozenset({"false", "False", "FALSE", "0"})


def parse_bool(text: str) -> bool:
    """BT.CPP ``convertFromString<bool>``."""
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    raise ConversionError(f"invalid bool conversion: {text!r}")


def parse_int(text: str) -> int:
    """BT.CPP ``convertFromString<int>`` (decimal, full string)."""
    stripped = text.strip()
    if not _INT_RE.match(stripped):
        raise ConversionError(f"can't convert string [{text}] to integer")
    return int(stripped)


def parse_double(text: str) -> float:
    """BT.CPP ``convertFromString<double>`` (full string)."""
    stripped = text.strip()
    if not _FLOAT_RE.match(stripped):
        raise ConversionError(f"can't convert string [{text}] to double")
    return float(stripped)


def literal_to_typed(text: str) -> tuple[Any, str]:
    """How a SubTree literal is stored: ``"5"`` -> int, ``"2.5"`` -> double, else string."""
    if text and "." not in text and "e" not in text and "E" not in text and _INT_RE.match(text):
        value = int(text)
        return value, (INT if -(2**31) <= value < 2**31 else LONG)
    if text and _FLOAT_RE.match(text):
        return float(text), DOUBLE
    return text, STRING


def convert_from_string(text: str, py_type: type | None) -> Any:
    """Convert an XML attribute or string entry to a port's declared type.

    Raises :class:`ConversionError` when the text does not parse.
    """
    if py_type is None or py_type is str or py_type is BtAny:
        return text
    if py_type is bool:
        return parse_bool(text)
    if py_type is int:
        return parse_int(text)
    if py_type is float:
        return parse_double(text)
    if py_type is NodeStatus:
        try:
            return parse_status(text)
        except ValueError as error:
            raise ConversionError(str(error)) from None
    if isinstance(py_type, type) and issubclass(py_type, Enum):
        try:
            return py_type[text.strip()]
        except KeyError:
            pass
        try:
            return py_type(parse_int(text))
        except (ValueError, ConversionError):
            raise ConversionError(f"{text!r} is not a {py_type.__name__}") from None
    from_string = getattr(py_type, "from_string", None)
    if callable(from_string):
        try:
            return from_string(text)
        except Exception as error:
            raise ConversionError(f"{text!r} is not a {py_type.__name__}: {error}") from None
    raise ConversionError(f"no conversion from string to {py_type.__name__}")


def can_convert_from_string(py_type: type | None) -> bool:
    """Whether :func:`convert_from_string` knows the type (BT.CPP: has a converter)."""
    if py_type in (None, str, bool, int, float, NodeStatus, BtAny):
        return True
    if isinstance(py_type, type) and issubclass(py_type, Enum):
        return True
    return callable(getattr(py_type, "from_string", None))


def number_to_string(value: Any) -> str:
    """BT.CPP ``Any::cast<std::string>`` of a number (``std::to_string``)."""
    if isinstance(value, float):
        return f"{value:f}"
    return str(int(value))


def cast_number(value: Any, tag: str) -> Any:
    """``Any::copyInto`` of a number into an entry whose value has ``tag``.

    Integral destinations reject a value that would be truncated, as BT.CPP does.
    """
    if tag in INTEGRAL_TAGS:
        if isinstance(value, float):
            if not math.isfinite(value) or value != int(value):
                raise ConversionError(f"floating point truncated when casting {value} to {tag}")
            value = int(value)
        if tag == BOOL:
            if value not in (0, 1):
                raise ConversionError(f"value {value} out of range for bool")
            return bool(value)
        if tag.startswith("unsigned") and value < 0:
            raise ConversionError("value is negative and can't be converted to unsigned")
        return int(value)
    return float(value)


def convert_value(value: Any, py_type: type | None) -> Any:
    """Convert a blackboard value to a port's declared Python type (``getInput<T>``)."""
    if py_type is None or py_type is BtAny:
        return value
    if py_type is str:
        if isinstance(value, str):
            return value
        if is_number(value):
            return number_to_string(value)
        raise ConversionError(f"no known safe conversion between [{tag_of_value(value)}] "
                              f"and [{STRING}]")
    if isinstance(value, str) and py_type is not str:
        return convert_from_string(value, py_type)
    if py_type in (int, float, bool) and is_number(value):
        return cast_number(value, _PY_TO_TAG[py_type])
    if isinstance(value, py_type):
        return value
    if isinstance(py_type, type) and issubclass(py_type, Enum) and isinstance(value, int):
        return py_type(value)
    raise ConversionError(f"no known safe conversion between [{tag_of_value(value)}] "
                          f"and [{tag_of_type(py_type)}]")


def type_name(py_type: type | None) -> str:
    """The ``type`` attribute written in a TreeNodesModel port (C++ spelling when known)."""
    if py_type is None:
        return "BT::AnyTypeAllowed"
    if py_type is BtAny:
        return "BT::Any"
    if py_type is NodeStatus:
        return "BT::NodeStatus"
    tag = tag_of_type(py_type)
    assert tag is not None
    return tag


def default_to_string(value: Any) -> str:
    """How a port default is written in XML and reported by BT.CPP (``true``, ``-1``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Enum):
        return value.name
    return str(value)
