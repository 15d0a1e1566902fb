"""TAMP benchmark: time per stage for the bartender and table rearrangements of 1..N objects.

Stages: loading (config + PDDL + scene checks), task planning, motion planning, BT
generation. Rearrangement n: n cubes in the left half of the Panda's table go to the
right half. Prints a table and writes bench/results/tamp.json.

    python bench/tamp.py [--sizes 1 2 5 10 20 30] [--no-bartender]
"""

from __future__ import annotations

import argparse
import json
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
    """Write a rearrangement of ``n`` cubes (scene, PDDL, config); return the config path."""
    scene = scene_path("panda-table").read_text()
    head, rest = scene.split("<object", 1)
    tail = rest[rest.index("<planner"):]
    cols = 5
    objects = []
    for i in range(n):
        x = 0.40 + 0.065 * (i // cols)
        y = -0.24 + 0.12 * (i % cols)
        objects.append(f'<object label="c{i}" xyz="{x:.3f} {y:.3f} 0.64" mass="0.05">'
                       f'<box size="0.03 0.03 0.03" rgba="0.2 0.5 0.8 1"/></object>')
    regions = ('<region name="left" xyz="0.52 0 0.645" size="0.28 0.6 0.04"/>\n'
               '<region name="right" xyz="0.52 0 0.645" size="0.28 0.6 0.04"/>\n')
    # objects sit in 'left'; the goal region 'right' is the table's far strip
    regions = regions.replace('name="right" xyz="0.52 0 0.645" size="0.28 0.6 0.04"',
                              'name="right" xyz="0.72 0 0.645" size="0.1 0.6 0.04"')
    rows = max(1, (n + cols - 1) // cols)
    regions = regions.replace('name="left" xyz="0.52 0 0.645" size="0.28 0.6 0.04"',
                              f'name="left" xyz="{0.40 + 0.0325 * (rows - 1):.3f} 0 0.645" '
                              f'size="{0.065 * rows + 0.02:.3f} 0.6 0.04"')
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1, 2, 5, 10, 20, 30])
    parser.add_argument("--no-bartender", action="store_true")
    args = parser.parse_args()
    rows = []
    if not args.no_bartender:
        rows.append(run(TASKS / "bartender_tamp.xml", "bartender"))
        print("  bartender done", file=sys.stderr)
    for n in args.sizes:
        with tempfile.TemporaryDirectory() as tmp:
            rows.append(run(rearrangement(n, Path(tmp)), f"rearrange {n}"))
        print(f"  rearrange {n} done", file=sys.stderr)
    cols = ["actions", "load_s", "world_s", "task_s", "motion_s", "generate_s", "total_s",
            "per_action_motion_ms"]
    print(f"{'problem':<14}" + "".join(f"{c:>21}" for c in cols))
    for row in rows:
        cells = "".join(f"{'-' if row[c] is None else format(row[c], '.3f') if isinstance(row[c], float) else row[c]:>21}"
                        for c in cols)
        print(f"{row['problem']:<14}{cells}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "tamp.json").write_text(json.dumps(rows, indent=2))
    print(f"wrote {RESULTS / 'tamp.json'}")


if __name__ == "__main__":
    main()
