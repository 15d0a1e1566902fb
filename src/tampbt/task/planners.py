"""Planner backends behind one interface, each run in its own temporary folder.

* ``ff`` (default): FF's algorithm run by Fast Downward: enforced hill-climbing with the
  FF heuristic pruning to helpful actions (preferred operators) first. EHC is bounded to
  ``max(EHC_MIN_BOUND_S, EHC_BOUND_FRACTION x the translator's CPU time)`` of CPU time
  (the translation measures the task's size on this machine, whatever its load); when it
  fails or hits the bound, lazy greedy best-first search with hFF and preferred operators
  takes over. (FF's own complete fallback, eager greedy search, stalls for minutes on
  large random blocksworlds where the lazy one needs a second.) So ``ff`` costs little
  more than Fast Downward's lazy greedy search alone.
* ``lama-first``: Fast Downward's LAMA configuration, first solution.
* ``pyperplan``: pure Python EHC + hFF with helpful actions, then GBFS with hFF; for
  machines where the Fast Downward binary cannot run. STRIPS with typing only.

Time limits are enforced by tampbt on the wall clock (the whole process group is killed),
since Fast Downward's own limits are whole seconds split between its components.
"""

from __future__ import annotations

import enum
import importlib.util
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import PlanningError, UsageError
from tampbt.interrupts import kill_group
from tampbt.task.model import Plan
from tampbt.task.problem import PlanningTask


class PlanStatus(enum.StrEnum):
    """How a planner run ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True)
class PlannerResult:
    """The outcome of one planner run. ``plan`` is set only when ``status`` is SOLVED."""

    status: PlanStatus
    planner: str
    time_s: float
    plan: Plan | None = None
    search_time_s: float | None = None
    message: str = ""
    expanded: int | None = None

    def to_json(self) -> dict:
        """The ``--json`` form of ``tampbt plan-task``."""
        return {
            "status": str(self.status),
            "plan": self.plan.lines() if self.plan else [],
            "length": len(self.plan) if self.plan else 0,
            "planner": self.planner,
            "time_s": round(self.time_s, 4),
            "search_time_s": self.search_time_s,
            "expanded": self.expanded,
            "message": self.message,
        }


def _fd_root() -> Path:
    # Locate without importing: importing up_fast_downward pulls in unified-planning (~0.8 s).
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlanningError("Fast Downward is not installed (pip package up-fast-downward)",
                            hint="run `make setup`, or use --planner pyperplan")
    return Path(next(iter(spec.submodule_search_locations))) / "downward"


def fast_downward_binary() -> Path:
    """The search binary shipped by the ``up-fast-downward`` wheel."""
    return _fd_root() / "builds" / "release" / "bin" / "downward"


def fast_downward_driver() -> Path:
    """Fast Downward's own driver script (used by the benchmark for the raw comparison)."""
    return _fd_root() / "fast-downward.py"


EHC_MIN_BOUND_S = 0.05
"""EHC always gets at least this much CPU time (small tasks: always EHC's plan)."""
EHC_BOUND_FRACTION = 0.1
"""EHC's share of the translation's CPU time: ``ff`` stays within ~1.1x of the fallback."""

FF_CLASSIC_SEARCH = (
    "let(h, ff(), iterated([ehc(h, preferred=[h]), eager_greedy([h], preferred=[h])], "
    "continue_on_solve=false))"
)
"""FF as published (unbounded EHC, then eager greedy search): the benchmark's reference."""
LAZY_GREEDY_FF_SEARCH = "let(h, ff(), lazy_greedy([h], preferred=[h]))"
"""Fast Downward's lazy greedy search with hFF and preferred operators: ``ff``'s fallback."""


def ff_search(ehc_bound_s: float) -> str:
    """The ``ff`` backend's search: EHC for at most ``ehc_bound_s`` CPU s, then lazy greedy.

    ``iterated`` goes on to the next phase when one ends without a plan, whether EHC hit a
    dead end or its ``max_time``.
    """
    return (
        f"let(h, ff(), iterated([ehc(h, preferred=[h], max_time={ehc_bound_s:.3f}), "
        "lazy_greedy([h], preferred=[h])], continue_on_solve=false))"
    )


LAMA_FIRST_SEARCH = (
    "let(hlm, eval_modify_costs(landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),"
    "pref=false),cost_type=one),let(hff, eval_modify_costs(ff(),cost_type=one),"
    "lazy_greedy([hff,hlm],preferred=[hff,hlm],cost_type=one,reopen_closed=false)))"
)


@dataclass
class _Run:
    returncode: int | None  # None: killed at the deadline
    output: str
    cpu_s: float = 0.0  # user + system CPU time of the child, when it finished


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(command: list[str], cwd: Path, deadline: float, stdin_path: Path | None = None) -> _Run:
    """Run a command in its own process group; kill the group at ``deadline``."""
    remaining = deadline - time.perf_counter()
    if remaining <= 0:
        return _Run(None, "")
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    stdin = stdin_path.open("rb") if stdin_path else subprocess.DEVNULL
    try:
        with subprocess.Popen(
            command, cwd=cwd, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            env=env, start_new_session=True,
        ) as proc:
            try:
                cpu_before = _children_cpu_s()
                out, _ = proc.communicate(timeout=remaining)
                return _Run(proc.returncode, out.decode("utf-8", "replace"),
                            _children_cpu_s() - cpu_before)
            except subprocess.TimeoutExpired:
                kill_group(proc.pid)
                out, _ = proc.communicate()
                return _Run(None, out.decode("utf-8", "replace"))
            except BaseException:
                # Ctrl-C: the planner runs in its own session and would go on orphaned
                kill_group(proc.pid)
                raise
    finally:
        if stdin_path:
            stdin.close()  # type: ignore[union-attr]


def _write_task(task: PlanningTask, folder: Path) -> tuple[Path, Path]:
    domain, problem = folder / "domain.pddl", folder / "problem.pddl"
    domain.write_text(task.planner_domain_text)  # (either ...) types compiled away
    problem.write_text(task.planner_problem_text)
    return domain, problem


def _last_error_line(output: str) -> str:
    lines = [line.strip() for line in output.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no output"


def _fast_downward(name: str, search: str | Callable[[float], str]
                   ) -> Callable[[PlanningTask, float], PlannerResult]:
    """A backend that translates once, then runs ``search``, or ``search(cpu_s)`` with the
    translator's CPU time (Fast Downward's ``max_time`` counts CPU time too, so a bound
    derived from it does not change with the machine's load)."""

    def solve(task: PlanningTask, timeout: float) -> PlannerResult:
        start = time.perf_counter()
        deadline = start + timeout
        with tempfile.TemporaryDirectory(prefix="tampbt-fd-") as tmp:
            folder = Path(tmp)
            domain, problem = _write_task(task, folder)
            translate = _run(
                [sys.executable, "-m", "fast_downward.translate", str(domain), str(problem),
                 "--sas-file", "output.sas"],
                folder, deadline,
            )
            elapsed = time.perf_counter() - start
            if translate.returncode is None:
                return PlannerResult(PlanStatus.TIMEOUT, name, elapsed,
                                     message=f"timed out after {timeout:g} s (translating)")
            if translate.returncode != 0:
                return PlannerResult(PlanStatus.ERROR, name, elapsed,
                                     message="translator: " + _last_error_line(translate.output))
            command = search if isinstance(search, str) else search(translate.cpu_s)
            searched = _run([str(fast_downward_binary()), "--search", command], folder,
                            deadline, stdin_path=folder / "output.sas")
            elapsed = time.perf_counter() - start
            return _fd_result(name, searched, _plan_file(folder), elapsed, timeout)

    return solve


def _ff_command(translate_cpu_s: float) -> str:
    return ff_search(max(EHC_MIN_BOUND_S, EHC_BOUND_FRACTION * translate_cpu_s))


def _phase_note(output: str) -> str:
    """Which phase of the ``ff`` search found the plan, and why EHC gave up if it did."""
    if "Starting search: lazy_greedy" not in output:
        return "enforced hill-climbing"
    head = output.split("Starting search: lazy_greedy", 1)[0]
    why = "hit its time bound" if "Time limit reached" in head else "failed"
    return f"enforced hill-climbing {why}; lazy greedy best-first search took over"


def _plan_file(folder: Path) -> Path:
    """``sas_plan``, or the last numbered one that iterated searches write."""
    numbered = sorted(folder.glob("sas_plan.*"), key=lambda p: int(p.suffix[1:]))
    return numbered[-1] if numbered else folder / "sas_plan"


def _fd_result(name: str, run: _Run, plan_file: Path, elapsed: float, timeout: float
               ) -> PlannerResult:
    # The last figures: an iterated search prints each phase's, then the cumulative ones.
    times = re.findall(r"Search time: ([0-9.e+-]+)s", run.output)
    search_time = float(times[-1]) if times else None
    counts = re.findall(r"Expanded (\d+) state", run.output)
    expanded = int(counts[-1]) if counts else None
    if run.returncode is None:
        return PlannerResult(PlanStatus.TIMEOUT, name, elapsed,
                             message=f"timed out after {timeout:g} s (searching)")
    if run.returncode == 0 and plan_file.exists():
        return PlannerResult(PlanStatus.SOLVED, name, elapsed, Plan.parse(plan_file.read_text()),
                             search_time, expanded=expanded,
                             message=_phase_note(run.output) if name == "ff" else "")
    exhausted = "Completely explored state space" in run.output
    if run.returncode in (10, 11) or (run.returncode == 12 and exhausted):
        return PlannerResult(PlanStatus.UNSOLVABLE, name, elapsed, search_time_s=search_time,
                             message="proven unsolvable: the search space was exhausted",
                             expanded=expanded)
    if run.returncode == 12:
        return PlannerResult(PlanStatus.ERROR, name, elapsed, search_time_s=search_time,
                             message="the (incomplete) search stopped without a plan")
    return PlannerResult(PlanStatus.ERROR, name, elapsed,
                         message=f"search exit code {run.returncode}: "
                         + _last_error_line(run.output))


_PYPERPLAN_RUNNER = """
import json, sys
from pyperplan.planner import _parse, _ground
from pyperplan.heuristics.relaxation import hFFHeuristic
from pyperplan.search import enforced_hillclimbing_search, greedy_best_first_search
task = _ground(_parse(sys.argv[1], sys.argv[2]))
heuristic = hFFHeuristic(task)
plan = enforced_hillclimbing_search(task, heuristic, use_preferred_ops=True)
phase = "ehc"
if plan is None:
    plan, phase = greedy_best_first_search(task, heuristic), "gbfs"
print(json.dumps({"plan": None if plan is None else [op.name for op in plan], "phase": phase}))
"""


def _pyperplan(task: PlanningTask, timeout: float) -> PlannerResult:
    start = time.perf_counter()
    unsupported = sorted(task.requirements - {":strips", ":typing"})
    if unsupported:
        return PlannerResult(
            PlanStatus.ERROR, "pyperplan", 0.0,
            message="pyperplan handles STRIPS with typing only; this domain uses "
            + " ".join(unsupported) + " (use --planner ff)")
    with tempfile.TemporaryDirectory(prefix="tampbt-pyperplan-") as tmp:
        folder = Path(tmp)
        domain, problem = _write_task(task, folder)
        run = _run([sys.executable, "-c", _PYPERPLAN_RUNNER, str(domain), str(problem)],
                   folder, start + timeout)
    elapsed = time.perf_counter() - start
    if run.returncode is None:
        return PlannerResult(PlanStatus.TIMEOUT, "pyperplan", elapsed,
                             message=f"timed out after {timeout:g} s")
    import json

    last = run.output.strip().splitlines()[-1] if run.output.strip() else ""
    if run.returncode != 0 or not last.startswith("{"):
        return PlannerResult(PlanStatus.ERROR, "pyperplan", elapsed,
                             message="pyperplan: " + _last_error_line(run.output))
    answer = json.loads(last)
    if answer["plan"] is None:
        return PlannerResult(PlanStatus.UNSOLVABLE, "pyperplan", elapsed,
                             message="proven unsolvable: greedy best-first search exhausted "
                             "the reachable states")
    return PlannerResult(PlanStatus.SOLVED, "pyperplan", elapsed,
                         Plan.parse("\n".join(answer["plan"])), message=answer["phase"])


PLANNERS: Mapping[str, Callable[[PlanningTask, float], PlannerResult]] = {
    "ff": _fast_downward("ff", _ff_command),
    "lama-first": _fast_downward("lama-first", LAMA_FIRST_SEARCH),
    "pyperplan": _pyperplan,
}
"""Registry of planner backends by the name users write (``--planner``)."""

DEFAULT_PLANNER = "ff"
DEFAULT_TIMEOUT_S = 30.0


@dataclass(frozen=True)
class PlanRequest:
    """What to run: the planner's name and a wall-clock limit in seconds."""

    planner: str = DEFAULT_PLANNER
    timeout_s: float = DEFAULT_TIMEOUT_S
    extra: dict = field(default_factory=dict)


def run_planner(task: PlanningTask, planner: str = DEFAULT_PLANNER,
                timeout_s: float = DEFAULT_TIMEOUT_S) -> PlannerResult:
    """Run one backend on a checked task. The plan is NOT yet validated (see ``solve``)."""
    backend = PLANNERS.get(planner)
    if backend is None:
        raise UsageError(f"unknown planner '{planner}'",
                         hint="choose one of: " + ", ".join(PLANNERS))
    if not timeout_s > 0:
        raise UsageError(f"timeout must be positive, got {timeout_s}")
    return backend(task, timeout_s)
