"""The contact monitor: what the robot (its links, its platform) and the object it holds
touch, step by step, less how the robot is mounted (what it touches at rest before
anything moves)."""

from __future__ import annotations

from collections.abc import Callable

from tampbt.geometry.world import CollisionWorld
from tampbt.robot.backend import RobotContact
from tampbt.robot.sim.grasp import Hand
from tampbt.robot.sim.settings import SimSettings


class ContactMonitor:
    """Collects the robot's contacts between two :meth:`take` calls, one per pair with its
    deepest penetration. ``clock`` gives the simulated time a contact is first seen at.

    Every method runs on the simulation's thread: :meth:`record` after each physics step,
    :meth:`take` between steps (the executor's safety monitor, through the world control).
    """

    def __init__(self, world: CollisionWorld, hand: Hand, settings: SimSettings,
                 clock: Callable[[], float]) -> None:
        self._world = world
        self._hand = hand
        self._settings = settings
        self._clock = clock
        self._robot = world.robot_id
        self._contacts: dict[tuple[str, str], RobotContact] = {}
        self._mounted: frozenset[tuple[str, str]] = frozenset()

    def mount(self) -> None:
        """What the robot touches now, at rest before anything moves, is how it is
        mounted (a fixed base on its table, an arm on its platform): from now on not a
        contact to report. Once, after the world settled."""
        self._mounted = frozenset()
        self._contacts.clear()
        self.record()
        self._mounted = frozenset(self._contacts)
        self._contacts.clear()

    def take(self) -> list[RobotContact]:
        """Every contact of the robot (links, platform) or of the object it holds with
        another body since the last call, one per pair with its deepest penetration.
        The held object touching the robot that holds it is not reported."""
        out = list(self._contacts.values())
        self._contacts.clear()
        return out

    def record(self) -> None:
        """The contacts of the last physics step."""
        w, rid = self._world, self._robot
        grasp = self._hand.grasp
        held = grasp.body if grasp is not None else None
        points = w.contact_points(rid)
        if held is not None:
            points += w.contact_points(held)
        if not points:
            return
        names = w.body_names()
        threshold = -self._settings.contact_depth
        for c in points:
            if c.distance > threshold or (c.body_b in (rid, held) and c.body_a in (rid, held)):
                continue
            a_held = c.body_a == held
            part = grasp.label if a_held and grasp else w.link_name(rid, c.link_a) or "base"
            other_body = names.get(c.body_b, str(c.body_b))
            link = w.link_name(c.body_b, c.link_b) if c.body_b == rid else None
            other = f"{other_body}:{link}" if link else other_body
            self.add(part, a_held, other, other_body, -float(c.distance),
                     resting=a_held and float(c.normal_on_b[2]) > 0.7)

    def add(self, part: str, held: bool, other: str, other_body: str, depth: float,
            resting: bool = False) -> None:
        """A contact of robot part ``part`` (or the held object, ``held``) with ``other``
        (``other_body``, with ``:link`` for a robot link), ``depth`` deep, now."""
        key = (part, other)
        if key in self._mounted:
            return
        seen = self._contacts.get(key)
        if seen is None:
            self._contacts[key] = RobotContact(self._clock(), part, held, other, other_body,
                                               depth, resting)
        elif depth > seen.depth:
            self._contacts[key] = RobotContact(seen.time, part, held, other, other_body,
                                               depth, seen.resting and resting)

    def platform_hit(self) -> str | None:
        """The obstacle the (kinematic, static) platform penetrates deeper than
        ``base_penetration``, if any: Bullet does not collide two static bodies, so this
        asks for closest points."""
        w = self._world
        platform = w.platform
        if platform is None:
            return None
        skip = {self._robot, platform, *(w.object_body(o) for o in w.object_labels)}
        depth = -self._settings.base_penetration
        for body, name in w.body_names().items():
            if body in skip:
                continue
            if any(c.distance < depth for c in w.closest_points(platform, body, 0.0)):
                return name
        return None


__all__ = ["ContactMonitor"]
