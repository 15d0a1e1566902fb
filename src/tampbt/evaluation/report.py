"""A campaign's figures: per group and strategy, with 95% Wilson intervals; the table,
the JSON and the plots.

Success counts only runs where a perturbation changed the world (``applied``); the others
are shown apart (``n/a``), never as recoveries, and a group where none was applied has no
rate at all (``n/a`` in the table, ``null`` in the JSON, no bar in the plot). A run with an
unplanned contact is a failure already (its outcome says so); the table shows how many
had one. Whether a group is recoverable is judged with the loaded problem when there is
one (a removed object that the goal does not need is recoverable).
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.evaluation.spec import Campaign

if TYPE_CHECKING:
    from tampbt.tamp.problem import TampProblem

Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (95% by default); (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def campaign_problem(scenario: str) -> TampProblem | None:
    """The campaign's problem (a built-in name or a configuration's path), loaded to judge
    which groups are recoverable (a removed object the goal does not need); None when it
    cannot be read here (a scenario shipped from elsewhere: the runs said why)."""
    from tampbt.errors import TampbtError
    from tampbt.scenarios import resolve_config
    from tampbt.tamp.problem import load_tamp_problem

    try:
        return load_tamp_problem(resolve_config(scenario))
    except (TampbtError, OSError):
        return None


def summarize(campaign: Campaign, records: list[dict],
              problem: TampProblem | None = None) -> list[dict]:
    """One row per (group, strategy), in the campaign's order. Only runs with a
    perturbation applied count; with none, the rates are ``None`` (n/a). ``problem``
    (the campaign's, loaded) decides which groups are recoverable."""
    rows = []
    for group in campaign.groups:
        for strategy in campaign.strategies:
            every = [r for r in records if r["group"] == group.name
                     and r["strategy"] == strategy]
            if not every:
                continue
            runs = [r for r in every if r.get("applied", True)]
            rows.append({"group": group.name, "strategy": strategy, "runs": len(runs),
                         "not_applied": len(every) - len(runs), **_rates(runs),
                         "recoverable": group.recoverable_in(problem),
                         # replans and times describe the runs even when none counts
                         **_described(runs or every)})
    return rows


def _rates(runs: list[dict]) -> dict:
    """Success (with its interval) and the kinds of failure over ``runs``, those with a
    perturbation applied; with none, nothing was recovered from: no rate (not 100 %)."""
    ok = sum(r["outcome"] == "success" for r in runs)
    low, high = wilson(ok, len(runs))
    return {
        "success": ok / len(runs) if runs else None,
        "success_low": low if runs else None, "success_high": high if runs else None,
        "clean_failures": sum(r["outcome"] == "failure" and "unreachable" in r.get("reason", "")
                              and not r.get("planner_timeout") for r in runs),
        "planner_timeouts": sum(bool(r.get("planner_timeout")) for r in runs),
        "with_contacts": sum(bool(r.get("contacts")) for r in runs),
        "crashes": sum(r["outcome"] == "crash" for r in runs),
        "timeouts": sum(r["outcome"] == "timeout" for r in runs),
    }


def _described(runs: list[dict]) -> dict:
    """Mean replans and wall time, median recovery and replanning times of ``runs``."""
    replanned = [r["replans"] for r in runs if "replans" in r]
    return {
        "motion_replans": statistics.mean(r["motion"] for r in replanned) if replanned else 0.0,
        "task_replans": statistics.mean(r["task"] for r in replanned) if replanned else 0.0,
        "recovery_s": _median([r["recovery_s"] for r in runs
                               if r.get("recovery_s") is not None]),
        "goal_after_s": _median([r["goal_after_s"] for r in runs
                                 if r.get("goal_after_s") is not None]),
        "replanning_s": _median([r["replanning_s"] for r in runs
                                 if r.get("replanning_s") is not None]),
        "wall_s": statistics.mean(r.get("wall_s", 0.0) for r in runs),
    }


def table(rows: list[dict]) -> str:
    """The rows as a fixed-width text table."""
    width = max([len("group"), *(len(r["group"]) for r in rows)]) + 2
    swidth = max([len("strategy"), *(len(r["strategy"]) for r in rows)]) + 2
    head = (f"{'group':<{width}}{'strategy':<{swidth}}{'runs':>5}{'n/a':>5}{'success':>9}"
            f"{'95% CI':>13}{'contact':>8}{'crash':>6}{'plan t/o':>9}{'motion rp':>10}"
            f"{'task rp':>8}"
            f"{'recover s':>10}{'to goal s':>10}{'replan s':>9}{'wall s':>8}")
    lines = [head, "-" * len(head)]

    def fmt(value: float | None, spec: str) -> str:
        return "-" if value is None else format(value, spec)

    for r in rows:
        if r["success"] is None:  # no perturbation applied: no rate
            rate, interval = "n/a", "-"
        else:
            rate = f"{100 * r['success']:.0f}%"
            interval = f"{100 * r['success_low']:.0f}-{100 * r['success_high']:.0f}%"
        lines.append(
            f"{r['group']:<{width}}{r['strategy']:<{swidth}}{r['runs']:>5}"
            f"{r['not_applied']:>5}{rate:>9}{interval:>13}"
            f"{r['with_contacts']:>8}{r['crashes'] + r['timeouts']:>6}"
            f"{r.get('planner_timeouts', 0):>9}"
            f"{r['motion_replans']:>10.2f}{r['task_replans']:>8.2f}"
            f"{fmt(r['recovery_s'], '.2f'):>10}{fmt(r['goal_after_s'], '.1f'):>10}"
            f"{fmt(r['replanning_s'], '.2f'):>9}{r['wall_s']:>8.1f}")
    return "\n".join(lines)


def overall(rows: list[dict], records: list[dict]) -> dict[str, dict]:
    """Per strategy over the recoverable groups: success with its interval."""
    out: dict[str, dict] = {}
    recoverable = {r["group"] for r in rows if r["recoverable"]}
    for strategy in dict.fromkeys(r["strategy"] for r in rows):
        runs = [r for r in records if r["strategy"] == strategy and r["group"] in recoverable
                and r.get("applied", True)]
        ok = sum(r["outcome"] == "success" for r in runs)
        low, high = wilson(ok, len(runs))
        out[strategy] = {"runs": len(runs), "success": ok / len(runs) if runs else None,
                         "success_low": low if runs else None,
                         "success_high": high if runs else None,
                         "with_contacts": sum(bool(r.get("contacts")) for r in runs),
                         "planner_timeouts": sum(bool(r.get("planner_timeout"))
                                                 for r in runs)}
    return out


COLOURS = {"trees": "#2a7ab0", "literal": "#6aa84f", "replan-always": "#e69138",
           "open-loop": "#c8553d"}


def plot(campaign: Campaign, rows: list[dict], records: list[dict], folder: Path) -> list[Path]:
    """``success.png`` (per group and strategy, 95% Wilson intervals) and
    ``distributions.png`` (replans and recovery time per strategy)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    groups = [g.name for g in campaign.groups]
    strategies = list(campaign.strategies)
    fig, ax = plt.subplots(figsize=(min(16.0, max(8.0, 0.3 * len(groups) * len(strategies) + 3)),
                                    5))
    width = 0.8 / len(strategies)
    x = np.arange(len(groups))
    for i, strategy in enumerate(strategies):
        # a group with no applied perturbation has no rate: no bar, "n/a" written there
        mine = {r["group"]: r for r in rows if r["strategy"] == strategy
                and r["success"] is not None}
        values = [100 * mine[g]["success"] if g in mine else 0.0 for g in groups]
        # clamped: at 0 % or 100 % the interval's end differs from the rate by rounding
        low = [max(0.0, values[k] - 100 * mine[g]["success_low"]) if g in mine else 0.0
               for k, g in enumerate(groups)]
        high = [max(0.0, 100 * mine[g]["success_high"] - values[k]) if g in mine else 0.0
                for k, g in enumerate(groups)]
        where = x - 0.4 + width * (i + 0.5)
        ax.bar(where, values, width=width, label=strategy,
               color=COLOURS.get(strategy), yerr=[low, high], capsize=2,
               error_kw={"elinewidth": 0.8})
        for k, g in enumerate(groups):
            if g not in mine and any(r["group"] == g and r["strategy"] == strategy
                                     for r in rows):
                ax.text(where[k], 2, "n/a", ha="center", va="bottom", fontsize=7,
                        rotation=90)
    ax.set_xticks(x, groups, rotation=25, ha="right", fontsize=8)
    ax.set_ylabel("success (%), 95% Wilson interval")
    ax.set_ylim(0, 105)
    unrecoverable = [r["group"] for r in rows if not r["recoverable"]]
    unrecoverable = list(dict.fromkeys(unrecoverable))
    note = f" ({', '.join(unrecoverable)}: unrecoverable)" if unrecoverable else ""
    ax.set_title(f"{Path(campaign.scenario).stem}: success per perturbation and strategy"
                 f"{note}", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=len(strategies),
              fontsize=8)
    fig.tight_layout()
    success = folder / "success.png"
    fig.savefig(success, dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, (title, key) in zip(axes, (("ReplanMotion per run", "motion"),
                                       ("ReplanTasks per run", "task"),
                                       ("recovery time (simulated s)", "recovery_s")),
                                strict=True):
        data = []
        for strategy in strategies:
            theirs = [r for r in records if r["strategy"] == strategy and "replans" in r]
            if key in ("motion", "task"):
                data.append([r["replans"][key] for r in theirs])
            else:
                data.append([r["recovery_s"] for r in theirs if r.get("recovery_s") is not None])
        # a strategy without values (open loop never replans) gets an empty slot, not a 0
        ax.boxplot([d if d else [float("nan")] for d in data], tick_labels=strategies)
        ax.set_title(title, fontsize=10)
        ax.tick_params(axis="x", labelsize=8, rotation=20)
    fig.tight_layout()
    distributions = folder / "distributions.png"
    fig.savefig(distributions, dpi=120)
    plt.close(fig)
    return [success, distributions]


def write_results(campaign: Campaign, records: list[dict], folder: Path,
                  problem: TampProblem | None = None) -> tuple[dict, list[Path]]:
    """``campaign.json`` (the campaign, per-group and per-strategy figures, every run) and
    the plots in ``folder``; returns that JSON and the pictures' paths. ``problem``: the
    campaign's problem, loaded (which groups are recoverable; see :func:`summarize`)."""
    import json

    rows = summarize(campaign, records, problem)
    result = {"campaign": campaign.to_json(), "groups": rows,
              "strategies": overall(rows, records), "runs": records}
    (folder / "campaign.json").write_text(json.dumps(result, indent=1))
    return result, plot(campaign, rows, records, folder)


def text_report(result: dict) -> str:
    """The table, a line per strategy, and how many runs changed nothing."""
    lines = [table(result["groups"]), ""]
    for strategy, f in result["strategies"].items():
        if f["success"] is None:
            lines.append(f"{strategy:>14}: n/a: no recoverable run with a perturbation "
                         "applied")
            continue
        lines.append(f"{strategy:>14}: {100 * f['success']:.1f}% success "
                     f"({100 * f['success_low']:.1f}-{100 * f['success_high']:.1f}% 95% CI) "
                     f"over {f['runs']} recoverable runs with a perturbation applied; "
                     f"{f['with_contacts']} with unplanned contacts, "
                     f"{f.get('planner_timeouts', 0)} with a planner time-out")
    not_applied = sum(not r.get("applied", True) for r in result["runs"])
    lines.append(f"{not_applied} run(s) where no perturbation changed anything (n/a, not "
                 "counted)")
    return "\n".join(lines)
