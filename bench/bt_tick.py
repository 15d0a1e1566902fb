"""Tick cost of tampbt.bt against BehaviorTree.CPP (and py_trees, a bare recursive tick
function), all measured in the same run on the same trees.

Part 1, sizes:
Trees of 50, 200 and 1000 nodes where every node is ticked on every tick: a root Sequence
of Sequence groups (1 Sequence + 9 AlwaysSuccess leaves each), plus leaves directly under
the root to reach the exact node count. Logging is off. BT.CPP (4.8.2, built by
tools/btcpp_check/build.sh, reused when built) loads the very XML tampbt writes for each
tree and ticks it with ``tickOnce()`` in the harness's bench mode, timed the same way (best
batch). BT.CPP and tampbt are measured alternately ``--rounds`` times and the best of each
is kept, so a load change on a shared machine hits both alike.

Part 2, shapes (``SHAPES``): trees a user writes, one XML each loaded by both engines, in us
per root tick (``tickOnce``) and the ratio: reactive controls re-ticking conditions,
Fallbacks over Inverters, decorators (Inverter, RetryUntilSuccessful, ForceSuccess, Timeout,
RunOnce), SubTrees with remapping, class-based user leaves (SyncActionNode, ConditionNode,
StatefulActionNode: the ``Bench*`` classes below and in the harness), blackboard ports read
and written every tick, Switch3, LoopInt, TryCatch (tampbt only: 4.8.2 lacks it), the issue's
381-node user tree and the generated bartender tree (``tampbt plan bartender``) with the
harness's stand-in leaves: ``bartender`` as the harness's mode 0 (every leaf SUCCESS: the goal
holds), ``bartender_execute`` its mode 2 (the goal does not hold: every step's SubTree runs
with its ``_successIf``/``_while`` scripts). Prints two tables and writes
bench/results/bt_tick.json.

``--harness PATH`` measures with another build of the harness (tools/btcpp_check/harness.cpp
compiled against another BT.CPP, e.g. 4.10, which has TryCatch) instead of 4.8.2.

Usage: python bench/bt_tick.py [--seconds S] [--rounds R] [--sizes 50,200,1000]
                               [--shapes all|none|NAME,...] [--no-btcpp] [--harness PATH]
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tampbt.bt import Document, Factory, NodeStatus, node
from tampbt.bt.node import (
    ConditionNode,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
    input_port,
    output_port,
)
from tampbt.bt.status import RUNNING, SUCCESS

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


# ---- part 2: shapes a user writes -------------------------------------------------------
# The user leaves, class-based as a user writes them; the harness registers C++ classes of
# the same names and behaviour (tools/btcpp_check/harness.cpp, registerBenchLeaves).
class BenchAction(SyncActionNode):
    """SUCCESS."""

    def tick(self) -> NodeStatus:
        return SUCCESS


class BenchCondition(ConditionNode):
    """SUCCESS."""

    def tick(self) -> NodeStatus:
        return SUCCESS


class BenchStateful(StatefulActionNode):
    """RUNNING on the first tick, SUCCESS on the next."""

    def on_start(self) -> NodeStatus:
        return RUNNING

    def on_running(self) -> NodeStatus:
        return SUCCESS

    def on_halted(self) -> None:
        pass


class BenchReadInt(SyncActionNode):
    """Reads its ``value`` port (int) on every tick."""

    ports = (input_port("value", int),)

    def tick(self) -> NodeStatus:
        self.get_input("value")
        return SUCCESS


class BenchReadString(SyncActionNode):
    """Reads its ``value`` port (string) on every tick."""

    ports = (input_port("value", str),)

    def tick(self) -> NodeStatus:
        self.get_input("value")
        return SUCCESS


class BenchWriteInt(SyncActionNode):
    """Writes 7 to its ``value`` port on every tick."""

    ports = (output_port("value", int),)

    def tick(self) -> NodeStatus:
        if not self.set_output("value", 7):
            raise RuntimeError("BenchWriteInt: value is not connected")
        return SUCCESS


BENCH_LEAVES: tuple[type[TreeNode], ...] = (BenchAction, BenchCondition, BenchStateful,
                                            BenchReadInt, BenchReadString, BenchWriteInt)


def _root(body: str, *subtrees: str) -> str:
    trees = "".join(f'<BehaviorTree ID="{tid}">{xml}</BehaviorTree>' for tid, xml in
                    [("Main", body), *(t.split("|", 1) for t in subtrees)])
    return f'<root BTCPP_format="4" main_tree_to_execute="Main">{trees}</root>'


def _repeat(text: str, n: int) -> str:
    return "".join(text.replace("#", str(i)) for i in range(n))


INIT = '<RunOnce><Script code="goal:=42; text:=\'abc\'; mode:=\'b\'"/></RunOnce>'
USER_GROUP = (  # 19 nodes, the 4 of the Work SubTree included
    '<ReactiveSequence><BenchCondition/><BenchCondition/>'
    '<Fallback><Inverter><BenchCondition/></Inverter>'
    '<Sequence><RetryUntilSuccessful num_attempts="3"><BenchAction/></RetryUntilSuccessful>'
    '<ForceSuccess><BenchAction/></ForceSuccess><BenchAction/>'
    '<BenchWriteInt value="{goal}"/><SubTree ID="Work" target="{goal}"/><BenchAction/>'
    '</Sequence></Fallback></ReactiveSequence>')
WORK = ('Work|<Sequence><BenchReadInt value="{target}"/><BenchAction/><BenchCondition/>'
        '</Sequence>')


#: name -> (what it is, XML). Every tree ends its tick SUCCESS (or RUNNING then SUCCESS).
SHAPES: dict[str, tuple[str, str]] = {
    "sequence_builtin": ("Sequence groups of AlwaysSuccess (part 1's tree, 200 nodes)", ""),
    "class_leaves": ("Sequence groups of class-based SyncAction/Condition leaves", _root(
        '<Sequence>' + _repeat('<Sequence>' + '<BenchAction/><BenchCondition/>' * 5
                               + '</Sequence>', 20) + '</Sequence>')),
    "reactive": ("ReactiveSequence groups re-ticking conditions, ReactiveFallback", _root(
        '<Sequence>' + _repeat(
            '<ReactiveSequence><BenchCondition/><BenchCondition/><BenchAction/>'
            '<ReactiveFallback><Inverter><BenchCondition/></Inverter><BenchAction/>'
            '</ReactiveFallback></ReactiveSequence>', 20) + '</Sequence>')),
    "reactive_stateful": ("ParallelAll of ReactiveSequence(2 conditions, StatefulAction)",
                          _root('<ParallelAll>' + _repeat(
                              '<ReactiveSequence><BenchCondition/><BenchCondition/>'
                              '<BenchStateful/></ReactiveSequence>', 25) + '</ParallelAll>')),
    "fallback_inverter": ("Fallback groups over Inverters of conditions", _root(
        '<Sequence>' + _repeat('<Fallback><Inverter><BenchCondition/></Inverter>'
                               '<Inverter><BenchCondition/></Inverter><BenchAction/>'
                               '</Fallback>', 30) + '</Sequence>')),
    "decorators": ("Retry, ForceSuccess, Timeout, Inverter, RunOnce over actions", _root(
        '<Sequence>' + _repeat(
            '<Sequence><RetryUntilSuccessful num_attempts="3"><BenchAction/>'
            '</RetryUntilSuccessful><ForceSuccess><BenchAction/></ForceSuccess>'
            '<Timeout msec="1000"><BenchAction/></Timeout>'
            '<Inverter><Inverter><BenchAction/></Inverter></Inverter>'
            '<RunOnce then_skip="false"><BenchAction/></RunOnce></Sequence>', 15)
        + '</Sequence>')),
    "subtree_remap": ("SubTrees with remapped ports read in the subtree", _root(
        f'<Sequence>{INIT}' + _repeat('<SubTree ID="Work" target="{goal}"/>', 25)
        + '</Sequence>', WORK)),
    "subtree_autoremap": ("SubTrees with _autoremap, nested two deep", _root(
        f'<Sequence>{INIT}' + _repeat('<SubTree ID="Outer" _autoremap="true"/>', 10)
        + '</Sequence>',
        'Outer|<Sequence><BenchReadInt value="{goal}"/>'
        '<SubTree ID="Inner" _autoremap="true"/><SubTree ID="Inner" _autoremap="true"/>'
        '</Sequence>',
        'Inner|<Sequence><BenchReadInt value="{goal}"/><BenchAction/></Sequence>')),
    "ports": ("blackboard ports written and read every tick (int, string, literal)", _root(
        f'<Sequence>{INIT}' + _repeat(
            '<Sequence><BenchWriteInt value="{k#}"/><BenchReadInt value="{k#}"/>'
            '<BenchReadInt value="{goal}"/><BenchReadString value="{text}"/>'
            '<BenchReadInt value="5"/></Sequence>', 20) + '</Sequence>')),
    "switch": ("Switch3 on a blackboard string", _root(
        f'<Sequence>{INIT}' + _repeat(
            '<Switch3 variable="{mode}" case_1="a" case_2="b" case_3="c">'
            '<BenchAction/><BenchAction/><BenchAction/><BenchAction/></Switch3>', 30)
        + '</Sequence>')),
    "loop": ("ParallelAll of LoopInt over literal queues (one value per tick)", _root(
        '<ParallelAll>' + _repeat('<LoopInt queue="1;2;3" value="{item#}">'
                                  '<BenchReadInt value="{item#}"/></LoopInt>', 40)
        + '</ParallelAll>')),
    "trycatch": ("TryCatch groups (tampbt only: BT.CPP 4.8.2 lacks TryCatch)", _root(
        '<Sequence>' + _repeat('<TryCatch><BenchAction/><BenchCondition/><BenchAction/>'
                               '<BenchAction/></TryCatch>', 30) + '</Sequence>')),
    "user_tree": ("the issue's 381-node user tree: 20 USER_GROUPs in a Sequence", _root(
        f'<Sequence>{_repeat(USER_GROUP, 20)}</Sequence>', WORK)),
    "bartender": ("generated bartender tree, stand-ins SUCCESS (harness mode 0)", ""),
    "bartender_execute": ("generated bartender tree, goal not reached (harness mode 2)", ""),
}
#: the harness's catalogue mode per shape (bartender only; the rest use Bench* leaves)
SHAPE_MODE = {"bartender": 0, "bartender_execute": 2}
BTCPP_LACKS = {"trycatch"}


def user_factory() -> Factory:
    """A factory with the Bench* leaves and the node catalogue's stand-ins as the harness
    registers them in ``mode``: conditions SUCCESS (PlanConsistent writes plan_step=1 and
    reason="" in mode 2, where GoalReached is FAILURE), actions read every input port."""
    factory = Factory()
    for cls in BENCH_LEAVES:
        factory.register(cls)
    return factory


def catalogue_factory(mode: int) -> Factory:
    """:func:`user_factory` plus the catalogue's stand-ins, as the harness's mode ``mode``."""
    from tampbt.generate.nodes import CATALOGUE, CONDITION, register_nodes

    factory = user_factory()
    ticks: dict[str, int] = {}
    impls = {}
    for spec in CATALOGUE:
        def fn(n: TreeNode, id: str = spec.id, cond: bool = spec.kind is CONDITION) -> object:
            ticks[id] = ticks.get(id, 0) + 1
            if cond:
                if id == "PlanConsistent" and mode == 2:
                    n.set_output("plan_step", 1)
                    n.set_output("reason", "")
                return not (mode == 2 and id == "GoalReached")
            manifest = n.config.manifest
            assert manifest is not None
            for name, port in manifest.ports.items():
                if port.direction == "input":
                    n.get_input(name)
            return True
        impls[spec.id] = fn
    register_nodes(factory, impls)
    return factory


def bartender_dir(tmp: Path) -> Path:
    """The bartender's generated trees (``tampbt plan bartender -o DIR``)."""
    out = tmp / "bartender"
    result = subprocess.run([sys.executable, "-m", "tampbt", "plan", "bartender", "-o",
                             str(out)], capture_output=True, text=True, check=False,
                            env={**os.environ, "PYTHONHASHSEED": "0"})
    if result.returncode != 0:
        raise SystemExit(f"error: tampbt plan bartender failed: {result.stderr}")
    return out / "main.xml"


def shape_file(name: str, tmp: Path) -> Path:
    """The XML file both engines load for shape ``name``."""
    if name.startswith("bartender"):
        path = tmp / "bartender" / "main.xml"
        return path if path.exists() else bartender_dir(tmp)
    path = tmp / f"{name}.xml"
    if not path.exists():
        xml = SHAPES[name][1] or Factory().write_xml(document(200))
        path.write_text(xml)
    return path


def build_shape(name: str, path: Path) -> tuple[Callable[[], object], int]:
    """tampbt's tick function for the shape and its node count."""
    factory = catalogue_factory(SHAPE_MODE.get(name, 0))
    tree = factory.create_tree_from_file(path)
    status = tree.tick_once()
    assert status in (SUCCESS, RUNNING), (name, status)
    return tree.tick_once, len(tree.nodes)


def measure_btcpp_file(harness: Path, path: Path, mode: int, seconds: float
                       ) -> tuple[float, int]:
    """BT.CPP's ns per root tick and node count for one tree file."""
    result = subprocess.run([str(harness), "bench", str(seconds), f"--mode={mode}", str(path)],
                            capture_output=True, text=True, check=False)
    match = re.search(r"^bench \S+ nodes=(\d+) ns_per_node=([\d.e+-]+) status=(\w+)$",
                      result.stdout, re.M)
    if result.returncode != 0 or match is None or match.group(3) not in ("SUCCESS", "RUNNING"):
        raise SystemExit(f"error: the BT.CPP harness failed on {path}: "
                         f"{result.stdout}{result.stderr}")
    nodes = int(match.group(1))
    return float(match.group(2)) * nodes, nodes


def run_shapes(names: list[str], harness: Path | None, rounds: int, seconds: float,
               lacks: set[str]) -> list[dict[str, object]]:
    """Part 2: us per root tick of each shape, BT.CPP and tampbt alternately (BT.CPP not on
    the shapes in ``lacks``)."""
    rows: list[dict[str, object]] = []
    header = (f"{'shape':<20} {'nodes':>6} {'BT.CPP us':>10} {'tampbt us':>10} "
              f"{'tampbt/BT.CPP':>14}")
    print()
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for name in names:
            path = shape_file(name, tmp)
            tick, nodes = build_shape(name, path)
            cpp: float | None = None
            ours = float("inf")
            cpp_nodes = None
            for _ in range(max(rounds, 1)):
                if harness and name not in lacks:
                    ns, cpp_nodes = measure_btcpp_file(harness, path, SHAPE_MODE.get(name, 0),
                                                       seconds)
                    cpp = ns if cpp is None else min(cpp, ns)
                ours = min(ours, measure(tick, 1, seconds))
            if cpp_nodes is not None:
                assert cpp_nodes == nodes, (name, cpp_nodes, nodes)
            ratio = None if cpp is None else ours / cpp
            rows.append({"shape": name, "description": SHAPES[name][0], "nodes": nodes,
                         "btcpp_us_per_tick": None if cpp is None else round(cpp / 1e3, 2),
                         "tampbt_us_per_tick": round(ours / 1e3, 2),
                         "tampbt_vs_btcpp": None if ratio is None else round(ratio, 2)})
            cpp_text = "-" if cpp is None else f"{cpp / 1e3:.2f}"
            ratio_text = "-" if ratio is None else f"{ratio:.2f}x"
            print(f"{name:<20} {nodes:>6} {cpp_text:>10} {ours / 1e3:>10.2f} {ratio_text:>14}",
                  flush=True)
    return rows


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
    parser.add_argument("--shapes", default="all",
                        help="part 2: 'all', 'none' or a comma-separated list of "
                             f"{', '.join(SHAPES)}")
    parser.add_argument("--no-btcpp", action="store_true",
                        help="skip BehaviorTree.CPP (no build, no column)")
    parser.add_argument("--harness", type=Path, default=None,
                        help="a BT.CPP harness binary to use instead of building 4.8.2 "
                             "(tools/btcpp_check/harness.cpp built against another "
                             "BT.CPP, e.g. 4.10: every shape runs, TryCatch included)")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "bt_tick.json"))
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else []
    shapes = list(SHAPES) if args.shapes == "all" else [] if args.shapes == "none" else \
        args.shapes.split(",")
    unknown = [name for name in shapes if name not in SHAPES]
    if unknown:
        parser.error(f"unknown shapes: {', '.join(unknown)}")
    if args.no_btcpp:
        harness = None
    elif args.harness is not None:
        if not os.access(args.harness, os.X_OK):
            parser.error(f"--harness {args.harness}: not an executable file")
        harness = args.harness.resolve()
    else:
        harness = btcpp_harness()
    lacks = BTCPP_LACKS if args.harness is None else set()
    btcpp = "4.8.2 (tools/btcpp_check, tickOnce)" if args.harness is None else \
        f"harness {harness} (tickOnce)"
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
    shape_rows = run_shapes(shapes, harness, args.rounds, args.seconds, lacks) if shapes else []
    result = {"benchmark": "bt_tick", "unit": "ns per node tick (best batch)",
              "rounds": args.rounds, "seconds": args.seconds,
              "btcpp": None if harness is None else btcpp,
              "python": sys.version.split()[0], "machine": platform.machine(),
              "processor": platform.processor(), "rows": rows,
              "shapes_unit": "us per root tick, tickOnce (best batch)",
              "shapes": shape_rows}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
