"""Discrete path checking at a fixed c-space resolution: the baseline of the paper (§2, §4.1–4.2).

:class:`DiscretePathChecker` is what SBL (Sánchez & Latombe) and OMPL's DiscreteMotionValidator do:
static collision checks at bisection points until every sub-segment is shorter than ε. It has the
same interface as :class:`~ompl_exact.PathChecker` (``check(path) -> PathResult``) so a planner can
swap one for the other, and nothing else differs between A-SBL and its SBL baseline.

**It is not exact.** A configuration between two checked points is never looked at: a thin
obstacle that the robot passes through between two samples less than ε apart in c-space is
missed, and the segment is reported free. The error can be made unlikely by decreasing ε, at a
cost that grows like 1/ε, and a suitable ε depends on the scene (paper §4.2). Use
:class:`~ompl_exact.PathChecker` when the answer must be a proof.

Algorithm (paper §3.4 first paragraph, and [22]):

* every vertex of the path is checked first (static check, ``world.static_checker(clearance)``:
  a configuration is accepted when every pair is farther apart than ``max(clearance, 10 µm)`` —
  the state validity checker :func:`~ompl_exact.make_setup` installs, which OMPL's
  DiscreteMotionValidator calls);
* sub-segments of *all* segments of the path share one priority queue ordered by c-space length,
  longest first: a segment that collides is usually caught before much work is spent on the others
  (the prior probability of collision grows with length);
* a sub-segment is accepted once its c-space length (Euclidean, OMPL's RealVector metric) is at
  most ``ε = resolution × maximum extent of the joint-limit box``; otherwise its midpoint is checked
  and the two halves go back into the queue. ``resolution`` has the meaning of OMPL's state validity
  checking resolution (0.01 is OMPL's default), so consecutive checked configurations are never
  farther apart than ε, as with OMPL's DiscreteMotionValidator;
* ``resolution = 0`` bisects until a collision is found: only meaningful for segments known to
  collide (paper §4.1, "Simple (ε = 0)"). A segment still undecided after ``max_depth`` levels
  raises :class:`~ompl_exact.InvalidArgumentError`.

Work is kept between calls like the exact checker does: verdicts and the pending sub-segments of
undecided segments are cached by the endpoints' exact bytes (a segment and its reverse share one
entry), and vertex verdicts are cached too. Caching never changes a verdict.

Statistics: ``CheckStats.points`` and ``fk_evaluations`` count static checks (one forward
kinematics each); ``pair_queries`` stays 0 because a static check is one C++ call over all pairs
that stops at the first collision — its pair count is not observable from Python.
"""

from __future__ import annotations

import heapq
import math
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from .checker import CheckStats
from .errors import EmptyPathError, InvalidArgumentError, WorldChangedError
from .path import PathResult

__all__ = ["DiscretePathChecker", "DEFAULT_MAX_DEPTH", "max_extent"]

#: Bisection depth cap used with ``resolution = 0`` (2^-60 of a segment is below float resolution
#: of most configurations anyway).
DEFAULT_MAX_DEPTH = 60


def max_extent(world) -> float:
    """Euclidean diagonal of the joint-limit box (OMPL's ``getMaximumExtent`` for the RealVector space)."""
    return float(np.linalg.norm(world.upper - world.lower))


class _DSeg:
    """Bisection state of one segment: pending sub-intervals (ta, tb) and the verdict."""

    __slots__ = ("qa", "qb", "dq", "length", "pending", "status", "witness", "depth")

    def __init__(self, qa: np.ndarray, qb: np.ndarray):
        self.qa, self.qb = qa, qb
        self.dq = qb - qa
        self.length = float(np.linalg.norm(self.dq))
        self.pending: list[tuple[float, float, int]] = [(0.0, 1.0, 0)]   # (ta, tb, depth)
        self.status: bool | None = None
        if self.length == 0.0:                    # both endpoints are the same, checked vertex
            self.pending, self.status = [], True
        self.witness: tuple[float, np.ndarray] | None = None            # (t, q) in this orientation
        self.depth = 0


class DiscretePathChecker:
    """Fixed-resolution (non-exact) path checker with the interface of :class:`PathChecker`.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        resolution: fraction of the maximum extent (>= 0, <= 1); ε = resolution × extent.
        clearance: δ in [m] (>= 0) demanded at every checked configuration (0: contact at the
            10 µm floor). Says nothing about the configurations between samples.
        cache_size: segments kept in the cache (>= 0; 0 disables caching).
        max_depth: bisection depth cap for ``resolution = 0`` (1..200).

    Attributes:
        epsilon: ε in c-space units (rad / m).
        extent: maximum extent of the joint-limit box.
        static_checks: total static checks done by this checker.

    Not thread-safe (it owns Pinocchio data through the static checker).
    """

    def __init__(self, world, resolution: float = 0.01, *, clearance: float = 0.0, cache_size: int = 1024,
                 max_depth: int = DEFAULT_MAX_DEPTH):
        if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) \
                or not math.isfinite(resolution) or not 0 <= resolution <= 1:
            raise InvalidArgumentError(
                f"resolution must be a number in [0, 1] (fraction of the maximum extent), got {resolution!r}")
        if not isinstance(cache_size, int) or isinstance(cache_size, bool) or cache_size < 0:
            raise InvalidArgumentError(f"cache_size must be an integer >= 0, got {cache_size!r}")
        if not isinstance(max_depth, int) or isinstance(max_depth, bool) or not 1 <= max_depth <= 200:
            raise InvalidArgumentError(f"max_depth must be an integer in [1, 200], got {max_depth!r}")
        self.world = world
        self.resolution = float(resolution)
        self.extent = max_extent(world)
        self.epsilon = self.resolution * self.extent
        self.cache_size = cache_size
        self.max_depth = max_depth
        self._static = world.static_checker(clearance)       # validates clearance
        self.clearance = float(clearance)
        self._revision = world.revision
        self._segments: OrderedDict[tuple[bytes, bytes], _DSeg] = OrderedDict()
        self._vertices: OrderedDict[bytes, bool] = OrderedDict()
        self.static_checks = 0
        self.cache_hits = 0

    def __repr__(self) -> str:
        return (f"DiscretePathChecker(resolution={self.resolution}, epsilon={self.epsilon:.4g}, "
                f"clearance={self.clearance})")

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return self.world.pairs

    def clear_cache(self) -> None:
        """Forget cached segment states and vertex verdicts."""
        self._segments.clear()
        self._vertices.clear()

    def check_segment(self, qa: object, qb: object) -> PathResult:
        """Shorthand for ``check([qa, qb])``."""
        return self.check([qa, qb])

    # ------------------------------------------------------------------ the check
    def check(self, path: Sequence[object]) -> PathResult:
        """Check every segment of ``path`` down to ε, or return the first collision found.

        ``free=True`` means no checked configuration collides — *not* a proof (module docstring).

        Raises:
            EmptyPathError: no configuration given.
            InvalidConfigurationError: a configuration is malformed or outside the limits.
            WorldChangedError: the world was modified after the checker was built.
            InvalidArgumentError: ``resolution = 0`` and a segment shows no collision within
                ``max_depth`` bisection levels.
        """
        if self.world.revision != self._revision:
            raise WorldChangedError("the CollisionWorld changed after this checker was built; build a new checker")
        if path is None or len(path) == 0:
            raise EmptyPathError("a path needs at least one configuration, got none")
        qs = self.world.validate_path(path)
        n_seg = len(qs) - 1
        status: list[bool | None] = [None] * n_seg
        checks0 = self.static_checks
        depth = 0

        for i, q in enumerate(qs):
            if not self._vertex(q):
                seg = None if n_seg == 0 else (0 if i == 0 else i - 1)
                t = None if seg is None else (0.0 if i == 0 else 1.0)
                if seg is not None:
                    status[seg] = False
                return PathResult(False, seg, t, q.copy(), None, None, tuple(status), self._stats(checks0, 0), 0)

        segs: list[_DSeg] = []
        flips: list[bool] = []
        reused = 0
        heap: list = []
        first: dict[int, int] = {}          # a segment repeated in the path is queued once
        for i in range(n_seg):
            seg, flip, hit = self._segment(qs[i], qs[i + 1])
            reused += hit
            segs.append(seg)
            flips.append(flip)
            if seg.status is False:
                return self._collision(i, seg, flip, status, checks0, reused, segs, heap)
            if seg.status is True:
                status[i] = True
                continue
            if id(seg) in first:
                continue
            first[id(seg)] = i
            for ta, tb, d in seg.pending:
                heap.append((-(tb - ta) * seg.length, i, ta, tb, d))
            seg.pending = []
        heapq.heapify(heap)
        remaining = [0] * n_seg
        for _, i, _, _, _ in heap:
            remaining[i] += 1

        eps = self.epsilon
        while heap:
            neg_len, i, ta, tb, d = heapq.heappop(heap)
            seg = segs[i]
            if -neg_len <= eps and eps > 0.0:
                remaining[i] -= 1
                if remaining[i] == 0:
                    seg.status = True
                    status[i] = True
                continue
            if d >= self.max_depth:
                # Only reachable with resolution 0 (ε > 0 stops at log2(length/ε) levels).
                seg.pending.append((ta, tb, d))
                self._park(heap, segs)
                raise InvalidArgumentError(
                    f"resolution=0 found no collision on segment {i} within {self.max_depth} bisection "
                    "levels; resolution=0 is only meant for segments known to collide (use resolution > 0)")
            tm = 0.5 * (ta + tb)
            qm = seg.qa + tm * seg.dq
            self.static_checks += 1
            d += 1
            if d > seg.depth:
                seg.depth = d
            depth = max(depth, d)
            if not self._static(qm):
                seg.status = False
                seg.witness = (tm, qm)
                return self._collision(i, seg, flips[i], status, checks0, reused, segs, heap)
            half = -0.5 * neg_len
            heapq.heappush(heap, (-half, i, ta, tm, d))
            heapq.heappush(heap, (-half, i, tm, tb, d))
            remaining[i] += 1
        status = [s.status for s in segs]
        return PathResult(True, segment_status=tuple(status), stats=self._stats(checks0, depth), reused=reused)

    # ------------------------------------------------------------------ internals
    def _stats(self, checks0: int, depth: int) -> CheckStats:
        n = self.static_checks - checks0
        return CheckStats(0, n, n, depth)

    def _park(self, heap: list, segs: list[_DSeg]) -> None:
        """Return the queue's leftovers to their segments (kept for the next call)."""
        for _, i, ta, tb, d in heap:
            if segs[i].status is None:
                segs[i].pending.append((ta, tb, d))
        heap.clear()

    def _collision(self, i, seg, flip, status, checks0, reused, segs, heap) -> PathResult:
        self._park(heap, segs)
        status[i] = False
        t, q = seg.witness
        depth = max((s.depth for s in segs), default=0)
        return PathResult(False, i, 1.0 - t if flip else t, np.array(q), None, None, tuple(status),
                          self._stats(checks0, depth), reused)

    def _vertex(self, q: np.ndarray) -> bool:
        key = q.tobytes()
        v = self._vertices.get(key)
        if v is not None:
            self._vertices.move_to_end(key)
            return v
        self.static_checks += 1
        v = bool(self._static(q))
        if self.cache_size:
            self._vertices[key] = v
            while len(self._vertices) > 2 * self.cache_size:
                self._vertices.popitem(last=False)
        return v

    def _segment(self, qa: np.ndarray, qb: np.ndarray) -> tuple[_DSeg, bool, int]:
        ka, kb = qa.tobytes(), qb.tobytes()
        flip = kb < ka
        key = (kb, ka) if flip else (ka, kb)
        seg = self._segments.get(key)
        if seg is not None:
            self._segments.move_to_end(key)
            self.cache_hits += 1
            return seg, flip, 1
        seg = _DSeg(qb, qa) if flip else _DSeg(qa, qb)
        if self.cache_size:
            self._segments[key] = seg
            while len(self._segments) > self.cache_size:
                self._segments.popitem(last=False)
        return seg, flip, 0
