"""Reading PDDL: positional checks first, then Fast Downward's parser for the semantics.

Why two layers: Fast Downward's reader (the ``fast-downward.translate`` wheel that
``up-fast-downward`` ships) is maintained and is exactly what the planner will see, but it
reports no line numbers, raises Python tracebacks on some bad inputs, refuses duplicate
object declarations that FF accepted, and silently treats an undeclared type on an unused
parameter as empty. So every file is first checked here against its own token positions
(types, predicates, arities, object names, duplicates), with one clear message per error,
and a normalised copy (requirements completed, agreeing duplicates merged) goes on to
Fast Downward's parser and to the planners.
"""

from __future__ import annotations

import copy
import difflib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from tampbt.errors import InputError, read_text_file
from tampbt.task.sexpr import SExpr, SList, Symbol, parse, to_nested, to_text

SUPPORTED_REQUIREMENTS = frozenset(
    {
        ":strips",
        ":typing",
        ":negative-preconditions",
        ":disjunctive-preconditions",
        ":equality",
        ":existential-preconditions",
        ":universal-preconditions",
        ":quantified-preconditions",
        ":conditional-effects",
        ":adl",
        ":action-costs",
    }
)
_ADL_PARTS = (
    ":strips",
    ":typing",
    ":negative-preconditions",
    ":disjunctive-preconditions",
    ":equality",
    ":quantified-preconditions",
    ":conditional-effects",
)


def _did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(word, list(candidates), n=1)
    return f"did you mean '{close[0]}'?" if close else None


@dataclass
class DomainInfo:
    """What the positional check learned about a domain."""

    name: str
    types: dict[str, str]  # type -> parent type ("object" is the root)
    constants: dict[str, str]  # constant -> type
    predicates: dict[str, tuple[str, ...]]  # predicate -> argument types
    actions: dict[str, tuple[str, ...]]  # action -> parameter types
    requirements: set[str]
    uses_costs: bool = False


@dataclass
class ReadResult:
    """The normalised s-expressions and what was learned, plus warnings to show the user."""

    domain: DomainInfo
    objects: dict[str, str]  # problem objects and domain constants -> type
    domain_expr: SList
    problem_expr: SList
    problem_name: str
    warnings: list[str] = field(default_factory=list)


class _Checker:
    """Walks the s-expressions of one file, raising located errors."""

    def __init__(self, file: Path) -> None:
        self.file = file
        self.warnings: list[str] = []

    # -- small helpers ---------------------------------------------------------------
    def error(self, message: str, at: SExpr | None, hint: str | None = None) -> InputError:
        line = at.line if at is not None else None
        column = at.column if at is not None else None
        return InputError(message, file=self.file, line=line, column=column, hint=hint)

    def warn(self, message: str, at: SExpr) -> None:
        self.warnings.append(f"{self.file}:{at.line}: warning: {message}")

    def expect_list(self, expr: SExpr, what: str, syntax: str) -> SList:
        if not isinstance(expr, SList):
            raise self.error(f"expected {what}, got '{expr.raw}'", expr, f"syntax: {syntax}")
        return expr

    def expect_symbol(self, expr: SExpr, what: str) -> Symbol:
        if not isinstance(expr, Symbol):
            raise self.error(f"expected {what}, got a list", expr)
        return expr

    def typed_list(
        self, items: list[SExpr], *, variables: bool, types: dict[str, str] | None
    ) -> list[tuple[Symbol, str, SExpr | None]]:
        """``a b - t c`` -> [(a, t), (b, t), (c, object)], each type checked to exist."""
        result: list[tuple[Symbol, str, SExpr | None]] = []
        pending: list[Symbol] = []
        index = 0
        while index < len(items):
            item = items[index]
            if isinstance(item, Symbol) and item.text == "-":
                if not pending:
                    raise self.error("'-' without names before it", item)
                if index + 1 >= len(items):
                    raise self.error("'-' without a type after it", item)
                type_expr = items[index + 1]
                type_name = self.type_reference(type_expr, types)
                result.extend((name, type_name, type_expr) for name in pending)
                pending = []
                index += 2
                continue
            name = self.expect_symbol(item, "a variable" if variables else "a name")
            if variables and not name.text.startswith("?"):
                raise self.error(
                    f"expected a variable (starting with '?'), got '{name.raw}'", name
                )
            if not variables and name.text.startswith("?"):
                raise self.error(f"expected a name, got the variable '{name.raw}'", name)
            pending.append(name)
            index += 1
        result.extend((name, "object", None) for name in pending)
        return result

    def type_reference(self, expr: SExpr, types: dict[str, str] | None) -> str:
        if isinstance(expr, SList):
            if expr.head() == "either":
                names = [self.type_reference(part, types) for part in expr.items[1:]]
                return "(either " + " ".join(names) + ")"
            raise self.error("a type must be a name or (either ...)", expr)
        if types is not None and expr.text not in types and expr.text != "object":
            hint = _did_you_mean(expr.text, types) or "declare it in (:types ...)"
            raise self.error(f"unknown type '{expr.raw}'", expr, hint)
        return expr.text


def _subtypes(types: dict[str, str], root: str) -> set[str]:
    """``root`` and every type below it."""
    result = {root}
    changed = True
    while changed:
        changed = False
        for child, parent in types.items():
            if parent in result and child not in result:
                result.add(child)
                changed = True
    return result


class _FormulaChecker:
    """Checks conditions and effects: predicates declared, arities, terms in scope."""

    def __init__(
        self,
        checker: _Checker,
        domain: DomainInfo,
        objects: dict[str, str],
        features: set[str],
    ) -> None:
        self.c = checker
        self.domain = domain
        self.objects = objects
        self.features = features

    def term(self, expr: SExpr, scope: dict[str, str]) -> None:
        symbol = self.c.expect_symbol(expr, "a variable or object name")
        if symbol.text.startswith("?"):
            if symbol.text not in scope:
                hint = _did_you_mean(symbol.text, scope) or "declare it in :parameters"
                raise self.c.error(f"undeclared variable '{symbol.raw}'", symbol, hint)
        elif symbol.text not in self.objects:
            hint = _did_you_mean(symbol.text, self.objects) or "declare it in (:objects ...)"
            raise self.c.error(f"unknown object '{symbol.raw}'", symbol, hint)

    def atom(self, expr: SList, scope: dict[str, str]) -> None:
        head = expr.items[0]
        name = self.c.expect_symbol(head, "a predicate name")
        if name.text == "=":
            self.features.add(":equality")
            if len(expr.items) != 3:
                raise self.c.error("'=' takes exactly two terms", expr)
        elif name.text not in self.domain.predicates:
            hint = _did_you_mean(name.text, self.domain.predicates) or (
                "declare it in (:predicates ...)"
            )
            raise self.c.error(f"undefined predicate '{name.raw}'", name, hint)
        else:
            arity = len(self.domain.predicates[name.text])
            given = len(expr.items) - 1
            if given != arity:
                raise self.c.error(
                    f"predicate '{name.raw}' takes {arity} argument(s), got {given}",
                    expr,
                    f"declared as ({name.text} {' '.join('?' + t for t in self.domain.predicates[name.text])})",
                )
        for arg in expr.items[1:]:
            self.term(arg, scope)

    def quantified_scope(self, expr: SList, scope: dict[str, str]) -> dict[str, str]:
        if len(expr.items) != 3:
            raise self.c.error(
                f"'{expr.head()}' takes a variable list and one body", expr,
                f"syntax: ({expr.head()} (?x - type) BODY)",
            )
        variables = self.c.expect_list(expr.items[1], "a variable list", "(?x - type)")
        inner = dict(scope)
        for var, type_name, _ in self.c.typed_list(
            variables.items, variables=True, types=self.domain.types
        ):
            inner[var.text] = type_name
        return inner

    def condition(self, expr: SExpr, scope: dict[str, str]) -> None:
        node = self.c.expect_list(expr, "a condition", "(predicate args...) or (and ...)")
        head = node.head()
        if head is None:
            if node.items:
                raise self.c.error("a condition must start with a name", node)
            return  # () is the empty condition
        if head == "and":
            for part in node.items[1:]:
                self.condition(part, scope)
        elif head == "or":
            self.features.add(":disjunctive-preconditions")
            for part in node.items[1:]:
                self.condition(part, scope)
        elif head == "imply":
            self.features.add(":disjunctive-preconditions")
            if len(node.items) != 3:
                raise self.c.error("'imply' takes two conditions", node)
            self.condition(node.items[1], scope)
            self.condition(node.items[2], scope)
        elif head == "not":
            if len(node.items) != 2:
                raise self.c.error("'not' takes exactly one condition", node)
            self.features.add(":negative-preconditions")
            self.condition(node.items[1], scope)
        elif head in ("forall", "exists"):
            self.features.add(
                ":universal-preconditions" if head == "forall" else ":existential-preconditions"
            )
            self.condition(node.items[2], self.quantified_scope(node, scope))
        elif head in ("when", "increase", "decrease", "assign"):
            raise self.c.error(f"'{head}' is an effect, not a condition", node)
        else:
            self.atom(node, scope)

    def effect(self, expr: SExpr, scope: dict[str, str]) -> None:
        node = self.c.expect_list(expr, "an effect", "(predicate args...) or (and ...)")
        head = node.head()
        if head is None:
            if node.items:
                raise self.c.error("an effect must start with a name", node)
            return
        if head == "and":
            for part in node.items[1:]:
                self.effect(part, scope)
        elif head == "not":
            if len(node.items) != 2:
                raise self.c.error("'not' takes exactly one atom", node)
            inner = self.c.expect_list(node.items[1], "an atom", "(not (predicate args...))")
            if inner.head() in (None, "and", "or", "not", "forall", "when"):
                raise self.c.error("only an atom can be negated in an effect", inner)
            self.atom(inner, scope)
        elif head == "forall":
            self.features.add(":conditional-effects")
            self.effect(node.items[2], self.quantified_scope(node, scope))
        elif head == "when":
            self.features.add(":conditional-effects")
            if len(node.items) != 3:
                raise self.c.error("'when' takes a condition and an effect", node)
            self.condition(node.items[1], scope)
            self.effect(node.items[2], scope)
        elif head in ("increase", "decrease", "assign", "scale-up", "scale-down"):
            target = node.items[1] if len(node.items) > 1 else None
            if head != "increase" or not (
                isinstance(target, SList) and target.head() == "total-cost"
            ):
                raise self.c.error(
                    "numeric effects are not supported, except (increase (total-cost) N)",
                    node,
                )
            self.features.add(":action-costs")
        elif head in ("or", "exists", "imply"):
            raise self.c.error(f"'{head}' is a condition, not an effect", node)
        else:
            self.atom(node, scope)


def _sections(expr: SList, checker: _Checker, kind: str) -> tuple[Symbol, list[SList]]:
    """Check ``(define (KIND NAME) sections...)``; return the name and the sections."""
    syntax = f"(define ({kind} NAME) ...)"
    if expr.head() != "define" or len(expr.items) < 2:
        raise checker.error(f"a {kind} file must start with '(define ({kind} NAME)'", expr,
                            f"syntax: {syntax}")
    header = checker.expect_list(expr.items[1], f"({kind} NAME)", syntax)
    if header.head() != kind or len(header.items) != 2:
        found = header.head() or "?"
        hint = f"syntax: {syntax}"
        if found in ("domain", "problem") and found != kind:
            hint = f"this is a {found} file; pass it in the {found} position"
        raise checker.error(f"expected ({kind} NAME), got ({found} ...)", header, hint)
    name = checker.expect_symbol(header.items[1], f"the {kind} name")
    sections = []
    for item in expr.items[2:]:
        section = checker.expect_list(item, "a section such as (:objects ...)", syntax)
        head = section.head()
        if head is None or not head.startswith(":"):
            raise checker.error(
                f"expected a section keyword such as ':objects', got '{to_text(section)[:40]}'",
                section,
            )
        sections.append(section)
    return name, sections


def check_domain(expr: SList, file: Path) -> tuple[DomainInfo, SList, list[str]]:
    """Check a domain's s-expression; return what it declares and a normalised copy."""
    c = _Checker(file)
    name, sections = _sections(expr, c, "domain")
    check = _DomainSections(c, DomainInfo(name.text, {}, {}, {}, {}, set()))
    seen: dict[str, SList] = {}
    for section in sections:
        head = section.head() or ""
        if head in seen and head not in (":action",):
            raise c.error(f"section '{head}' appears twice", section,
                          f"first at line {seen[head].line}")
        seen[head] = section
        reader = _DomainSections.READERS.get(head)
        if reader is None:
            raise c.error(f"unknown domain section '{head}'", section,
                          _did_you_mean(head, (":requirements", ":types", ":constants",
                                               ":predicates", ":functions", ":action")))
        reader(check, section)
    info = check.info
    features: set[str] = set()
    if info.types:
        features.add(":typing")
    # actions last: their formulas may name constants and predicates declared after them
    formulas = _FormulaChecker(c, info, dict(info.constants), features)
    for action in check.actions:
        _check_action(action, c, info, formulas)
    info.requirements = check.requirements | features | {":strips"}
    normalised = _with_requirements(expr, check.requirement_section, info.requirements)
    return info, normalised, c.warnings


class _DomainSections:
    """What :func:`check_domain` learns section by section: one reader per section
    keyword (:attr:`READERS`), each checking its section and recording what it declares."""

    def __init__(self, c: _Checker, info: DomainInfo) -> None:
        self.c = c
        self.info = info
        self.requirements: set[str] = set()  # as declared
        self.requirement_section: SList | None = None
        self.actions: list[SList] = []  # checked once every section is read

    def read_requirements(self, section: SList) -> None:
        """``(:requirements :strips ...)``: each one supported."""
        self.requirement_section = section
        for item in section.items[1:]:
            req = self.c.expect_symbol(item, "a requirement such as :strips")
            if req.text not in SUPPORTED_REQUIREMENTS:
                raise self.c.error(
                    f"requirement '{req.raw}' is not supported", req,
                    "supported: " + " ".join(sorted(SUPPORTED_REQUIREMENTS)),
                )
            self.requirements.add(req.text)

    def read_types(self, section: SList) -> None:
        """``(:types a b - parent ...)``: a tree rooted at ``object``, without cycles."""
        types = self.info.types
        for type_sym, parent, _ in self.c.typed_list(
            section.items[1:], variables=False, types=None
        ):
            if type_sym.text == "object":
                continue
            if parent.startswith("(either"):
                raise self.c.error("a type cannot have an (either ...) parent", type_sym)
            if type_sym.text in types:
                self.c.warn(f"type '{type_sym.raw}' declared twice", type_sym)
            types[type_sym.text] = parent
        for parent in list(types.values()):
            if parent != "object" and parent not in types:
                types[parent] = "object"  # as in FF: a parent needs no own line
        _check_type_cycles(types, self.c, section)

    def read_constants(self, section: SList) -> None:
        """``(:constants c - type ...)``: one declared type each."""
        for const, type_name, type_expr in self.c.typed_list(
            section.items[1:], variables=False, types=_with_object(self.info.types)
        ):
            _one_type(self.c, const, type_name, type_expr)
            self.info.constants[const.text] = type_name

    def read_predicates(self, section: SList) -> None:
        """``(:predicates (name ?x - type ...) ...)``: each declared once."""
        c, predicates = self.c, self.info.predicates
        for pred in section.items[1:]:
            pred = c.expect_list(pred, "a predicate declaration", "(name ?x - type ...)")
            pname = c.expect_symbol(pred.items[0], "a predicate name") if pred.items else None
            if pname is None:
                raise c.error("empty predicate declaration", pred)
            if pname.text in predicates:
                raise c.error(f"predicate '{pname.raw}' declared twice", pname)
            args = c.typed_list(pred.items[1:], variables=True,
                                types=_with_object(self.info.types))
            predicates[pname.text] = tuple(t for _, t, _ in args)

    def read_functions(self, section: SList) -> None:
        """``(:functions (total-cost) - number)``: action costs, no numeric fluents."""
        for func in section.items[1:]:
            if isinstance(func, SList) and func.head() == "total-cost":
                self.info.uses_costs = True
            elif isinstance(func, Symbol) and func.text in ("-", "number"):
                continue
            else:
                raise self.c.error(
                    "only the (total-cost) function is supported", func,
                    "tampbt plans with action costs, not numeric fluents",
                )

    def read_action(self, section: SList) -> None:
        """``(:action ...)``: kept for :func:`_check_action` after the last section."""
        self.actions.append(section)

    def read_derived(self, section: SList) -> None:
        """``(:derived ...)``: refused."""
        raise self.c.error("derived predicates (:derived) are not supported", section,
                           "write the derived condition into the preconditions")

    READERS: ClassVar[dict[str, Callable[[_DomainSections, SList], None]]] = {
        ":requirements": read_requirements, ":types": read_types,
        ":constants": read_constants, ":predicates": read_predicates,
        ":functions": read_functions, ":action": read_action, ":derived": read_derived,
    }
    """Section keyword -> its reader."""


def _one_type(c: _Checker, name: Symbol, type_name: str, at: SExpr | None) -> None:
    if type_name.startswith("(either"):
        raise c.error(f"'{name.raw}' is declared with an (either ...) type; an object has "
                      "one type", at or name,
                      "give it one type; (either ...) belongs in parameters and predicates")


def _with_object(types: dict[str, str]) -> dict[str, str]:
    return {**types, "object": "object"}


def _check_type_cycles(types: dict[str, str], c: _Checker, at: SList) -> None:
    for start in types:
        seen = {start}
        current = types.get(start)
        while current and current != "object":
            if current in seen:
                raise c.error(f"type '{start}' is its own ancestor (cycle in :types)", at)
            seen.add(current)
            current = types.get(current)


def _check_action(action: SList, c: _Checker, info: DomainInfo, formulas: _FormulaChecker) -> None:
    if len(action.items) < 2:
        raise c.error("an action needs a name", action)
    name = c.expect_symbol(action.items[1], "the action name")
    if name.text in info.actions:
        raise c.error(f"action '{name.raw}' declared twice", name)
    fields: dict[str, SExpr] = {}
    items = action.items[2:]
    if len(items) % 2:
        raise c.error(f"action '{name.raw}': every keyword needs a value", action,
                      "syntax: (:action NAME :parameters (...) :precondition (...) :effect (...))")
    for key_expr, value in zip(items[::2], items[1::2], strict=True):
        key = c.expect_symbol(key_expr, "a keyword such as :parameters")
        if key.text not in (":parameters", ":precondition", ":effect"):
            raise c.error(f"unknown action keyword '{key.raw}'", key,
                          _did_you_mean(key.text, (":parameters", ":precondition", ":effect")))
        if key.text in fields:
            raise c.error(f"'{key.raw}' given twice in action '{name.raw}'", key)
        fields[key.text] = value
    scope: dict[str, str] = {}
    if ":parameters" in fields:
        params = c.expect_list(fields[":parameters"], "a parameter list", "(?x - type ...)")
        for var, type_name, _ in c.typed_list(
            params.items, variables=True, types=_with_object(info.types)
        ):
            if var.text in scope:
                raise c.error(f"parameter '{var.raw}' declared twice", var)
            scope[var.text] = type_name
    info.actions[name.text] = tuple(scope.values())
    if ":precondition" in fields:
        formulas.condition(fields[":precondition"], scope)
    if ":effect" not in fields:
        raise c.error(f"action '{name.raw}' has no :effect", action)
    formulas.effect(fields[":effect"], scope)


def _with_requirements(expr: SList, section: SList | None, requirements: set[str]) -> SList:
    """A copy of the domain whose :requirements lists every feature it uses."""
    reqs = sorted(requirements)
    if ":adl" in reqs:
        reqs = sorted(set(reqs) | set(_ADL_PARTS))
    line = section.line if section else expr.line
    header: list[SList | Symbol] = [Symbol(":requirements", ":requirements", line, 0)]
    new_section = SList(header + [Symbol(r, r, line, 0) for r in reqs], line, 0)
    items = [item for item in expr.items if item is not section]
    items.insert(2, new_section)
    return SList(items, expr.line, expr.column)


def check_problem(
    expr: SList, file: Path, domain: DomainInfo
) -> tuple[dict[str, str], SList, str, list[str]]:
    """Check a problem against its domain; return objects (with constants), normalised copy."""
    c = _Checker(file)
    name, sections = _sections(expr, c, "problem")
    check = _ProblemSections(c, domain)
    seen: dict[str, SList] = {}
    for section in sections:
        head = section.head() or ""
        if head in seen:
            raise c.error(f"section '{head}' appears twice", section,
                          f"first at line {seen[head].line}")
        seen[head] = section
        reader = _ProblemSections.READERS.get(head)
        if reader is None:
            raise c.error(f"unknown problem section '{head}'", section,
                          _did_you_mean(head, (":domain", ":objects", ":init", ":goal")))
        reader(check, section)
    if ":domain" not in seen:
        raise c.error("the problem does not name its domain", expr, "add (:domain NAME)")
    goal = check.goal
    if goal is None:
        raise c.error("the problem has no (:goal ...)", expr)
    # the objects are all read by now: :init and :goal may come before :objects
    formulas = _FormulaChecker(c, domain, check.objects, set())
    negated = check.check_init(formulas)
    if len(goal.items) != 2:
        raise c.error("expected (:goal CONDITION)", goal)
    formulas.condition(goal.items[1], {})
    check.check_negated(negated)
    return check.objects, check.normalised(expr, negated), name.text, c.warnings


class _ProblemSections:
    """What :func:`check_problem` learns section by section: one reader per section
    keyword (:attr:`READERS`); :init and :goal are checked once the objects are known."""

    def __init__(self, c: _Checker, domain: DomainInfo) -> None:
        self.c = c
        self.domain = domain
        self.objects: dict[str, str] = dict(domain.constants)
        self.declared_at: dict[str, Symbol] = {}  # the problem's own declarations
        self.object_section: SList | None = None
        self.init: SList | None = None
        self.goal: SList | None = None

    def read_domain(self, section: SList) -> None:
        """``(:domain NAME)``: the domain file's name."""
        if len(section.items) != 2:
            raise self.c.error("expected (:domain NAME)", section)
        dname = self.c.expect_symbol(section.items[1], "the domain name")
        if dname.text != self.domain.name:
            raise self.c.error(
                f"the problem is for domain '{dname.raw}' but the domain file defines "
                f"'{self.domain.name}'", dname, "pass the matching domain file")

    def read_requirements(self, section: SList) -> None:
        """``(:requirements ...)``: each one supported (the domain's are what count)."""
        for item in section.items[1:]:
            req = self.c.expect_symbol(item, "a requirement")
            if req.text not in SUPPORTED_REQUIREMENTS:
                raise self.c.error(f"requirement '{req.raw}' is not supported", req)

    def read_objects(self, section: SList) -> None:
        """``(:objects o - type ...)``: agreeing duplicates merged (with a warning), one
        name with two types refused."""
        c, objects = self.c, self.objects
        self.object_section = section
        for obj, type_name, type_expr in c.typed_list(
            section.items[1:], variables=False, types=_with_object(self.domain.types)
        ):
            _one_type(c, obj, type_name, type_expr)
            previous = objects.get(obj.text)
            if previous is None:
                objects[obj.text] = type_name
                self.declared_at[obj.text] = obj
                continue
            first = self.declared_at.get(obj.text)
            where = f"line {first.line}" if first else "the domain's :constants"
            if previous == type_name:
                c.warn(f"object '{obj.raw}' declared twice (first at {where}); "
                       "the declarations agree and are merged", obj)
            else:
                raise c.error(
                    f"object '{obj.raw}' declared as '{type_name}' but already as "
                    f"'{previous}' at {where}", obj,
                    "one name can have only one type; rename one of them")

    def read_init(self, section: SList) -> None:
        """``(:init ...)``: kept for :meth:`check_init`."""
        self.init = section

    def read_goal(self, section: SList) -> None:
        """``(:goal ...)``: kept for :func:`check_problem`."""
        self.goal = section

    def read_metric(self, section: SList) -> None:
        """``(:metric ...)``: accepted as it is."""

    READERS: ClassVar[dict[str, Callable[[_ProblemSections, SList], None]]] = {
        ":domain": read_domain, ":requirements": read_requirements,
        ":objects": read_objects, ":init": read_init, ":goal": read_goal,
        ":metric": read_metric,
    }
    """Section keyword -> its reader."""

    def check_init(self, formulas: _FormulaChecker) -> list[SList]:
        """Check the :init atoms; return its ``(not ATOM)`` facts (warned about, dropped
        from the normalised copy)."""
        c = self.c
        negated: list[SList] = []
        if self.init is None:
            return negated
        for fact in self.init.items[1:]:
            fact = c.expect_list(fact, "an atom", "(predicate objects...)")
            if fact.head() == "=" and len(fact.items) == 3 and isinstance(fact.items[1], SList):
                continue  # (= (total-cost) 0)
            if fact.head() == "not" and len(fact.items) == 2 and \
                    isinstance(fact.items[1], SList) and fact.items[1].head() not in (
                        None, "not", "and", "or"):
                # The original framework's problems have some; Fast Downward ignores them.
                formulas.atom(fact.items[1], {})
                c.warn(f"{to_text(fact)} in :init is ignored: the initial state lists true "
                       "atoms only (every atom not listed is false)", fact)
                negated.append(fact)
                continue
            if fact.head() in ("not", "and", "or"):
                raise c.error(f"'{fact.head()}' is not allowed in :init (list true atoms only)",
                              fact, "closed world: every atom not listed is false")
            formulas.atom(fact, {})
            for arg in fact.items[1:]:
                if isinstance(arg, Symbol) and arg.text.startswith("?"):
                    raise c.error(f"variable '{arg.raw}' in :init", arg)
        return negated

    def check_negated(self, negated: list[SList]) -> None:
        """No atom both listed and negated in :init."""
        if not negated or self.init is None:
            return
        listed = {str(to_nested(f)) for f in self.init.items[1:] if isinstance(f, SList)}
        for fact in negated:
            if str(to_nested(fact.items[1])) in listed:
                raise self.c.error(f"{to_text(fact.items[1])} is both listed and negated in "
                                   ":init", fact, "remove one of them")

    def normalised(self, expr: SList, negated: list[SList]) -> SList:
        """A copy of the problem with each object declared once and no negated :init."""
        normalised = _with_objects(expr, self.object_section, self.objects,
                                   self.domain.constants)
        init = self.init
        if negated and init is not None:
            kept = SList([item for item in init.items if not any(item is n for n in negated)],
                         init.line, init.column)
            normalised = SList([kept if item is init else item for item in normalised.items],
                               normalised.line, normalised.column)
        return normalised


def _with_objects(
    expr: SList, section: SList | None, objects: dict[str, str], constants: dict[str, str]
) -> SList:
    """A copy of the problem with each object declared once (merged duplicates)."""
    if section is None:
        return expr
    items: list[SList | Symbol] = [section.items[0]]
    for obj, type_name in objects.items():
        if obj in constants:
            continue
        items += [Symbol(obj, obj, section.line, 0), Symbol("-", "-", section.line, 0),
                  Symbol(type_name, type_name, section.line, 0)]
    new_section = SList(items, section.line, section.column)
    return SList([new_section if item is section else item for item in expr.items],
                 expr.line, expr.column)


def read_pddl_file(path: Path) -> str:
    """A PDDL file's UTF-8 text, or an InputError saying why it cannot be read."""
    return read_text_file(path, "PDDL file")


# -- (either ...) types, compiled away for Fast Downward ---------------------------------
#
# Fast Downward takes (either ...) only in predicate declarations. Everywhere else a
# variable typed (either a b) becomes a variable of the nearest common supertype of a and b
# guarded by a static predicate "either-a-b" that holds for every object of type a or b
# (or below): added to the precondition for action parameters, as (imply ...) / (and ...)
# / (when ...) for forall and exists variables. The problem's :init gets the predicate's
# facts. The compiled text goes only to Fast Downward and the planners; tampbt's own files
# (rewritten problems, forbidden actions) keep the (either ...) types as written.


@dataclass
class Compiled:
    """The domain and problem without (either ...) types, and the predicates that stand for
    them (predicate -> member types)."""

    domain_expr: SList
    problem_expr: SList
    either_predicates: dict[str, tuple[str, ...]]


def _sym(text: str, at: SExpr) -> Symbol:
    return Symbol(text, text, at.line, at.column)


def _lst(items: list[SExpr], at: SExpr) -> SList:
    return SList(list(items), at.line, at.column)


def _ancestors(types: dict[str, str], name: str) -> list[str]:
    chain = [name]
    while chain[-1] != "object":
        chain.append(types.get(chain[-1], "object"))
    return chain


class _EitherCompiler:
    def __init__(self, info: DomainInfo) -> None:
        self.info = info
        self.predicates: dict[str, tuple[str, ...]] = {}
        self._by_members: dict[tuple[str, ...], str] = {}

    def members(self, type_expr: SExpr) -> tuple[str, ...] | None:
        if isinstance(type_expr, SList) and type_expr.head() == "either":
            return tuple(sorted({item.text for item in type_expr.items[1:]
                                 if isinstance(item, Symbol)}))
        return None

    def predicate(self, members: tuple[str, ...]) -> str:
        name = self._by_members.get(members)
        if name is None:
            name = "either-" + "-".join(members)
            while name in self.info.predicates or name in self.predicates:
                name += "-tampbt"
            self._by_members[members] = name
            self.predicates[name] = members
        return name

    def common_type(self, members: tuple[str, ...]) -> str:
        if not members:
            return "object"
        chains = [_ancestors(self.info.types, m) for m in members]
        return next(t for t in chains[0] if all(t in chain for chain in chains[1:]))

    def typed(self, items: list[SExpr], guard: bool = True) -> tuple[list[SExpr], list[SList]]:
        """A typed variable list without (either ...), and the guard atoms it needs."""
        out: list[SExpr] = []
        guards: list[SList] = []
        pending: list[SExpr] = []
        index = 0
        while index < len(items):
            item = items[index]
            if isinstance(item, Symbol) and item.text == "-" and index + 1 < len(items):
                type_expr = items[index + 1]
                members = self.members(type_expr)
                if members is None:
                    out += [*pending, item, type_expr]
                elif not guard:
                    out += [*pending, item, _sym(self.common_type(members), type_expr)]
                else:
                    pred = self.predicate(members)
                    out += [*pending, item, _sym(self.common_type(members), type_expr)]
                    guards += [_lst([_sym(pred, var), var], var) for var in pending]
                pending = []
                index += 2
                continue
            pending.append(item)
            index += 1
        return out + pending, guards

    def formula(self, expr: SExpr, effect: bool) -> SExpr:
        if not isinstance(expr, SList):
            return expr
        head = expr.head()
        if head in ("forall", "exists") and len(expr.items) == 3 and \
                isinstance(expr.items[1], SList):
            variables, guards = self.typed(expr.items[1].items)
            body = self.formula(expr.items[2], effect)
            if guards:
                guard = guards[0] if len(guards) == 1 else _lst([_sym("and", expr), *guards],
                                                                expr)
                if effect and isinstance(body, SList) and body.head() == "when":
                    body = _lst([body.items[0], _lst([_sym("and", expr), guard,
                                                      body.items[1]], expr),
                                 *body.items[2:]], body)
                elif effect:
                    body = _lst([_sym("when", expr), guard, body], expr)
                elif head == "forall":
                    body = _lst([_sym("imply", expr), guard, body], expr)
                else:
                    body = _lst([_sym("and", expr), guard, body], expr)
            return _lst([expr.items[0], _lst(variables, expr.items[1]), body], expr)
        if head in ("and", "or", "not", "imply", "when"):
            parts = [self.formula(item, effect and not (head == "when" and i == 1))
                     for i, item in enumerate(expr.items[1:], 1)]
            return _lst([expr.items[0], *parts], expr)
        return expr

    def domain(self, expr: SList) -> SList:
        items: list[SExpr] = []
        for item in expr.items:
            if isinstance(item, SList) and item.head() == ":predicates":
                decls = []
                for decl in item.items[1:]:
                    assert isinstance(decl, SList)
                    args, _ = self.typed(decl.items[1:], guard=False)
                    decls.append(_lst([decl.items[0], *args], decl))
                item = _lst([item.items[0], *decls], item)
            elif isinstance(item, SList) and item.head() == ":action":
                item = self.action(item)
            items.append(item)
        return _lst(items, expr)

    def declare(self, domain: SList) -> None:
        """Declare the guard predicates (once the domain and the goal are compiled)."""
        at = next((i for i in domain.items if isinstance(i, SList) and i.head() == ":predicates"),
                  None)
        if at is None:
            at = _lst([_sym(":predicates", domain)], domain)
            first_action = next((i for i, item in enumerate(domain.items)
                                 if isinstance(item, SList) and item.head() == ":action"),
                                len(domain.items))
            domain.items.insert(first_action, at)
        at.items += [_lst([_sym(name, at), _sym("?x", at)], at) for name in self.predicates]

    def action(self, action: SList) -> SList:
        fields = action.items[2:]
        out: list[SExpr] = list(action.items[:2])
        guards: list[SList] = []
        keys = [getattr(k, "text", "") for k in fields[::2]]
        for key, value in zip(fields[::2], fields[1::2], strict=True):
            text = getattr(key, "text", "")
            if text == ":parameters" and isinstance(value, SList):
                variables, guards = self.typed(value.items)
                value = _lst(variables, value)
            elif text == ":precondition":
                value = self.formula(value, effect=False)
                if guards:  # one flat (and ...): pyperplan takes no nested conjunctions
                    parts = value.items[1:] if isinstance(value, SList) and \
                        value.head() == "and" else [value]
                    value = _lst([_sym("and", value), *guards, *parts], value)
            elif text == ":effect":
                value = self.formula(value, effect=True)
            out += [key, value]
        if guards and ":precondition" not in keys:
            out[4:4] = [_sym(":precondition", action), _lst([_sym("and", action), *guards],
                                                            action)]
        return _lst(out, action)

    def problem(self, expr: SList, objects: dict[str, str]) -> SList:
        items: list[SExpr] = []
        for item in expr.items:
            if isinstance(item, SList) and item.head() == ":goal":
                item = _lst([item.items[0], *(self.formula(i, False) for i in item.items[1:])],
                            item)
            items.append(item)
        facts: list[SExpr] = []
        for name, members in self.predicates.items():
            wanted = set().union(*(_subtypes(self.info.types, m) for m in members))
            facts += [_lst([_sym(name, expr), _sym(obj, expr)], expr)
                      for obj, type_name in sorted(objects.items()) if type_name in wanted]
        init = next((i for i in items if isinstance(i, SList) and i.head() == ":init"), None)
        if init is None:  # Fast Downward wants :init before :goal
            goal = next(i for i, item in enumerate(items)
                        if isinstance(item, SList) and item.head() == ":goal")
            items.insert(goal, _lst([_sym(":init", expr), *facts], expr))
        else:
            items[items.index(init)] = _lst([*init.items, *facts], init)
        return _lst(items, expr)


def compile_either(result: ReadResult) -> Compiled:
    """The task without (either ...) types (see the comment above); the same expressions
    when it has none."""
    compiler = _EitherCompiler(result.domain)
    domain = compiler.domain(result.domain_expr)
    problem = compiler.problem(result.problem_expr, result.objects)  # its goal may have some
    if not compiler.predicates:
        return Compiled(result.domain_expr, result.problem_expr, {})
    compiler.declare(domain)
    return Compiled(domain, problem, dict(compiler.predicates))


def read(domain_file: Path, problem_file: Path) -> ReadResult:
    """Positional checks of a domain and a problem file (see module docstring)."""
    domain_expr = parse(read_pddl_file(domain_file), domain_file)
    problem_expr = parse(read_pddl_file(problem_file), problem_file)
    return check(domain_expr, problem_expr, domain_file, problem_file)


def check(domain_expr: SList, problem_expr: SList, domain_file: Path, problem_file: Path,
          domain: tuple[DomainInfo, SList] | None = None) -> ReadResult:
    """The checks of :func:`read` on expressions held in memory (a rewritten task); the
    files name where errors are reported. ``domain``, when given, is the already checked
    domain (its info and normalised expression): only the problem is checked."""
    if domain is None:
        info, domain_norm, domain_warnings = check_domain(domain_expr, domain_file)
    else:
        # a copy: compiling (either ...) types adds to the expression's sections
        info, domain_norm, domain_warnings = domain[0], copy.deepcopy(domain[1]), []
    objects, problem_norm, problem_name, problem_warnings = check_problem(
        problem_expr, problem_file, info
    )
    return ReadResult(
        domain=info,
        objects=objects,
        domain_expr=domain_norm,
        problem_expr=problem_norm,
        problem_name=problem_name,
        warnings=domain_warnings + problem_warnings,
    )


def nested(expr: SList) -> list:
    """The plain nested-list form Fast Downward's parser takes."""
    result = to_nested(expr)
    assert isinstance(result, list)
    return result


def iter_subtypes(types: dict[str, str], root: str) -> Iterator[str]:
    """``root`` and all its descendants, for "objects of type T" queries."""
    yield from sorted(_subtypes(types, root))
