"""The perturbation registry: every entry complete and applicable, every listing generated
from it, and the goal checks that read the typed goal."""

from __future__ import annotations

import argparse
from pathlib import Path
from types import SimpleNamespace

import pytest

from tampbt.cli import run as cli_run
from tampbt.evaluation.spec import SINGLE_KINDS, WINDOWS, Group, kind_group
from tampbt.execution import perturb
from tampbt.execution.perturbations import KINDS, PERTURBATIONS, Perturbation, registry
from tampbt.execution.perturbations import goal as goal_kind
from tampbt.execution.perturbations import remove as remove_kind
from tampbt.execution.perturbations.base import PerturbationKind
from tampbt.execution.runner import RunOptions, run_scenario
from tampbt.scenarios import resolve_config
from tampbt.tamp.problem import load_tamp_problem
from tampbt.task import PlanningTask, load_task
from tampbt.view.live import BUTTON_ROWS, BUTTONS

NAMES = list(PERTURBATIONS)


@pytest.mark.parametrize("name", NAMES)
def test_entry_is_complete(name: str) -> None:
    entry = PERTURBATIONS[name]
    assert isinstance(entry, PerturbationKind) and entry.name == name
    assert entry.doc and entry.recovery and entry.never
    low, high = entry.window
    assert 0 <= low <= high
    assert callable(entry.apply) and callable(entry.targets) and callable(entry.recoverable)
    assert entry.kind in KINDS
    parsed = Perturbation.parse(f"{name}@1")
    assert parsed.name == name and parsed.entry is entry and str(parsed) == f"{name}@1"


def test_a_duplicate_name_is_an_error() -> None:
    with pytest.raises(ValueError, match="registered twice"):
        registry._by_name((PERTURBATIONS["nudge"], PERTURBATIONS["nudge"]))
    with pytest.raises(ValueError, match="before its kind"):
        registry._by_name((PERTURBATIONS["obstacle:ahead"],))


def test_the_old_names_still_import() -> None:
    assert perturb.KINDS == ("nudge", "relocate", "remove", "drop", "obstacle", "goal")
    assert perturb.RECOVERABLE == ("nudge", "relocate", "drop", "obstacle", "goal")
    assert perturb.AHEAD_M == 0.8 and perturb.Perturbation is Perturbation
    assert Perturbation("obstacle", "ahead") == Perturbation.parse("obstacle:ahead")


def test_listings_are_the_registry() -> None:
    """The CLI help, the campaign's kinds and windows, and the view's buttons."""
    help_text = cli_run.RUN_HELP
    lines = [line.split() for line in help_text.splitlines()]
    listed = [words[0] for words in lines if words and words[0] in PERTURBATIONS
              and "->" in words]
    assert listed == NAMES
    for name, entry in PERTURBATIONS.items():
        assert entry.doc in help_text and entry.recovery in help_text, name
    subparsers = argparse.ArgumentParser().add_subparsers()
    cli_run.register(subparsers)
    perturb_help = next(a.help for a in subparsers.choices["run"]._actions
                        if "--perturb" in a.option_strings)
    assert perturb_help == "inject a perturbation (" + ", ".join(NAMES) + ")"
    assert list(WINDOWS) == NAMES
    assert all(WINDOWS[n] == PERTURBATIONS[n].window for n in NAMES)
    assert SINGLE_KINDS == KINDS
    assert [kind_group(n).kinds for n in NAMES] == [(n,) for n in NAMES]
    assert [label for label, _, _ in BUTTONS] == NAMES
    assert [label for _, row in BUTTON_ROWS for label in row] == NAMES
    for label, kind, variant in BUTTONS:
        assert Perturbation(kind, at=0.0, variant=variant).name == label


@pytest.mark.parametrize("name", NAMES)
def test_each_kind_on_the_bartender(name: str, tmp_path: Path) -> None:
    """Applied through the public API, or reported not applicable with a reason."""
    spec = Perturbation.parse(f"{name}@{PERTURBATIONS[name].window[0]:g}")
    result = run_scenario(resolve_config("bartender"), RunOptions(
        perturbations=[spec], record_dir=tmp_path, snapshots=False, max_sim_s=120.0))
    (record,) = result.perturbations
    assert record["kind"] == spec.kind and record["spec"] == str(spec)
    if record["applied"]:
        assert record["effect"] and "no effect" not in record["effect"]
        assert any(e["kind"] == "perturbation" for e in result.events)
    else:
        assert "no effect" in record["effect"] or record["effect"].startswith(
            "never applicable: ")
    if name == "remove":
        assert result.outcome == "failure"  # the goal needs the next drink
    elif record["applied"]:
        assert result.outcome == "success", result.reason


def _tiny_task(folder: Path, goal: str) -> PlanningTask:
    domain = Path(resolve_config("bartender")).parent / "bartender_domain.pddl"
    (folder / "domain.pddl").write_text(domain.read_text())
    (folder / "problem.pddl").write_text(f"""(define (problem tiny) (:domain bartender)
  (:objects rob - robot cola water - drink shelf counter - place)
  (:init (robot-at rob shelf) (hand-empty rob) (on cola shelf) (on water shelf))
  (:goal {goal}))
""")
    return load_task(folder / "domain.pddl", folder / "problem.pddl")


def test_the_goal_kind_serves_no_atom_under_not(tmp_path: Path) -> None:
    task = _tiny_task(tmp_path, "(and (on cola counter) (not (on water counter)))")
    assert "(on water counter)" in task.goal_text  # the old substring test matched it
    tests = {"on": SimpleNamespace(test="object-in-region"),
             "holding": SimpleNamespace(test="holding")}
    ctx = SimpleNamespace(problem=SimpleNamespace(task=task,
                                                  config=SimpleNamespace(predicates=tests)))
    assert [str(a) for a in goal_kind.placements(ctx)] == ["(on cola counter)"]


def test_removing_what_the_goal_does_not_need_is_recoverable(tmp_path: Path) -> None:
    problem = load_tamp_problem(resolve_config("bartender"))  # goal: cola and juice served
    assert Perturbation.parse("remove:drink_water@1").recoverable(problem)
    assert not Perturbation.parse("remove:drink_cola@1").recoverable(problem)
    assert not Perturbation.parse("remove@1").recoverable(problem)  # the next drink to pick
    assert not Perturbation.parse("remove:drink_water@1").recoverable(None)  # task unknown
    assert Perturbation.parse("nudge@1").recoverable(None)
    group = Group("water-gone", perturb=("remove:drink_water@1", "nudge@1"))
    assert group.recoverable_in(problem) and not group.recoverable
    # under (not ...) the object is not needed either: gone, it satisfies the negation
    task = _tiny_task(tmp_path, "(and (on cola counter) (not (on water counter)))")
    tiny = SimpleNamespace(task=task, config=problem.config)
    assert remove_kind.recoverable(tiny, "drink_water")
    assert not remove_kind.recoverable(tiny, "drink_cola")


@pytest.mark.parametrize("name", NAMES)
def test_a_button_asks_for_its_kind(name: str) -> None:
    import socket

    from tampbt.view.live import LiveView

    with socket.socket() as probe:  # a free port: LiveView checks it is
        probe.bind(("localhost", 0))
        port = probe.getsockname()[1]
    view = LiveView(port=port)
    view._asker(SimpleNamespace(value=name))(None)
    (asked,) = view.requested()
    assert asked.name == name and asked.target is None and asked.at == 0.0
