"""Automatic behavior tree generation: a TAMP solution -> BehaviorTree.CPP v4 XML files.

:func:`generate_trees` writes ``main.xml`` (Task Level Behavior), ``execute_plan.xml``
(the indexed plan steps) and ``actions/<STEP>.xml`` (one Action Level Behavior per step,
motions encoded in ports) from the XML templates in ``templates/``; :mod:`.nodes` is the
catalogue of the custom node types they use. See ``docs/generate.md``.
"""

from tampbt.generate.generator import (
    ACTION_PLACEHOLDERS,
    EXECUTE_PLAN_ID,
    MAIN_FILE,
    MAIN_TREE_ID,
    PLAN_STEP_KEY,
    TASK_LEVEL_ID,
    GeneratedDocuments,
    GeneratedTrees,
    OutputError,
    action_document,
    build_document,
    build_documents,
    generate_text,
    generate_trees,
    ground_conditions,
    pose_string,
    write_files,
)
from tampbt.generate.nodes import (
    CATALOGUE,
    NODES,
    NodeSpec,
    PortSpec,
    declaration_factory,
    register_declaration,
    register_nodes,
)
from tampbt.generate.templates_io import KIND_TEMPLATES, TemplateSet, template_name_for_kind

__all__ = [
    "ACTION_PLACEHOLDERS",
    "CATALOGUE",
    "EXECUTE_PLAN_ID",
    "KIND_TEMPLATES",
    "MAIN_FILE",
    "MAIN_TREE_ID",
    "NODES",
    "PLAN_STEP_KEY",
    "TASK_LEVEL_ID",
    "GeneratedDocuments",
    "GeneratedTrees",
    "NodeSpec",
    "OutputError",
    "PortSpec",
    "TemplateSet",
    "action_document",
    "build_document",
    "build_documents",
    "declaration_factory",
    "generate_text",
    "generate_trees",
    "ground_conditions",
    "pose_string",
    "register_declaration",
    "register_nodes",
    "template_name_for_kind",
    "write_files",
]
