"""Node base classes, ports and the per-node execution protocol of BT.CPP.

Hot path design: ``execute_tick`` reads one flag (``_plain``: no pre/post conditions, no
pre-tick function; kept by the ``_pre``/``_post``/``_pre_tick`` setters) and takes the
slow path only when it is false; the sync-action and decorator variants repeat the base body
instead of calling it (a Python call is the largest cost of a leaf tick). The built-in
controls and decorators go further and run a child's execute_tick themselves when the
child allows it (``_inl``: plain, unobserved, a class with the standard execute_tick): one
Python call per node tick, the child's ``tick()``. A control keeps, per child, what to call
(``ControlNode._plan``), so that its loop looks nothing up on children of ever other
classes. Status checks compare by identity (no ``isinstance``) and call logger callbacks
only when some are attached (``_obs`` is an empty tuple otherwise; set through
``_set_observers``, which keeps ``_inl``). Ports resolve once into bindings that cache the
blackboard entry they point to; pre-condition scripts compile to bool functions that cache
the entry of their variable (``Script.bool_function``), and a node whose pre-conditions all
compare one variable with numbers decides from that variable's value alone
(``_one_variable_decision``).
"""

from __future__ import annotations

import time
import types
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from tampbt.bt import types as T
from tampbt.bt.blackboard import EMPTY, Blackboard, BlackboardError, Entry
from tampbt.bt.script import Environment, Script, ScriptError
from tampbt.bt.status import (
    FAILURE,
    IDLE,
    RUNNING,
    SKIPPED,
    SUCCESS,
    NodeKind,
    NodeStatus,
)
from tampbt.errors import ExecutionError

if TYPE_CHECKING:
    from tampbt.bt.factory import NodeManifest

INPUT = "input"
OUTPUT = "output"

_TAG_OF_TYPE = T._PY_TO_TAG  # exact Python type -> C++ tag (T.tag_of_value without a call)
INOUT = "inout"

NO_DEFAULT: Any = type("NoDefault", (), {"__repr__": lambda self: "NO_DEFAULT",
                                         "__slots__": ()})()

PRE_CONDITIONS = ("_failureIf", "_successIf", "_skipIf", "_while")
_PRE_STATUS = (FAILURE, SUCCESS, SKIPPED)  # what _failureIf, _successIf, _skipIf return
POST_CONDITIONS = ("_onHalted", "_onFailure", "_onSuccess", "_post")
RESERVED_ATTRIBUTES = frozenset((*PRE_CONDITIONS, *POST_CONDITIONS, "name", "ID", "_autoremap"))


class NodeExecutionError(ExecutionError):
    """An exception escaped a node's tick; names the node (BT.CPP ``NodeExecutionError``)."""

    def __init__(self, message: str, *, node_path: str = "", registration_id: str = "") -> None:
        super().__init__(message)
        self.node_path = node_path
        self.registration_id = registration_id


class LogicError(NodeExecutionError):
    """A node broke the execution protocol (returned IDLE, a sync action returned RUNNING)."""


class PortError(RuntimeError):
    """``get_input``/``set_output`` failed (missing key, empty entry, conversion)."""


@dataclass(frozen=True, slots=True)
class PortInfo:
    """A declared port: direction, Python type (``None`` = any), default, description."""

    name: str
    direction: str = INPUT
    type: type | None = None
    default: Any = NO_DEFAULT
    description: str = ""

    @property
    def has_default(self) -> bool:
        """Whether a default value was declared."""
        return self.default is not NO_DEFAULT

    @property
    def default_string(self) -> str:
        """The default as BT.CPP writes it (``""`` when there is none)."""
        return "" if self.default is NO_DEFAULT else T.default_to_string(self.default)

    @property
    def tag(self) -> str | None:
        """Type tag used for blackboard entries created from this port."""
        return T.tag_of_type(self.type)

    @property
    def type_name(self) -> str:
        """Type name written into the TreeNodesModel."""
        return T.type_name(self.type)


def input_port(name: str, type: type | None = None, default: Any = NO_DEFAULT,
               description: str = "") -> PortInfo:
    """Declare an input port (BT.CPP ``InputPort<T>(name, default, description)``)."""
    return PortInfo(name, INPUT, type, default, description)


def output_port(name: str, type: type | None = None, default: Any = NO_DEFAULT,
                description: str = "") -> PortInfo:
    """Declare an output port; a default must be a ``{key}`` string."""
    return PortInfo(name, OUTPUT, type, default, description)


def bidirectional_port(name: str, type: type | None = None, default: Any = NO_DEFAULT,
                       description: str = "") -> PortInfo:
    """Declare an input/output port."""
    return PortInfo(name, INOUT, type, default, description)


@dataclass(slots=True)
class NodeConfig:
    """Everything the builder hands a node: where it lives and how its ports are wired."""

    blackboard: Blackboard
    input_ports: dict[str, str] = field(default_factory=dict)
    output_ports: dict[str, str] = field(default_factory=dict)
    uid: int = 0
    path: str = ""
    manifest: NodeManifest | None = None
    enums: dict[str, int] = field(default_factory=dict)
    pre_conditions: dict[str, str] = field(default_factory=dict)
    post_conditions: dict[str, str] = field(default_factory=dict)
    other_attributes: dict[str, str] = field(default_factory=dict)


def is_blackboard_pointer(text: str) -> bool:
    """``"{key}"`` (surrounding spaces allowed, key non-empty)."""
    s = text.strip(" ")
    return len(s) >= 3 and s[0] == "{" and s[-1] == "}"


def strip_blackboard_pointer(text: str) -> str:
    """``"{key}"`` -> ``"key"``."""
    return text.strip(" ")[1:-1]


def remapped_key(port_name: str, raw: str) -> str | None:
    """The blackboard key a port value refers to, or ``None`` for a literal."""
    if raw in ("{=}", "="):
        return port_name
    if is_blackboard_pointer(raw):
        return strip_blackboard_pointer(raw)
    return None


class _Binding:
    """A resolved port: either a pre-converted literal or a blackboard key with a cached
    entry (valid while the blackboard family's structure version is unchanged)."""

    __slots__ = ("entry", "error", "key", "literal", "name", "py_type", "version")

    def __init__(self, name: str, py_type: type | None) -> None:
        self.name = name
        self.py_type = py_type
        self.key: str | None = None
        self.literal: Any = EMPTY
        self.error: str | None = None
        self.entry: Entry | None = None
        self.version = -1


#: Methods every node class gets its own copy of (see TreeNode.__init_subclass__).
_PER_CLASS_METHODS = ("execute_tick", "tick", "_after_tick", "get_input", "set_output")


def _own_copy(fn: types.FunctionType) -> types.FunctionType:
    """``fn`` with a code object of its own: the same function, with its own inline caches."""
    copy = types.FunctionType(fn.__code__.replace(), fn.__globals__, fn.__name__,
                              fn.__defaults__, fn.__closure__)
    copy.__kwdefaults__ = fn.__kwdefaults__
    copy.__qualname__ = fn.__qualname__
    copy.__doc__ = fn.__doc__
    copy.__module__ = fn.__module__
    copy.__annotations__ = fn.__annotations__
    copy.__dict__.update(fn.__dict__)
    return copy


def _number_tests(scripts: tuple[Script | None, ...] | None
                  ) -> tuple[str, tuple[tuple[int, Callable[[float], bool]], ...]] | None:
    """The variable and (index in PRE_CONDITIONS, comparison) of each pre-condition, when
    all compare the same variable with a number (Script.number_test)."""
    if scripts is None:
        return None
    tests = []
    names = set()
    for index, script in enumerate(scripts):
        if script is not None:
            found = script.number_test()
            if found is None:
                return None
            names.add(found[0])
            tests.append((index, found[1]))
    return (names.pop(), tuple(tests)) if len(names) == 1 else None


def _one_variable_decision(scripts: tuple[Script | None, ...] | None,
                           generic: Callable[[Environment], NodeStatus | None]
                           ) -> Callable[[Environment], NodeStatus | None] | None:
    """When every pre-condition compares one and the same variable with a number
    (``_successIf="plan_step > 1" _while="plan_step <= 2"``): their decision as a function
    of that variable's value, remembered with the value it was computed for (numbers are
    immutable: the same object, the same decision), so that a tick whose variable did not
    change evaluates nothing. ``generic`` (TreeNode._pre_status) decides for any other
    value: an enum of that name, a missing entry, a string, a bool. None when the
    pre-conditions are not of that kind."""
    found = _number_tests(scripts)
    if found is None:
        return None
    name, specs = found
    cached_bb: Blackboard | None = None
    cached_version = -1
    cached_entry: Entry | None = None
    last_value: Any = EMPTY  # never a number
    last_decision: NodeStatus | None = None

    def decide(env: Environment) -> NodeStatus | None:
        nonlocal cached_bb, cached_version, cached_entry, last_value, last_decision
        bb = env.vars
        if cached_bb is bb and cached_version == bb.version[0]:
            value = cached_entry.value  # type: ignore[union-attr]
        else:
            entry = bb.get_entry(name)
            if entry is None:
                return generic(env)  # the error, with its message
            cached_bb, cached_version, cached_entry = bb, bb.version[0], entry
            value = entry.value
        enums = env.enums
        if enums and name in enums:
            return generic(env)
        if value is last_value:
            return last_decision
        kind = type(value)
        if kind is not int and kind is not float:
            return generic(env)
        number = float(value)
        decision = None
        for index, holds in specs:  # as in _pre_status
            if holds(number):
                if index != 3:
                    decision = _PRE_STATUS[index]
                    break
            elif index == 3:
                decision = SKIPPED
                break
        last_value, last_decision = value, decision
        return decision

    return decide



class TreeNode:
    """Base of every node. Subclasses implement :meth:`tick` (and :meth:`halt` if they keep
    state). Class attribute ``ports`` declares the ports (see :func:`input_port`)."""

    KIND: ClassVar[NodeKind] = NodeKind.ACTION
    ports: ClassVar[Sequence[PortInfo]] = ()

    __slots__ = ("__dict__", "_bindings", "_env_c", "_inl", "_obs", "_out_bindings", "_plain",
                 "_post_s", "_pre_d", "_pre_s", "_pre_t", "_pre_tick_s", "_wake", "blackboard",
                 "config", "name", "parent", "registration_id", "status")

    #: Whether the class's ``execute_tick`` is the standard one (see ``_inl``); computed for
    #: every subclass by ``__init_subclass__``.
    _INLINE: ClassVar[bool] = True
    #: A decorator whose ``tick`` itself resets a child that completed, so that
    #: DecoratorNode.execute_tick's reset afterwards is a no-op (a subclass that redefines
    #: ``tick`` loses the promise unless it makes it again).
    _RESETS_CHILD: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        # CPython (3.11+) specialises attribute and method look-ups in place, for one type
        # per site: in an execute_tick shared by every class (self.tick(), self.status, ...)
        # each node of another class than the last misses and the site de-optimises, which
        # made a tree of mixed leaves ~40% slower per node than one of a single class.
        # Each class that inherits these methods gets a copy with its own caches.
        super().__init_subclass__(**kwargs)
        for name in _PER_CLASS_METHODS:
            if name not in cls.__dict__:
                fn = getattr(cls, name, None)
                if isinstance(fn, types.FunctionType):
                    setattr(cls, name, _own_copy(fn))
        if "tick" in cls.__dict__ and "_RESETS_CHILD" not in cls.__dict__:
            cls._RESETS_CHILD = False
        # A parent may run the node's execute_tick itself (``_inl``) only when the class
        # keeps one of the standard bodies: not when it overrides execute_tick.
        kind = getattr(cls.execute_tick, "_standard", None)
        cls._INLINE = kind == "leaf" or (kind == "decorator" and cls._RESETS_CHILD)

    def __init__(self, name: str, config: NodeConfig) -> None:
        self.name = name
        self.config = config
        self.blackboard = config.blackboard
        self.status: NodeStatus = IDLE
        self.registration_id = type(self).__name__
        self.parent: TreeNode | None = None
        self._obs: tuple[Callable[[float, TreeNode, NodeStatus, NodeStatus], None], ...] = ()
        self._pre_s: tuple[Script | None, ...] | None = None
        # (index in PRE_CONDITIONS, bool function) of each pre-condition script, and the
        # function that gives their decision (_pre_status, or quicker): set with _pre
        self._pre_t: tuple[tuple[int, Callable[[Environment], bool]], ...] = ()
        self._pre_d: Callable[[Environment], NodeStatus | None] = self._pre_status
        self._post_s: tuple[Script | None, ...] | None = None
        self._pre_tick_s: Callable[[TreeNode], NodeStatus | None] | None = None
        self._plain = True
        # True while a parent may run this node's execute_tick inline: ``st = tick()``, then
        # for SUCCESS/FAILURE ``status = st``, for anything else ``_after_tick(st)``; one
        # Python call per node tick instead of two (a call is the largest part of a node's
        # tick). Kept by _update_plain: plain nodes without observers, of a class with the
        # standard execute_tick.
        self._inl = type(self)._INLINE
        self._wake: Any = None
        self._bindings: dict[str, _Binding] = {}  # input ports
        self._out_bindings: dict[str, _Binding] = {}  # output ports
        self._env_c: Environment | None = None

    # Pre/post condition scripts (index order of PRE_CONDITIONS / POST_CONDITIONS) and the
    # pre-tick function; setting any of them keeps ``_plain`` right for the fast path.
    @property
    def _pre(self) -> tuple[Script | None, ...] | None:
        return self._pre_s

    @_pre.setter
    def _pre(self, scripts: tuple[Script | None, ...] | None) -> None:
        self._pre_s = scripts
        self._pre_t = () if scripts is None else tuple(
            (index, script.bool_function()) for index, script in enumerate(scripts)
            if script is not None)
        self._pre_d = _one_variable_decision(scripts, self._pre_status) or self._pre_status
        self._update_plain()

    @property
    def _post(self) -> tuple[Script | None, ...] | None:
        return self._post_s

    @_post.setter
    def _post(self, scripts: tuple[Script | None, ...] | None) -> None:
        self._post_s = scripts
        self._update_plain()

    @property
    def _pre_tick(self) -> Callable[[TreeNode], NodeStatus | None] | None:
        return self._pre_tick_s

    @_pre_tick.setter
    def _pre_tick(self, callback: Callable[[TreeNode], NodeStatus | None] | None) -> None:
        self._pre_tick_s = callback
        self._update_plain()

    def _update_plain(self) -> None:
        self._plain = self._pre_s is None and self._post_s is None and self._pre_tick_s is None
        self._inl = self._plain and not self._obs and type(self)._INLINE
        parent = self.parent
        if parent is not None:
            parent._child_changed()

    def _child_changed(self) -> None:
        """A child's ``_inl`` may have changed (see ControlNode._plan)."""

    def _set_observers(self, callbacks: tuple[Callable[[float, TreeNode, NodeStatus,
                                                         NodeStatus], None], ...]) -> None:
        """Replace the status-change callbacks (keeps ``_inl``: observed nodes tick through
        execute_tick, whose bookkeeping notifies them)."""
        self._obs = callbacks
        self._update_plain()

    # -- identity ----------------------------------------------------------------------
    @property
    def uid(self) -> int:
        """Creation-order id, 1-based (BT.CPP ``UID()``)."""
        return self.config.uid

    @property
    def path(self) -> str:
        """Full path, e.g. ``outer/inner/deep`` or ``Sequence::3``."""
        return self.config.path

    @property
    def kind(self) -> NodeKind:
        """Action, Condition, Control, Decorator or SubTree."""
        return self.KIND

    def children_nodes(self) -> Sequence[TreeNode]:
        """Direct children (empty for leaves)."""
        return ()

    @classmethod
    def provided_ports(cls) -> Sequence[PortInfo]:
        """The declared ports (BT.CPP ``providedPorts()``)."""
        return cls.ports

    # -- execution ---------------------------------------------------------------------
    def tick(self) -> NodeStatus:
        """One step of the node's own logic. Override."""
        raise NotImplementedError(f"{type(self).__name__}.tick")

    def halt(self) -> None:
        """Interrupt a RUNNING node and return to IDLE. Leaves just reset."""
        self.reset_status()

    def execute_tick(self) -> NodeStatus:
        """Tick with pre/post conditions and status bookkeeping (BT.CPP ``executeTick``)."""
        if not self._plain:
            return self._execute_tick_slow()
        try:
            st = self.tick()
        except NodeExecutionError:
            raise
        except Exception as error:
            raise self._wrap(error) from error
        if st is SUCCESS or st is FAILURE or st is RUNNING:
            prev = self.status
            if st is not prev:
                self.status = st
                if self._obs:
                    self._notify(prev, st)
            return st
        return self._store_status(st)

    execute_tick._standard = "leaf"  # type: ignore[attr-defined]

    def _after_tick(self, st: NodeStatus) -> NodeStatus:
        """What execute_tick's fast path does after ``tick()`` returned ``st``, for a parent
        that ran the tick inline (``_inl``) and got something else than SUCCESS/FAILURE."""
        return self._store_status(st)

    def _store_status(self, st: NodeStatus) -> NodeStatus:
        """Status bookkeeping after a tick, any value: SKIPPED leaves the status as it is;
        IDLE or a non-status is an error unless it equals the current status."""
        if st is not SKIPPED:
            prev = self.status
            if st is not prev:
                # identity tests: IDLE and non-statuses are errors
                if st is not SUCCESS and st is not FAILURE and st is not RUNNING:
                    self._bad_status(st)
                self.status = st
                if self._obs:
                    self._notify(prev, st)
        return st

    def _wrap(self, error: Exception) -> NodeExecutionError:
        return NodeExecutionError(f"{type(error).__name__}: {error}", node_path=self.path,
                                  registration_id=self.registration_id)

    def _execute_tick_slow(self) -> NodeStatus:
        checked = self._check_pre() if self._pre_s is not None else None
        st: NodeStatus
        if checked is not None:
            st = checked
        else:
            substituted = False
            pre_tick = self._pre_tick_s
            if pre_tick is not None and self.status is not SUCCESS and self.status is not FAILURE:
                override = pre_tick(self)
                if override is SUCCESS or override is FAILURE:
                    st, substituted = override, True
            if not substituted:
                try:
                    st = self.tick()
                except NodeExecutionError:
                    raise
                except Exception as error:
                    raise self._wrap(error) from error
        if self._post_s is not None and (st is SUCCESS or st is FAILURE):
            self._run_post(st)
        return self._store_status(st)

    def _bad_status(self, st: object) -> None:
        raise LogicError(f"Node [{self.name}] returned {st!r}: tick() must return RUNNING, "
                         "SUCCESS, FAILURE or SKIPPED", node_path=self.path,
                         registration_id=self.registration_id)

    def _env(self) -> Environment:
        # one Environment per node, not one per script run (pre/post conditions run on
        # every tick); rebuilt if the node's blackboard was replaced
        env = self._env_c
        if env is None or env.vars is not self.blackboard or env.enums is not self.config.enums:
            env = self._env_c = Environment(self.blackboard, self.config.enums)
        return env

    def _inline_tick(self) -> Callable[[], NodeStatus] | None:
        """What a parent calls instead of execute_tick (then storing a SUCCESS/FAILURE
        itself, ``_after_tick`` for anything else), or None: ``tick`` for an ``_inl``
        node, :meth:`_checked_tick` for one whose only extra is pre-conditions."""
        if self._inl:
            return self.tick
        if (type(self)._INLINE and self._pre_s is not None and self._post_s is None
                and self._pre_tick_s is None and not self._obs):
            return self._checked_tick
        return None

    def _checked_tick(self) -> NodeStatus:
        """execute_tick up to its status bookkeeping, for a node with pre-conditions and
        nothing else: they decide the status, else ``tick()`` does (_check_pre's work,
        one call fewer)."""
        status = self.status
        if status is IDLE or status is SKIPPED:
            env = self._env_c  # _env() inlined
            if env is None or env.vars is not self.blackboard or \
                    env.enums is not self.config.enums:
                env = self._env()
            st = self._pre_d(env)
            if st is not None:
                return self._pre_decided(st)
        elif status is RUNNING and self._while_fails():
            return self._pre_decided(SKIPPED)
        return self.tick()

    def _pre_decided(self, st: NodeStatus) -> NodeStatus:
        # a pre-condition decided the status of a _checked_tick, without a tick()
        if self._RESETS_CHILD:  # a decorator: DecoratorNode.execute_tick's reset
            self._reset_done_child()  # type: ignore[attr-defined]
        return st

    def _check_pre(self) -> NodeStatus | None:
        """The status the pre-conditions decide (BT.CPP ``checkPreConditions``), or None
        when the node is to be ticked."""
        status = self.status
        if status is IDLE or status is SKIPPED:
            return self._pre_d(self._env())
        if status is RUNNING and self._while_fails():
            return SKIPPED
        return None

    def _pre_status(self, env: Environment) -> NodeStatus | None:
        # IDLE (or SKIPPED): _failureIf, _successIf, _skipIf give their status when true,
        # _while SKIPPED when false
        try:
            for index, test in self._pre_t:
                if test(env):
                    if index != 3:
                        return _PRE_STATUS[index]
                elif index == 3:
                    return SKIPPED
        except (ScriptError, BlackboardError) as error:
            raise NodeExecutionError(str(error), node_path=self.path,
                                     registration_id=self.registration_id) from error
        return None

    def _while_fails(self) -> bool:
        """RUNNING: only _while counts; when false the node is halted (then SKIPPED)."""
        tests = self._pre_t
        if not tests or tests[-1][0] != 3:
            return False
        try:
            holds = tests[-1][1](self._env())
        except (ScriptError, BlackboardError) as error:
            raise NodeExecutionError(str(error), node_path=self.path,
                                     registration_id=self.registration_id) from error
        if holds:
            return False
        self.halt_node()
        return True

    def _script_bool(self, script: Script, env: Environment) -> bool:
        try:
            return script.evaluate_bool(env)
        except (ScriptError, BlackboardError) as error:
            raise NodeExecutionError(str(error), node_path=self.path,
                                     registration_id=self.registration_id) from error

    def _run_script(self, script: Script) -> None:
        try:
            script(self._env())
        except (ScriptError, BlackboardError) as error:
            raise NodeExecutionError(str(error), node_path=self.path,
                                     registration_id=self.registration_id) from error

    def _run_post(self, status: NodeStatus) -> None:
        post = self._post_s
        assert post is not None
        # order: _onHalted, _onFailure, _onSuccess, _post
        script = post[2] if status is SUCCESS else post[1]
        if script is not None:
            self._run_script(script)
        if post[3] is not None:
            self._run_script(post[3])

    def halt_node(self) -> None:
        """Halt, then run the ``_onHalted`` script (BT.CPP ``haltNode``)."""
        self.halt()
        post = self._post_s
        if post is not None and post[0] is not None:
            self._run_script(post[0])

    def set_status(self, status: NodeStatus) -> None:
        """Set a non-IDLE status, notifying loggers on change (BT.CPP ``setStatus``)."""
        if status is IDLE:
            raise LogicError(f"Node [{self.name}]: you are not allowed to set manually the "
                             "status to IDLE. Use reset_status() instead.",
                             node_path=self.path, registration_id=self.registration_id)
        prev = self.status
        if prev is not status:
            self.status = status
            if self._obs:
                self._notify(prev, status)

    def reset_status(self) -> None:
        """Back to IDLE, notifying loggers if the status changed."""
        prev = self.status
        if prev is not IDLE:
            self.status = IDLE
            if self._obs:
                self._notify(prev, IDLE)

    def _notify(self, prev: NodeStatus, status: NodeStatus) -> None:
        now = time.time()
        for callback in self._obs:
            callback(now, self, prev, status)

    # -- observers and hooks -------------------------------------------------------------
    def subscribe(self, callback: Callable[[float, TreeNode, NodeStatus, NodeStatus], None]
                  ) -> Callable[[], None]:
        """Call ``callback(timestamp, node, prev, status)`` on every status change.

        Returns a function that unsubscribes.
        """
        self._set_observers((*self._obs, callback))

        def unsubscribe() -> None:
            self._set_observers(tuple(cb for cb in self._obs if cb is not callback))

        return unsubscribe

    def set_pre_tick_function(self, callback: Callable[[TreeNode], NodeStatus | None] | None
                              ) -> None:
        """Run ``callback(node)`` before each tick; a SUCCESS/FAILURE it returns replaces
        the tick (BT.CPP ``setPreTickFunction``). ``None`` removes it."""
        self._pre_tick = callback  # the property keeps _plain

    def emit_wake_up_signal(self) -> None:
        """Ask the tree to tick again at once (``tick_once`` re-runs the root)."""
        wake = self._wake
        if wake is not None:
            wake.emit()

    def requires_wake_up(self) -> bool:
        """Whether the node belongs to a tree with a wake-up signal."""
        return self._wake is not None

    # -- ports -----------------------------------------------------------------------------
    def _binding(self, name: str, direction: str) -> _Binding:
        manifest = self.config.manifest
        port = manifest.ports.get(name) if manifest is not None else None
        binding = _Binding(name, port.type if port is not None else None)
        ports = self.config.input_ports if direction == INPUT else self.config.output_ports
        raw = ports.get(name)
        if raw is None:
            if direction == INPUT and port is not None and port.has_default and not isinstance(
                    port.default, str):
                binding.literal = port.default
                return binding
            where = "the manifest doesn't contain" if port is None else \
                "nor the manifest or the XML contain"
            binding.error = f"{direction} port of node '{self.path}' failed because {where} " \
                            f"the key: [{name}]"
            return binding
        key = remapped_key(name, raw)
        if key is None:
            if direction == OUTPUT:
                binding.error = "setOutput requires a blackboard pointer. Use {}"
                return binding
            try:
                binding.literal = T.convert_from_string(raw, binding.py_type)
            except T.ConversionError as error:
                binding.error = f"getInput(): {error}"
            return binding
        binding.key = key
        return binding

    def _entry(self, binding: _Binding) -> Entry | None:
        bb = self.blackboard
        version = bb.version[0]
        if binding.version != version:
            binding.entry = bb.get_entry(binding.key)  # type: ignore[arg-type]
            binding.version = version
        return binding.entry

    def get_input(self, name: str, default: Any = NO_DEFAULT) -> Any:
        """The value of an input port, converted to its declared type.

        Literal XML values are parsed once; ``{key}`` values are read from the blackboard.
        Raises :class:`PortError` on failure unless ``default`` is given.
        """
        try:  # a subscript is cheaper than .get(); the miss happens once per port
            binding = self._bindings[name]
        except KeyError:
            binding = self._bindings[name] = self._binding(name, INPUT)
        if binding.key is None:
            if binding.error is None:
                return binding.literal
            if default is not NO_DEFAULT:
                return default
            raise PortError(binding.error)
        # _entry() inlined: the cached entry while the blackboard family's structure holds
        entry = binding.entry if binding.version == self.blackboard.version[0] else \
            self._entry(binding)
        if entry is None or entry.value is EMPTY:
            if default is not NO_DEFAULT:
                return default
            raise PortError(f"getInput() failed because it was unable to find the key "
                            f"[{name}] remapped to [{binding.key}]")
        value = entry.value
        py_type = binding.py_type
        if py_type is None or type(value) is py_type:
            return value
        try:
            return T.convert_value(value, py_type)
        except T.ConversionError as error:
            if default is not NO_DEFAULT:
                return default
            raise PortError(str(error)) from None

    def set_output(self, name: str, value: Any) -> bool:
        """Write ``value`` to the blackboard entry an output port points to.

        Returns False (as BT.CPP's ``setOutput`` returns an error) when the port is not
        connected to a ``{key}`` in the XML; raises :class:`PortError` when the entry has
        an incompatible type.
        """
        try:
            binding = self._out_bindings[name]
        except KeyError:
            binding = self._out_bindings[name] = self._binding(name, OUTPUT)
        if binding.key is None:
            return False
        # The common write, a value of the entry's own type into a typed entry that holds
        # one, straight into the cached entry: what Blackboard.set would do, minus the
        # key's resolution and the type checks it would pass anyway.
        entry = binding.entry if binding.version == self.blackboard.version[0] else \
            self._entry(binding)
        if entry is not None:
            tag = _TAG_OF_TYPE.get(type(value))
            if tag is not None and entry.tag == tag and entry.info == tag:
                entry.value = value
                entry.sequence_id += 1
                return True
        try:
            self.blackboard.set(binding.key, value)
        except BlackboardError as error:
            raise PortError(str(error)) from None
        return True

    def has_port(self, name: str) -> bool:
        """Whether the XML (or a default) gives the port a value."""
        return name in self.config.input_ports or name in self.config.output_ports

    def get_raw_port_value(self, name: str) -> str:
        """The port's text as written in the XML."""
        if name in self.config.input_ports:
            return self.config.input_ports[name]
        return self.config.output_ports[name]

    def __repr__(self) -> str:
        return f"<{self.registration_id} {self.path!r} {self.status.name}>"


class SyncActionNode(TreeNode):
    """An action that completes in one tick (must not return RUNNING)."""

    KIND = NodeKind.ACTION
    __slots__ = ()

    def execute_tick(self) -> NodeStatus:
        """As :meth:`TreeNode.execute_tick`, rejecting RUNNING."""
        # the base body repeated, not called: most leaves of a tree are sync actions
        if not self._plain:
            st = self._execute_tick_slow()
        else:
            try:
                st = self.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise self._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                prev = self.status
                if st is not prev:
                    self.status = st
                    if self._obs:
                        self._notify(prev, st)
                return st
            self._store_status(st)  # a RUNNING is stored (and logged) before the error
        if st is RUNNING:
            raise LogicError("SyncActionNode MUST never return RUNNING", node_path=self.path,
                             registration_id=self.registration_id)
        return st

    execute_tick._standard = "leaf"  # type: ignore[attr-defined]

    def _after_tick(self, st: NodeStatus) -> NodeStatus:
        """As :meth:`TreeNode._after_tick`, rejecting RUNNING."""
        self._store_status(st)  # a RUNNING is stored (and logged) before the error
        if st is RUNNING:
            raise LogicError("SyncActionNode MUST never return RUNNING", node_path=self.path,
                             registration_id=self.registration_id)
        return st


class ConditionNode(TreeNode):
    """A leaf that checks something and returns SUCCESS or FAILURE."""

    KIND = NodeKind.CONDITION
    __slots__ = ()


class StatefulActionNode(TreeNode):
    """An asynchronous action: :meth:`on_start` when IDLE, :meth:`on_running` while RUNNING,
    :meth:`on_halted` when interrupted. Ticked in a stale SUCCESS/FAILURE it returns that
    status without calling anything (as BT.CPP)."""

    KIND = NodeKind.ACTION
    __slots__ = ("halt_requested",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.halt_requested = False

    def on_start(self) -> NodeStatus:
        """Called on the first tick. Override."""
        raise NotImplementedError

    def on_running(self) -> NodeStatus:
        """Called on later ticks while RUNNING. Override."""
        raise NotImplementedError

    def on_halted(self) -> None:
        """Called when halted while RUNNING. Override if needed."""

    def tick(self) -> NodeStatus:
        """Dispatch to on_start / on_running by status."""
        prev = self.status
        if prev is IDLE:
            self.halt_requested = False
            st = self.on_start()
        elif prev is RUNNING:
            st = self.on_running()
        else:
            return prev
        if st is IDLE:
            raise LogicError("StatefulActionNode callbacks must not return IDLE",
                             node_path=self.path, registration_id=self.registration_id)
        return st

    def halt(self) -> None:
        """on_halted() if RUNNING, then IDLE."""
        self.halt_requested = True
        if self.status is RUNNING:
            self.on_halted()
        self.reset_status()


#: One entry of ControlNode._plan: a child, its bound ``tick`` (None: not inline) and its
#: index (the loops need no enumerate()).
PlanEntry = tuple[TreeNode, Callable[[], NodeStatus] | None, int]


class ControlNode(TreeNode):
    """A node with one or more children (add them with :meth:`add_child`)."""

    KIND = NodeKind.CONTROL
    __slots__ = ("_plan", "children")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.children: list[TreeNode] = []
        # What the built-in controls' loops iterate: per child, the child and what to call
        # instead of its execute_tick (TreeNode._inline_tick: None to call that). The
        # loops then look up nothing on the children, which are of ever other classes (a
        # look-up on a class other than the last one at that place costs ~10 ns more:
        # CPython's caches hold one type). Built on first use, dropped when the children
        # change (add_child) or what one allows does (_update_plain); a bound tick is the
        # class's (or instance's) tick at that time.
        self._plan: list[PlanEntry] | None = None

    def add_child(self, child: TreeNode) -> None:
        """Append a child."""
        self.children.append(child)
        child.parent = self
        self._plan = None

    def _child_changed(self) -> None:
        self._plan = None

    def _make_plan(self) -> list[PlanEntry]:
        """Build ``_plan`` (see ``__init__``)."""
        plan = [(child, child._inline_tick(), index) for index, child in enumerate(self.children)]
        self._plan = plan
        # Groot2's server thread may change a child's hooks while this runs: then drop the
        # plan (checked after it is stored, so that no change goes unseen)
        if any(tick != child._inline_tick() for child, tick, _ in plan):
            self._plan = None
        return plan

    def children_nodes(self) -> Sequence[TreeNode]:
        """The children, in order."""
        return self.children

    def halt(self) -> None:
        """Halt the children, then reset."""
        self.reset_children()
        self.reset_status()

    def reset_children(self) -> None:
        """Halt every RUNNING child and set all children IDLE, in order."""
        for child in self.children:
            status = child.status
            if status is not IDLE:  # one test for a child never ticked
                if status is RUNNING:
                    child.halt_node()
                    status = child.status
                    if status is IDLE:
                        continue
                child.status = IDLE
                if child._obs:
                    child._notify(status, IDLE)

    def halt_child(self, index: int) -> None:
        """Halt child ``index`` if RUNNING and reset it."""
        child = self.children[index]
        prev = child.status
        if prev is RUNNING:
            child.halt_node()
            prev = child.status
        if prev is not IDLE:  # reset_status() inlined (as DecoratorNode.reset_child)
            child.status = IDLE
            if child._obs:
                child._notify(prev, IDLE)

    def halt_children(self, first: int = 0) -> None:
        """:meth:`halt_child` for every child from ``first``."""
        for index in range(first, len(self.children)):
            self.halt_child(index)

    def _idle_child(self) -> LogicError:
        return LogicError(f"[{self.name}]: A children should not return IDLE",
                          node_path=self.path, registration_id=self.registration_id)


class DecoratorNode(TreeNode):
    """A node with exactly one child."""

    KIND = NodeKind.DECORATOR
    __slots__ = ("child",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.child: TreeNode | None = None

    def set_child(self, child: TreeNode) -> None:
        """Attach the child (only once)."""
        if self.child is not None:
            raise LogicError(f"Decorator [{self.name}] has already a child assigned")
        self.child = child
        child.parent = self

    def children_nodes(self) -> Sequence[TreeNode]:
        """The child as a one-element sequence."""
        return () if self.child is None else (self.child,)

    def halt(self) -> None:
        """Halt the child, then reset."""
        self.reset_child()
        self.reset_status()

    def reset_child(self) -> None:
        """Halt the child if RUNNING and set it IDLE."""
        child = self.child
        if child is None:
            return
        prev = child.status
        if prev is RUNNING:
            child.halt_node()
            prev = child.status
        if prev is not IDLE:  # reset_status() inlined: one call per reset, not two
            child.status = IDLE
            if child._obs:
                child._notify(prev, IDLE)

    halt_child = reset_child

    def _reset_done_child(self) -> None:
        """What execute_tick does after ``tick()``: a child left SUCCESS/FAILURE goes IDLE.
        A decorator with ``_RESETS_CHILD`` calls it where its tick may leave it so."""
        child = self.child
        if child is not None:
            cs = child.status
            if cs is SUCCESS or cs is FAILURE:
                child.reset_status()

    def _pass_skipped(self) -> NodeStatus:
        """A child's SKIPPED, passed through by a decorator with ``_RESETS_CHILD``."""
        self._reset_done_child()
        return SKIPPED

    def execute_tick(self) -> NodeStatus:
        """As :meth:`TreeNode.execute_tick`, then reset a child left SUCCESS/FAILURE."""
        # the base body repeated, not called (as SyncActionNode.execute_tick)
        if not self._plain:
            st = self._execute_tick_slow()
        else:
            try:
                st = self.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise self._wrap(error) from error
            if st is SUCCESS or st is FAILURE or st is RUNNING:
                prev = self.status
                if st is not prev:
                    self.status = st
                    if self._obs:
                        self._notify(prev, st)
            else:
                self._store_status(st)
        child = self.child
        if child is not None:
            cs = child.status
            if cs is SUCCESS or cs is FAILURE:
                child.reset_status()
        return st

    # inlined by parents only for classes with _RESETS_CHILD (the reset above is a no-op)
    execute_tick._standard = "decorator"  # type: ignore[attr-defined]


class SimpleConditionNode(ConditionNode):
    """Wraps a callable ``fn(node) -> NodeStatus | bool`` as a condition."""

    __slots__ = ("_fn",)

    def __init__(self, name: str, config: NodeConfig, fn: Callable[[TreeNode], Any]) -> None:
        super().__init__(name, config)
        self._fn = fn

    def tick(self) -> NodeStatus:
        """Call the function; a bool maps to SUCCESS/FAILURE."""
        result = self._fn(self)  # _call_simple inlined: one call per tick, not two
        if result is True:
            return SUCCESS
        if result is False:
            return FAILURE
        return result


class SimpleActionNode(SyncActionNode):
    """Wraps a callable ``fn(node) -> NodeStatus | bool`` as a synchronous action."""

    __slots__ = ("_fn",)

    def __init__(self, name: str, config: NodeConfig, fn: Callable[[TreeNode], Any]) -> None:
        super().__init__(name, config)
        self._fn = fn

    def tick(self) -> NodeStatus:
        """Call the function; a bool maps to SUCCESS/FAILURE. As BT.CPP's
        ``SimpleActionNode::tick``, an IDLE node becomes RUNNING before the call, so its
        loggers see IDLE -> RUNNING -> SUCCESS/FAILURE."""
        status = self.status
        if status is IDLE:  # set_status(RUNNING) inlined
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        result = self._fn(self)  # _call_simple inlined (as SimpleConditionNode)
        if result is True:
            return SUCCESS
        if result is False:
            return FAILURE
        return result


def iter_tree(root: TreeNode) -> Iterable[TreeNode]:
    """Every node below ``root`` (included), DFS pre-order; SubTree contents included."""
    stack = [root]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(node.children_nodes()))
