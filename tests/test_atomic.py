"""tampbt.atomic: outputs appear whole or not at all, and no temporary is left behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from tampbt import atomic
from tampbt.atomic import atomic_folder, folder_beside, write_bytes_atomic, write_text_atomic


def test_write_text_replaces_the_target_and_leaves_nothing_else(tmp_path: Path) -> None:
    target = tmp_path / "problem.pddl"
    target.write_text("old\n")
    assert write_text_atomic(target, "(define)\n") == target
    assert target.read_text() == "(define)\n"
    assert write_bytes_atomic(tmp_path / "main.png", b"\x89PNG") == tmp_path / "main.png"
    assert (tmp_path / "main.png").read_bytes() == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["main.png", "problem.pddl"]


def test_a_failed_write_leaves_the_old_target_and_no_temporary(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "report.md"
    target.write_text("old\n")

    def fail(src: str, dst: Path) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(atomic.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        write_text_atomic(target, "new\n")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]


def test_an_interrupted_write_creates_no_partial_target(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real_fdopen = atomic.os.fdopen

    class Interrupted:
        def __init__(self, fd: int, mode: str) -> None:
            self.handle = real_fdopen(fd, mode)

        def __enter__(self) -> Interrupted:
            return self

        def __exit__(self, *exc: object) -> None:
            self.handle.close()

        def write(self, data: bytes) -> None:
            self.handle.write(data[:1])
            raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fdopen", Interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_bytes_atomic(tmp_path / "main.png", b"\x89PNG")
    assert list(tmp_path.iterdir()) == []


def test_atomic_folder_replaces_whole_or_not_at_all(tmp_path: Path) -> None:
    out = tmp_path / "sub" / "imported"
    with atomic_folder(out) as work:
        (work / "a.txt").write_text("1")
    assert [p.name for p in out.iterdir()] == ["a.txt"]
    with pytest.raises(RuntimeError), atomic_folder(out) as work:
        (work / "b.txt").write_text("2")
        raise RuntimeError("half way")
    assert [p.name for p in out.iterdir()] == ["a.txt"]
    with atomic_folder(out) as work:
        (work / "c.txt").write_text("3")
    assert [p.name for p in out.iterdir()] == ["c.txt"]
    assert [p.name for p in out.parent.iterdir()] == ["imported"]


def test_folder_beside_is_removed_however_the_block_ends(tmp_path: Path) -> None:
    target = tmp_path / "out"
    with folder_beside(target, suffix=".tmp") as stage:
        assert stage.parent == tmp_path and stage.name.startswith(".out.")
        assert stage.name.endswith(".tmp")
        (stage / "x").write_text("x")
    with pytest.raises(ValueError), folder_beside(target) as stage:
        raise ValueError
    assert list(tmp_path.iterdir()) == []
