"""Soak benchmark: memory, file descriptors, processes and temporary folders over long
campaigns and over a sim-server serving run after run.

``campaign``: one campaign of ``--runs`` runs (``--scenario`` under a nudge, one seed
per run, the generated trees) on ``--workers`` local worker processes, through the same
code as ``tampbt campaign``. After every finished run the resident memory (VmRSS) and
open file descriptors of every worker are read from /proc, with the ``tampbt-*``
folders in the campaign's TMPDIR. At the end: the growth of each worker's memory from
run ``--from`` to the last (the bound is 5%), and what is left (worker processes,
temporary folders).

``sim-server``: roscore and ``tampbt sim-server SCENARIO`` are started once, then
``tampbt run SCENARIO --backend ros`` runs ``--runs`` times in a row against that one
server; after each run the server's memory, descriptors and threads are read. Growth
from run ``--from`` to the last.

Growth is measured on the peak: the largest resident memory over the 100 runs from
``--from`` against the largest over the last 100 (a sample taken during a run and one
taken between runs differ by a run's working set). Both print a table, write
bench/results/soak-KIND.json and draw the curves (memory per run) to
bench/results/soak-KIND.png; ``--report FILE.json`` prints and draws a written result again.

    python bench/soak.py campaign --runs 1000 --workers 2
    python bench/soak.py sim-server --runs 200
    python bench/soak.py --report bench/results/soak-campaign.json
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"
GROWTH_BOUND = 0.05


def _status(pid: int) -> dict[str, float]:
    """VmRSS (MiB), open descriptors and threads of process ``pid``."""
    fields = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        key, _, value = line.partition(":")
        fields[key] = value.strip()
    return {"rss_mb": int(fields["VmRSS"].split()[0]) / 1024.0,
            "fds": len(os.listdir(f"/proc/{pid}/fd")),
            "threads": int(fields["Threads"])}


def _children(pid: int) -> list[int]:
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                stat = (proc / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(stat[1]) == pid and stat[0] != "Z":
                found.append(int(proc.name))
    return sorted(found)


WINDOW = 100  # runs per window of the growth measure


def _growth(series: list[float], start: int) -> float:
    """Relative growth of the peak: the largest value over the last :data:`WINDOW`
    samples against the largest over the window from ``start``. A peak, because a
    process sampled between runs and one sampled during a run differ by a run's working
    set (the two levels in the curves); a leak raises the peak."""
    if len(series) < start + WINDOW:
        return float("nan")
    return max(series[-WINDOW:]) / max(series[start:start + WINDOW]) - 1.0


def soak_campaign(args: argparse.Namespace) -> dict:
    from tampbt.evaluation.campaign import CampaignStore, Where, execute
    from tampbt.evaluation.spec import campaign_from_args

    scratch = Path(tempfile.mkdtemp(prefix="soak-"))
    tmpdir = scratch / "tmp"
    tmpdir.mkdir()
    os.environ["TMPDIR"] = str(tmpdir)  # the workers' tampbt-run-* folders go here
    tempfile.tempdir = None
    spec = campaign_from_args(args.scenario, ["nudge"], args.runs, ["trees"], 0.0)
    store = CampaignStore(scratch / "campaign", spec, resume=False)
    samples: list[dict] = []
    started = time.monotonic()

    def sample(record: dict, done: int, total: int) -> None:
        workers = {}
        for pid in _children(os.getpid()):
            try:
                workers[str(pid)] = _status(pid)
            except OSError:
                continue
        samples.append({"run": done, "t_s": round(time.monotonic() - started, 2),
                        "outcome": record.get("outcome"), "workers": workers,
                        "temporary": len(list(tmpdir.rglob("tampbt-run-*")))})
        if done % 50 == 0 or done == total:
            rss = ", ".join(f"{w['rss_mb']:.0f}" for w in workers.values())
            print(f"  {done}/{total} runs, {time.monotonic() - started:.0f} s, worker "
                  f"MiB: {rss}", file=sys.stderr, flush=True)

    records = execute(spec, store, Where(workers=args.workers), sample)
    time.sleep(1.0)  # the pool's workers exit once it is shut down
    left = {"processes": _children(os.getpid()),
            "temporary": sorted(p.name for p in tmpdir.iterdir())}
    outcomes: dict[str, int] = {}
    for record in records:
        outcomes[record["outcome"]] = outcomes.get(record["outcome"], 0) + 1
    rows = _campaign_rows(samples, args.start)
    return {"kind": "campaign", "runs": args.runs, "workers": args.workers,
            "scenario": args.scenario, "from_run": args.start, "outcomes": outcomes,
            "wall_s": round(time.monotonic() - started, 1), "rows": rows,
            "max_temporary_during": max((s["temporary"] for s in samples), default=0),
            "left": left, "samples": samples}


def _campaign_rows(samples: list[dict], start: int) -> list[dict]:
    """Per worker: memory at and after run ``start``, its growth, descriptors."""
    series: dict[str, list[float]] = {}
    fds: dict[str, list[int]] = {}
    for sample in samples:
        for pid, w in sample["workers"].items():
            series.setdefault(pid, []).append(w["rss_mb"])
            fds.setdefault(pid, []).append(w["fds"])
    return [{"worker": pid, "samples": len(values),
             "rss_at_from_mb": round(max(values[start:start + WINDOW]), 1),
             "rss_end_mb": round(max(values[-WINDOW:]), 1), "rss_max_mb": round(max(values), 1),
             "growth": round(_growth(values, start), 4),
             "fds_first": fds[pid][0], "fds_max": max(fds[pid]), "fds_end": fds[pid][-1]}
            for pid, values in series.items() if len(values) >= start + WINDOW]


def _server_row(samples: list[dict], start: int, before_first: float) -> dict:
    """The server's memory at and after run ``start``, its growth, descriptors, threads."""
    rss = [s["rss_mb"] for s in samples]
    return {"worker": "sim-server", "samples": len(rss),
            "rss_before_first_mb": round(before_first, 1),
            "rss_at_from_mb": round(max(rss[start:start + WINDOW]), 1),
            "rss_end_mb": round(max(rss[-WINDOW:]), 1), "rss_max_mb": round(max(rss), 1),
            "growth": round(_growth(rss, start), 4), "fds_first": samples[0]["fds"],
            "fds_max": max(s["fds"] for s in samples), "fds_end": samples[-1]["fds"],
            "threads_first": samples[0]["threads"], "threads_end": samples[-1]["threads"]}


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _wait_for(proc: subprocess.Popen[str], needle: str, limit_s: float) -> None:
    assert proc.stdout is not None
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if needle in line:
            return
        if not line and proc.poll() is not None:
            break
    raise SystemExit(f"the server never printed {needle!r}")


def soak_sim_server(args: argparse.Namespace) -> dict:
    scratch = Path(tempfile.mkdtemp(prefix="soak-ros-"))
    port = _free_port()
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_HOME": str(scratch / "ros"), "PYTHONHASHSEED": "0"}
    env.pop("ROS_HOSTNAME", None)
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    server = None
    try:
        time.sleep(3.0)
        server = subprocess.Popen([sys.executable, "-m", "tampbt", "sim-server",
                                   args.scenario], env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, start_new_session=True)
        _wait_for(server, "serving", 120)
        first = _status(server.pid)
        samples = []
        started = time.monotonic()
        for run in range(1, args.runs + 1):
            t0 = time.monotonic()
            result = subprocess.run(
                [sys.executable, "-m", "tampbt", "run", args.scenario, "--backend", "ros",
                 "--json", "--record", str(scratch / "run")], env=env, capture_output=True,
                text=True, timeout=600, cwd=scratch)
            try:
                outcome = json.loads(result.stdout)["outcome"]
            except (ValueError, KeyError):
                outcome = f"exit {result.returncode}: {result.stderr.strip()[-200:]}"
            samples.append({"run": run, "wall_s": round(time.monotonic() - t0, 2),
                            "outcome": outcome, **_status(server.pid)})
            if run % 10 == 0 or run == args.runs:
                s = samples[-1]
                print(f"  {run}/{args.runs} runs, {time.monotonic() - started:.0f} s, server "
                      f"{s['rss_mb']:.0f} MiB, {s['fds']} fds, {s['threads']} threads",
                      file=sys.stderr, flush=True)
        start = args.start
        outcomes: dict[str, int] = {}
        for s in samples:
            outcomes[s["outcome"]] = outcomes.get(s["outcome"], 0) + 1
        rows = [_server_row(samples, start, first["rss_mb"])]
        return {"kind": "sim-server", "runs": args.runs, "scenario": args.scenario,
                "from_run": args.start + 1, "outcomes": outcomes,
                "wall_s": round(time.monotonic() - started, 1), "rows": rows,
                "samples": samples}
    finally:
        for proc in (server, core):
            if proc is not None and proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(20)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)


def _plot(result: dict, target: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    if result["kind"] == "campaign":
        series: dict[str, tuple[list[int], list[float]]] = {}
        for s in result["samples"]:
            for pid, w in s["workers"].items():
                xs, ys = series.setdefault(pid, ([], []))
                xs.append(s["run"])
                ys.append(w["rss_mb"])
        for pid, (xs, ys) in sorted(series.items()):
            ax.plot(xs, ys, label=f"worker {pid}")
        ax.set_xlabel("runs finished in the campaign")
    else:
        ax.plot([s["run"] for s in result["samples"]],
                [s["rss_mb"] for s in result["samples"]], label="sim-server")
        ax.set_xlabel("runs served")
    ax.set_ylabel("resident memory (MiB)")
    ax.set_ylim(bottom=0)
    ax.set_title(f"soak: {result['kind']}, {result['runs']} runs of {result['scenario']}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(target, dpi=100)
    plt.close(fig)


def _table(result: dict) -> str:
    head = (f"{'process':<12} {'samples':>7} {'peak@from':>9} {'peak end':>8} {'MiB max':>8} "
            f"{'growth':>7} {'fds 1st':>7} {'fds max':>7} {'fds end':>7}")
    lines = [head, "-" * len(head)]
    for row in result["rows"]:
        flag = "" if row["growth"] < GROWTH_BOUND else "  (over the 5% bound)"
        lines.append(f"{row['worker']:<12} {row['samples']:>7} {row['rss_at_from_mb']:>9.1f} "
                     f"{row['rss_end_mb']:>8.1f} {row['rss_max_mb']:>8.1f} "
                     f"{row['growth'] * 100:>6.2f}% {row['fds_first']:>7} {row['fds_max']:>7} "
                     f"{row['fds_end']:>7}{flag}")
    lines.append(f"outcomes: {result['outcomes']}; wall {result['wall_s']} s")
    if result["kind"] == "campaign":
        lines.append(f"tampbt-* folders: at most {result['max_temporary_during']} during, "
                     f"left {result['left']['temporary']}; processes left "
                     f"{result['left']['processes']}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("kind", nargs="?", choices=["campaign", "sim-server"])
    parser.add_argument("--report", type=Path, metavar="FILE.json",
                        help="print and draw a written result again")
    parser.add_argument("--runs", type=int, help="default 1000 (campaign), 200 (sim-server)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenario", default="bartender")
    parser.add_argument("--from", dest="start", type=int, default=100,
                        help="the run from which growth is measured (default 100)")
    args = parser.parse_args()
    if args.report is not None:
        result = json.loads(args.report.read_text())
        if result["kind"] == "campaign":
            result["rows"] = _campaign_rows(result["samples"], result["from_run"])
        else:
            result["rows"] = [_server_row(result["samples"], result["from_run"] - 1,
                                          result["rows"][0]["rss_before_first_mb"])]
        print(_table(result))
        _plot(result, args.report.with_suffix(".png"))
        return
    if args.kind is None:
        parser.error("name the soak: campaign or sim-server (or --report FILE.json)")
    if args.runs is None:
        args.runs = 1000 if args.kind == "campaign" else 200
    if args.start + WINDOW > args.runs:
        parser.error(f"--from must leave at least {WINDOW} runs")
    result = soak_campaign(args) if args.kind == "campaign" else soak_sim_server(args)
    print(_table(result))
    RESULTS.mkdir(exist_ok=True)
    target = RESULTS / f"soak-{args.kind}.json"
    target.write_text(json.dumps(result, indent=1))
    _plot(result, RESULTS / f"soak-{args.kind}.png")
    print(f"wrote {target} and {RESULTS / f'soak-{args.kind}.png'}")


if __name__ == "__main__":
    main()
