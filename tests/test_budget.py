"""Bounded work (``max_pair_queries``, ``max_seconds``): the *inconclusive* verdict, its proven
prefix, resuming from the cache (compiled core; the Python spec keeps nothing between calls and
is asked again with a larger budget instead), the overshoot bound, and what the OMPL validator
and the planners do with it — on both backends, real Pinocchio / coal / OMPL objects.

Every proven-free prefix is judged by the independent oracle (tests/oracle.py), never by the
checker: a prefix must be contact-free and must end before any contact the oracle finds.
"""

from __future__ import annotations

import functools
import math

import coal
import numpy as np
import pytest
from ompl import base as ob
from ompl import util as ou

import ompl_exact as oe
import planners
from conftest import mixed_segments, robot_oracle, slider_world
from ompl_exact.errors import InvalidArgumentError
from ompl_exact.validator import array_to_state
from oracle import Oracle, assert_free, assert_path_free, assert_witness, chain_exclusions

ou.setLogLevel(ou.LOG_ERROR)

BACKENDS = ["python", "compiled"]


# ----------------------------------------------------------------------------- worlds and helpers
def wire_slider(x0: float, gap: float) -> oe.CollisionWorld:
    """A 1 cm sphere sliding along x in [-1, 1] m past a vertical 1 mm wire at x = ``x0`` whose
    surface is ``gap`` [m] from the sphere's path (negative: cut that deep). One pair, so every
    unit of work is one bisection step of it."""
    return slider_world(coal.Capsule(0.0005, 0.5), [x0, 0.01 + 0.0005 + gap, 0.0])


@pytest.fixture(scope="module")
def ur5_hard(ur5_thin):
    """Segments of the UR5 among 1 mm wires that cost both backends hundreds of pair queries
    (unbudgeted): two free ones, two colliding ones (measured, seed 5 of mixed_segments)."""
    segs = mixed_segments(ur5_thin, np.random.default_rng(5), 40, (0.3, 2.0))
    return {"free": [segs[12], segs[16]], "collision": [segs[7], segs[39]]}


@pytest.fixture(scope="module")
def ur5_oracle(ur5_thin):
    return robot_oracle(ur5_thin, "ur5")


def units_bound(checker, backend: str) -> int:
    """The largest unit of work of one call, in pair queries (CheckerConfig, "Work budget")."""
    P = len(checker.pairs)
    if backend == "python":
        return 4 * P                                   # a set-up: two vertices (a query retried once at most)
    m = 2 ** (checker.config.probe_depth - 1) if checker.config.probe_depth else 0
    return max(4 * P, 2 * P * m, 2)                    # a set-up, a probe level, a step


def assert_prefix_free(oracle: Oracle, path, r, floor: float) -> None:
    """The proven part of an inconclusive path result is contact-free by the oracle: segments
    0 .. segment−1 and [0, t_free] of segment ``segment`` (path orientation)."""
    assert r.inconclusive and r.verdict == "inconclusive" and not r and not r.free
    assert r.t is None and r.q is None and r.pair is None
    assert 0 <= r.segment < len(path) - 1 and 0.0 <= r.t_free < 1.0
    assert all(s is True for s in r.segment_status[:r.segment]) and r.segment_status[r.segment] is None
    for i in range(r.segment):
        assert_free(oracle, path[i], path[i + 1], floor, what=f"segment {i} (reported proven free)")
    if r.t_free > 0.0:
        a, b = path[r.segment], path[r.segment + 1]
        assert_free(oracle, a, a + r.t_free * (b - a), floor, what=f"[0, {r.t_free}] of segment {r.segment}")


def grown(budget: int, n: int) -> int:
    """The Python spec's query budget for the ``n``-th call (n >= 1): ⌈1.5^(n−1)⌉ times ``budget``."""
    return budget * math.ceil(1.5 ** (n - 1))


def budgeted(checker, n: int):
    """The checker to ask the ``n``-th time (n >= 1). The compiled core resumes from its cache:
    the same checker. The Python spec keeps nothing between calls: a new one with a larger query
    budget (:func:`grown`) does the same work and more."""
    if checker.backend == "compiled":
        return checker
    c = checker.config
    return oe.PathChecker(checker.world, c.clearance, strict=c.strict, pair_clearance=c.pair_clearance,
                          break_distance=c.break_distance, backend="python",
                          max_pair_queries=grown(c.max_pair_queries, n))


def resume(checker, path, limit: int = 100_000):
    """Ask ``checker`` about ``path`` until it decides (:func:`budgeted`); the inconclusive
    results and the last one."""
    seen = []
    for n in range(1, limit + 1):
        r = budgeted(checker, n).check(path)
        if not r.inconclusive:
            return seen, r
        seen.append(r)
    raise AssertionError(f"no verdict after {limit} budgeted calls")


def assert_prefixes_grow(seen) -> None:
    """Work is never lost between calls: the proven prefix (segment, t_free) never shrinks."""
    keys = [(r.segment, r.t_free) for r in seen]
    assert keys == sorted(keys), keys


# ----------------------------------------------------------------------------- arguments
@pytest.mark.parametrize("name, bad", [
    ("max_pair_queries", 0), ("max_pair_queries", -3), ("max_pair_queries", 2.5), ("max_pair_queries", True),
    ("max_pair_queries", "10"), ("max_seconds", 0.0), ("max_seconds", -1.0), ("max_seconds", math.inf),
    ("max_seconds", math.nan), ("max_seconds", True), ("max_seconds", "1")])
def test_an_invalid_budget_raises_naming_the_value(name, bad):
    world = wire_slider(0.0, 1e-4)
    makers = [oe.CheckerConfig, functools.partial(oe.SegmentChecker, world), functools.partial(oe.PathChecker, world),
              functools.partial(oe.make_setup, world)]
    for make in makers:
        with pytest.raises(InvalidArgumentError, match=name) as info:
            make(**{name: bad})
        assert repr(bad) in str(info.value)


def test_no_budget_is_the_default_and_a_huge_one_changes_nothing(ur5_thin, ur5_hard):
    cfg = oe.CheckerConfig()
    assert cfg.max_pair_queries is None and cfg.max_seconds is None
    segs = ur5_hard["free"] + ur5_hard["collision"]
    for backend in BACKENDS:
        plain = oe.SegmentChecker(ur5_thin, backend=backend)
        huge = oe.SegmentChecker(ur5_thin, backend=backend, max_pair_queries=10**12, max_seconds=1e6)
        for a, b in segs:
            r, h = plain.check(a, b), huge.check(a, b)
            assert r.verdict == h.verdict and r.t == h.t and r.pair == h.pair and r.stats == h.stats
            assert not r.inconclusive and r.t_free is None
        path = [segs[0][0], segs[0][1], segs[3][0], segs[3][1]]
        r = oe.PathChecker(ur5_thin, backend=backend).check(path)
        h = oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=10**12, max_seconds=1e6).check(path)
        assert (r.verdict, r.segment, r.t, r.pair, r.segment_status, r.stats) == \
            (h.verdict, h.segment, h.t, h.pair, h.segment_status, h.stats)
        assert not h.inconclusive and h.t_free is None


# ----------------------------------------------------------------------------- verdicts and prefixes
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_few_queries_give_inconclusive_with_a_free_prefix(backend, ur5_thin, ur5_hard, ur5_oracle):
    for kind in ("free", "collision"):
        for a, b in ur5_hard[kind]:
            sc = oe.SegmentChecker(ur5_thin, backend=backend, max_pair_queries=3)
            r = sc.check(a, b)
            assert r.verdict == "inconclusive" and r.inconclusive and not r and not r.free
            assert r.t is None and r.q is None and r.pair is None and r.distance_bound is None
            assert 0.0 <= r.t_free < 1.0
            if r.t_free > 0.0:
                assert_free(ur5_oracle, a, a + r.t_free * (b - a), what=f"[0, {r.t_free}]")
            # the checker keeps nothing between calls: asking again does the same work again
            again = sc.check(a, b)
            assert again.inconclusive and again.t_free == r.t_free and again.stats == r.stats


@pytest.mark.parametrize("backend", BACKENDS)
def test_resuming_reaches_the_unbudgeted_verdict_and_every_prefix_is_free(backend, ur5_thin, ur5_hard, ur5_oracle):
    (f0, f1), (c0, c1) = ur5_hard["free"], ur5_hard["collision"]
    paths = [
        [f0[0], f0[1]], [f0[1], f0[0]],           # one free segment, both orientations
        [c0[0], c0[1]], [c0[1], c0[0]],           # one colliding segment, both orientations
        [f1[0], f1[1], f1[0]],                    # there and back: one state, used both ways
        [f0[0], f0[1], c1[0], c1[1]],             # a free segment, a bridge, a colliding one
    ]
    for path in paths:
        truth = oe.PathChecker(ur5_thin, backend=backend, cache_size=0).check(path)
        seen, final = resume(oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=40), path)
        assert len(seen) >= 3, "the budget should have cut this path several times"
        assert final.verdict == truth.verdict, (final.verdict, truth.verdict)
        if truth.verdict == "collision":  # a real witness
            assert_witness(ur5_oracle, path[final.segment], path[final.segment + 1], final)
        assert_prefixes_grow(seen)
        assert_prefix_free(ur5_oracle, path, seen[-1], 2.5e-4)  # the largest prefix holds the others


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("probe_depth", [0, 3])
def test_the_prefix_never_passes_the_contact_in_either_orientation(backend, probe_depth):
    """A wire cut 0.05 mm deep at x = 0.3: the contact is at t ≈ 0.8 going right and t ≈ 0.2
    going left, so a prefix mapped to the wrong orientation would pass it."""
    world = wire_slider(0.3, -5e-5)
    oracle = Oracle(world)
    a, b = np.array([-0.5]), np.array([0.5])
    for path in ([a, b], [b, a]):
        contact = oracle.check(path[0], path[1], floor=1e-5)
        assert contact.collides
        pc = oe.PathChecker(world, 0.0, backend=backend, probe_depth=probe_depth, max_pair_queries=1)
        seen, final = resume(pc, path)
        assert final.verdict == "collision" and final.segment == 0
        assert_prefixes_grow(seen)
        t_max = max(r.t_free for r in seen)
        # Never past the contact, and close to it: the bisection closes in on the contact, the
        # prefix with it (a prefix taken from the wrong end would stay far short on one side).
        assert contact.t - 0.05 < t_max < contact.t, (t_max, contact.t)
        assert final.t >= t_max                               # the witness lies beyond the prefix
        assert_prefix_free(oracle, path, seen[-1], 1e-5)
        # and the whole grazing pass, 0.1 mm away: resumed to free, prefix growing
        free_world = wire_slider(0.3, 1e-4)
        seen, final = resume(oe.PathChecker(free_world, 0.0, backend=backend, probe_depth=probe_depth,
                                            max_pair_queries=1), path)
        assert final.verdict == "free" and len(seen) > 5
        assert_prefixes_grow(seen)
        assert_prefix_free(Oracle(free_world), path, seen[-1], 1e-5)


# ----------------------------------------------------------------------------- the overshoot bound
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("budget", [1, 7, 30])
def test_the_pair_query_budget_holds_within_one_unit(backend, budget, ur5_thin, ur5_hard):
    (f0, _), (c0, c1) = ur5_hard["free"], ur5_hard["collision"]
    path = [f0[0], f0[1], c1[0], c1[1]]
    pc = oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=budget)
    U = units_bound(pc, backend)
    step = 2  # a bisection step: one query, retried once when it gives no bound
    n_seg = len(path) - 1
    seen, final = resume(pc, path)
    assert seen
    for n, r in enumerate(seen, 1):
        b = budget if backend == "compiled" else grown(budget, n)  # the budget of that call (budgeted)
        q = r.stats.pair_queries
        assert b <= q <= b - 1 + U, (q, b, U)  # stopped only once spent, by one unit at most
        if r.reused == n_seg:  # every segment set up already: only bisection steps ran
            assert q <= b - 1 + step, (q, b)
    assert backend == "python" or any(r.reused == n_seg for r in seen)  # (the spec reuses nothing)
    if budget == 1:
        # A call stops after the first unit that makes a pair query; every set-up here makes
        # some (tens), so no call sets up two new segments.
        reused = [r.reused for r in seen] + [final.reused]
        assert all(0 <= y - x <= 1 for x, y in zip(reused, reused[1:])), reused
    # SegmentChecker and its batches: the budget is per segment
    segs = [f0, c0, c1]
    sc = oe.SegmentChecker(ur5_thin, backend=backend, max_pair_queries=budget)
    one_by_one = [sc.check(a, b) for a, b in segs]
    batch = sc.check_many(segs, threads=2)
    for x, y in zip(one_by_one, batch):
        assert x.verdict == y.verdict and x.t_free == y.t_free and x.stats.pair_queries == y.stats.pair_queries
        assert y.stats.pair_queries <= budget - 1 + U
    # PathChecker batches: per path (each path checked on its own engine and cache)
    paths = [[f0[0], f0[1]], [c0[0], c0[1]], [c1[0], c1[1]]]
    batch = oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=budget).check_many(paths, threads=2)
    for p, y in zip(paths, batch):
        x = oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=budget).check(p)
        assert (x.verdict, x.segment, x.t_free, x.stats.pair_queries) == (y.verdict, y.segment, y.t_free,
                                                                           y.stats.pair_queries)
        assert y.stats.pair_queries <= budget - 1 + U


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_nanosecond_is_inconclusive_and_each_call_still_gets_further(backend, ur5_thin, ur5_hard):
    a, b = ur5_hard["collision"][0]
    r = oe.SegmentChecker(ur5_thin, backend=backend, max_seconds=1e-9).check(a, b)
    assert r.verdict == "inconclusive" and 0.0 <= r.t_free < 1.0
    r = oe.PathChecker(ur5_thin, backend=backend, max_seconds=1e-9).check([a, b])
    assert r.verdict == "inconclusive" and r.segment == 0
    # The first unit of a call always runs: calls of one unit each still reach the verdict.
    world = wire_slider(0.3, 1e-4)
    path = [np.array([-0.5]), np.array([0.5])]
    pc = oe.PathChecker(world, 0.0, backend=backend, max_seconds=1e-9)
    if backend == "python":  # the spec keeps nothing: each call runs the same first unit again
        r = pc.check(path)
        assert r.verdict == "inconclusive" and (pc.check(path).segment, pc.check(path).t_free) == (r.segment, r.t_free)
        return
    seen, final = resume(pc, path)
    assert final.verdict == "free" and len(seen) > 5
    assert_prefixes_grow(seen)


# ----------------------------------------------------------------------------- OMPL validator
@pytest.mark.parametrize("backend", BACKENDS)
def test_the_validator_rejects_an_inconclusive_motion_and_counts_it(backend, ur5_thin, ur5_hard):
    ss = oe.make_setup(ur5_thin)
    si = ss.getSpaceInformation()
    checker = oe.PathChecker(ur5_thin, backend=backend, max_pair_queries=40)
    mv = oe.ExactMotionValidator(si, checker)
    a, b = ur5_hard["free"][1]
    s1, s2 = array_to_state(si, a), array_to_state(si, b)
    answers = []
    while not answers or not answers[-1]:
        answers.append(mv.checkMotion(s1, s2))
        assert len(answers) < 1000
        if backend == "python" and len(answers) == 5:  # the spec keeps nothing: never further
            break
    assert not any(answers[:-1]) and len(answers) > 2
    assert answers[-1] is (backend == "compiled")
    assert mv.valid_count == int(answers[-1]) and mv.inconclusive_count == len(answers) - mv.valid_count
    assert mv.invalid_count == mv.inconclusive_count and mv.error_count == 0
    # make_setup's validator carries the budget too
    ss = oe.make_setup(ur5_thin, max_pair_queries=3)
    mv = ss.getSpaceInformation().getMotionValidator()
    assert isinstance(mv, oe.ExactMotionValidator) and mv.checker.config.max_pair_queries == 3
    assert mv.checkMotion(s1, s2) is False and mv.inconclusive_count == 1 and mv.last_result.inconclusive


# ----------------------------------------------------------------------------- planners
class CountingChecker(oe.PathChecker):
    """A real exact checker that also counts the verdicts of its path tests (two or more vertices)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.verdicts = {"free": 0, "collision": 0, "inconclusive": 0}

    def check(self, path):
        r = super().check(path)
        if len(path) > 1:
            self.verdicts[r.verdict] += 1
        return r


def fence_world() -> oe.CollisionWorld:
    """UR5 with a 2 mm plate in front of it and three 1 mm wires above the plate (as test_planners)."""
    import pinocchio as pin

    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("plate", coal.Box(0.6, 0.002, 0.8), [0.6, 0.0, 0.1])
    R = pin.utils.rotate("y", math.pi / 2)
    for k, z in enumerate((0.6, 0.7, 0.8)):
        w.add_obstacle(f"wire{k}", coal.Cylinder(0.0005, 0.6), (R, np.array([0.6, 0.0, z])))
    return w


FENCE_START = np.array([0.9, -1.0, 1.2, -0.2, 1.2, 0.0])
FENCE_GOAL = np.array([-0.9, -1.0, 1.2, -0.2, 1.2, 0.0])


def solve_fence(world, checker, seed: int, time_limit: float):
    ss = oe.make_setup(world)
    si = ss.getSpaceInformation()
    ss.setStartAndGoalStates(array_to_state(si, FENCE_START), array_to_state(si, FENCE_GOAL))
    planner = planners.ASBL(si, checker=checker, config=planners.ASBLConfig(seed=seed))
    ss.setPlanner(planner)
    status = ss.solve(time_limit).getStatus()
    path = None
    if ss.haveExactSolutionPath():
        p = ss.getSolutionPath()
        path = [np.array(p.getState(i)[0:world.nq], dtype=float) for i in range(p.getStateCount())]
    return status, path, planner


@pytest.mark.slow
def test_asbl_with_a_budget_never_cuts_on_inconclusive_and_returns_only_certified_paths():
    world = fence_world()
    oracle = robot_oracle(world, "ur5")
    # A tiny budget: every bridge test is cut short. Nothing may be removed for it: every edge
    # cut, bridge refused or milestone dropped is a collision verdict of the checker.
    tiny = CountingChecker(world, max_pair_queries=5)
    status, path, planner = solve_fence(world, tiny, seed=0, time_limit=3.0)
    assert status != ob.PlannerStatus.CRASH, planner.last_error
    st = planner.last_stats
    # (a path found is re-checked once more, through the same checker: one more verdict)
    assert st.inconclusive > 0 and st.inconclusive <= tiny.verdicts["inconclusive"] <= st.inconclusive + 1
    assert st.edge_collisions + st.bridge_collisions + st.vertex_rejections == tiny.verdicts["collision"]
    assert planner.check_trees() == []
    # ... and every milestone added is still in a tree unless counted as deleted, with no root
    # but the start and the goal (an edge cut for nothing would leave a subtree or a root behind)
    trees = planner.trees()
    added = 1 + st.goal_samples + st.samples - st.samples_rejected
    assert st.milestones_start + st.milestones_goal == added - st.nodes_deleted
    assert len(trees["start"]["roots"]) == 1 and len(trees["goal"]["roots"]) == st.goal_samples == 1
    if path is not None:
        assert planners.audit(world, path).valid
    # A workable budget: paths are found, every one certified by an unbudgeted audit and free by
    # the oracle. (How many seeds solve within the time limit depends on the machine's load; the
    # fallback to a fresh audit is tested deterministically below.)
    solved = 0
    for seed in range(5):
        status, path, planner = solve_fence(world, oe.PathChecker(world, max_pair_queries=60), seed, 10.0)
        assert status != ob.PlannerStatus.CRASH, planner.last_error
        assert planner.check_trees() == []
        if path is None:
            continue
        solved += 1
        assert planner.last_audit.valid and planners.audit(world, path).valid
        assert_path_free(oracle, path, what=f"seed {seed}: the planned path")
    assert solved >= 1


def test_a_recheck_cut_short_by_the_budget_is_decided_by_a_fresh_audit():
    """What A-SBL does with its returned path when its own checker's budget cannot re-prove it
    (the proofs left the cache): a fresh, unbudgeted checker decides — not a reported bug."""
    world = wire_slider(0.3, 1e-4)
    path = [np.array([-0.5]), np.array([0.5]), np.array([-0.2])]
    checker = oe.PathChecker(world, 0.0, cache_size=0, max_pair_queries=1)
    assert planners.recheck(checker, path).inconclusive
    verdict = planners.recheck(checker, path, fallback=True)
    assert verdict.valid and verdict.fresh and not verdict.inconclusive


def test_recheck_with_a_budget_is_undecided_not_valid():
    world = wire_slider(0.3, 1e-4)
    path = [np.array([-0.5]), np.array([0.5]), np.array([-0.2])]
    checker = oe.PathChecker(world, 0.0, cache_size=0, max_pair_queries=1)
    verdict = planners.recheck(checker, path)
    assert not verdict.valid and verdict.inconclusive and verdict.contact is None and verdict.segment == 0
    assert "UNDECIDED" in verdict.summary() and verdict.as_dict()["inconclusive"] is True
    fresh = planners.audit(world, path, clearance=0.0)          # the audit has no budget
    assert fresh.valid and not fresh.inconclusive


def ring_world() -> oe.CollisionWorld:
    """Planar 3-link chain (0.3 m links) next to a 2 mm wire (cheap, many near misses)."""
    model, geom = oe.linkage(3, length=0.3, radius=0.01, axes="z")
    w = oe.CollisionWorld.from_model(model, geom)
    w.add_obstacle("wire", coal.Capsule(0.001, 0.4), [0.45, 0.2, 0.0])
    return w


def test_random_walk_and_smoother_take_no_unproven_step():
    world = ring_world()
    judge = Oracle(world, chain_exclusions(["link1", "link2", "link3"]))
    checker = oe.PathChecker(world, max_pair_queries=2)
    walk = planners.random_walk(world, np.zeros(3), lambda q: False, checker, rng=1, max_steps=400, step=0.6)
    assert walk.inconclusive_segments > 0 and walk.colliding_segments > 0
    assert walk.segments == walk.free_segments + walk.colliding_segments + walk.inconclusive_segments == 400
    assert len(walk.path) == walk.free_segments + 1
    assert planners.audit(world, walk.path).valid                # unbudgeted: every step proven
    smoothed = planners.smooth(walk.path, oe.PathChecker(world, max_pair_queries=2), steps=150, rng=0)
    assert smoothed.inconclusive > 0 and smoothed.length_after <= smoothed.length_before
    assert planners.audit(world, smoothed.path).valid
    assert_path_free(judge, smoothed.path, what="the smoothed walk")
