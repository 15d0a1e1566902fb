"""Per-state forbids (tampbt.task.forbid) on growing tasks: their size, and what they cost
the planner against the global forbid and no forbid, side by side in one run.

Families (generated, seeded: the same tasks on every run), in the style of the built-in
scenarios' domains (src/tampbt/scenarios/tasks/):

* ``bartender``: bartender_domain.pddl, one robot, ``n`` drinks spread over ``n // 3 + 3``
  places, each to be carried to the next place;
* ``tower``: tower_domain.pddl (blocks on regions), ``n`` blocks on the table to be
  stacked on the tower's base: fluent atoms grow as ``n**2`` (a block on any block's top).

Per task the forbidden (action, state) pairs are ``k`` steps of the unforbidden plan (seeded
pick, the last step left out), each forbidden in the state where the plan applies it, as the
manager forbids a step whose motion failed. Variants, per ``k`` in 1, 5, 20:

* ``none``: the task as it is (the baseline every ratio divides by);
* ``state``: ``forbid_in_states`` (the manager's encoding with ``ff`` and ``lama-first``);
* ``global``: ``forbid_actions`` on the same actions (forbidden in every state, the old
  behaviour; often unsolvable, which the table says).

Each is timed through tampbt's path (``solve``: translate, search, validate, shorten) with
the default ``ff`` backend, and, as the peer, Fast Downward's own driver (lazy greedy hFF)
on the same planner files. Rounds interleave every variant, so a load change hits all alike;
ratios to ``none`` of the same run are what to read. Size: state literals (fluent atoms per
state description, times ``k``) and bytes the forbid adds to the planner's domain and
problem. Results go to bench/results/forbid.json.

    python bench/forbid.py [--quick] [--repeat 1] [--families bartender tower] [--sizes N ...]
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tampbt.task import Plan, PlanningTask, PlanStatus, load_task, solve
from tampbt.task.forbid import StateForbid, fluent_atoms, forbid_actions, forbid_in_states
from tampbt.task.planners import LAZY_GREEDY_FF_SEARCH, fast_downward_driver

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "src" / "tampbt" / "scenarios" / "tasks"
RESULTS = ROOT / "bench" / "results"
FORBIDS = (1, 5, 20)
SIZES = {"bartender": (10, 20, 40, 70), "tower": (6, 10, 16, 22)}
QUICK_SIZES = {"bartender": (10, 20), "tower": (6, 10)}
SEED = 0


def bartender(n: int) -> str:
    """Problem text: ``n`` drinks over ``n // 3 + 3`` places, each one place further on."""
    places = [f"p{i}" for i in range(1, n // 3 + 3)]
    drinks = [f"d{i}" for i in range(1, n + 1)]
    init = ["(robot-at rob start)", "(hand-empty rob)"]
    init += [f"(on {d} {places[i % len(places)]})" for i, d in enumerate(drinks)]
    goal = [f"(on {d} {places[(i + 1) % len(places)]})" for i, d in enumerate(drinks)]
    return (f"(define (problem bartender-{n}) (:domain bartender)\n"
            f"  (:objects rob - robot {' '.join(drinks)} - drink start {' '.join(places)}"
            f" - place)\n  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n")


def tower(n: int) -> str:
    """Problem text: ``n`` blocks on the table, to b1 on the base, b2 on b1 ... bn on top."""
    blocks = [f"b{i}" for i in range(1, n + 1)]
    tops = [f"on_{b}" for b in blocks]
    init = ["(hand-empty panda)"] + [f"(on {b} table) (clear {b})" for b in blocks]
    init += [f"(top-of {t} {b})" for t, b in zip(tops, blocks, strict=True)]
    goal = [f"(on {blocks[0]} tower_base)"]
    goal += [f"(on {blocks[i + 1]} {tops[i]})" for i in range(n - 1)]
    return (f"(define (problem tower-{n}) (:domain tower)\n"
            f"  (:objects panda - robot {' '.join(blocks)} - block table tower_base - surface"
            f" {' '.join(tops)} - top)\n  (:init {' '.join(init)})\n"
            f"  (:goal (and {' '.join(goal)})))\n")


PROBLEMS = {"bartender": ("bartender_domain.pddl", bartender),
            "tower": ("tower_domain.pddl", tower)}


def state_forbids(task: PlanningTask, plan: Plan, k: int) -> list[StateForbid]:
    """``k`` steps of ``plan`` (seeded pick, plan order), each in the state it is applied in.

    Never the last step: its state is the only one from which that action reaches the goal
    (everything else in place), so forbidding it there leaves no plan by construction."""
    steps = set(random.Random(SEED).sample(range(len(plan) - 1), min(k, len(plan) - 1)))
    state, out = task.init, []
    for index, action in enumerate(plan.actions):
        if index in steps:
            out.append(StateForbid(action, state))
        state = task.apply(state, action)
    return out


def _cpu_s() -> float:
    """CPU time of this process and its finished children (the planner's processes): what
    a loaded machine does not inflate, unlike the wall clock."""
    own, kids = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                     resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _tampbt(task: PlanningTask, timeout: float) -> dict:
    start, cpu = time.perf_counter(), _cpu_s()
    result = solve(task, timeout_s=timeout)  # default backend (ff), validated inside
    return {"wall_s": time.perf_counter() - start, "cpu_s": _cpu_s() - cpu,
            "search_s": result.search_time_s,
            "status": str(result.status), "length": len(result.plan) if result.plan else None}


def _raw(task: PlanningTask, folder: Path, timeout: float) -> dict:
    """Fast Downward's driver (translate + lazy greedy hFF) on the planner files."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "domain.pddl").write_text(task.planner_domain_text)
    (folder / "problem.pddl").write_text(task.planner_problem_text)
    start, cpu = time.perf_counter(), _cpu_s()
    try:
        run = subprocess.run([sys.executable, str(fast_downward_driver()), "domain.pddl",
                              "problem.pddl", "--search", LAZY_GREEDY_FF_SEARCH], cwd=folder,
                             capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"wall_s": timeout, "cpu_s": None, "status": "timeout", "length": None}
    wall, cpu = time.perf_counter() - start, _cpu_s() - cpu
    plan = folder / "sas_plan"
    if plan.exists():
        length = len(Plan.parse(plan.read_text()))
        plan.unlink()
        return {"wall_s": wall, "cpu_s": cpu, "status": str(PlanStatus.SOLVED),
                "length": length}
    status = str(PlanStatus.UNSOLVABLE) if run.returncode in (11, 12) else f"rc {run.returncode}"
    return {"wall_s": wall, "cpu_s": cpu, "status": status, "length": None}


def _median(runs: list[dict]) -> dict:
    cell = dict(runs[0])
    cell["wall_s"] = statistics.median(r["wall_s"] for r in runs)
    cell["walls_s"] = [round(r["wall_s"], 3) for r in runs]
    if all(r["cpu_s"] is not None for r in runs):
        cell["cpu_s"] = statistics.median(r["cpu_s"] for r in runs)
    return cell


def measure(family: str, n: int, repeat: int, timeout: float, tmp: Path) -> dict:
    """One task: the size of each forbid and every variant's time, interleaved in rounds."""
    domain_name, make = PROBLEMS[family]
    folder = tmp / f"{family}-{n}"
    folder.mkdir(parents=True)
    (folder / "problem.pddl").write_text(make(n))
    task = load_task(TASKS / domain_name, folder / "problem.pddl")
    first = solve(task, timeout_s=timeout)
    if first.plan is None:
        raise SystemExit(f"{family} {n}: no plan without forbids ({first.message})")
    start = time.perf_counter()
    fluents = fluent_atoms(task)
    fluent_s = time.perf_counter() - start
    variants: dict[str, PlanningTask] = {"none": task}
    sizes: dict[str, dict] = {}
    base_bytes = len(task.planner_domain_text) + len(task.planner_problem_text)
    for k in FORBIDS:
        forbids = state_forbids(task, first.plan, k)
        start = time.perf_counter()
        variants[f"state-{k}"] = forbid_in_states(task, [], forbids, fluents)
        build_s = time.perf_counter() - start
        actions = list(dict.fromkeys(f.action for f in forbids))  # once each
        variants[f"global-{k}"] = forbid_actions(task, actions)
        sizes[str(k)] = {
            "pairs": len(forbids), "actions": len(actions),
            "literals": len(forbids) * len(fluents),
            "state_bytes": len(variants[f"state-{k}"].planner_domain_text)
            + len(variants[f"state-{k}"].planner_problem_text) - base_bytes,
            "global_bytes": len(variants[f"global-{k}"].planner_domain_text)
            + len(variants[f"global-{k}"].planner_problem_text) - base_bytes,
            "build_s": build_s}
    runs: dict[str, list[dict]] = {f"{who}:{name}": [] for name in variants
                                   for who in ("tampbt", "raw")}
    for _ in range(repeat):
        for name, variant in variants.items():
            runs[f"tampbt:{name}"].append(_tampbt(variant, timeout))
            runs[f"raw:{name}"].append(_raw(variant, folder / name, timeout))
    cells = {key: _median(done) for key, done in runs.items()}
    ratios: dict[str, dict] = {}
    for clock in ("cpu_s", "wall_s"):
        for who in ("tampbt", "raw"):
            base = cells[f"{who}:none"][clock]
            ratios[f"{who}_{clock}"] = {
                name: cells[f"{who}:{name}"][clock] / base
                if base and cells[f"{who}:{name}"][clock] is not None else None
                for name in variants if name != "none"}
    return {"family": family, "n": n, "objects": len(task.objects),
            "fluent_atoms": len(fluents), "fluent_atoms_s": fluent_s,
            "plan_length": len(first.plan), "sizes": sizes, "cells": cells, "ratios": ratios}


def _status(cell: dict) -> str:
    return "" if cell["status"] == str(PlanStatus.SOLVED) else "u" \
        if cell["status"] == str(PlanStatus.UNSOLVABLE) else "!"


def print_tables(rows: list[dict]) -> None:
    print("\nsize of the per-state forbid (k pairs): state literals / KiB added to the "
          "planner's files (global forbid of the same actions: KiB)")
    head = f"{'task':<14}{'fluents':>8}" + "".join(f"{f'k={k}':>22}" for k in FORBIDS)
    print(head)
    print("-" * len(head))
    for row in rows:
        line = f"{row['family'] + ' ' + str(row['n']):<14}{row['fluent_atoms']:>8}"
        for k in FORBIDS:
            size = row["sizes"][str(k)]
            text = (f"{size['literals']}/{size['state_bytes'] / 1024:.0f} "
                    f"({size['global_bytes'] / 1024:.1f})")
            line += f"{text:>22}"
        print(line)
    for clock, what in (("cpu_s", "CPU time (planner processes included; load-independent)"),
                        ("wall_s", "wall time")):
        print(f"\nplanning {what}: the baseline in s, then ratios to it in the same run "
              "(tampbt ff | raw Fast Downward); u: proven unsolvable, !: other failure")
        names = [f"{v}-{k}" for k in FORBIDS for v in ("state", "global")]
        head = f"{'task':<14}{'none s':>14}" + "".join(f"{n:>14}" for n in names)
        print(head)
        print("-" * len(head))
        for row in rows:
            cells = row["cells"]
            none = f"{_seconds(cells['tampbt:none'], clock)}|{_seconds(cells['raw:none'], clock)}"
            line = f"{row['family'] + ' ' + str(row['n']):<14}{none:>14}"
            for name in names:
                text = "|".join(_ratio(row["ratios"][f"{who}_{clock}"][name],
                                       cells[f"{who}:{name}"]) for who in ("tampbt", "raw"))
                line += f"{text:>14}"
            print(line)


def _seconds(cell: dict, clock: str) -> str:
    return "-" if cell.get(clock) is None else f"{cell[clock]:.2f}"


def _ratio(ratio: float | None, cell: dict) -> str:
    return (f"{ratio:.1f}" if ratio is not None else "-") + _status(cell)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the two smallest sizes only")
    parser.add_argument("--repeat", type=int, default=1, help="rounds (median kept)")
    parser.add_argument("--families", nargs="+", default=list(PROBLEMS), choices=list(PROBLEMS))
    parser.add_argument("--sizes", type=int, nargs="+", metavar="N",
                        help="these sizes for every family chosen (default: per family)")
    parser.add_argument("--timeout", type=float, default=60.0, help="per planner run, s")
    parser.add_argument("--note", default="", help="stored in the JSON (which code ran)")
    parser.add_argument("--out", type=Path, default=RESULTS / "forbid.json",
                        help="where the JSON goes (default bench/results/forbid.json)")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    if args.sizes and min(args.sizes) < 3:
        parser.error(f"--sizes must be at least 3, got {min(args.sizes)}")
    rows = []
    with tempfile.TemporaryDirectory(prefix="tampbt-bench-forbid-") as tmp:
        for family in args.families:
            for n in args.sizes or (QUICK_SIZES if args.quick else SIZES)[family]:
                start = time.perf_counter()
                rows.append(measure(family, n, args.repeat, args.timeout, Path(tmp)))
                print(f"  {family} {n} done ({time.perf_counter() - start:.1f} s)",
                      file=sys.stderr, flush=True)
    print_tables(rows)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"machine": platform.platform(), "note": args.note,
                                    "repeat": args.repeat,
                                    "forbids": FORBIDS, "seed": SEED, "rows": rows},
                                   indent=1))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
