"""Motion planning benchmark: random pick queries on the default scene, planners side by side.

Each query puts one object at a random spot on the table (random yaw, so the top grasp
turns with it), solves IK for its top grasp and plans home -> grasp. Every planner gets
the same queries. Prints a table and writes bench/results/motion.json.

    .venv/bin/python bench/motion.py            # 100 queries
    .venv/bin/python bench/motion.py --queries 10 --planners RRTConnect,PRM
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.motion.planner import MotionPlanner
from tampbt.scenarios import load_scene

DEFAULT_PLANNERS = "RRTConnect,RRT,PRM,KPIECE1,BKPIECE1,BITstar,RRTstar"
RESULTS = Path(__file__).parent / "results" / "motion.json"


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


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=100)
    parser.add_argument("--planners", default=DEFAULT_PLANNERS)
    parser.add_argument("--time-limit", type=float, default=2.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args()

    scene = load_scene("panda-table")
    world = CollisionWorld(scene)
    raw = checks_per_second(world)
    queries = make_queries(world, args.queries, args.seed)
    print(f"{len(queries)} pick queries on {scene.name}; raw checker "
          f"{raw['uniform']:,.0f}/s (uniform), {raw['near_home']:,.0f}/s (near home)")
    rows = []
    for name in args.planners.split(","):
        planner = MotionPlanner(world).with_planner(name)
        plan_t, simp_t, total_t, rates, len_b, len_a = [], [], [], [], [], []
        ok = 0
        for label, placement, goal in queries:
            original = scene.object(label).pose
            world.set_object_pose(label, placement)
            try:
                planner.plan(world.home, goal, time_limit=args.time_limit)
            except PlanningError:
                continue
            finally:
                world.set_object_pose(label, original)
            s = planner.last_stats
            assert s is not None
            ok += 1
            plan_t.append(s.planning_time)
            simp_t.append(s.simplify_time)
            total = s.planning_time + s.simplify_time + s.timing_time
            total_t.append(total)
            rates.append(s.collision_checks / max(1e-9, s.planning_time + s.simplify_time))
            len_b.append(s.length_before)
            len_a.append(s.length_after)
        rows.append({
            "planner": name,
            "queries": len(queries),
            "success_rate": ok / max(1, len(queries)),
            "plan_median_ms": pct(plan_t, 50) * 1e3,
            "plan_p95_ms": pct(plan_t, 95) * 1e3,
            "simplify_median_ms": pct(simp_t, 50) * 1e3,
            "total_median_ms": pct(total_t, 50) * 1e3,
            "total_p95_ms": pct(total_t, 95) * 1e3,
            "checks_per_s_median": pct(rates, 50),
            "length_before_median": pct(len_b, 50),
            "length_after_median": pct(len_a, 50),
        })
    header = (f"{'planner':<11} {'ok':>5} {'plan med':>9} {'plan p95':>9} {'simp med':>9} "
              f"{'total med':>10} {'total p95':>10} {'checks/s':>9} {'len before':>10} {'after':>6}")
    print(header)
    print("-" * len(header))
    for r in rows:
        print(f"{r['planner']:<11} {r['success_rate']:>5.0%} {r['plan_median_ms']:>7.1f}ms "
              f"{r['plan_p95_ms']:>7.1f}ms {r['simplify_median_ms']:>7.1f}ms "
              f"{r['total_median_ms']:>8.1f}ms {r['total_p95_ms']:>8.1f}ms "
              f"{r['checks_per_s_median']:>9,.0f} {r['length_before_median']:>10.2f} "
              f"{r['length_after_median']:>6.2f}")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({
        "scene": scene.name,
        "queries": len(queries),
        "seed": args.seed,
        "time_limit_s": args.time_limit,
        "machine": platform.platform(),
        "raw_checks_per_s": raw,
        "planners": rows,
    }, indent=2) + "\n")
    print(f"wrote {args.output}")
    world.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
