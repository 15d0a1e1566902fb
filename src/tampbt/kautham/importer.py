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
"""

from __future__ import annotations

import math
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

from tampbt.errors import InputError, read_text_file
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import BASE_DOFS, KauthamConf
from tampbt.kautham.load import Loaded, load
from tampbt.kautham.models import convert_urdf
from tampbt.kautham.problem import Body
from tampbt.kautham.report import ImportReport
from tampbt.kautham.resolve import read_xml
from tampbt.kautham.tampconfig import ActionEntry, Defect, pose_defects
from tampbt.task import load_task
from tampbt.task.problem import PlanningTask

if TYPE_CHECKING:
    from tampbt.geometry.world import CollisionWorld

# The frame added to a converted robot whose end effector does not point z at its fingers.
TOOL_LINK = "tampbt_tool"

# Kautham planner names -> OMPL geometric planners the scene takes.
PLANNERS = {"omplrrtconnect": "RRTConnect", "omplrrt": "RRT", "omplrrtstar": "RRTstar",
            "omplprm": "PRM", "omplprmstar": "PRMstar", "omplkpiece": "KPIECE1",
            "omplbkpiece": "BKPIECE1", "ompllbkpiece": "LBKPIECE1", "omplfmt": "FMT"}


def _fmt(value: float) -> str:
    text = f"{value:.9g}"
    return "0" if text == "-0" else text


def _values(values: Sequence[float]) -> str:
    return " ".join(_fmt(v) for v in values)


def _yaw(pose: Pose) -> float:
    return pose.yaw()


@dataclass
class _Placed:
    """A scene body (obstacle or object) made from a Kautham obstacle."""

    name: str
    urdf: Path
    pose: Pose
    movable: bool
    pddl: str | None
    line: int
    grasps: list[tuple[str, Pose]] = field(default_factory=list)


@dataclass
class _Configured:
    """One ``<configured>`` element."""

    action: str
    base: tuple[float, float, float] | None = None
    pre: tuple[float, ...] | None = None
    configuration: tuple[float, ...] | None = None
    after: tuple[float, ...] | None = None
    source: str = ""


@dataclass
class _Regions:
    """Points that say where a PDDL location is: base positions and object positions."""

    base: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    objects: dict[str, list[tuple[float, float, float]]] = field(default_factory=dict)
    # ktmpb's <Poseregion> (x and y ranges, the object's label): the place region itself
    pose_regions: dict[str, tuple[float, float, float, float, str]] = field(
        default_factory=dict)
    boxes: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)


@dataclass(frozen=True)
class ImportResult:
    """What :func:`import_kautham` wrote."""

    out_dir: Path
    scene: Path
    tamp: Path
    report: ImportReport


def _unit_scale(loaded: Loaded) -> float:
    """Metres per Kautham unit: the Table_Rooms scenes are in centimetres (base limits of
    hundreds of units); TIAGo's are in metres."""
    extent = max((abs(v) for lim in loaded.robot_body.limits for v in (lim.min, lim.max)),
                 default=0.0)
    return 0.01 if extent > 20.0 else 1.0


class _Importer:
    def __init__(self, loaded: Loaded, search: Sequence[Path], unit: float | None) -> None:
        self.loaded = loaded
        self.search = tuple(search)
        self.unit = unit if unit is not None else _unit_scale(loaded)
        self.report = ImportReport(loaded.config.file, loaded.problem.file)
        self.report.units = self.unit
        self.configured: list[_Configured] = []

    # -- PDDL ----------------------------------------------------------------------------
    def task(self) -> tuple[PlanningTask, Path, Path]:
        cfg, resolver = self.loaded.config, self.loaded.resolver
        domain = resolver.resolve(cfg.files.domain.name, cfg.file, cfg.files.domain.line,
                                  "PDDL domain")
        problem = resolver.resolve(cfg.files.problem.name, cfg.file, cfg.files.problem.line,
                                   "PDDL problem")
        for path, what in ((domain, "PDDL domain"), (problem, "PDDL problem")):
            if not read_text_file(path, what).strip():
                raise InputError(f"empty {what}", file=path, line=1,
                                 hint=f"the file is empty or truncated: restore the {what}")
        return load_task(domain, problem), domain, problem

    # -- bodies --------------------------------------------------------------------------
    def convert(self, model: Path, body: Body, out: Path, static: bool) -> Path:
        converted = convert_urdf(model, out / "models", scale=self.unit * body.scale,
                                 search=self.search, static=static)
        for warning in converted.warnings:
            self.report.warn(f"{model.name}: {warning}")
        self.report.models.append((str(model), str(converted.urdf.relative_to(out))))
        return converted.urdf

    def bodies(self, out: Path) -> list[_Placed]:
        loaded, cfg = self.loaded, self.loaded.config
        placed: list[_Placed] = []
        names: dict[str, int] = {}
        for body in loaded.problem.obstacles:
            path = loaded.resolver.resolve(body.model, loaded.problem.file, body.line,
                                           "obstacle model", models=True)
            root = read_xml(path, "URDF model", "robot")
            name = body.kautham_name or root.attrib.get("name", "").strip() or path.stem
            obj = next((o for o in cfg.objects if o.kthname == name), None)
            if name in names:
                self.report.defect(Defect(
                    loaded.problem.file, body.line,
                    f"obstacle {name!r} is in the problem twice (first at line {names[name]}): "
                    f"Kautham names both {name!r}; the scene calls this one "
                    f"{name}_{body.line}"))
                name = f"{name}_{body.line}"
                obj = None
            names.setdefault(name, body.line)
            if obj is not None:
                pose = obj.start.pose()
            elif body.home is not None:
                pose = body.home.pose()
            else:
                pose = Pose()
            pose = Pose.of([v * self.unit for v in pose.position], pose.quaternion)
            urdf = self.convert(path, body, out, static=obj is None)
            placed.append(_Placed(name, urdf, pose, obj is not None,
                                  obj.name.lower() if obj else None, body.line))
            for unknown in body.unknown:
                self.report.drop(f"{loaded.problem.file.name}: {unknown} of obstacle {name!r}")
        for obj in cfg.objects:
            if not any(p.name == obj.kthname for p in placed):
                raise InputError(f"<Object kthname={obj.kthname!r}>: the Kautham problem has no "
                                 f"obstacle of that name", file=cfg.file, line=obj.line,
                                 hint="obstacles: " + ", ".join(p.name for p in placed))
        return placed

    # -- configurations ------------------------------------------------------------------
    def entry_confs(self, entry: ActionEntry) -> dict[str, KauthamConf]:
        if entry.cont is None:
            return {}
        out: dict[str, KauthamConf] = {}
        what = f"<{entry.kind}> {' '.join(entry.key()[1])}"
        for name, values in (("region", entry.region_controls), ("init", entry.init_controls),
                             ("goal", entry.goal_controls)):
            if values is not None:
                out[name] = self.loaded.conf(entry.cont, values, entry.line, f"{what} {name}")
        for i, grasp in enumerate(entry.grasps):
            out[f"grasp{i}"] = self.loaded.conf(entry.cont, grasp.values, grasp.line,
                                                f"{what} grasp {grasp.name!r}")
        return out

    def initial_conf(self) -> KauthamConf:
        cfg = self.loaded.config
        if not cfg.robots:
            raise InputError("<Initial> has no <Robot> (its control file and controls)",
                             file=cfg.file, line=1)
        robot = cfg.robots[0]
        return self.loaded.conf(robot.control_file, robot.controls, robot.line,
                                "the initial robot controls")

    def base_of(self, conf: KauthamConf) -> tuple[float, float, float]:
        p = conf.base.position
        return (p[0] * self.unit, p[1] * self.unit, _yaw(conf.base))


def _box(points: Sequence[Sequence[float]], margin: float, dims: int) -> tuple[
        list[float], list[float]]:
    lows = [min(p[i] for p in points) - margin for i in range(dims)]
    highs = [max(p[i] for p in points) + margin for i in range(dims)]
    centre = [(a + b) / 2 for a, b in zip(lows, highs, strict=True)]
    size = [b - a for a, b in zip(lows, highs, strict=True)]
    return centre, size



@contextmanager
def _atomic_folder(out_dir: Path) -> Iterator[Path]:
    """A fresh folder beside ``out_dir`` to write into: when the block ends it replaces
    ``out_dir`` at once; on an error it is removed, so nothing half-written is left."""
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        yield work
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    if out_dir.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
        out_dir.rename(old / "previous")
        shutil.rmtree(old, ignore_errors=True)
    work.rename(out_dir)

def import_kautham(tampconfig: Path, out_dir: Path, *, problem: Path | None = None,
                   search: Sequence[Path] = (), unit: float | None = None) -> ImportResult:
    """Import ``tampconfig`` (with ``problem`` instead of the one it names) into
    ``out_dir``; see the module docstring."""
    loaded = load(Path(tampconfig), Path(problem) if problem else None, search)
    imp = _Importer(loaded, search, unit)
    out_dir = Path(out_dir)
    with _atomic_folder(out_dir) as work:
        result = _write(imp, work, out_dir)
    return ImportResult(out_dir, out_dir / "scene.xml", out_dir / "tamp.xml", result)


def _write(imp: _Importer, out: Path, final: Path) -> ImportReport:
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
    robot, unit = loaded.robot, imp.unit

    # Every configuration the entries give, to size the base and the regions.
    confs: list[KauthamConf] = [imp.initial_conf()]
    entry_confs = {id(e): imp.entry_confs(e) for e in cfg.actions}
    for c in entry_confs.values():
        confs += list(c.values())

    # The base: planar (x, y, yaw) at a fixed height, else not importable.
    heights = {round(c.base.position[2], 9) for c in confs}
    tilted = [c for c in confs if abs(c.base.quaternion[0]) > 1e-6
              or abs(c.base.quaternion[1]) > 1e-6]
    if len(heights) != 1 or tilted:
        raise InputError("the robot's base leaves the plane (its Z or X1, X2 vary): tampbt's "
                         "mobile base is planar (x, y, yaw)", file=cfg.file, line=1)
    z = next(iter(heights)) * unit
    frame = loaded.robot_body.base_frame()
    corners = [frame.pose([a, b, 0.5, 0.0, 0.0, 0.0]).position for a in (0.0, 1.0)
               for b in (0.0, 1.0)]
    xs = sorted(p[0] * unit for p in corners)
    ys = sorted(p[1] * unit for p in corners)
    yaws = {round(_yaw(c.base), 9) for c in confs}
    yaw_limits = (next(iter(yaws)),) * 2 if len(yaws) == 1 else (-math.pi, math.pi)
    home = imp.base_of(confs[0])

    # Joints: every movable DOF; a control driving several DOFs together is the gripper.
    gripper_links: list[str] = []
    for cs in loaded.control_sets.values():
        for control in cs.controls:
            links = [d.dof for d in control.dofs if d.dof not in BASE_DOFS]
            if len(links) > 1:
                gripper_links += [x for x in links if x not in gripper_links]
    arm = [j for j in robot.joints if j.movable and j.link not in gripper_links]
    grip = [j for j in robot.joints if j.movable and j.link in gripper_links]
    arm_index = [robot.joints.index(j) for j in arm]

    def arm_values(conf: KauthamConf) -> tuple[float, ...]:
        return tuple(conf.joints[i] * (unit if robot.joints[i].kind == "prismatic" else 1.0)
                     for i in arm_index)

    base_only = not arm
    link_indices = {e.link for e in cfg.actions if e.link is not None}
    link_index = min(link_indices) if link_indices else 0
    end_effector = robot.base_link if link_index == 0 else robot.joints[link_index - 1].link
    if len(link_indices) > 1:
        report.drop(f"<Link> differs between entries ({sorted(link_indices)}): link {link_index} "
                    f"({end_effector}) is the end effector")

    # Configured ground actions, and the points that say where each region is.
    regions = _Regions()
    init_atoms = {(a.predicate, a.args) for a in task.init}
    robot_pddl = cfg.robots[0].name.lower()
    for at in (a for a in task.init if a.predicate == "at" and a.args[:1] == (robot_pddl,)):
        regions.base.setdefault(at.args[1], []).append(home[:2])
    grasp_qs: list[tuple[ActionEntry, _Configured, tuple[float, ...]]] = []
    for entry in cfg.actions:
        c = entry_confs[id(entry)]
        if entry.kind == "Move":
            init, goal = c.get("init"), c.get("goal")
            if goal is None or init is None:
                report.drop(f"{cfg.file.name}:{entry.line}: <Move> without InitControls and "
                            "GoalControls: not configured")
                continue
            src, dst = entry.role("region_from"), entry.role("region_to")
            regions.base.setdefault(src, []).append(imp.base_of(init)[:2])
            regions.base.setdefault(dst, []).append(imp.base_of(goal)[:2])
            for action, conf in ((f"(move {robot_pddl} {src} {dst})", goal),
                                 (f"(move {robot_pddl} {dst} {src})", init)):
                imp.configured.append(_Configured(action, base=imp.base_of(conf),
                                                  source=f"line {entry.line}"))
            continue
        region, obj_name = entry.role("region"), entry.role("object")
        action = f"({entry.kind.lower()} {robot_pddl} {obj_name} {region})"
        grasp = c.get("grasp0")
        if len(entry.grasps) > 1:
            report.drop(f"{cfg.file.name}:{entry.grasps[1].line}: {action}: grasps after the "
                        f"first ({', '.join(g.name for g in entry.grasps[1:])}) are not tried "
                        "(one configuration per configured action)")
        if grasp is None:
            _ik_entry(imp, entry, action, placed, regions)
            continue
        for tag, value in (("Pose", entry.pose), ("Grasptransf", entry.grasp_transforms),
                           ("Poseregion", entry.pose_region)):
            if value:
                report.drop(f"{cfg.file.name}:{entry.line}: {action}: <{tag}> not used "
                            "(its <Graspcontrols> are)")
        base = imp.base_of(grasp)
        regions.base.setdefault(region, []).append(base[:2])
        reg = c.get("region")
        if base_only:
            configured = _Configured(action, base=base, source=f"line {entry.line}")
        else:
            configured = _Configured(
                action, base=base, pre=arm_values(reg) if reg else None,
                configuration=arm_values(grasp), after=arm_values(reg) if reg else None,
                source=f"line {entry.line}")
        imp.configured.append(configured)
        arm_q = arm_values(grasp) if not base_only else ()
        grasp_qs.append((entry, configured, (*base, *arm_q)))
    # -- scene.xml ------------------------------------------------------------------------
    planner = loaded.problem.planner
    lines = ['<?xml version="1.0"?>',
             f"<!-- Imported by tampbt import-kautham from {cfg.file.name} and "
             f"{loaded.problem.file.name}; lengths x {_fmt(unit)} (metres). -->",
             f"<scene name={quoteattr(cfg.file.stem)}>"]
    robot_name = loaded.robot_name
    tcp = _approach_tcp(robot_urdf, end_effector, [j.link for j in grip]) if grip else None
    if tcp is not None:
        # tampbt approaches along the end effector's z axis: a fixed frame turned so that
        # its z points to the fingers is added to the converted URDF, and planned instead
        text = robot_urdf.read_text(encoding="utf-8")
        tool = (f'  <link name="{TOOL_LINK}"><inertial><mass value="0.001"/>'
                 '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>'
                 f'</inertial></link>\n  <joint name="{TOOL_LINK}_joint" type="fixed">'
                 f'<parent link={quoteattr(end_effector)}/><child link="{TOOL_LINK}"/>'
                 f'<origin xyz="0 0 0" rpy="{_values(_rpy(tcp))}"/></joint>\n')
        end = text.rindex("</robot>")
        robot_urdf.write_text(text[:end] + tool + text[end:], encoding="utf-8")
        report.map(f"end effector {TOOL_LINK!r}: {end_effector} turned so that its z axis "
                   "points to the fingers (tampbt approaches along z; the grasps turned alike)")
        for p in placed:
            p.grasps = [(name, g @ tcp) for name, g in p.grasps]
        end_effector = TOOL_LINK
    lines.append(f"  <robot name={quoteattr(robot_name)} "
                 f"urdf={quoteattr(str(robot_urdf.relative_to(out)))} xyz=\"0 0 {_fmt(z)}\" "
                 f"end_effector={quoteattr(end_effector)}>")
    if arm:
        lines.append(f"    <joints names={quoteattr(' '.join(j.joint for j in arm))}/>")
        lines.append(f"    <home values=\"{_values(arm_values(confs[0]))}\"/>")
    lines.append(f"    <mobile_base x=\"{_fmt(xs[0])} {_fmt(xs[-1])}\" "
                 f"y=\"{_fmt(ys[0])} {_fmt(ys[-1])}\" "
                 f"yaw=\"{_fmt(yaw_limits[0])} {_fmt(yaw_limits[1])}\" "
                 f"home=\"{_values(home)}\"/>")
    if base_only:
        lines.append('    <gripper type="attach" reach="{reach}" lift="0.01"/>')
    else:
        # open = the joints' upper limit: a configured half-open gripper (the warehouse's
        # controls at 0.5) does not fit round the can
        open_values = [j.upper * (unit if j.kind == "prismatic" else 1.0) for j in grip]
        if grip:
            lines.append(f"    <gripper joints={quoteattr(' '.join(j.joint for j in grip))} "
                         f"open=\"{_values(open_values)}\" "
                         f"closed=\"{_values([j.lower * unit for j in grip])}\"/>")
    lines.append("  </robot>")
    lines.append("{bodies}")
    if planner is not None:
        ompl_name = PLANNERS.get(planner.name.lower())
        attrs: dict[str, str] = {}
        params: list[tuple[str, str]] = []
        for par in planner.parameters:
            key = par.name.strip().lower()
            if key == "_max planning time":
                attrs["time_limit"] = _fmt(min(3600.0, float(par.value)))
            elif key == "range":
                # Kautham plans over its normalised controls ([0, 1] each): its Range is not
                # a length nor an angle. OMPL's default range is kept.
                report.drop(f"planner parameter {par.name!r} = {par.value} "
                            f"({loaded.problem.file.name}:{par.line}): a step in Kautham's "
                            "normalised control space, no counterpart (OMPL's default range)")
                continue
            elif key == "_simplify solution":
                attrs["simplify"] = "false" if float(par.value) == 0 else "true"
            else:
                report.drop(f"planner parameter {par.name!r} = {par.value} "
                            f"({loaded.problem.file.name}:{par.line}): no counterpart")
                continue
            report.map(f"planner parameter {par.name!r} = {par.value}")
        if ompl_name is None:
            report.drop(f"planner {planner.name!r}: no counterpart, RRTConnect used")
            ompl_name = "RRTConnect"
        else:
            report.map(f"planner {planner.name} -> {ompl_name}")
        if base_only:
            # Kautham's demos have walls a few cm thick and doors a few cm wider than the
            # robot: edges are checked every 5 mm (tampbt's default 2 cm skips corners).
            attrs["resolution"] = "0.005"
            report.map("edge-checking resolution 5 mm (thin walls, narrow doors)")
        attrs_text = "".join(f" {k}=\"{v}\"" for k, v in attrs.items())
        if params:
            lines.append(f"  <planner name=\"{ompl_name}\"{attrs_text}>")
            lines += [f"    <param name=\"{k}\" value=\"{v}\"/>" for k, v in params]
            lines.append("  </planner>")
        else:
            lines.append(f"  <planner name=\"{ompl_name}\"{attrs_text}/>")
    tail = ['  <collision self_samples="0"/>', "{camera}", "</scene>"]

    def write_scene(region_lines: list[str], reach: float) -> None:
        bodies = []
        for p in placed:
            tag, key = ("object", "label") if p.movable else ("obstacle", "name")
            head = (f"  <{tag} {key}={quoteattr(p.name)} "
                    f"urdf={quoteattr(str(p.urdf.relative_to(out)))} "
                    f"xyz=\"{_values(p.pose.position)}\" "
                    f"quat=\"{_values(p.pose.quaternion)}\""
                    + (' mass="0.1"' if p.movable else ""))
            if not p.grasps:
                bodies.append(head + "/>")
                continue
            bodies.append(head + ">")
            bodies += [f"    <grasp name={quoteattr(name)} xyz=\"{_values(g.position)}\" "
                       f"quat=\"{_values(g.quaternion)}\"/>" for name, g in p.grasps]
            bodies.append(f"  </{tag}>")
        text = "\n".join([*lines, *region_lines, *tail]) + "\n"
        text = text.replace("{bodies}", "\n".join(bodies)).replace("{reach}", _fmt(reach))
        text = text.replace("{camera}", _camera(regions, placed))
        (out / "scene.xml").write_text(text, encoding="utf-8")

    # Objects Kautham leaves in the air (it has no gravity) are put on their support,
    # then the geometry the regions and the reach need: where each object is held, put.
    write_scene([], 1.0)
    lowered = _settle(imp, out, placed)
    for p in placed:
        if p.pddl is None:
            continue
        for (_pred, args) in init_atoms:
            if len(args) == 2 and args[0] == p.pddl and task.objects.get(args[1]) == "location":
                regions.objects.setdefault(args[1], []).append(p.pose.position)

    write_scene([], 1.0)
    reach = _measure(imp, out, grasp_qs, regions, base_only, lowered)
    region_lines: list[str] = []
    region_names: dict[str, tuple[str, str | None]] = {}
    for location in sorted(task.objects_of_type("location")):
        obj_points = regions.objects.get(location, [])
        base_points = regions.base.get(location, [])
        scene_region = base_region = None
        if location in regions.boxes:
            centre, size = regions.boxes[location]
            scene_region = location
            region_lines.append(f"  <region name={quoteattr(location)} "
                                f"xyz=\"{_values(centre)}\" size=\"{_values(size)}\"/>")
        elif obj_points:
            centre, size = _box(obj_points, 0.1, 3)
            scene_region = location
            region_lines.append(f"  <region name={quoteattr(location)} xyz=\"{_values(centre)}\" "
                         f"size=\"{_values(size)}\"/>")
        if base_points:
            centre, size = _box(base_points, 0.1, 2)
            base_region = f"at_{location}"
            region_lines.append(f"  <region name={quoteattr(base_region)} "
                         f"xyz=\"{_values([*centre, 0.0])}\" size=\"{_values([*size, 0.0])}\"/>")
            if scene_region is None:
                scene_region = base_region
        if scene_region is None:
            report.drop(f"location {location!r}: no configuration says where it is; no region")
            continue
        region_names[location] = (scene_region, base_region)
        report.map(f"location {location}: region {scene_region!r} from {len(obj_points)} "
                   f"object position(s), base region {base_region!r} from {len(base_points)} "
                   "base position(s)")
    write_scene(region_lines, reach)

    # -- tamp.xml and the PDDL --------------------------------------------------------------
    (out / "domain.pddl").write_text(task.domain_text, encoding="utf-8")
    (out / "problem.pddl").write_text(task.problem_text, encoding="utf-8")
    t = ['<?xml version="1.0"?>',
         f"<!-- Imported by tampbt import-kautham from {cfg.file.name}: the ktmpb entries' "
         "controls as explicit configurations (docs/kautham.md). -->",
         f"<tamp name={quoteattr(cfg.file.stem)} seed=\"0\" max_task_replans=\"3\">",
         '  <files domain="domain.pddl" problem="problem.pddl" scene="scene.xml"/>',
         "  <objects>",
         f"    <robot pddl={quoteattr(robot_pddl)} scene={quoteattr(robot_name)}/>"]
    for p in placed:
        if p.pddl is not None:
            t.append(f"    <object pddl={quoteattr(p.pddl)} scene={quoteattr(p.name)}/>")
    for location, (scene_region, base_region) in region_names.items():
        base_attr = f" base={quoteattr(base_region)}" if base_region else ""
        t.append(f"    <region pddl={quoteattr(location)} scene={quoteattr(scene_region)}"
                 f"{base_attr}/>")
    t += ["  </objects>", "  <predicates>"]
    for predicate, test in _predicate_tests(task).items():
        if test is None:
            report.drop(f"predicate {predicate!r}: no geometric test (bookkeeping)")
            continue
        t.append(f"    <predicate name={quoteattr(predicate)} test=\"{test}\"/>")
        report.map(f"predicate {predicate!r} -> {test}")
    t += ["  </predicates>", "  <actions>"]
    for name in task.action_names:
        roles = _roles(name, task.action_parameters(name))
        if roles is None:
            report.drop(f"action {name!r}: not a pick, place or move")
            continue
        kind, mapping = roles
        attrs_text = " ".join(f"{role}=\"{var}\"" for role, var in mapping)
        t.append(f"    <{kind} name={quoteattr(name)} {attrs_text}/>")
    ik_entries = [e for e in cfg.actions if e.kind != "Move" and not e.grasps]
    only = "false" if ik_entries else "true"
    if ik_entries:
        report.drop(f"<configurations only=\"true\">: {len(ik_entries)} Pick/Place entr"
                    f"{'y is' if len(ik_entries) == 1 else 'ies are'} planned by IK, so task "
                    "planning may use every grounding (only=\"false\")")
    t += ["  </actions>", f'  <configurations only="{only}">']
    seen: set[str] = set()
    for item in imp.configured:
        if item.action in seen:
            continue
        seen.add(item.action)
        parts = [f"action={quoteattr(item.action)}"]
        if item.base is not None:
            parts.append(f"base=\"{_values(item.base)}\"")
        for key, values in (("pre", item.pre), ("configuration", item.configuration),
                            ("after", item.after)):
            if values is not None:
                parts.append(f"{key}=\"{_values(values)}\"")
        t.append(f"    <!-- {cfg.file.name} {item.source} -->")
        t.append(f"    <configured {' '.join(parts)}/>")
        report.map(f"{item.action}: configured from {cfg.file.name} {item.source}")
    t += ["  </configurations>", "</tamp>"]
    (out / "tamp.xml").write_text("\n".join(t) + "\n", encoding="utf-8")

    for tag, name, line in cfg.files.others:
        report.drop(f"{cfg.file.name}:{line}: <{tag} name={name!r}> not used")
    for tag, line in cfg.unknown:
        report.drop(f"{cfg.file.name}:{line}: <{tag}> not used")
    for tag, line in loaded.problem.unknown:
        report.drop(f"{loaded.problem.file.name}:{line}: <{tag}> not used")
    for unknown in loaded.robot_body.unknown:
        report.drop(f"{loaded.problem.file.name}: {unknown} of the robot not used")
    if loaded.problem.obstacle_controls:
        report.drop(f"{loaded.problem.file.name}:{loaded.problem.controls_line}: obstacle "
                    "controls not used (the tampconfig's <Initial> places the objects, the "
                    "other obstacles stand at their Home)")
    report.files = {"PDDL domain": str(domain_path), "PDDL problem": str(problem_path),
                    "robot model": str(robot_urdf_src),
                    **{f"control file {p.name}": str(p) for p in loaded.control_sets}}
    report.write(out, final)
    return report


def _predicate_tests(task: PlanningTask) -> dict[str, str | None]:
    """Each PDDL predicate's geometric test, from the types its initial facts (or its name)
    give; None = bookkeeping."""
    out: dict[str, str | None] = {}
    by_types = {("robot", "location"): "robot-at-region",
                ("obstacle", "location"): "object-in-region",
                ("robot", "obstacle"): "holding", ("robot",): "hand-empty"}
    by_name = {"at": "robot-at-region", "in": "object-in-region", "holding": "holding"}
    for predicate, arg_types in task.predicates.items():
        facts = [a for a in task.init if a.predicate == predicate]
        types = tuple(task.objects.get(x, "?") for x in facts[0].args) if facts else None
        test = by_types.get(types) if types else None
        if test is None and predicate in by_name and len(arg_types) == 2:
            test = by_name[predicate]
        out[predicate] = test
    return out


def _roles(name: str, params: Sequence[tuple[str, str]]) -> tuple[
        str, list[tuple[str, str]]] | None:
    """The action kind and its roles from the schema's parameter types."""
    kind = name.lower()
    if kind not in ("pick", "place", "move"):
        return None
    mapping: list[tuple[str, str]] = []
    locations = [v for v, t in params if t == "location"]
    for var, type_name in params:
        if type_name == "robot":
            mapping.append(("robot", var))
        elif type_name == "obstacle" and kind != "move":
            mapping.append(("object", var))
        elif type_name == "location":
            if kind == "move":
                mapping.append(("from" if var == locations[0] else "to", var))
            else:
                mapping.append(("region", var))
    return kind, mapping


# A pick whose hand (or base-only robot) is farther than this from the object at the
# grasp configuration does not meet it: a defect of the original configuration.
MEET_M = 0.3


def _measure(imp: _Importer, out: Path,
             grasp_qs: Sequence[tuple[ActionEntry, _Configured, tuple[float, ...]]],
             regions: _Regions, base_only: bool, lowered: dict[str, float]) -> float:
    """Load the scene written so far and, at each configured grasp: report collisions (other
    than with the object taken) and a grasp that does not meet its object; find where each
    object is held (the hand in its frame) and so where each place puts it. A place of an
    object lowered onto its support (``lowered``: label -> metres) raises the hand by as
    much with a prismatic joint that lifts it straight up (TIAGo's torso), so that the
    object is released where ktmpb releases it. Returns the attach gripper's reach: the
    largest gap at a grasp that meets its object, plus 2 cm."""
    from tampbt.geometry.scene import read_scene
    from tampbt.geometry.world import CollisionWorld

    cfg, report = imp.loaded.config, imp.report
    scene = read_scene(out / "scene.xml")
    gaps: list[float] = []
    held: dict[str, Pose] = {}
    with CollisionWorld(scene) as world:
        for entry, configured, q in grasp_qs:
            obj = cfg.object_named(entry.role("object"))
            if obj is None or len(q) != world.dof:
                continue
            label = obj.kthname
            if entry.kind != "Pick":
                continue
            world.set_configuration(q)
            _report_collisions(imp, world, q, label, configured, entry)
            gap = world.object_distance(label, limit=2.0)
            if gap > MEET_M:
                report.defect(Defect(cfg.file, entry.grasps[0].line if entry.grasps else
                                     entry.line,
                                     f"{configured.action}: the grasp does not meet {label}: "
                                     f"the robot is {gap:.3f} m from it at the grasp "
                                     "configuration"))
                continue
            gaps.append(gap)
            held.setdefault(entry.role("object"),
                            world.object_pose(label).inverse() @ world.end_effector_pose())
        for entry, configured, q in grasp_qs:
            obj = cfg.object_named(entry.role("object"))
            grasp = held.get(entry.role("object"))
            if entry.kind != "Place" or grasp is None or obj is None or len(q) != world.dof:
                continue
            drop = lowered.get(obj.kthname, 0.0)
            if drop > 0.0 and not base_only:
                q = _raise_hand(imp, world, q, drop, configured)
            world.set_configuration(q)
            world.set_object_pose(obj.kthname, world.end_effector_pose(q) @ grasp.inverse())
            _report_collisions(imp, world, q, obj.kthname, configured, entry)
            put = world.end_effector_pose(q) @ grasp.inverse()
            regions.objects.setdefault(entry.role("region"), []).append(put.position)
        _pose_region_boxes(world, regions)
    if base_only and gaps:
        reach = min(1.0, max(gaps) + 0.02)
        report.map(f"attach gripper reach {reach:.3f} m: the largest gap between the robot and "
                   f"an object at a configured grasp is {max(gaps):.3f} m")
        return reach
    return 0.05


def _report_collisions(imp: _Importer, world: CollisionWorld, q: Sequence[float], label: str,
                       configured: _Configured, entry: ActionEntry) -> None:
    hits = [c for c in world.collisions(q) if label not in (c.body_a, c.body_b)]
    if hits:
        more = f" and {len(hits) - 1} more" if len(hits) > 1 else ""
        imp.report.warn(f"{configured.action} (tampconfig line {entry.line}): the configured "
                        f"configuration is in collision: {hits[0]}{more}")


def _raise_hand(imp: _Importer, world: CollisionWorld, q: Sequence[float], drop: float,
                configured: _Configured) -> tuple[float, ...]:
    """``q`` with the hand ``drop`` metres higher by a prismatic joint that moves it straight
    up, written into ``configured.configuration``; ``q`` unchanged (and said) without one."""
    nb = 3
    base = world.end_effector_pose(q).position
    for i in range(nb, world.dof):
        trial = list(q)
        trial[i] += drop
        moved = world.end_effector_pose(trial).position
        shift = [m - b for m, b in zip(moved, base, strict=True)]
        if abs(shift[2] - drop) < 1e-4 and abs(shift[0]) + abs(shift[1]) < 1e-4 \
                and world.within_limits(trial):
            assert configured.configuration is not None
            values = list(configured.configuration)
            values[i - nb] += drop
            configured.configuration = tuple(values)
            imp.report.map(f"{configured.action}: {world.names[i]} {drop * 100:.1f} cm higher "
                           "than configured: the object rests that much lower than in the "
                           "Kautham scene, and is released where ktmpb releases it")
            return tuple(trial)
    imp.report.warn(f"{configured.action}: the object rests {drop * 100:.1f} cm lower than in "
                    "the Kautham scene and no joint lifts the hand straight up: it is released "
                    "that much lower")
    return tuple(q)


def _settle(imp: _Importer, out: Path, placed: list[_Placed]) -> dict[str, float]:
    """Lower each object that floats above what is under it onto it (Kautham has no
    gravity; the simulation has), and say so in the report. Returns label -> metres."""
    from tampbt.geometry.bullet import pybullet
    from tampbt.geometry.scene import read_scene
    from tampbt.geometry.world import CollisionWorld

    p = pybullet()
    lowered: dict[str, float] = {}
    with CollisionWorld(read_scene(out / "scene.xml")) as world:
        ids = {name: body for body, name in world.body_names().items()}
        skip = {world.robot_id, *([world.platform] if world.platform is not None else [])}
        for item in placed:
            body = ids.get(item.name)
            if not item.movable or body is None:
                continue
            low, high = p.getAABB(body, physicsClientId=world.client)
            starts, ends = [], []
            for fx, fy in ((0.5, 0.5), (0.25, 0.25), (0.25, 0.75), (0.75, 0.25), (0.75, 0.75)):
                x = low[0] + fx * (high[0] - low[0])
                y = low[1] + fy * (high[1] - low[1])
                starts.append((x, y, low[2] - 1e-4))
                ends.append((x, y, low[2] - 5.0))
            hits = [h for h in p.rayTestBatch(starts, ends, physicsClientId=world.client)
                    if h[0] >= 0 and h[0] != body and h[0] not in skip]
            if not hits:
                imp.report.warn(f"object {item.name!r} has nothing under it")
                continue
            gap = low[2] - max(h[3][2] for h in hits)
            if gap > 0.002:
                x, y, z = item.pose.position
                item.pose = Pose.of((x, y, z - gap), item.pose.quaternion)
                imp.report.map(f"object {item.name!r}: {gap * 100:.1f} cm above its support in "
                               f"the Kautham scene (no gravity there); lowered onto it")
                lowered[item.name] = gap
    return lowered


def _ik_entry(imp: _Importer, entry: ActionEntry, action: str, placed: list[_Placed],
              regions: _Regions) -> None:
    """A Pick or Place without <Graspcontrols>: ktmpb computes its configuration by IK, and
    so does tampbt's pick or place kind. A Pick's <Grasptransf> become the object's grasps
    (the hand in the object frame, tried in order); a Place's <Poseregion> is its region."""
    cfg, report, unit = imp.loaded.config, imp.report, imp.unit
    obj = cfg.object_named(entry.role("object"))
    body = next((p for p in placed if obj is not None and p.name == obj.kthname), None)
    where = f"{cfg.file.name}:{entry.line}"
    if obj is None or body is None:
        report.drop(f"{where}: {action}: its object is not in <Initial>: not mapped")
        return
    if entry.kind == "Pick":
        if not entry.grasp_transforms:
            report.drop(f"{where}: {action} has neither <Graspcontrols> nor <Grasptransf>")
            return
        for g in entry.grasp_transforms:
            v = g.values
            name = g.name or f"grasp{len(body.grasps) + 1}"
            if name not in [n for n, _ in body.grasps]:
                body.grasps.append((name, Pose.of([x * unit for x in v[:3]], v[3:7])))
                report.map(f"{cfg.file.name}:{g.line}: <Grasptransf grasp={name!r}> -> grasp "
                           f"{name!r} of {body.name!r} (planned by IK)")
        if entry.pose is not None:
            pose = Pose.of(entry.pose[:3], entry.pose[3:7])
            angle = pose.angle_distance(obj.start.pose())
            if angle > 1e-3:
                report.defect(Defect(cfg.file, entry.line, f"{action}: <Pose> orientation "
                                     f"{' '.join(f'{x:g}' for x in entry.pose[3:7])} (qx qy qz "
                                     f"qw, as ktmpb reads it) is {math.degrees(angle):.0f} deg "
                                     f"from the <Initial> one (line {obj.line}, axis-angle); "
                                     "the grasps are taken in the <Initial> object frame"))
        return
    if entry.pose_region is not None and len(entry.pose_region) >= 5:
        x0, x1, y0, y1 = (v * unit for v in entry.pose_region[:4])
        regions.pose_regions[entry.role("region")] = (min(x0, x1), max(x0, x1), min(y0, y1),
                                                      max(y0, y1), body.name)
        report.map(f"{where}: {action}: <Poseregion> -> the region {entry.role('region')!r} "
                   "(its spots planned by IK; its orientation is not used)")
    elif entry.pose is not None:
        x, y = entry.pose[0] * unit, entry.pose[1] * unit
        regions.pose_regions[entry.role("region")] = (x - 0.02, x + 0.02, y - 0.02, y + 0.02,
                                                      body.name)
        report.map(f"{where}: {action}: <Pose> -> a 4 cm region {entry.role('region')!r} "
                   "around it (planned by IK)")
    else:
        report.drop(f"{where}: {action} has neither <Graspcontrols> nor <Pose>/<Poseregion>")


def _pose_region_boxes(world: CollisionWorld, regions: _Regions) -> None:
    """Each <Poseregion> as a region box at the height the object's origin has when it
    stands on what is under the region's centre."""
    from tampbt.geometry.bullet import pybullet

    p = pybullet()
    ids = {name: body for body, name in world.body_names().items()}
    for location, (x0, x1, y0, y1, label) in regions.pose_regions.items():
        body = ids.get(label)
        if body is None:
            continue
        low, _high = p.getAABB(body, physicsClientId=world.client)
        above = world.object_pose(label).position[2] - low[2]
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        hits = [h for h in p.rayTestBatch([(cx, cy, 10.0)], [(cx, cy, -10.0)],
                                          physicsClientId=world.client)
                if h[0] >= 0 and h[0] not in (body, world.robot_id)]
        support = max((h[3][2] for h in hits), default=0.0)
        # tampbt's place puts a URDF object's origin on the region's bottom face
        regions.boxes[location] = ([cx, cy, support + above + 0.02],
                                   [max(x1 - x0, 0.04), max(y1 - y0, 0.04), 0.04])


def _approach_tcp(urdf: Path, end_effector: str, fingers: Sequence[str]) -> Pose | None:
    """A rotation of the end-effector frame whose z axis points towards the fingers, when
    its own z axis does not (TIAGo's arm_tool_link points x at them); None if it does."""
    from tampbt.geometry.bullet import connect, pybullet, quiet_fds

    p = pybullet()
    client = connect()
    try:
        with quiet_fds():  # pybullet prints its warnings (links without inertia) on stdout
            body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        links = {p.getJointInfo(body, i, physicsClientId=client)[12].decode(): i
                 for i in range(p.getNumJoints(body, physicsClientId=client))}

        def frame(name: str) -> Pose:
            if name not in links:
                return Pose.of(*p.getBasePositionAndOrientation(body, physicsClientId=client))
            state = p.getLinkState(body, links[name], computeForwardKinematics=True,
                                   physicsClientId=client)
            return Pose(state[4], state[5])

        def centre(name: str) -> tuple[float, float, float]:
            # the finger's geometry, not its frame (at the finger joint, behind the tool)
            low, high = p.getAABB(body, links[name], physicsClientId=client)
            return ((low[0] + high[0]) / 2, (low[1] + high[1]) / 2, (low[2] + high[2]) / 2)

        ee = frame(end_effector)
        points = [ee.inverse().transform_point(centre(f)) for f in fingers if f in links]
    finally:
        p.disconnect(physicsClientId=client)
    if not points:
        return None
    d = [sum(pt[i] for pt in points) / len(points) for i in range(3)]
    axis = max(range(3), key=lambda i: abs(d[i]))
    if axis == 2 and d[2] > 0:
        return None
    half = math.sqrt(0.5)
    turns = {0: (0.0, half, 0.0, half) if d[0] > 0 else (0.0, -half, 0.0, half),
             1: (-half, 0.0, 0.0, half) if d[1] > 0 else (half, 0.0, 0.0, half),
             2: (1.0, 0.0, 0.0, 0.0)}
    return Pose.of((0.0, 0.0, 0.0), turns[axis])


def _rpy(pose: Pose) -> tuple[float, float, float]:
    """Roll, pitch, yaw (URDF's fixed x, y, z axes) of ``pose``'s rotation."""
    m = pose.matrix()
    pitch = math.asin(max(-1.0, min(1.0, -m[2, 0])))
    return (math.atan2(m[2, 1], m[2, 2]), pitch, math.atan2(m[1, 0], m[0, 0]))


def _camera(regions: _Regions, placed: Sequence[_Placed]) -> str:
    """A view from above onto where the task happens (the configured base positions and
    the objects): the demos' rooms have walls all round, and their limits are far wider."""
    points = [(x, y) for ps in regions.base.values() for x, y in ps]
    points += [(p.pose.position[0], p.pose.position[1]) for p in placed if p.movable]
    if not points:
        return ""
    xs = [x for x, _ in points]
    ys = [y for _, y in points]
    span = max(max(xs) - min(xs), max(ys) - min(ys)) + 1.0
    return (f'  <camera yaw="0" pitch="-70" distance="{_fmt(min(1.8 * span, 10000.0))}" '
            f'target="{_fmt((min(xs) + max(xs)) / 2)} {_fmt((min(ys) + max(ys)) / 2)} 0"/>')


def import_kautham_problem(problem: Path, out_dir: Path, *, search: Sequence[Path] = (),
                           unit: float | None = None) -> Path:
    """Import the scene of the Kautham problem file ``problem`` alone (no task) into
    ``out_dir``: the robot at its first query's init (its Home without a query or control
    file), every obstacle at its query's init (or Home) as a static obstacle. Returns the
    ``scene.xml`` written; nothing is written unless the whole import succeeds."""
    from tampbt.kautham.controls import configuration, obstacle_pose, read_control_set
    from tampbt.kautham.dofs import read_robot_dofs
    from tampbt.kautham.problem import read_problem
    from tampbt.kautham.resolve import Resolver

    kproblem = read_problem(Path(problem))
    resolver = Resolver(tuple(search))
    body = kproblem.robots[0]
    robot_src = resolver.resolve(body.model, kproblem.file, body.line, "robot model",
                                 models=True)
    robot = read_robot_dofs(robot_src, body.scale)
    name = body.kautham_name or robot.name
    extent = max((abs(v) for lim in body.limits for v in (lim.min, lim.max)), default=0.0)
    scale = unit if unit is not None else (0.01 if extent > 20.0 else 1.0)
    query = kproblem.queries[0] if kproblem.queries else None
    base = body.home.pose() if body.home else Pose()
    joints = tuple(min(max(0.0, j.lower), j.upper) for j in robot.joints)
    obstacle_poses: dict[int, Pose] = {}
    if query is not None and kproblem.robot_controls:
        cs = read_control_set(resolver.resolve(kproblem.robot_controls, kproblem.file,
                                               kproblem.controls_line, "control file"))
        cs.check({name: robot})
        conf = configuration(cs, query.robot_values(cs.names, "init", kproblem.file), robot,
                             body.base_frame(), name)
        base, joints = conf.base, conf.joints
    obstacle_names: list[str] = []
    sources: list[Path] = []
    for obstacle in kproblem.obstacles:
        path = resolver.resolve(obstacle.model, kproblem.file, obstacle.line,
                                "obstacle model", models=True)
        root = read_xml(path, "URDF model", "robot")
        oname = obstacle.kautham_name or root.attrib.get("name", "").strip() or path.stem
        # the kitchen lists glass.urdf twice (import-kautham reports it as a defect)
        obstacle_names.append(f"{oname}_{obstacle.line}" if oname in obstacle_names else oname)
        sources.append(path)
    if query is not None and kproblem.obstacle_controls:
        ocs = read_control_set(resolver.resolve(kproblem.obstacle_controls, kproblem.file,
                                                kproblem.controls_line, "control file"))
        values = query.obstacle_values(ocs.names, kproblem.file)
        for i, (obstacle, oname) in enumerate(zip(kproblem.obstacles, obstacle_names,
                                                  strict=True)):
            if ocs.controlled(oname):
                obstacle_poses[i] = obstacle_pose(ocs, values, oname, obstacle.base_frame())
    out_dir = Path(out_dir)
    with _atomic_folder(out_dir) as work:
        lines = ['<?xml version="1.0"?>',
                 f"<!-- Imported by tampbt from the Kautham problem {kproblem.file.name} "
                 f"alone (no task); lengths x {_fmt(scale)} (metres). -->",
                 f"<scene name={quoteattr(kproblem.file.stem)}>"]
        urdf = convert_urdf(robot_src, work / "models", scale=scale * body.scale,
                            search=tuple(search), static=False).urdf
        movable = [(j, v) for j, v in zip(robot.joints, joints, strict=True) if j.movable]
        x, y = base.position[0] * scale, base.position[1] * scale
        lines.append(f"  <robot name={quoteattr(name)} "
                     f"urdf={quoteattr(str(urdf.relative_to(work)))} "
                     f"xyz=\"0 0 {_fmt(base.position[2] * scale)}\" "
                     f"end_effector={quoteattr(robot.base_link)}>")
        if movable:
            lines.append(f"    <joints names={quoteattr(' '.join(j.joint for j, _ in movable))}/>")
            lines.append("    <home values=\"" + _values(
                [v * (scale if j.kind == "prismatic" else 1.0) for j, v in movable]) + "\"/>")
        # a planar base at the configuration: the scene's mobile base places the robot
        lines.append(f"    <mobile_base x=\"{_fmt(x - 1)} {_fmt(x + 1)}\" "
                     f"y=\"{_fmt(y - 1)} {_fmt(y + 1)}\" yaw=\"-3.14159265 3.14159265\" "
                     f"home=\"{_values((x, y, _yaw(base)))}\"/>")
        lines.append("  </robot>")
        points = [(x, y)]
        for i, (obstacle, oname, path) in enumerate(zip(kproblem.obstacles, obstacle_names,
                                                        sources, strict=True)):
            pose = obstacle_poses.get(i)
            if pose is None:
                pose = obstacle.home.pose() if obstacle.home else Pose()
            pose = Pose.of([v * scale for v in pose.position], pose.quaternion)
            converted = convert_urdf(path, work / "models", scale=scale * obstacle.scale,
                                     search=tuple(search), static=True).urdf
            lines.append(f"  <obstacle name={quoteattr(oname)} "
                         f"urdf={quoteattr(str(converted.relative_to(work)))} "
                         f"xyz=\"{_values(pose.position)}\" quat=\"{_values(pose.quaternion)}\"/>")
            points.append((pose.position[0], pose.position[1]))
        # from above onto the robot and the obstacles' origins (the limits can be far wider)
        xs, ys = [p[0] for p in points], [p[1] for p in points]
        span = max(max(xs) - min(xs), max(ys) - min(ys)) + 1.5
        lines.append(f'  <camera yaw="0" pitch="-70" distance="{_fmt(min(1.5 * span, 100.0))}" '
                     f'target="{_fmt((min(xs) + max(xs)) / 2)} {_fmt((min(ys) + max(ys)) / 2)} 0"/>')
        lines.append("</scene>")
        (work / "scene.xml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return out_dir / "scene.xml"
