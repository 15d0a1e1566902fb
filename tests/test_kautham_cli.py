"""The original framework's files passed to ``tampbt plan``, ``run`` and ``snapshot``
directly (imported on the fly, docs/kautham.md "Direct use"), on the published demos
(../shared/fixtures/kautham; skipped when absent). The kitchen's run and its trees are
tested in test_kautham_import.py."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import assert_one_line_error, assert_trees_load_in_btcpp, btcpp_harness, run_cli
from tampbt.cli.kautham import kautham_root
from tampbt.kautham.models import read_trimesh
from tampbt.task import Plan

KAUTHAM = Path(__file__).resolve().parents[1].parent / "shared" / "fixtures" / "kautham"
IOC = KAUTHAM / "iocroblab-kautham"
ROOMS = (KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
         / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2")
ROOMS_PROBLEM = IOC / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2" / \
    "OMPL_RRTconnect_table_rooms_R2_ab.xml"
WAREHOUSE = IOC / "demos" / "OMPL_geo_demos" / "Tiago_warehouse"

pytestmark = pytest.mark.skipif(not KAUTHAM.is_dir(), reason="../shared/fixtures/kautham absent")


def _not_blank(png: Path) -> None:
    pixels = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    assert pixels.shape[0] > 16 and pixels.shape[1] > 16
    # more than a background: many distinct colours, and a spread of brightness
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20
    assert pixels.std() > 10.0


@pytest.fixture(scope="module")
def warehouse_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``tampbt run`` on the TIAGo warehouse's tampconfig itself."""
    record = tmp_path_factory.mktemp("warehouse") / "run"
    result = run_cli("run", str(WAREHOUSE / "tampconfig_warehouse_can.xml"), "--record",
                     str(record), "--json", timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    return record


def test_warehouse_tampconfig_runs_directly(warehouse_run: Path) -> None:
    summary = json.loads((warehouse_run / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"]
    assert summary["unplanned_contacts"] == []
    reference = Plan.parse((WAREHOUSE / "ff-domains" / "manipulation_problem_warehouse_can.ff")
                           .read_text())
    assert len(summary["plan"]) <= len(reference) == 4
    # the import stays beside the run, for the user to look at what was run
    for name in ("scene.xml", "tamp.xml", "import-report.md"):
        assert (warehouse_run / "imported" / name).is_file(), name
    assert sorted(p.name for p in (warehouse_run / "snapshots").glob("*.png"))[-1].endswith(
        "_end.png")


def test_warehouse_trees_load_in_btcpp(warehouse_run: Path) -> None:
    assert_trees_load_in_btcpp(btcpp_harness(), warehouse_run / "bt")


@pytest.fixture(scope="module")
def rooms_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``tampbt run`` on Table_Rooms' tampconfig itself, with the default planner; its
    Kautham problem, controls and models lie under the other root (--search)."""
    record = tmp_path_factory.mktemp("rooms") / "run"
    result = run_cli("run", str(ROOMS / "tampconfig_ab.xml"), "--search", str(IOC),
                     "--record", str(record), "--json", timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    return record


def test_rooms_tampconfig_runs_directly(rooms_run: Path) -> None:
    summary = json.loads((rooms_run / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"]
    assert summary["unplanned_contacts"] == []
    reference = Plan.parse((ROOMS / "ff-domains" / "manipulation_problem_AB.ff").read_text())
    assert len(summary["plan"]) <= len(reference) == 8
    assert (rooms_run / "imported" / "scene.xml").is_file()


def test_rooms_trees_load_in_btcpp(rooms_run: Path) -> None:
    assert_trees_load_in_btcpp(btcpp_harness(), rooms_run / "bt")


def test_rooms_tampconfig_plans_directly(tmp_path: Path) -> None:
    out = tmp_path / "plan"
    # lama-first: its first plan is feasible (ff's first one is not, and its feedback
    # costs seconds that the run above spends already)
    result = run_cli("plan", str(ROOMS / "tampconfig_ab.xml"), "--search", str(IOC),
                     "--planner", "lama-first", "-o", str(out), "--no-pictures", "--json",
                     timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads(result.stdout)
    # the import goes into OUT/imported/, beside the trees
    assert summary["config"] == str(out / "imported" / "tamp.xml")
    assert summary["length"] <= 8 and (out / "main.xml").is_file()
    assert (out / "imported" / "import-report.md").is_file()


def test_snapshot_of_a_kautham_problem_file(tmp_path: Path) -> None:
    # the scene alone: the table at its query's init, the rooms and the two boxes
    png = tmp_path / "rooms.png"
    result = run_cli("snapshot", str(ROOMS_PROBLEM), "-o", str(png), "--width", "320",
                     "--height", "240")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(png)
    _not_blank(png)


def test_snapshot_of_a_tampconfig(tmp_path: Path) -> None:
    png = tmp_path / "warehouse.png"
    result = run_cli("snapshot", str(WAREHOUSE / "tampconfig_warehouse_can.xml"), "-o",
                     str(png), "--width", "320", "--height", "240")
    assert result.returncode == 0, result.stderr
    _not_blank(png)


def test_kautham_root() -> None:
    assert kautham_root(str(ROOMS / "tampconfig_ab.xml")) == "Config"
    assert kautham_root(str(ROOMS_PROBLEM)) == "Problem"
    assert kautham_root(str(ROOMS / "ff-domains" / "manipulation_problem_AB")) is None
    assert kautham_root(str(ROOMS / "no-such-file.xml")) is None


def test_collada_colours() -> None:
    # a .dae effect's diffuse colour is kept; a .dae without effects (the can, the kitchen,
    # TIAGo's meshes) names no colour and gets the default grey, not trimesh's darker one
    models = IOC / "demos" / "models" / "obstacles"
    table = read_trimesh(models / "ioclab" / "ioclab_files" / "white_table_995_1195_765.dae")
    assert table and all(p.rgba == pytest.approx((0.9333333, 0.9333333, 0.9333333, 1.0))
                         for p in table)
    can = read_trimesh(models / "kitchen" / "can" / "cokecan2.dae")
    assert {p.rgba for p in can} == {(0.8, 0.8, 0.8, 1.0)}


# ------------------------------------------------------------------ errors

def test_plan_of_a_tampconfig_with_a_missing_file(tmp_path: Path) -> None:
    # without --search, the Kautham problem (under the other root) is not found
    out = tmp_path / "out"
    result = run_cli("plan", str(ROOMS / "tampconfig_ab.xml"), "-o", str(out))
    assert_one_line_error(result, "tampconfig_ab.xml:6:",
                          "'OMPL_RRTconnect_table_rooms_R2_ab.xml' not found", "--search")
    assert not out.exists()


def test_snapshot_of_a_truncated_problem_file(tmp_path: Path) -> None:
    problem = tmp_path / ROOMS_PROBLEM.name
    text = ROOMS_PROBLEM.read_text()
    problem.write_text(text[: len(text) // 2])
    png = tmp_path / "out.png"
    result = run_cli("snapshot", str(problem), "-o", str(png), "--search", str(IOC))
    assert_one_line_error(result, f"{problem}:")
    assert not png.exists()


def test_snapshot_of_a_problem_with_a_missing_model(tmp_path: Path) -> None:
    # the problem copied away from its models: the robot's URDF is not found
    problem = tmp_path / ROOMS_PROBLEM.name
    shutil.copy(ROOMS_PROBLEM, problem)
    shutil.copytree(ROOMS_PROBLEM.parent / "controls", tmp_path / "controls")
    png = tmp_path / "out.png"
    result = run_cli("snapshot", str(problem), "-o", str(png))
    assert_one_line_error(result, f"{problem.name}:", "robot model", "not found", "--search")
    assert not png.exists()
    assert not list(tmp_path.glob(".*"))


def test_kautham_problem_has_no_task(tmp_path: Path) -> None:
    result = run_cli("plan", str(ROOMS_PROBLEM), "-o", str(tmp_path / "out"))
    assert_one_line_error(result, "is a Kautham problem file", "tampconfig", "snapshot")
    assert not (tmp_path / "out").exists()


def test_search_and_problem_only_for_kautham_files(tmp_path: Path) -> None:
    result = run_cli("plan", "rooms", "-o", str(tmp_path / "out"), "--search", str(IOC))
    assert_one_line_error(result, "--search", "only for a ktmpb tampconfig")
    result = run_cli("snapshot", "bartender", "--problem", str(ROOMS_PROBLEM), "-o",
                     str(tmp_path / "s.png"))
    assert_one_line_error(result, "--problem", "ktmpb tampconfig or a Kautham problem file")
    result = run_cli("snapshot", str(ROOMS_PROBLEM), "--problem", str(ROOMS_PROBLEM))
    assert_one_line_error(result, "--problem", "itself a Kautham problem file")
    result = run_cli("run", str(WAREHOUSE / "tampconfig_warehouse_can.xml"), "--search",
                     str(tmp_path / "nowhere"), "--record", str(tmp_path / "run"))
    assert_one_line_error(result, "--search", "not a folder")
    assert not (tmp_path / "run").exists()


def test_a_tampconfig_where_a_scene_is_required() -> None:
    # plan-motion takes a scene only: the old message, now saying what to do
    result = run_cli("plan-motion", str(ROOMS / "tampconfig_ab.xml"), "--to", "home")
    assert_one_line_error(result, "must be <scene>, not <Config>", "tampbt import-kautham",
                          "plan/run/snapshot directly")
