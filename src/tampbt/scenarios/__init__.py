"""Built-in scenes and TAMP examples, found by name.

Scenes: ``panda-table``, ``kuka-table``, ``kuka-gripper``, ``xarm-table``, ``bartender``,
``tower-table``, ``rooms``. Each is a scene file in this package (see docs/scene.md); URDFs
come from pybullet_data or sit next to the scene file, so nothing outside the installed
package is needed. :func:`load_scene` takes a name or a path and reads the file with
:func:`tampbt.geometry.scene.read_scene`; geometry itself knows no names.

TAMP examples (:data:`EXAMPLES`, :func:`resolve_config`): the configurations in ``tasks/``
that ``tampbt plan``, ``run``, ``campaign`` and ``ros`` accept by name.
"""

from __future__ import annotations

from pathlib import Path

from tampbt.errors import InputError, UsageError
from tampbt.geometry.scene import Scene, read_scene

_HERE = Path(__file__).parent
TASKS = _HERE / "tasks"
EXAMPLES = {"bartender": TASKS / "bartender_tamp.xml", "rearrange": TASKS / "rearrange_tamp.xml",
            "xarm": TASKS / "xarm_tamp.xml", "kuka": TASKS / "kuka_tamp.xml",
            "bar": TASKS / "bar_tamp.xml", "bar-configured": TASKS / "bar_configured_tamp.xml",
            "tower": TASKS / "tower_tamp.xml",
            "rooms": TASKS / "rooms_tamp.xml"}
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


def load_scene(name_or_path: str | Path) -> Scene:
    """A scene by file path, or by the name of a built-in scene (``panda-table``, ...)."""
    text = str(name_or_path)
    path = builtin_scene_path(text)
    if path is not None:
        return read_scene(path)
    p = Path(text)
    if not p.exists() and p.suffix == "":
        names = ", ".join(builtin_scene_names())
        raise InputError(f"no scene file or built-in scene called {text!r}", hint=f"built-in: {names}")
    return read_scene(p)


def resolve_config(name: str) -> str:
    """A built-in example's configuration path, or ``name`` itself."""
    if name in EXAMPLES:
        return str(EXAMPLES[name])
    if not Path(name).exists():
        raise UsageError(f"no TAMP configuration or built-in example called {name!r}",
                         hint="built-in: " + ", ".join(EXAMPLES))
    return name
