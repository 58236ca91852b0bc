"""Segment checker: certificate cases, clearance semantics, exactness against an independent
oracle, witnesses, last_free, determinism, bad input."""

from __future__ import annotations

import functools
import math

import coal
import numpy as np
import pytest

import ompl_exact as oe
from conftest import free_configurations, robot_oracle, slider_world
from oracle import assert_free, assert_verdict_sound

# ------------------------------------------------------------------ the certificate's two cases


@pytest.fixture(params=["python", "compiled"])
def SC(request):
    """The checker class bound to a backend: every test runs on the Python reference and on the
    compiled core."""
    return functools.partial(oe.SegmentChecker, backend=request.param)


def test_covered_without_bisection(SC):
    w = slider_world(coal.Box(0.1, 0.1, 0.1), [0.0, 0.5, 0.0])  # 0.44 m beside the path
    c = SC(w, 1e-3, probe_depth=0)
    r = c.check([-0.2], [0.2])
    assert r.free
    assert r.stats.points == 2 and r.stats.max_depth == 0
    # One bound per endpoint: a coal query (Python) or the bodies' capsules (compiled core).
    assert r.stats.pair_queries + r.stats.capsule_bounds == 2
    assert r.clearance_bound > 0.2  # (η_a + η_b − λ)/2 with η ≈ 0.44 m, λ = 0.4 m
    # With the default probes (compiled core: 2^depth − 1 static tests first, t = 1/2, 1/4, ...), same verdict.
    r = SC(w, 1e-3).check([-0.2], [0.2])
    assert r.free and r.stats.probes == (2 ** oe.settings.DEFAULT_PROBE_DEPTH - 1 if c.backend == "compiled" else 0)


def test_bisection_needed_then_free(SC):
    w = slider_world(coal.Box(0.1, 0.1, 0.1), [0.0, 0.08, 0.0])  # 2 cm gap at the closest
    r = SC(w, 1e-3, probe_depth=0).check([-0.8], [0.8])
    assert r.free
    assert r.stats.max_depth >= 3 and r.stats.points > 3
    assert 0 < r.clearance_bound <= 0.02


def test_collision_witness_and_stop_at_first(SC):
    w = slider_world(coal.Box(0.002, 0.3, 0.3), [0.3, 0.0, 0.0])  # a 2 mm plate across the path
    r = SC(w, 1e-3, probe_depth=0).check([-0.9], [0.9])
    assert not r.free
    assert r.pair == ("ball", "obstacle")
    assert 0 < r.t < 1 and r.distance_bound == pytest.approx(1e-3)
    assert w.distance(r.q).distance <= 1e-3 + 1e-9
    assert abs(r.q[0] - 0.3) <= 0.011 + 1e-3


# ------------------------------------------------------------------ clearance semantics
def pass_by_world(gap):
    """A 0.1 mm ball slides past a 0.1 mm sphere with closest distance ``gap`` at x = 0.

    Point-like bodies: the certificate can then cover the closest approach from evaluated
    configurations that are all farther than δ = 1 mm (with fat bodies every covering sample
    would be within δ and the paper's semantics would report a pseudo-collision).
    """
    return slider_world(coal.Sphere(1e-4), [0.0, 2e-4 + gap, 0.0], body=coal.Sphere(1e-4))


def test_pseudo_collision_vs_strict_clearance(SC):
    # Closest approach 0.5 mm, at a non-dyadic point of the segment.
    w = pass_by_world(5e-4)
    qa, qb = [-0.3], [0.275]
    pseudo = SC(w, 1e-3).check(qa, qb)
    strict = SC(w, 1e-3, strict=True).check(qa, qb)
    strict_small = SC(w, 3e-4, strict=True).check(qa, qb)
    # §3.1: δ only tests the evaluated configurations; the segment is collision-free.
    assert pseudo.free
    # §5, eq. 3: δ must hold along the whole segment, and it does not (0.5 mm < 1 mm).
    assert not strict.free
    assert w.distance(strict.q).distance < 1e-3 + oe.MIN_MARGIN + 1e-9
    # With δ = 0.3 mm < 0.5 mm the strict guarantee holds, with a certified clearance above δ.
    assert strict_small.free and strict_small.clearance_bound > 3e-4
    # The sampled distance along the segment never goes below δ (falsification check).
    xs = np.linspace(-0.3, 0.275, 20001)
    assert min(w.distance([x]).distance for x in xs[::20]) > 3e-4


def test_pseudo_collision_at_an_evaluated_point(SC):
    w = pass_by_world(5e-4)
    for depth in (0, 4):  # found by the bisection, or by the first probe (compiled core)
        c = SC(w, 1e-3, probe_depth=depth)
        r = c.check([-0.5], [0.5])  # closest approach at t = 1/2
        assert not r.free and r.t == 0.5 and w.distance(r.q).distance < 1e-3
        assert r.stats.probes == (1 if depth and c.backend == "compiled" else 0)


def test_per_pair_clearance_override(SC):
    w = pass_by_world(5e-4)
    qa, qb = [-0.3], [0.275]
    loose = SC(w, 1e-3, strict=True, pair_clearance={("obstacle", "ball"): 2e-4})
    assert loose.check(qa, qb).free
    with pytest.raises(oe.UnknownNameError, match="collision pair"):
        SC(w, pair_clearance={("ball", "nothing"): 1e-3})


# ------------------------------------------------------------------ exactness vs the oracle
def _segments(world, rng, n_local, n_long):
    qs = free_configurations(world, 2 * (n_local + n_long), rng)
    segs = []
    for i in range(n_local):
        qa = qs[2 * i]
        d = rng.normal(size=world.nq)
        qb = np.clip(qa + d / np.linalg.norm(d) * rng.uniform(0.1, 1.5), world.lower, world.upper)
        if world.is_valid(qb):
            segs.append((qa, qb))
    for i in range(n_local, n_local + n_long):
        segs.append((qs[2 * i], qs[2 * i + 1]))
    return segs


# The Python reference on the UR5, the compiled core on the Panda (tests/test_core.py holds the
# two to the same verdicts); a light case of each for the fast loop, the heavy ones marked slow.
@pytest.mark.parametrize("robot, n_local, n_long, backend, min_free, min_collision", [
    ("ur5", 60, 6, "python", 30, 5),
    ("panda", 60, 6, "compiled", 30, 5),
    pytest.param("ur5", 1100, 60, "python", 200, 60, marks=pytest.mark.slow),
    pytest.param("panda", 900, 40, "compiled", 200, 60, marks=pytest.mark.slow)])
def test_exact_against_dense_oracle(request, robot, n_local, n_long, backend, min_free, min_collision):
    world = request.getfixturevalue(f"{robot}_thin")
    rng = np.random.default_rng(2024)
    segs = _segments(world, rng, n_local, n_long)
    oracle = robot_oracle(world, robot)
    pseudo = oe.SegmentChecker(world, 1e-3, backend=backend)
    strict = oe.SegmentChecker(world, 2e-3, strict=True, backend=backend)
    counts = {"free": 0, "collision": 0}
    for i, (qa, qb) in enumerate(segs):
        r = pseudo.check(qa, qb)
        # Every free is free by the oracle; every witness is really in collision or within δ, for
        # the pair it names.
        counts["free" if assert_verdict_sound(oracle, qa, qb, r, what=f"segment {i}") else "collision"] += 1
        s = strict.check(qa, qb)
        if s.free:
            assert r.free  # strict ⇒ collision-free
    assert counts["free"] > min_free and counts["collision"] > min_collision, counts


@pytest.mark.slow
def test_collisions_the_checker_must_find(SC, ur5_thin):
    """Segments the oracle shows colliding are never called free (long segments sweeping the wires)."""
    rng = np.random.default_rng(99)
    oracle = robot_oracle(ur5_thin, "ur5")
    chk = SC(ur5_thin, 1e-3)
    found = 0
    qs = free_configurations(ur5_thin, 120, rng)
    for i in range(60):
        qa, qb = qs[2 * i], qs[2 * i + 1]
        v = oracle.check(qa, qb)
        if v.collides:
            found += 1
            assert not chk.check(qa, qb).free
    assert found > 10


# ------------------------------------------------------------------ last_free
@pytest.mark.slow
def test_last_free(SC, ur5_thin):
    rng = np.random.default_rng(4)
    chk = SC(ur5_thin, 1e-3)
    oracle = robot_oracle(ur5_thin, "ur5")
    qs = free_configurations(ur5_thin, 80, rng)
    seen = 0
    for i in range(40):
        qa, qb = qs[2 * i], qs[2 * i + 1]
        r = chk.last_free(qa, qb, tolerance=1e-3)
        full = chk.check(qa, qb)
        if full.free:
            assert r.t_free == 1.0 and r.collision is None
            _assert_covers_prefix(ur5_thin, oracle, qa, qb, r, rng)
            continue
        seen += 1
        assert r.collision is not None and r.t_free is not None
        assert r.t_free < r.collision.t
        _assert_covers_prefix(ur5_thin, oracle, qa, qb, r, rng)
        assert ur5_thin.distance(r.collision.q).distance <= 1e-3 + 1e-6
        # [0, t_free] is free: the checker agrees and so does the oracle.
        q_free = qa + r.t_free * (qb - qa)
        assert np.allclose(q_free, r.q_free)
        if r.t_free > 0:
            assert chk.check(qa, q_free).free
            assert_free(oracle, qa, q_free, what="[0, t_free]")
    assert seen > 5


def _assert_covers_prefix(world, oracle, qa, qb, r, rng):
    """``r.covers`` prove ``[0, t_free]``: per pair, intervals from 0 without a gap to at least
    ``t_free`` (none starting at or past it when there is a witness), each closing (★) with its
    own numbers, global λ (ref_t −1), and a sample of its η at most the oracle's exact distance."""
    c = r.covers
    assert c.shape[1] == 8 and (c[:, 4] == -1.0).all() and (c[:, 5] == 1.0).all()
    assert (c[:, 3] < c[:, 6] + c[:, 7]).all()  # (★), s = 0
    for k in range(len(world.pairs)):
        rows = c[c[:, 0] == k]
        rows = rows[np.argsort(rows[:, 1])]
        end = 0.0
        for ta, tb in rows[:, 1:3]:
            assert ta == end, (world.pairs[k], ta, end)
            end = tb
        assert end >= r.t_free, (world.pairs[k], end, r.t_free)
        if r.collision is not None:
            assert (rows[:, 1] < r.t_free).all()
    index = {p: i for i, p in enumerate(oracle.names)}
    for row in c[rng.choice(len(c), size=min(6, len(c)), replace=False)]:
        k, t, eta = int(row[0]), row[1], row[6]
        assert eta <= oracle.pair_distance(index[world.pairs[k]], qa + t * (qb - qa)) + 1e-12


# ------------------------------------------------------------------ determinism and bad input
def test_determinism(SC, panda_thin):
    rng = np.random.default_rng(8)
    qs = free_configurations(panda_thin, 60, rng)
    a, b = SC(panda_thin, 1e-3), SC(panda_thin, 1e-3)
    for i in range(30):
        ra = a.check(qs[2 * i], qs[2 * i + 1])
        rb = b.check(qs[2 * i], qs[2 * i + 1])
        ra2 = a.check(qs[2 * i], qs[2 * i + 1])  # same checker again: it keeps no state
        for r in (rb, ra2):
            assert r.free == ra.free and r.t == ra.t and r.pair == ra.pair
            assert r.stats == ra.stats and r.clearance_bound == ra.clearance_bound


@pytest.mark.parametrize("kwargs, match", [
    ({"clearance": -1e-3}, "clearance"),
    ({"clearance": math.nan}, "clearance"),
    ({"break_distance": -1.0}, "break_distance"),
    ({"strict": "yes"}, "strict"),
])
def test_bad_settings(SC, kwargs, match):
    w = slider_world(coal.Sphere(0.1), [0.5, 0.5, 0])
    with pytest.raises(oe.InvalidArgumentError, match=match):
        SC(w, **kwargs)


def test_bad_last_free_tolerance(SC):
    w = slider_world(coal.Sphere(0.1), [0.5, 0.5, 0])
    with pytest.raises(oe.InvalidArgumentError, match="tolerance"):
        SC(w).last_free([0.0], [0.1], tolerance=0)
