"""What both Kautham imports (a tampconfig's, a problem file's alone) write with: numbers as
the written XML has them, the unit scale and body names they agree on, and an output folder
that appears whole or not at all."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from tampbt.kautham.problem import Body
from tampbt.kautham.resolve import read_xml


def fmt(value: float) -> str:
    """``value`` with 9 significant digits, ``-0`` written ``0``."""
    text = f"{value:.9g}"
    return "0" if text == "-0" else text


def values(numbers: Sequence[float]) -> str:
    """``numbers`` as :func:`fmt` writes them, separated by spaces."""
    return " ".join(fmt(v) for v in numbers)


def metres_per_unit(robot: Body) -> float:
    """Metres per Kautham unit: the Table_Rooms scenes are in centimetres (base limits of
    hundreds of units); TIAGo's are in metres."""
    extent = max((abs(v) for lim in robot.limits for v in (lim.min, lim.max)), default=0.0)
    return 0.01 if extent > 20.0 else 1.0


def body_name(body: Body, urdf: Path) -> str:
    """A robot's or obstacle's Kautham name: its ``<KauthamName>``, else the name of the
    URDF ``urdf`` (its file stem if it has none)."""
    root = read_xml(urdf, "URDF model", "robot")
    return body.kautham_name or root.attrib.get("name", "").strip() or urdf.stem


@contextmanager
def atomic_folder(out_dir: Path) -> Iterator[Path]:
    """A fresh folder beside ``out_dir`` to write into: when the block ends it replaces
    ``out_dir`` at once; on an error it is removed, so nothing half-written is left."""
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        yield work
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    if out_dir.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
        out_dir.rename(old / "previous")
        shutil.rmtree(old, ignore_errors=True)
    work.rename(out_dir)
