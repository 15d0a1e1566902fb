"""Outputs that appear whole or not at all: a file is written to a temporary file beside it
and renamed into place; a folder is built beside its target and renamed onto it.

On an error (any exception, Ctrl-C included) the temporary file or folder is removed and
the target is left as it was (a Ctrl-C while a temporary is made, removed or swapped in
takes effect just after, so none is left behind), so a reader never sees a half-written output and nothing is
left behind. Temporary names start with a dot and the target's name
(``.main.png.k2j3.tmp``), in the target's folder, so the final rename stays on one file
system. The target's folder must exist (:func:`atomic_folder` creates its parents).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from tampbt.interrupts import deferred_interrupts

__all__ = ["atomic_folder", "folder_beside", "write_bytes_atomic", "write_text_atomic"]


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file beside it, renamed into place.
    The file is created as :func:`tempfile.mkstemp` creates it (readable by its owner)."""
    target = Path(path)
    with deferred_interrupts():  # a Ctrl-C between making and removing would leave it
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp",
                                   dir=target.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    return target


def write_text_atomic(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """:func:`write_bytes_atomic` of ``text`` encoded (no newline translation)."""
    return write_bytes_atomic(path, text.encode(encoding))


@contextmanager
def folder_beside(path: Path, suffix: str = "") -> Iterator[Path]:
    """A fresh empty folder beside ``path`` (in its folder), removed with what it holds
    when the block ends, however it ends: the staging area of a multi-step replacement.
    A Ctrl-C while it is made or removed takes effect after (else it could be left)."""
    with deferred_interrupts():
        stage = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=suffix,
                                      dir=path.parent))
    try:
        yield stage
    finally:
        with deferred_interrupts():
            shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def atomic_folder(out_dir: Path) -> Iterator[Path]:
    """A fresh folder beside ``out_dir`` to write into: when the block ends it replaces
    ``out_dir`` at once; on an error it is removed, with the folders above ``out_dir``
    that were made for it, so nothing half-written (nor an empty parent) is left."""
    made = [p for p in (out_dir.parent, *out_dir.parent.parents) if not p.exists()]
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    with deferred_interrupts():
        work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        yield work
    except BaseException:
        with deferred_interrupts():
            shutil.rmtree(work, ignore_errors=True)
            for folder in made:  # deepest first; one that holds something else stays
                try:
                    folder.rmdir()
                except OSError:
                    break
        raise
    with deferred_interrupts():  # the swap is one step to a reader, and to Ctrl-C
        if out_dir.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
            out_dir.rename(old / "previous")
            shutil.rmtree(old, ignore_errors=True)
        work.rename(out_dir)
