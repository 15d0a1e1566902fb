"""Node statuses and node kinds, numbered exactly as BehaviorTree.CPP numbers them."""

from __future__ import annotations

from enum import Enum


class NodeStatus(Enum):
    """What a node reports after a tick (values match BT.CPP, used by the .btlog format)."""

    IDLE = 0
    RUNNING = 1
    SUCCESS = 2
    FAILURE = 3
    SKIPPED = 4

    def __str__(self) -> str:
        return self.name


class NodeKind(Enum):
    """The five node families of BT.CPP; the value is the XML tag of the explicit syntax."""

    ACTION = "Action"
    CONDITION = "Condition"
    CONTROL = "Control"
    DECORATOR = "Decorator"
    SUBTREE = "SubTree"

    def __str__(self) -> str:
        return self.value


# Module-level aliases: a global lookup plus an identity test is the cheapest status check
# CPython offers, and the tick loop does several per node.
IDLE = NodeStatus.IDLE
RUNNING = NodeStatus.RUNNING
SUCCESS = NodeStatus.SUCCESS
FAILURE = NodeStatus.FAILURE
SKIPPED = NodeStatus.SKIPPED


def is_completed(status: NodeStatus) -> bool:
    """SUCCESS or FAILURE."""
    return status is SUCCESS or status is FAILURE


def is_active(status: NodeStatus) -> bool:
    """Neither IDLE nor SKIPPED (BT.CPP's ``isStatusActive``)."""
    return status is not IDLE and status is not SKIPPED


def parse_status(text: str) -> NodeStatus:
    """``"SUCCESS"`` -> :data:`NodeStatus.SUCCESS` (case-sensitive, as BT.CPP)."""
    try:
        return NodeStatus[text.strip()]
    except KeyError:
        raise ValueError(f"not a NodeStatus: {text!r}") from None
