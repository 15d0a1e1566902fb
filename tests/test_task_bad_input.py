"""Bad input to `tampbt plan-task`: one clear line naming file, line and fix; no traceback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import assert_one_line_error, run_cli
from tampbt.task.examples import PICK_PLACE_DOMAIN, blocksworld, pick_and_place

PROBLEM = pick_and_place(2)[1]


def _files(tmp_path: Path, domain: str = PICK_PLACE_DOMAIN, problem: str = PROBLEM):
    d, p = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    d.write_text(domain)
    p.write_text(problem)
    return str(d), str(p)


def test_syntax_error_names_line_and_column(tmp_path: Path) -> None:
    broken = PICK_PLACE_DOMAIN.replace("(robot-at ?r ?from)\n", "(robot-at ?r ?from\n", 1)
    d, p = _files(tmp_path, domain=broken)
    line = assert_one_line_error(run_cli("plan-task", d, p), d, "missing ')'")
    assert ":1:1:" in line  # the unclosed '(' is the define's: everything after is swallowed


def test_unexpected_close_paren(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem=PROBLEM.replace("(hand-empty rob)", "(hand-empty rob))"))
    assert_one_line_error(run_cli("plan-task", d, p), f"{p}:5:3:", "closed at line 4 column 67")


def test_unknown_type_names_token_and_suggests(tmp_path: Path) -> None:
    d, p = _files(tmp_path, domain=PICK_PLACE_DOMAIN.replace("?o - movable ?g", "?o - movabel ?g", 1))
    line = assert_one_line_error(run_cli("plan-task", d, p), f"{d}:", "unknown type 'movabel'")
    assert "did you mean 'movable'" in line


def test_unknown_type_on_unused_parameter_is_an_error_not_unsolvable(tmp_path: Path) -> None:
    domain = PICK_PLACE_DOMAIN.replace(
        ":parameters (?r - robot ?from - region ?to - region)",
        ":parameters (?r - robot ?from - region ?to - region ?unused - gadget)")
    d, p = _files(tmp_path, domain=domain)
    assert_one_line_error(run_cli("plan-task", d, p), "unknown type 'gadget'")


def test_undefined_predicate(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem=PROBLEM.replace("(hand-empty rob)", "(handempty rob)"))
    line = assert_one_line_error(run_cli("plan-task", d, p), f"{p}:",
                                 "undefined predicate 'handempty'")
    assert "hand-empty" in line


def test_wrong_arity_in_problem(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem=PROBLEM.replace("(robot-at rob r1)", "(robot-at rob)"))
    assert_one_line_error(run_cli("plan-task", d, p), f"{p}:4:",
                          "'robot-at' takes 2 argument(s), got 1")


def test_unknown_object(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem=PROBLEM.replace("(robot-at rob r1)", "(robot-at robo r1)"))
    assert_one_line_error(run_cli("plan-task", d, p), "unknown object 'robo'")


def test_conflicting_duplicate_object_is_refused(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem=PROBLEM.replace("rob - robot", "rob - robot r1 - movable"))
    assert_one_line_error(run_cli("plan-task", d, p), "object 'r1' declared as",
                          "already as 'movable'")


def test_empty_file(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem="; nothing here\n")
    assert_one_line_error(run_cli("plan-task", d, p), p, "empty")


def test_deeply_nested_parentheses(tmp_path: Path) -> None:
    d, p = _files(tmp_path, problem="(" * 5000 + ")" * 5000)
    assert_one_line_error(run_cli("plan-task", d, p), p, "nested deeper")


def test_domain_and_problem_swapped(tmp_path: Path) -> None:
    d, p = _files(tmp_path)
    assert_one_line_error(run_cli("plan-task", p, d), "this is a problem file")


def test_missing_file(tmp_path: Path) -> None:
    d, _ = _files(tmp_path)
    assert_one_line_error(run_cli("plan-task", d, str(tmp_path / "nope.pddl")),
                          "nope.pddl", "file not found")


def test_bad_flag() -> None:
    result = run_cli("plan-task", "a", "b", "--planner", "magic")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "invalid choice: 'magic'" in result.stderr
    result = run_cli("plan-task", "a", "b", "--timeout", "-1")
    assert result.returncode == 2 and "must be positive" in result.stderr


@pytest.mark.parametrize("planner", ["ff", "lama-first", "pyperplan"])
def test_unsolvable_says_unsolvable(tmp_path: Path, planner: str) -> None:
    # o1 must end in r3 but no robot can get there: nothing connects... the robot is
    # removed from the problem so nothing can ever move.
    problem = PROBLEM.replace("(robot-at rob r1)", "")
    d, p = _files(tmp_path, problem=problem)
    result = run_cli("plan-task", d, p, "--planner", planner, "--json")
    payload = json.loads(result.stdout)
    assert payload["status"] == "unsolvable", payload
    assert result.returncode == 1
    text = run_cli("plan-task", d, p, "--planner", planner)
    assert text.returncode == 1 and "unsolvable" in text.stderr and "Traceback" not in text.stderr


def test_timeout_says_timeout(tmp_path: Path) -> None:
    d, p = _files(tmp_path, *blocksworld(90))
    result = run_cli("plan-task", d, p, "--timeout", "0.05", "--json")
    payload = json.loads(result.stdout)
    assert payload["status"] == "timeout" and result.returncode == 3
    assert payload["time_s"] < 2.0  # tampbt enforces the limit itself


def test_json_output_shape(tmp_path: Path) -> None:
    d, p = _files(tmp_path)
    result = run_cli("plan-task", d, p, "--json")
    assert result.returncode == 0
    payload = json.loads(result.stdout)
    assert payload["status"] == "solved" and payload["planner"] == "ff"
    assert payload["length"] == len(payload["plan"]) > 0
    assert all(step.startswith("(") and step.endswith(")") for step in payload["plan"])
    assert isinstance(payload["time_s"], float)


def test_text_output(tmp_path: Path) -> None:
    d, p = _files(tmp_path)
    result = run_cli("plan-task", d, p)
    lines = result.stdout.strip().splitlines()
    assert result.returncode == 0 and lines[0].startswith("(")
    assert lines[-1].startswith("; length ")


def test_negated_init_atom_is_warned_with_its_line_and_ignored(tmp_path: Path) -> None:
    problem = PROBLEM.replace("(hand-empty rob)", "(hand-empty rob)\n    (not (holding rob o1))")
    d, p = _files(tmp_path, problem=problem)
    result = run_cli("plan-task", d, p, "--json")
    assert result.returncode == 0, result.stderr
    payload = json.loads(result.stdout)
    assert payload["status"] == "solved"
    line = next(i for i, text in enumerate(problem.splitlines(), 1) if "(not (holding" in text)
    assert f"{p}:{line}: warning: (not (holding rob o1)) in :init is ignored" in result.stderr
    assert payload["warnings"] and "ignored" in payload["warnings"][0]


def test_negated_init_atom_is_still_checked(tmp_path: Path) -> None:
    problem = PROBLEM.replace("(hand-empty rob)", "(hand-empty rob) (not (holdin rob o1))")
    d, p = _files(tmp_path, problem=problem)
    assert_one_line_error(run_cli("plan-task", d, p), f"{p}:", "undefined predicate 'holdin'")


def test_negated_init_atom_that_contradicts_a_listed_one(tmp_path: Path) -> None:
    problem = PROBLEM.replace("(hand-empty rob)", "(hand-empty rob) (not (hand-empty rob))")
    d, p = _files(tmp_path, problem=problem)
    assert_one_line_error(run_cli("plan-task", d, p), f"{p}:", "both listed and negated")
