"""The paper's algorithm in plain Python: the tests' second opinion, and ``backend="python"``.

Read this to see what the compiled core (``ompl_exact/_core``) does, without its speed-ups
(capsule bounds, probes, adaptive break distances, threads):

* **segment** ``[qa, qb]`` (paper §3.1): every pair starts with one entry spanning the segment
  unless the certificate (:mod:`ompl_exact.certificate`) holds with the endpoint bounds. An
  uncovered entry is split at its midpoint for that pair only — η there, a pair within its margin
  ends the check with a witness — and the halves go back into the queue. One queue per segment
  ordered by decreasing non-covered length; empty queue = proven free.
* **path** (§3.4): a second queue over the undecided segments, keyed by each segment's first
  entry, so the most suspicious sub-segment of the whole path is refined first. Segment states
  and vertex bounds are kept between calls in bounded LRU maps (a rejected path's undecided
  segments resume later; exact functions of the configurations, so caching never changes a
  verdict).
* **last_free**: entries left to right; the leftmost open entry's start bounds the free prefix,
  and the covered entries left of it prove that prefix (a certificate's witness carries them).
* **work budget** (``max_pair_queries``, ``max_seconds``): looked at before each unit of work — a
  new segment's set-up (its two vertices' bounds: at most 2·P pair queries for P pairs), a
  bisection step (one query) — the first unit of a call always running. When spent, the check
  is *inconclusive*: the segments proven free, the first one not proven, and its prefix
  ``[0, min ta]`` over its open entries, covered for every pair (canonical orientation; for a
  segment the path runs the other way, ``[max tb, 1]``, i.e. ``1 − max tb`` in path
  orientation). The queues stay cached: the next call resumes them.

λ comes from :class:`~ompl_exact.motion.MotionBounds`, η from coal's collision traversal with the
settings of :mod:`ompl_exact.distance`. Where coal's value is no bound the kernel takes coal's exact
distance; if that is unusable too it raises :class:`~ompl_exact.errors.CertificationError`.
Assumption stated there: coal's Python bindings do not report GJK's convergence, so this backend
assumes it (the compiled core checks every leaf).

Failure atomicity: a step computes its entry's bound before taking the entry out of the queue and
sets ``busy`` while it changes the queue; a state found busy is dropped, never resumed. The kernel
records which point its placements hold only once they are complete. A spent work budget ends a
call only between units, where no state is busy.

Threads: everything mutable belongs to this engine; the world's one Pinocchio ``Data`` is used
only through its locked ``_place_into`` / ``_collide_all``.
"""

from __future__ import annotations

import heapq
import math
import time
from collections import OrderedDict

import coal
import numpy as np
import pinocchio as pin

from .certificate import COVER_SLACK, clearance_lower_bound, non_covered_length
from .distance import ROUNDING_SLACK, UNBOUNDED, eta_from_bound, make_request
from .errors import CertificationError
from .geometry import is_mesh
from .motion import MotionBounds
from .results import CheckStats, LastFreeResult, PathResult, SegmentResult
from .settings import PairSettings

__all__ = ["ReferenceEngine", "Point", "ReferenceKernel"]

#: Bisection depth beyond which a pair is deemed to have no usable bound (λ halved 60 times).
MAX_DEPTH = 60


class Point:
    """A configuration on a segment with its lazily filled coal transforms (one per body)."""

    __slots__ = ("q", "tfs")

    def __init__(self, q: np.ndarray, template: list):
        self.q = q
        self.tfs = template.copy()


class ReferenceKernel:
    """η queries for a world's pairs: forward kinematics, one coal traversal per (pair, point).

    Mesh–mesh pairs go through ``pin.computeCollision`` (placements stay in C++); pairs with a
    primitive call coal directly with our request, whose ``distance_upper_bound`` is +inf
    (Pinocchio's override would make GJK stop at the first separating plane: valid but useless
    bounds).
    """

    def __init__(self, world, margins, break_distance: float):
        self.model = world.model
        self.geometry_model = world.collision_model
        self._world = world
        pairs = world.pair_indices
        self.pair_bodies = pairs
        requests = [make_request(float(m), break_distance) for m in margins]
        self.margins = [float(r.security_margin) for r in requests]
        self._tols = [float(r.gjk_tolerance) for r in requests]
        self.geometry_data = world._make_geometry_data()
        for k, req in enumerate(requests):
            gd_req = self.geometry_data.collisionRequests[k]
            gd_req.security_margin = req.security_margin
            gd_req.break_distance = req.break_distance
        results = [self.geometry_data.collisionResults[k] for k in range(len(pairs))]  # ~2 µs per lookup
        self._static_data = world._make_geometry_data()
        for k, m in enumerate(self.margins):
            self._static_data.collisionRequests[k].security_margin = m
        self._static_results = [self._static_data.collisionResults[k] for k in range(len(pairs))]
        geoms = [go.geometry for go in self.geometry_model.geometryObjects]
        self._geoms = geoms
        self._pair = []  # (via_pinocchio, a, b, functor, request, result, margin, tol)
        for k, (i, j) in enumerate(pairs):
            if is_mesh(geoms[i]) and is_mesh(geoms[j]):
                self._pair.append((True, i, j, None, None, results[k], self.margins[k], self._tols[k]))
            else:
                self._pair.append((False, i, j, coal.ComputeCollision(geoms[i], geoms[j]), requests[k],
                                   coal.CollisionResult(), self.margins[k], self._tols[k]))
        self._template: list = [None] * len(geoms)  # static bodies: their transform, once
        world._place_into(pin.neutral(self.model), self.geometry_data)
        for g, go in enumerate(self.geometry_model.geometryObjects):
            if go.parentJoint == 0:
                self._template[g] = coal.Transform3s(self.geometry_data.oMg[g])
        self._place_into = world._place_into
        self._collide_all = world._collide_all
        self._fk_point: Point | None = None
        self._distance_request = coal.DistanceRequest()
        self._distance_result = coal.DistanceResult()
        self.pair_queries = self.fk_evaluations = self.points_created = self.fallbacks = 0

    def point(self, q: np.ndarray) -> Point:
        self.points_created += 1
        return Point(q, self._template)

    def _place(self, point: Point) -> None:
        self._fk_point = None  # until the placements are complete (an exception may intervene)
        self._place_into(point.q, self.geometry_data)
        self._fk_point = point
        self.fk_evaluations += 1

    def _transform(self, point: Point, body: int) -> coal.Transform3s:
        if self._fk_point is not point:
            self._place(point)
        tf = coal.Transform3s(self.geometry_data.oMg[body])
        point.tfs[body] = tf
        return tf

    def eta(self, k: int, point: Point) -> float | None:
        """Lower bound η [m] on pair ``k``'s distance at ``point``; ``None`` = within its margin."""
        via_pin, a, b, functor, request, res, margin, tol = self._pair[k]
        if via_pin:
            if self._fk_point is not point:
                self._place(point)
            pin.computeCollision(self.geometry_model, self.geometry_data, k)  # clears the result
        else:
            tfs = point.tfs
            ta = tfs[a] if tfs[a] is not None else self._transform(point, a)
            tb = tfs[b] if tfs[b] is not None else self._transform(point, b)
            res.clear()  # a stale contact would make the query return at once
            functor(ta, tb, request, res)
        self.pair_queries += 1
        if res.isCollision():
            return None
        eta = eta_from_bound(res.distance_lower_bound, margin, tol)
        if eta is UNBOUNDED:
            return self._exact_fallback(k, point, margin, tol)
        return eta

    def _exact_fallback(self, k: int, point: Point, margin: float, tol: float) -> float | None:
        """η from coal's exact distance when the traversal's value was no bound. The distance
        query returns the norm of a point of the Minkowski difference (≥ the true distance), so
        ``d <= margin`` is a real (pseudo-)collision; otherwise the same slack as η."""
        self.fallbacks += 1
        a, b = self.pair_bodies[k]
        ta = point.tfs[a] if point.tfs[a] is not None else self._transform(point, a)
        tb = point.tfs[b] if point.tfs[b] is not None else self._transform(point, b)
        d = self._exact_distance(a, b, ta, tb)
        if not -1e12 < d < 1e12:  # NaN too
            names = [self.geometry_model.geometryObjects[i].name for i in (a, b)]
            raise CertificationError(
                f"coal returned no usable distance bound for the pair {names[0]!r}–{names[1]!r} at "
                f"q = {np.array2string(np.asarray(point.q), precision=6)} (collision traversal and exact "
                f"distance both gave {d!r}); nothing can be proven here")
        if d <= margin:
            return None
        return max(0.0, d - tol * (1.0 + d) - ROUNDING_SLACK)

    def _exact_distance(self, a: int, b: int, ta: coal.Transform3s, tb: coal.Transform3s) -> float:
        res = self._distance_result
        res.clear()
        coal.distance(self._geoms[a], ta, self._geoms[b], tb, self._distance_request, res)
        return float(res.min_distance)

    def static(self, q: np.ndarray) -> int | None:
        """First pair within its margin at ``q`` (one C++ call over all pairs), or ``None``."""
        self.fk_evaluations += 1
        if not self._collide_all(q, self._static_data):
            return None
        return next(k for k, r in enumerate(self._static_results) if r.isCollision())

    def etas(self, point: Point) -> list[float | None]:
        return [self.eta(k, point) for k in range(len(self._pair))]


class _Segment:
    """One segment's queue. Entries ``(-deficit, pair, ta, tb, η_a, η_b, point_a, point_b,
    depth)``; ``(pair, ta)`` is unique, so comparisons never reach the points (deterministic)."""

    __slots__ = ("qa", "dq", "lam", "heap", "points", "status", "witness", "clearance", "max_depth", "busy",
                 "covers")

    def __init__(self, qa, qb, lam, record: bool = False):
        self.qa, self.dq, self.lam = qa, qb - qa, lam
        #: With ``record``: the covered entries ``(pair, ta, tb, λ, ref_t, ref_len, η_a, η_b)``
        #: (global λ: ref_t = −1, ref_len = 1), the material of a certificate.
        self.covers: list | None = [] if record else None
        self.heap: list = []
        self.points: dict[float, Point] = {}
        self.status: bool | None = None  # True free, False collision, None undecided
        self.witness = None              # (t, q, pair, margin)
        self.clearance = math.inf
        self.max_depth = 0
        self.busy = False

    def start(self, pa: Point, pb: Point, etas_a: list, etas_b: list, strict2) -> None:
        self.points[0.0], self.points[1.0] = pa, pb
        heap, clearance = [], math.inf
        for k, (ea, eb) in enumerate(zip(etas_a, etas_b)):
            nc = non_covered_length(self.lam[k], ea, eb, 0.5 * strict2[k])
            if nc < -COVER_SLACK:
                clearance = min(clearance, clearance_lower_bound(self.lam[k], ea, eb))
                if self.covers is not None:
                    self.covers.append((k, 0.0, 1.0, self.lam[k], -1.0, 1.0, ea, eb))
            else:
                heap.append((-nc, k, 0.0, 1.0, ea, eb, pa, pb, 0))
        heapq.heapify(heap)
        self.heap, self.clearance = heap, clearance
        self.status = True if not heap else None

    def top(self) -> float:
        return -self.heap[0][0]

    def step(self, kernel: ReferenceKernel, strict2) -> bool | None:
        """Refine the first entry; the new status (True free, False collision, None undecided)."""
        _, k, ta, tb, ea, eb, pa, pb, depth = self.heap[0]  # peek: popped once its bound is known
        if depth >= MAX_DEPTH:
            a, b = kernel.pair_bodies[k]
            names = [kernel.geometry_model.geometryObjects[i].name for i in (a, b)]
            raise CertificationError(f"no usable distance bound for the pair {names[0]!r}–{names[1]!r}: "
                                     f"bisection reached depth {MAX_DEPTH}")
        tm = 0.5 * (ta + tb)
        pm = self.points.get(tm)
        if pm is None:
            pm = self.points[tm] = kernel.point(self.qa + tm * self.dq)
        em = kernel.eta(k, pm)
        half, s = 0.5 * (tb - ta) * self.lam[k], 0.5 * strict2[k]
        self.busy = True
        heapq.heappop(self.heap)
        self.max_depth = max(self.max_depth, depth + 1)
        if em is None:
            self.status, self.witness = False, (tm, pm.q, k, kernel.margins[k])
        else:
            for lo, hi, e0, e1, p0, p1 in ((ta, tm, ea, em, pa, pm), (tm, tb, em, eb, pm, pb)):
                nc = non_covered_length(half, e0, e1, s)
                if nc < -COVER_SLACK:
                    self.clearance = min(self.clearance, clearance_lower_bound(half, e0, e1))
                    if self.covers is not None:
                        self.covers.append((k, lo, hi, half, -1.0, 1.0, e0, e1))
                else:
                    heapq.heappush(self.heap, (-nc, k, lo, hi, e0, e1, p0, p1, depth + 1))
            if not self.heap:
                self.status = True
        self.busy = False
        return self.status


class _Budget:
    """The work budget of one call: :meth:`spent` is asked before each unit of work; the first
    unit always runs (so every call gets further and repeated calls end)."""

    __slots__ = ("kernel", "start", "max_queries", "deadline", "units")

    def __init__(self, kernel: ReferenceKernel, max_queries: int | None, max_seconds: float | None):
        self.kernel, self.start, self.max_queries = kernel, kernel.pair_queries, max_queries
        self.deadline = None if max_seconds is None else time.perf_counter() + max_seconds
        self.units = 0

    def spent(self) -> bool:
        if self.max_queries is None and self.deadline is None:
            return False
        self.units += 1
        if self.units == 1:
            return False
        if self.max_queries is not None and self.kernel.pair_queries - self.start >= self.max_queries:
            return True
        return self.deadline is not None and time.perf_counter() >= self.deadline


class _Vertex:
    __slots__ = ("point", "etas", "hit")

    def __init__(self, point, etas, hit):
        self.point, self.etas, self.hit = point, etas, hit


class ReferenceEngine:
    """The plain algorithm for one world and one setting (see the module docstring).

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        settings: per-pair margins (:func:`ompl_exact.settings.pair_settings`).
        break_distance: coal traversal break distance [m].
        cache_size: segment states kept between calls (vertices: twice as many; 0 = none).
        record: keep the covered entries (certificates).
        max_pair_queries, max_seconds: work budget per call (pair queries; wall time [s]; None =
            unlimited), see the module docstring.
    """

    def __init__(self, world, settings: PairSettings, break_distance: float, cache_size: int = 0,
                 record: bool = False, max_pair_queries: int | None = None, max_seconds: float | None = None):
        self.settings = settings
        self.max_pair_queries, self.max_seconds = max_pair_queries, max_seconds
        #: With ``record``: after a free ``check_path``, per segment (path orientation) an array
        #: (n, 8) of covered entries ``pair, ta, tb, λ, ref_t, ref_len, η_a, η_b`` (certificates).
        self.record = bool(record)
        self.last_covers: list[np.ndarray] | None = None
        self.kernel = ReferenceKernel(world, settings.margins, break_distance)
        self.bounds = MotionBounds.from_world(world)
        self.cache_size = int(cache_size)
        self._segments: OrderedDict[tuple[bytes, bytes], _Segment] = OrderedDict()
        self._vertices: OrderedDict[bytes, _Vertex] = OrderedDict()
        self.cache_hits = 0

    # ------------------------------------------------------------------ queries
    def _counters(self) -> tuple[int, int, int]:
        k = self.kernel
        return k.pair_queries, k.fk_evaluations, k.points_created

    def _stats(self, start, depth: int) -> CheckStats:
        q, f, p = self._counters()
        return CheckStats(q - start[0], f - start[1], p - start[2], depth, 0, 0, 0)

    def static_check(self, q: np.ndarray) -> int | None:
        return self.kernel.static(q)

    def check_segment(self, a: np.ndarray, b: np.ndarray) -> SegmentResult:
        r = self.check_path([a, b])
        if r.free:
            return SegmentResult(True, clearance_bound=r.clearance_bound, stats=r.stats)
        if r.inconclusive:
            return SegmentResult(False, stats=r.stats, inconclusive=True, t_free=r.t_free)
        return SegmentResult(False, r.t, r.q, r.pair, r.distance_bound, None, r.stats)

    def check_path(self, qs: list[np.ndarray]) -> PathResult:
        start = self._counters()
        names = self.settings.names
        n_seg = len(qs) - 1
        if n_seg == 0:
            k = self.static_check(qs[0])
            if k is None:
                return PathResult(True, stats=self._stats(start, 0))
            return PathResult(False, None, None, qs[0].copy(), names[k], self.kernel.margins[k], (),
                              self._stats(start, 0))
        budget = _Budget(self.kernel, self.max_pair_queries, self.max_seconds)
        status: list[bool | None] = [None] * n_seg
        keys = [self._key(qs[i], qs[i + 1]) for i in range(n_seg)]
        segs: list[_Segment | None] = [None] * n_seg
        reused = 0
        for i, (key, flip) in enumerate(keys):  # cached states first: a known collision ends it
            seg = self._segments.get(key)
            if seg is None:
                continue
            if seg.busy:  # interrupted mid-step by an earlier call: its queue may miss an entry
                del self._segments[key]
                continue
            self._segments.move_to_end(key)
            self.cache_hits += 1
            reused += 1
            segs[i] = seg
            if seg.status is False:
                return self._collision(i, seg, flip, status, segs, start, reused)
        # A segment repeated within the path (either direction) is one state.
        first_of: dict = {}
        alias = [first_of.setdefault(key, i) for i, (key, _) in enumerate(keys)]
        for i in range(n_seg):
            if segs[i] is None and alias[i] == i:
                if budget.spent():
                    return self._inconclusive(keys, segs, alias, status, start, reused)
                key, flip = keys[i]
                a, b = (qs[i + 1], qs[i]) if flip else (qs[i], qs[i + 1])  # canonical orientation
                va, vb = self._vertex(a), self._vertex(b)
                for v, t in ((va, 0.0), (vb, 1.0)):
                    if v.hit is not None:
                        status[i] = False
                        t_path = 1.0 - t if flip else t
                        return PathResult(False, i, t_path, v.point.q.copy(), names[v.hit], self.kernel.margins[v.hit],
                                          tuple(status), self._stats(start, 0), reused)
                seg = _Segment(a, b, self.bounds.pair_bounds(a, b).tolist(), self.record)
                seg.start(va.point, vb.point, va.etas, vb.etas, self.settings.strict2)
                self._store(key, seg)
                segs[i] = seg
        for i in range(n_seg):
            segs[i] = segs[alias[i]]
        heap = [(-segs[i].top(), i) for i in range(n_seg) if segs[i].status is None and alias[i] == i]
        heapq.heapify(heap)
        while heap:
            if budget.spent():
                return self._inconclusive(keys, segs, alias, status, start, reused)
            _, i = heapq.heappop(heap)
            st = segs[i].step(self.kernel, self.settings.strict2)
            if st is False:
                return self._collision(i, segs[i], keys[i][1], status, segs, start, reused)
            if st is None:
                heapq.heappush(heap, (-segs[i].top(), i))
        depth = max(s.max_depth for s in segs)
        if self.record:
            self.last_covers = [self._oriented(segs[i].covers, keys[i][1]) for i in range(n_seg)]
        return PathResult(True, segment_status=(True,) * n_seg, stats=self._stats(start, depth), reused=reused,
                          clearance_bound=min(s.clearance for s in segs))

    @staticmethod
    def _oriented(covers, flip: bool) -> np.ndarray:
        """A segment's covered entries in path orientation (states are stored canonically)."""
        c = np.array(covers if covers is not None else [], dtype=float).reshape(-1, 8)
        if flip and len(c):
            c = c.copy()
            c[:, 1], c[:, 2] = 1.0 - c[:, 2], 1.0 - c[:, 1]
            c[:, 4] = np.where(c[:, 4] < 0.0, c[:, 4], 1.0 - c[:, 4])
            c[:, 6], c[:, 7] = c[:, 7].copy(), c[:, 6].copy()
        return c

    def last_free(self, a: np.ndarray, b: np.ndarray, tol: float) -> LastFreeResult:
        k_, names, strict2 = self.kernel, self.settings.names, self.settings.strict2
        start = self._counters()
        pa, pb = k_.point(a), k_.point(b)
        ea = []
        for k in range(len(names)):
            e = k_.eta(k, pa)
            if e is None:
                col = SegmentResult(False, 0.0, a.copy(), names[k], k_.margins[k], None, self._stats(start, 0))
                return LastFreeResult(None, None, col, col.stats)
            ea.append(e)
        eb = k_.etas(pb)
        lam = self.bounds.pair_bounds(a, b).tolist()
        dq = b - a
        points = {0.0: pa, 1.0: pb}
        witness, t_hit, heap = None, math.inf, []
        covers = []  # the covered entries (global λ), the material of a witness's free prefix
        for k in range(len(names)):
            if eb[k] is None:
                t_hit, witness = 1.0, witness or (1.0, b, k)
                heap.append((0.0, -math.inf, k, 1.0, ea[k], None, 0))
            elif non_covered_length(lam[k], ea[k], eb[k], 0.5 * strict2[k]) >= -COVER_SLACK:
                heap.append((0.0, -non_covered_length(lam[k], ea[k], eb[k], 0.5 * strict2[k]), k, 1.0, ea[k], eb[k], 0))
            else:
                covers.append((k, 0.0, 1.0, lam[k], -1.0, 1.0, ea[k], eb[k]))
        heapq.heapify(heap)
        depth_max, t_free = 0, None
        while heap:
            ta, _, k, tb, e_a, e_b, depth = heap[0]
            if ta >= t_hit:
                heapq.heappop(heap)
                continue
            if t_hit - ta <= tol:
                t_free = ta  # everything left of ta is covered; a witness lies within tol
                break
            if depth >= MAX_DEPTH:
                raise CertificationError(f"no usable distance bound for the pair {names[k]}: bisection reached "
                                         f"depth {MAX_DEPTH}")
            tm = 0.5 * (ta + tb)
            pm = points.get(tm)
            if pm is None:
                pm = points[tm] = k_.point(a + tm * dq)
            em = k_.eta(k, pm)
            heapq.heappop(heap)
            depth_max = max(depth_max, depth + 1)
            half, s = 0.5 * (tb - ta) * lam[k], 0.5 * strict2[k]
            if em is None:
                if tm < t_hit:
                    t_hit, witness = tm, (tm, pm.q, k)
                heapq.heappush(heap, (ta, -math.inf, k, tm, e_a, None, depth + 1))
                continue
            nc = non_covered_length(half, e_a, em, s)
            if nc >= -COVER_SLACK:
                heapq.heappush(heap, (ta, -nc, k, tm, e_a, em, depth + 1))
            else:
                covers.append((k, ta, tm, half, -1.0, 1.0, e_a, em))
            if tm < t_hit:
                nc = math.inf if e_b is None else non_covered_length(half, em, e_b, s)
                if nc >= -COVER_SLACK:
                    heapq.heappush(heap, (tm, -nc, k, tb, em, e_b, depth + 1))
                else:
                    covers.append((k, tm, tb, half, -1.0, 1.0, em, e_b))
        if t_free is None:
            # The entry ending at a witness is never covered, so with a witness the loop ends at
            # the tolerance test; 0.0 is the safe answer should that ever not hold.
            t_free = 1.0 if witness is None else 0.0
        stats = self._stats(start, depth_max)
        col = None
        if witness is not None:
            t, q, k = witness
            col = SegmentResult(False, t, np.array(q), names[k], k_.margins[k], None, stats)
            covers = [c for c in covers if c[1] < t_free]  # the rest proves nothing claimed here
        return LastFreeResult(t_free, a + t_free * dq, col, stats, np.array(covers, dtype=float).reshape(-1, 8))

    def clear_cache(self) -> None:
        self._segments.clear()
        self._vertices.clear()

    # ------------------------------------------------------------------ internals
    @staticmethod
    def _key(qa: np.ndarray, qb: np.ndarray) -> tuple[tuple[bytes, bytes], bool]:
        ka, kb = qa.tobytes(), qb.tobytes()
        flip = kb < ka
        return ((kb, ka) if flip else (ka, kb)), flip

    def _vertex(self, q: np.ndarray) -> _Vertex:
        key = q.tobytes()
        v = self._vertices.get(key)
        if v is not None:
            self._vertices.move_to_end(key)
            return v
        point = self.kernel.point(q)
        etas, hit = [], None
        for k in range(len(self.settings.names)):
            e = self.kernel.eta(k, point)
            if e is None:
                hit = k
                break
            etas.append(e)
        v = _Vertex(point, etas, hit)
        if self.cache_size:  # stored once complete
            self._vertices[key] = v
            while len(self._vertices) > 2 * self.cache_size:
                self._vertices.popitem(last=False)
        return v

    def _store(self, key, seg: _Segment) -> None:
        if self.cache_size:
            self._segments[key] = seg
            while len(self._segments) > self.cache_size:
                self._segments.popitem(last=False)

    def _inconclusive(self, keys, segs, alias, status, start, reused) -> PathResult:
        """The budget ran out between two units: the proven part of the path (module docstring)."""
        first = None
        for j in range(len(segs)):
            s = segs[j] if segs[j] is not None else segs[alias[j]]  # aliases may not be resolved yet
            if s is not None and s.status is True:
                status[j] = True
            elif first is None:
                first = j
        s = segs[first] if segs[first] is not None else segs[alias[first]]
        t_free = 0.0
        if s is not None and s.status is None and s.heap:
            # heap entries: (-deficit, pair, ta, tb, ...)
            t_free = 1.0 - max(e[3] for e in s.heap) if keys[first][1] else min(e[2] for e in s.heap)
        depth = max((x.max_depth for x in segs if x is not None), default=0)
        return PathResult(False, first, segment_status=tuple(status), stats=self._stats(start, depth), reused=reused,
                          inconclusive=True, t_free=t_free)

    def _collision(self, i, seg, flip, status, segs, start, reused) -> PathResult:
        for j, other in enumerate(segs):  # proven parts of the path, and every copy of this one
            if other is not None and other.status is True:
                status[j] = True
            elif other is seg:
                status[j] = False
        t, q, k, margin = seg.witness
        depth = max((s.max_depth for s in segs if s is not None), default=0)
        return PathResult(False, i, 1.0 - t if flip else t, np.array(q), self.settings.names[k], margin,
                          tuple(status), self._stats(start, depth), reused)
