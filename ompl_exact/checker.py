"""Exact segment checker: adaptive per-pair bisection in one priority queue (paper §3.1, §3.4).

For a straight segment ``[qa, qb]`` every collision pair starts with one entry spanning the whole
segment. An entry ``[ta, tb]`` of pair ``k`` is *covered* when the certificate of
:mod:`ompl_exact.certificate` holds for it; otherwise its midpoint is evaluated for that pair only
— a collision (or pseudo-collision, distance below the pair's margin) ends the check with a
witness — and the two halves go back into the queue. All pairs share one queue ordered by
decreasing non-covered length, so close, fast-moving pairs are refined first and collisions
surface early. Forward kinematics is shared by all pairs at a bisection point (midpoints are the
same for every pair, §3.1 Fig. 4(a)). When the queue is empty the segment is proven free.

Clearance semantics (``clearance`` = δ in [m]):

* default (paper §3.1): configurations evaluated during bisection must be ≥ δ from collision, and
  the segment is proven collision-free. Between evaluated configurations the distance may dip
  below δ. δ is floored at :data:`~ompl_exact.distance.MIN_MARGIN` (10 µm).
* ``strict=True`` (paper §5, eq. 3): the whole segment is proven to keep every pair more than δ
  apart. Evaluated configurations closer than ``δ + MIN_MARGIN`` are reported as collisions (the
  extra 10 µm guarantees that the bisection terminates).

Termination: a free evaluated configuration has η ≥ margin − 2·gjk_tol > 0, so an entry is covered
once its λ drops below a fixed positive amount; λ halves at each level, so the depth is bounded by
``log2(λ_segment / MIN_MARGIN)`` (≈ 20 levels for a 10 m sweep).
"""

from __future__ import annotations

import heapq
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ._exclusive import ExclusiveUse, exclusive
from ._kernel import Point, PythonKernel
from .distance import DEFAULT_BREAK_DISTANCE, MIN_MARGIN
from .errors import InvalidArgumentError, OmplExactError, UnknownNameError, WorldChangedError
from .motion import MotionBounds

__all__ = ["SegmentChecker", "SegmentResult", "LastFreeResult", "CheckStats", "CheckerConfig", "BACKENDS"]

_log = logging.getLogger("ompl_exact")

#: Implementations of the checkers: ``"python"`` (this module, the readable reference),
#: ``"native"`` (:mod:`ompl_exact.native`, the same algorithm compiled; identical verdicts,
#: witnesses and statistics except ``fk_evaluations``), ``"auto"`` (native when it builds and
#: supports the world's geometry, else Python; ``OMPL_EXACT_BACKEND=python`` forces Python).
BACKENDS = ("auto", "python", "native")


def resolve_backend(backend: str, world, engine: "_Engine", cache_size: int):
    """The native engine to delegate to, or None for the Python reference."""
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    if backend == "python":
        return None
    from . import native  # imported lazily: it compiles on first use
    if backend == "native":
        return native.NativeEngine(world, engine.config, cache_size, engine=engine)
    if not native.available():
        return None
    try:
        return native.NativeEngine(world, engine.config, cache_size, engine=engine)
    except OmplExactError as exc:  # e.g. a geometry type the compiled engine does not rebuild
        _log.info("ompl_exact: using the Python checker for this world (%s)", exc)
        return None


@dataclass(frozen=True)
class CheckStats:
    """Work done by one check.

    Attributes:
        pair_queries: coal collision-traversal queries (one per pair per evaluated configuration).
        fk_evaluations: forward-kinematics evaluations.
        points: distinct configurations evaluated (endpoints included).
        max_depth: deepest bisection level reached (0 = only the endpoints).
        probes: static all-pair tests done before the bisection (see ``probe_depth``).
    """

    pair_queries: int = 0
    fk_evaluations: int = 0
    points: int = 0
    max_depth: int = 0
    probes: int = 0

    def __add__(self, other: "CheckStats") -> "CheckStats":
        return CheckStats(self.pair_queries + other.pair_queries, self.fk_evaluations + other.fk_evaluations,
                          self.points + other.points, max(self.max_depth, other.max_depth),
                          self.probes + other.probes)


@dataclass(frozen=True)
class SegmentResult:
    """Verdict on one segment.

    Attributes:
        free: True = proven collision-free (with the checker's clearance semantics).
        t: on collision, the segment parameter of the witness in [0, 1] (0 = ``qa``).
        q: on collision, the witness configuration.
        pair: on collision, the two body names.
        distance_bound: on collision, an upper bound [m] on the pair's distance at ``q`` (the
            margin used: the pair collides or is closer than this).
        clearance_bound: when free, a lower bound [m] on the distance of every pair along the
            whole segment (from the covered entries, ``(η_a + η_b − λ)/2``; may be small).
        stats: work counters.
    """

    free: bool
    t: float | None = None
    q: np.ndarray | None = None
    pair: tuple[str, str] | None = None
    distance_bound: float | None = None
    clearance_bound: float | None = None
    stats: CheckStats = field(default_factory=CheckStats)

    def __bool__(self) -> bool:
        return self.free


@dataclass(frozen=True)
class LastFreeResult:
    """Result of :meth:`SegmentChecker.last_free`.

    Attributes:
        t_free: largest ``t`` found such that ``[0, t]`` is proven free (``None`` if ``qa`` itself
            collides); 1.0 when the whole segment is free.
        q_free: configuration at ``t_free``.
        collision: the witness found beyond ``t_free`` (``None`` when the segment is free).
        stats: work counters.
    """

    t_free: float | None
    q_free: np.ndarray | None
    collision: SegmentResult | None
    stats: CheckStats


@dataclass(frozen=True)
class CheckerConfig:
    """Settings shared by the segment and path checkers.

    Attributes:
        clearance: δ in [m] (>= 0), see the module docstring.
        strict: guarantee the clearance along the whole segment (paper eq. 3).
        pair_clearance: per-pair δ overrides {(body_a, body_b): δ [m]}, order-insensitive.
        break_distance: coal traversal break distance [m] (>= 0): tighter η when larger, slower on fine meshes.
        probe_depth: before computing any bound, test the first ``2**probe_depth − 1`` bisection
            points of the segment (t = 1/2, then 1/4 and 3/4, ...) with one static all-pair
            call each (0..8; 0 disables). Colliding segments are mostly caught there, at the
            cost of a few static checks on free ones. A collision found there is a real
            witness (a pair within its margin), so exactness is unaffected.
        probe_resolution: probes stop at the level where their spacing along the segment drops
            below this fraction of the joint-limit box's diagonal (the metric of OMPL's state
            validity checking resolution; 0 = always ``probe_depth`` levels). Short segments —
            a planner's edges — then get few or no probes.
    """

    clearance: float = 1e-3
    strict: bool = False
    pair_clearance: Mapping[tuple[str, str], float] = field(default_factory=dict)
    break_distance: float = DEFAULT_BREAK_DISTANCE
    probe_depth: int = 4
    probe_resolution: float = 0.01

    def __post_init__(self) -> None:
        for name, v in [("clearance", self.clearance), ("break_distance", self.break_distance)]:
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
                raise InvalidArgumentError(f"{name} must be a finite number >= 0 [m], got {v!r}")
        if not isinstance(self.strict, bool):
            raise InvalidArgumentError(f"strict must be True or False, got {self.strict!r}")
        if not isinstance(self.probe_depth, int) or isinstance(self.probe_depth, bool) or not 0 <= self.probe_depth <= 8:
            raise InvalidArgumentError(f"probe_depth must be an integer in [0, 8], got {self.probe_depth!r}")
        r = self.probe_resolution
        if not isinstance(r, (int, float)) or isinstance(r, bool) or not math.isfinite(r) or not 0 <= r <= 1:
            raise InvalidArgumentError(f"probe_resolution must be in [0, 1], got {r!r}")
        for key, v in dict(self.pair_clearance).items():
            if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(s, str) for s in key)):
                raise InvalidArgumentError(f"pair_clearance keys must be (body_a, body_b) name pairs, got {key!r}")
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise InvalidArgumentError(f"pair_clearance[{key}] must be a finite number >= 0 [m], got {v!r}")


def probe_parameters(depth: int) -> tuple[float, ...]:
    """Bisection points of the first ``depth`` levels in bisection order: 1/2, 1/4, 3/4, 1/8, ..."""
    out = []
    for level in range(1, depth + 1):
        n = 2 ** level
        out += [i / n for i in range(1, n, 2)]
    return tuple(out)


class _Engine:
    """Per-pair margins, λ weights and the kernel for one world snapshot (shared by checkers)."""

    def __init__(self, world, config: CheckerConfig):
        self.world = world
        self.revision = world.revision
        self.config = config
        names = world.pairs
        delta = np.full(len(names), float(config.clearance))
        index = {frozenset(p): k for k, p in enumerate(names)}
        for key, v in dict(config.pair_clearance).items():
            k = index.get(frozenset(key))
            if k is None:
                raise UnknownNameError("collision pair", key, [f"{a}|{b}" for a, b in names])
            delta[k] = float(v)
        if config.strict:
            margins = delta + MIN_MARGIN
            self.s2 = [2.0 * d for d in delta]
        else:
            margins = np.maximum(delta, MIN_MARGIN)
            self.s2 = [0.0] * len(names)
        self.pair_names = names
        self.kernel = PythonKernel(world, margins, config.break_distance)
        self.bounds = MotionBounds.from_world(world)
        self.n_pairs = len(names)

        self.probe_ts = probe_parameters(config.probe_depth)
        # Spacing below which no further probe level is added [rad or m, c-space length].
        self.probe_spacing = float(config.probe_resolution) * float(np.linalg.norm(world.upper - world.lower))

    def probe_levels(self, length: float) -> int:
        """Probe levels for a segment of c-space ``length``: up to ``probe_depth``, and none
        beyond the level whose spacing ``length / 2**level`` reaches the probe spacing."""
        depth, spacing = self.config.probe_depth, self.probe_spacing
        if spacing <= 0.0:
            return depth
        levels = 0
        while levels < depth and length > spacing * 2.0 ** levels:
            levels += 1
        return levels

    def counters(self) -> tuple[int, int, int, int]:
        k = self.kernel
        return k.pair_queries, k.fk_evaluations, k.points_created, k.probes

    def stats_since(self, start: tuple[int, int, int, int], depth: int) -> CheckStats:
        q, f, p, pr = self.counters()
        return CheckStats(q - start[0], f - start[1], p - start[2], depth, pr - start[3])

    def probe(self, qa: np.ndarray, dq: np.ndarray, ts: tuple[float, ...]) -> tuple[dict, tuple | None]:
        """Probe points of a segment: ({t: Point}, None) or (points, (t, q, pair)) on a hit."""
        kernel = self.kernel
        points = {}
        for t in ts:
            p = kernel.point(qa + t * dq)
            points[t] = p
            k = kernel.probe(p)
            if k is not None:
                return points, (t, p.q, k)
        return points, None

    def ensure_current(self) -> None:
        if self.world.revision != self.revision:
            raise WorldChangedError(
                "the CollisionWorld changed after this checker was built; build a new checker")


class _Segment:
    """Bisection state of one segment: its queue, evaluated points and verdict.

    Entries are tuples ``(-nc, pair, ta, tb, eta_a, eta_b, point_a, point_b, depth)``; ``(pair, ta)``
    is unique per segment, so tuple comparison never reaches the Point objects (deterministic).

    Failure atomicity: :meth:`step` computes the bound of the first entry *before* taking it out
    of the queue, so an exception from the kernel leaves the state as it was; and it sets
    ``busy`` while it changes the queue, so a state interrupted there (a KeyboardInterrupt can
    land between any two bytecodes) is recognisable and must be discarded, never resumed.
    """

    __slots__ = ("qa", "qb", "dq", "lam", "heap", "points", "pa", "pb", "status", "witness",
                 "clearance", "max_depth", "started", "break_cap", "busy")

    def __init__(self, engine: _Engine, qa: np.ndarray, qb: np.ndarray, pa: Point, pb: Point,
                 points: dict[float, Point] | None = None):
        self.qa, self.qb = qa, qb
        self.dq = qb - qa
        self.lam = engine.bounds.pair_bounds(qa, qb).tolist()
        self.heap: list = []
        self.points: dict[float, Point] = dict(points or {})
        self.points[0.0], self.points[1.0] = pa, pb
        self.pa, self.pb = pa, pb
        self.status: bool | None = None       # True free, False collision, None undecided
        self.witness: tuple | None = None     # (t, q, pair, margin)
        self.clearance = math.inf
        self.max_depth = 0
        self.started = False
        self.break_cap = engine.config.break_distance
        self.busy = False

    @classmethod
    def collided(cls, qa: np.ndarray, qb: np.ndarray, witness: tuple) -> "_Segment":
        """A segment already known to collide (e.g. by a probe): only its verdict and witness."""
        seg = cls.__new__(cls)
        seg.qa, seg.qb, seg.dq = qa, qb, qb - qa
        seg.lam, seg.heap, seg.points = [], [], {}
        seg.pa = seg.pb = None
        seg.status, seg.witness = False, witness
        seg.clearance, seg.max_depth, seg.started = math.inf, 0, True
        seg.break_cap = 0.0
        seg.busy = False
        return seg

    def start(self, engine: _Engine, etas_a: list, etas_b: list) -> None:
        """Fill the queue from the endpoint bounds (which must all be free)."""
        s2, lam = engine.s2, self.lam
        heap = self.heap
        clearance = math.inf
        pa, pb = self.pa, self.pb
        for k in range(engine.n_pairs):
            ea, eb = etas_a[k], etas_b[k]
            nc = lam[k] - (ea + eb - s2[k])
            if nc < 0.0:
                c = 0.5 * (ea + eb - lam[k])
                if c < clearance:
                    clearance = c
            else:
                heap.append((-nc, k, 0.0, 1.0, ea, eb, pa, pb, 0))
        heapq.heapify(heap)
        self.clearance = clearance
        self.started = True
        if not heap:
            self.status = True

    def top(self) -> float:
        """Non-covered length of the first entry (−inf when the queue is empty)."""
        return -self.heap[0][0] if self.heap else -math.inf

    def step(self, engine: _Engine) -> bool | None:
        """Process one entry; returns the new status (True free, False collision, None undecided)."""
        kernel, s2, lam = engine.kernel, engine.s2, self.lam
        heap = self.heap
        # Peek: the entry leaves the queue only once its bound is known (see class docstring).
        _, k, ta, tb, ea, eb, pa, pb, depth = heap[0]
        tm = 0.5 * (ta + tb)
        pm = self.points.get(tm)
        if pm is None:
            pm = kernel.point(self.qa + tm * self.dq)
            self.points[tm] = pm
        half = 0.5 * (tb - ta) * lam[k]
        sk = s2[k]
        # Adaptive break distance: the traversal need not refine beyond the bound that covers
        # both halves, η_m > half + s − min(η_a, η_b) (same verdicts, cheaper queries).
        need = half + sk - (ea if ea < eb else eb)
        em = kernel.eta(k, pm, 0.0 if need < 0.0 else (need if need < self.break_cap else self.break_cap))
        self.busy = True
        heapq.heappop(heap)
        depth += 1
        if depth > self.max_depth:
            self.max_depth = depth
        if em is None:
            self.status = False
            self.witness = (tm, pm.q, k, kernel.margins[k])
            self.busy = False
            return False
        nc = half - (ea + em - sk)
        if nc < 0.0:
            c = 0.5 * (ea + em - half)
            if c < self.clearance:
                self.clearance = c
        else:
            heapq.heappush(heap, (-nc, k, ta, tm, ea, em, pa, pm, depth))
        nc = half - (em + eb - sk)
        if nc < 0.0:
            c = 0.5 * (em + eb - half)
            if c < self.clearance:
                self.clearance = c
        else:
            heapq.heappush(heap, (-nc, k, tm, tb, em, eb, pm, pb, depth))
        if not heap:
            self.status = True
        self.busy = False
        return self.status


class SegmentChecker:
    """Exact collision checker for straight c-space segments of a :class:`CollisionWorld`.

    Args:
        world: the world (snapshot taken now; later changes make calls raise).
        clearance: δ in [m]; see the module docstring for both semantics.
        strict: guarantee > δ along the whole segment instead of at evaluated points only.
        pair_clearance: per-pair δ overrides {(body_a, body_b): δ}.
        break_distance: coal traversal break distance [m].
        probe_depth, probe_resolution: static all-pair probes before the bisection (see
            :class:`CheckerConfig`).
        backend: ``"auto"``, ``"python"`` or ``"native"`` (see :data:`BACKENDS`).

    Threads: a checker owns its mutable data and refuses a call while another thread's call is
    running (:class:`~ompl_exact.errors.ConcurrentUseError`); use one checker per thread —
    several checkers of one world may run concurrently.
    """

    def __init__(self, world, clearance: float = 1e-3, *, strict: bool = False,
                 pair_clearance: Mapping[tuple[str, str], float] | None = None,
                 break_distance: float = DEFAULT_BREAK_DISTANCE, probe_depth: int = 4, probe_resolution: float = 0.01,
                 backend: str = "auto"):
        self.config = CheckerConfig(clearance, strict, dict(pair_clearance or {}), break_distance, probe_depth,
                                    probe_resolution)
        self._engine = _Engine(world, self.config)
        self._native = resolve_backend(backend, world, self._engine, 0)
        self.world = world
        self._exclusive = ExclusiveUse("SegmentChecker")

    @property
    def backend(self) -> str:
        """The implementation in use: ``"native"`` or ``"python"``."""
        return "native" if self._native is not None else "python"

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(self._engine.pair_names)

    @property
    def margins(self) -> list[float]:
        """Security margin of each pair in [m] (pseudo-collision threshold at evaluated points)."""
        return list(self._engine.kernel.margins)

    @property
    def bounds(self) -> MotionBounds:
        return self._engine.bounds

    # -------------------------------------------------------------- public API
    @exclusive
    def check(self, qa: object, qb: object) -> SegmentResult:
        """Prove ``[qa, qb]`` free, or return the first collision witness found.

        Raises:
            InvalidConfigurationError: wrong length, NaN/inf, or outside the joint limits.
        """
        self._engine.ensure_current()
        a = self.world.validate(qa, "qa")
        b = self.world.validate(qb, "qb")
        if self._native is not None:
            return self._native.check_segment(a, b)
        return self._check(a, b)

    @exclusive
    def last_free(self, qa: object, qb: object, tolerance: float = 1e-3) -> LastFreeResult:
        """Largest ``t`` with ``[0, t]`` proven free, to within ``tolerance`` (segment parameter).

        Entries are processed left to right (smallest ``ta`` first) instead of by non-covered
        length: when the leftmost open entry starts at ``ta``, ``[0, ta]`` is covered for every
        pair. The search stops once a collision witness lies within ``tolerance`` of that point,
        so the first collision on the segment lies in ``[t_free, t_free + tolerance]``.
        """
        if not (isinstance(tolerance, (int, float)) and 0 < tolerance <= 1):
            raise InvalidArgumentError(f"tolerance must be in (0, 1], got {tolerance!r}")
        self._engine.ensure_current()
        a = self.world.validate(qa, "qa")
        b = self.world.validate(qb, "qb")
        if self._native is not None:
            return self._native.last_free(a, b, float(tolerance))
        return self._last_free(a, b, float(tolerance))

    # -------------------------------------------------------------- internals
    def _counters(self) -> tuple[int, int, int]:
        return self._engine.counters()

    def _stats(self, start: tuple[int, int, int], points: int, depth: int) -> CheckStats:
        return self._engine.stats_since(start, depth)

    def _endpoint(self, point: Point) -> tuple[list, int | None]:
        """η of every pair at an endpoint; stops at the first pair within its margin."""
        kernel = self._engine.kernel
        out = []
        for k in range(self._engine.n_pairs):
            e = kernel.eta(k, point)
            if e is None:
                return out, k
            out.append(e)
        return out, None

    def _collision(self, t: float, q: np.ndarray, k: int, start, points: int, depth: int) -> SegmentResult:
        eng = self._engine
        return SegmentResult(False, t, np.array(q), eng.pair_names[k], eng.kernel.margins[k], None,
                             self._stats(start, points, depth))

    def _check(self, a: np.ndarray, b: np.ndarray) -> SegmentResult:
        eng = self._engine
        start = self._counters()
        kernel = eng.kernel
        dq = b - a
        n_probes = 2 ** eng.probe_levels(float(np.linalg.norm(dq))) - 1
        probed, hit = eng.probe(a, dq, eng.probe_ts[:n_probes])
        if hit is not None:
            t, q, k = hit
            return self._collision(t, q, k, start, 0, 0)
        pa, pb = kernel.point(a), kernel.point(b)
        ea, hit = self._endpoint(pa)
        if hit is not None:
            return self._collision(0.0, a, hit, start, 1, 0)
        eb, hit = self._endpoint(pb)
        if hit is not None:
            return self._collision(1.0, b, hit, start, 2, 0)
        seg = _Segment(eng, a, b, pa, pb, probed)
        seg.start(eng, ea, eb)
        status = seg.status
        while status is None:
            status = seg.step(eng)
        if status is False:
            t, q, k, _ = seg.witness
            return self._collision(t, q, k, start, len(seg.points), seg.max_depth)
        return SegmentResult(True, clearance_bound=seg.clearance,
                             stats=self._stats(start, len(seg.points), seg.max_depth))

    def _last_free(self, a: np.ndarray, b: np.ndarray, tol: float) -> LastFreeResult:
        eng = self._engine
        kernel, s2 = eng.kernel, eng.s2
        start = self._counters()
        pa = kernel.point(a)
        ea, hit = self._endpoint(pa)
        if hit is not None:
            col = self._collision(0.0, a, hit, start, 1, 0)
            return LastFreeResult(None, None, col, col.stats)
        pb = kernel.point(b)
        eb_all = [kernel.eta(k, pb) for k in range(eng.n_pairs)]
        lam = eng.bounds.pair_bounds(a, b).tolist()
        dq = b - a
        points = {0.0: pa, 1.0: pb}
        witness = None          # (t, q, pair)
        t_hit = math.inf
        heap = []
        for k in range(eng.n_pairs):
            eb = eb_all[k]
            if eb is None:
                t_hit, witness = 1.0, witness or (1.0, b, k)
                heap.append((0.0, -math.inf, k, 1.0, ea[k], None, pa, pb, 0))
                continue
            nc = lam[k] - (ea[k] + eb - s2[k])
            if nc >= 0.0:
                heap.append((0.0, -nc, k, 1.0, ea[k], eb, pa, pb, 0))
        heapq.heapify(heap)
        depth_max = 0
        t_free = 1.0
        while heap:
            ta, _, k, tb, e_a, e_b, p_a, p_b, depth = heapq.heappop(heap)
            if ta >= t_hit:
                continue
            if t_hit - ta <= tol:
                t_free = ta  # everything left of ta is covered; a witness lies within tol
                break
            tm = 0.5 * (ta + tb)
            pm = points.get(tm)
            if pm is None:
                pm = kernel.point(a + tm * dq)
                points[tm] = pm
            em = kernel.eta(k, pm)
            depth += 1
            depth_max = max(depth_max, depth)
            half = 0.5 * (tb - ta) * lam[k]
            if em is None:
                if tm < t_hit:
                    t_hit, witness = tm, (tm, pm.q, k)
                heapq.heappush(heap, (ta, -math.inf, k, tm, e_a, None, p_a, pm, depth))
                continue
            nc = half - (e_a + em - s2[k])
            if nc >= 0.0:
                heapq.heappush(heap, (ta, -nc, k, tm, e_a, em, p_a, pm, depth))
            if tm < t_hit:
                nc = math.inf if e_b is None else half - (em + e_b - s2[k])
                if nc >= 0.0:
                    heapq.heappush(heap, (tm, -nc, k, tb, em, e_b, pm, p_b, depth))
        else:
            # The entry ending at a witness is never covered, so with a witness the loop ends
            # at the tolerance test; 0.0 is the safe answer should that ever not hold.
            t_free = 1.0 if witness is None else 0.0
        stats = self._stats(start, len(points), depth_max)
        col = None
        if witness is not None:
            t, q, k = witness
            col = SegmentResult(False, t, np.array(q), eng.pair_names[k], kernel.margins[k], None, stats)
        return LastFreeResult(t_free, a + t_free * dq if t_free is not None else None, col, stats)
