"""A tampconfig's action entries whose controls are given (``<Graspcontrols>``, a Move's
``<InitControls>``/``<GoalControls>``) as configured ground actions, and the base positions
that say where each PDDL location is; the others are IK entries (:mod:`ik_entries`)."""

from __future__ import annotations

from collections.abc import Mapping

from tampbt.errors import InputError
from tampbt.kautham.controls import KauthamConf
from tampbt.kautham.ik_entries import ik_entry
from tampbt.kautham.import_state import Configured, GraspConf, Importer, Placed, Regions
from tampbt.kautham.robot_mapping import RobotMapping
from tampbt.kautham.tampconfig import ActionEntry
from tampbt.task.problem import PlanningTask


def configure_entries(imp: Importer, task: PlanningTask, robot: RobotMapping,
                      entry_confs: Mapping[int, dict[str, KauthamConf]],
                      placed: list[Placed], regions: Regions) -> list[GraspConf]:
    """Add each entry's configured actions to ``imp.configured`` (a Move in both
    directions) and its base positions to ``regions`` (``entry_confs``: id of the entry ->
    its configurations); returns the configured Picks and Places with their whole
    configurations, for the checks in the scene."""
    cfg, report = imp.loaded.config, imp.report
    robot_pddl = imp.robot_pddl(task)
    for at in (a for a in task.init if a.predicate == "at" and a.args[:1] == (robot_pddl,)):
        regions.base.setdefault(at.args[1], []).append(robot.home[:2])
    grasp_qs: list[GraspConf] = []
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
                imp.configured.append(Configured(action, base=imp.base_of(conf),
                                                 source=f"line {entry.line}"))
            continue
        if entry.custom:
            _custom_entry(imp, task, robot, entry, c)
            continue
        region, obj_name = entry.role("region"), entry.role("object")
        action = f"({entry.kind.lower()} {robot_pddl} {obj_name} {region})"
        grasp = c.get("grasp0")
        if len(entry.grasps) > 1:
            report.drop(f"{cfg.file.name}:{entry.grasps[1].line}: {action}: grasps after the "
                        f"first ({', '.join(g.name for g in entry.grasps[1:])}) are not tried "
                        "(one configuration per configured action)")
        if grasp is None:
            ik_entry(imp, entry, action, placed, regions)
            continue
        for tag, value in (("Pose", entry.pose), ("Grasptransf", entry.grasp_transforms),
                           ("Poseregion", entry.pose_region)):
            if value:
                report.drop(f"{cfg.file.name}:{entry.line}: {action}: <{tag}> not used "
                            "(its <Graspcontrols> are)")
        # a fixed base has no base configuration (the scene's q is the arm's alone)
        base = None if robot.fixed else imp.base_of(grasp)
        if base is not None:
            regions.base.setdefault(region, []).append(base[:2])
        reg = c.get("region")
        if robot.base_only:
            configured = Configured(action, base=base, source=f"line {entry.line}")
        else:
            configured = Configured(
                action, base=base, pre=robot.arm_values(reg) if reg else None,
                configuration=robot.arm_values(grasp),
                after=robot.arm_values(reg) if reg else None, source=f"line {entry.line}")
        imp.configured.append(configured)
        arm_q = robot.arm_values(grasp) if not robot.base_only else ()
        grasp_qs.append((entry, configured, (*(base or ()), *arm_q)))
    return grasp_qs


def _custom_entry(imp: Importer, task: PlanningTask, robot: RobotMapping, entry: ActionEntry,
                  confs: Mapping[str, KauthamConf]) -> None:
    """An action of ktmpb's own (``<Retractarm>``, ``<Approach_section>``): its tag names
    the PDDL action, its attributes the arguments in order; like ktmpb's modules for them
    it moves the robot from ``<InitControls>`` to ``<GoalControls>`` (in ``<Cont>``), and
    back the other way for the ground action with the last two arguments swapped. It
    becomes a kind of tamp.xml whose groundings are configured (the others forbidden)."""
    cfg, report = imp.loaded.config, imp.report
    name, args = entry.key()
    where = f"<{entry.kind} {' '.join(f'{r}={v!r}' for r, v in entry.roles)}>"
    if name not in task.action_names:
        raise InputError(f"{where}: the PDDL domain has no action {name!r}", file=cfg.file,
                         line=entry.line, hint="a ktmpb action's tag is its PDDL action's "
                         f"name; the domain's actions: {', '.join(task.action_names)}")
    params = task.action_parameters(name)
    if len(params) != len(args):
        raise InputError(f"{where}: {len(args)} argument(s), but the PDDL action {name} has "
                         f"{len(params)} ({' '.join(v for v, _ in params)})", file=cfg.file,
                         line=entry.line, hint="one attribute per parameter, in order")
    goal, init = confs.get("goal"), confs.get("init")
    if goal is None:
        raise InputError(
            f"{where}: tampbt cannot tell what this action does: it has no <Cont> and "
            "<GoalControls> (the configuration the robot ends in)", file=cfg.file,
            line=entry.line, hint="give <Cont> and <GoalControls> (with <InitControls>, it "
            "also runs the other way), as ktmpb's APPROACH_SECTION and RETRACTARM read them; "
            "or write it in tamp.xml as a kind of your own from the primitives joints, pose, "
            "offset, gripper, drive and wait (docs/kinds.md)")
    runs: list[tuple[tuple[str, ...], KauthamConf]] = [(args, goal)]
    if init is not None and len(args) == 3:
        runs.append(((args[0], args[2], args[1]), init))
    reverse = len(runs) > 1
    for arguments, conf in runs:
        schema = name
        imp.configured.append(Configured(
            f"({schema} {' '.join(arguments)})",
            base=None if robot.fixed else imp.base_of(conf),
            configuration=robot.arm_values(conf) if robot.arm else None,
            source=f"line {entry.line}"))
    imp.custom_kinds.setdefault(name, (tuple(r for r, _ in entry.roles),
                                       tuple(v for v, _ in params), entry.line))
    report.map(f"{cfg.file.name}:{entry.line}: {where} -> kind {name!r}: the robot to its "
               "<GoalControls>" + (" (and back to <InitControls> in reverse)" if reverse
                                  else ""))
    for tag, line in entry.unused:
        report.drop(f"{cfg.file.name}:{line}: <{tag}> of {where} not used (read by ktmpb's "
                    f"own {entry.kind.upper()} module)")
