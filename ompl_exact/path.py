"""Exact path checker: two levels of priority queues across a multi-segment path (paper §3.4).

Each segment keeps the queue of :mod:`ompl_exact.checker`. A path-level queue holds one entry per
undecided segment, keyed by the non-covered length of that segment's first entry, so the checker
always refines the most suspicious sub-segment *of the whole path* and a colliding segment is
usually found before much work is spent proving the others free.

Work is kept between calls, keyed by the segment's endpoint configurations (exact bytes; the
segment and its reverse share one entry):

* segments left undecided when a path is rejected keep their queues: a later path sharing the
  segment resumes them instead of starting over (paper §3.4, last paragraph);
* segments proven free or colliding keep their verdicts;
* per-vertex distance bounds are cached too (milestones appear in many candidate paths).

Both caches are bounded LRU maps (``cache_size`` segments, ``2 × cache_size`` vertices). Cached
values are exact functions of the configurations, so caching never changes a verdict — only the
amount of work (and hence the statistics) of later calls.

Failure atomicity: a call that raises (a kernel error, a KeyboardInterrupt) leaves every cached
state either as it was or marked ``busy`` (interrupted mid-step, see ``checker._Segment``); a busy
state is dropped when next looked up, so no later call resumes a queue missing an interval.
New states and vertex bounds enter the caches only once complete.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
import heapq
from dataclasses import dataclass, field

import numpy as np

from ._exclusive import ExclusiveUse, exclusive
from .checker import CheckerConfig, CheckStats, _Engine, _Segment, resolve_backend
from .distance import DEFAULT_BREAK_DISTANCE
from .errors import EmptyPathError, InvalidArgumentError

__all__ = ["PathChecker", "PathResult"]


@dataclass(frozen=True)
class PathResult:
    """Verdict on a path.

    Attributes:
        free: True = every segment proven free.
        segment: on collision, index of the colliding segment (segment ``i`` joins vertices
            ``i`` and ``i+1``); a colliding vertex ``i > 0`` is reported as segment ``i−1`` at t = 1.
        t: on collision, parameter of the witness within that segment, in [0, 1].
        q: on collision, the witness configuration.
        pair: on collision, the two body names.
        distance_bound: on collision, upper bound [m] on the pair's distance at ``q`` (its margin).
        segment_status: per segment, True (proven free), False (colliding) or None (undecided).
        stats: work counters of this call.
        reused: number of segments whose verdict or partial queue came from the cache.
    """

    free: bool
    segment: int | None = None
    t: float | None = None
    q: np.ndarray | None = None
    pair: tuple[str, str] | None = None
    distance_bound: float | None = None
    segment_status: tuple[bool | None, ...] = ()
    stats: CheckStats = field(default_factory=CheckStats)
    reused: int = 0

    def __bool__(self) -> bool:
        return self.free


class _Vertex:
    __slots__ = ("point", "etas", "hit")

    def __init__(self, point, etas, hit):
        self.point, self.etas, self.hit = point, etas, hit


class PathChecker:
    """Exact checker for piecewise-linear paths with cross-call caching (see module docstring).

    Args:
        world: the :class:`~ompl_exact.world.CollisionWorld`.
        clearance, strict, pair_clearance, break_distance, probe_depth, probe_resolution: as for
            :class:`SegmentChecker`; probes run level by level across all new segments of the
            path, longest first.
        cache_size: number of segments whose state is kept (>= 0; 0 disables caching).
        backend: ``"auto"``, ``"python"`` or ``"native"`` (see :data:`ompl_exact.checker.BACKENDS`).

    Threads: one call at a time; a concurrent call from another thread raises
    :class:`~ompl_exact.errors.ConcurrentUseError` (use one checker per thread).
    """

    def __init__(self, world, clearance: float = 1e-3, *, strict: bool = False,
                 pair_clearance: Mapping[tuple[str, str], float] | None = None,
                 break_distance: float = DEFAULT_BREAK_DISTANCE, probe_depth: int = 4, probe_resolution: float = 0.01,
                 cache_size: int = 1024, backend: str = "auto"):
        if not isinstance(cache_size, int) or isinstance(cache_size, bool) or cache_size < 0:
            raise InvalidArgumentError(f"cache_size must be an integer >= 0, got {cache_size!r}")
        self.config = CheckerConfig(clearance, strict, dict(pair_clearance or {}), break_distance, probe_depth,
                                    probe_resolution)
        self._engine = _Engine(world, self.config)
        self.world = world
        self.cache_size = cache_size
        self._segments: OrderedDict[tuple[bytes, bytes], _Segment] = OrderedDict()
        self._vertices: OrderedDict[bytes, _Vertex] = OrderedDict()
        self.cache_hits = 0
        self._native = resolve_backend(backend, world, self._engine, cache_size)
        self._exclusive = ExclusiveUse("PathChecker")

    @property
    def backend(self) -> str:
        """The implementation in use: ``"native"`` or ``"python"``."""
        return "native" if self._native is not None else "python"

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(self._engine.pair_names)

    @exclusive
    def clear_cache(self) -> None:
        """Forget all cached segment states and vertex bounds."""
        self._segments.clear()
        self._vertices.clear()
        if self._native is not None:
            self._native.clear_cache()

    def check_segment(self, qa: object, qb: object) -> PathResult:
        """Shorthand for ``check([qa, qb])`` (uses and feeds the caches)."""
        return self.check([qa, qb])

    @exclusive
    def check(self, path: Sequence[object]) -> PathResult:
        """Prove every segment of ``path`` free, or return the first collision found.

        Args:
            path: sequence of configurations (at least one).

        Raises:
            EmptyPathError: no configuration given.
            InvalidConfigurationError: a configuration is malformed or outside the limits.
        """
        eng = self._engine
        eng.ensure_current()
        if path is None or len(path) == 0:
            raise EmptyPathError("a path needs at least one configuration, got none")
        qs = [self.world.validate(q, f"path[{i}]") for i, q in enumerate(path)]
        if self._native is not None:
            return self._native.check_path(qs)
        return self._check(qs)

    def _check(self, qs: list[np.ndarray]) -> PathResult:
        eng = self._engine
        start = eng.counters()
        n_seg = len(qs) - 1
        status: list[bool | None] = [None] * n_seg
        if n_seg == 0:  # a single configuration: a static check
            v = self._vertex(qs[0])
            if v.hit is None:
                return PathResult(True, stats=eng.stats_since(start, 0))
            return PathResult(False, None, None, qs[0].copy(), eng.pair_names[v.hit],
                              eng.kernel.margins[v.hit], (), eng.stats_since(start, 0), 0)

        # Cached segments first: a known collision ends the check at once.
        segs: list[_Segment | None] = [None] * n_seg
        keys = [self._cache_key(qs[i], qs[i + 1]) for i in range(n_seg)]
        flipped = [flip for _, flip in keys]
        reused = 0
        for i in range(n_seg):
            key, flip = keys[i]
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
                return self._collision(i, seg, flip, status, start, reused, segs)
            if seg.status is True:
                status[i] = True
        # A segment repeated within the path (same endpoints, either direction) is one state:
        # later occurrences alias the first and never enter the queues themselves.
        first_of: dict[tuple[bytes, bytes], int] = {}
        alias = list(range(n_seg))
        for i in range(n_seg):
            alias[i] = first_of.setdefault(keys[i][0], i)
        fresh = [i for i in range(n_seg) if segs[i] is None and alias[i] == i]

        # Probes on new segments: level by level, longest segments first (the most likely to
        # collide), so a "fat" collision anywhere on the path is found before any bound.
        probed: dict[int, dict] = {i: {} for i in fresh}
        lengths = {i: float(np.linalg.norm(qs[i + 1] - qs[i])) for i in fresh}
        levels = {i: eng.probe_levels(lengths[i]) for i in fresh}
        by_length = sorted(fresh, key=lambda i: -lengths[i])
        for level, level_ts in enumerate(self._probe_levels()):
            for i in by_length:
                if level >= levels[i]:
                    continue
                pts, hit = eng.probe(qs[i], qs[i + 1] - qs[i], level_ts)
                probed[i].update(pts)
                if hit is not None:
                    t, q, k = hit
                    status[i] = False
                    self._remember_collision(qs[i], qs[i + 1], t, q, k)
                    return PathResult(False, i, t, np.array(q), eng.pair_names[k], eng.kernel.margins[k],
                                      tuple(status), eng.stats_since(start, 0), reused)

        # Distance bounds at the vertices of new segments, then their queues.
        verts: dict[int, _Vertex] = {}
        for i in fresh:
            for j, t in ((i, 0.0), (i + 1, 1.0)):
                if j not in verts:
                    verts[j] = self._vertex(qs[j])
                v = verts[j]
                if v.hit is not None:
                    status[i] = False
                    return PathResult(False, i, t, qs[j].copy(), eng.pair_names[v.hit],
                                      eng.kernel.margins[v.hit], tuple(status), eng.stats_since(start, 0), reused)
            segs[i] = self._new_segment(qs[i], qs[i + 1], verts[i], verts[i + 1], probed[i])
        for i in range(n_seg):
            if segs[i] is None:  # a repeat of a new segment: share its state
                segs[i] = segs[alias[i]]
            if segs[i].status is True:
                status[i] = True

        # The path queue: one entry per undecided segment state, keyed by its first entry.
        path_heap = [(-segs[i].top(), i) for i in range(n_seg) if segs[i].status is None and alias[i] == i]
        heapq.heapify(path_heap)
        while path_heap:
            _, i = heapq.heappop(path_heap)
            seg = segs[i]
            st = seg.step(eng)
            if st is False:
                return self._collision(i, seg, flipped[i], status, start, reused, segs)
            if st is None:
                heapq.heappush(path_heap, (-seg.top(), i))
        for i in range(n_seg):
            if segs[i].status is True:
                status[i] = True
        depth = max((s.max_depth for s in segs if s is not None), default=0)
        return PathResult(True, segment_status=tuple(status), stats=eng.stats_since(start, depth), reused=reused)

    # ------------------------------------------------------------------ internals
    def _collision(self, i, seg, flip, status, start, reused, segs) -> PathResult:
        eng = self._engine
        for j, other in enumerate(segs):  # proven parts of the path, and every copy of this segment
            if other is not None and other.status is True:
                status[j] = True
            elif other is seg:
                status[j] = False
        status[i] = False
        t, q, k, margin = seg.witness
        depth = max((s.max_depth for s in segs if s is not None), default=0)
        return PathResult(False, i, 1.0 - t if flip else t, np.array(q), eng.pair_names[k], margin,
                          tuple(status), eng.stats_since(start, depth), reused)

    def _vertex(self, q: np.ndarray) -> _Vertex:
        key = q.tobytes()
        v = self._vertices.get(key)
        if v is not None:
            self._vertices.move_to_end(key)
            return v
        kernel = self._engine.kernel
        point = kernel.point(q)
        etas, hit = [], None
        for k in range(self._engine.n_pairs):
            e = kernel.eta(k, point)
            if e is None:
                hit = k
                break
            etas.append(e)
        v = _Vertex(point, etas, hit)
        if self.cache_size:
            self._vertices[key] = v
            while len(self._vertices) > 2 * self.cache_size:
                self._vertices.popitem(last=False)
        return v

    def _store(self, key, seg: _Segment) -> None:
        if self.cache_size:
            self._segments[key] = seg
            while len(self._segments) > self.cache_size:
                self._segments.popitem(last=False)

    def _remember_collision(self, qa, qb, t, q, k) -> None:
        key, flip = self._cache_key(qa, qb)
        margin = self._engine.kernel.margins[k]
        if flip:
            self._store(key, _Segment.collided(qb, qa, (1.0 - t, q, k, margin)))
        else:
            self._store(key, _Segment.collided(qa, qb, (t, q, k, margin)))

    def _probe_levels(self) -> list[tuple[float, ...]]:
        ts = self._engine.probe_ts
        levels, i, n = [], 0, 1
        while i < len(ts):
            levels.append(ts[i:i + n])
            i += n
            n *= 2
        return levels

    @staticmethod
    def _cache_key(qa: np.ndarray, qb: np.ndarray) -> tuple[tuple[bytes, bytes], bool]:
        ka, kb = qa.tobytes(), qb.tobytes()
        flip = kb < ka
        return ((kb, ka) if flip else (ka, kb)), flip

    def _new_segment(self, qa, qb, va: _Vertex, vb: _Vertex, probed: dict) -> _Segment:
        """A fresh segment state, stored in canonical orientation (see :meth:`_cache_key`)."""
        key, flip = self._cache_key(qa, qb)
        if flip:
            qa, qb, va, vb = qb, qa, vb, va
            probed = {1.0 - t: p for t, p in probed.items()}
        seg = _Segment(self._engine, qa, qb, va.point, vb.point, probed)
        seg.start(self._engine, va.etas, vb.etas)
        self._store(key, seg)
        return seg
