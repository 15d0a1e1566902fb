"""Task planning benchmark: every backend side by side, plus the raw Fast Downward driver.

For blocksworld (tower reversal, n blocks) and pick-and-place (n objects, 3 regions) it
times, per backend, the full tampbt path (read + check + plan + validate + shorten) and
Fast Downward's own driver script run on the same files with the same search, and prints
a table with the ratio ff / raw. Results go to bench/results/task_planning.json.

    python bench/task_planning.py [--repeat 3] [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tampbt.task import PlanStatus, load_task, solve
from tampbt.task.examples import blocksworld, pick_and_place, write_example
from tampbt.task.planners import FF_SEARCH, LAMA_FIRST_SEARCH, fast_downward_driver

RESULTS = Path(__file__).resolve().parent / "results"
BACKENDS = ("ff", "lama-first", "pyperplan")
RAW = {"raw-fd-ff": FF_SEARCH, "raw-fd-lama": LAMA_FIRST_SEARCH}


def _tampbt(domain: Path, problem: Path, planner: str) -> dict:
    start = time.perf_counter()
    task = load_task(domain, problem)
    result = solve(task, planner=planner, timeout_s=60)
    wall = time.perf_counter() - start
    return {"wall_s": wall, "search_s": result.search_time_s, "status": str(result.status),
            "length": len(result.plan) if result.plan else None}


def _raw(domain: Path, problem: Path, search: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        run = subprocess.run([sys.executable, str(fast_downward_driver()), str(domain),
                              str(problem), "--search", search], cwd=tmp,
                             capture_output=True, text=True, timeout=120)
        wall = time.perf_counter() - start
        plans = sorted(Path(tmp).glob("sas_plan*"))
        length = None
        if plans:
            length = sum(1 for line in plans[-1].read_text().splitlines()
                         if line.startswith("("))
    found = [line for line in run.stdout.splitlines() if "Search time:" in line]
    search = float(found[-1].split("Search time:")[1].strip().rstrip("s")) if found else None
    return {"wall_s": wall, "search_s": search, "status": "solved" if length else "failed",
            "length": length}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per cell (median kept)")
    parser.add_argument("--quick", action="store_true", help="small sizes only (smoke test)")
    args = parser.parse_args()
    sizes = {"blocksworld": [5, 10] if args.quick else [5, 10, 20, 30],
             "pick-and-place": [2, 5] if args.quick else [2, 5, 10, 20, 30]}
    generators = {"blocksworld": blocksworld, "pick-and-place": pick_and_place}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for family, ns in sizes.items():
            for n in ns:
                domain, problem = write_example(generators[family](n), Path(tmp), f"{family}{n}")
                # the raw driver reads the same normalised files tampbt hands the planner
                task = load_task(domain, problem)
                norm_d, norm_p = Path(tmp) / "nd.pddl", Path(tmp) / "np.pddl"
                norm_d.write_text(task.domain_text)
                norm_p.write_text(task.problem_text)
                cells = {}
                for name in (*BACKENDS, *RAW):
                    runs = []
                    for _ in range(args.repeat):
                        if name in RAW:
                            runs.append(_raw(norm_d, norm_p, RAW[name]))
                        else:
                            runs.append(_tampbt(domain, problem, name))
                    walls = [r["wall_s"] for r in runs]
                    cell = dict(runs[0])
                    cell["wall_s"] = statistics.median(walls)
                    cells[name] = cell
                rows.append({"family": family, "n": n, "cells": cells})
                print(f"  {family} n={n} done", file=sys.stderr, flush=True)
    header = f"{'problem':<18}" + "".join(f"{b:>22}" for b in (*BACKENDS, *RAW)) + \
        f"{'ff/raw':>8}"
    print("\nwall time (median) s / plan length; search time in brackets")
    print(header)
    print("-" * len(header))
    for row in rows:
        line = f"{row['family'] + ' ' + str(row['n']):<18}"
        for name in (*BACKENDS, *RAW):
            c = row["cells"][name]
            if c["status"] != str(PlanStatus.SOLVED):
                text = c["status"]
            else:
                search = f"[{c['search_s']:.3f}]" if c["search_s"] is not None else ""
                text = f"{c['wall_s']:.3f}/{c['length']}{search}"
            line += f"{text:>22}"
        ratio = row["cells"]["ff"]["wall_s"] / row["cells"]["raw-fd-ff"]["wall_s"]
        row["ff_over_raw"] = ratio
        line += f"{ratio:>8.2f}"
        print(line)
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / "task_planning.json"
    out.write_text(json.dumps({"repeat": args.repeat, "rows": rows}, indent=2))
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
