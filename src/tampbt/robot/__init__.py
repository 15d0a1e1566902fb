"""tampbt.robot: what the executor drives (backend protocols) and a pybullet simulation of
it (:class:`SimBackend`, :class:`SimPerception`; imported lazily, they load pybullet)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tampbt.robot.backend import (
    Observation,
    Perception,
    RobotBackend,
    SkillHandle,
    SkillState,
    SkillStatus,
)

if TYPE_CHECKING:
    from tampbt.robot.perception import SimPerception
    from tampbt.robot.sim import SimBackend


def __getattr__(name: str) -> Any:
    if name == "SimBackend":
        from tampbt.robot.sim import SimBackend

        return SimBackend
    if name == "SimPerception":
        from tampbt.robot.perception import SimPerception

        return SimPerception
    raise AttributeError(f"module 'tampbt.robot' has no attribute {name!r}")


__all__ = [
    "Observation",
    "Perception",
    "RobotBackend",
    "SimBackend",
    "SimPerception",
    "SkillHandle",
    "SkillState",
    "SkillStatus",
]
