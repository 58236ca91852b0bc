"""What a check returns: verdicts, witnesses, clearance bounds and work counters.

Shared by both backends (the compiled core and the Python reference), so a result says the same
thing whichever computed it. Distances in [m]; ``t`` is the segment parameter in [0, 1].

A verdict is one of three (:attr:`SegmentResult.verdict`, :attr:`PathResult.verdict`):
``"free"`` (proven), ``"collision"`` (a witness), or ``"inconclusive"`` — the checker's work
budget (:class:`~ompl_exact.settings.CheckerConfig`, ``max_pair_queries`` / ``max_seconds``) ran
out first. ``bool(result)`` is True only for ``"free"``. An inconclusive result reports the
proven-free prefix: on ``[0, t_free]`` (segment parameter, the segment's own orientation) every
pair's certificate (★) holds on every sub-segment — the same proof a free verdict gives for the
whole segment, with the checker's clearance semantics — and nothing is claimed beyond it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["CheckStats", "SegmentResult", "LastFreeResult", "PathResult"]


@dataclass(frozen=True)
class CheckStats:
    """Work done by one check (counted by the backend that did it; the two count differently).

    Attributes:
        pair_queries: coal traversals (η queries and static tests) — one per pair per evaluated
            configuration at most.
        capsule_bounds: queries answered by a body-capsule bound without coal (compiled core).
        fk_evaluations: configurations whose kinematics were computed.
        points: configurations created (endpoints included).
        max_depth: deepest bisection level reached (0 = only the endpoints).
        probes: static all-pair tests done before the bisection.
        unbounded: queries where coal gave no bound (GJK did not converge, NaN), even when
            retried, and η = 0 was used instead (both backends).
    """

    pair_queries: int = 0
    fk_evaluations: int = 0
    points: int = 0
    max_depth: int = 0
    probes: int = 0
    capsule_bounds: int = 0
    unbounded: int = 0

    def __add__(self, other: "CheckStats") -> "CheckStats":
        return CheckStats(self.pair_queries + other.pair_queries, self.fk_evaluations + other.fk_evaluations,
                          self.points + other.points, max(self.max_depth, other.max_depth),
                          self.probes + other.probes, self.capsule_bounds + other.capsule_bounds,
                          self.unbounded + other.unbounded)


@dataclass(frozen=True)
class SegmentResult:
    """Verdict on one segment.

    Attributes:
        free: True = proven collision-free (with the checker's clearance semantics).
        inconclusive: True = the work budget ran out before a proof or a witness (``free`` is
            then False and there is no witness: ``t``, ``q``, ``pair`` are None).
        t_free: when inconclusive, the largest ``t`` such that ``[0, t]`` is proven free for every
            pair (module docstring); 0.0 when nothing is proven. None otherwise.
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
    inconclusive: bool = False
    t_free: float | None = None

    def __bool__(self) -> bool:
        return self.free

    @property
    def verdict(self) -> str:
        """``"free"``, ``"collision"`` or ``"inconclusive"``."""
        return "free" if self.free else ("inconclusive" if self.inconclusive else "collision")


@dataclass(frozen=True)
class LastFreeResult:
    """Result of :meth:`~ompl_exact.SegmentChecker.last_free`.

    Attributes:
        t_free: largest ``t`` found such that ``[0, t]`` is proven free (``None`` if ``qa`` itself
            collides); 1.0 when the whole segment is free.
        q_free: configuration at ``t_free``.
        collision: the witness found beyond ``t_free`` (``None`` when the segment is free).
        stats: work counters.
        covers: the covered entries that prove ``[0, t_free]`` free for every pair, an (n, 8)
            array ``pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b`` (λ [m] the global motion bound:
            ``ref_t = −1``, ``ref_len = 1``; η [m]); with a collision only the entries starting
            before ``t_free``; empty when ``t_free`` is ``None``.
    """

    t_free: float | None
    q_free: np.ndarray | None
    collision: SegmentResult | None
    stats: CheckStats
    covers: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))


@dataclass(frozen=True)
class PathResult:
    """Verdict on a path.

    Attributes:
        free: True = every segment proven free.
        inconclusive: True = the work budget ran out before every segment was proven free and
            before any collision was found (``free`` False, no witness: ``t``, ``q``, ``pair``
            None).
        segment: on collision, index of the colliding segment (segment ``i`` joins vertices
            ``i`` and ``i+1``); a colliding vertex ``i > 0`` is reported as segment ``i−1`` at t = 1.
            When inconclusive, the first segment not proven free: segments ``0 .. segment−1`` are
            proven free.
        t_free: when inconclusive, the proven-free prefix ``[0, t_free]`` of segment ``segment``
            (its parameter in path orientation, 0 = vertex ``segment``; every pair covered on it,
            module docstring); 0.0 when nothing of it is proven. None otherwise. So the path is
            proven free from its start up to that point.
        t: on collision, parameter of the witness within that segment, in [0, 1].
        q: on collision, the witness configuration.
        pair: on collision, the two body names.
        distance_bound: on collision, upper bound [m] on the pair's distance at ``q`` (its margin).
        segment_status: per segment, True (proven free), False (colliding) or None (undecided;
            when inconclusive every segment not proven free, ``segment`` the first of them).
        stats: work counters of this call.
        reused: number of segments whose verdict or partial queue came from the cache.
        clearance_bound: when free, a lower bound [m] on every pair's distance along the path.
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
    clearance_bound: float | None = None
    inconclusive: bool = False
    t_free: float | None = None

    def __bool__(self) -> bool:
        return self.free

    @property
    def verdict(self) -> str:
        """``"free"``, ``"collision"`` or ``"inconclusive"``."""
        return "free" if self.free else ("inconclusive" if self.inconclusive else "collision")
