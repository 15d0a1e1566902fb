"""``tampbt campaign``: robustness campaigns, strategies side by side, local or on Ray."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from tampbt.cli.common import non_negative_float, positive_float, print_json

CAMPAIGN_HELP = """\
Runs a scenario many times under perturbations and answers "how robust is the execution,
and what does each part of it buy?": success per perturbation and strategy with 95%
Wilson intervals, unplanned contacts, replans, recovery and planning time.

TARGET is a campaign file (JSON, docs/campaign.md) or a scenario (a TAMP configuration
or a built-in example: bartender, rearrange) with --kinds and --seeds.

strategies (--strategies, default all four):
  trees          the generated trees with the plan-suffix monitor (tampbt's default)
  literal        the paper's literal Task Level pre-condition: the perceived state must
                 equal the one the plan expects, else ReplanTasks
  replan-always  replan the whole task on every change of the perceived world
  open-loop      the planned motions played without checks (the baseline)

kinds (--kinds; join several in one run with '+'): {kinds},
e.g. --kinds nudge drop nudge+drop. Each strikes at a time drawn
per seed in its window; the same seed gives the same times to every strategy.

writes to -o DIR (default out/campaign): runs.jsonl (every run, appended as it finishes),
campaign.json (the campaign, every run and the per-group figures), success.png,
distributions.png; --records keeps each run's full record folder under DIR/records/
(without it nothing is left in the temporary folder). Success counts only runs where a
perturbation changed the world: a group with none shows n/a; "plan t/o" counts the runs
that failed because a motion was not found within its planner's time limit.
An interrupted campaign keeps its finished runs: the same command with --resume
completes it. Results are the same with any --workers or on Ray.

examples:
  tampbt campaign bartender --kinds nudge drop nudge+drop --seeds 10 --workers 2
  tampbt campaign bench/campaigns/bartender.json -o out/c1
  tampbt campaign bartender --seeds 50 --ray auto          # on the cluster of this node
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``campaign``."""
    from tampbt.evaluation.spec import COMBINATIONS, SINGLE_KINDS, STRATEGIES, WINDOWS

    parser = subparsers.add_parser("campaign", help="robustness campaign: strategies x "
                                   "perturbations x seeds",
                                   description=CAMPAIGN_HELP.replace(
                                       "{kinds}", " ".join(WINDOWS)),
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("target", metavar="FILE|SCENARIO")
    parser.add_argument("--kinds", nargs="+", metavar="KIND[+KIND]",
                        help="perturbation kinds or combinations (default: the six kinds "
                        "and " + ", ".join(COMBINATIONS) + ")")
    parser.add_argument("--seeds", type=int, metavar="N", help="seeds 0..N-1 (default 20)")
    parser.add_argument("--strategies", nargs="+", metavar="NAME",
                        help="strategies to compare (default: " + " ".join(STRATEGIES) + ")")
    parser.add_argument("--noise", type=non_negative_float, metavar="M",
                        help="perception position noise, std dev in metres (default 0)")
    parser.add_argument("--max-wall", type=positive_float, metavar="S",
                        help="a run longer than this (wall s) is a timeout (default 120)")
    parser.add_argument("--workers", type=int, default=1, metavar="N",
                        help="local worker processes (default 1)")
    parser.add_argument("--ray", metavar="ADDRESS|auto",
                        help="run each job as a Ray task on this cluster instead")
    parser.add_argument("-o", "--output", default="out/campaign", metavar="DIR",
                        help="output folder (default out/campaign)")
    parser.add_argument("--resume", action="store_true",
                        help="complete the campaign already in DIR (same file and flags)")
    parser.add_argument("--records", action="store_true",
                        help="keep every run's full record folder (DIR/records/...)")
    parser.add_argument("--json", action="store_true",
                        help="print campaign.json on stdout instead of the table")
    parser.set_defaults(handler=campaign, single_kinds=SINGLE_KINDS, combinations=COMBINATIONS)


def _campaign(args: argparse.Namespace):
    from dataclasses import replace

    from tampbt.errors import UsageError
    from tampbt.evaluation.spec import (
        STRATEGIES,
        campaign_from_args,
        check_strategies,
        read_campaign,
    )
    from tampbt.scenarios import resolve_config

    if args.target.endswith(".json"):
        if args.kinds:
            raise UsageError("--kinds goes with a scenario, not a campaign file",
                             hint="list the runs in the file's \"runs\"")
        found = read_campaign(args.target, warn=lambda m: print(m, file=sys.stderr))
        changes: dict[str, Any] = {}
        if args.seeds is not None:
            changes["seeds"] = tuple(range(args.seeds))
        if args.strategies:
            changes["strategies"] = check_strategies(args.strategies)
        if args.noise is not None:
            changes["noise"] = args.noise
        if args.max_wall is not None:
            changes["max_wall_s"] = args.max_wall
        found = replace(found, **changes)
        from tampbt.scenarios import EXAMPLES

        if found.scenario not in EXAMPLES:
            found = replace(found, scenario=resolve_config(found.scenario))
        return found
    kinds = args.kinds or [*args.single_kinds, *args.combinations]
    scenario = resolve_config(args.target)
    from tampbt.scenarios import EXAMPLES

    if args.target in EXAMPLES:
        scenario = args.target  # built in: the workers have it
    return campaign_from_args(scenario, kinds, 20 if args.seeds is None else args.seeds,
                              args.strategies or list(STRATEGIES), args.noise or 0.0,
                              args.max_wall or 120.0)


def campaign(args: argparse.Namespace) -> int:
    """Handler of ``tampbt campaign``."""
    from tampbt.errors import UsageError
    from tampbt.evaluation.campaign import CampaignStore, ProgressBar, Where, execute
    from tampbt.evaluation.report import campaign_problem, text_report, write_results

    if args.workers < 1:
        raise UsageError("--workers must be at least 1")
    spec = _campaign(args)
    out = Path(args.output)
    store = CampaignStore(out, spec, resume=args.resume)
    jobs = spec.jobs()
    where = Where(workers=args.workers, ray_address=args.ray)
    place = f"Ray at {args.ray}" if args.ray else f"{args.workers} local worker(s)"
    if not args.json:
        print(f"campaign: {len(spec.groups)} group(s) x {len(spec.strategies)} strategies x "
              f"{len(spec.seeds)} seeds = {len(jobs)} runs on {place}", file=sys.stderr)
    try:
        records = execute(spec, store, where, ProgressBar(quiet=args.json),
                          records=args.records)
    except KeyboardInterrupt:
        kept = len(store.finished())
        print(f"\ninterrupted: {kept} of {len(jobs)} runs kept in {store.runs_file}; "
              "the same command with --resume completes the campaign", file=sys.stderr)
        return 130
    result, pictures = write_results(spec, records, out, campaign_problem(spec.scenario))
    if args.json:
        print_json(result)
        return 0
    print(text_report(result))
    print(f"\nwrote {out / 'campaign.json'}, {out / 'runs.jsonl'}, "
          + ", ".join(str(p) for p in pictures))
    return 0

