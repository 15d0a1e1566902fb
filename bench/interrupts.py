"""Ctrl-C benchmark: interrupts at random moments of ``plan``, ``run``, ``campaign``,
``sim-server`` and ``view``, the way a terminal sends them (SIGINT to the whole foreground
process group).

For every command a first run to its end measures how long it takes (for the servers: until
they serve, plus a few seconds of serving); then ``--tries`` interrupts fall at moments drawn
uniformly over that span (seeded, so the same moments every call). Each try is judged on:

* **exit**: 130 with ``interrupted`` on the last line of stderr (or 0 when the command had
  already done its work when the signal came, "finished first": it had ended, or it was
  exiting and did so within the bound);
* **latency**: from the signal to the exit of the process (the bound is 1 s);
* **nothing partial**: ``plan``'s folder absent or complete (trees, solution, report, the
  pictures, the record); a run's record folder either absent or whole, with a summary that
  says how it ended, every JSON line whole; a campaign's runs.jsonl whole lines, and no
  campaign.json unless it finished; no hidden temporary files beside any output;
* **nothing left behind**: no process of the try alive after the exit (found by an
  environment marker, so also children in other sessions), no ``tampbt-*`` folder in the
  try's own TMPDIR.

The table gives per command: tries, interrupted, finished first, bad exits, median and
slowest latency, partial outputs, leftovers. Written to bench/results/interrupts.json.

    python bench/interrupts.py                      # 20 tries per command
    python bench/interrupts.py --tries 5 --commands plan run
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"
MARKER = "TAMPBT_INTERRUPT_TRY"
PNG_END = b"IEND\xaeB`\x82"
EXIT_BOUND_S = 1.0  # a Ctrl-C must end the command within this


@dataclass
class Command:
    """One command under test: its arguments in a try's folder, and how to judge it."""

    name: str
    argv: Callable[[Path], list[str]]
    partial: Callable[[Path], list[str]]  # what is partial in a try's folder (empty: none)
    ready_line: str | None = None  # servers: the stdout line after which they serve
    serve_s: float = 0.0  # servers: how long after ready_line the span goes on


@dataclass
class Try:
    """What one interrupt did."""

    moment_s: float
    outcome: str  # interrupted | finished first | bad exit | hung
    rc: int | None
    latency_s: float | None
    last_line: str
    partial: list[str] = field(default_factory=list)
    leftovers: list[str] = field(default_factory=list)


def _tampbt() -> list[str]:
    return [sys.executable, "-m", "tampbt"]


def _hidden_temporaries(folder: Path) -> list[str]:
    """Dot-named temporary files or folders (the atomic writers' staging names)."""
    return [str(p) for p in folder.rglob(".*") if p.name.endswith(".tmp") or ".tmp" in p.name
            or p.name.startswith(".out")]


def _bad_png(path: Path) -> bool:
    data = path.read_bytes()
    return not (data.startswith(b"\x89PNG") and data.endswith(PNG_END))


def _bad_jsonl(path: Path) -> bool:
    try:
        for line in path.read_text().splitlines():
            json.loads(line)
    except (ValueError, UnicodeDecodeError):
        return True
    return False


def _partial_plan(folder: Path) -> list[str]:
    out = folder / "out"
    found = _hidden_temporaries(folder)
    if not out.exists():
        return found
    wanted = ["main.xml", "solution.json", "report.md", "main.png", "record/scene.xml"]
    found += [f"missing {name}" for name in wanted if not (out / name).exists()]
    found += [f"bad picture {p.name}" for p in out.glob("*.png") if _bad_png(p)]
    return found


def _partial_record(record: Path) -> list[str]:
    """A run's record folder: absent, or whole with a summary saying how it ended."""
    if not record.exists():
        return []
    found = []
    summary = record / "summary.json"
    if not summary.exists():
        found.append("no summary.json")
    else:
        try:
            json.loads(summary.read_text())
        except ValueError:
            found.append("summary.json not whole")
    found += [f"bad lines in {p.name}" for p in record.rglob("*.jsonl") if _bad_jsonl(p)]
    found += [f"bad picture {p.name}" for p in record.rglob("*.png") if _bad_png(p)]
    return found


def _partial_run(folder: Path) -> list[str]:
    return _hidden_temporaries(folder) + _partial_record(folder / "out")


def _partial_campaign(folder: Path) -> list[str]:
    out = folder / "out"
    found = _hidden_temporaries(folder)
    runs = out / "runs.jsonl"
    if runs.exists() and _bad_jsonl(runs):
        found.append("runs.jsonl not whole lines")
    if (out / "campaign.json").exists():
        try:
            json.loads((out / "campaign.json").read_text())
        except ValueError:
            found.append("campaign.json not whole")
    return found


def _nothing_written(folder: Path) -> list[str]:
    return [str(p) for p in folder.iterdir() if p.name not in ("tmp", "stdout", "stderr")]


def _leftovers(marker: str, tmpdir: Path) -> list[str]:
    found = [f"temporary {p.name}" for p in tmpdir.glob("tampbt-*")]
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            environ = (proc / "environ").read_bytes()
        except OSError:
            continue
        if f"{MARKER}={marker}".encode() in environ.split(b"\0"):
            try:
                cmdline = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode()[:80]
            except OSError:
                cmdline = "?"
            found.append(f"process {proc.name}: {cmdline}")
    return found


def _start(command: Command, folder: Path, marker: str,
           extra_env: dict[str, str]) -> subprocess.Popen[bytes]:
    tmpdir = folder / "tmp"
    tmpdir.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, **extra_env, MARKER: marker, "TMPDIR": str(tmpdir),
           "PYTHONUNBUFFERED": "1"}
    # a session of its own: the signal goes to its group, as a terminal's Ctrl-C does
    return subprocess.Popen(command.argv(folder), cwd=folder, env=env,
                            stdout=(folder / "stdout").open("wb"),
                            stderr=(folder / "stderr").open("wb"),
                            start_new_session=True)


def _wait_ready(proc: subprocess.Popen[bytes], folder: Path, line: str, limit_s: float) -> float:
    started = time.monotonic()
    while time.monotonic() - started < limit_s:
        if line in (folder / "stdout").read_text(errors="replace"):
            return time.monotonic() - started
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    raise SystemExit(f"{folder}: never printed {line!r}: "
                     f"{(folder / 'stderr').read_text(errors='replace')[-2000:]}")


def calibrate(command: Command, root: Path, extra_env: dict[str, str]) -> float:
    """Seconds the command takes from start to its end (servers: ready, then serve_s)."""
    folder = root / f"{command.name}-calibration"
    folder.mkdir(parents=True)
    started = time.monotonic()
    proc = _start(command, folder, f"{command.name}-calibration", extra_env)
    if command.ready_line is not None:
        ready = _wait_ready(proc, folder, command.ready_line, 120.0)
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(60)
        return ready + command.serve_s
    rc = proc.wait(600)
    if rc != 0:
        raise SystemExit(f"{command.name} failed when run to its end (exit {rc}): "
                         f"{(folder / 'stderr').read_text(errors='replace')[-2000:]}")
    return time.monotonic() - started


def one_try(command: Command, root: Path, index: int, moment: float,
            extra_env: dict[str, str]) -> Try:
    folder = root / f"{command.name}-{index:03d}"
    folder.mkdir(parents=True)
    marker = f"{command.name}-{index}-{os.getpid()}"
    proc = _start(command, folder, marker, extra_env)
    deadline = time.monotonic() + moment
    while time.monotonic() < deadline and proc.poll() is None:
        time.sleep(min(0.01, max(0.0, deadline - time.monotonic())))
    finished_first = proc.poll() is not None
    signalled = time.monotonic()
    if not finished_first:
        os.killpg(proc.pid, signal.SIGINT)
    try:
        rc: int | None = proc.wait(30)
        latency: float | None = time.monotonic() - signalled
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        rc, latency = None, None
    time.sleep(0.2)  # let the kernel reap what the exit killed before looking for leftovers
    lines = (folder / "stderr").read_text(errors="replace").strip().splitlines()
    last = lines[-1] if lines else ""
    if rc is None:
        outcome = "hung"
    elif rc == 0 and (finished_first or (latency or 0.0) <= EXIT_BOUND_S):
        # done before the signal, or it came while the finished command was exiting
        outcome = "finished first"
    elif rc == 130 and last.startswith("interrupted"):
        outcome = "interrupted"
    else:
        outcome = "bad exit"
    result = Try(round(moment, 3), outcome, rc, None if finished_first or latency is None
                 else round(latency, 3), last[:200], command.partial(folder),
                 _leftovers(marker, folder / "tmp"))
    return result


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _commands(run_dir: Path) -> dict[str, Command]:
    t = _tampbt()
    return {
        "plan": Command("plan", lambda f: [*t, "plan", "bartender", "-o", str(f / "out")],
                        _partial_plan),
        "run": Command("run", lambda f: [*t, "run", "bartender", "--perturb", "nudge@2",
                                         "--record", str(f / "out")], _partial_run),
        "campaign": Command("campaign", lambda f: [
            *t, "campaign", "bartender", "--kinds", "nudge", "--seeds", "2",
            "--strategies", "trees", "--workers", "2", "-o", str(f / "out")],
            _partial_campaign),
        "sim-server": Command("sim-server", lambda f: [*t, "sim-server", "bartender"],
                              _nothing_written, ready_line="serving", serve_s=3.0),
        "view": Command("view", lambda f: [*t, "view", str(run_dir), "--port",
                                           str(_free_port())],
                        _nothing_written, ready_line="view: http", serve_s=3.0),
    }


def _roscore(root: Path) -> tuple[subprocess.Popen[bytes], dict[str, str]]:
    port = _free_port()
    env = {"ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
           "ROS_HOME": str(root / "ros")}
    proc = subprocess.Popen(["roscore", "-p", str(port)], env={**os.environ, **env},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    for _ in range(200):
        with socket.socket() as probe:
            if probe.connect_ex(("127.0.0.1", port)) == 0:
                return proc, env
        time.sleep(0.1)
    raise SystemExit("roscore did not start")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tries", type=int, default=20, help="interrupts per command")
    parser.add_argument("--commands", nargs="*", default=["plan", "run", "campaign",
                                                          "sim-server", "view"])
    parser.add_argument("--seed", type=int, default=0, help="seed of the moments")
    parser.add_argument("--keep", action="store_true", help="keep the tries' folders")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    root = Path(tempfile.mkdtemp(prefix="interrupts-"))
    roscore = None
    try:
        run_dir = root / "recorded"
        if "view" in args.commands:
            subprocess.run([*_tampbt(), "run", "bartender", "--record", str(run_dir)],
                           check=True, capture_output=True)
        commands = _commands(run_dir)
        table = {}
        for name in args.commands:
            env: dict[str, str] = {}
            if name == "sim-server":
                roscore, env = _roscore(root)
            span = calibrate(commands[name], root, env)
            tries = [one_try(commands[name], root, i, rng.uniform(0.0, span), env)
                     for i in range(args.tries)]
            table[name] = {"span_s": round(span, 2), "tries": [asdict(t) for t in tries]}
            print(_row(name, span, tries), file=sys.stderr, flush=True)
            if roscore is not None:
                os.killpg(roscore.pid, signal.SIGINT)
                roscore.wait(30)
                roscore = None
        print(_table(table))
        RESULTS.mkdir(exist_ok=True)
        (RESULTS / "interrupts.json").write_text(json.dumps(table, indent=1))
        print(f"wrote {RESULTS / 'interrupts.json'}")
    finally:
        if roscore is not None:
            os.killpg(roscore.pid, signal.SIGKILL)
        if args.keep:
            print(f"kept {root}", file=sys.stderr)
        else:
            shutil.rmtree(root, ignore_errors=True)


def _row(name: str, span: float, tries: list[Try]) -> str:
    latencies = [t.latency_s for t in tries if t.latency_s is not None]
    count = {o: sum(t.outcome == o for t in tries)
             for o in ("interrupted", "finished first", "bad exit", "hung")}
    median = f"{statistics.median(latencies):.2f}" if latencies else "-"
    slowest = f"{max(latencies):.2f}" if latencies else "-"
    partial = sum(bool(t.partial) for t in tries)
    left = sum(bool(t.leftovers) for t in tries)
    return (f"{name:<11} {span:>6.1f} {len(tries):>5} {count['interrupted']:>5} "
            f"{count['finished first']:>6} {count['bad exit'] + count['hung']:>4} "
            f"{median:>7} {slowest:>7} {partial:>7} {left:>5}")


def _table(table: dict[str, dict]) -> str:
    head = (f"{'command':<11} {'span s':>6} {'tries':>5} {'130':>5} {'done':>6} {'bad':>4} "
            f"{'med s':>7} {'max s':>7} {'partial':>7} {'left':>5}")
    lines = [head, "-" * len(head)]
    details = []
    for name, entry in table.items():
        tries = [Try(**t) for t in entry["tries"]]
        lines.append(_row(name, entry["span_s"], tries))
        for t in tries:
            if t.outcome in ("bad exit", "hung") or t.partial or t.leftovers or \
                    (t.latency_s or 0) > EXIT_BOUND_S:
                details.append(f"  {name} at {t.moment_s:.2f} s: {t.outcome} rc={t.rc} "
                               f"latency={t.latency_s} last={t.last_line!r} "
                               f"partial={t.partial} left={t.leftovers}")
    return "\n".join(lines + (["", "tries to look at:", *details] if details else []))


if __name__ == "__main__":
    main()
