"""`tampbt plan` end to end: files written, loadable trees, clean errors."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import assert_one_line_error, run_cli
from tampbt.bt import Factory
from tampbt.generate import register_nodes


def test_plan_rearrange_writes_loadable_trees(tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run_cli("plan", "rearrange", "-o", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["length"] == 4 and summary["plan"][0] == "(pick panda cube_red table)"
    for name in ("main.xml", "execute_plan.xml", "actions/PICK1.xml", "solution.json",
                 "report.md", "main.png", "PICK1.png"):
        assert (out / name).is_file(), name
    assert (out / "main.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    factory = Factory()
    register_nodes(factory)
    tree = factory.create_tree_from_file(out / "main.xml")
    assert any(node.name == "PICK1" for node in tree.nodes)
    assert "| 1 | PICK1 |" in (out / "report.md").read_text()


def test_plan_unknown_example_is_one_line(tmp_path: Path) -> None:
    result = run_cli("plan", "bartendr", "-o", str(tmp_path / "o"))
    assert_one_line_error(result, "bartendr", "built-in: bartender, rearrange")
    assert not (tmp_path / "o").exists()


def test_plan_bad_config_leaves_no_output(tmp_path: Path) -> None:
    config = tmp_path / "tamp.xml"
    config.write_text("<tamp><files domain='d.pddl' problem='p.pddl' scene='panda-table'/>"
                      "</tamp>")
    result = run_cli("plan", str(config), "-o", str(tmp_path / "o"))
    assert_one_line_error(result, f"{config}:1:", "domain file not found")
    assert not (tmp_path / "o").exists()
