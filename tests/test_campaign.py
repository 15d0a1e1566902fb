"""``tampbt campaign`` on local workers: the same results with any number of workers, an
interrupted campaign completed by --resume equals an uninterrupted one, torn runs files,
crashing jobs, campaign file errors and the campaign format's round trip.

The end-to-end tests share one small campaign (bartender, nudge and drop, the generated
trees, seeds 0 and 1) run once with one worker as the reference.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO, assert_one_line_error, run_cli
from tampbt.errors import InputError
from tampbt.evaluation.runs import DETERMINISTIC, Bundle, bundle_scenario, run_job
from tampbt.evaluation.spec import FORMAT, STRATEGIES, WINDOWS, Campaign, Group, read_campaign

SMALL = {"format": FORMAT, "scenario": "bartender", "seeds": 2, "strategies": ["trees"],
         "runs": [{"name": "nudge", "kinds": ["nudge"]}, {"name": "drop", "kinds": ["drop"]}]}
ENV = {**os.environ, "PYTHONHASHSEED": "0"}


def _records(folder: Path) -> dict[str, dict]:
    lines = (folder / "runs.jsonl").read_text().splitlines()
    return {r["id"]: r for r in map(json.loads, lines)}


def _same_results(a: dict[str, dict], b: dict[str, dict]) -> None:
    assert sorted(a) == sorted(b)
    for job, record in a.items():
        assert record["outcome"] != "crash", record.get("reason")
        for name in DETERMINISTIC:
            assert record.get(name) == b[job].get(name), (job, name, record.get(name),
                                                          b[job].get(name))


@pytest.fixture(scope="module")
def small_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("campaign") / "small.json"
    path.write_text(json.dumps(SMALL))
    return path


@pytest.fixture(scope="module")
def reference(small_file: Path) -> Path:
    """The small campaign, uninterrupted, on one worker."""
    out = small_file.parent / "reference"
    result = run_cli("campaign", str(small_file), "-o", str(out), "--workers", "1",
                     timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return out


def test_reference_runs_and_report(reference: Path) -> None:
    runs = _records(reference)
    assert len(runs) == 4 and all(r["outcome"] == "success" for r in runs.values())
    report = json.loads((reference / "campaign.json").read_text())
    # the report lists the runs in the campaign's order, whatever order they finished in
    assert [r["id"] for r in report["runs"]] == [
        "nudge/trees/0", "nudge/trees/1", "drop/trees/0", "drop/trees/1"]
    assert report["strategies"]["trees"]["runs"] == 4
    assert (reference / "success.png").stat().st_size > 0
    for record in runs.values():
        assert record["node"]["host"] and record["node"]["pid"] != os.getpid()


def test_two_workers_give_the_same_results(small_file: Path, reference: Path) -> None:
    out = small_file.parent / "two"
    result = run_cli("campaign", str(small_file), "-o", str(out), "--workers", "2",
                     timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    runs = _records(out)
    _same_results(runs, _records(reference))
    assert len({r["node"]["pid"] for r in runs.values()}) == 2  # both workers ran jobs


def _wait_for_records(path: Path, count: int, process: subprocess.Popen, limit: float
                      ) -> None:
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        if path.exists() and len(path.read_text().splitlines()) >= count:
            return
        assert process.poll() is None, process.communicate()[1][-3000:]
        time.sleep(0.2)
    raise AssertionError(f"no {count} records in {path} after {limit} s")


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(p) for p in path.read_text().split()] if path.exists() else []


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_interrupted_campaign_resumed_equals_uninterrupted(small_file: Path,
                                                           reference: Path) -> None:
    """Killed (SIGKILL, two workers) after the first run, resumed and interrupted again
    (Ctrl-C) after the third, resumed to the end: the same records as the reference."""
    out = small_file.parent / "interrupted"
    command = [sys.executable, "-m", "tampbt", "campaign", str(small_file), "-o", str(out)]
    process = subprocess.Popen([*command, "--workers", "2"], cwd=REPO, env=ENV,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_records(out / "runs.jsonl", 1, process, 240)
        workers = _children(process.pid)
        process.kill()
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    deadline = time.monotonic() + 20  # the workers die with the campaign, not linger
    while any(map(_alive, workers)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert workers and not any(map(_alive, workers)), workers
    first = _records(out)
    assert 1 <= len(first) < 4, "the campaign was not killed half way"

    again = run_cli("campaign", str(small_file), "-o", str(out))  # no --resume
    assert_one_line_error(again, "already holds a campaign's runs")

    process = subprocess.Popen([*command, "--resume"], cwd=REPO, env=ENV,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_records(out / "runs.jsonl", len(first) + 1, process, 240)
        process.send_signal(signal.SIGINT)  # Ctrl-C
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    if process.returncode == 0:  # the last run ended before the signal came (a slow poll)
        assert len(_records(out)) == 4, stderr[-3000:]
    else:
        assert process.returncode == 130, stderr[-3000:]
        assert "--resume" in stderr and "Traceback" not in stderr, stderr[-3000:]
    kept = _records(out)
    assert {**kept, **first}.keys() == kept.keys()

    resumed = run_cli("campaign", str(small_file), "-o", str(out), "--resume", timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    runs = _records(out)
    assert len((out / "runs.jsonl").read_text().splitlines()) == 4  # nothing ran twice
    _same_results(runs, _records(reference))
    for job, record in kept.items():  # the kept runs were not run again
        assert runs[job]["node"] == record["node"]


def test_torn_last_line_is_dropped_and_rerun(small_file: Path, reference: Path) -> None:
    out = small_file.parent / "torn"
    shutil.copytree(reference, out)
    lines = (out / "runs.jsonl").read_text().splitlines()
    torn = lines[-1][: len(lines[-1]) // 2]  # the campaign died while writing it
    (out / "runs.jsonl").write_text("\n".join(lines[:-1]) + "\n" + torn)
    resumed = run_cli("campaign", str(small_file), "-o", str(out), "--resume", timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "1/4 runs" not in resumed.stderr  # the three whole ones count as done
    _same_results(_records(out), _records(reference))
    whole = (out / "runs.jsonl").read_text().splitlines()
    assert len(whole) == 4 and all(json.loads(line) for line in whole)  # no torn text left
    rerun = json.loads(lines[-1])["id"]
    assert _records(out)[rerun]["node"] != json.loads(lines[-1])["node"]


def test_resume_with_another_campaign_is_one_line_error(small_file: Path,
                                                       reference: Path, tmp_path: Path
                                                       ) -> None:
    out = tmp_path / "other"
    shutil.copytree(reference, out)
    before = (out / "runs.jsonl").read_text()
    other = tmp_path / "other.json"
    other.write_text(json.dumps({**SMALL, "seeds": 3}))
    result = run_cli("campaign", str(other), "-o", str(out), "--resume")
    assert_one_line_error(result, "is not this one")
    assert (out / "runs.jsonl").read_text() == before
    # the flags are part of the campaign too
    result = run_cli("campaign", str(small_file), "-o", str(out), "--resume",
                     "--strategies", "open-loop")
    assert_one_line_error(result, "is not this one")
    assert (out / "runs.jsonl").read_text() == before


def test_crashing_job_is_a_recorded_result(tmp_path: Path) -> None:
    spec = tmp_path / "crash.json"
    spec.write_text(json.dumps({
        "format": FORMAT, "scenario": "bartender", "seeds": 1, "strategies": ["open-loop"],
        "runs": [{"name": "ghost", "perturb": ["nudge:no_such_object@0.5"]}]}))
    result = run_cli("campaign", str(spec), "-o", str(tmp_path / "out"), "--json",
                     timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    (record,) = _records(tmp_path / "out").values()
    assert record["outcome"] == "crash" and "no_such_object" in record["reason"]
    assert "Traceback" in record["traceback"] and record["node"]["host"]
    report = json.loads(result.stdout)
    assert report["groups"][0]["crashes"] == 1 and report["runs"][0]["outcome"] == "crash"


def test_bundled_scenario_runs_without_its_files(tmp_path: Path) -> None:
    """A scenario that is not built in travels with the job: the worker needs none of its
    files on disk (here they are deleted before the job runs)."""
    source = REPO / "src" / "tampbt" / "scenarios" / "tasks"
    mine = tmp_path / "mine"
    mine.mkdir()
    for name in ("bartender_tamp.xml", "bartender_domain.pddl", "bartender_problem.pddl"):
        shutil.copy(source / name, mine / name)
    bundle = bundle_scenario(str(mine / "bartender_tamp.xml"))
    assert sorted(f for f, _ in bundle.files) == [
        "bartender_domain.pddl", "bartender_problem.pddl", "bartender_tamp.xml"]
    shutil.rmtree(mine)
    campaign = Campaign(str(mine / "bartender_tamp.xml"), (0,), ("open-loop",),
                        (Group("drop", kinds=("drop",)),))
    (job,) = campaign.jobs()
    record = run_job(job, bundle)
    assert record["outcome"] == "failure", record.get("reason")  # open loop drops it
    assert record["applied"] is True


def test_bundle_carries_the_models_meshes(tmp_path: Path) -> None:
    """A scene's own URDF travels with its meshes, binary ones byte for byte (an imported
    Kautham problem: models/NAME.urdf and models/NAME_meshes/)."""
    import pybullet
    import trimesh

    source = REPO / "src" / "tampbt" / "scenarios"
    mine = tmp_path / "mine"
    (mine / "models" / "crate_meshes").mkdir(parents=True)
    for name in ("bartender_domain.pddl", "bartender_problem.pddl"):
        shutil.copy(source / "tasks" / name, mine / name)
    config = (source / "tasks" / "bartender_tamp.xml").read_text()
    (mine / "t.xml").write_text(config.replace('scene="bartender"', 'scene="scene.xml"'))
    scene = (source / "bartender.xml").read_text()
    scene = scene.replace("</scene>", '  <obstacle name="crate" urdf="models/crate.urdf" '
                          'xyz="3 3 0"/>\n</scene>')
    (mine / "scene.xml").write_text(scene)
    stl = trimesh.creation.box((0.2, 0.2, 0.2)).export(file_type="stl")
    assert isinstance(stl, bytes) and b"\x00" in stl
    (mine / "models" / "crate_meshes" / "crate.stl").write_bytes(stl)
    link = ('<link name="l"><collision><geometry><mesh filename="crate_meshes/crate.stl"/>'
            '</geometry></collision><inertial><mass value="0"/><inertia ixx="0" ixy="0" '
            'ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>')
    (mine / "models" / "crate.urdf").write_text(f'<robot name="crate">{link}</robot>')
    bundle = bundle_scenario(str(mine / "t.xml"))
    assert sorted(f for f, _ in bundle.files) == [
        "bartender_domain.pddl", "bartender_problem.pddl", "models/crate.urdf",
        "models/crate_meshes/crate.stl", "scene.xml", "t.xml"]
    shutil.rmtree(mine)
    materialized = bundle.materialize(tmp_path / "job")
    assert (materialized.parent / "models/crate_meshes/crate.stl").read_bytes() == stl
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(materialized.parent / "models/crate.urdf"),
                                 physicsClientId=client)
        low, high = pybullet.getAABB(body, -1, physicsClientId=client)
        assert high[0] - low[0] == pytest.approx(0.2, abs=0.01)
    finally:
        pybullet.disconnect(client)


def test_a_group_whose_every_run_crashed_is_plotted(tmp_path: Path) -> None:
    """0 of 6: the Wilson interval's lower end is 0 up to rounding, never a negative bar."""
    from tampbt.evaluation.report import write_results

    campaign = Campaign("bartender", tuple(range(6)), ("trees",), (Group("nudge", kinds=("nudge",)),))
    records = [{"id": job.id, "group": "nudge", "strategy": "trees", "seed": job.seed,
                "outcome": "crash", "reason": "InputError: x", "wall_s": 0.1}
               for job in campaign.jobs()]
    result, pictures = write_results(campaign, records, tmp_path)
    assert result["groups"][0]["crashes"] == 6 and result["groups"][0]["success"] == 0
    assert {p.name for p in pictures} >= {"success.png"}


def test_bundle_stays_inside_its_folder(tmp_path: Path) -> None:
    """Files above the configuration's folder keep their relative places, and no bundle
    writes outside the worker's folder."""
    bundle = Bundle("tasks/t.xml", (("tasks/t.xml", "config"), ("../scenes/s.xml", "scene"),
                                    ("../../../../../../../../tmp/evil", "x")))
    config = bundle.materialize(tmp_path / "job")
    assert config.read_text() == "config"
    assert (config.parent / "../../scenes/s.xml").resolve().read_text() == "scene"
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(written) == 3 and all(p.is_relative_to(tmp_path / "job") for p in written)
    with pytest.raises(ValueError, match="outside"):
        Bundle("t.xml", (("t.xml", ""), ("/etc/evil", ""))).materialize(tmp_path / "abs")


# -- campaign files -----------------------------------------------------------------------

BAD_FILES = [
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "runs": [\n'
     '  {"name": "a", "kinds": ["nudge"]},\n  {"name": "a", "kinds": ["drop"]}\n ]\n}',
     5, "given twice"),  # the line names the first "a"
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "seedz": 3\n}', 4,
     "unknown key 'seedz'"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n'
     ' "strategies": ["trees", "psychic"]\n}', 4, "unknown strategy 'psychic'"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "runs": [\n'
     '  {"name": "x", "perturb": ["wobble@1"]}\n ]\n}', 5, "unknown perturbation"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "runs": [\n'
     '  {"name": "y", "kinds": ["nudge", "explode"]}\n ]\n}', 5, "kinds"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "seeds": 0\n}', 4,
     "\"seeds\""),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n'
     ' "windows": {"nudge": [3, 1]}\n}', 4, "window of 'nudge'"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n'
     ' "windows": {"wobble": [1, 2]}\n}', 4, "unknown perturbation 'wobble'"),
    ('{\n "format": "tampbt-campaign/9",\n "scenario": "bartender"\n}', 2,
     "unknown campaign format"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "noise": -1\n}', 4,
     "\"noise\""),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "baseline": true\n}', 4,
     "baseline"),
    ('{\n "format": "tampbt-campaign/1",\n "scenario": "bartender",\n "runs": [\n}', 5,
     "not valid JSON"),  # where the parser stopped
]


@pytest.mark.parametrize(("text", "line", "needle"), BAD_FILES)
def test_campaign_file_errors_name_file_and_line(tmp_path: Path, text: str, line: int,
                                                  needle: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        read_campaign(path, warn=lambda message: None)
    assert caught.value.file == str(path)
    assert caught.value.line == line, str(caught.value)
    assert needle in caught.value.message, caught.value.message


def test_campaign_file_error_on_the_command_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text(BAD_FILES[1][0])
    result = run_cli("campaign", str(path), "-o", str(tmp_path / "out"))
    assert_one_line_error(result, f"{path}:4:", "unknown key 'seedz'")
    assert not (tmp_path / "out").exists()


def test_old_file_without_format_is_read_with_a_warning(tmp_path: Path) -> None:
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"scenario": "bartender", "seeds": 2, "baseline": True,
                                "runs": [{"name": "n", "perturb": ["nudge@1"]}]}))
    warnings: list[str] = []
    campaign = read_campaign(path, warn=warnings.append)
    assert campaign.strategies == ("trees", "open-loop")
    assert len(warnings) == 1 and FORMAT in warnings[0] and str(path) in warnings[0]


PERTURB = st.sampled_from(["nudge@1", "nudge:drink_cola@0.5", "relocate:drink_juice@8",
                           "drop@12", "obstacle:ahead@6.5", "nudge#20", "remove@3", "goal@4"])
NAME = st.text(alphabet="abcdefghijklmnop+-_", min_size=1, max_size=8)
WINDOW = st.tuples(st.floats(0, 30, allow_nan=False), st.floats(0, 30, allow_nan=False)
                   ).map(lambda w: (min(w), max(w)))


@st.composite
def campaigns(draw: st.DrawFn) -> Campaign:
    windows = {**WINDOWS, **draw(st.dictionaries(st.sampled_from(sorted(WINDOWS)), WINDOW))}
    names = draw(st.lists(NAME, min_size=1, max_size=4, unique=True))
    groups = tuple(
        Group(name, kinds=tuple(draw(st.lists(st.sampled_from(sorted(windows)), min_size=1,
                                              max_size=3))))
        if draw(st.booleans()) else
        Group(name, perturb=tuple(draw(st.lists(PERTURB, min_size=1, max_size=3))))
        for name in names)
    seeds = tuple(draw(st.lists(st.integers(0, 10_000), min_size=1, max_size=5, unique=True)))
    strategies = tuple(draw(st.lists(st.sampled_from(STRATEGIES), min_size=1, unique=True)))
    return Campaign("bartender", seeds, strategies, groups,
                    draw(st.floats(0, 0.05, allow_nan=False)),
                    draw(st.floats(1, 500, allow_nan=False)), windows)


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(campaign=campaigns())
def test_to_json_read_back_gives_the_same_jobs(tmp_path: Path, campaign: Campaign) -> None:
    path = tmp_path / "round.json"
    path.write_text(json.dumps(campaign.to_json(), indent=1))
    again = read_campaign(path, warn=lambda message: pytest.fail(message))
    assert again.jobs() == campaign.jobs()
    assert again.fingerprint() == campaign.fingerprint()
