"""Exact path checker: two levels of priority queues across a multi-segment path (paper §3.4).

Each segment keeps the queue of :mod:`ompl_exact.checker`. A path-level queue holds one entry per
undecided segment, keyed by the non-covered length of that segment's first entry, so the checker
always refines the most suspicious sub-segment *of the whole path* and a colliding segment is
usually found before much work is spent proving the others free.

Work is kept between calls, keyed by the segment's endpoint configurations (exact bytes; the
segment and its reverse share one entry): undecided segments of a rejected path keep their queues
and resume when a later path shares them; decided ones keep their verdicts; vertex bounds are
cached too. Both caches are bounded LRU maps (``cache_size`` segments, ``2 × cache_size``
vertices). Cached values are exact functions of the configurations, so caching never changes a
verdict — only the work (and statistics) of later calls. Failure atomicity: a call that raises
leaves every cached state usable or marked and dropped (``ompl_exact/_core/engine.cpp``). The
caches are the compiled core's: the Python reference (:mod:`ompl_exact.reference`, the spec)
keeps nothing between calls, so there ``cache_size`` has no effect — the same verdicts, other
work counters.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ._exclusive import ExclusiveUse, exclusive
from .checker import make_engine, resolve_threads
from .constants import DEFAULT_BREAK_DISTANCE, DEFAULT_CLEARANCE, DEFAULT_PROBE_DEPTH, DEFAULT_PROBE_RESOLUTION
from .errors import EmptyPathError, InvalidArgumentError, WorldChangedError
from .reference import ReferenceEngine
from .results import PathResult
from .settings import CheckerConfig, pair_settings

__all__ = ["PathChecker", "PathResult"]


class PathChecker:
    """Exact checker for piecewise-linear paths with cross-call caching (see module docstring).

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        clearance, strict, pair_clearance, break_distance, probe_depth, probe_resolution: as for
            :class:`~ompl_exact.SegmentChecker`; probes run level by level across all new
            segments of the path, longest first.
        cache_size: number of segments whose state is kept (>= 0; 0 disables caching). No effect
            on the Python backend, which keeps nothing between calls.
        backend: ``"auto"``, ``"compiled"`` or ``"python"`` (see :data:`ompl_exact.checker.BACKENDS`).
        record: keep the entries (★) covered, for certificates: after a free :meth:`check`,
            :attr:`last_covers` (used by :func:`ompl_exact.certify`).
        max_pair_queries: work budget per :meth:`check` (per path in :meth:`check_many`): at most
            this many coal pair queries, plus the overshoot of one unit of work (an integer >= 1;
            None = unlimited). See :class:`~ompl_exact.CheckerConfig`, "Work budget".
        max_seconds: work budget per :meth:`check` (per path in :meth:`check_many`) in
            wall-clock time [s] (finite, > 0; None = unlimited).

    Work budget: when it runs out, :meth:`check` returns an inconclusive :class:`PathResult`
    (``verdict == "inconclusive"``): segments ``0 .. segment−1`` proven free and ``[0, t_free]``
    of ``segment``. The undecided segments' queues stay in the cache, so checking the same path
    (or one sharing those segments) again resumes the work; every call does some, so
    repeated calls reach the unbudgeted verdict as long as the states stay cached
    (``cache_size`` large enough; with ``cache_size=0``, and always on the Python backend, each
    call starts over).

    Threads: one call at a time; a concurrent call from another thread raises
    :class:`~ompl_exact.errors.ConcurrentUseError` (use one checker per thread).
    """

    def __init__(self, world, clearance: float = DEFAULT_CLEARANCE, *, strict: bool = False,
                 pair_clearance: Mapping[tuple[str, str], float] | None = None,
                 break_distance: float = DEFAULT_BREAK_DISTANCE, probe_depth: int = DEFAULT_PROBE_DEPTH,
                 probe_resolution: float = DEFAULT_PROBE_RESOLUTION,
                 cache_size: int = 1024, backend: str = "auto", record: bool = False,
                 max_pair_queries: int | None = None, max_seconds: float | None = None):
        if not isinstance(cache_size, int) or isinstance(cache_size, bool) or cache_size < 0:
            raise InvalidArgumentError(f"cache_size must be an integer >= 0, got {cache_size!r}")
        self.config = CheckerConfig(clearance, strict, dict(pair_clearance or {}), break_distance, probe_depth,
                                    probe_resolution, max_pair_queries, max_seconds)
        self.world = world
        self.cache_size = cache_size
        self._revision = world.revision
        self._settings = pair_settings(world, self.config)
        self._engine = make_engine(world, self._settings, self.config, backend, cache_size)
        if record and not isinstance(self._engine, ReferenceEngine):  # the spec always returns its entries
            self._engine = type(self._engine)(world, self._settings, self.config, cache_size, {"record": True})
        self._exclusive = ExclusiveUse("PathChecker")

    @property
    def last_covers(self):
        """With ``record``: after a free :meth:`check`, per segment (path orientation) an array
        (n, 8) of the covered entries ``pair, t_a, t_b, λ [m], ref_t, ref_len, η_a [m], η_b [m]``
        (``ref_t < 0``: global λ; else local λ about ``q(ref_t)``, valid within ``ref_len``)."""
        return self._engine.last_covers

    @property
    def backend(self) -> str:
        """The implementation in use: ``"compiled"`` or ``"python"``."""
        return "python" if isinstance(self._engine, ReferenceEngine) else "compiled"

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(self._settings.names)

    @property
    def margins(self) -> list[float]:
        """Security margin of each pair in [m]."""
        return list(self._settings.margins)

    @exclusive
    def clear_cache(self) -> None:
        """Forget all cached segment states and vertex bounds."""
        self._engine.clear_cache()

    def check_segment(self, qa: object, qb: object) -> PathResult:
        """Shorthand for ``check([qa, qb])`` (uses and feeds the caches)."""
        return self.check([qa, qb])

    @exclusive
    def check(self, path: Sequence[object]) -> PathResult:
        """Prove every segment of ``path`` free, or return the first collision found (or, with a
        work budget, an inconclusive result when it runs out first: see the class docstring).

        Args:
            path: sequence of configurations (at least one).

        Raises:
            EmptyPathError: no configuration given.
            InvalidConfigurationError: a configuration is malformed or outside the limits.
            CertificationError: coal gave no usable bound where one was needed.
        """
        if self.world.revision != self._revision:
            raise WorldChangedError("the CollisionWorld changed after this checker was built; build a new checker")
        if path is None or len(path) == 0:
            raise EmptyPathError("a path needs at least one configuration, got none")
        qs = self.world.validate_path(path)
        return self._engine.check_path(qs)

    @exclusive
    def check_many(self, paths: Sequence[Sequence[object]], threads: int | None = None) -> list[PathResult]:
        """Check a batch of paths; the results in the same order.

        Args:
            paths: sequences of configurations (each at least one).
            threads: worker threads (compiled backend: each with its own engine and segment cache,
                the world shared, the GIL released; default: the CPUs available). This checker's
                own cache is neither used nor fed. The Python backend checks the batch in this
                thread, through this checker's cache.
        """
        if self.world.revision != self._revision:
            raise WorldChangedError("the CollisionWorld changed after this checker was built; build a new checker")
        threads = resolve_threads(threads)
        batch = []
        for j, path in enumerate(paths):
            if path is None or len(path) == 0:
                raise EmptyPathError(f"paths[{j}] needs at least one configuration, got none")
            batch.append(self.world.validate_path(path, f"paths[{j}]"))
        if not batch:
            return []
        if isinstance(self._engine, ReferenceEngine):
            return [self._engine.check_path(qs) for qs in batch]
        return self._engine.check_paths(batch, threads)
