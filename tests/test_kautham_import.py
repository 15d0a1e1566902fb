"""``tampbt import-kautham`` end to end on the published demos (../shared/fixtures/kautham;
skipped when absent): the imported files load, plan within the reference .ff length, and
a missing or truncated referenced file is one error line naming it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from conftest import (
    assert_one_line_error,
    assert_trees_load_in_btcpp,
    btcpp_harness,
    replay_motions_collision_free,
    run_cli,
)
from tampbt.errors import InputError
from tampbt.geometry.scene import read_scene
from tampbt.kautham.importer import import_kautham
from tampbt.tamp.manager import solve_tamp
from tampbt.tamp.problem import load_tamp_problem
from tampbt.tamp.solution import TampSolution
from tampbt.task import Plan

KAUTHAM = Path(__file__).resolve().parents[1].parent / "shared" / "fixtures" / "kautham"
IOC = KAUTHAM / "iocroblab-kautham"
ROOMS = (KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
         / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2")
ROOMS_IOC = IOC / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2"
WAREHOUSE = IOC / "demos" / "OMPL_geo_demos" / "Tiago_warehouse"
KITCHEN = (KAUTHAM / "andacas-task_and_motion_planning@b48ebbe1" / "ktmpb" / "ktmpb_interfaces"
           / "demos" / "OMPL_geo_demos" / "Tiago-kitchen")

pytestmark = pytest.mark.skipif(not KAUTHAM.is_dir(), reason="../shared/fixtures/kautham absent")


@pytest.fixture(scope="module")
def rooms(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rooms") / "imported"
    result = run_cli("import-kautham", str(ROOMS / "tampconfig_ab.xml"), "--search", str(IOC),
                     "-o", str(out))
    assert result.returncode == 0, result.stderr
    return out


def test_table_rooms_imported(rooms: Path) -> None:
    for name in ("scene.xml", "tamp.xml", "domain.pddl", "problem.pddl", "import-report.md",
                 "import-report.json", "models/table.urdf", "models/rooms2.urdf"):
        assert (rooms / name).is_file(), name
    scene = read_scene(rooms / "scene.xml")
    (robot,) = scene.robots
    assert robot.mobile_base is not None and robot.joints == ()
    assert robot.gripper is not None and robot.gripper.type == "attach"
    # centimetres -> metres: the table's X limits -125..125 become -1.25..1.25 m, its
    # fixed heading (X3 = 0.25 -> a quarter turn) the equal yaw limits.
    assert robot.mobile_base.x_limits == pytest.approx((-1.25, 1.25))
    assert robot.mobile_base.yaw_limits == pytest.approx((1.5707963, 1.5707963))
    # the initial controls 0.9 0.1 of table_R2.cntr -> X = 100 cm, Y = -92 cm
    assert robot.mobile_base.home[:2] == pytest.approx((1.0, -0.92))
    labels = {o.label: o for o in scene.objects}
    assert set(labels) == {"bigbox", "smallbox"}
    # <Object> 20 70 40 (cm), lowered onto the floor (top at 26 cm): Kautham has no gravity
    assert labels["bigbox"].pose.position[:2] == pytest.approx((0.2, 0.7))
    assert labels["bigbox"].pose.position[2] < 0.4
    # tamp.xml loads, and its initial state agrees with the scene (checked on loading)
    problem = load_tamp_problem(str(rooms / "tamp.xml"))
    configured = problem.config.configurations
    assert configured is not None and configured.only and len(configured.actions) == 6
    report = json.loads((rooms / "import-report.json").read_text())
    assert report["metres_per_unit"] == 0.01
    assert any("_Speed Factor" in d for d in report["dropped"])
    assert any("lowered onto it" in m for m in report["mapped"])
    assert "centimetres" in (rooms / "import-report.md").read_text()


@pytest.fixture(scope="module")
def rooms_planned(rooms: Path) -> tuple[dict, Path]:
    """Table_Rooms planned with the default planner: the --json summary and the folder."""
    out = rooms.parent / "planned"
    result = run_cli("plan", str(rooms / "tamp.xml"), "-o", str(out), "--no-pictures",
                     "--json", timeout=300)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout), out


def test_table_rooms_plans_within_the_reference(rooms_planned: tuple[dict, Path]) -> None:
    reference = Plan.parse((ROOMS / "ff-domains" / "manipulation_problem_AB.ff").read_text())
    # The reference (FF) takes smallbox first: its transport passes through bigbox (the
    # carried box hangs 31-39 cm high, bigbox stands 26-40 cm), which Kautham does not
    # check and tampbt does. ff (the default) finds the same order; the blocked move is
    # forbidden in that state only, and the next plan takes bigbox first (docs/kautham.md).
    summary, out = rooms_planned
    assert summary["length"] <= len(reference) == 8
    assert summary["plan"][:2] == ["(move rob room1 room2)", "(pick rob obja room2)"]
    assert summary["plan"].count("(move rob room2 room1)") == 2  # allowed once bigbox left
    (blocked,) = summary["backtracking"]
    assert blocked.startswith("(move rob room2 room1) infeasible")
    assert (out / "main.xml").is_file()


def test_table_rooms_motions_collision_free(rooms: Path, rooms_planned: tuple[dict, Path]
                                            ) -> None:
    # every planned motion replayed densely in the imported scene, the boxes attached and
    # released as the plan says
    solution = TampSolution.from_json((rooms_planned[1] / "solution.json").read_text())
    assert replay_motions_collision_free(rooms / "scene.xml", solution) >= 8


def test_table_rooms_runs_with_the_default_planner(rooms: Path, tmp_path: Path) -> None:
    result = run_cli("run", str(rooms / "tamp.xml"), "--record", str(tmp_path / "run"),
                     timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"]
    assert len(summary["plan"]) == 8 and summary["unplanned_contacts"] == []


@pytest.fixture(scope="module")
def kitchen_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """TIAGo kitchen imported (in process) and run in the simulation (the CLI)."""
    folder = tmp_path_factory.mktemp("kitchen")
    import_kautham(KITCHEN / "tampconfig_no_pose_right.xml", folder / "imported")
    result = run_cli("run", str(folder / "imported" / "tamp.xml"), "--record",
                     str(folder / "run"), timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    return folder


def test_tiago_kitchen_imported_and_run(kitchen_run: Path) -> None:
    scene = read_scene(kitchen_run / "imported" / "scene.xml")
    (robot,) = scene.robots
    # arm_tool_link (ktmpb's <Link> 14) points x at the fingers; tampbt approaches along z:
    # a fixed frame turned a quarter turn is added and planned
    assert robot.mobile_base is not None and robot.end_effector == "tampbt_tool"
    assert robot.joints[0] == "torso_lift_joint" and len(robot.joints) == 10
    assert robot.gripper is not None and len(robot.gripper.joints) == 2
    report = json.loads((kitchen_run / "imported" / "import-report.json").read_text())
    # the problem lists glass.urdf twice: both are Kautham's "glass"
    assert any("'glass' is in the problem twice" in d["message"] for d in report["defects"])
    assert any("torso_lift_joint 1.1 cm higher" in m for m in report["mapped"])
    summary = json.loads((kitchen_run / "run" / "summary.json").read_text())
    reference = Plan.parse((KITCHEN / "ff-domains" / "manipulation_problem_redcan.ff")
                           .read_text())
    assert summary["outcome"] == "success" and summary["goal_verified"]
    assert len(summary["plan"]) <= len(reference) == 3
    assert summary["unplanned_contacts"] == [] and summary["replans"]["motion"] == 0


def test_tiago_kitchen_trees_load_in_btcpp(kitchen_run: Path) -> None:
    assert_trees_load_in_btcpp(btcpp_harness(), kitchen_run / "run" / "bt")


def test_tiago_warehouse_imported_and_planned(tmp_path: Path) -> None:
    # IK-based entries: <Grasptransf> -> the can's grasps, <Poseregion> -> counter C's region
    result = import_kautham(WAREHOUSE / "tampconfig_warehouse_can.xml", tmp_path / "w")
    scene = read_scene(result.scene)
    (can,) = scene.objects
    assert [g.name for g in can.grasps] == ["lateralgrasp1", "lateralgrasp2", "lateralgrasp3"]
    region = next(r for r in scene.regions if r.name == "counterc")
    assert region.size[:2] == pytest.approx((0.2, 0.2))
    assert region.pose.position[:2] == pytest.approx((4.3875, 4.9225))
    report = result.report
    # ktmpb reads <Pose> 1 0 0 0 as a quaternion: the can upside down, unlike <Initial>
    assert any("180 deg from the <Initial> one" in d.message for d in report.defects)
    problem = load_tamp_problem(str(result.tamp))
    assert problem.config.configurations is not None
    assert not problem.config.configurations.only  # the pick and place are planned by IK
    solution = solve_tamp(problem)
    reference = Plan.parse((WAREHOUSE / "ff-domains" / "manipulation_problem_warehouse_can.ff")
                           .read_text())
    assert len(solution.plan) <= len(reference) == 4
    assert [s.kind for s in solution.steps] == ["move", "pick", "move", "place"]


# ------------------------------------------------------------------ errors

def _copy_demo(tmp_path: Path) -> tuple[Path, Path]:
    """The Table_Rooms demo copied, both roots, so that files can be broken."""
    config_root = tmp_path / "ktmpb"
    shutil.copytree(ROOMS, config_root, ignore=shutil.ignore_patterns("taskfile_*"))
    kautham = tmp_path / "kautham"
    shutil.copytree(ROOMS_IOC, kautham / "demos" / "OMPL_geo_demos" / "Table_Rooms_R2")
    models = kautham / "demos" / "models"
    for sub in ("robots/freeflying", "obstacles/2D-environments"):
        shutil.copytree(IOC / "demos" / "models" / sub, models / sub)
    return config_root / "tampconfig_ab.xml", kautham


def test_missing_problem_file(tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run_cli("import-kautham", str(ROOMS / "tampconfig_ab.xml"), "-o", str(out))
    assert_one_line_error(result, "tampconfig_ab.xml:6:",
                          "'OMPL_RRTconnect_table_rooms_R2_ab.xml' not found", "--search")
    assert not out.exists()


def _error(config: Path, kautham: Path, out: Path) -> str:
    with pytest.raises(InputError) as info:
        import_kautham(config, out, search=[kautham])
    assert not out.exists()
    assert not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}")]
    return str(info.value)


def test_truncated_control_file(tmp_path: Path) -> None:
    config, kautham = _copy_demo(tmp_path)
    cntr = kautham / "demos/OMPL_geo_demos/Table_Rooms_R2/controls/table_R2.cntr"
    text = cntr.read_text()
    cntr.write_text(text[: len(text) // 2])
    error = _error(config, kautham, tmp_path / "out")
    assert f"{cntr}:" in error and "malformed XML" in error


def test_missing_model(tmp_path: Path) -> None:
    config, kautham = _copy_demo(tmp_path)
    (kautham / "demos/models/robots/freeflying/table.urdf").unlink()
    error = _error(config, kautham, tmp_path / "out")
    assert "OMPL_RRTconnect_table_rooms_R2_ab.xml:3: robot model " \
        "'robots/freeflying/table.urdf' not found" in error


def test_truncated_model_and_pddl(tmp_path: Path) -> None:
    config, kautham = _copy_demo(tmp_path)
    mesh = kautham / "demos/models/obstacles/2D-environments/rooms2.urdf"
    mesh.write_text(mesh.read_text()[:200])
    assert f"{mesh}:" in _error(config, kautham, tmp_path / "out")
    shutil.copy(IOC / "demos/models/obstacles/2D-environments/rooms2.urdf", mesh)
    problem = config.parent / "ff-domains" / "manipulation_problem_AB"
    problem.write_text("")
    assert f"{problem}:1: empty PDDL problem" in _error(config, kautham, tmp_path / "out")
    problem.unlink()
    assert "tampconfig_ab.xml:5: PDDL problem 'ff-domains/manipulation_problem_AB' not " \
        "found" in _error(config, kautham, tmp_path / "out")


def test_problem_override_and_bad_search(tmp_path: Path) -> None:
    # --problem names the Kautham problem instead of the one the tampconfig names; the
    # control files are found through --search.
    out = tmp_path / "out"
    result = import_kautham(ROOMS / "tampconfig_a.xml", out,
                            problem=ROOMS_IOC / "OMPL_RRTconnect_table_rooms_R2_ab.xml",
                            search=[ROOMS_IOC])
    assert [o.label for o in read_scene(result.scene).objects] == ["bigbox"]
    result_cli = run_cli("import-kautham", str(ROOMS / "tampconfig_ab.xml"), "--search",
                         str(tmp_path / "nowhere"), "-o", str(out))
    assert_one_line_error(result_cli, "--search", "not a folder")
