"""The simulation's tuning, shared by all its parts."""

from __future__ import annotations

from dataclasses import dataclass

LIMIT_SLACK = 0.01
"""rad or m: a measured joint this far beyond a limit is reported at the limit."""


@dataclass(frozen=True)
class SimSettings:
    """Tuning of :class:`~tampbt.robot.sim.SimBackend` (SI units; rad for joints)."""

    tracking_tolerance: float = 0.15  # a tracked joint this far from the reference: FAILED
    goal_tolerance: float = 0.01  # every tracked joint this close to the end: SUCCEEDED
    settle_time: float = 1.0  # after the duration, to get within goal_tolerance
    base_start_tolerance: float = 0.05  # m, rad: the kinematic base does not jump
    base_penetration: float = 0.01  # the platform this deep in an obstacle: FAILED
    contact_depth: float = 0.0005  # a penetration this deep (m) counts as a contact
    position_gain: float = 0.3  # arm POSITION_CONTROL gains
    velocity_gain: float = 1.0
    gripper_force: float = 20.0  # N per finger
    grasp_gap: float = 0.004  # an object this close to both stopped fingers is grasped
    gripper_timeout: float = 2.0
    grasp_max_force: float = 500.0  # N, of the grasp constraint
    finger_coupling_force: float = 1000.0  # of the gear that ties the two jaws together
    object_friction: float = 0.9  # lateral friction of movable objects
    initial_settle_time: float = 0.5  # s of physics before time starts at 0


__all__ = ["LIMIT_SLACK", "SimSettings"]
