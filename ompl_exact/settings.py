"""Checker settings: the validated configuration and what it means per collision pair.

Clearance semantics (``clearance`` = δ in [m]):

* default (paper §3.1): configurations evaluated during bisection must be ≥ δ from collision, and
  the segment is proven collision-free. Between evaluated configurations the distance may dip
  below δ. δ is floored at :data:`~ompl_exact.distance.MIN_MARGIN` (10 µm).
* ``strict=True`` (paper §5, eq. 3): the whole segment is proven to keep every pair more than δ
  apart. Evaluated configurations closer than ``δ + MIN_MARGIN`` are reported as collisions (the
  extra 10 µm guarantees that the bisection terminates).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .constants import (
    DEFAULT_BREAK_DISTANCE,
    DEFAULT_CLEARANCE,
    DEFAULT_PROBE_DEPTH,
    DEFAULT_PROBE_RESOLUTION,
    MIN_MARGIN,
)
from .errors import InvalidArgumentError, UnknownNameError

__all__ = ["CheckerConfig", "PairSettings", "pair_settings", "probe_spacing", "DEFAULT_PROBE_DEPTH"]


@dataclass(frozen=True)
class CheckerConfig:
    """Settings shared by the segment and path checkers.

    Attributes:
        clearance: δ in [m] (>= 0), see the module docstring.
        strict: guarantee the clearance along the whole segment (paper eq. 3).
        pair_clearance: per-pair δ overrides {(body_a, body_b): δ [m]}, order-insensitive.
        break_distance: coal traversal break distance [m] (>= 0): tighter η when larger, slower on
            fine meshes.
        probe_depth: before computing any bound, test the first ``2**probe_depth − 1`` bisection
            points of the segment (t = 1/2, then 1/4 and 3/4, ...) with the cheapest query that
            decides collision, for every pair (0..8; 0 disables; the Python reference does not
            probe). Colliding segments are mostly caught there. A collision found there is a real
            witness (a pair within its margin), so exactness is unaffected.
        probe_resolution: probes stop at the level where their spacing along the segment drops
            below this fraction of the joint-limit box's diagonal (the metric of OMPL's state
            validity checking resolution; 0 = always ``probe_depth`` levels). Short segments —
            a planner's edges — then get few or no probes.
        max_pair_queries: work budget of one call, in coal pair queries (an integer >= 1;
            ``None`` = unlimited). See "Work budget" below.
        max_seconds: work budget of one call, in wall-clock time [s] (finite, > 0; ``None`` =
            unlimited).

    Work budget. With a budget a check may end *inconclusive*: neither proven free nor a
    collision found, with the proven-free prefix (``SegmentResult.t_free``, ``PathResult.segment``
    and ``t_free``). The budget is looked at between units of work — a bisection step, a probe
    level of one segment, one segment's set-up (its endpoint bounds) — and the first unit of a
    call always runs, so a call overshoots by at most one unit and always does some work: a
    :class:`~ompl_exact.PathChecker` on the compiled core keeps the undecided queues in its
    cache, and calling it again on the same path resumes the work (while the states stay in the
    cache) until the verdict an unbudgeted check gives (the Python reference keeps nothing
    between calls: asking again starts over). A call does at most ``max_pair_queries − 1 + U``
    pair queries, ``U`` the largest unit it ran; with ``P`` pairs, ``U`` is: a bisection step 2
    (a query that gave no bound is retried once), a probe level of ``m`` points 2·P·m (compiled
    core only; level ``l`` has ``m = 2**(l-1)`` <= 128 points), a segment set-up 4·P (P pairs at
    two endpoints). A single configuration (a one-vertex path) is one unit and always decided.
    ``None`` for both = no budget: the same verdicts and counters as without these settings.
    """

    clearance: float = DEFAULT_CLEARANCE
    strict: bool = False
    pair_clearance: Mapping[tuple[str, str], float] = field(default_factory=dict)
    break_distance: float = DEFAULT_BREAK_DISTANCE
    probe_depth: int = DEFAULT_PROBE_DEPTH
    probe_resolution: float = DEFAULT_PROBE_RESOLUTION
    max_pair_queries: int | None = None
    max_seconds: float | None = None

    def __post_init__(self) -> None:
        for name, v in [("clearance", self.clearance), ("break_distance", self.break_distance)]:
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
                raise InvalidArgumentError(f"{name} must be a finite number >= 0 [m], got {v!r}")
        if not isinstance(self.strict, bool):
            raise InvalidArgumentError(f"strict must be True or False, got {self.strict!r}")
        depth = self.probe_depth
        if not isinstance(depth, int) or isinstance(depth, bool) or not 0 <= depth <= 8:
            raise InvalidArgumentError(f"probe_depth must be an integer in [0, 8], got {self.probe_depth!r}")
        r = self.probe_resolution
        if not isinstance(r, (int, float)) or isinstance(r, bool) or not math.isfinite(r) or not 0 <= r <= 1:
            raise InvalidArgumentError(f"probe_resolution must be in [0, 1], got {r!r}")
        for key, v in dict(self.pair_clearance).items():
            if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(s, str) for s in key)):
                raise InvalidArgumentError(f"pair_clearance keys must be (body_a, body_b) name pairs, got {key!r}")
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise InvalidArgumentError(f"pair_clearance[{key}] must be a finite number >= 0 [m], got {v!r}")
        n = self.max_pair_queries
        if n is not None and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
            raise InvalidArgumentError(f"max_pair_queries must be an integer >= 1 (pair queries per call) or None "
                                       f"(unlimited), got {n!r}")
        s = self.max_seconds
        if s is not None and (not isinstance(s, (int, float)) or isinstance(s, bool) or not math.isfinite(s) or s <= 0):
            raise InvalidArgumentError(f"max_seconds must be a finite number > 0 [s] (wall time per call) or None "
                                       f"(unlimited), got {s!r}")


@dataclass(frozen=True)
class PairSettings:
    """What a :class:`CheckerConfig` means for each of a world's pairs.

    Attributes:
        names: the pairs' body names (the world's order).
        margins: security margin per pair [m]: the pseudo-collision threshold at evaluated
            configurations (``max(δ, MIN_MARGIN)``; strict: ``δ + MIN_MARGIN``).
        strict2: ``2·δ`` per pair under strict clearance (the ``2s`` of the certificate), else 0.
    """

    names: tuple[tuple[str, str], ...]
    margins: tuple[float, ...]
    strict2: tuple[float, ...]


def pair_settings(world, config: CheckerConfig) -> PairSettings:
    """Per-pair margins of ``config`` on ``world`` (unknown pair names raise, listing the pairs)."""
    names = tuple(world.pairs)
    delta = np.full(len(names), float(config.clearance))
    index = {frozenset(p): k for k, p in enumerate(names)}
    for key, v in dict(config.pair_clearance).items():
        k = index.get(frozenset(key))
        if k is None:
            raise UnknownNameError("collision pair", key, [f"{a}|{b}" for a, b in names])
        delta[k] = float(v)
    if config.strict:
        return PairSettings(names, tuple((delta + MIN_MARGIN).tolist()), tuple((2.0 * delta).tolist()))
    return PairSettings(names, tuple(np.maximum(delta, MIN_MARGIN).tolist()), (0.0,) * len(names))


def probe_spacing(world, config: CheckerConfig) -> float:
    """Spacing [c-space length] below which no further probe level is added (0: never stop)."""
    return float(config.probe_resolution) * float(np.linalg.norm(world.upper - world.lower))
