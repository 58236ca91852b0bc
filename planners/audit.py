"""Certification of a returned path: :func:`audit` (independent) and :func:`recheck` (cheap).

A planner's own bookkeeping (edge flags, trees, transfers) decides which segments it *believes*
are free. :func:`audit` does not look at any of it: it re-checks the path from scratch with an
exact :class:`~ompl_exact.PathChecker` whose cache is disabled (so it keeps nothing between
calls) and which is not the planner's checker. "Independent" means independent of the planner's
bookkeeping and caches: the audit runs the same certificate and backend as the planner's exact
checker, so it guards against planner bugs, not against a bug in the certificate itself (the
tests judge that with dense sampling and exact distances).

:func:`recheck` is the cheap form for a planner whose own checker is exact (A-SBL's default,
``ASBLConfig.audit = "reuse"``): it asks that checker about every segment of the returned path.
It too ignores the planner's bookkeeping — a segment the planner marked valid without a proof is
checked now — but it reuses the checker's cached verdicts, keyed by the exact bytes of the two
endpoints, so a segment proven during planning costs a lookup. It therefore also trusts the
checker's cache (whose verdicts are exact functions of the endpoints; tests compare cached and
uncached verdicts), which :func:`audit` does not.

One of the two is the verdict every path returned as a solution must pass:

* :class:`planners.ASBL` (exact checker): a failing audit is a bug; the planner logs it and returns
  CRASH instead of the path;
* :class:`planners.SBL` (discrete baseline, always :func:`audit`): the path is returned as the
  baseline would, and the failing verdict is kept in ``planner.last_audit`` so benchmarks can
  count invalid paths.

The exact checker's verdict on a segment depends only on its two endpoints and the checker settings
(no warm start, deterministic bisection), so a path assembled from segments the planner's exact
checker proved free with the same settings always passes either.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ompl_exact.checker import CheckStats
from ompl_exact.distance import DEFAULT_BREAK_DISTANCE, MIN_MARGIN
from ompl_exact.errors import EmptyPathError, InvalidArgumentError
from ompl_exact.path import PathChecker, PathResult

__all__ = ["AuditResult", "audit", "recheck", "audit_settings"]


@dataclass(frozen=True)
class AuditResult:
    """Verdict of :func:`audit`.

    Attributes:
        valid: True = every segment proven collision-free by the fresh exact checker.
        segment, t, q, pair: on failure, where (as in :class:`~ompl_exact.PathResult`).
        n_segments: segments in the path.
        clearance: δ [m] used.
        strict: whether δ was guaranteed along whole segments.
        stats: work of the re-check.
        seconds: wall time of the re-check.
        contact: on failure with δ above the 10 µm floor, whether the path also fails at δ = 0,
            i.e. really touches or penetrates an obstacle (False = it only comes closer than δ);
            None when not classified.
        fresh: True for :func:`audit` (a fresh checker), False for :func:`recheck` (the
            planner's own checker and its cache).
        inconclusive: the checker's work budget ran out before a verdict (:func:`recheck` with a
            budgeted checker; :func:`audit` has no budget): ``valid`` is False — a path is valid
            only when proven — and ``segment`` is the first segment not proven free (no ``t``,
            ``q``, ``pair``; ``contact`` None).
    """

    valid: bool
    segment: int | None = None
    t: float | None = None
    q: np.ndarray | None = None
    pair: tuple[str, str] | None = None
    n_segments: int = 0
    clearance: float = 1e-3
    strict: bool = False
    stats: CheckStats = field(default_factory=CheckStats)
    seconds: float = 0.0
    contact: bool | None = None
    fresh: bool = True
    inconclusive: bool = False

    def __bool__(self) -> bool:
        return self.valid

    def summary(self) -> str:
        if self.valid:
            return f"certified: {self.n_segments} segments proven free (δ = {self.clearance:g} m)"
        if self.inconclusive:
            return (f"UNDECIDED: the checker's work budget ran out at segment {self.segment} of {self.n_segments} "
                    f"(segments before it proven free); not certified")
        kind = {True: "in contact", False: f"closer than δ = {self.clearance:g} m but not touching",
                None: f"in collision or closer than δ = {self.clearance:g} m"}[self.contact]
        return (f"REJECTED: segment {self.segment} at t = {self.t:.6g}"
                + (f" ({self.pair[0]} / {self.pair[1]})" if self.pair else "") + f" is {kind}")

    def as_dict(self) -> dict:
        return {
            "valid": self.valid,
            "segment": self.segment,
            "t": self.t,
            "q": None if self.q is None else [float(x) for x in self.q],
            "pair": None if self.pair is None else list(self.pair),
            "n_segments": self.n_segments,
            "clearance": self.clearance,
            "strict": self.strict,
            "contact": self.contact,
            "fresh": self.fresh,
            "inconclusive": self.inconclusive,
            "pair_queries": self.stats.pair_queries,
            "seconds": self.seconds,
        }


def audit_settings(checker) -> dict:
    """Keyword arguments reproducing an exact checker's settings (for :func:`audit`) — not its
    work budget (``max_pair_queries``, ``max_seconds``): an audit runs until it decides."""
    cfg = getattr(checker, "config", None)
    if cfg is None or not hasattr(cfg, "clearance"):
        return {}
    out = {"clearance": float(cfg.clearance), "strict": bool(cfg.strict),
           "pair_clearance": dict(cfg.pair_clearance), "break_distance": float(cfg.break_distance)}
    if hasattr(cfg, "probe_depth"):
        out["probe_depth"] = int(cfg.probe_depth)
    if hasattr(cfg, "probe_resolution"):
        out["probe_resolution"] = float(cfg.probe_resolution)
    return out


# Audit checkers per world and settings. They are built with cache_size=0, so they keep no
# state between calls: reusing one is the same as building a fresh one, minus the set-up cost
# (the compiled backend rebuilds every mesh, ~10–30 ms per world). They live on the world
# object itself: a checker holds its world, so a module-level map keyed by the world would
# keep every world ever audited alive; world -> checkers -> world is a cycle the GC collects.
_CACHE_ATTR = "_planners_audit_checkers"


def _stateless_checker(world, clearance: float, **settings) -> PathChecker:
    key = (world.revision, float(clearance),
           tuple(sorted((k, tuple(sorted(v.items())) if isinstance(v, dict) else v) for k, v in settings.items())))
    per_world = world.__dict__.setdefault(_CACHE_ATTR, {})
    checker = per_world.get(key)
    if checker is None:
        if len(per_world) >= 8:                 # settings sweeps: keep the cache small
            per_world.clear()
        checker = PathChecker(world, clearance, cache_size=0, **settings)
        per_world[key] = checker
    return checker


def audit(world, path: Sequence[object], clearance: float = 1e-3, *, strict: bool = False,
          pair_clearance: Mapping[tuple[str, str], float] | None = None,
          break_distance: float = DEFAULT_BREAK_DISTANCE, probe_depth: int | None = None,
          probe_resolution: float | None = None, classify: bool = True) -> AuditResult:
    """Re-check ``path`` with a fresh exact :class:`PathChecker` (cache off).

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        path: configurations (at least one).
        clearance: δ [m] of the fresh checker.
        strict: strict clearance (paper eq. 3).
        pair_clearance: per-pair δ overrides {(body_a, body_b): δ [m]}.
        break_distance: coal traversal break distance [m].
        probe_depth: probe levels before the bisection (None = the checker's default).
        probe_resolution: smallest probe spacing, a fraction of the joint-limit box's diagonal
            (None = the checker's default).

    These are the exact checker's settings (:class:`~ompl_exact.CheckerConfig`; use
    :func:`audit_settings` to copy a planner checker's). A segment's verdict is a function of its
    endpoints and these settings only.

    Raises:
        EmptyPathError: no configuration.
        InvalidConfigurationError: a configuration is malformed or outside the joint limits.
    """
    if path is None or len(path) == 0:
        raise EmptyPathError("audit needs a path with at least one configuration")
    t0 = time.perf_counter()
    extra = {} if probe_depth is None else {"probe_depth": probe_depth}
    if probe_resolution is not None:
        extra["probe_resolution"] = probe_resolution
    checker = _stateless_checker(world, clearance, strict=strict, pair_clearance=dict(pair_clearance or {}),
                                 break_distance=break_distance, **extra)
    return _judge(world, checker, path, t0, classify, fresh=True)


def recheck(checker: PathChecker, path: Sequence[object], *, classify: bool = True,
            fallback: bool = False) -> AuditResult:
    """Re-check ``path`` with a planner's own exact checker, reusing its cached verdicts (module
    docstring): every segment of ``path`` is asked, so one the checker never proved is checked
    now; the verdict is the checker's, as :func:`audit` with the same settings would give.

    Args:
        checker: the planner's exact :class:`~ompl_exact.PathChecker`.
        path: configurations (at least one).
        classify: on failure with δ above the 10 µm floor, also test at δ = 0 (``contact``).

    With a checker that has a work budget the re-check can be inconclusive (``valid`` False,
    ``inconclusive`` True): only a segment whose proof left the cache is worked on again. With
    ``fallback=True`` an inconclusive re-check is decided by :func:`audit` instead — a fresh
    checker with the same settings and no budget (``fresh`` True in the result).

    Raises:
        EmptyPathError: no configuration.
        InvalidArgumentError: ``checker`` is not an exact PathChecker.
        InvalidConfigurationError: a configuration is malformed or outside the joint limits.
    """
    if not isinstance(checker, PathChecker):
        raise InvalidArgumentError(f"recheck needs an exact ompl_exact.PathChecker, got {type(checker).__name__}")
    if path is None or len(path) == 0:
        raise EmptyPathError("recheck needs a path with at least one configuration")
    verdict = _judge(checker.world, checker, path, time.perf_counter(), classify, fresh=False)
    if fallback and verdict.inconclusive:
        # No verdict yet, not a failure: the budget ran out on a segment whose proof left the
        # cache. audit_settings copies no budget, so the fresh checker decides.
        return audit(checker.world, path, **(audit_settings(checker) or {}), classify=classify)
    return verdict


def _judge(world, checker: PathChecker, path, t0: float, classify: bool, *, fresh: bool) -> AuditResult:
    """``checker``'s verdict on ``path`` as an :class:`AuditResult` (contact classified on failure)."""
    cfg = checker.config
    clearance, strict = float(cfg.clearance), bool(cfg.strict)
    r: PathResult = checker.check([np.asarray(q, dtype=float) for q in path])
    contact = None
    if not r.free and not r.inconclusive:
        if clearance <= MIN_MARGIN and not strict and not cfg.pair_clearance:
            contact = True
        elif classify:
            extra = {k: v for k, v in audit_settings(checker).items() if k.startswith("probe_")}
            bare = _stateless_checker(world, 0.0, break_distance=float(cfg.break_distance), **extra)
            contact = not bare.check([np.asarray(q, dtype=float) for q in path]).free
    seconds = time.perf_counter() - t0
    return AuditResult(r.free, r.segment, r.t, r.q, r.pair, max(len(path) - 1, 0), clearance,
                       strict, r.stats, seconds, contact, fresh, r.inconclusive)
