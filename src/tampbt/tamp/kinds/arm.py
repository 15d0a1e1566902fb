"""Kind ``arm``: move the arm to a named configuration.

Roles: ``robot``. Attribute: ``configuration`` (``home`` or the arm's joint values).
Motion: arm. Template ``generic.xml`` (pre- and post-conditions from the PDDL action).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tampbt.tamp.kinds.base import ActionInfeasible, Kind, MotionState, MotionTools
from tampbt.task import GroundAction

if TYPE_CHECKING:
    from tampbt.tamp.config import ActionGeometry
    from tampbt.tamp.solution import ActionSolution
    from tampbt.xmlfile import ElementReader, XmlNode


@dataclass(frozen=True)
class ArmSettings:
    """An arm action's attribute in tamp.xml: ``configuration`` (``home`` or joint values)."""

    configuration: str = "home"


def _parse(r: ElementReader, node: XmlNode) -> ArmSettings:
    return ArmSettings(node.attrib.get("configuration", "home"))


def plan(tools: MotionTools, index: int, action: GroundAction, roles: Mapping[str, str],
         geometry: ActionGeometry, g: MotionState) -> ActionSolution:
    """One arm motion to the configuration."""
    from tampbt.tamp.solution import ActionSolution

    goal = g.q.copy()
    arm = tools.world.group_indices("arm")
    own = geometry.settings if isinstance(geometry.settings, ArmSettings) else ArmSettings()
    if own.configuration == "home":
        goal[arm] = tools.home[arm]
    else:
        values = [float(v) for v in own.configuration.replace(",", " ").split()]
        if len(values) != len(arm):
            raise ActionInfeasible(action, f"configuration needs {len(arm)} values")
        goal[arm] = values
    motion = tools.connect(action, "arm", g.q, goal)
    g.q = goal
    return ActionSolution(index=index, action=action, kind="arm", object=None,
                          region=None, grasp=None, grasp_pose=None, nominal_pose=None,
                          motions=(motion,))


KIND = Kind(name="arm", required=(), optional=("robot",), attributes=("configuration",),
            parse=_parse, plan=plan, template="generic.xml", doc="arm")
