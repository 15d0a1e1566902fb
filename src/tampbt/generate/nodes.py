"""The catalogue of custom node types used by generated behavior trees.

This module is the single source of truth for their registration IDs, kinds and ports: the
generator writes the ``TreeNodesModel`` of every file from it, :func:`declaration_factory`
registers *declaration-only* stand-ins (to load and check trees without a robot), and the
execution layer registers its real implementations with :func:`register_nodes`, which takes
the ports from here so that they cannot drift from what the XML uses.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from tampbt.bt import (
    ConditionNode,
    Factory,
    NodeExecutionError,
    NodeKind,
    NodeStatus,
    PortInfo,
    SyncActionNode,
    TreeNode,
    input_port,
    output_port,
)

#: What a catalogue port's ``type`` may be.
PortType = type[int] | type[float] | type[str] | type[bool]


@dataclass(frozen=True)
class PortSpec:
    """One port of a catalogue node: ``direction`` is ``"input"`` or ``"output"``."""

    name: str
    direction: str
    type: PortType
    description: str
    default: Any = None

    def port_info(self) -> PortInfo:
        """The :class:`~tampbt.bt.PortInfo` a node class declares for this port."""
        make = input_port if self.direction == "input" else output_port
        if self.default is None:
            return make(self.name, self.type, description=self.description)
        return make(self.name, self.type, self.default, description=self.description)


@dataclass(frozen=True)
class NodeSpec:
    """A custom node type: registration ID, kind, ports and what it must do.

    ``stateful`` marks actions that take time (an implementation should be a
    :class:`~tampbt.bt.StatefulActionNode` returning RUNNING while they last).
    """

    id: str
    kind: NodeKind
    ports: tuple[PortSpec, ...]
    description: str
    stateful: bool = False

    def port_infos(self) -> list[PortInfo]:
        """The ports as :class:`~tampbt.bt.PortInfo`, in declaration order."""
        return [p.port_info() for p in self.ports]

    def port(self, name: str) -> PortSpec:
        """The port called ``name`` (KeyError if there is none)."""
        for p in self.ports:
            if p.name == name:
                return p
        raise KeyError(f"{self.id} has no port {name!r}")


def _in(name: str, type_: PortType, description: str, default: Any = None) -> PortSpec:
    return PortSpec(name, "input", type_, description, default)


def _out(name: str, type_: PortType, description: str) -> PortSpec:
    return PortSpec(name, "output", type_, description)


ACTION = NodeKind.ACTION

# every motion node names its plan step (its failure replans that step's motions) and
# whether it is the step's last motion (once it is done, the step's effects hold)
_STEP = _in("step", int, "plan step (1-based) the motion belongs to", 0)
_LAST = _in("last", bool, "the step's last motion: when it is done, so is the step", False)
CONDITION = NodeKind.CONDITION

#: Every custom node type a generated tree may use, in documentation order.
CATALOGUE: tuple[NodeSpec, ...] = (
    NodeSpec("PlanConsistent", CONDITION, (
        _out("plan_step", int, "current plan step 1..n+1 (n+1: the goal holds)"),
        _out("reason", str, "why no suffix of the plan fits the perceived state"),
    ), "the perceived state fits some suffix of the plan (its regressed preconditions hold)"),
    NodeSpec("ReplanTasks", ACTION, (
        _in("reason", str, "why the plan no longer fits"),
    ), "replan task and motions from the perceived state, then replace the plan subtrees",
        stateful=True),
    NodeSpec("GoalReached", CONDITION, (), "the perceived state satisfies the goal"),
    NodeSpec("ObjectAtPose", CONDITION, (
        _in("object", str, "scene label of the object"),
        _in("pose", str, "nominal pose 'x y z qx qy qz qw' (world frame, m)"),
        _in("tolerance", float, "allowed position error (m)", 0.02),
    ), "the perceived object pose is the nominal one the motions were planned for"),
    NodeSpec("IsHolding", CONDITION, (
        _in("object", str, "scene label of the object"),
    ), "the gripper holds the object"),
    NodeSpec("HandEmpty", CONDITION, (), "the gripper holds nothing"),
    NodeSpec("ObjectInRegion", CONDITION, (
        _in("object", str, "scene label of the object"),
        _in("region", str, "scene label of the region"),
    ), "the object rests in the region"),
    NodeSpec("RobotAtRegion", CONDITION, (
        _in("region", str, "scene label of the base region (empty: anywhere)"),
    ), "the mobile base is in the region"),
    NodeSpec("StateHolds", CONDITION, (
        _in("literals", str, "ground PDDL literals '(p a b) (not (q c))', or a ground "
                             "action '(act a b)' meaning its precondition"),
    ), "every literal holds in the perceived symbolic state"),
    NodeSpec("ReplanMotion", ACTION, (
        _in("step", int, "plan step (1-based) whose motions are replanned"),
    ), "update the geometric state, replan the step's motions and replace its subtree",
        stateful=True),
    NodeSpec("FollowTrajectory", ACTION, (
        _in("trajectory", str, "encoded trajectory (Trajectory.encode(), 'tj1:...')"),
        _STEP, _LAST,
    ), "execute a joint trajectory (arm or base)", stateful=True),
    NodeSpec("CloseGripper", ACTION, (
        _in("object", str, "scene label of the object grasped"), _STEP, _LAST,
    ), "close the gripper on the object", stateful=True),
    NodeSpec("OpenGripper", ACTION, (
        _in("object", str, "scene label of the object released"), _STEP, _LAST,
    ), "open the gripper, releasing the object", stateful=True),
)

#: The catalogue by registration ID.
NODES: Mapping[str, NodeSpec] = {spec.id: spec for spec in CATALOGUE}


class _DeclaredAction(SyncActionNode):
    """Declaration-only stand-in of a catalogue action (cannot be ticked)."""

    def tick(self) -> NodeStatus:
        raise NodeExecutionError(
            f"{self.registration_id} is a declaration-only stand-in; register an "
            "implementation with tampbt.generate.register_nodes to execute the tree",
            node_path=self.path, registration_id=self.registration_id)


class _DeclaredCondition(ConditionNode):
    """Declaration-only stand-in of a catalogue condition (cannot be ticked)."""

    tick = _DeclaredAction.tick


#: An implementation: a node class, or a function ``fn(node) -> NodeStatus | bool``.
Implementation = type[TreeNode] | Callable[[TreeNode], Any]


def register_nodes(factory: Factory, implementations: Mapping[str, Implementation] | None = None,
                   *, declare_missing: bool = True, **kwargs: Any) -> list[str]:
    """Register the catalogue's node types on ``factory``; returns the IDs registered.

    ``implementations`` maps catalogue IDs to a node class (its kind must match the
    catalogue's; it is registered with the catalogue's ports and gets ``kwargs`` in its
    constructor) or to a function ``fn(node)`` (registered as a simple condition/action).
    IDs without an implementation get declaration-only stand-ins when ``declare_missing``
    (trees load; ticking one raises). Unknown IDs and kind mismatches raise ``ValueError``.
    """
    implementations = dict(implementations or {})
    unknown = sorted(set(implementations) - set(NODES))
    if unknown:
        raise ValueError(f"not in the node catalogue: {', '.join(unknown)} "
                         f"(known: {', '.join(NODES)})")
    registered = []
    for spec in CATALOGUE:
        impl = implementations.get(spec.id)
        if impl is None:
            if not declare_missing:
                continue
            impl = _DeclaredCondition if spec.kind is CONDITION else _DeclaredAction
        if isinstance(impl, type):
            if not issubclass(impl, TreeNode) or impl.KIND is not spec.kind:
                raise ValueError(f"{spec.id} must be a {spec.kind.value} node class, "
                                 f"got {impl.__name__}")
            extra = kwargs if impl not in (_DeclaredAction, _DeclaredCondition) else {}
            factory.register(impl, spec.id, ports=spec.port_infos(), **extra)
        elif spec.kind is CONDITION:
            factory.register_simple_condition(spec.id, impl, spec.port_infos())
        else:
            factory.register_simple_action(spec.id, impl, spec.port_infos())
        registered.append(spec.id)
    return registered


def register_declaration(factory: Factory, node_id: str, kind: NodeKind,
                         ports: list[PortInfo] | tuple[PortInfo, ...] = ()) -> None:
    """Register a declaration-only stand-in (loads, cannot be ticked) for any node type,
    e.g. one a user template declares in its own TreeNodesModel."""
    cls = _DeclaredCondition if kind is CONDITION else _DeclaredAction
    factory.register(cls, node_id, ports=list(ports))


def declaration_factory() -> Factory:
    """A fresh :class:`~tampbt.bt.Factory` with every catalogue node declared (stand-ins
    that load but cannot be ticked): what is needed to load and check generated trees."""
    factory = Factory()
    register_nodes(factory)
    return factory
