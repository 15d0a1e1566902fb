"""Inverse kinematics for an end-effector target: pybullet's damped least squares from
several seeds, clipped to the joint limits, verified by forward kinematics and checked
for collisions. A failure says whether the target is out of reach or only reachable in
collision (naming the bodies)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from tampbt.errors import PlanningError
from tampbt.geometry.bullet import joint_positions, link_state
from tampbt.geometry.pose import Pose
from tampbt.geometry.world import CollisionWorld, Contact

POSITION_TOLERANCE = 1e-3  # m
ORIENTATION_TOLERANCE = 1e-2  # rad
MAX_TARGET_M = 1e4
"""Targets beyond this (or not finite) are refused before pybullet sees them: its IK is one
C call that does not return for minutes on absurd coordinates (and cannot be interrupted)."""


def solve_ik(
    world: CollisionWorld,
    target: Pose,
    *,
    seeds: int | Sequence[Sequence[float]] = 20,
    rng_seed: int = 0,
    collision_free: bool = True,
    position_tolerance: float = POSITION_TOLERANCE,
    orientation_tolerance: float = ORIENTATION_TOLERANCE,
    restarts: int = 8,
) -> np.ndarray:
    """A full configuration (over ``world.names``) putting the end effector at ``target``.

    The base of a mobile robot stays where it is; only the arm joints move. ``seeds`` is
    a number of seeds (the current configuration first, then uniform random ones from a
    generator seeded with ``rng_seed``) or explicit arm-joint seeds. The answer is within
    the joint limits, within ``position_tolerance`` (m) and ``orientation_tolerance``
    (rad) of the target by forward kinematics, and, if ``collision_free``, free of
    collisions. Leaves the world at the answer.

    Raises :class:`PlanningError` saying why when no seed gives such a configuration.
    """
    _check_target(world, target)
    ik = _Ik(world, target, position_tolerance, orientation_tolerance)
    current = world.configuration()
    seed_list = _seeds(seeds, current[ik.arm], ik.lower, ik.upper, rng_seed)
    collisions: list[Contact] = []
    q = current.copy()
    for attempt, seed in enumerate(seed_list):
        # Null-space IK (limits as soft constraints) for every other seed: plain damped
        # least squares plus clipping can stall at a limit that the null-space variant avoids.
        world_q = ik.converge(q, seed, attempt % 2 == 1, restarts)
        if world_q is None:
            continue
        world_q = _nearest_turn(world, world_q, current, ik.arm)
        if not collision_free:
            return world_q
        found = world.collisions(world_q)
        if not found:
            return world_q
        if not collisions:
            collisions = found
    world.set_configuration(current)
    where = f"position {target.position[0]:.3f} {target.position[1]:.3f} {target.position[2]:.3f}"
    if collisions:
        bodies = "; ".join(f"{a} with {b}" for a, b in (c.names() for c in collisions[:3]))
        raise PlanningError(
            f"IK target at {where} is reachable only in collision ({bodies})",
            hint="choose another grasp or move the obstacle",
        )
    best = ik.best
    raise PlanningError(
        f"IK target at {where} is unreachable: closest approach "
        f"{best[0] * 1000:.1f} mm, {best[1]:.3f} rad after {len(seed_list)} seeds",
        hint="the target may be out of the arm's reach or outside its joint limits",
    )


def _nearest_turn(world: CollisionWorld, q: np.ndarray, near: np.ndarray,
                  arm: Sequence[int]) -> np.ndarray:
    """``q`` with each revolute arm joint whose range spans more than a turn moved by
    whole turns (the same pose) as close to ``near`` as its limits allow: an IK answer
    a turn away from where the arm is (a UR's joints span +-2 pi) would have the motion
    swing the arm once round, through whatever is beside it."""
    p, out = world.bullet, q.copy()
    joints = world.robot_model.joints
    for slot, index in zip(arm, world.robot_model.arm_joints, strict=True):
        if joints[index].type != p.JOINT_REVOLUTE:
            continue
        low, high = world.lower[slot], world.upper[slot]
        if high - low <= 2 * math.pi:
            continue
        turns = round((near[slot] - out[slot]) / (2 * math.pi))
        for k in sorted(range(turns - 1, turns + 2), key=lambda t: abs(t - turns)):
            moved = out[slot] + 2 * math.pi * k
            if low <= moved <= high:
                out[slot] = moved
                break
    world.set_configuration(out)
    return out


def _check_target(world: CollisionWorld, target: Pose) -> None:
    """PlanningError for a target pybullet must not see, or beyond the arm's reach."""
    pos_check = np.asarray(target.position, dtype=float)
    if not np.all(np.isfinite(pos_check)) or float(np.max(np.abs(pos_check))) > MAX_TARGET_M:
        raise PlanningError(
            f"IK target at position {' '.join(f'{v:g}' for v in pos_check)} is unreachable: "
            f"beyond {MAX_TARGET_M:g} m", hint="check the scene's poses and units (metres)")
    too_far = _beyond_reach(world, pos_check)
    if too_far is not None:
        raise PlanningError(
            f"IK target at position {pos_check[0]:.3f} {pos_check[1]:.3f} {pos_check[2]:.3f} "
            f"is unreachable: {too_far[0]:.3f} m from the arm's first joint, which reaches at "
            f"most {too_far[1]:.3f} m", hint="move the robot or the target closer")


def _seeds(seeds: int | Sequence[Sequence[float]], current: np.ndarray, lower: np.ndarray,
           upper: np.ndarray, rng_seed: int) -> list[np.ndarray]:
    """The arm seeds: ``seeds`` given, or the current arm configuration and random ones."""
    if isinstance(seeds, int):
        rng = np.random.default_rng(rng_seed)
        size = (max(0, seeds - 1), len(current))
        return [current, *list(rng.uniform(lower, upper, size=size))]
    return [np.asarray(s, dtype=float) for s in seeds]


class _Ik:
    """One IK problem: the arm's joints and limits in pybullet's terms, the target, the
    tolerances, and the best error (m, rad) reached so far."""

    def __init__(self, world: CollisionWorld, target: Pose, position_tolerance: float,
                 orientation_tolerance: float) -> None:
        model = world.robot_model
        self.world, self.target = world, target
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self.arm = world.group_indices("arm")
        self.lower, self.upper = world.lower[self.arm], world.upper[self.arm]
        # calculateInverseKinematics works over every movable joint, in index order.
        self.movable = model.movable_joints
        self.slots = [self.movable.index(j) for j in model.arm_joints]
        self.pos, self.orn = target.as_lists()
        info = [model.joints[j] for j in self.movable]
        self.ll = [float(i.lower_limit) for i in info]
        self.ul = [float(i.upper_limit) for i in info]
        self.jr = [max(1e-3, u - lo) for lo, u in zip(self.ll, self.ul, strict=True)]
        self.best = (float("inf"), float("inf"))

    def converge(self, q: np.ndarray, seed: np.ndarray, use_null_space: bool,
                 restarts: int) -> np.ndarray | None:
        """A configuration (``q`` with the arm moved) within the tolerances, from ``seed``
        in at most ``restarts`` IK calls, or None."""
        world, target, arm = self.world, self.target, self.arm
        p, cid, rid = world.bullet, world.client, world.robot_id
        guess = np.clip(np.asarray(seed, dtype=float), self.lower, self.upper)
        rest = joint_positions(p, cid, rid, self.movable)
        for s, v in zip(self.slots, guess, strict=True):
            rest[s] = float(v)
        for _ in range(restarts):
            world_q = q.copy()
            world_q[arm] = guess
            # IK starts from the state it sees. (Its currentPositions argument would
            # avoid the reset but then ignores the base pose.)
            world.set_configuration(world_q)
            sol = self._solve(rest, use_null_space)
            guess = np.clip(np.array([sol[s] for s in self.slots]), self.lower, self.upper)
            world_q[arm] = guess
            reached = world.end_effector_pose(world_q)
            if reached.translation_distance(target) > self.position_tolerance * 0.5 or \
                    reached.angle_distance(target) > self.orientation_tolerance * 0.5:
                guess = _refine(world, world_q, arm, self.slots, self.movable, target,
                                self.lower, self.upper)
                world_q[arm] = guess
                reached = world.end_effector_pose(world_q)
            err = (reached.translation_distance(target), reached.angle_distance(target))
            if err[0] + err[1] < self.best[0] + self.best[1]:
                self.best = err
            if err[0] <= self.position_tolerance and err[1] <= self.orientation_tolerance:
                return world_q
        return None

    def _solve(self, rest: list[float], use_null_space: bool) -> Sequence[float]:
        world = self.world
        p, cid, rid, ee = world.bullet, world.client, world.robot_id, world.robot_model.ee_link
        if use_null_space:
            return p.calculateInverseKinematics(
                rid, ee, self.pos, self.orn, lowerLimits=self.ll, upperLimits=self.ul,
                jointRanges=self.jr, restPoses=rest, maxNumIterations=200,
                residualThreshold=1e-6, physicsClientId=cid,
            )
        return p.calculateInverseKinematics(
            rid, ee, self.pos, self.orn, maxNumIterations=200, residualThreshold=1e-6,
            physicsClientId=cid,
        )


def _beyond_reach(world: CollisionWorld, target: np.ndarray) -> tuple[float, float] | None:
    """(distance, reach) when ``target`` is farther from the first arm joint than the arm
    can stretch, else None. The reach bound is the sum of the (configuration-independent)
    distances between consecutive joint frames along the chain, plus prismatic travel; it
    is only used when every movable joint on the chain is an arm joint."""
    p, cid, rid = world.bullet, world.client, world.robot_id
    model = world.robot_model
    arm_joints = list(model.arm_joints)
    chain = []
    link = model.ee_link
    while link >= 0:
        chain.append(link)
        link = model.joints[link].parent_index
    chain.reverse()
    if not arm_joints or any(j not in chain for j in arm_joints):
        return None
    first = chain.index(min(arm_joints, key=chain.index))
    points = []
    travel = 0.0
    for j in chain[first:]:
        info = model.joints[j]
        if info.type != p.JOINT_FIXED:
            if j not in arm_joints:
                return None  # a joint IK moves but the arm does not plan: no bound
            if info.type == p.JOINT_PRISMATIC:
                travel += abs(float(info.upper_limit) - float(info.lower_limit))
            points.append(np.asarray(link_state(p, cid, rid, j).frame_position))
    points.append(np.asarray(link_state(p, cid, rid, model.ee_link).frame_position))
    reach = travel + sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(points))
    distance = float(np.linalg.norm(target - points[0]))
    # Generous margin: this only has to catch targets that are plainly out of reach.
    return (distance, reach) if distance > 1.05 * reach + 0.05 else None


def _rotation_error(current: Pose, target: Pose) -> np.ndarray:
    """Axis-angle vector (world frame) rotating ``current`` onto ``target``."""
    d = target @ Pose(quaternion=current.inverse().quaternion)
    x, y, z, w = d.quaternion
    if w < 0:
        x, y, z, w = -x, -y, -z, -w
    sin_half = float(np.sqrt(x * x + y * y + z * z))
    if sin_half < 1e-12:
        return np.zeros(3)
    angle = 2.0 * np.arctan2(sin_half, w)
    return np.array([x, y, z]) / sin_half * angle


def _refine(
    world: CollisionWorld,
    q: np.ndarray,
    arm: list[int],
    slots: list[int],
    movable: list[int],
    target: Pose,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int = 40,
    damping: float = 0.02,
) -> np.ndarray:
    """Damped least squares steps with the joint limits enforced at every step: finishes
    what pybullet's solver leaves near a limit."""
    p, cid, rid = world.bullet, world.client, world.robot_id
    ee = world.robot_model.ee_link
    x = q[arm].copy()
    full = q.copy()
    for _ in range(iterations):
        full[arm] = x
        reached = world.end_effector_pose(full)
        err = np.r_[np.subtract(target.position, reached.position),
                    _rotation_error(reached, target)]
        if np.linalg.norm(err[:3]) < 1e-5 and np.linalg.norm(err[3:]) < 1e-4:
            break
        joints = joint_positions(p, cid, rid, movable)
        zeros = [0.0] * len(movable)
        lin, ang = p.calculateJacobian(rid, ee, [0, 0, 0], joints, zeros, zeros,
                                       physicsClientId=cid)
        jac = np.vstack([np.asarray(lin)[:, slots], np.asarray(ang)[:, slots]])
        step = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(6), err)
        x = np.clip(x + step, lower, upper)
    return x
