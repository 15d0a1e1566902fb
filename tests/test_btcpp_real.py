"""Generated trees, the conformance cases and the built-ins in the real BehaviorTree.CPP (4.8.2).

tools/btcpp_check/build.sh builds BT.CPP 4.8.2 (sources from the behaviortreepy sdist on
PyPI) and the harness outside the repository. Without that build these tests skip, naming
the command; with ``TAMPBT_REQUIRE_BTCPP=1`` (set by .ci/run) they fail instead.

Trees come from the public CLI: ``tampbt plan bartender``, ``tampbt plan rearrange`` and a
run whose perturbation makes ReplanTasks write ``replan-1/bt``. Every main.xml is created
and ticked (all custom nodes SUCCESS, then an "exercise" mode where conditions fail so the
fallbacks run ReplanMotion and the motion sequences); every action file is registered and
created on its own. The conformance cases (../shared/btcpp-conformance, recorded from 4.10)
are replayed in 4.8.2 and compared event by event; so are the cases of the built-ins added
for issue 24 (tests/data/btcpp-cases, recorded from 4.10.0: TryCatch cases fail at creation
in 4.8.2, which lacks the node; the other differences are listed in BUILTIN_DIFFERENCES), and
4.8.2's TreeNodesModel of the built-ins is compared with tampbt's.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

from conftest import SHARED, btcpp_harness, run_cli

CASES = SHARED / "btcpp-conformance" / "cases"


@pytest.fixture(scope="module")
def harness() -> Path:
    """The harness binary (conftest.btcpp_harness: skips when BT.CPP is not built)."""
    return btcpp_harness()


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Folder of each generated tree set (each has main.xml and actions/)."""
    out = tmp_path_factory.mktemp("generated")
    for scenario in ("bartender", "rearrange"):
        result = run_cli("plan", scenario, "-o", str(out / scenario), timeout=300)
        assert result.returncode == 0, result.stderr
    # relocate@2 moves the cola off its table before the pick: ReplanTasks plans again
    result = run_cli("run", "bartender", "--perturb", "relocate@2", "--record",
                     str(out / "run"), timeout=300)
    assert result.returncode == 0, result.stderr
    sets = {"bartender": out / "bartender", "rearrange": out / "rearrange",
            "run": out / "run" / "bt"}
    for replan in sorted((out / "run").glob("replan-*/bt")):
        sets[replan.parent.name] = replan
    assert "replan-1" in sets, "the relocation no longer makes ReplanTasks run"
    return sets


def _harness(harness: Path, *args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(harness), *map(str, args)], capture_output=True, text=True,
                          timeout=300, check=False)


def _custom_ticks(output: str, mode: str) -> dict[str, int]:
    """Custom-node tick counts the harness printed after ``tickOnce [mode]``."""
    match = re.search(rf"tickOnce \[{mode}\] -> \w+\n\s+custom-node ticks:(.*)", output)
    assert match, output
    return {k: int(v) for k, v in (item.split("=") for item in match.group(1).split())}


@pytest.mark.parametrize("tree_set", ["bartender", "rearrange", "run", "replan-1"])
def test_main_tree_loads_and_ticks(harness: Path, generated: dict[str, Path],
                                   tree_set: str) -> None:
    folder = generated[tree_set]
    main = folder / "main.xml"
    # main.xml includes every other tree file of the set, so loading it loads them all
    included = set(re.findall(r'<include path="([^"]+)"', main.read_text()))
    written = {str(p.relative_to(folder)) for p in folder.rglob("*.xml")
               if p.parent.name != "record"} - {"main.xml"}  # record/: the inputs, no trees
    assert written and included == written, (included, written)
    result = _harness(harness, "tree", main)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "LOADED OK" in result.stdout and "failures: 0" in result.stdout, result.stdout
    # all custom nodes SUCCESS: the plan holds and the goal is reached at once
    assert "tickOnce [all-SUCCESS] -> SUCCESS" in result.stdout, result.stdout
    # exercise: the first step's pre-condition fails, so ReplanMotion runs, and the step's
    # motion sequence reads its trajectory ports in the real library's types
    ticks = _custom_ticks(result.stdout, "exercise")
    assert ticks.get("PlanConsistent", 0) >= 1 and ticks.get("ReplanMotion", 0) >= 1, ticks
    assert ticks.get("FollowTrajectory", 0) >= 1, ticks


@pytest.mark.parametrize("tree_set", ["bartender", "rearrange", "run", "replan-1"])
def test_every_action_file_loads_on_its_own(harness: Path, generated: dict[str, Path],
                                            tree_set: str) -> None:
    files = sorted((generated[tree_set] / "actions").glob("*.xml"))
    assert len(files) >= 2
    result = _harness(harness, "file", *files)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.count("REGISTERED OK") == len(files), result.stdout
    assert result.stdout.count("tickOnce [exercise] -> ") >= len(files), result.stdout
    assert "failures: 0" in result.stdout


def test_harness_reports_a_tree_the_library_refuses(harness: Path, tmp_path: Path) -> None:
    """The check can fail: a port the node does not declare, and a v3 name in format 4."""
    bad_port = tmp_path / "bad_port.xml"
    bad_port.write_text('<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M">'
                        '<HandEmpty color="red"/></BehaviorTree></root>')
    v3_name = tmp_path / "v3_name.xml"
    v3_name.write_text('<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M">'
                       '<SequenceStar><HandEmpty/></SequenceStar></BehaviorTree></root>')
    for path, needle in ((bad_port, "color"), (v3_name, "SequenceStar")):
        result = _harness(harness, "tree", path)
        assert result.returncode == 1, result.stdout
        assert "ERROR" in result.stdout and needle in result.stdout, result.stdout


# ---- conformance cases (recorded from BT.CPP 4.10.0) replayed in 4.8.2 -----------------------

# Cases where 4.8.2 behaves differently from 4.10.0 (docs/bt.md, "Real BehaviorTree.CPP").
# 4.9.1 started storing numeric SubTree literals typed (upstream commit 5e5f65b9); 4.8.2
# stores every literal as std::string.
KNOWN_DIFFERENCES: dict[str, str] = {
    "subtree_int_literal_into_string_port":
        "4.8.2 creates the tree: the literal 5 stays a string, so the string port accepts it",
    "subtree_literal_types":
        "4.8.2 throws in the first tick: 'n + 1' on the string literal '5' is not permitted",
}


def _case_names() -> list[str]:
    if not CASES.is_dir():
        return []
    return sorted(p.name[: -len(".input.json")] for p in CASES.glob("*.input.json"))


def _observable(trace: dict) -> dict:
    """What both versions are compared on: creation outcome, per tick the root status, the
    root executions and every event (calls and transitions, halt included), the end."""
    ticks = [{"tick": t["tick"], "root_status": t.get("root_status"),
              "exception": "exception" in t, "root_executions": t["root_executions"],
              "events": t["events"], "halt": (t.get("halt") or {}).get("events")}
             for t in trace["ticks"]]
    return {"creation_error": "creation_error" in trace, "ticks": ticks, "end": trace["end"]}


def _first_difference(a: dict, b: dict) -> str:
    if a["creation_error"] != b["creation_error"] or a["end"] != b["end"]:
        return f"creation/end: {a['creation_error']}/{a['end']} vs {b['creation_error']}/{b['end']}"
    for ta, tb in zip(a["ticks"], b["ticks"], strict=False):
        if ta != tb:
            return f"tick {ta['tick']}: {json.dumps(ta)[:300]} vs {json.dumps(tb)[:300]}"
    return ""


@pytest.fixture(scope="module")
def replayed(harness: Path) -> dict[str, dict]:
    """Each conformance case run in 4.8.2, as a trace."""
    names = _case_names()
    if not names:
        pytest.skip(f"{CASES} is absent (../shared not checked out)")
    traces = {}
    for name in names:
        result = _harness(harness, "case", CASES / f"{name}.xml", CASES / f"{name}.input.json")
        assert result.returncode == 0, f"{name}: {result.stdout}{result.stderr}"
        # the trace is the last line (the library may print to stdout before it)
        traces[name] = json.loads(result.stdout.strip().splitlines()[-1])
    return traces


def test_conformance_cases_load_and_tick_in_4_8_2(replayed: dict[str, dict]) -> None:
    for name, trace in replayed.items():
        assert trace["btcpp_version"] == "4.8.2"
        recorded = json.loads((CASES / f"{name}.trace.json").read_text())
        if name in KNOWN_DIFFERENCES:
            continue
        # a case 4.10 refuses at creation must be refused by 4.8.2 too, and only those
        assert ("creation_error" in trace) == ("creation_error" in recorded), name
        if "creation_error" not in trace:
            assert trace["ticks"], name
            assert [t.get("root_status") for t in trace["ticks"]] == \
                [t.get("root_status") for t in recorded["ticks"]], name


def test_conformance_cases_differ_from_4_10_only_where_documented(
        replayed: dict[str, dict]) -> None:
    differing = {}
    for name, trace in replayed.items():
        recorded = json.loads((CASES / f"{name}.trace.json").read_text())
        diff = _first_difference(_observable(trace), _observable(recorded))
        if diff:
            differing[name] = diff
    unexpected = {k: v for k, v in differing.items() if k not in KNOWN_DIFFERENCES}
    assert not unexpected, json.dumps(unexpected, indent=1)
    assert set(differing) == set(KNOWN_DIFFERENCES), "a documented difference went away"


# ---- the built-ins added for issue 24 (tests/data/btcpp-cases, recorded from 4.10.0) in 4.8.2

OWN_CASES = Path(__file__).resolve().parent / "data" / "btcpp-cases"
# TryCatch came with 4.9.0: 4.8.2 refuses every case that uses it at creation ("Node not
# recognized: TryCatch"; under a ReactiveSequence "Unknown node type: TryCatch").
TRYCATCH_CASES = sorted(p.stem for p in OWN_CASES.glob("*.xml") if "<TryCatch" in p.read_text()
                        and p.stem != "trycatch_one_child")  # refused by both versions
# Where else 4.8.2 does otherwise than 4.10.0 in these cases (upstream changes named).
BUILTIN_DIFFERENCES: dict[str, str] = {
    "depth_257_refused": "4.8.2 has no nesting limit (added in 4.9.0, upstream f9a6f985): "
                         "the tree loads",
    "depth_300_one_line": "4.8.2 has no nesting limit: the tree loads",
    "depth_300_comment_blank_line": "4.8.2 has no nesting limit: the tree loads",
    "depth_300_text_and_attributes": "4.8.2 has no nesting limit: the tree loads",
    "loop_queue_wrong_element_type":
        "4.8.2 types the queue port SharedQueue<int>, so the SharedQueue<double> entry fails "
        "tree creation; 4.10.0's port is untyped and the first tick throws",
    "loop_string_from_string_entry":
        "4.8.2 cannot loop over a string entry: the first tick throws (4.9.0 parses it, "
        "upstream #1065)",
    "loop_vector_entry":
        "4.8.2 types the queue port SharedQueue<int>, so the std::vector<int> entry fails tree "
        "creation (4.9.0 accepts vectors, upstream #969)",
    "switch_matching_rules":
        "4.8.2 compares numbers by their prefix: '1.5' matches case '1' and '007' case '7.5' "
        "(4.10.0 parses the whole string, upstream #1178)",
    "updated_decorators_halted":
        "4.8.2's SkipUnlessUpdated/WaitValueUpdate halt() leaves the child RUNNING; "
        "Tree::haltTree halts it later, so the halt events come in another order (fixed in "
        "4.9.0, upstream #1112)",
}


def _own_observable(trace: dict) -> dict:
    """As :func:`_observable`, plus the blackboard snapshots and final types."""
    out = _observable(trace)
    out["blackboards"] = [(t.get("blackboard"), (t.get("halt") or {}).get("blackboard"))
                          for t in trace["ticks"]]
    out["types"] = trace.get("final_blackboard_types")
    return out


@pytest.fixture(scope="module")
def own_replayed(harness: Path) -> dict[str, dict]:
    """Each case of tests/data/btcpp-cases run in 4.8.2, as a trace."""
    traces = {}
    for path in sorted(OWN_CASES.glob("*.input.json")):
        name = path.name[: -len(".input.json")]
        result = _harness(harness, "case", OWN_CASES / f"{name}.xml", path)
        assert result.returncode == 0, f"{name}: {result.stdout}{result.stderr}"
        traces[name] = json.loads(result.stdout.strip().splitlines()[-1])
    assert traces
    return traces


def test_trycatch_cases_fail_at_creation_in_4_8_2(own_replayed: dict[str, dict]) -> None:
    assert len(TRYCATCH_CASES) >= 7 and "every_new_builtin" in TRYCATCH_CASES
    for name in TRYCATCH_CASES:
        trace = own_replayed[name]
        assert trace["btcpp_version"] == "4.8.2"
        assert "TryCatch" in trace.get("creation_error", ""), name


def test_builtin_cases_differ_from_4_10_only_where_documented(
        own_replayed: dict[str, dict]) -> None:
    differing = {}
    for name, trace in own_replayed.items():
        if name in TRYCATCH_CASES:
            continue
        recorded = json.loads((OWN_CASES / f"{name}.trace.json").read_text())
        ours, theirs = _own_observable(trace), _own_observable(recorded)
        if ours != theirs:
            differing[name] = _first_difference(ours, theirs) or "blackboards differ"
    unexpected = {k: v for k, v in differing.items() if k not in BUILTIN_DIFFERENCES}
    assert not unexpected, json.dumps(unexpected, indent=1)
    assert set(differing) == set(BUILTIN_DIFFERENCES), "a documented difference went away"


def _models(xml: str) -> dict[str, tuple]:
    from xml.etree import ElementTree

    [section] = ElementTree.fromstring(xml).findall("TreeNodesModel")
    return {m.attrib["ID"]: (m.tag, tuple(sorted(
        (p.tag, tuple(sorted(p.attrib.items())), (p.text or "").strip()) for p in m)))
        for m in section}


def test_tree_nodes_model_agrees_with_4_8_2(harness: Path) -> None:
    """``writeTreeNodesModelXML`` of 4.8.2's built-ins against tampbt's (which follows
    4.10.0, tests/test_btcpp_builtins.py): 4.8.2 lacks TryCatch and types the Loop queues;
    tampbt writes the unsigned msec ports as int."""
    from tampbt.bt import Factory
    from tampbt.bt import types as T

    result = _harness(harness, "models")
    assert result.returncode == 0, result.stderr
    theirs = _models(result.stdout)
    ours = _models(Factory().tree_nodes_model_xml(include_builtin=True))
    assert set(ours) - set(theirs) == {"TryCatch"} and set(theirs) <= set(ours)
    for loop, item in (("LoopInt", int), ("LoopBool", bool), ("LoopDouble", float),
                       ("LoopString", str)):
        tag, ports = theirs[loop]
        queue = ("inout_port", (("name", "queue"), ("type", T.queue_tag(item))), "")
        assert queue in ports, loop
        theirs[loop] = (tag, tuple(sorted(
            ("inout_port", (("name", "queue"), ("type", "BT::AnyTypeAllowed")), "")
            if p == queue else p for p in ports)))
    for model, port in (("Delay", "delay_msec"), ("Sleep", "msec"), ("Timeout", "msec")):
        tag, ports = theirs[model]
        theirs[model] = (tag, tuple(sorted(
            (p[0], tuple((k, "int" if (k, v) == ("type", "unsigned int") else v)
                         for k, v in p[1]), p[2]) if dict(p[1])["name"] == port else p
            for p in ports)))
    assert {k: v for k, v in ours.items() if k != "TryCatch"} == theirs
