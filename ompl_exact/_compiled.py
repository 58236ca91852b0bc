"""The compiled backend: a :class:`~ompl_exact.CollisionWorld` handed to the compiled core.

The core (``ompl_exact._core``, C++ in ``ompl_exact/_core/``, built by scikit-build-core at
``pip install``) owns the algorithm: forward kinematics through Pinocchio, λ, η, queues, caches,
probes, static checks, threads. This module only converts: the world's Pinocchio model (joint
types, axes, placements, limits), its coal geometries (as arrays, rebuilt in C++ — coal's Python
objects cannot cross into another extension) and its pairs become one immutable ``_core.World``,
built once per world revision and shared by every checker and thread; a checker's settings
become a ``_core.Config``.

:data:`available` says whether the extension imported; :func:`unavailable_reason` why not (the
Python reference is used then, and ``ompl_exact`` says so once when imported).
"""

from __future__ import annotations

import math
import os

import coal
import numpy as np
import pinocchio as pin

from .constants import LIMIT_TOLERANCE
from .errors import CertificationError, UnknownNameError, UnsupportedModelError
from .geometry import shape_kind

# At module level: an import inside a per-check function cost ~6 us per call (importlib's
# relative-name resolution), a tenth of a cached segment check's Python overhead.
from .results import CheckStats, LastFreeResult, PathResult, SegmentResult
from .settings import probe_spacing

try:  # the extension is optional only where the platform cannot build it (README, "Backends")
    from . import _core
except ImportError as exc:  # pragma: no cover - depends on the installation
    _core = None
    _REASON = f"the compiled core did not import ({exc})"
else:
    _REASON = None
    if not hasattr(_core, "Engine"):  # a source tree: ompl_exact/_core/ (the C++ sources) is a namespace package
        _core = None
        _REASON = ("the compiled core is not built in this source tree (ompl_exact/_core/ holds its C++ "
                   "sources; `pip install .` builds it)")

__all__ = ["available", "unavailable_reason", "resolve_backend", "core_world", "core_config", "within_limits"]

_JOINT_CODES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2, "JointModelRevoluteUnaligned": 3,
                "JointModelPX": 4, "JointModelPY": 5, "JointModelPZ": 6, "JointModelPrismaticUnaligned": 7}


def available() -> bool:
    """True when the compiled core imported."""
    return _core is not None


def unavailable_reason() -> str | None:
    """Why the compiled core cannot be used here (``None`` when it can)."""
    return _REASON


def resolve_backend(backend: str) -> str:
    """``"auto"`` → ``"compiled"`` when the core imported here and ``OMPL_EXACT_BACKEND=python``
    is not set in the environment, else ``"python"``; any other name unchanged."""
    if backend != "auto":
        return backend
    forced = os.environ.get("OMPL_EXACT_BACKEND", "").strip().lower() == "python"
    return "compiled" if _core is not None and not forced else "python"


def within_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """True when ``q`` (a C-contiguous float64 array, shape (n, nq)) has every entry a number
    within ``[lower[j], upper[j]]`` for its column j (arrays of shape (nq,)); False otherwise,
    also on a shape mismatch. The compiled check when the core imported (~1 us per segment,
    numpy's ~13 us was most of a cached segment check's cost), else numpy's."""
    if _core is not None:
        return bool(_core.within_limits(q, lower, upper))
    return bool(q.shape[1:] == lower.shape and ((q >= lower) & (q <= upper)).all())


def _joint_specs(model: pin.Model) -> list[tuple]:
    out = []
    idx = 0
    for j in range(1, model.njoints):
        jm = model.joints[j]
        name = jm.shortname()
        code = _JOINT_CODES.get(name)
        if code is None:
            raise UnsupportedModelError(f"joint {model.names[j]!r} of type {name} has no motion bound")
        if jm.idx_q != idx:
            raise UnsupportedModelError(f"joint {model.names[j]!r}: configuration index {jm.idx_q}, expected {idx}")
        idx += jm.nq
        axis = np.asarray(jm.extract().axis, dtype=float) if code in (3, 7) else np.zeros(3)
        M = model.jointPlacements[j]
        out.append((int(model.parents[j]), code, axis.tolist(), np.asarray(M.rotation).reshape(-1).tolist(),
                    np.asarray(M.translation).tolist(), float(model.lowerPositionLimit[jm.idx_q]),
                    float(model.upperPositionLimit[jm.idx_q]), str(model.names[j])))
    return out


def _geometry_spec(g: coal.CollisionGeometry) -> tuple:
    """``(shape code, parameters, points, triangles)`` the core rebuilds ``g`` from (the shape
    switch: :data:`ompl_exact.geometry.SHAPES`)."""
    kind = shape_kind(g)
    P = np.ascontiguousarray(kind.container(g)[0], dtype=np.float64) if kind.from_points else None
    F = None
    if isinstance(g, coal.BVHModelBase):
        F = np.ascontiguousarray(np.array([[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)],
                                          dtype=np.int64).reshape(-1, 3))
    return (kind.code, kind.params(g), P, F)


def core_world(world):
    """The world's ``_core.World`` (built on first use, cached on the world's current snapshot)."""
    built = world._build()
    cw = built.get("core")
    if cw is None:
        model, gm = world.model, world.collision_model
        geometries, index = [], {}
        bodies = []
        for go in gm.geometryObjects:
            # Identical geometries (a chain of equal links, robots of one type) are built once in
            # C++. Deduplicated by content: a Python wrapper's id() says nothing (coal returns a new
            # wrapper at every access, and a freed one's id is reused by the next).
            spec = _geometry_spec(go.geometry)
            key = (spec[0], tuple(spec[1]), None if spec[2] is None else spec[2].tobytes(),
                   None if spec[3] is None else spec[3].tobytes())
            k = index.get(key)
            if k is None:
                k = index[key] = len(geometries)
                geometries.append(spec)
            M = go.placement
            bodies.append((go.name, int(go.parentJoint), np.asarray(M.rotation).reshape(-1).tolist(),
                           np.asarray(M.translation).tolist(), k))
        pairs = np.ascontiguousarray(np.array(world.pair_indices, dtype=np.int64).reshape(-1, 2))
        cw = _core.build_world(_joint_specs(model), geometries, bodies, pairs, LIMIT_TOLERANCE)
        built["core"] = cw
    return cw


def core_config(margins, strict2, config, probe_spacing: float, cache_size: int):
    """A ``_core.Config`` from a :class:`~ompl_exact.checker.CheckerConfig` and the per-pair values."""
    c = _core.Config()
    c.margin = [float(m) for m in margins]
    c.strict2 = [float(s) for s in strict2]
    c.break_distance = float(config.break_distance)
    c.probe_depth = int(config.probe_depth)
    c.probe_spacing = float(probe_spacing) if math.isfinite(probe_spacing) else 0.0
    c.cache_size = int(cache_size)
    # The work budget per call (0 = none, the core's convention for "unlimited").
    c.max_pair_queries = 0 if config.max_pair_queries is None else int(config.max_pair_queries)
    c.max_seconds = 0.0 if config.max_seconds is None else float(config.max_seconds)
    return c


# ---------------------------------------------------------------------- the engine adapter
def _stats(s) -> "CheckStats":
    return CheckStats(int(s.pair_queries), int(s.fk_evaluations), int(s.points), int(s.max_depth), int(s.probes),
                      int(s.capsule_bounds), int(s.unbounded))


class CompiledEngine:
    """The compiled core behind the interface of :class:`~ompl_exact.reference.ReferenceEngine`.

    Args:
        world: the world; settings: its :class:`~ompl_exact.settings.PairSettings`;
        config: the :class:`~ompl_exact.settings.CheckerConfig`; cache_size: segment states kept.
        options: core settings beyond the public ones, for tests and lever measurements
            (``use_capsules``, ``use_fronts``, ``segment_lambda``, ``use_sweep``, ``record``,
            ``gjk_max_iterations``; see core.hpp).
    """

    def __init__(self, world, settings, config, cache_size: int = 0, options: dict | None = None):
        self.settings = settings
        self._world = core_world(world)
        self._config = core_config(settings.margins, settings.strict2, config, probe_spacing(world, config), cache_size)
        for name, value in (options or {}).items():
            if not hasattr(self._config, name):
                raise UnknownNameError("core option", name, [n for n in dir(self._config) if not n.startswith("_")])
            setattr(self._config, name, value)
        self._engine = _core.Engine(self._world, self._config)
        self._nq = world.nq
        self.cache_size = cache_size
        self.record = bool(self._config.record)
        #: With the ``record`` option: after a free ``check_path``, per segment (path orientation)
        #: an array (n, 8) of covered entries ``pair, ta, tb, λ, ref_t, ref_len, η_a, η_b``.
        self.last_covers: list[np.ndarray] | None = None

    def _segment_result(self, o):
        st = _stats(o.stats)
        if o.free:
            return SegmentResult(True, clearance_bound=float(o.clearance), stats=st)
        if o.inconclusive:
            return SegmentResult(False, stats=st, inconclusive=True, t_free=float(o.t_free))
        w = o.witness
        return SegmentResult(False, float(w.t), np.array(w.q), self.settings.names[w.pair], float(w.distance_bound),
                             None, st)

    def _run(self, fn, *args):
        try:
            return fn(*args)
        except _core.CertificationFailure as exc:
            raise CertificationError(str(exc)) from None

    def check_segment(self, a: np.ndarray, b: np.ndarray):
        return self._segment_result(self._run(self._engine.check_segment, a, b, self._nq))

    def check_many(self, segments: np.ndarray, threads: int) -> list:
        outs = self._run(_core.check_many, self._world, self._config, segments, threads)
        return [self._segment_result(o) for o in outs]

    def last_free(self, a: np.ndarray, b: np.ndarray, tol: float):
        o = self._run(self._engine.last_free, a, b, self._nq, tol)
        st = _stats(o.stats)
        col = None
        if o.has_collision:
            w = o.witness
            col = SegmentResult(False, float(w.t), np.array(w.q), self.settings.names[w.pair], float(w.distance_bound),
                                None, st)
        if not o.has_free:
            return LastFreeResult(None, None, col, st)
        t = float(o.t_free)
        return LastFreeResult(t, a + t * (b - a), col, st, np.array(o.covers, dtype=float).reshape(-1, 8))

    def _path_result(self, o, record: bool):
        st = _stats(o.stats)
        status = tuple(None if s < 0 else bool(s) for s in o.status)
        if o.free:
            if record:
                self.last_covers = [np.array(c, dtype=float).reshape(-1, 8) for c in o.covers]
            return PathResult(True, segment_status=status, stats=st, reused=int(o.reused),
                              clearance_bound=float(o.clearance) if status else None)
        if o.inconclusive:
            return PathResult(False, int(o.segment), segment_status=status, stats=st, reused=int(o.reused),
                              inconclusive=True, t_free=float(o.t_free))
        w = o.witness
        seg = None if o.segment < 0 else int(o.segment)
        return PathResult(False, seg, None if seg is None else float(w.t), np.array(w.q), self.settings.names[w.pair],
                          float(w.distance_bound), status, st, int(o.reused))

    def check_path(self, qs: list[np.ndarray]):
        o = self._run(self._engine.check_path, np.ascontiguousarray(qs, dtype=float))
        return self._path_result(o, self.record)

    def check_paths(self, paths: list[list[np.ndarray]], threads: int) -> list:
        """Paths on ``threads`` threads, each thread with its own engine (and cache)."""
        offsets = np.cumsum([0] + [len(p) for p in paths]).tolist()
        vertices = np.ascontiguousarray(np.concatenate([np.stack(p) for p in paths]))
        outs = self._run(_core.check_paths, self._world, self._config, vertices, offsets, threads)
        return [self._path_result(o, False) for o in outs]

    def static_check(self, q: np.ndarray) -> int | None:
        k = self._engine.static_check(q, self._nq)
        return None if k < 0 else int(k)

    def clear_cache(self) -> None:
        self._engine.clear_cache()

    @property
    def counters(self) -> dict:
        """Cumulative work and cache figures of this engine (for tests and benchmarks)."""
        t = self._engine.totals
        return {"pair_queries": int(t.pair_queries), "capsule_bounds": int(t.capsule_bounds),
                "fk_evaluations": int(t.fk_evaluations), "cache_hits": int(self._engine.cache_hits),
                "cached_segments": int(self._engine.cached_segments),
                "cached_vertices": int(self._engine.cached_vertices)}


def static_tester(world, margin: float):
    """``q -> bool`` (True = every pair farther apart than ``margin`` [m]) on the compiled core."""
    c = _core.Config()
    c.margin = [float(margin)] * len(world.pair_indices)
    c.strict2 = [0.0] * len(world.pair_indices)
    c.probe_depth = 0
    engine = _core.Engine(core_world(world), c)
    nq = world.nq
    return lambda q: engine.static_free(q, nq)
