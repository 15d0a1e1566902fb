"""Kautham problem files (``<Problem>``): robots, obstacles, controls, planner, queries.

::

    <Problem name="...">
      <Robot robot="robots/freeflying/table.urdf" scale="1.0">
        <Limits name="X" min="-125" max="125"/>
        <Home X="0" Y="0" Z="50" WX="0" WY="0" WZ="1" TH="0"/>   (axis-angle, radians)
      </Robot>
      <Obstacle obstacle="obstacles/kitchen/can.urdf" scale="1"> <Home .../> </Obstacle>
      <Controls robot="controls/table_R2.cntr" obstacle="controls/boxes.cntr"/>
      <Planner><Parameters><Name>omplRRTConnect</Name>
        <Parameter name="_Max Planning Time">10.0</Parameter> ...</Parameters>
        <Queries><Query> <Init>..</Init><Goal>..</Goal><InitObs>..</InitObs> </Query>
        (or <RobotControl name= init= goal=/> <ObstacleControl name= default=/>)
      </Queries></Planner>
    </Problem>

A robot's or obstacle's name is its URDF's ``<robot name=>`` unless a ``<KauthamName
name=>`` child renames it; the control files name DOFs after it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.kautham.axis_angle import AxisAnglePose
from tampbt.kautham.controls import BaseFrame
from tampbt.kautham.resolve import attr_float, read_xml, text_floats
from tampbt.xmlfile import XmlNode

_AXES = ("X", "Y", "Z")


@dataclass(frozen=True)
class Limit:
    """``<Limits name= min= max=>`` of a base axis (world frame; equal = fixed)."""

    name: str
    min: float
    max: float
    line: int


@dataclass(frozen=True)
class KauthamBody:
    """A ``<Robot>`` or an ``<Obstacle>``: the model as written, scale, limits, Home."""

    model: str
    scale: float
    limits: tuple[Limit, ...]
    home: AxisAnglePose | None  # <Home>, axis-angle in radians
    kautham_name: str | None
    line: int
    unknown: tuple[str, ...] = ()  # child elements the importer does not map

    def base_frame(self) -> BaseFrame:
        """Limits and Home as the control mapping takes them."""
        by_name = {lim.name: (lim.min, lim.max) for lim in self.limits}
        limits = (by_name.get("X"), by_name.get("Y"), by_name.get("Z"))
        return BaseFrame(limits, self.home.pose() if self.home else Pose())


@dataclass(frozen=True)
class PlannerParameter:
    """``<Parameter name=>value</Parameter>``."""

    name: str
    value: str
    line: int


@dataclass(frozen=True)
class Planner:
    """``<Planner><Parameters>``: the planner's name and parameters."""

    name: str
    parameters: tuple[PlannerParameter, ...]
    line: int

    def parameter(self, name: str) -> PlannerParameter | None:
        """The parameter called ``name``, or None."""
        return next((p for p in self.parameters if p.name == name), None)


@dataclass(frozen=True)
class NamedControl:
    """``<RobotControl name= init= goal=/>`` or ``<ObstacleControl name= default=/>``."""

    name: str
    init: float | None
    goal: float | None
    default: float | None
    line: int


@dataclass(frozen=True)
class KauthamQuery:
    """A ``<Query>``: either format, as written."""

    init: tuple[float, ...] | None
    goal: tuple[float, ...] | None
    init_obs: tuple[float, ...] | None
    robot_controls: tuple[NamedControl, ...]
    obstacle_controls: tuple[NamedControl, ...]
    line: int

    def robot_values(self, names: tuple[str, ...], which: str, file: Path) -> tuple[float, ...]:
        """The ``which`` ('init' or 'goal') robot control values in the order of
        ``names`` (the control set's controls), from either query format."""
        direct = self.init if which == "init" else self.goal
        if direct is not None and not self.robot_controls:
            if len(direct) != len(names):
                raise InputError(f"<{which.capitalize()}> has {len(direct)} values for "
                                 f"{len(names)} robot controls", file=file, line=self.line,
                                 hint=f"one value per control: {', '.join(names)}")
            return direct
        return tuple(self._named(self.robot_controls, names, which, file))

    def obstacle_values(self, names: tuple[str, ...], file: Path) -> tuple[float, ...]:
        """The obstacle control values in the order of ``names``."""
        if self.init_obs is not None and not self.obstacle_controls:
            if len(self.init_obs) != len(names):
                raise InputError(f"<InitObs> has {len(self.init_obs)} values for "
                                 f"{len(names)} obstacle controls", file=file,
                                 line=self.line)
            return self.init_obs
        return tuple(self._named(self.obstacle_controls, names, "default", file))

    def _named(self, given: tuple[NamedControl, ...], names: tuple[str, ...], which: str,
               file: Path) -> list[float]:
        by_name = {c.name: c for c in given}
        out = []
        for name in names:
            control = by_name.get(name)
            value = getattr(control, which) if control is not None else None
            if value is None:
                raise InputError(f"the query gives no {which} value for control {name!r}",
                                 file=file, line=self.line,
                                 hint=f"add <RobotControl name={name!r} {which}=...>")
            out.append(value)
        return out


@dataclass(frozen=True)
class KauthamProblem:
    """A parsed Kautham problem file."""

    file: Path
    name: str
    robots: tuple[KauthamBody, ...]
    obstacles: tuple[KauthamBody, ...]
    robot_controls: str | None
    obstacle_controls: str | None
    controls_line: int
    planner: Planner | None
    queries: tuple[KauthamQuery, ...]
    unknown: tuple[tuple[str, int], ...] = ()  # elements the importer does not map


def _home(node: XmlNode, file: Path) -> AxisAnglePose:
    return AxisAnglePose.of([attr_float(node, k, file, 0.0)
                             for k in ("X", "Y", "Z", "WX", "WY", "WZ", "TH")])


def _body(node: XmlNode, file: Path, attribute: str) -> KauthamBody:
    model = node.attrib.get(attribute, "").strip()
    if not model:
        raise InputError(f"<{node.tag}> needs attribute {attribute!r} (the model file)",
                         file=file, line=node.line)
    limits: list[Limit] = []
    home = None
    name = None
    unknown: list[str] = []
    for child in node.children:
        if child.tag == "Limits":
            axis = child.attrib.get("name", "")
            if axis not in _AXES:
                raise InputError(f"<Limits name={axis!r}>: the name must be X, Y or Z",
                                 file=file, line=child.line)
            low, high = attr_float(child, "min", file), attr_float(child, "max", file)
            if low > high:
                raise InputError(f"<Limits name={axis!r}>: min {low:g} is above max {high:g}",
                                 file=file, line=child.line, hint="swap min and max")
            limits.append(Limit(axis, low, high, child.line))
        elif child.tag == "Home":
            home = _home(child, file)
        elif child.tag == "KauthamName":
            name = child.attrib.get("name", "").strip() or None
        else:
            unknown.append(f"<{child.tag}> (line {child.line})")
    scale = attr_float(node, "scale", file, 1.0)
    if scale <= 0:
        raise InputError(f"<{node.tag}> scale must be positive, got {scale:g}", file=file,
                         line=node.line)
    return KauthamBody(model, scale, tuple(limits), home, name, node.line, tuple(unknown))


def _named_control(node: XmlNode, file: Path) -> NamedControl:
    name = node.attrib.get("name", "").strip()
    if not name:
        raise InputError(f"<{node.tag}> needs a name", file=file, line=node.line)

    def opt(key: str) -> float | None:
        return attr_float(node, key, file) if key in node.attrib else None

    return NamedControl(name, opt("init"), opt("goal"), opt("default"), node.line)


def _query(node: XmlNode, file: Path) -> KauthamQuery:
    init = goal = init_obs = None
    robot: list[NamedControl] = []
    obstacle: list[NamedControl] = []
    for child in node.children:
        if child.tag == "Init":
            init = text_floats(child, file, "initial robot controls")
        elif child.tag == "Goal":
            goal = text_floats(child, file, "goal robot controls")
        elif child.tag == "InitObs":
            init_obs = text_floats(child, file, "obstacle controls")
        elif child.tag == "RobotControl":
            robot.append(_named_control(child, file))
        elif child.tag == "ObstacleControl":
            obstacle.append(_named_control(child, file))
        else:
            raise InputError(f"unknown element <{child.tag}> in <Query>", file=file,
                             line=child.line, hint="allowed: <Init>, <Goal>, <InitObs>, "
                             "<RobotControl>, <ObstacleControl>")
    return KauthamQuery(init, goal, init_obs, tuple(robot), tuple(obstacle), node.line)


def _planner(node: XmlNode, file: Path) -> tuple[Planner | None, tuple[KauthamQuery, ...]]:
    planner = None
    queries: list[KauthamQuery] = []
    for child in node.children:
        if child.tag == "Parameters":
            name = ""
            params: list[PlannerParameter] = []
            for p in child.children:
                if p.tag == "Name":
                    name = p.text.strip()
                elif p.tag == "Parameter":
                    params.append(PlannerParameter(p.attrib.get("name", ""), p.text.strip(),
                                                   p.line))
            if not name:
                raise InputError("<Parameters> needs a <Name> (the planner)", file=file,
                                 line=child.line, hint="e.g. <Name>omplRRTConnect</Name>")
            planner = Planner(name, tuple(params), child.line)
        elif child.tag == "Queries":
            queries += [_query(q, file) for q in child.children if q.tag == "Query"]
    return planner, tuple(queries)


def read_problem(path: Path) -> KauthamProblem:
    """Parse the Kautham problem file ``path`` (InputError with file and line)."""
    root = read_xml(path, "Kautham problem file", "Problem")
    robots: list[KauthamBody] = []
    obstacles: list[KauthamBody] = []
    robot_controls = obstacle_controls = None
    controls_line = root.line
    planner = None
    queries: tuple[KauthamQuery, ...] = ()
    unknown: list[tuple[str, int]] = []
    for child in root.children:
        if child.tag == "Robot":
            robots.append(_body(child, path, "robot"))
        elif child.tag == "Obstacle":
            obstacles.append(_body(child, path, "obstacle"))
        elif child.tag == "Controls":
            robot_controls = child.attrib.get("robot", "").strip() or None
            obstacle_controls = child.attrib.get("obstacle", "").strip() or None
            controls_line = child.line
        elif child.tag == "Planner":
            planner, queries = _planner(child, path)
        else:
            unknown.append((child.tag, child.line))
    if not robots:
        raise InputError("the problem has no <Robot>", file=path, line=root.line,
                         hint="add <Robot robot=\"model.urdf\">")
    return KauthamProblem(path, root.attrib.get("name", ""), tuple(robots), tuple(obstacles),
                          robot_controls, obstacle_controls, controls_line, planner, queries,
                          tuple(unknown))
