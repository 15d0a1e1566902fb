"""The hand of the simulated robot: its fingers (and the ``<mimic>`` joints of a linkage),
the gear that ties the two jaws together while they move, and the grasp, a fixed
constraint between the end-effector link and the object held (docs/robot.md, "Gripper")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tampbt.geometry.bullet import JOINT_PRISMATIC
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld
from tampbt.robot.sim.physics import Physics
from tampbt.robot.sim.settings import SimSettings

JawPair = tuple[int, int, float, float]
"""The jaws' gear: (joint a, joint b, ratio, target), keeping ``ratio * q_a + q_b`` at the
target."""


@dataclass(frozen=True)
class Grasp:
    """An object held by a fixed constraint to the end effector."""

    label: str
    body: int
    constraint: int


class Hand:
    """The gripper of the simulation's robot: finger motors, the jaws' gear, the grasp.

    Every method runs on the simulation's thread, between physics steps (the skills call
    them as they start and as time passes; the world control when a perturbation takes the
    object away)."""

    def __init__(self, world: CollisionWorld, physics: Physics, settings: SimSettings) -> None:
        self._world = world
        self._physics = physics
        self._settings = settings
        self._robot = world.robot_id
        self.fingers = list(world.gripper_joint_indices)
        """The gripper joints (motor driven), in the gripper spec's order."""
        # Joints that follow the gripper joints (URDF <mimic>: linkage fingers); pybullet
        # does not couple them, so each is driven to follow its driver as measured.
        self._mimics = list(world.gripper_mimics)
        self.finger_links = [*self.fingers, *(m.joint for m in self._mimics)]
        """The links the gripper joints and their mimics move."""
        g = world.spec.gripper
        self.open_position = np.array(g.open if g else (), dtype=float)
        self.closed_position = np.array(g.closed if g else (), dtype=float)
        self._target = self.open_position.copy()
        self._force = g.force if g and g.force is not None else settings.gripper_force
        self._jaw_pair = couple_fingers(world, self.fingers, self.open_position,
                                        self.closed_position)
        self._jaw_gear: int | None = None  # the gear constraint, while a gripper skill runs
        self.ee_link = world.ee_link
        self.attaches = g is not None and g.attaches
        """An attach gripper: no fingers, attach and detach."""
        self._gripper_links = sorted({*world.touch_links, world.ee_link})
        self._grasp: Grasp | None = None
        self._letting_go: set[int] = set()  # released bodies the fingers may still overlap

    # ------------------------------------------------------------------ fingers

    def set_finger_friction(self) -> None:
        """The fingers' friction, once at set-up."""
        for j in self.finger_links:
            self._physics.change_dynamics(self._robot, j, lateralFriction=1.0,
                                          spinningFriction=0.01)

    def command(self) -> None:
        """Send the finger (and mimic) motor targets for the next physics step."""
        if not self.fingers:
            return
        physics, rid = self._physics, self._robot
        m = len(self.fingers)
        physics.position_control(rid, self.fingers, self._target.tolist(),
                                 forces=[self._force] * m, position_gains=[0.2] * m,
                                 velocity_gains=[1.0] * m)
        if self._mimics:
            states = self._world.joint_states(self.fingers)
            drivers = [s.position for s in states]
            k = len(self._mimics)
            # Followed in position and velocity: a velocity target of 0 would brake the
            # driver through the jaws' gear (the xArm then opened at 0.1 rad/s).
            physics.position_control(
                rid, [mm.joint for mm in self._mimics],
                [mm.value(drivers) for mm in self._mimics],
                forces=[self._force] * k, position_gains=[0.5] * k, velocity_gains=[1.0] * k,
                velocities=[mm.multiplier * states[mm.driver].velocity for mm in self._mimics])

    def drive(self, closing: bool) -> None:
        """Drive the fingers closed or open."""
        self._target = (self.closed_position if closing else self.open_position).copy()

    def hold_fingers(self) -> None:
        """Hold the fingers where they stand."""
        self._target = self.measured()

    def describe(self, positions: np.ndarray) -> str:
        """Finger positions as a message gives them: metres for a prismatic joint,
        radians for a revolute one (a Robotiq linkage's driver)."""
        kinds = [self._world.robot_model.joints[j].type for j in self.fingers]
        return ", ".join(f"{v:.4f} {'m' if k == JOINT_PRISMATIC else 'rad'}"
                         for v, k in zip(positions.tolist(), kinds, strict=True))

    def measured(self) -> np.ndarray:
        """Measured finger joint positions (empty without fingers)."""
        if not self.fingers:  # no finger joints (an attach gripper, or none)
            return np.zeros(0)
        return np.array(self._world.joint_positions(self.fingers))

    def finger_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured finger positions and velocities."""
        states = self._world.joint_states(self.fingers)
        return (np.array([s.position for s in states]),
                np.array([s.velocity for s in states]))

    @property
    def jaws_tied(self) -> bool:
        """Whether the jaws' gear is in place."""
        return self._jaw_gear is not None

    def tie_jaws(self, on: bool) -> None:
        """Put the jaws' gear in place (``on``) or take it away; only while the fingers
        move (:func:`couple_fingers` says why)."""
        if on and self._jaw_gear is None and self._jaw_pair is not None:
            joint_a, joint_b, ratio, target = self._jaw_pair
            # Bullet's gear keeps ratio * q_a + q_b at the target.
            self._jaw_gear = self._physics.add_gear(
                self._robot, joint_a, joint_b, ratio, target,
                self._settings.finger_coupling_force)
        elif not on and self._jaw_gear is not None:
            self._physics.remove_constraint(self._jaw_gear)
            self._jaw_gear = None

    # ------------------------------------------------------------------ grasp

    @property
    def grasp(self) -> Grasp | None:
        """What is held, ``None`` for nothing."""
        return self._grasp

    def object_between_fingers(self) -> str | None:
        """The object that finger links press from opposite sides: within ``grasp_gap``
        of two finger links (the links the gripper joints and their mimics move, any
        number per side) whose contact normals point against each other."""
        w, rid = self._world, self._robot
        for label in w.object_labels:
            body = w.object_body(label)
            normals: list[tuple[int, np.ndarray]] = []
            for f in self.finger_links:
                for c in w.closest_points(rid, body, self._settings.grasp_gap, link_a=f):
                    normals.append((f, np.asarray(c.normal_on_b, dtype=float)))
            if any(fa != fb and float(na @ nb) < -0.5
                   for i, (fa, na) in enumerate(normals) for fb, nb in normals[i + 1:]):
                return label
        return None

    def attach(self, label: str, lift: float = 0.0) -> None:
        """Hold ``label`` where it is relative to the end effector (raised by ``lift``):
        a fixed constraint, the finger contacts off, the fingers held where they stand."""
        w = self._world
        body = w.object_body(label)
        # the end-effector link's inertial frame (the root link's on a base-only robot)
        link_com = w.inertial_pose(self._robot, self.ee_link)
        obj_com = w.inertial_pose(body)
        obj_com = Pose((0.0, 0.0, lift), (0.0, 0.0, 0.0, 1.0)) @ obj_com
        rel = link_com.inverse() @ obj_com
        constraint = self._physics.add_fixed(self._robot, self.ee_link, body, rel,
                                             self._settings.grasp_max_force)
        # The constraint carries the object; finger contacts would only fight it. The
        # fingers stay where they stopped, around the object.
        self._set_gripper_contacts(body, enabled=False)
        self._letting_go.discard(body)
        self._target = self.measured()
        self._grasp = Grasp(label, body, constraint)

    def release(self) -> None:
        """Let go of the held object. Its contacts with the gripper come back only once no
        gripper link overlaps it any more (:meth:`restore_contacts`): the fingers that held
        it sit a little inside it (their contacts were off while it was held), and
        switching those contacts on at once kicked it out from between them (the xArm's
        box jumped 2 cm and stood tilted 18 degrees against the fingers)."""
        if self._grasp is not None:
            self._physics.remove_constraint(self._grasp.constraint)
            self._letting_go.add(self._grasp.body)
            self._grasp = None

    def release_if_holding(self, label: str) -> None:
        """:meth:`release` when ``label`` is what is held."""
        if self._grasp is not None and self._grasp.label == label:
            self.release()

    def forget(self, body: int) -> None:
        """``body`` left the world: no contacts of it to restore."""
        self._letting_go.discard(body)

    def restore_contacts(self) -> None:
        """After a physics step: the gripper's contacts with each released object that no
        gripper link (nor an attach gripper's platform) overlaps any more come back."""
        if not self._letting_go:
            return
        w, rid = self._world, self._robot
        for body in sorted(self._letting_go):
            platform = w.platform
            if not any(w.closest_points(rid, body, 0.0, link_a=link)
                       for link in self._gripper_links) and not (
                    self.attaches and platform is not None
                    and w.closest_points(platform, body, 0.0)):
                self._set_gripper_contacts(body, enabled=True)
                self._letting_go.discard(body)

    def _set_gripper_contacts(self, body: int, enabled: bool) -> None:
        w = self._world
        platform = w.platform
        if self.attaches and platform is not None:
            # what a base-only robot carries may rest against its platform (as planned)
            for link in w.link_indices(platform):
                w.set_collision_pair(platform, body, link, -1, enabled)
        for link in self._gripper_links:
            w.set_collision_pair(self._robot, body, link, -1, enabled)


def couple_fingers(world: CollisionWorld, fingers: list[int], open_position: np.ndarray,
                   closed_position: np.ndarray) -> JawPair | None:
    """The two jaws move as one mechanism, as on the real hand: two fingers that travel
    alike (a parallel gripper, one motor on a Panda or a WSG-50) as mirror images; a
    linkage with one driver and URDF ``<mimic>`` joints (the xArm) with the mimic that
    moves the opposite jaw rigidly tied to the driver.

    Jaws driven each by its own motor, pressing an object with the same saturated
    force, are in neutral balance: nothing centres the pair, so it drifts sideways with
    the object between, pushing it off its pose and tilting it, and never comes to rest
    (the KUKA's revolute fingers took the whole gripper timeout and left the box tilted
    11 degrees; on the xArm the driver's jaw, arriving first, pushed the box 1 cm). A
    gear constraint between the two joints keeps the closing symmetric: the object is
    centred between the jaws and they stop on it. One gear only: Bullet locks a body
    with two of them, and holds ratios of +-1 only against the motors; a hand that fits
    none of these stays as it is.

    Returns the gear's (joint a, joint b, ratio, target), ``None`` for none. The gear is
    in place only while the fingers close or open (:meth:`Hand.tie_jaws`): a constraint
    costs every physics step (29% of an idle bartender step), and open or holding
    fingers stand still."""
    mimics = world.gripper_mimics
    moving = [i for i in range(len(fingers))
              if abs(open_position[i] - closed_position[i]) > 1e-9]
    pair: JawPair | None = None
    if len(moving) == 2:
        a, b = moving
        travel_a = open_position[a] - closed_position[a]
        travel_b = open_position[b] - closed_position[b]
        if abs(abs(travel_a) - abs(travel_b)) <= 1e-6 * max(abs(travel_a), abs(travel_b)):
            ratio = -float(np.sign(travel_a * travel_b))
            pair = (fingers[a], fingers[b], ratio,
                    ratio * float(open_position[a]) + float(open_position[b]))
    elif len(moving) == 1 and mimics:
        driver = fingers[moving[0]]
        joints = world.robot_model.joints
        info = joints[driver]
        parent, origin = info.parent_index, np.asarray(info.parent_frame_position,
                                                       dtype=float)
        # The opposite jaw's driven joint: a mimic hanging on the same link as the
        # driver, the farthest from it (the inner knuckles sit beside their outer one).
        siblings = []
        for m in mimics:
            mi = joints[m.joint]
            if (m.driver == moving[0] and mi.parent_index == parent
                    and abs(abs(m.multiplier) - 1.0) < 1e-9):
                offset = np.asarray(mi.parent_frame_position) - origin
                siblings.append((float(np.linalg.norm(offset)), m))
        if siblings:
            far = max(siblings, key=lambda sm: sm[0])[1]
            pair = (driver, far.joint, -far.multiplier, far.offset)
    return pair


__all__ = ["Grasp", "Hand", "JawPair", "couple_fingers"]
