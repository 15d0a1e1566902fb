"""Per-node tick cost of tampbt.bt against BehaviorTree.CPP, py_trees and a bare recursive
tick function, all measured in the same run on the same trees.

Trees of 50, 200 and 1000 nodes where every node is ticked on every tick: a root Sequence
of Sequence groups (1 Sequence + 9 AlwaysSuccess leaves each), plus leaves directly under
the root to reach the exact node count. Logging is off. BT.CPP (4.8.2, built by
tools/btcpp_check/build.sh, reused when built) loads the very XML tampbt writes for each
tree and ticks it with ``tickOnce()`` in the harness's bench mode, timed the same way (best
batch). BT.CPP and tampbt are measured alternately ``--rounds`` times and the best of each
is kept, so a load change on a shared machine hits both alike. Prints a table and writes
bench/results/bt_tick.json.

Usage: python bench/bt_tick.py [--seconds S] [--rounds R] [--sizes 50,200,1000] [--no-btcpp]
"""

from __future__ import annotations

import argparse
import gc
import json
import platform
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tampbt.bt import Document, Factory, NodeStatus, node

GROUP_LEAVES = 9
BUILD_SH = Path(__file__).resolve().parents[1] / "tools" / "btcpp_check" / "build.sh"


def shape(n_nodes: int) -> tuple[int, int]:
    """(groups, extra leaves under the root) giving exactly ``n_nodes`` nodes."""
    groups, extra = divmod(n_nodes - 1, GROUP_LEAVES + 1)
    return groups, extra


def document(n_nodes: int) -> Document:
    """The benchmark tree of ``n_nodes`` nodes."""
    groups, extra = shape(n_nodes)
    children = [node("Sequence", *[node("AlwaysSuccess") for _ in range(GROUP_LEAVES)])
                for _ in range(groups)]
    children += [node("AlwaysSuccess") for _ in range(extra)]
    doc = Document()
    doc.add_tree("Main", node("Sequence", *children), main=True)
    return doc


def build_tampbt(n_nodes: int) -> Callable[[], object]:
    tree = Factory().create_tree_from_document(document(n_nodes))
    assert len(tree.nodes) == n_nodes
    return tree.tick_once


def btcpp_harness() -> Path:
    """The harness binary, built (or found up to date) by tools/btcpp_check/build.sh."""
    print("building or reusing BehaviorTree.CPP 4.8.2 (tools/btcpp_check/build.sh)...",
          file=sys.stderr)
    result = subprocess.run(["bash", str(BUILD_SH)], stdout=subprocess.PIPE, text=True,
                            check=False)
    if result.returncode != 0:
        raise SystemExit("error: tools/btcpp_check/build.sh failed (see above); "
                         "run with --no-btcpp to measure without BehaviorTree.CPP")
    return Path(result.stdout.strip().splitlines()[-1])


def measure_btcpp(harness: Path, sizes: list[int], seconds: float) -> dict[int, float]:
    """ns per node tick in BT.CPP for each size, on the XML tampbt writes for that tree."""
    factory = Factory()
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for n in sizes:
            path = Path(tmp) / f"tree_{n}.xml"
            path.write_text(factory.write_xml(document(n)))
            files.append(path)
        result = subprocess.run([str(harness), "bench", str(seconds), *map(str, files)],
                                capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise SystemExit(f"error: the BT.CPP harness failed: {result.stdout}{result.stderr}")
    out = {}
    for line in result.stdout.splitlines():
        match = re.match(r"bench \S*tree_(\d+)\.xml nodes=(\d+) ns_per_node=([\d.e+-]+) "
                         r"status=SUCCESS$", line)
        if match:
            assert int(match.group(2)) == int(match.group(1)), line
            out[int(match.group(1))] = float(match.group(3))
    if set(out) != set(sizes):
        raise SystemExit(f"error: unexpected harness output: {result.stdout}")
    return out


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
        if elapsed > 0.002:  # short batches: some run unpreempted on a busy machine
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
    parser.add_argument("--rounds", type=int, default=3,
                        help="alternate BT.CPP and tampbt measurements this many times")
    parser.add_argument("--sizes", default="50,200,1000")
    parser.add_argument("--no-btcpp", action="store_true",
                        help="skip BehaviorTree.CPP (no build, no column)")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "bt_tick.json"))
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    harness = None if args.no_btcpp else btcpp_harness()
    rows = []
    header = (f"{'nodes':>6} {'BT.CPP ns':>10} {'tampbt ns':>10} {'py_trees ns':>12} "
              f"{'bare ns':>8} {'tampbt/BT.CPP':>14} {'py_trees/tampbt':>16}")
    print(header)
    print("-" * len(header))
    for n in sizes:
        # one size at a time, BT.CPP and tampbt alternately: the same machine state
        cpp, ours = None, float("inf")
        tick = build_tampbt(n)
        for _ in range(max(args.rounds, 1)):
            if harness:
                ns = measure_btcpp(harness, [n], args.seconds)[n]
                cpp = ns if cpp is None else min(cpp, ns)
            ours = min(ours, measure(tick, n, args.seconds))
        theirs = measure(build_py_trees(n), n, args.seconds)
        bare = measure(build_bare(n), n, args.seconds)
        row = {"nodes": n, "btcpp_ns_per_node": None if cpp is None else round(cpp, 1),
               "tampbt_ns_per_node": round(ours, 1),
               "py_trees_ns_per_node": round(theirs, 1), "bare_python_ns_per_node": round(bare, 1),
               "tampbt_vs_btcpp": None if cpp is None else round(ours / cpp, 2),
               "speedup_vs_py_trees": round(theirs / ours, 2)}
        rows.append(row)
        cpp_text = "-" if cpp is None else f"{cpp:.0f}"
        ratio = "-" if cpp is None else f"{ours / cpp:.2f}x"
        print(f"{n:>6} {cpp_text:>10} {ours:>10.0f} {theirs:>12.0f} {bare:>8.0f} "
              f"{ratio:>14} {row['speedup_vs_py_trees']:>15.1f}x")
    result = {"benchmark": "bt_tick", "unit": "ns per node tick (best batch)",
              "rounds": args.rounds, "seconds": args.seconds,
              "btcpp": None if harness is None else "4.8.2 (tools/btcpp_check, tickOnce)",
              "python": sys.version.split()[0], "machine": platform.machine(),
              "processor": platform.processor(), "rows": rows}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
