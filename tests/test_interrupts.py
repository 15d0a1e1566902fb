"""Ctrl-C anywhere: the command ends with ``interrupted`` and exit 130, leaves nothing
partial and nothing running (issue 22, item 6).

Each end-to-end test interrupts on an event (a line the command prints, or the command
itself reaching a point: a planner's validity check, the drawing of a picture), so that
the work interrupted cannot have finished first; the time limits only bound a hang. The
random moments and the exit latencies are measured by bench/interrupts.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tampbt.interrupts import deferred_interrupts, kill_group

REPO = Path(__file__).resolve().parents[1]
HANG_S = 60.0  # only a bound on a hang: a loaded machine may take its time


def _env(tmp: Path, **extra: str) -> dict[str, str]:
    tmp.mkdir(parents=True, exist_ok=True)
    return {**os.environ, "PYTHONHASHSEED": "0", "TMPDIR": str(tmp), **extra}


def _start(args: list[str], cwd: Path, env: dict[str, str]) -> subprocess.Popen[str]:
    """``tampbt ARGS`` in a session of its own (Ctrl-C goes to its group, as a terminal's)."""
    return subprocess.Popen([sys.executable, "-m", "tampbt", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _interrupt_on_line(process: subprocess.Popen[str], needle: str,
                       stream: str = "stderr") -> str:
    """Read ``stream`` until a line holds ``needle``, then Ctrl-C the process group."""
    pipe = process.stderr if stream == "stderr" else process.stdout
    assert pipe is not None
    seen = ""
    while needle not in seen:
        line = pipe.readline()
        assert line, f"the command ended before printing {needle!r}:\n{seen}"
        seen += line
    os.killpg(process.pid, signal.SIGINT)
    return seen


def _finish(process: subprocess.Popen[str]) -> tuple[int, str]:
    """Exit code and the rest of stderr (stdout drained), the group killed on a hang."""
    try:
        _, err = process.communicate(timeout=HANG_S)
    except subprocess.TimeoutExpired:
        kill_group(process.pid)
        process.communicate()
        raise AssertionError(f"still running {HANG_S:g} s after Ctrl-C") from None
    return process.returncode, err


def _assert_interrupted(code: int, stderr: str) -> None:
    assert code == 130, stderr[-3000:]
    assert "Traceback" not in stderr, stderr[-3000:]
    assert stderr.rstrip().splitlines()[-1].startswith("interrupted"), stderr[-3000:]


def _marked(env: dict[str, str]) -> list[str]:
    """The live processes whose environment holds ``env``'s test marker: the command and
    whatever it started, also in sessions of their own."""
    marker = f"TAMPBT_TEST_MARKER={env['TAMPBT_TEST_MARKER']}".encode()
    alive = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if marker in (proc / "environ").read_bytes().split(b"\0"):
                state = (proc / "stat").read_text().rsplit(")", 1)[1].split()[0]
                if state != "Z":  # a zombie has ended
                    alive.append(proc.name)
        except OSError:
            continue
    return alive


def _nothing_left(tmp: Path, env: dict[str, str]) -> None:
    """No ``tampbt-*`` temporary folder and no process that came from the test's command."""
    assert sorted(p.name for p in tmp.glob("tampbt-*")) == []
    deadline = time.monotonic() + 10  # the kernel reaps what the exit killed
    while _marked(env) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _marked(env) == [], "processes left running"


def _hidden_temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*") if ".tmp" in p.name or ".old" in p.name)


# ------------------------------------------------------------------------ the mechanism

def test_a_deferred_interrupt_is_raised_when_the_block_ends() -> None:
    reached = False
    with pytest.raises(KeyboardInterrupt), deferred_interrupts():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # the handler runs here, and only notes it
        reached = True
    assert reached
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_on_interrupt_is_called_once_and_nothing_happens_without_one() -> None:
    calls: list[int] = []
    with deferred_interrupts(on_interrupt=lambda: calls.append(1)):
        pass  # no signal: no call, no exception
    assert calls == []
    with pytest.raises(KeyboardInterrupt), deferred_interrupts(
            on_interrupt=lambda: calls.append(1)):
        for _ in range(2):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
    assert calls == [1]


def test_a_handler_of_the_callers_own_stays_in_charge() -> None:
    seen: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, _frame: seen.append(signum))
    try:
        with deferred_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        assert seen == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, previous)


def test_killing_a_group_that_has_ended_is_no_error() -> None:
    # the planner's clean-up on Ctrl-C: its group may be gone already ("No such process")
    process = subprocess.Popen(["true"], start_new_session=True)
    process.wait()
    kill_group(process.pid)


# --------------------------------------------------------------- OMPL's solve, stopped

_SOLVE = textwrap.dedent("""
    import os, signal, sys, time
    from dataclasses import replace
    from tampbt.geometry.world import CollisionWorld
    from tampbt.motion.planner import MotionPlanner
    from tampbt.scenarios import load_scene

    world = CollisionWorld(load_scene("panda-table"))
    make_checker = world.make_checker

    def checker_that_interrupts(idx):
        check, calls = make_checker(idx), [0]
        def counted(q):
            calls[0] += 1
            if calls[0] == 300:  # the solve is under way: Ctrl-C
                os.kill(os.getpid(), signal.SIGINT)
            return check(q)
        return counted

    world.make_checker = checker_that_interrupts
    planner = MotionPlanner(world).with_planner(sys.argv[1])
    planner.config = replace(planner.config, optimize=True)  # would use its whole limit
    goal = world.home.copy()
    goal[0] += 1.2
    started = time.monotonic()
    try:
        planner.plan(world.home, goal, time_limit=120.0)
    except KeyboardInterrupt:
        print(f"interrupted after {time.monotonic() - started:.2f} s")
        sys.exit(130)
    print("finished")
""")


@pytest.mark.parametrize("planner", ["PRM", "PRMstar", "RRTstar"])
def test_ctrl_c_stops_an_optimising_solve(planner: str, tmp_path: Path) -> None:
    """The planner stops at once and the interrupt comes out of ``plan``. PRM checks for
    solutions in a second thread: an interrupt raised in a callback used to unwind past
    it and abort the process ("terminate called without an active exception")."""
    script = tmp_path / "solve.py"
    script.write_text(_SOLVE)
    result = subprocess.run([sys.executable, str(script), planner], capture_output=True,
                            text=True, timeout=HANG_S, env=_env(tmp_path / "tmp"), cwd=REPO)
    assert result.returncode == 130, result.stdout + result.stderr[-3000:]
    assert "terminate called" not in result.stderr
    seconds = float(result.stdout.split("after ")[1].split(" s")[0])
    assert seconds < 30, result.stdout  # far under the 120 s the planner had


# ------------------------------------------------------------------------ end to end

def test_plan_interrupted_while_drawing_pictures_writes_nothing(tmp_path: Path) -> None:
    """A ``dot`` on PATH that sends Ctrl-C to the command, then draws: the interrupt comes
    while the pictures are drawn. Before, the trees, solution.json and report.md were
    written already and the PNGs missing; now nothing is written."""
    real_dot = subprocess.run(["sh", "-c", "command -v dot"], capture_output=True,
                              text=True).stdout.strip()
    if not real_dot:
        pytest.skip("graphviz's dot is not installed")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "dot").write_text(f'#!/bin/sh\nkill -INT -"$TAMPBT_TEST_PGID"\n'
                                 f'exec {real_dot} "$@"\n')
    (bin_dir / "dot").chmod(0o755)
    out = tmp_path / "out"
    env = _env(tmp_path / "tmp", PATH=f"{bin_dir}:{os.environ['PATH']}",
               TAMPBT_TEST_MARKER="pictures")
    process = subprocess.Popen(
        ["sh", "-c", f'TAMPBT_TEST_PGID=$$ exec "{sys.executable}" -m tampbt plan bartender '
                     f'-o "{out}"'], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    code, stderr = _finish(process)
    _assert_interrupted(code, stderr)
    assert "generating behavior trees" in stderr  # it was interrupted late, not early
    assert not out.exists(), sorted(p.name for p in out.iterdir())
    assert _hidden_temporaries(tmp_path) == []
    _nothing_left(tmp_path / "tmp", env)


def test_plan_keeps_the_previous_output_whole_when_interrupted(tmp_path: Path) -> None:
    """An existing output folder is replaced whole or not at all."""
    out = tmp_path / "out"
    first = subprocess.run([sys.executable, "-m", "tampbt", "plan", "bartender", "-o",
                            str(out)], capture_output=True, text=True, timeout=300,
                           env=_env(tmp_path / "tmp"), cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    env = _env(tmp_path / "tmp", TAMPBT_TEST_MARKER="replan")
    process = _start(["plan", "bartender", "-o", str(out)], tmp_path, env)
    _interrupt_on_line(process, "planning motions")
    code, stderr = _finish(process)
    _assert_interrupted(code, stderr)
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert _hidden_temporaries(tmp_path) == []
    _nothing_left(tmp_path / "tmp", env)


def test_an_interrupted_run_says_so_in_its_record(tmp_path: Path) -> None:
    """Ctrl-C while the trees execute: exit 130, and the record folder is whole: a
    summary.json that says the run was interrupted, every log line whole."""
    record = tmp_path / "record"
    env = _env(tmp_path / "tmp", TAMPBT_TEST_MARKER="run")
    process = _start(["run", "rooms", "--record", str(record)], tmp_path, env)
    _interrupt_on_line(process, "executing")
    code, stderr = _finish(process)
    _assert_interrupted(code, stderr)
    summary = json.loads((record / "summary.json").read_text())
    assert summary["outcome"] == "interrupted", summary
    assert summary["sim_time_s"] is not None and summary["sim_time_s"] < 42, summary
    for log in record.rglob("*.jsonl"):
        for line in log.read_text().splitlines():
            json.loads(line)
    assert _hidden_temporaries(record) == []
    _nothing_left(tmp_path / "tmp", env)


def test_an_interrupted_campaign_stops_its_workers_and_keeps_whole_lines(
        tmp_path: Path) -> None:
    """Ctrl-C while the workers run: the campaign says how to resume and exits 130; its
    workers, their planners and their folders are gone; no worker printed a traceback."""
    out = tmp_path / "campaign"
    env = _env(tmp_path / "tmp", TAMPBT_TEST_MARKER="campaign")
    process = _start(["campaign", "rooms", "--kinds", "nudge", "--seeds", "4",
                      "--strategies", "trees", "--workers", "2", "-o", str(out)],
                     tmp_path, env)
    assert process.stderr is not None
    assert "local worker(s)" in process.stderr.readline()
    deadline = time.monotonic() + HANG_S
    while len(_marked(env)) < 3:  # the campaign and its two workers
        assert process.poll() is None, "the campaign ended before its workers ran"
        assert time.monotonic() < deadline, "the workers never started"
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    code, stderr = _finish(process)
    _assert_interrupted(code, stderr)
    assert "--resume" in stderr.splitlines()[-1]
    runs = out / "runs.jsonl"
    for line in (runs.read_text().splitlines() if runs.exists() else []):
        json.loads(line)
    assert not (out / "campaign.json").exists()
    _nothing_left(tmp_path / "tmp", env)


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    record = tmp_path_factory.mktemp("recorded") / "run"
    result = subprocess.run([sys.executable, "-m", "tampbt", "run", "bartender", "--record",
                             str(record)], capture_output=True, text=True, timeout=300,
                            env=_env(record.parent / "tmp"), cwd=REPO)
    assert result.returncode == 0, result.stderr[-3000:]
    return record


def test_ctrl_c_ends_a_replay_view_with_130(recorded_run: Path, tmp_path: Path) -> None:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    env = _env(tmp_path / "tmp", TAMPBT_TEST_MARKER="view")
    process = _start(["view", str(recorded_run), "--port", str(port)], tmp_path, env)
    _interrupt_on_line(process, "view: http", stream="stdout")
    code, stderr = _finish(process)
    _assert_interrupted(code, stderr)
    _nothing_left(tmp_path / "tmp", env)
