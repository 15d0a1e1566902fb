"""Behavior tree engine compatible with BehaviorTree.CPP 4.10 (XML format 4 and 3).

Define nodes by subclassing :class:`SyncActionNode`, :class:`StatefulActionNode` or
:class:`ConditionNode` (ports declared with :func:`input_port` & co), register them on a
:class:`Factory`, create a :class:`Tree` from XML and tick it. See ``docs/bt.md``.
"""

from tampbt.bt.blackboard import EMPTY, Blackboard, BlackboardError, Entry
from tampbt.bt.btlog import BtLog, FileLogger2, read_btlog
from tampbt.bt.controls import (
    Fallback,
    IfThenElse,
    Parallel,
    ParallelAll,
    ReactiveFallback,
    ReactiveSequence,
    Sequence,
    SequenceWithMemory,
    WhileDoElse,
)
from tampbt.bt.decorators import SubTreeNode
from tampbt.bt.factory import BUILTIN_IDS, Factory, NodeManifest, RegistrationError
from tampbt.bt.loggers import (
    CallbackLogger,
    JsonLinesLogger,
    StatusChangeLogger,
    TransitionRecorder,
    read_json_lines,
)
from tampbt.bt.model import Document, NodeModel, NodeTypeModel, PortModel, TreeModel, node, subtree
from tampbt.bt.node import (
    ConditionNode,
    ControlNode,
    DecoratorNode,
    LogicError,
    NodeConfig,
    NodeExecutionError,
    PortError,
    PortInfo,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
    bidirectional_port,
    input_port,
    output_port,
)
from tampbt.bt.render import render, to_graphviz, tree_to_text
from tampbt.bt.script import Script, ScriptError, run_script
from tampbt.bt.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, NodeKind, NodeStatus
from tampbt.bt.tree import SubtreeInstance, Tree, WakeUpSignal
from tampbt.bt.types import SharedQueue
from tampbt.bt.xml_reader import read_file, read_text
from tampbt.bt.xml_writer import write_document, write_tree_instance

__all__ = [
    "BUILTIN_IDS",
    "EMPTY",
    "FAILURE",
    "IDLE",
    "RUNNING",
    "SKIPPED",
    "SUCCESS",
    "Blackboard",
    "BlackboardError",
    "BtLog",
    "CallbackLogger",
    "ConditionNode",
    "ControlNode",
    "DecoratorNode",
    "Document",
    "Entry",
    "Factory",
    "Fallback",
    "FileLogger2",
    "IfThenElse",
    "JsonLinesLogger",
    "LogicError",
    "NodeConfig",
    "NodeExecutionError",
    "NodeKind",
    "NodeManifest",
    "NodeModel",
    "NodeStatus",
    "NodeTypeModel",
    "Parallel",
    "ParallelAll",
    "PortError",
    "PortInfo",
    "PortModel",
    "ReactiveFallback",
    "ReactiveSequence",
    "RegistrationError",
    "Script",
    "ScriptError",
    "Sequence",
    "SequenceWithMemory",
    "SharedQueue",
    "StatefulActionNode",
    "StatusChangeLogger",
    "SubTreeNode",
    "SubtreeInstance",
    "SyncActionNode",
    "TransitionRecorder",
    "Tree",
    "TreeModel",
    "TreeNode",
    "WakeUpSignal",
    "WhileDoElse",
    "bidirectional_port",
    "input_port",
    "node",
    "output_port",
    "read_btlog",
    "read_file",
    "read_json_lines",
    "read_text",
    "render",
    "run_script",
    "subtree",
    "to_graphviz",
    "tree_to_text",
    "write_document",
    "write_tree_instance",
]
