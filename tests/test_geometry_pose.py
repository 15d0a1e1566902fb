"""Pose algebra: composition, inverse, matrices."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.geometry.pose import Pose, normalize_quaternion

finite = st.floats(-2.0, 2.0, allow_nan=False)
quats = st.tuples(finite, finite, finite, finite).filter(
    lambda q: sum(c * c for c in q) > 1e-2).map(normalize_quaternion)
poses = st.builds(Pose, st.tuples(finite, finite, finite), quats)


@settings(max_examples=60, deadline=None)
@given(poses, poses)
def test_compose_matches_matrices(a: Pose, b: Pose) -> None:
    assert np.allclose((a @ b).matrix(), a.matrix() @ b.matrix(), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(poses)
def test_inverse_undoes(a: Pose) -> None:
    ident = a @ a.inverse()
    assert np.allclose(ident.position, 0, atol=1e-9)
    assert ident.angle_distance(Pose()) < 1e-6
    assert Pose.from_matrix(a.matrix()).angle_distance(a) < 1e-6


def test_planar_and_rpy() -> None:
    p = Pose.planar(1.0, 2.0, math.pi / 2)
    assert np.allclose(p.transform_point((1, 0, 0)), (1, 3, 0))
    assert math.isclose(p.yaw(), math.pi / 2)
    r = Pose.from_xyz_rpy((0, 0, 0), (0, 0, math.pi / 2))
    assert r.angle_distance(p) < 1e-9
