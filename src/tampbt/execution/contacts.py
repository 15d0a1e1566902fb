"""Which of the robot's contacts were planned: a run is safe only when there are none else.

The simulator reports every contact of the robot's links, its platform, or the object it
holds with another body (:class:`~tampbt.robot.backend.RobotContact`). Planned are:

* touching the object of the step being executed (a Pick's object while grasping it, a
  Place's object while letting it go);
* the held object resting on a support while that step picks it up or puts it down.

Anything else (a finger on the table, the arm against a shelf, the platform in a box, the
carried object bumping another one) is an unplanned contact and makes the run a failure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tampbt.robot.backend import RobotContact
from tampbt.tamp.solution import ActionSolution


@dataclass
class UnplannedContact:
    """One episode of an unplanned contact: first and last window, deepest penetration."""

    robot_part: str
    other: str
    start: float
    end: float
    depth: float
    step: str | None  # the plan step being executed when it began

    def to_json(self) -> dict[str, object]:
        return {"robot": self.robot_part, "other": self.other, "t": round(self.start, 3),
                "until": round(self.end, 3), "depth_mm": round(self.depth * 1000, 2),
                "step": self.step}


def planned(contact: RobotContact, step: ActionSolution | None) -> bool:
    """Whether ``contact`` is one the executing ``step`` is meant to make."""
    if step is None or not step.handles:
        return False
    if contact.other_body in step.handles:
        return True
    return contact.held and contact.robot_part in step.handles and contact.resting


@dataclass
class ContactLog:
    """The unplanned contacts of a run, merged into episodes per pair of bodies."""

    episodes: list[UnplannedContact] = field(default_factory=list)
    _open: dict[tuple[str, str], UnplannedContact] = field(default_factory=dict)

    def add(self, contacts: list[RobotContact], step: ActionSolution | None,
            window_s: float) -> list[UnplannedContact]:
        """Classify one window's contacts; returns the episodes that began in it."""
        began = []
        seen = set()
        for contact in contacts:
            if planned(contact, step):
                continue
            key = (contact.robot_part, contact.other)
            seen.add(key)
            episode = self._open.get(key)
            if episode is not None and contact.time - episode.end <= window_s * 1.5:
                episode.end = contact.time
                episode.depth = max(episode.depth, contact.depth)
                continue
            episode = UnplannedContact(contact.robot_part, contact.other, contact.time,
                                       contact.time, contact.depth,
                                       step.node_name if step else None)
            self._open[key] = episode
            self.episodes.append(episode)
            began.append(episode)
        for key in set(self._open) - seen:
            del self._open[key]
        return began
