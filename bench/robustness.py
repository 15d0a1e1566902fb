"""Robustness campaign: perturbation kinds x seeds, closed loop (the generated trees) and an
open-loop baseline (the planned motions played without any checks) side by side.

Each run is the bartender (or --scenario) with one perturbation at a seeded random time,
or a combination (``nudge+drop``: each of its kinds at a seeded time in its own window).
Reports per kind: success rate over the runs where a perturbation was applied (goal
verified in the simulator and no unplanned contact), runs with unplanned contacts, runs
where no perturbation changed anything (shown apart, not counted as recoveries),
clean-failure rate where the perturbation is unrecoverable (remove), replans, time to
recover (perturbation to the end of the first replanning, simulated s; '-' when it
recovered without replanning), time from the perturbation to the goal, and the median
ReplanMotion / ReplanTasks times (wall clock). Writes bench/results/robustness.json and
bench/results/robustness.png.

    python bench/robustness.py [--seeds 20] [--kinds nudge relocate ...] [--workers 2]
    python bench/robustness.py --kinds nudge+drop obstacle+obstacle:ahead
    python bench/robustness.py --campaign bench/campaigns/bartender.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"
TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
WINDOWS = {  # when (simulated s) each kind strikes, drawn per seed
    "nudge": (0.5, 2.5), "relocate": (3.0, 12.0), "remove": (0.5, 10.0),
    "drop": (1.0, 15.0), "obstacle": (0.5, 5.0), "goal": (2.0, 25.0),
    "obstacle:ahead": (6.0, 20.0),  # on the drive under way: the robot must stop
}
SINGLE = ["nudge", "relocate", "remove", "drop", "obstacle", "goal"]
COMBINATIONS = [  # two and three perturbations in one run
    "obstacle+obstacle:ahead", "nudge+drop", "nudge+obstacle", "relocate+obstacle:ahead",
    "nudge+obstacle+drop", "obstacle+obstacle:ahead+nudge",
]
UNRECOVERABLE = {"remove"}


def seeded_perturbations(label: str, seed: int) -> list:
    """The perturbations of ``label`` (kinds joined by '+'), each at a time drawn from its
    window with a generator seeded by the seed and the kind."""
    from tampbt.execution.perturb import Perturbation

    out = []
    for position, spec in enumerate(label.split("+")):
        rng = np.random.default_rng(seed * 101 + list(WINDOWS).index(spec) + 7 * position)
        low, high = WINDOWS[spec]
        kind, _, target = spec.partition(":")
        out.append(Perturbation(kind, target or None, round(float(rng.uniform(low, high)), 2)))
    return out


def one_run(job: tuple[str, str, int, bool, tuple[str, ...], float]) -> dict:
    """One execution; returns its summary (runs in a worker process).

    ``job`` = (config, label, seed, open_loop, perturbations): with no perturbations the
    label is a kind and one perturbation of it strikes at a seeded time in its window.
    """
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.runner import RunOptions, run_scenario

    config, kind, seed, open_loop, given, noise = job
    perturbations = ([Perturbation.parse(text) for text in given] if given
                     else seeded_perturbations(kind, seed))
    at = perturbations[0].at
    options = RunOptions(perturbations=perturbations, seed=seed, position_noise=noise,
                         snapshots=False, max_wall_s=120,
                         strategy="open-loop" if open_loop else "trees")
    started = time.perf_counter()
    try:
        result = run_scenario(config, options)
    except Exception as error:  # a crash is a result too, and must show in the table
        return {"kind": kind, "seed": seed, "open_loop": open_loop, "at": at,
                "outcome": "crash", "reason": repr(error), "wall_s": time.perf_counter() - started}
    return {"kind": kind, "seed": seed, "open_loop": open_loop, "at": at,
            "outcome": result.outcome, "reason": result.reason, "replans": result.replans,
            "recovery_s": result.recovery_s, "goal_after_s": result.goal_after_s, "sim_s": result.sim_time_s,
            "wall_s": result.wall_time_s, "replan_motion_ms": result.replan_motion_ms,
            "replan_tasks_s": result.replan_tasks_s, "perturbations": result.perturbations,
            "applied": result.perturbed, "unplanned_contacts": result.unplanned_contacts}


def summarize(runs: list[dict], kinds: list[str]) -> list[dict]:
    rows = []
    for kind in kinds:
        for open_loop in (False, True):
            every = [r for r in runs if r["kind"] == kind and r["open_loop"] == open_loop]
            if not every:
                continue
            # a run where nothing changed the world says nothing about recovery
            applied = [r for r in every if r.get("applied", True)]
            mine = applied or every
            ok = sum(r["outcome"] == "success" for r in mine)
            clean = sum(r["outcome"] == "failure" and "unreachable" in r["reason"] for r in mine)
            motion = [r["replans"]["motion"] for r in mine if "replans" in r]
            task = [r["replans"]["task"] for r in mine if "replans" in r]
            recovery = [r["recovery_s"] for r in mine if r.get("recovery_s") is not None]
            to_goal = [r["goal_after_s"] for r in mine if r.get("goal_after_s") is not None]
            rm = [ms for r in mine for ms in r.get("replan_motion_ms", [])]
            rt = [s for r in mine for s in r.get("replan_tasks_s", [])]
            rows.append({
                "kind": kind, "mode": "open-loop" if open_loop else "trees", "runs": len(mine),
                "not_applied": len(every) - len(applied),
                "with_contacts": sum(bool(r.get("unplanned_contacts")) for r in mine),
                "success": ok / len(mine), "clean_failure": clean / len(mine),
                "crashes": sum(r["outcome"] == "crash" for r in mine),
                "motion_replans": statistics.mean(motion) if motion else 0.0,
                "task_replans": statistics.mean(task) if task else 0.0,
                "recovery_s": statistics.median(recovery) if recovery else None,
                "goal_after_s": statistics.median(to_goal) if to_goal else None,
                "replan_motion_ms": statistics.median(rm) if rm else None,
                "replan_tasks_s": statistics.median(rt) if rt else None,
                "wall_s": statistics.mean(r["wall_s"] for r in mine),
            })
    return rows


def plot(rows: list[dict], kinds: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.arange(len(kinds))
    fig, ax = plt.subplots(figsize=(8, 4.6))
    for offset, mode, colour in ((-0.2, "trees", "#2a7ab0"), (0.2, "open-loop", "#c8553d")):
        values = [next((r["success"] for r in rows if r["kind"] == k and r["mode"] == mode), 0)
                  for k in kinds]
        ax.bar(x + offset, [100 * v for v in values], width=0.4, label=mode, color=colour)
    clean = [next((r["clean_failure"] for r in rows if r["kind"] == k and r["mode"] == "trees"),
                  0) for k in kinds]
    unrecoverable = [i for i, k in enumerate(kinds) if k in UNRECOVERABLE]
    if unrecoverable:
        ax.bar([i - 0.2 for i in unrecoverable], [100 * clean[i] for i in unrecoverable],
               width=0.4, color="#bbbbbb", hatch="//", edgecolor="#555555",
               label="trees: clean failure with the reason (unrecoverable)")
    ax.set_xticks(x, kinds)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.set_title("Bartender under perturbation: generated trees vs open-loop playback")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--kinds", nargs="*", default=SINGLE + COMBINATIONS,
                        help="kinds, or combinations joined by '+' (default: the six kinds "
                             "and " + ", ".join(COMBINATIONS) + ")")
    parser.add_argument("--scenario", default=str(TASKS / "bartender_tamp.xml"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--noise", type=float, default=0.0, metavar="M",
                        help="perception position noise, std dev in metres (default 0)")
    parser.add_argument("--replot", action="store_true",
                        help="redraw the plot from bench/results/robustness.json")
    parser.add_argument("--campaign", type=Path, metavar="FILE",
                        help="a campaign file (JSON, see bench/campaigns/bartender.json)")
    args = parser.parse_args()
    if args.replot:
        saved = json.loads((RESULTS / "robustness.json").read_text())
        kinds = list(dict.fromkeys(r["kind"] for r in saved["rows"]))
        plot(saved["rows"], kinds, RESULTS / "robustness.png")
        return
    modes = (False,) if args.no_baseline else (False, True)
    if args.campaign:
        campaign = json.loads(args.campaign.read_text())
        scenario = campaign.get("scenario", args.scenario)
        if not Path(scenario).exists():
            scenario = str(TASKS / f"{scenario}_tamp.xml")
        seeds = int(campaign.get("seeds", args.seeds))
        if not campaign.get("baseline", True):
            modes = (False,)
        entries = campaign["runs"]
        args.kinds = [entry["name"] for entry in entries]
        jobs = [(scenario, entry["name"], seed, open_loop, tuple(entry["perturb"]), args.noise)
                for entry in entries for seed in range(seeds) for open_loop in modes]
    else:
        jobs = [(args.scenario, kind, seed, open_loop, (), args.noise) for kind in args.kinds
                for seed in range(args.seeds) for open_loop in modes]
    started = time.perf_counter()
    runs = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for i, run in enumerate(pool.map(one_run, jobs), start=1):
            runs.append(run)
            if i % 10 == 0 or i == len(jobs):
                print(f"  {i}/{len(jobs)} runs ({time.perf_counter() - started:.0f} s)",
                      file=sys.stderr, flush=True)
    rows = summarize(runs, args.kinds)
    width = max(9, *(len(k) + 1 for k in args.kinds))
    header = (f"{'kind':<{width}}{'mode':<10}{'runs':>5}{'n/a':>5}{'success':>9}{'contact':>8}"
              f"{'clean fail':>11}"
              f"{'motion rp':>10}{'task rp':>8}{'recover s':>10}{'to goal s':>10}{'RM ms':>8}{'RT s':>7}"
              f"{'wall s':>8}")
    print(header)
    print("-" * len(header))

    def fmt(v: float | None, spec: str) -> str:
        return "-" if v is None else format(v, spec)

    for r in rows:
        print(f"{r['kind']:<{width}}{r['mode']:<10}{r['runs']:>5}{r['not_applied']:>5}"
              f"{100 * r['success']:>8.0f}%{r['with_contacts']:>8}"
              f"{100 * r['clean_failure']:>10.0f}%{r['motion_replans']:>10.2f}"
              f"{r['task_replans']:>8.2f}{fmt(r['recovery_s'], '.2f'):>10}"
              f"{fmt(r['goal_after_s'], '.1f'):>10}"
              f"{fmt(r['replan_motion_ms'], '.0f'):>8}{fmt(r['replan_tasks_s'], '.2f'):>7}"
              f"{r['wall_s']:>8.1f}")
    trees = [r for r in runs if not r["open_loop"] and r["kind"] not in UNRECOVERABLE
             and "remove" not in r["kind"] and r.get("applied", True)]
    if trees:
        rate = sum(r["outcome"] == "success" for r in trees) / len(trees)
        contacts = sum(bool(r.get("unplanned_contacts")) for r in trees)
        skipped = sum(not r.get("applied", True) for r in runs if not r["open_loop"])
        print(f"\nrecoverable kinds, trees: {100 * rate:.1f}% success over {len(trees)} runs "
              f"with a perturbation applied; {contacts} with unplanned contacts; "
              f"{skipped} runs where no perturbation changed anything (not counted)")
    RESULTS.mkdir(exist_ok=True)
    stem = f"robustness-{args.campaign.stem}" if args.campaign else "robustness"
    if args.noise:
        stem += f"-noise{args.noise:g}"
    (RESULTS / f"{stem}.json").write_text(json.dumps({"rows": rows, "runs": runs}, indent=1))
    plot(rows, args.kinds, RESULTS / f"{stem}.png")
    print(f"wrote {RESULTS / (stem + '.json')} and {RESULTS / (stem + '.png')}")


if __name__ == "__main__":
    main()
