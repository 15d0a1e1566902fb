"""The one angle-wrap helper (geometry.pose) and the callers that used to wrap on their own."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.execution.nodes import configuration_gap
from tampbt.geometry.pose import TAU, angle_difference, wrap_angle, wrap_angles
from tampbt.tamp.kinds.move import base_goal

PI = math.pi
finite = st.floats(min_value=-1e9, max_value=1e9, allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize(("angle", "expected"), [
    (PI, PI), (-PI, PI),  # both ends are pi: the interval is (-pi, pi]
    (0.0, 0.0), (1.0, 1.0), (-1.0, -1.0), (TAU, 0.0), (-TAU, 0.0),
    (PI / 2 + TAU, PI / 2), (-PI / 2 - 2 * TAU, -PI / 2),
])
def test_wrap_angle_values(angle: float, expected: float) -> None:
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)
    assert wrap_angles([angle])[0] == wrap_angle(angle)


def test_wrap_angle_boundary() -> None:
    # exactly +-pi (the float pi) is pi; the nearest floats on either side stay where they
    # are (inside the interval) or cross to the other end (outside it)
    assert wrap_angle(PI) == PI and wrap_angle(-PI) == PI
    below, above = math.nextafter(PI, 0.0), math.nextafter(PI, 4.0)
    assert wrap_angle(below) == below
    assert wrap_angle(-below) == -below
    assert -PI < wrap_angle(above) < -PI + 1e-15
    assert PI - 1e-15 < wrap_angle(-above) <= PI
    # 3 pi and -3 pi as floats are within one ulp of an odd multiple of pi: the result is
    # at one end of the interval, never outside it
    for angle in (3 * PI, -3 * PI, 5 * PI, -7 * PI):
        wrapped = wrap_angle(angle)
        assert -PI < wrapped <= PI
        assert abs(abs(wrapped) - PI) < 1e-14
    # tiny angles keep their value and sign
    for tiny in (1e-300, -1e-300, 5e-324, -5e-324, 0.0):
        assert wrap_angle(tiny) == tiny
    assert math.copysign(1.0, wrap_angle(-0.0)) == -1.0


def test_wrap_angle_not_finite() -> None:
    assert math.isnan(wrap_angle(math.inf))
    assert math.isnan(wrap_angle(math.nan))
    assert np.isnan(wrap_angles([math.inf, -math.inf, math.nan])).all()


def test_angle_difference() -> None:
    assert angle_difference(PI - 0.1, -PI + 0.1) == pytest.approx(-0.2)  # across the seam
    assert angle_difference(-PI + 0.1, PI - 0.1) == pytest.approx(0.2)
    assert angle_difference(0.3, 0.1) == pytest.approx(0.2)
    assert angle_difference(0.0, PI) == PI  # half a turn either way: pi, by convention


@settings(max_examples=300, deadline=None, derandomize=True)
@given(finite)
def test_wrap_angle_properties(angle: float) -> None:
    wrapped = wrap_angle(angle)
    assert -PI < wrapped <= PI
    assert wrap_angle(wrapped) == wrapped  # idempotent, bit for bit
    # the same direction: a whole number of turns away
    turns = (angle - wrapped) / TAU
    assert abs(turns - round(turns)) < 1e-6
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-6)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-6)
    if -PI < angle <= PI:
        assert wrapped == angle  # in range: unchanged
    assert wrap_angles(np.array([angle]))[0] == wrapped  # scalar and array agree exactly


@settings(max_examples=200, deadline=None, derandomize=True)
@given(finite, finite)
def test_angle_difference_properties(a: float, b: float) -> None:
    d = angle_difference(a, b)
    assert -PI < d <= PI
    assert math.cos(d) == pytest.approx(math.cos(a - b), abs=1e-6)
    assert math.sin(d) == pytest.approx(math.sin(a - b), abs=1e-6)


def test_configuration_gap_wraps_only_the_base_yaw() -> None:
    names = ["base_x", "base_y", "base_yaw", "joint1", "finger"]
    measured = np.array([4.0, TAU, PI - 0.05, 3.0, 0.04])
    planned = np.array([0.0, 0.0, -PI + 0.05, -3.0, 0.0])
    gap = configuration_gap(names, measured, planned)
    assert gap[0] == 4.0  # 4 m in x is 4 m (wrapped as an angle it was 4 - 2 pi)
    assert gap[1] == TAU  # 2 pi m in y is not 0
    assert gap[2] == pytest.approx(-0.1)  # a heading: across the seam, 0.1 rad
    assert gap[3] == 6.0  # a limited arm joint: 3 rad and -3 rad are far apart
    assert gap[4] == pytest.approx(0.04)


def test_base_goal_stays_inside_the_se2_bounds() -> None:
    for yaw in (PI, -PI, 3 * PI, -3 * PI):
        _, _, wrapped = base_goal(0.0, 0.0, yaw)
        assert -PI < wrapped < PI
        assert abs(abs(wrapped) - PI) <= 1e-6 + 1e-14
    assert base_goal(1.0, 2.0, 0.5 + TAU) == (1.0, 2.0, pytest.approx(0.5))
