"""What parsing ports and plan steps once saves per tick: before (parsed from text on every
tick) and after (typed values made once) side by side, in one run.

Cases, each timed per call on the bar task's real plan and generated literals:

* ``StateHolds``: one tick of a real StateHolds node (execution factory, real context,
  the symbolic state cached for the tick as in a run) against a condition on the same
  port that parses its literals each tick, as StateHolds did before (its character loop);
* ``step lookup``: what a running skill node did per tick to find its plan step and the
  step's action (a name table built from every step, the action text split) against
  its ``step`` port and ``ctx.cursor.action`` (the port parsed once, actions typed).

Before and after are measured alternately ``--rounds`` times, best batch of each kept, so
that a load change on a shared machine hits both alike. Prints a table (ns per call and
the ratio before / after) and writes bench/results/typed_literals.json.

Usage: python bench/typed_literals.py [--seconds S] [--rounds R]
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tampbt.bt import NodeStatus, TreeNode
from tampbt.execution.context import ExecutionContext
from tampbt.execution.nodes import execution_factory
from tampbt.generate.generator import ground_conditions
from tampbt.robot.perception import SimPerception
from tampbt.robot.sim import SimBackend
from tampbt.tamp.manager import TampManager
from tampbt.tamp.problem import load_tamp_problem
from tampbt.task import Atom, GroundAction, Literal

ROOT = Path(__file__).resolve().parents[1]
BAR = ROOT / "src" / "tampbt" / "scenarios" / "tasks" / "bar_tamp.xml"
RESULTS = ROOT / "bench" / "results" / "typed_literals.json"


def old_parse_literals(text: str) -> list[Literal]:
    """StateHolds' parser before this change (called on every tick)."""
    literals: list[Literal] = []
    depth, start = 0, 0
    for i, ch in enumerate(text):
        if ch == "(":
            if depth == 0:
                start = i
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                part = text[start:i + 1].strip()
                inner = part[1:-1].strip()
                if inner.startswith("not "):
                    literals.append(Literal(Atom.parse(inner[4:].strip()), False))
                else:
                    literals.append(Literal(Atom.parse(part), True))
    return literals


def best_ns(fn: Callable[[], object], seconds: float) -> float:
    """ns per call of ``fn``: the best of batches filling ``seconds``."""
    batch, best = 200, float("inf")
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        t0 = time.perf_counter()
        for _ in range(batch):
            fn()
        best = min(best, (time.perf_counter() - t0) / batch * 1e9)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=0.3, help="per case and round")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    problem = load_tamp_problem(BAR)
    manager = TampManager(problem, progress=lambda message: None)
    backend = SimBackend(problem.scene, seed=0)
    try:
        solution = manager.solve()
        with tempfile.TemporaryDirectory() as tmp:
            ctx = ExecutionContext(problem, solution, backend, SimPerception(backend, seed=0),
                                   manager, Path(tmp))
            results = measure(ctx, args.seconds, args.rounds)
    finally:
        backend.close()
        manager.close()
    print(f"{'case':<14} {'before ns':>10} {'after ns':>10} {'before/after':>13}")
    for name, row in results.items():
        print(f"{name:<14} {row['before_ns']:>10.0f} {row['after_ns']:>10.0f} "
              f"{row['ratio']:>13.1f}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({"machine": platform.platform(), "rounds": args.rounds,
                                   "seconds": args.seconds, "cases": results}, indent=1))
    print(f"wrote {RESULTS.relative_to(ROOT)}")


def measure(ctx: ExecutionContext, seconds: float, rounds: int) -> dict[str, dict]:
    task = ctx.problem.task
    # the longest precondition of the plan's steps, as the generator writes it
    literals = max((ground_conditions(task, a)[0] for a in ctx.cursor.plan), key=len)

    def old_holds(node: TreeNode) -> NodeStatus:
        state = ctx.symbolic_state()
        ok = all(lit.holds_in(state) for lit in old_parse_literals(node.get_input("literals")))
        return NodeStatus.SUCCESS if ok else NodeStatus.FAILURE

    xml = ('<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
           f'<StateHolds name="holds" literals="{literals}"/></BehaviorTree></root>')
    after_tree = execution_factory(ctx).create_tree_from_text(xml)
    before_factory = execution_factory(ctx)
    before_factory.unregister("StateHolds")
    before_factory.register_simple_condition(
        "StateHolds", old_holds, list(after_tree.nodes[0].config.manifest.ports.values()))
    before_tree = before_factory.create_tree_from_text(xml)
    ctx.tick += 1
    assert before_tree.tick_once() is after_tree.tick_once()  # the same answer

    solution, last = ctx.cursor.solution, ctx.cursor.solution.steps[-1]
    path = f"ExecuteActionPlan/{last.node_name}/reach"

    def old_lookup() -> GroundAction | None:
        steps = {s.node_name: s.index for s in solution.steps}
        for part in reversed(path.split("/")):
            if part in steps:
                planned = solution.plan[steps[part] - 1]  # text before the typed solution
                return planned if isinstance(planned, GroundAction) else GroundAction.parse(planned)
        return None

    # now: the node's ``step`` port (an int parsed once, when the tree was built)
    port_tree = execution_factory(ctx).create_tree_from_text(
        '<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
        f'<ReplanMotion name="r" step="{last.index}"/></BehaviorTree></root>')
    port_node = port_tree.nodes[0]

    def new_lookup() -> GroundAction | None:
        return ctx.cursor.action(int(port_node.get_input("step")))

    assert old_lookup() == new_lookup()
    cases = {"StateHolds": (before_tree.tick_once, after_tree.tick_once),
             "step lookup": (old_lookup, new_lookup)}
    out: dict[str, dict] = {}
    for name, (before, after) in cases.items():
        b = a = float("inf")
        for _ in range(rounds):
            b = min(b, best_ns(before, seconds))
            a = min(a, best_ns(after, seconds))
        out[name] = {"before_ns": b, "after_ns": a, "ratio": b / a,
                     "literals": literals if name == "StateHolds" else None,
                     "steps": len(solution.steps)}
    return out


if __name__ == "__main__":
    main()
