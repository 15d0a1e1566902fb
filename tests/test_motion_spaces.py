"""motion/spaces.py and the planner's declared integer parameters."""

from __future__ import annotations

import numpy as np

from tampbt.motion.planner import (
    _INT_PARAMS,
    PLANNER_NAMES,
    _ompl,
    _setter,
    planner_parameters,
)
from tampbt.motion.spaces import PlanarSpace, SE2Space, VectorSpace, space_for


def test_declared_int_parameters_are_the_ones_the_bindings_take_as_int() -> None:
    _, og, _ = _ompl()
    for name in PLANNER_NAMES:
        if not hasattr(og, name):
            continue
        setters = {p: getattr(getattr(og, name), _setter(p)) for p in planner_parameters(name)}
        signature = {p: (m.__doc__ or "").split("->")[0] for p, m in setters.items()}
        ints = {p for p, sig in signature.items()
                if ("int" in sig or "unsigned" in sig) and "float" not in sig}
        assert ints == set(_INT_PARAMS.get(name, ())), name


def test_space_for_each_group() -> None:
    lo, hi = np.array([-1.0, -2.0, -np.pi]), np.array([1.0, 2.0, np.pi])
    assert type(space_for("arm", lo, hi)) is VectorSpace
    assert type(space_for("all", lo, hi)) is VectorSpace
    assert type(space_for("base", lo, hi)) is SE2Space
    cart = space_for("base", lo, np.array([1.0, 2.0, -np.pi]))
    assert isinstance(cart, PlanarSpace) and cart.yaw == -np.pi and cart.wraps_yaw


def test_spaces_read_back_what_they_write() -> None:
    ob, _, _ = _ompl()
    lo, hi = np.array([-1.0, -2.0, -np.pi]), np.array([1.0, 2.0, np.pi])
    for space, values in ((VectorSpace(lo, hi), [0.5, -1.0, 0.25]),
                          (SE2Space(lo, hi), [0.5, -1.0, 0.25]),
                          (PlanarSpace(lo, hi, 0.3), [0.5, -1.0, 0.3])):
        ompl_space = space.build(ob)
        state = ompl_space.allocState()
        space.write(state, values)
        assert np.allclose(space.read(state), values)


def test_se2_ends_are_exact_and_the_yaw_continuous() -> None:
    lo, hi = np.array([-5.0, -5.0, -np.pi]), np.array([5.0, 5.0, np.pi])
    start, goal = np.array([0.0, 0.0, 3.1]), np.array([1.0, 0.0, -3.1])
    waypoints = np.array([[0.0, 0.0, 3.1000001], [0.5, 0.0, -3.13], [1.0, 0.0, -3.1000001]])
    SE2Space(lo, hi).fix_ends(waypoints, start, goal)
    assert np.allclose(waypoints[0], start)
    assert np.all(np.abs(np.diff(waypoints[:, 2])) < 0.1)
    assert np.isclose(waypoints[-1, 2], 3.1 + (2 * np.pi - 6.2))
