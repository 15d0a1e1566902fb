"""A pybullet simulation of a scene's robot: the :class:`~tampbt.robot.backend.RobotBackend`
the executor runs against when there is no real robot.

The scene is loaded by the geometry layer's own code (a
:class:`~tampbt.geometry.world.CollisionWorld` whose body factory,
:class:`~tampbt.robot.sim.physics.PhysicsBodies`, builds movable objects as dynamic bodies
and lets every body collide with every other), in its own DIRECT client. Then:

* obstacles are static, movable objects dynamic with their scene mass; a ground plane at
  z = 0 catches whatever falls;
* the arm is position controlled (``POSITION_CONTROL`` with the URDF's efforts as force
  limits and a feed-forward velocity), the fingers too, with a moderate force, the two
  jaws tied by a gear constraint while they close or open, so that they move symmetrically
  (:func:`~tampbt.robot.sim.grasp.couple_fingers`);
* a mobile base is kinematic: each physics step puts the base frame (and the platform)
  where the commanded base pose says, no wheel dynamics;
* a grasp is a fixed constraint between the end-effector link and the object, made when
  the closing fingers stop with the object between them, so it holds in fast motions.

Time passes only in :meth:`SimBackend.advance`; everything is deterministic.

``gui=True`` shows the simulation in pybullet's own window (docs/robot.md, "Desktop
window"): the physics stays in its DIRECT client, untouched, and a second, visual-only copy
of the scene in a GUI client is posed like it 30 times per simulated second, while
:meth:`SimBackend.advance` keeps to the wall clock so that a run can be watched.

The modules, one concern each (docs/robot.md, "Inside the simulation backend"):
``backend`` (:class:`SimBackend`: the clock, the step, the motor commands), ``skills``
(following a trajectory, the gripper skills), ``grasp`` (fingers, jaws' gear, the grasp
constraint), ``contacts`` (the contact monitor), ``world_control``
(:class:`SimWorldControl`), ``window`` (pybullet's window, fed a :class:`SimFrame`),
``physics`` (the engine's bodies and controls), ``settings`` (:class:`SimSettings`).
"""

from __future__ import annotations

import time

from tampbt.robot.sim.backend import SimBackend
from tampbt.robot.sim.settings import LIMIT_SLACK, SimSettings
from tampbt.robot.sim.window import (
    FRAME_HZ,
    GUI_SIZE,
    STALE_FRAME_S,
    SimFrame,
    SimWindow,
    require_display,
)
from tampbt.robot.sim.world_control import SimWorldControl

# The pacing's clock (SimBackend.step reads these at each use): package names, so that a
# test can run the pacing on its own clock.
_wall_clock = time.perf_counter
_sleep = time.sleep

__all__ = ["FRAME_HZ", "GUI_SIZE", "LIMIT_SLACK", "STALE_FRAME_S", "SimBackend", "SimFrame",
           "SimSettings", "SimWindow", "SimWorldControl", "require_display"]
