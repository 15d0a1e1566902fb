"""BehaviorTree.CPP's script language: tokenizer, Pratt parser and evaluator.

Same grammar, precedence and value semantics as BT.CPP 4.10: integer literals are int64
(``long``), arithmetic and comparison results are doubles (so ``b:=a*2`` stores ``6.0``),
``true``/``false`` are the doubles 1.0/0.0, ``+=`` keeps the type of the entry, ``&&``/``||``
evaluate both sides. A script compiles once to nested closures; running it costs no parsing.

Values travel as ``(value, tag)`` pairs, where ``tag`` is the C++ type name, because an
assignment to a fresh entry copies the type of the right-hand side.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from tampbt.bt import types as T
from tampbt.bt.blackboard import EMPTY, Blackboard, Entry

Value = tuple[Any, str | None]
Evaluator = Callable[["Environment"], Value]


class ScriptError(RuntimeError):
    """A script does not parse, or fails while running."""


@dataclass(slots=True)
class Environment:
    """What a script sees: the node's blackboard and the factory's scripting enums."""

    vars: Blackboard
    enums: Mapping[str, int]


# ---------------------------------------------------------------------------- tokenizer
_TWO_CHAR = {"..": "..", "&&": "&&", "||": "||", "==": "==", "!=": "!=", "<=": "<=",
             ">=": ">=", ":=": ":=", "+=": "+=", "-=": "-=", "*=": "*=", "/=": "/="}
_ONE_CHAR = set("+-*/&|^~!<>=?:();")


@dataclass(slots=True, frozen=True)
class Token:
    """One lexeme: ``kind`` is an operator text or NUM/REAL/STR/BOOL/NAME/ERR/END."""

    kind: str
    text: str
    pos: int


def _ident_start(c: str) -> bool:
    return c.isascii() and (c.isalpha() or c in "_@")


def _ident_char(c: str) -> bool:
    return c.isascii() and (c.isalnum() or c == "_")


def tokenize(source: str) -> list[Token]:
    """Split a script into tokens (BT.CPP ``Scripting::tokenize``)."""
    tokens: list[Token] = []
    i, n = 0, len(source)
    while i < n:
        c = source[i]
        if c in " \t\n\r":
            i += 1
            continue
        start = i
        if c == "'":
            j = source.find("'", i + 1)
            if j < 0:
                tokens.append(Token("ERR", source[start:], start))
                i = n
            else:
                tokens.append(Token("STR", source[i + 1:j], start))
                i = j + 1
            continue
        if c.isascii() and c.isdigit():
            i, kind = _scan_number(source, i)
            tokens.append(Token(kind, source[start:i], start))
            continue
        if _ident_start(c):
            i += 1
            while i < n and _ident_char(source[i]):
                i += 1
            text = source[start:i]
            tokens.append(Token("BOOL" if text in ("true", "false") else "NAME", text, start))
            continue
        pair = source[i:i + 2]
        if pair in _TWO_CHAR:
            tokens.append(Token(pair, pair, start))
            i += 2
            continue
        tokens.append(Token(c if c in _ONE_CHAR else "ERR", c, start))
        i += 1
    tokens.append(Token("END", "", n))
    return tokens


_HEX = "0123456789abcdefABCDEF"


def _scan_number(s: str, i: int) -> tuple[int, str]:
    """The end of the number at ``s[i]`` (a digit) and its kind: ``NUM`` (an integer, also
    hex ``0x1F``), ``REAL`` (a fraction and/or exponent), or ``ERR`` (the number and any
    name characters glued to it, as BT.CPP's scanner swallows them)."""
    n = len(s)
    if s[i] == "0" and i + 1 < n and s[i + 1] in "xX":
        return _scan_hex(s, i + 2)
    real = False
    i = _digits(s, i)
    if i < n and s[i] == ".":
        if i + 1 < n and s[i + 1] == ".":
            pass  # "65.." is Integer + concat
        elif i + 1 < n and _is_digit(s[i + 1]):
            real = True
            i = _digits(s, i + 1)
        else:
            return _garbage(s, i + 1), "ERR"
    if i < n and s[i] in "eE":
        real = True
        i += 1
        if i < n and s[i] in "+-":
            i += 1
        if i >= n or not _is_digit(s[i]):
            return i, "ERR"
        i = _digits(s, i)
    if i < n and _ident_start(s[i]):
        while i < n and _ident_char(s[i]):
            i += 1
        return i, "ERR"
    return i, ("REAL" if real else "NUM")


def _scan_hex(s: str, i: int) -> tuple[int, str]:
    """:func:`_scan_number` after ``0x``: hex digits, not followed by ``.`` or a name."""
    n = len(s)
    if i >= n or s[i] not in _HEX:
        return _garbage(s, i), "ERR"
    while i < n and s[i] in _HEX:
        i += 1
    if i < n and (s[i] == "." or _ident_char(s[i])):
        return _garbage(s, i), "ERR"
    return i, "NUM"


def _is_digit(c: str) -> bool:
    return c.isascii() and c.isdigit()  # str.isdigit alone takes "²" and other digits


def _digits(s: str, i: int) -> int:
    """The end of the ASCII digits from ``s[i]``."""
    while i < len(s) and _is_digit(s[i]):
        i += 1
    return i


def _garbage(s: str, j: int) -> int:
    """The end of the name characters and dots from ``s[j]``: a bad number's rest."""
    while j < len(s) and (_ident_char(s[j]) or s[j] == "."):
        j += 1
    return j


# ------------------------------------------------------------------------------ parser
_ASSIGN = {":=", "=", "+=", "-=", "*=", "/="}
_COMPARE = {"==", "!=", "<", ">", "<=", ">="}
_BP = {**dict.fromkeys(_ASSIGN, 2), "?": 4, "||": 6, "&&": 8, **dict.fromkeys(_COMPARE, 10),
       "|": 12, "^": 12, "&": 14, "+": 16, "-": 16, "..": 16, "*": 18, "/": 18}
_PREFIX_BP = 20


class _Parser:
    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens
        self.i = 0

    def peek(self) -> Token:
        return self.tokens[self.i]

    def advance(self) -> Token:
        tok = self.tokens[self.i]
        if tok.kind != "END":
            self.i += 1
        return tok

    def expect(self, kind: str, msg: str) -> Token:
        tok = self.peek()
        if tok.kind != kind:
            raise ScriptError(f"Parse error at position {tok.pos}: {msg} (got '{tok.text}')")
        return self.advance()

    def parse_all(self) -> list[Evaluator]:
        statements = []
        while self.peek().kind != "END":
            statements.append(self.expr(0))
            while self.peek().kind == ";":
                self.advance()
        return statements

    def prefix(self) -> Evaluator:
        tok = self.peek()
        kind = tok.kind
        if kind in ("-", "~", "!"):
            self.advance()
            return _unary(kind, self.expr(_PREFIX_BP))
        if kind == "(":
            self.advance()
            inner = self.expr(0)
            self.expect(")", "expected ')'")
            return inner
        if kind == "BOOL":
            self.advance()
            return _literal(1.0 if tok.text == "true" else 0.0, T.DOUBLE)
        if kind == "NUM":
            self.advance()
            text = tok.text
            value = int(text[2:], 16) if text[:2] in ("0x", "0X") else int(text)
            return _literal(value, T.LONG)
        if kind == "REAL":
            self.advance()
            return _literal(float(tok.text), T.DOUBLE)
        if kind == "STR":
            self.advance()
            return _literal(tok.text, T.STRING)
        if kind == "NAME":
            self.advance()
            return _name(tok.text)
        if kind == "ERR":
            raise ScriptError(f"Invalid token '{tok.text}' at position {tok.pos}")
        raise ScriptError(f"Expected operand at position {tok.pos} (got '{tok.text}')")

    def expr(self, min_bp: int) -> Evaluator:
        left = self.prefix()
        while True:
            kind = self.peek().kind
            lbp = _BP.get(kind, -1)
            if lbp < 0 or lbp < min_bp:
                break
            if kind in _ASSIGN:
                self.advance()
                left = _assignment(left, kind, self.expr(0))
                break
            if kind == "?":
                self.advance()
                then = self.expr(0)
                self.expect(":", "expected ':' in ternary expression")
                left = _ternary(left, then, self.expr(4))
                break
            if kind in _COMPARE:
                operands, ops = [left], []
                while self.peek().kind in _COMPARE:
                    ops.append(self.advance().kind)
                    operands.append(self.expr(11))
                left = _comparison(operands, ops)
                continue
            self.advance()
            left = _binary(left, kind, self.expr(lbp + 1))
        return left


# --------------------------------------------------------------------------- semantics
_FLOAT_EPS = 1.1920928955078125e-07  # std::numeric_limits<float>::epsilon()
_FLOAT_MAX = 1.7976931348623157e308  # beyond it float() raises: when the script runs


def _not_init(side: str, op: str) -> ScriptError:
    return ScriptError(f"The {side} operand of the operator [{op}] is not initialized")


def _literal(value: Any, tag: str) -> Evaluator:
    result = (value, tag)

    def ev(env: Environment) -> Value:
        return result

    ev.literal = result  # type: ignore[attr-defined]
    return ev


def _name(name: str) -> Evaluator:
    # The variable's entry, remembered with the blackboard and its family's structure
    # version: a script run again on the same blackboard (a node's scripts always are)
    # finds it without resolving the name again.
    cached_bb: Blackboard | None = None
    cached_version = -1
    cached_entry: Entry | None = None

    def ev(env: Environment) -> Value:
        nonlocal cached_bb, cached_version, cached_entry
        enums = env.enums
        if enums and name in enums:
            return float(enums[name]), T.DOUBLE
        bb = env.vars
        if cached_bb is bb and cached_version == bb.version[0]:
            entry = cached_entry
        else:
            entry = bb.get_entry(name)
            if entry is None:
                raise ScriptError(f"Variable not found: {name}")
            cached_bb, cached_version, cached_entry = bb, bb.version[0], entry
        return entry.value, entry.tag  # type: ignore[union-attr]

    ev.varname = name  # type: ignore[attr-defined]
    return ev


def _is_num(v: Any) -> bool:
    return v is not EMPTY and T.is_number(v)


def _to_bool(v: Any) -> bool:
    if isinstance(v, float):
        return v != 0.0
    if isinstance(v, int):
        if v < 0:
            raise ScriptError(f"Value {v} can't be converted to bool")
        return v != 0
    raise ScriptError("Can't convert to bool")


def _to_int64(v: Any) -> int:
    if isinstance(v, float):
        if not math.isfinite(v) or v != int(v):
            raise ScriptError("Binary operators are not allowed if one of the operands "
                              "is not an integer")
        return int(v)
    return int(v)


def _string_to_double(text: str, env: Environment) -> float:
    if text == "true":
        return 1.0
    if text == "false":
        return 0.0
    if env.enums and text in env.enums:
        return float(env.enums[text])
    try:
        return T.parse_double(text)
    except T.ConversionError:
        raise ScriptError(f"Any failed string to number conversion: '{text}'") from None


def _as_string(v: Any) -> str:
    if isinstance(v, str):
        return v
    if _is_num(v):
        return T.number_to_string(v)
    raise ScriptError("Can't convert to std::string")


def _divide(a: float, b: float) -> float:
    if b != 0.0:
        return a / b
    if a == 0.0 or math.isnan(a):
        return math.nan
    return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _unary(op: str, rhs: Evaluator) -> Evaluator:
    literal = getattr(rhs, "literal", None)
    if op == "-" and literal is not None and type(literal[0]) in (int, float) and \
            abs(literal[0]) <= _FLOAT_MAX:
        return _literal(-float(literal[0]), T.DOUBLE)  # -5: a constant, as ev returns it

    def ev(env: Environment) -> Value:
        v = rhs(env)[0]
        if _is_num(v):
            f = float(v)
            if op == "-":
                return -f, T.DOUBLE
            if op == "~":
                if not -(2.0**63) <= f <= 2.0**63:
                    raise ScriptError("Number out of range for bitwise operation")
                return float(~int(f)), T.DOUBLE
            return (0.0 if f != 0.0 else 1.0), T.DOUBLE
        if isinstance(v, str):
            raise ScriptError("Invalid operator for std::string")
        raise ScriptError("ExprUnaryArithmetic: undefined")

    return ev


def _binary(lhs: Evaluator, op: str, rhs: Evaluator) -> Evaluator:
    def ev(env: Environment) -> Value:
        lv = lhs(env)[0]
        rv = rhs(env)[0]
        if lv is EMPTY:
            raise _not_init("left", op)
        if rv is EMPTY:
            raise _not_init("right", op)
        if _is_num(lv) and _is_num(rv):
            a, b = float(lv), float(rv)
            if op == "+":
                return a + b, T.DOUBLE
            if op == "-":
                return a - b, T.DOUBLE
            if op == "*":
                return a * b, T.DOUBLE
            if op == "/":
                return _divide(a, b), T.DOUBLE
            if op in ("&", "|", "^"):
                li, ri = _to_int64(lv), _to_int64(rv)
                out = li & ri if op == "&" else (li | ri if op == "|" else li ^ ri)
                return float(out), T.DOUBLE
            if op in ("&&", "||"):
                try:
                    lb, rb = _to_bool(lv), _to_bool(rv)
                except ScriptError:
                    raise ScriptError("Logic operators are not allowed if one of the operands "
                                      "is not castable to bool") from None
                return float(lb and rb if op == "&&" else lb or rb), T.DOUBLE
            raise ScriptError("Operation not permitted")
        if isinstance(lv, str) and isinstance(rv, str) and op == "+":
            return lv + rv, T.STRING
        if op == ".." and (isinstance(lv, str) or isinstance(rv, str)) and (
                isinstance(lv, str) or _is_num(lv)) and (isinstance(rv, str) or _is_num(rv)):
            return _as_string(lv) + _as_string(rv), T.STRING
        raise ScriptError("Operation not permitted")

    return ev


def _compare_values(a: Any, b: Any, op: str, is_float: bool) -> bool:
    if op == "==":
        return abs(a - b) <= _FLOAT_EPS if is_float else a == b
    if op == "!=":
        return not (abs(a - b) <= _FLOAT_EPS if is_float else a == b)
    if op == "<":
        return a < b
    if op == ">":
        return a > b
    if op == "<=":
        return a <= b
    return a >= b


def _compare_pair(lv: Any, rv: Any, op: str, env: Environment) -> bool:
    """One comparison of a chain, with BT.CPP's operand checks and conversions."""
    if lv is EMPTY:
        raise _not_init("left", op)
    if rv is EMPTY:
        raise _not_init("right", op)
    if _is_num(lv) and _is_num(rv):
        return _compare_values(float(lv), float(rv), op, True)
    if isinstance(lv, str) and isinstance(rv, str):
        return _compare_values(lv, rv, op, False)
    if isinstance(lv, str) and _is_num(rv):
        return _compare_values(_string_to_double(lv, env), float(rv), op, True)
    if _is_num(lv) and isinstance(rv, str):
        return _compare_values(float(lv), _string_to_double(rv, env), op, True)
    raise ScriptError(
        f"Can't mix different types in Comparison. Left operand "
        f"[{T.tag_of_value(lv)}] right operand [{T.tag_of_value(rv)}]")


_TRUE_VALUE: Value = (1.0, T.DOUBLE)
_FALSE_VALUE: Value = (0.0, T.DOUBLE)
# the comparisons of two doubles (_compare_values with is_float), without its op dispatch
_DOUBLE_COMPARE: dict[str, Callable[[float, float], bool]] = {
    "==": lambda a, b: abs(a - b) <= _FLOAT_EPS,
    "!=": lambda a, b: not abs(a - b) <= _FLOAT_EPS,
    "<": operator.lt, ">": operator.gt, "<=": operator.le, ">=": operator.ge,
}


def _comparison(operands: list[Evaluator], ops: list[str]) -> Evaluator:
    if len(ops) == 1:
        # one comparison (``plan_step > 1``: the pre-conditions that run on every tick):
        # ints and doubles compared directly, anything else as in a chain
        left, right = operands
        op = ops[0]
        compare = _DOUBLE_COMPARE[op]

        def ev1(env: Environment) -> Value:
            lv = left(env)[0]
            rv = right(env)[0]
            tl, tr = type(lv), type(rv)
            if (tl is int or tl is float) and (tr is int or tr is float):
                ok = compare(float(lv), float(rv))
            else:
                ok = _compare_pair(lv, rv, op, env)
            return _TRUE_VALUE if ok else _FALSE_VALUE

        ev1.comparison = (left, op, right)  # type: ignore[attr-defined]
        return ev1

    def ev(env: Environment) -> Value:
        lv = operands[0](env)[0]
        for i, op in enumerate(ops):
            rv = operands[i + 1](env)[0]
            if not _compare_pair(lv, rv, op, env):
                return _FALSE_VALUE
            lv = rv
        return _TRUE_VALUE

    return ev


def _ternary(cond: Evaluator, then: Evaluator, other: Evaluator) -> Evaluator:
    def ev(env: Environment) -> Value:
        v = cond(env)[0]
        if isinstance(v, str):
            valid = len(v) > 0 or _string_to_double(v, env) != 0.0
        elif _is_num(v):
            valid = float(v) != 0.0
        else:
            raise ScriptError("Ternary condition is not a number or a string")
        return then(env) if valid else other(env)

    return ev


def _assignment(lhs: Evaluator, op: str, rhs: Evaluator) -> Evaluator:
    key = getattr(lhs, "varname", None)
    if key is None:
        raise ScriptError("Assignment left operand not a blackboard entry")

    def ev(env: Environment) -> Value:
        bb = env.vars
        entry = bb.get_entry(key)
        if entry is None:
            if op != ":=":
                raise ScriptError(
                    f"The blackboard entry [{key}] doesn't exist, yet.\nIf you want to create "
                    "a new one, use the operator [:=] instead of [=]")
            entry = bb.create_entry(key, None)
        value, tag = rhs(env)
        if value is EMPTY:
            raise _not_init("right", op)
        if op in (":=", "="):
            _assign(entry, key, value, tag, env)
            entry.sequence_id += 1
            return entry.value, entry.tag
        if entry.value is EMPTY:
            raise _not_init("left", op)
        old = entry.value
        if _is_num(value):
            if not _is_num(old):
                raise ScriptError("This Assignment operator can't be used with a non-numeric "
                                  "type")
            a, b = float(old), float(value)
            if op == "+=":
                new: Any = a + b
            elif op == "-=":
                new = a - b
            elif op == "*=":
                new = a * b
            else:
                new = _divide(a, b)
            new_tag: str | None = T.DOUBLE
        elif isinstance(value, str):
            if op != "+=":
                raise ScriptError("Operator not supported for strings")
            new, new_tag = _as_string(old) + value, T.STRING
        else:
            new, new_tag = old, entry.tag
        _copy_into(entry, key, new, new_tag)
        entry.sequence_id += 1
        return entry.value, entry.tag

    return ev


def _assign(entry: Entry, key: str, value: Any, tag: str | None, env: Environment) -> None:
    dst = entry.value
    if dst is EMPTY and entry.info is None:
        entry.value, entry.tag = value, tag
        return
    if isinstance(value, str) and not isinstance(dst, str):
        py_type = T.python_type_of_tag(entry.info) if entry.info is not None else None
        if py_type is not None:
            try:
                entry.value = T.convert_from_string(value, py_type)
            except T.ConversionError as error:
                raise ScriptError(f"Error assigning a value to entry [{key}]: {error}") from None
            entry.tag = entry.info
            return
        if _is_num(dst):
            entry.value, entry.tag = _string_to_double(value, env), T.DOUBLE
            return
        raise ScriptError(f"Error assigning a value to entry [{key}] with type "
                          f"[{entry.tag}]. \nThe right operand is a string, can't convert "
                          f"to {entry.tag}")
    _copy_into(entry, key, value, tag)


def _copy_into(entry: Entry, key: str, value: Any, tag: str | None) -> None:
    dst = entry.value
    if dst is EMPTY:
        entry.value, entry.tag = value, tag
        return
    if entry.tag == tag or (isinstance(dst, str) and isinstance(value, str)):
        entry.value = value
        return
    if _is_num(dst) and _is_num(value):
        try:
            entry.value = T.cast_number(value, entry.tag or T.DOUBLE)
        except T.ConversionError:
            raise ScriptError(
                f"Error assigning a value to entry [{key}] with type [{entry.tag}]. \nThe right "
                f"operand has type [{tag}] and can't be converted to [{entry.tag}]") from None
        return
    raise ScriptError(f"Error assigning a value to entry [{key}] with type [{entry.tag}]. "
                      f"\nThe right operand has type [{tag}] and can't be converted to "
                      f"[{entry.tag}]")


def _variable_test(name: str, op: str, number: float,
                   generic: Callable[[Environment], bool]) -> Callable[[Environment], bool]:
    """``name OP number`` as a bool, for the pre-conditions that run on every tick
    (``plan_step > 1``): one call, the entry cached, the number converted once, and the
    last result kept with the value it was computed for (numbers are immutable: the same
    object, the same result). What is not a number on the left (a string, an empty entry)
    goes to ``generic``, the full evaluation, for its conversion or error."""
    compare = _DOUBLE_COMPARE[op]
    code = (">", "<=", "<", ">=").index(op) if op in (">", "<=", "<", ">=") else -1
    # the entry, cached as in _name
    cached_bb: Blackboard | None = None
    cached_version = -1
    cached_entry: Entry | None = None
    last_value: Any = EMPTY  # never a number
    last_result = False

    def test(env: Environment) -> bool:
        nonlocal cached_bb, cached_version, cached_entry, last_value, last_result
        enums = env.enums
        if enums and name in enums:
            return compare(float(enums[name]), number)
        bb = env.vars
        if cached_bb is bb and cached_version == bb.version[0]:
            value = cached_entry.value  # type: ignore[union-attr]
        else:
            entry = bb.get_entry(name)
            if entry is None:
                return generic(env)  # the error, with its message
            cached_bb, cached_version, cached_entry = bb, bb.version[0], entry
            value = entry.value
        if value is last_value:
            return last_result
        kind = type(value)
        if kind is not int and kind is not float:
            return generic(env)
        a = float(value)
        # the operator inline rather than compare(): a call costs more than the tests
        if code == 0:
            ok = a > number
        elif code == 1:
            ok = a <= number
        elif code == 2:
            ok = a < number
        elif code == 3:
            ok = a >= number
        else:
            ok = compare(a, number)  # == and != (within FLT_EPSILON)
        last_value, last_result = value, ok
        return ok

    return test


def _number_comparison(statements: tuple[Evaluator, ...]) -> tuple[str, str, float] | None:
    """(variable, operator, number) of a script that is one ``variable OP number``."""
    parts = getattr(statements[0], "comparison", None) if len(statements) == 1 else None
    if parts is not None:
        left, op, right = parts
        name = getattr(left, "varname", None)
        literal = getattr(right, "literal", None)
        if name is not None and literal is not None and type(literal[0]) in (int, float):
            return name, op, float(literal[0])
    return None


def _fast_test(statements: tuple[Evaluator, ...],
               generic: Callable[[Environment], bool]) -> Callable[[Environment], bool]:
    """The quickest bool evaluation of a script equal to ``generic``."""
    found = _number_comparison(statements)
    if found is not None:
        return _variable_test(*found, generic)
    return generic


# --------------------------------------------------------------------------- public API
class Script:
    """A parsed script; call it with an :class:`Environment` to run it."""

    __slots__ = ("_statements", "_test", "source")

    def __init__(self, source: str) -> None:
        self.source = source
        try:
            statements = _Parser(tokenize(source)).parse_all()
        except ScriptError as error:
            raise ScriptError(f"Error in script [{source}]: {error}") from None
        if not statements:
            raise ScriptError("Empty Script")
        self._statements = tuple(statements)
        self._test = _fast_test(self._statements, self.evaluate_bool)

    def __call__(self, env: Environment) -> Value:
        """Run every statement; the value of the last one is the result."""
        try:
            result: Value = (EMPTY, None)
            for statement in self._statements:
                result = statement(env)
            return result
        except ScriptError as error:
            raise ScriptError(f"Error in script [{self.source}]\n{error}") from None

    def bool_function(self) -> Callable[[Environment], bool]:
        """A function equal to :meth:`evaluate_bool`, quicker for the common conditions
        (a variable compared with a number): what pre-conditions call on every tick."""
        return self._test

    def number_test(self) -> tuple[str, Callable[[float], bool]] | None:
        """For a script that is one comparison of a variable with a number (``x > 1``):
        the variable and the comparison, a function of the variable's value as a double;
        it gives :meth:`evaluate_bool`'s result when the variable holds an int or a float
        (not a bool) and is no scripting enum. None for any other script."""
        found = _number_comparison(self._statements)
        if found is None:
            return None
        name, op, number = found
        compare = _DOUBLE_COMPARE[op]
        return name, lambda value: compare(value, number)

    def evaluate_bool(self, env: Environment) -> bool:
        """Run and cast the result to bool (pre-conditions, ScriptCondition)."""
        statements = self._statements
        if len(statements) == 1:  # __call__ inlined for the usual one-statement condition
            try:
                value = statements[0](env)[0]
            except ScriptError as error:
                raise ScriptError(f"Error in script [{self.source}]\n{error}") from None
        else:
            value = self(env)[0]
        if type(value) is float:  # a comparison's result: _to_bool without the call
            return value != 0.0
        if value is EMPTY:
            raise ScriptError(f"Error in script [{self.source}]: result is empty")
        if isinstance(value, str):
            raise ScriptError(f"Error in script [{self.source}]: can't cast a string to bool")
        try:
            return _to_bool(value)
        except ScriptError as error:
            raise ScriptError(f"Error in script [{self.source}]: {error}") from None

    def __repr__(self) -> str:
        return f"Script({self.source!r})"


def parse_script(source: str) -> Script:
    """Parse ``source``; raises :class:`ScriptError` with BT.CPP-like messages."""
    return Script(source)


def validate_script(source: str) -> str | None:
    """``None`` when the script parses, otherwise the error message."""
    try:
        Script(source)
    except ScriptError as error:
        return str(error)
    return None


def run_script(source: str, blackboard: Blackboard,
               enums: Mapping[str, int] | None = None) -> Any:
    """Parse and run a script once against ``blackboard``; returns the last value."""
    return Script(source)(Environment(blackboard, enums or {}))[0]
