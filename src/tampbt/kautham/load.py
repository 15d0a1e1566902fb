"""A ktmpb configuration with everything it names read: the Kautham problem, the robot's
URDF DOFs, the control files; and the configurations its entries' controls give."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from tampbt.errors import InputError
from tampbt.kautham.controls import ControlSet, KauthamConf, configuration, read_control_set
from tampbt.kautham.dofs import RobotDofs, read_robot_dofs
from tampbt.kautham.problem import KauthamBody, KauthamProblem, read_problem
from tampbt.kautham.resolve import Resolver
from tampbt.kautham.tampconfig import FileRef, KtmpbConfig, read_tampconfig


@dataclass
class Loaded:
    """A configuration, its problem and robot, with control files read on demand."""

    config: KtmpbConfig
    problem: KauthamProblem
    robot_body: KauthamBody
    robot: RobotDofs
    resolver: Resolver
    control_sets: dict[Path, ControlSet] = field(default_factory=dict)
    others: dict[str, RobotDofs] = field(default_factory=dict)
    """The problem's other robots by Kautham name: a control file may name their DOFs."""

    @property
    def robot_name(self) -> str:
        """The robot's Kautham name (the control files' ``ROBOT/`` prefix)."""
        return self.robot_body.kautham_name or self.robot.name

    def control_set(self, ref: FileRef) -> ControlSet:
        """The control file ``ref`` names (resolved from the configuration), checked
        against the robot's DOFs."""
        path = self.resolver.resolve(ref.name, self.config.file, ref.line, "control file")
        cs = self.control_sets.get(path)
        if cs is None:
            cs = read_control_set(path)
            cs.check({**self.others, self.robot_name: self.robot})
            self.control_sets[path] = cs
        return cs

    def conf(self, ref: FileRef, values: Sequence[float], line: int, what: str) -> KauthamConf:
        """The robot's configuration for the control ``values`` (``what``, at ``line``) of
        the control file ``ref``."""
        cs = self.control_set(ref)
        if len(values) != len(cs.controls):
            raise InputError(
                f"{what}: {len(values)} control values for the {len(cs.controls)} controls of "
                f"{ref.name}", file=self.config.file, line=line,
                hint=f"one value per control: {', '.join(cs.names)}")
        return configuration(cs, values, self.robot, self.robot_body.base_frame(),
                             self.robot_name)


def load(tampconfig: Path, problem: Path | None = None,
         search: Sequence[Path] = ()) -> Loaded:
    """Read ``tampconfig`` and the problem it names (or ``problem``), and the robot's URDF."""
    config = read_tampconfig(tampconfig)
    resolver = Resolver(tuple(search), config.files.directory)
    if problem is None:
        ref = config.files.kautham
        problem = resolver.resolve(ref.name, config.file, ref.line, "Kautham problem file")
    kproblem = read_problem(problem)
    body = kproblem.robots[0]
    urdf = resolver.resolve(body.model, kproblem.file, body.line, "robot model", models=True)
    robot = read_robot_dofs(urdf, body.scale)
    others = {}
    for other in kproblem.robots[1:]:
        dofs = read_robot_dofs(resolver.resolve(other.model, kproblem.file, other.line,
                                                "robot model", models=True), other.scale)
        others[other.kautham_name or dofs.name] = dofs
    return Loaded(config, kproblem, body, robot, resolver, others=others)
