"""``scene.xml`` of a Kautham problem file alone (no tampconfig, so no task): what
``tampbt snapshot PROBLEM.xml`` renders."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

from tampbt.atomic import atomic_folder
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import configuration, obstacle_pose, read_control_set
from tampbt.kautham.dofs import RobotDofs, read_robot_dofs
from tampbt.kautham.models import convert_urdf
from tampbt.kautham.problem import KauthamProblem, KauthamQuery, read_problem
from tampbt.kautham.resolve import Resolver
from tampbt.kautham.writing import body_name, fmt, metres_per_unit, values


def import_kautham_problem(problem: Path, out_dir: Path, *, search: Sequence[Path] = (),
                           unit: float | None = None) -> Path:
    """Import the scene of the Kautham problem file ``problem`` alone (no task) into
    ``out_dir``: every robot at its first query's init (its Home without a query or
    control file; the first is the scene's planned robot, the others stand as obstacles),
    every obstacle at its query's init (or Home) as a static obstacle. A robot whose
    control file names no base DOF is fixed at its Home. Returns the ``scene.xml``
    written; nothing is written unless the whole import succeeds."""
    kproblem = read_problem(Path(problem))
    resolver = Resolver(tuple(search))
    robots = _problem_robots(kproblem, resolver)
    scale = unit if unit is not None else metres_per_unit(kproblem.robots[0])
    query = kproblem.queries[0] if kproblem.queries else None
    starts = _robot_starts(kproblem, resolver, query, robots)
    obstacle_names: list[str] = []
    sources: list[Path] = []
    for obstacle in kproblem.obstacles:
        path = resolver.resolve(obstacle.model, kproblem.file, obstacle.line,
                                "obstacle model", models=True)
        oname = body_name(obstacle, path)
        # the kitchen lists glass.urdf twice (import-kautham reports it as a defect)
        obstacle_names.append(f"{oname}_{obstacle.line}" if oname in obstacle_names else oname)
        sources.append(path)
    obstacle_poses = _obstacle_starts(kproblem, resolver, query, obstacle_names)
    out_dir = Path(out_dir)
    with atomic_folder(out_dir) as work:
        scene = _SceneLines(work, scale, tuple(search), [
            '<?xml version="1.0"?>',
            f"<!-- Imported by tampbt from the Kautham problem {kproblem.file.name} "
            f"alone (no task); lengths x {fmt(scale)} (metres). -->",
            f"<scene name={quoteattr(kproblem.file.stem)}>"])
        for robot, (base, joints, fixed) in zip(robots, starts, strict=True):
            scene.robot(robot, base, joints, fixed)
        for i, (obstacle, oname, path) in enumerate(zip(kproblem.obstacles, obstacle_names,
                                                        sources, strict=True)):
            pose = obstacle_poses.get(i)
            if pose is None:
                pose = obstacle.home.pose() if obstacle.home else Pose()
            scene.obstacle(path, obstacle.scale, oname, pose)
        scene.camera()
        scene.lines.append("</scene>")
        (work / "scene.xml").write_text("\n".join(scene.lines) + "\n", encoding="utf-8")
    return out_dir / "scene.xml"


def other_robot_lines(kproblem: KauthamProblem, resolver: Resolver, work: Path, scale: float,
                      search: Sequence[Path]) -> list[str]:
    """The ``<robot>`` elements of the problem's robots after the first, at their first
    query's init (or Home), their models converted into ``work/models``: a tampconfig
    imports the first robot for its task, and the others stand in the scene as
    obstacles (several arms at once are not planned yet)."""
    robots = _problem_robots(kproblem, resolver)
    if len(robots) < 2:
        return []
    query = kproblem.queries[0] if kproblem.queries else None
    starts = _robot_starts(kproblem, resolver, query, robots)
    scene = _SceneLines(work, scale, tuple(search), [])
    for robot, (base, joints, fixed) in list(zip(robots, starts, strict=True))[1:]:
        scene.robot(robot, base, joints, fixed)
    return scene.lines


def _problem_robots(kproblem: KauthamProblem, resolver: Resolver) -> list[_ProblemRobot]:
    """The problem's ``<Robot>`` models and names (a name given twice made unique)."""
    robots: list[_ProblemRobot] = []
    for body in kproblem.robots:
        src = resolver.resolve(body.model, kproblem.file, body.line, "robot model",
                               models=True)
        dofs = read_robot_dofs(src, body.scale)
        name = body.kautham_name or dofs.name
        taken = {r.name for r in robots}
        robots.append(_ProblemRobot(body.line, src, body.scale, dofs, name,
                                    f"{name}_{body.line}" if name in taken else name))
    return robots


@dataclass(frozen=True)
class _ProblemRobot:
    """One ``<Robot>`` of the problem: its model and the names it goes by."""

    line: int
    src: Path  # its URDF
    body_scale: float
    dofs: RobotDofs
    kautham_name: str  # what control files call it
    name: str  # the scene's name (the Kautham name, made unique)


def _robot_starts(kproblem: KauthamProblem, resolver: Resolver, query: KauthamQuery | None,
                  robots: list[_ProblemRobot]
                  ) -> list[tuple[Pose, tuple[float, ...], bool]]:
    """Each robot's base pose, joint values and whether its base is fixed: at the query's
    init when the problem has a robot control file, else at Home (joints at 0, within
    their limits; the base fixed)."""
    bodies = kproblem.robots
    starts = []
    for body, robot in zip(bodies, robots, strict=True):
        base = body.home.pose() if body.home else Pose()
        joints = tuple(min(max(0.0, j.lower), j.upper) for j in robot.dofs.joints)
        starts.append((base, joints, True))
    if query is None or not kproblem.robot_controls:
        return starts
    cs = read_control_set(resolver.resolve(kproblem.robot_controls, kproblem.file,
                                           kproblem.controls_line, "control file"))
    cs.check({r.kautham_name: r.dofs for r in robots})
    values = query.robot_values(cs.names, "init", kproblem.file)
    for i, (body, robot) in enumerate(zip(bodies, robots, strict=True)):
        conf = configuration(cs, values, robot.dofs, body.base_frame(), robot.kautham_name)
        starts[i] = (conf.base, conf.joints, not cs.moves_base(robot.kautham_name))
    return starts


def _obstacle_starts(kproblem: KauthamProblem, resolver: Resolver,
                     query: KauthamQuery | None, names: list[str]) -> dict[int, Pose]:
    """Obstacle number -> its pose at the query's init, for those the obstacle control
    file moves (the others stand at their Home)."""
    poses: dict[int, Pose] = {}
    if query is None or not kproblem.obstacle_controls:
        return poses
    ocs = read_control_set(resolver.resolve(kproblem.obstacle_controls, kproblem.file,
                                            kproblem.controls_line, "control file"))
    numbers = query.obstacle_values(ocs.names, kproblem.file)
    for i, (obstacle, oname) in enumerate(zip(kproblem.obstacles, names, strict=True)):
        if ocs.controlled(oname):
            poses[i] = obstacle_pose(ocs, numbers, oname, obstacle.base_frame())
    return poses


@dataclass
class _SceneLines:
    """The lines of the imported ``scene.xml``, its models converted into ``work``."""

    work: Path
    scale: float  # metres per Kautham length unit
    search: tuple[Path, ...]
    lines: list[str]
    points: list[tuple[float, float]] = field(default_factory=list)  # the camera frames

    def robot(self, robot: _ProblemRobot, base: Pose, joints: tuple[float, ...],
              fixed: bool) -> None:
        """The ``<robot>`` with its movable joints at ``joints``: fixed at ``base`` (in
        Kautham units) when its base does not move and it has joints to plan, else on a
        planar mobile base at ``base``'s x, y and heading, its URDF base carrying the
        rest of the pose (height, tilt) relative to the base frame."""
        scale, work = self.scale, self.work
        urdf = convert_urdf(robot.src, work / "models", scale=scale * robot.body_scale,
                            search=self.search, static=False).urdf
        movable = [(j, v) for j, v in zip(robot.dofs.joints, joints, strict=True)
                   if j.movable]
        pose = Pose.of([v * scale for v in base.position], base.quaternion)
        x, y, yaw = pose.position[0], pose.position[1], pose.yaw()
        mount = pose if fixed and movable else Pose.planar(x, y, yaw).inverse() @ pose
        lines = self.lines
        lines.append(f"  <robot name={quoteattr(robot.name)} "
                     f"urdf={quoteattr(str(urdf.relative_to(work)))} "
                     f"xyz=\"{values(mount.position)}\" quat=\"{values(mount.quaternion)}\" "
                     f"end_effector={quoteattr(robot.dofs.base_link)}>")
        if movable:
            lines.append(f"    <joints names={quoteattr(' '.join(j.joint for j, _ in movable))}/>")
            lines.append("    <home values=\"" + values(
                [v * (scale if j.kind == "prismatic" else 1.0) for j, v in movable]) + "\"/>")
        if not (fixed and movable):
            lines.append(f"    <mobile_base x=\"{fmt(x - 1)} {fmt(x + 1)}\" "
                         f"y=\"{fmt(y - 1)} {fmt(y + 1)}\" yaw=\"-3.14159265 3.14159265\" "
                         f"home=\"{values((x, y, yaw))}\"/>")
        lines.append("  </robot>")
        self.points.append((x, y))

    def obstacle(self, src: Path, body_scale: float, name: str, pose: Pose) -> None:
        """A static ``<obstacle>`` at ``pose`` (in Kautham units)."""
        scale = self.scale
        pose = Pose.of([v * scale for v in pose.position], pose.quaternion)
        converted = convert_urdf(src, self.work / "models", scale=scale * body_scale,
                                 search=self.search, static=True).urdf
        self.lines.append(f"  <obstacle name={quoteattr(name)} "
                          f"urdf={quoteattr(str(converted.relative_to(self.work)))} "
                          f"xyz=\"{values(pose.position)}\" quat=\"{values(pose.quaternion)}\"/>")
        self.points.append((pose.position[0], pose.position[1]))

    def camera(self) -> None:
        """A ``<camera>`` from above onto the robot and the obstacles' origins (the
        limits can be far wider)."""
        xs, ys = [p[0] for p in self.points], [p[1] for p in self.points]
        span = max(max(xs) - min(xs), max(ys) - min(ys)) + 1.5
        self.lines.append(
            f'  <camera yaw="0" pitch="-70" distance="{fmt(min(1.5 * span, 100.0))}" '
            f'target="{fmt((min(xs) + max(xs)) / 2)} {fmt((min(ys) + max(ys)) / 2)} 0"/>')
