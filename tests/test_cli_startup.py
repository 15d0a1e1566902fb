"""Start-up: a command imports only what it needs (issue 24, item 4). `tampbt --help`
loads no subcommand's module; `tampbt plan-task` loads no geometry, physics or motion
planning. Measured as the modules imported, not as time (bench/task_planning.py times it)."""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import subprocess
import sys

import pytest

from tampbt.cli import COMMANDS, build_parser

HEAVY = ("numpy", "pybullet", "ompl", "trimesh", "viser", "graphviz", "tampbt.geometry",
         "tampbt.motion", "tampbt.execution", "tampbt.bt")


def _help(parser: argparse.ArgumentParser) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
        parser.parse_args(["--help"])
    return out.getvalue()


def test_the_help_without_the_modules_is_the_help_with_them() -> None:
    assert _help(build_parser(["--help"])) == _help(build_parser())


def test_each_commands_help_line_is_its_modules_own() -> None:
    full = build_parser()
    [subparsers] = [a for a in full._actions if isinstance(a, argparse._SubParsersAction)]
    lines = {a.dest: a.help for a in subparsers._choices_actions}
    assert lines == {name: line for name, (_, line) in COMMANDS.items()}


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_command_parses_with_only_its_module(name: str) -> None:
    parser = build_parser([name, "--help"])
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as done:
        parser.parse_args([name, "--help"])
    assert done.value.code == 0
    assert f"usage: tampbt {name}" in out.getvalue()


_IMPORTED = """
import json, sys
from tampbt.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as done:
    code = done.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _modules(*args: str) -> tuple[int, set[str]]:
    result = subprocess.run([sys.executable, "-c", _IMPORTED, *args], capture_output=True,
                            text=True, timeout=120)
    last = json.loads(result.stdout.strip().splitlines()[-1])
    return last["code"], set(last["modules"])


def _heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in HEAVY or
                  any(m == h or m.startswith(h + ".") for h in HEAVY))


def test_help_imports_no_command_module() -> None:
    code, modules = _modules("--help")
    assert code == 0
    assert _heavy(modules) == []
    assert not [m for m in modules if m.startswith("tampbt.cli.") and m != "tampbt.cli"]


def test_plan_task_imports_no_geometry_physics_or_motion(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tampbt.task.examples import blocksworld, write_example

    domain, problem = write_example(blocksworld(4), tmp_path, "bw")
    code, modules = _modules("plan-task", str(domain), str(problem))
    assert code == 0
    assert _heavy(modules) == []
