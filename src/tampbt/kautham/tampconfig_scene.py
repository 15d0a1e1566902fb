"""``scene.xml`` of a tampconfig's import: the robot (mobile base, arm, gripper, or a
base-only robot with an attach gripper), the obstacles and objects, the planner, the
regions sized from the configurations and a camera onto where the task happens."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

from tampbt.geometry.pose import Pose
from tampbt.kautham.dofs import JointDof
from tampbt.kautham.import_state import GraspConf, Importer, Placed, Regions
from tampbt.kautham.problem_scene import other_robot_lines
from tampbt.kautham.robot_mapping import RobotMapping
from tampbt.kautham.scene_checks import measure, settle
from tampbt.kautham.writing import fmt, values
from tampbt.task.problem import PlanningTask

# The frame added to a converted robot whose end effector does not point z at its fingers.
TOOL_LINK = "tampbt_tool"

# Kautham planner names -> OMPL geometric planners the scene takes.
PLANNERS = {"omplrrtconnect": "RRTConnect", "omplrrt": "RRT", "omplrrtstar": "RRTstar",
            "omplprm": "PRM", "omplprmstar": "PRMstar", "omplkpiece": "KPIECE1",
            "omplbkpiece": "BKPIECE1", "ompllbkpiece": "LBKPIECE1", "omplfmt": "FMT"}


def write_tampconfig_scene(imp: Importer, out: Path, task: PlanningTask, robot: RobotMapping,
                           robot_urdf: Path, placed: list[Placed], regions: Regions,
                           grasp_qs: Sequence[GraspConf]) -> dict[str, tuple[str, str | None]]:
    """Write ``out/scene.xml``: first without regions, to settle the objects and measure
    the grasps in it, then with the regions. Returns PDDL location -> (scene region, base
    region or None), for those a configuration says where they are."""
    cfg = imp.loaded.config
    lines = ['<?xml version="1.0"?>',
             f"<!-- Imported by tampbt import-kautham from {cfg.file.name} and "
             f"{imp.loaded.problem.file.name}; lengths x {fmt(robot.unit)} (metres). -->",
             f"<scene name={quoteattr(cfg.file.stem)}>"]
    lines += _robot_lines(imp, out, robot, robot_urdf, placed)
    others = other_robot_lines(imp.loaded.problem, imp.loaded.resolver, out, robot.unit,
                               imp.search)
    count = sum(line.lstrip().startswith("<robot ") for line in others)
    if count:
        imp.report.drop(f"{count} further robot(s) of the problem stand in the scene as "
                        "obstacles at their query's init (one robot is planned per "
                        "configuration)")
    lines += others
    lines.append("{bodies}")
    lines += _planner_lines(imp, robot.base_only)
    tail = ['  <collision self_samples="0"/>', "{camera}", "</scene>"]

    def write_scene(region_lines: list[str], reach: float) -> None:
        text = "\n".join([*lines, *region_lines, *tail]) + "\n"
        text = text.replace("{bodies}", _bodies_text(placed, out)).replace("{reach}",
                                                                            fmt(reach))
        text = text.replace("{camera}", _camera(regions, placed))
        (out / "scene.xml").write_text(text, encoding="utf-8")

    # Objects Kautham leaves in the air (it has no gravity) are put on their support,
    # then the geometry the regions and the reach need: where each object is held, put.
    write_scene([], 1.0)
    lowered = settle(imp, out, placed)
    init_atoms = {(a.predicate, a.args) for a in task.init}
    for p in placed:
        if p.pddl is None:
            continue
        for (_pred, args) in init_atoms:
            if len(args) == 2 and args[0] == p.pddl and task.objects.get(args[1]) == "location":
                regions.objects.setdefault(args[1], []).append(p.pose.position)

    write_scene([], 1.0)
    reach = measure(imp, out, grasp_qs, regions, robot.base_only, lowered, robot.fixed)
    region_lines, region_names = _region_lines(imp, task, regions)
    write_scene(region_lines, reach)
    return region_names


def _robot_lines(imp: Importer, out: Path, robot: RobotMapping, robot_urdf: Path,
                 placed: list[Placed]) -> list[str]:
    """The ``<robot>`` element; a tool frame added to ``robot_urdf`` (and the grasps turned
    alike) when the end effector's z axis does not point to the fingers."""
    unit, arm, grip, end_effector = robot.unit, robot.arm, robot.grip, robot.end_effector
    leaders = {j.joint for j in grip}
    fingers = [j.link for j in grip] + [j.link for j in imp.loaded.robot.joints
                                        if j.mimic is not None and j.mimic[0] in leaders]
    tcp = _approach_tcp(robot_urdf, end_effector, fingers) if grip else None
    if tcp is not None:
        # tampbt approaches along the end effector's z axis: a fixed frame turned so that
        # its z points to the fingers is added to the converted URDF, and planned instead
        text = robot_urdf.read_text(encoding="utf-8")
        tool = (f'  <link name="{TOOL_LINK}"><inertial><mass value="0.001"/>'
                '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>'
                f'</inertial></link>\n  <joint name="{TOOL_LINK}_joint" type="fixed">'
                f'<parent link={quoteattr(end_effector)}/><child link="{TOOL_LINK}"/>'
                f'<origin xyz="0 0 0" rpy="{values(_rpy(tcp))}"/></joint>\n')
        end = text.rindex("</robot>")
        robot_urdf.write_text(text[:end] + tool + text[end:], encoding="utf-8")
        imp.report.map(f"end effector {TOOL_LINK!r}: {end_effector} turned so that its z axis "
                       "points to the fingers (tampbt approaches along z; the grasps turned "
                       "alike)")
        for p in placed:
            p.grasps = [(name, g @ tcp) for name, g in p.grasps]
        end_effector = TOOL_LINK
    mount = robot.mount if robot.mount is not None else Pose.of((0.0, 0.0, robot.z))
    lines = [f"  <robot name={quoteattr(imp.loaded.robot_name)} "
             f"urdf={quoteattr(str(robot_urdf.relative_to(out)))} "
             f"xyz=\"{values(mount.position)}\" quat=\"{values(mount.quaternion)}\" "
             f"end_effector={quoteattr(end_effector)}>"]
    if arm:
        lines.append(f"    <joints names={quoteattr(' '.join(j.joint for j in arm))}/>")
        lines.append(f"    <home values=\"{values(robot.arm_values(robot.confs[0]))}\"/>")
    if not robot.fixed:
        lines.append(f"    <mobile_base x=\"{fmt(robot.x[0])} {fmt(robot.x[1])}\" "
                     f"y=\"{fmt(robot.y[0])} {fmt(robot.y[1])}\" "
                     f"yaw=\"{fmt(robot.yaw[0])} {fmt(robot.yaw[1])}\" "
                     f"home=\"{values(robot.home)}\"/>")
    if robot.base_only:
        lines.append('    <gripper type="attach" reach="{reach}" lift="0.01"/>')
    else:
        # open and closed = the leaders' limits, open the end where the fingers are
        # farther apart (a configured half-open gripper, the warehouse's controls at 0.5,
        # does not fit round the can)
        if grip:
            followers = [j for j in imp.loaded.robot.joints if j.mimic is not None]
            open_values, closed_values = _gripper_ends(robot_urdf, grip, followers, unit)
            lines.append(f"    <gripper joints={quoteattr(' '.join(j.joint for j in grip))} "
                         f"open=\"{values(open_values)}\" "
                         f"closed=\"{values(closed_values)}\"/>")
    lines.append("  </robot>")
    return lines


def _planner_lines(imp: Importer, base_only: bool) -> list[str]:
    """The ``<planner>`` element from the problem's planner (none without one); the
    parameters without a counterpart are listed in the report."""
    planner, report = imp.loaded.problem.planner, imp.report
    if planner is None:
        return []
    problem_name = imp.loaded.problem.file.name
    ompl_name = PLANNERS.get(planner.name.lower())
    attrs: dict[str, str] = {}
    for par in planner.parameters:
        key = par.name.strip().lower()
        if key == "_max planning time":
            attrs["time_limit"] = fmt(min(3600.0, float(par.value)))
        elif key == "range":
            # Kautham plans over its normalised controls ([0, 1] each): its Range is not
            # a length nor an angle. OMPL's default range is kept.
            report.drop(f"planner parameter {par.name!r} = {par.value} "
                        f"({problem_name}:{par.line}): a step in Kautham's "
                        "normalised control space, no counterpart (OMPL's default range)")
            continue
        elif key == "_simplify solution":
            attrs["simplify"] = "false" if float(par.value) == 0 else "true"
        else:
            report.drop(f"planner parameter {par.name!r} = {par.value} "
                        f"({problem_name}:{par.line}): no counterpart")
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
    return [f"  <planner name=\"{ompl_name}\"{attrs_text}/>"]


def _bodies_text(placed: Sequence[Placed], out: Path) -> str:
    """The ``<obstacle>`` and ``<object>`` elements (an object's grasps inside it)."""
    bodies = []
    for p in placed:
        tag, key = ("object", "label") if p.movable else ("obstacle", "name")
        head = (f"  <{tag} {key}={quoteattr(p.name)} "
                f"urdf={quoteattr(str(p.urdf.relative_to(out)))} "
                f"xyz=\"{values(p.pose.position)}\" "
                f"quat=\"{values(p.pose.quaternion)}\""
                + (' mass="0.1"' if p.movable else ""))
        if not p.grasps:
            bodies.append(head + "/>")
            continue
        bodies.append(head + ">")
        bodies += [f"    <grasp name={quoteattr(name)} xyz=\"{values(g.position)}\" "
                   f"quat=\"{values(g.quaternion)}\"/>" for name, g in p.grasps]
        bodies.append(f"  </{tag}>")
    return "\n".join(bodies)


def _region_lines(imp: Importer, task: PlanningTask, regions: Regions) -> tuple[
        list[str], dict[str, tuple[str, str | None]]]:
    """A region per PDDL location a configuration says where it is (a <Poseregion>'s box,
    else round the object positions) and a base region round the base positions."""
    report = imp.report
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
                                f"xyz=\"{values(centre)}\" size=\"{values(size)}\"/>")
        elif obj_points:
            centre, size = _box(obj_points, 0.1, 3)
            scene_region = location
            region_lines.append(f"  <region name={quoteattr(location)} xyz=\"{values(centre)}\" "
                                f"size=\"{values(size)}\"/>")
        if base_points:
            centre, size = _box(base_points, 0.1, 2)
            base_region = f"at_{location}"
            region_lines.append(f"  <region name={quoteattr(base_region)} "
                                f"xyz=\"{values([*centre, 0.0])}\" "
                                f"size=\"{values([*size, 0.0])}\"/>")
            if scene_region is None:
                scene_region = base_region
        if scene_region is None:
            report.drop(f"location {location!r}: no configuration says where it is; no region")
            continue
        region_names[location] = (scene_region, base_region)
        report.map(f"location {location}: region {scene_region!r} from {len(obj_points)} "
                   f"object position(s), base region {base_region!r} from {len(base_points)} "
                   "base position(s)")
    return region_lines, region_names


def _box(points: Sequence[Sequence[float]], margin: float, dims: int) -> tuple[
        list[float], list[float]]:
    lows = [min(p[i] for p in points) - margin for i in range(dims)]
    highs = [max(p[i] for p in points) + margin for i in range(dims)]
    centre = [(a + b) / 2 for a, b in zip(lows, highs, strict=True)]
    size = [b - a for a, b in zip(lows, highs, strict=True)]
    return centre, size


def _gripper_ends(urdf: Path, grip: Sequence[JointDof], followers: Sequence[JointDof],
                  unit: float) -> tuple[list[float], list[float]]:
    """The gripper joints' (open, closed) values: their two limits, open the one where the
    finger links (the gripper joints' children and those of the joints that mimic them,
    moved as their ``<mimic>`` says) are spread wider. Values in metres and radians."""
    from tampbt.geometry.bullet import connect, pybullet, quiet_fds

    def scaled(j: JointDof, v: float) -> float:
        return v * unit if j.kind == "prismatic" else v

    lower = [scaled(j, j.lower) for j in grip]
    upper = [scaled(j, j.upper) for j in grip]
    names = {j.joint for j in grip}
    linked = [f for f in followers if f.mimic is not None and f.mimic[0] in names]
    p = pybullet()
    client = connect()
    try:
        with quiet_fds():
            body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        index = {p.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
                 for i in range(p.getNumJoints(body, physicsClientId=client))}

        def spread(leaders: list[float]) -> float:
            value = {j.joint: v for j, v in zip(grip, leaders, strict=True)}
            for f in linked:
                assert f.mimic is not None
                leader, multiplier, offset = f.mimic
                value[f.joint] = multiplier * value[leader] + scaled(f, offset)
            for name, v in value.items():
                if name in index:
                    p.resetJointState(body, index[name], v, physicsClientId=client)
            centres = []
            for name in value:
                if name in index:
                    low, high = p.getAABB(body, index[name], physicsClientId=client)
                    centres.append([(a + b) / 2 for a, b in zip(low, high, strict=True)])
            return max((math.dist(a, b) for a in centres for b in centres), default=0.0)

        wider_at_upper = spread(upper) >= spread(lower)
    finally:
        p.disconnect(physicsClientId=client)
    return (upper, lower) if wider_at_upper else (lower, upper)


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


def _camera(regions: Regions, placed: Sequence[Placed]) -> str:
    """A view from above onto where the task happens (the configured base positions and
    the objects): the demos' rooms have walls all round, and their limits are far wider."""
    points = [(x, y) for ps in regions.base.values() for x, y in ps]
    points += [(p.pose.position[0], p.pose.position[1]) for p in placed if p.movable]
    if not points:
        return ""
    xs = [x for x, _ in points]
    ys = [y for _, y in points]
    span = max(max(xs) - min(xs), max(ys) - min(ys)) + 1.0
    return (f'  <camera yaw="0" pitch="-70" distance="{fmt(min(1.8 * span, 10000.0))}" '
            f'target="{fmt((min(xs) + max(xs)) / 2)} {fmt((min(ys) + max(ys)) / 2)} 0"/>')
