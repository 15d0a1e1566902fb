"""The simulation's physics engine: its bodies as built for dynamics, and the engine's own
controls (gravity, stepping, motors, constraints). The one module of the simulation that
calls pybullet on its DIRECT client (pybullet's window has its own, in ``window.py``); what
the parts ask of the bodies (joint states, contacts, poses) goes through the
:class:`~tampbt.geometry.world.CollisionWorld` that loaded them."""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from tampbt.errors import InputError
from tampbt.geometry.bullet import pybullet, quiet_fds
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body, Shape
from tampbt.geometry.world import BodyFactory, CollisionWorld

_EVERYTHING = 0xFFFF


class PhysicsBodies(BodyFactory):
    """The collision world's loading, for physics: movable objects get their mass, and
    collision groups do not filter anything (the robot's own filtered link pairs, and the
    fixed base against what it stands on, stay off).

    Its hooks run on the thread that builds the world, while it loads."""

    def collision_mask(self, group: int, mask: int) -> int:
        return _EVERYTHING

    def movable_body(self, world: CollisionWorld, body: Body) -> int | None:
        if body.mass <= 0:
            return None  # static, as planned
        p, cid = pybullet(), world.client
        if body.urdf is None:
            return _dynamic_shapes(p, cid, body)
        pos, orn = body.pose.as_lists()
        try:
            with quiet_fds():
                bid = int(p.loadURDF(body.urdf, pos, orn, useFixedBase=False,
                                     globalScaling=body.scale, physicsClientId=cid))
        except p.error:
            raise InputError(f"cannot load URDF {body.urdf}", file=world.scene.path,
                             line=body.line) from None
        p.changeDynamics(bid, -1, mass=body.mass, physicsClientId=cid)
        return bid


def _dynamic_shapes(p: ModuleType, cid: int, body: Body) -> int:
    """One rigid body of the object's shapes; its centre of mass is at the first shape's
    centre, its link frame the object frame."""
    kinds = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE}

    def geometry(s: Shape, visual: bool) -> dict[str, Any]:
        if s.kind == "box":
            return {"halfExtents": list(s.half_extents())}
        out: dict[str, Any] = {"radius": s.radius}
        if s.kind == "cylinder":
            out["length" if visual else "height"] = s.length
        return out

    shapes = body.shapes
    if len(shapes) == 1:
        s = shapes[0]
        pos, orn = s.pose.as_lists()
        col = p.createCollisionShape(kinds[s.kind], collisionFramePosition=pos,
                                     collisionFrameOrientation=orn, physicsClientId=cid,
                                     **geometry(s, False))
        vis = p.createVisualShape(kinds[s.kind], rgbaColor=list(s.rgba),
                                  visualFramePosition=pos, visualFrameOrientation=orn,
                                  physicsClientId=cid, **geometry(s, True))
    else:
        # the same shapes for both arrays; only the frame keywords are named differently
        common = {"shapeTypes": [kinds[s.kind] for s in shapes],
                  "radii": [s.radius for s in shapes],
                  "halfExtents": [list(s.half_extents()) for s in shapes],
                  "lengths": [s.length for s in shapes], "physicsClientId": cid}
        positions = [list(s.pose.position) for s in shapes]
        orientations = [list(s.pose.quaternion) for s in shapes]
        col = p.createCollisionShapeArray(collisionFramePositions=positions,
                                          collisionFrameOrientations=orientations, **common)
        vis = p.createVisualShapeArray(visualFramePositions=positions,
                                       visualFrameOrientations=orientations, **common)
    first = shapes[0].pose
    pos, orn = body.pose.as_lists()
    bid = int(p.createMultiBody(
        baseMass=body.mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=pos, baseOrientation=orn,
        baseInertialFramePosition=list(first.position),
        baseInertialFrameOrientation=list(first.quaternion), physicsClientId=cid))
    if len(shapes) > 1:
        for i, s in enumerate(shapes):
            with contextlib.suppress(p.error):
                p.changeVisualShape(bid, -1, shapeIndex=i, rgbaColor=list(s.rgba),
                                    physicsClientId=cid)
    return bid


class Physics:
    """The engine of ``world``'s client: what a simulation does to it that a collision
    world never does. All calls run on the simulation's thread (the one that steps it)."""

    def __init__(self, world: CollisionWorld) -> None:
        self._p = pybullet()
        self._cid = world.client

    def configure(self, physics_hz: float) -> None:
        """Gravity, the time step of one :meth:`step`, the solver's iterations."""
        p, cid = self._p, self._cid
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        p.setTimeStep(1.0 / physics_hz, physicsClientId=cid)
        p.setPhysicsEngineParameter(numSolverIterations=100, physicsClientId=cid)

    def add_ground(self) -> int:
        """A static ground plane at z = 0, invisible in pictures; its body id."""
        p, cid = self._p, self._cid
        ground = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        hidden = p.createVisualShape(p.GEOM_SPHERE, radius=1e-3, rgbaColor=[0, 0, 0, 0],
                                     physicsClientId=cid)  # no checkerboard in pictures
        return int(p.createMultiBody(0, ground, hidden, [0, 0, 0], physicsClientId=cid))

    def change_dynamics(self, body: int, link: int, **dynamics: float) -> None:
        """``changeDynamics`` of one link (``lateralFriction=...``, ``jointDamping=...``)."""
        self._p.changeDynamics(body, link, physicsClientId=self._cid, **dynamics)

    def step(self) -> None:
        """One physics step."""
        self._p.stepSimulation(physicsClientId=self._cid)

    def velocity(self, body: int) -> tuple[tuple[float, float, float],
                                            tuple[float, float, float]]:
        """Linear (m/s) and angular (rad/s) velocity of ``body``'s base, world frame."""
        linear, angular = self._p.getBaseVelocity(body, physicsClientId=self._cid)
        return tuple(linear), tuple(angular)

    def position_control(self, body: int, joints: Sequence[int], positions: list[float],
                         forces: list[float], position_gains: list[float],
                         velocity_gains: list[float],
                         velocities: list[float] | None = None) -> None:
        """Drive ``joints`` to ``positions`` (and ``velocities``, if given) with at most
        ``forces``, from the next step on."""
        p = self._p
        if velocities is None:
            p.setJointMotorControlArray(
                body, joints, p.POSITION_CONTROL, targetPositions=positions, forces=forces,
                positionGains=position_gains, velocityGains=velocity_gains,
                physicsClientId=self._cid)
        else:
            p.setJointMotorControlArray(
                body, joints, p.POSITION_CONTROL, targetPositions=positions,
                targetVelocities=velocities, forces=forces, positionGains=position_gains,
                velocityGains=velocity_gains, physicsClientId=self._cid)

    def add_gear(self, body: int, joint_a: int, joint_b: int, ratio: float,
                 target: float, max_force: float) -> int:
        """A gear constraint keeping ``ratio * q_a + q_b`` at ``target``; its id."""
        p, cid = self._p, self._cid
        gear = p.createConstraint(body, joint_a, body, joint_b, p.JOINT_GEAR, [0, 0, 1],
                                  [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        p.changeConstraint(gear, gearRatio=ratio, maxForce=max_force, erp=0.2,
                           relativePositionTarget=target, physicsClientId=cid)
        return int(gear)

    def add_fixed(self, parent: int, link: int, child: int, relative: Pose,
                  max_force: float) -> int:
        """A fixed constraint holding ``child``'s base inertial frame at ``relative`` in the
        inertial frame of ``parent``'s ``link``; its id."""
        p, cid = self._p, self._cid
        constraint = p.createConstraint(
            parent, link, child, -1, p.JOINT_FIXED, [0, 0, 0], list(relative.position),
            [0, 0, 0], list(relative.quaternion), [0, 0, 0, 1], physicsClientId=cid)
        p.changeConstraint(constraint, maxForce=max_force, physicsClientId=cid)
        return int(constraint)

    def remove_constraint(self, constraint: int) -> None:
        """Take a constraint away."""
        self._p.removeConstraint(constraint, physicsClientId=self._cid)


__all__ = ["Physics", "PhysicsBodies"]
