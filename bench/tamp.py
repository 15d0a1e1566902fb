"""TAMP benchmark: time per stage for the bartender and table rearrangements of 1..N objects.

Stages: loading (config + PDDL + scene checks), building the manager (its collision
world), task planning, motion planning (``plan_s``: these four, the planning time), BT
generation; and ``feedback_s``, what the manager takes to take a changed scene (an
obstacle appeared, out of the way: ``TampManager.for_scene``) once it has planned (not in
``total_s`` or ``cpu_s``). Rearrangement n: n cubes in the left half of the Panda's table go to the
right half. Also the placement cases of issue #12: a third cube onto a tray that holds
two (tests/data/tray) and the bartender serving all three drinks with the documented
defaults. Prints a table and writes bench/results/tamp.json.

``--baseline SRC`` runs every problem also with another checkout's ``src`` folder (e.g.
``git archive HEAD~3 src | tar -x -C /tmp/base``), alternating the two ``--repeat``
times in this one run, and prints the medians side by side with the ratios: wall time
of each stage, of planning and in all, the process's CPU time (steadier on a busy
machine) and the motion planners' collision checks (the work, independent of the
machine).

    python bench/tamp.py [--sizes 1 2 5 10 20 30] [--no-bartender] [--baseline SRC --repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body, Shape
from tampbt.scenarios import scene_path
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem

RESULTS = Path(__file__).resolve().parent / "results"
TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
TRAY = Path(__file__).resolve().parents[1] / "tests" / "data" / "tray" / "third_tamp.xml"
STAGES = ("load_s", "world_s", "task_s", "motion_s", "plan_s", "feedback_s", "total_s", "cpu_s")


def three_drinks(folder: Path) -> Path:
    """The bartender serving all three drinks, pick and place with the documented
    defaults (no approach, lift or placements attributes); return the config path."""
    (folder / "bartender_domain.pddl").write_text((TASKS / "bartender_domain.pddl").read_text())
    problem = (TASKS / "bartender_problem.pddl").read_text().replace(
        "(:goal (and (on cola counter) (on juice counter)))",
        "(:goal (and (on cola counter) (on water counter) (on juice counter)))")
    (folder / "bartender_problem.pddl").write_text(problem)
    config = (TASKS / "bartender_tamp.xml").read_text()
    for attributes in (' approach="0.08" lift="0.06"', ' placements="16" lift="0.06"'):
        config = config.replace(attributes, "")
    (folder / "bartender_tamp.xml").write_text(config)
    return folder / "bartender_tamp.xml"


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
    cpu = time.process_time()
    start = time.perf_counter()
    problem = load_tamp_problem(str(config))
    loaded = time.perf_counter()
    manager = TampManager(problem)
    world_ready = time.perf_counter()
    try:
        solution = manager.solve()
        # machine-independent work: the motion planners' collision checks
        checks = manager.world.collision_checks
        solved = time.perf_counter()
        # feedback: an obstacle appears (far from everything); the manager takes it
        crate = Body(label="bench_crate", pose=Pose((20.0, 20.0, 0.1)),
                     shapes=(Shape("box", size=(0.2, 0.2, 0.2)),))
        scene = replace(problem.scene, obstacles=(*problem.scene.obstacles, crate))
        started, cpu_started = time.perf_counter(), time.process_time()
        manager = manager.for_scene(replace(problem, scene=scene))
        feedback = time.perf_counter() - started
        feedback_cpu = time.process_time() - cpu_started
    finally:
        manager.close()
    planned = solved - start
    solved = time.perf_counter()
    generation = None
    try:
        from tampbt.generate import generate_trees

        with tempfile.TemporaryDirectory() as out:
            generate_trees(solution, problem.task, Path(out) / "bt")
        generation = time.perf_counter() - solved
    except ImportError:
        pass
    total = time.perf_counter() - start - feedback  # (as before the feedback step)
    # (a checkout from before placement tries were counted has no such field)
    tries = sum(s.tries for s in solution.steps) if all(
        hasattr(s, "tries") for s in solution.steps) else None
    return {"problem": label, "actions": len(solution.plan), "tries": tries, "checks": checks,
            "load_s": loaded - start, "world_s": world_ready - loaded,
            "task_s": solution.timings["task_s"], "motion_s": solution.timings["motion_s"],
            "plan_s": planned, "feedback_s": feedback,
            "generate_s": generation, "total_s": total,
            "cpu_s": time.process_time() - cpu - feedback_cpu,
            "per_action_motion_ms": 1000 * solution.timings["motion_s"] / len(solution.plan)}


def run_fresh(config: Path, label: str, src: str | None = None) -> dict:
    """``run`` in a new process: every problem starts from the same clean state (OMPL
    honours only the first seed of a process). ``src``: import tampbt from there."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    if src:
        env["PYTHONPATH"] = src
    done = subprocess.run([sys.executable, __file__, "--one", str(config), label],
                          capture_output=True, text=True, timeout=900, env=env)
    if done.returncode != 0:
        last = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "?"
        return {"problem": label, "error": last[:160]}
    return json.loads(done.stdout)


def side_by_side(config: Path, label: str, baseline: str, repeat: int) -> dict:
    """This checkout and ``baseline`` alternately, ``repeat`` times each: medians."""
    runs: dict[str, list[dict]] = {"new": [], "base": []}
    for _ in range(repeat):
        runs["new"].append(run_fresh(config, label))
        runs["base"].append(run_fresh(config, label, baseline))
    row: dict = {"problem": label}
    for key, results in runs.items():
        good = [r for r in results if "error" not in r]
        if len(good) < len(results):
            row[f"{key}_error"] = next(r["error"] for r in results if "error" in r)
            continue
        for stage in STAGES:
            row[f"{key}_{stage}"] = statistics.median(r[stage] for r in good)
        row[f"{key}_tries"] = good[0]["tries"]
        row[f"{key}_checks"] = statistics.median(r["checks"] for r in good)
    if "new_total_s" in row and "base_total_s" in row:
        for stage in STAGES:
            row[f"{stage[:-2]}_ratio"] = row[f"new_{stage}"] / row[f"base_{stage}"]
        row["checks_ratio"] = row["new_checks"] / row["base_checks"]
    return row


def print_side_by_side(rows: list[dict]) -> None:
    shown = ("plan_s", "world_s", "task_s", "motion_s", "feedback_s", "total_s", "cpu_s")
    print(f"{'problem':<20}" + "".join(f"{stage:>11}{'base':>8}{'ratio':>6}" for stage in shown)
          + f"{'checks':>8}{'base':>8}{'ratio':>6}{'tries':>6}")
    for row in rows:
        def cell(key: str, width: int, fmt: str = ".3f", row: dict = row) -> str:
            value = row.get(key)
            return f"{'-' if value is None else format(value, fmt):>{width}}"
        print(f"{row['problem']:<20}" + "".join(
            cell(f"new_{stage}", 11) + cell(f"base_{stage}", 8) + cell(f"{stage[:-2]}_ratio", 6,
                                                                       ".2f")
            for stage in shown)
            + cell("new_checks", 8, ".0f") + cell("base_checks", 8, ".0f")
            + cell("checks_ratio", 6, ".2f") + cell("new_tries", 6, "d"))
        for key in ("new_error", "base_error"):
            if key in row:
                print(f"{'':<20}{key.split('_')[0]} failed: {row[key]}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[1, 2, 5, 10, 20, 30])
    parser.add_argument("--no-bartender", action="store_true")
    parser.add_argument("--no-placement-cases", action="store_true",
                        help="skip the tray and three-drink bartender")
    parser.add_argument("--baseline", metavar="SRC",
                        help="another checkout's src folder, run side by side")
    parser.add_argument("--repeat", type=int, default=3, help="runs per side (--baseline)")
    parser.add_argument("--one", nargs=2, metavar=("CONFIG", "LABEL"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(run(Path(args.one[0]), args.one[1])))
        return
    with tempfile.TemporaryDirectory() as tmp:
        problems: list[tuple[Path, str]] = []
        if not args.no_bartender:
            problems.append((TASKS / "bartender_tamp.xml", "bartender"))
        if not args.no_placement_cases:
            problems.append((TRAY, "tray third cube"))
            (Path(tmp) / "drinks").mkdir()
            problems.append((three_drinks(Path(tmp) / "drinks"), "bartender 3 drinks"))
        for n in args.sizes:
            (Path(tmp) / f"r{n}").mkdir()
            problems.append((rearrangement(n, Path(tmp) / f"r{n}"), f"rearrange {n}"))
        rows = []
        for config, label in problems:
            rows.append(side_by_side(config, label, args.baseline, args.repeat)
                        if args.baseline else run_fresh(config, label))
            print(f"  {label} done", file=sys.stderr)
    RESULTS.mkdir(exist_ok=True)
    if args.baseline:
        print_side_by_side(rows)
        (RESULTS / "tamp_side_by_side.json").write_text(json.dumps(rows, indent=2))
        print(f"wrote {RESULTS / 'tamp_side_by_side.json'}")
        return
    cols = ["actions", "tries", "checks", "load_s", "world_s", "task_s", "motion_s", "plan_s",
            "feedback_s", "generate_s", "total_s", "per_action_motion_ms"]
    print(f"{'problem':<20}" + "".join(f"{c:>21}" for c in cols))
    for row in rows:
        if "error" in row:
            print(f"{row['problem']:<20}  failed: {row['error']}")
            continue
        cells = "".join(f"{'-' if row[c] is None else format(row[c], '.3f') if isinstance(row[c], float) else row[c]:>21}"
                        for c in cols)
        print(f"{row['problem']:<20}{cells}")
    (RESULTS / "tamp.json").write_text(json.dumps(rows, indent=2))
    print(f"wrote {RESULTS / 'tamp.json'}")


if __name__ == "__main__":
    main()
