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


def tag_of_type(py_type: type | None) -> str | None:
    """The tag of a declared port type; ``None`` (any type allowed) stays ``None``."""
    if py_type is None:
        return None
    tag = _PY_TO_TAG.get(py_type)
    if tag is not None:
        return tag
    return py_type.__name__


def tag_of_value(value: Any) -> str:
    """The tag BT.CPP would give a value of this Python type (``int`` -> ``"int"``)."""
    tag = _PY_TO_TAG.get(type(value))
    return tag if tag is not None else type(value).__name__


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
    if py_type is None or py_type is str:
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
    if py_type in (None, str, bool, int, float, NodeStatus):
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
    if py_type is None:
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
