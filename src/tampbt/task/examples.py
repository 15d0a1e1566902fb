"""Generated PDDL examples: blocksworld, typed pick-and-place, and an ADL variant.

Used by the built-in demo, the tests and ``bench/task_planning.py``. Each function returns
``(domain_text, problem_text)``; :func:`write_example` writes them into a folder.
"""

from __future__ import annotations

from pathlib import Path

BLOCKSWORLD_DOMAIN = """\
(define (domain blocksworld)
  (:requirements :strips)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
  (:action pick-up
    :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down
    :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack
    :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack
    :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
"""

PICK_PLACE_DOMAIN = """\
(define (domain pick-and-place)
  (:requirements :strips :typing)
  (:types robot movable region - object
          drink - movable)
  (:predicates (robot-at ?r - robot ?g - region)
               (in ?o - movable ?g - region)
               (holding ?r - robot ?o - movable)
               (hand-empty ?r - robot))
  (:action move
    :parameters (?r - robot ?from - region ?to - region)
    :precondition (robot-at ?r ?from)
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?to)))
  (:action pick
    :parameters (?r - robot ?o - movable ?g - region)
    :precondition (and (robot-at ?r ?g) (in ?o ?g) (hand-empty ?r))
    :effect (and (holding ?r ?o) (not (in ?o ?g)) (not (hand-empty ?r))))
  (:action place
    :parameters (?r - robot ?o - movable ?g - region)
    :precondition (and (robot-at ?r ?g) (holding ?r ?o))
    :effect (and (in ?o ?g) (hand-empty ?r) (not (holding ?r ?o)))))
"""

ADL_DOMAIN = """\
(define (domain tray-delivery)
  (:requirements :adl)
  (:types item place - object)
  (:predicates (at-item ?i - item ?p - place) (on-tray ?i - item) (tray-at ?p - place)
               (fragile ?i - item) (cracked ?i - item))
  (:action load
    :parameters (?i - item ?p - place)
    :precondition (and (at-item ?i ?p) (tray-at ?p))
    :effect (and (on-tray ?i) (not (at-item ?i ?p))))
  (:action carry
    :parameters (?from - place ?to - place)
    :precondition (and (tray-at ?from) (not (= ?from ?to)))
    :effect (and (tray-at ?to) (not (tray-at ?from))))
  (:action rush
    :parameters (?from - place ?to - place)
    :precondition (and (tray-at ?from) (not (= ?from ?to)))
    :effect (and (tray-at ?to) (not (tray-at ?from))
                 (forall (?i - item) (when (and (on-tray ?i) (fragile ?i)) (cracked ?i)))))
  (:action unload-all
    :parameters (?p - place)
    :precondition (and (tray-at ?p) (exists (?i - item) (on-tray ?i)))
    :effect (forall (?i - item)
              (when (on-tray ?i) (and (at-item ?i ?p) (not (on-tray ?i)))))))
"""


def blocksworld(n: int) -> tuple[str, str]:
    """Reverse a tower of ``n`` blocks (b1 on b2 ... on bn) into bn on ... on b1."""
    blocks = [f"b{i}" for i in range(1, n + 1)]
    init = [f"(on {blocks[i]} {blocks[i + 1]})" for i in range(n - 1)]
    init += [f"(ontable {blocks[-1]})", f"(clear {blocks[0]})", "(handempty)"]
    goal = [f"(on {blocks[i + 1]} {blocks[i]})" for i in range(n - 1)]
    problem = (
        f"(define (problem reverse-{n})\n  (:domain blocksworld)\n"
        f"  (:objects {' '.join(blocks)})\n"
        f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n"
    )
    return BLOCKSWORLD_DOMAIN, problem


def pick_and_place(n: int, regions: int = 3) -> tuple[str, str]:
    """Move ``n`` objects from region r1 to the last region with one robot."""
    objects = [f"o{i}" for i in range(1, n + 1)]
    regs = [f"r{i}" for i in range(1, regions + 1)]
    init = ["(robot-at rob r1)", "(hand-empty rob)"]
    init += [f"(in {o} {regs[i % (regions - 1)]})" for i, o in enumerate(objects)]
    goal = [f"(in {o} {regs[-1]})" for o in objects]
    problem = (
        f"(define (problem move-{n})\n  (:domain pick-and-place)\n"
        f"  (:objects rob - robot {' '.join(objects)} - movable {' '.join(regs)} - region)\n"
        f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n"
    )
    return PICK_PLACE_DOMAIN, problem


def tray_delivery() -> tuple[str, str]:
    """ADL: deliver items on a tray; rushing cracks fragile ones (conditional effects)."""
    problem = """\
(define (problem deliver)
  (:domain tray-delivery)
  (:objects cup plate vase - item kitchen table - place)
  (:init (tray-at kitchen) (at-item cup kitchen) (at-item plate kitchen)
         (at-item vase kitchen) (fragile vase))
  (:goal (and (forall (?i - item) (at-item ?i table))
              (not (cracked vase)))))
"""
    return ADL_DOMAIN, problem


def write_example(texts: tuple[str, str], folder: Path, stem: str) -> tuple[Path, Path]:
    """Write ``(domain, problem)`` texts as ``STEM-domain.pddl`` and ``STEM-problem.pddl``."""
    folder.mkdir(parents=True, exist_ok=True)
    domain = folder / f"{stem}-domain.pddl"
    problem = folder / f"{stem}-problem.pddl"
    domain.write_text(texts[0])
    problem.write_text(texts[1])
    return domain, problem
