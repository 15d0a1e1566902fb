"""Built-in decorators (and the SubTree node), re-implemented from BT.CPP 4.10."""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

from tampbt.bt.node import DecoratorNode, LogicError, NodeConfig, input_port
from tampbt.bt.script import Script, ScriptError
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, NodeKind, NodeStatus

if TYPE_CHECKING:
    from tampbt.bt.tree import SubtreeInstance


def _child(node: DecoratorNode):
    child = node.child
    if child is None:
        raise LogicError(f"Decorator [{node.name}] has no child", node_path=node.path)
    return child


class Inverter(DecoratorNode):
    """SUCCESS <-> FAILURE; RUNNING and SKIPPED pass through."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step."""
        self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is SUCCESS:
            self.reset_child()
            return FAILURE
        if st is FAILURE:
            self.reset_child()
            return SUCCESS
        if st is RUNNING or st is SKIPPED:
            return st
        raise LogicError(f"[{self.name}]: A children should not return IDLE",
                         node_path=self.path)


class ForceSuccess(DecoratorNode):
    """A completed child becomes SUCCESS."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step."""
        self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is SUCCESS or st is FAILURE:
            self.reset_child()
            return SUCCESS
        return st


class ForceFailure(DecoratorNode):
    """A completed child becomes FAILURE."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step."""
        self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is SUCCESS or st is FAILURE:
            self.reset_child()
            return FAILURE
        return st


class KeepRunningUntilFailure(DecoratorNode):
    """Child SUCCESS becomes RUNNING (child reset); FAILURE ends it."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step."""
        self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is FAILURE:
            self.reset_child()
            return FAILURE
        if st is SUCCESS:
            self.reset_child()
            return RUNNING
        if st is RUNNING:
            return RUNNING
        return self.status


class RetryUntilSuccessful(DecoratorNode):
    """Re-run a failing child up to ``num_attempts`` times (-1: forever). A failure of a
    child that started in this tick emits a wake-up and yields RUNNING."""

    ports = (input_port("num_attempts", int, description="Execute again a failing child up "
                        "to N times. Use -1 to create an infinite loop."),)
    __slots__ = ("_tries",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._tries = 0

    def tick(self) -> NodeStatus:
        """One step."""
        max_attempts = self.get_input("num_attempts")
        do_loop = self._tries < max_attempts or max_attempts == -1
        self.set_status(RUNNING)
        child = _child(self)
        while do_loop:
            prev = child.status
            st = child.execute_tick()
            if st is SUCCESS:
                self._tries = 0
                self.reset_child()
                return SUCCESS
            if st is FAILURE:
                self._tries += 1
                max_attempts = self.get_input("num_attempts", max_attempts)
                do_loop = self._tries < max_attempts or max_attempts == -1
                self.reset_child()
                if self._wake is not None and prev is IDLE and do_loop:
                    self._wake.emit()
                    return RUNNING
            elif st is RUNNING:
                return RUNNING
            elif st is SKIPPED:
                self.reset_child()
                return SKIPPED
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE",
                                 node_path=self.path)
        self._tries = 0
        return FAILURE

    def halt(self) -> None:
        """Forget the attempts and halt the child."""
        self._tries = 0
        super().halt()


class Repeat(DecoratorNode):
    """Re-run a succeeding child ``num_cycles`` times (-1: forever). A success of a child
    that started in this tick emits a wake-up and yields RUNNING."""

    ports = (input_port("num_cycles", int, description="Repeat a successful child up to N "
                        "times. Use -1 to create an infinite loop."),)
    __slots__ = ("_count",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._count = 0

    def tick(self) -> NodeStatus:
        """One step."""
        num_cycles = self.get_input("num_cycles")
        do_loop = self._count < num_cycles or num_cycles == -1
        self.set_status(RUNNING)
        child = _child(self)
        while do_loop:
            prev = child.status
            st = child.execute_tick()
            if st is SUCCESS:
                self._count += 1
                do_loop = self._count < num_cycles or num_cycles == -1
                self.reset_child()
                if self._wake is not None and prev is IDLE and do_loop:
                    self._wake.emit()
                    return RUNNING
            elif st is FAILURE:
                self._count = 0
                self.reset_child()
                return FAILURE
            elif st is RUNNING:
                return RUNNING
            elif st is SKIPPED:
                self.reset_child()
                return SKIPPED
            else:
                raise LogicError(f"[{self.name}]: A children should not return IDLE",
                                 node_path=self.path)
        self._count = 0
        return SUCCESS

    def halt(self) -> None:
        """Forget the count and halt the child."""
        self._count = 0
        super().halt()


class RunOnce(DecoratorNode):
    """Tick the child until it completes once; afterwards SKIPPED (``then_skip``) or the
    remembered status forever. Neither halt nor halt_tree re-arms it."""

    ports = (input_port("then_skip", bool, True, "If true, skip after the first execution, "
                        "otherwise return the same NodeStatus returned once by the child."),)
    __slots__ = ("_done", "_returned")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._done = False
        self._returned: NodeStatus = IDLE

    def tick(self) -> NodeStatus:
        """One step."""
        skip = self.get_input("then_skip", True)
        if self._done:
            return SKIPPED if skip else self._returned
        self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is SUCCESS or st is FAILURE:
            self._done = True
            self._returned = st
            self.reset_child()
        return st


class _Timer:
    """A one-shot background timer whose expiry sets a flag and wakes the tree up."""

    __slots__ = ("_thread", "expired")

    def __init__(self, msec: int, on_expire) -> None:
        self.expired = False

        def fire() -> None:
            self.expired = True
            on_expire()

        self._thread = threading.Timer(msec / 1000.0, fire)
        self._thread.daemon = True
        self._thread.start()

    def cancel(self) -> None:
        self._thread.cancel()


class Timeout(DecoratorNode):
    """Halt the child and fail when it runs longer than ``msec`` (0: never times out).

    BT.CPP halts the child from its timer thread; here the timer only flags the expiry and
    wakes the tree, and the halt happens at the next tick, in the ticking thread.
    """

    ports = (input_port("msec", int, description="After a certain amount of time, halt() the "
                        "child if it is still running."),)
    __slots__ = ("_started", "_timer")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._started = False
        self._timer: _Timer | None = None

    def tick(self) -> NodeStatus:
        """One step."""
        msec = self.get_input("msec")
        child = _child(self)
        if not self._started:
            self._started = True
            self.set_status(RUNNING)
            self._cancel()
            if msec > 0:
                self._timer = _Timer(msec, self.emit_wake_up_signal)
        timer = self._timer
        if timer is not None and timer.expired:
            self._timer = None
            self._started = False
            if child.status is RUNNING:
                self.reset_child()
            return FAILURE
        st = child.execute_tick()
        if st is SUCCESS or st is FAILURE:
            self._started = False
            self._cancel()
            self.reset_child()
        return st

    def _cancel(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def halt(self) -> None:
        """Cancel the timer and halt the child."""
        self._started = False
        self._cancel()
        super().halt()


class Delay(DecoratorNode):
    """Wait ``delay_msec`` (RUNNING meanwhile), then tick the child."""

    ports = (input_port("delay_msec", int, description="Tick the child after a few "
                        "milliseconds"),)
    __slots__ = ("_started", "_timer")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._started = False
        self._timer: _Timer | None = None

    def tick(self) -> NodeStatus:
        """One step."""
        msec = self.get_input("delay_msec")
        if not self._started:
            self._started = True
            self.set_status(RUNNING)
            self._timer = _Timer(max(msec, 0), self.emit_wake_up_signal)
        timer = self._timer
        if timer is not None and timer.expired:
            st = _child(self).execute_tick()
            if st is SUCCESS or st is FAILURE:
                self._started = False
                self._timer = None
                self.reset_child()
            return st
        return RUNNING

    def halt(self) -> None:
        """Cancel the delay and halt the child."""
        self._started = False
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        super().halt()


class Precondition(DecoratorNode):
    """Tick the child only if the ``if`` script holds when starting; else return ``else``."""

    ports = (input_port("if", str), input_port("else", NodeStatus, FAILURE,
                                               "Return status if condition is false"))
    __slots__ = ("_running", "_script")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._running = False
        self._script: Script | None = None

    def tick(self) -> NodeStatus:
        """One step."""
        source = self.get_input("if")
        if self._script is None or self._script.source != source:
            try:
                self._script = Script(source)
            except ScriptError as error:
                raise LogicError(str(error), node_path=self.path) from None
        else_status = self.get_input("else")
        if not self._running:
            self._running = self._script_bool(self._script, self._env())
        if not self._running:
            return else_status
        st = _child(self).execute_tick()
        if st is SUCCESS or st is FAILURE:
            self.reset_child()
            self._running = False
        return st

    def halt(self) -> None:
        """Forget the started state and halt the child."""
        self._running = False
        super().halt()


class SubTreeNode(DecoratorNode):
    """The node that stands for a SubTree instance; its child is the subtree's root."""

    KIND = NodeKind.SUBTREE
    ports = (input_port("_autoremap", bool, False, "If true, all the ports with the same "
                        "name will be remapped"),)
    __slots__ = ("instance", "subtree_id")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.subtree_id = ""
        self.instance: SubtreeInstance | None = None  # the Tree's record of this call

    def tick(self) -> NodeStatus:
        """Tick the subtree root; reset it when it completes."""
        if self.status is IDLE:
            self.set_status(RUNNING)
        st = _child(self).execute_tick()
        if st is SUCCESS or st is FAILURE:
            self.reset_child()
        return st
