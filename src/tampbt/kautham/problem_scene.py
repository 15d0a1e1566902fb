"""``scene.xml`` of a Kautham problem file alone (no tampconfig, so no task): what
``tampbt snapshot PROBLEM.xml`` renders."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

from tampbt.atomic import atomic_folder
from tampbt.geometry.pose import Pose
from tampbt.kautham.controls import configuration, obstacle_pose, read_control_set
from tampbt.kautham.dofs import read_robot_dofs
from tampbt.kautham.models import convert_urdf
from tampbt.kautham.problem import read_problem
from tampbt.kautham.resolve import Resolver
from tampbt.kautham.writing import body_name, fmt, metres_per_unit, values


def import_kautham_problem(problem: Path, out_dir: Path, *, search: Sequence[Path] = (),
                           unit: float | None = None) -> Path:
    """Import the scene of the Kautham problem file ``problem`` alone (no task) into
    ``out_dir``: the robot at its first query's init (its Home without a query or control
    file), every obstacle at its query's init (or Home) as a static obstacle. Returns the
    ``scene.xml`` written; nothing is written unless the whole import succeeds."""
    kproblem = read_problem(Path(problem))
    resolver = Resolver(tuple(search))
    body = kproblem.robots[0]
    robot_src = resolver.resolve(body.model, kproblem.file, body.line, "robot model",
                                 models=True)
    robot = read_robot_dofs(robot_src, body.scale)
    name = body.kautham_name or robot.name
    scale = unit if unit is not None else metres_per_unit(body)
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
        oname = body_name(obstacle, path)
        # the kitchen lists glass.urdf twice (import-kautham reports it as a defect)
        obstacle_names.append(f"{oname}_{obstacle.line}" if oname in obstacle_names else oname)
        sources.append(path)
    if query is not None and kproblem.obstacle_controls:
        ocs = read_control_set(resolver.resolve(kproblem.obstacle_controls, kproblem.file,
                                                kproblem.controls_line, "control file"))
        numbers = query.obstacle_values(ocs.names, kproblem.file)
        for i, (obstacle, oname) in enumerate(zip(kproblem.obstacles, obstacle_names,
                                                  strict=True)):
            if ocs.controlled(oname):
                obstacle_poses[i] = obstacle_pose(ocs, numbers, oname, obstacle.base_frame())
    out_dir = Path(out_dir)
    with atomic_folder(out_dir) as work:
        lines = ['<?xml version="1.0"?>',
                 f"<!-- Imported by tampbt from the Kautham problem {kproblem.file.name} "
                 f"alone (no task); lengths x {fmt(scale)} (metres). -->",
                 f"<scene name={quoteattr(kproblem.file.stem)}>"]
        urdf = convert_urdf(robot_src, work / "models", scale=scale * body.scale,
                            search=tuple(search), static=False).urdf
        movable = [(j, v) for j, v in zip(robot.joints, joints, strict=True) if j.movable]
        x, y = base.position[0] * scale, base.position[1] * scale
        lines.append(f"  <robot name={quoteattr(name)} "
                     f"urdf={quoteattr(str(urdf.relative_to(work)))} "
                     f"xyz=\"0 0 {fmt(base.position[2] * scale)}\" "
                     f"end_effector={quoteattr(robot.base_link)}>")
        if movable:
            lines.append(f"    <joints names={quoteattr(' '.join(j.joint for j, _ in movable))}/>")
            lines.append("    <home values=\"" + values(
                [v * (scale if j.kind == "prismatic" else 1.0) for j, v in movable]) + "\"/>")
        # a planar base at the configuration: the scene's mobile base places the robot
        lines.append(f"    <mobile_base x=\"{fmt(x - 1)} {fmt(x + 1)}\" "
                     f"y=\"{fmt(y - 1)} {fmt(y + 1)}\" yaw=\"-3.14159265 3.14159265\" "
                     f"home=\"{values((x, y, base.yaw()))}\"/>")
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
                         f"xyz=\"{values(pose.position)}\" quat=\"{values(pose.quaternion)}\"/>")
            points.append((pose.position[0], pose.position[1]))
        # from above onto the robot and the obstacles' origins (the limits can be far wider)
        xs, ys = [p[0] for p in points], [p[1] for p in points]
        span = max(max(xs) - min(xs), max(ys) - min(ys)) + 1.5
        lines.append(f'  <camera yaw="0" pitch="-70" distance="{fmt(min(1.5 * span, 100.0))}" '
                     f'target="{fmt((min(xs) + max(xs)) / 2)} {fmt((min(ys) + max(ys)) / 2)} 0"/>')
        lines.append("</scene>")
        (work / "scene.xml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return out_dir / "scene.xml"
