"""``verify``: accepts every genuine certificate (both backends, primitives and meshes, strict
and not, free and colliding) and rejects every tampered one in a fuzz test — an interval removed
or shrunk, an η raised above coal's exact distance (the oracle's), a λ lowered, entries missing,
a different world (and a forged fingerprint over a world the path collides in), a moved witness,
truncated JSON. Bad input gives typed errors. The verifier imports nothing of the checker."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import coal
import numpy as np
import pytest

import ompl_exact as oe
from conftest import gadget_world, walk_paths
from oracle import Oracle
from test_adversarial import slider_graze

BACKENDS = ["python", "compiled"]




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
            v = oe.verify(world, cert)
            assert v.ok, v.reason
            assert v.free == c.free and v.segments == len(c.entries)
            if c.free:
                assert v.entries == sum(len(e) for e in c.entries) and v.clearance_bound > 0.0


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


@pytest.mark.parametrize("world_name", ["gadget", "ur5_thin"])
def test_motion_bound_covers_the_real_motion(world_name, request):
    """The verifier's Λ (global, and local about a reference point) is at least the length of the
    curves the bodies' points really trace, measured densely in the frame of the pair's deepest
    common ancestor joint — its soundness does not rest on the checker's λ."""
    import pinocchio as pin

    import importlib

    from ompl_exact.viewer import tessellate

    V = importlib.import_module("ompl_exact.verify")  # the module (the package exports the function)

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
    import json

    unused = {"seconds", "backend", "segment_clearance", "clearance", "strict", "pairs"}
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


@pytest.mark.parametrize("world_name", ["gadget", "ur5_thin"])
def test_distance_check_is_sound_against_exact_distances(world_name, request):
    """The verifier's η check never accepts an η above coal's exact distance (the judge's), and
    accepts one 1 µm below it: meshes (wires, torus, UR5 links) and every primitive kind."""
    import importlib

    from ompl_exact.judge import Judge

    V = importlib.import_module("ompl_exact.verify")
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
