"""What the import of a ktmpb tampconfig carries from one step to the next: the files read,
the report, the scene bodies placed so far, the configured actions and the points that say
where each PDDL location is (docs/kautham.md)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import InputError, read_text_file
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import KauthamConf
from tampbt.kautham.inertia import fill_inertials
from tampbt.kautham.load import Loaded
from tampbt.kautham.models import convert_urdf
from tampbt.kautham.problem import KauthamBody
from tampbt.kautham.report import ImportReport
from tampbt.kautham.tampconfig import ActionEntry, Defect
from tampbt.kautham.writing import body_name, metres_per_unit
from tampbt.task import load_task
from tampbt.task.problem import PlanningTask


@dataclass
class Placed:
    """A scene body (obstacle or object) made from a Kautham obstacle."""

    name: str
    urdf: Path
    pose: Pose
    movable: bool
    pddl: str | None
    line: int
    grasps: list[tuple[str, Pose]] = field(default_factory=list)


@dataclass
class Configured:
    """One ``<configured>`` element of ``tamp.xml``."""

    action: str
    base: tuple[float, float, float] | None = None
    pre: tuple[float, ...] | None = None
    configuration: tuple[float, ...] | None = None
    after: tuple[float, ...] | None = None
    source: str = ""
    planned_for: Pose | None = None  # the object pose a pick's configurations were made for


# A configured Pick or Place, and its whole configuration (base x y yaw, then the arm).
GraspConf = tuple[ActionEntry, Configured, tuple[float, ...]]


@dataclass
class Regions:
    """Points that say where a PDDL location is: base positions and object positions."""

    base: dict[str, list[tuple[float, float]]] = field(default_factory=dict)
    objects: dict[str, list[tuple[float, float, float]]] = field(default_factory=dict)
    # ktmpb's <Poseregion> (x and y ranges, the object's label): the place region itself
    pose_regions: dict[str, tuple[float, float, float, float, str]] = field(
        default_factory=dict)
    boxes: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)


class Importer:
    """One import of a loaded tampconfig: its unit scale, report and configured actions."""

    def __init__(self, loaded: Loaded, search: Sequence[Path], unit: float | None) -> None:
        self.loaded = loaded
        self.search = tuple(search)
        self.unit = unit if unit is not None else metres_per_unit(loaded.robot_body)
        self.report = ImportReport(loaded.config.file, loaded.problem.file)
        self.report.units = self.unit
        self.configured: list[Configured] = []
        # ktmpb's own actions: PDDL action name -> (the entry's roles, the schema's
        # parameters, the entry's line), for tamp.xml's <kinds> and <actions>
        self.custom_kinds: dict[str, tuple[tuple[str, ...], tuple[str, ...], int]] = {}

    # -- PDDL ----------------------------------------------------------------------------
    def task(self) -> tuple[PlanningTask, Path, Path]:
        """The PDDL task and the domain and problem files it was read from."""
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
    def convert(self, model: Path, body: KauthamBody, out: Path, static: bool) -> Path:
        """``model`` converted into ``out/models`` (the report lists it); its URDF."""
        converted = convert_urdf(model, out / "models", scale=self.unit * body.scale,
                                 search=self.search, static=static)
        for warning in converted.warnings:
            self.report.warn(f"{model.name}: {warning}")
        if not static:  # simulated: the robot, and the objects (static=False) it moves
            movable = body is not self.loaded.robot_body
            for note in fill_inertials(converted.urdf, movable=movable):
                self.report.map(f"{converted.urdf.name}: {note}")
        self.report.models.append((str(model), str(converted.urdf.relative_to(out))))
        return converted.urdf

    def bodies(self, out: Path) -> list[Placed]:
        """The problem's obstacles, converted: those the tampconfig's ``<Initial>`` places
        are movable objects there, the others static obstacles at their Home."""
        loaded, cfg = self.loaded, self.loaded.config
        placed: list[Placed] = []
        names: dict[str, int] = {}
        for body in loaded.problem.obstacles:
            path = loaded.resolver.resolve(body.model, loaded.problem.file, body.line,
                                           "obstacle model", models=True)
            name = body_name(body, path)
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
            placed.append(Placed(name, urdf, pose, obj is not None,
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
        """The configurations an entry's controls give: ``region``, ``init``, ``goal`` and
        ``grasp0``, ``grasp1``, ... (none without a ``<Cont>``)."""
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
        """The configuration of ``<Initial>``'s robot controls."""
        cfg = self.loaded.config
        if not cfg.robots:
            raise InputError("<Initial> has no <Robot> (its control file and controls)",
                             file=cfg.file, line=1)
        robot = cfg.robots[0]
        return self.loaded.conf(robot.control_file, robot.controls, robot.line,
                                "the initial robot controls")

    def robot_pddl(self, task: PlanningTask) -> str:
        """The PDDL object the robot stands for: the ``robot=`` of the action entries (the
        objects the configured ground actions name), else ``<Initial><Robot name=>``.
        InputError when the entries name several, or one the PDDL problem lacks, or when an
        entry's ``<Rob>`` is not a robot of the Kautham problem."""
        cfg, problem = self.loaded.config, self.loaded.problem
        robots = [r.model for r in problem.robots]
        for entry in cfg.actions:
            if entry.rob is not None and not 0 <= entry.rob < len(robots):
                listed = ", ".join(f"{i} = {Path(m).stem}" for i, m in enumerate(robots))
                raise InputError(f"<Rob> {entry.rob}: the Kautham problem "
                                 f"{problem.file.name} has {len(robots)} robot(s): {listed}",
                                 file=cfg.file, line=entry.line,
                                 hint="<Rob> is the robot's index in the problem file, from 0")
        named: dict[str, int] = {}
        for e in cfg.actions:
            if "robot" in dict(e.roles):
                named.setdefault(e.role("robot"), e.line)
        if len(named) > 1:
            raise InputError(f"the entries name several robots ({', '.join(sorted(named))}); "
                             "tampbt imports one robot per configuration", file=cfg.file,
                             line=sorted(named.values())[1])
        if named:
            name, line = next(iter(named.items()))
        elif cfg.robots:
            name, line = cfg.robots[0].name.lower(), cfg.robots[0].line
        else:
            raise InputError("no robot named: neither an entry's robot= nor <Initial><Robot>",
                             file=cfg.file, line=1)
        if name not in task.objects_of_type("robot"):
            have = task.objects_of_type("robot") or ("none",)
            raise InputError(f"robot {name!r} is not a robot of the PDDL problem (its robots: "
                             f"{', '.join(have)})", file=cfg.file, line=line,
                             hint="robot= names the PDDL object the Kautham robot stands for")
        return name

    def base_of(self, conf: KauthamConf) -> tuple[float, float, float]:
        """The planar base (x, y in metres, yaw) of a configuration."""
        p = conf.base.position
        return (p[0] * self.unit, p[1] * self.unit, conf.base.yaw())
