"""Trajectory serialisation (bit-exact) and time parameterisation limits."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tampbt.errors import InputError
from tampbt.motion.timing import time_parameterize
from tampbt.motion.trajectory import Trajectory

values = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 4), st.integers(1, 6), st.data())
def test_encode_round_trips_bit_exactly(n_joints: int, n_points: int, data: st.DataObject) -> None:
    names = tuple(f"j{i}ü" for i in range(n_joints))
    pos = data.draw(st.lists(st.lists(values, min_size=n_joints, max_size=n_joints),
                             min_size=n_points, max_size=n_points))
    times = sorted(data.draw(st.lists(values, min_size=n_points, max_size=n_points)))
    t = Trajectory(names, tuple(map(tuple, pos)), tuple(times))
    back = Trajectory.decode(t.encode())
    assert back == t
    assert np.array_equal(back.array().view(np.uint64), t.array().view(np.uint64))
    assert Trajectory.from_json(t.to_json()) == t
    assert t.encode().isascii()


def test_decode_rejects_garbage() -> None:
    with pytest.raises(InputError):
        Trajectory.decode("hello")
    good = Trajectory(("a",), ((1.0,), (2.0,)), (0.0, 1.0)).encode()
    with pytest.raises(InputError, match="corrupt"):
        Trajectory.decode(good[:-4])


def test_time_parameterisation_respects_limits() -> None:
    way = np.array([[0.0, 0.0], [1.0, -0.5], [1.2, 0.3]])
    vmax, amax = np.array([1.0, 0.5]), np.array([2.0, 1.0])
    t = time_parameterize(("a", "b"), way, vmax, amax, sample_period=0.01)
    pos, times = t.array(), np.asarray(t.times)
    assert np.allclose(pos[0], way[0]) and np.allclose(pos[-1], way[-1])
    vel = np.diff(pos, axis=0) / np.diff(times)[:, None]
    assert np.all(np.abs(vel) <= vmax * (1 + 1e-9))
    acc = np.diff(vel, axis=0) / np.diff(times)[1:, None]
    assert np.all(np.abs(acc) <= amax * 1.6)  # finite differences of a trapezoid overshoot a bit
    for w in way:  # passes through every waypoint
        assert np.min(np.linalg.norm(pos - w, axis=1)) < 1e-12


def test_decoding_decreasing_times_is_an_input_error() -> None:
    import base64

    from tampbt.motion.trajectory import PREFIX

    good = Trajectory(("j1",), ((0.0,), (1.0,)), (0.0, 1.0)).encode()
    raw = bytearray(base64.b64decode(good[len(PREFIX):]))
    # the time stamps follow the header and the names: swap the two
    times_at = len(raw) - 8 * 2 * 2
    raw[times_at:times_at + 16] = raw[times_at + 8:times_at + 16] + raw[times_at:times_at + 8]
    bad = PREFIX + base64.b64encode(bytes(raw)).decode()
    with pytest.raises(InputError, match="time stamps must not decrease"):
        Trajectory.decode(bad)
