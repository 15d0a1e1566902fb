"""Record the traces of this folder's cases with a real BehaviorTree.CPP harness.

    python tests/data/btcpp-cases/record.py HARNESS [NAME...]

HARNESS is tools/btcpp_check's harness built against BehaviorTree.CPP 4.10.0 (see README.md).
Each case is run three times; the runs must agree byte for byte. NAME.trace.json is written
in the layout of ../shared/btcpp-conformance (one node or event per line). The trace must
come from 4.10.0: a harness built against another version is refused. Without NAMEs every
case is recorded, and tree_nodes_model.xml (``harness models``: the TreeNodesModel of every
built-in node, as ``writeTreeNodesModelXML`` writes it) too.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
VERSION = "4.10.0"

_TOP = ("format", "btcpp_version", "case", "tick_fn", "creation_error", "nodes", "subtrees",
        "initial_blackboard", "ticks", "end", "final_blackboard_types")
_NODE = ("uid", "parent", "path", "name", "node", "kind", "ports")
_TICK = ("tick", "root_status", "exception", "root_executions", "events", "blackboard", "halt")
_EVENT = ("type", "n", "uid", "path", "node", "id", "kind", "from", "to", "in", "in_error", "n",
          "out", "out_error", "ret")


def _ordered(item: dict[str, Any], order: tuple[str, ...]) -> dict[str, Any]:
    out = {key: item[key] for key in order if key in item}
    assert set(out) == set(item), sorted(set(item) - set(out))
    return out


def _event(event: dict[str, Any]) -> dict[str, Any]:
    if event["type"] == "root_tick":
        return {"type": "root_tick", "n": event["n"]}
    order = ("type", "uid", "path", "node", "from", "to") if event["type"] == "transition" \
        else ("type", "uid", "path", "id", "kind", "in", "in_error", "n", "out", "out_error",
              "ret")
    return _ordered(event, order)


def _line(value: Any) -> str:
    return json.dumps(value, ensure_ascii=False)


def _events(events: list[dict[str, Any]], indent: str) -> str:
    if not events:
        return "[\n" + indent + "]"
    body = ",\n".join(indent + "  " + _line(_event(e)) for e in events)
    return "[\n" + body + "\n" + indent + "]"


def format_trace(trace: dict[str, Any]) -> str:
    """The trace as text: one node or event per line, keys in the data set's order."""
    trace = _ordered(trace, _TOP)
    parts = []
    for key, value in trace.items():
        if key == "nodes":
            text = "[\n" + ",\n".join("    " + _line(_ordered(n, _NODE)) for n in value) + \
                "\n  ]"
        elif key == "ticks":
            ticks = []
            for tick in value:
                tick = _ordered(tick, _TICK)
                fields = []
                for k, v in tick.items():
                    if k == "events":
                        fields.append(f'      "events": {_events(v, "      ")}')
                    elif k == "halt":
                        halt = (f'      "halt": {{\n        "events": '
                                f'{_events(v["events"], "        ")}')
                        if "blackboard" in v:
                            halt += f',\n        "blackboard": {_line(v["blackboard"])}'
                        fields.append(halt + "\n      }")
                    else:
                        fields.append(f"      {_line(k)}: {_line(v)}")
                ticks.append("    {\n" + ",\n".join(fields) + "\n    }")
            text = "[\n" + ",\n".join(ticks) + "\n  ]"
        else:
            text = _line(value)
        parts.append(f"  {_line(key)}: {text}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def record(harness: Path, name: str) -> dict[str, Any]:
    """Run one case three times with the harness; the runs must agree."""
    outputs = set()
    for _ in range(3):
        result = subprocess.run([str(harness), "case", str(HERE / f"{name}.xml"),
                                 str(HERE / f"{name}.input.json")], capture_output=True,
                                text=True, timeout=120, check=True)
        outputs.add(result.stdout.strip().splitlines()[-1])  # the library may print first
    assert len(outputs) == 1, f"{name}: runs differ"
    trace = json.loads(outputs.pop())
    assert trace["btcpp_version"] == VERSION, trace["btcpp_version"]
    return trace


def main(argv: list[str]) -> int:
    harness = Path(argv[1])
    names = argv[2:] or sorted(p.name[: -len(".input.json")]
                               for p in HERE.glob("*.input.json"))
    if len(argv) == 2:
        result = subprocess.run([str(harness), "models"], capture_output=True, text=True,
                                timeout=120, check=True)
        assert 'TreeNodesModel' in result.stdout and "TryCatch" in result.stdout
        (HERE / "tree_nodes_model.xml").write_text(result.stdout)
        print("recorded tree_nodes_model.xml")
    for name in names:
        text = format_trace(record(harness, name))
        assert json.loads(text) == record(harness, name)
        (HERE / f"{name}.trace.json").write_text(text)
        print(f"recorded {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
