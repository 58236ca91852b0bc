"""``verify``: accepts every genuine certificate (both backends, primitives and meshes, strict
and not, free and colliding) and rejects every tampered one in a fuzz test — an interval removed
or shrunk, an η raised above coal's exact distance (the oracle's), a λ lowered, entries missing,
a different world (and a forged fingerprint over a world the path collides in), a moved witness,
truncated JSON — and every claim it cannot re-derive: edited settings, a raised segment clearance,
a forged collision, another path, another pair list, a witness's free prefix (the field-by-field
fuzz is tests/test_verify_fuzz.py). Bad input gives typed errors. The verifier imports nothing of
the checker (its restated constants are compared in tests/test_constants.py)."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import json
from pathlib import Path

import coal
import numpy as np
import pytest

import ompl_exact as oe
from conftest import gadget_world, walk_paths
from oracle import Oracle
from test_adversarial import slider_graze

BACKENDS = ["python", "compiled"]
V = importlib.import_module("ompl_exact.verify")  # the module (the package exports the function)




@pytest.fixture(scope="module")
def genuine(gadget, ur5_thin):
    """(world, certificate) pairs: gadget paths both ways on both backends, strict and not, and
    short UR5 paths among meshes (wires, torus)."""
    out = []
    for backend in BACKENDS:
        for strict, rng in ((False, 1), (True, 2)):
            for path in walk_paths(gadget, np.random.default_rng(rng), 5, 4, 0.3):
                out.append((gadget, oe.certify(gadget, path, 2e-3, strict=strict, backend=backend)))
        for path in walk_paths(ur5_thin, np.random.default_rng(3), 3, 3, 0.15):
            out.append((ur5_thin, oe.certify(ur5_thin, path, 1e-3, backend=backend)))
    assert sum(c.free for _, c in out) >= 8 and sum(not c.free for _, c in out) >= 4
    return out


def test_accepts_every_genuine_certificate(genuine):
    for world, c in genuine:
        for cert in (c, oe.PathCertificate.from_json(c.to_json())):
            v = oe.verify(world, cert, path=c.path)
            assert v.ok, v.reason
            assert v.free == c.free and v.segments == len(c.entries)
            assert v.clearance == c.clearance and v.strict == c.strict
            assert len(v.segment_clearance) == len(c.entries)
            assert all(o >= sc - 1e-11 for o, sc in zip(v.segment_clearance, c.segment_clearance))
            if c.free:
                assert v.entries == sum(len(e) for e in c.entries) and v.clearance_bound > 0.0
                assert v.clearance_bound == min(v.segment_clearance)
            else:
                w = c.witness
                assert (v.witness_segment, v.witness_t, v.witness_pair, v.t_free) == (w.segment, w.t, w.pair, w.t_free)
                assert v.entries == sum(len(e) for e in c.entries) + len(w.entries)


def _with(c, **kw):
    return dataclasses.replace(c, **kw)


def _mutate_entries(c, seg, fn):
    entries = [e.copy() for e in c.entries]
    entries[seg] = fn(entries[seg])
    return _with(c, entries=entries)


def test_rejects_every_tampered_certificate(genuine):
    """Fuzz: each mutation makes the certificate's claim unproven; verify must say so."""
    rng = np.random.default_rng(11)
    judges = {}
    tried = {"removed": 0, "shrunk": 0, "eta": 0, "lambda": 0, "nan": 0, "segments": 0, "witness": 0, "free": 0}
    for world, c in genuine:
        oracle = judges.setdefault(id(world), Oracle(world))
        tampered = []
        if c.entries:
            for _ in range(4):
                i = int(rng.integers(len(c.entries)))
                e = c.entries[i]
                r = int(rng.integers(len(e)))
                tampered.append(("removed", _mutate_entries(c, i, lambda a: np.delete(a, r, axis=0))))
                shrink = lambda a: (a.__setitem__((r, 2), a[r, 1] + 0.5 * (a[r, 2] - a[r, 1])), a)[1]
                tampered.append(("shrunk", _mutate_entries(c, i, shrink) if e[r, 2] > e[r, 1] else None))
                # η raised above the exact distance at its configuration (so it is no lower bound)
                side = int(rng.integers(2))
                k, t = int(e[r, 0]), e[r, 1 + side]
                q = c.path[i] + t * (c.path[i + 1] - c.path[i])
                d = oracle.pair_distance(oracle.names.index(world.pairs[k]), q)
                if d > 0:
                    raise_eta = lambda a: (a.__setitem__((r, 6 + side), d + 1e-6), a)[1]
                    tampered.append(("eta", _mutate_entries(c, i, raise_eta)))
                if e[r, 3] > 1e-6:
                    tampered.append(("lambda", _mutate_entries(c, i, lambda a: (a.__setitem__((r, 3), 0.0), a)[1])))
                tampered.append(("nan", _mutate_entries(c, i, lambda a: (a.__setitem__((r, int(rng.integers(8))),
                                                                                       np.nan), a)[1])))
            tampered.append(("segments", _with(c, entries=c.entries[:-1])))
        if not c.free:
            w = c.witness
            tampered.append(("witness", _with(c, witness=dataclasses.replace(w, q=w.q + 1e-3))))
            tampered.append(("witness", _with(c, witness=dataclasses.replace(w, segment=w.segment + 1))
                             if w.segment + 1 < len(c.path) - 1 else None))
            qa, qb = c.path[w.segment], c.path[w.segment + 1]
            if oracle.pair_distance(oracle.names.index(w.pair), w.q) > 1e-6:  # a pseudo-collision
                tampered.append(("witness", _with(c, witness=dataclasses.replace(w, distance_bound=0.0))))
            tampered.append(("free", _with(c, free=True)))
            assert np.allclose(w.q, qa + w.t * (qb - qa))
        for kind, bad in tampered:
            if bad is None:
                continue
            tried[kind] += 1
            v = oe.verify(world, bad)
            assert not v.ok, f"{kind}: a tampered certificate verified"
            assert v.reason
    assert all(n > 0 for n in tried.values()), tried


def test_reason_names_the_first_bad_entry(gadget):
    c = next(c for c in (oe.certify(gadget, p, 1e-3) for p in walk_paths(gadget, np.random.default_rng(4), 6, 3, 0.2))
             if c.free)
    e = c.entries[1]
    r = 0
    v = oe.verify(gadget, _mutate_entries(c, 1, lambda a: np.delete(a, r, axis=0)))
    k = int(e[r, 0])
    assert not v.ok and v.segment == 1 and v.pair == gadget.pairs[k] and "covered by no entry" in v.reason


def test_different_world_is_rejected(genuine):
    world, c = next((w, c) for w, c in genuine if w.nq == 8 and c.free)
    other = gadget_world()
    assert oe.verify(other, c).ok  # the same world, built again: same fingerprint
    other.add_obstacle("extra", coal.Sphere(0.01), [5.0, 5.0, 5.0])
    v = oe.verify(other, c)
    assert not v.ok and "different world" in v.reason and "extra" in v.reason
    moved = slider_graze(1e-4)
    v = oe.verify(moved, c)
    assert not v.ok and "different world" in v.reason


def test_forged_fingerprint_does_not_help():
    """A certificate for a free pass, its fingerprint forged to match a world where the pass cuts
    0.05 mm into the wire: the replay itself fails (the fingerprint is not what proves)."""
    path = [np.array([-0.5]), np.array([0.5])]
    c = oe.certify(slider_graze(1e-4), path, 0.0)
    assert c.free and oe.verify(slider_graze(1e-4), c).ok
    deep = slider_graze(-5e-5)
    assert Oracle(deep).check(path[0], path[1], floor=1e-5).collides
    forged = _with(c, fingerprint=oe.world_fingerprint(deep, c.margins, c.strict_clearance))
    v = oe.verify(deep, forged)
    assert not v.ok and "different world" not in v.reason


def test_truncated_json_is_a_typed_error(genuine):
    rng = np.random.default_rng(5)
    for _, c in genuine[:6]:
        text = c.to_json()
        for cut in rng.integers(1, len(text) - 1, size=12):
            with pytest.raises(oe.CertificateFormatError):
                oe.PathCertificate.from_json(text[:cut])


def test_bad_input(gadget, genuine):
    _, c = genuine[0]
    for bad in ("cert.json", None, {"free": True}):
        with pytest.raises(oe.InvalidTypeError, match="PathCertificate"):
            oe.verify(gadget, bad)
    path = c.path.copy()
    path[1, 0] = np.nan
    v = oe.verify(gadget, _with(c, path=path))
    assert not v.ok and "path[1][0]" in v.reason
    v = oe.verify(gadget, _with(c, path=c.path[:, :3]))
    assert not v.ok and "configurations" in v.reason
    v = oe.verify(gadget, _with(c, fingerprint="nonsense"))
    assert not v.ok and "different world" in v.reason


def test_verifier_imports_nothing_of_the_checker():
    source = Path(oe.__file__).with_name("verify.py").read_text(encoding="utf-8")
    imported = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            imported |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add("." * node.level + (node.module or ""))
    assert imported <= {"__future__", "hashlib", "math", "time", "weakref", "dataclasses", "coal", "numpy",
                        "pinocchio", ".errors"}, imported


@pytest.mark.parametrize("world_name", ["gadget", pytest.param("ur5_thin", marks=pytest.mark.slow)])
def test_motion_bound_covers_the_real_motion(world_name, request):
    """The verifier's Λ (global, and local about a reference point) is at least the length of the
    curves the bodies' points really trace, measured densely in the frame of the pair's deepest
    common ancestor joint — its soundness does not rest on the checker's λ."""
    import pinocchio as pin

    from ompl_exact.viewer import tessellate

    world = request.getfixturevalue(world_name)
    model, gm = world.model, world.collision_model
    data, gdata = model.createData(), pin.GeometryData(gm)
    motion = V._Motion(world)
    tools = V._tools(world)
    points = [tessellate(go.geometry)[0] for go in gm.geometryObjects]
    rng = np.random.default_rng(21)
    checked = 0
    for _ in range(6):
        qa, qb = world.random_configuration(rng), world.random_configuration(rng)
        qb = qa + rng.uniform(0.05, 0.5) * (qb - qa)
        ta, tb = np.sort(rng.uniform(0, 1, 2))
        ts = np.linspace(ta, tb, 300)
        frames = []
        for t in ts:
            pin.forwardKinematics(model, data, qa + t * (qb - qa))
            pin.updateGeometryPlacements(model, data, gm, gdata)
            frames.append(([M.copy() for M in data.oMi], [M.copy() for M in gdata.oMg]))
        seg = V._Segment(world, qa, qb, tools)
        rt = float(rng.uniform(0, 1))
        ell = max(abs(ta - rt), abs(tb - rt))
        placed = seg.at(rt)
        for k in rng.choice(len(world.pairs), size=min(12, len(world.pairs)), replace=False):
            pair = world.pair_indices[k]
            chains = [motion.bodies[g][2] for g in pair]
            n = 0
            while n < min(map(len, chains)) and chains[0][n] == chains[1][n]:
                n += 1
            anc = chains[0][n - 1] if n else 0
            length = 0.0
            for g in pair:
                Ms = [(f[0][anc].inverse() * f[1][g]).homogeneous for f in frames]
                X = np.array([points[g] @ M[:3, :3].T + M[:3, 3] for M in Ms])
                length += float(np.max(np.sum(np.linalg.norm(np.diff(X, axis=0), axis=2), axis=0)))
            dq = np.abs(qb - qa)
            L_global = motion.bound(k, pair, dq, ta, tb)
            e = [motion.axis_distances(g, placed) if motion.bodies[g][2] else None for g in pair]
            L_local = motion.bound(k, pair, dq, ta, tb, e, ell)
            assert length <= L_global * (1 + 1e-9) + 1e-12, (world.pairs[k], length, L_global)
            assert length <= L_local * (1 + 1e-9) + 1e-12, (world.pairs[k], length, L_local)
            checked += 1
    assert checked >= 30


def test_malformed_certificate_objects_fail_without_crashing(genuine):
    """Objects no JSON reader would make (built in code): still a failed verification."""
    world, c = next((w, c) for w, c in genuine if not c.free)
    n_seg = len(c.path) - 1
    bad = [_with(c, witness=dataclasses.replace(c.witness, segment=n_seg)),
           _with(c, witness=dataclasses.replace(c.witness, segment="0")),
           _with(c, witness=dataclasses.replace(c.witness, pair=("nobody", "else"))),
           _with(c, witness=dataclasses.replace(c.witness, q=c.witness.q[:2])),
           _with(c, witness=dataclasses.replace(c.witness, distance_bound=float("nan"))),
           _with(c, witness=None),
           _with(c, path=[[0.0, 1.0], [0.0]]),
           _with(c, strict_clearance="x"),
           _with(c, margins=[None])]
    world_f, f = next((w, c) for w, c in genuine if c.free)
    bad_free = [_with(f, entries=[np.zeros((3, 7))] + f.entries[1:]),
                _with(f, entries=[[["a"] * 8]] + f.entries[1:]),
                _with(f, witness=c.witness)]
    for w, cert in [(world, b) for b in bad] + [(world_f, b) for b in bad_free]:
        v = oe.verify(w, cert)
        assert not v.ok and v.reason


def test_json_with_junk_values_never_crashes_nor_verifies(genuine):
    """Fuzz the JSON form: any field replaced by junk gives a typed error, or a certificate that
    fails verification — unless the field is one verify does not use."""
    unused = set()  # every field is a claim verify re-derives
    junk = [None, "x", [], {}, -1, 1e308, [[1, 2]], True, [None]]
    rng = np.random.default_rng(8)
    for world, c in genuine[::3]:
        doc = json.loads(c.to_json())
        for key in doc:
            for value in rng.choice(len(junk), 3, replace=False):
                bad = dict(doc, **{key: junk[value]})
                try:
                    cert = oe.PathCertificate.from_json(json.dumps(bad))
                except oe.CertificateFormatError:
                    continue
                v = oe.verify(world, cert)
                assert key in unused or not v.ok or bad[key] == doc[key], (key, junk[value])


@pytest.mark.parametrize("world_name", ["gadget", pytest.param("ur5_thin", marks=pytest.mark.slow)])
def test_distance_check_is_sound_against_exact_distances(world_name, request):
    """The verifier's η check never accepts an η above coal's exact distance (the judge's), and
    accepts one 1 µm below it: meshes (wires, torus, UR5 links) and every primitive kind."""
    from ompl_exact.judge import Judge

    world = request.getfixturevalue(world_name)
    judge, tools = Judge(world), V._tools(world)
    assert list(judge.names) == list(world.pairs)
    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(20):
        q = world.random_configuration(rng)
        seg = V._Segment(world, q, q, tools)
        for k in range(len(world.pairs)):
            d = judge.pair_distance(k, q)
            if d <= 0.0:
                continue
            assert not seg.at_least(k, 0.0, d * (1 + 1e-9) + 1e-9), (world.pairs[k], d)
            assert seg.at_least(k, 0.0, d - 1e-6 * (1 + d)), (world.pairs[k], d)
            checked += 1
    assert checked > 300


def test_broad_phase_entries_verify_and_tampering_them_is_refused():
    """A world of 64+ pairs, where the compiled core settles most pairs of a few-joint segment by its
    broad phase (entry [0, 1], η = box gaps): every pair is covered on every segment, the verifier
    accepts the certificate, and raising one such η above coal's exact distance is refused."""
    model, gm = oe.linkage(14, length=0.1, radius=0.01, axes="zyx")
    world = oe.CollisionWorld.from_model(model, gm)
    world.add_obstacle("post", coal.Cylinder(0.01, 1.0), np.array([0.6, 0.6, 0.5]))
    assert len(world.pairs) >= 64
    rng = np.random.default_rng(4)
    q = np.zeros(world.nq)
    assert world.is_valid(q, 1e-3)
    path = [q]
    while len(path) < 6:  # one joint per segment, as a walk
        nxt = path[-1].copy()
        nxt[int(rng.integers(world.nq))] += rng.uniform(-0.3, 0.3)
        if world.is_valid(nxt, 1e-3):
            path.append(nxt)
    c = oe.certify(world, path, clearance=1e-3, backend="compiled")
    assert c.free
    broad = []
    for i, e in enumerate(c.entries):
        assert set(e[:, 0].astype(int)) == set(range(len(world.pairs)))  # every pair covered
        # A broad-phase entry spans [0, 1] about ref_t = 0 with η_a = η_b + λ_i + λ_j (the boxes'
        # growth), at least the pair's λ; a capsule-settled entry has |η_a − η_b| ≤ λ (the two
        # capsules move at most λ relative to each other), equal only by coincidence.
        broad += [(i, r) for r in range(len(e)) if e[r, 1] == 0.0 and e[r, 2] == 1.0 and e[r, 4] == 0.0
                  and e[r, 3] > 0.0 and e[r, 6] - e[r, 7] >= e[r, 3] * (1.0 - 1e-12)]
    assert oe.verify(world, c).ok
    assert len(broad) > len(world.pairs)  # settled without bisection on most segments
    for i, r in broad[:: max(1, len(broad) // 8)]:
        e = c.entries[i]
        k = int(e[r, 0])
        d = world.pair_distances(path[i + 1])[k]
        bad = _mutate_entries(c, i, lambda a: (a.__setitem__((r, 7), d + 1e-6), a)[1])
        assert not oe.verify(world, bad).ok


# ------------------------------------------------------------------ every claim re-derived
def _free_and_colliding(genuine, strict=False):
    return (next((w, c) for w, c in genuine if c.free and c.strict == strict and w.nq == 8),
            next((w, c) for w, c in genuine if not c.free and c.strict == strict and w.nq == 8))


def _forged(world, c, **kw):
    """``c`` edited, its fingerprint recomputed for the edit (anyone can: it is a hash)."""
    bad = _with(c, **kw)
    return _with(bad, fingerprint=oe.world_fingerprint(world, bad.margins, bad.strict_clearance))


def test_edited_settings_are_refused(genuine):
    """A genuine free certificate's header edited to ``strict=True, clearance=0.05``: refused by
    name; with margins, strict clearances and fingerprint edited to match, (★) with s = 5 cm fails."""
    world, c = _free_and_colliding(genuine)[0]
    v = oe.verify(world, _with(c, strict=True, clearance=0.05))
    assert not v.ok and "margins" in v.reason and "clearance = 0.05" in v.reason
    n = len(c.pairs)
    v = oe.verify(world, _forged(world, c, strict=True, clearance=0.05, margins=(0.05 + 1e-5,) * n,
                                 strict_clearance=(0.05,) * n))
    assert not v.ok and "(★) fails" in v.reason
    for kw in ({"clearance": 2 * c.clearance}, {"strict": True}, {"clearance": -1.0}, {"clearance": float("nan")},
               {"margins": (c.margins[0] * 2,) + c.margins[1:]}, {"strict_clearance": (1e-3,) * n},
               {"margins": c.margins[:-1]}):
        v = oe.verify(world, _forged(world, c, **kw))
        assert not v.ok and v.reason, kw
    # A weaker claim in the same words is still refused unless it is what the settings imply.
    assert not oe.verify(world, _forged(world, c, clearance=5e-4)).ok
    assert oe.verify(world, _forged(world, c, clearance=5e-4, margins=(5e-4,) * n)).ok  # harmless: weaker


def test_raised_segment_clearance_is_refused(genuine):
    """Every ``segment_clearance`` set to 5 cm: above the verifier's own bound, refused. The
    verifier's own numbers are accepted, a micrometre above them is not."""
    world, c = _free_and_colliding(genuine)[0]
    v = oe.verify(world, c)
    assert v.ok and max(v.segment_clearance) < 0.05
    bad = oe.verify(world, _with(c, segment_clearance=(0.05,) * len(c.segment_clearance)))
    assert not bad.ok and "segment_clearance" in bad.reason and bad.segment == 0
    assert oe.verify(world, _with(c, segment_clearance=v.segment_clearance)).ok
    for i in range(len(c.segment_clearance)):
        raised = list(v.segment_clearance)
        raised[i] += 1e-6
        bad = oe.verify(world, _with(c, segment_clearance=tuple(raised)))
        assert not bad.ok and bad.segment == i
    for wrong in ((), c.segment_clearance + (0.0,), (float("nan"),) * len(c.segment_clearance)):
        assert not oe.verify(world, _with(c, segment_clearance=wrong)).ok
    assert oe.verify(world, _with(c, segment_clearance=(-1.0,) * len(c.segment_clearance))).ok  # weaker: harmless


def test_forged_collision_is_refused(genuine):
    """A free path's certificate replaced by a "collision" with a forged witness (distance bound
    10 m, no entries): refused — as is every other forged witness on that free path."""
    world, c = _free_and_colliding(genuine)[0]
    i = len(c.path) - 2
    qa, qb = c.path[i], c.path[i + 1]
    w = oe.Witness(i, 0.5, qa + 0.5 * (qb - qa), world.pairs[0], 10.0, None)
    kw = dict(free=False, entries=c.entries[:i], segment_clearance=c.segment_clearance[:i])
    v = oe.verify(world, _with(c, witness=w, **kw))
    assert not v.ok and "distance_bound" in v.reason
    witnesses = [dataclasses.replace(w, distance_bound=c.margins[0]),  # no collision there
                 dataclasses.replace(w, distance_bound=c.margins[0], t_free=0.4995)]
    for k in range(len(world.pairs)):
        witnesses.append(oe.Witness(i, 0.0, qa.copy(), world.pairs[k], c.margins[k], None))  # the free start
    for bad in witnesses:
        v = oe.verify(world, _with(c, witness=bad, **kw))
        assert not v.ok and v.reason, bad


def test_the_witness_prefix_is_replayed(genuine):
    """A colliding certificate's ``t_free`` is re-derived: its entries must cover ``[0, t_free]``
    for every pair and the witness lie at most the tolerance past it."""
    world, c = _free_and_colliding(genuine)[1]
    w = c.witness
    assert w.t_free is not None and len(w.entries) and oe.verify(world, c).ok
    tol = V.FIRST_COLLISION_TOLERANCE
    bad = [dataclasses.replace(w, t_free=w.t - 2 * tol),                     # the witness too far past it
           dataclasses.replace(w, t_free=w.t),                                # more claimed than covered
           dataclasses.replace(w, t_free=w.t + 1e-6),                          # past the witness
           dataclasses.replace(w, t_free=None),                               # the start is no witness (t > 0)
           dataclasses.replace(w, entries=w.entries[1:]),
           dataclasses.replace(w, entries=np.zeros((0, 8))),
           dataclasses.replace(w, entries=w.entries[w.entries[:, 0] != w.entries[0, 0]])]  # a pair missing
    raised = w.entries.copy()
    raised[0, 6] = 1.0
    bad.append(dataclasses.replace(w, entries=raised))                          # an η no lower bound
    lowered = w.entries.copy()
    lowered[:, 3] = 0.0
    bad.append(dataclasses.replace(w, entries=lowered))                         # λ below the verifier's
    for b in bad:
        v = oe.verify(world, _with(c, witness=b))
        assert not v.ok and v.reason
    halved = dataclasses.replace(w, t_free=0.5 * w.t_free)  # less claimed, but then too far from the witness
    assert not oe.verify(world, _with(c, witness=halved)).ok


def test_witness_at_the_start_of_the_path():
    """``t_free = None`` (the path's start within a margin) needs ``t = 0``; ``t_free = 0`` on the
    first segment makes the verifier check the start itself."""
    world = slider_graze(-5e-3)  # the sphere meets the wire at |x| < 8.94 mm
    inside = oe.certify(world, [np.array([-0.0089]), np.array([0.5])], 0.0)
    assert not inside.free and inside.witness.t_free is None and inside.witness.t == 0.0
    assert oe.verify(world, inside).ok
    v = oe.verify(world, _with(inside, witness=dataclasses.replace(inside.witness, t_free=0.0)))
    assert not v.ok and "start" in v.reason  # [0, 0] claimed free: it is not
    near = oe.certify(world, [np.array([-0.0094]), np.array([0.5])], 0.0)  # 0.39 mm away, contact at t ≈ 9e-4
    assert not near.free and near.witness.t_free == 0.0 and len(near.witness.entries) == 0
    v = oe.verify(world, near)
    assert v.ok and v.t_free == 0.0
    assert not oe.verify(world, _with(near, witness=dataclasses.replace(near.witness, t_free=None))).ok


def test_path_argument(genuine):
    world, c = _free_and_colliding(genuine)[0]
    assert oe.verify(world, c, path=list(c.path)).ok
    other = c.path.copy()
    other[1, 0] += 1e-12
    for p in (other, c.path[:-1], c.path[:, :3]):
        v = oe.verify(world, c, path=p)
        assert not v.ok and "another path" in v.reason
    with pytest.raises(oe.InvalidArgumentError, match="path"):
        oe.verify(world, c, path=[[0.0, 1.0], [0.0]])


def test_pairs_are_the_worlds(genuine):
    """The pair list is compared name for name (its fingerprint digest is the world's, not the
    certificate's: a forger keeps it)."""
    world, c = _free_and_colliding(genuine)[0]
    p = list(c.pairs)
    swapped = tuple([p[1], p[0]] + p[2:])
    flipped = tuple([(p[0][1], p[0][0])] + p[1:])
    for pairs in (swapped, flipped, tuple(p[:-1]), tuple(p + [("body0", "ball")]), ()):
        v = oe.verify(world, _with(c, pairs=pairs))
        assert not v.ok and "pairs" in v.reason


def test_a_larger_clearance_claimed_on_smaller_bounds_is_refused(gadget):
    """A certificate made with δ = 10 µm relabelled with a δ above the smallest exact distance
    (the oracle's) at its evaluated configurations, margins and fingerprint to match: (★) and
    every η still hold, but the non-strict claim — every evaluated configuration at least δ − ε
    from contact — is false, and refused."""
    oracle = Oracle(gadget)
    tried = 0
    for path in walk_paths(gadget, np.random.default_rng(4), 6, 3, 0.2):
        c = oe.certify(gadget, path, 0.0)
        if not c.free:
            continue
        d = min(oracle.pair_distance(oracle.names.index(gadget.pairs[int(r[0])]),
                                     c.path[i] + t * (c.path[i + 1] - c.path[i]))
                for i, e in enumerate(c.entries) for r in e for t in r[1:3])
        n, delta = len(c.pairs), d + 1e-4
        assert oe.verify(gadget, _forged(gadget, c, clearance=1e-6)).ok  # weaker, and what the margins say
        v = oe.verify(gadget, _forged(gadget, c, clearance=delta, margins=(delta,) * n))
        assert not v.ok and "non-strict claim" in v.reason
        tried += 1
    assert tried >= 2


def test_results_are_the_verifiers_own_numbers(genuine):
    """Nothing in the result is copied from the certificate: a harmless edit of a claim (a lower
    segment clearance) leaves the result's numbers unchanged."""
    world, c = _free_and_colliding(genuine)[0]
    v = oe.verify(world, c)
    low = oe.verify(world, _with(c, segment_clearance=tuple(x / 2 for x in c.segment_clearance)))
    assert low.ok and low.segment_clearance == v.segment_clearance and low.clearance_bound == v.clearance_bound
    assert json.loads(c.to_json())["segment_clearance"] == list(c.segment_clearance)
