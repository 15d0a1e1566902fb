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

    python bench/robustness.py [--seeds 20] [--kinds nudge drop nudge+drop] [--workers 2]
    python bench/robustness.py --strategies trees open-loop --noise 0.003
    python bench/robustness.py --campaign bench/campaigns/bartender.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tampbt.evaluation.campaign import CampaignStore, ProgressBar, Where, execute
from tampbt.evaluation.report import text_report, write_results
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
    args = parser.parse_args()
    if args.campaign:
        campaign = read_campaign(args.campaign, warn=lambda m: print(m, file=sys.stderr))
        stem = f"robustness-{args.campaign.stem}"
    else:
        campaign = campaign_from_args(args.scenario, args.kinds, args.seeds, args.strategies,
                                      args.noise)
        stem = "robustness" + (f"-noise{args.noise:g}" if args.noise else "")
    out = RESULTS / stem
    store = CampaignStore(out, campaign, resume=args.resume)
    print(f"{len(campaign.jobs())} runs on {args.workers} workers -> {out}", file=sys.stderr)
    records = execute(campaign, store, Where(workers=args.workers), ProgressBar())
    result, pictures = write_results(campaign, records, out)
    print(text_report(result))
    print(f"wrote {out / 'campaign.json'}, " + ", ".join(str(p) for p in pictures))

if __name__ == "__main__":
    main()
