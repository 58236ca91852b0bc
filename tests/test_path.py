"""Path checker: agreement with per-segment checks, two-level ordering, cache reuse."""

from __future__ import annotations

import functools

import coal
import numpy as np
import pytest

import ompl_exact as oe
from conftest import free_configurations, slider_world


def _paths(world, rng, n_paths, n_vertices):
    qs = free_configurations(world, n_paths * n_vertices, rng)
    paths = []
    for p in range(n_paths):
        base = qs[p * n_vertices]
        path = [base]
        for i in range(1, n_vertices):  # short hops so that many paths are free
            step = 0.3 * (qs[p * n_vertices + i] - base)
            q = np.clip(path[-1] + step * rng.uniform(0.2, 1.0), world.lower, world.upper)
            path.append(q if world.is_valid(q) else qs[p * n_vertices + i])
        paths.append(path)
    return paths




@pytest.fixture(params=["python", "compiled"])
def PC(request):
    """The checker class bound to a backend: every test runs on the Python reference and on the
    compiled core."""
    return functools.partial(oe.PathChecker, backend=request.param)


def test_path_checker_agrees_with_segment_checks(PC, ur5_thin):
    rng = np.random.default_rng(12)
    seg = oe.SegmentChecker(ur5_thin, 1e-3)
    path_checker = PC(ur5_thin, 1e-3, cache_size=0)
    n_free = n_col = 0
    for path in _paths(ur5_thin, rng, 60, 5):
        verdicts = [seg.check(a, b).free for a, b in zip(path[:-1], path[1:])]
        r = path_checker.check(path)
        assert r.free == all(verdicts)
        if r.free:
            n_free += 1
            assert r.segment_status == (True,) * len(verdicts)
        else:
            n_col += 1
            assert verdicts[r.segment] is False  # the reported segment really collides
            assert ur5_thin.distance(r.q).distance <= r.distance_bound + 1e-6
            seg_q = path[r.segment] + r.t * (path[r.segment + 1] - path[r.segment])
            assert np.allclose(seg_q, r.q)
            for i, st in enumerate(r.segment_status):
                if st is True:
                    assert verdicts[i]
    assert n_free > 5 and n_col > 5


def test_cache_reuse_reduces_queries_on_repeated_segment(PC, ur5_thin):
    rng = np.random.default_rng(1)
    qs = free_configurations(ur5_thin, 40, rng)
    chk = PC(ur5_thin, 1e-3, cache_size=64)
    cached = PC.keywords["backend"] == "compiled"  # the Python spec keeps nothing between calls
    # A path whose first segment is long and free-ish, second colliding: the first is left
    # undecided (or decided) and a later path sharing it resumes instead of restarting.
    done = False
    for i in range(0, 38, 2):
        a, b = qs[i], qs[i + 1]
        cold = PC(ur5_thin, 1e-3, cache_size=0).check([a, b])
        first = chk.check([a, b])
        again = chk.check([a, b])
        reverse = chk.check([b, a])
        assert first.free == cold.free == again.free == reverse.free
        assert first.stats.pair_queries == cold.stats.pair_queries
        if cached:
            assert again.stats.pair_queries == 0 and again.reused == 1
            assert reverse.stats.pair_queries == 0 and reverse.reused == 1
        else:  # the same question again (either way round): the same work
            assert again.stats == reverse.stats == first.stats and again.reused == reverse.reused == 0
        if not cold.free:
            assert np.isclose(reverse.t, 1.0 - first.t)
        done = True
    assert done


def test_undecided_segments_resume(PC, ur5_thin):
    """A colliding path leaves other segments undecided; checking one of them later costs less
    than from scratch, and the verdict is the same."""
    rng = np.random.default_rng(21)
    resumed = 0
    for path in _paths(ur5_thin, rng, 60, 4):
        # Without probes every segment gets a queue before the first collision is found.
        chk = PC(ur5_thin, 1e-3, probe_depth=0)
        r = chk.check(path)
        if r.free or None not in r.segment_status or not 0 < r.t < 1:
            continue  # (a vertex closer than δ is a pseudo-collision found before any queue)
        i = r.segment_status.index(None)
        later = chk.check([path[i], path[i + 1]])
        fresh = PC(ur5_thin, 1e-3, cache_size=0, probe_depth=0).check([path[i], path[i + 1]])
        assert later.free == fresh.free
        if PC.keywords["backend"] == "compiled":
            assert later.reused == 1 and later.stats.pair_queries < fresh.stats.pair_queries
        else:  # the Python spec keeps nothing between calls: it starts over
            assert later.reused == 0 and later.stats == fresh.stats
        resumed += 1
    assert resumed >= 3


def test_single_configuration_and_vertex_collision(PC, ur5_thin):
    rng = np.random.default_rng(3)
    q = free_configurations(ur5_thin, 1, rng)[0]
    chk = PC(ur5_thin)
    assert chk.check([q]).free
    bad = None
    while bad is None:
        c = ur5_thin.random_configuration(rng)
        if not ur5_thin.is_valid(c):
            bad = c
    r = chk.check([q, q, bad])
    assert not r.free and r.segment == 1 and r.t > 0  # a probe or the vertex itself
    r = PC(ur5_thin, probe_depth=0).check([q, q, bad])
    assert not r.free and r.segment == 1 and r.t == 1.0
    assert not chk.check([bad]).free


def test_bad_paths(PC, ur5_thin):
    chk = PC(ur5_thin)
    with pytest.raises(oe.EmptyPathError):
        chk.check([])
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[1\]"):
        chk.check([np.zeros(6), np.full(6, np.nan)])
    with pytest.raises(oe.InvalidArgumentError, match="cache_size"):
        PC(ur5_thin, cache_size=-1)


def test_deterministic_statistics(PC, panda_thin):
    rng = np.random.default_rng(5)
    paths = _paths(panda_thin, rng, 10, 4)
    a = [PC(panda_thin).check(p) for p in paths]
    b = [PC(panda_thin).check(p) for p in paths]
    for x, y in zip(a, b):
        assert (x.free, x.segment, x.t, x.pair, x.segment_status, x.stats) == \
               (y.free, y.segment, y.t, y.pair, y.segment_status, y.stats)


def test_repeated_segment_in_one_path_shares_its_state(PC, ur5_thin):
    """Regression: a cached undecided segment appearing twice in one path (a -> b -> a)."""
    rng = np.random.default_rng(21)
    checked = 0
    for path in _paths(ur5_thin, rng, 40, 4):
        chk = PC(ur5_thin, 1e-3, probe_depth=0)
        r = chk.check(path)
        if r.free or None not in r.segment_status:
            continue
        i = r.segment_status.index(None)
        a, b = path[i], path[i + 1]
        again = chk.check([a, b, a, b])
        cold = PC(ur5_thin, 1e-3, probe_depth=0, cache_size=0).check([a, b])
        assert again.free == cold.free
        assert len(set(again.segment_status)) == 1  # every copy has the same verdict
        checked += 1
    assert checked >= 3


# ------------------------------------------------------------------ probes (compiled core)
def _free_along(w, a: float, b: float) -> bool:
    """Oracle: exact distances at 1 mm steps (the ball moves 1 mm per step), all > 1 mm."""
    xs = np.linspace(a, b, int(abs(b - a) / 1e-3) + 2)
    return min(w.distance([x]).distance for x in xs) > 1e-3


def test_probes_found_free_are_not_repeated():
    """A check that ends at one segment's probe collision keeps the other segments' free probe
    levels: checking such a segment later does only the levels left (either direction)."""
    w = slider_world(coal.Sphere(0.05), [0.0, 0.0, 0.0])  # in collision exactly where |x| < 0.06 m
    # Probes run level by level over the path, longer segments first: segment 0 (0.8 m, free)
    # has its midpoint probed, then segment 1's midpoint (0.3 m segment, x = 0.05) collides.
    path = [[1.0], [0.2], [-0.1]]
    assert _free_along(w, 1.0, 0.2) and not _free_along(w, 0.2, -0.1)
    full = 2 ** oe.settings.DEFAULT_PROBE_DEPTH - 1
    fresh = oe.PathChecker(w, 1e-3, backend="compiled", cache_size=0).check([[1.0], [0.2]])
    assert fresh.free and fresh.stats.probes == full
    other = [[1.0], [0.2], [0.0]]  # segment 1: x = 0.1 free, then x = 0.15 free, x = 0.05 hit
    cold = oe.PathChecker(w, 1e-3, backend="compiled", cache_size=0).check(other)
    assert (cold.free, cold.segment, cold.t) == (False, 1, 0.75) and cold.stats.probes == 6
    for later_path in ([[1.0], [0.2]], [[0.2], [1.0]]):
        chk = oe.PathChecker(w, 1e-3, backend="compiled")
        r = chk.check(path)
        assert not r.free and r.segment == 1 and r.t == 0.5 and r.stats.probes == 2
        # Another path through segment 0: the same witness as a checker that keeps nothing (the
        # skipped probe was free), one probe fewer (x = 0.6, segment 0's midpoint).
        kept = chk.check(other)
        assert (kept.free, kept.segment, kept.t) == (cold.free, cold.segment, cold.t)
        assert kept.stats.probes == 6 - 1
        # Segment 0 on its own: only its last probe level is left (its first two are known free).
        later = chk.check(later_path)
        assert later.free and later.stats.probes == full - 3
