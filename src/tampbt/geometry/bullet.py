"""Access to pybullet without its chatter: one DIRECT client per owner, quiet loading;
and pybullet's answers with named fields (``joint_info(...).lower_limit``, not ``[8]``).

pybullet prints a build banner on import and warnings while parsing URDFs straight to
the C file descriptors; the CLI promises clean stdout (``--json``) and one-line errors on
stderr, so both descriptors are silenced around those calls.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator, Sequence
from types import ModuleType
from typing import NamedTuple

_pybullet: ModuleType | None = None


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """Redirect the process's stdout and stderr file descriptors to /dev/null."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = (os.dup(1), os.dup(2))
    except OSError:  # no real descriptors (embedded interpreter): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def pybullet() -> ModuleType:
    """The pybullet module, imported without its banner."""
    global _pybullet
    if _pybullet is None:
        if "pybullet" in sys.modules:
            import pybullet as module
        else:
            with quiet_fds():
                import pybullet as module
        _pybullet = module
    return _pybullet


def connect() -> int:
    """A new DIRECT-mode physics client id (not a shared GUI, not global state)."""
    p = pybullet()
    with quiet_fds():
        return int(p.connect(p.DIRECT))


# ---------------------------------------------------------------------------- named fields
# pybullet answers queries with plain tuples; these name their fields (pybullet quickstart
# guide order) so that callers say ``info.lower_limit``, not ``info[8]``.


JOINT_PRISMATIC = 1  # pybullet.JOINT_PRISMATIC (a constant of its C API)


class JointInfo(NamedTuple):
    """One joint of a body, as ``getJointInfo`` gives it (names decoded)."""

    joint_index: int
    name: str
    type: int
    q_index: int
    u_index: int
    flags: int
    damping: float
    friction: float
    lower_limit: float
    upper_limit: float
    max_force: float
    max_velocity: float
    link_name: str
    axis: tuple[float, float, float]
    parent_frame_position: tuple[float, float, float]
    parent_frame_orientation: tuple[float, float, float, float]
    parent_index: int


class LinkState(NamedTuple):
    """A link's frames, as ``getLinkState`` gives them (world coordinates)."""

    com_position: tuple[float, float, float]
    com_orientation: tuple[float, float, float, float]
    inertial_position: tuple[float, float, float]  # inertial frame in the link frame
    inertial_orientation: tuple[float, float, float, float]
    frame_position: tuple[float, float, float]  # the URDF link frame
    frame_orientation: tuple[float, float, float, float]


class ContactPoint(NamedTuple):
    """One point of ``getContactPoints`` or ``getClosestPoints``."""

    flag: int
    body_a: int
    body_b: int
    link_a: int
    link_b: int
    position_on_a: tuple[float, float, float]
    position_on_b: tuple[float, float, float]
    normal_on_b: tuple[float, float, float]
    distance: float  # negative: penetration depth
    normal_force: float
    lateral_friction_1: float
    lateral_friction_dir_1: tuple[float, float, float]
    lateral_friction_2: float
    lateral_friction_dir_2: tuple[float, float, float]


class JointState(NamedTuple):
    """One joint's state, as ``getJointStates`` gives it."""

    position: float
    velocity: float
    reaction_forces: tuple[float, float, float, float, float, float]
    motor_torque: float


CONTACT_DISTANCE = ContactPoint._fields.index("distance")
"""Index of the distance in a raw contact tuple, for the collision checker's hot loop (a
named tuple per contact would cost there)."""

_POSITION = 0  # of a getJointState(s) tuple
_VELOCITY = 1


def joint_info(p: ModuleType, client: int, body: int, joint: int) -> JointInfo:
    """``getJointInfo`` with named fields."""
    raw = p.getJointInfo(body, joint, physicsClientId=client)
    return JointInfo._make((raw[0], raw[1].decode(), *raw[2:12], raw[12].decode(), *raw[13:17]))


def joint_infos(p: ModuleType, client: int, body: int) -> tuple[JointInfo, ...]:
    """Every joint of ``body``, by index."""
    return tuple(joint_info(p, client, body, j)
                 for j in range(p.getNumJoints(body, physicsClientId=client)))


def link_state(p: ModuleType, client: int, body: int, link: int) -> LinkState:
    """``getLinkState`` (forward kinematics computed) with named fields."""
    raw = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
    return LinkState(*raw[:6])


def contact_points(p: ModuleType, client: int, **selection: int) -> list[ContactPoint]:
    """``getContactPoints(**selection)`` (``bodyA``, ``linkIndexA``, ...) with named fields."""
    return [ContactPoint(*c) for c in p.getContactPoints(physicsClientId=client, **selection)]


def closest_points(p: ModuleType, client: int, body_a: int, body_b: int, distance: float,
                   **selection: int) -> list[ContactPoint]:
    """``getClosestPoints`` (points within ``distance``) with named fields."""
    return [ContactPoint(*c) for c in p.getClosestPoints(body_a, body_b, distance,
                                                         physicsClientId=client, **selection)]


def joint_states(p: ModuleType, client: int, body: int,
                 joints: Sequence[int]) -> list[JointState]:
    """States of ``joints`` of ``body`` (``getJointStates``) with named fields."""
    return [JointState(*s) for s in p.getJointStates(body, joints, physicsClientId=client)]


def joint_positions(p: ModuleType, client: int, body: int, joints: Sequence[int]) -> list[float]:
    """Positions of ``joints`` of ``body`` (``getJointStates``)."""
    return [s[_POSITION] for s in p.getJointStates(body, joints, physicsClientId=client)]


def joint_velocities(p: ModuleType, client: int, body: int,
                     joints: Sequence[int]) -> list[float]:
    """Velocities of ``joints`` of ``body`` (``getJointStates``)."""
    return [s[_VELOCITY] for s in p.getJointStates(body, joints, physicsClientId=client)]


Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]


def base_link_name(p: ModuleType, client: int, body: int) -> str:
    """Name of ``body``'s base link (``getBodyInfo``'s first field)."""
    return str(p.getBodyInfo(body, physicsClientId=client)[0].decode())


def base_mass(p: ModuleType, client: int, body: int) -> float:
    """Mass of ``body``'s base link (``getDynamicsInfo`` field 0; 0 for a static body)."""
    return float(p.getDynamicsInfo(body, -1, physicsClientId=client)[0])


def base_inertial_frame(p: ModuleType, client: int, body: int) -> tuple[Vector3, Quaternion]:
    """(position, orientation) of the base's inertial frame in its link frame
    (``getDynamicsInfo`` fields 3 and 4)."""
    dyn = p.getDynamicsInfo(body, -1, physicsClientId=client)
    return tuple(dyn[3]), tuple(dyn[4])
