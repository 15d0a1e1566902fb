"""One campaign run, as a worker executes it, and its record.

:func:`run_job` is what a worker process (local or a Ray worker on another machine)
calls: it needs only the installed package and the :class:`Job`. A scenario that is not
built in travels with the job as a :class:`Bundle` of its files (configuration, PDDL,
scene and the URDF files the scene names by relative path), written to a temporary
folder on the worker: nothing is read from a shared disk. A run that raises is a
result (``outcome: "crash"``), never a lost run.
"""

from __future__ import annotations

import os
import re
import socket
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from tampbt.evaluation.spec import Job

DETERMINISTIC = ("id", "group", "strategy", "seed", "perturbations", "outcome", "reason",
                 "replans", "sim_s", "ticks", "goal_verified", "applied", "contacts",
                 "recovery_s", "goal_after_s", "events")
"""The fields of a run record that do not depend on where or when it ran (wall-clock
times and ``node`` do): two executions of the same job agree on all of them."""


@dataclass(frozen=True)
class Bundle:
    """The files of a scenario that is not built in, by path relative to the
    configuration's folder (``..`` allowed), as text."""

    config: str  # relative path of the TAMP configuration
    files: tuple[tuple[str, str | bytes], ...]  # bytes: meshes and other binary files

    def materialize(self, folder: Path) -> Path:
        """Write the files under ``folder`` (never outside it); returns the
        configuration's path."""
        # files above the configuration's folder ("../scenes/x.xml") keep their relative
        # places: the configuration goes as many folders deep as the longest climb
        climb = max((_climb(relative) for relative, _ in self.files), default=0)
        top = folder.resolve() / "scenario"
        root = top.joinpath(*["in"] * climb)
        for relative, text in self.files:
            target = (root / relative).resolve()
            if Path(relative).is_absolute() or not target.is_relative_to(top):
                raise ValueError(f"bundle file {relative!r} lies outside the scenario")
            target.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(text, bytes):
                target.write_bytes(text)
            else:
                target.write_text(text, encoding="utf-8")
        return (root / self.config).resolve()


def _climb(relative: str) -> int:
    """How many folders above its start ``relative`` reaches at most."""
    depth = deepest = 0
    for part in Path(relative).parts:
        depth += -1 if part == ".." else 0 if part == "." else 1
        deepest = min(deepest, depth)
    return -deepest


_REFERENCE = re.compile(
    r'\b(?:urdf|filename|file)="([^":]+\.(?:urdf|sdf|xml|obj|stl|dae|ply|mtl|png|jpg))"',
    re.IGNORECASE)
_MODEL_SUFFIXES = {".urdf", ".sdf", ".xml"}  # read for their own references (meshes)


def bundle_scenario(config_path: str) -> Bundle:
    """The files ``config_path`` needs, read now (on the machine that submits): the
    configuration, its PDDL, the scene and the models it names, and their meshes."""
    from tampbt.tamp.config import read_config

    config = read_config(config_path)
    base = Path(config_path).resolve().parent
    paths = [Path(config_path).resolve(), config.domain.resolve(), config.problem.resolve()]
    scene = Path(config.scene)
    if scene.is_file():
        paths.extend(_referenced(scene.resolve()))
    files: list[tuple[str, str | bytes]] = []
    for path in dict.fromkeys(paths):
        relative = Path(_relative(path, base))
        data = path.read_bytes()
        try:
            files.append((str(relative), data.decode("utf-8")))
        except UnicodeDecodeError:
            files.append((str(relative), data))
    return Bundle(str(Path(config_path).resolve().relative_to(base)), tuple(files))


def _referenced(scene: Path) -> list[Path]:
    """``scene`` and every file it names, and what those name in turn (a URDF's
    meshes), each once; references to missing files are left to the loader's error."""
    found = [scene]
    pending = [scene]
    while pending:
        path = pending.pop()
        text = path.read_text(encoding="utf-8", errors="replace")
        for ref in _REFERENCE.findall(text):
            candidate = (path.parent / ref).resolve()
            if candidate.is_file() and candidate not in found:
                found.append(candidate)
                if candidate.suffix.lower() in _MODEL_SUFFIXES:
                    pending.append(candidate)
    return found


def _relative(path: Path, base: Path) -> str:
    import os

    return os.path.relpath(path, base)


def run_job(job: Job, bundle: Bundle | None = None, record_dir: str | None = None) -> dict:
    """Execute one job and return its record (see docs/campaign.md); never raises for a
    failed or crashed run."""
    started = time.perf_counter()
    node = where_running()
    try:
        with tempfile.TemporaryDirectory(prefix="tampbt-job-") as tmp:
            config = str(bundle.materialize(Path(tmp))) if bundle else _builtin(job.scenario)
            result = _execute(job, config, record_dir)
    except Exception as error:  # a crash is a result, with what it said
        return {**_head(job), "outcome": "crash", "reason": f"{type(error).__name__}: {error}",
                "traceback": traceback.format_exc(limit=6),
                "wall_s": round(time.perf_counter() - started, 3), "node": node}
    return {**_head(job), **result, "node": node}


def where_running() -> dict:
    """The machine and process that executes a job: host name and process id, and on a
    Ray worker the Ray node's id and address (in the record's ``node``, for the reader:
    results never depend on it)."""
    node: dict = {"host": socket.gethostname(), "pid": os.getpid()}
    ray = sys.modules.get("ray")  # imported by the Ray worker itself, never here
    if ray is not None and ray.is_initialized():
        try:
            context = ray.get_runtime_context()
            node["ray_node_id"] = context.get_node_id()
            node["ray_node_ip"] = ray.util.get_node_ip_address()
        except Exception:  # the record matters more than where it ran
            pass
    return node


def _head(job: Job) -> dict:
    return {"id": job.id, "group": job.group, "strategy": job.strategy, "seed": job.seed,
            "perturbations": list(job.perturbations)}


def _builtin(scenario: str) -> str:
    from tampbt.scenarios import resolve_config

    return resolve_config(scenario)


def _execute(job: Job, config: str, record_dir: str | None) -> dict:
    from tampbt.execution.perturb import Perturbation
    from tampbt.execution.replan import PLANNER_TIMEOUT
    from tampbt.execution.runner import RunOptions, run_scenario

    options = RunOptions(
        perturbations=[Perturbation.parse(p) for p in job.perturbations], seed=job.seed,
        position_noise=job.noise, max_wall_s=job.max_wall_s, max_sim_s=job.max_sim_s,
        record_dir=Path(record_dir) if record_dir else None, snapshots=record_dir is not None,
        strategy=job.strategy)
    result = run_scenario(config, options)
    timed_out = "timed out" in result.reason
    failed = result.outcome != "success"
    return {
        "outcome": "timeout" if timed_out and failed else result.outcome,
        # no plan because a motion was not found within its planner's time limit: not a
        # proof that the goal is unreachable, counted apart from the clean failures
        "planner_timeout": failed and any(e["kind"] == PLANNER_TIMEOUT for e in result.events),
        "reason": result.reason, "replans": result.replans, "sim_s": result.sim_time_s,
        "wall_s": result.wall_time_s, "ticks": result.ticks,
        "goal_verified": result.goal_verified, "applied": result.perturbed,
        "contacts": len(result.unplanned_contacts), "recovery_s": result.recovery_s,
        "goal_after_s": result.goal_after_s,
        "replanning_s": round(sum(result.replan_motion_ms) / 1000
                              + sum(result.replan_tasks_s), 4),
        "events": [e["kind"] for e in result.events],  # messages (with ms) in the summary
        "summary": result.to_json(),
        "record_dir": record_dir,
    }
