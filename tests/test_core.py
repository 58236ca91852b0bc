"""The compiled core (ompl_exact._core): it is there, it states the same bounds as the Python
reference, its verdicts are those of the reference and of the independent oracle, GJK failures
are never bounds, batches on threads equal sequential checks, and a KeyboardInterrupt leaves it
sound. Nothing here skips: CI installs the core, and these tests fail if it did not build.
"""

from __future__ import annotations

import _thread
import math
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import GADGET_CHAIN, free_configurations, gadget_world, mixed_segments, robot_oracle, rot
from ompl_exact import _compiled
from ompl_exact.distance import MIN_MARGIN
from ompl_exact.settings import CheckerConfig, pair_settings
from oracle import (
    Oracle,
    assert_free,
    assert_path_free,
    assert_path_verdict_sound,
    assert_verdict_sound,
    assert_witness,
    chain_exclusions,
)

WORLDS = ["ur5_thin", "panda_thin", "gadget"]


def _oracle(name, world):
    if name == "gadget":
        return Oracle(world, chain_exclusions(GADGET_CHAIN))
    return robot_oracle(world, name.split("_")[0])


def _engine(world, clearance=1e-3, cache_size=0, **options):
    config = CheckerConfig(clearance)
    return _compiled.CompiledEngine(world, pair_settings(world, config), config, cache_size, options)




# ------------------------------------------------------------------ the build
def test_the_core_is_installed_and_links_the_wheels_libraries():
    assert _compiled.available(), _compiled.unavailable_reason()
    from ompl_exact import _core

    so = Path(_core.__file__)
    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.fail("readelf (binutils) is needed to check the core's RUNPATH")
    dyn = subprocess.run([readelf, "-d", str(so)], capture_output=True, text=True, check=True).stdout
    assert "$ORIGIN/../cmeel.prefix/lib" in dyn  # relative: the installed venv's libraries, no build path
    assert "libcoal.so" in dyn and "libpinocchio_default.so" in dyn


# ------------------------------------------------------------------ the same bounds
@pytest.mark.parametrize("name", WORLDS)
def test_kinematics_and_lambda_weights_equal_the_reference(request, name):
    world = request.getfixturevalue(name)
    eng = _engine(world)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(50):
        q = world.random_configuration(rng)
        P = np.array(eng._engine.placements(q, world.nq)).reshape(-1, 12)
        for g, M in enumerate(world.placements(q)):
            worst = max(worst, float(np.abs(P[g, :9].reshape(3, 3) - M.rotation).max()),
                        float(np.abs(P[g, 9:] - M.translation).max()))
    assert worst <= 1e-12, worst  # Pinocchio's joint calc and composition, as pin.forwardKinematics
    mb = oe.MotionBounds.from_world(world)
    cw = _compiled.core_world(world)
    for k in range(len(world.pairs)):
        assert np.allclose(cw.pair_weights(k), mb.pair[k], rtol=1e-12, atol=1e-15), world.pairs[k]


@pytest.mark.parametrize("name, n", [("gadget", 500), pytest.param("ur5_thin", 200, marks=pytest.mark.slow),
                                     pytest.param("panda_thin", 150, marks=pytest.mark.slow)])
def test_eta_is_below_the_exact_distance(request, name, n):
    world = request.getfixturevalue(name)
    eng = _engine(world)
    rng = np.random.default_rng(13)
    within = 0
    for _ in range(n):
        q = world.random_configuration(rng)
        for need in (0.0, 0.02):  # the cheapest bound and a refined one
            etas = np.array(eng._engine.eta_all(q, world.nq, need))
            d = world.pair_distances(q)
            ok = ~np.isnan(etas)
            assert np.all(etas[ok] <= d[ok]), (name, q)
            assert np.all(d[~ok] <= 1e-3 + 1e-6)  # "within the margin" is true
            within += int((~ok).sum())
    assert within > 0  # the collision branch was exercised


def test_capsules_contain_their_bodies(request):
    for name in WORLDS:
        world = request.getfixturevalue(name)
        cw = _compiled.core_world(world)
        for g, go in enumerate(world.collision_model.geometryObjects):
            a, b, r = cw.capsule(g)
            a, b = np.array(a), np.array(b)
            P, hr = oe.geometry.hull_points(go.geometry)
            P = (np.asarray(go.placement.rotation) @ P.T).T + np.asarray(go.placement.translation)
            u = b - a
            s = np.clip(((P - a) @ u) / max(u @ u, 1e-300), 0, 1)
            d = np.linalg.norm(P - (a + s[:, None] * u), axis=1)
            assert np.all(d + hr <= r + 1e-12), go.name


# ------------------------------------------------------------------ verdicts
_HEAVY = [("gadget", 300), ("ur5_thin", 120), ("panda_thin", 80)]


@pytest.mark.parametrize("name, n", [("gadget", 60)] + [pytest.param(*p, marks=pytest.mark.slow) for p in _HEAVY])
def test_verdicts_equal_the_reference_and_the_oracle(request, name, n):
    """Clearance 0 (margin 10 µm): the two backends may only disagree where the segment really
    passes within 10 µm (each evaluates other configurations); the oracle judges every free."""
    world = request.getfixturevalue(name)
    oracle = _oracle(name, world)
    compiled = oe.SegmentChecker(world, 0.0, backend="compiled")
    python = oe.SegmentChecker(world, 0.0, backend="python")
    counts = {"free": 0, "collision": 0}
    for i, (qa, qb) in enumerate(mixed_segments(world, np.random.default_rng(17), n, (0.1, 1.5))):
        c, p = compiled.check(qa, qb), python.check(qa, qb)
        counts["free" if assert_verdict_sound(oracle, qa, qb, c, what=f"segment {i}") else "collision"] += 1
        if c.free != p.free:
            assert oracle.check(qa, qb, contact=2 * MIN_MARGIN).collides, "verdicts differ on a clear segment"
    assert counts["free"] > 0.1 * n and counts["collision"] > 0.1 * n, counts


@pytest.mark.slow
def test_one_dof_walk_verdicts_match_the_reference_and_the_oracle(ur5_thin):
    """A walk of one-joint steps through a cached PathChecker, as planners.random_walk does: on
    each step every pair of bodies above the moved joint is rigid, and the compiled core keeps
    its endpoint bound for the next step's vertex (engine.cpp, new_segment). The oracle judges
    every free verdict; the Python reference may disagree only where the oracle finds near
    contact. No probes, so that the certificate alone decides: with probes, collisions are
    found at the sampled configurations and a wrong carried bound goes unseen (a core that
    carried every pair's bound, rigid or not, passed this test with probes and failed it without)."""
    oracle = robot_oracle(ur5_thin, "ur5")
    compiled = oe.PathChecker(ur5_thin, 0.0, probe_depth=0, backend="compiled")
    python = oe.PathChecker(ur5_thin, 0.0, probe_depth=0, backend="python")
    free = colliding = 0
    for seed in (41, 42, 43):                      # three walks of 150 steps
        rng = np.random.default_rng(seed)
        q = free_configurations(ur5_thin, 1, rng)[0]
        for _ in range(150):
            nxt = q.copy()
            k = int(rng.integers(ur5_thin.nq))
            nxt[k] = np.clip(q[k] + rng.uniform(-1.0, 1.0), ur5_thin.lower[k], ur5_thin.upper[k])
            c, p = compiled.check([q, nxt]), python.check([q, nxt])
            if c.free != p.free:
                assert oracle.check(q, nxt, contact=2 * MIN_MARGIN).collides, "verdicts differ on a clear segment"
            if c.free:
                assert_free(oracle, q, nxt, what=f"walk {seed}: a step")
                free += 1
                q = nxt
            else:
                colliding += 1
    assert free > 100 and colliding > 20, (free, colliding)


@pytest.mark.slow
def test_paths_of_every_shape_agree(ur5_thin):
    from test_path import _paths

    rng = np.random.default_rng(29)
    ref = oe.PathChecker(ur5_thin, 0.0, cache_size=64, backend="python")
    eng = oe.PathChecker(ur5_thin, 0.0, cache_size=64, backend="compiled")
    oracle = robot_oracle(ur5_thin, "ur5")
    paths = _paths(ur5_thin, rng, 25, 5)
    calls = []
    for i, p in enumerate(paths):  # new, reversed, overlapping, a repeated segment, one vertex
        calls += [p, p[::-1], p[1:3] + paths[i - 1][:2], [p[0], p[1], p[0]], [p[2]], [p[0], p[0], p[1]]]
    n_free = n_col = 0
    for path in calls:
        a, b = ref.check(path), eng.check(path)
        # The backends evaluate other configurations (probes, capsule bounds, λ per sub-segment
        # in the core), so a path that passes within the 10 µm margin may be free on one and a
        # (pseudo-)collision on the other; nowhere else may they differ.
        if a.free != b.free:
            assert any(oracle.check(x, y, contact=2 * MIN_MARGIN).collides for x, y in zip(path, path[1:]))
        if assert_path_verdict_sound(oracle, path, b):
            n_free += 1
        else:
            n_col += 1
    assert n_free > 20 and n_col > 20


def test_cache_reuse_and_resume(ur5_thin):
    rng = np.random.default_rng(1)
    qs = free_configurations(ur5_thin, 40, rng)
    eng = oe.PathChecker(ur5_thin, 1e-3, cache_size=64, backend="compiled")
    for i in range(0, 38, 2):
        first = eng.check([qs[i], qs[i + 1]])
        again = eng.check([qs[i], qs[i + 1]])
        back = eng.check([qs[i + 1], qs[i]])
        assert first.free == again.free == back.free
        assert again.reused == 1 and again.stats.pair_queries == 0
        if not first.free:
            assert back.t == pytest.approx(1.0 - first.t)
    eng.clear_cache()
    assert eng._engine.counters["cached_segments"] == 0


def test_deterministic_and_world_changes():
    w = gadget_world()
    segs = mixed_segments(w, np.random.default_rng(31), 30, (0.1, 1.5))
    a, b = oe.SegmentChecker(w, backend="compiled"), oe.SegmentChecker(w, backend="compiled")
    for qa, qb in segs:
        ra, rb = a.check(qa, qb), b.check(qa, qb)
        assert (ra.free, ra.t, ra.pair, ra.stats) == (rb.free, rb.t, rb.pair, rb.stats)
    w.add_obstacle("late", coal.Sphere(0.01), [2.0, 2.0, 2.0])
    with pytest.raises(oe.WorldChangedError):
        a.check(*segs[0])


def test_static_checks_equal_pinocchio(request):
    for name in ("ur5_thin", "gadget", "panda_thin"):  # panda_thin: the sweep-and-prune path
        world = request.getfixturevalue(name)
        fast = world.static_checker(1e-3)
        slow = oe.world.StaticChecker(world, 1e-3, backend="python")
        rng = np.random.default_rng(3)
        for _ in range(400):
            q = world.random_configuration(rng)
            assert fast(q) == slow(q)


# ------------------------------------------------------------------ broad phases
def _few_joint_segments(world, rng, n):
    """Segments that move one or two joints (walks, shortcuts): most pairs keep their relative
    placement, which the segment broad phase settles without a query."""
    out = []
    for qa in free_configurations(world, n, rng):
        qb = qa.copy()
        for j in rng.choice(world.nq, size=int(rng.integers(1, 3)), replace=False):
            qb[j] = np.clip(qa[j] + rng.uniform(-0.6, 0.6), world.lower[j], world.upper[j])
        out.append((qa, qb))
    return out


def test_broad_phases_equal_the_plain_loops(panda_thin):
    """panda_thin has 108 pairs (the broad phases start at 64) and static bodies placed with
    rotations (the wire, the torus): static checks and verdicts with the sweeps equal those
    without, and the oracle finds no contact on any free segment."""
    world = panda_thin
    assert len(world.pair_indices) >= 64
    on, off = _engine(world, 0.0), _engine(world, 0.0, use_sweep=False)
    rng = np.random.default_rng(5)
    colliding = 0
    for _ in range(300):
        q = world.random_configuration(rng)
        k_on, k_off = on.static_check(q), off.static_check(q)
        assert (k_on is None) == (k_off is None), q
        colliding += k_on is not None
    assert colliding > 20
    oracle = _oracle("panda_thin", world)
    segs = (_few_joint_segments(world, np.random.default_rng(8), 60)
            + mixed_segments(world, np.random.default_rng(9), 30, (0.1, 1.5)))
    frees = 0
    for i, (qa, qb) in enumerate(segs):
        r_on, r_off = on.check_segment(qa, qb), off.check_segment(qa, qb)
        frees += assert_verdict_sound(oracle, qa, qb, r_on, what=f"segment {i} (sweeps on)")
        if r_on.free != r_off.free:  # each evaluates other configurations: only near-contact
            bad = r_on if not r_on.free else r_off
            assert_witness(oracle, qa, qb, bad, what=f"segment {i}: the colliding one's witness")
    assert 10 < frees < len(segs)


def test_segment_broad_phase_grows_boxes_by_the_whole_motion():
    """A 14-link chain (92 pairs: the segment broad phase is on) swings 90° about its base joint and
    passes through a thin post near the end of the swing; at both ends every link is > 10 cm
    from the post. The post is in no link's box at the start, only in boxes grown by each link's
    motion bound (here 1.6-1.7 m of arc for the links that hit it, against a 0.97 m box gap): the
    checker must report the collision the oracle finds, with a witness the oracle confirms, and
    a swing that stops short of the post must be free for both. (With the growth halved in the
    core this test fails: the swing is called free — tried.)"""
    model, gm = oe.linkage(14, length=0.1, radius=0.01, axes="zyx")
    world = oe.CollisionWorld.from_model(model, gm)
    ang = math.radians(80.0)
    world.add_obstacle("post", coal.Cylinder(0.01, 1.0), np.array([math.cos(ang), math.sin(ang), 0.0]))
    assert len(world.pairs) >= 64
    oracle = Oracle(world, [(f"link{i}", f"link{i + 1}") for i in range(1, 14)])
    qa, qb, short = np.zeros(world.nq), np.zeros(world.nq), np.zeros(world.nq)
    qb[0], short[0] = math.pi / 2, math.radians(70.0)
    engine = _engine(world, 1e-3)
    assert oracle.check(qa, qb).collides and not oracle.check(qa, short).collides
    r = engine.check_segment(qa, qb)
    assert not r.free
    assert set(r.pair) <= {"post", "link10", "link11"} and "post" in r.pair, r.pair
    assert_witness(oracle, qa, qb, r)
    assert engine.check_segment(qa, short).free


@pytest.mark.slow
@pytest.mark.parametrize("name", ["panda_thin", "ur5_thin"])
def test_recorded_entries_cover_every_pair_with_true_bounds(request, name):
    """A free path's recorded entries: for every segment and pair, intervals that tile [0, 1],
    each with (★) holding on the recorded numbers and η below the exact distance at its ends."""
    world = request.getfixturevalue(name)
    engine = _engine(world, 1e-3, record=True)
    np_ = len(world.pair_indices)
    checked = 0
    segs = (_few_joint_segments(world, np.random.default_rng(2), 12)
            + mixed_segments(world, np.random.default_rng(4), 8, (0.1, 1.5)))
    for qa, qb in segs:
        r = engine.check_path([qa, qb])
        if not r.free:
            continue
        covers = engine.last_covers[0]
        for k in range(np_):
            rows = covers[covers[:, 0] == k]
            rows = rows[np.argsort(rows[:, 1])]
            assert len(rows) > 0 and rows[0, 1] == 0.0 and rows[-1, 2] == 1.0, (k, rows)
            assert np.all(rows[1:, 1] == rows[:-1, 2])  # no gap, no overlap
            lam, ea, eb = rows[:, 3], rows[:, 6], rows[:, 7]
            assert np.all(lam < ea + eb)
        for row in covers[:: max(1, len(covers) // 60)]:  # a sample of entries against coal
            k, ta, tb = int(row[0]), row[1], row[2]
            for t, eta in ((ta, row[6]), (tb, row[7])):
                d = world.pair_distances(qa + t * (qb - qa))[k]
                assert eta <= d, (k, t, eta, d)
        checked += 1
    assert checked >= 5


# ------------------------------------------------------------------ GJK that does not converge
def curved_world():
    """Cylinders and cones (GJK iterates on curved shapes) sliding and turning past each other."""
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x", np.array([1e3]), np.array([1e3]),
                        np.array([-0.5]), np.array([0.5]))
    j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3.Identity(), "yaw", np.array([1e3]), np.array([1e3]),
                        np.array([-math.pi]), np.array([math.pi]))
    gm = pin.GeometryModel()
    gm.addGeometryObject(pin.GeometryObject("cyl", j2, 0, pin.SE3(rot("x", 1.2), np.array([0.1, 0, 0])),
                                            coal.Cylinder(0.03, 0.3)))
    gm.addGeometryObject(pin.GeometryObject("cone", j2, 0, pin.SE3(rot("y", 0.7), np.array([-0.1, 0, 0])),
                                            coal.Cone(0.04, 0.2)))
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("post", coal.Cylinder(0.02, 1.0), [0.0, 0.12, 0.0])
    w.add_obstacle("ball", coal.Ellipsoid(0.05, 0.03, 0.04), [0.2, -0.14, 0.02])
    return w


def test_gjk_failures_are_never_bounds():
    w = curved_world()
    oracle = Oracle(w)
    eng = _engine(w, 0.0, gjk_max_iterations=1, use_capsules=False)  # GJK out of iterations, often
    rng = np.random.default_rng(41)
    certified = refused = 0
    for _ in range(60):
        qa, qb = free_configurations(w, 2, rng)
        try:
            r = eng.check_segment(qa, qb)
        except oe.CertificationError:
            refused += 1  # coal bounds nothing here: an error, never a verdict
            continue
        certified += assert_verdict_sound(oracle, qa, qb, r)
    assert eng._engine.totals.unbounded > 0, "GJK never ran out of iterations: the test does not test"
    assert refused > 0 and certified + refused > 0


# ------------------------------------------------------------------ threads and interrupts
@pytest.mark.parametrize("threads", [1, 2, 4])
def test_check_many_equals_sequential_checks(ur5_thin, threads):
    segs = mixed_segments(ur5_thin, np.random.default_rng(5), 60, (0.1, 1.5))
    sc = oe.SegmentChecker(ur5_thin, 1e-3, backend="compiled")
    seq = [sc.check(a, b) for a, b in segs]
    batch = sc.check_many(segs, threads=threads)
    assert [(r.free, r.t, r.pair) for r in batch] == [(r.free, r.t, r.pair) for r in seq]
    python = oe.SegmentChecker(ur5_thin, 1e-3, backend="python")
    assert python.check_many(segs[:5], threads=threads)[0].free == seq[0].free
    with pytest.raises(oe.InvalidArgumentError):
        sc.check_many(segs, threads=0)


@pytest.mark.parametrize("threads", [1, 3])
def test_path_check_many_equals_sequential_checks(ur5_thin, threads):
    """Paths of 1–5 vertices on K threads: the verdicts, colliding segments and pairs of one
    sequential checker per path, and the oracle agrees with every free path."""
    rng = np.random.default_rng(11)
    paths = [[ur5_thin.random_configuration(rng) * 0.5 for _ in range(int(rng.integers(1, 6)))] for _ in range(24)]
    seq = [oe.PathChecker(ur5_thin, 1e-3, backend="compiled").check(p) for p in paths]
    batch = oe.PathChecker(ur5_thin, 1e-3, backend="compiled").check_many(paths, threads=threads)
    assert [(r.free, r.segment, r.pair) for r in batch] == [(r.free, r.segment, r.pair) for r in seq]
    assert any(r.free for r in seq) and not all(r.free for r in seq)
    oracle = robot_oracle(ur5_thin, "ur5")
    for i, (p, r) in enumerate(zip(paths, batch)):
        if r.free:
            assert_path_free(oracle, p, what=f"path {i}")
    with pytest.raises(oe.EmptyPathError):
        oe.PathChecker(ur5_thin, 1e-3).check_many([paths[0], []])


@pytest.fixture
def sigint_raises():
    """Python's own SIGINT handler for the test: a process started in the background by a
    non-interactive shell inherits SIGINT ignored, and ``_thread.interrupt_main`` then does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_keyboard_interrupt_inside_the_core_leaves_it_sound(sigint_raises):
    """A KeyboardInterrupt arriving while the core runs (GIL released) is raised at the next poll
    between two steps (the state is consistent there); the checker then gives the same verdicts
    as a fresh one, on the interrupted path and on a colliding one."""
    model, gm = oe.linkage(12, length=0.15, radius=0.01, axes="zyx")
    w = oe.CollisionWorld.from_model(model, gm)
    w.add_obstacle("wire", coal.Capsule(0.0005, 3.0), (rot("y", math.pi / 2), np.array([0.0, 0.9, 0.4])))
    rng = np.random.default_rng(0)
    walk = free_configurations(w, 1, rng)
    while len(walk) < 400:  # a long free path of small steps: ~40 ms of work
        q = np.clip(walk[-1] + 0.05 * rng.normal(size=w.nq), w.lower, w.upper)
        if w.is_valid(q):
            walk.append(q)
    bad = next(q for q in (w.random_configuration(rng) for _ in range(10000)) if not w.is_valid(q))
    fresh = oe.PathChecker(w, 0.0, cache_size=0, backend="compiled")
    expected_walk, expected_bad = fresh.check(walk), fresh.check(walk[:50] + [bad])
    assert expected_walk.free and not expected_bad.free
    pc = oe.PathChecker(w, 0.0, cache_size=1024, backend="compiled")
    interrupted = 0
    for delay in np.linspace(0.001, 0.03, 12):
        pc.clear_cache()
        timer = threading.Timer(float(delay), _thread.interrupt_main)
        try:
            timer.start()
            pc.check(walk)
            time.sleep(0.05)  # an interrupt that arrives after the check is raised here
        except KeyboardInterrupt:
            interrupted += 1
        finally:
            timer.cancel()
            timer.join()
        r = pc.check(walk)  # resumes whatever the interrupt left in the caches
        assert r.free == expected_walk.free
        b = pc.check(walk[:50] + [bad])
        assert (b.free, b.segment) == (expected_bad.free, expected_bad.segment)
    assert interrupted >= 6
