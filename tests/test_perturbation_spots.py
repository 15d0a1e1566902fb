"""Perturbations that put objects down do it where they fit: ``relocate`` on a free spot
of its region (never into another object), or not at all, with the reason."""

from __future__ import annotations

import json
import math
from pathlib import Path

from tampbt.execution.perturb import Perturbation
from tampbt.execution.runner import RunOptions, run_scenario

TASKS = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks"
BARTENDER = str(TASKS / "bartender_tamp.xml")
TOWER = str(TASKS / "tower_tamp.xml")
CAN_RADIUS = 0.032


def _run(config: str, record: Path, *perturbations: str):  # type: ignore[no-untyped-def]
    opts = RunOptions(perturbations=[Perturbation.parse(p) for p in perturbations],
                      record_dir=record, snapshots=False, max_wall_s=120)
    return run_scenario(config, opts)


def _objects_at(record: Path, t: float) -> dict[str, list[float]]:
    """The object positions of the first recorded state at or after ``t``."""
    for line in (record / "states.jsonl").read_text().splitlines():
        state = json.loads(line)
        if state.get("type") == "state" and state["t"] >= t:
            return {k: v[:3] for k, v in state["objects"].items()}
    raise AssertionError(f"no state at or after t={t}")


def test_two_relocations_into_one_region_take_two_free_spots(tmp_path: Path) -> None:
    # the case: both cans went to the side table's centre, into each other, and
    # neither could be grasped; now the second goes beside the first
    result = _run(BARTENDER, tmp_path, "relocate:drink_cola@0.5", "relocate:drink_juice@0.7")
    effects = [p["effect"] for p in result.perturbations]
    assert [p["applied"] for p in result.perturbations] == [True, True], effects
    assert effects == ["relocated drink_cola to side_table", "relocated drink_juice to side_table"]
    seen = _objects_at(tmp_path, 0.8)
    gap = math.dist(seen["drink_cola"][:2], seen["drink_juice"][:2])
    assert gap > 2 * CAN_RADIUS, f"the cans are {gap * 100:.1f} cm apart: inside each other"
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []


def test_a_relocation_into_a_taken_region_is_not_applied(tmp_path: Path) -> None:
    # the region on top of block_a holds one block: block_b goes there, block_c finds no
    # room and stays where it was (reported not applied, with the reason)
    result = _run(TOWER, tmp_path, "relocate:block_b=on_block_a@0.5",
                  "relocate:block_c=on_block_a@0.7")
    first, second = result.perturbations
    assert first["applied"] and first["effect"] == "relocated block_b to on_block_a"
    assert not second["applied"]
    assert second["effect"] == "relocate: no free spot for block_c in on_block_a, no effect"
    before, after = _objects_at(tmp_path, 0.0), _objects_at(tmp_path, 0.75)
    assert math.dist(before["block_c"], after["block_c"]) < 0.002  # not moved
    assert result.outcome == "success", result.reason
    assert result.unplanned_contacts == []


def test_obstacle_ahead_once_the_task_level_is_past_the_plan_is_no_crash(tmp_path: Path) -> None:
    # relocate@7.93 makes ReplanTasks shorten the plan; when obstacle:ahead's window came,
    # the task level's step was past the new plan's last one and the kind indexed past the
    # steps (IndexError: the campaign's worker died, 16 of 20 seeds were counted crashes)
    result = _run(BARTENDER, tmp_path, "relocate@7.93", "obstacle:ahead@12.38")
    assert result.outcome == "success", result.reason
    relocate, ahead = result.perturbations
    assert relocate["applied"] and not ahead["applied"], result.perturbations
    assert "never applicable" in ahead["effect"], ahead
