"""A planning task (domain + problem) with the symbolic semantics later stages need.

:func:`load_task` reads and checks the two files (see :mod:`tampbt.task.reader`), then
builds the semantics with Fast Downward's parser, so conditions and effects mean here exactly
what they mean to the planner. :class:`PlanningTask` answers: is this action applicable in
this state (and if not, which literal fails)? what state results? does the goal hold?
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tampbt.errors import InputError
from tampbt.task import reader
from tampbt.task.model import Atom, Condition, GroundAction, Literal, State
from tampbt.task.sexpr import SExpr, SList, Symbol, to_text

if TYPE_CHECKING:
    from tampbt.task.forbid import StateForbid


def _fd() -> Any:
    """Fast Downward's PDDL modules, imported on first use (they cost ~30 ms)."""
    from fast_downward.translate import options, pddl
    from fast_downward.translate.pddl_parser import parse_error, parsing_functions

    if options.options is None:
        # Fast Downward reads its options from a module global; its parser consults them
        # (keep_no_ops). The defaults are what the translator uses too.
        options.set_options(["domain.pddl", "problem.pddl"])
    return pddl, parsing_functions, parse_error


@dataclass(frozen=True)
class PlanningTask:
    """A checked PDDL domain + problem. Immutable; states are separate values."""

    domain_file: Path
    problem_file: Path
    domain_name: str
    problem_name: str
    requirements: frozenset[str]
    types: Mapping[str, str]
    objects: Mapping[str, str]
    constants: frozenset[str]
    predicates: Mapping[str, tuple[str, ...]]
    init: State
    domain_text: str
    problem_text: str
    goal_text: str
    warnings: tuple[str, ...] = ()
    either_predicates: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    """Static predicates standing for (either ...) types in the planners' text -> members."""
    parameter_types: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    """Action -> its parameters' types as written (``(either a b)`` kept)."""
    planner_domain: str = ""
    planner_problem: str = ""
    _fd_task: Any = field(default=None, repr=False, compare=False)
    _checked_domain: tuple[reader.DomainInfo, SList] | None = field(
        default=None, repr=False, compare=False)
    """The checked domain and its normalised expression (rewritten tasks reuse them)."""
    _goal_expr: SExpr | None = field(default=None, repr=False, compare=False)
    _planner_exprs: tuple[SList, SList] | None = field(default=None, repr=False, compare=False)
    """What the planners' texts are written from (domain, problem), for the state forbids."""

    @property
    def planner_domain_text(self) -> str:
        """The domain as the planners get it: ``domain_text`` without (either ...) types."""
        return self.planner_domain or self.domain_text

    @property
    def planner_problem_text(self) -> str:
        """The problem as the planners get it (with the facts of the either predicates)."""
        return self.planner_problem or self.problem_text

    # -- structure ---------------------------------------------------------------------
    @cached_property
    def _actions(self) -> dict[str, Any]:
        return {action.name: action for action in self._fd_task.actions}

    @property
    def action_names(self) -> tuple[str, ...]:
        """Names of the domain's action schemas, in declaration order."""
        return tuple(self._actions)

    def action_parameters(self, name: str) -> tuple[tuple[str, str], ...]:
        """``((variable, type), ...)`` of an action schema."""
        action = self._schema(name)
        params = action.parameters[: action.num_external_parameters]
        written = self.parameter_types.get(name)
        if written is not None and len(written) == len(params):
            return tuple((p.name, t) for p, t in zip(params, written, strict=True))
        return tuple((p.name, _type_str(p.type_name)) for p in params)

    @property
    def uses_adl(self) -> bool:
        """Whether the domain goes beyond STRIPS with negative preconditions."""
        return bool(
            self.requirements
            & {":disjunctive-preconditions", ":existential-preconditions",
               ":universal-preconditions", ":quantified-preconditions",
               ":conditional-effects", ":adl"}
        )

    @cached_property
    def _subtypes(self) -> dict[str, frozenset[str]]:
        result: dict[str, frozenset[str]] = {}
        for type_name in [*self.types, "object"]:
            result[type_name] = frozenset(reader.iter_subtypes(dict(self.types), type_name))
        return result

    def objects_of_type(self, type_name: str | tuple) -> tuple[str, ...]:
        """Objects (and constants) whose type is ``type_name`` or below it."""
        wanted: set[str] = set()
        for name in _either(type_name):
            wanted |= self._subtypes.get(name, frozenset({name}))
        return tuple(sorted(o for o, t in self.objects.items() if t in wanted))

    def is_of_type(self, obj: str, type_name: str | tuple) -> bool:
        """Whether ``obj`` may fill a parameter of ``type_name``."""
        actual = self.objects.get(obj)
        if actual is None:
            return False
        return any(actual in self._subtypes.get(t, frozenset({t})) for t in _either(type_name))

    def _schema(self, name: str) -> Any:
        try:
            return self._actions[name]
        except KeyError:
            raise InputError(
                f"unknown action '{name}'",
                file=self.domain_file,
                hint="the domain defines: " + ", ".join(self._actions),
            ) from None

    def check_ground_action(self, action: GroundAction) -> None:
        """Raise InputError when the action's name, arity or argument types are wrong."""
        params = self.action_parameters(action.name)
        if len(params) != len(action.args):
            raise InputError(
                f"{action}: '{action.name}' takes {len(params)} argument(s), "
                f"got {len(action.args)}",
                file=self.domain_file,
                hint="parameters: " + " ".join(f"{v} - {t}" for v, t in params),
            )
        for (var, type_name), arg in zip(params, action.args, strict=True):
            if arg not in self.objects:
                raise InputError(f"{action}: unknown object '{arg}'", file=self.problem_file)
            if not self.is_of_type(arg, type_name):
                raise InputError(
                    f"{action}: '{arg}' is a {self.objects[arg]}, but {var} must be a "
                    f"{type_name}",
                    file=self.problem_file,
                )

    def _binding(self, action: GroundAction) -> tuple[Any, dict[str, str]]:
        self.check_ground_action(action)
        schema = self._schema(action.name)
        params = schema.parameters[: schema.num_external_parameters]
        return schema, {p.name: arg for p, arg in zip(params, action.args, strict=True)}

    # -- semantics ---------------------------------------------------------------------
    def holds(self, condition: Any, state: State, binding: Mapping[str, str]) -> bool:
        """Evaluate a Fast Downward condition in ``state`` under a variable binding."""
        return self._explain(condition, state, dict(binding)) is None

    def _explain(self, cond: Any, state: State, binding: dict[str, str]) -> str | None:
        """None when ``cond`` holds, else the first failing part as readable text."""
        pddl, _, _ = _fd()
        if isinstance(cond, pddl.Truth):
            return None
        if isinstance(cond, pddl.Falsity):
            return "(false)"
        if isinstance(cond, pddl.Conjunction):
            for part in cond.parts:
                why = self._explain(part, state, binding)
                if why is not None:
                    return why
            return None
        if isinstance(cond, pddl.Disjunction):
            reasons = [self._explain(part, state, binding) for part in cond.parts]
            if any(r is None for r in reasons):
                return None
            return "none of: " + ", ".join(r for r in reasons if r)
        if isinstance(cond, pddl.UniversalCondition | pddl.ExistentialCondition):
            universal = isinstance(cond, pddl.UniversalCondition)
            domains = [self.objects_of_type(p.type_name) for p in cond.parameters]
            failures = []
            for values in itertools.product(*domains):
                inner = dict(binding)
                inner.update({p.name: v for p, v in zip(cond.parameters, values, strict=True)})
                why = self._explain(cond.parts[0], state, inner)
                if universal and why is not None:
                    names = ", ".join(f"{p.name}={v}" for p, v in
                                      zip(cond.parameters, values, strict=True))
                    return f"{why} (for {names})"
                if not universal and why is None:
                    return None
                failures.append(why)
            return None if universal else "no object satisfies the exists-condition"
        if isinstance(cond, pddl.Literal):
            literal = self.ground_literal(cond, binding)
            members = self.either_predicates.get(literal.atom.predicate)
            if members is not None:  # a type, not part of the state
                typed = self.is_of_type(literal.atom.args[0], members)
                return None if typed == literal.positive else f"{literal.atom.args[0]} is "\
                    f"not of type (either {' '.join(members)})"
            if literal.atom.predicate == "=":
                equal = literal.atom.args[0] == literal.atom.args[1]
                return None if equal == literal.positive else str(literal)
            return None if literal.holds_in(state) else str(literal)
        raise TypeError(f"unexpected condition {cond!r}")  # pragma: no cover

    def ground_literal(self, literal: Any, binding: Mapping[str, str]) -> Literal:
        """Substitute a binding into a Fast Downward literal."""
        args = tuple(binding.get(a, a) for a in literal.args)
        return Literal(Atom(literal.predicate, args), not literal.negated)

    def conjunctive_precondition(self, action: GroundAction) -> list[Literal] | None:
        """The ground precondition as literals, or None when it is not a conjunction of
        literals (disjunctions, quantifiers)."""
        schema, binding = self._binding(action)
        return self._conjunction(schema.precondition, binding)

    @cached_property
    def goal(self) -> Condition:
        """The goal as a typed condition (as the planner reads it: implications and
        negations normalised; ``(either ...)`` type guards dropped)."""
        return _condition(self._fd_task.goal, self.either_predicates)

    @cached_property
    def goal_objects(self) -> frozenset[str]:
        """Objects the goal mentions by name."""
        return frozenset(arg for literal in self.goal.literals() for arg in literal.atom.args
                         if arg in self.objects)

    # -- rewritten tasks (in memory) ---------------------------------------------------
    def with_init(self, state: State, *, problem_file: Path | None = None) -> PlanningTask:
        """The same task from ``state``: a new task built in memory (no file is read or
        written), equal to reading back the problem :func:`~tampbt.task.write_problem`
        writes for ``state``. ``problem_file`` names where that problem's record is, for
        messages (default: this task's problem file)."""
        self.check_state(state)
        return self.rewritten(problem_expression(self, state), problem_file=problem_file)

    def domain_expression(self) -> SList:
        """A copy of the checked, normalised domain expression (to edit: forbids)."""
        assert self._checked_domain is not None, "a task made by load_task"
        return copy.deepcopy(self._checked_domain[1])

    def planner_expressions(self) -> tuple[SList, SList]:
        """Copies of the expressions the planners' texts are written from (domain,
        problem: ``(either ...)`` types compiled away)."""
        assert self._planner_exprs is not None, "a task made by load_task"
        return copy.deepcopy(self._planner_exprs)

    def rewritten(self, problem: SList, domain: SList | None = None, *,
                  problem_file: Path | None = None) -> PlanningTask:
        """A task of this one's files with ``problem`` (and ``domain``) as expressions held
        in memory: checked and built as :func:`load_task` does with files."""
        checked = reader.check(
            self.domain_expression() if domain is None else domain, problem,
            self.domain_file, problem_file or self.problem_file,
            domain=self._checked_domain if domain is None else None)
        return _build(checked, self.domain_file, problem_file or self.problem_file)

    def with_forbidden(self, everywhere: Sequence[GroundAction] = (),
                       in_states: Sequence[StateForbid] = (), *, positive: bool = False,
                       fluents: frozenset[Atom] | None = None) -> PlanningTask:
        """This task with ``everywhere`` forbidden in every state and each of
        ``in_states`` in its own state (:mod:`tampbt.task.forbid`), built in memory."""
        from tampbt.task import forbid  # it builds on this module

        if in_states:
            return forbid.forbid_in_states(self, everywhere, in_states, fluents)
        if everywhere:
            return forbid.forbid_actions(self, everywhere, positive=positive)
        return self

    def goal_literals(self) -> list[Literal] | None:
        """The goal as literals, or None when it is not a conjunction of literals."""
        return self._conjunction(self._fd_task.goal, {})

    def unconditional_effects(self, action: GroundAction) -> list[Literal] | None:
        """The ground effects as literals, or None when some effect is conditional or
        quantified."""
        pddl, _, _ = _fd()
        schema, binding = self._binding(action)
        out = []
        for effect in schema.effects:
            if effect.parameters or not isinstance(effect.condition, pddl.Truth):
                return None
            out.append(self.ground_literal(effect.literal, binding))
        return out

    def _conjunction(self, condition: Any, binding: Mapping[str, str]) -> list[Literal] | None:
        pddl, _, _ = _fd()
        if isinstance(condition, pddl.Truth):
            return []
        if isinstance(condition, pddl.Literal):
            literal = self.ground_literal(condition, binding)
            members = self.either_predicates.get(literal.atom.predicate)
            if members is not None and self.is_of_type(literal.atom.args[0], members):
                return []  # a type guard, true for a well-typed action
            return [literal]
        if isinstance(condition, pddl.Conjunction):
            literals: list[Literal] = []
            for part in condition.parts:
                inner = self._conjunction(part, binding)
                if inner is None:
                    return None
                literals += inner
            return literals
        return None

    def failed_precondition(self, state: State, action: GroundAction) -> str | None:
        """None when ``action`` is applicable in ``state``, else the first failing literal."""
        schema, binding = self._binding(action)
        return self._explain(schema.precondition, state, binding)

    def is_applicable(self, state: State, action: GroundAction) -> bool:
        """Whether every precondition of ``action`` holds in ``state``."""
        return self.failed_precondition(state, action) is None

    def effects(self, state: State, action: GroundAction) -> tuple[frozenset[Atom], frozenset[Atom]]:
        """``(add, delete)`` of ``action`` in ``state``; conditional effects evaluated in it."""
        schema, binding = self._binding(action)
        adds: set[Atom] = set()
        deletes: set[Atom] = set()
        for effect in schema.effects:
            domains = [self.objects_of_type(p.type_name) for p in effect.parameters]
            for values in itertools.product(*domains):
                inner = dict(binding)
                inner.update({p.name: v for p, v in zip(effect.parameters, values, strict=True)})
                if self._explain(effect.condition, state, inner) is not None:
                    continue
                literal = self.ground_literal(effect.literal, inner)
                (adds if literal.positive else deletes).add(literal.atom)
        return frozenset(adds), frozenset(deletes)

    def apply(self, state: State, action: GroundAction) -> State:
        """The successor state (add after delete). Does not check the precondition."""
        adds, deletes = self.effects(state, action)
        return state.with_changes(add=adds, delete=deletes)

    def goal_failure(self, state: State) -> str | None:
        """None when the goal holds in ``state``, else the first failing goal literal."""
        return self._explain(self._fd_task.goal, state, {})

    def goal_holds(self, state: State) -> bool:
        """Whether the goal holds in ``state``."""
        return self.goal_failure(state) is None

    @property
    def fd_goal(self) -> Any:
        """The goal as a Fast Downward condition (for regression in later stages)."""
        return self._fd_task.goal

    def fd_action(self, name: str) -> Any:
        """An action schema as a Fast Downward action (for regression in later stages)."""
        return self._schema(name)

    def check_state(self, state: State) -> None:
        """Raise InputError when a state mentions an unknown predicate/object or bad arity."""
        for atom in state.atoms:
            arity = self.predicates.get(atom.predicate)
            if arity is None:
                raise InputError(f"state atom {atom}: unknown predicate '{atom.predicate}'")
            if len(arity) != len(atom.args):
                raise InputError(f"state atom {atom}: '{atom.predicate}' takes {len(arity)} "
                                 f"argument(s)")
            for arg in atom.args:
                if arg not in self.objects:
                    raise InputError(f"state atom {atom}: unknown object '{arg}'")


def _either(type_name: str | tuple | list) -> tuple[str, ...]:
    if isinstance(type_name, tuple | list):
        return tuple(t for t in type_name if t != "either")
    if type_name.startswith("(either"):
        return tuple(type_name.strip("()").split()[1:])
    return (type_name,)


def _type_str(type_name: str | tuple | list) -> str:
    if isinstance(type_name, tuple | list):
        return "(either " + " ".join(_either(type_name)) + ")"
    return type_name


def _symbols(*texts: str) -> list[SExpr]:
    return [Symbol(text.lower(), text, 0, 0) for text in texts]


def atom_expression(atom: Atom) -> SList:
    """``atom`` as an s-expression."""
    return SList(_symbols(atom.predicate, *atom.args))


def problem_expression(task: PlanningTask, init: State) -> SList:
    """``task``'s problem with ``init`` as the initial state, as an s-expression: the
    objects grouped by type and the atoms sorted, as :func:`~tampbt.task.problem_text`
    writes them (so that the planners see the same problem either way)."""
    by_type: dict[str, list[str]] = {}
    for obj, type_name in sorted(task.objects.items()):
        if obj not in task.constants:
            by_type.setdefault(type_name, []).append(obj)
    objects: list[SExpr] = _symbols(":objects")
    for type_name in sorted(by_type):
        objects += _symbols(*by_type[type_name], "-", type_name)
    goal = task._goal_expr
    assert goal is not None, "a task made by load_task"
    return SList([
        *_symbols("define"), SList(_symbols("problem", task.problem_name)),
        SList(_symbols(":domain", task.domain_name)), SList(objects),
        SList([*_symbols(":init"), *(atom_expression(a) for a in sorted(init.atoms))]),
        SList([*_symbols(":goal"), copy.deepcopy(goal)])])


def load_task(domain_file: str | Path, problem_file: str | Path) -> PlanningTask:
    """Read, check and build a planning task; raises InputError naming file/line on bad input.

    Warnings (duplicate declarations merged, as FF did) are in ``task.warnings``.
    """
    domain_path, problem_path = Path(domain_file), Path(problem_file)
    return _build(reader.read(domain_path, problem_path), domain_path, problem_path)


def _build(checked: reader.ReadResult, domain_path: Path, problem_path: Path) -> PlanningTask:
    """The task of checked expressions: Fast Downward's model of them, and ours."""
    compiled = reader.compile_either(checked)
    pddl, parsing_functions, parse_error = _fd()
    try:
        fd_task = parsing_functions.parse_task(
            reader.nested(compiled.domain_expr), reader.nested(compiled.problem_expr)
        )
    except (parse_error.ParseError, SystemExit, ValueError, KeyError, IndexError) as error:
        # Our checks should catch everything first; this is the safety net.
        message = str(error).strip().splitlines()[-1] if str(error).strip() else repr(error)
        raise InputError(f"Fast Downward's parser refused the task: {message}",
                         file=problem_path) from error
    init = State(frozenset(
        Atom(atom.predicate, tuple(atom.args))
        for atom in fd_task.init
        if isinstance(atom, pddl.Atom) and atom.predicate != "="
        and atom.predicate not in compiled.either_predicates
    ))
    goal_section = next(
        item for item in checked.problem_expr.items
        if isinstance(item, SList) and item.head() == ":goal"
    )
    return PlanningTask(
        domain_file=domain_path,
        problem_file=problem_path,
        domain_name=checked.domain.name,
        problem_name=checked.problem_name,
        requirements=frozenset(checked.domain.requirements),
        types=dict(checked.domain.types),
        objects=dict(checked.objects),
        constants=frozenset(checked.domain.constants),
        predicates=dict(checked.domain.predicates),
        init=init,
        domain_text=to_text(checked.domain_expr) + "\n",
        problem_text=to_text(checked.problem_expr) + "\n",
        goal_text=to_text(goal_section.items[1]),
        warnings=tuple(checked.warnings),
        either_predicates=compiled.either_predicates,
        parameter_types=dict(checked.domain.actions),
        planner_domain=(to_text(compiled.domain_expr) + "\n"
                        if compiled.either_predicates else ""),
        planner_problem=(to_text(compiled.problem_expr) + "\n"
                         if compiled.either_predicates else ""),
        _fd_task=fd_task,
        _checked_domain=(checked.domain, checked.domain_expr),
        _goal_expr=goal_section.items[1],
        _planner_exprs=(compiled.domain_expr, compiled.problem_expr),
    )


def _condition(cond: Any, either: Mapping[str, tuple[str, ...]]) -> Condition:
    """A Fast Downward condition as a typed :class:`Condition`."""
    pddl, _, _ = _fd()
    if isinstance(cond, pddl.Truth):
        return Condition("true")
    if isinstance(cond, pddl.Falsity):
        return Condition("false")
    if isinstance(cond, pddl.Literal):
        if cond.predicate in either:  # a type guard of a quantified variable
            return Condition("true")
        return Condition("literal", literal=Literal(
            Atom(cond.predicate, tuple(cond.args)), not cond.negated))
    kind = {pddl.Conjunction: "and", pddl.Disjunction: "or",
            pddl.UniversalCondition: "forall", pddl.ExistentialCondition: "exists"}.get(
                type(cond))
    if kind is None:
        raise TypeError(f"unexpected condition {cond!r}")  # pragma: no cover
    parameters = tuple((p.name, _type_str(p.type_name))
                       for p in getattr(cond, "parameters", ()))
    parts = [part for part in cond.parts  # without the type guards
             if not (isinstance(part, pddl.Literal) and part.predicate in either)]
    return Condition(kind, tuple(_condition(part, either) for part in parts),
                     parameters=parameters)
