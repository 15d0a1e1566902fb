"""Behavior tree generation: a TAMP solution -> BehaviorTree.CPP XML files.

Structure (fixed; the XML itself comes from the templates, see :mod:`templates_io`)::

    main.xml          MainTree -> SubTree TaskLevelBehavior
                      TaskLevelBehavior: ReactiveSequence[
                          Fallback task_precondition[PlanConsistent, ReplanTasks],
                          Fallback task_postcondition[GoalReached, SubTree ExecuteActionPlan]]
    execute_plan.xml  ExecuteActionPlan: ReactiveSequence[SubTree MOVE1 (_successIf
                      "plan_step > 1"), SubTree PICK2 (_successIf "plan_step > 2"), ...]
    actions/PICK2.xml one Action Level Behavior per plan step:
                      Sequence[Fallback precondition[PRE, ReplanMotion],
                               Fallback postcondition[POST, Sequence <kind>[motions]]]

Everything is checked (trees instantiated with the catalogue's declaration-only nodes)
before anything is written, and the output folder is written through a temporary folder,
so a failure never leaves half-written output.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.atomic import folder_beside
from tampbt.bt import BUILTIN_IDS, Document, Factory, NodeKind, input_port, output_port
from tampbt.bt.factory import model_name_error
from tampbt.bt.xml_writer import write_document
from tampbt.errors import InputError, TampbtError
from tampbt.generate.nodes import NODES, register_declaration, register_nodes
from tampbt.generate.templates_io import (
    EXECUTE_PLAN_TEMPLATE,
    KIND_TEMPLATES,
    TASK_LEVEL_TEMPLATE,
    TemplateSet,
    step_template,
)
from tampbt.interrupts import deferred_interrupts
from tampbt.task.model import GroundAction

if TYPE_CHECKING:
    from tampbt.geometry.pose import Pose
    from tampbt.tamp.solution import ActionSolution, TampSolution
    from tampbt.task.problem import PlanningTask

MAIN_FILE = "main.xml"
EXECUTE_PLAN_FILE = "execute_plan.xml"
ACTIONS_DIR = "actions"
MAIN_TREE_ID = "MainTree"
TASK_LEVEL_ID = "TaskLevelBehavior"
EXECUTE_PLAN_ID = "ExecuteActionPlan"
#: The blackboard key PlanConsistent writes and the ``_successIf`` gates read.
PLAN_STEP_KEY = "plan_step"

#: Every ``${...}`` placeholder of Action Level templates (``arg_<param>`` besides).
ACTION_PLACEHOLDERS = ("tree_id", "step", "action", "action_name", "kind", "object", "region",
                       "from_region", "grasp", "pose", "preconditions", "effects")
#: Placeholders of the Task Level and Execute ActionPlan templates.
PLAN_PLACEHOLDERS = ("plan_length",)


class OutputError(TampbtError):
    """The output folder cannot be written."""


@dataclass(frozen=True)
class GeneratedTrees:
    """What :func:`generate_trees` wrote: ``main`` is the entry point."""

    out_dir: Path
    main: Path
    files: tuple[Path, ...]


# ---------------------------------------------------------------------------- values


def pose_string(pose: Pose) -> str:
    """``"x y z qx qy qz qw"`` with every float in its shortest exact (``repr``) form."""
    return " ".join(repr(float(v)) for v in (*pose.position, *pose.quaternion))


def ground_conditions(task: PlanningTask, action: GroundAction) -> tuple[str, str]:
    """``(preconditions, effects)`` of a ground action as ``StateHolds`` literal strings.

    A precondition that is not a conjunction of literals, or effects with conditions or
    quantifiers, are given as the ground action itself (``"(act a b)"``), meaning "the
    action's precondition holds" / "its effects hold" (the executor checks them with the
    task's semantics).
    """
    params = task.action_parameters(action.name)
    if len(params) != len(action.args):
        raise InputError(f"{action}: '{action.name}' takes {len(params)} argument(s)",
                         file=task.domain_file)
    pre_literals = task.conjunctive_precondition(action)
    effect_literals = task.unconditional_effects(action)
    pre = None if pre_literals is None else [str(lit) for lit in pre_literals]
    effects = None if effect_literals is None else [str(lit) for lit in effect_literals]
    whole = str(action)
    pre_text = " ".join(dict.fromkeys(pre)) if pre is not None else whole
    eff_text = " ".join(dict.fromkeys(effects)) if effects is not None else whole
    return pre_text, eff_text


def step_values(step: ActionSolution, solution: TampSolution,
                task: PlanningTask | None = None) -> dict[str, str]:
    """The ``${...}`` values of one plan step (absent keys: the step has no such value)."""
    action = step.action
    values = {"tree_id": step.node_name, "step": str(step.index), "action": str(action),
              "action_name": action.name, "kind": step.kind}
    for key, value in (("object", step.object), ("region", step.region),
                       ("grasp", step.grasp)):
        if value is not None:
            values[key] = value
    if step.nominal_pose is not None:
        values["pose"] = pose_string(step.nominal_pose)
    # The base region the robot is in when the step starts: the last move's target.
    values["from_region"] = ""
    for earlier in solution.steps:
        if earlier.index >= step.index:
            break
        if earlier.base_goal:
            values["from_region"] = earlier.base_goal
    if task is not None:
        values["preconditions"], values["effects"] = ground_conditions(task, action)
        for (var, _type), arg in zip(task.action_parameters(action.name), action.args,
                                     strict=False):
            values["arg_" + var.lstrip("?").replace("-", "_")] = arg
    return values


def motion_elements(step: ActionSolution) -> list[ET.Element]:
    """The nodes that execute a step's motions, in order (``AlwaysSuccess`` if none); each
    names its step, and the last says it is the last."""
    out = []
    obj = step.object or ""
    index = str(step.index)
    for motion in step.motions:
        if motion.group == "gripper":
            if motion.name == "close":
                out.append(ET.Element("CloseGripper", {"name": "close_gripper", "object": obj,
                                                       "step": index}))
            elif motion.name == "open":
                out.append(ET.Element("OpenGripper", {"name": "open_gripper", "object": obj,
                                                      "step": index}))
            else:
                raise InputError(f"{step.node_name}: unknown gripper command {motion.name!r}",
                                 hint="gripper motions are 'open' or 'close'")
        elif motion.trajectory is None:
            raise InputError(f"{step.node_name}: motion {motion.name!r} ({motion.group}) has "
                             "no trajectory")
        else:
            out.append(ET.Element("FollowTrajectory", {
                "name": motion.name, "trajectory": motion.trajectory.encode(), "step": index}))
    if not out:
        out.append(ET.Element("AlwaysSuccess", {"name": "no_motion"}))
    else:
        out[-1].set("last", "true")
    return out


def plan_step_elements(solution: TampSolution) -> list[ET.Element]:
    """The indexed SubTrees of Execute ActionPlan: a step already done is skipped
    (``_successIf``, checked when it would start); a running step is halted when the
    monitor moves beyond its own effects (``_while``: someone else did later steps too).
    Its own effects (plan_step = i + 1) let it finish its last motions (lift, retreat)."""
    return [ET.Element("SubTree", {"ID": s.node_name, "name": s.node_name, "_autoremap": "true",
                                   "_successIf": f"{PLAN_STEP_KEY} > {s.index}",
                                   "_while": f"{PLAN_STEP_KEY} <= {s.index + 1}"})
            for s in solution.steps]


# ---------------------------------------------------------------------------- checks


def _check_solution(solution: TampSolution, templates: TemplateSet) -> None:
    if len(solution.steps) != len(solution.plan):
        raise InputError(f"the solution has {len(solution.steps)} step(s) for a plan of "
                         f"{len(solution.plan)} action(s)", file=solution.config_path)
    names: set[str] = set()
    missing: list[str] = []
    for position, (step, planned) in enumerate(zip(solution.steps, solution.plan,
                                                   strict=True), start=1):
        if step.index != position or step.action != planned:
            raise InputError(f"solution step {position} is {step.index}: {step.action}, but "
                             f"the plan's step {position} is {planned}",
                             file=solution.config_path)
        error = model_name_error(step.node_name)
        if error is not None or step.node_name in (MAIN_TREE_ID, TASK_LEVEL_ID,
                                                   EXECUTE_PLAN_ID):
            raise InputError(f"step {step.index}: {step.node_name!r} cannot be a tree ID"
                             + (f" ({error})" if error else ""))
        if step.node_name in names:
            raise InputError(f"two plan steps are both called {step.node_name}")
        names.add(step.node_name)
        if step_template(templates, step.kind, step.template) is None:
            missing.append(f"'{step.kind}' (step {step.node_name}: {step.action})")
    if missing:
        kinds = ", ".join(missing)
        raise InputError(
            f"no Action Level Behavior template for action kind {kinds}",
            file=solution.config_path,
            hint=f"add <kind>.xml to the templates folder; built-in kinds: "
                 f"{', '.join(KIND_TEMPLATES)}")


def _check_nodes(doc: Document, source: str) -> None:
    """Every node of a template is a built-in, a catalogue node or declared in its model.

    Nodes written in the explicit syntax (``<Action ID="X"/>``) are turned into the compact
    one: BehaviorTree.CPP 4.7-4.10 fails to load ``<Condition ID=...>`` directly under a
    ReactiveSequence.
    """
    for tree in doc.trees.values():
        for n in tree.root.walk():
            n.explicit = None
            if n.subtree_id is not None or n.id in BUILTIN_IDS or n.id in NODES:
                continue
            if n.id in doc.node_models:
                continue
            raise InputError(f"node '{n.id}' is neither a built-in nor in the node catalogue",
                             file=source, line=n.line,
                             hint="declare it in the template's <TreeNodesModel> or use one "
                                  "of: " + ", ".join(NODES))


def _checking_factory(doc: Document) -> Factory:
    """Catalogue declarations plus stand-ins for nodes declared only by user templates."""
    factory = Factory()
    register_nodes(factory)
    for node_id, model in doc.node_models.items():
        if node_id in factory.manifests:
            continue
        kind = NodeKind.CONDITION if model.kind is NodeKind.CONDITION else NodeKind.ACTION
        ports = [input_port(p.name) if p.direction == "input" else output_port(p.name)
                 for p in model.ports]
        register_declaration(factory, node_id, kind, ports)
    return factory


# ---------------------------------------------------------------------------- documents


@dataclass
class GeneratedDocuments:
    """The generated trees, per output file (relative path -> document, main first)."""

    files: dict[str, Document]
    factory: Factory

    def merged(self) -> Document:
        """Every tree in one document (main tree: MainTree)."""
        doc = Document(main_tree_id=MAIN_TREE_ID)
        for part in self.files.values():
            doc.trees.update(part.trees)
            doc.node_models.update(part.node_models)
            doc.subtree_models.update(part.subtree_models)
        doc.main_tree_id = MAIN_TREE_ID
        return doc


def _plan_values(solution: TampSolution) -> dict[str, str]:
    return {"plan_length": str(len(solution.steps))}


def _expect_trees(doc: Document, expected: list[str], source: str) -> None:
    found = list(doc.trees)
    if sorted(found) != sorted(expected):
        raise InputError(f"the template defines tree(s) {', '.join(found) or 'none'}; "
                         f"expected {', '.join(expected)}", file=source,
                         hint="keep the tree IDs of the built-in template (${tree_id} in "
                              "Action Level templates)")


def action_document(step: ActionSolution, solution: TampSolution,
                    task: PlanningTask | None = None, *,
                    templates_dir: str | Path | None = None,
                    templates: TemplateSet | None = None,
                    overrides: dict[str, str] | None = None) -> Document:
    """The Action Level Behavior of one step (tree ID ``step.node_name``), e.g. to replace
    a subtree after ReplanMotion; ``overrides`` replaces template values (a step replanned
    from where the robot stopped has ``from_region=""``: it starts anywhere)."""
    templates = templates or TemplateSet(templates_dir)
    name = step_template(templates, step.kind, step.template)
    if name is None:
        raise InputError(f"no Action Level Behavior template for action kind '{step.kind}' "
                         f"(step {step.node_name}: {step.action})",
                         hint="add <kind>.xml to the templates folder; built-in kinds: "
                              + ", ".join(KIND_TEMPLATES))
    values = step_values(step, solution, task) | (overrides or {})
    known = [*ACTION_PLACEHOLDERS]
    doc = templates.expand(name, values, known, {"Motions": motion_elements(step)},
                           what=f"step {step.node_name} ({step.action})")
    _expect_trees(doc, [step.node_name], templates.source(name))
    _check_nodes(doc, templates.source(name))
    return doc


def build_documents(solution: TampSolution, task: PlanningTask | None = None, *,
                    templates_dir: str | Path | None = None) -> GeneratedDocuments:
    """All generated trees as documents (nothing written), checked by instantiating them
    with the catalogue's declaration-only nodes."""
    templates = TemplateSet(templates_dir)
    _check_solution(solution, templates)
    plan_values = _plan_values(solution)
    files: dict[str, Document] = {}

    main = templates.expand(TASK_LEVEL_TEMPLATE, plan_values, PLAN_PLACEHOLDERS)
    _expect_trees(main, [MAIN_TREE_ID, TASK_LEVEL_ID], templates.source(TASK_LEVEL_TEMPLATE))
    _check_nodes(main, templates.source(TASK_LEVEL_TEMPLATE))
    main.main_tree_id = MAIN_TREE_ID
    files[MAIN_FILE] = main

    plan = templates.expand(EXECUTE_PLAN_TEMPLATE, plan_values, PLAN_PLACEHOLDERS,
                            {"PlanSteps": plan_step_elements(solution)})
    _expect_trees(plan, [EXECUTE_PLAN_ID], templates.source(EXECUTE_PLAN_TEMPLATE))
    _check_nodes(plan, templates.source(EXECUTE_PLAN_TEMPLATE))
    plan.main_tree_id = None
    files[EXECUTE_PLAN_FILE] = plan

    for step in solution.steps:
        doc = action_document(step, solution, task, templates=templates)
        doc.main_tree_id = None
        files[f"{ACTIONS_DIR}/{step.node_name}.xml"] = doc

    generated = GeneratedDocuments(files, Factory())
    merged = generated.merged()
    generated.factory = _checking_factory(merged)
    generated.factory.create_tree_from_document(merged)  # raises InputError if it would not load
    return generated


def build_document(solution: TampSolution, task: PlanningTask | None = None, *,
                   templates_dir: str | Path | None = None) -> Document:
    """Every generated tree in one :class:`~tampbt.bt.Document` (main tree ``MainTree``),
    ready for ``factory.create_tree_from_document``."""
    return build_documents(solution, task, templates_dir=templates_dir).merged()


def generate_text(solution: TampSolution, task: PlanningTask | None = None, *,
                  single_file: bool = False, format: int = 4,
                  templates_dir: str | Path | None = None) -> dict[str, str]:
    """The generated XML files in memory: relative POSIX path -> text, ``main.xml`` first.

    Each file carries a TreeNodesModel of the custom nodes it uses and the SubTrees it
    defines; ``main.xml`` includes the others (or, with ``single_file``, holds everything).
    ``format`` is BehaviorTree.CPP's XML format, 4 (default) or 3.
    """
    if format not in (3, 4):
        raise InputError(f"unsupported BT XML format {format}", hint="use 4 (default) or 3")
    generated = build_documents(solution, task, templates_dir=templates_dir)
    manifests, builtin = generated.factory.manifests, generated.factory.builtin_ids

    def write(doc: Document) -> str:
        return write_document(doc, format=format, manifests=manifests, builtin_ids=builtin)

    if single_file:
        return {MAIN_FILE: write(generated.merged())}
    out = {rel: write(doc) for rel, doc in generated.files.items()}
    includes = [f'  <include path="{rel}"/>' for rel in generated.files if rel != MAIN_FILE]
    lines = out[MAIN_FILE].split("\n")
    root_line = next(i for i, line in enumerate(lines) if line.startswith("<root"))
    lines[root_line + 1:root_line + 1] = includes
    out[MAIN_FILE] = "\n".join(lines)
    return out


# ---------------------------------------------------------------------------- writing


def _write_file(path: Path, content: str | bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")


def write_files(files: Mapping[str, str | bytes], out_dir: str | Path) -> GeneratedTrees:
    """Write ``files`` (relative path -> text, or bytes for a picture) into ``out_dir``
    without ever leaving it half-written.

    Everything is first written to a temporary folder beside ``out_dir``. A new ``out_dir``
    is then renamed into place in one step; an existing one (which may hold other outputs,
    kept) gets each generated file and the ``actions/`` folder replaced by atomic renames,
    ``main.xml`` last, and stale generated files of an earlier run removed; a Ctrl-C
    during those renames takes effect once they are all done.
    """
    out_dir = Path(out_dir).absolute()
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} exists and is not a folder")
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        with folder_beside(out_dir, suffix=".tmp") as stage:
            new = stage / "new"
            for rel, text in files.items():
                _write_file(new / rel, text)
            if not out_dir.exists():
                os.replace(new, out_dir)
            else:
                with deferred_interrupts():
                    _replace_into(new, out_dir, stage / "old", set(files))
    except OSError as error:
        raise OutputError(f"cannot write to output folder {out_dir}: "
                          f"{error.strerror or error}") from None
    paths = tuple(out_dir / rel for rel in files)
    return GeneratedTrees(out_dir, out_dir / MAIN_FILE, paths)


def _replace_into(new: Path, out_dir: Path, old: Path, wanted: set[str]) -> None:
    old.mkdir()
    entries = sorted(new.iterdir(), key=lambda p: p.name == MAIN_FILE)  # main.xml last
    for entry in entries:
        target = out_dir / entry.name
        if target.is_dir() and not target.is_symlink():
            os.replace(target, old / entry.name)
        os.replace(entry, target)
    # Generated files of an earlier run that this run does not produce.
    if f"{EXECUTE_PLAN_FILE}" not in wanted and (out_dir / EXECUTE_PLAN_FILE).is_file():
        os.replace(out_dir / EXECUTE_PLAN_FILE, old / EXECUTE_PLAN_FILE)
    if not any(w.startswith(ACTIONS_DIR + "/") for w in wanted) and \
            (out_dir / ACTIONS_DIR).is_dir():
        os.replace(out_dir / ACTIONS_DIR, old / ACTIONS_DIR)


def generate_trees(solution: TampSolution, task: PlanningTask | None, out_dir: str | Path, *,
                   single_file: bool = False, format: int = 4,
                   templates_dir: str | Path | None = None) -> GeneratedTrees:
    """Generate the behavior trees of a TAMP solution into ``out_dir`` (entry point
    ``out_dir/main.xml``). See :func:`generate_text` for the options; raises InputError on
    bad input (nothing written) and OutputError when the folder cannot be written."""
    files = generate_text(solution, task, single_file=single_file, format=format,
                          templates_dir=templates_dir)
    return write_files(files, out_dir)
