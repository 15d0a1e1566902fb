"""Built-in leaves: AlwaysSuccess/Failure, Script, ScriptCondition, SetBlackboard,
UnsetBlackboard, Sleep, WasEntryUpdated."""

from __future__ import annotations

import threading

from tampbt.bt import types as T
from tampbt.bt.blackboard import EMPTY, BlackboardError
from tampbt.bt.decorators import ENTRY_PORT, entry_key
from tampbt.bt.node import (
    ConditionNode,
    LogicError,
    NodeConfig,
    NodeExecutionError,
    StatefulActionNode,
    SyncActionNode,
    bidirectional_port,
    input_port,
    is_blackboard_pointer,
    strip_blackboard_pointer,
)
from tampbt.bt.script import Script, ScriptError
from tampbt.bt.status import FAILURE, RUNNING, SUCCESS, NodeStatus


class AlwaysSuccess(SyncActionNode):
    """Returns SUCCESS."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """SUCCESS."""
        return SUCCESS


class AlwaysFailure(SyncActionNode):
    """Returns FAILURE."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """FAILURE."""
        return FAILURE


def _load_script(node: ScriptAction | ScriptCondition) -> Script:
    """Parse the ``code`` port; re-parse only when the code changed (it may come from the
    blackboard). Called at creation too, so an invalid script fails tree creation."""
    source = node.get_input("code")
    script = node._script
    if script is None or script.source != source:
        try:
            script = Script(source)
        except ScriptError as error:
            raise LogicError(str(error), node_path=node.path,
                             registration_id=node.registration_id) from None
        node._script = script
    return script


class ScriptAction(SyncActionNode):
    """Runs the ``code`` script; always SUCCESS (registered as ``Script``)."""

    ports = (input_port("code", str, description="Piece of code that can be parsed"),)
    __slots__ = ("_script",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._script: Script | None = None
        _load_script(self)

    def tick(self) -> NodeStatus:
        """Run the script."""
        self._run_script(_load_script(self))
        return SUCCESS


class ScriptCondition(ConditionNode):
    """SUCCESS if the ``code`` script evaluates to true, FAILURE otherwise."""

    ports = (input_port("code", description="Piece of code that can be parsed. Must return "
                        "false or true"),)
    __slots__ = ("_script",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._script: Script | None = None
        _load_script(self)

    def tick(self) -> NodeStatus:
        """Evaluate the script."""
        script = _load_script(self)
        return SUCCESS if self._script_bool(script, self._env()) else FAILURE


class SetBlackboard(SyncActionNode):
    """Store ``value`` (a literal string, or a copy of ``{key}``) into ``output_key``."""

    ports = (input_port("value", description="Value to be written into the output_key"),
             bidirectional_port("output_key", description="Name of the blackboard entry where "
                                "the value should be written"))
    __slots__ = ()

    def tick(self) -> NodeStatus:
        """Copy or store."""
        output_key = self.get_input("output_key")
        raw = self.config.input_ports.get("value")
        if raw is None:
            raise NodeExecutionError("missing port [value]", node_path=self.path)
        bb = self.blackboard
        dst = bb.get_entry(output_key)
        if is_blackboard_pointer(raw):
            src = bb.get_entry(strip_blackboard_pointer(raw))
            if src is None:
                raise NodeExecutionError("Can't find the port referred by [value]",
                                         node_path=self.path)
            if dst is None:
                dst = bb.create_entry(output_key, src.info)
            value, tag = src.value, src.tag
        else:
            value, tag = raw, T.STRING
        if value is EMPTY:
            return FAILURE
        if dst is not None and dst.info is not None and dst.info != T.STRING and isinstance(
                value, str):
            py_type = T.python_type_of_tag(dst.info)
            if py_type is not None:
                try:
                    value, tag = T.convert_from_string(value, py_type), dst.info
                except T.ConversionError as error:
                    raise LogicError(f"Can't convert string [{value}] to type [{dst.info}]: "
                                     f"{error}", node_path=self.path) from None
        try:
            bb.set(output_key, value, tag, any_typed=True)
        except BlackboardError as error:
            raise NodeExecutionError(str(error), node_path=self.path) from None
        return SUCCESS


class UnsetBlackboard(SyncActionNode):
    """Remove the entry ``key``."""

    ports = (input_port("key", str, description="Key of the entry to remove"),)
    __slots__ = ()

    def tick(self) -> NodeStatus:
        """Remove."""
        self.blackboard.unset(self.get_input("key"))
        return SUCCESS


class Sleep(StatefulActionNode):
    """RUNNING for ``msec`` milliseconds, then SUCCESS; the tree is woken up on expiry."""

    ports = (input_port("msec", int),)
    __slots__ = ("_timer", "_waiting")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._timer: threading.Timer | None = None
        self._waiting = False

    def on_start(self) -> NodeStatus:
        """Arm the timer."""
        msec = self.get_input("msec")
        if msec <= 0:
            return SUCCESS
        self.set_status(RUNNING)
        self._waiting = True

        def expire() -> None:
            self._waiting = False
            self.emit_wake_up_signal()

        self._timer = threading.Timer(msec / 1000.0, expire)
        self._timer.daemon = True
        self._timer.start()
        return RUNNING

    def on_running(self) -> NodeStatus:
        """RUNNING until the timer expired."""
        return RUNNING if self._waiting else SUCCESS

    def on_halted(self) -> None:
        """Cancel the timer."""
        self._waiting = False
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None


class WasEntryUpdated(SyncActionNode):
    """SUCCESS if the ``entry`` was written since this node last checked it (its sequence
    id changed; the first check compares with 0), FAILURE if not or if it does not exist."""

    ports = (ENTRY_PORT,)
    __slots__ = ("_key", "_sequence_id")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._key = entry_key(self)
        self._sequence_id = 0

    def tick(self) -> NodeStatus:
        """Compare the entry's sequence id with the last one seen."""
        entry = self.blackboard.get_entry(self._key)
        if entry is None:
            return FAILURE
        previous = self._sequence_id
        self._sequence_id = entry.sequence_id
        return SUCCESS if previous != entry.sequence_id else FAILURE
