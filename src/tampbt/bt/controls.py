"""Built-in control nodes, re-implemented from BT.CPP 4.10 semantics.

Each control sets itself RUNNING at the start of every tick, keeps finished children in
their status until it completes, and resets them (in order) before it reports its own
result, so the logged transition stream matches BT.CPP's.
"""

from __future__ import annotations

import math
import re
from typing import ClassVar

from tampbt.bt import types as T
from tampbt.bt.node import (
    ControlNode,
    LogicError,
    NodeConfig,
    NodeExecutionError,
    PortInfo,
    input_port,
    remapped_key,
)
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, NodeStatus


class Sequence(ControlNode):
    """Tick children in order; fail at the first failure; resume at a RUNNING child."""

    __slots__ = ("_idx", "_skipped")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._idx = 0
        self._skipped = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        plan = self._plan or self._make_plan()
        status = self.status
        if status is not RUNNING:
            if status is IDLE or status is SKIPPED:
                self._skipped = 0
            self.status = RUNNING  # set_status(RUNNING) inlined (hot path)
            if self._obs:
                self._notify(status, RUNNING)
        idx = self._idx
        # a for loop is cheaper than indexing; a copy only when resuming mid-way
        for child, tick, _ in plan[idx:] if idx else plan:
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
                idx += 1
            elif st is RUNNING:
                self._idx = idx
                return RUNNING
            elif st is SKIPPED:
                idx += 1
                self._skipped += 1
            else:
                return self._failed(st, idx)
        all_skipped = self._skipped == len(plan)
        for node, inline, _ in plan:  # self.reset_children(), inlined (ControlNode._plan)
            cs = node.status
            if cs is not IDLE:
                if inline is None or cs is RUNNING:
                    self.reset_children()  # this one and the rest: halts, observers
                    break
                node.status = IDLE
        self._idx = 0
        self._skipped = 0
        return SKIPPED if all_skipped else SUCCESS

    def _failed(self, st: NodeStatus, idx: int) -> NodeStatus:
        # the child at idx returned FAILURE (or, an error, IDLE)
        if st is FAILURE:
            self.reset_children()
            self._idx = 0
            return FAILURE
        self._idx = idx
        raise self._idle_child()

    def halt(self) -> None:
        """Rewind and halt the children."""
        self._idx = 0
        self._skipped = 0
        super().halt()


class AsyncSequence(Sequence):
    """Sequence that returns RUNNING (with a wake-up) after each child that succeeded."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step: Sequence's, plus a wake-up after a child that succeeded from IDLE."""
        children = self.children
        n = len(children)
        status = self.status
        if status is IDLE or status is SKIPPED:
            self._skipped = 0
        self.set_status(RUNNING)
        idx = self._idx
        while idx < n:
            child = children[idx]
            prev = child.status
            st = child.execute_tick()
            if st is SUCCESS:
                idx += 1
                if prev is IDLE and idx < n and self._wake is not None:
                    self._idx = idx
                    self._wake.emit()
                    return RUNNING
            elif st is RUNNING:
                self._idx = idx
                return RUNNING
            elif st is SKIPPED:
                idx += 1
                self._skipped += 1
            else:
                return self._failed(st, idx)
        all_skipped = self._skipped == n
        self.reset_children()
        self._idx = 0
        self._skipped = 0
        return SKIPPED if all_skipped else SUCCESS


class SequenceWithMemory(ControlNode):
    """Sequence that never rewinds: not on failure, not when halted."""

    __slots__ = ("_idx", "_skipped")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._idx = 0
        self._skipped = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        children = self.children
        n = len(children)
        status = self.status
        if status is IDLE or status is SKIPPED:
            self._skipped = 0
        if status is not RUNNING:
            self.set_status(RUNNING)
        while self._idx < n:
            child = children[self._idx]
            prev = child.status
            st = child.execute_tick()
            if st is RUNNING:
                return RUNNING
            if st is FAILURE:
                # The index is kept on purpose: the next tick resumes at the failed child.
                self.halt_children(self._idx)
                return FAILURE
            if st is SUCCESS:
                self._idx += 1
                if self._wake is not None and prev is IDLE and self._idx < n:
                    self._wake.emit()
                    return RUNNING
            elif st is SKIPPED:
                self._idx += 1
                self._skipped += 1
            else:
                raise self._idle_child()
        all_skipped = self._skipped == n
        if self._idx == n:
            self.reset_children()
            self._idx = 0
            self._skipped = 0
        return SKIPPED if all_skipped else SUCCESS


class Fallback(ControlNode):
    """Tick children in order until one succeeds; resume at a RUNNING child."""

    __slots__ = ("_idx", "_skipped")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._idx = 0
        self._skipped = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        plan = self._plan or self._make_plan()
        status = self.status
        if status is not RUNNING:
            if status is IDLE or status is SKIPPED:
                self._skipped = 0
            self.status = RUNNING  # set_status(RUNNING) inlined (hot path)
            if self._obs:
                self._notify(status, RUNNING)
        idx = self._idx
        # a for loop, as in Sequence.tick
        for child, tick, _ in plan[idx:] if idx else plan:
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
            if st is FAILURE:
                idx += 1
            elif st is RUNNING:
                self._idx = idx
                return RUNNING
            elif st is SUCCESS:
                for node, inline, _ in plan:  # self.reset_children(), inlined (ControlNode._plan)
                    cs = node.status
                    if cs is not IDLE:
                        if inline is None or cs is RUNNING:
                            self.reset_children()  # this one and the rest: halts, observers
                            break
                        node.status = IDLE
                self._idx = 0
                return SUCCESS
            else:
                idx = self._skipped_child(st, idx)
        all_skipped = self._skipped == len(plan)
        self.reset_children()
        self._idx = 0
        self._skipped = 0
        return SKIPPED if all_skipped else FAILURE

    def _skipped_child(self, st: NodeStatus, idx: int) -> int:
        # the child at idx returned SKIPPED: the index of the next one (IDLE: an error)
        if st is SKIPPED:
            self._skipped += 1
            return idx + 1
        self._idx = idx
        raise self._idle_child()

    def halt(self) -> None:
        """Rewind and halt the children."""
        self._idx = 0
        self._skipped = 0
        super().halt()


class AsyncFallback(Fallback):
    """Fallback that returns RUNNING (with a wake-up) after each child that failed."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step: Fallback's, plus a wake-up after a child that failed from IDLE."""
        children = self.children
        n = len(children)
        status = self.status
        if status is IDLE or status is SKIPPED:
            self._skipped = 0
        self.set_status(RUNNING)
        idx = self._idx
        while idx < n:
            child = children[idx]
            prev = child.status
            st = child.execute_tick()
            if st is FAILURE:
                idx += 1
                if prev is IDLE and idx < n and self._wake is not None:
                    self._idx = idx
                    self._wake.emit()
                    return RUNNING
            elif st is RUNNING:
                self._idx = idx
                return RUNNING
            elif st is SUCCESS:
                self.reset_children()
                self._idx = 0
                return SUCCESS
            else:
                idx = self._skipped_child(st, idx)
        all_skipped = self._skipped == n
        self.reset_children()
        self._idx = 0
        self._skipped = 0
        return SKIPPED if all_skipped else FAILURE


class ReactiveSequence(ControlNode):
    """Re-tick every child from the first on each tick; a RUNNING child halts the others."""

    __slots__ = ("_running_child",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._running_child = -1

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._running_child = -1
            self.status = RUNNING  # set_status(RUNNING) inlined (hot path)
            if self._obs:
                self._notify(status, RUNNING)
        plan = self._plan or self._make_plan()
        all_skipped = True
        for child, tick, index in plan:
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
                all_skipped = False
            elif st is RUNNING:
                return _reactive_running(self, index)
            elif st is SKIPPED:
                self.halt_child(index)
            else:
                return self._stopped(st)
        for node, inline, _ in plan:  # self.reset_children(), inlined (ControlNode._plan)
            cs = node.status
            if cs is not IDLE:
                if inline is None or cs is RUNNING:
                    self.reset_children()  # this one and the rest: halts, observers
                    break
                node.status = IDLE
        return SKIPPED if all_skipped else SUCCESS

    def _stopped(self, st: NodeStatus) -> NodeStatus:
        # a child returned FAILURE (or, an error, IDLE)
        if st is FAILURE:
            self.reset_children()
            return FAILURE
        raise self._idle_child()

    def halt(self) -> None:
        """Forget the running child and halt the children."""
        self._running_child = -1
        super().halt()


class ReactiveFallback(ControlNode):
    """Re-tick every child from the first on each tick until one succeeds."""

    __slots__ = ("_running_child",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._running_child = -1

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        status = self.status
        if status is not RUNNING:
            if status is IDLE:
                self._running_child = -1
            self.status = RUNNING  # set_status(RUNNING) inlined (hot path)
            if self._obs:
                self._notify(status, RUNNING)
        plan = self._plan or self._make_plan()
        all_skipped = True
        for child, tick, index in plan:
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
            if st is FAILURE:
                all_skipped = False
            elif st is RUNNING:
                return _reactive_running(self, index)
            elif st is SUCCESS:
                for node, inline, _ in plan:  # self.reset_children(), inlined (ControlNode._plan)
                    cs = node.status
                    if cs is not IDLE:
                        if inline is None or cs is RUNNING:
                            self.reset_children()  # this one and the rest: halts, observers
                            break
                        node.status = IDLE
                return SUCCESS
            else:
                self._skipped_child(st, index)
        self.reset_children()
        return SKIPPED if all_skipped else FAILURE

    def _skipped_child(self, st: NodeStatus, index: int) -> None:
        # child ``index`` returned SKIPPED: halted (IDLE: an error)
        if st is not SKIPPED:
            raise self._idle_child()
        self.halt_child(index)

    def halt(self) -> None:
        """Forget the running child and halt the children."""
        self._running_child = -1
        super().halt()


def _reactive_running(node: ReactiveSequence | ReactiveFallback, index: int) -> NodeStatus:
    # child ``index`` of a reactive control returned RUNNING: the others are halted
    for i, other in enumerate(node.children):
        if i != index and other.status is not IDLE:  # halt_child: a no-op if IDLE
            node.halt_child(i)
    if node._running_child == -1:
        node._running_child = index
    return RUNNING


def _threshold(value: int, n: int) -> int:
    # A negative threshold t means n + t + 1 (-1: all children).
    return max(n + value + 1, 0) if value < 0 else value


class Parallel(ControlNode):
    """Tick all unfinished children; SUCCESS when ``success_count`` succeeded, FAILURE when
    ``failure_count`` failed or success became impossible (checked after every child)."""

    ports = (
        input_port("success_count", int, -1,
                   "number of children that need to succeed to trigger a SUCCESS"),
        input_port("failure_count", int, 1,
                   "number of children that need to fail to trigger a FAILURE"),
    )
    __slots__ = ("_completed", "_failures", "_successes")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._completed: set[int] = set()
        self._successes = 0
        self._failures = 0

    def _clear(self) -> None:
        self._completed.clear()
        self._successes = 0
        self._failures = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        success_threshold = self.get_input("success_count")
        failure_threshold = self.get_input("failure_count")
        children = self.children
        n = len(children)
        required_success = _threshold(success_threshold, n)
        required_failure = _threshold(failure_threshold, n)
        if n < required_success:
            raise LogicError("Number of children is less than threshold. Can never succeed.",
                             node_path=self.path, registration_id=self.registration_id)
        if n < required_failure:
            raise LogicError("Number of children is less than threshold. Can never fail.",
                             node_path=self.path, registration_id=self.registration_id)
        self.set_status(RUNNING)
        skipped = 0
        completed = self._completed
        plan = self._plan or self._make_plan()
        for i in range(n):
            if i not in completed:
                child, tick, _ = plan[i]
                if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                    try:
                        st = tick()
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
                if st is SKIPPED:
                    skipped += 1
                elif st is SUCCESS:
                    completed.add(i)
                    self._successes += 1
                elif st is FAILURE:
                    completed.add(i)
                    self._failures += 1
                elif st is not RUNNING:
                    raise self._idle_child()
            if self._successes >= required_success or (
                    success_threshold < 0 and self._successes + skipped >= required_success):
                self._clear()
                self.reset_children()
                return SUCCESS
            if n - self._failures < required_success or self._failures == required_failure:
                self._clear()
                self.reset_children()
                return FAILURE
        return SKIPPED if skipped == n else RUNNING

    def halt(self) -> None:
        """Forget results and halt the children."""
        self._clear()
        super().halt()


class ParallelAll(ControlNode):
    """Tick all unfinished children until all completed; FAILURE if at least
    ``max_failures`` of them failed."""

    ports = (input_port("max_failures", int, 1,
                        "If the number of children returning FAILURE exceeds this value, "
                        "ParallelAll returns FAILURE"),)
    __slots__ = ("_completed", "_failures")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._completed: set[int] = set()
        self._failures = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        max_failures = self.get_input("max_failures")
        children = self.children
        n = len(children)
        threshold = _threshold(max_failures, n)
        if n < threshold:
            raise LogicError("Number of children is less than threshold. Can never fail.",
                             node_path=self.path, registration_id=self.registration_id)
        self.set_status(RUNNING)
        skipped = 0
        completed = self._completed
        for child, tick, i in self._plan or self._make_plan():
            if i in completed:
                continue
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
                completed.add(i)
            elif st is FAILURE:
                completed.add(i)
                self._failures += 1
            elif st is SKIPPED:
                skipped += 1
            elif st is not RUNNING:
                raise self._idle_child()
        if skipped == n:
            return SKIPPED
        if skipped + len(completed) >= n:
            self.halt_children()
            completed.clear()
            result = FAILURE if self._failures >= threshold else SUCCESS
            self._failures = 0
            return result
        return RUNNING

    def halt(self) -> None:
        """Forget results and halt the children."""
        self._completed.clear()
        self._failures = 0
        super().halt()


class IfThenElse(ControlNode):
    """Tick the condition (first child) only when starting; then the 'then' or 'else'
    branch. With two children a failed condition returns FAILURE (condition not reset)."""

    __slots__ = ("_child_idx",)

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._child_idx = 0

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        children = self.children
        n = len(children)
        if n not in (2, 3):
            raise LogicError("IfThenElseNode must have either 2 or 3 children",
                             node_path=self.path, registration_id=self.registration_id)
        self.set_status(RUNNING)
        if self._child_idx == 0:
            cond = children[0].execute_tick()
            if cond is RUNNING:
                return RUNNING
            if cond is SUCCESS:
                self._child_idx = 1
            elif cond is FAILURE:
                if n == 3:
                    self._child_idx = 2
                else:
                    return FAILURE
        if self._child_idx > 0:
            st = children[self._child_idx].execute_tick()
            if st is RUNNING:
                return RUNNING
            self.reset_children()
            self._child_idx = 0
            return st
        raise LogicError("Something unexpected happened in IfThenElseNode",
                         node_path=self.path, registration_id=self.registration_id)

    def halt(self) -> None:
        """Forget the branch and halt the children."""
        self._child_idx = 0
        super().halt()


class WhileDoElse(ControlNode):
    """Re-tick the condition every tick; run 'do' while it holds, else 'else' (halting the
    other branch). The condition is not reset between ticks."""

    __slots__ = ()

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        children = self.children
        n = len(children)
        if n not in (2, 3):
            raise LogicError("WhileDoElseNode must have either 2 or 3 children",
                             node_path=self.path, registration_id=self.registration_id)
        self.set_status(RUNNING)
        cond = children[0].execute_tick()
        if cond is RUNNING:
            return RUNNING
        st: NodeStatus = IDLE
        if cond is SUCCESS:
            if n == 3:
                self.halt_child(2)
            st = children[1].execute_tick()
        elif cond is FAILURE:
            if n == 3:
                self.halt_child(1)
                st = children[2].execute_tick()
            else:
                st = FAILURE
        if st is RUNNING:
            return RUNNING
        self.reset_children()
        return st


class TryCatch(ControlNode):
    """Children 1..N-1 are a Sequence (the try block); if one fails, the last child (the
    catch) runs and the node returns FAILURE whatever it returned. With ``catch_on_halt``
    a halt during the try block runs the catch child once, synchronously (halted if it
    returns RUNNING)."""

    ports = (input_port("catch_on_halt", bool, False, "If true, execute the catch child when "
                        "the node is halted during the try-block"),)
    __slots__ = ("_idx", "_in_catch", "_skipped")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._idx = 0
        self._skipped = 0
        self._in_catch = False

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        plan = self._plan or self._make_plan()
        n = len(plan)
        if n < 2:
            raise LogicError(f"[{self.name}]: TryCatch requires at least 2 children",
                             node_path=self.path, registration_id=self.registration_id)
        status = self.status
        if status is not RUNNING:
            if status is IDLE or status is SKIPPED:
                self._skipped = 0
                self._in_catch = False
            self.status = RUNNING  # set_status(RUNNING) inlined (hot path)
            if self._obs:
                self._notify(status, RUNNING)
        try_count = n - 1
        while not self._in_catch:
            if self._idx >= try_count:
                return self._tried()
            child, tick, _ = plan[self._idx]
            if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
                try:
                    st = tick()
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
                self._idx += 1
            elif st is RUNNING:
                return RUNNING
            else:
                self._not_succeeded(st)
        if plan[-1][0].execute_tick() is RUNNING:
            return RUNNING
        self.reset_children()
        self._idx = 0
        self._in_catch = False
        return FAILURE

    def _tried(self) -> NodeStatus:
        # every child of the try block succeeded (or was skipped)
        all_skipped = self._skipped == len(self.children) - 1
        self.reset_children()
        self._idx = 0
        self._skipped = 0
        return SKIPPED if all_skipped else SUCCESS

    def _not_succeeded(self, st: NodeStatus) -> None:
        # a child of the try block returned FAILURE, SKIPPED or (an error) IDLE
        if st is FAILURE:
            # BT.CPP re-enters tick() here: the catch child runs in the same tick
            self.reset_children()
            self._idx = 0
            self._in_catch = True
        elif st is SKIPPED:
            self._idx += 1
            self._skipped += 1
        else:
            raise self._idle_child()

    def halt(self) -> None:
        """Run the catch child first if ``catch_on_halt`` and the try block was active."""
        children = self.children
        status = self.status
        if not self._in_catch and status is not IDLE and status is not SKIPPED and \
                len(children) >= 2 and self.get_input("catch_on_halt", False):
            for index in range(len(children) - 1):
                self.halt_child(index)
            if children[-1].execute_tick() is RUNNING:
                self.halt_child(len(children) - 1)
        self._idx = 0
        self._skipped = 0
        self._in_catch = False
        super().halt()


_FLT_EPSILON = 1.1920928955078125e-07
_CHARS_INT_FULL = re.compile(r"-?[0-9]+\Z")


def _switch_int(text: str, enums: dict[str, int]) -> int | None:
    # std::from_chars<int> of the whole string (or a scripting enum), as SwitchNode does
    value = enums.get(text)
    if value is not None:
        return value
    if _CHARS_INT_FULL.match(text) is None:
        return None
    number = int(text)
    return number if -(2**31) <= number < 2**31 else None


def _switch_real(text: str, enums: dict[str, int]) -> float | None:
    # std::from_chars<double> of the whole string (or a scripting enum)
    value = enums.get(text)
    if value is not None:
        return float(value)
    found = T.DOUBLE_CHARS.match(text)
    if found is None or found.end() != len(text):
        return None
    number = float(text.split("(")[0])
    if math.isinf(number) and "inf" not in text.lower():
        return None  # out of range
    return number


def switch_cases_match(variable: str, case: str, enums: dict[str, int],
                       parsed: dict[str, tuple[int | None, float | None]] | None = None
                       ) -> bool:
    """BT.CPP ``CheckStringEquality``: the same string, else the same int (both parse
    completely, scripting enums count), else doubles at most FLT_EPSILON apart.

    ``parsed`` memoises each string's (int, double) parse for ``enums`` (a Switch node
    keeps one: its cases are usually literals, compared on every tick)."""
    if variable == case:
        return True
    if parsed is None:
        parsed = {}
    a, x = parsed.get(variable) or _switch_parse(variable, enums, parsed)
    b, y = parsed.get(case) or _switch_parse(case, enums, parsed)
    if a is not None and b is not None and a == b:
        return True
    return x is not None and y is not None and abs(x - y) <= _FLT_EPSILON


def _switch_parse(text: str, enums: dict[str, int],
                  parsed: dict[str, tuple[int | None, float | None]]
                  ) -> tuple[int | None, float | None]:
    if len(parsed) > 256:  # a variable taking ever new values: stay bounded
        parsed.clear()
    result = parsed[text] = (_switch_int(text, enums), _switch_real(text, enums))
    return result


class _Switch(ControlNode):
    """Tick the child of the first ``case_N`` equal to ``variable`` (compared as string,
    int or double), else the last child (default); halt a previously RUNNING branch when
    the match changes. Never sets itself RUNNING: its status is the child's."""

    NUM_CASES: ClassVar[int] = 0
    __slots__ = ("_case_keys", "_matches", "_parsed", "_running_child")

    def __init__(self, name: str, config: NodeConfig) -> None:
        super().__init__(name, config)
        self._running_child = -1
        self._case_keys = tuple(f"case_{i}" for i in range(1, self.NUM_CASES + 1))
        # string -> its (int, double) parse: the comparisons of every tick parse nothing
        self._parsed: dict[str, tuple[int | None, float | None]] = {}
        # variable -> the index it matches, when no case reads the blackboard (the cases
        # and the scripting enums are then fixed: so is the match of each value)
        constant = all(remapped_key(key, config.input_ports[key]) is None
                       for key in self._case_keys if key in config.input_ports)
        self._matches: dict[str, int] | None = {} if constant else None

    @classmethod
    def provided_ports(cls) -> tuple[PortInfo, ...]:
        """``variable`` and ``case_1`` .. ``case_N``, all strings."""
        return (input_port("variable", str),
                *(input_port(f"case_{i}", str) for i in range(1, cls.NUM_CASES + 1)))

    def tick(self) -> NodeStatus:
        """One step (see class docstring)."""
        children = self.children
        if len(children) != self.NUM_CASES + 1:
            raise LogicError("Wrong number of children in SwitchNode; must be (num_cases + "
                             "default)", node_path=self.path,
                             registration_id=self.registration_id)
        variable = self.get_input("variable", None)
        if variable is None:
            match = self.NUM_CASES
        else:
            matches = self._matches
            found = None if matches is None else matches.get(variable)
            match = self._find_case(variable) if found is None else found
        running = self._running_child
        if running != -1 and running != match:
            self.halt_child(running)
        plan = self._plan or self._make_plan()
        child, tick, _ = plan[match]
        if tick is not None:  # st = child.execute_tick(), inlined (ControlNode._plan)
            try:
                st = tick()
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
        if st is SKIPPED:
            self._running_child = -1
        elif st is RUNNING:
            self._running_child = match
        else:
            for node, inline, _ in plan:  # self.reset_children(), inlined (ControlNode._plan)
                cs = node.status
                if cs is not IDLE:
                    if inline is None or cs is RUNNING:
                        self.reset_children()  # this one and the rest: halts, observers
                        break
                    node.status = IDLE
            self._running_child = -1
        return st

    def _find_case(self, variable: str) -> int:
        # the index of the first case that matches (NUM_CASES: none, the default child)
        match = self.NUM_CASES
        enums = self.config.enums
        parsed = self._parsed
        for index, key in enumerate(self._case_keys):
            value = self.get_input(key, None)
            if value is not None and (value == variable or switch_cases_match(
                    variable, value, enums, parsed)):
                match = index
                break
        matches = self._matches
        if matches is not None:
            if len(matches) > 256:  # a variable taking ever new values: stay bounded
                matches.clear()
            matches[variable] = match
        return match

    def halt(self) -> None:
        """Forget the running branch and halt the children."""
        self._running_child = -1
        super().halt()


class Switch2(_Switch):
    """Switch with 2 cases and a default (3 children)."""

    NUM_CASES = 2
    __slots__ = ()


class Switch3(_Switch):
    """Switch with 3 cases and a default (4 children)."""

    NUM_CASES = 3
    __slots__ = ()


class Switch4(_Switch):
    """Switch with 4 cases and a default (5 children)."""

    NUM_CASES = 4
    __slots__ = ()


class Switch5(_Switch):
    """Switch with 5 cases and a default (6 children)."""

    NUM_CASES = 5
    __slots__ = ()


class Switch6(_Switch):
    """Switch with 6 cases and a default (7 children)."""

    NUM_CASES = 6
    __slots__ = ()
