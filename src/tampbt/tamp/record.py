"""Records of a TAMP problem: the files that plan it again on their own, written from its
typed values (the task from a state, the scene, the configuration).

A record folder holds ``domain.pddl`` (the domain as read, in tampbt's layout),
``problem.pddl`` (the task from the given state), ``scene.xml``
(:func:`~tampbt.geometry.scene_writer.scene_xml`) and ``tamp.xml``
(:func:`~tampbt.tamp.config_writer.config_xml`) pointing at the three, model paths written
so that they resolve from the folder. ``tampbt plan -o OUT`` writes one of what it planned
(``OUT/record/``), and every task replanning of a run one of the world it planned from
(``RUN/replan-N/``).
"""

from __future__ import annotations

from pathlib import Path

from tampbt.geometry.scene import Scene
from tampbt.geometry.scene_writer import scene_xml
from tampbt.tamp.config import StartState, TampConfig
from tampbt.tamp.config_writer import config_xml
from tampbt.task import PlanningTask, State, problem_text

RECORD_FILES = ("domain.pddl", "problem.pddl", "scene.xml", "tamp.xml")
"""The files of a record, in the order they are written."""


def record_texts(task: PlanningTask, state: State, scene: Scene, config: TampConfig,
                 folder: Path, *, start: StartState | None = None,
                 comment: str | None = None) -> dict[str, str]:
    """The texts of a record in ``folder`` (file name -> text, :data:`RECORD_FILES`):
    ``task`` from ``state``, ``scene`` and ``config`` (its ``<start>`` replaced by
    ``start`` when given). ``comment`` heads the problem (why and when it was written)."""
    folder = Path(folder)
    return {
        "domain.pddl": task.domain_text,
        "problem.pddl": problem_text(task, state, comment=comment),
        "scene.xml": scene_xml(scene, relative_to=folder),
        "tamp.xml": config_xml(config, domain=folder / "domain.pddl",
                               problem=folder / "problem.pddl", scene=folder / "scene.xml",
                               relative_to=folder, start=start),
    }
