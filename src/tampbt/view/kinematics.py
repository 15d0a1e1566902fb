"""The robot as the browser view draws it: its URDF loaded with yourdfpy (``package://``
mesh paths resolved here), where its URDF base stands in the world, and forward
kinematics of planned trajectories (the end-effector polyline of the running step).

A robot yourdfpy cannot read (an SDF model, pybullet_data's ``kuka_with_gripper2.sdf``) is
read by pybullet instead, as the simulation reads it: :class:`BulletBody` gives its links'
frames and visual shapes from a DIRECT client of its own (an SDF obstacle or object's
too), :class:`BulletModel` its forward kinematics. :func:`robot_model` picks."""

from __future__ import annotations

import contextlib
import logging
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tampbt.errors import InputError
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import BASE_JOINTS, RobotSpec

if TYPE_CHECKING:
    import yourdfpy

__all__ = ["BulletBody", "BulletModel", "LinkVisual", "UrdfKinematics", "load_urdf", "resolve_mesh_path",
           "robot_model", "rows_to_points"]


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
                         hint="yourdfpy reads URDF files (SDF models: BulletBody)")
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
                         hint="check the file loads in pybullet; the view reads it with "
                         "yourdfpy") from None


def _planar(x: float, y: float, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[0, 3], m[1, 3] = x, y
    return m


class _Kinematics:
    """Forward kinematics of one robot of a scene: what the planned-path drawing needs."""

    robot: RobotSpec

    def base_matrix(self, base: Sequence[float] | None) -> np.ndarray:
        """World transform of the model's base link: the base frame (x, y, yaw) of a
        mobile robot, then the robot's mounting pose."""
        mount = self.robot.base.matrix()
        if self.robot.mobile_base is None or base is None:
            return mount
        return _planar(float(base[0]), float(base[1]), float(base[2])) @ mount

    def link_matrix(self, link: str, values: Mapping[str, float]) -> np.ndarray:
        """Transform of ``link`` in the base link's frame with joints at ``values``."""
        raise NotImplementedError

    def link_position(self, link: str, values: Mapping[str, float],
                      base: Sequence[float] | None) -> np.ndarray:
        """World position of ``link`` with joints at ``values`` and the base at ``base``."""
        return (self.base_matrix(base) @ self.link_matrix(link, values))[:3, 3]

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


class UrdfKinematics(_Kinematics):
    """Forward kinematics of a URDF robot through yourdfpy (no meshes loaded: fast to
    make)."""

    def __init__(self, robot: RobotSpec) -> None:
        self.robot = robot
        self.urdf = load_urdf(robot.urdf, meshes=False)
        self.root_link = self.urdf.base_link
        self._actuated = tuple(self.urdf.actuated_joint_names)

    def joint_values(self, values: Mapping[str, float]) -> np.ndarray:
        """The URDF's actuated joints in its own order, from ``values`` by name (joints
        not named keep 0)."""
        return np.array([float(values.get(name, 0.0)) for name in self._actuated])

    def link_matrix(self, link: str, values: Mapping[str, float]) -> np.ndarray:
        self.urdf.update_cfg(self.joint_values(values))
        return np.asarray(self.urdf.get_transform(link, self.root_link))


@dataclass(frozen=True)
class LinkVisual:
    """One visual shape of a :class:`BulletModel` link: ``kind`` box (``size``: full
    extents), sphere (``radius``), cylinder or capsule (``radius``, ``length``) or mesh
    (``mesh`` file, ``scale``); ``local`` is its pose in the link frame."""

    link: int  # -1: the base link
    kind: str
    local: Pose
    rgba: tuple[float, float, float, float]
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    length: float = 0.0
    mesh: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


class BulletBody:
    """A robot or body file read by pybullet, which reads SDF models too: its links'
    frames in its base link's frame and its visual shapes, from a DIRECT client of its
    own (disconnected by :meth:`close` or when the body is collected). A file pybullet
    cannot read, or an SDF of more than one model, is an :class:`InputError`."""

    def __init__(self, path: str | Path, scale: float = 1.0) -> None:
        from tampbt.geometry import bullet

        self.path = Path(path)
        p = self._p = bullet.pybullet()
        self._client = bullet.connect()
        self._finalizer = weakref.finalize(self, _disconnect, p, self._client)
        name = self.path.name
        try:
            with bullet.quiet_fds():
                if name.lower().endswith(".sdf"):
                    bodies = p.loadSDF(str(path), globalScaling=scale,
                                       physicsClientId=self._client)
                else:
                    bodies = (p.loadURDF(str(path), useFixedBase=True, globalScaling=scale,
                                         physicsClientId=self._client),)
        except p.error:
            self.close()
            raise InputError(f"pybullet cannot read {name}",
                             hint="the browser view draws URDF files and one-model SDF "
                             "files") from None
        if len(bodies) != 1:
            self.close()
            raise InputError(f"{name} holds {len(bodies)} models",
                             hint="the browser view draws an SDF file of one model")
        self._body = int(bodies[0])
        # the base link's frame at the origin (pybullet places the base's inertial frame)
        position, orientation = bullet.base_inertial_frame(p, self._client, self._body)
        p.resetBasePositionAndOrientation(self._body, position, orientation,
                                          physicsClientId=self._client)
        infos = bullet.joint_infos(p, self._client, self._body)
        self._links = {bullet.base_link_name(p, self._client, self._body): -1}
        self._links.update({j.link_name: j.joint_index for j in infos})
        moving = (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)
        self._joints = {j.name: j.joint_index for j in infos if j.type in moving}

    def close(self) -> None:
        """Disconnect the body's pybullet client."""
        self._finalizer()

    @property
    def link_count(self) -> int:
        """Links besides the base link (indices 0 .. link_count - 1)."""
        return len(self._links) - 1

    def _set(self, values: Mapping[str, float]) -> None:
        for name, index in self._joints.items():  # joints not named at 0, as yourdfpy's
            self._p.resetJointState(self._body, index, float(values.get(name, 0.0)),
                                    physicsClientId=self._client)

    def _matrix(self, index: int) -> np.ndarray:
        from tampbt.geometry.bullet import link_state

        if index == -1:
            return np.eye(4)
        state = link_state(self._p, self._client, self._body, index)
        return Pose(state.frame_position, state.frame_orientation).matrix()

    def link_matrix(self, link: str, values: Mapping[str, float]) -> np.ndarray:
        """Transform of ``link`` in the base link's frame with joints at ``values``."""
        if link not in self._links:
            raise InputError(f"{self.path.name} has no link {link!r}",
                             hint=f"links: {', '.join(self._links)}")
        self._set(values)
        return self._matrix(self._links[link])

    def link_matrices(self, values: Mapping[str, float]) -> dict[int, np.ndarray]:
        """Every link's transform (by pybullet index, -1 the base) in the base link's
        frame with joints at ``values``."""
        self._set(values)
        return {index: self._matrix(index) for index in self._links.values()}

    def visuals(self) -> list[LinkVisual]:
        """The visual shapes of every link (``getVisualShapeData``; pybullet gives their
        frames in the link frame)."""
        p = self._p
        kinds = {p.GEOM_BOX: "box", p.GEOM_SPHERE: "sphere", p.GEOM_CYLINDER: "cylinder",
                 p.GEOM_CAPSULE: "capsule", p.GEOM_MESH: "mesh"}
        out = []
        for raw in p.getVisualShapeData(self._body, physicsClientId=self._client):
            link, geometry, dims, mesh = int(raw[1]), int(raw[2]), tuple(raw[3]), raw[4]
            kind = kinds.get(geometry)
            if kind is None:  # a plane: nothing a robot is drawn with
                continue
            local = Pose.of(raw[5], raw[6])
            rgba = tuple(float(c) for c in raw[7])
            d = (float(dims[0]), float(dims[1]), float(dims[2]))
            if kind == "box":
                out.append(LinkVisual(link, kind, local, rgba, size=d))  # type: ignore[arg-type]
            elif kind == "sphere":
                out.append(LinkVisual(link, kind, local, rgba, radius=d[0]))  # type: ignore[arg-type]
            elif kind == "mesh":
                out.append(LinkVisual(link, kind, local, rgba,  # type: ignore[arg-type]
                                      mesh=mesh.decode(), scale=d))
            else:  # cylinder and capsule: length, then radius
                out.append(LinkVisual(link, kind, local, rgba,  # type: ignore[arg-type]
                                      length=d[0], radius=d[1]))
        return out


class BulletModel(_Kinematics):
    """Forward kinematics of a robot file yourdfpy does not read (an SDF model) through
    pybullet: :attr:`body` (a :class:`BulletBody`) also gives its visual shapes."""

    def __init__(self, robot: RobotSpec) -> None:
        self.robot = robot
        self.body = BulletBody(robot.urdf)

    def link_matrix(self, link: str, values: Mapping[str, float]) -> np.ndarray:
        return self.body.link_matrix(link, values)


def _disconnect(p: object, client: int) -> None:
    with contextlib.suppress(Exception):  # already gone (interpreter exit): nothing to free
        p.disconnect(physicsClientId=client)  # type: ignore[attr-defined]


def robot_model(robot: RobotSpec) -> UrdfKinematics | BulletModel:
    """The view's kinematics of ``robot``: yourdfpy for a URDF, pybullet otherwise (an
    SDF model); an :class:`InputError` when neither reads it."""
    if Path(robot.urdf).suffix.lower() == ".urdf":
        return UrdfKinematics(robot)
    return BulletModel(robot)


def rows_to_points(model: UrdfKinematics | BulletModel, names: Sequence[str],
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
