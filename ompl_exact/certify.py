r"""Certify anyone's path: a verdict, a witness or per-segment clearance, and a replayable proof.

:func:`certify` runs the exact checker (:class:`~ompl_exact.PathChecker`, recording) over a
piecewise-linear path and returns a :class:`PathCertificate`. Every field of its JSON form is a
claim :func:`ompl_exact.verify` re-derives with code of its own:

* the settings: the world's pair list, δ = ``clearance`` [m] and ``strict``, and what they imply
  per pair — the security margin ``m_k`` (``max(δ, 10 µm)``; strict ``δ + 10 µm``) and the ``s``
  of (★) (strict δ, else 0);
* **free**: per segment the entries ``(pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b)`` on which
  inequality (★) of :mod:`ompl_exact.certificate` closed each pair's bisection (``λ`` [m] from
  the global motion bound when ``ref_t < 0``, else from the local bound about ``q(ref_t)`` valid
  within ``ref_len`` of it; ``η`` [m] distance lower bounds at ``q(t_a)``, ``q(t_b)``), covering
  ``[0, 1]`` for every pair. The claim: no pair touches anywhere on the path; strict: every pair
  stays more than δ apart all along (paper eq. 3); not strict: at every configuration the
  checker evaluated (each entry's ``t_a``, ``t_b``) every pair is at least ``m_k − ε(m_k)`` from
  contact, ``ε(m) = 1e-6 (1 + m) + 1e-9 + 1e-12`` m (coal's GJK tolerance and the rounding slacks
  in η, :func:`ompl_exact.verify.evaluated_slack`) — ≈ δ − 1 µm at δ = 1 mm. And per segment a
  lower bound [m] on every pair's distance along it, ``segment_clearance``;
* **colliding**: the *first* colliding segment (every earlier one proven free, with its entries
  and clearance as above) and, within it, a witness — ``t``, the configuration, the body pair and
  an upper bound on its distance there (the pair's security margin [m]) — no more than
  :data:`~ompl_exact.constants.FIRST_COLLISION_TOLERANCE` (segment parameter) past ``t_free``,
  the end of the segment's proven-free prefix ``[0, t_free]``, whose proof the witness carries:
  the covered entries of the first-collision search (global λ), replayed like a free segment's
  on ``[0, t_free]``. ``t_free`` is ``None`` when the segment's start itself is the witness.

The run's wall time and backend are attributes of :class:`PathCertificate`, not part of the JSON
(they are no claims). ``to_json`` / ``from_json`` carry a certificate between the two (and between
machines), with the world's fingerprint so that a certificate checked against another world is
rejected by name.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .checker import SegmentChecker
from .constants import DEFAULT_BREAK_DISTANCE, DEFAULT_CLEARANCE, FIRST_COLLISION_TOLERANCE
from .errors import CertificateFormatError, CertificationError, EmptyPathError, InvalidArgumentError, PathTooShortError
from .path import PathChecker
from .settings import pair_settings
from .verify import world_fingerprint

__all__ = ["certify", "PathCertificate", "Witness", "SCHEMA"]

#: ``schema`` of the JSON form; :meth:`PathCertificate.from_json` refuses any other.
SCHEMA = "ompl-exact/certificate/2"
_OLD_SCHEMAS = ("ompl-exact/certificate/1",)
_FIELDS = ("schema", "free", "clearance", "strict", "fingerprint", "pairs", "margins", "strict_clearance", "path",
           "segment_clearance", "entries", "witness")
_WITNESS_FIELDS = ("segment", "t", "q", "pair", "distance_bound", "t_free", "entries")


@dataclass(frozen=True)
class Witness:
    """A collision: pair ``pair`` is within ``distance_bound`` [m] at ``q = q_i + t (q_{i+1} − q_i)``,
    ``i = segment``; ``[0, t_free]`` of that segment (``None``: nothing, ``t = 0``) and every
    earlier segment are proven free. ``entries``: the (m, 8) covered entries proving ``[0, t_free]``
    (as :attr:`PathCertificate.entries`; global λ, ``ref_t = −1``)."""

    segment: int
    t: float
    q: np.ndarray
    pair: tuple[str, str]
    distance_bound: float
    t_free: float | None = None
    entries: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))


@dataclass(frozen=True)
class PathCertificate:
    """What :func:`certify` found (module docstring); the input of :func:`ompl_exact.verify`.

    Attributes:
        free: True = every segment proven free (strict: every pair > its clearance apart).
        path: (n, nq) configurations [rad | m].
        pairs: the world's collision pairs (body names), in the order ``entries`` index them.
        margins: per pair, the security margin used [m] (pseudo-collision threshold).
        strict_clearance: per pair, the ``s`` of (★) [m] (0 unless ``strict``).
        clearance, strict: the settings asked for (δ [m]).
        entries: per proven-free segment (all of them when free; those before the witness's when
            colliding) an (m, 8) array ``pair, t_a, t_b, λ, ref_t, ref_len, η_a, η_b`` (path
            orientation, ``t`` in [0, 1]).
        segment_clearance: per proven-free segment a lower bound [m] on every pair's distance on it.
        witness: colliding: the first collision (:class:`Witness`); free: ``None``.
        fingerprint: digests of the world and settings (:func:`ompl_exact.verify.world_fingerprint`).
        seconds: certification wall time [s]; backend: ``"compiled"`` or ``"python"`` — about the
            run, not claims: not in the JSON form (0.0 and ``""`` when read from it).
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
                                                  "t_free": w.t_free,
                                                  "entries": np.asarray(w.entries, float).reshape(-1, 8).tolist()}}
        return json.dumps(doc, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str | bytes) -> "PathCertificate":
        """Parse :meth:`to_json` text. Raises :class:`~ompl_exact.errors.CertificateFormatError`
        naming the first missing, unknown or malformed field (truncated text included; numbers must
        be JSON numbers, flags true/false); the *contents* are judged by :func:`ompl_exact.verify`.
        A certificate of an earlier schema is refused with a request to certify again."""
        try:
            doc = json.loads(text)
        except (ValueError, TypeError) as exc:
            raise CertificateFormatError(f"certificate is not valid JSON ({exc})") from None
        got = doc.get("schema") if isinstance(doc, dict) else type(doc).__name__
        if got in _OLD_SCHEMAS:
            raise CertificateFormatError(f"certificate schema {got!r} is no longer read (it carried fields no "
                                         f"verifier can re-derive): certify the path again to get {SCHEMA!r}")
        if not isinstance(doc, dict) or got != SCHEMA:
            raise CertificateFormatError(f"certificate schema must be {SCHEMA!r}, got {got!r}")

        def fields(where, allowed, what):
            extra = sorted(set(where) - set(allowed))
            if extra:
                raise CertificateFormatError(f"{what} has unknown fields {extra}; valid: {', '.join(allowed)}")

        def get(key, kind, where=doc):
            v = where.get(key, _MISSING) if isinstance(where, dict) else _MISSING
            if v is _MISSING:
                raise CertificateFormatError(f"certificate field {key!r} is missing")
            try:
                return kind(v)
            except (TypeError, ValueError, OverflowError) as exc:
                raise CertificateFormatError(f"certificate field {key!r} is malformed: {exc}") from None

        def number(v):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"expected a number, got {v!r}")
            return float(v)

        def integer(v):
            if isinstance(v, bool) or not isinstance(v, int):
                raise ValueError(f"expected an integer, got {v!r}")
            return v

        def floats(v, ndim):
            a = np.array(v, dtype=object)
            if a.ndim != ndim:
                raise ValueError(f"expected {ndim}-d numbers, got shape {a.shape}")
            for x in a.flat:
                number(x)
            return a.astype(float)

        def pair(p):
            if not (isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(s, str) for s in p)):
                raise ValueError(f"a pair is two body names, got {p!r}")
            return (p[0], p[1])

        def pair_list(v):
            if not isinstance(v, list):
                raise ValueError(f"expected a list of pairs, got {v!r}")
            return tuple(pair(p) for p in v)

        def rows(e):
            if not isinstance(e, list):
                raise ValueError(f"expected a list of entries, got {e!r}")
            a = floats(e, 2) if len(e) else np.zeros((0, 8))
            if a.shape[1] != 8:
                raise ValueError("entries must have 8 numbers each")
            return a

        def entries(v):
            if not isinstance(v, list):
                raise ValueError(f"expected a list per segment, got {v!r}")
            out = []
            for i, e in enumerate(v):
                try:
                    out.append(rows(e))
                except ValueError as exc:
                    raise ValueError(f"segment {i}: {exc}") from None
            return out

        def boolean(v):
            if not isinstance(v, bool):
                raise ValueError(f"expected true or false, got {v!r}")
            return v

        def mapping(v):
            if not isinstance(v, dict):
                raise ValueError(f"expected an object, got {v!r}")
            return v

        fields(doc, _FIELDS, "the certificate")
        w = get("witness", lambda v: v if v is None else mapping(v))
        witness = None
        if w is not None:
            fields(w, _WITNESS_FIELDS, "the witness")
            witness = Witness(get("segment", integer, w), get("t", number, w), get("q", lambda v: floats(v, 1), w),
                              get("pair", pair, w), get("distance_bound", number, w),
                              get("t_free", lambda v: v if v is None else number(v), w), get("entries", rows, w))
        return cls(free=get("free", boolean), path=get("path", lambda v: floats(v, 2)),
                   pairs=get("pairs", pair_list),
                   margins=get("margins", lambda v: tuple(floats(v, 1).tolist())),
                   strict_clearance=get("strict_clearance", lambda v: tuple(floats(v, 1).tolist())),
                   clearance=get("clearance", number), strict=get("strict", boolean),
                   fingerprint=get("fingerprint", mapping),
                   entries=get("entries", entries),
                   segment_clearance=get("segment_clearance", lambda v: tuple(floats(v, 1).tolist())),
                   witness=witness)


_MISSING = object()


def certify(world, path: Sequence[object], clearance: float = DEFAULT_CLEARANCE, *, strict: bool = False,
            break_distance: float = DEFAULT_BREAK_DISTANCE, backend: str = "auto",
            progress: Callable[[int, int], None] | None = None) -> PathCertificate:
    """Prove ``path`` free (with a replayable certificate) or find its first collision.

    Args:
        world: the :class:`~ompl_exact.CollisionWorld`.
        path: at least two configurations (segments join consecutive ones) [rad | m].
        clearance: δ [m]; strict: prove every pair > δ apart along every segment (paper eq. 3)
            rather than ≥ ``max(δ, 10 µm) − ε`` at the evaluated configurations (module docstring;
            :mod:`ompl_exact.settings`).
        break_distance: coal traversal break distance [m]; backend: as for :class:`PathChecker`.
        progress: called as ``progress(segments_done, segments_total)`` (about 50 times at most).

    Raises:
        EmptyPathError / PathTooShortError: fewer than two configurations.
        InvalidConfigurationError: a configuration of the wrong length, NaN or outside the limits.
        CertificationError: coal gave no usable bound where one was needed; or the path check's
            collision on a segment is a pseudo-collision the first-collision search proves absent
            at every configuration it evaluates (no first collision to state).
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
    witness within :data:`~ompl_exact.constants.FIRST_COLLISION_TOLERANCE` of the end of its
    proven-free prefix; with the entries of segments ``start .. i−1``."""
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
    if c is None:
        # The path check found a pseudo-collision (a pair within its margin) at a configuration the
        # left-to-right search never evaluated, and that search proved the segment free: no
        # first-collision claim can be made, and the path check's "collision" contradicts nothing.
        raise CertificationError(
            f"segment {i}: the path check found {r.pair[0]} / {r.pair[1]} within its margin at t = {r.t!r}, but the "
            "first-collision search proves the segment free at the configurations it evaluates; no certificate "
            "states both (certify with another clearance)")
    return Witness(i, float(c.t), np.array(c.q), tuple(c.pair), float(c.distance_bound), lf.t_free,
                   np.asarray(lf.covers, float).reshape(-1, 8)), covers


def _certificate(world, checker, Q, free, entries, witness, t0) -> PathCertificate:
    margins = tuple(float(m) for m in checker.margins)
    strict = tuple(0.5 * float(s) for s in pair_settings(world, checker.config).strict2)  # s = δ (exact: 2δ/2)
    segment_clearance = tuple(float(np.min(0.5 * (e[:, 6] + e[:, 7] - e[:, 3]))) if len(e) else math.inf
                              for e in entries)
    return PathCertificate(free=free, path=Q, pairs=tuple(checker.pairs), margins=margins, strict_clearance=strict,
                           clearance=float(checker.config.clearance), strict=bool(checker.config.strict),
                           fingerprint=world_fingerprint(world, margins, strict), entries=list(entries),
                           segment_clearance=segment_clearance, witness=witness,
                           seconds=time.perf_counter() - t0, backend=checker.backend)
