"""Tests of ompl_exact.discrete.DiscretePathChecker, the fixed-resolution (non-exact) baseline.

Real UR5 worlds (Pinocchio + coal) with a 2 mm plate; no mocks.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from ompl_exact.discrete import DiscretePathChecker, max_extent
from ompl_exact.errors import EmptyPathError, InvalidArgumentError, InvalidConfigurationError, WorldChangedError


def plate_world(thickness: float = 0.002) -> oe.CollisionWorld:
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("plate", coal.Box(0.6, thickness, 0.8), pin.SE3(np.eye(3), np.array([0.6, 0.0, 0.1])))
    return w


@pytest.fixture(scope="module")
def world():
    return plate_world()


# Arm reaching forward on either side of the plate (y > 0 / y < 0); the straight line between the
# two sweeps the forearm through the plate.
A = np.array([0.9, -1.0, 1.2, -0.2, 1.2, 0.0])
B = np.array([-0.9, -1.0, 1.2, -0.2, 1.2, 0.0])


def test_epsilon_is_resolution_times_extent(world):
    c = DiscretePathChecker(world, 0.02)
    assert c.extent == pytest.approx(float(np.linalg.norm(world.upper - world.lower)))
    assert c.extent == pytest.approx(max_extent(world))
    assert c.epsilon == pytest.approx(0.02 * c.extent)


def test_free_segment_checks_dyadic_points_down_to_epsilon(world):
    c = DiscretePathChecker(world, 0.01, cache_size=0)
    qa = np.array([0.9, -1.0, 1.2, -0.2, 1.2, 0.0])
    qb = qa + np.array([0.0, -0.3, 0.2, 0.1, 0.0, 0.9])      # stays on the free side
    length = float(np.linalg.norm(qb - qa))
    r = c.check([qa, qb])
    assert r.free and r.segment_status == (True,)
    levels = max(0, math.ceil(math.log2(length / c.epsilon)))
    # both endpoints + 2^levels − 1 midpoints, every sub-segment at most ε long
    assert r.stats.points == 2 + 2**levels - 1
    assert length / 2**levels <= c.epsilon < length / 2 ** (levels - 1)
    assert r.stats.max_depth == levels


def test_segment_shorter_than_epsilon_checks_endpoints_only(world):
    c = DiscretePathChecker(world, 0.01)
    qb = A + 0.5 * c.epsilon / math.sqrt(6) * np.ones(6)
    r = c.check([A, qb])
    assert r.free and r.stats.points == 2


def test_collision_found_like_exact_checker_on_thick_crossing(world):
    c = DiscretePathChecker(world, 0.01)
    r = c.check([A, B])
    exact = oe.PathChecker(world).check([A, B])
    assert not r.free and not exact.free
    assert r.segment == 0 and 0 < r.t < 1
    assert not world.is_valid(r.q)


def test_misses_thin_plate_at_coarse_resolution(world):
    # Sweeps across the plate shorter than a coarse ε: only the endpoints are checked, the
    # plate in between is missed; the exact checker finds it.
    rng = np.random.default_rng(3)
    coarse = DiscretePathChecker(world, 0.1)
    exact = oe.PathChecker(world)
    missed = 0
    for _ in range(20):
        d = rng.uniform(-0.1, 0.1, size=6)
        qa, qb = A + d, B + d
        if not (world.is_valid(qa) and world.is_valid(qb)):
            continue
        assert np.linalg.norm(qb - qa) <= coarse.epsilon
        r = coarse.check([qa, qb])
        assert r.free and r.stats.points == 2
        if not exact.check([qa, qb]).free:
            missed += 1
    assert missed >= 10


def test_resolution_zero_bisects_until_collision(world):
    c = DiscretePathChecker(world, 0.0)
    # A segment that collides only on a short stretch (found by the exact checker's witness).
    exact = oe.PathChecker(world).check([A, B])
    r = c.check([A, B])
    assert not r.free and not world.is_valid(r.q)
    assert exact.free is False


def test_resolution_zero_on_free_segment_raises_clear_error(world):
    c = DiscretePathChecker(world, 0.0, max_depth=12)
    qb = A + np.array([0.0, -0.1, 0.1, 0.0, 0.0, 0.2])
    with pytest.raises(InvalidArgumentError, match="known to collide"):
        c.check([A, qb])


def test_path_queue_and_segment_status(world):
    c = DiscretePathChecker(world, 0.01)
    free_leg = A + np.array([0.0, -0.3, 0.2, 0.1, 0.0, 0.9])
    r = c.check([free_leg, A, B])
    assert not r.free and r.segment == 1
    assert r.segment_status[1] is False
    assert r.segment_status[0] in (True, None)


def test_cache_reuses_work_and_reverse_orientation(world):
    c = DiscretePathChecker(world, 0.01)
    qb = A + np.array([0.0, -0.3, 0.2, 0.1, 0.0, 0.9])
    first = c.check([A, qb])
    again = c.check([qb, A])
    assert first.free and again.free
    assert again.reused == 1 and again.stats.points == 0
    # a colliding segment's verdict is cached too
    c.check([A, B])
    r = c.check([B, A])
    assert not r.free and r.reused == 1 and r.stats.points == 0
    assert r.t == pytest.approx(1.0 - c.check([A, B]).t)


def test_vertex_in_collision(world):
    c = DiscretePathChecker(world, 0.01)
    bad = A + 0.5 * (B - A)
    assert not world.is_valid(bad)
    r = c.check([A, bad])
    assert not r.free and r.segment == 0 and r.t == 1.0
    assert not c.check([bad]).free
    assert c.check([A]).free


def test_bad_input(world):
    for res in (-0.1, 1.5, math.nan, "0.1", True):
        with pytest.raises(InvalidArgumentError, match="resolution"):
            DiscretePathChecker(world, res)
    with pytest.raises(InvalidArgumentError, match="cache_size"):
        DiscretePathChecker(world, 0.01, cache_size=-1)
    c = DiscretePathChecker(world, 0.01)
    with pytest.raises(EmptyPathError):
        c.check([])
    with pytest.raises(InvalidConfigurationError, match="outside its limits"):
        c.check([A, A + 20.0])
    with pytest.raises(InvalidConfigurationError, match="length 6"):
        c.check([A[:3]])


def test_world_change_is_detected():
    w = plate_world()
    c = DiscretePathChecker(w, 0.01)
    w.add_obstacle("extra", coal.Box(0.1, 0.1, 0.1), [2.0, 2.0, 2.0])
    with pytest.raises(WorldChangedError):
        c.check([A])


def test_check_segment_is_two_vertex_path(world):
    c = DiscretePathChecker(world, 0.01)
    assert c.check_segment(A, B).free == c.check([A, B]).free is False


def test_clearance_is_demanded_at_checked_configurations(world):
    # A keeps some clearance d to the plate (exact distance): a checker demanding more than d
    # rejects A, one demanding less accepts it; the default (0) is contact at the 10 µm floor.
    d = world.distance(A).distance
    assert 0.002 < d < 0.5
    assert DiscretePathChecker(world, 0.01).check([A]).free
    assert DiscretePathChecker(world, 0.01, clearance=0.5 * d).check([A]).free
    tight = DiscretePathChecker(world, 0.01, clearance=d + 1e-3)
    assert tight.clearance == d + 1e-3 and not tight.check([A]).free
    for bad in (-1e-3, math.nan, "0.1"):
        with pytest.raises(InvalidArgumentError, match="clearance"):
            DiscretePathChecker(world, 0.01, clearance=bad)
