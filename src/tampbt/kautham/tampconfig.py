"""ktmpb TAMP configurations (``<Config>``): problem files, initial state, action entries.

::

    <Config>
      <Problemfiles>
        <pddldomain name="ff-domains/manipulationdomain.pddl"/>
        <pddlproblem name="ff-domains/manipulation_problem_AB"/>
        <kautham name="OMPL_RRTconnect_table_rooms_R2_ab.xml"/>
        <directory name="/demos/OMPL_geo_demos/Table_Rooms_R2/"/>
      </Problemfiles>
      <States><Initial>
        <Object name="OBJA" kthname="bigbox"> 20 70 40 1 0 0 0 </Object>  (x y z + axis-angle)
        <Robot name="ROB" controlfile="controls/table_R2.cntr"> 0.9 0.1 </Robot>
      </Initial></States>
      <Actions>
        <Pick robot="ROB" object="OBJA" region="ROOM2"> <Rob/> <Obj/> <Link/> <Cont/>
          <Regioncontrols/> <Graspcontrols grasp=/>... <Pose/> <Grasptransf grasp=/>... </Pick>
        <Place ...> ... <Poseregion/> </Place>
        <Move robot= region_from= region_to=> <Cont/> <InitControls/> <GoalControls/> </Move>
      </Actions>
    </Config>

Each action entry is matched to ground actions by its roles (the attribute NAMES: robot,
object, region; region_from and region_to for a Move), never by attribute order.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from tampbt.errors import InputError
from tampbt.kautham.axis_angle import AxisAnglePose
from tampbt.kautham.resolve import read_xml, text_floats
from tampbt.xmlfile import XmlNode

ACTION_ROLES = {
    "Pick": ("robot", "object", "region"),
    "Place": ("robot", "object", "region"),
    "Move": ("robot", "region_from", "region_to"),
}


@dataclass(frozen=True)
class FileRef:
    """A file named at a line of the configuration (resolved later)."""

    name: str
    line: int


@dataclass(frozen=True)
class ProblemFiles:
    """``<Problemfiles>``."""

    domain: FileRef
    problem: FileRef
    kautham: FileRef
    directory: str
    others: tuple[tuple[str, str, int], ...]  # (tag, name, line): e.g. graspit, unused


@dataclass(frozen=True)
class InitialObject:
    """``<Object name= kthname=> x y z ax ay az angle</Object>``."""

    name: str
    kthname: str
    start: AxisAnglePose  # where <Initial> puts it, in the Kautham problem's units
    line: int


@dataclass(frozen=True)
class InitialRobot:
    """``<Robot name= controlfile=> controls</Robot>``."""

    name: str
    control_file: FileRef
    controls: tuple[float, ...]
    line: int


@dataclass(frozen=True)
class NamedValues:
    """``<Graspcontrols grasp=>`` or ``<Grasptransf grasp=>``: a named list of numbers."""

    name: str
    values: tuple[float, ...]
    line: int


@dataclass(frozen=True)
class ActionEntry:
    """One ``<Pick>``, ``<Place>`` or ``<Move>`` entry."""

    kind: str  # Pick, Place, Move
    roles: tuple[tuple[str, str], ...]  # (role, PDDL object) as the attributes name them
    rob: int | None
    obj: str | None
    link: int | None
    cont: FileRef | None
    region_controls: tuple[float, ...] | None
    grasps: tuple[NamedValues, ...]  # Graspcontrols, tried in order
    init_controls: tuple[float, ...] | None
    goal_controls: tuple[float, ...] | None
    pose: tuple[float, ...] | None  # x y z qx qy qz qw (ktmpb's <Pose>)
    grasp_transforms: tuple[NamedValues, ...]
    pose_region: tuple[float, ...] | None
    line: int
    custom: bool = False
    """An action of ktmpb's own kind (``<Retractarm>``, ``<Approach_section>``, ...): its
    attributes are the ground action's arguments in order, its children ktmpb's."""
    unused: tuple[tuple[str, int], ...] = ()  # a custom entry's children tampbt does not read

    def role(self, name: str) -> str:
        """The PDDL object the entry gives for ``name`` (lower case)."""
        return dict(self.roles)[name]

    def key(self) -> tuple[str, tuple[str, ...]]:
        """(action, arguments by role) in lower case: the ground action it configures."""
        if self.custom:
            return (self.kind.lower(), tuple(value for _, value in self.roles))
        return (self.kind.lower(), tuple(self.role(r) for r in ACTION_ROLES[self.kind]))

    def reversed_key(self) -> tuple[str, tuple[str, ...]] | None:
        """For a Move, the ground action going the other way (usable in reverse)."""
        if self.kind != "Move":
            return None
        robot, source, target = self.key()[1]
        return ("move", (robot, target, source))


@dataclass(frozen=True)
class Defect:
    """A data defect of the original files, reported (never silently fixed)."""

    file: Path
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.message}"


@dataclass(frozen=True)
class KtmpbConfig:
    """A parsed ktmpb configuration."""

    file: Path
    files: ProblemFiles
    objects: tuple[InitialObject, ...]
    robots: tuple[InitialRobot, ...]
    actions: tuple[ActionEntry, ...]
    defects: tuple[Defect, ...]
    unknown: tuple[tuple[str, int], ...]

    def entry(self, action: str, arguments: tuple[str, ...]) -> tuple[ActionEntry, bool] | None:
        """The entry configuring the ground action (name and arguments in schema role
        order, any case) and whether it is a Move used in reverse; None if none does."""
        key = (action.lower(), tuple(a.lower() for a in arguments))
        for entry in self.actions:
            if entry.key() == key:
                return entry, False
        for entry in self.actions:
            if entry.reversed_key() == key:
                return entry, True
        return None

    def object_named(self, name: str) -> InitialObject | None:
        """The initial object with PDDL name ``name`` (any case)."""
        return next((o for o in self.objects if o.name.lower() == name.lower()), None)


def _file_ref(node: XmlNode, file: Path) -> FileRef:
    name = node.attrib.get("name")
    if name is None:
        raise InputError(f"<{node.tag}> needs attribute 'name' (the file)", file=file,
                         line=node.line)
    return FileRef(name.strip(), node.line)


def _problem_files(node: XmlNode, file: Path) -> ProblemFiles:
    refs: dict[str, FileRef] = {}
    others: list[tuple[str, str, int]] = []
    directory = ""
    for child in node.children:
        if child.tag in ("pddldomain", "pddlproblem", "kautham"):
            refs[child.tag] = _file_ref(child, file)
        elif child.tag == "directory":
            directory = child.attrib.get("name", "").strip()
        else:
            others.append((child.tag, child.attrib.get("name", ""), child.line))
    for tag in ("pddldomain", "pddlproblem", "kautham"):
        if tag not in refs:
            raise InputError(f"<Problemfiles> needs <{tag} name=...>", file=file,
                             line=node.line)
    return ProblemFiles(refs["pddldomain"], refs["pddlproblem"], refs["kautham"], directory,
                        tuple(others))


def _initial(node: XmlNode, file: Path) -> tuple[list[InitialObject], list[InitialRobot]]:
    objects: list[InitialObject] = []
    robots: list[InitialRobot] = []
    for child in node.children:
        if child.tag == "Object":
            name = child.attrib.get("name", "").strip()
            kthname = child.attrib.get("kthname", "").strip()
            if not name or not kthname:
                raise InputError("<Object> needs name= (PDDL) and kthname= (Kautham)",
                                 file=file, line=child.line)
            start = AxisAnglePose.of(text_floats(child, file, "x y z + axis-angle", 7))
            objects.append(InitialObject(name, kthname, start, child.line))
        elif child.tag == "Robot":
            name = child.attrib.get("name", "").strip()
            control = child.attrib.get("controlfile", "").strip()
            if not name or not control:
                raise InputError("<Robot> needs name= (PDDL) and controlfile=", file=file,
                                 line=child.line)
            robots.append(InitialRobot(name, FileRef(control, child.line),
                                       text_floats(child, file, "robot controls"),
                                       child.line))
        else:
            raise InputError(f"unknown element <{child.tag}> in <Initial>", file=file,
                             line=child.line, hint="allowed: <Object>, <Robot>")
    return objects, robots


def _int_text(node: XmlNode, file: Path) -> int:
    raw = node.text.strip()
    try:
        return int(raw)
    except ValueError:
        raise InputError(f"<{node.tag}> must hold an integer, got {raw!r}", file=file,
                         line=node.line) from None


_ENTRY_CHILDREN = ("Rob", "Obj", "Link", "Cont", "Regioncontrols", "Graspcontrols",
                   "InitControls", "GoalControls", "Pose", "Grasptransf", "Poseregion")


def _entry_roles(node: XmlNode, file: Path) -> tuple[tuple[str, ...], bool]:
    """The entry's roles (attribute names) and whether it is one of ktmpb's own kinds."""
    custom = node.tag not in ACTION_ROLES
    roles = tuple(node.attrib) if custom else ACTION_ROLES[node.tag]
    if custom and not roles:
        raise InputError(f"<{node.tag}> names no arguments", file=file, line=node.line,
                         hint="ktmpb's own actions give the ground action's arguments as "
                         'attributes, in order: <Retractarm robot="madar" '
                         'region_from="a" region_to="b">')
    for name in node.attrib:
        if name not in roles:
            raise InputError(f"unknown attribute {name!r} on <{node.tag}>", file=file,
                             line=node.line, hint=f"allowed: {', '.join(roles)}")
    missing = [r for r in roles if not node.attrib.get(r, "").strip()]
    if missing:
        raise InputError(f"<{node.tag}> needs attribute {missing[0]!r}", file=file,
                         line=node.line, hint=f"a {node.tag} names {', '.join(roles)}")
    return roles, custom


def _entry(node: XmlNode, file: Path) -> ActionEntry:
    roles, custom = _entry_roles(node, file)
    fields: dict[str, object] = {}
    grasps: list[NamedValues] = []
    transforms: list[NamedValues] = []
    unused: list[tuple[str, int]] = []
    for child in node.children:
        tag = child.tag
        if custom and tag not in _ENTRY_CHILDREN:
            unused.append((tag, child.line))  # read by the action's own ktmpb module
            continue
        if tag not in _ENTRY_CHILDREN:
            raise InputError(f"unknown element <{tag}> in <{node.tag}>", file=file,
                             line=child.line, hint=f"allowed: {', '.join(_ENTRY_CHILDREN)}")
        if tag == "Graspcontrols":
            grasps.append(NamedValues(child.attrib.get("grasp", "").strip(),
                                      text_floats(child, file, "grasp controls"), child.line))
        elif tag == "Grasptransf":
            transforms.append(NamedValues(child.attrib.get("grasp", "").strip(),
                                          text_floats(child, file, "x y z qx qy qz qw", 7),
                                          child.line))
        elif tag in fields:
            raise InputError(f"<{tag}> given twice in <{node.tag}>", file=file,
                             line=child.line, hint="keep one")
        elif tag in ("Rob", "Link"):
            fields[tag] = _int_text(child, file)
        elif tag == "Obj":
            fields[tag] = child.text.strip()
        elif tag == "Cont":
            fields[tag] = FileRef(child.text.strip(), child.line)
        elif tag == "Pose":
            fields[tag] = text_floats(child, file, "x y z qx qy qz qw", 7)
        else:
            fields[tag] = text_floats(child, file, tag)

    def get(tag: str) -> object:
        return fields.get(tag)

    return ActionEntry(
        node.tag, tuple((r, node.attrib[r].strip().lower()) for r in roles),
        get("Rob"), get("Obj"), get("Link"), get("Cont"),  # type: ignore[arg-type]
        get("Regioncontrols"), tuple(grasps), get("InitControls"),  # type: ignore[arg-type]
        get("GoalControls"), get("Pose"), tuple(transforms),  # type: ignore[arg-type]
        get("Poseregion"), node.line, custom, tuple(unused))  # type: ignore[arg-type]


def _defects(file: Path, objects: list[InitialObject],
             actions: list[ActionEntry]) -> list[Defect]:
    out: list[Defect] = []
    for attr in ("name", "kthname"):
        seen: dict[str, InitialObject] = {}
        for obj in objects:
            key = getattr(obj, attr).lower()
            if key in seen:
                out.append(Defect(file, obj.line, f"object {attr}={getattr(obj, attr)!r} is "
                                  f"listed twice (first at line {seen[key].line}); the first "
                                  "is used"))
            else:
                seen[key] = obj
    entries: dict[tuple[str, tuple[str, ...]], ActionEntry] = {}
    for entry in actions:
        if entry.key() in entries:
            first = entries[entry.key()]
            out.append(Defect(file, entry.line, f"<{entry.kind}> {' '.join(entry.key()[1])} "
                              f"is configured twice (first at line {first.line}); the first "
                              "is used"))
        else:
            entries[entry.key()] = entry
    return out


def pose_defects(cfg: KtmpbConfig, initial_regions: Mapping[str, str]) -> list[Defect]:
    """Pick entries whose ``<Pose>`` is not where the object starts although the PDDL puts
    it in that region at the start (``initial_regions``: object -> region, lower case):
    the pose was copied from elsewhere. Reported, not fixed."""
    out = []
    for entry in cfg.actions:
        if entry.kind != "Pick" or entry.pose is None:
            continue
        obj = cfg.object_named(entry.role("object"))
        if obj is None or initial_regions.get(entry.role("object")) != entry.role("region"):
            continue
        gap = math.dist(entry.pose[:3], obj.start.position)
        if gap > 1e-6:
            out.append(Defect(cfg.file, entry.line, f"<Pick> {' '.join(entry.key()[1])}: its "
                              f"<Pose> {' '.join(f'{v:g}' for v in entry.pose[:3])} is "
                              f"{gap:g} from where <Initial> (line {obj.line}) puts "
                              f"{obj.name} in {entry.role('region')} at the start"))
    return out


def read_tampconfig(path: Path) -> KtmpbConfig:
    """Parse the ktmpb configuration ``path`` (InputError with file and line)."""
    root = read_xml(path, "ktmpb TAMP configuration", "Config")
    files = None
    objects: list[InitialObject] = []
    robots: list[InitialRobot] = []
    actions: list[ActionEntry] = []
    unknown: list[tuple[str, int]] = []
    for child in root.children:
        if child.tag == "Problemfiles":
            files = _problem_files(child, path)
        elif child.tag == "States":
            for state in child.children:
                if state.tag == "Initial":
                    o, r = _initial(state, path)
                    objects += o
                    robots += r
                else:
                    unknown.append((state.tag, state.line))
        elif child.tag == "Actions":
            # <Pick>, <Place>, <Move>, or an action of ktmpb's own (its tag is the PDDL
            # action's name, its attributes the arguments)
            actions.extend(_entry(entry, path) for entry in child.children)
        else:
            unknown.append((child.tag, child.line))
    if files is None:
        raise InputError("the configuration has no <Problemfiles>", file=path,
                         line=root.line, hint="name pddldomain, pddlproblem and kautham")
    return KtmpbConfig(path, files, tuple(objects), tuple(robots), tuple(actions),
                      tuple(_defects(path, objects, actions)), tuple(unknown))
