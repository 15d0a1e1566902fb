"""The C++ trajectory decoder (cpp/include/tampbt/trajectory.hpp) against Python's.

Two C++ programs:

* ``cpp/tests/decode_tool.cpp``, the header alone (no BehaviorTree.CPP), built here with g++
  under AddressSanitizer and UBSan: its self-test (base64 padding cases, error messages), and
  strings from Python (the built-in scenarios' trees, hypothesis trajectories with arbitrary
  float bit patterns, mutated strings) decoded bit for bit as ``Trajectory.decode`` does.
* ``cpp/examples/tick_main_xml.cpp``, built by tools/btcpp_check/build_example.sh against the
  BehaviorTree.CPP 4.8.2 of tools/btcpp_check/build.sh: a generated main.xml loaded with stub
  nodes and ticked to SUCCESS, every FollowTrajectory's port read through
  ``BT::convertFromString<tampbt::Trajectory>`` and dumped exactly. Without that build these
  tests skip naming the command; with ``TAMPBT_REQUIRE_BTCPP=1`` (set by .ci/run) they fail.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, btcpp_dir, run_cli
from tampbt.errors import InputError
from tampbt.motion.trajectory import Trajectory

CPP = REPO / "cpp"
BUILD_EXAMPLE = REPO / "tools" / "btcpp_check" / "build_example.sh"
REQUIRED = os.environ.get("TAMPBT_REQUIRE_BTCPP", "") == "1"
TJ = re.compile(r'trajectory="(tj1:[^"]*)"')


def _skip_or_fail(reason: str) -> None:
    if REQUIRED:
        pytest.fail(f"TAMPBT_REQUIRE_BTCPP=1 but {reason}")
    pytest.skip(reason)


# ------------------------------------------------------------------ exact text, both sides

def _bits(value: float) -> str:
    return f"{struct.unpack('<Q', struct.pack('<d', value))[0]:016x}"


def python_exact(t: Trajectory) -> str:
    """What exact_text.hpp writes for ``t``, computed from Python's decoded values."""
    names = ",".join(n.encode("utf-8").hex() for n in t.joint_names)
    times = ",".join(_bits(v) for v in t.times)
    positions = ",".join(_bits(v) for row in t.positions for v in row)
    return (f"joints={len(t.joint_names)} samples={len(t.times)} names={names} "
            f"times={times} positions={positions}")


def python_decode(text: str) -> Trajectory | None:
    """Python's decoding, None where it refuses the string."""
    try:
        return Trajectory.decode(text)
    except (InputError, ValueError):  # ValueError: decreasing times (Trajectory's own check)
        return None


# ------------------------------------------------------------------ the decoder alone

@pytest.fixture(scope="module")
def decode_tool(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """decode_tool built from the header alone: no BehaviorTree.CPP include path."""
    gxx = shutil.which("g++")
    if gxx is None:
        _skip_or_fail("g++ is missing (tools/btcpp_check/build.sh installs it)")
    out = tmp_path_factory.mktemp("cpp") / "decode_tool"
    # warnings are errors: the header must stay clean for users' -Werror builds
    base = [str(gxx), "-std=c++17", "-O1", "-g", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion",
            "-Wshadow", "-Werror", f"-I{CPP / 'include'}", str(CPP / "tests" / "decode_tool.cpp"),
            "-o", str(out)]
    sanitizers = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
    result = subprocess.run(base + sanitizers, capture_output=True, text=True, timeout=300,
                            check=False)
    if result.returncode != 0 and "sanitize" in result.stderr:  # no libasan: plain build
        result = subprocess.run(base, capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr
    return out


def cpp_decode(tool: Path, strings: list[str]) -> list[str]:
    """One output line per string: "ok <exact> reencoded=0|1" or "error <message>"."""
    assert all("\n" not in s and "\r" not in s for s in strings)
    result = subprocess.run([str(tool), "decode"], input="".join(s + "\n" for s in strings),
                            capture_output=True, text=True, timeout=120, check=False)
    # a crash (or a sanitizer report) is a failure of its own, never a decoding error
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stdout.splitlines()
    assert len(lines) == len(strings), result.stdout[-2000:]
    return lines


def assert_same_as_python(tool: Path, strings: list[str]) -> None:
    """C++ accepts only what Python accepts, and decodes it to the same bits."""
    for text, line in zip(strings, cpp_decode(tool, strings), strict=True):
        expected = python_decode(text)
        if line.startswith("ok "):
            assert expected is not None, f"C++ accepted what Python refuses: {text[:80]}"
            exact, reencoded = line[3:].rsplit(" ", 1)
            assert exact == python_exact(expected), text[:80]
            # Python's encoder is canonical: a string it wrote re-encodes to itself in C++
            assert reencoded == ("reencoded=1" if expected.encode() == text else "reencoded=0")
        else:
            assert line.startswith("error "), line
            # the one kind of string Python takes and C++ refuses: non-canonical base64
            if expected is not None:
                assert "invalid base64" in line, (line, text[:80])
                assert expected.encode() != text


def test_selftest_passes(decode_tool: Path) -> None:
    result = subprocess.run([str(decode_tool), "selftest"], capture_output=True, text=True,
                            timeout=60, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    match = re.search(r"selftest: (\d+) of (\d+) checks passed", result.stdout)
    assert match and match.group(1) == match.group(2) and int(match.group(1)) >= 50, result.stdout


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Trees of the built-in scenarios, through the public CLI (main.xml + actions/)."""
    out = tmp_path_factory.mktemp("generated")
    for scenario in ("bartender", "rearrange"):
        result = run_cli("plan", scenario, "-o", str(out / scenario), timeout=300)
        assert result.returncode == 0, result.stderr
    return {"bartender": out / "bartender", "rearrange": out / "rearrange"}


def trajectories_in(folder: Path) -> list[str]:
    """Every trajectory port string of a tree set, in file order."""
    return [m for xml in sorted(folder.rglob("*.xml")) for m in TJ.findall(xml.read_text())]


@pytest.mark.parametrize("scenario", ["bartender", "rearrange"])
def test_generated_trajectories_decode_bit_for_bit(decode_tool: Path,
                                                   generated: dict[str, Path],
                                                   scenario: str) -> None:
    strings = trajectories_in(generated[scenario])
    assert len(strings) >= 16
    lines = cpp_decode(decode_tool, strings)
    for text, line in zip(strings, lines, strict=True):
        assert line == f"ok {python_exact(Trajectory.decode(text))} reencoded=1", line[:200]
    if scenario == "bartender":  # the base and the arm: both joint tables are covered
        names = {Trajectory.decode(s).joint_names for s in strings}
        assert ("base_x", "base_y", "base_yaw") in names and len(names) >= 2, names


def _double(bits: int) -> float:
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


# every bit pattern: NaNs with payloads, -0.0, infinities, subnormals
any_double = st.integers(0, 2**64 - 1).map(_double)


@st.composite
def trajectories(draw: st.DrawFn) -> Trajectory:
    names = draw(st.lists(st.text(max_size=6), max_size=4))
    n = draw(st.integers(0, 4))
    times = sorted(draw(st.lists(st.floats(allow_nan=False), min_size=n, max_size=n)))
    rows = [draw(st.lists(any_double, min_size=len(names), max_size=len(names)))
            for _ in range(n)]
    return Trajectory(tuple(names), tuple(map(tuple, rows)), tuple(times))


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(trajectories(), min_size=1, max_size=8))
def test_any_trajectory_decodes_bit_for_bit(decode_tool: Path, batch: list[Trajectory]) -> None:
    strings = [t.encode() for t in batch]
    lines = cpp_decode(decode_tool, strings)
    for text, line in zip(strings, lines, strict=True):
        assert line == f"ok {python_exact(Trajectory.decode(text))} reencoded=1"


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A valid string cut, with a character replaced, or with characters added."""
    text = draw(trajectories()).encode()
    kind = draw(st.sampled_from(["cut", "replace", "append", "prefix"]))
    alphabet = st.sampled_from("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                               "0123456789+/=-_ .é\x00")
    at = draw(st.integers(0, len(text)))
    if kind == "cut":
        return text[:at]
    if kind == "replace" and at < len(text):
        return text[:at] + draw(alphabet) + text[at + 1:]
    if kind == "prefix":
        return draw(st.sampled_from(["tj2:", "TJ1:", "tj1", " tj1:", ""])) + text[4:]
    return text[:at] + "".join(draw(st.lists(alphabet, min_size=1, max_size=5))) + text[at:]


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(mutated(), min_size=1, max_size=10))
def test_mutated_strings_never_crash_and_agree(decode_tool: Path, batch: list[str]) -> None:
    assert_same_as_python(decode_tool, batch)


def test_bad_strings_give_clear_messages(decode_tool: Path) -> None:
    good = Trajectory(("a", "b"), ((0.0, 1.0), (0.5, 2.0)), (0.0, 1.0)).encode()
    cases = {
        good[: len(good) - 1]: "corrupt encoded trajectory: invalid base64: length",
        good[: len(good) - 4]: "bytes, expected",  # whole quads cut: valid base64, too short
        "x" + good: "not an encoded trajectory (expected it to start with 'tj1:')",
        "tj2:" + good[4:]: "'tj2:': a format version this decoder does not know",
        "tj1:": "0 bytes, too short for the 6-byte header",
        "tj1:AAAAAA==": "4 bytes, too short for the 6-byte header",
        "tj1:AAAAAAA=": "5 bytes, too short for the 6-byte header",
        "tj1:AAAAAAB=": "invalid base64: non-zero bits before the '=' padding",
        good + "AAAA": "bytes, expected",
    }
    lines = cpp_decode(decode_tool, list(cases))
    for (text, needle), line in zip(cases.items(), lines, strict=True):
        assert line.startswith("error ") and needle in line, (text, line)
        assert python_decode(text) is None, text  # Python refuses them too


def test_non_canonical_base64_is_refused_in_cpp_only(decode_tool: Path) -> None:
    # 25 bytes: the base64 ends in "==" and its last data character has 4 unused bits
    good = Trajectory(("a",), ((1.0,),), (0.0,)).encode()
    assert good.endswith("==") and len(good[4:]) % 4 == 0
    alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
    last = good[-3]
    spoiled = good[:-3] + alphabet[alphabet.index(last) + 1] + "=="  # an unused bit set
    assert python_decode(spoiled) == Trajectory.decode(good)  # Python ignores the bits
    # 60 bytes: no padding; Python takes "==" after the last full quad too
    whole = Trajectory(("a", "b"), ((0.0, 1.0), (0.5, 2.0)), (0.0, 1.0)).encode()
    assert not whole.endswith("=") and python_decode(whole + "==") == Trajectory.decode(whole)
    lines = cpp_decode(decode_tool, [spoiled, whole + "=="])
    assert lines[0] == ("error corrupt encoded trajectory: invalid base64: non-zero bits "
                        "before the '=' padding"), lines
    assert lines[1].startswith("error corrupt encoded trajectory: invalid base64: length")


# ------------------------------------------------------------------ the example in BT.CPP

@pytest.fixture(scope="module")
def example() -> Path:
    """tick_main_xml, brought up to date by build_example.sh (the library is never built
    from the tests)."""
    library = btcpp_dir() / "build" / "libbehaviortree_cpp.so"
    if not library.is_file():
        _skip_or_fail(f"BehaviorTree.CPP 4.8.2 is not built ({library} missing): run "
                      "tools/btcpp_check/build.sh (a few minutes) to test the C++ example")
    result = subprocess.run(["bash", str(BUILD_EXAMPLE)], capture_output=True, text=True,
                            timeout=600, check=False)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip().splitlines()[-1])
    assert path.is_file(), result.stdout
    return path


def tick(example: Path, *args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(example), *map(str, args)], capture_output=True, text=True,
                          timeout=300, check=False)


@pytest.mark.parametrize("scenario", ["bartender", "rearrange"])
def test_example_ticks_main_xml_and_decodes_every_trajectory(
        example: Path, generated: dict[str, Path], scenario: str, tmp_path: Path) -> None:
    folder = generated[scenario]
    dump = tmp_path / "dump.txt"
    # failing conditions: every fallback runs its motions, so every FollowTrajectory ticks
    result = tick(example, folder / "main.xml", "--conditions", "failure", "--dump", dump)
    assert result.returncode == 0, result.stdout + result.stderr
    in_xml = trajectories_in(folder)
    assert re.search(rf": SUCCESS after 1 tick, {len(in_xml)} trajectories decoded",
                     result.stdout), result.stdout[-500:]
    assert result.stdout.count("re-encoded identical") == len(in_xml)
    rows = [line.split("\t") for line in dump.read_text().splitlines()]
    assert len(rows) == len(in_xml)
    # each step's motions once, in plan order: the dumped port strings are the XML's
    assert sorted(raw for _, raw, _ in rows) == sorted(in_xml)
    steps = [path.split("/")[-2] for path, _, _ in rows]
    assert steps == sorted(steps, key=lambda s: int(re.sub(r"\D", "", s))), steps
    for path, raw, exact in rows:
        assert path.startswith("TaskLevelBehavior/ExecuteActionPlan/"), path
        assert exact == python_exact(Trajectory.decode(raw)), path  # bit for bit, names too


def test_example_all_success_reaches_the_goal_at_once(example: Path,
                                                      generated: dict[str, Path]) -> None:
    # every condition SUCCESS: the plan holds and GoalReached succeeds, nothing moves
    result = tick(example, generated["bartender"] / "main.xml")
    assert result.returncode == 0, result.stdout + result.stderr
    assert ": SUCCESS after 1 tick, 0 trajectories decoded" in result.stdout, result.stdout
    # a failing motion makes the tree fail (exit 1), not an error
    result = tick(example, generated["bartender"] / "main.xml", "--conditions", "failure",
                  "--status", "FollowTrajectory=FAILURE")
    assert result.returncode == 1, result.stdout + result.stderr
    assert ": FAILURE after 1 tick, 1 trajectories decoded" in result.stdout, result.stdout


def _spoil(generated: dict[str, Path], tmp_path: Path, edit: str) -> tuple[Path, str, int]:
    """A copy of the rearrange trees with the first trajectory of PICK1 spoiled."""
    folder = tmp_path / "trees"
    shutil.copytree(generated["rearrange"], folder)
    pick = folder / "actions" / "PICK1.xml"
    text = pick.read_text()
    match = TJ.search(text)
    assert match
    raw = match.group(1)
    bad = {"truncate": raw[:-3], "version": "tj9:" + raw[4:], "prefix": raw[4:]}[edit]
    pick.write_text(text[:match.start(1)] + bad + text[match.end(1):])
    return folder, str(pick), text[:match.start(1)].count("\n") + 1


@pytest.mark.parametrize(("edit", "message"), [
    ("truncate", "corrupt encoded trajectory: invalid base64: length"),
    ("version", "got 'tj9:': a format version this decoder does not know"),
    ("prefix", "not an encoded trajectory (expected it to start with 'tj1:')"),
])
def test_example_bad_trajectory_is_one_clear_error(example: Path, generated: dict[str, Path],
                                                   tmp_path: Path, edit: str,
                                                   message: str) -> None:
    folder, pick, line = _spoil(generated, tmp_path, edit)
    dump = tmp_path / "dump.txt"
    result = tick(example, folder / "main.xml", "--conditions", "failure", "--dump", dump)
    assert result.returncode == 2
    error = assert_one_line_error(result, f"{pick}:{line}: FollowTrajectory 'reach': ",
                                  message, "regenerate")
    assert len(error) < 300, error  # the long port value is not repeated
    assert not dump.exists() and not list(tmp_path.glob("dump.txt*"))  # nothing half-written
    assert "trajectories decoded" not in result.stdout


def test_example_bad_usage(example: Path, tmp_path: Path, generated: dict[str, Path]) -> None:
    missing = tmp_path / "nope" / "main.xml"
    assert_one_line_error(tick(example, missing), str(missing), "no such file")
    assert_one_line_error(tick(example, generated["rearrange"] / "main.xml", "--conditions",
                               "maybe"), "--conditions maybe", "success or failure")
    broken = tmp_path / "main.xml"
    broken.write_text('<root BTCPP_format="4">\n  <include path="gone.xml"/>\n</root>\n')
    assert_one_line_error(tick(example, broken), f"{broken}:2: included file", "gone.xml",
                          "missing")


def test_example_user_tree_explicit_syntax_blackboard_and_custom_nodes(example: Path,
                                                                       tmp_path: Path) -> None:
    # a tree as a user template may write it: explicit <Action ID=...> syntax, a trajectory
    # through the blackboard (a Script's string, converted by the port's type), node IDs
    # that only its TreeNodesModel declares (typed ports, an entity in a description)
    t = Trajectory(("shoulder", "elbow"), ((0.0, 1.0), (0.25, -2.0)), (0.0, 0.5))
    main = tmp_path / "main.xml"
    main.write_text(f'''<root BTCPP_format="4" main_tree_to_execute="Main">
  <!-- <FollowTrajectory trajectory="in a comment: not read"/> -->
  <BehaviorTree ID="Main">
    <Sequence name="all">
      <Script code="traj:='{t.encode()}'"/>
      <Condition ID="MyCheck" name="check" limit="3"/>
      <Action ID="FollowTrajectory" name="literal"
              trajectory="{t.encode()}"/>
      <FollowTrajectory name="from_blackboard" trajectory="{{traj}}"/>
      <Wave name="wave" amplitude="0.5"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="MyCheck">
      <input_port name="limit" type="int" default="2">a &quot;limit&quot; &amp; more</input_port>
    </Condition>
    <Action ID="FollowTrajectory"><input_port name="trajectory" type="std::string"/></Action>
    <Action ID="Wave"><input_port name="amplitude" type="double"/></Action>
  </TreeNodesModel>
</root>
''')
    dump = tmp_path / "dump.txt"
    result = tick(example, main, "--dump", dump)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "SUCCESS after 1 tick, 2 trajectories decoded" in result.stdout, result.stdout
    assert "a tampbt::Trajectory on the blackboard" in result.stdout, result.stdout
    rows = [line.split("\t") for line in dump.read_text().splitlines()]
    assert [(path, raw) for path, raw, _ in rows] == [("literal", t.encode()),
                                                      ("from_blackboard", "-")]
    assert all(exact == python_exact(t) for _, _, exact in rows)
    # the custom condition fails: the sequence stops before any motion
    result = tick(example, main, "--status", "MyCheck=FAILURE")
    assert result.returncode == 1, result.stdout + result.stderr
    assert "FAILURE after 1 tick, 0 trajectories decoded" in result.stdout, result.stdout
