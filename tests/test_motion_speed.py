"""Issue 24's speed-ups keep every answer: each state of a query checked once (the Python
motion validator asks what OMPL's would, bit for bit), poses composed without Pose
objects, worlds without visual shapes, and a world that takes an added obstacle instead
of being loaded again."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from tampbt.errors import PlanningError
from tampbt.geometry.ik import solve_ik
from tampbt.geometry.pose import Pose
from tampbt.geometry.scene import Body, Shape
from tampbt.geometry.world import COLLISION_ONLY, CollisionWorld, _compose
from tampbt.motion.planner import MotionPlanner
from tampbt.motion.spaces import VectorSpace
from tampbt.scenarios import load_scene

BARTENDER = Path(__file__).resolve().parents[1] / "src" / "tampbt" / "scenarios" / "tasks" / \
    "bartender_tamp.xml"


@pytest.fixture(scope="module")
def world() -> Iterator[CollisionWorld]:
    w = CollisionWorld(load_scene("panda-table"))
    yield w
    w.close()


def pick_queries(world: CollisionWorld, n: int) -> list[tuple[str, Pose, np.ndarray]]:
    """Random top grasps of the table's objects (bench/motion.py's queries, fewer)."""
    rng = np.random.default_rng(3)
    area = world.scene.region("table_area")
    out: list[tuple[str, Pose, np.ndarray]] = []
    while len(out) < n:
        label = world.object_labels[int(rng.integers(len(world.object_labels)))]
        original = world.scene.object(label).pose
        local = rng.uniform(-0.5, 0.5, size=2) * np.array(area.size[:2])
        x, y, _ = area.pose.transform_point((local[0], local[1], 0.0))
        placement = Pose.planar(x, y, float(rng.uniform(-np.pi, np.pi)), original.position[2])
        if any(world.object_pose(o).translation_distance(placement) < 0.07
               for o in world.object_labels if o != label):
            continue
        world.set_object_pose(label, placement)
        world.set_configuration(world.home)
        try:
            goal = solve_ik(world, placement @ world.scene.object(label).grasp("top").pose,
                            rng_seed=int(rng.integers(1 << 30)))
        except PlanningError:
            continue
        finally:
            world.set_object_pose(label, original)
        out.append((label, placement, goal))
    return out


def recording(world: CollisionWorld, asked: list[tuple[float, ...]]) -> None:
    """Make ``world``'s checkers note every state they are asked for in ``asked``."""
    make = CollisionWorld.make_checker

    def make_recording(indices):  # type: ignore[no-untyped-def]
        free = make(world, indices)

        def noted(values):  # type: ignore[no-untyped-def]
            asked.append(tuple(float(v) for v in values))
            return free(values)

        return noted

    world.make_checker = make_recording  # type: ignore[method-assign]


def test_check_once_plans_as_before_with_fewer_checks(world: CollisionWorld) -> None:
    """The same trajectories; pybullet asked only states the plain planner asks, each
    once; repeats answered from memory (the slow queries are mostly repeats)."""
    plain_asked: list[tuple[float, ...]] = []
    once_asked: list[tuple[float, ...]] = []
    saved = 0
    try:
        for label, placement, goal in pick_queries(world, 12):
            original = world.scene.object(label).pose
            world.set_object_pose(label, placement)
            try:
                plain_asked.clear()
                once_asked.clear()
                recording(world, plain_asked)
                plain = MotionPlanner(world, check_once=False)
                a = plain.plan(world.home, goal)
                recording(world, once_asked)
                once = MotionPlanner(world)
                b = once.plan(world.home, goal)
            finally:
                world.set_object_pose(label, original)
            assert a.encode() == b.encode()
            assert len(set(once_asked)) == len(once_asked)  # nothing asked twice
            assert set(once_asked) <= set(plain_asked)  # nothing the plain one did not ask
            assert plain.last_stats is not None and once.last_stats is not None
            assert once.last_stats.collision_checks == len(once_asked)
            assert once.last_stats.states_asked >= len(once_asked)
            assert plain.last_stats.states_asked == plain.last_stats.collision_checks
            saved += len(plain_asked) - len(once_asked)
    finally:
        del world.make_checker
    assert saved > 0


def _motions(world: CollisionWorld, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(5)
    out = []
    for _ in range(n):
        a = np.clip(world.home + rng.normal(0, 0.3, 7), world.lower, world.upper)
        b = np.clip(a + rng.normal(0, 0.6, 7), world.lower, world.upper)
        out.append((a, b))
    return out


def test_motion_validator_asks_what_ompls_asks(world: CollisionWorld) -> None:
    """Without memory (limit 0) the Python validator asks OMPL's DiscreteMotionValidator's
    states in its order, bit for bit, and answers as it does."""
    from ompl import base as ob

    from tampbt.motion.validity import BisectionOrders, QueryChecks, QueryMotionValidator

    idx = world.group_indices("arm")
    space = VectorSpace(world.lower[idx], world.upper[idx])
    free = world.make_checker(idx)
    asked: list[tuple[float, ...]] = []

    def noted(values):  # type: ignore[no-untyped-def]
        asked.append(tuple(values))
        return free(values)

    read = space.reader()
    infos = []
    for python in (False, True):
        ompl_space = space.build(ob)
        si = ob.SpaceInformation(ompl_space)
        checks = QueryChecks(noted, limit=0)
        si.setStateValidityChecker(checks.validity(read))
        si.setStateValidityCheckingResolution(0.02 / ompl_space.getMaximumExtent())
        if python:
            si.setMotionValidator(QueryMotionValidator(si, ompl_space, read, checks,
                                                       BisectionOrders()))
        si.setup()
        infos.append((si, ompl_space))
    answers = {True: 0, False: 0}
    for a, b in _motions(world, 60):
        got = []
        for si, ompl_space in infos:
            s1, s2 = ompl_space.allocState(), ompl_space.allocState()
            space.write(s1, a)
            space.write(s2, b)
            asked.clear()
            got.append((si.checkMotion(s1, s2), list(asked)))
        assert got[0] == got[1]
        answers[got[0][0]] += 1
    assert answers[True] and answers[False]  # both kinds of motion were tried
    world.set_configuration(world.home)


def test_motion_on_a_free_motion_asks_nothing(world: CollisionWorld) -> None:
    """A motion on one the validator found free asks nothing; one off it by 1e-6 rad is
    checked."""
    from ompl import base as ob

    from tampbt.motion.validity import BisectionOrders, QueryChecks, QueryMotionValidator

    idx = world.group_indices("arm")
    space = VectorSpace(world.lower[idx], world.upper[idx])
    ompl_space = space.build(ob)
    si = ob.SpaceInformation(ompl_space)
    checks = QueryChecks(world.make_checker(idx))
    read = space.reader()
    si.setStateValidityChecker(checks.validity(read))
    si.setStateValidityCheckingResolution(0.02 / ompl_space.getMaximumExtent())
    validator = QueryMotionValidator(si, ompl_space, read, checks, BisectionOrders())
    si.setMotionValidator(validator)
    si.setup()
    a = world.home.copy()
    b = a.copy()
    b[0] += 0.8  # the first joint turns: free
    s1, s2 = ompl_space.allocState(), ompl_space.allocState()

    def check(x: np.ndarray, y: np.ndarray) -> tuple[bool, int]:
        space.write(s1, x)
        space.write(s2, y)
        before = world.collision_checks
        return si.checkMotion(s1, s2), world.collision_checks - before

    ok, spent = check(a, b)
    assert ok and spent > 20
    # a stretch of it, ends interpolated as OMPL does: nothing new asked
    c, d = a + (b - a) * 0.2, a + (b - a) * 0.9
    assert check(c, d) == (True, 0)
    # off the line (1e-6 rad): checked
    d2 = d.copy()
    d2[3] += 1e-6
    ok, spent = check(c, d2)
    assert ok and spent > 0
    world.set_configuration(world.home)


def test_memory_has_a_limit() -> None:
    from tampbt.motion.validity import QueryChecks

    calls: list[tuple[float, ...]] = []

    def free(values):  # type: ignore[no-untyped-def]
        calls.append(tuple(values))
        return True

    checks = QueryChecks(free, limit=2)
    for key in [(1.0,), (2.0,), (3.0,), (1.0,), (3.0,), (2.0,)]:
        assert checks(key)
    assert calls == [(1.0,), (2.0,), (3.0,), (3.0,)]  # the third is not remembered
    assert checks.hits == 2 and len(checks.answers) == 2


def test_compose_is_pose_composition_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    for _ in range(2000):
        qa, qb = rng.normal(size=4), rng.normal(size=4)
        a = Pose(tuple(rng.normal(size=3)), tuple(qa / np.linalg.norm(qa)))
        b = Pose(tuple(rng.normal(size=3)), tuple(qb / np.linalg.norm(qb)))
        c = a @ b
        assert _compose(a.position, a.quaternion, b.position, b.quaternion) == \
            (c.position, c.quaternion)


def test_world_without_visual_shapes_collides_alike() -> None:
    scene = load_scene("bartender")
    with CollisionWorld(scene) as drawn, CollisionWorld(scene, bodies=COLLISION_ONLY) as bare:
        assert drawn.disabled_self_pairs == bare.disabled_self_pairs
        p = bare.bullet

        def meshes(w: CollisionWorld) -> set[str]:
            return {raw[4].decode() for raw in p.getVisualShapeData(
                w.robot_id, physicsClientId=w.client) if raw[4]}

        # pybullet draws the collision meshes of a model loaded without its visuals
        assert meshes(bare) and all("/collision/" in m for m in meshes(bare))
        assert any("/visual/" in m for m in meshes(drawn))
        rng = np.random.default_rng(1)
        span = np.minimum(drawn.upper, 3.0) - np.maximum(drawn.lower, -3.0)
        for q in np.maximum(drawn.lower, -3.0) + rng.uniform(0, 1, (300, drawn.dof)) * span:
            assert [c.names() for c in drawn.collisions(q)] == \
                [c.names() for c in bare.collisions(q)]


@pytest.mark.parametrize("holding", [False, True])
def test_world_that_takes_an_obstacle_answers_as_a_new_one(holding: bool) -> None:
    """An obstacle added to a loaded world (take_scene) collides as in a world loaded with
    it: with the arm and a held object, not with a fixed base's mounting."""
    scene = load_scene("panda-table")
    wall = Body(label="wall", pose=Pose((0.45, 0.0, 0.75)),
                shapes=(Shape("box", size=(0.3, 0.05, 0.3)),))
    floor_box = Body(label="under_base", pose=Pose((0.0, 0.0, 0.6)),
                     shapes=(Shape("box", size=(0.3, 0.3, 0.1)),))
    grown = replace(scene, obstacles=(*scene.obstacles, wall, floor_box))
    with CollisionWorld(scene, bodies=COLLISION_ONLY) as taken, \
            CollisionWorld(grown, bodies=COLLISION_ONLY) as loaded:
        if holding:  # held while the obstacle appears
            grasp = scene.object("cube_red").grasp("top")
            for w in (taken, loaded):
                w.set_configuration(solve_ik(w, w.object_pose("cube_red") @ grasp.pose,
                                             collision_free=False))
                w.attach("cube_red", grasp.pose)
        assert taken.take_scene(grown)
        assert taken.scene == grown and taken.body_id("wall") >= 0
        rng = np.random.default_rng(2)
        hits = 0
        for q in loaded.home + rng.normal(0, 0.6, (400, loaded.dof)):
            q = np.clip(q, loaded.lower, loaded.upper)
            # (which body is "a" of a pair follows the body ids, which differ)
            a = sorted(tuple(sorted(c.names())) for c in taken.collisions(q))
            b = sorted(tuple(sorted(c.names())) for c in loaded.collisions(q))
            assert a == b
            hits += any("wall" in pair for pair in a)
        assert hits  # the wall was in the way of some
        assert not any("under_base" in c.names() for c in taken.collisions(taken.home))
    # anything but added obstacles: loaded again
    with CollisionWorld(scene, bodies=COLLISION_ONLY) as w:
        assert not w.take_scene(replace(scene, obstacles=scene.obstacles[1:]))
        assert not w.take_scene(replace(grown, planner=replace(scene.planner, seed=5)))
        assert w.scene == scene


def test_for_scene_keeps_the_world_when_an_obstacle_appears() -> None:
    from tampbt.tamp.manager import TampManager
    from tampbt.tamp.problem import load_tamp_problem

    problem = load_tamp_problem(str(BARTENDER))
    manager = TampManager(problem)
    try:
        world = manager.world
        box = Body(label="crate", pose=Pose((5.0, 5.0, 0.2)),
                   shapes=(Shape("box", size=(0.2, 0.2, 0.2)),))
        scene = replace(problem.scene, obstacles=(*problem.scene.obstacles, box))
        old = manager
        manager = manager.for_scene(replace(problem, scene=scene))
        assert manager.world is world and world.body_id("crate") >= 0
        old.close()  # the old manager lets go of it: still open
        assert manager.solve().plan.actions
        changed = replace(scene, planner=replace(scene.planner, seed=7))
        rebuilt = manager.for_scene(replace(problem, scene=changed))
        assert rebuilt.world is not world and world.client is None
        manager = rebuilt
    finally:
        manager.close()
