"""The TAMP configuration file: the interfacing layer between PDDL and geometry.

It says which files make the problem, which scene thing each PDDL object is, how each
predicate is tested on geometry (so perception can derive the symbolic state), and what
each action schema means geometrically. Reference: ``docs/tamp.md``. Parsing is strict;
every error names the file and line. Action parameters are matched by name
(``object="?o"``), never by position.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from tampbt.errors import read_text_file
from tampbt.tamp import kinds as registry
from tampbt.tamp.kinds.base import Kind
from tampbt.tamp.kinds.explicit import Configurations, parse_configurations
from tampbt.xmlfile import ElementReader, XmlNode, parse_xml

ObjectKind = Literal["robot", "object", "region"]
ActionKind = str
"""The name of a built-in kind (:data:`tampbt.tamp.registry.KINDS`) or of a user-defined one."""

PREDICATE_TESTS: dict[str, tuple[str, ...]] = {
    name: spec.roles for name, spec in registry.PREDICATE_TESTS.items()}
"""Geometric tests a predicate can map to, with the roles of their arguments."""

ACTION_ROLES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # kind: (required roles, optional roles)
    name: (kind.required, kind.optional) for name, kind in registry.KINDS.items()}


DEFAULT_ACTION_BUDGET_S = 20.0
"""Default ``budget`` (s) of one action's geometric search (grasps, placements, paths)."""


@dataclass(frozen=True)
class ObjectBinding:
    """A PDDL object and the scene thing it stands for."""

    pddl: str
    kind: ObjectKind
    scene: str
    base_region: str | None = None  # for regions: where a mobile base stands to reach it
    line: int | None = None


@dataclass(frozen=True)
class PredicateTest:
    """A PDDL predicate computed from geometry by ``test``."""

    predicate: str
    test: str
    line: int | None = None


@dataclass(frozen=True)
class ActionGeometry:
    """The geometric meaning of one PDDL action schema.

    ``roles`` maps a role (object, region, robot, to, from) to the PDDL parameter that
    fills it. ``settings`` holds the kind's own attributes as its module reads them (a
    frozen dataclass of that module, e.g. :class:`tampbt.tamp.kinds.pick.PickSettings`;
    None for kinds without attributes), so that a kind's attributes live in its module.
    """

    name: str
    kind: ActionKind
    roles: dict[str, str]
    settings: Any = None
    budget: float = DEFAULT_ACTION_BUDGET_S
    line: int | None = None


@dataclass(frozen=True)
class StartState:
    """Where the robot starts instead of at home with an empty hand (the problems that
    ReplanTasks writes mid-task): its configuration (all planned values: base x y yaw
    first when mobile), the scene label of the object it holds, and the grasp (the end
    effector's pose in the object frame: x y z qx qy qz qw), and the scene labels of the
    objects that are no longer in the world (``absent``: removed during a run; they keep
    their place in the scene, and planning parks them out of every motion's way)."""

    configuration: tuple[float, ...] | None = None
    held: str | None = None
    grasp: tuple[float, ...] | None = None
    line: int | None = None
    absent: tuple[str, ...] = ()


@dataclass(frozen=True)
class TampConfig:
    """A parsed TAMP configuration file (paths resolved relative to it)."""

    path: str
    domain: Path
    problem: Path
    scene: str  # scene file path or built-in scene name
    objects: dict[str, ObjectBinding]
    predicates: dict[str, PredicateTest]
    actions: dict[str, ActionGeometry]
    max_task_replans: int = 5
    seed: int = 0
    lines: dict[str, int] = field(default_factory=dict)
    start: StartState | None = None
    kinds: dict[str, Kind] = field(default_factory=dict)  # user-defined, by name
    configurations: Configurations | None = None  # explicit-configuration ground actions

    @property
    def robot_predicates(self) -> frozenset[str]:
        """Predicates that say where the robot itself is (robot-at-region tests)."""
        return frozenset(p for p, t in self.predicates.items() if t.test == "robot-at-region")

    def kind(self, name: str) -> Kind | None:
        """The action kind called ``name``: built-in, or user-defined here."""
        return registry.KINDS.get(name) or self.kinds.get(name)

    def binding(self, pddl_object: str) -> ObjectBinding | None:
        """The scene binding of a PDDL object (case-insensitive), if any."""
        return self.objects.get(pddl_object.lower())


def _resolve(base: Path, raw: str) -> Path:
    path = Path(raw)
    return path if path.is_absolute() else (base / path)


def parse_config(text: str, file: str, base_dir: Path) -> TampConfig:
    """Parse a TAMP configuration's text (see module docstring)."""
    root = parse_xml(text, file)
    r = ElementReader(file, base_dir)
    if root.tag != "tamp":
        raise r.error(root, f"the root element must be <tamp>, got <{root.tag}>")
    r.check(root, ["name", "seed", "max_task_replans"],
            ["files", "objects", "predicates", "kinds", "actions", "configurations", "start"])
    domain, problem, scene = _files(r, root, base_dir)
    objects: dict[str, ObjectBinding] = {}
    predicates: dict[str, PredicateTest] = {}
    actions: dict[str, ActionGeometry] = {}
    user_kinds = _user_kinds(r, root)
    for section in root.children:  # in file order: the first error in the file is raised
        if section.tag == "objects":
            r.check(section, [], ["robot", "object", "region"])
            for node in section.children:
                _object(r, node, objects)
        elif section.tag == "predicates":
            _predicates(r, section, predicates)
        elif section.tag == "actions":
            _actions(r, section, user_kinds, actions)
    start_node = _at_most_one(r, root, "start")
    start = _start(r, start_node) if start_node is not None else None
    configured = _at_most_one(r, root, "configurations")
    configurations = parse_configurations(r, configured) if configured is not None else None
    seed = int(r.number(root, "seed", 0, lambda v: v >= 0 and v == int(v), "a whole number"))
    replans = int(r.number(root, "max_task_replans", 5, lambda v: v >= 0 and v == int(v),
                           "a whole number"))
    return TampConfig(file, domain, problem, scene, objects, predicates, actions,
                      max_task_replans=replans, seed=seed, start=start, kinds=user_kinds,
                      configurations=configurations)


def _files(r: ElementReader, root: XmlNode, base_dir: Path) -> tuple[Path, Path, str]:
    """The one ``<files>``: the domain and problem paths (both must exist) and the scene
    (a path or a built-in scene's name)."""
    files = [c for c in root.children if c.tag == "files"]
    if len(files) != 1:
        raise r.error(root, "<tamp> needs exactly one <files domain=... problem=... scene=.../>")
    f = files[0]
    r.check(f, ["domain", "problem", "scene"], required=["domain", "problem", "scene"])
    domain = _resolve(base_dir, f.attrib["domain"])
    problem = _resolve(base_dir, f.attrib["problem"])
    for path, what in ((domain, "domain"), (problem, "problem")):
        if not path.is_file():
            raise r.error(f, f"{what} file not found: {f.attrib[what]} (looked at {path})",
                          "paths are relative to the configuration file")
    return domain, problem, _scene(r, f, base_dir)


def _predicates(r: ElementReader, section: XmlNode,
                predicates: dict[str, PredicateTest]) -> None:
    """A ``<predicates>`` section: each ``<predicate name test>`` maps a PDDL predicate
    (once) to a known geometric test."""
    r.check(section, [], ["predicate"])
    for node in section.children:
        r.check(node, ["name", "test"], required=["name", "test"])
        name = node.attrib["name"].lower()
        test = node.attrib["test"]
        if test not in PREDICATE_TESTS:
            raise r.error(node, f"unknown predicate test {test!r}",
                          "tests: " + ", ".join(PREDICATE_TESTS))
        if name in predicates:
            raise r.error(node, f"predicate {name!r} mapped twice")
        predicates[name] = PredicateTest(name, test, node.line)


def _actions(r: ElementReader, section: XmlNode, user_kinds: dict[str, Kind],
             actions: dict[str, ActionGeometry]) -> None:
    """An ``<actions>`` section: one element per PDDL action (once), named by its kind
    (built-in or from ``<kinds>``)."""
    r.check(section, [], [*ACTION_ROLES, *user_kinds])
    for node in section.children:
        action = _action(r, node, registry.KINDS.get(node.tag) or user_kinds[node.tag])
        if action.name in actions:
            raise r.error(node, f"action {action.name!r} described twice")
        actions[action.name] = action


def _at_most_one(r: ElementReader, root: XmlNode, tag: str) -> XmlNode | None:
    """The ``<tag>`` child of ``<tamp>``, or None; an error at the second one."""
    found = [c for c in root.children if c.tag == tag]
    if len(found) > 1:
        raise r.error(found[1], f"<{tag}> given twice")
    return found[0] if found else None


def _user_kinds(r: ElementReader, root: XmlNode) -> dict[str, Kind]:
    """The ``<kinds>`` section: user-defined kinds composed from primitives."""
    from tampbt.tamp.kinds.custom import parse_kind

    found: dict[str, Kind] = {}
    for section in (c for c in root.children if c.tag == "kinds"):
        r.check(section, [], ["kind"])
        for node in section.children:
            kind = parse_kind(r, node, set(registry.KINDS) | set(found))
            found[kind.name] = kind
    return found


def _start(r: ElementReader, node: XmlNode) -> StartState:
    r.check(node, ["configuration", "held", "grasp", "absent"])
    held = node.attrib.get("held") or None
    if (held is None) != ("grasp" not in node.attrib):
        raise r.error(node, "<start> gives 'held' and 'grasp' together or neither",
                      'e.g. held="drink_cola" grasp="0 0 0.1 1 0 0 0"')
    configuration = (r.floats(node, "configuration", bound=1000.0)
                     if "configuration" in node.attrib else None)
    grasp = r.floats(node, "grasp", 7, bound=1000.0) if held is not None else None
    absent = tuple(node.attrib.get("absent", "").split())
    if held is not None and held in absent:
        raise r.error(node, f"<start> holds {held!r} and says it is absent",
                      "drop it from 'absent' or from 'held'")
    return StartState(configuration, held, grasp, node.line, absent)


def _scene(r: ElementReader, files: XmlNode, base_dir: Path) -> str:
    """The scene's path, relative to the configuration (never the current directory), or a
    built-in scene's name; a missing one is an error at the <files> line."""
    from tampbt.scenarios import builtin_scene_names

    raw = files.attrib["scene"]
    path = _resolve(base_dir, raw)
    if path.is_file():
        return str(path)
    if raw in builtin_scene_names():
        return raw
    raise r.error(files, f"scene file not found: {raw} (looked at {path})",
                  "paths are relative to the configuration file; built-in scenes: "
                  + ", ".join(builtin_scene_names()))


def _object(r: ElementReader, node: XmlNode, objects: dict[str, ObjectBinding]) -> None:
    allowed = ["pddl", "scene", "base"] if node.tag == "region" else ["pddl", "scene"]
    r.check(node, allowed, required=["pddl"])
    pddl = node.attrib["pddl"].lower()
    if pddl in objects:
        raise r.error(node, f"PDDL object {node.attrib['pddl']!r} mapped twice",
                      f"first at line {objects[pddl].line}")
    kind: ObjectKind = "robot" if node.tag == "robot" else (
        "object" if node.tag == "object" else "region")
    objects[pddl] = ObjectBinding(pddl, kind, node.attrib.get("scene", node.attrib["pddl"]),
                                  node.attrib.get("base"), node.line)


def _action(r: ElementReader, node: XmlNode, kind: Kind) -> ActionGeometry:
    required, optional = kind.required, kind.optional
    extra = [*kind.attributes, "budget"]
    r.check(node, ["name", *required, *optional, *extra], required=["name", *required])
    roles = {}
    for role in (*required, *optional):
        if role in node.attrib:
            value = node.attrib[role].lower()
            if not value.startswith("?"):
                raise r.error(node, f"{role}={node.attrib[role]!r} must name a parameter of the "
                              "PDDL action, like \"?o\"")
            roles[role] = value
    return ActionGeometry(
        name=node.attrib["name"].lower(),
        kind=node.tag,
        roles=roles,
        budget=r.number(node, "budget", DEFAULT_ACTION_BUDGET_S, lambda v: 0 < v <= 3600,
                        "in (0, 3600] s"),
        line=node.line,
        settings=kind.parse(r, node),
    )


def read_config(path: str | Path) -> TampConfig:
    """Read a TAMP configuration file."""
    p = Path(path)
    return parse_config(read_text_file(p, "TAMP configuration"), str(p), p.parent.resolve())
