"""Per-node tick cost of tampbt.bt against py_trees and a bare recursive tick function.

Trees of 50, 200 and 1000 nodes where every node is ticked on every tick: a root Sequence
of Sequence groups (1 Sequence + 9 AlwaysSuccess leaves each), plus leaves directly under
the root to reach the exact node count. Logging is off. Prints a table and writes
bench/results/bt_tick.json.

Usage: python bench/bt_tick.py [--seconds S] [--sizes 50,200,1000]
"""

from __future__ import annotations

import argparse
import gc
import json
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

from tampbt.bt import Document, Factory, NodeStatus, node

BTCPP_NS_PER_NODE = 200.0  # BehaviorTree.CPP reference figure for one node tick
GROUP_LEAVES = 9


def shape(n_nodes: int) -> tuple[int, int]:
    """(groups, extra leaves under the root) giving exactly ``n_nodes`` nodes."""
    groups, extra = divmod(n_nodes - 1, GROUP_LEAVES + 1)
    return groups, extra


def build_tampbt(n_nodes: int):
    groups, extra = shape(n_nodes)
    children = [node("Sequence", *[node("AlwaysSuccess") for _ in range(GROUP_LEAVES)])
                for _ in range(groups)]
    children += [node("AlwaysSuccess") for _ in range(extra)]
    doc = Document()
    doc.add_tree("Main", node("Sequence", *children))
    tree = Factory().create_tree_from_document(doc)
    assert len(tree.nodes) == n_nodes
    return tree.tick_once


def build_py_trees(n_nodes: int) -> Callable[[], object]:
    import py_trees

    groups, extra = shape(n_nodes)
    count = [0]

    def leaf() -> py_trees.behaviour.Behaviour:
        count[0] += 1
        return py_trees.behaviours.Success(name=f"s{count[0]}")

    children = [py_trees.composites.Sequence(name=f"g{i}", memory=False,
                                             children=[leaf() for _ in range(GROUP_LEAVES)])
                for i in range(groups)]
    children += [leaf() for _ in range(extra)]
    root = py_trees.composites.Sequence(name="root", memory=False, children=children)
    assert sum(1 for _ in root.iterate()) == n_nodes
    root.setup_with_descendants()

    def tick() -> object:
        root.tick_once()
        return root.status

    return tick


def build_bare(n_nodes: int) -> Callable[[], object]:
    """The floor for any Python engine: a recursive function over tuples, no state."""
    groups, extra = shape(n_nodes)
    success = NodeStatus.SUCCESS
    leaf = ("leaf", ())
    tree = ("seq", tuple([("seq", tuple([leaf] * GROUP_LEAVES))] * groups) + (leaf,) * extra)

    def tick(n: tuple) -> NodeStatus:
        if n[0] == "leaf":
            return success
        for child in n[1]:
            status = tick(child)
            if status is not success:
                return status
        return success

    return lambda: tick(tree)


def measure(tick: Callable[[], object], n_nodes: int, seconds: float) -> float:
    """Best ns per node tick over several timed batches."""
    tick()
    batch = 1
    while True:
        start = time.perf_counter()
        for _ in range(batch):
            tick()
        elapsed = time.perf_counter() - start
        if elapsed > 0.02:
            break
        batch *= 2
    best = float("inf")
    deadline = time.perf_counter() + seconds
    gc.disable()
    try:
        while True:
            start = time.perf_counter()
            for _ in range(batch):
                tick()
            best = min(best, (time.perf_counter() - start) / batch)
            if time.perf_counter() > deadline:
                break
    finally:
        gc.enable()
    return best * 1e9 / n_nodes


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="time per measurement")
    parser.add_argument("--sizes", default="50,200,1000")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "bt_tick.json"))
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    rows = []
    header = (f"{'nodes':>6} {'tampbt ns':>10} {'py_trees ns':>12} {'bare ns':>9} "
              f"{'py_trees/tampbt':>16} {'tampbt/BT.CPP':>14}")
    print(header)
    print("-" * len(header))
    for n in sizes:
        ours = measure(build_tampbt(n), n, args.seconds)
        theirs = measure(build_py_trees(n), n, args.seconds)
        bare = measure(build_bare(n), n, args.seconds)
        row = {"nodes": n, "tampbt_ns_per_node": round(ours, 1),
               "py_trees_ns_per_node": round(theirs, 1), "bare_python_ns_per_node": round(bare, 1),
               "speedup_vs_py_trees": round(theirs / ours, 2),
               "ratio_vs_btcpp_200ns": round(ours / BTCPP_NS_PER_NODE, 2)}
        rows.append(row)
        print(f"{n:>6} {ours:>10.0f} {theirs:>12.0f} {bare:>9.0f} "
              f"{row['speedup_vs_py_trees']:>15.1f}x {row['ratio_vs_btcpp_200ns']:>13.2f}x")
    result = {"benchmark": "bt_tick", "unit": "ns per node tick (best batch)",
              "btcpp_reference_ns_per_node": BTCPP_NS_PER_NODE,
              "python": sys.version.split()[0], "machine": platform.machine(),
              "processor": platform.processor(), "rows": rows}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
