"""Half-spaces (floors, walls; ompl_exact.halfspace): the stand-in box against coal's exact
half-space distance, η below it on both backends, judged verdicts, certificates and the reach
check that keeps the stand-in exact."""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import free_configurations, mixed_segments, robot_exclusions, robot_oracle
from ompl_exact import _compiled
from ompl_exact.errors import InvalidArgumentError, InvalidGeometryError
from ompl_exact.halfspace import check_halfspace, stand_in_box
from ompl_exact.reference import ReferenceKernel
from ompl_exact.settings import CheckerConfig, pair_settings
from oracle import Oracle, assert_verdicts_sound

BACKENDS = ["python", "compiled"]

#: A floor 5 cm below the UR5's base frame and a wall 45 cm in front of it (tilted a little).
FLOOR = ((0.0, 0.0, 1.0), -0.05)
WALL = ((-1.0, 0.1, 0.05), -0.45)


def floor_world() -> oe.CollisionWorld:
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_halfspace("floor", *FLOOR)
    w.add_halfspace("wall", *WALL)
    return w


def exact_halfspace_distance(world, q, name, normal, offset) -> dict[str, float]:
    """coal's exact distance of every moving body to the true coal.Halfspace at q."""
    n = np.asarray(normal, dtype=float)
    d = offset / np.linalg.norm(n)
    n = n / np.linalg.norm(n)
    hs = coal.Halfspace(n, d)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    out = {}
    placements = world.placements(q)
    for b in world.bodies:
        if b.is_static:
            continue
        res.clear()
        g = world.collision_model.geometryObjects[b.index].geometry
        coal.distance(g, coal.Transform3s(placements[b.index]), hs, coal.Transform3s(), req, res)
        out[b.name] = float(res.min_distance)
    return out


def test_stand_in_box_is_the_halfspace_within_its_extent():
    rng = np.random.default_rng(0)
    for _ in range(20):
        n = rng.normal(size=3)
        h = check_halfspace("h", n, float(rng.uniform(-2, 2)), 3.0)
        box, M = stand_in_box(h)
        nn, c = np.asarray(h.normal), h.anchor
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        for _ in range(30):
            d = rng.normal(size=3)
            x = c + d / np.linalg.norm(d) * rng.uniform(0, 3.0)
            res.clear()
            coal.distance(box, coal.Transform3s(M), coal.Sphere(1e-9), coal.Transform3s(np.eye(3), x), req, res)
            signed = float(nn @ x - h.offset)
            if signed > 1e-9:
                assert res.min_distance + 1e-9 == pytest.approx(signed, abs=1e-9)
            else:
                assert res.min_distance <= 0.0


def test_body_distances_equal_coal_halfspace_distances():
    w = floor_world()
    rng = np.random.default_rng(1)
    names = {b.name: b.index for b in w.bodies}
    for q in free_configurations(w, 40, rng):
        distances = dict(zip(w.pairs, w.pair_distances(q)))
        for hname, (normal, offset) in (("floor", FLOOR), ("wall", WALL)):
            exact = exact_halfspace_distance(w, q, hname, normal, offset)
            for body, d in exact.items():
                key = (body, hname) if (body, hname) in distances else (hname, body)
                if key in distances:
                    assert distances[key] == pytest.approx(d, abs=1e-9), (body, hname)
        assert names


@pytest.mark.parametrize("backend", BACKENDS)
def test_eta_below_the_exact_halfspace_distance(backend):
    w = floor_world()
    config = CheckerConfig(0.0, break_distance=0.05)
    settings = pair_settings(w, config)
    if backend == "python":
        kernel = ReferenceKernel(w, settings.margins, 0.05)
        etas = lambda q: kernel.etas(kernel.point(q))  # noqa: E731
    else:
        eng = _compiled.CompiledEngine(w, settings, config)._engine
        etas = lambda q: [None if math.isnan(e) else e for e in eng.eta_all(q, w.nq, 0.05)]  # noqa: E731
    rng = np.random.default_rng(2)
    checked = 0
    for q in [w.random_configuration(rng) for _ in range(150)]:
        exact = {**exact_halfspace_distance(w, q, "floor", *FLOOR)}
        wall = exact_halfspace_distance(w, q, "wall", *WALL)
        for (a, b), e in zip(w.pairs, etas(q)):
            if "floor" in (a, b) or "wall" in (a, b):
                body = b if a in ("floor", "wall") else a
                d = (exact if "floor" in (a, b) else wall)[body]
                if e is None:
                    assert d < settings.margins[0] + 1e-6
                else:
                    checked += 1
                    assert e <= d, (a, b, e, d)
    assert checked > 500


@pytest.mark.parametrize("backend", BACKENDS)
def test_segments_near_the_floor_are_judged_sound(backend):
    w = floor_world()
    oracle = robot_oracle(w, "ur5")
    rng = np.random.default_rng(4)
    segments = mixed_segments(w, rng, 40, (0.05, 0.6))
    checker = oe.SegmentChecker(w, 0.0, backend=backend)
    counts = assert_verdicts_sound(oracle, segments, [checker.check(a, b) for a, b in segments])
    assert counts["free"] > 5 and counts["collision"] > 5, counts


def test_certificates_verify_with_halfspaces():
    w = floor_world()
    rng = np.random.default_rng(5)
    qs = free_configurations(w, 2, rng)
    path = [qs[0], 0.5 * (qs[0] + qs[1]), qs[1]]
    cert = oe.certify(w, path, 0.001)
    result = oe.verify(w, cert)
    assert result.ok, result.reason


def test_reach_check_keeps_the_stand_in_exact():
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_halfspace("floor", [0, 0, 1], -0.05, extent=0.5)
    with pytest.raises(InvalidGeometryError, match="extent"):
        w.require_checkable()
    far = oe.CollisionWorld.from_robot("ur5", base=[0.0, 0.0, 0.0])
    far.add_halfspace("floor", [0, 0, 1], -9.5)  # anchor 9.5 m away: reach + 9.5 > 10
    with pytest.raises(InvalidGeometryError, match="extent >= "):
        far.is_valid(np.zeros(6))
    ok = oe.CollisionWorld.from_robot("ur5")
    ok.add_halfspace("floor", [0, 0, 1], -0.05, extent=2.0)
    ok.require_checkable()


def test_halfspace_through_add_obstacle_and_bad_input():
    w = oe.CollisionWorld.from_robot("ur5")
    R = pin.utils.rotate("x", 0.3)
    w.add_obstacle("tilted", coal.Halfspace(np.array([0.0, 0.0, 2.0]), -0.2), (R, np.array([0.0, 0.0, -0.1])))
    h = w.halfspaces["tilted"]
    assert np.allclose(h.normal, R @ [0, 0, 1])
    # A point of the moved plane: R·(0, 0, -0.1) + (0, 0, -0.1).
    assert h.offset == pytest.approx(float(np.asarray(h.normal) @ (R @ [0, 0, -0.1] + np.array([0, 0, -0.1]))))
    for bad in ([0, 0, 0], [0, math.nan, 1], [1, 2], "up"):
        with pytest.raises(InvalidArgumentError, match="normal"):
            w.add_halfspace("h", bad, 0.0)
    for bad in (math.inf, "0", None):
        with pytest.raises(InvalidArgumentError, match="offset"):
            w.add_halfspace("h", [0, 0, 1], bad)
    for bad in (0.0, -1.0, 1e5, math.nan):
        with pytest.raises(InvalidArgumentError, match="extent"):
            w.add_halfspace("h", [0, 0, 1], 0.0, extent=bad)
    with pytest.raises(InvalidGeometryError, match="Plane"):
        w.add_obstacle("p", coal.Plane(np.array([0.0, 0.0, 1.0]), 0.0))
    assert "h" not in w.body_names


def test_broad_phase_worlds_with_halfspaces():
    """Two arms (more pairs than the broad phases' threshold) over a floor and by a wall: the
    compiled core's sweeps meet the stand-in boxes; verdicts judged, both backends agree."""
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_robot("ur5", prefix="r2/", base=[0.9, 0.0, 0.0])
    w.add_halfspace("floor", [0, 0, 1], -0.05)
    w.add_halfspace("wall", [0, 1, 0], -0.6)
    assert len(w.pairs) >= 64
    oracle = Oracle(w, robot_exclusions("ur5") | robot_exclusions("ur5", "r2/"))
    segments = mixed_segments(w, np.random.default_rng(8), 16, (0.05, 0.5))
    results = {b: [oe.SegmentChecker(w, 0.0, backend=b).check(a, c) for a, c in segments] for b in BACKENDS}
    counts = assert_verdicts_sound(oracle, segments, results["compiled"])
    assert [r.free for r in results["python"]] == [r.free for r in results["compiled"]]
    assert counts["free"] > 2 and counts["collision"] > 2, counts


def test_verify_refuses_a_halfspace_past_its_extent():
    """A certificate about a box is not one about the half-space the box stands in for when the
    robot can reach past the box: the same geometry, recorded as a half-space of too small an
    extent, does not verify."""
    h = check_halfspace("floor", FLOOR[0], FLOOR[1], 0.5)
    box, M = stand_in_box(h)
    as_box = oe.CollisionWorld.from_robot("ur5")
    as_box.add_obstacle("floor", box, M)
    rng = np.random.default_rng(9)
    qs = free_configurations(as_box, 2, rng)
    cert = oe.certify(as_box, qs, 0.001)
    assert oe.verify(as_box, cert).ok
    as_halfspace = oe.CollisionWorld.from_robot("ur5")
    as_halfspace.add_halfspace("floor", *FLOOR, extent=0.5)
    result = oe.verify(as_halfspace, cert)
    assert not result.ok and "extent" in result.reason, result.reason
