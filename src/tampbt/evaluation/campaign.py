"""Running a campaign: the jobs on local worker processes or a Ray cluster, kept as they
finish, resumable.

Every finished run is appended at once to ``OUT/runs.jsonl`` (one JSON record a line), so
an interrupted campaign keeps what it did; ``resume=True`` reads that file and runs only
the missing jobs (the campaign must be the same: ``OUT/campaign-spec.json`` holds its
fingerprint). Results do not depend on where or in what order runs execute: each job
carries its seed and its perturbations with their times, and the records are reported in
the campaign's own order.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import signal
import socket
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from tampbt.errors import UsageError
from tampbt.evaluation.runs import Bundle, bundle_scenario, run_job
from tampbt.evaluation.spec import Campaign, Job
from tampbt.interrupts import kill_group

OnRecord = Callable[[dict, int, int], None]  # record, runs done, runs in all


@dataclass(frozen=True)
class Where:
    """Where the runs execute: ``workers`` local processes, or a Ray cluster at
    ``ray_address`` (``"auto"``: the cluster this machine belongs to)."""

    workers: int = 1
    ray_address: str | None = None


class CampaignStore:
    """The campaign's output folder: its spec, the runs file, the results."""

    def __init__(self, folder: Path, campaign: Campaign, resume: bool) -> None:
        self.folder = folder
        self.runs_file = folder / "runs.jsonl"
        spec_file = folder / "campaign-spec.json"
        fingerprint = campaign.fingerprint()
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise UsageError(f"cannot create the output folder {folder}: "
                             f"{error.strerror or error}", hint="pass a writable -o DIR") from None
        if self.runs_file.exists() and not resume:
            raise UsageError(f"{folder} already holds a campaign's runs",
                             hint="add --resume to complete it, or give another -o DIR")
        if resume and spec_file.exists():
            saved = json.loads(spec_file.read_text())
            if saved.get("fingerprint") != fingerprint:
                raise UsageError(f"the campaign in {folder} is not this one (other runs, "
                                 "seeds, strategies or times)",
                                 hint="resume with the same file and flags, or give another -o")
        spec_file.write_text(json.dumps({"fingerprint": fingerprint,
                                         "campaign": campaign.to_json()}, indent=1))
        if resume and self.runs_file.exists():
            self._drop_torn()

    def _drop_torn(self) -> None:
        """Rewrite the runs file without the line a killed campaign left half written
        (else the next record would be appended to it and lost with it)."""
        text = self.runs_file.read_text(encoding="utf-8")
        whole = [line for line in text.splitlines() if _is_record(line)]
        kept = "".join(line + "\n" for line in whole)
        if kept != text:
            partial = self.runs_file.with_suffix(".jsonl.tmp")
            partial.write_text(kept, encoding="utf-8")
            os.replace(partial, self.runs_file)

    def finished(self) -> dict[str, dict]:
        """Records already in the runs file, by job id (a torn last line is dropped)."""
        done: dict[str, dict] = {}
        if not self.runs_file.exists():
            return done
        for line in self.runs_file.read_text(encoding="utf-8").splitlines():
            if _is_record(line):  # not: the line being written when it was killed
                record = json.loads(line)
                done[record["id"]] = record
        return done

    def append(self, record: dict) -> None:
        with open(self.runs_file, "a", encoding="utf-8") as stream:
            stream.write(json.dumps(record) + "\n")
            stream.flush()
            os.fsync(stream.fileno())


def _is_record(line: str) -> bool:
    try:
        record = json.loads(line)
    except json.JSONDecodeError:
        return False
    return isinstance(record, dict) and isinstance(record.get("id"), str)


def execute(campaign: Campaign, store: CampaignStore, where: Where,
            on_record: OnRecord | None = None, records: bool = False) -> list[dict]:
    """Run the campaign's missing jobs; returns every record in the campaign's order."""
    jobs = campaign.jobs()
    done = store.finished()
    pending = [j for j in jobs if j.id not in done]
    bundle = _bundle(campaign.scenario)
    total, count = len(jobs), len(jobs) - len(pending)

    def keep(record: dict) -> None:
        nonlocal count
        done[record["id"]] = record
        store.append(record)
        count += 1
        if on_record is not None:
            on_record(record, count, total)

    record_root = store.folder / "records" if records else None
    if pending:
        runner = _ray_runs if where.ray_address else _local_runs
        for record in runner(pending, bundle, where, record_root):
            keep(record)
    return [done[j.id] for j in jobs]


def _bundle(scenario: str) -> Bundle | None:
    """Ship the scenario's files with each job unless it is a built-in example."""
    from tampbt.scenarios import EXAMPLES

    return None if scenario in EXAMPLES else bundle_scenario(scenario)


def _record_dir(root: Path | None, job: Job) -> str | None:
    return None if root is None else str(root / job.group / job.strategy / f"seed-{job.seed}")


def _local_runs(jobs: list[Job], bundle: Bundle | None, where: Where,
                record_root: Path | None) -> Iterator[dict]:
    """Jobs on ``where.workers`` processes, as they finish. A worker that dies takes its
    pool down: its jobs are retried once in a fresh pool, then recorded as crashes.

    Ctrl-C is the campaign process's to handle (the workers ignore SIGINT): on it, or on
    any early end, the workers are stopped (SIGTERM: a worker kills its planners and
    exits; SIGKILL after :data:`STOP_GRACE_S`) and the temporary folder they work in is
    removed."""
    if where.workers <= 1 and os.environ.get("TAMPBT_CAMPAIGN_INPROCESS") == "1":
        for job in jobs:  # debugging aid: no subprocess at all
            yield run_job(job, bundle, _record_dir(record_root, job))
        return
    queue = list(jobs)
    tries: dict[str, int] = {}
    scratch = tempfile.mkdtemp(prefix="tampbt-campaign-")
    try:
        while queue:
            pool = ProcessPoolExecutor(max_workers=max(1, where.workers),
                                       initializer=_worker_start, initargs=(scratch,))
            running: dict[Future, Job] = {}
            broken = False
            ended = False
            try:
                while queue or running:
                    while queue and len(running) < max(1, where.workers) * 2 and not broken:
                        job = queue.pop(0)
                        running[pool.submit(run_job, job, bundle,
                                            _record_dir(record_root, job))] = job
                    if not running:
                        break
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in finished:
                        job = running.pop(future)
                        try:
                            yield future.result()
                        except BrokenProcessPool:
                            broken = True
                            tries[job.id] = tries.get(job.id, 0) + 1
                            if tries[job.id] >= 2:
                                yield _crash(job, "the worker process died (twice)")
                            else:
                                queue.insert(0, job)
                    if broken and not running:
                        break
                ended = True
            finally:
                if not ended:  # interrupted, or the consumer stopped early
                    _stop_workers(pool)
                pool.shutdown(wait=ended, cancel_futures=True)
            if not broken:
                return
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


STOP_GRACE_S = 2.0
"""How long a worker told to stop may take to clean up before it is killed."""


def _worker_start(scratch: str) -> None:
    """In a new worker process: die with the campaign process (even if it is SIGKILLed);
    leave Ctrl-C to it; on SIGTERM end at once with the planners it started; keep
    temporary folders in ``scratch``, which the campaign removes."""
    _die_with_parent()
    tempfile.tempdir = scratch
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _end_worker)


def _end_worker(_signum: int, _frame: object) -> None:
    """SIGTERM in a worker: kill the planners it started (each in a session of its own,
    so nothing else ends them), then exit. Raising instead, to unwind the run, is not
    safe: the handler may run inside a C++ library's callback (OMPL, an extension
    module being imported), where an exception aborts the process with a traceback.
    The run's folder is in the campaign's scratch folder, which the campaign removes."""
    for child in _children(os.getpid()):
        kill_group(child)  # a session leader's group: the planner and what it started
        with contextlib.suppress(ProcessLookupError):
            os.kill(child, signal.SIGKILL)
    os._exit(1)


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux's /proc; elsewhere none)."""
    found = []
    for entry in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(entry.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid:
            found.append(int(entry.parent.name))
    return found


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """SIGTERM to every worker of ``pool``, SIGKILL to those still there after the grace.
    (The executor has no public way to end its workers before Python 3.14.)"""
    workers = list((getattr(pool, "_processes", None) or {}).values())
    for worker in workers:
        with contextlib.suppress(ProcessLookupError, ValueError):
            worker.terminate()
    deadline = time.monotonic() + STOP_GRACE_S
    for worker in workers:
        with contextlib.suppress(ValueError):
            worker.join(max(0.0, deadline - time.monotonic()))
            if worker.is_alive():
                worker.kill()
                worker.join(1.0)


def _die_with_parent() -> None:
    """In a worker process: end when the campaign process dies, even by SIGKILL (a
    worker would otherwise wait for work forever). Linux only; elsewhere a no-op."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    pr_set_pdeathsig = 1
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(pr_set_pdeathsig, signal.SIGKILL)
    if os.getppid() == 1:  # the parent died before the call
        os._exit(1)


def _crash(job: Job, reason: str) -> dict:
    return {"id": job.id, "group": job.group, "strategy": job.strategy, "seed": job.seed,
            "perturbations": list(job.perturbations), "outcome": "crash", "reason": reason}


def _ray_runs(jobs: list[Job], bundle: Bundle | None, where: Where,
              record_root: Path | None) -> Iterator[dict]:
    """Each job a Ray task (one CPU each) on the cluster at ``where.ray_address``; the
    worker nodes need only the installed tampbt. A task whose worker dies is a crash."""
    try:
        import ray
    except ImportError:
        raise UsageError("--ray needs Ray installed", hint="pip install 'tampbt[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        address = where.ray_address or "auto"
        _check_reachable(address)
        try:
            ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
        except (ConnectionError, ValueError, RuntimeError) as error:
            raise UsageError(f"cannot connect to the Ray cluster at {where.ray_address}: "
                             f"{error}", hint="start one with `ray start --head`, or use "
                             "--ray auto on a cluster node") from None
    remote = ray.remote(num_cpus=1, max_retries=0)(run_job)
    shipped = ray.put(bundle)
    refs: dict = {}
    try:
        refs = {remote.remote(job, shipped, _record_dir(record_root, job)): job for job in jobs}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                job = refs.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as error:  # the task's worker died, or the node went away
                    yield _crash(job, f"Ray: {type(error).__name__}: {error}"[:500])
    finally:
        for ref in refs:  # interrupted: the unfinished tasks go too
            ray.cancel(ref, force=True)
        if started_here:
            ray.shutdown()


def _check_reachable(address: str) -> None:
    """A ``HOST:PORT`` that nothing answers on is an error at once (``ray.init`` would
    retry for minutes); ``auto`` and ``ray://`` addresses are left to Ray."""
    host, sep, port = address.rpartition(":")
    if address == "auto" or "://" in address or not sep or not port.isdigit():
        return
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=5).close()
    except OSError as error:
        raise UsageError(f"cannot connect to the Ray cluster at {address}: "
                         f"{error.strerror or error}",
                         hint="give the head's HOST:PORT (`ray start --head --port PORT` "
                         "prints it), or --ray auto on a cluster node") from None


class ProgressBar:
    """``[#####.....] 37/120 runs  2 crashed  1m10s, about 2m left`` on stderr: one line
    redrawn on a terminal, a line every 10 runs otherwise."""

    def __init__(self, quiet: bool = False, stream=sys.stderr) -> None:
        self.quiet = quiet
        self.stream = stream
        self.start = time.perf_counter()
        self.crashed = 0
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.first_done: int | None = None

    def __call__(self, record: dict, done: int, total: int) -> None:
        if self.quiet:
            return
        if self.first_done is None:
            self.first_done = done - 1  # resumed runs do not count for the rate
        self.crashed += record.get("outcome") == "crash"
        elapsed = time.perf_counter() - self.start
        new = done - self.first_done
        left = (total - done) * elapsed / new if new else 0.0
        width = 30
        bar = "#" * round(width * done / total) + "." * (width - round(width * done / total))
        text = (f"[{bar}] {done}/{total} runs  {self.crashed} crashed  "
                f"{_minutes(elapsed)}, about {_minutes(left)} left")
        if self.tty:
            self.stream.write("\r" + text + ("\n" if done == total else ""))
            self.stream.flush()
        elif done % 10 == 0 or done == total:
            print(text, file=self.stream, flush=True)


def _minutes(seconds: float) -> str:
    minutes, rest = divmod(int(seconds), 60)
    return f"{minutes}m{rest:02d}s" if minutes else f"{rest}s"
