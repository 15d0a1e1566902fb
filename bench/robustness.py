"""Robustness benchmark: the campaign of ``tampbt campaign`` with the bench's defaults.

The bartender under the six perturbation kinds and six combinations of two or three, 20
seeds, every strategy side by side on the same seeds (the generated trees, the paper's
literal Task Level pre-condition, replanning the whole task on every change, open-loop
playback). The table gives per group and strategy: success over the runs where a
perturbation was applied (goal verified in the simulator, no unplanned contact) with its
95% Wilson interval, runs with unplanned contacts, runs where no perturbation changed
anything (``n/a``, not counted), replans, recovery and replanning time. Everything is
written to bench/results/robustness/ (campaign.json, runs.jsonl, success.png,
distributions.png); an interrupted run is completed by calling it again with --resume.

``--baseline SRC`` runs the same campaign (same seeds, so the same perturbations) again, a
group at a time alternating this checkout's ``src`` and another checkout's (e.g.
``git archive HEAD~5 src | tar -x -C /tmp/base``), in this one run, and prints both side by
side per group: success, replans, simulated time,
the runs whose outcome, replans and simulated time are identical on both sides, and the
ratio of mean wall time per run (this / baseline). Written to results/robustness-vs-base.json.

    python bench/robustness.py [--seeds 20] [--kinds nudge drop nudge+drop] [--workers 2]
    python bench/robustness.py --strategies trees open-loop --noise 0.003
    python bench/robustness.py --campaign bench/campaigns/bartender.json
    python bench/robustness.py --seeds 5 --kinds nudge drop relocate obstacle \
        --strategies trees --baseline /tmp/base/src
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from tampbt.evaluation.campaign import CampaignStore, ProgressBar, Where, execute
from tampbt.evaluation.report import campaign_problem, text_report, write_results
from tampbt.evaluation.spec import (
    COMBINATIONS,
    SINGLE_KINDS,
    STRATEGIES,
    campaign_from_args,
    read_campaign,
)

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="bartender")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--kinds", nargs="*", default=[*SINGLE_KINDS, *COMBINATIONS])
    parser.add_argument("--strategies", nargs="*", default=list(STRATEGIES))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--noise", type=float, default=0.0, metavar="M",
                        help="perception position noise, std dev in metres (default 0)")
    parser.add_argument("--campaign", type=Path, metavar="FILE",
                        help="a campaign file instead (docs/campaign.md)")
    parser.add_argument("--resume", action="store_true", help="complete an interrupted run")
    parser.add_argument("--baseline", metavar="SRC", type=Path,
                        help="also run the campaign with this checkout's src folder, side by side")
    parser.add_argument("--out", type=Path, metavar="DIR", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.campaign:
        campaign = read_campaign(args.campaign, warn=lambda m: print(m, file=sys.stderr))
        stem = f"robustness-{args.campaign.stem}"
    else:
        campaign = campaign_from_args(args.scenario, args.kinds, args.seeds, args.strategies,
                                      args.noise)
        stem = "robustness" + (f"-noise{args.noise:g}" if args.noise else "")
    out = args.out or RESULTS / stem
    if args.baseline:
        if args.campaign:
            parser.error("--baseline compares campaigns given by --kinds, not --campaign")
        compare_with_baseline(args, out, stem)
        return
    store = CampaignStore(out, campaign, resume=args.resume)
    print(f"{len(campaign.jobs())} runs on {args.workers} workers -> {out}", file=sys.stderr)
    records = execute(campaign, store, Where(workers=args.workers), ProgressBar())
    result, pictures = write_results(campaign, records, out,
                                     campaign_problem(campaign.scenario))
    print(text_report(result))
    print(f"wrote {out / 'campaign.json'}, " + ", ".join(str(p) for p in pictures))


def compare_with_baseline(args: argparse.Namespace, out: Path, stem: str) -> None:
    """The same campaign again, a group at a time, alternating this checkout and the
    baseline (so that both sides see the same load), then the side-by-side table."""
    this_src = Path(__file__).resolve().parents[1] / "src"
    forwarded = _forwarded(sys.argv[1:])
    records: dict[str, list[dict]] = {"this": [], "base": []}
    for kind in args.kinds:
        for side, src in (("this", this_src), ("base", args.baseline.resolve())):
            folder = out.with_name(f"{out.name}-{side}-{kind.replace('+', '_')}")
            command = [sys.executable, __file__, *_without_kinds(forwarded), "--kinds", kind,
                       "--out", str(folder)]
            env = {**os.environ, "PYTHONPATH": str(src), "PYTHONHASHSEED": "0"}
            print(f"{side}: {kind} -> {folder}", file=sys.stderr)
            subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
            records[side] += json.loads((folder / "campaign.json").read_text())["runs"]
    rows = side_by_side(records["this"], records["base"])
    print(side_by_side_table(rows))
    RESULTS.mkdir(exist_ok=True)
    target = RESULTS / f"{stem}-vs-base.json"
    target.write_text(json.dumps({"baseline": str(args.baseline), "rows": rows}, indent=1))
    print(f"wrote {target}")


def _without_kinds(argv: list[str]) -> list[str]:
    """``argv`` without its --kinds list (the comparison runs one kind at a time)."""
    kept, skipping = [], False
    for arg in argv:
        if arg == "--kinds":
            skipping = True
        elif skipping and not arg.startswith("--"):
            continue
        else:
            skipping = False
            kept.append(arg)
    return kept


def _forwarded(argv: list[str]) -> list[str]:
    """The command line without --baseline/--out/--resume (the baseline runs fresh)."""
    kept, skip = [], False
    for arg in argv:
        if skip:
            skip = False
        elif arg in ("--baseline", "--out"):
            skip = True
        elif not arg.startswith(("--baseline=", "--out=")) and arg != "--resume":
            kept.append(arg)
    return kept


def side_by_side(this: list[dict], base: list[dict]) -> list[dict]:
    """Per (group, strategy): both sides' figures over the same run ids."""
    by_id = {r["id"]: r for r in base}
    keys = list(dict.fromkeys((r["group"], r["strategy"]) for r in this))
    rows = []
    for group, strategy in keys:
        pairs = [(r, by_id[r["id"]]) for r in this
                 if (r["group"], r["strategy"]) == (group, strategy) and r["id"] in by_id]
        if not pairs:
            continue

        def figures(runs: list[dict]) -> dict:
            return {"success": sum(r["outcome"] == "success" for r in runs) / len(runs),
                    "replans": statistics.mean(sum(r.get("replans", {}).values())
                                               for r in runs),
                    "sim_s": statistics.mean(r.get("sim_s") or 0.0 for r in runs),
                    "wall_s": statistics.mean(r.get("wall_s") or 0.0 for r in runs)}

        a, b = figures([p[0] for p in pairs]), figures([p[1] for p in pairs])
        same = sum(x["outcome"] == y["outcome"] and x.get("replans") == y.get("replans")
                   and x.get("sim_s") == y.get("sim_s") for x, y in pairs)
        rows.append({"group": group, "strategy": strategy, "runs": len(pairs), "this": a,
                     "baseline": b, "identical_runs": same,
                     "wall_ratio": a["wall_s"] / b["wall_s"] if b["wall_s"] else None})
    return rows


def side_by_side_table(rows: list[dict]) -> str:
    """The side-by-side rows as a fixed-width text table."""
    head = (f"{'group':<22}{'strategy':<15}{'runs':>5}{'success':>9}{'base':>7}"
            f"{'replans':>9}{'base':>7}{'sim s':>8}{'base':>8}{'identical':>10}{'wall x':>8}")
    lines = [head, "-" * len(head)]
    for r in rows:
        a, b = r["this"], r["baseline"]
        ratio = f"{r['wall_ratio']:.2f}" if r["wall_ratio"] is not None else "-"
        lines.append(f"{r['group']:<22}{r['strategy']:<15}{r['runs']:>5}"
                     f"{100 * a['success']:>8.0f}%{100 * b['success']:>6.0f}%"
                     f"{a['replans']:>9.2f}{b['replans']:>7.2f}{a['sim_s']:>8.2f}{b['sim_s']:>8.2f}"
                     f"{r['identical_runs']:>6}/{r['runs']:<3}{ratio:>8}")
    return "\n".join(lines)

if __name__ == "__main__":
    main()
