"""What both Kautham imports (a tampconfig's, a problem file's alone) write with: numbers as
the written XML has them, and the unit scale and body names they agree on. (Their output
folder appears whole or not at all: :func:`tampbt.atomic.atomic_folder`.)"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from tampbt.kautham.problem import KauthamBody
from tampbt.kautham.resolve import read_xml


def fmt(value: float) -> str:
    """``value`` with 9 significant digits, ``-0`` written ``0``."""
    text = f"{value:.9g}"
    return "0" if text == "-0" else text


def values(numbers: Sequence[float]) -> str:
    """``numbers`` as :func:`fmt` writes them, separated by spaces."""
    return " ".join(fmt(v) for v in numbers)


def metres_per_unit(robot: KauthamBody) -> float:
    """Metres per Kautham unit: the Table_Rooms scenes are in centimetres (base limits of
    hundreds of units); TIAGo's are in metres."""
    extent = max((abs(v) for lim in robot.limits for v in (lim.min, lim.max)), default=0.0)
    return 0.01 if extent > 20.0 else 1.0


def body_name(body: KauthamBody, urdf: Path) -> str:
    """A robot's or obstacle's Kautham name: its ``<KauthamName>``, else the name of the
    URDF ``urdf`` (its file stem if it has none)."""
    root = read_xml(urdf, "URDF model", "robot")
    return body.kautham_name or root.attrib.get("name", "").strip() or urdf.stem


