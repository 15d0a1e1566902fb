"""Campaign throughput: runs per minute of the same small campaign with 1 and 2 local
worker processes and as Ray tasks on a local Ray head (started here, ``num_cpus=2``),
measured side by side in one run (the modes alternate when --rounds > 1, so a change of
machine load hits them alike). Also checks that every mode gave the same results
(``tampbt.evaluation.runs.DETERMINISTIC`` fields).

The Ray head's start-up is timed apart and not counted in its runs per minute (a cluster
is started once for many campaigns). Writes bench/results/campaign_throughput.json.

    python bench/campaign_throughput.py [--seeds 3] [--rounds 1] [--kinds nudge drop]
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"
MODES = ("1 worker", "2 workers", "Ray, 2 CPUs")


def run_mode(mode: str, campaign, folder: Path) -> tuple[float, list[dict]]:  # type: ignore[no-untyped-def]
    """Wall seconds for the whole campaign in ``mode``, and its records."""
    from tampbt.evaluation.campaign import CampaignStore, Where, execute

    where = (Where(workers=1) if mode == "1 worker" else Where(workers=2)
             if mode == "2 workers" else Where(ray_address="auto"))
    store = CampaignStore(folder, campaign, resume=False)
    started = time.perf_counter()
    records = execute(campaign, store, where)
    return time.perf_counter() - started, records


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--kinds", nargs="+", default=["nudge", "drop"])
    parser.add_argument("--strategies", nargs="+", default=["trees", "open-loop"])
    args = parser.parse_args()

    # a token of this run's own: a local ray.init() would otherwise write
    # ~/.ray/auth_token, which every Ray cluster started later on this machine picks up
    os.environ.setdefault("RAY_AUTH_MODE", "token")
    os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))
    import ray

    from tampbt.evaluation.runs import DETERMINISTIC
    from tampbt.evaluation.spec import campaign_from_args

    campaign = campaign_from_args("bartender", args.kinds, args.seeds, args.strategies)
    runs = len(campaign.jobs())
    scratch = Path(tempfile.mkdtemp(prefix="tbbench-", dir="/tmp"))  # short: Ray sockets
    walls: dict[str, list[float]] = {m: [] for m in MODES}
    reference: dict[str, dict] | None = None
    mismatches = 0
    load_before = os.getloadavg()
    try:
        started = time.perf_counter()
        ray.init(num_cpus=2, object_store_memory=100 * 1024 * 1024, include_dashboard=False,
                 logging_level="ERROR", log_to_driver=False, _temp_dir=str(scratch / "ray"))
        ray_start_s = time.perf_counter() - started
        for round_ in range(args.rounds):
            order = MODES if round_ % 2 == 0 else MODES[::-1]
            for mode in order:
                wall, records = run_mode(mode, campaign, scratch / f"r{round_}-{mode[0]}")
                walls[mode].append(wall)
                print(f"round {round_ + 1}: {mode:<12} {runs} runs in {wall:6.1f} s",
                      file=sys.stderr, flush=True)
                by_id = {r["id"]: r for r in records}
                if reference is None:
                    reference = by_id
                else:
                    mismatches += sum(any(by_id[j].get(f) != reference[j].get(f)
                                          for f in DETERMINISTIC) for j in reference)
    finally:
        ray.shutdown()
        shutil.rmtree(scratch, ignore_errors=True)

    rows = []
    base = runs * 60 / min(walls["1 worker"])
    for mode in MODES:
        best = min(walls[mode])
        rows.append({"mode": mode, "runs": runs, "rounds": args.rounds,
                     "best_wall_s": round(best, 2), "walls_s": [round(w, 2) for w in walls[mode]],
                     "runs_per_min": round(runs * 60 / best, 2),
                     "vs_1_worker": round(runs * 60 / best / base, 2)})
    result = {"campaign": campaign.to_json(), "cpus": os.cpu_count(),
              "load_before": [round(v, 2) for v in load_before],
              "load_after": [round(v, 2) for v in os.getloadavg()],
              "ray_start_s": round(ray_start_s, 2), "result_mismatches": mismatches,
              "rows": rows}
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "campaign_throughput.json").write_text(json.dumps(result, indent=1))
    print(f"{'mode':<13}{'runs':>5}{'best wall s':>12}{'runs/min':>10}{'vs 1 worker':>12}")
    for row in rows:
        print(f"{row['mode']:<13}{row['runs']:>5}{row['best_wall_s']:>12.1f}"
              f"{row['runs_per_min']:>10.1f}{row['vs_1_worker']:>12.2f}")
    print(f"Ray head start-up {ray_start_s:.1f} s (not counted); {mismatches} result "
          f"mismatches between modes; load average {load_before[0]:.1f} before, "
          f"{os.getloadavg()[0]:.1f} after, on {os.cpu_count()} CPUs")
    return 0 if mismatches == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
