"""``tampbt import-kautham``: a ktmpb TAMP configuration -> tampbt scene, tamp.xml, PDDL."""

from __future__ import annotations

import argparse
from pathlib import Path

from tampbt.cli.common import Progress, print_json
from tampbt.errors import UsageError

IMPORT_HELP = """\
Imports a ktmpb TAMP configuration (<Config>) and the Kautham problem it names (or
--problem) into tampbt's own files (docs/kautham.md):

  OUT/scene.xml           the scene: the robot (a mobile base, its arm and gripper, or a
                          base-only robot with an attach gripper), obstacles, objects,
                          regions sized from the configurations, the planner
  OUT/tamp.xml            the TAMP configuration: <configurations> holds the ktmpb
                          entries' controls as explicit configurations (entries given as
                          IK targets become grasps and place regions)
  OUT/domain.pddl, OUT/problem.pddl   copies of the PDDL
  OUT/models/             the models converted for pybullet (.iv, .wrl, .dae -> .obj)
  OUT/import-report.md, .json   what was mapped, what was dropped, the data defects

Referenced files are found relative to the file naming them, then in each --search
folder (directly, below the configuration's <directory>, and in its models/ folder).
Lengths in centimetres (the Table_Rooms scenes) are scaled to metres (the report says so).

example:
  tampbt import-kautham Table_Rooms_R2/tampconfig_ab.xml --search kautham -o rooms
  tampbt plan rooms/tamp.xml -o rooms/out
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``import-kautham``."""
    parser = subparsers.add_parser("import-kautham",
                                   help="import a ktmpb/Kautham problem into tampbt files",
                                   description=IMPORT_HELP,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tampconfig", metavar="TAMPCONFIG", help="ktmpb TAMP configuration")
    parser.add_argument("--problem", metavar="KAUTHAM_XML",
                        help="Kautham problem file (instead of the one TAMPCONFIG names)")
    parser.add_argument("--search", metavar="DIR", action="append", default=[],
                        help="folder where referenced files are also looked for (repeatable)")
    parser.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    parser.set_defaults(handler=import_kautham)


def import_kautham(args: argparse.Namespace) -> int:
    """Handler of ``tampbt import-kautham``."""
    from tampbt.kautham.importer import import_kautham as run_import

    progress = Progress(quiet=args.json)
    for folder in args.search:
        if not Path(folder).is_dir():
            raise UsageError(f"--search {folder}: not a folder", hint="pass an existing folder")
    if args.problem is not None and not Path(args.problem).is_file():
        raise UsageError(f"--problem {args.problem}: no such file",
                         hint="pass a Kautham problem file")
    progress(f"importing {args.tampconfig}")
    result = run_import(Path(args.tampconfig), Path(args.output),
                        problem=Path(args.problem) if args.problem else None,
                        search=[Path(s) for s in args.search])
    report = result.report
    summary = {"status": "imported", "output": str(result.out_dir), "scene": str(result.scene),
               "tamp": str(result.tamp), "metres_per_unit": report.units,
               "mapped": len(report.mapped), "dropped": len(report.dropped),
               "defects": [str(d) for d in report.defects]}
    if args.json:
        print_json(summary)
    else:
        for defect in report.defects:
            progress(f"defect of the original files: {defect}")
        progress(f"wrote {result.scene}, {result.tamp} ({len(report.mapped)} mapped, "
                 f"{len(report.dropped)} dropped: {result.out_dir / 'import-report.md'})")
    return 0


# -- the original framework's files passed to plan, run and snapshot directly -----------------

def add_direct_arguments(parser: argparse.ArgumentParser) -> None:
    """``--search`` and ``--problem``, as ``import-kautham`` takes them, for a command that
    also accepts a ktmpb tampconfig or a Kautham problem file directly."""
    parser.add_argument("--search", metavar="DIR", action="append", default=[],
                        help="with a ktmpb tampconfig or Kautham problem file: a folder where "
                        "the files it names are also looked for (repeatable)")
    parser.add_argument("--problem", metavar="KAUTHAM_XML",
                        help="with a ktmpb tampconfig: the Kautham problem file to use instead "
                        "of the one it names")


def kautham_root(path: str) -> str | None:
    """``"Config"`` (a ktmpb tampconfig) or ``"Problem"`` (a Kautham problem file) when
    ``path`` is an XML file with that root element, else None (the command's own loader
    then says what is wrong with it)."""
    from xml.etree.ElementTree import ParseError, iterparse

    file = Path(path)
    if not file.is_file():
        return None
    try:
        for _event, element in iterparse(str(file), events=("start",)):
            return element.tag if element.tag in ("Config", "Problem") else None
    except (ParseError, OSError, UnicodeDecodeError):
        return None
    return None


def _check_direct_arguments(args: argparse.Namespace, path: str, root: str | None,
                            accepted: tuple[str, ...]) -> None:
    search, problem = getattr(args, "search", []), getattr(args, "problem", None)
    if root not in accepted:
        given = [flag for flag, value in (("--search", search), ("--problem", problem)) if value]
        if given:
            kinds = ("a ktmpb tampconfig or a Kautham problem file" if "Problem" in accepted
                     else "a ktmpb tampconfig")
            raise UsageError(f"{' and '.join(given)}: only for {kinds}; {path} is not one",
                             hint=f"drop {' and '.join(given)}")
        return
    if problem is not None and root == "Problem":
        raise UsageError(f"--problem: {path} is itself a Kautham problem file",
                         hint="drop --problem, or pass the ktmpb tampconfig")
    for folder in search:
        if not Path(folder).is_dir():
            raise UsageError(f"--search {folder}: not a folder", hint="pass an existing folder")
    if problem is not None and not Path(problem).is_file():
        raise UsageError(f"--problem {problem}: no such file", hint="pass a Kautham problem file")


def import_tampconfig(path: str, args: argparse.Namespace, out_dir: Path,
                      progress: Progress) -> str:
    """``path`` itself when it is not a ktmpb tampconfig; else the ``tamp.xml`` of its
    import into ``out_dir`` (made atomically: nothing is left there when it fails).
    A Kautham problem file has no task: a one-line error says what to pass instead."""
    root = kautham_root(path)
    _check_direct_arguments(args, path, root, ("Config",))
    if root == "Problem":
        raise UsageError(f"{path} is a Kautham problem file: it has no task to plan or run",
                         hint="pass the ktmpb tampconfig that names it (tampbt snapshot "
                         "renders its scene)")
    if root is None:
        return path
    from tampbt.kautham.importer import import_kautham as run_import

    progress(f"importing the ktmpb tampconfig {path} into {out_dir}/")
    made = [p for p in (out_dir.parent, *out_dir.parent.parents) if not p.exists()]
    try:
        result = run_import(Path(path), out_dir,
                            problem=Path(args.problem) if args.problem else None,
                            search=[Path(s) for s in args.search])
    except BaseException:
        for folder in made:  # the folders made for the import, when left empty
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        raise
    for defect in result.report.defects:
        progress(f"defect of the original files: {defect}")
    progress(f"imported: {result.tamp} ({len(result.report.mapped)} mapped, "
             f"{len(result.report.dropped)} dropped: {out_dir / 'import-report.md'})")
    return str(result.tamp)


def import_scene(path: str, args: argparse.Namespace, out_dir: Path) -> str:
    """``path`` itself when it is neither a ktmpb tampconfig nor a Kautham problem file;
    else the ``scene.xml`` of its import into ``out_dir`` (a Kautham problem file: its
    scene alone, the robot at its query's init)."""
    from tampbt.kautham.importer import import_kautham as run_import
    from tampbt.kautham.importer import import_kautham_problem

    root = kautham_root(path)
    _check_direct_arguments(args, path, root, ("Config", "Problem"))
    search = [Path(s) for s in args.search]
    if root == "Problem":
        return str(import_kautham_problem(Path(path), out_dir, search=search))
    if root == "Config":
        return str(run_import(Path(path), out_dir, search=search,
                              problem=Path(args.problem) if args.problem else None).scene)
    return path
