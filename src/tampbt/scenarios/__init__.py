"""Built-in scenes, found by name: ``panda-table``, ``kuka-table``, ``kuka-gripper``,
``xarm-table``, ``bartender``, ``rooms``.

Each is a scene file in this package (see docs/scene.md); URDFs come from pybullet_data
or sit next to the scene file, so nothing outside the installed package is needed.
"""

from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).parent
_SCENES = {
    "panda-table": "panda_table.xml",
    "kuka-table": "kuka_table.xml",
    "kuka-gripper": "kuka_gripper.xml",
    "xarm-table": "xarm_table.xml",
    "bartender": "bartender.xml",
    "tower-table": "tower_table.xml",
    "rooms": "rooms.xml",
}

DEFAULT_SCENE = "panda-table"


def builtin_scene_names() -> tuple[str, ...]:
    """Names of the built-in scenes."""
    return tuple(_SCENES)


def builtin_scene_path(name: str) -> Path | None:
    """Path of the built-in scene ``name``, or ``None`` when there is no such scene."""
    file = _SCENES.get(name)
    return _HERE / file if file else None


def scene_path(name: str) -> Path:
    """Path of the built-in scene ``name``; KeyError listing the names otherwise."""
    path = builtin_scene_path(name)
    if path is None:
        raise KeyError(f"no built-in scene {name!r} (known: {', '.join(_SCENES)})")
    return path


def load_scene(name_or_path: str | Path):  # type: ignore[no-untyped-def]
    """The built-in scene ``name`` or the scene file at a path (see
    :func:`tampbt.geometry.scene.load_scene`)."""
    from tampbt.geometry.scene import load_scene as _load

    return _load(name_or_path)
