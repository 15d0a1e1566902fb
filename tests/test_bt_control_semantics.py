"""Semantics of every built-in control node and decorator, without ../shared.

Written from BehaviorTree.CPP 4.x's documented behaviour (its node reference and the
conformance notes on 4.10.0): which children are ticked, in which order, on which tick,
what is returned and which running child is halted. Leaves are scripted: each call takes
the next status of its script (the last one repeats) and is logged as ``id:start``,
``id:run``, ``id:tick`` (conditions) or ``id:halt``, so a test can see exactly what the
engine did and a mutation of a control node (an inverted Fallback, a ReactiveSequence that
skips its earlier children) changes the log or the status.
"""

from __future__ import annotations

from typing import Any

import pytest

from tampbt.bt import Blackboard, ConditionNode, Factory, NodeStatus, StatefulActionNode, input_port
from tampbt.bt.status import FAILURE, RUNNING, SKIPPED, SUCCESS

S, F, R = SUCCESS, FAILURE, RUNNING


class Harness:
    """Scripts per leaf id, one cursor each, and the log of every call."""

    def __init__(self, scripts: dict[str, list[NodeStatus]]) -> None:
        self.scripts = scripts
        self.cursor: dict[str, int] = {}
        self.log: list[str] = []

    def call(self, leaf: str, kind: str) -> NodeStatus:
        script = self.scripts[leaf]
        n = self.cursor.get(leaf, 0)
        self.cursor[leaf] = n + 1
        self.log.append(f"{leaf}:{kind}")
        return script[min(n, len(script) - 1)]

    def take(self) -> list[str]:
        """The calls since the last ``take``."""
        out, self.log = self.log, []
        return out


class Act(StatefulActionNode):
    """Scripted asynchronous action: on_start and on_running each take a status."""

    ports = (input_port("id", str),)

    def __init__(self, name: str, config: Any, harness: Harness) -> None:
        super().__init__(name, config)
        self.harness = harness

    def on_start(self) -> NodeStatus:
        return self.harness.call(self.get_input("id"), "start")

    def on_running(self) -> NodeStatus:
        return self.harness.call(self.get_input("id"), "run")

    def on_halted(self) -> None:
        self.harness.log.append(f"{self.get_input('id')}:halt")


class Cond(ConditionNode):
    """Scripted condition."""

    ports = (input_port("id", str),)

    def __init__(self, name: str, config: Any, harness: Harness) -> None:
        super().__init__(name, config)
        self.harness = harness

    def tick(self) -> NodeStatus:
        return self.harness.call(self.get_input("id"), "tick")


class Run:
    """A tree over scripted leaves; ``tick`` gives (root status, calls made in that tick)."""

    def __init__(self, body: str, blackboard: Blackboard | None = None,
                 **scripts: list[NodeStatus]) -> None:
        self.harness = Harness(scripts)
        factory = Factory()
        factory.register(Act, "Act", harness=self.harness)
        factory.register(Cond, "Cond", harness=self.harness)
        self.blackboard = blackboard or Blackboard()
        self.tree = factory.create_tree_from_text(
            '<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">'
            f"{body}</BehaviorTree></root>", self.blackboard)

    def tick(self, once: bool = False) -> tuple[NodeStatus, list[str]]:
        """One root execution (``tick_exactly_once``), or ``tick_once`` with ``once``."""
        status = self.tree.tick_once() if once else self.tree.tick_exactly_once()
        return status, self.harness.take()

    def until_done(self, limit: int = 400, pause_s: float = 0.02) -> tuple[NodeStatus,
                                                                           list[str]]:
        """Tick (sleeping between ticks, woken early by timers) until not RUNNING."""
        calls: list[str] = []
        for _ in range(limit):
            status = self.tree.tick_once()
            calls += self.harness.take()
            if status is not RUNNING:
                return status, calls
            self.tree.sleep(pause_s)
        raise AssertionError(f"still RUNNING after {limit} ticks: {calls}")


def a(leaf: str) -> str:
    return f'<Act id="{leaf}"/>'


def c(leaf: str) -> str:
    return f'<Cond id="{leaf}"/>'


# ------------------------------------------------------------------------------ Sequence
def test_sequence_ticks_in_order_and_fails_at_the_first_failure() -> None:
    run = Run(f"<Sequence>{c('x')}{a('y')}{a('z')}</Sequence>", x=[S], y=[F], z=[S])
    assert run.tick() == (F, ["x:tick", "y:start"])  # z is never reached
    assert run.tick() == (F, ["x:tick", "y:start"])  # and it restarts from the first child


def test_sequence_succeeds_when_all_children_do() -> None:
    run = Run(f"<Sequence>{c('x')}{a('y')}</Sequence>", x=[S], y=[S])
    assert run.tick() == (S, ["x:tick", "y:start"])


def test_sequence_resumes_at_the_running_child_without_reticking_earlier_ones() -> None:
    run = Run(f"<Sequence>{c('x')}{a('y')}{a('z')}</Sequence>", x=[S], y=[R, S], z=[S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (S, ["y:run", "z:start"])
    assert run.tick() == (S, ["x:tick", "y:start", "z:start"])  # a new round


def test_sequence_with_memory_resumes_at_the_failed_child() -> None:
    run = Run(f"<SequenceWithMemory>{a('x')}{a('y')}</SequenceWithMemory>", x=[S], y=[F, S])
    assert run.tick(once=True) == (F, ["x:start", "y:start"])
    assert run.tick(once=True) == (S, ["y:start"])  # x is not run again


def test_sequence_with_memory_does_not_rewind_to_a_condition_either() -> None:
    run = Run(f"<SequenceWithMemory>{c('x')}{a('y')}</SequenceWithMemory>", x=[S], y=[F, S])
    assert run.tick(once=True) == (F, ["x:tick", "y:start"])
    assert run.tick(once=True) == (S, ["y:start"])


def test_sequence_with_memory_keeps_its_place_when_halted() -> None:
    run = Run(f"<SequenceWithMemory>{a('x')}{a('y')}</SequenceWithMemory>", x=[S], y=[R, S])
    assert run.tick(once=True) == (R, ["x:start", "y:start"])
    run.tree.halt_tree()
    assert run.harness.take() == ["y:halt"]
    assert run.tick(once=True) == (S, ["y:start"])


def test_sequence_with_memory_steps_one_child_per_execution() -> None:
    # a child that succeeded from IDLE makes it return RUNNING (with a wake-up)
    run = Run(f"<SequenceWithMemory>{c('x')}{c('y')}</SequenceWithMemory>", x=[S], y=[S])
    assert run.tick() == (R, ["x:tick"])
    assert run.tick() == (S, ["y:tick"])


# ---------------------------------------------------------------------- ReactiveSequence
def test_reactive_sequence_reticks_earlier_children_every_tick() -> None:
    run = Run(f"<ReactiveSequence>{c('x')}{a('y')}</ReactiveSequence>", x=[S], y=[R, R, S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (R, ["x:tick", "y:run"])
    assert run.tick() == (S, ["x:tick", "y:run"])


def test_reactive_sequence_halts_the_running_child_when_a_condition_fails() -> None:
    run = Run(f"<ReactiveSequence>{c('x')}{a('y')}{a('z')}</ReactiveSequence>",
              x=[S, S, F], y=[R], z=[S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (R, ["x:tick", "y:run"])
    assert run.tick() == (F, ["x:tick", "y:halt"])


def test_reactive_sequence_fails_at_the_first_failure() -> None:
    run = Run(f"<ReactiveSequence>{c('x')}{c('y')}{a('z')}</ReactiveSequence>",
              x=[S], y=[F], z=[S])
    assert run.tick() == (F, ["x:tick", "y:tick"])


def test_reactive_sequence_restarts_a_finished_asynchronous_sibling() -> None:
    # a RUNNING child halts every other one, the finished x included: x starts again
    run = Run(f"<ReactiveSequence>{a('x')}{a('y')}</ReactiveSequence>", x=[S, R], y=[R])
    assert run.tick() == (R, ["x:start", "y:start"])
    assert run.tick() == (R, ["x:start", "y:halt"])


# ------------------------------------------------------------------------------ Fallback
def test_fallback_stops_at_the_first_success() -> None:
    run = Run(f"<Fallback>{c('x')}{a('y')}{a('z')}</Fallback>", x=[F], y=[S], z=[S])
    assert run.tick() == (S, ["x:tick", "y:start"])


def test_fallback_succeeds_with_its_first_child_alone() -> None:
    run = Run(f"<Fallback>{c('x')}{a('y')}</Fallback>", x=[S], y=[S])
    assert run.tick() == (S, ["x:tick"])


def test_fallback_fails_when_every_child_fails() -> None:
    run = Run(f"<Fallback>{c('x')}{a('y')}</Fallback>", x=[F], y=[F])
    assert run.tick() == (F, ["x:tick", "y:start"])
    assert run.tick() == (F, ["x:tick", "y:start"])  # restarts from the first child


def test_fallback_resumes_at_the_running_child_and_is_not_reactive() -> None:
    run = Run(f"<Fallback>{c('x')}{a('y')}</Fallback>", x=[F, S], y=[R, S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (S, ["y:run"])  # x would succeed now, but it is not re-ticked


# ---------------------------------------------------------------------- ReactiveFallback
def test_reactive_fallback_preempts_the_running_child() -> None:
    run = Run(f"<ReactiveFallback>{c('x')}{a('y')}</ReactiveFallback>", x=[F, F, S], y=[R])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (R, ["x:tick", "y:run"])
    assert run.tick() == (S, ["x:tick", "y:halt"])


def test_reactive_fallback_restarts_a_failed_asynchronous_sibling() -> None:
    run = Run(f"<ReactiveFallback>{a('x')}{a('y')}</ReactiveFallback>", x=[F, R], y=[R])
    assert run.tick() == (R, ["x:start", "y:start"])
    assert run.tick() == (R, ["x:start", "y:halt"])


def test_reactive_fallback_fails_when_every_child_fails() -> None:
    run = Run(f"<ReactiveFallback>{c('x')}{a('y')}</ReactiveFallback>", x=[F], y=[R, F])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (F, ["x:tick", "y:run"])


# ------------------------------------------------------------------------------ Parallel
def test_parallel_by_default_needs_all_successes_and_skips_finished_children() -> None:
    run = Run(f"<Parallel>{a('x')}{a('y')}</Parallel>", x=[R, S], y=[R, R, S])
    assert run.tick() == (R, ["x:start", "y:start"])
    assert run.tick() == (R, ["x:run", "y:run"])
    assert run.tick() == (S, ["y:run"])  # x finished: not ticked again


def test_parallel_success_count_returns_at_once_and_halts_the_rest() -> None:
    run = Run(f'<Parallel success_count="1">{a("x")}{a("y")}</Parallel>', x=[R, S], y=[R])
    assert run.tick() == (R, ["x:start", "y:start"])
    assert run.tick() == (S, ["x:run", "y:halt"])  # y is not ticked after x succeeded


def test_parallel_first_failure_fails_before_later_children() -> None:
    run = Run(f"<Parallel>{a('x')}{a('y')}{a('z')}</Parallel>", x=[R], y=[F], z=[S])
    assert run.tick() == (F, ["x:start", "y:start", "x:halt"])


def test_parallel_fails_as_soon_as_success_is_impossible() -> None:
    run = Run(f'<Parallel success_count="3" failure_count="3">{a("x")}{a("y")}{a("z")}'
              "</Parallel>", x=[R, F], y=[R], z=[R])
    assert run.tick() == (R, ["x:start", "y:start", "z:start"])
    status, calls = run.tick()
    assert status is F and calls[0] == "x:run" and "y:run" not in calls


def test_parallel_negative_thresholds_count_from_the_number_of_children() -> None:
    # -2 with three children: two successes succeed, two failures fail
    run = Run(f'<Parallel success_count="-2" failure_count="-2">{a("x")}{a("y")}{a("z")}'
              "</Parallel>", x=[F], y=[R, S], z=[S])
    assert run.tick() == (R, ["x:start", "y:start", "z:start"])
    assert run.tick() == (S, ["y:run"])
    run = Run(f'<Parallel success_count="-2" failure_count="-2">{a("x")}{a("y")}{a("z")}'
              "</Parallel>", x=[F], y=[R, F], z=[R])
    assert run.tick() == (R, ["x:start", "y:start", "z:start"])
    status, calls = run.tick()
    assert status is F and calls[:1] == ["y:run"]


def test_parallel_all_waits_for_every_child_then_counts_failures() -> None:
    run = Run(f'<ParallelAll max_failures="1">{a("x")}{a("y")}</ParallelAll>', x=[F], y=[R, S])
    assert run.tick() == (R, ["x:start", "y:start"])  # x failed; y still runs
    assert run.tick() == (F, ["y:run"])
    run = Run(f'<ParallelAll max_failures="2">{a("x")}{a("y")}</ParallelAll>', x=[F], y=[R, S])
    assert run.tick() == (R, ["x:start", "y:start"])
    assert run.tick() == (S, ["y:run"])  # one failure is tolerated


# ----------------------------------------------------------------- IfThenElse, WhileDoElse
def test_if_then_else_checks_the_condition_only_when_starting() -> None:
    run = Run(f"<IfThenElse>{c('x')}{a('y')}{a('z')}</IfThenElse>", x=[S, F], y=[R, S], z=[S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (S, ["y:run"])  # x is not re-evaluated while 'then' runs
    assert run.tick() == (S, ["x:tick", "z:start"])  # now false: the 'else' branch


def test_if_then_else_branch_status_is_returned() -> None:
    run = Run(f"<IfThenElse>{c('x')}{a('y')}{a('z')}</IfThenElse>", x=[S], y=[F], z=[S])
    assert run.tick() == (F, ["x:tick", "y:start"])


def test_if_then_without_else_fails_when_the_condition_fails() -> None:
    run = Run(f"<IfThenElse>{c('x')}{a('y')}</IfThenElse>", x=[F], y=[S])
    assert run.tick() == (F, ["x:tick"])


def test_while_do_else_rechecks_the_condition_and_switches_branches() -> None:
    run = Run(f"<WhileDoElse>{c('x')}{a('y')}{a('z')}</WhileDoElse>",
              x=[S, S, F], y=[R], z=[R, S])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (R, ["x:tick", "y:run"])
    assert run.tick() == (R, ["x:tick", "y:halt", "z:start"])
    assert run.tick() == (S, ["x:tick", "z:run"])


def test_while_do_without_else_fails_when_the_condition_fails() -> None:
    run = Run(f"<WhileDoElse>{c('x')}{a('y')}</WhileDoElse>", x=[S, F], y=[R])
    assert run.tick() == (R, ["x:tick", "y:start"])
    assert run.tick() == (F, ["x:tick", "y:halt"])


def test_switch_without_its_variable_runs_the_default_branch() -> None:
    # BT.CPP 4.10: a variable that is not on the blackboard matches no case (the traces
    # in tests/data/btcpp-cases check the rest of Switch)
    run = Run('<Switch2 variable="{v}" case_1="a" case_2="b">'
              f"{a('x')}{a('y')}{a('z')}</Switch2>", x=[S], y=[S], z=[S])
    assert run.tick() == (S, ["z:start"])


# ---------------------------------------------------------------------------- decorators
@pytest.mark.parametrize(("decorator", "child", "expected"), [
    ("Inverter", S, F), ("Inverter", F, S),
    ("ForceSuccess", F, S), ("ForceSuccess", S, S),
    ("ForceFailure", S, F), ("ForceFailure", F, F),
])
def test_status_decorators(decorator: str, child: NodeStatus, expected: NodeStatus) -> None:
    run = Run(f"<{decorator}>{a('x')}</{decorator}>", x=[child])
    assert run.tick() == (expected, ["x:start"])
    assert run.tick() == (expected, ["x:start"])  # the child was reset: started again


@pytest.mark.parametrize("decorator", ["Inverter", "ForceSuccess", "ForceFailure"])
def test_status_decorators_pass_running_through(decorator: str) -> None:
    run = Run(f"<{decorator}>{a('x')}</{decorator}>", x=[R, R])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (R, ["x:run"])


def test_repeat_runs_the_child_num_cycles_times() -> None:
    run = Run(f'<Repeat num_cycles="3">{a("x")}</Repeat>', x=[S])
    assert run.tick(once=True) == (S, ["x:start"] * 3)


def test_repeat_stops_at_a_failure() -> None:
    run = Run(f'<Repeat num_cycles="5">{a("x")}</Repeat>', x=[S, F, S])
    assert run.tick(once=True) == (F, ["x:start", "x:start"])


def test_repeat_restarts_an_asynchronous_child_in_the_same_tick() -> None:
    run = Run(f'<Repeat num_cycles="2">{a("x")}</Repeat>', x=[R, S, R, S])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (R, ["x:run", "x:start"])
    assert run.tick() == (S, ["x:run"])


def test_retry_until_successful_retries_up_to_num_attempts() -> None:
    run = Run(f'<RetryUntilSuccessful num_attempts="3">{a("x")}</RetryUntilSuccessful>',
              x=[F, F, S])
    assert run.tick(once=True) == (S, ["x:start"] * 3)
    run = Run(f'<RetryUntilSuccessful num_attempts="3">{a("x")}</RetryUntilSuccessful>',
              x=[F])
    assert run.tick(once=True) == (F, ["x:start"] * 3)  # exactly three attempts


def test_retry_restarts_an_asynchronous_child_and_stops_after_num_attempts() -> None:
    run = Run(f'<RetryUntilSuccessful num_attempts="3">{a("x")}</RetryUntilSuccessful>',
              x=[R, F] * 4)
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (R, ["x:run", "x:start"])  # failed after RUNNING: retried at once
    assert run.tick() == (R, ["x:run", "x:start"])
    assert run.tick() == (F, ["x:run"])  # the third failure ends it


def test_retry_one_attempt_per_execution_with_a_synchronous_child() -> None:
    run = Run(f'<RetryUntilSuccessful num_attempts="3">{a("x")}</RetryUntilSuccessful>',
              x=[F, S])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (S, ["x:start"])


def test_keep_running_until_failure() -> None:
    run = Run(f"<KeepRunningUntilFailure>{a('x')}</KeepRunningUntilFailure>", x=[S, S, F])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (R, ["x:start"])  # the child was reset after its success
    assert run.tick() == (F, ["x:start"])


def test_timeout_lets_a_child_finish_in_time() -> None:
    run = Run(f'<Timeout msec="600000">{a("x")}</Timeout>', x=[R, S])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (S, ["x:run"])


def test_timeout_zero_never_fires() -> None:
    run = Run(f'<Timeout msec="0">{a("x")}</Timeout>', x=[R])
    for _ in range(5):
        assert run.tick()[0] is R
        run.tree.sleep(0.002)


def test_timeout_halts_the_child_and_fails() -> None:
    run = Run(f'<Timeout msec="30">{a("x")}</Timeout>', x=[R])
    status, calls = run.until_done()
    assert status is F
    assert calls[0] == "x:start" and calls[-1] == "x:halt" and calls.count("x:halt") == 1


def test_delay_does_not_tick_the_child_before_the_delay() -> None:
    run = Run(f'<Delay delay_msec="600000">{a("x")}</Delay>', x=[S])
    for _ in range(3):
        assert run.tick() == (R, [])


def test_delay_ticks_the_child_after_the_delay() -> None:
    run = Run(f'<Delay delay_msec="20">{a("x")}</Delay>', x=[S])
    assert run.until_done() == (S, ["x:start"])


def test_run_once_then_skip() -> None:
    run = Run(f"<RunOnce>{a('x')}</RunOnce>", x=[R, S])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (S, ["x:run"])
    assert run.tick() == (SKIPPED, [])
    run.tree.halt_tree()  # does not re-arm it
    assert run.tick() == (SKIPPED, [])


def test_run_once_remembers_the_status() -> None:
    run = Run(f'<RunOnce then_skip="false">{a("x")}</RunOnce>', x=[F, S])
    assert run.tick() == (F, ["x:start"])
    assert run.tick() == (F, [])
    assert run.tick() == (F, [])


def _bb(**values: object) -> Blackboard:
    bb = Blackboard()
    for key, value in values.items():
        bb.set(key, value)
    return bb


@pytest.mark.parametrize(("go", "otherwise", "expected", "calls"), [
    (True, "FAILURE", S, ["x:start"]),
    (False, "FAILURE", F, []),
    (False, "SUCCESS", S, []),
    (False, "SKIPPED", SKIPPED, []),
])
def test_precondition_node(go: bool, otherwise: str, expected: NodeStatus,
                           calls: list[str]) -> None:
    run = Run(f'<Precondition if="go" else="{otherwise}">{a("x")}</Precondition>',
              _bb(go=go), x=[S])
    assert run.tick() == (expected, calls)


def test_precondition_node_checks_only_when_starting() -> None:
    run = Run(f'<Precondition if="go" else="FAILURE">{a("x")}</Precondition>', _bb(go=True),
              x=[R, S])
    assert run.tick() == (R, ["x:start"])
    run.blackboard.set("go", False)
    assert run.tick() == (S, ["x:run"])  # the running child goes on
    assert run.tick() == (F, [])  # a new start checks again


@pytest.mark.parametrize(("attribute", "expected"), [
    ("_skipIf", SKIPPED), ("_successIf", S), ("_failureIf", F)])
def test_precondition_attributes_decide_without_ticking(attribute: str,
                                                        expected: NodeStatus) -> None:
    run = Run(f'<Act id="x" {attribute}="flag"/>', _bb(flag=True), x=[S])
    assert run.tick() == (expected, [])
    run.blackboard.set("flag", False)
    assert run.tick() == (S, ["x:start"])


def test_failure_if_is_checked_before_success_if_and_skip_if() -> None:
    run = Run('<Act id="x" _skipIf="flag" _successIf="flag" _failureIf="flag"/>',
              _bb(flag=True), x=[S])
    assert run.tick() == (F, [])
    run = Run('<Act id="x" _skipIf="flag" _successIf="flag"/>', _bb(flag=True), x=[S])
    assert run.tick() == (S, [])


def test_precondition_attributes_are_not_rechecked_while_running() -> None:
    run = Run('<Act id="x" _failureIf="stop"/>', _bb(stop=False), x=[R, R, S])
    assert run.tick() == (R, ["x:start"])
    run.blackboard.set("stop", True)
    assert run.tick() == (R, ["x:run"])
    assert run.tick() == (S, ["x:run"])


def test_while_halts_a_running_node_when_it_turns_false() -> None:
    run = Run('<Act id="x" _while="go"/>', _bb(go=True), x=[R])
    assert run.tick() == (R, ["x:start"])
    assert run.tick() == (R, ["x:run"])
    run.blackboard.set("go", False)
    assert run.tick() == (SKIPPED, ["x:halt"])


def test_skipped_children_are_passed_over_by_a_sequence() -> None:
    run = Run(f'<Sequence><Act id="x" _skipIf="true"/>{a("y")}</Sequence>', x=[F], y=[S])
    assert run.tick() == (S, ["y:start"])
    run = Run(f'<Fallback><Act id="x" _skipIf="true"/>{a("y")}</Fallback>', x=[S], y=[F])
    assert run.tick() == (F, ["y:start"])
