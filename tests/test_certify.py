"""``certify``: verdicts judged by the independent oracle (tests/oracle.py) on the adversarial
worlds, the first collision along a path, per-segment clearance bounds, JSON round trip, bad input.
Both backends."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ompl_exact as oe
from conftest import GADGET_CHAIN, robot_oracle, walk_paths
from oracle import Oracle, assert_free, assert_witness, chain_exclusions
from test_adversarial import rod_world, slider_graze, swing_graze

BACKENDS = ["python", "compiled"]


@pytest.fixture(params=BACKENDS)
def backend(request):
    return request.param


def judge_certificate(world, oracle, path, cert, floor=2.5e-4):
    """A free certificate: the oracle finds no contact on any segment, and each segment's
    clearance bound is below every distance the oracle samples on it. A collision: every
    segment before the witness's is free by the oracle, and the witness is a real
    (pseudo-)collision of a pair the oracle knows, at the point it names."""
    segments = len(path) - 1 if cert.free else cert.witness.segment
    for i in range(segments):
        j = assert_free(oracle, path[i], path[i + 1], floor, what=f"certificate segment {i}")
        if cert.free:
            assert j.min_distance >= cert.segment_clearance[i] - 1e-9, (i, j.min_distance, cert.segment_clearance[i])
    if not cert.free:
        w = cert.witness
        qa, qb = np.asarray(path[w.segment]), np.asarray(path[w.segment + 1])
        assert_witness(oracle, qa, qb, w, what=f"certificate segment {w.segment}: witness")
        if w.t_free is not None:  # [0, t_free] proven free, the witness within the tolerance past it
            assert 0.0 <= w.t_free <= w.t <= w.t_free + 1e-3 + 1e-12
            assert_free(oracle, qa, qa + w.t_free * (qb - qa), floor, what=f"[0, t_free] of segment {w.segment}")


@pytest.mark.parametrize("make, a, b", [(slider_graze, -0.5, 0.5), (swing_graze, -0.3, 0.3)])
def test_grazing_passes(backend, make, a, b):
    free_world, deep_world = make(1e-4), make(-5e-5)
    path = [np.array([a]), np.array([0.5 * (a + b) + 0.1]), np.array([b])]
    c = oe.certify(free_world, path, 0.0, backend=backend)
    assert c.free and 0.0 < c.clearance_bound <= 1e-4
    judge_certificate(free_world, Oracle(free_world), path, c, 1e-5)
    assert oe.certify(free_world, path, 5e-5, strict=True, backend=backend).free
    s = oe.certify(free_world, path, 2e-4, strict=True, backend=backend)
    assert not s.free  # > 0.2 mm along the pass is false
    c = oe.certify(deep_world, path, 0.0, backend=backend)
    assert not c.free
    judge_certificate(deep_world, Oracle(deep_world), path, c, 1e-5)


def test_first_colliding_segment_is_reported(backend):
    """Segments 0 and 1 free, 2 and 3 through the wire: the witness is on segment 2, and the
    checker is not allowed to report segment 3 (often found first: it is longer)."""
    w = slider_graze(-5e-5)
    path = [np.array([-0.9]), np.array([-0.6]), np.array([-0.3]), np.array([0.05]), np.array([-0.95])]
    c = oe.certify(w, path, 1e-3, backend=backend)
    assert not c.free and c.witness.segment == 2
    assert len(c.entries) == 2  # the proven-free segments before it
    judge_certificate(w, Oracle(w), path, c, 1e-5)
    assert oe.Judge(w).check(path[2], path[3]).collides


def test_gadgetwalk_paths(backend, gadget):
    """Every joint and primitive kind; multi-segment paths, free and colliding."""
    oracle = Oracle(gadget, chain_exclusions(GADGET_CHAIN))
    counts = {True: 0, False: 0}
    for path in walk_paths(gadget, np.random.default_rng(7), 14, 5, 0.25):
        c = oe.certify(gadget, path, 1e-3, backend=backend)
        counts[c.free] += 1
        judge_certificate(gadget, oracle, path, c)
    assert counts[True] >= 3 and counts[False] >= 3, counts


def test_carried_rodwalk_paths(backend):
    w = rod_world()
    oracle = robot_oracle(w, "ur5")
    counts = {True: 0, False: 0}
    for path in walk_paths(w, np.random.default_rng(8), 8, 4, 0.6):
        c = oe.certify(w, path, 1e-3, backend=backend)
        counts[c.free] += 1
        judge_certificate(w, oracle, path, c)
    assert counts[True] >= 1 and counts[False] >= 1, counts


def test_json_round_trip(backend, gadget):
    paths = walk_paths(gadget, np.random.default_rng(9), 10, 4, 0.2)
    certs = [oe.certify(gadget, p, 1e-3, strict=True, backend=backend) for p in paths]
    assert {c.free for c in certs} == {True, False}
    for c in certs:
        text = c.to_json()
        doc = json.loads(text)
        assert doc["schema"] == "ompl-exact/certificate/2"
        assert "seconds" not in doc and "backend" not in doc  # about the run, not claims
        d = oe.PathCertificate.from_json(text)
        assert d.to_json() == text
        assert np.array_equal(d.path, c.path) and d.pairs == c.pairs and d.margins == c.margins
        assert d.strict_clearance == c.strict_clearance and all(s > 0 for s in d.strict_clearance)
        assert len(d.entries) == len(c.entries)
        assert all(np.array_equal(a, b) for a, b in zip(d.entries, c.entries))  # bit for bit
        if not c.free:
            assert d.witness.pair == c.witness.pair and np.array_equal(d.witness.q, c.witness.q)
            assert np.array_equal(d.witness.entries, c.witness.entries) and d.witness.t_free == c.witness.t_free


def test_bad_input(gadget):
    q = gadget.neutral()
    with pytest.raises(oe.EmptyPathError):
        oe.certify(gadget, [])
    with pytest.raises(oe.PathTooShortError, match="at least two"):
        oe.certify(gadget, [q])
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[1\] must have length 8"):
        oe.certify(gadget, [q, q[:3]])
    bad = q.copy()
    bad[2] = np.nan
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[0\]\[2\].*finite"):
        oe.certify(gadget, [bad, q])
    bad[2] = 99.0
    with pytest.raises(oe.InvalidConfigurationError, match=r"path\[1\]\[2\].*outside its limits"):
        oe.certify(gadget, [q, bad])
    with pytest.raises(oe.InvalidArgumentError, match="clearance"):
        oe.certify(gadget, [q, q], -1.0)
    with pytest.raises(oe.UnknownNameError, match="backend"):
        oe.certify(gadget, [q, q], backend="gpu")
    for text in ("", "{", "[1, 2]", '{"schema": "other"}', '{"schema": "ompl-exact/certificate/2"}'):
        with pytest.raises(oe.CertificateFormatError):
            oe.PathCertificate.from_json(text)


def test_json_is_strict(gadget):
    """The JSON form holds claims only, each field typed: an earlier schema asks to certify
    again, unknown or missing fields and numbers written as strings or booleans are refused."""
    c = next(c for c in (oe.certify(gadget, p, 1e-3) for p in walk_paths(gadget, np.random.default_rng(9), 10, 4, 0.2))
             if not c.free)
    doc = json.loads(c.to_json())
    with pytest.raises(oe.CertificateFormatError, match="certify the path again"):
        oe.PathCertificate.from_json(json.dumps(dict(doc, schema="ompl-exact/certificate/1", seconds=0.1)))
    bad = [dict(doc, seconds=0.1), dict(doc, backend="compiled"), dict(doc, witness=dict(doc["witness"], note="x")),
           {k: v for k, v in doc.items() if k != "segment_clearance"},
           dict(doc, witness={k: v for k, v in doc["witness"].items() if k != "entries"}),
           dict(doc, clearance="0.001"), dict(doc, clearance=True),
           dict(doc, path=[[str(x) for x in q] for q in doc["path"]]),
           dict(doc, witness=dict(doc["witness"], segment=0.5)), dict(doc, witness=dict(doc["witness"], segment=False)),
           dict(doc, pairs="body0"), dict(doc, margins=[10 ** 400] * len(doc["margins"]))]
    for b in bad:
        with pytest.raises(oe.CertificateFormatError):
            oe.PathCertificate.from_json(json.dumps(b))
