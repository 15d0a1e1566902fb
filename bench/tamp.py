"""TAMP benchmark: time per stage for the bartender and table rearrangements of 1..N objects.

Stages: loading (config + PDDL + scene checks), task planning, motion planning, BT
generation. Rearrangement n: n cubes in the left half of the Panda's table go to the
right half. Prints a table and writes bench/results/tamp.json.

    python bench/tamp.py [--sizes 1 2 5 10 20 30] [--no-bartender]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tampbt.scenarios import scene_path
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem

RESULTS = Path(__file__).resolve().parent / "results"
TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"


def rearrangement(n: int, folder: Path) -> Path:
    """Write a rearrangement of ``n`` cubes (scene, PDDL, config); return the config path.

    (Region names: ``left`` holds the cubes at the start, ``right`` is the goal.)"""
    scene = scene_path("panda-table").read_text()
    # the table alone: no shelves, whose posts would stand in the goal half
    start = scene.index('<obstacle name="shelf_left"')
    end = scene.index("</obstacle>", scene.index('<obstacle name="shelf_right"')) + len("</obstacle>")
    scene = scene[:start] + scene[end:]
    head, rest = scene.split("<object", 1)
    tail = rest[rest.index("<planner"):]
    # n cubes on a grid in the table's right half (y < 0) go to its left half (y > 0)
    cols = 8
    objects = []
    for i in range(n):
        x = 0.36 + 0.05 * (i % cols)
        y = -0.06 - 0.1 * (i // cols)  # rows far enough apart for the open fingers
        objects.append(f'<object label="c{i}" xyz="{x:.3f} {y:.3f} 0.6375" mass="0.05">'
                       f'<box size="0.025 0.025 0.025" rgba="0.2 0.5 0.8 1"/></object>')
    regions = ('<region name="left" xyz="0.52 -0.25 0.645" size="0.5 0.5 0.04"/>\n'
               '<region name="right" xyz="0.52 0.25 0.645" size="0.5 0.5 0.04"/>\n')
    (folder / "scene.xml").write_text(head + "\n".join(objects) + "\n" + regions + tail)
    (folder / "domain.pddl").write_text((TASKS / "rearrange_domain.pddl").read_text())
    names = " ".join(f"c{i}" for i in range(n))
    (folder / "problem.pddl").write_text(
        f"(define (problem move-{n}) (:domain rearrange)\n"
        f"  (:objects panda - robot {names} - item left right - area)\n"
        f"  (:init (hand-empty panda) {' '.join(f'(in c{i} left)' for i in range(n))})\n"
        f"  (:goal (and {' '.join(f'(in c{i} right)' for i in range(n))})))\n")
    bindings = "\n".join(f'<object pddl="c{i}" scene="c{i}"/>' for i in range(n))
    (folder / "tamp.xml").write_text(f"""<tamp name="rearrange-{n}">
  <files domain="domain.pddl" problem="problem.pddl" scene="scene.xml"/>
  <objects><robot pddl="panda" scene="panda"/>{bindings}
    <region pddl="left" scene="left"/><region pddl="right" scene="right"/></objects>
  <predicates><predicate name="in" test="object-in-region"/>
    <predicate name="holding" test="holding"/><predicate name="hand-empty" test="hand-empty"/>
  </predicates>
  <actions><pick name="pick" robot="?r" object="?i" region="?a" grasps="top"/>
    <place name="place" robot="?r" object="?i" region="?a" placements="30"/></actions>
</tamp>""")
    return folder / "tamp.xml"


def run(config: Path, label: str) -> dict:
    start = time.perf_counter()
    problem = load_tamp_problem(str(config))
    loaded = time.perf_counter()
    manager = TampManager(problem)
    world_ready = time.perf_counter()
    try:
        solution = manager.solve()
    finally:
        manager.close()
    solved = time.perf_counter()
    generation = None
    try:
        from tampbt.generate import generate_trees

        with tempfile.TemporaryDirectory() as out:
            generate_trees(solution, problem.task, Path(out) / "bt")
        generation = time.perf_counter() - solved
    except ImportError:
        pass
    total = time.perf_counter() - start
    return {"problem": label, "actions": len(solution.plan),
            "load_s": loaded - start, "world_s": world_ready - loaded,
            "task_s": solution.timings["task_s"], "motion_s": solution.timings["motion_s"],
            "generate_s": generation, "total_s": total,
            "per_action_motion_ms": 1000 * solution.timings["motion_s"] / len(solution.plan)}


def run_fresh(config: Path, label: str) -> dict:
    """``run`` in a new process: every problem starts from the same clean state (OMPL
    honours only the first seed of a process)."""
    done = subprocess.run([sys.executable, __file__, "--one", str(config), label],
                          capture_output=True, text=True, timeout=900)
    if done.returncode != 0:
        last = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "?"
        return {"problem": label, "error": last}
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1, 2, 5, 10, 20, 30])
    parser.add_argument("--no-bartender", action="store_true")
    parser.add_argument("--one", nargs=2, metavar=("CONFIG", "LABEL"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(run(Path(args.one[0]), args.one[1])))
        return
    rows = []
    if not args.no_bartender:
        rows.append(run_fresh(TASKS / "bartender_tamp.xml", "bartender"))
        print("  bartender done", file=sys.stderr)
    for n in args.sizes:
        with tempfile.TemporaryDirectory() as tmp:
            rows.append(run_fresh(rearrangement(n, Path(tmp)), f"rearrange {n}"))
        print(f"  rearrange {n} done", file=sys.stderr)
    cols = ["actions", "load_s", "world_s", "task_s", "motion_s", "generate_s", "total_s",
            "per_action_motion_ms"]
    print(f"{'problem':<14}" + "".join(f"{c:>21}" for c in cols))
    for row in rows:
        if "error" in row:
            print(f"{row['problem']:<14}  failed: {row['error']}")
            continue
        cells = "".join(f"{'-' if row[c] is None else format(row[c], '.3f') if isinstance(row[c], float) else row[c]:>21}"
                        for c in cols)
        print(f"{row['problem']:<14}{cells}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "tamp.json").write_text(json.dumps(rows, indent=2))
    print(f"wrote {RESULTS / 'tamp.json'}")


if __name__ == "__main__":
    main()
