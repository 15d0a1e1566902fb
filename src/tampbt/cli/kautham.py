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


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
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
