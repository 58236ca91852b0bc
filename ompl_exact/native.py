"""Compiled backend: the segment and path checkers of :mod:`ompl_exact.checker` and
:mod:`ompl_exact.path` in C++ (``ompl_exact/_native/kernel.cpp``), behind a plain C ABI.

The engine runs the same algorithm as the Python reference — the same probes, the same η from
coal's collision traversal with the same request settings, the same queues in the same order,
the same caches — on geometries rebuilt in C++ from the world's coal objects, with forward
kinematics composed as Pinocchio composes it. Verdicts, witnesses and statistics therefore
agree with the reference (up to rounding in the kinematics); only ``fk_evaluations`` is counted
differently: here it is the number of configurations whose kinematics were computed (once per
point, all bodies at once), where the Python kernel recomputes them when it switches points.

Building: no build system. On first use the source is compiled with the system C++ compiler
(``$CXX``, else ``c++``/``g++``) into a cache directory, ``$OMPL_EXACT_CACHE/<hash>/`` or
``~/.cache/ompl-exact/native/<hash>/``, where the hash covers the source, the compiler and
flags, the coal and Eigen versions and the Python ABI. A file lock serialises concurrent
builds. Headers come from the installed wheels (``libcoal``, ``cmeel-eigen``, ``cmeel-boost``,
located through :mod:`importlib.metadata`); the library links ``-lcoal`` with an rpath to the
wheel's ``lib`` directory, i.e. the very ``libcoal.so`` the ``coal`` Python module loads.

Nothing here may break the package: when the compiler or the headers are missing,
:func:`available` returns False and :func:`unavailable_reason` says why (logged once).
``OMPL_EXACT_BACKEND=python`` disables the backend.

Usage::

    eng = NativeEngine(world, CheckerConfig(clearance=1e-3), cache_size=1024)
    r = eng.check_segment(qa, qb)          # SegmentResult
    p = eng.check_path([q0, q1, q2])       # PathResult (uses and feeds the caches)
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.metadata as _md
import logging
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import sysconfig
import threading
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np

from .checker import CheckerConfig, CheckStats, LastFreeResult, SegmentResult, _Engine
from .errors import (EmptyPathError, InvalidArgumentError, InvalidConfigurationError, OmplExactError,
                     UnsupportedModelError)
from .geometry import is_mesh
from .path import PathResult

__all__ = ["NativeEngine", "NativeUnavailableError", "available", "unavailable_reason", "build_info"]

log = logging.getLogger(__name__)

_SOURCE_DIR = Path(__file__).resolve().parent / "_native"
_LIB_NAME = "libompl_exact_native.so"
_ABI_VERSION = 2

#: Compiler flags (the include and library flags are added from the installed wheels).
CXXFLAGS = ("-O2", "-std=c++17", "-fPIC", "-shared", "-DNDEBUG", "-ffp-contract=off", "-fvisibility=hidden",
            "-Wno-deprecated-declarations")

#: coal.CollisionRequest fields passed to the engine, in the order kernel.cpp reads them
#: (vector fields take 3 resp. 2 slots). Pinocchio's GeometryData requests (mesh–mesh η and
#: probes in the reference) carry ``enable_cached_gjk_guess = True`` (set by Pinocchio's
#: GeometryData constructor), which makes coal use the request's constant cached guess instead
#: of the default one: copied so that the engine reproduces those bounds bit for bit.
_REQUEST_FIELDS = ("security_margin", "break_distance", "distance_upper_bound", "gjk_tolerance",
                   "gjk_max_iterations", "gjk_variant", "gjk_convergence_criterion",
                   "gjk_convergence_criterion_type", "gjk_initial_guess", "epa_max_iterations",
                   "epa_tolerance", "collision_distance_threshold", "enable_contact", "num_max_contacts",
                   "enable_cached_gjk_guess", "enable_distance_lower_bound", "enable_timings",
                   "cached_gjk_guess", "cached_support_func_guess")
_REQUEST_SLOTS = 14 + 3 + 3 + 2

_JOINT_TYPES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2, "JointModelRevoluteUnaligned": 3,
                "JointModelPX": 4, "JointModelPY": 5, "JointModelPZ": 6, "JointModelPrismaticUnaligned": 7}


class NativeUnavailableError(OmplExactError, RuntimeError):
    """The compiled backend cannot be used here (see :func:`unavailable_reason`)."""


# ---------------------------------------------------------------------- build and load
class _Result(ctypes.Structure):
    _fields_ = [("free", ctypes.c_int32), ("pair", ctypes.c_int32), ("segment", ctypes.c_int32),
                ("reused", ctypes.c_int32), ("t", ctypes.c_double), ("distance_bound", ctypes.c_double),
                ("clearance_bound", ctypes.c_double), ("t_free", ctypes.c_double),
                ("pair_queries", ctypes.c_int64), ("fk_evaluations", ctypes.c_int64), ("points", ctypes.c_int64),
                ("max_depth", ctypes.c_int64), ("probes", ctypes.c_int64), ("has_q", ctypes.c_int32),
                ("pad", ctypes.c_int32)]


class _BuildError(Exception):
    pass


_lock = threading.Lock()
_state: dict = {}  # "lib", "reason", "info"


def _dist_file(dist: str, pattern: str) -> Path:
    """A file of an installed distribution whose path matches ``pattern`` (regex, '/' separators)."""
    try:
        d = _md.distribution(dist)
    except _md.PackageNotFoundError as exc:
        raise _BuildError(f"the {dist!r} distribution is not installed") from exc
    rx = re.compile(pattern)
    for f in d.files or ():
        if rx.search(str(f).replace("\\", "/")):
            return Path(d.locate_file(f)).resolve()
    raise _BuildError(f"no file matching {pattern!r} in the {dist!r} distribution")


def _version(dist: str) -> str:
    try:
        return _md.version(dist)
    except _md.PackageNotFoundError:
        return "missing"


def _compiler() -> str:
    cxx = os.environ.get("CXX")
    if cxx:
        path = shutil.which(cxx)
        if path is None:
            raise _BuildError(f"C++ compiler {cxx!r} (from $CXX) not found")
        return path
    for name in ("c++", "g++", "clang++"):
        path = shutil.which(name)
        if path:
            return path
    raise _BuildError("no C++ compiler found (set $CXX, or install g++)")


def _sources() -> list[Path]:
    return sorted(p for p in _SOURCE_DIR.iterdir() if p.suffix in (".cpp", ".h", ".hpp"))


def _cache_root() -> Path:
    env = os.environ.get("OMPL_EXACT_CACHE")
    if env:
        return Path(env).expanduser()
    return Path.home() / ".cache" / "ompl-exact" / "native"


def _build_key(cxx: str) -> str:
    h = hashlib.sha256()
    for p in _sources():
        h.update(p.name.encode() + b"\0" + p.read_bytes() + b"\0")
    for part in (cxx, " ".join(CXXFLAGS), _version("libcoal"), _version("coal"), _version("cmeel-eigen"),
                 sys.implementation.cache_tag or "", str(sysconfig.get_config_var("SOABI")), platform.machine(),
                 str(_ABI_VERSION)):
        h.update(part.encode() + b"\0")
    return h.hexdigest()[:20]


def _compile_command(cxx: str, out: Path) -> list[str]:
    coal_inc = _dist_file("libcoal", r"include/coal/collision\.h$").parents[1]
    coal_lib = _dist_file("libcoal", r"lib/libcoal\.so(\.[0-9]+)*$").parent
    eigen_inc = _dist_file("cmeel-eigen", r"include/eigen3/Eigen/Core$").parents[1]
    boost_inc = _dist_file("cmeel-boost", r"include/boost/version\.hpp$").parents[1]
    incs = []
    for d in (coal_inc, eigen_inc, boost_inc):
        if f"-I{d}" not in incs:
            incs.append(f"-I{d}")
    return [cxx, *CXXFLAGS, *incs, str(_SOURCE_DIR / "kernel.cpp"), "-o", str(out),
            f"-L{coal_lib}", "-lcoal", f"-Wl,-rpath,{coal_lib}"]


def _build() -> tuple[Path, dict]:
    import fcntl

    cxx = _compiler()
    if not (_SOURCE_DIR / "kernel.cpp").is_file():
        raise _BuildError(f"engine source missing: {_SOURCE_DIR / 'kernel.cpp'}")
    out_dir = _cache_root() / _build_key(cxx)
    lib = out_dir / _LIB_NAME
    info = {"path": str(lib), "compiled": False, "seconds": 0.0}
    if lib.is_file():
        return lib, info
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _BuildError(f"cannot create the build cache directory {out_dir}: {exc}") from exc
    with open(out_dir / ".lock", "w") as lock_file:
        fcntl.flock(lock_file, fcntl.LOCK_EX)  # another process may be building the same key
        try:
            if lib.is_file():
                return lib, info
            tmp = out_dir / f".build-{os.getpid()}-{threading.get_ident()}.so"
            cmd = _compile_command(cxx, tmp)
            t0 = time.perf_counter()
            try:
                proc = subprocess.run(cmd, capture_output=True, text=True)
            except OSError as exc:
                raise _BuildError(f"cannot run the C++ compiler {cxx!r}: {exc}") from exc
            seconds = time.perf_counter() - t0
            if proc.returncode != 0:
                tmp.unlink(missing_ok=True)
                errors = [ln for ln in proc.stderr.splitlines() if "error" in ln] or proc.stderr.splitlines()
                detail = "; ".join(errors[:3])[:600]
                raise _BuildError(f"compiling the native engine failed ({cxx}): {detail}")
            os.replace(tmp, lib)
            (out_dir / "build.txt").write_text(" ".join(cmd) + f"\n# {seconds:.1f} s\n")
            info.update(compiled=True, seconds=seconds, command=cmd)
            log.info("ompl_exact.native: compiled the engine in %.1f s -> %s", seconds, lib)
            return lib, info
        finally:
            fcntl.flock(lock_file, fcntl.LOCK_UN)


def _declare(lib: ctypes.CDLL) -> None:
    vp, d, i32, i64 = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_int64
    res = ctypes.POINTER(_Result)
    sigs = {
        "oe_abi_version": ([], i32), "oe_result_size": ([], i32), "oe_request_slots": ([], i32),
        "oe_coal_version": ([], ctypes.c_char_p),
        "oe_new": ([i32, i32, i32, i32], vp), "oe_free": ([vp], None), "oe_last_error": ([vp], ctypes.c_char_p),
        "oe_set_joint": ([vp, i32, i32, i32, vp, vp, vp, i32], i32),
        "oe_set_geom_placement": ([vp, i32, i32, vp, vp], i32),
        "oe_set_mesh": ([vp, i32, vp, i64, vp, i64], i32),
        "oe_set_shape": ([vp, i32, i32, vp, d], i32),
        "oe_set_pair": ([vp, i32, i32, i32, d, d, d, vp, vp], i32),
        "oe_set_config": ([vp, vp, vp, i32, i64, d], i32),
        "oe_finalize": ([vp], i32),
        "oe_eta_all": ([vp, vp, vp], i32), "oe_probe": ([vp, vp], i32), "oe_placements": ([vp, vp, vp], i32),
        "oe_check_segment": ([vp, vp, vp, vp, i64, res, vp], i32),
        "oe_last_free": ([vp, vp, vp, d, vp, res, vp], i32),
        "oe_check_path": ([vp, vp, i64, vp, vp, res, vp, vp], i32),
        "oe_clear_cache": ([vp], i32), "oe_counters": ([vp, vp], i32), "oe_inject_fault": ([vp, i64], i32),
    }
    for name, (args, restype) in sigs.items():
        f = getattr(lib, name)
        f.argtypes = args
        f.restype = restype


def _load() -> ctypes.CDLL:
    """The loaded engine library (built on first use); raises NativeUnavailableError."""
    backend = os.environ.get("OMPL_EXACT_BACKEND", "").strip().lower()
    if backend == "python":
        raise NativeUnavailableError("the native backend is disabled by OMPL_EXACT_BACKEND=python")
    with _lock:
        if "lib" in _state:
            return _state["lib"]
        if "reason" in _state:
            raise NativeUnavailableError(_state["reason"])
        try:
            path, info = _build()
            lib = ctypes.CDLL(str(path))
            _declare(lib)
            if (lib.oe_abi_version() != _ABI_VERSION or lib.oe_result_size() != ctypes.sizeof(_Result)
                    or lib.oe_request_slots() != _REQUEST_SLOTS):
                raise _BuildError(f"stale engine library {path} (ABI mismatch): delete it to rebuild")
            built_for = lib.oe_coal_version().decode()
            if built_for != coal.__version__:
                raise _BuildError(f"engine built for coal {built_for}, but coal {coal.__version__} is loaded")
        except Exception as exc:  # noqa: BLE001 - whatever fails here must not break the package
            reason = str(exc) if isinstance(exc, _BuildError) else f"{type(exc).__name__}: {exc}"
            _state["reason"] = reason
            log.warning("ompl_exact.native: compiled backend unavailable: %s", reason)
            raise NativeUnavailableError(reason) from None
        info["size"] = path.stat().st_size
        _state["lib"], _state["info"] = lib, info
        return lib


def available() -> bool:
    """True when the compiled backend can be used (builds it on the first call)."""
    try:
        _load()
        return True
    except NativeUnavailableError:
        return False


def unavailable_reason() -> str | None:
    """Why :func:`available` is False (``None`` when it is True)."""
    try:
        _load()
        return None
    except NativeUnavailableError as exc:
        return str(exc)


def build_info() -> dict:
    """Path, size [bytes] and (when compiled in this process) compile time [s] of the engine."""
    _load()
    return dict(_state["info"])


# ---------------------------------------------------------------------- world snapshot
def _ptr(a: np.ndarray) -> int:
    return a.ctypes.data


def _f64(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


def _request_fields(req: coal.CollisionRequest, distance_upper_bound: float | None = None) -> np.ndarray:
    """The request's settings as floats (NaN: not exposed by the bindings, coal's default is kept)."""
    out = np.full(_REQUEST_SLOTS, np.nan)
    i = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # enable_cached_gjk_guess, ...
        for name in _REQUEST_FIELDS:
            n = 3 if name == "cached_gjk_guess" else 2 if name == "cached_support_func_guess" else 1
            if hasattr(req, name):
                v = getattr(req, name)
                if n == 1:
                    out[i] = v if isinstance(v, float) else float(int(v))  # ints, bools and enums
                else:
                    out[i:i + n] = np.asarray(v, dtype=float).reshape(n)
            i += n
    if distance_upper_bound is not None:
        out[2] = distance_upper_bound
    return out


def _mesh_arrays(g) -> tuple[np.ndarray, np.ndarray]:
    V = _f64(np.array(g.vertices(), dtype=np.float64, copy=True).reshape(-1, 3))
    n = int(g.num_tris)
    F = np.empty((n, 3), dtype=np.int64)
    tri = g.tri_indices
    for i in range(n):
        t = tri(i)
        F[i, 0], F[i, 1], F[i, 2] = t[0], t[1], t[2]
    return V, F


def _shape(g) -> tuple[int, np.ndarray]:
    # Exact types: a subclass could change the geometry's meaning.
    t = type(g)
    if t is coal.Box:
        return 0, _f64(g.halfSide)
    if t is coal.Sphere:
        return 1, _f64([g.radius, 0.0, 0.0])
    if t is coal.Cylinder:
        return 2, _f64([g.radius, g.halfLength, 0.0])
    if t is coal.Capsule:
        return 3, _f64([g.radius, g.halfLength, 0.0])
    if t is coal.Cone:
        return 4, _f64([g.radius, g.halfLength, 0.0])
    if t is coal.Ellipsoid:
        return 5, _f64(g.radii)
    raise UnsupportedModelError(f"the native backend does not support {t.__name__} geometries")


def _share_repeats(Q: np.ndarray, status: list) -> tuple:
    """Give every copy of a segment repeated in the path (either direction) the verdict of the
    copy the engine decided, as the Python PathChecker reports it."""
    groups: dict = {}
    for i in range(len(status)):
        ka, kb = Q[i].tobytes(), Q[i + 1].tobytes()
        groups.setdefault((ka, kb) if ka <= kb else (kb, ka), []).append(i)
    for members in groups.values():
        if len(members) > 1:
            known = [status[i] for i in members if status[i] is not None]
            if known:
                for i in members:
                    status[i] = known[0]
    return tuple(status)


class NativeEngine:
    """The compiled checker for one world snapshot (see the module docstring).

    Args:
        world: the :class:`~ompl_exact.world.CollisionWorld`.
        config: checker settings (clearance, strict, per-pair clearance, break distance, probes).
        cache_size: segment states kept by :meth:`check_path` (vertex bounds: twice as many).
        engine: optional ``checker._Engine`` of the same world and configuration to take the
            margins, λ weights and request settings from (default: a new one).

    Raises:
        NativeUnavailableError: the compiled backend cannot be built or loaded.
        UnsupportedModelError: a geometry type the engine does not rebuild (e.g. Convex).

    Configurations are not validated here beyond their shape: callers pass arrays that went
    through :meth:`CollisionWorld.validate`. Not thread-safe (one engine per thread).
    """

    def __init__(self, world, config: CheckerConfig | None = None, cache_size: int = 1024, *,
                 engine: _Engine | None = None):
        if not isinstance(cache_size, int) or isinstance(cache_size, bool) or cache_size < 0:
            raise InvalidArgumentError(f"cache_size must be an integer >= 0, got {cache_size!r}")
        lib = _load()
        self._lib = lib
        self._h = None
        # Margins, strict terms, λ weights, probe parameters and request settings exactly as
        # the Python reference computes them (pass the checker's own _Engine to share it).
        if engine is not None:
            if engine.world is not world or (config is not None and config != engine.config):
                raise InvalidArgumentError("engine must belong to the same world and configuration")
            eng = engine
            engine.ensure_current()
        else:
            eng = _Engine(world, config if config is not None else CheckerConfig())
        self.config = eng.config
        self._engine = eng
        self.world = world
        self.cache_size = cache_size
        kernel = eng.kernel
        model, gm = world.model, world.collision_model
        pairs = world.pair_indices
        self.nq = int(model.nq)
        self.pair_names = list(eng.pair_names)
        self.margins = list(kernel.margins)
        handle = lib.oe_new(self.nq, int(model.njoints), int(gm.ngeoms), len(pairs))
        if not handle:
            raise MemoryError("cannot allocate the native engine")
        self._h = handle
        try:
            self._fill(world, eng)
        except BaseException:
            lib.oe_free(handle)
            self._h = None
            raise
        self._res = _Result()
        self._q = np.empty(self.nq)
        # λ weights for the per-call W @ |Δq|: the same array and numpy operation as
        # MotionBounds.pair_bounds, so that λ has the reference's rounding (BLAS).
        self._W = eng.bounds.pair

    # ------------------------------------------------------------------ construction
    def _call(self, rc: int) -> None:
        if rc != 0:
            raise RuntimeError(f"native engine: {self._lib.oe_last_error(self._h).decode(errors='replace')}")

    def _fill(self, world, eng: _Engine) -> None:
        lib, h = self._lib, self._h
        model, gm = world.model, world.collision_model
        identity_axis = _f64([0.0, 0.0, 0.0])
        for j in range(1, model.njoints):
            jm = model.joints[j]
            name = jm.shortname()
            if name not in _JOINT_TYPES:
                raise UnsupportedModelError(f"joint {model.names[j]!r} of type {name} is not supported")
            kind = _JOINT_TYPES[name]
            axis = _f64(jm.extract().axis) if name.endswith("Unaligned") else identity_axis
            M = model.jointPlacements[j]
            R, t = _f64(M.rotation), _f64(M.translation)
            self._call(lib.oe_set_joint(h, j, int(model.parents[j]), kind, _ptr(axis), _ptr(R), _ptr(t),
                                        int(jm.idx_q)))
        for g, go in enumerate(gm.geometryObjects):
            R, t = _f64(go.placement.rotation), _f64(go.placement.translation)
            self._call(lib.oe_set_geom_placement(h, g, int(go.parentJoint), _ptr(R), _ptr(t)))
            geom = go.geometry
            if is_mesh(geom):
                if not isinstance(geom, coal.BVHModelOBBRSS):
                    raise UnsupportedModelError(f"mesh {go.name!r} is not an OBBRSS BVH")
                V, F = _mesh_arrays(geom)
                self._call(lib.oe_set_mesh(h, g, _ptr(V), V.shape[0], _ptr(F), F.shape[0]))
            else:
                try:
                    kind, params = _shape(geom)
                except UnsupportedModelError as exc:
                    raise UnsupportedModelError(f"body {go.name!r}: {exc}") from None
                self._call(lib.oe_set_shape(h, g, kind, _ptr(params), float(geom.getSweptSphereRadius())))
        kernel = eng.kernel
        for k, (i, j) in enumerate(world.pair_indices):
            via_pinocchio = kernel._pair_data[k][0]
            if via_pinocchio:
                # pin.computeCollision: the GeometryData request, with Pinocchio's override.
                r = kernel.geometry_data.collisionRequests[k]
                req = _request_fields(r, float(r.security_margin) + 1e-6)
            else:
                req = _request_fields(kernel._requests[k])
            pr = kernel._probe_data.collisionRequests[k]
            preq = _request_fields(pr, float(pr.security_margin) + 1e-6)  # pin.computeCollisions
            self._call(lib.oe_set_pair(h, k, int(i), int(j), float(kernel.margins[k]), float(kernel._tols[k]),
                                       float(eng.s2[k]), _ptr(req), _ptr(preq)))
        W = _f64(eng.bounds.pair)
        if W.shape != (len(world.pair_indices), self.nq):
            raise UnsupportedModelError(f"motion bound matrix has shape {W.shape}, expected (n_pairs, nq)")
        ts = _f64(eng.probe_ts) if eng.probe_ts else np.zeros(1)
        self._keep = (W, ts)
        self._call(lib.oe_set_config(h, _ptr(W), _ptr(ts), len(eng.probe_ts), int(self.cache_size),
                                     float(eng.probe_spacing)))
        self._call(lib.oe_finalize(h))

    def __del__(self) -> None:
        h = getattr(self, "_h", None)
        if h:
            self._lib.oe_free(h)
            self._h = None

    # ------------------------------------------------------------------ helpers
    def _config(self, q, what: str) -> np.ndarray:
        a = np.ascontiguousarray(q, dtype=np.float64)
        if a.shape != (self.nq,):
            raise InvalidConfigurationError(f"{what} must have length {self.nq}, got shape {a.shape}")
        return a

    def _stats(self) -> CheckStats:
        r = self._res
        return CheckStats(r.pair_queries, r.fk_evaluations, r.points, r.max_depth, r.probes)

    def _segment_result(self) -> SegmentResult:
        r = self._res
        stats = self._stats()
        if r.free:
            return SegmentResult(True, clearance_bound=r.clearance_bound, stats=stats)
        return SegmentResult(False, r.t, self._q.copy(), self.pair_names[r.pair], r.distance_bound, None, stats)

    @property
    def pairs(self) -> list[tuple[str, str]]:
        return list(self.pair_names)

    @property
    def counters(self) -> dict:
        """Cumulative counters of this engine (and cache statistics)."""
        out = np.zeros(7, dtype=np.int64)
        self._call(self._lib.oe_counters(self._h, _ptr(out)))
        keys = ("pair_queries", "fk_evaluations", "points", "probes", "cache_hits", "cached_segments",
                "cached_vertices")
        return dict(zip(keys, (int(x) for x in out)))

    # ------------------------------------------------------------------ API
    def check_segment(self, qa, qb) -> SegmentResult:
        """As ``SegmentChecker.check`` (no caching)."""
        self._engine.ensure_current()
        a, b = self._config(qa, "qa"), self._config(qb, "qb")
        dq = b - a
        lam = self._W @ np.abs(dq)
        # Probe count decided in Python with the reference's rule (same numpy norm).
        n_probe = 2 ** self._engine.probe_levels(float(np.linalg.norm(dq))) - 1
        self._call(self._lib.oe_check_segment(self._h, a.ctypes.data, b.ctypes.data, lam.ctypes.data, n_probe,
                                              self._res, self._q.ctypes.data))
        return self._segment_result()

    def last_free(self, qa, qb, tol: float = 1e-3) -> LastFreeResult:
        """As ``SegmentChecker.last_free``."""
        if not (isinstance(tol, (int, float)) and 0 < tol <= 1):
            raise InvalidArgumentError(f"tolerance must be in (0, 1], got {tol!r}")
        self._engine.ensure_current()
        a, b = self._config(qa, "qa"), self._config(qb, "qb")
        lam = self._W @ np.abs(b - a)
        self._call(self._lib.oe_last_free(self._h, a.ctypes.data, b.ctypes.data, float(tol), lam.ctypes.data,
                                          self._res, self._q.ctypes.data))
        r = self._res
        stats = self._stats()
        col = None
        if r.has_q:
            col = SegmentResult(False, r.t, self._q.copy(), self.pair_names[r.pair], r.distance_bound, None, stats)
        if math.isnan(r.t_free):
            return LastFreeResult(None, None, col, stats)
        t_free = float(r.t_free)
        return LastFreeResult(t_free, a + t_free * (b - a), col, stats)

    def check_path(self, qs: Sequence[object]) -> PathResult:
        """As ``PathChecker.check`` (uses and feeds this engine's caches)."""
        self._engine.ensure_current()
        if qs is None or len(qs) == 0:
            raise EmptyPathError("a path needs at least one configuration, got none")
        Q = np.ascontiguousarray(np.asarray(qs, dtype=np.float64))
        if Q.ndim != 2 or Q.shape[1] != self.nq:
            raise InvalidConfigurationError(f"path must be a sequence of length-{self.nq} configurations, "
                                            f"got shape {Q.shape}")
        n_seg = Q.shape[0] - 1
        status = np.empty(max(n_seg, 1), dtype=np.int8)
        # λ and lengths per segment with the reference's numpy operations (row by row: a batched
        # product would round differently).
        lams = np.empty((max(n_seg, 1), len(self.pair_names)))
        lengths = np.empty(max(n_seg, 1))
        W, norm = self._W, np.linalg.norm
        for i in range(n_seg):
            d = Q[i + 1] - Q[i]
            lams[i] = W @ np.abs(d)
            lengths[i] = norm(d)
        self._call(self._lib.oe_check_path(self._h, Q.ctypes.data, Q.shape[0], lams.ctypes.data, lengths.ctypes.data,
                                           self._res, status.ctypes.data, self._q.ctypes.data))
        r = self._res
        stats = self._stats()
        seg_status = _share_repeats(Q, [None if s < 0 else bool(s) for s in status[:n_seg].tolist()])
        if r.free:
            return PathResult(True, segment_status=seg_status, stats=stats, reused=r.reused)
        return PathResult(False, None if r.segment < 0 else r.segment, None if math.isnan(r.t) else r.t,
                          self._q.copy(), self.pair_names[r.pair], r.distance_bound, seg_status, stats, r.reused)

    def check(self, qs: Sequence[object]) -> PathResult:
        """Alias of :meth:`check_path`."""
        return self.check_path(qs)

    def eta_all(self, q) -> np.ndarray:
        """η [m] of every pair at ``q`` (NaN where within the pair's margin)."""
        a = self._config(q, "q")
        out = np.empty(len(self.pair_names))
        self._call(self._lib.oe_eta_all(self._h, a.ctypes.data, out.ctypes.data))
        return out

    def probe(self, q) -> int:
        """Index of the first pair within its margin at ``q`` (probe settings), or −1."""
        a = self._config(q, "q")
        k = self._lib.oe_probe(self._h, a.ctypes.data)
        if k == -2:
            self._call(-1)
        return int(k)

    def placements(self, q) -> np.ndarray:
        """World placements (ngeoms, 4, 4) of every body at ``q`` from the engine's kinematics."""
        a = self._config(q, "q")
        n = int(self.world.collision_model.ngeoms)
        buf = np.empty((n, 12))
        self._call(self._lib.oe_placements(self._h, a.ctypes.data, buf.ctypes.data))
        out = np.zeros((n, 4, 4))
        out[:, :3, :3] = buf[:, :9].reshape(n, 3, 3)
        out[:, :3, 3] = buf[:, 9:]
        out[:, 3, 3] = 1.0
        return out

    def clear_cache(self) -> None:
        """Forget all cached segment states and vertex bounds."""
        self._call(self._lib.oe_clear_cache(self._h))

    def _inject_fault(self, n: int) -> None:
        """Test hook: the ``n``-th η query from now raises (``n <= 0`` disarms)."""
        self._call(self._lib.oe_inject_fault(self._h, int(n)))

