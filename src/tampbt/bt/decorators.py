"""Built-in decorators (and the SubTree node), re-implemented from BT.CPP 4.10: also the
Loop nodes over queues and the entry-update decorators.

The hot decorators run their child's execute_tick inline and reset it inline, as the
controls do (see controls.py); they reset a completed child in every path of their tick
(``_RESETS_CHILD``), so a parent may run their own execute_tick inline too.
"""

from __future__ import annotations

import heapq
import itertools
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar

from tampbt.bt import types as T
from tampbt.bt.blackboard import EMPTY
from tampbt.bt.node import (
    INPUT,
    DecoratorNode,
    LogicError,
    NodeConfig,
    NodeExecutionError,
    PortInfo,
    TreeNode,
    bidirectional_port,
    input_port,
    is_blackboard_pointer,
    output_port,
    strip_blackboard_pointer,
)
from tampbt.bt.script import Script, ScriptError
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, NodeKind, NodeStatus

if TYPE_CHECKING:
    from tampbt.bt.tree import SubtreeInstance


def _child(node: DecoratorNode) -> TreeNode:
    child = node.child
    if child is None:
        raise LogicError(f"Decorator [{node.name}] has no child", node_path=node.path)
    return child


class Inverter(DecoratorNode):
    """SUCCESS <-> FAILURE; RUNNING and SKIPPED pass through."""

    __slots__ = ()
    _RESETS_CHILD = True

    def tick(self) -> NodeStatus:
        """One step."""
        # set_status(RUNNING) and _child() inlined: a Python call costs as much as the
        # rest of a decorator's tick
        status = self.status
        if status is not RUNNING:
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = IDLE  # stored and reset (reset_child) at once: unobserved
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
            if st is SUCCESS or st is FAILURE:
                self.reset_child()
        if st is SUCCESS or st is FAILURE:
            return FAILURE if st is SUCCESS else SUCCESS
        if st is RUNNING:
            return st
        if st is SKIPPED:
            return self._pass_skipped()
        raise LogicError(f"[{self.name}]: A children should not return IDLE",
                         node_path=self.path)


class ForceSuccess(DecoratorNode):
    """A completed child becomes SUCCESS."""

    __slots__ = ()
    _RESETS_CHILD = True

    def tick(self) -> NodeStatus:
        """One step."""
        status = self.status  # set_status(RUNNING) inlined (as Inverter)
        if status is not RUNNING:
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = IDLE  # stored and reset (reset_child) at once: unobserved
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
            if st is SUCCESS or st is FAILURE:
                self.reset_child()
        if st is SUCCESS or st is FAILURE:
            return SUCCESS
        return self._pass_skipped() if st is SKIPPED else st


class ForceFailure(DecoratorNode):
    """A completed child becomes FAILURE."""

    __slots__ = ()
    _RESETS_CHILD = True

    def tick(self) -> NodeStatus:
        """One step."""
        status = self.status  # set_status(RUNNING) inlined (as Inverter)
        if status is not RUNNING:
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = IDLE  # stored and reset (reset_child) at once: unobserved
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
            if st is SUCCESS or st is FAILURE:
                self.reset_child()
        if st is SUCCESS or st is FAILURE:
            return FAILURE
        return self._pass_skipped() if st is SKIPPED else st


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
    _RESETS_CHILD = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._tries = 0

    def tick(self) -> NodeStatus:
        """One step."""
        max_attempts = self.get_input("num_attempts")
        do_loop = self._tries < max_attempts or max_attempts == -1
        status = self.status  # set_status(RUNNING) inlined (as Inverter)
        if status is not RUNNING:
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        while do_loop:
            prev = child.status
            if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
                try:
                    st = child.tick()
                except NodeExecutionError:
                    raise
                except Exception as error:
                    raise child._wrap(error) from error
                if st is SUCCESS or st is FAILURE:
                    child.status = st
                else:
                    st = child._after_tick(st)
            else:
                st = child.execute_tick()
            if st is SUCCESS:
                self._tries = 0
                cs = child.status  # self.reset_child(), inlined
                if cs is not IDLE:
                    if cs is RUNNING or child._obs:
                        self.reset_child()
                    else:
                        child.status = IDLE
                return SUCCESS
            if st is not FAILURE:
                return self._not_failed(st)
            self._tries += 1
            max_attempts = self.get_input("num_attempts", max_attempts)
            do_loop = self._tries < max_attempts or max_attempts == -1
            self.reset_child()
            if self._wake is not None and prev is IDLE and do_loop:
                self._wake.emit()
                return RUNNING
        self._tries = 0
        self._reset_done_child()  # no attempt left to start: the child was not ticked
        return FAILURE

    def _not_failed(self, st: NodeStatus) -> NodeStatus:
        # the child returned RUNNING, SKIPPED or (an error) IDLE
        if st is RUNNING:
            return RUNNING
        if st is SKIPPED:
            self.reset_child()
            return SKIPPED
        raise LogicError(f"[{self.name}]: A children should not return IDLE",
                         node_path=self.path)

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
    _RESETS_CHILD = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._done = False
        self._returned: NodeStatus = IDLE

    def tick(self) -> NodeStatus:
        """One step."""
        skip = self.get_input("then_skip", True)
        if self._done:
            child = self.child  # not ticked; reset if left completed (DecoratorNode)
            if child is not None and (child.status is SUCCESS or child.status is FAILURE):
                child.reset_status()
            return SKIPPED if skip else self._returned
        self.set_status(RUNNING)
        child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = st
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
        if st is SUCCESS or st is FAILURE:
            self._done = True
            self._returned = st
            self.reset_child()
        elif st is SKIPPED:
            self._reset_done_child()
        return st


class _TimerQueue:
    """One daemon thread that runs every :class:`_Timer` of the process (BT.CPP gives each
    Timeout/Delay a TimerQueue thread). A thread per timer, as ``threading.Timer`` starts,
    costs tens of microseconds each time a Timeout's child starts, i.e. on every tick of a
    Timeout over a quick child; here arming is a heap push and cancelling a flag (cancelled
    entries are dropped when due, or all at once when they are over half the heap)."""

    def __init__(self) -> None:
        self._reset()
        # a forked child has no thread, and maybe a lock a thread of the parent held
        os.register_at_fork(after_in_child=self._reset)

    def _reset(self) -> None:
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._heap: list[tuple[float, int, _Timer]] = []
        self._count = itertools.count()
        self._cancelled = 0
        self._started = False

    def add(self, timer: _Timer, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        with self._lock:
            if not self._started:
                self._started = True
                threading.Thread(target=self._run, args=(self._heap,), name="tampbt-timers",
                                 daemon=True).start()
            heap = self._heap
            heapq.heappush(heap, (deadline, next(self._count), timer))
            if heap[0][2] is timer:  # a new earliest deadline: the thread sleeps too long
                self._wake.notify()

    def cancel(self, timer: _Timer) -> None:
        with self._lock:
            if timer.state != _PENDING:
                return
            timer.state = _CANCELLED
            self._cancelled += 1
            heap = self._heap
            if self._cancelled > 64 and 2 * self._cancelled > len(heap):
                heap[:] = [item for item in heap if item[2].state == _PENDING]
                heapq.heapify(heap)
                self._cancelled = 0

    def _run(self, heap: list[tuple[float, int, _Timer]]) -> None:
        while True:
            due: list[_Timer] = []
            with self._lock:
                while not due:
                    while heap and heap[0][2].state != _PENDING:
                        heapq.heappop(heap)
                        self._cancelled -= 1
                    if not heap:
                        self._wake.wait()
                        continue
                    wait = heap[0][0] - time.monotonic()
                    if wait > 0:
                        self._wake.wait(wait)
                        continue
                    while heap and heap[0][0] <= time.monotonic():
                        timer = heapq.heappop(heap)[2]
                        if timer.state == _PENDING:
                            timer.state = _FIRED
                            timer.expired = True
                            due.append(timer)
                        else:
                            self._cancelled -= 1
            for timer in due:  # outside the lock: a callback may arm another timer
                timer.on_expire()


_PENDING, _FIRED, _CANCELLED = 0, 1, 2
_TIMERS = _TimerQueue()


class _Timer:
    """A one-shot timer whose expiry sets a flag and wakes the tree up (runs on the shared
    :class:`_TimerQueue` thread)."""

    __slots__ = ("expired", "on_expire", "state")

    def __init__(self, seconds: float, on_expire: Callable[[], None]) -> None:
        self.expired = False
        self.state = _PENDING
        self.on_expire = on_expire
        _TIMERS.add(self, seconds)

    @classmethod
    def fired(cls, on_expire: Callable[[], None]) -> _Timer:
        """A timer that expired already, without the thread (its owner acts on it)."""
        timer = cls.__new__(cls)
        timer.expired = True
        timer.state = _FIRED
        timer.on_expire = on_expire
        return timer

    def cancel(self) -> None:
        """Stop it unless it already fired (as ``threading.Timer.cancel``)."""
        if self.state == _PENDING:
            _TIMERS.cancel(self)


class Timeout(DecoratorNode):
    """Halt the child and fail when it runs longer than ``msec`` (0: never times out).

    BT.CPP halts the child from its timer thread; here the timer only flags the expiry and
    wakes the tree, and the halt happens at the next tick, in the ticking thread. The time
    counts from the tick that starts the child, but the timer is armed only once the child
    did not complete in that tick (most complete at once: nothing to arm and cancel; BT.CPP's
    timer does nothing either for a child that is not RUNNING).
    """

    ports = (input_port("msec", int, description="After a certain amount of time, halt() the "
                        "child if it is still running."),)
    __slots__ = ("_deadline", "_started", "_timer")
    _RESETS_CHILD = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._started = False
        self._timer: _Timer | None = None
        self._deadline: float | None = None  # monotonic time of the expiry, None: never

    def tick(self) -> NodeStatus:
        """One step."""
        msec = self.get_input("msec")
        child = self.child
        if child is None:
            child = _child(self)
        if not self._started:
            self._started = True
            self.set_status(RUNNING)
            self._cancel()
            self._deadline = time.monotonic() + msec / 1000.0 if msec > 0 else None
        timer = self._timer
        if timer is not None and timer.expired:
            self._timer = None
            self._started = False
            if child.status is RUNNING:
                self.reset_child()
            self._reset_done_child()
            return FAILURE
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = st
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
        if st is SUCCESS or st is FAILURE:
            self._started = False
            if timer is not None:  # _cancel() inlined
                timer.cancel()
                self._timer = None
            self.reset_child()
        else:
            if timer is None and self._deadline is not None:
                self._arm(self._deadline)
            if st is SKIPPED:
                self._reset_done_child()
        return st

    def _arm(self, deadline: float) -> None:
        # the child goes on past its first tick: the timer for the time that is left
        left = deadline - time.monotonic()
        if left > 0.0:
            self._timer = _Timer(left, self.emit_wake_up_signal)
        else:  # the time was up already: as if the timer had fired during the tick
            self._timer = _Timer.fired(self.emit_wake_up_signal)
            self.emit_wake_up_signal()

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
            self._timer = _Timer(max(msec, 0) / 1000.0, self.emit_wake_up_signal)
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
    _RESETS_CHILD = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self.subtree_id = ""
        self.instance: SubtreeInstance | None = None  # the Tree's record of this call

    def tick(self) -> NodeStatus:
        """Tick the subtree root; reset it when it completes."""
        status = self.status
        if status is IDLE:  # set_status(RUNNING) inlined (as Inverter)
            self.status = RUNNING
            if self._obs:
                self._notify(status, RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = IDLE  # stored and reset (reset_child) at once: unobserved
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
            if st is SUCCESS or st is FAILURE:
                self.reset_child()
        if st is SKIPPED:
            self._reset_done_child()
        return st


class _Loop(DecoratorNode):
    """Pop one value of ``queue`` into ``value`` and tick the child, one value per tick
    while the child completes (RUNNING in between, no wake-up); FAILURE as soon as the
    child fails; ``if_empty`` once the queue is empty.

    ``queue`` is a literal (``"1;2;3"``, parsed when the node is created and copied again
    whenever the loop starts) or a ``{key}`` holding a :class:`~tampbt.bt.types.SharedQueue`
    of the loop's type, consumed in place (the values are popped from the blackboard's
    queue), a string parsed when the loop starts, or a list (BT.CPP's ``std::vector<T>``)
    copied when the loop starts.
    """

    ITEM: ClassVar[type] = object
    __slots__ = ("_child_running", "_current", "_queue_binding", "_static_queue")
    _RESETS_CHILD = True

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._child_running = False
        self._current: deque[Any] | None = None
        self._static_queue: T.SharedQueue | None = None
        raw = config.input_ports.get("queue", config.output_ports.get("queue"))
        if raw is None:
            raise LogicError("[queue] not found", node_path=config.path)
        self._queue_binding = None
        if is_blackboard_pointer(raw):
            self._queue_binding = self._binding("queue", INPUT)
        else:
            try:
                self._static_queue = T.parse_shared_queue(raw, self.ITEM)
            except T.ConversionError as error:
                raise LogicError(str(error), node_path=config.path) from None

    @classmethod
    def provided_ports(cls) -> tuple[PortInfo, ...]:
        """``queue`` (any type), ``if_empty`` (default SUCCESS), ``value`` (the item type)."""
        return (bidirectional_port("queue"),
                input_port("if_empty", NodeStatus, SUCCESS, "Status to return if queue is "
                           "empty: SUCCESS, FAILURE, SKIPPED"),
                output_port("value", cls.ITEM))

    def _read_queue(self) -> None:
        binding = self._queue_binding
        assert binding is not None and binding.key is not None
        entry = self._entry(binding)
        if entry is None:
            entry = self.blackboard.create_entry(binding.key)
        value = entry.value
        if isinstance(value, T.SharedQueue) and value.item_type is self.ITEM:
            self._current = value
        elif self._current is None:
            if value is EMPTY:
                raise LogicError("Any::cast failed because it is empty", node_path=self.path,
                                 registration_id=self.registration_id)
            if isinstance(value, (list, tuple)):
                try:
                    items = [T.convert_value(item, self.ITEM) for item in value]
                except T.ConversionError as error:
                    raise LogicError(str(error), node_path=self.path) from None
                self._current = deque(items)
            elif isinstance(value, str):
                try:
                    self._current = T.parse_shared_queue(value, self.ITEM)
                except T.ConversionError as error:
                    raise LogicError(str(error), node_path=self.path) from None
            else:
                raise LogicError("LoopNode: port 'queue' must contain either SharedQueue<T>, "
                                 "std::vector<T>, or a string", node_path=self.path,
                                 registration_id=self.registration_id)

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        if self.status is IDLE:
            self._child_running = False
            self._current = None
            if self._static_queue is not None:
                self._current = T.SharedQueue(self.ITEM, self._static_queue)
        if not self._child_running:
            if self._static_queue is None:
                self._read_queue()
            current = self._current
            if current:
                self.set_output("value", current.popleft())
            else:
                return self.get_input("if_empty")
        if self.status is IDLE:
            self.set_status(RUNNING)
        child = self.child
        if child is None:
            child = _child(self)
        if child._inl:  # st = child.execute_tick(), inlined (see TreeNode._inl)
            try:
                st = child.tick()
            except NodeExecutionError:
                raise
            except Exception as error:
                raise child._wrap(error) from error
            if st is SUCCESS or st is FAILURE:
                child.status = IDLE  # stored and reset (reset_child) at once: unobserved
            else:
                st = child._after_tick(st)
        else:
            st = child.execute_tick()
            if st is SUCCESS or st is FAILURE:
                self.reset_child()
        self._child_running = st is RUNNING
        return FAILURE if st is FAILURE else RUNNING


class LoopInt(_Loop):
    """Loop over a queue of ints (``SharedQueue<int>``)."""

    ITEM = int
    __slots__ = ()


class LoopBool(_Loop):
    """Loop over a queue of bools (``SharedQueue<bool>``)."""

    ITEM = bool
    __slots__ = ()


class LoopDouble(_Loop):
    """Loop over a queue of doubles (``SharedQueue<double>``)."""

    ITEM = float
    __slots__ = ()


class LoopString(_Loop):
    """Loop over a queue of strings (``SharedQueue<std::string>``)."""

    ITEM = str
    __slots__ = ()


def entry_key(node: TreeNode) -> str:
    """The blackboard key of an entry-update node's ``entry`` port: ``{key}`` or a bare
    ``key``; a missing or empty port fails the node's creation (as BT.CPP)."""
    raw = node.config.input_ports.get("entry")
    if not raw:
        raise LogicError(f"Missing port 'entry' in {node.name}", node_path=node.path)
    return strip_blackboard_pointer(raw) if is_blackboard_pointer(raw) else raw


#: The ``entry`` port of WasEntryUpdated, SkipUnlessUpdated and WaitValueUpdate.
ENTRY_PORT = input_port("entry", T.BtAny, description="Entry to check")


class _EntryUpdated(DecoratorNode):
    """Tick the child only if the ``entry`` was written since the last check (its sequence
    id changed; the first check compares with 0), else return ``IF_NOT_UPDATED``. A RUNNING
    child is ticked again without a new check. Never sets itself RUNNING."""

    IF_NOT_UPDATED: ClassVar[NodeStatus] = SKIPPED
    ports = (ENTRY_PORT,)
    __slots__ = ("_executing", "_key", "_sequence_id")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._key = entry_key(self)
        self._sequence_id = 0
        self._executing = False

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        if not self._executing:
            entry = self.blackboard.get_entry(self._key)
            if entry is None:
                return self.IF_NOT_UPDATED
            previous = self._sequence_id
            self._sequence_id = entry.sequence_id
            if previous == entry.sequence_id:
                return self.IF_NOT_UPDATED
        st = _child(self).execute_tick()
        self._executing = st is RUNNING
        return st

    def halt(self) -> None:
        """Forget the running child and halt it."""
        self._executing = False
        super().halt()


class SkipUnlessUpdated(_EntryUpdated):
    """Tick the child if ``entry`` was updated since the last check, else SKIPPED."""

    IF_NOT_UPDATED = SKIPPED
    __slots__ = ()


class WaitValueUpdate(_EntryUpdated):
    """Tick the child if ``entry`` was updated since the last check, else RUNNING."""

    IF_NOT_UPDATED = RUNNING
    __slots__ = ()
