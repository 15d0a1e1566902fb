"""``tampbt import-kautham``: a ktmpb configuration and its Kautham problem -> tampbt files.

Writes into the output folder: ``scene.xml`` (docs/scene.md), ``tamp.xml`` whose
``<configurations>`` hold the ktmpb entries' controls as explicit configurations
(``base=`` for the base, ``pre=``/``configuration=``/``after=`` for the arm; entries given
by IK targets instead, ``<Grasptransf>``/``<Poseregion>``, become object grasps and place
regions for tampbt's own pick and place), ``domain.pddl`` and ``problem.pddl`` (copies),
``models/`` (the converted URDFs) and ``import-report.md``/``.json`` (what was mapped,
what was dropped, the data defects). docs/kautham.md has the whole mapping.

Nothing is written unless the whole import succeeds: the files are made in a fresh folder
beside the output and moved into place at the end.

The steps, each in a module of its own: :mod:`import_state` (the files read, the report,
the bodies placed), :mod:`robot_mapping` (the scene robot), :mod:`entries` and
:mod:`ik_entries` (the action entries), :mod:`tampconfig_scene` with :mod:`scene_checks`
(``scene.xml``), :mod:`tamp_xml` (``tamp.xml``); :mod:`problem_scene` imports a Kautham
problem file alone (:func:`import_kautham_problem`, re-exported here).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from tampbt.atomic import atomic_folder
from tampbt.errors import InputError
from tampbt.kautham.entries import configure_entries
from tampbt.kautham.import_state import Importer, Regions
from tampbt.kautham.load import load
from tampbt.kautham.problem_scene import import_kautham_problem
from tampbt.kautham.report import ImportReport
from tampbt.kautham.robot_mapping import map_robot
from tampbt.kautham.tamp_xml import write_tamp_xml
from tampbt.kautham.tampconfig import pose_defects
from tampbt.kautham.tampconfig_scene import write_tampconfig_scene

__all__ = ["ImportResult", "import_kautham", "import_kautham_problem"]


@dataclass(frozen=True)
class ImportResult:
    """What :func:`import_kautham` wrote."""

    out_dir: Path
    scene: Path
    tamp: Path
    report: ImportReport


def import_kautham(tampconfig: Path, out_dir: Path, *, problem: Path | None = None,
                   search: Sequence[Path] = (), unit: float | None = None) -> ImportResult:
    """Import ``tampconfig`` (with ``problem`` instead of the one it names) into
    ``out_dir``; see the module docstring."""
    loaded = load(Path(tampconfig), Path(problem) if problem else None, search)
    imp = Importer(loaded, search, unit)
    out_dir = Path(out_dir)
    with atomic_folder(out_dir) as work:
        try:
            result = _write(imp, work, out_dir)
        except InputError as error:
            raise staged_error(error, work, Path(tampconfig)) from None
    return ImportResult(out_dir, out_dir / "scene.xml", out_dir / "tamp.xml", result)


def staged_error(error: InputError, work: Path, source: Path) -> InputError:
    """``error`` as the user can act on it: one raised on a file the import was writing
    (in the staging folder, removed with it) is the importer's making, not the user's, so
    it names ``source`` and says which written file and line it was."""
    if error.file is None or not Path(error.file).is_relative_to(work):
        return error
    written = Path(error.file).relative_to(work)
    where = f"{written}:{error.line}" if error.line is not None else str(written)
    return InputError(f"the import would write an invalid {where} ({error.message}); nothing "
                      "was written", file=source, hint=error.hint or "please report it with "
                      "the files: the importer made this file")


def _write(imp: Importer, out: Path, final: Path) -> ImportReport:
    loaded, cfg, report = imp.loaded, imp.loaded.config, imp.report
    task, domain_path, problem_path = imp.task()
    for d in cfg.defects:
        report.defect(d)
    initial_regions = {a.args[0]: a.args[1] for a in task.init
                       if len(a.args) == 2 and task.objects.get(a.args[0]) != "robot"
                       and task.objects.get(a.args[1]) == "location"}
    for d in pose_defects(cfg, initial_regions):
        report.defect(d)
    placed = imp.bodies(out)
    robot_urdf_src = loaded.resolver.resolve(loaded.robot_body.model, loaded.problem.file,
                                             loaded.robot_body.line, "robot model", models=True)
    robot_urdf = imp.convert(robot_urdf_src, loaded.robot_body, out, static=False)

    # Every configuration the entries give, to size the base and the regions.
    initial = imp.initial_conf()
    entry_confs = {id(e): imp.entry_confs(e) for e in cfg.actions}
    robot = map_robot(imp, [initial, *(c for cs in entry_confs.values() for c in cs.values())])

    regions = Regions()
    grasp_qs = configure_entries(imp, task, robot, entry_confs, placed, regions)
    region_names = write_tampconfig_scene(imp, out, task, robot, robot_urdf, placed, regions,
                                          grasp_qs)
    write_tamp_xml(imp, out, task, placed, region_names)
    _report_unused(imp)
    report.files = {"PDDL domain": str(domain_path), "PDDL problem": str(problem_path),
                    "robot model": str(robot_urdf_src),
                    **{f"control file {p.name}": str(p) for p in loaded.control_sets}}
    report.write(out, final)
    return report


def _report_unused(imp: Importer) -> None:
    """What the tampconfig and the problem give that the import does not use."""
    cfg, problem, report = imp.loaded.config, imp.loaded.problem, imp.report
    for tag, name, line in cfg.files.others:
        report.drop(f"{cfg.file.name}:{line}: <{tag} name={name!r}> not used")
    for tag, line in cfg.unknown:
        report.drop(f"{cfg.file.name}:{line}: <{tag}> not used")
    for tag, line in problem.unknown:
        report.drop(f"{problem.file.name}:{line}: <{tag}> not used")
    for unknown in imp.loaded.robot_body.unknown:
        report.drop(f"{problem.file.name}: {unknown} of the robot not used")
    if problem.obstacle_controls:
        report.drop(f"{problem.file.name}:{problem.controls_line}: obstacle "
                    "controls not used (the tampconfig's <Initial> places the objects, the "
                    "other obstacles stand at their Home)")
