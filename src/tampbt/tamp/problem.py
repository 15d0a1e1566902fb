"""A TAMP problem: the configuration, checked against its PDDL task and its scene.

:func:`load_tamp_problem` reads the three and refuses disagreements with a message naming
the configuration line: an unknown PDDL object, scene label, region or action; a parameter
name the action does not have; a predicate test whose arity does not fit; and an initial
state whose geometric atoms (object in region, robot at region, ...) contradict the scene.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Scene
from tampbt.scenarios import load_scene
from tampbt.tamp.config import (
    PREDICATE_TESTS,
    ActionGeometry,
    ObjectBinding,
    TampConfig,
    read_config,
)
from tampbt.tamp.gripper_check import check_gripper_actions
from tampbt.tamp.kinds import PREDICATE_TESTS as TEST_SPECS
from tampbt.tamp.kinds.base import Kind
from tampbt.task import Atom, GroundAction, PlanningTask, State, load_task


@dataclass(frozen=True)
class GeometricState:
    """What the symbolic state is derived from: object poses, what the gripper holds,
    and where the (mobile) base stands (x, y, yaw), or None for a fixed base."""

    object_poses: Mapping[str, Pose]  # by scene label
    held: str | None = None  # scene label of the grasped object
    base: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class TampProblem:
    """Configuration + PDDL task + scene, consistent with each other."""

    config: TampConfig
    task: PlanningTask
    scene: Scene

    def action_geometry(self, action: GroundAction) -> ActionGeometry:
        """The geometric description of a plan action; InputError naming it when missing."""
        geometry = self.config.actions.get(action.name)
        if geometry is None:
            raise InputError(
                f"plan action {action} has no geometric description",
                file=self.config.path,
                hint=f"add <pick|place|move|arm name=\"{action.name}\" .../> under <actions>",
            )
        return geometry

    def kind(self, geometry: ActionGeometry) -> Kind:
        """The kind of an action: built-in, or user-defined in the configuration."""
        kind = self.config.kind(geometry.kind)
        if kind is None:
            raise InputError(f"unknown action kind {geometry.kind!r}", file=self.config.path,
                             line=geometry.line)
        return kind

    def kind_template(self, kind: str) -> str | None:
        """A user-defined kind's template (the fallback when ``<kind>.xml`` is absent)."""
        user = self.config.kinds.get(kind)
        return user.template if user is not None else None

    def role_values(self, action: GroundAction) -> dict[str, str]:
        """Role -> PDDL object for a ground action (``{"object": "cola", ...}``)."""
        geometry = self.action_geometry(action)
        names = [name for name, _ in self.task.action_parameters(action.name)]
        values = dict(zip(names, action.args, strict=True))
        return {role: values[param] for role, param in geometry.roles.items()}

    def scene_label(self, pddl_object: str) -> str:
        """The scene name of a PDDL object."""
        binding = self.config.binding(pddl_object)
        if binding is None:
            raise InputError(f"PDDL object {pddl_object!r} has no scene binding",
                             file=self.config.path,
                             hint=f"add <object pddl=\"{pddl_object}\" scene=\"...\"/>")
        return binding.scene

    def base_region(self, pddl_region: str) -> str | None:
        """The scene region where the base stands to work at a PDDL region."""
        binding = self.config.binding(pddl_region)
        if binding is None:
            return None
        return binding.base_region or (binding.scene if binding.kind == "region" else None)

    def initial_geometric_state(self) -> GeometricState:
        """Object poses as in the scene file; nothing held and the base at home, unless the
        configuration's ``<start>`` says otherwise."""
        start = self.config.start
        base = self.scene.robot.mobile_base.home if self.scene.robot.mobile_base else None
        if base is not None and start is not None and start.configuration is not None:
            x, y, yaw = start.configuration[:3]
            base = (x, y, yaw)
        held = start.held if start is not None else None
        absent = start.absent if start is not None else ()
        return GeometricState({o.label: o.pose for o in self.scene.objects
                               if o.label not in absent}, held, base)

    def symbolic_state(self, geometric: GeometricState, previous: State | None = None) -> State:
        """The mapped predicates evaluated on geometry, other atoms kept from ``previous``.

        Atoms of predicates the configuration does not map (pure bookkeeping) are carried
        over from ``previous`` (default: the PDDL initial state).
        """
        mapped = set(self.config.predicates)
        base = previous if previous is not None else self.task.init
        atoms = {a for a in base.atoms if a.predicate not in mapped}
        for predicate, test in self.config.predicates.items():
            arg_types = self.task.predicates[predicate]
            domains = [self.task.objects_of_type(t) for t in arg_types]
            atoms |= {Atom(predicate, args) for args in itertools.product(*domains)
                      if self._test(test.test, args, geometric)}
        return State(frozenset(atoms))

    def advance_model(self, model: State, action: GroundAction) -> State:
        """``model`` after ``action`` ran, for the predicates the configuration does not map
        (bookkeeping nobody can perceive, e.g. ``(poured cola counter)``): the run-time
        state keeps them as the executed plan has them (mapped ones are perceived)."""
        adds, deletes = self.task.effects(model, action)
        mapped = set(self.config.predicates)
        kept = {a for a in model.atoms if a.predicate in mapped or a not in deletes}
        return State(frozenset(kept | {a for a in adds if a.predicate not in mapped}))

    def _test(self, test: str, args: tuple[str, ...], g: GeometricState) -> bool:
        spec = TEST_SPECS[test]  # the kinds' tests, as the run-time conditions use them
        roles = dict(zip(spec.roles, args, strict=True))
        bindings: dict[str, ObjectBinding] = {}
        for role, value in roles.items():
            binding = self.config.binding(value)
            if binding is None or binding.kind != role:
                return False
            bindings[role] = binding
        return spec.holds(self, bindings, roles, g)


def cross_check(config: TampConfig, task: PlanningTask, scene: Scene) -> TampProblem:
    """Cross-check configuration, task and scene (see module docstring); one check per
    part of the configuration, in this order, the first disagreement raised."""
    check_gripper_actions(config, scene)  # a pick for a robot without a gripper
    _check_bindings(config, task, scene)
    _check_predicates(config, task)
    _check_actions(config, task)
    _check_configurations(config, task)
    _check_start(config, scene)
    problem = TampProblem(config, task, scene)
    _check_initial_state(problem)
    return problem


def _error(config: TampConfig, message: str, line: int | None,
           hint: str | None = None) -> InputError:
    """An error at a line of the configuration file."""
    return InputError(message, file=config.path, line=line, hint=hint)


def _check_bindings(config: TampConfig, task: PlanningTask, scene: Scene) -> None:
    """``<objects>``: each binds a PDDL object to a scene robot, object or region."""
    robots = {r.name for r in scene.robots}
    labels = {o.label for o in scene.objects}
    regions = {r.name for r in scene.regions}
    for binding in config.objects.values():
        if binding.pddl not in task.objects:
            raise _error(config, f"unknown object {binding.pddl!r}: the PDDL problem has no "
                         "such object", binding.line,
                         "PDDL objects: " + ", ".join(sorted(task.objects)))
        known = {"robot": robots, "object": labels, "region": regions}[binding.kind]
        if binding.scene not in known:
            raise _error(config, f"scene label {binding.scene!r} not found: scene "
                         f"{scene.name!r} has no {binding.kind} of that name", binding.line,
                         f"{binding.kind}s in the scene: " + ", ".join(sorted(known)))
        if binding.base_region is not None and binding.base_region not in regions:
            raise _error(config, f"unknown region {binding.base_region!r} (base of "
                         f"{binding.pddl!r})", binding.line,
                         "regions: " + ", ".join(sorted(regions)))


def _check_predicates(config: TampConfig, task: PlanningTask) -> None:
    """``<predicates>``: each maps a declared predicate to a test of the same arity."""
    for predicate in config.predicates.values():
        if predicate.predicate not in task.predicates:
            raise _error(config, f"unknown predicate {predicate.predicate!r}: the domain does "
                         "not declare it", predicate.line)
        arity = len(PREDICATE_TESTS[predicate.test])
        if len(task.predicates[predicate.predicate]) != arity:
            raise _error(config, f"predicate {predicate.predicate!r} takes "
                         f"{len(task.predicates[predicate.predicate])} argument(s) but test "
                         f"{predicate.test!r} takes {arity}", predicate.line)


def _check_actions(config: TampConfig, task: PlanningTask) -> None:
    """``<actions>``: each describes a domain action, its roles name the action's
    parameters, and every object a grasping kind may pick has a scene label."""
    for action in config.actions.values():
        if action.name not in task.action_names:
            raise _error(config, f"unknown action {action.name!r}: the domain does not "
                         "define it", action.line, "actions: " + ", ".join(task.action_names))
        params = [name for name, _ in task.action_parameters(action.name)]
        for role, param in action.roles.items():
            if param not in params:
                raise _error(config, f"{role}={param!r}: action {action.name!r} has no such "
                             "parameter", action.line, "parameters: " + " ".join(params))
        kind = config.kind(action.kind)
        assert kind is not None, action.kind  # the reader checked it
        if not kind.grasps:
            continue
        for pddl_object in task.objects_of_type(
                dict(task.action_parameters(action.name))[action.roles["object"]]):
            if config.binding(pddl_object) is None:
                raise _error(config, f"PDDL object {pddl_object!r} can be picked but has no "
                             "scene label", action.line,
                             f"add <object pddl=\"{pddl_object}\" scene=\"...\"/>")


def _check_configurations(config: TampConfig, task: PlanningTask) -> None:
    """``<configurations>``: each configured ground action is one of the domain's
    described actions, with its arity and known objects."""
    if config.configurations is None:
        return
    for configured in config.configurations.actions.values():
        act = configured.action
        if act.name not in task.action_names or act.name not in config.actions:
            raise _error(config, f"configured action {act}: the domain has no action "
                         f"{act.name!r} with a geometric description", configured.line,
                         "actions: " + ", ".join(sorted(config.actions)))
        if len(task.action_parameters(act.name)) != len(act.args):
            raise _error(config, f"configured action {act}: {act.name!r} takes "
                         f"{len(task.action_parameters(act.name))} argument(s)",
                         configured.line)
        unknown = [a for a in act.args if a not in task.objects]
        if unknown:
            raise _error(config, f"configured action {act}: unknown object {unknown[0]!r}",
                         configured.line, "PDDL objects: " + ", ".join(sorted(task.objects)))


def _check_start(config: TampConfig, scene: Scene) -> None:
    """``<start>``: the held and absent objects exist, the configuration fits the robot."""
    start = config.start
    if start is None:
        return
    labels = {o.label for o in scene.objects}
    if start.held is not None and start.held not in labels:
        raise _error(config, f"<start held={start.held!r}>: the scene has no such object",
                     start.line, "objects: " + ", ".join(sorted(labels)))
    unknown = [label for label in start.absent if label not in labels]
    if unknown:
        raise _error(config, f"<start absent>: the scene has no object {unknown[0]!r}",
                     start.line, "objects: " + ", ".join(sorted(labels)))
    dof = len(scene.robot.joints) + (3 if scene.robot.mobile_base else 0)
    if start.configuration is not None and len(start.configuration) != dof:
        raise _error(config, f"<start configuration>: {len(start.configuration)} values, the "
                     f"robot has {dof} (base x y yaw first when mobile, then the joints)",
                     start.line)


def _check_initial_state(problem: TampProblem) -> None:
    """The PDDL initial state's mapped atoms are those the scene's geometry gives (an
    error at the problem file otherwise)."""
    config, task = problem.config, problem.task
    start = config.start
    derived = problem.symbolic_state(problem.initial_geometric_state())
    mapped = set(config.predicates)
    pddl_init = {a for a in task.init.atoms if a.predicate in mapped}
    derived_mapped = {a for a in derived.atoms if a.predicate in mapped}
    robot_at = config.robot_predicates
    mid_drive = start is not None and start.configuration is not None
    if mid_drive and robot_at and not any(a.predicate in robot_at for a in derived_mapped):
        # a <start> with the base between regions (a run's record, taken mid-drive): the
        # robot is where it last was, as execution has it (robot-at is sticky there too)
        derived_mapped |= {a for a in pddl_init if a.predicate in robot_at}
    if pddl_init == derived_mapped:
        return
    only_pddl = sorted(str(a) for a in pddl_init - derived_mapped)
    only_scene = sorted(str(a) for a in derived_mapped - pddl_init)
    parts = []
    if only_pddl:
        parts.append("the PDDL initial state says " + " ".join(only_pddl))
    if only_scene:
        parts.append("the scene says " + " ".join(only_scene))
    raise InputError(
        "PDDL and scene disagree: " + "; ".join(parts), file=str(task.problem_file),
        hint="move the object in the scene, or fix the problem's :init")


def load_tamp_problem(config_path: str) -> TampProblem:
    """Read the configuration, then its PDDL files and scene, and cross-check them."""
    config = read_config(config_path)
    task = load_task(config.domain, config.problem)
    scene = load_scene(config.scene)
    return cross_check(config, task, scene)

