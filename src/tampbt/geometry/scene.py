"""The scene file: robots, obstacles, movable objects, regions, planner settings, queries.

A scene is XML (reference: docs/scene.md); SI units, quaternions (x y z w). Parsing is
strict: an unknown element or attribute, a missing file or a malformed number is an
:class:`~tampbt.errors.InputError` naming the file and line. The result is plain frozen
dataclasses; nothing here touches pybullet or OMPL.

This module exports both halves: the values (:mod:`tampbt.geometry.scene_model`) and the
reader (:mod:`tampbt.geometry.scene_reader`). A scene by the name of a built-in one is
:func:`tampbt.scenarios.load_scene`.
"""

from __future__ import annotations

from tampbt.geometry.scene_model import (
    BASE_JOINTS,
    BASE_ONLY_LINK,
    BASE_ONLY_URDF,
    DEFAULT_RGBA,
    MAX_JOINT_VALUE,
    MAX_MASS_KG,
    MAX_SCALE,
    MAX_SIZE_M,
    MAX_SPEED,
    MAX_TIME_S,
    PYBULLET_DATA_PREFIX,
    UPRIGHT_TOLERANCE_DEG,
    WORKSPACE_M,
    Body,
    Camera,
    CollisionConfig,
    Grasp,
    Gripper,
    Mimic,
    MobileBase,
    PlannerConfig,
    Query,
    Region,
    RobotSpec,
    Scene,
    Shape,
    ShapeKind,
)
from tampbt.geometry.scene_reader import (
    base_grasps,
    default_grasps,
    parse_scene,
    read_scene,
    read_srdf_disabled,
)

__all__ = [
    "BASE_JOINTS", "BASE_ONLY_LINK", "BASE_ONLY_URDF", "DEFAULT_RGBA", "MAX_JOINT_VALUE",
    "MAX_MASS_KG", "MAX_SCALE", "MAX_SIZE_M", "MAX_SPEED", "MAX_TIME_S", "PYBULLET_DATA_PREFIX",
    "UPRIGHT_TOLERANCE_DEG", "WORKSPACE_M", "Body", "Camera", "CollisionConfig", "Grasp", "Gripper", "Mimic",
    "MobileBase", "PlannerConfig", "Query", "Region", "RobotSpec", "Scene", "Shape", "ShapeKind",
    "base_grasps", "default_grasps", "parse_scene", "read_scene", "read_srdf_disabled",
]
