"""Compiled backend (ompl_exact.native): the same bounds, verdicts, witnesses and statistics as
the Python reference, exactness against the independent oracle, the path caches, and a build
failure that degrades gracefully.

All engine tests are skipped when the backend cannot be built here, unless
``OMPL_EXACT_REQUIRE_NATIVE=1`` (then they fail). The engine is compiled at most once per
session (and cached on disk across sessions).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import ompl_exact as oe
from conftest import GADGET_CHAIN, free_configurations, gadget_world, robot_oracle, rot, tube_mesh
from ompl_exact import native
from ompl_exact.checker import CheckerConfig, _Engine
from oracle import Oracle, chain_exclusions
from test_path import _paths

REQUIRE = os.environ.get("OMPL_EXACT_REQUIRE_NATIVE") == "1"


@pytest.fixture(scope="session")
def native_ok() -> None:
    if not native.available():
        reason = native.unavailable_reason()
        if REQUIRE:
            pytest.fail(f"OMPL_EXACT_REQUIRE_NATIVE=1 but the native backend is unavailable: {reason}")
        pytest.skip(f"native backend unavailable: {reason}")


def _world(request, name: str) -> oe.CollisionWorld:
    return request.getfixturevalue(name)


def _segments(world, rng, n: int, scale: tuple[float, float]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Half local segments (random direction, length ~ U(scale) [rad/m]), half between free samples."""
    qs = free_configurations(world, 2 * n, rng)
    out = []
    for i in range(n):
        qa = qs[2 * i]
        if i % 2:
            d = rng.normal(size=world.nq)
            qb = np.clip(qa + d / np.linalg.norm(d) * rng.uniform(*scale), world.lower, world.upper)
            if not world.is_valid(qb):
                qb = qs[2 * i + 1]
        else:
            qb = qs[2 * i + 1]
        out.append((qa, qb))
    return out


def _pair_distance(world, k: int, q: np.ndarray) -> float:
    """coal's exact distance of pair ``k`` at ``q`` (one pair: cheaper than world.distance, and stronger)."""
    i, j = world.pair_indices[k]
    M = world.placements(q)
    geoms = world.collision_model.geometryObjects
    res = coal.DistanceResult()
    coal.distance(geoms[i].geometry, coal.Transform3s(M[i]), geoms[j].geometry, coal.Transform3s(M[j]),
                  coal.DistanceRequest(), res)
    return float(res.min_distance)


def _same_segment_result(a: oe.SegmentResult, b: oe.SegmentResult) -> bool:
    """Same verdict and witness (the backends need not do the same work: statistics differ)."""
    if (a.free, a.t, a.pair, a.distance_bound) != (b.free, b.t, b.pair, b.distance_bound):
        return False
    return (a.q is None and b.q is None) or np.allclose(a.q, b.q, rtol=0, atol=1e-12)


def _same_path_result(a: oe.PathResult, b: oe.PathResult) -> bool:
    if (a.free, a.segment, a.t, a.pair, a.distance_bound) != (b.free, b.segment, b.t, b.pair, b.distance_bound):
        return False
    return (a.q is None and b.q is None) or np.allclose(a.q, b.q, rtol=0, atol=1e-12)


WORLDS = ["ur5_thin", "panda_thin", "gadget"]


# ------------------------------------------------------------------ kinematics and bounds
@pytest.mark.parametrize("name", WORLDS)
def test_kinematics_match_pinocchio(request, native_ok, name):
    world = _world(request, name)
    eng = native.NativeEngine(world, CheckerConfig(), 0)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(100):
        q = world.random_configuration(rng)
        P = eng.placements(q)
        for g, M in enumerate(world.placements(q)):
            worst = max(worst, float(np.abs(P[g, :3, :3] - M.rotation).max()),
                        float(np.abs(P[g, :3, 3] - M.translation).max()))
    assert worst <= 1e-12, worst  # bit-identical here (same Eigen expressions as Pinocchio)


@pytest.mark.parametrize("name, n", [("ur5_thin", 300), ("panda_thin", 300), ("gadget", 400)])
def test_eta_and_probe_equal_python_kernel(request, native_ok, name, n):
    world = _world(request, name)
    for config in (CheckerConfig(1e-3), CheckerConfig(2e-3, strict=True, break_distance=0.005)):
        eng = native.NativeEngine(world, config, 0)
        kernel = _Engine(world, config).kernel
        rng = np.random.default_rng(11)
        nan_seen = worst = 0.0
        for _ in range(n):
            q = world.random_configuration(rng)
            got = eng.eta_all(q)
            ref = kernel.etas(kernel.point(q))
            for e, r in zip(got, ref):
                if r is None:
                    assert math.isnan(e)
                    nan_seen += 1
                else:
                    assert not math.isnan(e)
                    worst = max(worst, abs(e - r))
            hit = kernel.probe(kernel.point(q))
            assert eng.probe(q) == (-1 if hit is None else hit)
        assert worst <= 1e-9, worst
        assert nan_seen > 0  # random configurations do collide: the None pattern was exercised


def test_eta_below_exact_distance(request, native_ok):
    checked = 0
    for name, n in (("gadget", 600), ("ur5_thin", 250), ("panda_thin", 200)):
        world = _world(request, name)
        eng = native.NativeEngine(world, CheckerConfig(1e-3), 0)
        rng = np.random.default_rng(13)
        for _ in range(n):
            q = world.random_configuration(rng)
            etas = eng.eta_all(q)
            d = world.pair_distances(q)
            ok = ~np.isnan(etas)
            assert np.all(etas[ok] <= d[ok]), (name, q)
            assert np.all(etas[ok] > 0)
            assert np.all(d[~ok] <= eng.margins[0] + 1e-6)  # NaN only within the margin
            checked += 1
    assert checked >= 1000


# ------------------------------------------------------------------ segments
def _configs(world) -> list[CheckerConfig]:
    pairs = world.pairs
    return [CheckerConfig(1e-3),
            CheckerConfig(2e-3, strict=True, pair_clearance={pairs[-1]: 5e-3, pairs[0][::-1]: 0.0}, probe_depth=3)]


@pytest.mark.parametrize("name, n", [("ur5_thin", 400), ("panda_thin", 400), ("gadget", 400)])
def test_segments_match_python(request, native_ok, name, n):
    world = _world(request, name)
    rng = np.random.default_rng(17)
    segs = _segments(world, rng, n, (0.1, 1.5))
    for config in _configs(world):
        ref = oe.SegmentChecker(world, config.clearance, strict=config.strict, pair_clearance=config.pair_clearance,
                                break_distance=config.break_distance, probe_depth=config.probe_depth)
        eng = native.NativeEngine(world, ref.config, 0)
        assert eng.margins == ref.margins
        same = free = 0
        diffs = []
        for qa, qb in segs:
            a = ref.check(qa, qb)
            b = eng.check_segment(world.validate(qa), world.validate(qb))
            assert a.free == b.free
            free += a.free
            if _same_segment_result(a, b):
                same += 1
            else:
                diffs.append((a, b))
        assert 0.2 * n < free < 0.95 * n, free  # both verdicts well represented
        assert not diffs, diffs[:3]


def test_last_free_matches_python(request, native_ok):
    for name in ("ur5_thin", "gadget"):
        world = _world(request, name)
        rng = np.random.default_rng(19)
        ref = oe.SegmentChecker(world, 1e-3)
        eng = native.NativeEngine(world, ref.config, 0)
        seen = 0
        for qa, qb in _segments(world, rng, 80, (0.3, 1.5)):
            for tol in (1e-3, 0.05):
                a = ref.last_free(qa, qb, tol)
                b = eng.last_free(world.validate(qa), world.validate(qb), tol)
                assert a.t_free == b.t_free
                assert (a.q_free is None) == (b.q_free is None)
                if a.q_free is not None:
                    assert np.array_equal(a.q_free, b.q_free)
                assert (a.collision is None) == (b.collision is None)
                if a.collision is not None:
                    assert _same_segment_result(a.collision, b.collision)
                    seen += 1
        assert seen > 10


def test_exact_against_oracle(request, native_ok):
    counts = {"free": 0, "collision": 0}
    for name, n in (("gadget", 900), ("ur5_thin", 100), ("panda_thin", 80)):
        world = _world(request, name)
        rng = np.random.default_rng(23)
        oracle = (Oracle(world, chain_exclusions(GADGET_CHAIN)) if name == "gadget"
                  else robot_oracle(world, name.split("_")[0]))
        eng = native.NativeEngine(world, CheckerConfig(1e-3), 0)
        strict = native.NativeEngine(world, CheckerConfig(2e-3, strict=True), 0)
        for qa, qb in _segments(world, rng, n, (0.3, 2.0)):
            a, b = world.validate(qa), world.validate(qb)
            r = eng.check_segment(a, b)
            if r.free:
                counts["free"] += 1
                v = oracle.check(a, b)
                assert not v.collides, f"{name}: native said free, oracle found contact at t={v.t} pair={v.pair}"
            else:
                counts["collision"] += 1
                k = world.pairs.index(r.pair)
                # The witness pair itself is within the margin (so is world.distance(r.q)).
                assert _pair_distance(world, k, r.q) <= r.distance_bound + 1e-6
                assert np.allclose(r.q, a + r.t * (b - a))
            if strict.check_segment(a, b).free:
                assert r.free  # strict ⇒ collision-free
    assert sum(counts.values()) >= 1000
    assert counts["free"] > 200 and counts["collision"] > 150, counts


# ------------------------------------------------------------------ paths


@pytest.mark.parametrize("cache_size, probe_depth", [(0, 4), (3, 4), (256, 0), (256, 4)])
def test_paths_match_python(ur5_thin, native_ok, cache_size, probe_depth):
    """The same sequence of calls (new paths, repeated, reversed and overlapping ones, a segment
    repeated within a path) on both backends: the same verdicts and witnesses."""
    rng = np.random.default_rng(29)
    ref = oe.PathChecker(ur5_thin, 1e-3, cache_size=cache_size, probe_depth=probe_depth)
    eng = native.NativeEngine(ur5_thin, ref.config, cache_size)
    paths = _paths(ur5_thin, rng, 40, 5)
    calls = []
    for i, p in enumerate(paths):
        calls.append(p)
        calls.append(p[::-1])
        calls.append(p[1:3] + paths[i - 1][:2])
        calls.append([p[0], p[1], p[0]])
        calls.append([p[2]])
    n_free = n_col = 0
    for path in calls:
        a = ref.check(path)
        b = eng.check_path([ur5_thin.validate(q) for q in path])
        assert _same_path_result(a, b), (a, b)
        n_free += a.free
        n_col += not a.free
    assert n_free > 20 and n_col > 20


def test_path_cache_reuse(ur5_thin, native_ok):
    rng = np.random.default_rng(1)
    qs = free_configurations(ur5_thin, 40, rng)
    eng = native.NativeEngine(ur5_thin, CheckerConfig(1e-3), 64)
    cold = native.NativeEngine(ur5_thin, CheckerConfig(1e-3), 0)
    for i in range(0, 38, 2):
        a, b = qs[i], qs[i + 1]
        c = cold.check_path([a, b])
        first = eng.check_path([a, b])
        again = eng.check_path([a, b])
        reverse = eng.check_path([b, a])
        assert first.free == c.free == again.free == reverse.free
        assert first.stats.pair_queries == c.stats.pair_queries
        assert again.stats.pair_queries == 0 and again.reused == 1
        assert reverse.stats.pair_queries == 0 and reverse.reused == 1
        if not c.free:
            assert np.isclose(reverse.t, 1.0 - first.t)
    eng.clear_cache()
    assert eng.counters["cached_segments"] == 0 and eng.counters["cached_vertices"] == 0
    again = eng.check_path([qs[0], qs[1]])
    assert again.reused == 0 and again.stats.pair_queries == cold.check_path([qs[0], qs[1]]).stats.pair_queries


def test_undecided_segments_resume(ur5_thin, native_ok):
    rng = np.random.default_rng(21)
    resumed = 0
    fresh_engine = native.NativeEngine(ur5_thin, CheckerConfig(1e-3, probe_depth=0), 0)
    for path in _paths(ur5_thin, rng, 60, 4):
        eng = native.NativeEngine(ur5_thin, CheckerConfig(1e-3, probe_depth=0), 1024)
        r = eng.check_path(path)
        if r.free or None not in r.segment_status or not 0 < r.t < 1:
            continue
        i = r.segment_status.index(None)
        later = eng.check_path([path[i], path[i + 1]])
        fresh = fresh_engine.check_path([path[i], path[i + 1]])
        assert later.free == fresh.free
        assert later.reused == 1 and later.stats.pair_queries < fresh.stats.pair_queries
        resumed += 1
    assert resumed >= 3


def test_single_configuration_vertex_collision_and_bad_input(ur5_thin, native_ok):
    rng = np.random.default_rng(3)
    q = free_configurations(ur5_thin, 1, rng)[0]
    eng = native.NativeEngine(ur5_thin, CheckerConfig(), 16)
    assert eng.check_path([q]).free
    bad = None
    while bad is None:
        c = ur5_thin.random_configuration(rng)
        if not ur5_thin.is_valid(c):
            bad = c
    r = eng.check_path([q, q, bad])
    assert not r.free and r.segment == 1 and r.t > 0
    r = native.NativeEngine(ur5_thin, CheckerConfig(probe_depth=0), 16).check_path([q, q, bad])
    assert not r.free and r.segment == 1 and r.t == 1.0 and r.segment_status == (True, False)
    single = eng.check_path([bad])
    assert not single.free and single.segment is None and np.array_equal(single.q, bad)
    with pytest.raises(oe.EmptyPathError):
        eng.check_path([])
    with pytest.raises(oe.InvalidConfigurationError):
        eng.check_segment(np.zeros(5), np.zeros(6))
    with pytest.raises(oe.InvalidArgumentError):
        eng.last_free(q, q, 0.0)


def test_deterministic_and_world_changes(native_ok):
    w = gadget_world()
    rng = np.random.default_rng(31)
    segs = _segments(w, rng, 40, (0.3, 1.5))
    a = native.NativeEngine(w, CheckerConfig(), 0)
    b = native.NativeEngine(w, CheckerConfig(), 0)
    for qa, qb in segs:
        ra, rb, ra2 = a.check_segment(qa, qb), b.check_segment(qa, qb), a.check_segment(qa, qb)
        assert _same_segment_result(ra, rb) and _same_segment_result(ra, ra2) and ra.stats == rb.stats
    w.add_obstacle("late", coal.Sphere(0.01), [2.0, 2.0, 2.0])
    with pytest.raises(oe.WorldChangedError):
        a.check_segment(*segs[0])


def test_unsupported_geometry_is_refused(native_ok):
    w = gadget_world()
    pts = coal.StdVec_Vec3s()
    for p in ([0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]):
        pts.append(np.array(p, dtype=float))
    convex = coal.Convex.convexHull(pts, False, None)
    w.add_obstacle("tetra", convex, [1.5, 1.5, 1.5])
    with pytest.raises(oe.UnsupportedModelError, match="ConvexBase"):
        native.NativeEngine(w, CheckerConfig(), 0)


# ------------------------------------------------------------------ build failures
def _run_isolated(env_overrides: dict, tmp_path: Path) -> list[str]:
    code = textwrap.dedent("""
        import ompl_exact as oe
        from ompl_exact import native
        ok = native.available()
        print(ok)
        print(native.unavailable_reason())
        try:
            native.NativeEngine(oe.CollisionWorld(), None, 0)
        except native.NativeUnavailableError as exc:
            print("refused:", exc)
        """)
    env = dict(os.environ)
    env.pop("OMPL_EXACT_BACKEND", None)
    env["OMPL_EXACT_CACHE"] = str(tmp_path)
    env.update(env_overrides)
    root = Path(__file__).resolve().parents[1]
    env["PYTHONPATH"] = os.pathsep.join([str(root)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr  # nothing crashes
    return proc.stdout.splitlines()


def test_missing_compiler_degrades_gracefully(tmp_path):
    out = _run_isolated({"CXX": "/nonexistent/c++"}, tmp_path)
    assert out[0] == "False"
    assert "/nonexistent/c++" in out[1] and "not found" in out[1]
    assert out[2].startswith("refused:")


def test_failing_compiler_degrades_gracefully(tmp_path):
    out = _run_isolated({"CXX": "false"}, tmp_path)  # a "compiler" that always fails
    assert out[0] == "False"
    assert "compiling the native engine failed" in out[1]
    assert out[2].startswith("refused:")
    assert not any(tmp_path.rglob("*.so"))


def test_backend_disabled_by_environment(monkeypatch):
    monkeypatch.setenv("OMPL_EXACT_BACKEND", "python")
    assert not native.available()
    assert "OMPL_EXACT_BACKEND=python" in native.unavailable_reason()
    with pytest.raises(native.NativeUnavailableError):
        native.NativeEngine(oe.CollisionWorld(), CheckerConfig(), 0)
