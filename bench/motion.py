"""Motion planning benchmark: random pick queries on the default scene, planners side by side.

Each query puts one object at a random spot on the table (random yaw, so the top grasp
turns with it), solves IK for its top grasp and plans home -> grasp. Every planner gets
the same queries, each planned twice in turn: ``once`` (the planner's default: each state
of a query checked once, tampbt.motion.validity) and ``plain`` (``check_once=False``:
OMPL's own motion validator, every state asked of pybullet each time). ``--baseline SRC``
also runs the queries with tampbt imported from SRC (another checkout's ``src``, e.g.
``git archive HEAD src | tar -x -C /tmp/base``, then ``--baseline /tmp/base/src``), in a
second process after this one's. ``--repeat N`` plans each query N times per variant and
counts the fastest (steadier on a busy machine). Prints a table (medians and 95th
percentiles over the queries; ``same``: plans identical to ``plain``'s) and writes
bench/results/motion.json.

Times: ``total`` is planning + simplification + time parameterisation, ``wall`` the whole
``plan`` call (set-up and end checks too). ``checks/s``: pybullet collision queries per
second of planning and simplification; ``asked/s``: states answered per second, repeats
included (what ``plain`` sends to pybullet). ``--floor`` replays the states RRTConnect sent
to pybullet through the bare pybullet calls: the checks/s pybullet itself allows here.

    .venv/bin/python bench/motion.py            # 100 queries
    .venv/bin/python bench/motion.py --queries 10 --planners RRTConnect,PRM
    .venv/bin/python bench/motion.py --planners RRTConnect --repeat 5 --baseline /tmp/base/src
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner
from tampbt.scenarios import load_scene

DEFAULT_PLANNERS = "RRTConnect,RRT,PRM,KPIECE1,BKPIECE1,BITstar,RRTstar"
RESULTS = Path(__file__).parent / "results" / "motion.json"
VARIANTS = ("plain", "once")


def make_queries(world: CollisionWorld, n: int, seed: int) -> list[tuple[str, Pose, np.ndarray]]:
    """``n`` (object, placement, grasp configuration) triples with a collision-free IK."""
    rng = np.random.default_rng(seed)
    scene = world.scene
    area = scene.region("table_area")
    labels = list(world.object_labels)
    queries: list[tuple[str, Pose, np.ndarray]] = []
    attempts = 0
    while len(queries) < n and attempts < 50 * n:
        attempts += 1
        label = labels[int(rng.integers(len(labels)))]
        original = scene.object(label).pose
        local = rng.uniform(-0.5, 0.5, size=2) * np.array(area.size[:2])
        x, y, _ = area.pose.transform_point((local[0], local[1], 0.0))
        placement = Pose.planar(x, y, float(rng.uniform(-math.pi, math.pi)), original.position[2])
        world.set_object_pose(label, placement)
        world.set_configuration(world.home)
        try:
            if any(world.object_pose(o).translation_distance(placement) < 0.07
                   for o in labels if o != label):
                continue  # would overlap another object
            goal = solve_ik(world, placement @ scene.object(label).grasp("top").pose,
                            rng_seed=int(rng.integers(1 << 30)))
        except PlanningError:
            continue
        finally:
            world.set_object_pose(label, original)
        queries.append((label, placement, goal))
    return queries


def checks_per_second(world: CollisionWorld, n: int = 20000) -> dict[str, float]:
    """Raw validity-checker throughput on random and near-home configurations."""
    free = world.make_checker(world.group_indices("arm"))
    rng = np.random.default_rng(0)
    out = {}
    for kind, qs in (
        ("uniform", rng.uniform(world.lower, world.upper, size=(n, world.dof))),
        ("near_home", np.clip(world.home + rng.normal(0, 0.4, size=(n, world.dof)),
                              world.lower, world.upper)),
    ):
        rows = qs.tolist()
        t = time.perf_counter()
        for q in rows:
            free(q)
        out[kind] = n / (time.perf_counter() - t)
    world.set_configuration(world.home)
    return out


def pybullet_floor(world: CollisionWorld, queries: list[tuple[str, Pose, np.ndarray]],
                   name: str, time_limit: float, repeat: int) -> dict[str, float]:
    """What pybullet alone allows: the states the planner (``once``) sent to pybullet on
    the queries, recorded, then replayed with nothing but the three pybullet calls of a
    check (set the joints, detect, read the contacts), each timed apart; the fastest of
    ``repeat`` replays. No planner, no Python around the calls."""
    arm = world.group_indices("arm")
    states: list[tuple[str, Pose, list[list[list[float]]]]] = []
    make = world.make_checker

    def recording(indices: list[int]) -> Any:
        free = make(indices)

        def noted(values: Any) -> bool:
            states[-1][2].append([[float(v)] for v in values])
            return bool(free(values))

        return noted

    world.make_checker = recording  # type: ignore[method-assign]
    try:
        planner = make_planner(world, name, "once")
        for label, placement, goal in queries:
            original = world.scene.object(label).pose
            world.set_object_pose(label, placement)
            states.append((label, placement, []))
            try:
                planner.plan(world.home, goal, time_limit=time_limit)
            except PlanningError:
                pass
            finally:
                world.set_object_pose(label, original)
    finally:
        del world.make_checker
    p, cid, rid = world.bullet, world.client, world.robot_id
    joints = [world.arm_joint_indices[i - world.robot_model.base_dof] for i in arm]
    reset, detect, contacts = (p.resetJointStatesMultiDof, p.performCollisionDetection,
                               p.getContactPoints)
    n = sum(len(s) for _, _, s in states)
    best = {"set": math.inf, "detect": math.inf, "contacts": math.inf, "all": math.inf}
    for _ in range(repeat):
        spent = dict.fromkeys(best, 0.0)
        for label, placement, recorded in states:
            original = world.scene.object(label).pose
            world.set_object_pose(label, placement)
            for values in recorded:
                t0 = time.perf_counter()
                reset(rid, joints, values, physicsClientId=cid)
                t1 = time.perf_counter()
                detect(physicsClientId=cid)
                t2 = time.perf_counter()
                contacts(physicsClientId=cid)
                t3 = time.perf_counter()
                spent["set"] += t1 - t0
                spent["detect"] += t2 - t1
                spent["contacts"] += t3 - t2
            world.set_object_pose(label, original)
        # the whole loop once more without the clock between the calls
        t = time.perf_counter()
        for label, placement, recorded in states:
            world.set_object_pose(label, placement)
            for values in recorded:
                reset(rid, joints, values, physicsClientId=cid)
                detect(physicsClientId=cid)
                contacts(physicsClientId=cid)
            world.set_object_pose(label, world.scene.object(label).pose)
        spent["all"] = time.perf_counter() - t
        best = {k: min(best[k], v) for k, v in spent.items()}
    world.set_configuration(world.home)
    return {"states": float(n), "checks_per_s": n / best["all"],
            **{f"{k}_us": 1e6 * v / n for k, v in best.items() if k != "all"}}


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def make_planner(world: CollisionWorld, name: str, variant: str) -> MotionPlanner:
    """``name`` with ``check_once`` as ``variant`` says (a checkout from before it has
    only its one behaviour: every variant is that)."""
    if "check_once" not in inspect.signature(MotionPlanner).parameters:
        return MotionPlanner(world).with_planner(name)
    return MotionPlanner(world, check_once=variant == "once").with_planner(name)


TIMES = ("plan", "simplify", "total", "wall")


def plan_once(planner: MotionPlanner, world: CollisionWorld, goal: np.ndarray,
              time_limit: float) -> dict[str, Any]:
    """One plan of home -> ``goal``: its times and work (``ok`` False: no path)."""
    t = time.perf_counter()
    try:
        trajectory = planner.plan(world.home, goal, time_limit=time_limit)
    except PlanningError:
        return {"ok": False}
    wall = time.perf_counter() - t
    s = planner.last_stats
    assert s is not None
    return {"ok": True, "plan": s.planning_time, "simplify": s.simplify_time,
            "total": s.planning_time + s.simplify_time + s.timing_time, "wall": wall,
            "checks": s.collision_checks,
            "asked": getattr(s, "states_asked", s.collision_checks) or s.collision_checks,
            "length_before": s.length_before, "length_after": s.length_after,
            "trajectory": trajectory.encode()}


def plan_all(world: CollisionWorld, queries: list[tuple[str, Pose, np.ndarray]], name: str,
             variants: tuple[str, ...], time_limit: float,
             repeat: int) -> dict[str, list[dict[str, Any]]]:
    """Every query with every variant in turn (so that a load on the machine falls on
    all alike), ``repeat`` times: one record per query and variant, its times the
    fastest of the repeats (the least disturbed by other work on the machine)."""
    scene = world.scene
    planners = {v: make_planner(world, name, v) for v in variants}
    out: dict[str, list[dict[str, Any]]] = {v: [] for v in variants}
    for label, placement, goal in queries:
        original = scene.object(label).pose
        world.set_object_pose(label, placement)
        try:
            runs: dict[str, list[dict[str, Any]]] = {v: [] for v in variants}
            for _ in range(repeat):
                for variant, planner in planners.items():
                    runs[variant].append(plan_once(planner, world, goal, time_limit))
            for variant, records in runs.items():
                record = records[0]
                if record["ok"] and all(r["ok"] for r in records):
                    record.update({k: min(r[k] for r in records) for k in TIMES})
                out[variant].append(record)
        finally:
            world.set_object_pose(label, original)
    return out


def summary(name: str, variant: str, records: list[dict[str, Any]],
            reference: list[dict[str, Any]] | None) -> dict[str, Any]:
    good = [r for r in records if r["ok"]]

    def col(key: str) -> list[float]:
        return [r[key] for r in good]

    busy = [r["plan"] + r["simplify"] for r in good]
    row: dict[str, Any] = {
        "planner": name,
        "variant": variant,
        "queries": len(records),
        "success_rate": len(good) / max(1, len(records)),
        "plan_median_ms": pct(col("plan"), 50) * 1e3,
        "plan_p95_ms": pct(col("plan"), 95) * 1e3,
        "simplify_median_ms": pct(col("simplify"), 50) * 1e3,
        "simplify_p95_ms": pct(col("simplify"), 95) * 1e3,
        "total_median_ms": pct(col("total"), 50) * 1e3,
        "total_p95_ms": pct(col("total"), 95) * 1e3,
        "wall_median_ms": pct(col("wall"), 50) * 1e3,
        "wall_p95_ms": pct(col("wall"), 95) * 1e3,
        "checks_median": pct(col("checks"), 50),
        "checks_sum": float(sum(col("checks"))),
        "asked_sum": float(sum(col("asked"))),
        # pybullet queries per second of planning and simplification, per query
        "checks_per_s_median": pct([r["checks"] / max(1e-9, b) for r, b in zip(good, busy, strict=True)], 50),
        "checks_per_s_overall": sum(col("checks")) / max(1e-9, sum(busy)),
        "asked_per_s_median": pct([r["asked"] / max(1e-9, b) for r, b in zip(good, busy, strict=True)], 50),
        "length_before_median": pct(col("length_before"), 50),
        "length_after_median": pct(col("length_after"), 50),
        "length_after_mean": float(np.mean(col("length_after"))) if good else float("nan"),
    }
    if reference is not None:
        row["same_plans"] = sum(1 for r, ref in zip(records, reference, strict=True)
                                if r["ok"] and ref["ok"] and r["trajectory"] == ref["trajectory"])
    return row


def run_baseline(src: str, args: argparse.Namespace) -> list[dict[str, Any]]:
    """This benchmark's rows with tampbt imported from ``src`` (one variant: its own)."""
    env = {**os.environ, "PYTHONPATH": src, "PYTHONHASHSEED": "0"}
    command = [sys.executable, __file__, "--queries", str(args.queries), "--planners",
               args.planners, "--time-limit", str(args.time_limit), "--seed", str(args.seed),
               "--repeat", str(args.repeat), "--variants", "plain", "--rows-only"]
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=3600)
    if done.returncode != 0:
        raise SystemExit(f"baseline run failed: {done.stderr.strip()[-2000:]}")
    rows: list[dict[str, Any]] = json.loads(done.stdout)
    for row in rows:
        row["variant"] = "baseline"
    return rows


def print_table(rows: list[dict[str, Any]]) -> None:
    header = (f"{'planner':<11} {'variant':<9} {'ok':>5} {'plan med':>9} {'simp med':>9} "
              f"{'total med':>10} {'total p95':>10} {'wall med':>9} {'checks':>7} "
              f"{'checks/s':>9} {'asked/s':>9} {'len before':>10} {'after':>6} {'same':>5}")
    print(header)
    print("-" * len(header))
    for r in rows:
        same = r.get("same_plans")
        print(f"{r['planner']:<11} {r['variant']:<9} {r['success_rate']:>5.0%} "
              f"{r['plan_median_ms']:>7.2f}ms {r['simplify_median_ms']:>7.2f}ms "
              f"{r['total_median_ms']:>8.2f}ms {r['total_p95_ms']:>8.2f}ms "
              f"{r['wall_median_ms']:>7.2f}ms {r['checks_median']:>7.0f} "
              f"{r['checks_per_s_median']:>9,.0f} {r['asked_per_s_median']:>9,.0f} "
              f"{r['length_before_median']:>10.3f} {r['length_after_median']:>6.3f} "
              f"{'-' if same is None else same:>5}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=100)
    parser.add_argument("--planners", default=DEFAULT_PLANNERS)
    parser.add_argument("--time-limit", type=float, default=2.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=1,
                        help="plans per query and variant, the fastest counted (default 1)")
    parser.add_argument("--variants", default=",".join(VARIANTS),
                        help="comma-separated, of: plain (check_once=False), once (default: "
                             "both, planned in turn)")
    parser.add_argument("--baseline", metavar="SRC",
                        help="also run with tampbt imported from SRC (another checkout's src)")
    parser.add_argument("--floor", action="store_true",
                        help="also replay the checks of RRTConnect (once) through bare "
                             "pybullet calls: the checks/s pybullet alone allows")
    parser.add_argument("--output", type=Path, default=RESULTS)
    parser.add_argument("--rows-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    variants = tuple(v for v in args.variants.split(",") if v)
    if not variants or any(v not in VARIANTS for v in variants):
        parser.error(f"--variants takes {', '.join(VARIANTS)}")

    scene = load_scene("panda-table")
    world = CollisionWorld(scene)
    raw = checks_per_second(world)
    queries = make_queries(world, args.queries, args.seed)
    if not args.rows_only:
        print(f"{len(queries)} pick queries on {scene.name}; raw checker "
              f"{raw['uniform']:,.0f}/s (uniform), {raw['near_home']:,.0f}/s (near home)")
    rows = []
    for name in args.planners.split(","):
        records = plan_all(world, queries, name, variants, args.time_limit, args.repeat)
        reference = records.get("plain")
        for variant in variants:
            rows.append(summary(name, variant, records[variant],
                                reference if variant != "plain" else None))
    floor = None
    if args.floor and not args.rows_only:
        floor = pybullet_floor(world, queries, "RRTConnect", args.time_limit,
                               max(3, args.repeat))
    world.close()
    if args.rows_only:
        print(json.dumps(rows))
        return 0
    if args.baseline:
        rows += run_baseline(args.baseline, args)
    print_table(rows)
    if floor is not None:
        print(f"pybullet floor: {floor['checks_per_s']:,.0f} checks/s replaying the "
              f"{floor['states']:,.0f} states RRTConnect (once) checked, no planner: set "
              f"joints {floor['set_us']:.2f} us + detect {floor['detect_us']:.2f} us + "
              f"contacts {floor['contacts_us']:.2f} us per check")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({
        "scene": scene.name,
        "queries": len(queries),
        "seed": args.seed,
        "time_limit_s": args.time_limit,
        "repeat": args.repeat,
        "machine": platform.platform(),
        "raw_checks_per_s": raw,
        "pybullet_floor": floor,
        "baseline": args.baseline,
        "planners": rows,
    }, indent=2) + "\n")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
