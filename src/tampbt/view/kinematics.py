"""The robot as the browser view draws it: its URDF loaded with yourdfpy (``package://``
mesh paths resolved here), where its URDF base stands in the world, and forward
kinematics of planned trajectories (the end-effector polyline of the running step)."""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tampbt.errors import InputError
from tampbt.geometry.scene import BASE_JOINTS, RobotSpec

if TYPE_CHECKING:
    import yourdfpy

__all__ = ["RobotModel", "load_urdf", "resolve_mesh_path", "rows_to_points"]


def resolve_mesh_path(filename: str, urdf_dir: Path) -> str:
    """The file a URDF's mesh ``filename`` names. ``package://pkg/a.obj`` is looked up
    relative to the URDF's folder and its parents, with and without the package name
    (pybullet_data's URDFs write ``package://meshes/...`` next to the file);
    ``file://`` and relative paths are taken from the URDF's folder."""
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if not filename.startswith("package://"):
        path = Path(filename)
        return str(path if path.is_absolute() else urdf_dir / path)
    rest = Path(filename[len("package://"):])
    tails = [rest] + ([Path(*rest.parts[1:])] if len(rest.parts) > 1 else [])
    for folder in (urdf_dir, *urdf_dir.parents):
        for tail in tails:
            candidate = folder / tail
            if candidate.is_file():
                return str(candidate)
    return str(urdf_dir / rest)  # yourdfpy reports the missing mesh itself


def _benign(record: logging.LogRecord) -> bool:
    # yourdfpy logs an XML declaration it cannot read (pybullet_data's table.urdf says
    # version 0.0) as two errors, then parses the file fine: not worth a word
    text = record.getMessage()
    return not ("Unsupported version" in text or "Using different parsing approach" in text)


def load_urdf(path: str | Path, *, meshes: bool = True) -> yourdfpy.URDF:
    """The URDF at ``path`` through yourdfpy, its mesh paths resolved by
    :func:`resolve_mesh_path` (viser's own loader misreads ``package://`` paths)."""
    import yourdfpy

    if Path(path).suffix.lower() != ".urdf":
        raise InputError(f"{Path(path).name} is not a URDF file",
                         hint="the browser view draws URDF robots and bodies only")
    logger = logging.getLogger("yourdfpy.urdf")
    if _benign not in logger.filters:
        logger.addFilter(_benign)

    urdf_path = Path(path)
    folder = urdf_path.resolve().parent
    try:
        return yourdfpy.URDF.load(
            str(urdf_path), build_scene_graph=True, load_meshes=meshes,
            build_collision_scene_graph=False, load_collision_meshes=False,
            filename_handler=lambda fname: resolve_mesh_path(fname, folder))
    except Exception as error:  # yourdfpy raises whatever its parser meets
        raise InputError(f"cannot load URDF {urdf_path}: {type(error).__name__} {error}",
                         hint="the browser view draws URDF robots and bodies only") from None


def _planar(x: float, y: float, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[0, 3], m[1, 3] = x, y
    return m


class RobotModel:
    """Forward kinematics of one robot of a scene (no meshes loaded: fast to make)."""

    def __init__(self, robot: RobotSpec) -> None:
        self.robot = robot
        self.urdf = load_urdf(robot.urdf, meshes=False)
        self.root_link = self.urdf.base_link
        self._actuated = tuple(self.urdf.actuated_joint_names)

    def base_matrix(self, base: Sequence[float] | None) -> np.ndarray:
        """World transform of the URDF's base link: the base frame (x, y, yaw) of a
        mobile robot, then the robot's mounting pose."""
        mount = self.robot.base.matrix()
        if self.robot.mobile_base is None or base is None:
            return mount
        return _planar(float(base[0]), float(base[1]), float(base[2])) @ mount

    def joint_values(self, values: Mapping[str, float]) -> np.ndarray:
        """The URDF's actuated joints in its own order, from ``values`` by name (joints
        not named keep 0)."""
        return np.array([float(values.get(name, 0.0)) for name in self._actuated])

    def link_position(self, link: str, values: Mapping[str, float],
                      base: Sequence[float] | None) -> np.ndarray:
        """World position of ``link`` with joints at ``values`` and the base at ``base``."""
        self.urdf.update_cfg(self.joint_values(values))
        local = self.urdf.get_transform(link, self.root_link)
        return (self.base_matrix(base) @ local)[:3, 3]

    def end_effector_path(self, joint_names: Sequence[str], samples: Sequence[Sequence[float]],
                          current: Mapping[str, float], base: Sequence[float] | None
                          ) -> np.ndarray:
        """End-effector positions (N x 3) along trajectory ``samples`` (rows over
        ``joint_names``); joints and base coordinates the trajectory does not move stay
        at ``current`` and ``base``."""
        points = []
        for row in samples:
            values = dict(current)
            values.update(zip(joint_names, (float(v) for v in row), strict=True))
            pose = list(base) if base is not None else None
            if pose is not None:
                for i, name in enumerate(BASE_JOINTS):
                    if name in values:
                        pose[i] = values[name]
            points.append(self.link_position(self.robot.end_effector, values, pose))
        return np.array(points).reshape(-1, 3)


def rows_to_points(model: RobotModel, names: Sequence[str],
                   rows: Sequence[Sequence[float | None]], current: Sequence[float],
                   base: Sequence[float] | None, fingers: Mapping[str, float] | None = None
                   ) -> np.ndarray:
    """End-effector path (N x 3) of recorded path rows (see
    :func:`tampbt.execution.record.path_rows`: values over ``names``, ``None`` where a
    trajectory leaves a joint alone, which then stays at ``current``)."""
    now = {n: float(v) for n, v in zip(names, current, strict=True)}
    now.update(fingers or {})
    filled = [[now[n] if v is None else float(v) for n, v in zip(names, row, strict=True)]
              for row in rows]
    return model.end_effector_path(names, filled, now, base)
