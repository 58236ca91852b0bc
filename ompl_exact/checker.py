"""Exact segment checker: is the straight c-space segment ``[qa, qb]`` collision-free? A proof.

The algorithm (paper §3.1, §3.4) is stated in :mod:`ompl_exact.reference` (plain Python) and run,
by default, by the compiled core (``ompl_exact/_core``, C++): per pair, bisection of the segment
until the certificate of :mod:`ompl_exact.certificate` covers it, all pairs in one priority
queue ordered by non-covered length; a pair within its margin at an evaluated configuration ends
the check with a witness. Clearance semantics: :mod:`ompl_exact.settings`.

This module is the public face: argument checking and typed errors, the choice of backend, and
batches (:meth:`SegmentChecker.check_many`, on threads in the compiled core).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping, Sequence

import numpy as np

from . import _compiled
from ._exclusive import ExclusiveUse, exclusive
from .constants import (
    DEFAULT_BREAK_DISTANCE,
    DEFAULT_CLEARANCE,
    DEFAULT_PROBE_DEPTH,
    DEFAULT_PROBE_RESOLUTION,
    FIRST_COLLISION_TOLERANCE,
)
from .errors import InvalidArgumentError, OmplExactError, UnknownNameError, WorldChangedError
from .motion import MotionBounds
from .reference import ReferenceEngine
from .results import CheckStats, LastFreeResult, SegmentResult
from .settings import CheckerConfig, PairSettings, pair_settings

__all__ = ["SegmentChecker", "SegmentResult", "LastFreeResult", "CheckStats", "CheckerConfig", "BACKENDS",
           "BackendUnavailableError", "make_engine"]

_log = logging.getLogger("ompl_exact")

#: ``"compiled"``: the compiled core (C++, threads, the fast one); ``"python"``: the paper's plain
#: algorithm (:mod:`ompl_exact.reference`); ``"auto"``: compiled when it imported here, else Python
#: (``OMPL_EXACT_BACKEND=python`` in the environment makes ``"auto"`` mean Python). Both give
#: proofs; the tests hold them to the same verdicts on the same inputs.
BACKENDS = ("auto", "compiled", "python")


class BackendUnavailableError(OmplExactError, RuntimeError):
    """``backend="compiled"`` was asked for, but the compiled core did not import here."""


def resolve_threads(threads: int | None) -> int:
    """Worker threads of a batch: ``None`` → the CPUs this process may run on; else an int >= 1."""
    if threads is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        raise InvalidArgumentError(f"threads must be an integer >= 1, got {threads!r}")
    return threads


def make_engine(world, settings: PairSettings, config: CheckerConfig, backend: str, cache_size: int):
    """The engine of ``backend`` for a world and its per-pair settings."""
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    world.require_checkable()  # static parts in contact are no pair: refuse here (StaticOverlapError)
    backend = _compiled.resolve_backend(backend)
    if backend == "python":
        return ReferenceEngine(world, settings, config)  # keeps nothing between calls: no cache_size
    if not _compiled.available():
        raise BackendUnavailableError(f"backend 'compiled' is unavailable: {_compiled.unavailable_reason()}; "
                                      "valid choices here: auto, python")
    return _compiled.CompiledEngine(world, settings, config, cache_size)


class SegmentChecker:
    """Exact collision checker for straight c-space segments of a :class:`CollisionWorld`.

    Args:
        world: the world (snapshot taken now; later changes make calls raise).
        clearance: δ in [m]; see :mod:`ompl_exact.settings` for both semantics.
        strict: guarantee > δ along the whole segment instead of at evaluated points only.
        pair_clearance: per-pair δ overrides {(body_a, body_b): δ [m]}.
        break_distance: coal traversal break distance [m].
        probe_depth, probe_resolution: static all-pair probes before the bisection (see
            :class:`CheckerConfig`).
        backend: ``"auto"``, ``"compiled"`` or ``"python"`` (see :data:`BACKENDS`).
        max_pair_queries: work budget per :meth:`check` (per segment in :meth:`check_many`): at
            most this many coal pair queries, plus the overshoot of one unit of work (an integer
            >= 1; None = unlimited). See :class:`CheckerConfig`, "Work budget".
        max_seconds: work budget per :meth:`check` (per segment in :meth:`check_many`) in
            wall-clock time [s] (finite, > 0; None = unlimited).

    With a budget a check may return an *inconclusive* result (``verdict == "inconclusive"``,
    ``t_free`` its proven-free prefix). This checker keeps nothing between calls, so asking
    again repeats the same work; a :class:`~ompl_exact.PathChecker` on the compiled core resumes
    it from its cache.
    :meth:`last_free` is not budgeted.

    Threads: a checker owns its mutable data and refuses a call while another thread's call is
    running (:class:`~ompl_exact.errors.ConcurrentUseError`); use one checker per thread —
    several checkers of one world may run concurrently — or :meth:`check_many`.
    """

    def __init__(self, world, clearance: float = DEFAULT_CLEARANCE, *, strict: bool = False,
                 pair_clearance: Mapping[tuple[str, str], float] | None = None,
                 break_distance: float = DEFAULT_BREAK_DISTANCE, probe_depth: int = DEFAULT_PROBE_DEPTH,
                 probe_resolution: float = DEFAULT_PROBE_RESOLUTION,
                 backend: str = "auto", max_pair_queries: int | None = None, max_seconds: float | None = None):
        self.config = CheckerConfig(clearance, strict, dict(pair_clearance or {}), break_distance, probe_depth,
                                    probe_resolution, max_pair_queries, max_seconds)
        self.world = world
        self._revision = world.revision
        self._settings = pair_settings(world, self.config)
        self._engine = make_engine(world, self._settings, self.config, backend, 0)
        self._exclusive = ExclusiveUse("SegmentChecker")

    @property
    def backend(self) -> str:
        """The implementation in use: ``"compiled"`` or ``"python"``."""
        return "python" if isinstance(self._engine, ReferenceEngine) else "compiled"

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(self._settings.names)

    @property
    def margins(self) -> list[float]:
        """Security margin of each pair in [m] (pseudo-collision threshold at evaluated points)."""
        return list(self._settings.margins)

    @property
    def bounds(self) -> MotionBounds:
        """The λ weights of the world's bodies and pairs (the Python statement of them)."""
        return MotionBounds.from_world(self.world)

    def _current(self) -> None:
        if self.world.revision != self._revision:
            raise WorldChangedError("the CollisionWorld changed after this checker was built; build a new checker")

    # -------------------------------------------------------------- public API
    @exclusive
    def check(self, qa: object, qb: object) -> SegmentResult:
        """Prove ``[qa, qb]`` free, or return the first collision witness found (or, with a work
        budget, an inconclusive result when it runs out first).

        Raises:
            InvalidConfigurationError: wrong length, NaN/inf, or outside the joint limits.
            CertificationError: coal gave no usable bound where one was needed (never silently).
        """
        self._current()
        return self._engine.check_segment(self.world.validate(qa, "qa"), self.world.validate(qb, "qb"))

    @exclusive
    def last_free(self, qa: object, qb: object, tolerance: float = FIRST_COLLISION_TOLERANCE) -> LastFreeResult:
        """Largest ``t`` with ``[0, t]`` proven free, to within ``tolerance`` (segment parameter).

        Entries are processed left to right (smallest ``ta`` first) instead of by non-covered
        length: when the leftmost open entry starts at ``ta``, ``[0, ta]`` is covered for every
        pair. The search stops once a collision witness lies within ``tolerance`` of that point,
        so the first collision on the segment lies in ``[t_free, t_free + tolerance]``.
        """
        if not (isinstance(tolerance, (int, float)) and 0 < tolerance <= 1):
            raise InvalidArgumentError(f"tolerance must be in (0, 1], got {tolerance!r}")
        self._current()
        return self._engine.last_free(self.world.validate(qa, "qa"), self.world.validate(qb, "qb"), float(tolerance))

    @exclusive
    def check_many(self, segments: Sequence[tuple[object, object]], threads: int | None = None) -> list[SegmentResult]:
        """Check a batch of segments; the results in the same order.

        Args:
            segments: ``(qa, qb)`` pairs.
            threads: worker threads (compiled backend: each with its own copy of the mutable
                data, the world shared; default: the CPUs available). The Python backend checks
                the batch in this thread.
        """
        self._current()
        threads = resolve_threads(threads)
        qs = [(self.world.validate(a, f"segments[{i}][0]"), self.world.validate(b, f"segments[{i}][1]"))
              for i, (a, b) in enumerate(segments)]
        if not qs:
            return []
        if isinstance(self._engine, ReferenceEngine):
            return [self._engine.check_segment(a, b) for a, b in qs]
        return self._engine.check_many(np.ascontiguousarray(np.array(qs, dtype=float)), threads)
