"""Task planning benchmark: every backend side by side with raw Fast Downward, one run.

Families: blocksworld (tower reversal, n blocks), pick-and-place (n objects, 3 regions) and
random blocksworld (n blocks, random towers to random towers, seeded: the same tasks on
every run). Per task it times the full tampbt path of each backend (read + check + plan +
validate + shorten) and Fast Downward's own driver script on the same normalised files:

* ``raw-lazy``: lazy greedy search with hFF and preferred operators (``ff``'s fallback,
  and the reference ``ff`` is held to: ``ff / raw-lazy`` is printed);
* ``raw-ff``: FF as published (unbounded EHC, then eager greedy search);
* ``raw-lama``: LAMA, first plan.

Besides the backends, ``tb-lazy`` is tampbt's own path (same translation, validation and
shortening as ``ff``) with the lazy greedy search alone: ``ff / tb-lazy`` is what running
EHC first costs, free of the driver's own start-up (two more Python processes, which a
loaded machine makes slow).

Cells are measured in rounds (every configuration once per round), so a change in machine
load hits all columns alike. Every plan, raw ones included, is validated. Results go to
bench/results/task_planning.json.

    python bench/task_planning.py [--repeat 3] [--quick] [--families random-blocksworld]
"""

from __future__ import annotations

import argparse
import itertools
import json
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tampbt.task import InvalidPlanError, Plan, PlanStatus, load_task, solve, validate_plan
from tampbt.task.examples import BLOCKSWORLD_DOMAIN, blocksworld, pick_and_place, write_example
from tampbt.task.planners import (
    FF_CLASSIC_SEARCH,
    LAMA_FIRST_SEARCH,
    LAZY_GREEDY_FF_SEARCH,
    _fast_downward,
    fast_downward_driver,
)
from tampbt.task.shorten import shorten_plan

RESULTS = Path(__file__).resolve().parent / "results"
BACKENDS = ("ff", "lama-first", "pyperplan")
TB_LAZY = _fast_downward("tb-lazy", LAZY_GREEDY_FF_SEARCH)
RAW = {"raw-lazy": LAZY_GREEDY_FF_SEARCH, "raw-ff": FF_CLASSIC_SEARCH,
       "raw-lama": LAMA_FIRST_SEARCH}
PYPERPLAN_MAX_BLOCKS = 20  # pure Python: minutes beyond this
RANDOM_SEEDS = (1, 2, 3)


def _towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    """Random towers, bottom block first: each block starts a tower or tops one (70%)."""
    order = list(blocks)
    rng.shuffle(order)
    towers: list[list[str]] = []
    for block in order:
        if towers and rng.random() < 0.7:
            rng.choice(towers).append(block)
        else:
            towers.append([block])
    return towers


def random_blocksworld(n: int, seed: int) -> tuple[str, str]:
    """``n`` blocks from random towers to random towers; the same text for the same seed."""
    rng = random.Random(seed)
    blocks = [f"b{i}" for i in range(1, n + 1)]
    init, goal = [], []
    for tower in _towers(blocks, rng):
        init.append(f"(ontable {tower[0]})")
        init += [f"(on {upper} {lower})" for lower, upper in itertools.pairwise(tower)]
        init.append(f"(clear {tower[-1]})")
    init.append("(handempty)")
    for tower in _towers(blocks, rng):
        goal.append(f"(ontable {tower[0]})")
        goal += [f"(on {upper} {lower})" for lower, upper in itertools.pairwise(tower)]
    problem = (
        f"(define (problem random-{n}-{seed})\n  (:domain blocksworld)\n"
        f"  (:objects {' '.join(blocks)})\n"
        f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n"
    )
    return BLOCKSWORLD_DOMAIN, problem


def _tasks(families: list[str], quick: bool) -> list[tuple[str, str, Callable]]:
    """(family, label, texts()) for every task of the run."""
    sizes = {"blocksworld": [5, 10] if quick else [5, 10, 20, 30],
             "pick-and-place": [2, 5] if quick else [2, 5, 10, 20, 30],
             "random-blocksworld": [20] if quick else [40, 60]}
    out: list[tuple[str, str, Callable]] = []
    for family in families:
        for n in sizes[family]:
            if family == "blocksworld":
                out.append((family, str(n), lambda n=n: blocksworld(n)))
            elif family == "pick-and-place":
                out.append((family, str(n), lambda n=n: pick_and_place(n)))
            else:
                for seed in RANDOM_SEEDS[:1] if quick else RANDOM_SEEDS:
                    out.append((family, f"{n}/s{seed}",
                                lambda n=n, seed=seed: random_blocksworld(n, seed)))
    return out


def _cpu_s() -> float:
    """CPU time of this process and its finished children (planner processes)."""
    own, kids = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                     resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _tampbt(domain: Path, problem: Path, planner: str, timeout: float) -> dict:
    start, cpu = time.perf_counter(), _cpu_s()
    task = load_task(domain, problem)
    if planner == "tb-lazy":  # solve()'s steps with the lazy-only search
        result = TB_LAZY(task, timeout)
        if result.plan is not None:
            validate_plan(task, result.plan)
            validate_plan(task, shorten_plan(task, result.plan))
    else:
        result = solve(task, planner=planner, timeout_s=timeout)  # validated inside
    wall = time.perf_counter() - start
    return {"wall_s": wall, "cpu_s": _cpu_s() - cpu, "search_s": result.search_time_s,
            "status": str(result.status), "length": len(result.plan) if result.plan else None,
            "note": result.message}


def _raw(domain: Path, problem: Path, search: str, timeout: float, task) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        start, cpu = time.perf_counter(), _cpu_s()
        try:
            run = subprocess.run([sys.executable, str(fast_downward_driver()), str(domain),
                                  str(problem), "--search", search], cwd=tmp,
                                 capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"wall_s": timeout, "cpu_s": None, "search_s": None, "status": "timeout",
                    "length": None}
        wall, cpu = time.perf_counter() - start, _cpu_s() - cpu
        plans = sorted(Path(tmp).glob("sas_plan*"))
        plan = Plan.parse(plans[-1].read_text()) if plans else None
    found = [line for line in run.stdout.splitlines() if "Search time:" in line]
    search_s = float(found[-1].split("Search time:")[1].strip().rstrip("s")) if found else None
    status = "failed"
    if plan is not None:
        try:
            validate_plan(task, plan)
            status = str(PlanStatus.SOLVED)
        except InvalidPlanError:
            status = "invalid"
    return {"wall_s": wall, "cpu_s": cpu, "search_s": search_s, "status": status,
            "length": len(plan) if plan else None}


def _cell_text(cell: dict) -> str:
    if cell is None:
        return "-"
    if cell["status"] != str(PlanStatus.SOLVED):
        return cell["status"]
    search = f"[{cell['search_s']:.2f}]" if cell["search_s"] is not None else ""
    return f"{cell['wall_s']:.2f}/{cell['length']}{search}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="rounds (median kept)")
    parser.add_argument("--quick", action="store_true", help="small sizes only (smoke test)")
    parser.add_argument("--families", nargs="+",
                        default=["blocksworld", "pick-and-place", "random-blocksworld"],
                        choices=["blocksworld", "pick-and-place", "random-blocksworld"])
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="per run, s (a configuration that times out is not repeated)")
    args = parser.parse_args()
    names = (*BACKENDS, "tb-lazy", *RAW)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for family, label, texts in _tasks(args.families, args.quick):
            stem = f"{family}-{label.replace('/', '-')}"
            domain, problem = write_example(texts(), Path(tmp), stem)
            # the raw driver reads the same normalised files tampbt hands the planner
            task = load_task(domain, problem)
            norm_d, norm_p = Path(tmp) / f"{stem}-nd.pddl", Path(tmp) / f"{stem}-np.pddl"
            norm_d.write_text(task.domain_text)
            norm_p.write_text(task.problem_text)
            blocks = len(task.objects)
            runs: dict[str, list[dict]] = {name: [] for name in names}
            for _ in range(args.repeat):
                for name in names:
                    if name == "pyperplan" and "blocksworld" in family and \
                            blocks > PYPERPLAN_MAX_BLOCKS:
                        continue
                    if runs[name] and runs[name][0]["status"] == "timeout":
                        continue
                    if name in RAW:
                        runs[name].append(_raw(norm_d, norm_p, RAW[name], args.timeout, task))
                    else:
                        runs[name].append(_tampbt(domain, problem, name, args.timeout))
            cells = {}
            for name, done in runs.items():
                if not done:
                    cells[name] = None
                    continue
                cell = dict(done[0])
                cell["wall_s"] = statistics.median(r["wall_s"] for r in done)
                if all(r["cpu_s"] is not None for r in done):
                    cell["cpu_s"] = statistics.median(r["cpu_s"] for r in done)
                cell["walls_s"] = [round(r["wall_s"], 3) for r in done]
                cells[name] = cell
            ff, lazy, own = cells["ff"], cells["raw-lazy"], cells["tb-lazy"]
            ratio = ff["wall_s"] / lazy["wall_s"] if ff and lazy else None
            own_ratio = ff["wall_s"] / own["wall_s"] if ff and own else None
            cpu_ratio = ff["cpu_s"] / lazy["cpu_s"] if ff and lazy and lazy["cpu_s"] else None
            rows.append({"family": family, "task": label, "cells": cells,
                         "ff_over_raw_lazy": ratio, "ff_over_tb_lazy": own_ratio,
                         "ff_over_raw_lazy_cpu": cpu_ratio})
            print(f"  {family} {label} done", file=sys.stderr, flush=True)
    header = (f"{'problem':<22}" + "".join(f"{b:>16}" for b in names)
              + f"{'ff/raw-lazy':>12}{'ff/tb-lazy':>11}")
    print("\nwall time (median) s / plan length [search time s]; one run, rounds interleaved")
    print(header)
    print("-" * len(header))
    for row in rows:
        line = f"{row['family'] + ' ' + row['task']:<22}"
        line += "".join(f"{_cell_text(row['cells'][name]):>16}" for name in names)
        for key, width in (("ff_over_raw_lazy", 12), ("ff_over_tb_lazy", 11)):
            ratio = row[key]
            line += f"{ratio:>{width}.2f}" if ratio is not None else f"{'-':>{width}}"
        print(line)
    print("\nCPU time (median) s, planner processes included; does not depend on the load")
    cpu_names = ("ff", "tb-lazy", "raw-lazy")
    print(f"{'problem':<22}" + "".join(f"{b:>12}" for b in cpu_names) + f"{'ff/raw-lazy':>13}")
    for row in rows:
        cpu_cells = [row["cells"][name] for name in cpu_names]
        line = f"{row['family'] + ' ' + row['task']:<22}"
        line += "".join(f"{c['cpu_s']:>12.2f}" if c and c.get("cpu_s") is not None
                        else f"{'-':>12}" for c in cpu_cells)
        ratio = row["ff_over_raw_lazy_cpu"]
        line += f"{ratio:>13.2f}" if ratio is not None else f"{'-':>13}"
        print(line)
    for key, what in (("ff_over_raw_lazy", "ff / raw-lazy"), ("ff_over_tb_lazy", "ff / tb-lazy"),
                      ("ff_over_raw_lazy_cpu", "ff / raw-lazy (CPU)")):
        worst = max((r[key] for r in rows if r["family"] == "random-blocksworld" and r[key]),
                    default=None)
        if worst is not None:
            print(f"worst {what} on random blocksworld: {worst:.2f}")
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / "task_planning.json"
    out.write_text(json.dumps({"repeat": args.repeat, "rows": rows}, indent=2))
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
