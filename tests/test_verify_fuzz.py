"""Field-by-field edits of genuine certificates: ``verify`` never accepts a false claim.

Genuine certificates of free and colliding paths (strict and not) on the gadget world are written
to JSON; every field is then edited in several ways (numbers up, down, NaN, ±inf, negative; pairs
swapped, flipped, renamed; ``t`` shifted; entries dropped or duplicated; the path perturbed; the
witness moved; flags flipped; keys added or removed), each edit also with its fingerprint
recomputed (anyone can: it is a hash). Each edited certificate is judged *independently* of
``verify`` by :func:`false_claims`: the settings against the checker's own
:func:`~ompl_exact.settings.pair_settings`, every segment and the witness by the oracle (dense
sampling with coal's exact distances, tests/oracle.py), the entries' coverage by interval
arithmetic and their η against exact distances. An edit that makes a claim false must be refused;
a harmless one may pass. The test asserts there is no false ok."""

from __future__ import annotations

import copy
import json
import math
from collections import Counter

import numpy as np
import pytest

import ompl_exact as oe
from conftest import GADGET_CHAIN, gadget_world, walk_paths
from ompl_exact.settings import CheckerConfig, pair_settings
from oracle import Oracle, chain_exclusions


def _eps(m: float) -> float:
    """The non-strict claim's ε(m) [m] as ompl_exact/certify.py's docstring states it: every
    evaluated configuration at least ``m − ε(m)`` from contact."""
    return 1e-6 * (1.0 + m) + 1e-9 + 1e-12


#: Leniency of the judge [m]: coal's exact distance is an upper estimate within GJK's tolerance,
#: so a claim is called false only when it misses by more than this (a lenient judge can only
#: weaken the test, never fail a correct verifier).
_LENIENT = 1e-9
_TOLERANCE = 1e-3  # the first-collision tolerance the certificate format states


class Judge:
    """Independent judgement of a certificate's claims on one world (module docstring)."""

    def __init__(self, world):
        self.world = world
        self.oracle = Oracle(world, chain_exclusions(GADGET_CHAIN))
        self.index = {p: i for i, p in enumerate(self.oracle.names)}
        assert set(map(frozenset, self.oracle.names)) == set(map(frozenset, world.pairs))
        self._segments, self._distances = {}, {}

    def segment(self, qa, qb, contact):
        key = (qa.tobytes(), qb.tobytes(), contact)
        if key not in self._segments:
            self._segments[key] = self.oracle.check(qa, qb, floor=2.5e-4, contact=contact)
        return self._segments[key]

    def distance(self, k, q):
        key = (k, np.asarray(q, float).tobytes())
        if key not in self._distances:
            self._distances[key] = self.oracle.pair_distance(self.index[self.world.pairs[k]], q)
        return self._distances[key]

    def proof_broken(self, rows, qa, qb, upto, margins, strict) -> str | None:
        """Rows that are garbage, leave part of ``[0, upto]`` uncovered for some pair, state an η
        above the exact distance, or (not strict) an evaluated configuration closer than
        ``m − ε(m)`` (the non-strict claim)."""
        n = len(self.world.pairs)
        rows = np.asarray(rows, float).reshape(-1, 8)
        if not np.isfinite(rows).all() or not np.isin(rows[:, 0], np.arange(n)).all():
            return "a row is not finite or names no pair"
        if not ((rows[:, 1] >= 0) & (rows[:, 1] < rows[:, 2]) & (rows[:, 2] <= 1)).all():
            return "a row's interval is not within [0, 1]"
        for k in range(n):
            mine = rows[rows[:, 0] == k]
            end = 0.0
            for ta, tb in mine[np.argsort(mine[:, 1], kind="stable")][:, 1:3]:
                if ta > end:
                    break
                end = max(end, tb)
            if end < upto:
                return f"pair {k}: [{end}, {upto}] uncovered"
        for r in rows:
            k = int(r[0])
            for t, eta in ((r[1], r[6]), (r[2], r[7])):
                d = self.distance(k, qa + t * (qb - qa))
                if eta > d * (1 + _LENIENT) + _LENIENT:
                    return f"η {eta} above the exact distance {d}"
                if not strict and d < margins[k] - _eps(margins[k]) - _LENIENT:
                    return f"evaluated configuration {d} m from contact, claimed >= {margins[k] - _eps(margins[k])}"
        return None

    def false_claims(self, c) -> str | None:
        """Why some claim of certificate ``c`` is false (``None``: every claim holds, as far as the
        oracle can tell)."""
        world, n = self.world, len(self.world.pairs)
        if tuple(c.pairs) != tuple(world.pairs):
            return "pairs"
        try:
            with np.errstate(over="ignore"):  # 2δ of δ = 1e308 is inf: then no margin matches
                ps = pair_settings(world, CheckerConfig(clearance=c.clearance, strict=c.strict))
        except oe.OmplExactError:
            return "clearance / strict"
        if tuple(c.margins) != ps.margins or tuple(c.strict_clearance) != tuple(0.5 * s for s in ps.strict2):
            return "margins / strict_clearance"
        if c.fingerprint != oe.world_fingerprint(world, c.margins, c.strict_clearance):
            return "fingerprint"
        Q = np.asarray(c.path, float)
        if Q.ndim != 2 or Q.shape[1] != world.nq or len(Q) < 2 or not np.isfinite(Q).all() or not (
                (Q >= world.lower - 1e-9) & (Q <= world.upper + 1e-9)).all():
            return "path"
        delta, strict, margins = c.clearance, c.strict, c.margins
        w = c.witness
        if c.free != (w is None):
            return "free / witness"
        n_proven = len(Q) - 1 if c.free else w.segment
        if not (0 <= n_proven <= len(Q) - 1) or (not c.free and n_proven == len(Q) - 1):
            return "witness segment"
        if len(c.entries) != n_proven or len(c.segment_clearance) != n_proven:
            return "entries / segment_clearance per segment"
        contact = delta - _LENIENT if strict else 0.0
        for i in range(n_proven):
            j = self.segment(Q[i], Q[i + 1], contact)
            if j.collides:
                return f"segment {i} is not free (oracle: {j.pair} at t = {j.t})"
            if not j.min_distance >= c.segment_clearance[i] - _LENIENT:
                return f"segment {i}: clearance {c.segment_clearance[i]} above the sampled {j.min_distance}"
            why = self.proof_broken(c.entries[i], Q[i], Q[i + 1], 1.0, margins, strict)
            if why:
                return f"segment {i}: {why}"
        if c.free:
            return None
        i, qa, qb = w.segment, Q[w.segment], Q[w.segment + 1]
        if tuple(w.pair) not in world.pairs:
            return "witness pair"
        k = list(world.pairs).index(tuple(w.pair))
        q = np.asarray(w.q, float)
        if q.shape != (world.nq,) or not (0.0 <= w.t <= 1.0) or not np.allclose(q, qa + w.t * (qb - qa), 0, 1e-9):
            return "witness q"
        if not (0.0 <= w.distance_bound <= margins[k]):
            return "witness distance_bound"
        d = self.distance(k, q)
        if d > w.distance_bound + 1e-6 * (1 + d) + _LENIENT:
            return f"witness: the pair is {d} m apart, not within {w.distance_bound}"
        if w.t_free is None:
            return None if w.t == 0.0 and len(w.entries) == 0 else "t_free None needs t = 0"
        if not (0.0 <= w.t_free <= w.t <= w.t_free + _TOLERANCE):
            return "t_free / t"
        if self.segment(qa, qa + w.t_free * (qb - qa), contact).collides:
            return "[0, t_free] is not free"
        why = self.proof_broken(w.entries, qa, qb, w.t_free, margins, strict)
        if why:
            return f"witness prefix: {why}"
        if w.t_free == 0.0 and i == 0:
            for kk in range(n):
                if self.distance(kk, qa) < margins[kk] - _eps(margins[kk]) - _LENIENT:
                    return "t_free = 0: the start is not free"
        return None


_DELETE = object()


def _numbers(x):
    return [2 * x, 0.5 * x, -x, 0.0, math.nan, math.inf, -math.inf, x + 1e-6, x - 1e-6, 1e308]


def edits(doc, judge, rng):
    """``(field, label, edited JSON text)`` for every field of ``doc`` (module docstring)."""
    out = []
    n_pairs = len(doc["pairs"])
    free = doc["free"]

    def add(field, label, fn):
        d = copy.deepcopy(doc)
        r = fn(d)
        out.append((field, label, d if r is None else r))

    def setter(*keys, value):
        def fn(d):
            where = d
            for key in keys[:-1]:
                where = where[key]
            if value is _DELETE:
                del where[keys[-1]]
            else:
                where[keys[-1]] = value(where[keys[-1]]) if callable(value) else value
        return fn

    for v in ("ompl-exact/certificate/1", "x", 2, _DELETE):
        add("schema", repr(v), setter("schema", value=v))
    for v in (not free, "true", None, _DELETE):
        add("free", repr(v), setter("free", value=v))
    delta = doc["clearance"]
    for v in _numbers(delta) + ["0.001", _DELETE]:
        add("clearance", repr(v), setter("clearance", value=v))
        if isinstance(v, float) and 0 <= v < 1e300:  # with the margins it implies, too
            ps = pair_settings(judge.world, CheckerConfig(clearance=v, strict=doc["strict"]))
            add("clearance", f"{v!r} + margins", lambda d, ps=ps, v=v: d.update(
                clearance=v, margins=list(ps.margins), strict_clearance=[0.5 * s for s in ps.strict2]))
    for v in (not doc["strict"], 1, None, _DELETE):
        add("strict", repr(v), setter("strict", value=v))
    add("strict", "flipped + its settings", lambda d: d.update(
        strict=not doc["strict"],
        margins=list(pair_settings(judge.world, CheckerConfig(delta, not doc["strict"])).margins),
        strict_clearance=[0.0 if doc["strict"] else delta] * n_pairs))
    for label, v in (("digest", lambda f: dict(f, digest="0" * 32)), ("no bodies", lambda f: dict(f, bodies={})),
                     ("empty", {}), ("string", "x"), ("deleted", _DELETE)):
        add("fingerprint", label, setter("fingerprint", value=v))
    p = doc["pairs"]
    for label, v in (("swap 0 1", [p[1], p[0]] + p[2:]), ("flip 0", [p[0][::-1]] + p[1:]), ("drop last", p[:-1]),
                     ("one more", p + [["body0", "ball"]]), ("renamed", [["bodyX", p[0][1]]] + p[1:]), ("empty", []),
                     ("deleted", _DELETE)):
        add("pairs", label, setter("pairs", value=v))
    m = doc["margins"]
    for v in _numbers(m[0]):
        add("margins", f"[0] = {v!r}", setter("margins", 0, value=v))
    for label, v in (("all x2", [2 * x for x in m]), ("all /2", [0.5 * x for x in m]), ("drop last", m[:-1]),
                     ("one more", m + [m[0]]), ("deleted", _DELETE)):
        add("margins", label, setter("margins", value=v))
    s = doc["strict_clearance"]
    for label, v in (("all δ", [delta] * n_pairs), ("all 0", [0.0] * n_pairs), ("[0] NaN", [math.nan] + s[1:]),
                     ("[0] -δ", [-delta] + s[1:]), ("[0] x2", [2 * s[0] + 1e-3] + s[1:]), ("drop last", s[:-1]),
                     ("deleted", _DELETE)):
        add("strict_clearance", label, setter("strict_clearance", value=v))
    Q = doc["path"]
    j = int(rng.integers(len(Q[0])))
    for label, v in (("+1e-3", lambda x: x + 1e-3), ("+1e-12", lambda x: x + 1e-12), ("-1e-2", lambda x: x - 1e-2),
                     ("NaN", math.nan), ("outside its limits", 99.0)):
        add("path", f"[1][{j}] {label}", setter("path", 1, j, value=v))
    for label, v in (("drop last", Q[:-1]), ("duplicate 0", [Q[0]] + Q), ("reversed", Q[::-1]),
                     ("short row", [Q[0][:-1]] + Q[1:]), ("deleted", _DELETE)):
        add("path", label, setter("path", value=v))
    sc = doc["segment_clearance"]
    if sc:
        i = int(rng.integers(len(sc)))
        for label, v in (("x2", 2 * sc[i]), ("+1e-6", sc[i] + 1e-6), ("/2", 0.5 * sc[i]), ("5 cm", 0.05),
                         ("NaN", math.nan), ("inf", math.inf), ("-1", -1.0),
                         ("oracle min + 1 mm",
                          judge.segment(np.array(Q[i]), np.array(Q[i + 1]), 0.0).min_distance + 1e-3)):
            add("segment_clearance", f"[{i}] {label}", setter("segment_clearance", i, value=v))
        add("segment_clearance", "all 5 cm", setter("segment_clearance", value=[0.05] * len(sc)))
    for label, v in (("drop last", sc[:-1]), ("one more", sc + [0.0]), ("deleted", _DELETE)):
        add("segment_clearance", label, setter("segment_clearance", value=v))
    out += [("entries", lab, d) for _, lab, d in _row_edits(doc, ("entries",), judge, rng, n_pairs)]
    for label, v in (("drop last segment", doc["entries"][:-1]), ("one more segment", doc["entries"] + [[]]),
                     ("deleted", _DELETE)):
        add("entries", label, setter("entries", value=v))
    if doc["entries"]:
        add("entries", "segment 0 emptied", setter("entries", 0, value=[]))
        add("entries", "a row of 7", setter("entries", 0, 0, value=lambda r: r[:7]))
        add("entries", "a row of strings", setter("entries", 0, 0, value=["a"] * 8))
    w = doc["witness"]
    if w is None:  # forged collisions on a free path
        Qn = np.array(Q)
        for seg, t, bound, t_free in ((len(Q) - 2, 0.5, 10.0, None), (len(Q) - 2, 0.5, m[0], 0.4995),
                                      (0, 0.0, m[0], None), (0, 0.0, m[0], 0.0)):
            q = (Qn[seg] + t * (Qn[seg + 1] - Qn[seg])).tolist()
            wit = {"segment": seg, "t": t, "q": q, "pair": p[0], "distance_bound": bound, "t_free": t_free,
                   "entries": []}
            add("witness", f"forged at segment {seg}, t {t}, bound {bound}, t_free {t_free}",
                lambda d, wit=wit, seg=seg: d.update(free=False, witness=wit, entries=d["entries"][:seg],
                                                     segment_clearance=d["segment_clearance"][:seg]))
        add("witness", "an object on a free path", setter("witness", value={"segment": 0}))
        add("witness", "deleted", setter("witness", value=_DELETE))
        return out
    qa, qb = np.array(Q[w["segment"]]), np.array(Q[w["segment"] + 1])
    for v in (1, -1):
        add("witness", f"segment {v:+d}", setter("witness", "segment", value=lambda x, v=v: x + v))
    for v in (0.5, "0", True):
        add("witness", f"segment {v!r}", setter("witness", "segment", value=v))
    for dt in (1e-4, -1e-4, -2e-3, 5e-3):
        t = w["t"] + dt
        add("witness", f"t {dt:+g}, q moved along",
            lambda d, t=t: d["witness"].update(t=t, q=(qa + t * (qb - qa)).tolist()))
        add("witness", f"t {dt:+g} alone", setter("witness", "t", value=t))
    for v in (math.nan, -1.0, 2.0):
        add("witness", f"t {v!r}", setter("witness", "t", value=v))
    for label, v in (("+1e-3", lambda x: x + 1e-3), ("+1e-12", lambda x: x + 1e-12)):
        add("witness", f"q[0] {label}", setter("witness", "q", 0, value=v))
    add("witness", "q short", setter("witness", "q", value=lambda q: q[:-1]))
    k = int(rng.integers(n_pairs))
    for label, v in (("another pair", p[k] if p[k] != w["pair"] else p[(k + 1) % n_pairs]),
                     ("flipped", w["pair"][::-1]), ("unknown", ["nobody", "else"])):
        add("witness", f"pair {label}", setter("witness", "pair", value=v))
    for v in _numbers(w["distance_bound"]) + [10.0]:
        add("witness", f"distance_bound {v!r}", setter("witness", "distance_bound", value=v))
    for label, v in (("None", None), ("+1e-3", w["t_free"] and w["t_free"] + 1e-3),
                     ("-1e-3", w["t_free"] and w["t_free"] - 1e-3), ("= t", w["t"]), ("0", 0.0), ("NaN", math.nan)):
        add("witness", f"t_free {label}", setter("witness", "t_free", value=v))
    out += [("witness", "entries: " + lab, d)
            for _, lab, d in _row_edits(doc, ("witness", "entries"), judge, rng, n_pairs)]
    add("witness", "entries dropped", setter("witness", "entries", value=[]))
    add("witness", "an extra key", setter("witness", "note", value="x"))
    for key in ("entries", "t_free", "q"):
        add("witness", f"{key} missing", setter("witness", key, value=_DELETE))
    add("witness", "null", setter("witness", value=None))
    return out


def _row_edits(doc, keys, judge, rng, n_pairs):
    """Edits of single entries (``keys`` leads to the per-segment lists, or to the witness's rows)."""
    out = []
    where = doc
    for key in keys:
        where = where[key]
    if not where:
        return out
    if keys == ("entries",):
        segs = [i for i, e in enumerate(where) if e]
        if not segs:
            return out
        i = int(rng.choice(segs))
        rows_of = lambda d: d["entries"][i]  # noqa: E731
        qa, qb = np.array(doc["path"][i]), np.array(doc["path"][i + 1])
    else:
        rows_of = lambda d: d["witness"]["entries"]  # noqa: E731
        qa, qb = np.array(doc["path"][doc["witness"]["segment"]]), np.array(doc["path"][doc["witness"]["segment"] + 1])
    rows = rows_of(doc)
    for r in rng.choice(len(rows), size=min(3, len(rows)), replace=False).tolist():
        row = rows[r]
        k, ta = int(row[0]), row[1]
        d_a = judge.distance(k, qa + ta * (qb - qa))

        def change(label, fn, r=r):
            d = copy.deepcopy(doc)
            fn(rows_of(d), r)
            out.append(("entries", f"row {r}: {label}", d))

        def cell(c, v):
            return lambda rs, r: rs[r].__setitem__(c, v(rs[r][c]) if callable(v) else v)

        change("deleted", lambda rs, r: rs.pop(r))
        change("duplicated", lambda rs, r: rs.insert(r, list(rs[r])))
        change("rows reversed", lambda rs, r: rs.reverse())
        change("moved to the end", lambda rs, r: rs.append(rs.pop(r)))
        change("another pair", cell(0, (k + 1) % n_pairs))
        change("pair out of range", cell(0, n_pairs))
        change("pair 0.5", cell(0, 0.5))
        for label, c, v in (("t_a +1e-3", 1, lambda x: x + 1e-3), ("t_a -1e-3", 1, lambda x: x - 1e-3),
                            ("t_a NaN", 1, math.nan), ("t_b -1e-3", 2, lambda x: x - 1e-3),
                            ("t_b +1e-3", 2, lambda x: x + 1e-3), ("t_b = t_a", 2, ta),
                            ("λ 0", 3, 0.0), ("λ /2", 3, lambda x: 0.5 * x), ("λ x2", 3, lambda x: 2 * x),
                            ("λ -1", 3, -1.0), ("λ inf", 3, math.inf), ("ref_t 0.5", 4, 0.5), ("ref_t -1", 4, -1.0),
                            ("ref_t 2", 4, 2.0), ("ref_len 0", 5, 0.0), ("ref_len 10", 5, 10.0),
                            ("η_a above the exact distance", 6, d_a + 1e-6), ("η_a x0.5", 6, lambda x: 0.5 * x),
                            ("η_a +1 mm", 6, lambda x: x + 1e-3), ("η_a NaN", 6, math.nan), ("η_b -1", 7, -1.0),
                            ("η_b x0.9", 7, lambda x: 0.9 * x), ("η_b +1e-9", 7, lambda x: x + 1e-9)):
            change(label, cell(c, v))
    return out


@pytest.fixture(scope="module")
def certificates():
    """Genuine certificates on the gadget world: free and colliding (with proven segments before
    the witness's), strict and not, compiled and Python backends."""
    world = gadget_world()
    out = []
    for backend, strict in (("compiled", False), ("compiled", True), ("python", False)):
        certs = [oe.certify(world, p, 1e-3, strict=strict, backend=backend)
                 for p in walk_paths(world, np.random.default_rng(7), 10, 3, 0.2)]
        out.append(next(c for c in certs if c.free))
        out.append(next(c for c in certs if not c.free and c.witness.segment > 0 and c.witness.t_free))
    return world, Judge(world), out


def test_genuine_certificates_verify_and_the_judge_agrees(certificates):
    world, judge, certs = certificates
    for c in certs:
        assert oe.verify(world, c, path=c.path).ok
        assert judge.false_claims(c) is None, judge.false_claims(c)


@pytest.mark.slow
def test_no_edit_makes_verify_accept_a_false_claim(certificates):
    world, judge, certs = certificates
    rng = np.random.default_rng(17)
    fields, outcomes, false_ok = Counter(), Counter(), []
    for c in certs:
        doc = json.loads(c.to_json())
        for field, label, edited in edits(doc, judge, rng):
            fields[field] += 1
            variants = [edited]
            try:  # the forger recomputes the fingerprint for the edited settings
                fp = oe.world_fingerprint(world, edited["margins"], edited["strict_clearance"])
                if fp != edited.get("fingerprint"):
                    variants.append(dict(edited, fingerprint=fp))
            except (KeyError, TypeError, ValueError):
                pass
            for forged in variants:
                try:
                    cert = oe.PathCertificate.from_json(json.dumps(forged))
                except oe.CertificateFormatError:
                    outcomes["format error"] += 1
                    continue
                v = oe.verify(world, cert)
                why = judge.false_claims(cert)
                outcomes[("ok" if v.ok else "refused", "false" if why else "harmless")] += 1
                if v.ok and why:
                    false_ok.append((field, label, why))
                if not v.ok:
                    assert v.reason
                if not np.array_equal(np.asarray(cert.path), c.path):  # another path: refused when tied to ours
                    assert not oe.verify(world, cert, path=c.path).ok
    assert not false_ok, false_ok[:10]
    assert all(fields[f] >= 3 for f in json.loads(certs[1].to_json())), fields
    # The fuzz must bite: many edits make a claim false (all refused, above), a few are harmless.
    assert outcomes[("refused", "false")] >= 300 and outcomes[("ok", "harmless")] >= 10, outcomes
