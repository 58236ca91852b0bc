r"""Certify anyone's path: a verdict, a witness or per-segment clearance, and a replayable proof.

:func:`certify` runs the exact checker (:class:`~ompl_exact.PathChecker`, recording) over a
piecewise-linear path and returns a :class:`PathCertificate`:

* **colliding**: the *first* colliding segment (every earlier one is proven free) and, within it,
  a witness — ``t``, the configuration, the body pair and an upper bound on its distance there
  (the pair's security margin [m]) — no more than ``1e-3`` (segment parameter) past the end of
  the segment's proven-free prefix ``[0, t_free]``;
* **free**: per segment a lower bound [m] on every pair's distance along the whole segment, and
  the certificate proper: per segment, the entries ``(pair, t_a, t_b, λ, ref_t, ref_len, η_a,
  η_b)`` on which inequality (★) of :mod:`ompl_exact.certificate` closed the pair's bisection
  (``λ`` [m] from the global motion bound when ``ref_t < 0``, else from the local bound about
  ``q(ref_t)`` valid within ``ref_len`` of it; ``η`` [m] distance lower bounds at ``q(t_a)``,
  ``q(t_b)``).

:func:`ompl_exact.verify` replays a certificate with code of its own; ``to_json`` / ``from_json``
carry it between the two (and between machines), with the world's fingerprint so that a
certificate checked against another world is rejected by name.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .checker import SegmentChecker
from .distance import DEFAULT_BREAK_DISTANCE
from .errors import CertificateFormatError, EmptyPathError, InvalidArgumentError, PathTooShortError
from .path import PathChecker
from .settings import pair_settings
from .verify import world_fingerprint

__all__ = ["certify", "PathCertificate", "Witness", "SCHEMA"]

#: ``schema`` of the JSON form; :meth:`PathCertificate.from_json` refuses any other.
SCHEMA = "ompl-exact/certificate/1"
#: Segment-parameter tolerance of the first-collision search (the witness lies at most this far
#: past the proven-free prefix of its segment).
FIRST_COLLISION_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Witness:
    """A collision: pair ``pair`` is within ``distance_bound`` [m] at ``q = q_i + t (q_{i+1} − q_i)``,
    ``i = segment``; ``[0, t_free]`` of that segment and every earlier segment are proven free."""

    segment: int
    t: float
    q: np.ndarray
    pair: tuple[str, str]
    distance_bound: float
    t_free: float | None = None


@dataclass(frozen=True)
class PathCertificate:
    """What :func:`certify` found (module docstring); the input of :func:`ompl_exact.verify`.

    Attributes:
        free: True = every segment proven free (strict: every pair > its clearance apart).
        path: (n, nq) configurations [rad | m].
        pairs: the world's collision pairs (body names), in the order ``entries`` index them.
        margins: per pair, the security margin used [m] (pseudo-collision threshold).
        strict_clearance: per pair, the ``s`` of (★) [m] (0 unless ``strict``).
        clearance, strict: the settings asked for.
        entries: free: per segment an (m, 8) array ``pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b``
            (path orientation, ``t`` in [0, 1]); colliding: empty.
        segment_clearance: free: per segment a lower bound [m] on every pair's distance on it.
        witness: colliding: the first collision (:class:`Witness`); free: ``None``.
        fingerprint: digests of the world and settings (:func:`ompl_exact.verify.world_fingerprint`).
        seconds: certification wall time [s]; backend: ``"compiled"`` or ``"python"``.
    """

    free: bool
    path: np.ndarray
    pairs: tuple[tuple[str, str], ...]
    margins: tuple[float, ...]
    strict_clearance: tuple[float, ...]
    clearance: float
    strict: bool
    fingerprint: dict
    entries: list[np.ndarray] = field(default_factory=list)
    segment_clearance: tuple[float, ...] = ()
    witness: Witness | None = None
    seconds: float = 0.0
    backend: str = ""

    def __bool__(self) -> bool:
        return self.free

    @property
    def clearance_bound(self) -> float | None:
        """free: lower bound [m] on every pair's distance along the whole path."""
        return min(self.segment_clearance) if self.free and self.segment_clearance else None

    def to_json(self) -> str:
        """The certificate as JSON text (floats written with ``repr``: they read back bit for bit)."""
        w = self.witness
        doc = {"schema": SCHEMA, "free": self.free, "clearance": self.clearance, "strict": self.strict,
               "fingerprint": self.fingerprint, "pairs": [list(p) for p in self.pairs],
               "margins": list(self.margins), "strict_clearance": list(self.strict_clearance),
               "path": self.path.tolist(), "segment_clearance": list(self.segment_clearance),
               "entries": [e.tolist() for e in self.entries],
               "witness": None if w is None else {"segment": w.segment, "t": w.t, "q": np.asarray(w.q).tolist(),
                                                  "pair": list(w.pair), "distance_bound": w.distance_bound,
                                                  "t_free": w.t_free},
               "seconds": self.seconds, "backend": self.backend}
        return json.dumps(doc, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str | bytes) -> "PathCertificate":
        """Parse :meth:`to_json` text. Raises :class:`~ompl_exact.errors.CertificateFormatError`
        naming the first missing or malformed field (truncated text included); the *contents* are
        judged by :func:`ompl_exact.verify`."""
        try:
            doc = json.loads(text)
        except (ValueError, TypeError) as exc:
            raise CertificateFormatError(f"certificate is not valid JSON ({exc})") from None
        if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
            got = doc.get("schema") if isinstance(doc, dict) else type(doc).__name__
            raise CertificateFormatError(f"certificate schema must be {SCHEMA!r}, got {got!r}")

        def get(key, kind, where=doc):
            v = where.get(key, _MISSING) if isinstance(where, dict) else _MISSING
            if v is _MISSING:
                raise CertificateFormatError(f"certificate field {key!r} is missing")
            try:
                return kind(v)
            except (TypeError, ValueError) as exc:
                raise CertificateFormatError(f"certificate field {key!r} is malformed: {exc}") from None

        def floats(v, ndim):
            a = np.array(v, dtype=float)
            if a.ndim != ndim:
                raise ValueError(f"expected {ndim}-d numbers, got shape {a.shape}")
            return a

        def pair(p):
            if not (isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(s, str) for s in p)):
                raise ValueError(f"a pair is two body names, got {p!r}")
            return (p[0], p[1])

        def entries(v):
            if not isinstance(v, list):
                raise ValueError(f"expected a list per segment, got {v!r}")
            out = [floats(e, 2) if len(e) else np.zeros((0, 8)) for e in v]
            bad = [i for i, e in enumerate(out) if e.shape[1] != 8]
            if bad:
                raise ValueError(f"segment {bad[0]}: entries must have 8 numbers each")
            return out

        def boolean(v):
            if not isinstance(v, bool):
                raise ValueError(f"expected true or false, got {v!r}")
            return v

        def mapping(v):
            if not isinstance(v, dict):
                raise ValueError(f"expected an object, got {v!r}")
            return v

        w = doc.get("witness")
        witness = None
        if w is not None:
            mapping(w) if isinstance(w, dict) else get("witness", mapping)
            witness = Witness(get("segment", int, w), get("t", float, w), get("q", lambda v: floats(v, 1), w),
                              get("pair", pair, w), get("distance_bound", float, w),
                              None if w.get("t_free") is None else get("t_free", float, w))
        return cls(free=get("free", boolean), path=get("path", lambda v: floats(v, 2)),
                   pairs=get("pairs", lambda v: tuple(pair(p) for p in v)),
                   margins=get("margins", lambda v: tuple(floats(v, 1).tolist())),
                   strict_clearance=get("strict_clearance", lambda v: tuple(floats(v, 1).tolist())),
                   clearance=get("clearance", float), strict=get("strict", boolean),
                   fingerprint=get("fingerprint", mapping),
                   entries=get("entries", entries),
                   segment_clearance=get("segment_clearance", lambda v: tuple(floats(v, 1).tolist())),
                   witness=witness, seconds=get("seconds", float) if "seconds" in doc else 0.0,
                   backend=str(doc.get("backend", "")))


_MISSING = object()


def certify(world, path: Sequence[object], clearance: float = 1e-3, *, strict: bool = False,
            break_distance: float = DEFAULT_BREAK_DISTANCE, backend: str = "auto",
            progress: Callable[[int, int], None] | None = None) -> PathCertificate:
    """Prove ``path`` free (with a replayable certificate) or find its first collision.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        path: at least two configurations (segments join consecutive ones) [rad | m].
        clearance: δ [m]; strict: prove every pair > δ apart along every segment (paper eq. 3)
            rather than ≥ δ at the evaluated configurations (see :mod:`ompl_exact.settings`).
        break_distance: coal traversal break distance [m]; backend: as for :class:`PathChecker`.
        progress: called as ``progress(segments_done, segments_total)`` (about 50 times at most).

    Raises:
        EmptyPathError / PathTooShortError: fewer than two configurations.
        InvalidConfigurationError: a configuration of the wrong length, NaN or outside the limits.
        CertificationError: coal gave no usable bound where one was needed.
    """
    t0 = time.perf_counter()
    if path is None or len(path) == 0:
        raise EmptyPathError("a path to certify needs at least two configurations, got none")
    if len(path) < 2:
        raise PathTooShortError(f"a path to certify needs at least two configurations (one segment), got {len(path)}")
    if progress is not None and not callable(progress):
        raise InvalidArgumentError(f"progress must be callable or None, got {progress!r}")
    Q = world.validate_path(path)
    checker = PathChecker(world, clearance, strict=strict, break_distance=break_distance, backend=backend,
                          record=True)
    n_seg = len(Q) - 1
    chunk = max(1, math.ceil(n_seg / 50))
    entries: list[np.ndarray] = []
    for start in range(0, n_seg, chunk):
        stop = min(start + chunk, n_seg)
        r = checker.check(Q[start:stop + 1])
        if not r.free:
            witness, prefix = _first_collision(world, checker, Q, start, r, clearance, strict, break_distance, backend)
            return _certificate(world, checker, Q, False, entries + prefix, witness, t0)
        entries.extend(checker.last_covers)
        if progress is not None:
            progress(stop, n_seg)
    return _certificate(world, checker, Q, True, entries, None, t0)


def _first_collision(world, checker, Q, start, r, clearance, strict, break_distance, backend):
    """The first colliding segment ``i`` (the segments before it all proven free) and, in it, a
    witness within :data:`FIRST_COLLISION_TOLERANCE` of the end of its proven-free prefix; with
    the entries of segments ``start .. i−1``."""
    i, covers = start + (r.segment if r.segment is not None else 0), []
    while i > start:  # the checker stops at the first collision it finds, not the first along the path
        prefix = checker.check(Q[start:i + 1])  # cached: only the undecided segments are worked on
        if prefix.free:
            covers = list(checker.last_covers)
            break
        r, i = prefix, start + prefix.segment
    seg = SegmentChecker(world, clearance, strict=strict, break_distance=break_distance, backend=backend)
    lf = seg.last_free(Q[i], Q[i + 1], FIRST_COLLISION_TOLERANCE)
    c = lf.collision
    if c is None:  # not expected (the segment collides); the path check's witness on segment i, then
        return Witness(i, float(r.t), np.array(r.q), tuple(r.pair), float(r.distance_bound), None), covers
    return Witness(i, float(c.t), np.array(c.q), tuple(c.pair), float(c.distance_bound), lf.t_free), covers


def _certificate(world, checker, Q, free, entries, witness, t0) -> PathCertificate:
    margins = tuple(float(m) for m in checker.margins)
    strict = tuple(0.5 * float(s) for s in pair_settings(world, checker.config).strict2)
    segment_clearance = tuple(float(np.min(0.5 * (e[:, 6] + e[:, 7] - e[:, 3]))) if len(e) else math.inf
                              for e in entries)
    return PathCertificate(free=free, path=Q, pairs=tuple(checker.pairs), margins=margins, strict_clearance=strict,
                           clearance=float(checker.config.clearance), strict=bool(checker.config.strict),
                           fingerprint=world_fingerprint(world, margins, strict), entries=list(entries),
                           segment_clearance=segment_clearance, witness=witness,
                           seconds=time.perf_counter() - t0, backend=checker.backend)
