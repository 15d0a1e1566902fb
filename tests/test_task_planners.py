"""The ``ff`` backend: EHC first, bounded, then lazy greedy search (planners.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampbt.task import Plan, PlanStatus, load_task, solve, validate_plan
from tampbt.task.examples import blocksworld, pick_and_place, write_example
from tampbt.task.planners import (
    EHC_BOUND_FRACTION,
    EHC_MIN_BOUND_S,
    _fast_downward,
    ff_search,
)

# Helpful actions (the relaxed plan trap, fin) lead EHC into a dead end: trap deletes r,
# which the relaxation cannot see. The real plan takes the detour safe1, safe2.
TRAP_DOMAIN = """\
(define (domain trap)
  (:requirements :strips)
  (:predicates (s) (r) (p) (q) (g))
  (:action trap :parameters () :precondition (s) :effect (and (p) (not (s)) (not (r))))
  (:action fin :parameters () :precondition (and (p) (r)) :effect (g))
  (:action safe1 :parameters () :precondition (s) :effect (q))
  (:action safe2 :parameters () :precondition (q) :effect (p)))
"""
TRAP_PROBLEM = "(define (problem t) (:domain trap) (:init (s) (r)) (:goal (g)))\n"


def _task(tmp_path: Path, texts: tuple[str, str], stem: str = "t"):
    domain, problem = write_example(texts, tmp_path, stem)
    return load_task(domain, problem)


def test_ehc_finds_the_plan_on_small_tasks(tmp_path: Path) -> None:
    result = solve(_task(tmp_path, blocksworld(6)), "ff")
    assert result.status is PlanStatus.SOLVED
    assert result.message.startswith("enforced hill-climbing")
    assert "took over" not in result.message
    assert result.plan is not None and len(result.plan) == 12  # optimal: 2 moves a block


def test_dead_end_of_ehc_falls_back_to_a_complete_search(tmp_path: Path) -> None:
    task = _task(tmp_path, (TRAP_DOMAIN, TRAP_PROBLEM))
    result = solve(task, "ff")
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plan == Plan.parse("(safe1)\n(safe2)\n(fin)")
    assert "enforced hill-climbing failed; lazy greedy" in result.message


def test_unsolvable_after_ehc_fails_is_proven_by_the_fallback(tmp_path: Path) -> None:
    # Without the detour a relaxed plan still exists, so only the search can tell.
    domain = "\n".join(line for line in TRAP_DOMAIN.splitlines() if "safe" not in line) + ")\n"
    task = _task(tmp_path, (domain, TRAP_PROBLEM))
    result = solve(task, "ff")
    assert result.status is PlanStatus.UNSOLVABLE, result.message
    assert "exhausted" in result.message


def test_bound_reached_hands_over_to_lazy_greedy(tmp_path: Path) -> None:
    # A zero bound stops EHC at once, so the orchestration is tested on a small task.
    task = _task(tmp_path, pick_and_place(4))
    backend = _fast_downward("ff", lambda _translate_s: ff_search(0.0))
    result = backend(task, 30.0)
    assert result.status is PlanStatus.SOLVED, result.message
    assert "hit its time bound; lazy greedy best-first search took over" in result.message
    assert result.plan is not None
    validate_plan(task, result.plan)


def test_the_bound_grows_with_the_translation_time() -> None:
    assert f"max_time={EHC_MIN_BOUND_S:.3f}" in ff_search(EHC_MIN_BOUND_S)
    assert f"max_time={EHC_BOUND_FRACTION * 20:.3f}" in ff_search(EHC_BOUND_FRACTION * 20)
    assert ff_search(1.0).index("ehc(") < ff_search(1.0).index("lazy_greedy(")


@pytest.mark.parametrize("n", [8, 16])
def test_either_phase_gives_a_valid_plan(tmp_path: Path, n: int) -> None:
    task = _task(tmp_path, pick_and_place(n), f"pp{n}")
    ehc = solve(task, "ff")
    lazy = _fast_downward("ff", lambda _t: ff_search(0.0))(task, 30.0)
    assert ehc.plan is not None and lazy.plan is not None
    validate_plan(task, ehc.plan)
    validate_plan(task, lazy.plan)
    assert len(ehc.plan) >= 2 * n and len(lazy.plan) >= 2 * n  # a pick and a place each
