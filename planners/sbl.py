"""SBL (Sánchez & Latombe, ISRR 2001) as an OMPL planner written in Python, and its two variants.

* :class:`ASBL` — "adaptive SBL" (paper §4.2): edges are tested by the exact
  :class:`~ompl_exact.PathChecker`; every returned path is collision-free by proof.
* :class:`SBL` — the baseline: edges tested by :class:`~ompl_exact.discrete.DiscretePathChecker`
  at resolution ε. Same code, only the checker differs.

Algorithm (one iteration, the two trees alternate):

1. *Select* a milestone of the current tree with a bias to sparse regions: the milestones are
   binned in a grid over a low-dimensional projection of C-space; a non-empty cell is drawn
   uniformly, then a milestone in it (SBL paper; OMPL's SBL.cpp instead weights cells by
   1/occupancy — close in effect).
2. *Expand*: draw ``q`` uniformly in the box of half-side ρ/√n around it (clipped to the bounds,
   n = dimension, so the Euclidean displacement is at most ρ); if ``q`` is not valid retry
   with ρ/2, ρ/3, … (k tries). The first valid ``q`` becomes a child through
   an *unchecked* edge. Only the milestone is checked (lazy edges).
3. *Connect*: the closest milestone of the other tree, if within the connection distance, closes a
   candidate path start … m — m′ … goal through an unchecked *bridge*.
4. *Test the path*: the path is given to the checker as one chain, so that its path-level
   priority queue ranks all unchecked edges together (paper §3.4). The chain is trimmed to the
   span between the first and the last unchecked edge; safe edges inside that span are passed
   too but are never re-tested: their verdict is in the checker's cache (the checkers keep
   verdicts by endpoint bytes) and the planner itself never changes a safe flag back. Every edge
   the checker proves free is marked safe, even when the path as a whole fails.
5. *On collision* the colliding edge is removed. A colliding bridge changes nothing. A colliding
   tree edge cuts its tree in two; the part cut off from the root contains the bridge endpoint,
   and it is **transferred to the other tree through the bridge** (it is re-rooted at the bridge
   endpoint, which becomes a child of the other endpoint; every edge keeps its flag). This is the
   behaviour of the SBL paper (and of ``sbl.md``). OMPL's SBL.cpp does *not* do this: its
   ``removeMotion`` deletes the whole subtree below the colliding edge, and it bridges to a random
   milestone of the other tree in the same grid cell rather than to the nearest one within a
   distance. We follow the paper on both points. An *inconclusive* test (the checker's work
   budget ran out) removes nothing and reports no path this round (:mod:`planners.lazy`).

Goals: ``ob.GoalState``/``ob.GoalStates``/any ``ob.GoalSampleableRegion`` give the goal tree its
roots (``pis.nextGoal``; more goal milestones are sampled while the number drawn is below
``goal_sample_ratio × |goal tree|``, as OMPL's SBL does). A goal region that cannot be sampled
(``ob.GoalRegion``) makes the planner grow the start tree only and test ``goal.isSatisfied`` on
every new milestone; a colliding edge then deletes the cut-off subtree (there is no other tree).

Validity of milestones: one static all-pair check in C++ (``world.static_checker``) at the
checker's margin: δ for both (the exact checker's vertex test rejects configurations closer than
δ; the discrete checker tests its samples at δ, as OMPL's DiscreteMotionValidator does with the
validity checker of ``make_setup``), so A-SBL and SBL accept the same milestones. The
SpaceInformation's StateValidityChecker is not called (``make_setup`` installs the same static
check there). Roots (start and goal milestones)
also pass the checker's own vertex test. Should the checker's vertex test reject a milestone the
static check accepted (borderline distances, or per-pair clearances), the path test reports it at
t = 0/1 and the milestone is deleted with its subtree.

Certification: every path found is re-checked before it is reported — :class:`ASBL` by default
through its own exact checker (:func:`planners.recheck`: every segment asked again, the proofs of
planning answered from the checker's cache; ``ASBLConfig.audit = "fresh"`` for a fresh checker;
a re-check that the checker's work budget leaves inconclusive is decided by the fresh one),
:class:`SBL` by a fresh exact checker (:func:`planners.audit`). For :class:`ASBL` a failing audit
is a bug: it is logged as an error and the planner returns CRASH, never the path. :class:`SBL`
returns the path (that is what the baseline does) and keeps the verdict in
:attr:`SBLCore.last_audit`.

Where the pieces live: :mod:`planners.tree` (milestones, density grid, nearest index — every
per-iteration operation O(1) or sublinear in the tree size, sized for 10^5 milestones),
:mod:`planners.lazy` (steps 4-5: path tests, edge flags, transfers), :mod:`planners.config`
(parameters), :mod:`planners.audit` (the certification re-check).

Bindings notes (OMPL 2.0.1, nanobind): ``getPlannerData`` must not be overridden (the process
aborts), use :meth:`SBLCore.export_planner_data`; ``params()`` is broken, parameters live in
:class:`~planners.config.ASBLConfig`; exceptions inside ``solve`` would escape to the caller, so
``solve`` catches them, logs them and returns CRASH.
"""

from __future__ import annotations

import logging
import math
import time
import traceback
from collections.abc import Callable

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ompl_exact.discrete import DiscretePathChecker
from ompl_exact.distance import MIN_MARGIN
from ompl_exact.errors import InvalidArgumentError, InvalidConfigurationError
from ompl_exact.path import PathChecker
from ompl_exact.validator import ExactMotionValidator

from . import lazy
from .audit import AuditResult, audit, audit_settings, recheck
from .config import ASBLConfig, ResolvedConfig
from .data import export_trees, to_planner_data
from .lazy import GOAL as _GOAL
from .lazy import START as _START
from .stats import SBLStats
from .tree import Node, Tree, check_trees

__all__ = ["ASBL", "SBL", "SBLCore", "SBLStats"]

# Failures and warnings go to OMPL's log (ou.OMPL_ERROR/OMPL_WARN: what OMPL users read, filtered
# by ou.setLogLevel) and to this Python logger for programs that configure logging. The
# NullHandler keeps Python's last-resort handler from printing every message a second time.
_log = logging.getLogger("planners")
_log.addHandler(logging.NullHandler())


def _static_margin(checker) -> float:
    """Margin of the milestone prefilter: the smallest margin the checker uses at a vertex."""
    cfg = getattr(checker, "config", None)
    if cfg is None:                                      # discrete checker: its sample clearance
        return float(checker.clearance)
    deltas = [float(cfg.clearance)] + [float(v) for v in dict(cfg.pair_clearance).values()]
    d = min(deltas)
    return d + MIN_MARGIN if cfg.strict else max(d, MIN_MARGIN)


def _world_of(si, checker, world):
    if checker is not None:
        return checker.world
    if world is not None:
        return world
    mv = si.getMotionValidator()
    if isinstance(mv, ExactMotionValidator):
        return mv.checker.world
    raise InvalidArgumentError(
        "the planner needs the collision world: pass checker=PathChecker(world) or world=..., or use a "
        "SpaceInformation whose motion validator is an ompl_exact.ExactMotionValidator (make_setup(world))")


class SBLCore(ob.Planner):
    """The SBL planner with a pluggable path checker (use :class:`ASBL` or :class:`SBL`).

    Args:
        si: the SpaceInformation (RealVector space, one dimension per world joint).
        checker: object with ``check(path) -> PathResult`` and ``world``.
        config: :class:`~planners.config.ASBLConfig`.
        name: planner name (shown by OMPL and in benchmarks).
        exact: whether ``checker`` is exact (a failing audit is then a bug → CRASH).

    Attributes:
        config: the configuration.
        resolved: values derived by :meth:`setup` (ρ, connection distance, projection dims).
        checker: the path checker.
        world: the collision world.
        last_stats: :class:`SBLStats` of the latest solve.
        last_audit: :class:`~planners.audit.AuditResult` of the latest path found (or None).
        last_path: the latest path found, as a list of arrays (or None).
        last_error: message of the latest failure (INVALID_START, CRASH, ...), or None.
        progress: optional callable receiving :class:`SBLStats` every ``progress_interval`` seconds.
    """

    def __init__(self, si, checker, config: ASBLConfig | None, name: str, exact: bool):
        super().__init__(si, name)
        if config is None:
            config = ASBLConfig()
        if not isinstance(config, ASBLConfig):
            raise InvalidArgumentError(f"config must be a planners.ASBLConfig, got {type(config).__name__}")
        if not (hasattr(checker, "check") and hasattr(checker, "world")):
            raise InvalidArgumentError(
                f"checker must be an ompl_exact.PathChecker or DiscretePathChecker, got {type(checker).__name__}")
        self.config = config
        self.checker = checker
        self.world = checker.world
        self.exact = exact
        dim = si.getStateDimension()
        if dim != self.world.nq:
            raise InvalidArgumentError(
                f"state space has dimension {dim} but the world has {self.world.nq} joints "
                f"({', '.join(self.world.joint_names)})")
        self._dim = dim
        self._static = self.world.static_checker()
        self._milestone_check = self.world.static_checker(_static_margin(checker))
        seed = config.seed if config.seed is not None else int(ou.RNG().uniformInt(0, 2**31 - 1))
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        self.resolved: ResolvedConfig | None = None
        self.progress: Callable[[SBLStats], None] | None = None
        self.progress_interval = 1.0
        self.last_stats = SBLStats()
        self.last_audit: AuditResult | None = None
        self.last_path: list[np.ndarray] | None = None
        self.last_error: str | None = None
        self._setup_done = False
        self._reset()

    # ------------------------------------------------------------------ OMPL interface
    def setup(self) -> None:
        ob.Planner.setup(self)
        si = self.getSpaceInformation()
        space = si.getStateSpace()
        lo, hi = self.world.lower.copy(), self.world.upper.copy()
        try:
            b = space.getBounds()
            lo = np.maximum(lo, np.asarray(b.low, dtype=float))
            hi = np.minimum(hi, np.asarray(b.high, dtype=float))
        except AttributeError:       # not a RealVector space: the world's limits are the bounds
            pass
        if np.any(lo > hi):
            raise InvalidArgumentError("the state space bounds and the world's joint limits do not overlap")
        self._lo, self._hi = lo, hi
        self.resolved = self.config.resolve(self._dim, float(si.getMaximumExtent()))
        self._make_projection()
        self._setup_done = True

    def clear(self) -> None:
        """Forget both trees and the last run's results (``last_*``); keep settings and the RNG.

        The random stream continues (as in OMPL, whose planners do not reseed on ``clear``):
        ``ompl.tools.Benchmark`` calls ``clear()`` between runs, and reseeding would make every
        run identical. A fresh planner with the same ``config.seed`` repeats a run exactly.
        """
        ob.Planner.clear(self)
        self._reset()
        self.last_stats = SBLStats()
        self.last_audit = None
        self.last_path = None
        self.last_error = None

    def solve(self, ptc):
        """Plan until ``ptc`` (a PlannerTerminationCondition or seconds) is true; see module docstring."""
        if isinstance(ptc, (int, float)) and not isinstance(ptc, bool):
            ptc = ob.timedPlannerTerminationCondition(float(ptc))
        t0 = time.perf_counter()
        self.last_stats = stats = SBLStats()
        self.last_error = None
        try:
            status = self._solve(ptc, stats, t0)
        except Exception as exc:  # noqa: BLE001 — must not escape into OMPL (see module docstring)
            self._fail(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
            status = ob.PlannerStatus.CRASH
        stats.seconds = time.perf_counter() - t0
        stats.milestones_start = len(self._trees[_START])
        stats.milestones_goal = len(self._trees[_GOAL])
        return ob.PlannerStatus(status)

    # ------------------------------------------------------------------ extras
    def export_planner_data(self) -> ob.PlannerData:
        """The trees as an ``ob.PlannerData`` (start tree tag 1, goal tree tag 2; goal-tree edges
        point towards the goal roots, as in OMPL's SBL). Use this instead of ``getPlannerData``."""
        return to_planner_data(self)

    def trees(self) -> dict:
        """Plain-Python snapshot of both trees (see :func:`planners.data.export_trees`)."""
        return export_trees(self)

    def check_trees(self) -> list[str]:
        """Consistency of the tree bookkeeping (for tests and debugging): a list of violations
        (:func:`planners.tree.check_trees`: parent/child symmetry, roots reachable without cycles,
        grid cells, slots and the nearest index agree with the tree membership)."""
        return check_trees(self._trees)

    def safe_edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Every tree edge currently flagged safe, as (parent configuration, child configuration)."""
        return [(n.parent.q, n.q) for t in self._trees for n in t.nodes if n.parent is not None and n.safe]

    # ------------------------------------------------------------------ internals
    def _reset(self) -> None:
        self._trees = [Tree(_START, self._dim), Tree(_GOAL, self._dim)]
        self._turn = _START
        self.last_path = None
        self.last_audit = None

    def _fail(self, message: str) -> None:
        self.last_error = message
        text = f"{self.getName()}: {message}"
        _log.error(text)
        ou.OMPL_ERROR(text)

    def _make_projection(self) -> None:
        d, n = self.resolved.projection_dims, self._dim
        lo, hi = self._lo, self._hi
        if self.config.projection == "first":
            P = np.eye(n)[:d]
        else:
            # A fixed random linear map (rows normalised), drawn from the planner's own generator.
            P = np.random.default_rng(self.seed ^ 0x5B1).normal(size=(d, n))
            P /= np.linalg.norm(P, axis=1, keepdims=True)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        center = P @ mid
        radius = np.abs(P) @ half
        self._P = P
        self._p0 = center - radius
        size = 2.0 * radius / self.config.cells_per_dim
        self._cell = np.where(size > 0, size, 1.0)

    def _key(self, q: np.ndarray) -> tuple:
        return tuple(np.floor((self._P @ q - self._p0) / self._cell).astype(np.int64).tolist())

    def _valid(self, q: np.ndarray) -> bool:
        """Milestone test: one static all-pair check at the checker's smallest margin (C++)."""
        return bool(self._milestone_check(q))

    def _valid_root(self, q: np.ndarray) -> bool:
        """Root test: the static check and the checker's own vertex test (all pairs, every margin)."""
        return self._valid(q) and bool(self.checker.check([q]).free)

    def _add(self, tree: Tree, q: np.ndarray, parent: Node | None) -> Node:
        q.flags.writeable = False
        node = Node(q, parent, tree.index)
        if parent is not None:
            parent.children.append(node)
        tree.add(node, self._key(q))          # a parentless node becomes one of the tree's roots
        return node

    def _state(self, q: np.ndarray):
        s = self._scratch
        for i in range(self._dim):
            s[i] = float(q[i])
        return s

    def _solve(self, ptc, stats: SBLStats, t0: float):
        if not self._setup_done:
            self.setup()
        cfg, res = self.config, self.resolved
        si = self.getSpaceInformation()
        pdef = self.getProblemDefinition()
        if pdef is None:
            self._fail("no problem definition set")
            return ob.PlannerStatus.CRASH
        goal = pdef.getGoal()
        if goal is None:
            self._fail("the problem definition has no goal")
            return ob.PlannerStatus.INVALID_GOAL
        pis = self.getPlannerInputStates()
        self._scratch = si.allocState()
        two_trees = isinstance(goal, ob.GoalSampleableRegion)
        starts, goals = self._trees

        # Roots. OMPL's PlannerInputStates already skips invalid / out-of-bounds states; we also
        # require the planner's checker to accept them (every pair at least δ apart).
        # (pdef.getStartState(i) must not be called: the 2.0.1 bindings take ownership of the
        # returned state and the process crashes when it is freed twice.)
        rejected = []
        while True:
            st = pis.nextStart()
            if st is None:
                break
            q = np.array(st[0:self._dim], dtype=float)
            if self._valid_root(q):
                self._add(starts, q, None)
            else:
                rejected.append(q)
        if len(starts) == 0:
            detail = "; ".join(f"start {np.round(q, 6).tolist()}: {self._explain(q)}" for q in rejected) or (
                "no valid start state: in collision, out of bounds or closer than the clearance to an "
                "obstacle (rejected by the SpaceInformation), or none given")
            self._fail(f"INVALID_START: {detail}")
            return ob.PlannerStatus.INVALID_START
        if two_trees and len(goals) == 0:
            fixed = self._goal_states(goal)
            if fixed is not None and not any(self._explain(q) is None for q in fixed):
                # Checked here: pis.nextGoal(ptc) would wait until the time limit for them.
                detail = "; ".join(f"goal {np.round(q, 6).tolist()}: {self._explain(q)}" for q in fixed) \
                    or "the goal holds no state"
                self._fail(f"INVALID_GOAL: {detail}")
                return ob.PlannerStatus.INVALID_GOAL
            self._sample_goal(pis, ptc, stats, blocking=True)
            if len(goals) == 0:
                self._fail("INVALID_GOAL: no valid goal state could be sampled before the termination condition "
                           "(in collision, out of bounds, or within the clearance of an obstacle)")
                return ob.PlannerStatus.INVALID_GOAL
        elif not two_trees:
            for root in starts.roots:
                if goal.isSatisfied(self._state(root.q)):
                    return self._finish(pdef, [root.q], stats)

        _log.info("%s: starting with %d start and %d goal milestones (rho %.4g, connect %.4g)",
                  self.getName(), len(starts), len(goals), res.radius, res.connect_distance)
        rng = self._rng
        next_report = time.perf_counter() + self.progress_interval
        next_log = time.perf_counter() + cfg.log_every
        while not ptc():
            stats.iterations += 1
            if self.progress is not None and time.perf_counter() >= next_report:
                stats.milestones_start, stats.milestones_goal = len(starts), len(goals)
                stats.seconds = time.perf_counter() - t0
                self.progress(stats)
                next_report = time.perf_counter() + self.progress_interval
            if cfg.log_every > 0 and time.perf_counter() >= next_log:
                _log.info("%s: %.1f s, milestones %d+%d, bridges %d (%d colliding), pair queries %d",
                          self.getName(), time.perf_counter() - t0, len(starts), len(goals), stats.bridges,
                          stats.bridge_collisions + stats.edge_collisions, stats.pair_queries)
                next_log = time.perf_counter() + cfg.log_every
            if two_trees:
                if pis.getSampledGoalsCount() < cfg.goal_sample_ratio * len(goals):
                    self._sample_goal(pis, ptc, stats, blocking=False)
                tree = self._trees[self._turn]
                other = self._trees[1 - self._turn]
                self._turn = 1 - self._turn
            else:
                tree, other = starts, None
            node = self._expand(tree, rng, res.radius / math.sqrt(self._dim), cfg.tries, stats)
            if node is None:
                continue
            if other is not None:
                if len(other) == 0:
                    continue
                near, _ = other.nearest(node.q, res.connect_distance)
                if near is None:
                    continue
                path = lazy.check_bridge(self, node, near, stats)
            else:
                if not goal.isSatisfied(self._state(node.q)):
                    continue
                path = lazy.check_branch(self, node, stats)
            if path is not None:
                return self._finish(pdef, path, stats)
        return ob.PlannerStatus.TIMEOUT

    def _goal_states(self, goal) -> list[np.ndarray] | None:
        """The configurations of a GoalState / GoalStates goal (None for other goals)."""
        if isinstance(goal, ob.GoalState):
            return [np.array(goal.getState()[0:self._dim], dtype=float)]
        if isinstance(goal, getattr(ob, "GoalStates", ())):
            return [np.array(goal.getState(i)[0:self._dim], dtype=float) for i in range(goal.getStateCount())]
        return None

    def _explain(self, q: np.ndarray) -> str | None:
        """Why ``q`` cannot be a root (None = it can)."""
        try:
            self.world.validate(q, "state")
        except InvalidConfigurationError as exc:
            return f"out of bounds ({exc})"
        lo_ok = np.all(q >= self._lo - 1e-9) and np.all(q <= self._hi + 1e-9)
        if not lo_ok:
            return "outside the state space bounds"
        if not self._static(q):
            return "in collision"
        r = self.checker.check([q])
        if not r.free:
            pair = f" ({r.pair[0]} / {r.pair[1]})" if r.pair else ""
            return f"within the clearance of an obstacle{pair}: the planner's checker rejects it"
        if not self.getSpaceInformation().isValid(self._state(q)):
            return "rejected by the SpaceInformation's state validity checker"
        return None

    def _sample_goal(self, pis, ptc, stats: SBLStats, blocking: bool) -> None:
        st = pis.nextGoal(ptc) if blocking else pis.nextGoal()
        while st is not None:
            q = np.array(st[0:self._dim], dtype=float)
            if self._valid_root(q):
                self._add(self._trees[_GOAL], q, None)
                stats.goal_samples += 1
                return
            _log.warning("%s: goal state %s rejected by the checker (within the clearance)", self.getName(),
                         np.round(q, 6).tolist())
            st = pis.nextGoal() if not blocking or ptc() else pis.nextGoal(ptc)

    def _expand(self, tree: Tree, rng, half: float, tries: int, stats: SBLStats) -> Node | None:
        """Draw near a selected milestone in the box of half-side ``half/i`` (try i), clipped."""
        m = tree.select(rng)
        lo, hi = self._lo, self._hi
        t = time.perf_counter()
        try:
            for i in range(1, tries + 1):
                r = half / i
                q = rng.uniform(np.maximum(lo, m.q - r), np.minimum(hi, m.q + r))
                stats.samples += 1
                if self._valid(q):
                    return self._add(tree, q, m)
                stats.samples_rejected += 1
        finally:
            stats.milestone_seconds += time.perf_counter() - t
        stats.expansions_failed += 1
        return None

    def _check(self, qs: list[np.ndarray], stats: SBLStats):
        t = time.perf_counter()
        r = self.checker.check(qs)
        stats.checker_seconds += time.perf_counter() - t
        stats.pair_queries += r.stats.pair_queries
        stats.checked_points += r.stats.points
        stats.probes += getattr(r.stats, "probes", 0)
        return r

    def _finish(self, pdef, path: list[np.ndarray], stats: SBLStats):
        t = time.perf_counter()
        reuse = self.exact and self.config.audit == "reuse" and isinstance(self.checker, PathChecker)
        if reuse:
            verdict = recheck(self.checker, path, fallback=True)  # a spent budget: a fresh audit decides
        else:
            settings = audit_settings(self.checker) or {"clearance": self.config.clearance}
            verdict = audit(self.world, path, **settings)
        stats.audit_seconds = time.perf_counter() - t
        self.last_audit = verdict
        self.last_path = [np.array(q) for q in path]
        if not verdict.valid:
            if self.exact:
                judge = "its own checker, asked again," if reuse else "a fresh exact checker"
                self._fail(f"AUDIT FAILED — BUG: the planner assembled a path that {judge} rejects "
                           f"({verdict.summary()}); no solution is reported")
                return ob.PlannerStatus.CRASH
            msg = (f"{self.getName()}: returned path is NOT collision-free according to the exact checker "
                   f"({verdict.summary()}); the discrete checker missed it")
            _log.warning(msg)
            ou.OMPL_WARN(msg)
        geometric = og.PathGeometric(self.getSpaceInformation())
        for q in path:
            geometric.append(self._state(q))
        pdef.addSolutionPath(geometric, False, 0.0, self.getName())
        stats.path_vertices = len(path)
        return ob.PlannerStatus.EXACT_SOLUTION


class ASBL(SBLCore):
    """A-SBL: SBL with the exact path checker (paper §4.2). Every returned path is certified.

    Args:
        si: the SpaceInformation.
        checker: an :class:`~ompl_exact.PathChecker` (or None: one is built from the world with
            ``config.clearance`` and ``config.cache_size``).
        config: :class:`~planners.config.ASBLConfig`.
        world: the collision world when ``checker`` is None and ``si`` has no ExactMotionValidator.
        name: planner name.
    """

    def __init__(self, si, checker: PathChecker | None = None, config: ASBLConfig | None = None, *,
                 world=None, name: str = "ASBL"):
        config = config if config is not None else ASBLConfig()
        if not isinstance(config, ASBLConfig):
            raise InvalidArgumentError(f"config must be a planners.ASBLConfig, got {type(config).__name__}")
        if checker is None:
            checker = PathChecker(_world_of(si, None, world), config.clearance, cache_size=config.cache_size)
        elif not isinstance(checker, PathChecker):
            raise InvalidArgumentError(
                f"ASBL needs an exact ompl_exact.PathChecker, got {type(checker).__name__} (use planners.SBL "
                "for discrete checking)")
        super().__init__(si, checker, config, name, exact=True)


class SBL(SBLCore):
    """SBL baseline: the same planner with discrete checking at resolution ε (not exact).

    Args:
        si: the SpaceInformation.
        resolution: ε as a fraction of the maximum extent (OMPL's meaning; 0.01 = OMPL default), in (0, 1].
        config: :class:`~planners.config.ASBLConfig`; its ``clearance`` δ [m] is demanded at the
            milestones and at every sampled configuration of an edge (as A-SBL demands it at its
            milestones and OMPL's discrete validator at its samples).
        world: the collision world when ``si`` has no ExactMotionValidator.
        checker: an existing :class:`~ompl_exact.discrete.DiscretePathChecker` (overrides resolution).
        name: planner name.

    Paths are audited by the exact checker too; failures are reported in :attr:`last_audit`
    (and logged as warnings), the path is still returned.
    """

    def __init__(self, si, resolution: float = 0.01, config: ASBLConfig | None = None, *, world=None,
                 checker: DiscretePathChecker | None = None, name: str = "SBL"):
        config = config if config is not None else ASBLConfig()
        if not isinstance(config, ASBLConfig):
            raise InvalidArgumentError(f"config must be a planners.ASBLConfig, got {type(config).__name__}")
        if checker is None:
            if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) \
                    or not 0 < resolution <= 1:
                raise InvalidArgumentError(
                    f"resolution must be in (0, 1] (fraction of the maximum extent), got {resolution!r}")
            checker = DiscretePathChecker(_world_of(si, None, world), resolution, clearance=config.clearance,
                                          cache_size=config.cache_size)
        elif not isinstance(checker, DiscretePathChecker):
            raise InvalidArgumentError(f"SBL needs a DiscretePathChecker, got {type(checker).__name__}")
        self.resolution = checker.resolution
        super().__init__(si, checker, config, name, exact=False)
