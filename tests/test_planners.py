"""Tests of the planners package: A-SBL and its SBL baseline as OMPL planners, the audit, the
smoother and the random walk — on real OMPL / Pinocchio / coal objects (UR5 among a 2 mm plate and
1 mm wires, a UR5 behind a thin wall with a window, small linkages), no mocks.

Every path A-SBL returns is judged twice: by :func:`planners.audit` (fresh exact checker) and by
:class:`DenseOracle` (the shared tests/oracle.py), which shares nothing with the checker but the
world's geometry (its own crude motion bound and coal's exact distance query).
"""

from __future__ import annotations

import dataclasses
import json
import math

import coal
import numpy as np
import pinocchio as pin
import pytest
from ompl import base as ob
from ompl import util as ou

import ompl_exact as oe
import planners
from conftest import robot_oracle
from ompl_exact.discrete import DiscretePathChecker
from ompl_exact.errors import EmptyPathError, InvalidArgumentError, InvalidConfigurationError
from ompl_exact.validator import array_to_state
from oracle import assert_free, assert_path_free

ou.setLogLevel(ou.LOG_ERROR)


# ----------------------------------------------------------------------------- worlds
def fence_world() -> oe.CollisionWorld:
    """UR5 with a 2 mm plate in front of it and three 1 mm wires above the plate."""
    w = oe.CollisionWorld.from_robot("ur5")
    w.add_obstacle("plate", coal.Box(0.6, 0.002, 0.8), [0.6, 0.0, 0.1])
    R = pin.utils.rotate("y", math.pi / 2)
    for k, z in enumerate((0.6, 0.7, 0.8)):
        w.add_obstacle(f"wire{k}", coal.Cylinder(0.0005, 0.6), (R, np.array([0.6, 0.0, z])))
    return w


# The arm reaches forward on either side of the plate; the straight line sweeps it through the plate.
FENCE_START = np.array([0.9, -1.0, 1.2, -0.2, 1.2, 0.0])
FENCE_GOAL = np.array([-0.9, -1.0, 1.2, -0.2, 1.2, 0.0])
FENCE_THINNEST = 0.001          # wire diameter [m]


def window_world(t: float = 0.002, x: float = 0.45, hole: float = 0.3, zc: float = 0.4) -> oe.CollisionWorld:
    """UR5 facing a 2 mm wall with a 30 cm square window; the start has the hand through it."""
    w = oe.CollisionWorld.from_robot("ur5")
    Y, Z0, Z1, h = 1.0, -0.4, 1.2, hole / 2
    w.add_obstacle("wall_left", coal.Box(t, Y - h, Z1 - Z0), [x, (Y + h) / 2, (Z0 + Z1) / 2])
    w.add_obstacle("wall_right", coal.Box(t, Y - h, Z1 - Z0), [x, -(Y + h) / 2, (Z0 + Z1) / 2])
    w.add_obstacle("wall_top", coal.Box(t, hole, Z1 - (zc + h)), [x, 0.0, (Z1 + zc + h) / 2])
    w.add_obstacle("wall_bottom", coal.Box(t, hole, (zc - h) - Z0), [x, 0.0, (Z0 + zc - h) / 2])
    return w


WINDOW_START = np.array([-0.172, -0.913, 0.959, -5.915, -5.278, -2.708])
WINDOW_GOAL = np.array([3.0, -1.0, 1.2, -0.2, 1.2, 0.0])


def torus_mesh(major: float, minor: float, n_major: int = 48, n_minor: int = 12):
    u = 2 * math.pi * np.arange(n_major) / n_major
    v = 2 * math.pi * np.arange(n_minor) / n_minor
    U, Vv = np.meshgrid(u, v, indexing="ij")
    V = np.stack([(major + minor * np.cos(Vv)) * np.cos(U), (major + minor * np.cos(Vv)) * np.sin(U),
                  minor * np.sin(Vv)], axis=-1).reshape(-1, 3)
    F = []
    for i in range(n_major):
        for j in range(n_minor):
            a, b = i * n_minor + j, ((i + 1) % n_major) * n_minor + j
            c, d = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor, i * n_minor + (j + 1) % n_minor
            F += [[a, b, c], [a, c, d]]
    return V, np.array(F)


RING_X = 0.45


def ring_world() -> oe.CollisionWorld:
    """Planar 3-link chain (0.3 m links) threaded through a thin ring (4 mm tube) around link 2."""
    model, geom = oe.linkage(3, length=0.3, radius=0.01, axes="z")
    w = oe.CollisionWorld.from_model(model, geom)
    V, F = torus_mesh(0.08, 0.002)
    w.add_obstacle("ring", oe.mesh(V, F), (pin.utils.rotate("y", math.pi / 2), np.array([RING_X, 0.0, 0.0])))
    return w


def ring_in_goal(world):
    """True once every point of the chain is on the base side of the ring (it has left the ring)."""
    data = world.model.createData()

    def in_goal(q) -> bool:
        pin.forwardKinematics(world.model, data, np.asarray(q, float))
        xs = [data.oMi[j].translation[0] for j in range(1, world.model.njoints)]
        xs.append(data.oMi[world.model.njoints - 1].act(np.array([0.3, 0.0, 0.0]))[0])
        return max(xs) < RING_X - 0.05

    return in_goal


def blocked_world() -> oe.CollisionWorld:
    """2-link planar chain whose first link cannot rotate past two thin walls: the goal side is
    unreachable (joint limits ±π, no wrap-around)."""
    model, geom = oe.linkage(2, length=0.3, radius=0.01, axes="z")
    w = oe.CollisionWorld.from_model(model, geom)
    for k, ang in enumerate((math.pi / 4, -3 * math.pi / 4)):
        R = pin.utils.rotate("z", ang)
        w.add_obstacle(f"wall{k}", coal.Box(0.2, 0.002, 0.2), (R, R @ np.array([0.15, 0.0, 0.0])))
    return w


BLOCKED_START = np.array([0.0, 0.0])
BLOCKED_GOAL = np.array([math.pi / 2, 0.0])


def make_ss(world, start, goal, validator="exact"):
    ss = oe.make_setup(world, validator)
    si = ss.getSpaceInformation()
    ss.setStartAndGoalStates(array_to_state(si, start), array_to_state(si, goal))
    return ss


def path_of(ss, n: int) -> list[np.ndarray]:
    p = ss.getSolutionPath()
    return [np.array(p.getState(i)[0:n], dtype=float) for i in range(p.getStateCount())]


# ----------------------------------------------------------------------------- oracle
class DenseOracle:
    """The shared independent oracle (tests/oracle.py) with dense sampling near contact spaced by
    a quarter of the thinnest obstacle."""

    def __init__(self, world, thinnest: float):
        self.oracle = robot_oracle(world, "ur5")
        self.floor = thinnest / 4

    def path_collides(self, path) -> bool:
        return any(self.oracle.check(a, b, floor=self.floor).collides for a, b in zip(path[:-1], path[1:]))

    def assert_path_free(self, path, what: str = "path") -> None:
        assert_path_free(self.oracle, path, self.floor, what=what)


@pytest.fixture(scope="module")
def fence():
    return fence_world()


@pytest.fixture(scope="module")
def fence_oracle(fence):
    return DenseOracle(fence, FENCE_THINNEST)


# ----------------------------------------------------------------------------- A-SBL / SBL
def solve(world, start, goal, kind="asbl", seed=0, time_limit=10.0, resolution=0.01, **cfg):
    ss = make_ss(world, start, goal)
    si = ss.getSpaceInformation()
    config = planners.ASBLConfig(seed=seed, **cfg)
    if kind == "asbl":
        planner = planners.ASBL(si, config=config)
    else:
        planner = planners.SBL(si, resolution, config=config, world=world)
    ss.setPlanner(planner)
    status = ss.solve(time_limit)
    path = path_of(ss, world.nq) if ss.haveExactSolutionPath() else None
    return status.getStatus(), path, planner


@pytest.mark.slow
def test_asbl_solves_thin_fence_on_9_of_10_seeds_and_every_path_is_certified(fence, fence_oracle):
    solved = 0
    for seed in range(10):
        status, path, planner = solve(fence, FENCE_START, FENCE_GOAL, seed=seed, time_limit=10.0)
        if status != ob.PlannerStatus.EXACT_SOLUTION:
            continue
        solved += 1
        assert np.allclose(path[0], FENCE_START) and np.allclose(path[-1], FENCE_GOAL)
        assert planner.last_audit is not None and planner.last_audit.valid
        assert planners.audit(fence, path).valid
        fence_oracle.assert_path_free(path, what=f"seed {seed}")
    assert solved >= 9


@pytest.mark.slow
def test_reuse_audit_answers_from_the_planners_proofs_and_still_checks_the_rest(fence, fence_oracle):
    """A-SBL's default audit (``recheck`` through its own checker) gives the fresh audit's verdict
    on the same path; the segments proven while planning cost no pair query; a segment the
    checker never proved is checked now (so a planner bookkeeping bug cannot slip through); and
    ``audit="fresh"`` finds the same path (the audit does not steer the search)."""
    for seed in range(3):
        status, path, planner = solve(fence, FENCE_START, FENCE_GOAL, seed=seed)
        assert status == ob.PlannerStatus.EXACT_SOLUTION
        reuse = planner.last_audit
        assert reuse.valid and reuse.stats.pair_queries == 0 and reuse.n_segments == len(path) - 1
        assert planners.audit(fence, path).valid
        fence_oracle.assert_path_free(path)
        status2, path2, fresh_planner = solve(fence, FENCE_START, FENCE_GOAL, seed=seed, audit="fresh")
        assert status2 == status and len(path2) == len(path) and np.allclose(path2, path)
        assert fresh_planner.last_audit.valid and fresh_planner.last_audit.stats.pair_queries > 0
        # splice in the straight start -> goal segment, which crosses the fence, into a path a
        # checker proved: the segments it never proved are checked now
        forged = [path[0], FENCE_GOAL, *path[1:]]
        proved = oe.PathChecker(fence)
        assert proved.check(path).free
        assert not planners.audit(fence, forged).valid
        for checker in (planner.checker, proved):
            bad = planners.recheck(checker, forged)
            assert not bad.valid and bad.contact is True
            assert not planners.audit(fence, forged[bad.segment:bad.segment + 2]).valid
            if checker is proved:               # never saw the forged segments: it checked them now
                assert bad.stats.pair_queries > 0
    with pytest.raises(InvalidArgumentError, match="audit"):
        planners.ASBLConfig(audit="none")
    with pytest.raises(InvalidArgumentError, match="exact"):
        planners.recheck(DiscretePathChecker(fence, 0.05), path)
    with pytest.raises(EmptyPathError):
        planners.recheck(planner.checker, [])


def test_sbl_with_coarse_resolution_returns_paths_the_exact_checker_rejects(fence, fence_oracle):
    rejected = []
    for seed in range(6):
        status, path, planner = solve(fence, FENCE_START, FENCE_GOAL, "sbl", seed=seed, resolution=0.05)
        assert status == ob.PlannerStatus.EXACT_SOLUTION        # the baseline returns its path anyway
        assert planner.last_audit is not None
        if not planner.last_audit.valid:
            rejected.append(path)
            assert planner.last_audit.contact is not None
    assert rejected, "expected SBL at a coarse resolution to return an uncertified path"
    # The oracle agrees that at least one of them really collides (not only closer than δ).
    assert any(fence_oracle.path_collides(p) for p in rejected[:2])


def test_asbl_and_sbl_differ_only_in_the_checker(fence):
    ss = make_ss(fence, FENCE_START, FENCE_GOAL)
    si = ss.getSpaceInformation()
    a = planners.ASBL(si, config=planners.ASBLConfig(seed=1))
    s = planners.SBL(si, 0.02, config=planners.ASBLConfig(seed=1), world=fence)
    a.setup()
    s.setup()
    assert a.resolved == s.resolved
    assert type(a).__mro__[1] is type(s).__mro__[1] is planners.SBLCore
    assert isinstance(a.checker, oe.PathChecker) and isinstance(s.checker, DiscretePathChecker)
    assert s.checker.epsilon == pytest.approx(0.02 * si.getMaximumExtent())
    # Same static test for milestones (δ = the config's clearance), and the discrete checker
    # demands δ at its samples as OMPL's DiscreteMotionValidator does with make_setup's checker.
    assert s.checker.clearance == a.checker.config.clearance == planners.ASBLConfig().clearance
    assert s._milestone_check.margin == a._milestone_check.margin == planners.ASBLConfig().clearance


def test_window_world_tree_bookkeeping_transfers_and_safe_edges():
    world = window_world()
    fresh = oe.PathChecker(world, cache_size=0)
    transfers = 0
    for seed in range(2):
        status, path, planner = solve(world, WINDOW_START, WINDOW_GOAL, seed=seed, time_limit=20.0)
        assert status == ob.PlannerStatus.EXACT_SOLUTION
        assert planner.check_trees() == []
        transfers += planner.last_stats.transfers
        edges = planner.safe_edges()
        assert edges
        for a, b in edges[:: max(1, len(edges) // 15)]:
            assert fresh.check([a, b]).free          # a safe flag is a proof
        assert planner.last_audit.valid
    assert transfers > 0


def test_same_seed_gives_same_path(fence):
    _, p1, _ = solve(fence, FENCE_START, FENCE_GOAL, seed=7)
    _, p2, _ = solve(fence, FENCE_START, FENCE_GOAL, seed=7)
    assert len(p1) == len(p2) and all(np.array_equal(a, b) for a, b in zip(p1, p2))


def test_seed_from_ompl_rng_is_used_when_config_has_none(fence):
    ss = make_ss(fence, FENCE_START, FENCE_GOAL)
    p = planners.ASBL(ss.getSpaceInformation())
    assert isinstance(p.seed, int) and p.config.seed is None


# ----------------------------------------------------------------------------- termination
@pytest.mark.parametrize("kind", ["asbl", "sbl"])
def test_solve_stops_when_the_termination_condition_says_so(kind):
    """No wall clock: a condition that turns true after N evaluations; the planner must have
    iterated, returned TIMEOUT, and asked the condition at most a few more times after that."""
    world = blocked_world()
    ss = make_ss(world, BLOCKED_START, BLOCKED_GOAL)
    si = ss.getSpaceInformation()
    config = planners.ASBLConfig(seed=0)
    planner = planners.ASBL(si, config=config) if kind == "asbl" else planners.SBL(si, 0.01, config=config,
                                                                                   world=world)
    ss.setPlanner(planner)
    ss.setup()
    asked = [0]

    def stop_after_300():
        asked[0] += 1
        return asked[0] > 300

    status = planner.solve(ob.PlannerTerminationCondition(stop_after_300))
    assert status.getStatus() == ob.PlannerStatus.TIMEOUT
    assert planner.last_stats.iterations > 100
    assert 301 <= asked[0] <= 304, asked[0]
    assert planner.solve(0.2).getStatus() == ob.PlannerStatus.TIMEOUT  # seconds work too


# ----------------------------------------------------------------------------- OMPL integration
def _benchmark_runs(text: str) -> dict[str, list[dict]]:
    """Runs per planner from an OMPL benchmark log: {planner: [{property: value}, ...]}."""
    lines = text.splitlines()
    out, i = {}, 0
    while i < len(lines):
        if lines[i].startswith("geometric_"):
            name = lines[i][len("geometric_"):]
            i += 1
            n_common = int(lines[i].split()[0])
            i += 1 + n_common
            n_props = int(lines[i].split()[0])
            props = [lines[i + 1 + k].strip() for k in range(n_props)]
            i += 1 + n_props
            n_runs = int(lines[i].split()[0])
            out[name] = [dict(zip(props, lines[i + 1 + r].rstrip("; ").split("; "))) for r in range(n_runs)]
            i += 1 + n_runs
        else:
            i += 1
    return out


def test_works_in_simple_setup_and_benchmark(tmp_path, fence):
    from ompl import tools as ot
    ss = make_ss(fence, FENCE_START, FENCE_GOAL)
    si = ss.getSpaceInformation()
    bench = ot.Benchmark(ss, "tiny")
    bench.addPlanner(planners.ASBL(si, config=planners.ASBLConfig(seed=3)))
    bench.addPlanner(planners.SBL(si, 0.02, config=planners.ASBLConfig(seed=3), world=fence, name="SBL_0.02"))
    req = ot.Benchmark.Request(5.0, 1000.0, 2) if hasattr(ot.Benchmark, "Request") else ot.Request(5.0, 1000.0, 2)
    req.displayProgress = False
    req.saveConsoleOutput = False          # would write ompl_<host>_<date>.console into the cwd
    req.simplify = False
    bench.benchmark(req)
    log = tmp_path / "bench.log"
    bench.saveResultsToFile(str(log))
    runs = _benchmark_runs(log.read_text())
    assert set(runs) == {"ASBL", "SBL_0.02"}
    for _name, rs in runs.items():
        assert len(rs) == 2
        for r in rs:
            assert r["status ENUM"] == "6" and r["solved BOOLEAN"] == "1"     # 6 = Exact solution
            assert float(r["time REAL"]) < 5.0 * 1.1
    # the benchmark checks the paths with the SpaceInformation's exact validator too
    assert all(r["correct solution BOOLEAN"] == "1" for r in runs["ASBL"])


def test_exception_inside_solve_returns_crash(fence):
    ss = make_ss(fence, FENCE_START, FENCE_GOAL)
    planner = planners.ASBL(ss.getSpaceInformation(), config=planners.ASBLConfig(seed=0))

    def progress(stats):
        raise RuntimeError("progress callback exploded")

    planner.progress, planner.progress_interval = progress, 0.0
    ss.setPlanner(planner)
    status = ss.solve(5.0)
    assert status.getStatus() == ob.PlannerStatus.CRASH
    assert "progress callback exploded" in planner.last_error
    assert not ss.haveSolutionPath()


def test_failing_audit_of_an_exact_planner_is_a_crash_not_a_solution(fence):
    # SBLCore flagged exact but given a discrete checker: the audit catches the uncertified path.
    for seed in range(6):
        ss = make_ss(fence, FENCE_START, FENCE_GOAL)
        si = ss.getSpaceInformation()
        planner = planners.SBLCore(si, DiscretePathChecker(fence, 0.05), planners.ASBLConfig(seed=seed),
                                   "not-really-exact", exact=True)
        ss.setPlanner(planner)
        status = ss.solve(5.0).getStatus()
        if planner.last_audit is not None and not planner.last_audit.valid:
            assert status == ob.PlannerStatus.CRASH
            assert "AUDIT FAILED" in planner.last_error
            assert not ss.haveSolutionPath()
            return
        assert status == ob.PlannerStatus.EXACT_SOLUTION
    pytest.fail("no uncertified path produced")


def test_goal_region_without_sampling_grows_start_tree_only(fence):
    target = FENCE_GOAL[0]

    class PanGoal(ob.GoalRegion):
        def __init__(self, si):
            super().__init__(si)
            self.setThreshold(1e-9)   # threshold 0 is never satisfied through the 2.0.1 bindings

        def distanceGoal(self, s):  # noqa: N802
            return max(0.0, abs(s[0] - target) - 0.3)

    ss = oe.make_setup(fence)
    si = ss.getSpaceInformation()
    ss.setStartState(array_to_state(si, FENCE_START))
    goal = PanGoal(si)
    ss.setGoal(goal)
    planner = planners.ASBL(si, config=planners.ASBLConfig(seed=0))
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    path = path_of(ss, 6)
    assert abs(path[-1][0] - target) <= 0.3 + 1e-12
    assert planner.last_stats.milestones_goal == 0
    assert planner.last_audit.valid and planners.audit(fence, path).valid


def test_sampleable_goal_region_feeds_the_goal_tree(fence):
    class BoxGoal(ob.GoalSampleableRegion):
        def __init__(self, si):
            super().__init__(si)
            self.setThreshold(1e-9)   # threshold 0 is never satisfied through the 2.0.1 bindings
            self.rng = np.random.default_rng(5)

        def distanceGoal(self, s):  # noqa: N802
            return float(np.max(np.maximum(np.abs(np.array(s[0:6]) - FENCE_GOAL) - 0.1, 0.0)))

        def sampleGoal(self, s):  # noqa: N802
            q = FENCE_GOAL + self.rng.uniform(-0.1, 0.1, size=6)
            for i in range(6):
                s[i] = float(q[i])

        def maxSampleCount(self):  # noqa: N802
            return 100

    ss = oe.make_setup(fence)
    si = ss.getSpaceInformation()
    ss.setStartState(array_to_state(si, FENCE_START))
    ss.setGoal(BoxGoal(si))
    planner = planners.ASBL(si, config=planners.ASBLConfig(seed=0))
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    path = path_of(ss, 6)
    assert np.all(np.abs(path[-1] - FENCE_GOAL) <= 0.1 + 1e-12)
    assert planner.last_stats.goal_samples >= 1
    assert planner.last_audit.valid


def test_invalid_start_and_goal(fence):
    inside = FENCE_START + 0.5 * (FENCE_GOAL - FENCE_START)     # arm inside the plate
    assert not fence.is_valid(inside)
    for start, goal, expected in [(inside, FENCE_GOAL, ob.PlannerStatus.INVALID_START),
                                  (FENCE_START, inside, ob.PlannerStatus.INVALID_GOAL)]:
        status, path, planner = solve(fence, start, goal, seed=0, time_limit=2.0)
        assert status == expected and path is None
        name = "INVALID_START" if expected == ob.PlannerStatus.INVALID_START else "INVALID_GOAL"
        assert planner.last_error.startswith(name)


def test_start_within_clearance_is_invalid_for_asbl():
    def plate_at(z):
        w = oe.CollisionWorld.from_robot("ur5")
        w.add_obstacle("floor", coal.Box(3.0, 3.0, 0.002), [0.0, 0.0, z])
        return w

    probe = plate_at(-1.0)
    floor_pairs = [k for k, p in enumerate(probe.pairs) if "floor" in p]
    gap = min(probe.pair_distances(FENCE_START)[floor_pairs])
    world = plate_at(-1.0 + gap - 0.0005)          # floor 0.5 mm below the lowest link
    assert world.is_valid(FENCE_START)               # statically free ...
    assert 0.0 < world.distance(FENCE_START).distance < 0.001   # ... but within δ = 1 mm
    status, path, planner = solve(world, FENCE_START, FENCE_GOAL, seed=0, time_limit=2.0)
    assert status == ob.PlannerStatus.INVALID_START
    assert "clearance" in planner.last_error


def test_planner_data_export_and_clear(fence):
    ss = make_ss(fence, FENCE_START, FENCE_GOAL)
    planner = planners.ASBL(ss.getSpaceInformation(), config=planners.ASBLConfig(seed=2))
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    n = planner.last_stats.milestones_start + planner.last_stats.milestones_goal
    data = planner.export_planner_data()
    assert data.numVertices() == n
    assert data.numStartVertices() == 1 and data.numGoalVertices() == 1
    trees = planner.trees()
    json.dumps(trees)
    assert len(trees["start"]["vertices"]) + len(trees["goal"]["vertices"]) == n
    first = planner.last_path
    planner.clear()
    assert planner.trees()["start"]["vertices"] == []
    assert planner.last_path is None and planner.last_audit is None and planner.last_stats.bridges == 0
    ss.getProblemDefinition().clearSolutionPaths()
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    # The RNG continues after clear() (Benchmark runs must differ): a different path.
    assert len(first) != len(planner.last_path) or not all(
        np.array_equal(a, b) for a, b in zip(first, planner.last_path))


def test_config_validation():
    with pytest.raises(InvalidArgumentError, match="radius_fraction"):
        planners.ASBLConfig(radius_fraction=0.0)
    with pytest.raises(InvalidArgumentError, match="tries"):
        planners.ASBLConfig(tries=0)
    with pytest.raises(InvalidArgumentError, match="projection"):
        planners.ASBLConfig(projection="pca")
    with pytest.raises(InvalidArgumentError, match="clearance"):
        planners.ASBLConfig(clearance=-1e-3)
    with pytest.raises(InvalidArgumentError, match="radius"):
        planners.ASBLConfig(radius=math.inf)
    with pytest.raises(InvalidArgumentError, match="seed"):
        planners.ASBLConfig(seed=-1)
    cfg = planners.ASBLConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.tries = 3                                    # frozen
    r = cfg.resolve(6, 28.8)
    assert r.radius == pytest.approx(cfg.radius_fraction * 28.8) and r.projection_dims == 2
    assert planners.ASBLConfig(projection_dims=3).resolve(6, 1.0).projection_dims == 3
    with pytest.raises(InvalidArgumentError, match="exceeds"):
        planners.ASBLConfig(projection_dims=8).resolve(6, 1.0)
    assert cfg.replace(tries=9).tries == 9


def test_bad_constructor_arguments(fence):
    ss = oe.make_setup(fence, "discrete")
    si = ss.getSpaceInformation()
    with pytest.raises(InvalidArgumentError, match="collision world"):
        planners.ASBL(si)                                # no world reachable
    with pytest.raises(InvalidArgumentError, match="PathChecker"):
        planners.ASBL(si, checker=DiscretePathChecker(fence, 0.01))
    with pytest.raises(InvalidArgumentError, match="resolution"):
        planners.SBL(si, 0.0, world=fence)
    with pytest.raises(InvalidArgumentError, match="ASBLConfig"):
        planners.ASBL(si, world=fence, config={"tries": 3})
    other = oe.CollisionWorld.from_robot("panda")
    with pytest.raises(InvalidArgumentError, match="dimension"):
        planners.ASBL(si, world=other)


def test_random_projection_planner_solves(fence):
    status, path, planner = solve(fence, FENCE_START, FENCE_GOAL, seed=4, projection="random", projection_dims=3)
    assert status == ob.PlannerStatus.EXACT_SOLUTION and planner.last_audit.valid


# ----------------------------------------------------------------------------- smoothing
@pytest.fixture(scope="module")
def window_path():
    world = window_world()
    status, path, planner = solve(world, WINDOW_START, WINDOW_GOAL, seed=1, time_limit=20.0)
    assert status == ob.PlannerStatus.EXACT_SOLUTION
    return world, path


def test_smoother_never_longer_never_invalid(window_path):
    world, path = window_path
    checker = oe.PathChecker(world)
    before = planners.path_length(path)
    current = path
    for seed in range(3):
        r = planners.smooth(current, checker, steps=60, rng=seed)
        assert r.length_before == pytest.approx(planners.path_length(current))
        assert r.length_after <= r.length_before + 1e-12
        assert planners.path_length(r.path) == pytest.approx(r.length_after)
        assert np.array_equal(r.path[0], path[0]) and np.array_equal(r.path[-1], path[-1])
        assert planners.audit(world, r.path).valid
        assert r.steps <= 60 and r.shortcuts + r.rejected <= r.steps
        current = r.path
    assert planners.path_length(current) < 0.9 * before


def test_vertex_shortcuts_keep_the_paths_vertices_and_cut_no_pieces(window_path):
    world, path = window_path
    keys = {np.asarray(q, dtype=float).tobytes() for q in path}
    only = planners.smooth(path, oe.PathChecker(world), steps=80, rng=0, vertex_shortcuts=1.0)
    assert only.shortcuts > 0 and only.pieces_checked == 0 and not only.replayed
    # Every vertex of the result is one of the input's, in the input's order.
    index = [next(k for k, q in enumerate(path) if np.array_equal(q, v)) for v in only.path]
    assert all(v.tobytes() in keys for v in only.path) and index == sorted(index) and len(index) == len(set(index))
    assert only.length_after < only.length_before and planners.audit(world, only.path).valid
    # 0 never snaps: its pieces are the ones a mix with some vertex steps also certifies.
    anywhere = planners.smooth(path, oe.PathChecker(world), steps=80, rng=0, vertex_shortcuts=0.0)
    assert anywhere.pieces_checked > 0 and any(v.tobytes() not in keys for v in anywhere.path)
    for p in (-0.1, 1.5, True, "half", math.nan):
        with pytest.raises(InvalidArgumentError, match="vertex_shortcuts"):
            planners.smooth(path, oe.PathChecker(world), vertex_shortcuts=p)


@pytest.mark.slow
def test_smoothed_paths_have_no_contact_by_the_independent_judge(window_path):
    # The judge samples with coal's exact distances and its own speed bound (ompl_exact.judge),
    # not the certificate: the smoothed paths of each shortcut kind, through a 2 mm wall's window.
    world, path = window_path
    judge = oe.Judge(world, 5e-4)
    for p in (0.0, 0.8, 1.0):
        r = planners.smooth(path, oe.PathChecker(world), steps=120, rng=2, vertex_shortcuts=p)
        assert r.shortcuts > 0
        assert_path_free(judge, r.path, judge.spacing, what=f"vertex_shortcuts={p}: the smoothed path")


@pytest.mark.slow
def test_lazy_pieces_give_the_same_path_and_a_refused_piece_replays_the_run(window_path):
    world, path = window_path
    for seed, p in zip(range(4), (0.0, 0.0, 0.0, 0.8)):
        lazy = planners.smooth(path, oe.PathChecker(world), steps=80, rng=seed, vertex_shortcuts=p)
        eager = planners.smooth(path, oe.PathChecker(world), steps=80, rng=seed, defer=False, vertex_shortcuts=p)
        assert len(lazy.path) == len(eager.path) and all(np.array_equal(a, b) for a, b in zip(lazy.path, eager.path))
        assert (lazy.shortcuts, lazy.rejected) == (eager.shortcuts, eager.rejected)
        assert planners.audit(world, lazy.path).valid

    # A checker (a real PathChecker) that refuses the first piece checked after the main loop:
    # the smoother must replay the run without deferral and return exactly that run's path.
    refusal = oe.PathChecker(world).check([WINDOW_START, WINDOW_GOAL])
    assert not refusal.free

    class RefusesOnce(oe.PathChecker):
        def __init__(self, *args, refuse_call, **kwargs):
            super().__init__(*args, **kwargs)
            self.calls, self.refuse_call = 0, refuse_call

        def check(self, qs):
            self.calls += 1
            return refusal if self.calls == self.refuse_call else super().check(qs)

    counting = RefusesOnce(world, refuse_call=-1)
    first = planners.smooth(path, counting, steps=80, rng=0, vertex_shortcuts=0.0)
    assert first.pieces_checked > 0 and not first.replayed       # the last calls certify the pieces
    flaky = RefusesOnce(world, refuse_call=counting.calls)        # refuse the very last piece
    replayed = planners.smooth(path, flaky, steps=80, rng=0, vertex_shortcuts=0.0)
    eager = planners.smooth(path, oe.PathChecker(world), steps=80, rng=0, defer=False, vertex_shortcuts=0.0)
    assert replayed.replayed and len(replayed.path) == len(eager.path)
    assert all(np.array_equal(a, b) for a, b in zip(replayed.path, eager.path))
    # Longer runs certify every DEFER_BATCH steps; a refusal anywhere (shortcut or piece) still
    # gives a certified path, and refused pieces roll back.
    steps = 3 * planners.smoothing.DEFER_BATCH
    counting = RefusesOnce(world, refuse_call=-1)
    base = planners.smooth(path, counting, steps=steps, rng=1, patience=steps)
    assert base.pieces_checked > 0
    rolled = 0
    calls = sorted({*np.linspace(1, counting.calls, 10).astype(int).tolist(),
                    *range(max(1, counting.calls - base.pieces_checked + 1), counting.calls + 1)})
    for k in calls:
        r = planners.smooth(path, RefusesOnce(world, refuse_call=int(k)), steps=steps, rng=1, patience=steps)
        assert r.length_after <= r.length_before and planners.audit(world, r.path).valid
        rolled += r.replayed
    assert rolled >= 1

def test_smoother_convergence_trivial_paths_and_bad_arguments(window_path):
    world, path = window_path
    checker = oe.PathChecker(world)
    straight = [path[0], path[0] + 0.01]
    r = planners.smooth(straight, checker, steps=500, patience=20)
    assert r.stopped == "converged" and r.shortcuts == 0 and r.steps == 20
    assert planners.smooth([path[0]], checker, steps=10).stopped == "trivial"
    with pytest.raises(InvalidArgumentError, match="exact"):
        planners.smooth(path, DiscretePathChecker(world, 0.01))
    with pytest.raises(InvalidArgumentError, match="window"):
        planners.smooth(path, checker, window=0.0)
    with pytest.raises(InvalidArgumentError, match="steps"):
        planners.smooth(path, checker, steps=-1)
    with pytest.raises(InvalidConfigurationError):
        planners.smooth([path[0], path[0] + 100.0], checker)


# ----------------------------------------------------------------------------- random walk
def test_random_walk_leaves_the_ring():
    world = ring_world()
    in_goal = ring_in_goal(world)
    start = np.zeros(3)
    assert not in_goal(start) and world.distance(start).distance < 0.08
    assert not oe.PathChecker(world).check([start, np.array([math.pi, 0.0, 0.0])]).free
    r = planners.random_walk(world, start, in_goal, rng=4, max_steps=20_000, step=0.3)
    assert r.reached and in_goal(r.path[-1])
    assert r.segments == r.free_segments + r.colliding_segments and r.colliding_segments > 0
    assert len(r.path) == r.free_segments + 1
    assert all(np.count_nonzero(b - a) == 1 for a, b in zip(r.path[:-1], r.path[1:]))
    assert planners.audit(world, r.path).valid
    assert planners.smooth(r.path, oe.PathChecker(world), steps=100, rng=0).ratio < 1.0


def test_random_walk_bad_input():
    world = ring_world()
    hit = next(q for q in (np.array([a, 0.0, 0.0]) for a in np.linspace(0.1, 0.3, 81)) if not world.is_valid(q))
    with pytest.raises(InvalidConfigurationError, match="collision"):
        planners.random_walk(world, hit, lambda q: True)
    with pytest.raises(InvalidConfigurationError, match="limits"):
        planners.random_walk(world, np.array([4.0, 0.0, 0.0]), lambda q: True)
    with pytest.raises(InvalidArgumentError, match="step"):
        planners.random_walk(world, np.zeros(3), lambda q: True, step=0.0)
    assert planners.random_walk(world, np.zeros(3), lambda q: True).segments == 0


def test_random_walk_defaults_and_progress():
    world = ring_world()
    in_goal = ring_in_goal(world)
    seen = []
    r = planners.random_walk(world, np.zeros(3), in_goal, rng=4, progress=seen.append, progress_interval=1e-6)
    from planners.random_walk import DEFAULT_MAX_STEPS, DEFAULT_STEP

    assert r.reached and r.segments < DEFAULT_MAX_STEPS
    assert seen and all(set(x) == {"segments", "free", "colliding", "seconds"} for x in seen)
    assert [x["segments"] for x in seen] == sorted(x["segments"] for x in seen)
    # the default step (1 rad) moves one coordinate by up to 1 rad
    assert max(np.max(np.abs(b - a)) for a, b in zip(r.path[:-1], r.path[1:])) <= DEFAULT_STEP
    with pytest.raises(InvalidArgumentError, match="progress"):
        planners.random_walk(world, np.zeros(3), in_goal, progress=3)


@pytest.mark.slow
def test_random_walk_leaves_tori_scene():
    import scenes

    scene = scenes.load("tori")
    # Paper Table 5: ~86k segments, 898 s. With 1 rad steps the walk drifts out in a few
    # thousand segments (seed 0: 3725 segments, ~15 s here).
    r = planners.random_walk(scene.world, scene.start, scene.in_goal, rng=0, max_steps=20_000, step=1.0,
                             time_limit=90.0)
    assert r.reached and scene.in_goal(r.path[-1])
    assert planners.audit(scene.world, r.path).valid


def test_out_of_obstacles_is_the_papers_goal_and_refuses_bad_bodies():
    """planners.out_of_obstacles: one group per chain (name prefix), the plane at the lowest
    obstacle point other than the plate; unknown bodies and an empty body list are refused with
    a typed error."""
    import scenes

    scene = scenes.load("lattice")
    goal = planners.out_of_obstacles(scene.world, scene.goal_region.bodies)
    assert goal.names == [""] and 0.244 < goal.z < 0.246          # lowest grid face [m]
    assert planners.out_of_obstacles(scene.world, scene.goal_region.bodies, below_z=-0.005).z == -0.005
    with pytest.raises(InvalidArgumentError, match="nope"):
        planners.out_of_obstacles(scene.world, ["nope"])
    with pytest.raises(InvalidArgumentError, match="at least one group"):
        planners.out_of_obstacles(scene.world, [])


@pytest.mark.slow
def test_bodies_below_caches_heights_and_freezes_chains_that_are_out():
    """The Table 5 walk on tori with the paper's goal (every link below the lowest torus) and
    ``active``: chains that are out never move again; the path is certified and an independent
    dense check (tests/oracle.py) finds no collision on a sample of its segments."""
    import scenes
    from ompl_exact_bench.smoothing import out_of_obstacles
    from oracle import Oracle, chain_exclusions

    scene = scenes.load("tori")
    world = scene.world
    goal = out_of_obstacles(scene)
    assert goal.names == ["a", "b"] and 0.15 < goal.z < 0.152        # lowest torus point [m]
    assert not goal(scene.start) and goal(scene.goal_region.seed)
    assert len(goal.active(scene.start)) == 40 and len(goal.active(scene.goal_region.seed)) == 0
    # cached heights (one DOF changed) agree with a fresh evaluation, and with the scene's region test
    rng = np.random.default_rng(0)
    fresh = lambda: out_of_obstacles(scene, below_z=scene.goal_region.below_z)  # noqa: E731
    cached = fresh()
    for _ in range(30):
        q = np.clip(scene.goal_region.seed + rng.uniform(-0.4, 0.4, world.nq), scene.lower, scene.upper)
        q2 = q.copy()
        q2[int(rng.integers(world.nq))] += 0.3
        q2 = np.clip(q2, scene.lower, scene.upper)
        for x in (q, q2):
            assert np.array_equal(cached.below(x), fresh().below(x))
            assert cached(x) == scene.in_goal(x)
    r = planners.random_walk(world, scene.start, goal, rng=0, active=goal.active)
    assert r.reached and goal(r.path[-1])
    out_since = {}
    probe = out_of_obstacles(scene)
    for k, (a, b) in enumerate(zip(r.path[:-1], r.path[1:])):
        moved = np.flatnonzero(a != b)
        assert len(moved) == 1
        for g, done in enumerate(probe.below(a)):
            if done:
                out_since.setdefault(g, k)
                assert not probe.moves[g, moved[0]], "a chain that was out moved again"
    assert planners.audit(world, r.path).valid
    oracle = Oracle(world, chain_exclusions([f"a/link{i}" for i in range(1, 21)])
                    | chain_exclusions([f"b/link{i}" for i in range(1, 21)]))
    for i in np.linspace(0, len(r.path) - 2, 15).astype(int):
        assert_free(oracle, r.path[i], r.path[i + 1], what=f"walk segment {i}")
    with pytest.raises(InvalidArgumentError, match="outside"):
        planners.random_walk(world, scene.start, goal, active=lambda q: [world.nq])


def test_bodies_below_motion_bound_is_a_bound_and_saves_placements():
    """BodiesBelow decides a chain's side of the plane from its motion bound w·|q - q_e| when it
    can. Judged by the chains' top heights computed here from every body's placed hull: the height
    change between two configurations never exceeds the bound, and a one-DOF walk that crosses
    the plane gets the judge's verdicts while placing far fewer chains than it is asked about."""
    import scenes
    from ompl_exact.geometry import hull_points
    from ompl_exact_bench.smoothing import out_of_obstacles

    scene = scenes.load("tori")
    world = scene.world
    goal = out_of_obstacles(scene)
    geoms = world.collision_model.geometryObjects
    members = [[world.body(n).index for n in scene.goal_region.bodies if n.startswith(g + "/")] for g in goal.names]
    hulls = {i: hull_points(geoms[i].geometry) for m in members for i in m}

    def tops(q):                                   # the judge: every body placed, every hull point
        M = world.placements(q)
        return np.array([max(float(np.max((np.asarray(M[i].rotation) @ hulls[i][0].T)[2]) + M[i].translation[2])
                             + hulls[i][1] for i in m) for m in members])

    rng = np.random.default_rng(3)
    for _ in range(20):
        a = np.clip(scene.goal_region.seed + rng.uniform(-0.6, 0.6, world.nq), scene.lower, scene.upper)
        b = np.clip(a + rng.uniform(-0.5, 0.5, world.nq) * (rng.random(world.nq) < 0.2), scene.lower, scene.upper)
        assert np.all(np.abs(tops(b) - tops(a)) <= goal.weights @ np.abs(b - a) + 1e-12)
    q = scene.goal_region.seed.copy()
    sides = set()
    calls = 300
    for _ in range(calls):
        k = int(rng.integers(world.nq))            # drift from the goal back towards the start
        q[k] = np.clip(q[k] + 0.3 * (scene.start[k] - q[k]) + rng.uniform(-0.1, 0.1), scene.lower[k], scene.upper[k])
        verdict = tops(q) < goal.z
        assert np.array_equal(goal.below(q), verdict)
        sides.add(tuple(verdict))
    assert len(sides) > 1                          # the walk crossed the plane
    assert goal.evaluations < 0.5 * calls * len(goal.names), goal.evaluations
    # the bound holds within the joint limits only: a configuration outside them is refused
    # even where the bound alone would have answered
    q[0] = scene.upper[0] + 0.5
    with pytest.raises(InvalidConfigurationError, match="outside its limits"):
        goal.below(q)


@pytest.mark.slow
def test_asbl_paths_on_the_cage_scene_pass_the_independent_oracle():
    """Table 4's cage scene with the planner defaults (bridge distance 0.35 × extent): every
    A-SBL path is judged by tests/oracle.py (its own pair set from the UR10 files, coal's exact
    distances, dense near contact), not by the checker."""
    import scenes

    scene = scenes.load("cage")
    oracle = robot_oracle(scene.world, "ur10")
    for seed in range(4):
        ss = scene.make_setup("exact", clearance=1e-3)
        planner = planners.ASBL(ss.getSpaceInformation(), config=planners.ASBLConfig(seed=seed))
        ss.setPlanner(planner)
        assert ss.solve(30.0)
        path = planner.last_path
        assert planner.last_audit.valid and len(path) >= 2
        assert np.array_equal(path[0], scene.start) and np.array_equal(path[-1], scene.goal)
        assert_path_free(oracle, path, what=f"seed {seed}")


def test_audit_checker_cache_does_not_keep_worlds_alive():
    # The audit reuses a cache-less checker per world; that cache must not pin the world.
    import gc
    import weakref

    w = fence_world()
    assert planners.audit(w, [FENCE_START, FENCE_START]).valid
    ref = weakref.ref(w)
    del w
    gc.collect()
    assert ref() is None
