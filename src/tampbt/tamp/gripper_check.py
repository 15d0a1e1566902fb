"""Load-time check: actions that use the gripper need a robot that has one.

A pick (close the gripper) or a place (open it) configured for a robot without a
``<gripper>`` would only fail at run time, over and over ("robot has no gripper"); this
refuses it when the TAMP problem is loaded, naming the tamp.xml line of the action.
"""

from __future__ import annotations

from tampbt.errors import InputError
from tampbt.geometry.scene import Scene
from tampbt.tamp.config import ActionGeometry, TampConfig


def uses_gripper(config: TampConfig, action: ActionGeometry) -> bool:
    """Whether a configured action closes or opens the gripper: its kind declares it
    (:attr:`~tampbt.tamp.kinds.base.Kind.grasps`, ``releases``; a user-defined kind from
    its ``<gripper>`` primitives)."""
    kind = config.kind(action.kind)
    return kind is not None and kind.uses_gripper


def check_gripper_actions(config: TampConfig, scene: Scene) -> None:
    """InputError at the action's line when a gripper action runs on a gripperless robot."""
    robot = scene.robot
    if robot.gripper is not None:
        return
    for action in config.actions.values():
        if uses_gripper(config, action):
            where = f"{scene.path}:{robot.line}" if robot.line else str(scene.path)
            raise InputError(
                f"action {action.name!r} ({action.kind}) needs a gripper, but robot "
                f"{robot.name!r} has none ({where})",
                file=config.path, line=action.line,
                hint="add <gripper joints=\"...\" open=\"...\" closed=\"...\"/> to the robot "
                     "in the scene (docs/robots.md), or use a robot with a gripper")
