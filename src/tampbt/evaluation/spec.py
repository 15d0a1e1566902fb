"""Campaign files: which perturbed runs a robustness campaign makes.

A campaign is a scenario, seeds, strategies and groups of runs. A group either names
perturbation kinds (``"kinds": ["nudge", "drop"]``: each strikes at a time drawn per seed
from its window) or gives the perturbations as written on the command line
(``"perturb": ["nudge@1", "relocate:drink_juice@8"]``). Every group runs once per seed
and strategy; the jobs are fixed by the file alone, so a campaign gives the same runs
wherever and in whatever order they are executed. Reference: ``docs/campaign.md``.
"""

from __future__ import annotations

import hashlib
import json
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tampbt.errors import InputError, UsageError
from tampbt.execution.perturbations import KINDS, PERTURBATIONS, Perturbation
from tampbt.execution.runner import STRATEGIES

if TYPE_CHECKING:
    from tampbt.tamp.problem import TampProblem

FORMAT = "tampbt-campaign/1"


WINDOWS: dict[str, tuple[float, float]] = {name: k.window for name, k in PERTURBATIONS.items()}
"""When (simulated s) each kind strikes, drawn per seed: each kind's window, fitted to the
bartender's timeline (a campaign file can give its own ``"windows"``)."""
SINGLE_KINDS = KINDS
"""The groups of a campaign file without ``"runs"``: each kind alone (variants left out)."""
COMBINATIONS = (
    "obstacle+obstacle:ahead", "nudge+drop", "nudge+obstacle", "relocate+obstacle:ahead",
    "nudge+obstacle+drop", "obstacle+obstacle:ahead+nudge",
)
UNRECOVERABLE = frozenset(name for name, k in PERTURBATIONS.items() if not k.recoverable(None, None))
"""The kinds whose usual target leaves the goal out of reach (``remove``)."""


@dataclass(frozen=True)
class Group:
    """Runs that share their perturbations (up to the seeded times)."""

    name: str
    kinds: tuple[str, ...] = ()  # drawn per seed in their windows
    perturb: tuple[str, ...] = ()  # as given

    @property
    def recoverable(self) -> bool:
        """Whether the goal can still be reached (a removed drink cannot be served), not
        knowing the task: see :meth:`recoverable_in`."""
        return self.recoverable_in(None)

    def recoverable_in(self, problem: TampProblem | None) -> bool:
        """Whether the goal of ``problem`` can still be reached after every perturbation
        of the group (with ``problem``, a removed object its goal does not need counts as
        recoverable; without it, a removal does not)."""
        specs = [Perturbation.parse(k) for k in self.kinds] or [
            Perturbation.parse(p) for p in self.perturb]
        return all(p.recoverable(problem) for p in specs)


@dataclass(frozen=True)
class Job:
    """One run of a campaign: everything a worker needs, nothing it must look up."""

    group: str
    strategy: str
    seed: int
    scenario: str  # the TAMP configuration's path, or a built-in example name
    perturbations: tuple[str, ...]  # as on the command line, times resolved
    noise: float = 0.0
    max_wall_s: float = 120.0
    max_sim_s: float = 300.0

    @property
    def id(self) -> str:
        """Unique within a campaign: ``group/strategy/seed``."""
        return f"{self.group}/{self.strategy}/{self.seed}"


@dataclass(frozen=True)
class Campaign:
    """A parsed campaign (see the module docstring)."""

    scenario: str
    seeds: tuple[int, ...]
    strategies: tuple[str, ...]
    groups: tuple[Group, ...]
    noise: float = 0.0
    max_wall_s: float = 120.0
    windows: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(WINDOWS))
    source: str | None = None

    def jobs(self) -> list[Job]:
        """Every run, in the campaign's order (group, strategy, seed)."""
        return [Job(g.name, strategy, seed, self.scenario, self.perturbations(g, seed),
                    self.noise, self.max_wall_s)
                for g in self.groups for strategy in self.strategies for seed in self.seeds]

    def perturbations(self, group: Group, seed: int) -> tuple[str, ...]:
        """The group's perturbations for ``seed``: given ones as they are, kinds each at a
        time drawn in its window from a generator seeded by the seed and the kind (the same
        kind strikes at the same time in every group and strategy of that seed)."""
        if group.perturb:
            return group.perturb
        out = []
        for position, spec in enumerate(group.kinds):
            # seeded by the kind's name: other windows in the file do not move its times
            rng = np.random.default_rng([seed, zlib.crc32(spec.encode()), position])
            low, high = self.windows[spec]
            out.append(f"{spec}@{round(float(rng.uniform(low, high)), 2):g}")
        return tuple(out)

    def fingerprint(self) -> str:
        """What makes two campaigns the same runs (for --resume)."""
        text = json.dumps([[j.id, j.scenario, list(j.perturbations), j.noise, j.max_wall_s]
                           for j in self.jobs()])
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_json(self) -> dict:
        return {"format": FORMAT, "scenario": self.scenario, "seeds": list(self.seeds),
                "strategies": list(self.strategies), "noise": self.noise,
                "max_wall_s": self.max_wall_s,
                "windows": {k: list(v) for k, v in sorted(self.windows.items())},
                "runs": [{"name": g.name, **({"kinds": list(g.kinds)} if g.kinds else
                                             {"perturb": list(g.perturb)})}
                         for g in self.groups]}


def check_strategies(names: list[str] | tuple[str, ...], where: str = "--strategies"
                     ) -> tuple[str, ...]:
    """The names, each one a known strategy (UsageError naming the known ones)."""
    for name in names:
        if name not in STRATEGIES:
            raise UsageError(f"{where}: unknown strategy {name!r}",
                             hint="strategies: " + ", ".join(STRATEGIES))
    if not names:
        raise UsageError(f"{where}: give at least one strategy")
    return tuple(dict.fromkeys(names))


def kind_group(label: str, windows: dict[str, tuple[float, float]] | None = None) -> Group:
    """A group from ``nudge`` or ``nudge+drop`` (UsageError for an unknown kind)."""
    known = windows or WINDOWS
    kinds = tuple(label.split("+"))
    for kind in kinds:
        if kind not in known:
            raise UsageError(f"unknown perturbation kind {kind!r} in {label!r}",
                             hint="kinds: " + ", ".join(sorted(known))
                             + "; join several with '+', e.g. nudge+drop")
    return Group(label, kinds=kinds)


def campaign_from_args(scenario: str, kinds: list[str], seeds: int,
                       strategies: list[str], noise: float = 0.0,
                       max_wall_s: float = 120.0) -> Campaign:
    """The common case: ``tampbt campaign SCENARIO --kinds ... --seeds N``."""
    if seeds < 1:
        raise UsageError("--seeds must be at least 1")
    groups = tuple(kind_group(k) for k in dict.fromkeys(kinds))
    return Campaign(scenario, tuple(range(seeds)), check_strategies(strategies), groups,
                    noise, max_wall_s)


def read_campaign(path: str | Path, warn=print) -> Campaign:
    """Read a campaign file. A file without ``"format"`` (the first bench files) is read
    as this format, with a warning saying what to add; errors name the file and line."""
    file = str(path)
    text, data = _read_json(path, file)

    def fail(message: str, key: str | None = None, hint: str | None = None) -> InputError:
        return InputError(message, file=file, line=_line_of(text, key), hint=hint)

    if not isinstance(data, dict):
        raise fail("a campaign is a JSON object", hint='{"scenario": ..., "runs": [...]}')
    known = {"format", "scenario", "seeds", "strategies", "baseline", "noise", "max_wall_s",
             "windows", "runs"}
    for key in data:
        if key not in known:
            raise fail(f"unknown key {key!r}", key, "keys: " + ", ".join(sorted(known)))
    strategies = _strategies_given(data, file, warn, fail)
    scenario = _scenario(data, file, fail)
    seeds = _seeds(data.get("seeds", 20), fail)
    if not isinstance(strategies, list):
        raise fail("\"strategies\" is a list of names", "strategies")
    try:
        strategies_t = check_strategies(strategies, f"{file}: \"strategies\"")
    except UsageError as error:
        raise fail(error.message, "strategies", error.hint) from None
    windows = _windows(data.get("windows") or {}, fail)
    groups = _groups(data.get("runs"), windows, fail)
    noise = data.get("noise", 0.0)
    max_wall = data.get("max_wall_s", 120.0)
    for key, value in (("noise", noise), ("max_wall_s", max_wall)):
        if not isinstance(value, int | float) or isinstance(value, bool) or value < 0:
            raise fail(f"\"{key}\" must be a number >= 0", key)
    return Campaign(scenario, seeds, strategies_t, tuple(groups), float(noise),
                    float(max_wall), windows, source=file)


_Fail = Callable[..., InputError]
"""``fail(message, key=None, hint=None)``: the InputError at the line of ``key``."""


def _read_json(path: str | Path, file: str) -> tuple[str, Any]:
    """The campaign file's text and its JSON value."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("campaign file not found", file=file,
                         hint="give a campaign JSON file or a scenario name") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read the campaign file: {error}", file=file) from None
    try:
        return text, json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(f"not valid JSON: {error.msg}", file=file, line=error.lineno,
                         column=error.colno) from None


def _strategies_given(data: dict, file: str, warn: Callable[[str], Any], fail: _Fail) -> Any:
    """The ``"strategies"`` as written, after the ``"format"`` check (an unversioned file:
    from its ``"baseline"``, with a warning)."""
    version = data.get("format")
    if version is None:
        strategies = ["trees", "open-loop"] if data.get("baseline", True) else ["trees"]
        warn(f"warning: {file}: no \"format\": read as {FORMAT}; add "
             f"\"format\": \"{FORMAT}\" and replace \"baseline\" by "
             f"\"strategies\": {json.dumps(strategies)}")
        return strategies
    if version != FORMAT:
        raise fail(f"unknown campaign format {version!r}", "format", f"this tampbt reads {FORMAT}")
    if "baseline" in data:
        raise fail("\"baseline\" is the unversioned files' key", "baseline",
                   'use "strategies": ["trees", "open-loop"]')
    return data.get("strategies", list(STRATEGIES))


def _scenario(data: dict, file: str, fail: _Fail) -> str:
    """The scenario: a file relative to the campaign file, or as written."""
    if "scenario" not in data or not isinstance(data["scenario"], str):
        raise fail("\"scenario\" is required: a TAMP configuration or a built-in example",
                   "scenario")
    scenario: str = data["scenario"]
    candidate = Path(file).parent / scenario
    if candidate.is_file():
        scenario = str(candidate.resolve())  # relative to the campaign file
    return scenario


def _seeds(seeds_raw: Any, fail: _Fail) -> tuple[int, ...]:
    if isinstance(seeds_raw, int) and not isinstance(seeds_raw, bool) and seeds_raw >= 1:
        return tuple(range(seeds_raw))
    if (isinstance(seeds_raw, list) and seeds_raw
            and all(isinstance(s, int) and s >= 0 for s in seeds_raw)):
        return tuple(dict.fromkeys(seeds_raw))
    raise fail("\"seeds\" is a count >= 1 or a list of seeds >= 0", "seeds")


def _windows(given: dict, fail: _Fail) -> dict[str, tuple[float, float]]:
    """The default windows with those of ``"windows"``."""
    windows = dict(WINDOWS)
    for kind, window in given.items():
        if (not isinstance(window, list) or len(window) != 2
                or not all(isinstance(v, int | float) for v in window)
                or not 0 <= window[0] <= window[1]):
            raise fail(f"window of {kind!r} must be [from_s, to_s] with 0 <= from <= to",
                       "windows")
        try:  # a kind that no run could perform would crash every run at its time
            Perturbation.parse(str(kind))
        except UsageError as error:
            raise fail(f"window of {kind!r}: {error.message}", "windows", error.hint) from None
        windows[kind] = (float(window[0]), float(window[1]))
    return windows


def _groups(runs: Any, windows: dict[str, tuple[float, float]], fail: _Fail) -> list[Group]:
    """The ``"runs"`` (by default one group per single kind)."""
    groups: list[Group] = []
    if runs is None:
        groups = [Group(k, kinds=(k,)) for k in SINGLE_KINDS]
    elif not isinstance(runs, list) or not runs:
        raise fail("\"runs\" is a non-empty list of {\"name\", \"kinds\" or \"perturb\"}",
                   "runs")
    for entry in runs or []:
        if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
            raise fail("each run needs a \"name\"", "runs")
        name = entry["name"]
        if any(g.name == name for g in groups):
            raise fail(f"run name {name!r} given twice", name)
        if ("kinds" in entry) == ("perturb" in entry):
            raise fail(f"run {name!r}: give \"kinds\" or \"perturb\" (one of them)", name)
        groups.append(_group(name, entry, windows, fail))
    return groups


def _group(name: str, entry: dict, windows: dict[str, tuple[float, float]],
           fail: _Fail) -> Group:
    if "perturb" in entry:
        specs = entry["perturb"]
        if not isinstance(specs, list) or not all(isinstance(p, str) for p in specs):
            raise fail(f"run {name!r}: \"perturb\" is a list of strings", name)
        for spec in specs:
            try:
                Perturbation.parse(spec)
            except UsageError as error:
                raise fail(f"run {name!r}: {error.message}", name, error.hint) from None
        return Group(name, perturb=tuple(specs))
    kinds = entry["kinds"]
    if not isinstance(kinds, list) or not kinds or not all(
            isinstance(k, str) and k in windows for k in kinds):
        raise fail(f"run {name!r}: \"kinds\" is a list of kinds with a window",
                   name, "kinds: " + ", ".join(sorted(windows)))
    return Group(name, kinds=tuple(kinds))


def _line_of(text: str, key: str | None) -> int | None:
    """The line where ``"key"`` first appears (JSON keeps no positions)."""
    if key is None:
        return None
    needle = json.dumps(key)
    for number, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return number
    return None
