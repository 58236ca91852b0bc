"""The paper's segment and path algorithm as a readable spec: ``backend="python"``, and the tests'
second opinion beside :func:`ompl_exact.verify` and :class:`ompl_exact.Judge`. The compiled core
(``ompl_exact/_core``) is the implementation: this algorithm with speed-ups that change the work,
not what is proven (probes, capsule bounds, λ per sub-segment, adaptive break distances, broad
phases, caches across calls, threads).

* **segment** ``[qa, qb]`` (paper §3.1): per pair k one entry ``[0, 1]``, unless (★)
  (:mod:`ompl_exact.certificate`) holds already with η at both ends (:mod:`ompl_exact.distance`)
  and the segment's λ (:mod:`ompl_exact.motion`). An entry not covered is split at its midpoint
  for its pair only: η there, and each half, with half the λ, is covered or queued. A pair within
  its margin at an evaluated configuration is a witness. One queue per segment, by decreasing
  non-covered length ``λ − (η_a + η_b − 2s)`` (§3.4); empty = proven free.
* **path** (§3.4): a second queue over the undecided segments, keyed by each one's first entry.
  A segment is checked from its endpoint with the smaller bytes (it and its reverse are one
  question, as in the core); a segment repeated in a path is one state.
* **last_free**: the same entries taken left to right; when the leftmost open one starts at
  ``ta``, ``[0, ta]`` is covered for every pair.
* **the entries are the certificate**: the covered entries ``(pair, ta, tb, λ, −1, 1, η_a, η_b)``
  (global λ: ``ref_t = −1``, ``ref_len = 1``) of a free path (:attr:`ReferenceEngine.last_covers`)
  and of last_free's prefix are returned, for :func:`ompl_exact.verify`.
* **work budget** (``max_pair_queries``, ``max_seconds``): looked at before each unit of work (a
  segment's set-up, a bisection step), the first unit of a call always running. When spent the
  check is *inconclusive*: the segments proven free, the first one not, and its prefix ``[0, min
  ta]`` over its open entries (``1 − max tb`` when the path runs the other way). Nothing is kept
  between calls: asking again starts over (``cache_size`` has no effect; the core resumes).
* **no bound** (:meth:`ReferenceKernel.eta`): coal's value is no bound (NaN, inf, never set,
  ``lb + m < 0``) → the query again with ``GJK_RETRY_FACTOR``× the GJK iterations, then η = 0
  (sound, it covers nothing). More than ``MAX_UNBOUNDED_PER_CHECK`` of those in one check, or an
  entry deeper than ``MAX_DEPTH``, raise :class:`~ompl_exact.errors.CertificationError`. The core
  does the same, and also sees GJK run out of iterations, which coal's Python bindings do not
  report: here GJK is assumed to converge (:mod:`ompl_exact.distance`).

Threads: an engine owns its mutable data; the world's Pinocchio ``Data`` is used only through the
world's locked ``_placements_at``.
"""

from __future__ import annotations

import heapq
import math
import time
from collections import namedtuple

import coal
import numpy as np

from .certificate import clearance_lower_bound, non_covered_length
from .constants import COVER_SLACK, GJK_RETRY_FACTOR, MAX_DEPTH, MAX_UNBOUNDED_PER_CHECK
from .distance import UNBOUNDED, eta_from_bound, make_request
from .errors import CertificationError
from .motion import MotionBounds
from .results import CheckStats, LastFreeResult, PathResult, SegmentResult

__all__ = ["ReferenceEngine", "ReferenceKernel", "Point"]

#: A configuration ``q`` [rad | m] and the world placement (``pin.SE3``, which coal's queries
#: take as they are) of every body there.
Point = namedtuple("Point", "q tfs")


class ReferenceKernel:
    """η [m] of a world's pairs (paper §3.2): one coal collision traversal per (pair, point) with
    :func:`~ompl_exact.distance.make_request`'s request, coal called directly (Pinocchio's
    ``computeCollision`` would stop GJK at the first separating plane: valid, useless bounds)."""

    def __init__(self, world, margins, break_distance: float):
        gos = world.collision_model.geometryObjects
        self.names, self._placements = world.pairs, world._placements_at
        self._moving = [g for g, go in enumerate(gos) if go.parentJoint != 0]
        self._static = world._placements_at(world.neutral())  # static bodies: the same everywhere
        self._pairs = []  # (a, b, query, (request, retry request), result, margin, GJK tolerance)
        for (a, b), m in zip(world.pair_indices, margins):
            requests = (make_request(m, break_distance), make_request(m, break_distance))
            requests[1].gjk_max_iterations *= GJK_RETRY_FACTOR
            query = coal.ComputeCollision(gos[a].geometry, gos[b].geometry)
            self._pairs.append((a, b, query, requests, coal.CollisionResult(), float(requests[0].security_margin),
                                float(requests[0].gjk_tolerance)))
        self.margins = [p[5] for p in self._pairs]
        self.pair_queries = self.points = self.unbounded = 0

    def point(self, q: np.ndarray) -> Point:
        self.points += 1
        tfs = self._static.copy()
        for g, M in zip(self._moving, self._placements(q, self._moving)):
            tfs[g] = M
        return Point(q, tfs)

    def eta(self, k: int, p: Point) -> float | None:
        """Lower bound η [m] on pair ``k``'s distance at ``p``; ``None``: within its margin."""
        a, b, query, requests, result, margin, tolerance = self._pairs[k]
        for request in requests:
            result.clear()  # a stale contact would make the query return at once
            query(p.tfs[a], p.tfs[b], request, result)
            self.pair_queries += 1
            if result.isCollision():
                return None
            eta = eta_from_bound(result.distance_lower_bound, margin, tolerance)
            if eta is not UNBOUNDED:
                return max(0.0, eta)
        self.unbounded += 1
        if self.unbounded > MAX_UNBOUNDED_PER_CHECK:
            (x, y), q = self.names[k], np.array2string(np.asarray(p.q), precision=6)
            raise CertificationError(f"no usable distance bound for the pair {x!r}–{y!r} at q = {q} (and "
                                     f"{MAX_UNBOUNDED_PER_CHECK} other queries of this check); nothing can be proven")
        return 0.0

    def etas(self, p: Point) -> list[float | None]:
        return [self.eta(k, p) for k in range(len(self._pairs))]


class _Segment:
    """One segment's queue of entries ``(key, pair, ta, tb, η_a, η_b, depth)``; ``(pair, ta)`` is
    unique, so the order is total and the run deterministic. The key orders by decreasing
    non-covered length (``−deficit``), or left to right (``(ta, −deficit)``, last_free)."""

    def __init__(self, qa: np.ndarray, qb: np.ndarray, lam: np.ndarray, strict2, left_to_right: bool = False):
        self.qa, self.dq, self.lam, self.strict2, self.left_to_right = qa, qb - qa, lam.tolist(), strict2, left_to_right
        self.heap, self.covers, self.points = [], [], {}
        self.status = self.witness = None  # status True free, False collision; witness (t, q, pair)
        self.clearance, self.depth = math.inf, 0

    def add(self, k: int, ta: float, tb: float, lam: float, ea: float, eb: float | None, depth: int) -> None:
        """Cover ``[ta, tb]`` for pair ``k`` if (★) holds there, else queue it (always when ``eb``
        is ``None``: that end is within the margin)."""
        nc = math.inf if eb is None else non_covered_length(lam, ea, eb, 0.5 * self.strict2[k])
        if nc < -COVER_SLACK:
            self.covers.append((k, ta, tb, lam, -1.0, 1.0, ea, eb))
            self.clearance = min(self.clearance, clearance_lower_bound(lam, ea, eb))
        else:
            heapq.heappush(self.heap, ((ta, -nc) if self.left_to_right else -nc, k, ta, tb, ea, eb, depth))


class ReferenceEngine:
    """The spec for one world and setting (module docstring): ``settings`` its per-pair
    :class:`~ompl_exact.settings.PairSettings`, ``config`` the :class:`~ompl_exact.CheckerConfig`
    (break distance and work budget are used; there are no probes here)."""

    def __init__(self, world, settings, config):
        self.names, self.strict2, self.config = settings.names, settings.strict2, config
        self.kernel = ReferenceKernel(world, settings.margins, config.break_distance)
        self.bounds = MotionBounds.from_world(world)
        #: After a free :meth:`check_path`: per segment (path orientation) an (n, 8) array of its
        #: covered entries ``pair, ta, tb, λ, ref_t, ref_len, η_a, η_b`` — the certificate.
        self.last_covers: list[np.ndarray] | None = None

    def _begin(self) -> tuple[int, int]:
        self.kernel.unbounded = 0  # MAX_UNBOUNDED_PER_CHECK counts per check
        return self.kernel.pair_queries, self.kernel.points

    def _stats(self, start, depth: int) -> CheckStats:
        k, points = self.kernel, self.kernel.points - start[1]  # a point is placed once, when made
        return CheckStats(k.pair_queries - start[0], points, points, depth, 0, 0, k.unbounded)

    def _budget(self, queries0: int):
        """``spent()``, asked before each unit of work of a call; the first unit always runs."""
        limit, seconds, units = self.config.max_pair_queries, self.config.max_seconds, [0]
        if limit is None and seconds is None:
            return lambda: False
        deadline = None if seconds is None else time.perf_counter() + seconds

        def spent() -> bool:
            units[0] += 1
            return units[0] > 1 and ((limit is not None and self.kernel.pair_queries - queries0 >= limit)
                                     or (deadline is not None and time.perf_counter() >= deadline))
        return spent

    def _segment(self, qa: np.ndarray, qb: np.ndarray, left_to_right: bool = False) -> _Segment:
        seg = _Segment(qa, qb, self.bounds.pair_bounds(qa, qb), self.strict2, left_to_right)
        seg.points = {0.0: self.kernel.point(qa), 1.0: self.kernel.point(qb)}
        return seg

    def _start(self, qa: np.ndarray, qb: np.ndarray) -> _Segment:
        """A segment's set-up: η at both ends, and per pair its first entry (or a witness)."""
        seg = self._segment(qa, qb)
        for k in range(len(self.names)):
            ea = self.kernel.eta(k, seg.points[0.0])
            eb = None if ea is None else self.kernel.eta(k, seg.points[1.0])
            if eb is None:
                seg.status, seg.witness = False, (0.0, qa, k) if ea is None else (1.0, qb, k)
                return seg
            seg.add(k, 0.0, 1.0, seg.lam[k], ea, eb, 0)
        seg.status = True if not seg.heap else None
        return seg

    def _bisect(self, seg: _Segment) -> tuple:
        """Take the segment's first entry and η at its midpoint for its pair:
        ``(pair, ta, tm, tb, η_a, η_m, η_b, depth of the halves, λ of a half)``."""
        _, k, ta, tb, ea, eb, depth = heapq.heappop(seg.heap)
        if depth >= MAX_DEPTH:
            x, y = self.names[k]
            raise CertificationError(f"no usable distance bound for the pair {x!r}–{y!r}: bisection reached depth "
                                     f"{MAX_DEPTH}")
        tm = 0.5 * (ta + tb)
        if tm not in seg.points:
            seg.points[tm] = self.kernel.point(seg.qa + tm * seg.dq)
        seg.depth = max(seg.depth, depth + 1)
        return k, ta, tm, tb, ea, self.kernel.eta(k, seg.points[tm]), eb, depth + 1, 0.5 * (tb - ta) * seg.lam[k]

    def _step(self, seg: _Segment) -> None:
        """Bisect the segment's first entry for its pair."""
        k, ta, tm, tb, ea, em, eb, depth, half = self._bisect(seg)
        if em is None:
            seg.status, seg.witness = False, (tm, seg.points[tm].q, k)
            return
        seg.add(k, ta, tm, half, ea, em, depth)
        seg.add(k, tm, tb, half, em, eb, depth)
        seg.status = True if not seg.heap else None

    def check_segment(self, a: np.ndarray, b: np.ndarray) -> SegmentResult:
        r = self.check_path([a, b])
        return SegmentResult(r.free, r.t, r.q, r.pair, r.distance_bound, r.clearance_bound, r.stats, r.inconclusive,
                             r.t_free)

    def check_path(self, qs) -> PathResult:
        start, n = self._begin(), len(qs) - 1
        if n == 0:  # a single configuration: the first pair within its margin there
            p = self.kernel.point(qs[0])
            k = next((k for k in range(len(self.names)) if self.kernel.eta(k, p) is None), None)
            if k is None:
                return PathResult(True, stats=self._stats(start, 0))
            return PathResult(False, None, None, qs[0].copy(), self.names[k], self.kernel.margins[k], (),
                              self._stats(start, 0))
        spent = self._budget(start[0])
        flip = [qs[i + 1].tobytes() < qs[i].tobytes() for i in range(n)]
        first: dict = {}
        alias = [first.setdefault((qs[i + f].tobytes(), qs[i + 1 - f].tobytes()), i) for i, f in enumerate(flip)]
        segs: list[_Segment | None] = [None] * n
        for i in range(n):
            if alias[i] == i:
                if spent():
                    return self._inconclusive(segs, alias, flip, start)
                segs[i] = self._start(qs[i + flip[i]], qs[i + 1 - flip[i]])
                if segs[i].status is False:
                    return self._collision(i, segs, flip, start)
        segs = [segs[alias[i]] for i in range(n)]
        queue = [(s.heap[0][0], i) for i, s in enumerate(segs) if alias[i] == i and s.status is None]
        heapq.heapify(queue)
        while queue:
            if spent():
                return self._inconclusive(segs, alias, flip, start)
            _, i = heapq.heappop(queue)
            self._step(segs[i])
            if segs[i].status is False:
                return self._collision(i, segs, flip, start)
            if segs[i].status is None:
                heapq.heappush(queue, (segs[i].heap[0][0], i))
        self.last_covers = [_oriented(s.covers, f) for s, f in zip(segs, flip)]
        return PathResult(True, segment_status=(True,) * n, stats=self._stats(start, max(s.depth for s in segs)),
                          clearance_bound=min(s.clearance for s in segs))

    def _collision(self, i: int, segs, flip, start) -> PathResult:
        seg, (t, q, k) = segs[i], segs[i].witness
        status = tuple(True if s is not None and s.status is True else (False if s is seg else None) for s in segs)
        return PathResult(False, i, 1.0 - t if flip[i] else t, np.array(q), self.names[k], self.kernel.margins[k],
                          status, self._stats(start, max(s.depth for s in segs if s is not None)))

    def _inconclusive(self, segs, alias, flip, start) -> PathResult:
        """The budget ran out between two units: the proven part of the path (module docstring)."""
        states = [segs[i] if segs[i] is not None else segs[alias[i]] for i in range(len(segs))]
        status = tuple(True if s is not None and s.status is True else None for s in states)
        i = status.index(None)
        s, t_free = states[i], 0.0
        if s is not None:  # entries: (−deficit, pair, ta, tb, ...)
            t_free = 1.0 - max(e[3] for e in s.heap) if flip[i] else min(e[2] for e in s.heap)
        depth = max((s.depth for s in states if s is not None), default=0)
        return PathResult(False, i, segment_status=status, stats=self._stats(start, depth), inconclusive=True,
                          t_free=t_free)

    def last_free(self, a: np.ndarray, b: np.ndarray, tol: float) -> LastFreeResult:
        start, names, kernel = self._begin(), self.names, self.kernel
        seg = self._segment(a, b, left_to_right=True)
        ea = kernel.etas(seg.points[0.0])
        if None in ea:
            k = ea.index(None)
            col = SegmentResult(False, 0.0, a.copy(), names[k], kernel.margins[k], None, self._stats(start, 0))
            return LastFreeResult(None, None, col, col.stats)
        witness, t_hit, t_free = None, math.inf, None
        for k in range(len(names)):
            eb = kernel.eta(k, seg.points[1.0])
            if eb is None:
                t_hit, witness = 1.0, witness or (1.0, b, k)
            seg.add(k, 0.0, 1.0, seg.lam[k], ea[k], eb, 0)
        while seg.heap:
            ta = seg.heap[0][2]
            if ta >= t_hit:
                heapq.heappop(seg.heap)
            elif t_hit - ta <= tol:
                t_free = ta  # everything left of ta is covered; a witness lies within tol
                break
            else:
                k, ta, tm, tb, e0, em, e1, depth, half = self._bisect(seg)
                if em is None and tm < t_hit:
                    t_hit, witness = tm, (tm, seg.points[tm].q, k)
                seg.add(k, ta, tm, half, e0, em, depth)
                if em is not None and tm < t_hit:
                    seg.add(k, tm, tb, half, em, e1, depth)
        if t_free is None:
            # The entry ending at a witness is never covered, so with a witness the loop ends at
            # the tolerance test; 0.0 is the safe answer should that ever not hold.
            t_free = 1.0 if witness is None else 0.0
        stats, col, covers = self._stats(start, seg.depth), None, seg.covers
        if witness is not None:
            t, q, k = witness
            col = SegmentResult(False, t, np.array(q), names[k], kernel.margins[k], None, stats)
            covers = [c for c in covers if c[1] < t_free]  # the rest proves nothing claimed here
        return LastFreeResult(t_free, a + t_free * seg.dq, col, stats, np.array(covers, dtype=float).reshape(-1, 8))

    def clear_cache(self) -> None:
        """Nothing to forget: the spec keeps nothing between calls."""


def _oriented(covers: list, flip: bool) -> np.ndarray:
    """A segment's covered entries in path orientation (the segment was checked the other way)."""
    c = np.array(covers, dtype=float).reshape(-1, 8)
    if flip and len(c):
        c[:, 1], c[:, 2] = 1.0 - c[:, 2], 1.0 - c[:, 1]
        c[:, 6], c[:, 7] = c[:, 7].copy(), c[:, 6].copy()  # ref_t is −1 (global λ): unchanged
    return c
